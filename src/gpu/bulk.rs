//! The chunked one-shot dispatch every bulk kernel shares: a source of queries written straight
//! into the staging memory of kept buffers, range-bound chunks within the device's binding and
//! dispatch limits, results handed back as they are mapped. Used by the 1D, 3D, procedural,
//! cube, cube-face and sphere-map calls; `record_bulk` (one pass, one range-bound dispatch per
//! chunk) is also the body of every `record_*` form and of the 2D lookup's double-buffered
//! one-shot loop.

use super::{kernels, Gpu};
use crate::Error;
use glam::{Vec3, Vec4};
use wgpu::util::DeviceExt;

/// The kept buffers of the one-shot bulk calls.
pub(crate) struct BulkBuffers {
    input: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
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
pub(super) fn vec4s_into(channels: usize, out: &mut [Vec4]) -> impl FnMut(usize, &[u8]) + '_ {
    move |first, bytes| {
        let n = bytes.len() / (4 * channels);
        to_vec4s(
            bytemuck::cast_slice(bytes),
            channels,
            &mut out[first..first + n],
        )
    }
}

/// Results of `channels` floats into RGBA (one channel: `(r, 0, 0, 1)`).
fn to_vec4s(words: &[u32], channels: usize, out: &mut [Vec4]) {
    let f: &[f32] = bytemuck::cast_slice(words);
    if channels == 4 {
        for (o, c) in out.iter_mut().zip(f.chunks_exact(4)) {
            *o = Vec4::from_slice(c);
        }
    } else {
        for (o, &r) in out.iter_mut().zip(f) {
            *o = Vec4::new(r, 0.0, 0.0, 1.0);
        }
    }
}

impl Gpu {
    /// Elements per dispatch of a bulk kernel: each binding within the binding limit, the
    /// dispatch within the workgroup limit, and a multiple of 64 so that chunk offsets stay
    /// 256-byte aligned for any stride of 4 bytes or more.
    pub(super) fn bulk_chunk(&self, stride: u64) -> u64 {
        let by_binding = self.max_binding_bytes / stride;
        let by_dispatch = self.max_workgroups as u64 * kernels::WORKGROUP_SIZE as u64;
        (by_binding.min(by_dispatch) / 64 * 64).max(64)
    }

