//! Speed vs accuracy of 2D lookups: every row has its throughput and its error side by side.
//!
//! `cargo bench --bench sample2d` runs the full benchmark (N = 2^22 queries per row);
//! `TEXSAMPLE_BENCH_QUICK=1 cargo bench --bench sample2d` a quick one (N = 2^18, under 2 minutes
//! on 2 cores). Results: a markdown table on stdout and in `bench-results/sample2d.md` (full
//! mode; quick mode writes under `target/bench-quick/`), the same as JSON, and an SVG of error
//! against throughput with the Pareto front marked.
//!
//! Clocks: CPU rows, host wall time of the whole call. "gpu kernel" rows, GPU timestamps
//! around the compute pass where the adapter supports them, else host wall time of
//! submit-and-wait (the table says which). "gpu end-to-end" rows, host wall time of upload,
//! compute and download. Throughput: median of `RUNS` runs after a warm-up, with min and max.
//!
//! Bounds, measured in the same run, alternating with each row's runs so both see the same
//! machine: the streaming bound (read the queries, write results of the same size) and the
//! gather bound (read each query's 2x2 texel footprint and sum it), on the same backend, threads
//! and texture storage. "% gather" = the row's throughput / the bound's, as a median of the
//! per-run ratios.

mod common;

use common::{
    cpu_copy_gbps, gpu_copy_gbps, nominal_gbps, stats, wall, write_npy, KernelClock, Stats, RUNS,
};
use glam::{DVec4, Vec2, Vec4};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::time::Instant;
use texsample::prelude::*;
use texsample::Pass;
use texsample::{reference, Cpu, Filter, Format, Gpu, GpuTexture2d, Sampler, Texture2d, Wrap};

const SIDE: u32 = 1024;

// ---------------------------------------------------------------- workloads

/// 1024x1024 RGBA in [0, 1]: a smooth field plus seeded high-frequency detail.
fn texture_field(seed: u64) -> Vec<Vec4> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let n = SIDE as usize;
    let t = std::f32::consts::TAU;
    let mut v = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let (u, w) = (x as f32 / n as f32, y as f32 / n as f32);
            let smooth = Vec4::new(
                (t * (u * 2.0 + w)).sin(),
                (t * (w * 3.0 - u)).cos(),
                (t * (u * w * 4.0)).sin(),
                (t * (u + w) * 1.5).cos(),
            ) * 0.3
                + 0.5;
            let detail = Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()) - 0.5;
            v.push((smooth + detail * 0.4).clamp(Vec4::ZERO, Vec4::ONE));
        }
    }
    v
}

/// A raster grid rotated by 30 degrees and scaled so that it spans [-0.5, 1.5]^2: neighbouring
/// queries are about one texel apart at N = 2^22 (2048 x 2048 queries over 2 texture widths).
fn coherent_queries(n: usize) -> Vec<Vec2> {
    let side = (n as f64).sqrt() as usize;
    let (s, c) = (30f32.to_radians().sin(), 30f32.to_radians().cos());
    let scale = 2.0 / (c + s); // the rotated unit square's bounding box is (c + s) wide
    (0..n)
        .map(|i| {
            let p = Vec2::new((i % side) as f32 + 0.5, (i / side) as f32 + 0.5) / side as f32 - 0.5;
            Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) * scale + 0.5
        })
        .collect()
}

fn random_queries(n: usize, seed: u64) -> Vec<Vec2> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n)
        .map(|_| Vec2::new(rng.f32() * 2.0 - 0.5, rng.f32() * 2.0 - 0.5))
        .collect()
}

/// The peers' errors are measured on every DUMP_STRIDE-th query (2^18 of 2^22).
const DUMP_STRIDE: usize = 16;

// ---------------------------------------------------------------- timing

struct Measured {
    /// Seconds per run (each run alternating with the bounds' runs).
    secs: Stats,
    /// Median seconds of `RUNS` runs back to back after those (warm caches: how the peers
    /// script times the peers, so the comparison with them uses this one).
    secs_consecutive: f64,
    /// Median over runs of (bound time / row time): the row's throughput as a fraction of each bound.
    frac_stream: f64,
    frac_gather: f64,
}

