//! [`GpuTexture`]: a texture uploaded to a [`Gpu`], one type over every kind of texture, named by
//! the CPU texture it was uploaded from ([`GpuTexture2d`] is `GpuTexture<Texture2d>`, and so on).

use super::Gpu;
use crate::backend::TexInfo;
use crate::{Error, Format, MipChain2d, Texture1d, Texture2d, Texture3d, TextureCube};
use std::marker::PhantomData;

/// A texture uploaded to a [`Gpu`]. `K`, the CPU type it came from, says what it holds and which
/// lookups take it; every kind keeps its wgpu texture, format and mip levels alike.
///
/// ```
/// # fn main() -> Result<(), texsample::Error> {
/// use texsample::prelude::*;
/// use texsample::{Gpu, GpuTexture, Texture2d};
/// let Ok(gpu) = Gpu::new() else { return Ok(()) };
/// let t: GpuTexture<Texture2d> = gpu.upload_2d(&Texture2d::from_r32f(3, 2, &[0.0; 6])?)?;
/// assert_eq!((t.width(), t.height(), t.levels()), (3, 2, 1));
/// # Ok(())
/// # }
/// ```
pub struct GpuTexture<K> {
    texture: wgpu::Texture,
    pub(super) view: wgpu::TextureView,
    /// Width, height and depth (1 below 3D; a cube's faces are `size x size`).
    size: [u32; 3],
    levels: u32,
    format: Format,
    /// The [`Gpu`] it belongs to.
    pub(super) context: u64,
    kind: PhantomData<fn() -> K>,
}

/// A 1D texture uploaded to a [`Gpu`] (a `width x 1` 2D texture).
pub type GpuTexture1d = GpuTexture<Texture1d>;
/// A 2D texture uploaded to a [`Gpu`].
pub type GpuTexture2d = GpuTexture<Texture2d>;
/// A 3D texture uploaded to a [`Gpu`].
pub type GpuTexture3d = GpuTexture<Texture3d>;
/// A cube texture uploaded to a [`Gpu`] (six layers of a 2D array texture), with its mip levels
/// when it came from a [`crate::MipChainCube`].
pub type GpuTextureCube = GpuTexture<TextureCube>;
/// A 2D mip chain uploaded to a [`Gpu`]: one texture, a mip level for each level of the chain.
pub type GpuMipTexture2d = GpuTexture<MipChain2d>;

impl<K> std::fmt::Debug for GpuTexture<K> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuTexture")
            .field("kind", &std::any::type_name::<K>())
            .field("size", &self.size)
            .field("levels", &self.levels)
            .field("format", &self.format)
            .finish()
    }
}

impl<K> GpuTexture<K> {
    /// A texture of `gpu` with its default view (`levels` mip levels).
    pub(super) fn new(
        gpu: &Gpu,
        texture: wgpu::Texture,
        view: wgpu::TextureView,
        size: [u32; 3],
        levels: u32,
        format: Format,
    ) -> Self {
        GpuTexture {
            texture,
            view,
            size,
            levels,
            format,
            context: gpu.context,
            kind: PhantomData,
        }
    }

    /// The same texture, as another kind (a 1D texture is a 2D one of one row).
    pub(super) fn into_kind<L>(self) -> GpuTexture<L> {
        let GpuTexture {
            texture,
            view,
            size,
            levels,
            format,
            context,
            kind: _,
        } = self;
        GpuTexture {
            texture,
            view,
            size,
            levels,
            format,
            context,
            kind: PhantomData,
        }
    }

    /// Storage format.
    pub fn format(&self) -> Format {
        self.format
    }
    /// Mip levels held (1 but for uploaded mip chains).
    pub fn levels(&self) -> u32 {
        self.levels
    }
    /// The wgpu texture (for interop; texsample only reads it).
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }
}

impl GpuTexture<Texture1d> {
    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.size[0]
    }
}

impl GpuTexture<Texture2d> {
    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.size[0]
    }
    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.size[1]
    }
}

impl GpuTexture<Texture3d> {
    /// Width, height and depth in texels.
    pub fn size(&self) -> [u32; 3] {
        self.size
    }
}

impl GpuTexture<TextureCube> {
    /// Texels per face side.
    pub fn size(&self) -> u32 {
        self.size[0]
    }
}

impl GpuTexture<MipChain2d> {
    /// Width and height of the base level.
    pub fn size(&self) -> [u32; 2] {
        [self.size[0], self.size[1]]
    }
}

impl Gpu {
    /// The format and size the family checks read, once the texture is known to be this
    /// device's ([`Error::WrongDevice`] otherwise).
    pub(super) fn info_of<K>(&self, tex: &GpuTexture<K>) -> Result<TexInfo, Error> {
        self.check_context(tex.context)?;
        Ok(TexInfo {
            format: tex.format,
            size: tex.size,
        })
    }
}
