//! The GPU kernel registry: for every kernel, its WGSL source, entry point, uniforms and the
//! pipeline key that specializes it. Adding a kernel adds one file in `kernels/`, one CPU mirror
//! in `src/cpu/`, one entry here, and its tests.

use crate::{Format, Sampler};
use bytemuck::{Pod, Zeroable};

/// Shared math, prepended to every kernel.
pub const COMMON_WGSL: &str = include_str!("../../kernels/common.wgsl");
/// Bulk 2D lookup.
pub const SAMPLE2D_WGSL: &str = include_str!("../../kernels/sample2d.wgsl");
/// Barycentrics and interpolated uv.
pub const BARYCENTRIC_WGSL: &str = include_str!("../../kernels/barycentric.wgsl");
/// Cube face selection.
pub const CUBE_FACE_WGSL: &str = include_str!("../../kernels/cube_face.wgsl");
/// Sphere-map uv.
pub const SPHERE_MAP_WGSL: &str = include_str!("../../kernels/sphere_map.wgsl");
/// Cube-map lookup.
pub const CUBE_SAMPLE_WGSL: &str = include_str!("../../kernels/cube_sample.wgsl");
/// Test probe of every function in `common.wgsl`.
pub const PROBE_COMMON_WGSL: &str = include_str!("../../kernels/probe_common.wgsl");

/// Invocations per workgroup of every kernel here (`@workgroup_size` in the WGSL).
pub const WORKGROUP_SIZE: u32 = 64;

/// The entry point of every kernel.
pub const ENTRY_POINT: &str = "main";

/// The format prelude of a 2D kernel: the texture binding, how a texel is loaded and unpacked,
/// and what one result is. The unpacking math itself lives in `common.wgsl`.
fn prelude_2d(format: Format) -> &'static str {
    match format {
        Format::Rgba8Unorm => {
            "@group(0) @binding(1) var tex: texture_2d<u32>;\n\
             alias Out = vec4<f32>;\n\
             fn load_texel(x: i32, y: i32) -> vec4<f32> { return unpack_rgba8(textureLoad(tex, vec2<i32>(x, y), 0).x); }\n\
             fn to_out(v: vec4<f32>) -> Out { return v; }\n"
        }
        Format::Rgba32Float => {
            "@group(0) @binding(1) var tex: texture_2d<f32>;\n\
             alias Out = vec4<f32>;\n\
             fn load_texel(x: i32, y: i32) -> vec4<f32> { return textureLoad(tex, vec2<i32>(x, y), 0); }\n\
             fn to_out(v: vec4<f32>) -> Out { return v; }\n"
        }
        Format::R32Float => {
            "@group(0) @binding(1) var tex: texture_2d<f32>;\n\
             alias Out = f32;\n\
             fn load_texel(x: i32, y: i32) -> vec4<f32> { return vec4<f32>(textureLoad(tex, vec2<i32>(x, y), 0).x, 0.0f, 0.0f, 1.0f); }\n\
             fn to_out(v: vec4<f32>) -> Out { return v.x; }\n"
        }
    }
}

/// The wgpu texture format that holds a [`Format`] on the GPU. rgba8unorm is stored as `R32Uint`
/// (packed, unpacked by our own code) so the unpacking is the same math as on the CPU.
pub fn texture_format(format: Format) -> wgpu::TextureFormat {
    match format {
        Format::Rgba8Unorm => wgpu::TextureFormat::R32Uint,
        Format::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        Format::R32Float => wgpu::TextureFormat::R32Float,
    }
}

/// The full WGSL of the 2D lookup kernel for one format.
pub fn sample2d_source(format: Format) -> String {
    format!(
        "{COMMON_WGSL}\n// ---- format prelude: {} ----\n{}\n{SAMPLE2D_WGSL}",
        format.name(),
        prelude_2d(format)
    )
}

/// The full WGSL of the common-math probe.
pub fn probe_common_source() -> String {
    format!("{COMMON_WGSL}\n{PROBE_COMMON_WGSL}")
}

/// The full WGSL of the barycentric kernel.
pub fn barycentric_source() -> String {
    format!("{COMMON_WGSL}\n{BARYCENTRIC_WGSL}")
}

/// The format prelude of the cube lookup: six faces as layers of a 2D array texture.
fn prelude_cube(format: Format) -> &'static str {
    match format {
        Format::Rgba8Unorm => {
            "@group(0) @binding(1) var tex: texture_2d_array<u32>;\n\
             fn load_face_texel(x: i32, y: i32, face: i32) -> vec4<f32> { return unpack_rgba8(textureLoad(tex, vec2<i32>(x, y), face, 0).x); }\n"
        }
        Format::Rgba32Float => {
            "@group(0) @binding(1) var tex: texture_2d_array<f32>;\n\
             fn load_face_texel(x: i32, y: i32, face: i32) -> vec4<f32> { return textureLoad(tex, vec2<i32>(x, y), face, 0); }\n"
        }
        Format::R32Float => {
            "@group(0) @binding(1) var tex: texture_2d_array<f32>;\n\
             fn load_face_texel(x: i32, y: i32, face: i32) -> vec4<f32> { return vec4<f32>(textureLoad(tex, vec2<i32>(x, y), face, 0).x, 0.0f, 0.0f, 1.0f); }\n"
        }
    }
}

/// The full WGSL of the cube lookup kernel for one format.
pub fn cube_sample_source(format: Format) -> String {
    format!(
        "{COMMON_WGSL}\n// ---- cube format prelude: {} ----\n{}\n{CUBE_SAMPLE_WGSL}",
        format.name(),
        prelude_cube(format)
    )
}

