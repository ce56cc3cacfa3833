//! The texture classes: one per kind, the same fields and getters (a macro writes them once).

use pyo3::prelude::*;
use texsample::{AnyMipTexture2d, AnyMipTextureCube, AnyTexture, AnyTexture1d, AnyTexture2d};
use texsample::{AnyTexture3d, AnyTextureCube, Format};

macro_rules! texture_class {
    ($name:ident, $any:ty, $host:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(frozen, module = "texsample")]
        pub struct $name {
            pub(crate) inner: $any,
            /// The host texels, for `Backend.mipmap` and `prefilter` (a clone of the CPU
            /// texture's `Arc`: no copy; a GPU texture keeps its upload's source); `()` where
            /// nothing needs them.
            #[allow(dead_code, reason = "() for the kinds that nothing reads back")]
            pub(crate) host: $host,
            /// width, height, depth (1 where the kind has no such axis).
            pub(crate) size: [u32; 3],
            /// Mip levels (1 for a texture without a chain).
            pub(crate) levels: u32,
            pub(crate) channels: usize,
            pub(crate) format: Format,
        }

        #[pymethods]
        impl $name {
            /// Width in texels.
            #[getter]
            fn width(&self) -> u32 {
                self.size[0]
            }
            /// Height in texels (1 for a 1D texture; a cube's face side).
            #[getter]
            fn height(&self) -> u32 {
                self.size[1]
            }
            /// Depth in texels (1 for a 1D or 2D texture, 6 for a cube: its faces).
            #[getter]
            fn depth(&self) -> u32 {
                self.size[2]
            }
            /// Mip levels: 1, or the chain's (from `Backend.mipmap` or `prefilter`).
            #[getter]
            fn levels(&self) -> u32 {
                self.levels
            }
            /// Channels of the texture: 1 (r32float, r8unorm) or 4.
            #[getter]
            fn channels(&self) -> usize {
                self.channels
            }
            /// The storage format's name: rgba32float, rgba16float, rgba8unorm, r32float or
            /// r8unorm.
            #[getter]
            fn format(&self) -> &'static str {
                self.format.name()
            }
            /// "cpu" or "gpu": the backend holding it.
            #[getter]
            fn backend(&self) -> &'static str {
                match self.inner {
                    AnyTexture::Cpu(_) => "cpu",
                    AnyTexture::Gpu(_) => "gpu",
                }
            }
            fn __repr__(&self) -> String {
                let [w, h, d] = self.size;
                format!(
                    "texsample.{}({w}x{h}x{d} {}, {} levels, {})",
                    stringify!($name),
                    self.format.name(),
                    self.levels,
                    self.backend()
                )
            }
        }
    };
}

texture_class!(
    Texture1d,
    AnyTexture1d,
    (),
    "A 1D texture (a ramp, a transfer function) held by one backend."
);
texture_class!(
    Texture2d,
    AnyTexture2d,
    texsample::Texture2d,
    "A 2D texture held by one backend (the CPU's copy, or its upload to the GPU)."
);
texture_class!(
    Texture3d,
    AnyTexture3d,
    (),
    "A 3D texture (a volume) held by one backend."
);
texture_class!(
    TextureCube,
    AnyTextureCube,
    texsample::TextureCube,
    "A cube map (six square faces, +X, -X, +Y, -Y, +Z, -Z) held by one backend; width and height are the face side."
);
texture_class!(
    MipTexture2d,
    AnyMipTexture2d,
    (),
    "A 2D texture with its mip levels down to 1x1 (from Backend.mipmap), for lookups by level of detail."
);
texture_class!(
    MipTextureCube,
    AnyMipTextureCube,
    (),
    "A cube map with its mip levels (Backend.mipmap: box-filtered; Backend.prefilter: a prefiltered environment for roughness lookups)."
);
