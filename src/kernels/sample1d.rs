//! `kernels/sample1d.wgsl`: bulk 1D lookup (a `width x 1` 2D texture). One coordinate in (`f32`,
//! 4 bytes), one result out (four f32, or one for one-channel formats).

use super::{layout_of, with_prelude, D2};
use crate::{Filter, Format, Sampler, Wrap};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/sample1d.wgsl");

/// Bytes of one query in the kernel's input array.
pub const QUERY_STRIDE: u64 = 4;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D2, WGSL)
}

/// What a pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
    /// `FILTER`.
    pub filter: Filter,
    /// `WRAP_U`.
    pub wrap_u: Wrap,
    /// `WEIGHT_BITS`.
    pub weight_bits: u32,
}

impl Key {
    /// Values for the `override` declarations of `sample1d.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("FILTER", self.filter as u32 as f64),
            ("WRAP_U", self.wrap_u as u32 as f64),
            ("WEIGHT_BITS", self.weight_bits as f64),
        ]
    }
}

/// `Params` of `sample1d.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// Width in texels, then 1, 1, 0.
    pub size: [i32; 4],
    /// Border color.
    pub border: [f32; 4],
}
layout_of!(Uniforms, size, border);

/// One 1D lookup, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample1d {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample1d {
    /// The lookup of a texture of `width` texels of `format` with sampler `s` (its matrix, which
    /// a 1D lookup refuses, is not part of it).
    pub fn new(format: Format, width: u32, s: &Sampler) -> Self {
        Sample1d {
            key: Key {
                format,
                filter: s.filter,
                wrap_u: s.wrap_u,
                weight_bits: s.weight_bits,
            },
            uniforms: Uniforms {
                size: [width as i32, 1, 1, 0],
                border: s.border.to_array(),
            },
        }
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sample1d";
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