    /// Records `pipeline` over `count` elements of caller buffers into one compute pass:
    /// bindings 0 = `uniforms` (if any), 1 = `view` (if any), 2 = a range of `input` (`in_stride` bytes
    /// an element), 3 = the same range of `output` (`out_stride` bytes), one dispatch per chunk.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record_bulk(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        uniforms: Option<&wgpu::Buffer>,
        view: Option<&wgpu::TextureView>,
        (input, in_stride): (&wgpu::Buffer, u64),
        (output, out_stride): (&wgpu::Buffer, u64),
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        for (b, need, what) in [
            (input, count * in_stride, "query"),
            (output, count * out_stride, "result"),
        ] {
            if b.size() < need || !b.usage().contains(wgpu::BufferUsages::STORAGE) {
                return Err(Error::Gpu(format!(
                    "the {what} buffer needs STORAGE usage and {need} bytes for {count} queries (has {})",
                    b.size()
                )));
            }
        }
        if count == 0 {
            return Ok(());
        }
        let chunk = self.bulk_chunk(in_stride.max(out_stride));
        let layout = pipeline.get_bind_group_layout(0);
        let mut groups = Vec::new();
        let mut start = 0u64;
        while start < count {
            let n = chunk.min(count - start);
            let mut entries = Vec::with_capacity(4);
            if let Some(u) = uniforms {
                entries.push(wgpu::BindGroupEntry {
                    binding: 0,
                    resource: u.as_entire_binding(),
                });
            }
            if let Some(v) = view {
                entries.push(wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(v),
                });
            }
            entries.push(wgpu::BindGroupEntry {
                binding: 2,
                resource: super::range(input, start * in_stride, n * in_stride),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 3,
                resource: super::range(output, start * out_stride, n * out_stride),
            });
            let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("bulk chunk"),
                layout: &layout,
                entries: &entries,
            });
            groups.push((bg, n));
            start += n;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("bulk"),
            timestamp_writes: timestamps,
        });
        pass.set_pipeline(pipeline);
        for (bg, n) in &groups {
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(n.div_ceil(kernels::WORKGROUP_SIZE as u64) as u32, 1, 1);
        }
        drop(pass);
        self.take_errors()
    }

    /// The one-shot form: for each piece of `input` that fits one binding, writes it straight
    /// into the staging memory of a kept input buffer (laid out as the kernel reads it, through a
    /// small local buffer: no full-size copy of the input), records [`Gpu::record_bulk`], and
    /// hands the mapped results (`out_stride` bytes an element) to `take(first element, bytes)`. The three buffers are kept for the next call (grown when a call needs more),
    /// so a stream of calls does not allocate and clear device memory every time.
    pub(crate) fn bulk<S: BulkSource + ?Sized>(
        &self,
        pipeline: &wgpu::ComputePipeline,
        uniforms: Option<&[u8]>,
        view: Option<&wgpu::TextureView>,
        input: &S,
        out_stride: usize,
        take: &mut dyn FnMut(usize, &[u8]),
    ) -> Result<(), Error> {
        let n = input.count();
        if n == 0 {
            return Ok(());
        }
        let in_stride = S::STRIDE;
        let ub = uniforms.map(|u| self.uniform_buffer(u));
        let chunk = (self.bulk_chunk(in_stride.max(out_stride) as u64) as usize).min(n);
        let mut kept = self.bulk_buffers.lock().unwrap();
        let (need_in, need_out) = ((chunk * in_stride) as u64, (chunk * out_stride) as u64);
        if kept
            .as_ref()
            .is_none_or(|k| k.input.size() < need_in || k.results.size() < need_out)
        {
            let grow = |old: Option<u64>, need: u64| old.map_or(need, |o| o.max(need));
            let (i, o) = (
                grow(kept.as_ref().map(|k| k.input.size()), need_in),
                grow(kept.as_ref().map(|k| k.results.size()), need_out),
            );
            use wgpu::BufferUsages as U;
            let mk = |label, size, usage| {
                self.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage,
                    mapped_at_creation: false,
                })
            };
            *kept = Some(BulkBuffers {
                input: mk("bulk input", i, U::STORAGE | U::COPY_DST),
                results: mk("bulk results", o, U::STORAGE | U::COPY_SRC),
                readback: mk("bulk readback", o, U::MAP_READ | U::COPY_DST),
            });
        }
        let bufs = kept.as_ref().expect("made above");
        // Elements padded per piece of the staging write.
        const PIECE: usize = 4096;
        let mut local = vec![0u8; PIECE * in_stride];
        let mut start = 0;
        while start < n {
            let m = chunk.min(n - start);
            {
                let size = wgpu::BufferSize::new((m * in_stride) as u64).expect("m > 0");
                let mut staging = self
                    .queue
                    .write_buffer_with(&bufs.input, 0, size)
                    .ok_or_else(|| Error::Gpu("cannot stage the query upload".into()))?;
                let mut k = 0;
                while k < m {
                    let p = PIECE.min(m - k);
                    let bytes = &mut local[..p * in_stride];
                    input.write(start + k, bytes);
                    staging
                        .slice(k * in_stride..(k + p) * in_stride)
                        .copy_from_slice(bytes);
                    k += p;
                }
            }
            let size = (m * out_stride) as u64;
            let mut enc = self.device.create_command_encoder(&Default::default());
            let (is, os) = (in_stride as u64, out_stride as u64);
            let io = ((&bufs.input, is), (&bufs.results, os));
            let ub = ub.as_ref();
            self.record_bulk(&mut enc, pipeline, ub, view, io.0, io.1, m as u64, None)?;
            enc.copy_buffer_to_buffer(&bufs.results, 0, &bufs.readback, 0, size);
            self.queue.submit([enc.finish()]);
            self.read_range_with(&bufs.readback, size, |bytes| take(start, bytes))?;
            start += m;
        }
        Ok(())
    }

    pub(super) fn uniform_buffer(&self, contents: &[u8]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("bulk params"),
                contents,
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }
}
