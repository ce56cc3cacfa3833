//! The wgpu backend: device, pipelines, texture upload and chunked dispatch.

mod bulk;
#[doc(hidden)]
pub mod kernels;
mod volume;

pub use volume::{GpuTexture1d, GpuTexture3d};

use crate::{Error, Format, Sampler, Texture2d};
use glam::Vec2;
use kernels::{Sample2dKey, Sample2dUniforms, ENTRY_POINT, WORKGROUP_SIZE};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use wgpu::util::DeviceExt;

/// Options for opening a [`Gpu`].
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Take a software adapter (lavapipe, WARP) even when a hardware one exists.
    pub force_software: bool,
    /// Cap on the bytes of one storage-buffer binding, below the device's
    /// `max_storage_buffer_binding_size`. Queries are split into chunks that fit. For tests
    /// and tuning; `None` uses the device limit.
    pub max_binding_bytes: Option<u64>,
    /// Cap on workgroups per dispatch, below the device's
    /// `max_compute_workgroups_per_dimension` (65,535 on most). For tests; `None` uses the
    /// device limit.
    pub max_workgroups: Option<u32>,
}

/// Which adapter a [`Gpu`] runs on.
#[derive(Clone, Debug)]
pub struct AdapterReport {
    /// The adapter's name, e.g. "NVIDIA H100 80GB HBM3" or "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// Vulkan, Metal, Dx12.
    pub backend: String,
    /// The driver and its version.
    pub driver: String,
    /// True for a software rasterizer on the CPU (lavapipe, WARP).
    pub software: bool,
}

impl std::fmt::Display for AdapterReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}, {})",
            self.name,
            self.backend,
            if self.software {
                "software"
            } else {
                "hardware"
            },
            self.driver
        )
    }
}

/// A 2D texture uploaded to a [`Gpu`].
#[derive(Debug)]
pub struct GpuTexture2d {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    width: u32,
    height: u32,
    format: Format,
    context: u64,
}

impl GpuTexture2d {
    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.format
    }
    /// The wgpu texture (for interop; texsample only reads it).
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }
}

/// A cube texture uploaded to a [`Gpu`].
#[derive(Debug)]
pub struct GpuTextureCube {
    #[allow(dead_code)]
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: u32,
    format: Format,
    context: u64,
}

impl GpuTextureCube {
    /// Texels per face side.
    pub fn size(&self) -> u32 {
        self.size
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.format
    }
}

/// Reusable buffers for one in-flight chunk of the convenience path.
struct Slot {
    capacity: u64, // queries
    queries: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
}

static NEXT_CONTEXT: AtomicU64 = AtomicU64::new(1);

/// A wgpu device that runs texsample's kernels.
///
/// ```
/// match texsample::Gpu::new() {
///     Ok(gpu) => eprintln!("running on {}", gpu.adapter()),
///     Err(e) => eprintln!("no GPU: {e}"), // a typed error that says what to install
/// }
/// ```
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    report: AdapterReport,
    limits: wgpu::Limits,
    max_binding_bytes: u64,
    max_workgroups: u32,
    context: u64,
    modules: Mutex<HashMap<Format, wgpu::ShaderModule>>,
    pipelines: Mutex<HashMap<Sample2dKey, wgpu::ComputePipeline>>,
    bary_pipelines: Mutex<HashMap<crate::Interpolation, wgpu::ComputePipeline>>,
    cube_pipeline: Mutex<Option<wgpu::ComputePipeline>>,
    sphere_pipelines: Mutex<HashMap<bool, wgpu::ComputePipeline>>,
    cube_sample_pipelines: Mutex<HashMap<(Format, crate::Filter, bool), wgpu::ComputePipeline>>,
    /// Pipelines of the 1D, 3D and procedural kernels, by a key naming kernel and constants.
    keyed_pipelines: Mutex<HashMap<String, wgpu::ComputePipeline>>,
    /// The one-shot bulk calls' buffers (input, results, readback), kept for the next call.
    bulk_buffers: Mutex<Option<bulk::BulkBuffers>>,
    slots: Mutex<Vec<Slot>>,
    errors: Arc<Mutex<Vec<String>>>,
}

fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

impl Gpu {
    /// Opens the best adapter: a hardware GPU when there is one, else a software one.
    pub fn new() -> Result<Self, Error> {
        Gpu::with_options(GpuOptions::default())
    }

