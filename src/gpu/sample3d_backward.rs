//! The host code of `kernels/sample3d_backward.wgsl`: the 3D backward pass on the GPU (the run
//! itself is `backward_common.rs`'s). Queries go up as `vec4<f32>` (w = 0), with a texture
//! matrix already applied, by the CPU twin's own function (see the WGSL's header).

use super::backward_common::BackwardRun;
use super::{Gpu, GpuTexture3d};
use crate::backend::Backward3dCall;
use crate::cpu::common::{apply_matrix3, flush_subnormal, is_nonfinite};
use crate::kernels::sample3d_backward::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Grad3d};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

impl Gpu {
    pub(super) fn backward_3d_gpu(
        &self,
        c: Backward3dCall<'_, GpuTexture3d>,
    ) -> Result<Grad3d, Error> {
        let (queries, grads) = c.queries;
        let d = &c.desc;
        let use_matrix = d.lookup.key.use_matrix;
        let m = d.lookup.uniforms;
        let [m0, m1, m2, m3] = [m.m0, m.m1, m.m2, m.m3].map(Vec4::from_array);
        let up: Vec<Vec4> = queries
            .par_iter()
            .map(|q| {
                let f = Vec3::new(
                    flush_subnormal(q.x),
                    flush_subnormal(q.y),
                    flush_subnormal(q.z),
                );
                let bad = is_nonfinite(f.x) || is_nonfinite(f.y) || is_nonfinite(f.z);
                let q = if use_matrix && !bad {
                    apply_matrix3(m0, m1, m2, m3, f)
                } else {
                    f
                };
                q.extend(0.0)
            })
            .collect();
        let [w, h, dd] = c.tex.size();
        let dq: Grad3d4 = self.run_backward(BackwardRun {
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
            size: [w, h, dd],
        })?;
        Ok(Grad3d {
            texels: dq.texels,
            border: dq.border,
            queries: dq.queries.iter().map(|v| v.truncate()).collect(),
            shift: dq.shift,
        })
    }
}

/// The kernel's coordinate gradients as they come back: `vec4<f32>`, w = 0.
type Grad3d4 = crate::Grad<Vec4>;
