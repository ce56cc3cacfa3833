//! One description per kernel, shared by both backends: for every `kernels/NAME.wgsl`, the
//! module `NAME` here holds its WGSL source, its uniforms (`#[repr(C)]`, Pod, the layout the
//! WGSL struct has: `tests/kernels_validate.rs` compares the offsets), its override constants,
//! its pipeline key and the sizes of one query in and one result out, all built once from the
//! (texture, sampler) of a call. The CPU twin `src/cpu/NAME.rs` reads the same description as the
//! GPU host code `src/gpu/NAME.rs`, so the two cannot derive a parameter differently.
//!
//! Every bulk kernel binds the same layout: 0 = uniforms, 1 = the texture, 2 = one range of the
//! input array, 3 = the same range of the result array (`gpu/dispatch.rs` records it).

pub mod backward_common;
pub mod barycentric;
pub mod cube_face;
pub mod cube_prefilter;
pub mod cube_sample;
pub mod cube_sample_backward;
pub mod mipmap2d;
pub mod mipmap3d;
pub mod probe_common;
pub mod procedural;
pub mod sample1d;
pub mod sample2d;
pub mod sample2d_backward;
pub mod sample2d_mip;
pub mod sample2d_mip_backward;
pub mod sample3d;
pub mod sample3d_backward;
pub mod sphere_map;

use crate::Format;

/// Shared math, prepended to every kernel.
pub const COMMON_WGSL: &str = include_str!("../../kernels/common.wgsl");

/// Invocations per workgroup of every kernel (`@workgroup_size` in the WGSL).
pub const WORKGROUP_SIZE: u32 = 64;

/// The entry point of every kernel.
pub const ENTRY_POINT: &str = "main";

/// What a compute pipeline is compiled for: one kernel and its specialization (format, override
/// constants). The GPU keeps one pipeline cache keyed by this; adding a kernel adds a variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KernelKey {
    /// `sample2d.wgsl`.
    Sample2d(sample2d::Key),
    /// `sample1d.wgsl`.
    Sample1d(sample1d::Key),
    /// `sample3d.wgsl`.
    Sample3d(sample3d::Key),
    /// `cube_face.wgsl`.
    CubeFace,
    /// `cube_sample.wgsl`.
    CubeSample(cube_sample::Key),
    /// `sphere_map.wgsl`.
    SphereMap(sphere_map::Key),
    /// `procedural.wgsl`.
    Procedural(procedural::Key),
    /// `barycentric.wgsl`.
    Barycentric(barycentric::Key),
    /// `probe_common.wgsl` (tests of `common.wgsl`).
    ProbeCommon,
    /// `mipmap2d.wgsl`.
    Mipmap2d(mipmap2d::Key),
    /// `mipmap3d.wgsl`.
    Mipmap3d(mipmap3d::Key),
    /// `sample2d_mip.wgsl`.
    Sample2dMip(sample2d_mip::Key),
    /// `cube_prefilter.wgsl`.
    CubePrefilter(cube_prefilter::Key),
    /// `sample2d_backward.wgsl`.
    Sample2dBackward(sample2d_backward::Key),
    /// `sample3d_backward.wgsl`.
    Sample3dBackward(sample3d_backward::Key),
    /// `cube_sample_backward.wgsl`.
    CubeSampleBackward(cube_sample_backward::Key),
    /// `sample2d_mip_backward.wgsl`.
    Sample2dMipBackward(sample2d_mip_backward::Key),
}

