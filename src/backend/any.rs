//! [`AnyBackend`]: the CPU or the GPU, chosen at run time, behind the same family traits (what
//! the command line holds, where a generic function would need one copy per backend).

use super::{
    BaryCall, Barycentrics, CubeCall, CubeLodCall, Environments, Lookup1dCall, Lookup2d,
    Lookup2dCall, Lookup3dCall, LookupMip2d, MipLookup2dCall, MirrorCall, ProceduralCall,
    Procedurals, SphereLookupCall, SphereUvCall, TexInfo, Volumes,
};
use crate::gpu::{GpuTexture1d, GpuTexture2d, GpuTexture3d, GpuTextureCube};
use crate::{BaryResult, Cpu, CubeCoord, Error, Format, Gpu};
use crate::{MipChain2d, MipChain3d, MipChainCube, MipChains};
use crate::{Texture1d, Texture2d, Texture3d, TextureCube};
use glam::{Vec2, Vec3, Vec4};

/// The CPU or the GPU, chosen at run time. Its textures are the chosen backend's; a texture of
/// the other one is [`Error::WrongDevice`].
///
/// ```
/// use texsample::prelude::*;
/// use texsample::{AnyBackend, Cpu, Filter, Sampler, Texture2d, Wrap};
/// let b = match texsample::Gpu::new() {
///     Ok(g) if !g.adapter().software => AnyBackend::Gpu(g),
///     _ => AnyBackend::Cpu(Cpu::new()),
/// };
/// let t = b.upload_2d(&Texture2d::from_r32f(2, 1, &[0.0, 1.0])?)?;
/// let out = b.sample_2d(&t, &Sampler::new(Filter::Linear, Wrap::Clamp), &[glam::Vec2::splat(0.5)])?;
/// assert_eq!(out[0].x, 0.5);
/// # Ok::<(), texsample::Error>(())
/// ```
#[allow(
    clippy::large_enum_variant,
    reason = "one value a program, moved rarely: a Box would only cost an indirection"
)]
pub enum AnyBackend {
    /// The CPU backend.
    Cpu(Cpu),
    /// The GPU backend.
    Gpu(Gpu),
}

/// A texture of an [`AnyBackend`]: the CPU's texture, or its upload to the GPU. One type for
/// every kind of texture; the aliases below name each kind.
///
/// ```
/// use texsample::prelude::*;
/// use texsample::{AnyBackend, AnyTexture, Cpu, Texture2d};
/// let b = AnyBackend::Cpu(Cpu::new());
/// let t = b.upload_2d(&Texture2d::from_r32f(1, 1, &[0.5])?)?;
/// assert!(matches!(t, AnyTexture::Cpu(_)));
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Debug)]
pub enum AnyTexture<C, G> {
    /// Held by the CPU.
    Cpu(C),
    /// Uploaded to the GPU.
    Gpu(G),
}

/// A 2D texture of an [`AnyBackend`].
pub type AnyTexture2d = AnyTexture<Texture2d, GpuTexture2d>;
/// A mip chain of an [`AnyBackend`].
pub type AnyMipTexture2d = AnyTexture<MipChain2d, crate::GpuMipTexture2d>;
/// A cube mip chain of an [`AnyBackend`] (on the GPU, a cube texture with its levels).
pub type AnyMipTextureCube = AnyTexture<MipChainCube, GpuTextureCube>;
/// A 1D texture of an [`AnyBackend`].
pub type AnyTexture1d = AnyTexture<Texture1d, GpuTexture1d>;
/// A 3D texture of an [`AnyBackend`].
pub type AnyTexture3d = AnyTexture<Texture3d, GpuTexture3d>;
/// A cube texture of an [`AnyBackend`].
pub type AnyTextureCube = AnyTexture<TextureCube, GpuTextureCube>;

/// An [`AnyBackend`] by reference: the CPU or the GPU a caller holds elsewhere (the planner is
/// handed a `&Cpu` and perhaps a `&Gpu`), behind the same family traits and with the same
/// textures ([`AnyTexture`]).
///
/// ```
/// use texsample::prelude::*;
/// use texsample::{AnyBackend, AnyBackendRef, Cpu, Texture2d};
/// let cpu = Cpu::new();
/// let b = AnyBackendRef::Cpu(&cpu);
/// let t = b.upload_2d(&Texture2d::from_r32f(1, 1, &[0.5])?)?;
/// let owned = AnyBackend::Cpu(Cpu::new());
/// assert_eq!(owned.by_ref().name(), b.name());
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Clone, Copy)]
pub enum AnyBackendRef<'a> {
    /// The CPU backend.
    Cpu(&'a Cpu),
    /// The GPU backend.
    Gpu(&'a Gpu),
}

impl AnyBackend {
    /// "cpu" or "gpu".
    pub fn name(&self) -> &'static str {
        self.by_ref().name()
    }

    /// This backend by reference.
    pub fn by_ref(&self) -> AnyBackendRef<'_> {
        match self {
            AnyBackend::Cpu(c) => AnyBackendRef::Cpu(c),
            AnyBackend::Gpu(g) => AnyBackendRef::Gpu(g),
        }
    }
}

