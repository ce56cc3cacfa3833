//! One description per kernel, shared by both backends: for every `kernels/NAME.wgsl`, the
//! module `NAME` here holds its WGSL source, its uniforms (`#[repr(C)]`, Pod, the layout the
//! WGSL struct has: `tests/all/kernels_validate.rs` compares the offsets), its override constants,
//! its pipeline key and the sizes of one query in and one result out, all built once from the
//! (texture, sampler) of a call. The CPU twin `src/cpu/NAME.rs` reads the same description as the
//! GPU host code `src/gpu/NAME.rs`, so the two cannot derive a parameter differently.
//!
//! Every bulk kernel binds the same layout: 0 = uniforms, 1 = the texture, 2 = one range of the
//! input array, 3 = the same range of the result array (`gpu/dispatch.rs` records it).

pub mod backward_common;
use crate::Format;

/// Shared math, prepended to every kernel.
pub const COMMON_WGSL: &str = include_str!("../../kernels/common.wgsl");

/// Invocations per workgroup of every kernel (`@workgroup_size` in the WGSL).
pub const WORKGROUP_SIZE: u32 = 64;

/// The entry point of every kernel.
pub const ENTRY_POINT: &str = "main";

/// What each kernel's pipeline key says of it: its name, its WGSL module, its specialization.
/// Every `src/kernels/NAME.rs` implements it for its `Key`, and the one list below
/// (`kernel_list!`) makes the rest: the [`KernelKey`] variant, its `From`, its name, format,
/// source and constants, and its modules in [`all_sources`] (which `tests/all/kernels_validate.rs`
/// validates with naga).
pub trait Kernel: Copy + Into<KernelKey> {
    /// The stem of `kernels/NAME.wgsl` (and of `src/cpu/NAME.rs`, `src/gpu/NAME.rs`).
    const NAME: &'static str;
    /// The full WGSL of the module, for a storage format where it has a format prelude (a
    /// kernel whose [`Kernel::format`] is `None` ignores it).
    fn module(format: Option<Format>) -> String;
    /// The storage format of this key's module (its format prelude), if it has one: pipelines
    /// of one kernel and format share one shader module.
    fn format(&self) -> Option<Format> {
        None
    }
    /// Values for the module's `override` declarations.
    fn constants(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
}

/// The kernel list: one line a kernel, `Variant(module)`. Registering a kernel is its line
/// here (and its `impl Kernel for Key` in `src/kernels/NAME.rs`).
macro_rules! kernel_list {
    ($($v:ident($m:ident)),* $(,)?) => {
        $(pub mod $m;)*

        /// What a compute pipeline is compiled for: one kernel and its specialization (format,
        /// override constants). The GPU keeps one pipeline cache keyed by this.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum KernelKey {
            $(
                #[doc = concat!("`kernels/", stringify!($m), ".wgsl`.")]
                $v($m::Key),
            )*
        }

        $(impl From<$m::Key> for KernelKey {
            fn from(k: $m::Key) -> Self {
                KernelKey::$v(k)
            }
        })*

        impl KernelKey {
            /// The kernel's name: the stem of its WGSL file.
            pub fn name(&self) -> &'static str {
                match self {
                    $(KernelKey::$v(_) => <$m::Key as Kernel>::NAME,)*
                }
            }

            /// The storage format the module is generated for (its format prelude), if any.
            pub fn format(&self) -> Option<Format> {
                match self {
                    $(KernelKey::$v(k) => Kernel::format(k),)*
                }
            }

            /// The full WGSL of the module.
            pub fn source(&self) -> String {
                match self {
                    $(KernelKey::$v(k) => <$m::Key as Kernel>::module(Kernel::format(k)),)*
                }
            }

            /// Values for the module's `override` declarations.
            pub fn constants(&self) -> Vec<(&'static str, f64)> {
                match self {
                    $(KernelKey::$v(k) => Kernel::constants(k),)*
                }
            }
        }

        /// Every module this crate builds, by name (`NAME/FORMAT` for those with a format
        /// prelude, one for each format), for validation without an adapter.
        pub fn all_sources() -> Vec<(String, String)> {
            let mut v = Vec::new();
            $(sources_of::<$m::Key>(&mut v);)*
            v
        }

        /// The name of every kernel in the list.
        pub const ALL_NAMES: &[&str] = &[$(stringify!($m)),*];
    };
}

/// A kernel's modules: one for each format where it has a prelude, else one.
fn sources_of<K: Kernel>(v: &mut Vec<(String, String)>) {
    let one = K::module(None);
    let per_format: Vec<_> = Format::ALL
        .iter()
        .map(|&f| (f, K::module(Some(f))))
        .collect();
    if per_format.iter().all(|(_, s)| *s == one) {
        v.push((K::NAME.to_string(), one));
    } else {
        for (f, s) in per_format {
            v.push((format!("{}/{}", K::NAME, f.name()), s));
        }
    }
}

kernel_list! {
    Sample2d(sample2d),
    Sample1d(sample1d),
    Sample3d(sample3d),
    CubeFace(cube_face),
    CubeSample(cube_sample),
    SphereMap(sphere_map),
    Procedural(procedural),
    Barycentric(barycentric),
    ProbeCommon(probe_common),
    Mipmap2d(mipmap2d),
    Mipmap3d(mipmap3d),
    Sample2dMip(sample2d_mip),
    CubePrefilter(cube_prefilter),
    Sample2dBackward(sample2d_backward),
    Sample3dBackward(sample3d_backward),
    CubeSampleBackward(cube_sample_backward),
    Sample2dMipBackward(sample2d_mip_backward),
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
        Format::Rgba8UnormSrgb => ("u32", "unpack_srgba8(t.x)", "vec4<f32>", "v"),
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
    let srgb = if format == Format::Rgba8UnormSrgb {
        srgb_wgsl()
    } else {
        String::new()
    };
    let Dim {
        texture,
        load,
        args,
        coord,
        level,
    } = dim;
    format!(
        "{srgb}@group(0) @binding(1) var tex: texture_{texture}<{ty}>;\n\
         alias Out = {out};\n\
         fn {load}({args}) -> vec4<f32> {{ let t = textureLoad(tex, {coord}, {level}); return {unpack}; }}\n\
         fn to_out(v: vec4<f32>) -> Out {{ return {to_out}; }}\n"
    )
}

/// rgba8unorm-srgb's decode in WGSL: the table of [`crate::conventions::SRGB_DECODE_BITS`]
/// as f32 bit patterns (the same bits as the CPU's), red, green and blue through it, alpha as
/// rgba8unorm's.
pub fn srgb_wgsl() -> String {
    let table: Vec<String> = crate::conventions::SRGB_DECODE_BITS
        .iter()
        .map(|b| format!("{b:#010x}u"))
        .collect();
    format!(
        "var<private> SRGB_DECODE: array<u32, 256> = array<u32, 256>({});\n\
         fn unpack_srgba8(p: u32) -> vec4<f32> {{\n\
         \x20   let b = vec4<u32>(p & 255u, (p >> 8u) & 255u, (p >> 16u) & 255u, p >> 24u);\n\
         \x20   return vec4<f32>(bitcast<f32>(SRGB_DECODE[b.x]), bitcast<f32>(SRGB_DECODE[b.y]), \
         bitcast<f32>(SRGB_DECODE[b.z]), f32(b.w) * INV_255);\n}}\n",
        table.join(", ")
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
        Format::Rgba8Unorm | Format::Rgba8UnormSrgb => wgpu::TextureFormat::R32Uint,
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
