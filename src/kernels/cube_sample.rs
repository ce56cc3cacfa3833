//! `kernels/cube_sample.wgsl`: cube-map lookup (six faces as layers of a 2D array texture, with
//! mip levels for the lookups by level of detail). One direction in (`vec4<f32>`, w the lod with
//! `MIPS`, else ignored: 16 bytes), one `vec4<f32>` out.

use super::{layout_of, with_prelude, CUBE};
use crate::{Filter, Format};
use bytemuck::{Pod, Zeroable};
use glam::Vec4;

/// The kernel's WGSL, after `common.wgsl` and the cube format prelude.
pub const WGSL: &str = include_str!("../../kernels/cube_sample.wgsl");

/// Bytes of one direction in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// Bytes of one result (always RGBA).
pub const RESULT_STRIDE: u64 = 16;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, CUBE, WGSL)
}

/// What a pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format of the faces (the prelude).
    pub format: Format,
    /// `FILTER`.
    pub filter: Filter,
    /// `SEAMLESS`.
    pub seamless: bool,
    /// `MIPS`: a chain, and a lod per query.
    pub mips: bool,
    /// `MIP_FILTER`: between levels (linear when `mips` is false).
    pub mip_filter: Filter,
}

impl Key {
    /// Values for the `override` declarations of `cube_sample.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("FILTER", self.filter as u32 as f64),
            ("SEAMLESS", self.seamless as u32 as f64),
            ("MIPS", self.mips as u32 as f64),
            ("MIP_FILTER", self.mip_filter as u32 as f64),
        ]
    }
}

/// `CubeParams` of `cube_sample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// Texels per face side.
    pub size: i32,
    /// Levels of the chain (1 without mips).
    pub levels: i32,
    /// Padding.
    pub pad1: i32,
    /// Padding.
    pub pad2: i32,
    /// The result of a direction that selects no face.
    pub none_color: [f32; 4],
}
layout_of!(Uniforms, size, levels, pad1, pad2, none_color);

/// One cube lookup, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct CubeSample {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl CubeSample {
    /// The lookup of faces of `size` texels of `format`; `none` for directions without a face.
    /// Seamless filtering applies to linear lookups only (nearest ignores it).
    pub fn new(format: Format, size: u32, filter: Filter, seamless: bool, none: Vec4) -> Self {
        CubeSample {
            key: Key {
                format,
                filter,
                seamless: seamless && filter == Filter::Linear,
                mips: false,
                mip_filter: Filter::Linear,
            },
            uniforms: Uniforms {
                size: size as i32,
                levels: 1,
                none_color: none.to_array(),
                ..Default::default()
            },
        }
    }

    /// The same lookup into a chain of `levels` levels at each query's lod (its w), `mip_filter`
    /// between levels.
    pub fn with_mips(mut self, levels: u32, mip_filter: Filter) -> Self {
        self.key.mips = true;
        self.key.mip_filter = mip_filter;
        self.uniforms.levels = levels as i32;
        self
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "cube_sample";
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
