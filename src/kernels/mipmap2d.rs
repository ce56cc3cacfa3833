//! `kernels/mipmap2d.wgsl`: one level of a 2D mip chain from the level above it. One query in
//! (the destination texel's index, `u32`), one RGBA f32 result out; binding 4 holds the per-axis
//! taps ([`axis_taps`]), the one table both backends read.
//!
//! Level k of a side of n texels has `max(1, n >> k)` texels (Vulkan). Each is made from the level
//! above by the area-weighted box filter, separable: destination texel i of m covers source
//! texels [i n / m, (i + 1) n / m), and each source texel j weighs its overlap with that interval
//! over the interval's width n / m. So:
//! - n even (m = n / 2): texels 2i and 2i + 1, weights 1/2 and 1/2 (the 2x2 average in 2D);
//! - n odd, n >= 3 (m = (n - 1) / 2): three texels from floor(i n / m), weights
//!   (overlap in units of 1/m) / n: for n = 3, 1/3 each; for n = 5, (2, 2, 1) / 5 and (1, 2, 2) / 5;
//!   for n = 7, (3, 3, 1) / 7, (2, 3, 2) / 7, (1, 3, 3) / 7;
//! - n = 1: the texel itself, weight 1.
//!
//! The integer overlaps are exact; each weight is their quotient by n rounded once to f32 (on the
//! host: both backends read the same table, so the GPU never divides).

use super::{layout_of, with_prelude, D2};
pub use crate::conventions::{level_count, level_size};
use crate::Format;
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/mipmap2d.wgsl");

/// Bytes of one query (a destination texel index) in the kernel's input array.
pub const QUERY_STRIDE: u64 = 4;

/// Bytes of one result (RGBA f32 before the level's storage conversion).
pub const RESULT_STRIDE: u64 = 16;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D2, WGSL)
}

/// What a pipeline is specialized for: the format of the level read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
}

/// `Params` of `mipmap2d.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// Width and height of the level read.
    pub src: [i32; 2],
    /// Width and height of the level made.
    pub dst: [i32; 2],
}
layout_of!(Uniforms, src, dst);

/// `Tap` of `mipmap2d.wgsl`: one destination index's source texels along one axis.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default, PartialEq)]
pub struct Tap {
    /// First source texel.
    pub start: i32,
    /// Source texels (1 to 3).
    pub count: u32,
    /// Padding.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
    /// Their weights (`w[count..]` are 0).
    pub w: [f32; 4],
}
layout_of!(Tap, start, count, pad0, pad1, w);

/// The taps of each destination texel of a side of `n` source texels (the level below has
/// `level_size(n, 1)`): the exact area weights, see the module docs.
pub fn axis_taps(n: u32) -> Vec<Tap> {
    let m = level_size(n, 1);
    let (n64, m64) = (n as u64, m as u64);
    (0..m64)
        .map(|i| {
            // In units of 1/m: the destination texel covers [i n, (i + 1) n), source texel j
            // covers [j m, (j + 1) m).
            let (lo, hi) = (i * n64, (i + 1) * n64);
            let start = lo / m64;
            let mut tap = Tap {
                start: start as i32,
                ..Tap::default()
            };
            for j in start..(start + 3).min(n64) {
                let overlap = hi.min((j + 1) * m64).saturating_sub(lo.max(j * m64));
                if overlap == 0 {
                    break;
                }
                tap.w[tap.count as usize] = (overlap as f64 / n64 as f64) as f32;
                tap.count += 1;
            }
            tap
        })
        .collect()
}

/// One level made from the one above, described once for both backends.
#[derive(Clone, Debug)]
pub struct Mipmap2d {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
    /// Taps along x (`dst[0]` of them), then along y (`dst[1]`).
    pub taps: Vec<Tap>,
}

impl Mipmap2d {
    /// The level below a `width x height` level of `format`.
    pub fn new(format: Format, width: u32, height: u32) -> Self {
        let dst = [level_size(width, 1), level_size(height, 1)];
        let mut taps = axis_taps(width);
        taps.extend(axis_taps(height));
        Mipmap2d {
            key: Key { format },
            uniforms: Uniforms {
                src: [width as i32, height as i32],
                dst: [dst[0] as i32, dst[1] as i32],
            },
            taps,
        }
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "mipmap2d";
    fn module(format: Option<crate::Format>) -> String {
        source(format.unwrap_or(crate::Format::Rgba32Float))
    }
    fn format(&self) -> Option<crate::Format> {
        Some(self.format)
    }
}
