//! The host code of `kernels/mipmap2d.wgsl`: 2D mip chains built on the GPU, level by level.

use super::dispatch::{vec4s_into, Bind, BulkSource};
use super::Gpu;
use crate::kernels::mipmap2d::{level_count, Mipmap2d, Tap, RESULT_STRIDE};
use crate::{Error, MipChain2d, MipChainCube, Texture2d, TextureCube};
use glam::Vec4;
use wgpu::util::DeviceExt;

/// The kernel's queries (and `mipmap3d`'s): destination texel indices `0..n`.
pub(super) struct Indices(pub(super) usize);

impl BulkSource for Indices {
    const STRIDE: usize = 4;
    fn count(&self) -> usize {
        self.0
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        for (k, d) in dst.chunks_exact_mut(4).enumerate() {
            d.copy_from_slice(&((first + k) as u32).to_le_bytes());
        }
    }
}

impl Gpu {
    /// The mip chain of `base` down to 1x1, each level made on the GPU from the one above
    /// (`kernels/mipmap2d.wgsl`, the area-weighted box filter of
    /// [`kernels::mipmap2d`](crate::kernels::mipmap2d)) and stored in the base's format: the
    /// same bits as [`MipChains::mip_chain_2d`](crate::MipChains::mip_chain_2d). Each level is read back to
    /// the host (8-bit levels are quantized there, by the CPU's own function) and uploaded as
    /// the source of the next.
    pub(crate) fn gpu_mip_chain_2d(&self, base: &Texture2d) -> Result<MipChain2d, Error> {
        let mut levels = vec![base.clone()];
        for _ in 1..level_count(base.width(), base.height()) {
            let src = levels.last().expect("the base is there");
            let d = Mipmap2d::new(src.format(), src.width(), src.height());
            let gt = self.upload_texture_2d(src)?;
            let [w, h] = d.uniforms.dst.map(|s| s as u32);
            let v = self.mip_level(
                d.key,
                bytemuck::bytes_of(&d.uniforms),
                &gt.view,
                &d.taps,
                w as usize * h as usize,
            )?;
            levels.push(Texture2d::from_filtered(src.format(), w, h, &v));
        }
        Ok(MipChain2d::from_built(levels))
    }

    /// One level's filtered RGBA f32 values (`n` of them) from the level above, bound as `view`:
    /// the kernel of `key` (`mipmap2d` or `mipmap3d`) with its uniforms and tap table.
    pub(super) fn mip_level(
        &self,
        key: impl Into<crate::kernels::KernelKey>,
        uniforms: &[u8],
        view: &wgpu::TextureView,
        taps: &[Tap],
        n: usize,
    ) -> Result<Vec<Vec4>, Error> {
        let taps = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("texsample mip taps"),
                contents: bytemuck::cast_slice(taps),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let pipeline = self.pipeline(key)?;
        let ub = self.uniform_buffer(uniforms);
        let binds = [
            Bind::Uniforms(&ub),
            Bind::Texture(view),
            Bind::Whole(4, &taps, taps.size()),
        ];
        let mut v = vec![Vec4::ZERO; n];
        self.bulk(
            &pipeline,
            &binds,
            &Indices(n),
            RESULT_STRIDE as usize,
            &mut vec4s_into(4, &mut v),
        )?;
        Ok(v)
    }

    /// The mip chain of a cube map, each face's levels made as [`MipChains::mip_chain_2d`](crate::MipChains::mip_chain_2d) makes them
    /// (face by face: no filtering across the face edges): the same bits as
    /// [`MipChains::mip_chain_cube`](crate::MipChains::mip_chain_cube).
    pub(crate) fn gpu_mip_chain_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
        let faces: Vec<MipChain2d> = crate::CubeFace::ALL
            .iter()
            .map(|&f| self.gpu_mip_chain_2d(base.face(f)))
            .collect::<Result<_, _>>()?;
        let faces: [MipChain2d; 6] = faces.try_into().expect("six faces");
        Ok(MipChainCube::from_faces(faces))
    }
}
