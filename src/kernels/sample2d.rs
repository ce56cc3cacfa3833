//! `kernels/sample2d.wgsl`: bulk 2D lookup. One query in (`vec2<f32>`, 8 bytes), one result out
//! (four f32, or one for one-channel formats).

use super::{layout_of, with_prelude, D2};
use crate::{Filter, Format, Sampler, Wrap};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/sample2d.wgsl");

/// Bytes of one query in the kernel's input array.
pub const QUERY_STRIDE: u64 = 8;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D2, WGSL)
}

/// What a pipeline is specialized for (the `override` constants and the format prelude).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
    /// `FILTER`.
    pub filter: Filter,
    /// `WRAP_U`.
    pub wrap_u: Wrap,
    /// `WRAP_V`.
    pub wrap_v: Wrap,
    /// `USE_MATRIX`.
    pub use_matrix: bool,
    /// `WEIGHT_BITS`.
    pub weight_bits: u32,
    /// `DERIVS`: the derivative kernel (two results a query: d/dq.x, d/dq.y) instead of the
    /// lookup.
    pub derivs: bool,
}

impl Key {
    /// The key of `format` sampled with `s`.
    pub fn new(format: Format, s: &Sampler) -> Self {
        Key {
            format,
            filter: s.filter,
            wrap_u: s.wrap_u,
            wrap_v: s.wrap_v,
            use_matrix: s.matrix.is_some(),
            weight_bits: s.weight_bits,
            derivs: false,
        }
    }

    /// Values for the `override` declarations of `sample2d.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("WEIGHT_BITS", self.weight_bits as f64),
            ("FILTER", self.filter as u32 as f64),
            ("WRAP_U", self.wrap_u as u32 as f64),
            ("WRAP_V", self.wrap_v as u32 as f64),
            ("USE_MATRIX", if self.use_matrix { 1.0 } else { 0.0 }),
            ("DERIVS", if self.derivs { 1.0 } else { 0.0 }),
        ]
    }
}

/// `Params` of `sample2d.wgsl`. Keep in sync (tests/all/kernels_validate.rs checks the offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Width and height in texels.
    pub size: [i32; 2],
    /// Padding.
    pub pad: [i32; 2],
    /// Border color.
    pub border: [f32; 4],
    /// Texture matrix column 0 (identity when unused).
    pub m0: [f32; 4],
    /// Column 1.
    pub m1: [f32; 4],
    /// Column 2 (the translation).
    pub m2: [f32; 4],
}
layout_of!(Uniforms, size, pad, border, m0, m1, m2);

/// One 2D lookup, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample2d {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample2d {
    /// The lookup of a `width x height` texture of `format` with sampler `s`.
    pub fn new(format: Format, width: u32, height: u32, s: &Sampler) -> Self {
        let m = s.matrix.unwrap_or(glam::Mat3::IDENTITY);
        Sample2d {
            key: Key::new(format, s),
            uniforms: Uniforms {
                size: [width as i32, height as i32],
                pad: [0; 2],
                border: s.border.to_array(),
                m0: m.x_axis.extend(0.0).to_array(),
                m1: m.y_axis.extend(0.0).to_array(),
                m2: m.z_axis.extend(0.0).to_array(),
            },
        }
    }

    /// The derivative kernel of the same lookup (`DERIVS`): per query `2 * channels` results,
    /// d value / d q.x of every channel, then d / d q.y.
    pub fn derivatives(mut self) -> Self {
        self.key.derivs = true;
        self
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sample2d";
    fn module(format: Option<crate::Format>) -> String {
        source(format.unwrap_or(crate::Format::Rgba32Float))
    }
    fn format(&self) -> Option<crate::Format> {
        Some(self.format)
    }
    fn constants(&self) -> Vec<(&'static str, f64)> {
        Key::constants(self)
    }
}
