//! `kernels/cube_sample_backward.wgsl`: the backward pass of the cube lookup (`cube_sample.wgsl`,
//! level 0, or by lod in a chain). One query in (`vec4<f32>`: s, t, the face's bits, the lod's
//! bits: the direction's face selection and the lod, made on the host) with its upstream gradient (`channels` f32, binding 4), the
//! gradient with respect to (s, t) out (`vec2<f32>`, binding 3), the texel gradient into
//! binding 5 in the fixed point of [`super::backward_common`].

use super::backward_common::{fixed_shift, weight_sum_bound};
use super::cube_sample::{self, CubeSample};
use super::{layout_of, with_prelude, CUBE};
use crate::{Filter, Format};
use bytemuck::{Pod, Zeroable};
use glam::Vec4;

/// The kernel's WGSL, after `common.wgsl`, the cube format prelude and `backward_common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/cube_sample_backward.wgsl");

/// Bytes of one query (s, t, face, 0) in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// Bytes of one (d/ds, d/dt) in the result array.
pub const RESULT_STRIDE: u64 = 8;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(
        format,
        CUBE,
        &format!("{}\n{WGSL}", super::backward_common::WGSL),
    )
}

/// What a pipeline is specialized for: the forward lookup's key (never `mips`) and whether
/// direction gradients are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The forward lookup's key.
    pub lookup: cube_sample::Key,
    /// `COORD_GRAD`.
    pub coords: bool,
}

impl Key {
    /// Values for the `override` declarations of `cube_sample_backward.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("FILTER", self.lookup.filter as u32 as f64),
            ("SEAMLESS", self.lookup.seamless as u32 as f64),
            ("CHANNELS", self.lookup.format.channels() as f64),
            ("COORD_GRAD", if self.coords { 1.0 } else { 0.0 }),
            ("MIPS", self.lookup.mips as u32 as f64),
            ("MIP_FILTER", self.lookup.mip_filter as u32 as f64),
        ]
    }
}

/// `Params` of `cube_sample_backward.wgsl`. Keep in sync (tests/all/kernels_validate.rs checks the
/// offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Texels per face side.
    pub size: i32,
    /// Fraction bits of the fixed point.
    pub shift: i32,
    /// Texel channels (every level's six faces): the none color's first slot.
    pub slots: u32,
    /// Levels of the chain (1 without mips).
    pub levels: i32,
    /// The result of a direction that selects no face.
    pub none_color: [f32; 4],
}
layout_of!(Uniforms, size, shift, slots, levels, none_color);

/// One cube backward pass, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct CubeSampleBackward {
    /// The forward lookup it differentiates.
    pub lookup: CubeSample,
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl CubeSampleBackward {
    /// The backward pass of the lookup of faces of `size` texels of `format` (`filter`,
    /// `seamless`, `none` as [`CubeSample::new`] takes them), for upstream gradients of largest
    /// magnitude `max_g` over `queries` directions.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        format: Format,
        size: u32,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        coords: bool,
        max_g: f32,
        queries: usize,
    ) -> Self {
        let lookup = CubeSample::new(format, size, filter, seamless, none);
        let slots = 6 * size * size * format.channels() as u32;
        // Weights sum to 1 a query (a seamless corner hands its weight on in thirds; f32(1/3)
        // is 1/3 + 1e-8: within the factor 2 that fixed_shift keeps below 2^63).
        let bound = weight_sum_bound(filter, 2);
        CubeSampleBackward {
            lookup,
            key: Key {
                lookup: lookup.key,
                coords,
            },
            uniforms: Uniforms {
                size: size as i32,
                shift: fixed_shift(max_g, queries.saturating_mul(bound)),
                slots,
                levels: 1,
                none_color: none.to_array(),
            },
        }
    }

    /// The same pass for the lookup into a chain of `levels` levels at each query's lod (its w),
    /// `mip_filter` between levels (as [`CubeSample::with_mips`]).
    pub fn with_mips(mut self, levels: u32, mip_filter: Filter) -> Self {
        self.lookup = self.lookup.with_mips(levels, mip_filter);
        self.key.lookup = self.lookup.key;
        let n = self.uniforms.size as u32;
        let texels: u32 = (0..levels).map(|k| 6 * (n >> k).max(1).pow(2)).sum();
        self.uniforms.levels = levels as i32;
        self.uniforms.slots = texels * self.lookup.key.format.channels() as u32;
        self
    }

    /// Accumulator slots: every face's texel channels, then the none color's channels.
    pub fn slots(&self) -> usize {
        self.uniforms.slots as usize + self.lookup.key.format.channels()
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "cube_sample_backward";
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
