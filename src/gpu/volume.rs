//! The wgpu side of 1D and 3D lookups, carving and procedural textures: uploads, pipelines
//! (one per kernel, format and set of override constants, cached by key) and the chunked
//! one-shot dispatch they share (`bulk`, which the cube lookup in `mod.rs` uses too).

use super::{kernels, Gpu, GpuTexture2d};
use crate::cpu::volume::Params3;
use crate::{Error, Format, Procedural, Sampler, Sampler3d, Texture1d, Texture3d};
use glam::{Vec3, Vec4};
use wgpu::util::DeviceExt;

/// The kept buffers of the one-shot bulk calls.
pub(crate) struct BulkBuffers {
    input: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
}

/// A 1D texture uploaded to a [`Gpu`] (a `width x 1` 2D texture).
#[derive(Debug)]
pub struct GpuTexture1d(pub(crate) GpuTexture2d);

impl GpuTexture1d {
    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.0.width()
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.0.format()
    }
}

/// A 3D texture uploaded to a [`Gpu`].
#[derive(Debug)]
pub struct GpuTexture3d {
    #[allow(dead_code)]
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: [u32; 3],
    format: Format,
    context: u64,
}

impl GpuTexture3d {
    /// Width, height and depth in texels.
    pub fn size(&self) -> [u32; 3] {
        self.size
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.format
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
    /// The pipeline of `key`, compiled from `source()` with `constants` on first use.
    fn keyed_pipeline(
        &self,
        key: String,
        source: impl FnOnce() -> String,
        constants: &[(&str, f64)],
    ) -> Result<wgpu::ComputePipeline, Error> {
        if let Some(p) = self.keyed_pipelines.lock().unwrap().get(&key) {
            return Ok(p.clone());
        }
        let module = self.compile_module(&key, source())?;
        let p = self.compile_pipeline(&key, &module, constants)?;
        self.keyed_pipelines.lock().unwrap().insert(key, p.clone());
        Ok(p)
    }

    /// Elements per dispatch of a bulk kernel: each binding within the binding limit, the
    /// dispatch within the workgroup limit, and a multiple of 64 so that chunk offsets stay
    /// 256-byte aligned for any stride of 4 bytes or more.
    fn bulk_chunk(&self, stride: u64) -> u64 {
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

    /// Uploads a 1D texture (as a `width x 1` 2D texture: its width may reach
    /// [`Gpu::max_texture_size`]).
    pub fn upload_1d(&self, tex: &Texture1d) -> Result<GpuTexture1d, Error> {
        self.upload_2d(tex.as_2d()).map(GpuTexture1d)
    }

    /// Samples a 1D texture at every coordinate into `out` (see [`crate::volume`]).
    pub fn sample_1d_into(
        &self,
        tex: &GpuTexture1d,
        s: &Sampler,
        us: &[f32],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(us.len(), out.len())?;
        let (pipeline, u) = self.prepare_1d(tex, s)?;
        let ch = tex.0.format.channels();
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            Some(&tex.0.view),
            us,
            4 * ch,
            &mut vec4s_into(ch, out),
        )
    }

    /// The pipeline and uniforms of a 1D lookup, checked.
    fn prepare_1d(
        &self,
        tex: &GpuTexture1d,
        s: &Sampler,
    ) -> Result<(wgpu::ComputePipeline, kernels::Sample1dUniforms), Error> {
        crate::cpu::volume::check_1d(s)?;
        let t = &tex.0;
        if t.context != self.context {
            return Err(Error::WrongDevice);
        }
        let (f, w, b) = (s.filter as u32, s.wrap_u as u32, s.weight_bits);
        let key = format!("sample1d/{}/f{f}/w{w}/b{b}", t.format.name());
        let c = [
            ("FILTER", f as f64),
            ("WRAP_U", w as f64),
            ("WEIGHT_BITS", b as f64),
        ];
        let pipeline = self.keyed_pipeline(key, || kernels::sample1d_source(t.format), &c)?;
        let u = kernels::Sample1dUniforms {
            size: [t.width as i32, 1, 1, 0],
            border: s.border.to_array(),
        };
        Ok((pipeline, u))
    }

    /// Records a 1D lookup of `count` coordinates on caller-owned buffers: `coords` holds one
    /// `f32` per query from byte 0 (a transfer function's input computed by an earlier kernel,
    /// say), `results` receives `channels` f32 per query (4, or 1 for one-channel formats); both
    /// need `STORAGE` usage. Nothing is submitted.
    pub fn record_sample_1d(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture1d,
        s: &Sampler,
        coords: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let (pipeline, u) = self.prepare_1d(tex, s)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        let out_stride = 4 * tex.0.format.channels() as u64;
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            Some(&tex.0.view),
            (coords, 4),
            (results, out_stride),
            count,
            None,
        )
    }

