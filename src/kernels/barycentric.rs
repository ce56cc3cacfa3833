//! `kernels/barycentric.wgsl`: perspective-correct (or affine) barycentrics and interpolated uv.
//! Binds its own layout: 0 = uniforms, 1 = the vertices, 2 = queries, 3 = results, 4 = uv (the
//! layout the 2D lookup reads as queries, so a lookup can follow in the same submission).

use super::{layout_of, with_common};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/barycentric.wgsl");

/// The full WGSL.
pub fn source() -> String {
    with_common(WGSL)
}

/// What a pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The interpolation (`PERSPECTIVE`).
    pub interp: crate::Interpolation,
}

impl Key {
    /// Values for the `override` declarations of `barycentric.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let persp = self.interp == crate::Interpolation::Perspective;
        vec![("PERSPECTIVE", persp as u32 as f64)]
    }
}

/// `Vertex` of `barycentric.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct GpuVertex {
    pub clip: [f32; 4],
    pub uv: [f32; 2],
    pub pad: [f32; 2],
}

/// `Query` of `barycentric.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct GpuBaryQuery {
    pub p: [f32; 2],
    pub tri: u32,
    pub pad: u32,
}

/// `Result` of `barycentric.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct GpuBaryResult {
    pub b: [f32; 3],
    pub status: u32,
    pub uv: [f32; 2],
    pub pad: [f32; 2],
}

/// `BaryParams` of `barycentric.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct BaryUniforms {
    pub viewport: [f32; 2],
    pub triangles: u32,
    pub pad: u32,
}

impl GpuVertex {
    /// The vertices of `tris`, three per triangle, in the kernel's layout.
    pub fn from_triangles(tris: &[crate::Triangle]) -> Vec<GpuVertex> {
        tris.iter()
            .flatten()
            .map(|v| GpuVertex {
                clip: v.clip.to_array(),
                uv: v.uv.to_array(),
                pad: [0.0; 2],
            })
            .collect()
    }
}

impl GpuBaryQuery {
    /// `queries` in the kernel's layout.
    pub fn from_queries(queries: &[crate::BaryQuery]) -> Vec<GpuBaryQuery> {
        queries
            .iter()
            .map(|q| GpuBaryQuery {
                p: q.p.to_array(),
                tri: q.tri,
                pad: 0,
            })
            .collect()
    }
}
layout_of!(GpuBaryQuery, p, tri, pad);
layout_of!(GpuBaryResult, b, status, uv, pad);
layout_of!(BaryUniforms, viewport, triangles, pad);

layout_of!(GpuVertex, clip, uv, pad);

impl super::Kernel for Key {
    const NAME: &'static str = "barycentric";
    fn module(_: Option<crate::Format>) -> String {
        source()
    }
    fn constants(&self) -> Vec<(&'static str, f64)> {
        Key::constants(self)
    }
}