/// The full WGSL of the cube face selection kernel.
pub fn cube_face_source() -> String {
    format!("{COMMON_WGSL}\n{CUBE_FACE_WGSL}")
}

/// The full WGSL of the sphere-map kernel.
pub fn sphere_map_source() -> String {
    format!("{COMMON_WGSL}\n{SPHERE_MAP_WGSL}")
}

/// Every module this crate builds, by name, for validation without an adapter.
pub fn all_sources() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = Format::ALL
        .iter()
        .map(|f| (format!("sample2d/{}", f.name()), sample2d_source(*f)))
        .collect();
    v.push(("probe_common".into(), probe_common_source()));
    v.push(("barycentric".into(), barycentric_source()));
    v.push(("cube_face".into(), cube_face_source()));
    v.push(("sphere_map".into(), sphere_map_source()));
    for f in Format::ALL {
        v.push((format!("cube_sample/{}", f.name()), cube_sample_source(f)));
    }
    v
}

/// What a 2D lookup pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sample2dKey {
    pub format: Format,
    pub filter: crate::Filter,
    pub wrap_u: crate::Wrap,
    pub wrap_v: crate::Wrap,
    pub use_matrix: bool,
    pub weight_bits: u32,
}

impl Sample2dKey {
    pub fn new(format: Format, s: &Sampler) -> Self {
        Sample2dKey {
            format,
            filter: s.filter,
            wrap_u: s.wrap_u,
            wrap_v: s.wrap_v,
            use_matrix: s.matrix.is_some(),
            weight_bits: s.weight_bits,
        }
    }

    /// Values for the `override` declarations of `sample2d.wgsl`.
    pub fn constants(&self) -> [(&'static str, f64); 5] {
        [
            ("WEIGHT_BITS", self.weight_bits as f64),
            ("FILTER", self.filter as u32 as f64),
            ("WRAP_U", self.wrap_u as u32 as f64),
            ("WRAP_V", self.wrap_v as u32 as f64),
            ("USE_MATRIX", if self.use_matrix { 1.0 } else { 0.0 }),
        ]
    }
}

/// `Params` of `sample2d.wgsl`. Keep in sync (tests/kernels_validate.rs checks the offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Sample2dUniforms {
    pub size: [i32; 2],
    pub pad: [i32; 2],
    pub border: [f32; 4],
    pub m0: [f32; 4],
    pub m1: [f32; 4],
    pub m2: [f32; 4],
}

impl Sample2dUniforms {
    pub fn new(width: u32, height: u32, s: &Sampler) -> Self {
        let m = s.matrix.unwrap_or(glam::Mat3::IDENTITY);
        Sample2dUniforms {
            size: [width as i32, height as i32],
            pad: [0; 2],
            border: s.border.to_array(),
            m0: m.x_axis.extend(0.0).to_array(),
            m1: m.y_axis.extend(0.0).to_array(),
            m2: m.z_axis.extend(0.0).to_array(),
        }
    }

    /// Field names and byte offsets, in declaration order, to compare with the WGSL struct.
    pub fn layout() -> [(&'static str, usize); 6] {
        use std::mem::offset_of;
        [
            ("size", offset_of!(Self, size)),
            ("pad", offset_of!(Self, pad)),
            ("border", offset_of!(Self, border)),
            ("m0", offset_of!(Self, m0)),
            ("m1", offset_of!(Self, m1)),
            ("m2", offset_of!(Self, m2)),
        ]
    }
}

/// `ProbeInput` of `probe_common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct ProbeInput {
    pub u: f32,
    pub n: i32,
    pub mode: u32,
    pub fx: i32,
    pub i: i32,
    pub packed: u32,
    pub m: f32,
    pub bits: u32,
}

impl ProbeInput {
    /// Field names and byte offsets, in declaration order, to compare with the WGSL struct.
    pub fn layout() -> [(&'static str, usize); 8] {
        use std::mem::offset_of;
        [
            ("u", offset_of!(Self, u)),
            ("n", offset_of!(Self, n)),
            ("mode", offset_of!(Self, mode)),
            ("fx", offset_of!(Self, fx)),
            ("i", offset_of!(Self, i)),
            ("packed", offset_of!(Self, packed)),
            ("m", offset_of!(Self, m)),
            ("bits", offset_of!(Self, bits)),
        ]
    }
}

/// u32 outputs per probe input (`PROBE_OUTPUTS` in the WGSL).
pub const PROBE_OUTPUTS: usize = 20;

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

macro_rules! layout_of {
    ($t:ty, $($f:ident),*) => {
        impl $t {
            /// Field names and byte offsets, in declaration order, to compare with the WGSL struct.
            pub fn layout() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($f), std::mem::offset_of!($t, $f))),*]
            }
        }
    };
}
layout_of!(GpuVertex, clip, uv, pad);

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

/// `CubeOut` of `cube_face.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct GpuCubeCoord {
    pub face: u32,
    pub s: f32,
    pub t: f32,
    pub pad: u32,
}
layout_of!(GpuCubeCoord, face, s, t, pad);

/// `CubeParams` of `cube_sample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct CubeUniforms {
    pub size: i32,
    pub pad0: i32,
    pub pad1: i32,
    pub pad2: i32,
    pub none_color: [f32; 4],
}
layout_of!(CubeUniforms, size, pad0, pad1, pad2, none_color);
