//! `kernels/sample2d_backward.wgsl`: the backward pass of the 2D lookup (`sample2d.wgsl`). One
//! query in (`vec2<f32>`, 8 bytes) with its upstream gradient (`channels` f32, binding 4), the
//! coordinate gradient out (`vec2<f32>`, binding 3), and the texel gradient accumulated in
//! fixed point into binding 5 (two u32 words a texel channel, then the border color's).
//!
//! Every tap adds `p = flush_subnormal(weight * g)` (one f32 product, the forward's own weight)
//! to its texel channel in the fixed point of [`super::backward_common`].

use super::backward_common::{fixed_shift, weight_sum_bound};
use super::sample2d::{self, Sample2d};
use super::{layout_of, with_prelude, D2};
use crate::{Format, Sampler};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/sample2d_backward.wgsl");

/// Bytes of one query in the kernel's input array.
pub const QUERY_STRIDE: u64 = 8;

/// Bytes of one coordinate gradient in the result array.
pub const RESULT_STRIDE: u64 = 8;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(
        format,
        D2,
        &format!("{}\n{WGSL}", super::backward_common::WGSL),
    )
}

/// What a pipeline is specialized for: the forward lookup's key, and whether coordinate
/// gradients are computed (`COORD_GRAD`; `CHANNELS` follows from the format).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The forward lookup's key (format, filter, wraps, matrix, weight bits).
    pub lookup: sample2d::Key,
    /// `COORD_GRAD`.
    pub coords: bool,
}

impl Key {
    /// Values for the `override` declarations of `sample2d_backward.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        // The lookup's constants but DERIVS (the forward kernel's derivative switch).
        let mut c = self.lookup.constants();
        c.retain(|(name, _)| *name != "DERIVS");
        c.push(("CHANNELS", self.lookup.format.channels() as f64));
        c.push(("COORD_GRAD", if self.coords { 1.0 } else { 0.0 }));
        c
    }
}

/// `Params` of `sample2d_backward.wgsl`. Keep in sync (tests/all/kernels_validate.rs checks the
/// offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Width and height in texels.
    pub size: [i32; 2],
    /// Fraction bits of the fixed point ([`fixed_shift`]).
    pub shift: i32,
    /// Texel channels (`width * height * channels`): the border color's first slot.
    pub slots: u32,
    /// Border color.
    pub border: [f32; 4],
    /// Texture matrix column 0 (identity when unused).
    pub m0: [f32; 4],
    /// Column 1.
    pub m1: [f32; 4],
    /// Column 2 (the translation).
    pub m2: [f32; 4],
}
layout_of!(Uniforms, size, shift, slots, border, m0, m1, m2);

/// One 2D backward pass, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample2dBackward {
    /// The forward lookup it differentiates.
    pub lookup: Sample2d,
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample2dBackward {
    /// The backward pass of the lookup of a `width x height` texture of `format` with sampler
    /// `s`, for upstream gradients whose largest magnitude is `max_g`, over `queries` queries.
    pub fn new(
        format: Format,
        [width, height]: [u32; 2],
        s: &Sampler,
        coords: bool,
        max_g: f32,
        queries: usize,
    ) -> Self {
        let lookup = Sample2d::new(format, width, height, s);
        let u = &lookup.uniforms;
        let slots = width * height * format.channels() as u32;
        Sample2dBackward {
            lookup,
            key: Key {
                lookup: lookup.key,
                coords,
            },
            uniforms: Uniforms {
                size: u.size,
                shift: fixed_shift(max_g, queries.saturating_mul(weight_sum_bound(s.filter, 2))),
                slots,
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
    const NAME: &'static str = "sample2d_backward";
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
