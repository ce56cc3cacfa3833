//! The host code of `kernels/sample2d_mip_backward.wgsl`: the mip-mapped backward pass on the
//! GPU (the run itself is `backward_common.rs`'s). Every query is planned here with the CPU
//! twin's functions (matrix, lod, probes: the WGSL's header says why) and goes up as its probes,
//! (u, v, lod bits, weight), each with its query's upstream gradient; the probes' coordinate
//! gradients come back and are folded per query by the twin's `fold`.

use super::backward_common::BackwardRun;
use super::{Gpu, GpuMipTexture2d};
use crate::backend::BackwardMip2dCall;
use crate::cpu::sample2d_mip::Params;
use crate::cpu::sample2d_mip_backward::{fold, plans, probe_count, probes};
use crate::kernels::sample2d_mip_backward::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Grad2d};
use glam::{Vec2, Vec4};
use rayon::prelude::*;

impl Gpu {
    pub(super) fn backward_2d_mip_gpu(
        &self,
        c: BackwardMip2dCall<'_, GpuMipTexture2d>,
    ) -> Result<Grad2d, Error> {
        let (queries, grads) = c.queries;
        let d = &c.desc;
        let p = Params::new(&d.lookup);
        let planned = plans(&p, queries);
        let ch = d.lookup.key.format.channels();
        let counts: Vec<usize> = planned.iter().map(probe_count).collect();
        let total: usize = counts.iter().sum();
        let up: Vec<Vec4> = planned
            .par_iter()
            .flat_map_iter(|pl| {
                probes(*pl).map(|(q, lod, w)| Vec4::new(q.x, q.y, f32::from_bits(lod as u32), w))
            })
            .collect();
        // One upstream gradient a probe: the query's, repeated for each of its probes.
        let repeated: Vec<f32>;
        let probe_grads = if total == planned.len() {
            grads
        } else {
            repeated = grads
                .par_chunks(ch)
                .zip(counts.par_iter())
                .flat_map_iter(|(g, &k)| std::iter::repeat_n(g, k).flatten().copied())
                .collect();
            &repeated[..]
        };
        let [w, h] = c.tex.size();
        let g: Grad2d = self.run_backward(BackwardRun {
            key: d.key.into(),
            uniforms: bytemuck::bytes_of(&d.uniforms),
            view: &c.tex.view,
            queries: bytemuck::cast_slice(&up),
            query_stride: QUERY_STRIDE,
            count: up.len(),
            grads: probe_grads,
            channels: ch,
            slots: d.slots(),
            shift: d.uniforms.shift,
            dq_stride: d.key.coords.then_some(RESULT_STRIDE),
            size: [w, h, 1],
        })?;
        let queries = if d.key.coords {
            let mut starts = Vec::with_capacity(counts.len());
            let mut at = 0;
            for k in &counts {
                starts.push(at);
                at += k;
            }
            planned
                .par_iter()
                .zip(starts.par_iter().zip(counts.par_iter()))
                .map(|(pl, (&s, &k))| fold(&p, pl, g.queries[s..s + k].iter().copied()))
                .collect()
        } else {
            Vec::<Vec2>::new()
        };
        Ok(Grad2d { queries, ..g })
    }
}
