//! The one chunked dispatch every kernel records, and the one-shot path on top of it.
//!
//! - [`Gpu::record_bulk`]: one compute pass over `count` queries on the caller's buffers, one
//!   range-bound dispatch per chunk that fits the device's binding and workgroup limits; GPU
//!   timestamps are an option of the [`Pass`] it records into. Every `record_*` call is this.
//! - [`Gpu::bulk`]: the one-shot form behind every `&[query] -> &mut [result]` call. Queries are
//!   written straight into the staging memory of kept buffers (no full-size copy), and two sets
//!   of buffers alternate, so that one chunk's download overlaps the next chunk's upload and
//!   compute; results are handed to the caller as they are mapped.

use super::transfer::{check_storage, range};
use super::Gpu;
use crate::kernels::{KernelKey, WORKGROUP_SIZE};
use crate::Error;
use glam::{Vec2, Vec3, Vec4};
use std::sync::mpsc;

/// Where a `record_*` call records: the caller's encoder and, optionally, GPU timestamps written
/// at the start and end of its compute pass (needs `Features::TIMESTAMP_QUERY`). A plain
/// `&mut wgpu::CommandEncoder` converts into one.
pub struct Pass<'a> {
    encoder: &'a mut wgpu::CommandEncoder,
    timestamps: Option<wgpu::ComputePassTimestampWrites<'a>>,
}

impl<'a> Pass<'a> {
    /// Records into `encoder`, without timestamps.
    pub fn new(encoder: &'a mut wgpu::CommandEncoder) -> Self {
        Pass {
            encoder,
            timestamps: None,
        }
    }

    /// Also writes GPU timestamps around the compute pass (`None`: no timestamps).
    pub fn with_timestamps(mut self, t: Option<wgpu::ComputePassTimestampWrites<'a>>) -> Self {
        self.timestamps = t;
        self
    }
}

impl<'a> From<&'a mut wgpu::CommandEncoder> for Pass<'a> {
    fn from(encoder: &'a mut wgpu::CommandEncoder) -> Self {
        Pass::new(encoder)
    }
}

/// One binding of a bulk kernel besides its input (2) and results (3).
#[derive(Clone, Copy)]
pub(crate) enum Bind<'a> {
    /// Binding 0: the uniforms.
    Uniforms(&'a wgpu::Buffer),
    /// Binding 1: the texture.
    Texture(&'a wgpu::TextureView),
    /// A buffer bound whole (`bytes` of it) in every chunk: the barycentric vertices.
    Whole(u32, &'a wgpu::Buffer, u64),
    /// A buffer of `stride` bytes a query, bound at the chunk's range (the barycentric uv).
    PerQuery(u32, &'a wgpu::Buffer, u64),
    /// A scratch buffer of `stride` bytes a query, bound from byte 0 in every chunk.
    Scratch(u32, &'a wgpu::Buffer, u64),
}

impl Bind<'_> {
    fn stride(&self) -> u64 {
        match self {
            Bind::PerQuery(_, _, s) | Bind::Scratch(_, _, s) => *s,
            _ => 0,
        }
    }
}

/// The input of a one-shot call, as the kernel's input array holds it.
pub(crate) trait BulkSource: Sync {
    /// Bytes per element in the kernel's input array.
    const STRIDE: usize;
    /// Elements.
    fn count(&self) -> usize;
    /// Writes elements `first..first + dst.len() / STRIDE` into `dst`.
    fn write(&self, first: usize, dst: &mut [u8]);
}

/// Coordinates, `f32` each.
impl BulkSource for [f32] {
    const STRIDE: usize = 4;
    fn count(&self) -> usize {
        self.len()
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        let n = dst.len() / 4;
        dst.copy_from_slice(bytemuck::cast_slice(&self[first..first + n]));
    }
}

/// 2D queries, `vec2<f32>` each.
impl BulkSource for [Vec2] {
    const STRIDE: usize = 8;
    fn count(&self) -> usize {
        self.len()
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        let n = dst.len() / 8;
        dst.copy_from_slice(bytemuck::cast_slice(&self[first..first + n]));
    }
}

/// Points and directions, `vec4<f32>` each (w = 0).
impl BulkSource for [Vec3] {
    const STRIDE: usize = 16;
    fn count(&self) -> usize {
        self.len()
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        for (d, v) in dst.chunks_exact_mut(16).zip(&self[first..]) {
            d.copy_from_slice(bytemuck::bytes_of(&[v.x, v.y, v.z, 0.0f32]));
        }
    }
}

/// Directions with a level of detail in w, `vec4<f32>` each.
impl BulkSource for [Vec4] {
    const STRIDE: usize = 16;
    fn count(&self) -> usize {
        self.len()
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        let n = dst.len() / 16;
        dst.copy_from_slice(bytemuck::cast_slice(&self[first..first + n]));
    }
}

/// Pairs of vectors (a normal and a view direction), two `vec4<f32>` each, interleaved.
pub(crate) struct Pairs<'a>(pub &'a [Vec3], pub &'a [Vec3]);

impl BulkSource for Pairs<'_> {
    const STRIDE: usize = 32;
    fn count(&self) -> usize {
        self.0.len()
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        let pairs = self.0[first..].iter().zip(&self.1[first..]);
        for (d, (a, b)) in dst.chunks_exact_mut(32).zip(pairs) {
            d.copy_from_slice(bytemuck::bytes_of(&[
                a.x, a.y, a.z, 0.0f32, b.x, b.y, b.z, 0.0,
            ]));
        }
    }
}

/// The `take` of a one-shot call whose results are `channels` f32 per element: into `out` as
/// `Vec4`s (one-channel: `(r, 0, 0, 1)`).
pub(crate) fn vec4s_into(channels: usize, out: &mut [Vec4]) -> impl FnMut(usize, &[u8]) + '_ {
    move |first, bytes| {
        let f: &[f32] = bytemuck::cast_slice(bytes);
        let n = f.len() / channels;
        let out = &mut out[first..first + n];
        if channels == 4 {
            out.copy_from_slice(bytemuck::cast_slice(f));
        } else {
            for (o, &r) in out.iter_mut().zip(f) {
                *o = Vec4::new(r, 0.0, 0.0, 1.0);
            }
        }
    }
}

/// The `take` of a one-shot call whose results are `channels` f32 per element, copied as they
/// are into `out` (`channels` floats an element).
pub(crate) fn f32s_into(channels: usize, out: &mut [f32]) -> impl FnMut(usize, &[u8]) + '_ {
    move |first, bytes| {
        let f: &[f32] = bytemuck::cast_slice(bytes);
        out[first * channels..first * channels + f.len()].copy_from_slice(f);
    }
}