impl KernelKey {
    /// The kernel's name: the stem of its WGSL file.
    pub fn name(&self) -> &'static str {
        match self {
            KernelKey::Sample2d(_) => "sample2d",
            KernelKey::Sample1d(_) => "sample1d",
            KernelKey::Sample3d(_) => "sample3d",
            KernelKey::CubeFace => "cube_face",
            KernelKey::CubeSample(_) => "cube_sample",
            KernelKey::SphereMap(_) => "sphere_map",
            KernelKey::Procedural(_) => "procedural",
            KernelKey::Barycentric(_) => "barycentric",
            KernelKey::ProbeCommon => "probe_common",
            KernelKey::Mipmap2d(_) => "mipmap2d",
            KernelKey::Mipmap3d(_) => "mipmap3d",
            KernelKey::Sample2dMip(_) => "sample2d_mip",
            KernelKey::CubePrefilter(_) => "cube_prefilter",
            KernelKey::Sample2dBackward(_) => "sample2d_backward",
            KernelKey::Sample3dBackward(_) => "sample3d_backward",
            KernelKey::CubeSampleBackward(_) => "cube_sample_backward",
            KernelKey::Sample2dMipBackward(_) => "sample2d_mip_backward",
        }
    }

    /// The storage format the module is generated for (its format prelude), if any: pipelines
    /// of one kernel and format share one shader module.
    pub fn format(&self) -> Option<Format> {
        match self {
            KernelKey::Sample2d(k) => Some(k.format),
            KernelKey::Sample1d(k) => Some(k.format),
            KernelKey::Sample3d(k) => Some(k.format),
            KernelKey::CubeSample(k) => Some(k.format),
            KernelKey::Mipmap2d(k) => Some(k.format),
            KernelKey::Mipmap3d(k) => Some(k.format),
            KernelKey::Sample2dMip(k) => Some(k.format),
            KernelKey::CubePrefilter(k) => Some(k.format),
            KernelKey::Sample2dBackward(k) => Some(k.lookup.format),
            KernelKey::Sample3dBackward(k) => Some(k.lookup.format),
            KernelKey::CubeSampleBackward(k) => Some(k.lookup.format),
            KernelKey::Sample2dMipBackward(k) => Some(k.lookup.format),
            _ => None,
        }
    }

    /// The full WGSL of the module.
    pub fn source(&self) -> String {
        match self {
            KernelKey::Sample2d(k) => sample2d::source(k.format),
            KernelKey::Sample1d(k) => sample1d::source(k.format),
            KernelKey::Sample3d(k) => sample3d::source(k.format),
            KernelKey::CubeFace => cube_face::source(),
            KernelKey::CubeSample(k) => cube_sample::source(k.format),
            KernelKey::SphereMap(_) => sphere_map::source(),
            KernelKey::Procedural(_) => procedural::source(),
            KernelKey::Barycentric(_) => barycentric::source(),
            KernelKey::ProbeCommon => probe_common::source(),
            KernelKey::Mipmap2d(k) => mipmap2d::source(k.format),
            KernelKey::Mipmap3d(k) => mipmap3d::source(k.format),
            KernelKey::Sample2dMip(k) => sample2d_mip::source(k.format),
            KernelKey::CubePrefilter(k) => cube_prefilter::source(k.format),
            KernelKey::Sample2dBackward(k) => sample2d_backward::source(k.lookup.format),
            KernelKey::Sample3dBackward(k) => sample3d_backward::source(k.lookup.format),
            KernelKey::CubeSampleBackward(k) => cube_sample_backward::source(k.lookup.format),
            KernelKey::Sample2dMipBackward(k) => sample2d_mip_backward::source(k.lookup.format),
        }
    }

    /// Values for the module's `override` declarations.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        match self {
            KernelKey::Sample2d(k) => k.constants(),
            KernelKey::Sample1d(k) => k.constants(),
            KernelKey::Sample3d(k) => k.constants(),
            KernelKey::CubeSample(k) => k.constants(),
            KernelKey::SphereMap(k) => k.constants(),
            KernelKey::Procedural(k) => k.constants(),
            KernelKey::Barycentric(k) => k.constants(),
            KernelKey::Sample2dMip(k) => k.constants(),
            KernelKey::Sample2dBackward(k) => k.constants(),
            KernelKey::Sample3dBackward(k) => k.constants(),
            KernelKey::CubeSampleBackward(k) => k.constants(),
            KernelKey::Sample2dMipBackward(k) => k.constants(),
            KernelKey::CubeFace
            | KernelKey::ProbeCommon
            | KernelKey::Mipmap2d(_)
            | KernelKey::Mipmap3d(_)
            | KernelKey::CubePrefilter(_) => Vec::new(),
        }
    }
}

/// Every module this crate builds, by name, for validation without an adapter.
pub fn all_sources() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = Vec::new();
    for f in Format::ALL {
        let n = f.name();
        v.push((format!("sample2d/{n}"), sample2d::source(f)));
        v.push((format!("cube_sample/{n}"), cube_sample::source(f)));
        v.push((format!("sample1d/{n}"), sample1d::source(f)));
        v.push((format!("sample3d/{n}"), sample3d::source(f)));
        v.push((format!("mipmap2d/{n}"), mipmap2d::source(f)));
        v.push((format!("mipmap3d/{n}"), mipmap3d::source(f)));
        v.push((format!("sample2d_mip/{n}"), sample2d_mip::source(f)));
        v.push((format!("cube_prefilter/{n}"), cube_prefilter::source(f)));
        v.push((
            format!("sample2d_backward/{n}"),
            sample2d_backward::source(f),
        ));
        v.push((
            format!("sample3d_backward/{n}"),
            sample3d_backward::source(f),
        ));
        v.push((
            format!("cube_sample_backward/{n}"),
            cube_sample_backward::source(f),
        ));
        v.push((
            format!("sample2d_mip_backward/{n}"),
            sample2d_mip_backward::source(f),
        ));
    }
    v.push(("probe_common".into(), probe_common::source()));
    v.push(("barycentric".into(), barycentric::source()));
    v.push(("cube_face".into(), cube_face::source()));
    v.push(("sphere_map".into(), sphere_map::source()));
    v.push(("procedural".into(), procedural::source()));
    v
}

