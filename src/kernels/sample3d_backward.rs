//! `kernels/sample3d_backward.wgsl`: the backward pass of the 3D lookup (`sample3d.wgsl`, not
//! carving). One query in (`vec4<f32>`, w = 0) with its upstream gradient (`channels` f32,
//! binding 4), the coordinate gradient out (`vec4<f32>`, w = 0, binding 3), the texel gradient
//! into binding 5 in the fixed point of [`super::backward_common`].

use super::backward_common::{fixed_shift, weight_sum_bound};
use super::sample3d::{self, Sample3d};
use super::{layout_of, with_prelude, D3};
use crate::{Format, Sampler3d};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl`, the format prelude and `backward_common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/sample3d_backward.wgsl");

/// Bytes of one query in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// Bytes of one coordinate gradient in the result array.
pub const RESULT_STRIDE: u64 = 16;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(
        format,
        D3,
        &format!("{}\n{WGSL}", super::backward_common::WGSL),
    )
}

/// What a pipeline is specialized for: the forward lookup's key (never carving) and whether
/// coordinate gradients are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The forward lookup's key.
    pub lookup: sample3d::Key,
    /// `COORD_GRAD`.
    pub coords: bool,
}

impl Key {
    /// Values for the `override` declarations of `sample3d_backward.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let mut c: Vec<(&'static str, f64)> = self
            .lookup
            .constants()
            .into_iter()
            .filter(|(n, _)| *n != "CARVE" && *n != "DERIVS")
            .collect();
        c.push(("CHANNELS", self.lookup.format.channels() as f64));
        c.push(("COORD_GRAD", if self.coords { 1.0 } else { 0.0 }));
        c
    }
}

/// `Params` of `sample3d_backward.wgsl`. Keep in sync (tests/all/kernels_validate.rs checks the
/// offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Width, height, depth, 0.
    pub size: [i32; 4],
    /// Fraction bits of the fixed point.
    pub shift: i32,
    /// Texel channels (`width * height * depth * channels`): the border color's first slot.
    pub slots: u32,
    /// Padding.
    pub pad: [u32; 2],
    /// Border color.
    pub border: [f32; 4],
    /// Texture matrix column 0 (identity when unused).
    pub m0: [f32; 4],
    /// Column 1.
    pub m1: [f32; 4],
    /// Column 2.
    pub m2: [f32; 4],
}
layout_of!(Uniforms, size, shift, slots, pad, border, m0, m1, m2);

/// One 3D backward pass, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample3dBackward {
    /// The forward lookup it differentiates.
    pub lookup: Sample3d,
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample3dBackward {
    /// The backward pass of the lookup of a volume of `size` texels of `format` with sampler
    /// `s`, for upstream gradients of largest magnitude `max_g` over `queries` queries.
    pub fn new(
        format: Format,
        size: [u32; 3],
        s: &Sampler3d,
        coords: bool,
        max_g: f32,
        queries: usize,
    ) -> Self {
        let lookup = Sample3d::new(format, size, s, None);
        let u = &lookup.uniforms;
        let slots = size[0] * size[1] * size[2] * format.channels() as u32;
        Sample3dBackward {
            lookup,
            key: Key {
                lookup: lookup.key,
                coords,
            },
            uniforms: Uniforms {
                size: u.size,
                shift: fixed_shift(max_g, queries.saturating_mul(weight_sum_bound(s.filter, 3))),
                slots,
                pad: [0; 2],
                border: u.border,
                m0: u.m0,
                m1: u.m1,
                m2: u.m2,
            },
        }
    }

    /// Accumulator slots: every texel channel, then the border color's channels.
    pub fn slots(&self) -> usize {
        self.uniforms.slots as usize + self.lookup.key.format.channels()
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sample3d_backward";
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