/// Runs the row and both bounds alternately, after one warm-up of each.
fn measure(
    mut row: impl FnMut() -> f64,
    mut stream: impl FnMut() -> f64,
    mut gather: impl FnMut() -> f64,
) -> Measured {
    row();
    stream();
    gather();
    let (mut t, mut fs, mut fg) = (vec![], vec![], vec![]);
    for _ in 0..RUNS {
        let s = stream();
        let g = gather();
        let r = row();
        t.push(r);
        fs.push(s / r);
        fg.push(g / r);
    }
    let consecutive: Vec<f64> = (0..RUNS).map(|_| row()).collect();
    Measured {
        secs: stats(t),
        secs_consecutive: stats(consecutive).median,
        frac_stream: stats(fs).median,
        frac_gather: stats(fg).median,
    }
}

// ---------------------------------------------------------------- CPU bounds

/// Streaming bound: read each query, write 16 bytes.
fn cpu_stream(q: &[Vec2], out: &mut [f32]) {
    out.par_chunks_mut(4 * 4096)
        .zip(q.par_chunks(4096))
        .for_each(|(o, q)| {
            for (o, q) in o.chunks_exact_mut(4).zip(q) {
                o.copy_from_slice(&[q.x, q.y, q.x, q.y]);
            }
        });
}

/// Gather bound: the 2x2 footprint of each query, summed, from the texture's own storage, with
/// the cheapest addressing that reads the same texels as the row: clamped indices for clamp rows,
/// `& (n - 1)` for repeat rows (the texture is a power of two wide).
#[inline(always)]
fn gather_chunk<T: Copy, const REPEAT: bool>(
    texels: &[T],
    q: &[Vec2],
    o: &mut [f32],
    sum: &impl Fn([T; 4]) -> Vec4,
) {
    let n = SIDE as i32;
    let w = SIDE as usize;
    for (o, q) in o.chunks_exact_mut(4).zip(q) {
        let fx = (q.x * n as f32 - 0.5).floor() as i32;
        let fy = (q.y * n as f32 - 0.5).floor() as i32;
        let (x0, x1, y0, y1) = if REPEAT {
            (
                fx & (n - 1),
                (fx + 1) & (n - 1),
                fy & (n - 1),
                (fy + 1) & (n - 1),
            )
        } else {
            (
                fx.clamp(0, n - 1),
                (fx + 1).clamp(0, n - 1),
                fy.clamp(0, n - 1),
                (fy + 1).clamp(0, n - 1),
            )
        };
        let (x0, x1, y0, y1) = (x0 as usize, x1 as usize, y0 as usize * w, y1 as usize * w);
        let s = sum([
            texels[y0 + x0],
            texels[y0 + x1],
            texels[y1 + x0],
            texels[y1 + x1],
        ]);
        o.copy_from_slice(&s.to_array());
    }
}

/// The bound is compiled with the same target features as texsample's own loop (AVX2 and FMA
/// when the CPU has them), so neither side gets a better compiler.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.1,sse4.2")]
unsafe fn gather_chunk_avx2<T: Copy, const REPEAT: bool>(
    texels: &[T],
    q: &[Vec2],
    o: &mut [f32],
    sum: &impl Fn([T; 4]) -> Vec4,
) {
    gather_chunk::<T, REPEAT>(texels, q, o, sum)
}

fn cpu_gather<T: Copy + Send + Sync, const REPEAT: bool>(
    texels: &[T],
    q: &[Vec2],
    out: &mut [f32],
    sum: impl Fn([T; 4]) -> Vec4 + Sync,
) {
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    out.par_chunks_mut(4 * 4096)
        .zip(q.par_chunks(4096))
        .for_each(|(o, q)| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: AVX2 and FMA were detected above.
                unsafe { gather_chunk_avx2::<T, REPEAT>(texels, q, o, &sum) };
                return;
            }
            gather_chunk::<T, REPEAT>(texels, q, o, &sum)
        });
}

fn cpu_gather_tex(tex: &Texture2d, wrap: Wrap, q: &[Vec2], out: &mut [f32]) {
    let f32s = bytemuck::cast_slice::<u8, Vec4>(tex.as_bytes());
    let u8s = bytemuck::cast_slice::<u8, u32>(tex.as_bytes());
    let sum_f = |t: [Vec4; 4]| t[0] + t[1] + t[2] + t[3];
    let sum_u = |t: [u32; 4]| {
        Vec4::splat(
            t[0].wrapping_add(t[1])
                .wrapping_add(t[2])
                .wrapping_add(t[3]) as f32,
        )
    };
    match (tex.format(), wrap == Wrap::Repeat) {
        (Format::Rgba32Float, false) => cpu_gather::<_, false>(f32s, q, out, sum_f),
        (Format::Rgba32Float, true) => cpu_gather::<_, true>(f32s, q, out, sum_f),
        (_, false) => cpu_gather::<_, false>(u8s, q, out, sum_u),
        (_, true) => cpu_gather::<_, true>(u8s, q, out, sum_u),
    }
}

