//! The host code of `kernels/cube_prefilter.wgsl`: prefiltered environments built on the GPU,
//! level by level from the base.

use super::dispatch::Bind;
use super::mipmap2d::Indices;
use super::Gpu;
use crate::cpu::cube_prefilter::{cube_level, finish};
use crate::kernels::cube_prefilter::{CubePrefilter, RESULT_STRIDE};
use crate::kernels::mipmap2d::level_count;
use crate::{Error, MipChainCube, TextureCube};
use glam::Vec4;
use wgpu::util::DeviceExt;

impl Gpu {
    /// The prefiltered environment of `base` (see
    /// [`MipChains::prefilter_cube`](crate::MipChains::prefilter_cube)), each level's sums made on the GPU
    /// and divided on the host: the same bits as the CPU's.
    pub(crate) fn gpu_prefilter_cube(&self, base: &TextureCube) -> Result<MipChainCube, Error> {
        let n = base.size();
        let levels = level_count(n, n);
        let src = self.upload_cube_levels(std::slice::from_ref(base))?;
        let mut out = vec![base.clone()];
        for k in 1..levels {
            let d = CubePrefilter::new(base.format(), n, k, levels);
            let table = |label, t: &[[f32; 4]]| {
                self.device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(label),
                        contents: bytemuck::cast_slice(t),
                        usage: wgpu::BufferUsages::STORAGE,
                    })
            };
            let (st, dt) = (
                table("texsample src table", &d.src),
                table("texsample dst table", &d.dst),
            );
            let pipeline = self.pipeline(d.key)?;
            let ub = self.uniform_buffer(bytemuck::bytes_of(&d.uniforms));
            let binds = [
                Bind::Uniforms(&ub),
                Bind::Texture(&src.view),
                Bind::Whole(4, &st, st.size()),
                Bind::Whole(5, &dt, dt.size()),
            ];
            let mut s = vec![(Vec4::ZERO, 0.0f32); d.dst.len()];
            self.bulk(
                &pipeline,
                &binds,
                &Indices(d.dst.len()),
                RESULT_STRIDE as usize,
                &mut |first, bytes| {
                    let v: &[[f32; 8]] = bytemuck::cast_slice(bytes);
                    for (o, r) in s[first..].iter_mut().zip(v) {
                        *o = (Vec4::new(r[0], r[1], r[2], r[3]), r[4]);
                    }
                },
            )?;
            out.push(cube_level(
                base.format(),
                d.uniforms.dst_size as u32,
                &finish(&s),
            ));
        }
        Ok(MipChainCube::from_built(out))
    }
}
