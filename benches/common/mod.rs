//! Shared by the benchmarks: GPU kernel time of recorded passes.
// Each benchmark compiles this module on its own and uses part of it.
#![allow(dead_code)]

use std::time::Instant;
use texsample::Gpu;

/// Timed runs per row, after a warm-up.
pub const RUNS: usize = 5;

/// Median, min and max of a row's runs.
#[derive(Clone, Copy, Default)]
pub struct Stats {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

pub fn stats(mut v: Vec<f64>) -> Stats {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    Stats {
        median: v[v.len() / 2],
        min: v[0],
        max: v[v.len() - 1],
    }
}

/// Host wall time of `f`, in seconds.
pub fn wall(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

/// GPU kernel time of recorded passes: GPU timestamps around the pass when the adapter has
/// them, else submit-and-wait wall time (the row says which).
pub struct KernelClock<'a> {
    gpu: &'a Gpu,
    set: Option<wgpu::QuerySet>,
    resolve: Option<(wgpu::Buffer, wgpu::Buffer)>,
}

impl<'a> KernelClock<'a> {
    pub fn new(gpu: &'a Gpu) -> Self {
        let dev = gpu.device();
        let on = dev.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mk = |usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        KernelClock {
            gpu,
            set: on.then(|| {
                dev.create_query_set(&wgpu::QuerySetDescriptor {
                    label: None,
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                })
            }),
            resolve: on.then(|| {
                (
                    mk(U::QUERY_RESOLVE | U::COPY_SRC),
                    mk(U::MAP_READ | U::COPY_DST),
                )
            }),
        }
    }

    pub fn name(&self) -> &'static str {
        if self.set.is_some() {
            "gpu timestamps"
        } else {
            "submit+wait wall"
        }
    }

    pub fn seconds(
        &self,
        record: &dyn Fn(&mut wgpu::CommandEncoder, Option<wgpu::ComputePassTimestampWrites>),
    ) -> f64 {
        let dev = self.gpu.device();
        let mut enc = dev.create_command_encoder(&Default::default());
        let tw = self
            .set
            .as_ref()
            .map(|qs| wgpu::ComputePassTimestampWrites {
                query_set: qs,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
        record(&mut enc, tw);
        if let (Some(qs), Some((r, rr))) = (&self.set, &self.resolve) {
            enc.resolve_query_set(qs, 0..2, r, 0);
            enc.copy_buffer_to_buffer(r, 0, rr, 0, 16);
        }
        let t = Instant::now();
        self.gpu.queue().submit([enc.finish()]);
        dev.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        let wall = t.elapsed().as_secs_f64();
        match &self.resolve {
            Some((_, rr)) => {
                let w = self.gpu.read_buffer(rr).unwrap();
                let t0 = w[0] as u64 | (w[1] as u64) << 32;
                let t1 = w[2] as u64 | (w[3] as u64) << 32;
                t1.saturating_sub(t0) as f64 * self.gpu.queue().get_timestamp_period() as f64 * 1e-9
            }
            None => wall,
        }
    }

    /// Median (min, max) of 5 after a warm-up, as the benchmarks' CPU rows.
    pub fn median(
        &self,
        record: &dyn Fn(&mut wgpu::CommandEncoder, Option<wgpu::ComputePassTimestampWrites>),
    ) -> (f64, f64, f64) {
        self.seconds(record);
        let mut t: Vec<f64> = (0..RUNS).map(|_| self.seconds(record)).collect();
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (t[RUNS / 2], t[0], t[RUNS - 1])
    }
}

/// Bytes copied each way by the memory-bandwidth passes (the GPU's at most its storage-binding
/// limit, 128 MiB on most adapters): larger than every cache (an H100's L2 is 50 MB).
pub const COPY_BYTES: u64 = 256 << 20;

/// The device's memory bandwidth as a plain copy kernel reaches it, measured in this run: GB/s of
/// bytes read plus bytes written (16-byte vectors, `COPY_BYTES` each way), median of `RUNS` after a
/// warm-up, on the benchmark's clock. A kernel's uncached GB/s over this is its fraction of what the
/// memory system delivers on this card.
pub fn gpu_copy_gbps(gpu: &Gpu) -> f64 {
    let dev = gpu.device();
    let bytes = COPY_BYTES.min(dev.limits().max_storage_buffer_binding_size) / 16 * 16;
    let words = bytes / 16;
    let mk = |usage| {
        dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("bandwidth"),
            size: bytes,
            usage,
            mapped_at_creation: false,
        })
    };
    use wgpu::BufferUsages as U;
    let (src, dst) = (mk(U::STORAGE | U::COPY_DST), mk(U::STORAGE));
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("copy"),
        source: wgpu::ShaderSource::Wgsl(
            "@group(0) @binding(0) var<storage, read> src: array<vec4<u32>>;\n\
             @group(0) @binding(1) var<storage, read_write> dst: array<vec4<u32>>;\n\
             @compute @workgroup_size(64)\n\
             fn main(@builtin(global_invocation_id) g: vec3<u32>, @builtin(num_workgroups) n: vec3<u32>) {\n\
                 let i = g.x + g.y * n.x * 64u;\n\
                 if (i < arrayLength(&src)) { dst[i] = src[i]; }\n\
             }"
            .into(),
        ),
    });
    let p = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("copy"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &p.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: src.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: dst.as_entire_binding(),
            },
        ],
    });
    let groups = words.div_ceil(64);
    let max = dev.limits().max_compute_workgroups_per_dimension as u64;
    let (x, y) = if groups <= max {
        (groups, 1)
    } else {
        (max, groups.div_ceil(max))
    };
    let clock = KernelClock::new(gpu);
    let (secs, _, _) = clock.median(&|enc, tw| {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: tw,
        });
        pass.set_pipeline(&p);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups(x as u32, y as u32, 1);
    });
    2.0 * bytes as f64 / secs / 1e9
}

