//! The texture classes: one per kind, the same fields and getters (a macro writes them once).

use pyo3::prelude::*;
use texsample::{AnyTexture, AnyTexture1d, AnyTexture2d, AnyTexture3d, AnyTextureCube, Format};

macro_rules! texture_class {
    ($name:ident, $any:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(frozen, module = "texsample")]
        pub struct $name {
            pub(crate) inner: $any,
            /// width, height, depth (1 where the kind has no such axis).
            pub(crate) size: [u32; 3],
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
                    "texsample.{}({w}x{h}x{d} {}, {})",
                    stringify!($name),
                    self.format.name(),
                    self.backend()
                )
            }
        }
    };
}

texture_class!(
    Texture1d,
    AnyTexture1d,
    "A 1D texture (a ramp, a transfer function) held by one backend."
);
texture_class!(
    Texture2d,
    AnyTexture2d,
    "A 2D texture held by one backend (the CPU's copy, or its upload to the GPU)."
);
texture_class!(
    Texture3d,
    AnyTexture3d,
    "A 3D texture (a volume) held by one backend."
);
texture_class!(
    TextureCube,
    AnyTextureCube,
    "A cube map (six square faces, +X, -X, +Y, -Y, +Z, -Z) held by one backend; width and height are the face side."
);
