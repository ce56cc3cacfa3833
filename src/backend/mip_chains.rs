//! The mip chains family (its `AnyBackend` impl in `any.rs`): 2D, 3D and cube chains by the
//! area-weighted box filter, and the prefiltered environment, on either backend with the same
//! bits and the same `Result`.

use crate::cpu::{cube_prefilter, mipmap2d, mipmap3d};
use crate::{Cpu, Error, Gpu};
use crate::{MipChain2d, MipChain3d, MipChainCube, Texture2d, Texture3d, TextureCube};

/// Mip chains and prefiltered environments, made on the backend that will sample them (or
/// any other: the bits are the same on every backend, and a chain is plain texel data until
/// uploaded). Every method returns a `Result` on every backend: the CPU's cannot fail today,
/// the GPU's can (out of memory, a lost device).
///
/// ```
/// use texsample::prelude::*;
/// use texsample::{Cpu, Texture2d};
/// fn levels<B: MipChains>(b: &B, base: &Texture2d) -> Result<usize, texsample::Error> {
///     Ok(b.mip_chain_2d(base)?.levels().len())
/// }
/// let base = Texture2d::from_r32f(5, 2, &[0.0; 10])?;
/// assert_eq!(levels(&Cpu::new(), &base)?, 3); // 5x2, 2x1, 1x1
/// # Ok::<(), texsample::Error>(())
/// ```
pub trait MipChains {
    /// The mip chain of `base` down to 1x1 (`kernels/mipmap2d.wgsl`'s area-weighted box
    /// filter of [`kernels::mipmap2d`](crate::kernels::mipmap2d)), levels in the base's format
    /// (8-bit levels quantized by the CPU's own function on both backends).
    fn mip_chain_2d(&self, base: &Texture2d) -> Result<MipChain2d, Error>;

    /// The mip chain of a 3D texture down to 1x1x1 (`kernels/mipmap3d.wgsl`: the 2D filter's
    /// taps on three axes), levels in the base's format.
    fn mip_chain_3d(&self, base: &Texture3d) -> Result<MipChain3d, Error>;

    /// The mip chain of a cube map: each face's chain as [`MipChains::mip_chain_2d`] makes it
    /// (no filtering across the face edges).
    fn mip_chain_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error>;

    /// The prefiltered environment of `base`: a cube chain whose level 0 is `base` (the mirror)
    /// and level k the environment convolved with the glossy lobe of roughness
    /// `k / (levels - 1)` (`kernels::cube_prefilter`: a cosine-power lobe matched to GGX), for
    /// [`Environments::sample_cube_rough`](crate::Environments::sample_cube_rough). Cost: about
    /// 12 n^4 lobe tests for a base of side n (the base is the source of every level).
    fn prefilter_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error>;
}

impl MipChains for Cpu {
    fn mip_chain_2d(&self, base: &Texture2d) -> Result<MipChain2d, Error> {
        Ok(self.install(|| mipmap2d::mip_chain_2d(base)))
    }

    fn mip_chain_3d(&self, base: &Texture3d) -> Result<MipChain3d, Error> {
        Ok(self.install(|| mipmap3d::mip_chain_3d(base)))
    }

    fn mip_chain_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
        Ok(self.install(|| mipmap2d::mip_chain_cube(base)))
    }

    fn prefilter_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
        Ok(self.install(|| cube_prefilter::prefilter_cube(base)))
    }
}

impl MipChains for Gpu {
    fn mip_chain_2d(&self, base: &Texture2d) -> Result<MipChain2d, Error> {
        self.gpu_mip_chain_2d(base)
    }

    fn mip_chain_3d(&self, base: &Texture3d) -> Result<MipChain3d, Error> {
        self.gpu_mip_chain_3d(base)
    }

    fn mip_chain_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
        self.gpu_mip_chain_cube(base)
    }

    fn prefilter_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
        self.gpu_prefilter_cube(base)
    }
}