    /// Opens an adapter with options.
    pub fn with_options(opts: GpuOptions) -> Result<Self, Error> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::PRIMARY,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY));
        adapters.retain(|a| {
            let info = a.get_info();
            !opts.force_software || info.device_type == wgpu::DeviceType::Cpu
        });
        adapters.sort_by_key(|a| rank(a.get_info().device_type));
        let adapter = adapters.into_iter().next().ok_or_else(|| {
            Error::NoAdapter(if opts.force_software {
                "no software adapter was found".into()
            } else {
                "wgpu found no Vulkan, Metal or DX12 adapter".into()
            })
        })?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("texsample"),
            // Harmless when unused; the benchmark needs them: GPU timestamps for kernel time, and
            // a filterable rgba32float for the hardware-sampler comparison.
            required_features: adapter.features()
                & (wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::FLOAT32_FILTERABLE),
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| Error::NoAdapter(format!("{} refused a device: {e}", info.name)))?;
        // Errors wgpu cannot hand back through a scope are collected and returned by the next
        // call instead of panicking.
        let errors: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock().unwrap().push(e.to_string());
        }));
        let lost = errors.clone();
        device.set_device_lost_callback(move |reason, msg| {
            lost.lock()
                .unwrap()
                .push(format!("device lost ({reason:?}): {msg}"));
        });
        let report = AdapterReport {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
            software: info.device_type == wgpu::DeviceType::Cpu,
        };
        let max_binding_bytes = opts
            .max_binding_bytes
            .unwrap_or(u64::MAX)
            .min(limits.max_storage_buffer_binding_size as u64)
            .min(limits.max_buffer_size);
        let max_workgroups = opts
            .max_workgroups
            .unwrap_or(u32::MAX)
            .min(limits.max_compute_workgroups_per_dimension)
            .max(1);
        Ok(Gpu {
            device,
            queue,
            report,
            limits,
            max_binding_bytes,
            max_workgroups,
            context: NEXT_CONTEXT.fetch_add(1, Ordering::Relaxed),
            modules: Mutex::default(),
            pipelines: Mutex::default(),
            bary_pipelines: Mutex::default(),
            cube_pipeline: Mutex::default(),
            sphere_pipelines: Mutex::default(),
            cube_sample_pipelines: Mutex::default(),
            keyed_pipelines: Mutex::default(),
            bulk_buffers: Mutex::default(),
            slots: Mutex::default(),
            errors,
        })
    }

    /// The adapter this context runs on.
    pub fn adapter(&self) -> &AdapterReport {
        &self.report
    }

    /// The wgpu device, to make buffers for [`Gpu::record_sample_2d`].
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The wgpu queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The largest texture width or height this device takes.
    pub fn max_texture_size(&self) -> u32 {
        self.limits
            .max_texture_dimension_2d
            .min(crate::MAX_TEXTURE_SIZE)
    }

    /// Queries per dispatch for results of `channels` floats: each binding fits the binding
    /// limit, the dispatch fits the workgroup limit, and chunk offsets stay 256-byte aligned.
    pub fn chunk_queries(&self, channels: usize) -> u64 {
        self.bulk_chunk((4 * channels as u64).max(8))
    }

    fn take_errors(&self) -> Result<(), Error> {
        let mut e = self.errors.lock().unwrap();
        if e.is_empty() {
            Ok(())
        } else {
            let msg = e.join("; ");
            e.clear();
            Err(Error::Gpu(msg))
        }
    }

    /// Runs `f` inside validation and out-of-memory error scopes, returning what they caught.
    fn scoped<T>(&self, f: impl FnOnce() -> T) -> Result<T, Error> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let v = pollster::block_on(val.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = o {
            return Err(Error::Gpu(format!("out of GPU memory: {e}")));
        }
        if let Some(e) = v {
            return Err(Error::Gpu(e.to_string()));
        }
        Ok(out)
    }

    /// Uploads a texture. Fails with [`Error::TooLarge`] when a side exceeds
    /// [`Gpu::max_texture_size`], and with [`Error::Gpu`] when the device is out of memory.
    pub fn upload_2d(&self, tex: &Texture2d) -> Result<GpuTexture2d, Error> {
        let (width, height) = (tex.width(), tex.height());
        let max = self.max_texture_size();
        if width > max || height > max {
            return Err(Error::TooLarge {
                width,
                height,
                depth: 1,
                max,
                limit: "this GPU (max_texture_dimension_2d)",
            });
        }
        let format = tex.format();
        let size = [width, height, 1];
        let texture =
            self.create_texture(size, wgpu::TextureDimension::D2, format, tex.as_bytes())?;
        self.take_errors()?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(GpuTexture2d {
            texture,
            view,
            width,
            height,
            format,
            context: self.context,
        })
    }

    /// Creates a texture of `size` (width, height, depth or 1) holding `format` and writes
    /// `bytes` (tightly packed, x fastest, then y, then z) into it, in pieces of at most 64 MiB
    /// each (slabs of whole slices, or bands of rows of one slice when a slice is larger), so
    /// no single staging copy is huge.
    pub(crate) fn create_texture(
        &self,
        size: [u32; 3],
        dimension: wgpu::TextureDimension,
        format: Format,
        bytes: &[u8],
    ) -> Result<wgpu::Texture, Error> {
        const PIECE: usize = 64 << 20;
        let [w, h, d] = size;
        let texture = self.scoped(|| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("texsample texture"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: d,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension,
                format: kernels::texture_format(format),
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        let row = w as usize * format.texel_bytes();
        let slice = row * h as usize;
        let write = |y: usize, z: usize, rows: usize, slices: usize| {
            let start = z * slice + y * row;
            self.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: y as u32,
                        z: z as u32,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                &bytes[start..start + (slices - 1) * slice + rows * row],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row as u32),
                    rows_per_image: Some(rows as u32),
                },
                wgpu::Extent3d {
                    width: w,
                    height: rows as u32,
                    depth_or_array_layers: slices as u32,
                },
            );
        };
        self.scoped(|| {
            let (h, d) = (h as usize, d as usize);
            let mut z = 0;
            while z < d {
                if slice <= PIECE {
                    let n = (PIECE / slice).min(d - z);
                    write(0, z, h, n);
                    z += n;
                } else {
                    let per_band = (PIECE / row).max(1);
                    let mut y = 0;
                    while y < h {
                        let rows = per_band.min(h - y);
                        write(y, z, rows, 1);
                        y += rows;
                    }
                    z += 1;
                }
            }
        })?;
        Ok(texture)
    }

    fn module(&self, format: Format) -> Result<wgpu::ShaderModule, Error> {
        let mut modules = self.modules.lock().unwrap();
        if let Some(m) = modules.get(&format) {
            return Ok(m.clone());
        }
        let m = self.compile_module("sample2d", kernels::sample2d_source(format))?;
        modules.insert(format, m.clone());
        Ok(m)
    }

    /// Compiles WGSL, returning validation errors as values.
    fn compile_module(&self, label: &str, src: String) -> Result<wgpu::ShaderModule, Error> {
        self.scoped(|| {
            self.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source: wgpu::ShaderSource::Wgsl(src.into()),
                })
        })
    }

    /// Builds a compute pipeline for `main` with the given override constants.
    fn compile_pipeline(
        &self,
        label: &str,
        module: &wgpu::ShaderModule,
        constants: &[(&str, f64)],
    ) -> Result<wgpu::ComputePipeline, Error> {
        self.scoped(|| {
            self.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: None,
                    module,
                    entry_point: Some(ENTRY_POINT),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants,
                        zero_initialize_workgroup_memory: false,
                    },
                    cache: None,
                })
        })
    }

    /// The pipeline compiled for exactly this format, filter, pair of wrap modes and matrix use.
    fn pipeline(&self, key: Sample2dKey) -> Result<wgpu::ComputePipeline, Error> {
        if let Some(p) = self.pipelines.lock().unwrap().get(&key) {
            return Ok(p.clone());
        }
        let module = self.module(key.format)?;
        let p = self.compile_pipeline("sample2d", &module, &key.constants())?;
        self.pipelines.lock().unwrap().insert(key, p.clone());
        Ok(p)
    }

    /// Records the lookup of `count` queries, read from `queries` (packed `vec2<f32>` from byte 0)
    /// into `results` (`count * channels` f32 from byte 0), on buffers the caller owns: both
    /// need `STORAGE` usage. Nothing is submitted; later kernels can read `results` in the same
    /// submission. Chunked to the device's binding and dispatch limits.
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use texsample::{Gpu, Sampler, Texture2d};
    /// let Ok(gpu) = Gpu::new() else { return Ok(()) };
    /// let tex = gpu.upload_2d(&Texture2d::from_r32f(2, 2, &[0.0, 1.0, 2.0, 3.0])?)?;
    /// let dev = gpu.device();
    /// let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    /// let q = dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 8 * 1024, usage, mapped_at_creation: false });
    /// let r = dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 4 * 1024, usage, mapped_at_creation: false });
    /// let mut enc = dev.create_command_encoder(&Default::default());
    /// gpu.record_sample_2d(&mut enc, &tex, &Sampler::default(), &q, &r, 1024)?;
    /// gpu.queue().submit([enc.finish()]);
    /// # Ok(()) }
    /// ```
    pub fn record_sample_2d(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture2d,
        sampler: &Sampler,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        self.record_sample_2d_timed(encoder, tex, sampler, queries, results, count, None)
    }

    /// [`Gpu::record_sample_2d`], with GPU timestamps written at the start and end of the
    /// compute pass (needs `Features::TIMESTAMP_QUERY`; for the benchmark).
    #[doc(hidden)]
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_2d_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture2d,
        sampler: &Sampler,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        sampler.validate()?;
        if tex.context != self.context {
            return Err(Error::WrongDevice);
        }
        let channels = tex.format.channels() as u64;
        let need_q = count * 8;
        let need_r = count * channels * 4;
        if queries.size() < need_q || results.size() < need_r {
            return Err(Error::Gpu(format!(
                "buffers too small for {count} queries: the query buffer needs {need_q} bytes \
                 (has {}), the result buffer {need_r} (has {})",
                queries.size(),
                results.size()
            )));
        }
        for (b, what) in [(queries, "query"), (results, "result")] {
            if !b.usage().contains(wgpu::BufferUsages::STORAGE) {
                return Err(Error::Gpu(format!(
                    "the {what} buffer needs BufferUsages::STORAGE"
                )));
            }
        }
        let pipeline = self.pipeline(Sample2dKey::new(tex.format, sampler))?;
        let uniforms = self.uniforms(tex, sampler);
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&uniforms),
            Some(&tex.view),
            (queries, 8),
            (results, channels * 4),
            count,
            timestamps,
        )
    }

    fn uniforms(&self, tex: &GpuTexture2d, sampler: &Sampler) -> wgpu::Buffer {
        let u = Sample2dUniforms::new(tex.width, tex.height, sampler);
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("sample2d params"),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    fn slot(&self, capacity: u64) -> Slot {
        let make = |label, size, usage| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        Slot {
            capacity,
            queries: make("queries", capacity * 8, U::STORAGE | U::COPY_DST),
            results: make("results", capacity * 16, U::STORAGE | U::COPY_SRC),
            readback: make("readback", capacity * 16, U::MAP_READ | U::COPY_DST),
        }
    }

    /// Samples `tex` at every query into `out` (`queries.len() * channels` floats). Uploads,
    /// computes and downloads chunk by chunk on two sets of reused buffers, so that one chunk's
    /// download overlaps the next chunk's upload and compute.
    pub fn sample_2d_into(
        &self,
        tex: &GpuTexture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        sampler.validate()?;
        if tex.context != self.context {
            return Err(Error::WrongDevice);
        }
        let channels = tex.format.channels();
        crate::backend::check_output(tex.format, queries.len(), out.len())?;
        if queries.is_empty() {
            return Ok(());
        }
        let pipeline = self.pipeline(Sample2dKey::new(tex.format, sampler))?;
        let uniforms = self.uniforms(tex, sampler);
        let chunk = self.chunk_queries(4);
        let n_total = queries.len() as u64;
        let want = chunk.min(n_total.next_power_of_two().max(WORKGROUP_SIZE as u64));

        let mut slots = self.slots.lock().unwrap();
        if slots.len() < 2 || slots[0].capacity < want {
            slots.clear();
            slots.push(self.slot(want));
            slots.push(self.slot(want));
        }
        let cap = slots[0].capacity;
        // (slot, first query, count, submission, map receiver)
        type Pending = (
            usize,
            usize,
            usize,
            wgpu::SubmissionIndex,
            mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
        );
        let mut pending: Option<Pending> = None;
        let finish = |p: Pending, slots: &[Slot], out: &mut [f32]| -> Result<(), Error> {
            let (s, first, n, idx, rx) = p;
            self.device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(idx),
                    timeout: None,
                })
                .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
            rx.recv()
                .map_err(|_| Error::Gpu("buffer map callback dropped".into()))?
                .map_err(|e| Error::Gpu(format!("reading results back: {e}")))?;
            let bytes = n * channels * 4;
            let rb = &slots[s].readback;
            {
                let view = rb
                    .slice(..bytes as u64)
                    .get_mapped_range()
                    .map_err(|e| Error::Gpu(format!("mapping results: {e}")))?;
                out[first * channels..(first + n) * channels]
                    .copy_from_slice(bytemuck::cast_slice(&view));
            }
            rb.unmap();
            Ok(())
        };
        let mut run = || -> Result<(), Error> {
            let mut start = 0usize;
            let mut k = 0usize;
            while start < queries.len() {
                let n = (cap as usize).min(queries.len() - start);
                let s = k % 2;
                let slot = &slots[s];
                self.queue.write_buffer(
                    &slot.queries,
                    0,
                    bytemuck::cast_slice(&queries[start..start + n]),
                );
                let mut enc = self
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("sample2d"),
                    });
                self.record_bulk(
                    &mut enc,
                    &pipeline,
                    Some(&uniforms),
                    Some(&tex.view),
                    (&slot.queries, 8),
                    (&slot.results, channels as u64 * 4),
                    n as u64,
                    None,
                )?;
                let bytes = (n * channels * 4) as u64;
                enc.copy_buffer_to_buffer(&slot.results, 0, &slot.readback, 0, bytes);
                let idx = self.queue.submit([enc.finish()]);
                let (tx, rx) = mpsc::channel();
                slot.readback
                    .slice(..bytes)
                    .map_async(wgpu::MapMode::Read, move |r| {
                        let _ = tx.send(r);
                    });
                if let Some(p) = pending.take() {
                    finish(p, &slots, out)?;
                }
                pending = Some((s, start, n, idx, rx));
                start += n;
                k += 1;
            }
            if let Some(p) = pending.take() {
                finish(p, &slots, out)?;
            }
            Ok(())
        };
        let result = run().and_then(|()| self.take_errors());
        if result.is_err() {
            // A failed chunk may leave a buffer mapped or in use: start afresh next call.
            slots.clear();
        }
        result
    }

    fn bary_pipeline(&self, interp: crate::Interpolation) -> Result<wgpu::ComputePipeline, Error> {
        if let Some(p) = self.bary_pipelines.lock().unwrap().get(&interp) {
            return Ok(p.clone());
        }
        let module = self.compile_module("barycentric", kernels::barycentric_source())?;
        let persp = if interp == crate::Interpolation::Perspective {
            1.0
        } else {
            0.0
        };
        let p = self.compile_pipeline("barycentric", &module, &[("PERSPECTIVE", persp)])?;
        self.bary_pipelines
            .lock()
            .unwrap()
            .insert(interp, p.clone());
        Ok(p)
    }

    /// Records barycentrics for `count` queries on caller-owned buffers: `vertices` holds
    /// `triangles * 3` [`kernels::GpuVertex`], `queries` `count` [`kernels::GpuBaryQuery`];
    /// `results` receives `count` [`kernels::GpuBaryResult`] and `uvs` the interpolated uv packed
    /// as `vec2<f32>`, the layout [`Gpu::record_sample_2d`] reads as queries, so a lookup can
    /// follow in the same submission. All four need `STORAGE` usage.
    #[allow(clippy::too_many_arguments)]
    pub fn record_barycentric(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        vertices: &wgpu::Buffer,
        triangles: u32,
        viewport: crate::Viewport,
        interp: crate::Interpolation,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        uvs: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        crate::barycentric::check_viewport(viewport)?;
        let vbytes = triangles.max(1) as u64 * 3 * std::mem::size_of::<kernels::GpuVertex>() as u64;
        if vbytes > self.max_binding_bytes || vertices.size() < vbytes {
            return Err(Error::Gpu(format!(
                "{triangles} triangles need a vertex buffer of {vbytes} bytes, at most {} (the binding limit); the buffer has {}",
                self.max_binding_bytes,
                vertices.size()
            )));
        }
        let sizes = [
            (queries, 16u64, "query"),
            (results, 32, "result"),
            (uvs, 8, "uv"),
        ];
        for (b, stride, what) in sizes {
            if b.size() < count * stride || !b.usage().contains(wgpu::BufferUsages::STORAGE) {
                return Err(Error::Gpu(format!(
                    "the {what} buffer needs STORAGE usage and {} bytes for {count} queries (has {})",
                    count * stride,
                    b.size()
                )));
            }
        }
        if count == 0 {
            return Ok(());
        }
        let pipeline = self.bary_pipeline(interp)?;
        let u = kernels::BaryUniforms {
            viewport: [viewport.width, viewport.height],
            triangles,
            pad: 0,
        };
        let uniforms = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("barycentric params"),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        // Its widest binding is the 32-byte result.
        let chunk = self.bulk_chunk(32);
        let layout = pipeline.get_bind_group_layout(0);
        let mut groups = Vec::new();
        let mut start = 0u64;
        while start < count {
            let n = chunk.min(count - start);
            groups.push((
                self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("barycentric chunk"),
                    layout: &layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: uniforms.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: range(vertices, 0, vbytes),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: range(queries, start * 16, n * 16),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: range(results, start * 32, n * 32),
                        },
                        wgpu::BindGroupEntry {
                            binding: 4,
                            resource: range(uvs, start * 8, n * 8),
                        },
                    ],
                }),
                n,
            ));
            start += n;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("barycentric"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        for (bg, n) in &groups {
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(n.div_ceil(WORKGROUP_SIZE as u64) as u32, 1, 1);
        }
        drop(pass);
        self.take_errors()
    }

    /// Uploads triangles and queries, records [`Gpu::record_barycentric`], reads the results.
    pub fn barycentric(
        &self,
        tris: &[crate::Triangle],
        viewport: crate::Viewport,
        queries: &[crate::BaryQuery],
        interp: crate::Interpolation,
    ) -> Result<Vec<crate::BaryResult>, Error> {
        crate::barycentric::check_viewport(viewport)?;
        if queries.is_empty() {
            return Ok(Vec::new());
        }
        let mut verts = kernels::GpuVertex::from_triangles(tris);
        if verts.is_empty() {
            // A binding may not be empty; no query can name a triangle anyway.
            verts.resize(3, kernels::GpuVertex::default());
        }
        let qs = kernels::GpuBaryQuery::from_queries(queries);
        use wgpu::BufferUsages as U;
        let init = |label, contents: &[u8]| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage: U::STORAGE,
                })
        };
        let vb = init("vertices", bytemuck::cast_slice(&verts));
        let qb = init("bary queries", bytemuck::cast_slice(&qs));
        let n = queries.len() as u64;
        let mk = |label, size, usage| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let rb = mk("bary results", n * 32, U::STORAGE | U::COPY_SRC);
        let ub = mk("bary uvs", n * 8, U::STORAGE);
        let read = mk("bary readback", n * 32, U::MAP_READ | U::COPY_DST);
        let mut enc = self.device.create_command_encoder(&Default::default());
        self.record_barycentric(
            &mut enc,
            &vb,
            tris.len() as u32,
            viewport,
            interp,
            &qb,
            &rb,
            &ub,
            n,
        )?;
        enc.copy_buffer_to_buffer(&rb, 0, &read, 0, n * 32);
        self.queue.submit([enc.finish()]);
        let words = self.read_buffer(&read)?;
        let raw: &[kernels::GpuBaryResult] = bytemuck::cast_slice(&words);
        Ok(raw
            .iter()
            .map(|r| crate::BaryResult {
                b: glam::Vec3::from_array(r.b),
                uv: glam::Vec2::from_array(r.uv),
                status: crate::BaryStatus::from_code(r.status),
            })
            .collect())
    }

    /// The cube face and face coordinates of every direction (see [`crate::cube`]), in chunks
    /// that fit the binding and dispatch limits.
    pub fn cube_coords(&self, dirs: &[glam::Vec3]) -> Result<Vec<crate::CubeCoord>, Error> {
        if dirs.is_empty() {
            return Ok(Vec::new());
        }
        let pipeline = {
            let mut cache = self.cube_pipeline.lock().unwrap();
            if cache.is_none() {
                let module = self.compile_module("cube_face", kernels::cube_face_source())?;
                *cache = Some(self.compile_pipeline("cube_face", &module, &[])?);
            }
            cache.clone().unwrap()
        };
        let mut out = Vec::with_capacity(dirs.len());
        self.bulk(&pipeline, None, None, dirs, 16, &mut |_, bytes| {
            let raw: &[kernels::GpuCubeCoord] = bytemuck::cast_slice(bytes);
            out.extend(raw.iter().map(|c| crate::CubeCoord {
                face: crate::CubeFace::from_layer(c.face),
                s: c.s,
                t: c.t,
            }));
        })?;
        Ok(out)
    }

    /// Sphere-map uv of every normal, parallel-view or view-dependent (see [`crate::cube`]).
    pub fn sphere_uv(
        &self,
        normals: &[glam::Vec3],
        views: Option<&[glam::Vec3]>,
    ) -> Result<Vec<glam::Vec2>, Error> {
        crate::cube::check_views(normals, views)?;
        if normals.is_empty() {
            return Ok(Vec::new());
        }
        let view_dependent = views.is_some();
        let pipeline = {
            let mut cache = self.sphere_pipelines.lock().unwrap();
            if let Some(p) = cache.get(&view_dependent) {
                p.clone()
            } else {
                let module = self.compile_module("sphere_map", kernels::sphere_map_source())?;
                let c = [("VIEW_DEPENDENT", if view_dependent { 1.0 } else { 0.0 })];
                let p = self.compile_pipeline("sphere_map", &module, &c)?;
                cache.insert(view_dependent, p.clone());
                p
            }
        };
        let mut out = Vec::with_capacity(normals.len());
        let mut take = |_: usize, bytes: &[u8]| {
            let f: &[f32] = bytemuck::cast_slice(bytes);
            out.extend(f.chunks_exact(2).map(|c| glam::Vec2::new(c[0], c[1])));
        };
        match views {
            Some(v) => self.bulk(
                &pipeline,
                None,
                None,
                &bulk::Pairs(normals, v),
                8,
                &mut take,
            )?,
            None => self.bulk(&pipeline, None, None, normals, 8, &mut take)?,
        }
        Ok(out)
    }

    /// Uploads a cube texture: six layers of a 2D array texture, in the Vulkan face order.
    pub fn upload_cube(&self, cube: &crate::TextureCube) -> Result<GpuTextureCube, Error> {
        let n = cube.size();
        let max = self
            .max_texture_size()
            .min(self.limits.max_texture_dimension_2d);
        if n > max {
            return Err(Error::TooLarge {
                width: n,
                height: n,
                depth: 1,
                max,
                limit: "this GPU (max_texture_dimension_2d)",
            });
        }
        let format = cube.format();
        let texture = self.scoped(|| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("texsample cube"),
                size: wgpu::Extent3d {
                    width: n,
                    height: n,
                    depth_or_array_layers: 6,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: kernels::texture_format(format),
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        self.scoped(|| {
            for (layer, f) in crate::CubeFace::ALL.iter().enumerate() {
                let bytes = cube.face(*f).as_bytes();
                self.queue.write_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: &texture,
                        mip_level: 0,
                        origin: wgpu::Origin3d {
                            x: 0,
                            y: 0,
                            z: layer as u32,
                        },
                        aspect: wgpu::TextureAspect::All,
                    },
                    bytes,
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(n * format.texel_bytes() as u32),
                        rows_per_image: Some(n),
                    },
                    wgpu::Extent3d {
                        width: n,
                        height: n,
                        depth_or_array_layers: 1,
                    },
                );
            }
        })?;
        self.take_errors()?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        Ok(GpuTextureCube {
            texture,
            view,
            size: n,
            format,
            context: self.context,
        })
    }

    /// Looks every direction up in a cube texture: nearest or bilinear within the selected face,
    /// clamped to its edges; `none` for directions that select no face (see [`crate::cube`]).
    pub fn sample_cube(
        &self,
        cube: &GpuTextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: glam::Vec4,
        dirs: &[glam::Vec3],
    ) -> Result<Vec<glam::Vec4>, Error> {
        let mut out = vec![glam::Vec4::ZERO; dirs.len()];
        self.sample_cube_into(cube, filter, seamless, none, dirs, &mut out)?;
        Ok(out)
    }

    /// [`Gpu::sample_cube`] into `out`, one `Vec4` per direction (else
    /// [`Error::OutputLength`]).
    pub fn sample_cube_into(
        &self,
        cube: &GpuTextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: glam::Vec4,
        dirs: &[glam::Vec3],
        out: &mut [glam::Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(dirs.len(), out.len())?;
        let (pipeline, u) = self.prepare_cube(cube, filter, seamless, none)?;
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            Some(&cube.view),
            dirs,
            16,
            &mut bulk::vec4s_into(4, out),
        )
    }

    /// The pipeline and uniforms of a cube lookup, checked.
    fn prepare_cube(
        &self,
        cube: &GpuTextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: glam::Vec4,
    ) -> Result<(wgpu::ComputePipeline, kernels::CubeUniforms), Error> {
        if cube.context != self.context {
            return Err(Error::WrongDevice);
        }
        let pipeline = {
            let key = (cube.format, filter, seamless);
            let mut cache = self.cube_sample_pipelines.lock().unwrap();
            if let Some(p) = cache.get(&key) {
                p.clone()
            } else {
                let module =
                    self.compile_module("cube_sample", kernels::cube_sample_source(cube.format))?;
                let c = [
                    ("FILTER", filter as u32 as f64),
                    ("SEAMLESS", seamless as u32 as f64),
                ];
                let p = self.compile_pipeline("cube_sample", &module, &c)?;
                cache.insert(key, p.clone());
                p
            }
        };
        let u = kernels::CubeUniforms {
            size: cube.size as i32,
            none_color: none.to_array(),
            ..Default::default()
        };
        Ok((pipeline, u))
    }

    /// Records a cube lookup of `count` directions on caller-owned buffers: `dirs` holds
    /// `vec4<f32>` per direction (x, y, z, ignored w) from byte 0, `results` receives a
    /// `vec4<f32>` per direction; both need `STORAGE` usage. Nothing is submitted, so a kernel
    /// that computes the directions (reflections at hit points, say) can run before it in the
    /// same submission.
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use glam::Vec4;
    /// use texsample::{Filter, Gpu, Texture2d, TextureCube};
    /// use wgpu::util::DeviceExt;
    /// let Ok(gpu) = Gpu::new() else { return Ok(()) };
    /// // Face i (Vulkan order +X, -X, +Y, -Y, +Z, -Z) holds the value i.
    /// let faces = std::array::from_fn(|i| Texture2d::from_r32f(1, 1, &[i as f32]).unwrap());
    /// let cube = gpu.upload_cube(&TextureCube::from_faces(faces)?)?;
    /// let dev = gpu.device();
    /// use wgpu::BufferUsages as U;
    /// let dirs = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
    ///     label: None,
    ///     contents: bytemuck::cast_slice(&[[0.0f32, -2.0, 0.5, 0.0]]), // mostly -Y
    ///     usage: U::STORAGE,
    /// });
    /// let buffer = |usage| {
    ///     dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 16, usage, mapped_at_creation: false })
    /// };
    /// let (results, read) = (buffer(U::STORAGE | U::COPY_SRC), buffer(U::MAP_READ | U::COPY_DST));
    /// let mut enc = dev.create_command_encoder(&Default::default());
    /// gpu.record_sample_cube(&mut enc, &cube, Filter::Nearest, false, Vec4::ZERO, &dirs, &results, 1)?;
    /// enc.copy_buffer_to_buffer(&results, 0, &read, 0, 16);
    /// gpu.queue().submit([enc.finish()]);
    /// let rgba = gpu.read_buffer(&read)?.into_iter().map(f32::from_bits).collect::<Vec<_>>();
    /// assert_eq!(rgba, [3.0, 0.0, 0.0, 1.0]); // face -Y; one-channel faces give (r, 0, 0, 1)
    /// # Ok(()) }
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_cube(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        cube: &GpuTextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: glam::Vec4,
        dirs: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        self.record_sample_cube_timed(
            encoder, cube, filter, seamless, none, dirs, results, count, None,
        )
    }

    /// [`Gpu::record_sample_cube`] with GPU timestamps around the pass (for the benchmark).
    #[doc(hidden)]
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_cube_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        cube: &GpuTextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: glam::Vec4,
        dirs: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        let (pipeline, u) = self.prepare_cube(cube, filter, seamless, none)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            Some(&cube.view),
            (dirs, 16),
            (results, 16),
            count,
            timestamps,
        )
    }

    /// Runs the common-math probe (tests only).
    #[doc(hidden)]
    pub fn run_probe(&self, inputs: &[kernels::ProbeInput]) -> Result<Vec<u32>, Error> {
        let module = self.compile_module("probe_common", kernels::probe_common_source())?;
        let pipeline = self.compile_pipeline("probe_common", &module, &[])?;
        use wgpu::BufferUsages as U;
        let input = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("probe in"),
                contents: bytemuck::cast_slice(inputs),
                usage: U::STORAGE,
            });
        let size = (inputs.len() * kernels::PROBE_OUTPUTS * 4) as u64;
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe out"),
            size,
            usage: U::STORAGE | U::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe readback"),
            size,
            usage: U::MAP_READ | U::COPY_DST,
            mapped_at_creation: false,
        });
        let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: output.as_entire_binding(),
                },
            ],
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups((inputs.len() as u32).div_ceil(WORKGROUP_SIZE), 1, 1);
        }
        enc.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
        self.queue.submit([enc.finish()]);
        self.read_buffer(&readback)
    }

    /// Maps a `MAP_READ` buffer and copies it out as u32 words (blocking).
    #[doc(hidden)]
    pub fn read_buffer(&self, buffer: &wgpu::Buffer) -> Result<Vec<u32>, Error> {
        self.read_range(buffer, buffer.size())
    }

    /// Maps the first `size` bytes of a `MAP_READ` buffer and copies them out as u32 words.
    pub(crate) fn read_range(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u32>, Error> {
        self.read_range_with(buffer, size, |b| bytemuck::cast_slice(b).to_vec())
    }

    /// Maps the first `size` bytes of a `MAP_READ` buffer and hands them to `f` (no copy).
    pub(crate) fn read_range_with<R>(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
        f: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, Error> {
        let slice = buffer.slice(..size);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
        rx.recv()
            .map_err(|_| Error::Gpu("buffer map callback dropped".into()))?
            .map_err(|e| Error::Gpu(format!("reading back: {e}")))?;
        let view = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(format!("mapping results: {e}")))?;
        let v = f(&view);
        drop(view);
        buffer.unmap();
        self.take_errors()?;
        Ok(v)
    }
}

/// A byte range of a buffer, as a binding.
fn range(b: &wgpu::Buffer, offset: u64, size: u64) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer: b,
        offset,
        size: wgpu::BufferSize::new(size),
    })
}