/// `common.wgsl`, then `kernel`.
fn with_common(kernel: &str) -> String {
    format!("{COMMON_WGSL}\n{kernel}")
}

/// `common.wgsl`, the format prelude of `format` for a texture of `dim`, then `kernel`.
fn with_prelude(format: Format, dim: Dim, kernel: &str) -> String {
    format!(
        "{COMMON_WGSL}\n// ---- format prelude: {} ({}) ----\n{}\n{kernel}",
        format.name(),
        dim.texture,
        prelude(format, dim)
    )
}

/// How a texture is bound and addressed in a format prelude.
#[derive(Clone, Copy)]
struct Dim {
    /// `texture_<texture><T>`.
    texture: &'static str,
    /// The loader's name.
    load: &'static str,
    /// Its arguments.
    args: &'static str,
    /// The `textureLoad` coordinate built from them.
    coord: &'static str,
    /// The `textureLoad` mip level.
    level: &'static str,
}

const D2: Dim = Dim {
    texture: "2d",
    load: "load_texel",
    args: "x: i32, y: i32",
    coord: "vec2<i32>(x, y)",
    level: "0",
};
/// A 2D texture with its mip levels.
const D2_MIP: Dim = Dim {
    texture: "2d",
    load: "load_texel_level",
    args: "x: i32, y: i32, level: i32",
    coord: "vec2<i32>(x, y)",
    level: "level",
};
const D3: Dim = Dim {
    texture: "3d",
    load: "load_texel3",
    args: "x: i32, y: i32, z: i32",
    coord: "vec3<i32>(x, y, z)",
    level: "0",
};
const CUBE: Dim = Dim {
    texture: "2d_array",
    load: "load_face_texel",
    args: "x: i32, y: i32, face: i32, level: i32",
    coord: "vec2<i32>(x, y), face",
    level: "level",
};

/// How a texel of a format is read in WGSL: the texture's sample type, the expression that turns
/// `t` (what `textureLoad` returned) into RGBA f32, the kernel's result type and its conversion
/// from RGBA. The unpacking math itself lives in `common.wgsl`.
fn format_wgsl(format: Format) -> (&'static str, &'static str, &'static str, &'static str) {
    match format {
        Format::Rgba8Unorm => ("u32", "unpack_rgba8(t.x)", "vec4<f32>", "v"),
        Format::Rgba32Float => ("f32", "t", "vec4<f32>", "v"),
        Format::R32Float => ("f32", "vec4<f32>(t.x, 0.0f, 0.0f, 1.0f)", "f32", "v.x"),
        Format::Rgba16Float => ("f32", "t", "vec4<f32>", "v"),
        Format::R8Unorm => (
            "u32",
            "vec4<f32>(unpack_unorm8(t.x), 0.0f, 0.0f, 1.0f)",
            "f32",
            "v.x",
        ),
    }
}

/// The format prelude of a kernel: the texture binding (`texture_<dim><T>`), the loader reading
/// one texel as RGBA, and what one result is (`Out`, `to_out`).
fn prelude(format: Format, dim: Dim) -> String {
    let (ty, unpack, out, to_out) = format_wgsl(format);
    let Dim {
        texture,
        load,
        args,
        coord,
        level,
    } = dim;
    format!(
        "@group(0) @binding(1) var tex: texture_{texture}<{ty}>;\n\
         alias Out = {out};\n\
         fn {load}({args}) -> vec4<f32> {{ let t = textureLoad(tex, {coord}, {level}); return {unpack}; }}\n\
         fn to_out(v: vec4<f32>) -> Out {{ return {to_out}; }}\n"
    )
}

/// Bytes of one result of a lookup into a texture of `format`: four f32, or one for the
/// one-channel formats.
pub fn result_stride(format: Format) -> u64 {
    4 * format.channels() as u64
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
        Format::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
    }
}

/// `layout()` of a uniform struct: field names and byte offsets, in declaration order, to compare
/// with the WGSL struct.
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
use layout_of;

macro_rules! into_key {
    ($($m:ident => $v:ident),*) => {$(
        impl From<$m::Key> for KernelKey {
            fn from(k: $m::Key) -> Self {
                KernelKey::$v(k)
            }
        }
    )*};
}
into_key!(
    sample2d => Sample2d,
    sample1d => Sample1d,
    sample3d => Sample3d,
    cube_sample => CubeSample,
    sphere_map => SphereMap,
    procedural => Procedural,
    barycentric => Barycentric,
    mipmap2d => Mipmap2d,
    mipmap3d => Mipmap3d,
    sample2d_mip => Sample2dMip,
    cube_prefilter => CubePrefilter,
    sample2d_backward => Sample2dBackward,
    sample3d_backward => Sample3dBackward,
    cube_sample_backward => CubeSampleBackward,
    sample2d_mip_backward => Sample2dMipBackward
);
