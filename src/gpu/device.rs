//! The device: adapter choice, limits, and the error sink every call drains. Kernels do not
//! live here; see `pipelines.rs`, `transfer.rs`, `dispatch.rs` and the per-kernel files.

use super::dispatch::Slots;
use super::pipelines::Pipelines;
use crate::error::GpuError;
use crate::Error;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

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
        let kind = if self.software {
            "software"
        } else {
            "hardware"
        };
        write!(
            f,
            "{} ({}, {kind}, {})",
            self.name, self.backend, self.driver
        )
    }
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
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    report: AdapterReport,
    pub(super) limits: wgpu::Limits,
    pub(super) max_binding_bytes: u64,
    pub(super) max_workgroups: u32,
    /// Which context made a texture: a texture of another one is [`Error::WrongDevice`].
    pub(crate) context: u64,
    /// The one pipeline cache, keyed by the kernel description.
    pub(super) pipelines: Pipelines,
    /// The one-shot calls' two sets of buffers (upload, results, readback), kept between calls.
    pub(super) slots: Mutex<Slots>,
    /// Errors wgpu reports outside an error scope (uncaptured, device lost), returned by the
    /// next call instead of panicking.
    errors: Arc<Mutex<Vec<GpuError>>>,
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
        let errors: Arc<Mutex<Vec<GpuError>>> = Arc::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock()
                .unwrap()
                .push(GpuError::wgpu("recording or running a kernel", e));
        }));
        let lost = errors.clone();
        device.set_device_lost_callback(move |reason, msg| {
            lost.lock()
                .unwrap()
                .push(GpuError::new(format!("device lost ({reason:?}): {msg}")));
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
            pipelines: Pipelines::default(),
            slots: Mutex::default(),
            errors,
        })
    }

    /// The adapter this context runs on.
    pub fn adapter(&self) -> &AdapterReport {
        &self.report
    }

    /// The wgpu device, to make buffers for the `record_*` calls.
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

    /// The largest side of a 3D texture this device takes.
    pub fn max_texture_size_3d(&self) -> u32 {
        self.limits
            .max_texture_dimension_3d
            .min(crate::MAX_TEXTURE_SIZE)
    }

    /// The errors wgpu reported outside a scope since the last call, as one error.
    pub(super) fn take_errors(&self) -> Result<(), Error> {
        let mut e = self.errors.lock().unwrap();
        if e.is_empty() {
            return Ok(());
        }
        let first = e.remove(0);
        let more = std::mem::take(&mut *e);
        Err(Error::Gpu(first.and_more(more)))
    }

    /// Runs `f` inside validation and out-of-memory error scopes; what they caught becomes an
    /// [`Error::Gpu`] whose source is wgpu's error.
    pub(super) fn scoped<T>(
        &self,
        during: &'static str,
        f: impl FnOnce() -> T,
    ) -> Result<T, Error> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let v = pollster::block_on(val.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = o {
            return Err(Error::Gpu(GpuError::wgpu(during, e)));
        }
        if let Some(e) = v {
            return Err(Error::Gpu(GpuError::wgpu(during, e)));
        }
        Ok(out)
    }

    /// A texture made by another context is an error.
    pub(crate) fn check_context(&self, context: u64) -> Result<(), Error> {
        if context != self.context {
            return Err(Error::WrongDevice);
        }
        Ok(())
    }
}
