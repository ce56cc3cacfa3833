//! The host side of `kernels/backward_common.wgsl`: one backward pass on the GPU. Queries and
//! upstream gradients are uploaded once, the pass is recorded in chunks that fit the binding
//! limits (every chunk adds into the one accumulator), and the accumulator's words and the
//! coordinate gradients are read back; the host turns the words into f32 as the CPU backend
//! turns its i64 sums (the same integers: the same bits).

use super::dispatch::{Bind, Pass};
use super::Gpu;
use crate::kernels::KernelKey;
use crate::{Error, Grad};
use wgpu::util::DeviceExt;

/// One backward pass to run: its pipeline and uniforms, the texture, the queries as the kernel
/// reads them (`query_stride` bytes each), the upstream gradients, and the result layout.
pub(super) struct BackwardRun<'a> {
    pub key: KernelKey,
    pub uniforms: &'a [u8],
    pub view: &'a wgpu::TextureView,
    pub queries: &'a [u8],
    pub query_stride: u64,
    pub count: usize,
    pub grads: &'a [f32],
    pub channels: usize,
    pub slots: usize,
    pub shift: i32,
    /// Bytes of one coordinate gradient; `None`: not wanted.
    pub dq_stride: Option<u64>,
    /// The texture's size, for the error when the accumulator does not fit a binding.
    pub size: [u32; 3],
}

impl Gpu {
    /// Runs `r`; the coordinate gradients come back as `Q`s (the result stride's layout).
    pub(super) fn run_backward<Q: bytemuck::Pod>(
        &self,
        r: BackwardRun<'_>,
    ) -> Result<Grad<Q>, Error> {
        let ch = r.channels;
        if r.count == 0 {
            return Ok(Grad::from_parts(&[], r.slots, ch, r.shift, Vec::new()));
        }
        let acc_bytes = 8 * r.slots as u64;
        let limit = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        if acc_bytes > limit {
            let side = ((limit / (8 * ch as u64)) as f64).sqrt() as u32;
            return Err(Error::TooLarge {
                width: r.size[0],
                height: r.size[1],
                depth: r.size[2],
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
        let qb = init("texsample backward queries", r.queries);
        let gb = init(
            "texsample backward gradients",
            bytemuck::cast_slice(r.grads),
        );
        // Without coordinate gradients the result binding is a small buffer bound whole (stride
        // 0): the kernel never writes it.
        let (dq_bytes, dq_stride) = match r.dq_stride {
            Some(s) => (s * r.count as u64, s),
            None => (256, 0),
        };
        let dqb = self.buffer("texsample backward dq", dq_bytes, U::STORAGE | U::COPY_SRC);
        let acc = self.buffer(
            "texsample backward acc",
            acc_bytes,
            U::STORAGE | U::COPY_SRC,
        );
        let pipeline = self.pipeline(r.key)?;
        let ub = self.uniform_buffer(r.uniforms);
        let binds = [
            Bind::Uniforms(&ub),
            Bind::Texture(r.view),
            Bind::PerQuery(4, &gb, 4 * ch as u64),
            Bind::Whole(5, &acc, acc_bytes),
        ];
        let mut enc = self.device.create_command_encoder(&Default::default());
        self.record_bulk(
            Pass::new(&mut enc),
            &pipeline,
            &binds,
            (&qb, r.query_stride),
            (&dqb, dq_stride),
            r.count as u64,
        )?;
        let readback = |bytes| {
            self.buffer(
                "texsample backward readback",
                bytes,
                U::MAP_READ | U::COPY_DST,
            )
        };
        let acc_rb = readback(acc_bytes);
        enc.copy_buffer_to_buffer(&acc, 0, &acc_rb, 0, acc_bytes);
        let dq_rb = r.dq_stride.map(|_| {
            let b = readback(dq_bytes);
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
            Some(b) => {
                self.read_range_with(&b, dq_bytes, |b| bytemuck::cast_slice::<u8, Q>(b).to_vec())?
            }
            None => Vec::new(),
        };
        Ok(Grad::from_parts(
            std::slice::from_ref(&sums),
            r.slots,
            ch,
            r.shift,
            dq,
        ))
    }
}