/// One set of kept buffers of the one-shot path.
struct Slot {
    input: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
}

/// The two sets of kept buffers the one-shot calls alternate between.
#[derive(Default)]
pub(crate) struct Slots(Vec<Slot>);

/// A chunk submitted and not yet read: (slot, first element, elements, submission, map).
type Pending = (
    usize,
    usize,
    usize,
    wgpu::SubmissionIndex,
    mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
);

impl Gpu {
    /// Elements per dispatch of a bulk kernel whose widest per-element binding is `stride`
    /// bytes: each binding within the binding limit, the dispatch within the workgroup limit,
    /// and a multiple of 64 so that chunk offsets stay 256-byte aligned for any stride of 4 bytes
    /// or more.
    pub(crate) fn bulk_chunk(&self, stride: u64) -> u64 {
        let by_binding = self.max_binding_bytes / stride.max(1);
        let by_dispatch = self.max_workgroups as u64 * WORKGROUP_SIZE as u64;
        (by_binding.min(by_dispatch) / 64 * 64).max(64)
    }

    /// Queries per dispatch of a 2D lookup with results of `channels` floats.
    pub fn chunk_queries(&self, channels: usize) -> u64 {
        self.bulk_chunk((4 * channels as u64).max(crate::kernels::sample2d::QUERY_STRIDE))
    }