    /// Uploads a 3D texture. Fails with [`Error::TooLarge`] when a side exceeds the device's
    /// `max_texture_dimension_3d` (2048 on most).
    pub fn upload_3d(&self, tex: &Texture3d) -> Result<GpuTexture3d, Error> {
        let (w, h, d) = (tex.width(), tex.height(), tex.depth());
        let max = self
            .limits
            .max_texture_dimension_3d
            .min(crate::MAX_TEXTURE_SIZE);
        if w > max || h > max || d > max {
            return Err(Error::TooLarge {
                width: w,
                height: h,
                depth: d,
                max,
                limit: "this GPU (max_texture_dimension_3d)",
            });
        }
        let format = tex.format();
        let size = [w, h, d];
        let texture =
            self.create_texture(size, wgpu::TextureDimension::D3, format, tex.as_bytes())?;
        self.take_errors()?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(GpuTexture3d {
            texture,
            view,
            size: [w, h, d],
            format,
            context: self.context,
        })
    }

    /// The pipeline and uniforms of a 3D lookup (carving with `carve`), checked.
    fn prepare_3d(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        carve: Option<(Vec3, Vec3)>,
    ) -> Result<(wgpu::ComputePipeline, kernels::Sample3dUniforms), Error> {
        s.validate()?;
        if tex.context != self.context {
            return Err(Error::WrongDevice);
        }
        let p = Params3::new(tex.size, s, carve);
        let c = kernels::Sample3dUniforms::constants(&p);
        let key = format!("sample3d/{}/{c:?}", tex.format.name());
        let pipeline = self.keyed_pipeline(key, || kernels::sample3d_source(tex.format), &c)?;
        Ok((pipeline, kernels::Sample3dUniforms::new(&p)))
    }

    fn run_3d(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        carve: Option<(Vec3, Vec3)>,
        qs: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(qs.len(), out.len())?;
        let (pipeline, u) = self.prepare_3d(tex, s, carve)?;
        let ch = tex.format.channels();
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            Some(&tex.view),
            qs,
            4 * ch,
            &mut vec4s_into(ch, out),
        )
    }

    /// Records a 3D lookup (or, with `bounds`, carving) of `count` queries on caller-owned
    /// buffers: `queries` holds `vec4<f32>` per query (x, y, z, ignored w) from byte 0,
    /// `results` receives `channels` f32 per query (4, or 1 for r32float); both need `STORAGE`
    /// usage. Nothing is submitted: a kernel that computes the queries (hit points, say) can
    /// run before it in the same submission, without a trip through host memory.
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_3d(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: Option<crate::Bounds>,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        self.record_sample_3d_timed(encoder, tex, s, bounds, queries, results, count, None)
    }

    /// [`Gpu::record_sample_3d`] with GPU timestamps around the pass (for the benchmark).
    #[doc(hidden)]
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_3d_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: Option<crate::Bounds>,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        let carve = bounds.map(|b| b.carve_map()).transpose()?;
        let (pipeline, u) = self.prepare_3d(tex, s, carve)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        let out_stride = 4 * tex.format.channels() as u64;
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            Some(&tex.view),
            (queries, 16),
            (results, out_stride),
            count,
            timestamps,
        )
    }

    /// Samples a 3D texture at every query into `out` (see [`crate::volume`]).
    pub fn sample_3d_into(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        qs: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.run_3d(tex, s, None, qs, out)
    }

    /// Volumetric carving into `out`: model-space positions mapped into the block by `bounds`, then
    /// sampled (see [`crate::volume`]).
    pub fn carve_into(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: crate::Bounds,
        positions: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let map = bounds.carve_map()?;
        self.run_3d(tex, s, Some(map), positions, out)
    }

    /// The pipeline and uniforms of a procedural texture, checked.
    fn prepare_procedural(
        &self,
        proc: &Procedural,
    ) -> Result<(wgpu::ComputePipeline, kernels::ProceduralUniforms), Error> {
        proc.validate()?;
        let p = crate::cpu::procedural::Params::new(proc);
        let c = [("KIND", p.kind as f64), ("AXIS", p.axis as f64)];
        let key = format!("procedural/{}/{}", p.kind, p.axis);
        let pipeline = self.keyed_pipeline(key, kernels::procedural_source, &c)?;
        let u = kernels::ProceduralUniforms {
            dir: p.dir.extend(0.0).to_array(),
            bright: p.bright.to_array(),
            dark: p.dark.to_array(),
            freq: p.freq,
            seed: p.seed,
            pad0: 0,
            pad1: 0,
        };
        Ok((pipeline, u))
    }

    /// Evaluates a procedural texture at every point into `out` (see [`crate::procedural`]).
    pub fn procedural_into(
        &self,
        proc: &Procedural,
        points: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(points.len(), out.len())?;
        let (pipeline, u) = self.prepare_procedural(proc)?;
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            None,
            points,
            16,
            &mut vec4s_into(4, out),
        )
    }

    /// Records a procedural texture at `count` points on caller-owned buffers: `points` holds
    /// `vec4<f32>` per point (w ignored), `results` receives `vec4<f32>` per point; both need
    /// `STORAGE` usage. Nothing is submitted.
    pub fn record_procedural(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        proc: &Procedural,
        points: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        self.record_procedural_timed(encoder, proc, points, results, count, None)
    }

    /// [`Gpu::record_procedural`] with GPU timestamps around the pass (for the benchmark).
    #[doc(hidden)]
    pub fn record_procedural_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        proc: &Procedural,
        points: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        let (pipeline, u) = self.prepare_procedural(proc)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            None,
            (points, 16),
            (results, 16),
            count,
            timestamps,
        )
    }
}
