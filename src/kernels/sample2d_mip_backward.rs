//! `kernels/sample2d_mip_backward.wgsl`: the backward pass of the mip-mapped 2D lookup
//! (`sample2d_mip.wgsl`). One probe in (`vec4<f32>`: u, v after the matrix, the lod's bits, the
//! probe's weight; planned on the host) with its query's upstream gradient (`channels` f32,
//! binding 4), the probe's d/d(u, v) out (`vec2<f32>`, binding 3), the texel gradient of every
//! level into binding 5 in the fixed point of [`super::backward_common`].

use super::backward_common::fixed_shift;
use super::sample2d_mip::{self, Sample2dMip};
use super::{layout_of, with_prelude, D2_MIP};
use crate::lod::{LodFrom, MipSampler};
use crate::Format;
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl`, the format prelude and `backward_common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/sample2d_mip_backward.wgsl");

/// Bytes of one probe in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// Bytes of one probe's coordinate gradient in the result array.
pub const RESULT_STRIDE: u64 = 8;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(
        format,
        D2_MIP,
        &format!("{}\n{WGSL}", super::backward_common::WGSL),
    )
}

/// What a pipeline is specialized for: the forward lookup's key (its matrix, query form and
/// anisotropy are the host's: not constants here) and whether coordinate gradients are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The forward lookup's key.
    pub lookup: sample2d_mip::Key,
    /// `COORD_GRAD`.
    pub coords: bool,
}

impl Key {
    /// Values for the `override` declarations of `sample2d_mip_backward.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let mut c: Vec<(&'static str, f64)> = self
            .lookup
            .constants()
            .into_iter()
            .filter(|(n, _)| !matches!(*n, "USE_MATRIX" | "LOD_FROM" | "ANISO"))
            .collect();
        c.push(("CHANNELS", self.lookup.format.channels() as f64));
        c.push(("COORD_GRAD", if self.coords { 1.0 } else { 0.0 }));
        c
    }
}

/// `Params` of `sample2d_mip_backward.wgsl`. Keep in sync (tests/all/kernels_validate.rs checks the
/// offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Width and height of level 0 (level k: `max(1, size >> k)`).
    pub size: [i32; 2],
    /// Levels in the chain.
    pub levels: i32,
    /// Fraction bits of the fixed point.
    pub shift: i32,
    /// Texel channels of all levels: the border color's first slot.
    pub slots: u32,
    /// Padding.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
    /// Padding.
    pub pad2: u32,
    /// Border color.
    pub border: [f32; 4],
}
layout_of!(Uniforms, size, levels, shift, slots, pad0, pad1, pad2, border);

/// One mip-mapped backward pass, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample2dMipBackward {
    /// The forward lookup it differentiates.
    pub lookup: Sample2dMip,
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample2dMipBackward {
    /// The backward pass of the lookup of a chain of `levels` levels on a `width x height` base
    /// of `format` with sampler `s` and queries of form `lod_from`, for upstream gradients of
    /// largest magnitude `max_g` over `queries` queries (a query's probes' weights sum to 1).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        format: Format,
        [width, height]: [u32; 2],
        levels: u32,
        s: &MipSampler,
        lod_from: LodFrom,
        coords: bool,
        max_g: f32,
        queries: usize,
    ) -> Self {
        let lookup = Sample2dMip::new(format, [width, height], levels, s, lod_from);
        let texels: u32 = (0..levels)
            .map(|k| (width >> k).max(1) * (height >> k).max(1))
            .sum();
        Sample2dMipBackward {
            lookup,
            key: Key {
                lookup: lookup.key,
                coords,
            },
            uniforms: Uniforms {
                size: [width as i32, height as i32],
                levels: levels as i32,
                shift: fixed_shift(max_g, queries),
                slots: texels * format.channels() as u32,
                pad0: 0,
                pad1: 0,
                pad2: 0,
                border: lookup.uniforms.border,
            },
        }
    }

    /// Accumulator slots: every level's texel channels, then the border color's channels.
    pub fn slots(&self) -> usize {
        self.uniforms.slots as usize + self.lookup.key.format.channels()
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sample2d_mip_backward";
    fn module(format: Option<crate::Format>) -> String {
        source(format.unwrap_or(crate::Format::Rgba32Float))
    }
    fn format(&self) -> Option<crate::Format> {
        Some(self.lookup.format)
    }
    fn constants(&self) -> Vec<(&'static str, f64)> {
        Key::constants(self)
    }
}
