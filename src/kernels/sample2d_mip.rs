//! `kernels/sample2d_mip.wgsl`: bulk mip-mapped 2D lookup (explicit level, derivatives or ray
//! cone; nearest or trilinear between levels; anisotropic taps). One query in (3, 6 or 4 f32:
//! [`LodFrom::floats`]), one result out (four f32, or one for one-channel formats).

use super::{layout_of, with_prelude, D2_MIP};
use crate::conventions::lod_fixed;
use crate::lod::{LodFrom, MipSampler};
use crate::{Filter, Format, Wrap};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/sample2d_mip.wgsl");

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D2_MIP, WGSL)
}

/// What a pipeline is specialized for (the `override` constants and the format prelude).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
    /// `FILTER`: inside a level.
    pub filter: Filter,
    /// `WRAP_U`.
    pub wrap_u: Wrap,
    /// `WRAP_V`.
    pub wrap_v: Wrap,
    /// `USE_MATRIX`.
    pub use_matrix: bool,
    /// `WEIGHT_BITS`.
    pub weight_bits: u32,
    /// `MIP_FILTER`: between levels.
    pub mip_filter: Filter,
    /// `LOD_FROM`: the query form.
    pub lod_from: LodFrom,
    /// `ANISO`: anisotropic taps (max_aniso > 1, and a form with a footprint).
    pub aniso: bool,
}

impl Key {
    /// Values for the `override` declarations of `sample2d_mip.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        vec![
            ("WEIGHT_BITS", self.weight_bits as f64),
            ("FILTER", self.filter as u32 as f64),
            ("WRAP_U", self.wrap_u as u32 as f64),
            ("WRAP_V", self.wrap_v as u32 as f64),
            ("USE_MATRIX", b(self.use_matrix)),
            ("MIP_FILTER", self.mip_filter as u32 as f64),
            ("LOD_FROM", self.lod_from as u32 as f64),
            ("ANISO", b(self.aniso)),
        ]
    }
}

/// `Params` of `sample2d_mip.wgsl`. Keep in sync (tests/all/kernels_validate.rs checks the offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Width and height of level 0 in texels (level k: `max(1, size >> k)`).
    pub size: [i32; 2],
    /// Levels in the chain.
    pub levels: i32,
    /// Anisotropic taps at most (1 to 16).
    pub max_aniso: i32,
    /// Lod bias, units of 1/256 of a level.
    pub lod_bias: i32,
    /// Lod clamps, units of 1/256 of a level.
    pub min_lod: i32,
    /// See `min_lod`.
    pub max_lod: i32,
    /// Texture coordinates per unit of ray cone width.
    pub cone_scale: f32,
    /// Border color.
    pub border: [f32; 4],
    /// Texture matrix column 0 (identity when unused).
    pub m0: [f32; 4],
    /// Column 1.
    pub m1: [f32; 4],
    /// Column 2 (the translation).
    pub m2: [f32; 4],
}
layout_of!(
    Uniforms, size, levels, max_aniso, lod_bias, min_lod, max_lod, cone_scale, border, m0, m1, m2
);

/// One mip-mapped 2D lookup, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample2dMip {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample2dMip {
    /// The lookup of a chain of `levels` levels on a `width x height` base of `format`, with
    /// queries of form `lod_from`.
    pub fn new(
        format: Format,
        [width, height]: [u32; 2],
        levels: u32,
        s: &MipSampler,
        lod_from: LodFrom,
    ) -> Self {
        let t = &s.sampler;
        let m = t.matrix.unwrap_or(glam::Mat3::IDENTITY);
        let aniso = s.max_aniso > 1 && lod_from != LodFrom::Level;
        Sample2dMip {
            key: Key {
                format,
                filter: t.filter,
                wrap_u: t.wrap_u,
                wrap_v: t.wrap_v,
                use_matrix: t.matrix.is_some(),
                weight_bits: t.weight_bits,
                mip_filter: s.mip_filter,
                lod_from,
                aniso,
            },
            uniforms: Uniforms {
                size: [width as i32, height as i32],
                levels: levels as i32,
                max_aniso: if aniso { s.max_aniso as i32 } else { 1 },
                lod_bias: lod_fixed(s.lod_bias),
                min_lod: lod_fixed(s.min_lod),
                max_lod: lod_fixed(s.max_lod),
                cone_scale: s.cone_scale,
                border: t.border.to_array(),
                m0: m.x_axis.extend(0.0).to_array(),
                m1: m.y_axis.extend(0.0).to_array(),
                m2: m.z_axis.extend(0.0).to_array(),
            },
        }
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sample2d_mip";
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