// ---------------------------------------------------------------- GPU side

struct GpuBench<'a> {
    gpu: &'a Gpu,
    clock: KernelClock<'a>,
    queries: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
    n: u64,
    bounds_module: [wgpu::ShaderModule; 2], // [u32 texel, f32 texel]
    hw_module: wgpu::ShaderModule,
}

impl<'a> GpuBench<'a> {
    fn new(gpu: &'a Gpu, n: usize) -> Self {
        let dev = gpu.device();
        use wgpu::BufferUsages as U;
        let mk = |size: u64, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let n = n as u64;
        let src = include_str!("kernels/bounds.wgsl");
        let module = |texel: &str| {
            dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("bounds"),
                source: wgpu::ShaderSource::Wgsl(src.replace("TEXEL", texel).into()),
            })
        };
        GpuBench {
            gpu,
            clock: KernelClock::new(gpu),
            queries: mk(n * 8, U::STORAGE | U::COPY_DST),
            results: mk(n * 16, U::STORAGE | U::COPY_SRC),
            readback: mk(n * 16, U::MAP_READ | U::COPY_DST),
            n,
            bounds_module: [module("u32"), module("f32")],
            hw_module: dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("hw_sample2d"),
                source: wgpu::ShaderSource::Wgsl(include_str!("kernels/hw_sample2d.wgsl").into()),
            }),
        }
    }

    fn clock(&self) -> &'static str {
        self.clock.name()
    }

    fn set_queries(&self, q: &[Vec2]) {
        self.gpu
            .queue()
            .write_buffer(&self.queries, 0, bytemuck::cast_slice(q));
        self.gpu
            .device()
            .poll(wgpu::PollType::wait_indefinitely())
            .unwrap();
    }

    /// Seconds of one recorded pass: GPU timestamps around it, or submit-and-wait wall time.
    fn time(
        &self,
        record: &dyn Fn(&mut wgpu::CommandEncoder, Option<wgpu::ComputePassTimestampWrites>),
    ) -> f64 {
        self.clock.seconds(record)
    }

    fn read_results(&self, channels: usize) -> Vec<f32> {
        let dev = self.gpu.device();
        let mut enc = dev.create_command_encoder(&Default::default());
        let bytes = self.n * channels as u64 * 4;
        enc.copy_buffer_to_buffer(&self.results, 0, &self.readback, 0, bytes);
        self.gpu.queue().submit([enc.finish()]);
        let v: Vec<u32> = self.gpu.read_buffer(&self.readback).unwrap();
        bytemuck::cast_slice(&v[..(bytes / 4) as usize]).to_vec()
    }

    fn ours(&self, tex: &GpuTexture2d, s: &Sampler) -> f64 {
        self.time(&|enc, tw| {
            self.gpu
                .record_sample_2d(
                    Pass::new(enc).with_timestamps(tw),
                    tex,
                    s,
                    &self.queries,
                    &self.results,
                    self.n,
                )
                .unwrap();
        })
    }

    fn bind(
        &self,
        pipeline: &wgpu::ComputePipeline,
        entries: &[wgpu::BindGroupEntry],
    ) -> wgpu::BindGroup {
        self.gpu
            .device()
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries,
            })
    }

    fn pipeline(
        &self,
        module: &wgpu::ShaderModule,
        entry: &str,
        constants: &[(&str, f64)],
    ) -> wgpu::ComputePipeline {
        self.gpu
            .device()
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: None,
                module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    zero_initialize_workgroup_memory: false,
                },
                cache: None,
            })
    }

    /// Dispatches over all queries in one pass, splitting at the workgroup-count limit.
    fn dispatch(
        &self,
        enc: &mut wgpu::CommandEncoder,
        tw: Option<wgpu::ComputePassTimestampWrites>,
        p: &wgpu::ComputePipeline,
        bg: &wgpu::BindGroup,
    ) {
        let groups = self.n.div_ceil(64);
        let max = self
            .gpu
            .device()
            .limits()
            .max_compute_workgroups_per_dimension as u64;
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: tw,
        });
        pass.set_pipeline(p);
        pass.set_bind_group(0, bg, &[]);
        // More than one dimension holds: a 2D grid (the kernels index gid.x + gid.y * width) whose
        // extra threads return at the length check.
        let (x, y) = if groups <= max {
            (groups, 1)
        } else {
            (max, groups.div_ceil(max))
        };
        pass.dispatch_workgroups(x as u32, y as u32, 1);
    }

    fn queries_results(&self) -> [wgpu::BindGroupEntry<'_>; 2] {
        [
            wgpu::BindGroupEntry {
                binding: 2,
                resource: self.queries.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: self.results.as_entire_binding(),
            },
        ]
    }

    fn bounds(
        &self,
        tex: &GpuTexture2d,
        wrap: Wrap,
    ) -> (impl Fn() -> f64 + '_, impl Fn() -> f64 + '_) {
        let m = &self.bounds_module[(tex.format() != Format::Rgba8Unorm) as usize];
        let ps = self.pipeline(m, "stream", &[]);
        let repeat = if wrap == Wrap::Repeat { 1.0 } else { 0.0 };
        let pg = self.pipeline(m, "gather", &[("REPEAT", repeat)]);
        let bs = self.bind(&ps, &self.queries_results());
        let view = tex.texture().create_view(&Default::default());
        let [q, r] = self.queries_results();
        let bg = self.bind(
            &pg,
            &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                q,
                r,
            ],
        );
        (
            move || self.time(&|enc, tw| self.dispatch(enc, tw, &ps, &bs)),
            move || self.time(&|enc, tw| self.dispatch(enc, tw, &pg, &bg)),
        )
    }

    /// The GPU's own sampler over a filterable copy of the texture, or None when the adapter
    /// cannot filter that format.
    fn hardware(&self, tex: &Texture2d, s: &Sampler) -> Option<impl Fn() -> f64 + '_> {
        let dev = self.gpu.device();
        let format = match tex.format() {
            Format::Rgba8Unorm => wgpu::TextureFormat::Rgba8Unorm,
            Format::Rgba32Float if dev.features().contains(wgpu::Features::FLOAT32_FILTERABLE) => {
                wgpu::TextureFormat::Rgba32Float
            }
            _ => return None,
        };
        let size = wgpu::Extent3d {
            width: tex.width(),
            height: tex.height(),
            depth_or_array_layers: 1,
        };
        let t = dev.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        self.gpu.queue().write_texture(
            t.as_image_copy(),
            tex.as_bytes(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(tex.width() * tex.format().texel_bytes() as u32),
                rows_per_image: None,
            },
            size,
        );
        let mode = |w: Wrap| match w {
            Wrap::Repeat => wgpu::AddressMode::Repeat,
            Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
            Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
            Wrap::Border => wgpu::AddressMode::ClampToBorder,
        };
        // The hardware sampler has nearest and linear; the rows that come here are of those.
        let filter = match s.filter {
            Filter::Nearest => wgpu::FilterMode::Nearest,
            _ => wgpu::FilterMode::Linear,
        };
        let sampler = dev.create_sampler(&wgpu::SamplerDescriptor {
            address_mode_u: mode(s.wrap_u),
            address_mode_v: mode(s.wrap_v),
            mag_filter: filter,
            min_filter: filter,
            ..Default::default()
        });
        let p = self.pipeline(&self.hw_module, "main", &[]);
        let view = t.create_view(&Default::default());
        let [q, r] = self.queries_results();
        let bg = self.bind(
            &p,
            &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
                q,
                r,
            ],
        );
        Some(move || self.time(&|enc, tw| self.dispatch(enc, tw, &p, &bg)))
    }
}

