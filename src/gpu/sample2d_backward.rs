//! The host code of `kernels/sample2d_backward.wgsl`: the 2D backward pass on the GPU (the run
//! itself is `backward_common.rs`'s), and the `Gradients` family on the GPU (3D and cube:
//! `sample3d_backward.rs`, `cube_sample_backward.rs`).

use super::backward_common::BackwardRun;
use super::{Gpu, GpuMipTexture2d, GpuTexture2d, GpuTexture3d, GpuTextureCube};
use crate::backend::{
    Backward2dCall, Backward3dCall, BackwardCubeCall, BackwardCubeLodCall, BackwardMip2dCall,
};
use crate::cpu::common::{apply_matrix, flush_subnormal, is_nonfinite};
use crate::kernels::sample2d_backward::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Grad2d, Grad3d, GradCube};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

impl crate::Gradients for Gpu {
    fn backward_2d_core(&self, c: Backward2dCall<'_, GpuTexture2d>) -> Result<Grad2d, Error> {
        let (queries, grads) = c.queries;
        let d = &c.desc;
        // The matrix on the host, as the CPU twin applies it (see the WGSL's header).
        let moved: Vec<Vec2>;
        let queries = if d.lookup.key.use_matrix {
            let m = d.lookup.uniforms;
            let col = |c: [f32; 4]| Vec3::new(c[0], c[1], c[2]);
            let (m0, m1, m2) = (col(m.m0), col(m.m1), col(m.m2));
            moved = queries
                .par_iter()
                .map(|q| {
                    let q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
                    if is_nonfinite(q.x) || is_nonfinite(q.y) {
                        q
                    } else {
                        apply_matrix(m0, m1, m2, q)
                    }
                })
                .collect();
            &moved[..]
        } else {
            queries
        };
        self.run_backward(BackwardRun {
            key: d.key.into(),
            uniforms: bytemuck::bytes_of(&d.uniforms),
            view: &c.tex.view,
            queries: bytemuck::cast_slice(queries),
            query_stride: QUERY_STRIDE,
            count: queries.len(),
            grads,
            channels: d.lookup.key.format.channels(),
            slots: d.slots(),
            shift: d.uniforms.shift,
            dq_stride: d.key.coords.then_some(RESULT_STRIDE),
            size: [c.tex.width(), c.tex.height(), 1],
        })
    }

    fn backward_3d_core(&self, c: Backward3dCall<'_, GpuTexture3d>) -> Result<Grad3d, Error> {
        self.backward_3d_gpu(c)
    }

    fn backward_2d_mip_core(
        &self,
        c: BackwardMip2dCall<'_, GpuMipTexture2d>,
    ) -> Result<Grad2d, Error> {
        self.backward_2d_mip_gpu(c)
    }

    fn backward_cube_lod_core(
        &self,
        c: BackwardCubeLodCall<'_, GpuTextureCube>,
    ) -> Result<GradCube, Error> {
        self.backward_cube_lod_gpu(c)
    }

    fn backward_cube_core(
        &self,
        c: BackwardCubeCall<'_, GpuTextureCube>,
    ) -> Result<GradCube, Error> {
        self.backward_cube_gpu(c)
    }
}