    /// Records `pipeline` over `count` elements into one compute pass of `pass`: `binds`, then
    /// binding 2 = a range of `input` (`in_stride` bytes an element) and binding 3 = the same
    /// range of `output` (`out_stride` bytes), one dispatch per chunk. Checks the caller's
    /// buffers (typed errors naming the buffer and the bytes).
    pub(crate) fn record_bulk(
        &self,
        pass: Pass<'_>,
        pipeline: &wgpu::ComputePipeline,
        binds: &[Bind<'_>],
        (input, in_stride): (&wgpu::Buffer, u64),
        (output, out_stride): (&wgpu::Buffer, u64),
        count: u64,
    ) -> Result<(), Error> {
        check_storage(input, "query", in_stride, count)?;
        check_storage(output, "result", out_stride, count)?;
        if count == 0 {
            return Ok(());
        }
        let widest = binds
            .iter()
            .map(Bind::stride)
            .fold(in_stride.max(out_stride), u64::max);
        let chunk = self.bulk_chunk(widest);
        let layout = pipeline.get_bind_group_layout(0);
        let mut groups = Vec::new();
        let mut start = 0u64;
        while start < count {
            let n = chunk.min(count - start);
            let mut entries: Vec<wgpu::BindGroupEntry> = binds
                .iter()
                .map(|b| match *b {
                    Bind::Uniforms(u) => wgpu::BindGroupEntry {
                        binding: 0,
                        resource: u.as_entire_binding(),
                    },
                    Bind::Texture(v) => wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(v),
                    },
                    Bind::Whole(k, b, bytes) => wgpu::BindGroupEntry {
                        binding: k,
                        resource: range(b, 0, bytes),
                    },
                    Bind::PerQuery(k, b, s) => wgpu::BindGroupEntry {
                        binding: k,
                        resource: range(b, start * s, n * s),
                    },
                    Bind::Scratch(k, b, s) => wgpu::BindGroupEntry {
                        binding: k,
                        resource: range(b, 0, n * s),
                    },
                })
                .collect();
            entries.push(wgpu::BindGroupEntry {
                binding: 2,
                resource: range(input, start * in_stride, n * in_stride),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 3,
                resource: range(output, start * out_stride, n * out_stride),
            });
            let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("texsample chunk"),
                layout: &layout,
                entries: &entries,
            });
            groups.push((bg, n));
            start += n;
        }
        let mut cpass = pass
            .encoder
            .begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("texsample"),
                timestamp_writes: pass.timestamps,
            });
        cpass.set_pipeline(pipeline);
        for (bg, n) in &groups {
            cpass.set_bind_group(0, bg, &[]);
            cpass.dispatch_workgroups(n.div_ceil(WORKGROUP_SIZE as u64) as u32, 1, 1);
        }
        drop(cpass);
        self.take_errors()
    }

    /// The one-shot form of a bulk kernel: for each chunk of `input` that fits one binding,
    /// writes it into the staging memory of a kept input buffer (through a small local buffer:
    /// no full-size copy), records [`Gpu::record_bulk`] with `binds`, and hands the mapped
    /// results (`out_stride` bytes an element) to `take(first element, bytes)`. Two sets of
    /// buffers alternate: chunk k + 1 is uploaded and computed while chunk k is read back. The
    /// buffers are kept for the next call (grown when a call needs more).
    pub(crate) fn bulk<S: BulkSource + ?Sized>(
        &self,
        pipeline: &wgpu::ComputePipeline,
        binds: &[Bind<'_>],
        input: &S,
        out_stride: usize,
        take: &mut dyn FnMut(usize, &[u8]),
    ) -> Result<(), Error> {
        let n = input.count();
        if n == 0 {
            return Ok(());
        }
        let (is, os) = (S::STRIDE as u64, out_stride as u64);
        let widest = binds.iter().map(Bind::stride).fold(is.max(os), u64::max);
        let chunk = (self.bulk_chunk(widest) as usize).min(n);
        let mut slots = self.slots.lock().unwrap();
        self.grow_slots(&mut slots, chunk as u64 * is, chunk as u64 * os);
        let result = self.run_chunks(&slots, pipeline, binds, input, out_stride, chunk, take);
        if result.is_err() {
            // A failed chunk may leave a buffer mapped or in use: start afresh next call.
            slots.0.clear();
        }
        result
    }

    /// The one-shot core of a kernel described by `key` and `uniforms`, reading `view` (when
    /// it has a texture): [`Gpu::bulk`] with bindings 0 and 1.
    pub(crate) fn bulk_described<S: BulkSource + ?Sized>(
        &self,
        key: impl Into<KernelKey>,
        uniforms: &[u8],
        view: Option<&wgpu::TextureView>,
        input: &S,
        out_stride: usize,
        take: &mut dyn FnMut(usize, &[u8]),
    ) -> Result<(), Error> {
        let pipeline = self.pipeline(key)?;
        let ub = self.uniform_buffer(uniforms);
        let mut binds = vec![Bind::Uniforms(&ub)];
        binds.extend(view.map(Bind::Texture));
        self.bulk(&pipeline, &binds, input, out_stride, take)
    }

    /// The `record_*` form of a kernel described by `key` and `uniforms`, reading `view` (when
    /// it has a texture): [`Gpu::record_bulk`] with bindings 0 and 1.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record_described(
        &self,
        pass: Pass<'_>,
        key: impl Into<KernelKey>,
        uniforms: &[u8],
        view: Option<&wgpu::TextureView>,
        input: (&wgpu::Buffer, u64),
        output: (&wgpu::Buffer, u64),
        count: u64,
    ) -> Result<(), Error> {
        let pipeline = self.pipeline(key)?;
        let ub = self.uniform_buffer(uniforms);
        let mut binds = vec![Bind::Uniforms(&ub)];
        binds.extend(view.map(Bind::Texture));
        self.record_bulk(pass, &pipeline, &binds, input, output, count)
    }

    fn grow_slots(&self, slots: &mut Slots, need_in: u64, need_out: u64) {
        let fits = |s: &Slot| s.input.size() >= need_in && s.results.size() >= need_out;
        if slots.0.len() == 2 && slots.0.iter().all(fits) {
            return;
        }
        let old = |f: fn(&Slot) -> u64| slots.0.first().map_or(0, f);
        let i = old(|s| s.input.size()).max(need_in);
        let o = old(|s| s.results.size()).max(need_out);
        use wgpu::BufferUsages as U;
        slots.0 = (0..2)
            .map(|_| Slot {
                input: self.buffer("texsample input", i, U::STORAGE | U::COPY_DST),
                results: self.buffer("texsample results", o, U::STORAGE | U::COPY_SRC),
                readback: self.buffer("texsample readback", o, U::MAP_READ | U::COPY_DST),
            })
            .collect();
    }

    #[allow(clippy::too_many_arguments)]
    fn run_chunks<S: BulkSource + ?Sized>(
        &self,
        slots: &Slots,
        pipeline: &wgpu::ComputePipeline,
        binds: &[Bind<'_>],
        input: &S,
        out_stride: usize,
        chunk: usize,
        take: &mut dyn FnMut(usize, &[u8]),
    ) -> Result<(), Error> {
        let in_stride = S::STRIDE;
        let n = input.count();
        // Elements padded per piece of the staging write.
        const PIECE: usize = 4096;
        let mut local = vec![0u8; PIECE.min(chunk) * in_stride];
        let mut pending: Option<Pending> = None;
        let (mut start, mut k) = (0, 0);
        while start < n {
            let m = chunk.min(n - start);
            let slot = &slots.0[k % 2];
            {
                let size = wgpu::BufferSize::new((m * in_stride) as u64).expect("m > 0");
                let mut staging = self
                    .queue
                    .write_buffer_with(&slot.input, 0, size)
                    .ok_or_else(|| {
                        Error::Gpu(crate::error::GpuError::new("staging the query upload"))
                    })?;
                let mut j = 0;
                while j < m {
                    let p = PIECE.min(m - j);
                    let bytes = &mut local[..p * in_stride];
                    input.write(start + j, bytes);
                    staging
                        .slice(j * in_stride..(j + p) * in_stride)
                        .copy_from_slice(bytes);
                    j += p;
                }
            }
            let bytes = (m * out_stride) as u64;
            let mut enc = self.device.create_command_encoder(&Default::default());
            let io = (
                (&slot.input, in_stride as u64),
                (&slot.results, out_stride as u64),
            );
            self.record_bulk(Pass::new(&mut enc), pipeline, binds, io.0, io.1, m as u64)?;
            enc.copy_buffer_to_buffer(&slot.results, 0, &slot.readback, 0, bytes);
            let idx = self.queue.submit([enc.finish()]);
            let (tx, rx) = mpsc::channel();
            slot.readback
                .slice(..bytes)
                .map_async(wgpu::MapMode::Read, move |r| {
                    let _ = tx.send(r);
                });
            if let Some(p) = pending.take() {
                self.finish_chunk(slots, p, out_stride, take)?;
            }
            pending = Some((k % 2, start, m, idx, rx));
            start += m;
            k += 1;
        }
        if let Some(p) = pending.take() {
            self.finish_chunk(slots, p, out_stride, take)?;
        }
        self.take_errors()
    }

    fn finish_chunk(
        &self,
        slots: &Slots,
        (s, first, m, idx, rx): Pending,
        out_stride: usize,
        take: &mut dyn FnMut(usize, &[u8]),
    ) -> Result<(), Error> {
        self.wait_mapped(Some(idx), rx)?;
        let rb = &slots.0[s].readback;
        {
            let view = rb
                .slice(..(m * out_stride) as u64)
                .get_mapped_range()
                .map_err(|e| Error::Gpu(crate::error::GpuError::wgpu("mapping results", e)))?;
            take(first, &view);
        }
        rb.unmap();
        Ok(())
    }
}