// ---------------------------------------------------------------- errors

#[derive(Clone, Copy, Default)]
struct Errors {
    /// Against the ideal: f64 bilinear over the float texels, same wrap.
    max: f64,
    rms: f64,
    /// Against the f64 reference of the row's own filter, weights and storage.
    own_max: f64,
}

fn errors(got: &[f32], ideal: &[DVec4], own: &[DVec4]) -> Errors {
    let (mut max, mut sq, mut own_max) = (0.0f64, 0.0f64, 0.0f64);
    for (i, (e, o)) in ideal.iter().zip(own).enumerate() {
        let g = DVec4::new(
            got[4 * i] as f64,
            got[4 * i + 1] as f64,
            got[4 * i + 2] as f64,
            got[4 * i + 3] as f64,
        );
        let d = (g - *e).abs();
        max = max.max(d.max_element());
        sq += d.length_squared() / 4.0;
        own_max = own_max.max((g - *o).abs().max_element());
    }
    Errors {
        max,
        rms: (sq / ideal.len() as f64).sqrt(),
        own_max,
    }
}

// ---------------------------------------------------------------- rows and output

struct Row {
    workload: &'static str,
    wrap: &'static str,
    filter: &'static str,
    storage: &'static str,
    variant: String,
    clock: &'static str,
    mqps: Stats,
    /// Median Mq/s of runs back to back (`Measured::secs_consecutive`).
    mqps_consecutive: f64,
    frac_stream: f64,
    frac_gather: f64,
    /// Copy bandwidth of the row's device (and thread count), GB/s, and the card's data-sheet
    /// figure where known (GPU rows only).
    copy_gbps: f64,
    nominal_gbps: Option<f64>,
    err: Errors,
}

