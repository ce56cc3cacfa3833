//! The host code of `kernels/cube_sample_backward.wgsl`: the cube backward pass on the GPU (the
//! run itself is `backward_common.rs`'s). The face selection and the lod run here, with the CPU
//! twin's functions, and the queries go up as (s, t, face bits, lod bits); the kernel's
//! (d/ds, d/dt) come back and are taken through the face's projection here too (the WGSL's
//! header says why).

use super::backward_common::BackwardRun;
use super::{Gpu, GpuTextureCube};
use crate::backend::{BackwardCubeCall, BackwardCubeLodCall};
use crate::cpu::common::{cube_face, CUBE_NONE};
use crate::cpu::cube_sample_backward::{flushed, query_lod, through_face};
use crate::kernels::cube_sample_backward::{CubeSampleBackward, QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Filter, GradCube};
use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

impl Gpu {
    pub(super) fn backward_cube_gpu(
        &self,
        c: BackwardCubeCall<'_, GpuTextureCube>,
    ) -> Result<GradCube, Error> {
        let (dirs, grads) = c.queries;
        self.cube_backward(c.tex, &c.desc, dirs, |q| q.extend(0.0), grads)
    }

    pub(super) fn backward_cube_lod_gpu(
        &self,
        c: BackwardCubeLodCall<'_, GpuTextureCube>,
    ) -> Result<GradCube, Error> {
        let (queries, grads) = c.queries;
        self.cube_backward(c.tex, &c.desc, queries, |q| q, grads)
    }

    /// The pass over `queries`, `as_query` giving each as (direction, w).
    fn cube_backward<Q: Copy + Sync>(
        &self,
        tex: &GpuTextureCube,
        d: &CubeSampleBackward,
        queries: &[Q],
        as_query: fn(Q) -> Vec4,
        grads: &[f32],
    ) -> Result<GradCube, Error> {
        let (mips, levels) = (d.key.lookup.mips, d.uniforms.levels as usize);
        let up: Vec<Vec4> = queries
            .par_iter()
            .map(|q| {
                let q = as_query(*q);
                let c = cube_face(q.truncate());
                let lod = query_lod(mips, levels, q.w);
                Vec4::new(c.s, c.t, f32::from_bits(c.face), f32::from_bits(lod as u32))
            })
            .collect();
        let n = tex.size();
        let g: crate::Grad<Vec2> = self.run_backward(BackwardRun {
            key: d.key.into(),
            uniforms: bytemuck::bytes_of(&d.uniforms),
            view: &tex.view,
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
        let queries: Vec<Vec3> = g
            .queries
            .par_iter()
            .zip(queries.par_iter().zip(up.par_iter()))
            .map(|(st, (q, u))| {
                let face = u.z.to_bits();
                if face == CUBE_NONE || nearest {
                    return Vec3::ZERO;
                }
                through_face(face, flushed(as_query(*q).truncate()), st.x, st.y)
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
