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
/// Bulk 1D lookup.
pub const SAMPLE1D_WGSL: &str = include_str!("../../kernels/sample1d.wgsl");
/// Bulk 3D lookup and carving.
pub const SAMPLE3D_WGSL: &str = include_str!("../../kernels/sample3d.wgsl");
/// Procedural textures.
pub const PROCEDURAL_WGSL: &str = include_str!("../../kernels/procedural.wgsl");
/// Test probe of every function in `common.wgsl`.
pub const PROBE_COMMON_WGSL: &str = include_str!("../../kernels/probe_common.wgsl");

/// Invocations per workgroup of every kernel here (`@workgroup_size` in the WGSL).
pub const WORKGROUP_SIZE: u32 = 64;

/// The entry point of every kernel.
pub const ENTRY_POINT: &str = "main";

/// How a texel of a format is read in WGSL: the texture's sample type, the expression that turns
/// `t` (what `textureLoad` returned) into RGBA f32, the kernel's result type and its
/// conversion from RGBA. The unpacking math itself lives in `common.wgsl`.
fn format_wgsl(format: Format) -> (&'static str, &'static str, &'static str, &'static str) {
    match format {
        Format::Rgba8Unorm => ("u32", "unpack_rgba8(t.x)", "vec4<f32>", "v"),
        Format::Rgba32Float => ("f32", "t", "vec4<f32>", "v"),
        Format::R32Float => ("f32", "vec4<f32>(t.x, 0.0f, 0.0f, 1.0f)", "f32", "v.x"),
        Format::R8Unorm => (
            "u32",
            "vec4<f32>(unpack_unorm8(t.x), 0.0f, 0.0f, 1.0f)",
            "f32",
            "v.x",
        ),
    }
}

/// The format prelude of a kernel: the texture binding (`texture_<dim><T>`), the loader
/// `fn <load>(<args>) -> vec4<f32>` reading texel `<coord>`, and what one result is.
fn prelude(format: Format, dim: &str, load: &str, args: &str, coord: &str) -> String {
    let (ty, unpack, out, to_out) = format_wgsl(format);
    format!(
        "@group(0) @binding(1) var tex: texture_{dim}<{ty}>;\n\
         alias Out = {out};\n\
         fn {load}({args}) -> vec4<f32> {{ let t = textureLoad(tex, {coord}, 0); return {unpack}; }}\n\
         fn to_out(v: vec4<f32>) -> Out {{ return {to_out}; }}\n"
    )
}

/// The 2D prelude (`load_texel(x, y)`), also used by the 1D kernel (a width x 1 texture).
fn prelude_2d(format: Format) -> String {
    prelude(
        format,
        "2d",
        "load_texel",
        "x: i32, y: i32",
        "vec2<i32>(x, y)",
    )
}

/// The wgpu texture format that holds a [`Format`] on the GPU. rgba8unorm is stored as `R32Uint`
/// (packed, unpacked by our own code) and r8unorm as `R8Uint`, so the unpacking is the same math
/// as on the CPU.
pub fn texture_format(format: Format) -> wgpu::TextureFormat {
    match format {
        Format::Rgba8Unorm => wgpu::TextureFormat::R32Uint,
        Format::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        Format::R32Float => wgpu::TextureFormat::R32Float,
        Format::R8Unorm => wgpu::TextureFormat::R8Uint,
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
fn prelude_cube(format: Format) -> String {
    let args = "x: i32, y: i32, face: i32";
    prelude(
        format,
        "2d_array",
        "load_face_texel",
        args,
        "vec2<i32>(x, y), face",
    )
}

/// The format prelude of the 3D lookup.
fn prelude_3d(format: Format) -> String {
    let args = "x: i32, y: i32, z: i32";
    prelude(format, "3d", "load_texel3", args, "vec3<i32>(x, y, z)")
}

/// The full WGSL of the 1D lookup kernel for one format.
pub fn sample1d_source(format: Format) -> String {
    format!(
        "{COMMON_WGSL}\n// ---- format prelude: {} ----\n{}\n{SAMPLE1D_WGSL}",
        format.name(),
        prelude_2d(format)
    )
}

/// The full WGSL of the 3D lookup kernel for one format.
pub fn sample3d_source(format: Format) -> String {
    format!(
        "{COMMON_WGSL}\n// ---- 3D format prelude: {} ----\n{}\n{SAMPLE3D_WGSL}",
        format.name(),
        prelude_3d(format)
    )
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
        v.push((format!("sample1d/{}", f.name()), sample1d_source(f)));
        v.push((format!("sample3d/{}", f.name()), sample3d_source(f)));
    }
    v.push(("procedural".into(), procedural_source()));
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
pub const PROBE_OUTPUTS: usize = 22;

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

/// The full WGSL of the procedural-texture kernel.
pub fn procedural_source() -> String {
    format!("{COMMON_WGSL}\n{PROCEDURAL_WGSL}")
}

/// `Params` of `sample1d.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Sample1dUniforms {
    pub size: [i32; 4],
    pub border: [f32; 4],
}
layout_of!(Sample1dUniforms, size, border);

/// `Params` of `sample3d.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Sample3dUniforms {
    pub size: [i32; 4],
    pub border: [f32; 4],
    pub m0: [f32; 4],
    pub m1: [f32; 4],
    pub m2: [f32; 4],
    pub m3: [f32; 4],
    pub carve_min: [f32; 4],
    pub carve_scale: [f32; 4],
}
layout_of!(
    Sample3dUniforms,
    size,
    border,
    m0,
    m1,
    m2,
    m3,
    carve_min,
    carve_scale
);

impl Sample3dUniforms {
    /// From the CPU mirror's parameters, so both backends get the same numbers.
    pub fn new(p: &crate::cpu::sample3d::Params3) -> Self {
        Sample3dUniforms {
            size: [p.size[0], p.size[1], p.size[2], 0],
            border: p.border.to_array(),
            m0: p.m[0].to_array(),
            m1: p.m[1].to_array(),
            m2: p.m[2].to_array(),
            m3: p.m[3].to_array(),
            carve_min: p.carve_min.extend(0.0).to_array(),
            carve_scale: p.carve_scale.extend(0.0).to_array(),
        }
    }

    /// Values for the `override` declarations of `sample3d.wgsl`.
    pub fn constants(p: &crate::cpu::sample3d::Params3) -> Vec<(&'static str, f64)> {
        vec![
            ("FILTER", p.filter as f64),
            ("WRAP_U", p.wrap[0] as f64),
            ("WRAP_V", p.wrap[1] as f64),
            ("WRAP_W", p.wrap[2] as f64),
            ("USE_MATRIX", p.use_matrix as u32 as f64),
            ("CARVE", p.carve as u32 as f64),
            ("WEIGHT_BITS", p.weight_bits as f64),
        ]
    }
}

/// `Params` of `procedural.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct ProceduralUniforms {
    pub dir: [f32; 4],
    pub bright: [f32; 4],
    pub dark: [f32; 4],
    pub freq: f32,
    pub seed: u32,
    pub pad0: u32,
    pub pad1: u32,
}
layout_of!(
    ProceduralUniforms,
    dir,
    bright,
    dark,
    freq,
    seed,
    pad0,
    pad1
);