fn mq(n: usize, secs: f64) -> f64 {
    n as f64 / secs / 1e6
}

/// Bytes one query moves if nothing is reused from a cache: its 8-byte query, its 16-byte
/// result, and its texel footprint (1 texel for nearest, 4 for linear). Throughput times this,
/// set against a card's memory bandwidth, says how close a kernel runs to the memory system.
fn bytes_per_query(r: &Row) -> f64 {
    let texel = if r.storage == "rgba32float" {
        16.0
    } else {
        4.0
    };
    let texels = if r.filter == "nearest" { 1.0 } else { 4.0 };
    8.0 + 16.0 + texel * texels
}

/// The row's uncached bytes per second, GB/s.
fn gbps(r: &Row) -> f64 {
    r.mqps.median * bytes_per_query(r) / 1e3
}

/// "% of the measured copy bandwidth / % of the data sheet's" (the latter "-" where unknown).
fn bandwidth_cell(r: &Row) -> String {
    let sheet = r
        .nominal_gbps
        .map_or("-".to_string(), |b| format!("{:.1}%", 100.0 * gbps(r) / b));
    format!("{:.1}% / {sheet}", 100.0 * gbps(r) / r.copy_gbps)
}

fn table(rows: &[Row], header: &str) -> String {
    let mut s = String::new();
    writeln!(s, "{header}\n").unwrap();
    writeln!(s, "| workload | wrap | filter | storage | variant | clock | Mq/s median | min | max | GB/s (uncached bytes) | % copy bw / % data sheet | % stream bound | % gather bound | max err | RMS err | max err vs own f64 |").unwrap();
    writeln!(
        s,
        "|---|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    )
    .unwrap();
    for r in rows {
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {} | {:.1}% | {:.0}% | {:.2e} | {:.2e} | {:.1e} |",
            r.workload, r.wrap, r.filter, r.storage, r.variant, r.clock, r.mqps.median, r.mqps.min, r.mqps.max,
            gbps(r), bandwidth_cell(r),
            100.0 * r.frac_stream, 100.0 * r.frac_gather, r.err.max, r.err.rms, r.err.own_max
        )
        .unwrap();
    }
    s
}

fn json(rows: &[Row], meta: &[(&str, String)]) -> String {
    let num = |x: f64| {
        if x.is_finite() {
            format!("{x:e}")
        } else {
            "null".into()
        }
    };
    let mut s = String::from("{\n");
    for (k, v) in meta {
        writeln!(s, "  \"{k}\": \"{}\",", v.replace('"', "'")).unwrap();
    }
    s.push_str("  \"rows\": [\n");
    for (i, r) in rows.iter().enumerate() {
        write!(
            s,
            "    {{\"workload\": \"{}\", \"wrap\": \"{}\", \"filter\": \"{}\", \"storage\": \"{}\", \"variant\": \"{}\", \"clock\": \"{}\", \
             \"mqps_median\": {}, \"mqps_min\": {}, \"mqps_max\": {}, \"mqps_consecutive_median\": {}, \"bytes_per_query\": {}, \"gbps\": {}, \"copy_gbps\": {}, \"frac_copy_bw\": {}, \"nominal_gbps\": {}, \"frac_nominal_bw\": {}, \"frac_stream_bound\": {}, \"frac_gather_bound\": {}, \
             \"max_err\": {}, \"rms_err\": {}, \"max_err_vs_own_reference\": {}}}",
            r.workload, r.wrap, r.filter, r.storage, r.variant, r.clock, num(r.mqps.median), num(r.mqps.min), num(r.mqps.max),
            num(r.mqps_consecutive), num(bytes_per_query(r)), num(gbps(r)), num(r.copy_gbps), num(gbps(r) / r.copy_gbps),
            num(r.nominal_gbps.unwrap_or(f64::NAN)), num(r.nominal_gbps.map_or(f64::NAN, |b| gbps(r) / b)), num(r.frac_stream), num(r.frac_gather), num(r.err.max), num(r.err.rms), num(r.err.own_max)
        )
        .unwrap();
        s.push_str(if i + 1 < rows.len() { ",\n" } else { "\n" });
    }
    s.push_str("  ]\n}\n");
    s
}

