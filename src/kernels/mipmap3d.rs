//! `kernels/mipmap3d.wgsl`: one level of a 3D mip chain from the level above it, the box filter
//! of [`mipmap2d`](super::mipmap2d) on three axes (the same per-axis taps, [`axis_taps`]). One
//! query in (the destination texel's index, `u32`), one RGBA f32 result out; binding 4 holds the
//! taps along x, then y, then z.

use super::mipmap2d::{axis_taps, level_count, level_size, Tap};
use super::{layout_of, with_prelude, D3};
use crate::Format;
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/mipmap3d.wgsl");

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D3, WGSL)
}

/// What a pipeline is specialized for: the format of the level read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
}

/// `Params` of `mipmap3d.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// Width, height, depth of the level read, then 0.
    pub src: [i32; 4],
    /// Width, height, depth of the level made, then 0.
    pub dst: [i32; 4],
}
layout_of!(Uniforms, src, dst);

/// Levels of a full chain for a base of `size` (width, height, depth): down to 1x1x1,
/// `1 + floor(log2(longest side))`.
pub fn level_count_3d(size: [u32; 3]) -> u32 {
    size.iter().map(|&s| level_count(s, 1)).max().unwrap_or(1)
}

/// One level made from the one above, described once for both backends.
#[derive(Clone, Debug)]
pub struct Mipmap3d {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
    /// Taps along x (`dst[0]` of them), then y (`dst[1]`), then z (`dst[2]`).
    pub taps: Vec<Tap>,
}

impl Mipmap3d {
    /// The level below a `size` (width, height, depth) level of `format`.
    pub fn new(format: Format, size: [u32; 3]) -> Self {
        let dst = size.map(|s| level_size(s, 1) as i32);
        let taps = size.iter().flat_map(|&s| axis_taps(s)).collect();
        Mipmap3d {
            key: Key { format },
            uniforms: Uniforms {
                src: [size[0] as i32, size[1] as i32, size[2] as i32, 0],
                dst: [dst[0], dst[1], dst[2], 0],
            },
            taps,
        }
    }

    /// The size of the level made.
    pub fn dst_size(&self) -> [u32; 3] {
        [0, 1, 2].map(|a| self.uniforms.dst[a] as u32)
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "mipmap3d";
    fn module(format: Option<crate::Format>) -> String {
        source(format.unwrap_or(crate::Format::Rgba32Float))
    }
    fn format(&self) -> Option<crate::Format> {
        Some(self.format)
    }
}