/// The host's memory bandwidth as a plain parallel copy reaches it (bytes read plus bytes
/// written, `COPY_BYTES` each way), median of `RUNS` after a warm-up, on the calling rayon pool.
pub fn cpu_copy_gbps() -> f64 {
    use rayon::prelude::*;
    let n = (COPY_BYTES / 16) as usize;
    let src = vec![[1u32; 4]; n];
    let mut dst = vec![[0u32; 4]; n];
    let mut run = || {
        let t = Instant::now();
        dst.par_chunks_mut(1 << 16)
            .zip(src.par_chunks(1 << 16))
            .for_each(|(d, s)| d.copy_from_slice(s));
        t.elapsed().as_secs_f64()
    };
    run();
    let mut t: Vec<f64> = (0..RUNS).map(|_| run()).collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    std::hint::black_box(&dst);
    2.0 * COPY_BYTES as f64 / t[RUNS / 2] / 1e9
}

/// The card's memory bandwidth from its data sheet, by adapter name, in GB/s (10^9 bytes/s), or
/// the value of `TEXSAMPLE_BENCH_MEM_GBPS` when set. None for cards not listed (software
/// adapters included: their memory is the host's).
pub fn nominal_gbps(adapter: &str) -> Option<(f64, String)> {
    if let Some(v) = std::env::var("TEXSAMPLE_BENCH_MEM_GBPS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        return Some((v, "TEXSAMPLE_BENCH_MEM_GBPS".into()));
    }
    // (name contains all of these, GB/s, source): NVIDIA data sheets.
    const CARDS: &[(&[&str], f64, &str)] = &[
        (&["H100", "PCIe"], 2039.0, "H100 PCIe 80GB HBM2e"),
        (&["H100", "NVL"], 3938.0, "H100 NVL 94GB HBM3"),
        (&["H100", "HBM3"], 3352.0, "H100 SXM5 80GB HBM3"),
        (&["H200"], 4800.0, "H200 141GB HBM3e"),
        (&["A100", "80GB"], 2039.0, "A100 80GB HBM2e"),
        (&["A100"], 1555.0, "A100 40GB HBM2"),
    ];
    CARDS
        .iter()
        .find(|(keys, _, _)| keys.iter().all(|k| adapter.contains(k)))
        .map(|(_, gbps, what)| (*gbps, format!("data sheet, {what}")))
}

/// The CPU's model name, from /proc/cpuinfo.
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

/// An on/off environment switch of the benchmarks (`TEXSAMPLE_BENCH_QUICK`,
/// `TEXSAMPLE_BENCH_CPU_ONLY`): on when set, non-empty and not "0".
pub fn flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0")
}

/// Where a benchmark writes its files: `TEXSAMPLE_BENCH_OUT` if set, else `bench-results/` (full
/// mode) or `target/bench-quick/` (quick mode), created if missing.
pub fn out_dir(quick: bool) -> std::path::PathBuf {
    let dir = match std::env::var("TEXSAMPLE_BENCH_OUT") {
        Ok(d) if !d.is_empty() => std::path::PathBuf::from(d),
        _ if quick => "target/bench-quick".into(),
        _ => "bench-results".into(),
    };
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Host wall time of `f`: median, min and max of `RUNS` runs after a warm-up, in seconds.
pub fn wall_median(mut f: impl FnMut()) -> (f64, f64, f64) {
    f();
    let s = stats((0..RUNS).map(|_| wall(&mut f)).collect());
    (s.median, s.min, s.max)
}

/// A C-ordered .npy of `shape` (the data the peers scripts read).
pub fn write_npy<T: npyz::Serialize + npyz::AutoSerialize + Copy>(
    path: &std::path::Path,
    shape: &[u64],
    data: &[T],
) {
    use npyz::WriterBuilder;
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(shape)
        .writer(file)
        .begin_nd()
        .unwrap();
    w.extend(data.iter().copied()).unwrap();
    w.finish().unwrap();
}