/// Error (RMS against the ideal) against throughput for one workload, Pareto front marked.
fn plot(rows: &[&Row], path: &std::path::Path, title: &str) {
    use plotters::prelude::*;
    let pts: Vec<(f64, f64, &Row)> = rows
        .iter()
        .map(|r| (r.mqps.median, r.err.rms.max(1e-9), *r))
        .collect();
    // Pareto front: no other row is both faster and more accurate.
    let mut front: Vec<(f64, f64)> = pts
        .iter()
        .filter(|(t, e, _)| {
            !pts.iter()
                .any(|(t2, e2, _)| (t2 >= t && e2 < e) || (t2 > t && e2 <= e))
        })
        .map(|(t, e, _)| (*t, *e))
        .collect();
    front.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let (tmin, tmax) = pts
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (emin, emax) = pts
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let root = SVGBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).unwrap();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (tmin * 0.7..tmax * 4.0).log_scale(),
            (emin * 0.5..emax * 2.0).log_scale(),
        )
        .unwrap();
    chart
        .configure_mesh()
        .x_desc("throughput, million queries per second (log)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .y_desc("RMS error vs f64 bilinear on float texels (log)")
        .draw()
        .unwrap();
    chart
        .draw_series(LineSeries::new(front.clone(), RED.stroke_width(2)))
        .unwrap()
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    for (name, c) in [
        ("CPU", BLUE),
        ("GPU, texsample kernel", GREEN),
        ("GPU, hardware sampler", MAGENTA),
    ] {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .unwrap()
            .label(format!("{name} (filled: linear, open: nearest)"))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    }
    let color = |r: &Row| {
        if r.variant.starts_with("cpu") {
            BLUE
        } else if r.variant.contains("hardware") {
            MAGENTA
        } else {
            GREEN
        }
    };
    for (t, e, r) in &pts {
        let c = color(r);
        let style = if r.filter == "nearest" {
            c.stroke_width(2)
        } else {
            c.filled()
        };
        chart
            .draw_series(std::iter::once(Circle::new((*t, *e), 4, style)))
            .unwrap();
        let on_front = front.iter().any(|(ft, fe)| ft == t && fe == e);
        if on_front {
            let label = format!("{} {} {}, {}", r.filter, r.storage, r.wrap, r.variant);
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (*t, *e * 1.15),
                    ("sans-serif", 11).into_font(),
                )))
                .unwrap();
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .unwrap();
    root.present().unwrap();
}