impl AnyBackendRef<'_> {
    /// "cpu" or "gpu".
    pub fn name(&self) -> &'static str {
        match self {
            AnyBackendRef::Cpu(_) => "cpu",
            AnyBackendRef::Gpu(_) => "gpu",
        }
    }
}

/// Runs `$body` on the inner backend `$b` and the inner texture `$t` of the same kind.
macro_rules! pair {
    ($self:expr, $tex:expr, |$b:ident, $t:ident| $body:expr) => {
        match ($self, $tex) {
            (Self::Cpu($b), AnyTexture::Cpu($t)) => $body,
            (Self::Gpu($b), AnyTexture::Gpu($t)) => $body,
            _ => Err(Error::WrongDevice),
        }
    };
}

/// Runs `$body` on the inner backend `$b`.
macro_rules! each {
    ($self:expr, |$b:ident| $body:expr) => {
        match $self {
            Self::Cpu($b) => $body,
            Self::Gpu($b) => $body,
        }
    };
}

/// The family traits on an enum of the two backends, owned or by reference: each method runs
/// the chosen backend's (`Self::Cpu(b)` binds a `&Cpu` or a `&&Cpu`; method calls see through
/// both). Written once, implemented for both enums.
macro_rules! families {
    ($($ty:ty),+) => { $(
    impl super::Backend for $ty {
        fn describe(&self) -> String {
            each!(self, |b| b.describe())
        }
    }

    impl MipChains for $ty {
        fn mip_chain_2d(&self, base: &Texture2d) -> Result<MipChain2d, Error> {
            each!(self, |b| b.mip_chain_2d(base))
        }

        fn mip_chain_3d(&self, base: &Texture3d) -> Result<MipChain3d, Error> {
            each!(self, |b| b.mip_chain_3d(base))
        }

        fn mip_chain_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
            each!(self, |b| b.mip_chain_cube(base))
        }

        fn prefilter_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
            each!(self, |b| b.prefilter_cube(base))
        }
    }

    impl Lookup2d for $ty {
        type Texture2d = AnyTexture2d;

        fn upload_2d(&self, tex: &Texture2d) -> Result<AnyTexture2d, Error> {
            match self {
                Self::Cpu(b) => b.upload_2d(tex).map(AnyTexture::Cpu),
                Self::Gpu(b) => b.upload_2d(tex).map(AnyTexture::Gpu),
            }
        }

        fn format_of(tex: &AnyTexture2d) -> Format {
            match tex {
                AnyTexture::Cpu(t) => t.format(),
                AnyTexture::Gpu(t) => t.format(),
            }
        }

        fn info_2d(&self, tex: &AnyTexture2d) -> Result<TexInfo, Error> {
            pair!(self, tex, |b, t| b.info_2d(t))
        }

        fn sample_2d_core(
            &self,
            c: Lookup2dCall<'_, AnyTexture2d>,
            out: &mut [f32],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.sample_2d_core(c.with_tex(t), out))
        }

        fn derivatives_2d_core(
            &self,
            c: Lookup2dCall<'_, AnyTexture2d>,
            out: &mut [f32],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b
                .derivatives_2d_core(c.with_tex(t), out))
        }
    }

    impl super::Gradients for $ty {
        fn backward_2d_core(
            &self,
            c: super::Backward2dCall<'_, AnyTexture2d>,
        ) -> Result<crate::Grad2d, Error> {
            pair!(self, c.tex, |b, t| b.backward_2d_core(c.with_tex(t)))
        }

        fn backward_3d_core(
            &self,
            c: super::Backward3dCall<'_, AnyTexture3d>,
        ) -> Result<crate::Grad3d, Error> {
            pair!(self, c.tex, |b, t| b.backward_3d_core(c.with_tex(t)))
        }

        fn backward_2d_mip_core(
            &self,
            c: super::BackwardMip2dCall<'_, AnyMipTexture2d>,
        ) -> Result<crate::Grad2d, Error> {
            pair!(self, c.tex, |b, t| b.backward_2d_mip_core(c.with_tex(t)))
        }

        fn backward_cube_lod_core(
            &self,
            c: super::BackwardCubeLodCall<'_, AnyMipTextureCube>,
        ) -> Result<crate::GradCube, Error> {
            pair!(self, c.tex, |b, t| b.backward_cube_lod_core(c.with_tex(t)))
        }

        fn backward_cube_core(
            &self,
            c: super::BackwardCubeCall<'_, AnyTextureCube>,
        ) -> Result<crate::GradCube, Error> {
            pair!(self, c.tex, |b, t| b.backward_cube_core(c.with_tex(t)))
        }
    }

    impl LookupMip2d for $ty {
        type MipTexture2d = AnyMipTexture2d;

        fn upload_mip_2d(&self, chain: &crate::MipChain2d) -> Result<AnyMipTexture2d, Error> {
            match self {
                Self::Cpu(b) => b.upload_mip_2d(chain).map(AnyTexture::Cpu),
                Self::Gpu(b) => b.upload_mip_2d(chain).map(AnyTexture::Gpu),
            }
        }

        fn info_mip_2d(&self, tex: &AnyMipTexture2d) -> Result<(TexInfo, u32), Error> {
            pair!(self, tex, |b, t| b.info_mip_2d(t))
        }

        fn sample_2d_mip_core(
            &self,
            c: MipLookup2dCall<'_, AnyMipTexture2d>,
            out: &mut [f32],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.sample_2d_mip_core(c.with_tex(t), out))
        }
    }

    impl Volumes for $ty {
        type Texture1d = AnyTexture1d;
        type Texture3d = AnyTexture3d;

        fn upload_1d(&self, tex: &Texture1d) -> Result<AnyTexture1d, Error> {
            match self {
                Self::Cpu(b) => b.upload_1d(tex).map(AnyTexture::Cpu),
                Self::Gpu(b) => b.upload_1d(tex).map(AnyTexture::Gpu),
            }
        }

        fn upload_3d(&self, tex: &Texture3d) -> Result<AnyTexture3d, Error> {
            match self {
                Self::Cpu(b) => b.upload_3d(tex).map(AnyTexture::Cpu),
                Self::Gpu(b) => b.upload_3d(tex).map(AnyTexture::Gpu),
            }
        }

        fn info_1d(&self, tex: &AnyTexture1d) -> Result<TexInfo, Error> {
            pair!(self, tex, |b, t| b.info_1d(t))
        }

        fn info_3d(&self, tex: &AnyTexture3d) -> Result<TexInfo, Error> {
            pair!(self, tex, |b, t| b.info_3d(t))
        }

        fn sample_1d_core(
            &self,
            c: Lookup1dCall<'_, AnyTexture1d>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.sample_1d_core(c.with_tex(t), out))
        }

        fn sample_3d_core(
            &self,
            c: Lookup3dCall<'_, AnyTexture3d>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.sample_3d_core(c.with_tex(t), out))
        }

        fn derivatives_3d_core(
            &self,
            c: Lookup3dCall<'_, AnyTexture3d>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b
                .derivatives_3d_core(c.with_tex(t), out))
        }
    }

    impl Environments for $ty {
        type TextureCube = AnyTextureCube;

        fn upload_cube(&self, cube: &TextureCube) -> Result<AnyTextureCube, Error> {
            match self {
                Self::Cpu(b) => b.upload_cube(cube).map(AnyTexture::Cpu),
                Self::Gpu(b) => b.upload_cube(cube).map(AnyTexture::Gpu),
            }
        }

        fn info_cube(&self, cube: &AnyTextureCube) -> Result<TexInfo, Error> {
            pair!(self, cube, |b, t| b.info_cube(t))
        }

        fn sample_cube_core(
            &self,
            c: CubeCall<'_, AnyTextureCube>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.sample_cube_core(c.with_tex(t), out))
        }

        type MipTextureCube = AnyMipTextureCube;

        fn upload_cube_mip(&self, chain: &crate::MipChainCube) -> Result<AnyMipTextureCube, Error> {
            match self {
                Self::Cpu(b) => b.upload_cube_mip(chain).map(AnyTexture::Cpu),
                Self::Gpu(b) => b.upload_cube_mip(chain).map(AnyTexture::Gpu),
            }
        }

        fn info_cube_mip(&self, chain: &AnyMipTextureCube) -> Result<(TexInfo, u32), Error> {
            pair!(self, chain, |b, t| b.info_cube_mip(t))
        }

        fn sample_cube_lod_core(
            &self,
            c: CubeLodCall<'_, AnyMipTextureCube>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b
                .sample_cube_lod_core(c.with_tex(t), out))
        }

        fn sphere_uv_core(&self, c: SphereUvCall<'_>) -> Result<Vec<Vec2>, Error> {
            each!(self, |b| b.sphere_uv_core(c))
        }

        fn mirror_cube_core(
            &self,
            c: MirrorCall<'_, AnyTextureCube>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.mirror_cube_core(c.with_tex(t), out))
        }

        fn sphere_lookup_core(
            &self,
            c: SphereLookupCall<'_, AnyTexture2d>,
            out: &mut [Vec4],
        ) -> Result<(), Error> {
            pair!(self, c.tex, |b, t| b.sphere_lookup_core(c.with_tex(t), out))
        }

        fn cube_coords(&self, dirs: &[Vec3]) -> Result<Vec<CubeCoord>, Error> {
            each!(self, |b| b.cube_coords(dirs))
        }
    }

    impl Procedurals for $ty {
        fn procedural_core(&self, c: ProceduralCall<'_>, out: &mut [Vec4]) -> Result<(), Error> {
            each!(self, |b| b.procedural_core(c, out))
        }
    }

    impl Barycentrics for $ty {
        fn barycentric_core(&self, c: BaryCall<'_>) -> Result<Vec<BaryResult>, Error> {
            each!(self, |b| b.barycentric_core(c))
        }
    }
    )+ };
}

families!(AnyBackend, AnyBackendRef<'_>);
