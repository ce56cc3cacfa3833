//! The host code of `kernels/sample2d_backward.wgsl`: the 2D backward pass on the GPU.
//! Queries and upstream gradients are uploaded once, the pass is recorded in chunks that fit
//! the binding limits (every chunk adds into the one accumulator), and the accumulator's words
//! and the coordinate gradients are read back; the host turns the words into f32 as the CPU
//! backend turns its i64 sums (the same integers: the same bits).

use super::dispatch::{Bind, Pass};
use super::{Gpu, GpuTexture2d};
use crate::backend::Backward2dCall;
use crate::cpu::common::{apply_matrix, flush_subnormal, is_nonfinite};
use crate::kernels::sample2d_backward::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Grad2d};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use wgpu::util::DeviceExt;

impl crate::Gradients for Gpu {
    fn backward_2d_core(&self, c: Backward2dCall<'_, GpuTexture2d>) -> Result<Grad2d, Error> {
        let (queries, grads) = c.queries;
        let d = &c.desc;
        let ch = d.lookup.key.format.channels();
        let n = queries.len();
        let slots = d.slots();
        let coords = d.key.coords;
        if n == 0 {
            let dq = Vec::new();
            return Ok(Grad2d::from_parts(&[], slots, ch, d.uniforms.shift, dq));
        }
        let acc_bytes = 8 * slots as u64;
        let limit = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        if acc_bytes > limit {
            let side = ((limit / (8 * ch as u64)) as f64).sqrt() as u32;
            return Err(Error::TooLarge {
                width: c.tex.width(),
                height: c.tex.height(),
                depth: 1,
                max: side,
                limit: "this GPU's storage binding for the backward pass's accumulator \
                        (8 bytes a texel channel; the CPU backend has no such limit)",
            });
        }
        use wgpu::BufferUsages as U;
        let init = |label: &str, contents: &[u8]| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage: U::STORAGE,
                })
        };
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
        let qb = init("texsample backward queries", bytemuck::cast_slice(queries));
        let gb = init("texsample backward gradients", bytemuck::cast_slice(grads));
        // Without coordinate gradients the result binding is a small buffer bound whole (stride
        // 0): the kernel never writes it.
        let (dq_bytes, dq_stride) = if coords {
            (RESULT_STRIDE * n as u64, RESULT_STRIDE)
        } else {
            (256, 0)
        };
        let dqb = self.buffer("texsample backward dq", dq_bytes, U::STORAGE | U::COPY_SRC);
        let acc = self.buffer(
            "texsample backward acc",
            acc_bytes,
            U::STORAGE | U::COPY_SRC,
        );
        let pipeline = self.pipeline(d.key)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&d.uniforms));
        let binds = [
            Bind::Uniforms(&ub),
            Bind::Texture(&c.tex.view),
            Bind::PerQuery(4, &gb, 4 * ch as u64),
            Bind::Whole(5, &acc, acc_bytes),
        ];
        let mut enc = self.device.create_command_encoder(&Default::default());
        self.record_bulk(
            Pass::new(&mut enc),
            &pipeline,
            &binds,
            (&qb, QUERY_STRIDE),
            (&dqb, dq_stride),
            n as u64,
        )?;
        let acc_rb = self.buffer(
            "texsample backward acc readback",
            acc_bytes,
            U::MAP_READ | U::COPY_DST,
        );
        enc.copy_buffer_to_buffer(&acc, 0, &acc_rb, 0, acc_bytes);
        let dq_rb = coords.then(|| {
            let b = self.buffer(
                "texsample backward dq readback",
                dq_bytes,
                U::MAP_READ | U::COPY_DST,
            );
            enc.copy_buffer_to_buffer(&dqb, 0, &b, 0, dq_bytes);
            b
        });
        self.queue.submit([enc.finish()]);
        let sums = self.read_range_with(&acc_rb, acc_bytes, |b| {
            let w: &[u32] = bytemuck::cast_slice(b);
            w.chunks_exact(2)
                .map(|p| (((p[1] as u64) << 32) | p[0] as u64) as i64)
                .collect::<Vec<i64>>()
        })?;
        let dq = match dq_rb {
            Some(b) => self.read_range_with(&b, dq_bytes, |b| {
                bytemuck::cast_slice::<u8, Vec2>(b).to_vec()
            })?,
            None => Vec::new(),
        };
        Ok(Grad2d::from_parts(
            std::slice::from_ref(&sums),
            slots,
            ch,
            d.uniforms.shift,
            dq,
        ))
    }
}