// ---------------------------------------------------------------- main

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let n = if quick { 1 << 18 } else { 1 << 22 };
    let started = Instant::now();
    // For working on one part: TEXSAMPLE_BENCH_ONLY="random repeat linear" keeps the rows whose
    // "workload wrap filter storage" contains it; TEXSAMPLE_BENCH_CPU_ONLY=1 drops the GPU rows.
    let only = std::env::var("TEXSAMPLE_BENCH_ONLY")
        .ok()
        .filter(|s| !s.is_empty());
    let cpu_only = common::flag("TEXSAMPLE_BENCH_CPU_ONLY");
    let field = texture_field(1);
    let tex32 = Texture2d::from_rgba32f(SIDE, SIDE, &field).unwrap();
    let bytes: Vec<u8> = field
        .iter()
        .flat_map(|c| c.to_array().map(|x| (x * 255.0).round() as u8))
        .collect();
    let tex8 = Texture2d::from_rgba8(SIDE, SIDE, &bytes).unwrap();
    let cpu1 = Cpu::with_threads(1).unwrap();
    let cpun = Cpu::new();
    let gpu = match Gpu::new() {
        Ok(g) => Some(g),
        Err(e) => {
            eprintln!("no GPU rows: {e}");
            None
        }
    };
    let gb = gpu.as_ref().map(|g| GpuBench::new(g, n));
    let gtex = gpu
        .as_ref()
        .map(|g| (g.upload_2d(&tex32).unwrap(), g.upload_2d(&tex8).unwrap()));
    // Memory bandwidth of each device as a plain copy reaches it, measured once in this run, and
    // the card's data-sheet figure where the adapter is known.
    let cpu1_bw = cpu1.install(cpu_copy_gbps);
    let cpun_bw = cpun.install(cpu_copy_gbps);
    let nominal = gpu.as_ref().and_then(|g| nominal_gbps(&g.adapter().name));
    let gpu_bw = (
        gpu.as_ref().map_or(f64::NAN, gpu_copy_gbps),
        nominal.as_ref().map(|n| n.0),
    );
    let mut rows = Vec::new();
    let mut out = vec![0.0f32; n * 4];
    // TEXSAMPLE_BENCH_DUMP=DIR: the texture, the queries and the f64 reference (every
    // DUMP_STRIDE-th query) as .npy, for the peers script (benches/peers/peers.py).
    let dump = std::env::var("TEXSAMPLE_BENCH_DUMP")
        .ok()
        .filter(|s| !s.is_empty())
        .map(std::path::PathBuf::from);
    if let Some(d) = &dump {
        std::fs::create_dir_all(d).unwrap();
        let flat: Vec<f32> = field.iter().flat_map(|c| c.to_array()).collect();
        let side = SIDE as u64;
        write_npy(&d.join("texture.npy"), &[side, side, 4], &flat);
        write_npy(&d.join("texture8.npy"), &[side, side, 4], &bytes);
    }
    for (workload, q) in [
        ("coherent", coherent_queries(n)),
        ("random", random_queries(n, 2)),
    ] {
        if let Some(b) = &gb {
            b.set_queries(&q);
        }
        if let Some(d) = &dump {
            let flat: Vec<f32> = q.iter().flat_map(|p| p.to_array()).collect();
            write_npy(
                &d.join(format!("queries_{workload}.npy")),
                &[n as u64, 2],
                &flat,
            );
        }
        for wrap in [Wrap::Clamp, Wrap::Repeat] {
            let ideal = reference::sample_2d_all(&tex32, &Sampler::new(Filter::Linear, wrap), &q);
            if let Some(d) = &dump {
                let every: Vec<f64> = ideal
                    .iter()
                    .step_by(DUMP_STRIDE)
                    .flat_map(|c| c.to_array())
                    .collect();
                let name = format!("reference_{workload}_{}.npy", wrap.name());
                write_npy(&d.join(name), &[(every.len() / 4) as u64, 4], &every);
            }
            for filter in Filter::HARDWARE {
                for (storage, tex) in [("rgba32float", &tex32), ("rgba8unorm", &tex8)] {
                    let mut push = |variant: String,
                                    clock: &'static str,
                                    m: &Measured,
                                    bw: (f64, Option<f64>),
                                    got: &[f32],
                                    own: &[DVec4]| {
                        let r = Row {
                            workload,
                            wrap: wrap.name(),
                            filter: filter.name(),
                            storage,
                            variant,
                            clock,
                            mqps: Stats {
                                median: mq(n, m.secs.median),
                                min: mq(n, m.secs.max),
                                max: mq(n, m.secs.min),
                            },
                            mqps_consecutive: mq(n, m.secs_consecutive),
                            frac_stream: m.frac_stream,
                            frac_gather: m.frac_gather,
                            copy_gbps: bw.0,
                            nominal_gbps: bw.1,
                            err: errors(got, &ideal, own),
                        };
                        eprintln!(
                            "{:>6.0}s {workload} {} {} {storage} {:<28} {:>8.1} Mq/s  {:>5.0}% gather  max err {:.2e}  own {:.1e}",
                            started.elapsed().as_secs_f64(), r.wrap, r.filter, r.variant, r.mqps.median, 100.0 * r.frac_gather, r.err.max, r.err.own_max
                        );
                        rows.push(r);
                    };
                    let config = format!("{workload} {} {} {storage}", wrap.name(), filter.name());
                    if only.as_ref().is_some_and(|o| !config.contains(o.as_str())) {
                        continue;
                    }
                    let mut weights = vec![24];
                    if filter == Filter::Linear {
                        weights.push(8);
                    }
                    for bits in weights {
                        let s = Sampler::new(filter, wrap).with_weight_bits(bits);
                        let own = reference::sample_2d_all(tex, &s, &q);
                        let tag = if bits == 24 {
                            String::new()
                        } else {
                            format!(", {bits}-bit weights")
                        };
                        let cpus: Vec<(&Cpu, usize)> = if bits == 24 {
                            vec![(&cpu1, 1), (&cpun, cpun.threads())]
                        } else {
                            vec![(&cpun, cpun.threads())]
                        };
                        for (cpu, threads) in cpus {
                            let mut o2 = vec![0.0f32; n * 4];
                            let mut o3 = vec![0.0f32; n * 4];
                            let m = measure(
                                || wall(|| cpu.sample_2d_into(tex, &s, &q, &mut out).unwrap()),
                                || wall(|| cpu.install(|| cpu_stream(&q, &mut o2))),
                                || wall(|| cpu.install(|| cpu_gather_tex(tex, wrap, &q, &mut o3))),
                            );
                            push(
                                format!(
                                    "cpu, {threads} thread{}{tag}",
                                    if threads > 1 { "s" } else { "" }
                                ),
                                "host wall",
                                &m,
                                (if threads == 1 { cpu1_bw } else { cpun_bw }, None),
                                &out,
                                &own,
                            );
                        }
                        if let (Some(b), Some((g32, g8)), false) = (&gb, &gtex, cpu_only) {
                            let gt = if storage == "rgba32float" { g32 } else { g8 };
                            let (stream, gather) = b.bounds(gt, wrap);
                            let m = measure(|| b.ours(gt, &s), &stream, &gather);
                            let got = b.read_results(4);
                            push(
                                format!("gpu kernel{tag}"),
                                b.clock(),
                                &m,
                                gpu_bw,
                                &got,
                                &own,
                            );
                            if bits == 24 {
                                let g = gpu.as_ref().unwrap();
                                let m = measure(
                                    || wall(|| g.sample_2d_into(gt, &s, &q, &mut out).unwrap()),
                                    &stream,
                                    &gather,
                                );
                                push("gpu end-to-end".into(), "host wall", &m, gpu_bw, &out, &own);
                                if let Some(hw) = b.hardware(tex, &s) {
                                    let m = measure(&hw, &stream, &gather);
                                    let got = b.read_results(4);
                                    push(
                                        "gpu hardware sampler".into(),
                                        b.clock(),
                                        &m,
                                        gpu_bw,
                                        &got,
                                        &own,
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let cpu_name = common::cpu_name();
    let date = std::process::Command::new("date")
        .arg("-u")
        .arg("+%Y-%m-%d")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let adapter = gpu
        .as_ref()
        .map_or("none".to_string(), |g| g.adapter().to_string());
    let header = format!(
        "texsample 2D lookup benchmark, {date}: N = {n} queries per row, {SIDE}x{SIDE} texture, {RUNS} runs after a warm-up.\n\
         CPU: {cpu_name}, {} threads. GPU adapter: {adapter}.\n\
         Memory bandwidth as a plain copy reaches it in this run (bytes read + written): CPU {cpu1_bw:.1} GB/s on 1 thread, {cpun_bw:.1} GB/s on all; \
         GPU {:.1} GB/s; the card's data sheet: {}. \"GB/s (uncached bytes)\" counts each query's 8-byte query, 16-byte result and texel footprint once, as if nothing came from a cache, \
         so it can pass 100% of the copy bandwidth where the texture stays in cache (16 MiB here; an H100's L2 holds 50 MB).\n\
         Errors are against the f64 bilinear reconstruction of the float texture (same wrap), so nearest and 8-bit rows \
         show what their shortcut costs; the last column is each row against the f64 reference of its own filter, weights and storage.",
        cpun.threads(),
        gpu_bw.0,
        nominal.as_ref().map_or("not known for this adapter".to_string(), |(b, what)| format!("{b:.0} GB/s ({what})")),
    );
    let md = table(&rows, &header);
    println!("{md}");
    let dir = common::out_dir(quick);
    std::fs::write(dir.join("sample2d.md"), &md).unwrap();
    let meta = [
        ("date", date.clone()),
        ("n", n.to_string()),
        ("cpu", cpu_name),
        ("threads", cpun.threads().to_string()),
        ("adapter", adapter),
        ("cpu_copy_gbps_1_thread", format!("{cpu1_bw}")),
        ("cpu_copy_gbps_all_threads", format!("{cpun_bw}")),
        ("gpu_copy_gbps", format!("{}", gpu_bw.0)),
        (
            "gpu_nominal_gbps",
            nominal
                .as_ref()
                .map_or("unknown".into(), |(b, w)| format!("{b} ({w})")),
        ),
    ];
    std::fs::write(dir.join("sample2d.json"), json(&rows, &meta)).unwrap();
    for workload in ["coherent", "random"] {
        let sel: Vec<&Row> = rows.iter().filter(|r| r.workload == workload).collect();
        plot(
            &sel,
            &dir.join(format!("sample2d-{workload}.svg")),
            &format!("2D lookup, {workload} queries: error vs throughput"),
        );
    }
    eprintln!(
        "wrote {}/sample2d.{{md,json}} and sample2d-{{coherent,random}}.svg in {:.0} s",
        dir.display(),
        started.elapsed().as_secs_f64()
    );
}
