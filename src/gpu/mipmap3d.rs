//! The host code of `kernels/mipmap3d.wgsl`: 3D mip chains built on the GPU, level by level.

use super::dispatch::{vec4s_into, Bind};
use super::mipmap2d::Indices;
use super::Gpu;
use crate::kernels::mipmap2d::{level_count, RESULT_STRIDE};
use crate::kernels::mipmap3d::Mipmap3d;
use crate::{Error, MipChain3d, Texture3d};
use glam::Vec4;
use wgpu::util::DeviceExt;

impl Gpu {
    /// The mip chain of `base` down to 1x1x1, each level made on the GPU from the one above
    /// (`kernels/mipmap3d.wgsl`) and stored in the base's format: the same bits as
    /// [`Cpu::mip_chain_3d`](crate::Cpu::mip_chain_3d). Each level is read back to the host and
    /// uploaded as the source of the next.
    pub fn mip_chain_3d(&self, base: &Texture3d) -> Result<MipChain3d, Error> {
        let mut levels = vec![base.clone()];
        let size = [base.width(), base.height(), base.depth()];
        let count = size.iter().map(|&s| level_count(s, 1)).max().unwrap_or(1);
        for _ in 1..count {
            let src = levels.last().expect("the base is there");
            let d = Mipmap3d::new(src.format(), [src.width(), src.height(), src.depth()]);
            let gt = self.upload_texture_3d(src)?;
            let taps = self
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("texsample mip taps"),
                    contents: bytemuck::cast_slice(&d.taps),
                    usage: wgpu::BufferUsages::STORAGE,
                });
            let pipeline = self.pipeline(d.key)?;
            let ub = self.uniform_buffer(bytemuck::bytes_of(&d.uniforms));
            let binds = [
                Bind::Uniforms(&ub),
                Bind::Texture(&gt.view),
                Bind::Whole(4, &taps, taps.size()),
            ];
            let dst = d.dst_size();
            let mut v = vec![Vec4::ZERO; dst.iter().map(|&s| s as usize).product()];
            self.bulk(
                &pipeline,
                &binds,
                &Indices(v.len()),
                RESULT_STRIDE as usize,
                &mut vec4s_into(4, &mut v),
            )?;
            levels.push(Texture3d::from_filtered(src.format(), dst, &v));
        }
        Ok(MipChain3d::from_built(levels))
    }
}
