//! The host code of `kernels/cube_sample_backward.wgsl`: the cube backward pass on the GPU (the
//! run itself is `backward_common.rs`'s). The face selection runs here, with the CPU twin's
//! function, and the queries go up as (s, t, face bits, 0); the kernel's (d/ds, d/dt) come back
//! and are taken through the face's projection here too (the WGSL's header says why).

use super::backward_common::BackwardRun;
use super::{Gpu, GpuTextureCube};
use crate::backend::BackwardCubeCall;
use crate::cpu::common::{cube_face, CUBE_NONE};
use crate::cpu::cube_sample_backward::{flushed, through_face};
use crate::kernels::cube_sample_backward::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Filter, GradCube};
use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

impl Gpu {
    pub(super) fn backward_cube_gpu(
        &self,
        c: BackwardCubeCall<'_, GpuTextureCube>,
    ) -> Result<GradCube, Error> {
        let (dirs, grads) = c.queries;
        let d = &c.desc;
        let up: Vec<Vec4> = dirs
            .par_iter()
            .map(|q| {
                let c = cube_face(*q);
                Vec4::new(c.s, c.t, f32::from_bits(c.face), 0.0)
            })
            .collect();
        let n = c.tex.size();
        let g: crate::Grad<Vec2> = self.run_backward(BackwardRun {
            key: d.key.into(),
            uniforms: bytemuck::bytes_of(&d.uniforms),
            view: &c.tex.view,
            queries: bytemuck::cast_slice(&up),
            query_stride: QUERY_STRIDE,
            count: up.len(),
            grads,
            channels: d.lookup.key.format.channels(),
            slots: d.slots(),
            shift: d.uniforms.shift,
            dq_stride: d.key.coords.then_some(RESULT_STRIDE),
            size: [n, n, 6],
        })?;
        let nearest = d.key.lookup.filter == Filter::Nearest;
        let queries = g
            .queries
            .par_iter()
            .zip(dirs.par_iter().zip(up.par_iter()))
            .map(|(st, (dir, q))| {
                let face = q.z.to_bits();
                if face == CUBE_NONE || nearest {
                    return Vec3::ZERO;
                }
                through_face(face, flushed(*dir), st.x, st.y)
            })
            .collect();
        Ok(GradCube {
            texels: g.texels,
            border: g.border,
            queries,
            shift: g.shift,
        })
    }
}
