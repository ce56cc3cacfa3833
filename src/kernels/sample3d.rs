//! `kernels/sample3d.wgsl`: bulk 3D lookup and volumetric carving. One query in (`vec4<f32>`,
//! x, y, z and an ignored w: 16 bytes), one result out (four f32, or one for one-channel formats).

use super::{layout_of, with_prelude, D3};
use crate::{Filter, Format, Sampler3d, Wrap};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// The kernel's WGSL, after `common.wgsl` and the 3D format prelude.
pub const WGSL: &str = include_str!("../../kernels/sample3d.wgsl");

/// Bytes of one query in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D3, WGSL)
}

/// What a pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
    /// `FILTER`.
    pub filter: Filter,
    /// `WRAP_U`, `WRAP_V`, `WRAP_W`.
    pub wrap: [Wrap; 3],
    /// `USE_MATRIX`.
    pub use_matrix: bool,
    /// `CARVE`: the queries are model-space positions mapped by the carving box first.
    pub carve: bool,
    /// `WEIGHT_BITS`.
    pub weight_bits: u32,
    /// `DERIVS`: the derivative kernel (three results a query: d/dq.x, d/dq.y, d/dq.z).
    pub derivs: bool,
}

impl Key {
    /// Values for the `override` declarations of `sample3d.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("FILTER", self.filter as u32 as f64),
            ("WRAP_U", self.wrap[0] as u32 as f64),
            ("WRAP_V", self.wrap[1] as u32 as f64),
            ("WRAP_W", self.wrap[2] as u32 as f64),
            ("USE_MATRIX", self.use_matrix as u32 as f64),
            ("CARVE", self.carve as u32 as f64),
            ("WEIGHT_BITS", self.weight_bits as f64),
            ("DERIVS", self.derivs as u32 as f64),
        ]
    }
}

/// `Params` of `sample3d.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// Width, height, depth, 0.
    pub size: [i32; 4],
    /// Border color.
    pub border: [f32; 4],
    /// Texture matrix columns (identity when unused).
    pub m0: [f32; 4],
    /// Column 1.
    pub m1: [f32; 4],
    /// Column 2.
    pub m2: [f32; 4],
    /// Column 3 (the translation).
    pub m3: [f32; 4],
    /// The carving box's min corner (zero when not carving).
    pub carve_min: [f32; 4],
    /// Its reciprocal extent per axis, 0 on a flat axis (one when not carving).
    pub carve_scale: [f32; 4],
}
layout_of!(
    Uniforms,
    size,
    border,
    m0,
    m1,
    m2,
    m3,
    carve_min,
    carve_scale
);

/// One 3D lookup (or carving), described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample3d {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample3d {
    /// The lookup of a volume of `size` texels of `format` with sampler `s`; with `carve` =
    /// (min, reciprocal extent) from [`crate::Bounds::carve_map`], carving.
    pub fn new(format: Format, size: [u32; 3], s: &Sampler3d, carve: Option<(Vec3, Vec3)>) -> Self {
        let m = s.matrix.unwrap_or(glam::Mat4::IDENTITY);
        let (carve_min, carve_scale) = carve.unwrap_or((Vec3::ZERO, Vec3::ONE));
        Sample3d {
            key: Key {
                format,
                filter: s.filter,
                wrap: s.wrap,
                use_matrix: s.matrix.is_some(),
                carve: carve.is_some(),
                weight_bits: s.weight_bits,
                derivs: false,
            },
            uniforms: Uniforms {
                size: [size[0] as i32, size[1] as i32, size[2] as i32, 0],
                border: s.border.to_array(),
                m0: m.x_axis.to_array(),
                m1: m.y_axis.to_array(),
                m2: m.z_axis.to_array(),
                m3: m.w_axis.to_array(),
                carve_min: carve_min.extend(0.0).to_array(),
                carve_scale: carve_scale.extend(0.0).to_array(),
            },
        }
    }

    /// The derivative kernel of the same lookup (`DERIVS`): per query three results, d value /
    /// d q.x, d q.y, d q.z of every channel.
    pub fn derivatives(mut self) -> Self {
        self.key.derivs = true;
        self
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sample3d";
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
