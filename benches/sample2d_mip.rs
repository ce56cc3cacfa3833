//! Mip-mapped 2D lookups on a minifying workload: a checkerboard plane receding to the horizon,
//! one query per pixel with its screen derivatives (`tests/all/common/plane.rs`). Rows: bilinear
//! without mips, nearest-mip bilinear, trilinear, anisotropic 4 and 16, on the CPU (all
//! threads) and the GPU (end to end: query upload, compute, download); each with its
//! throughput and its RMS error against the supersampled f64 integral of the pixel's footprint
//! (the pixels whose footprint is at most 128 texels long, every 16th of them), plus the cost
//! of building the chain on each backend.
//!
//! `cargo bench --bench sample2d_mip` (a 1920x1080 view: 2.07 M queries a row);
//! `TEXSAMPLE_BENCH_QUICK=1` for 640x360 (results under `target/bench-quick/`);
//! `TEXSAMPLE_BENCH_CPU_ONLY=1` to leave the GPU out. Clock: host wall time, median of 5 runs
//! after a warm-up (min - max), into a preallocated output.

mod common;
#[path = "../tests/all/common/plane.rs"]
mod plane;

use common::{stats, wall, wall_median, RUNS};
use plane::{checkerboard, Plane};
use std::fmt::Write as _;
use texsample::prelude::*;
use texsample::{Cpu, Filter, Format, Gpu, GradQuery, MipChain2d, MipQueries, MipSampler};
use texsample::{Sampler, Texture2d, Wrap};

const SIZE: u32 = 1024;
const CHECK: u32 = 32;
const SUPER: u32 = 32;
const MAX_FOOTPRINT: f32 = 128.0;

struct Row {
    backend: &'static str,
    method: String,
    mqps: (f64, f64, f64),
    rms: f64,
}

/// What one row runs: no mips, or a mip sampler.
#[derive(Clone, Copy)]
enum Method {
    Bilinear,
    Mip(Filter, u32),
}

impl Method {
    fn name(self) -> String {
        match self {
            Method::Bilinear => "bilinear, no mips".into(),
            Method::Mip(Filter::Nearest, _) => "nearest mip, bilinear".into(),
            Method::Mip(_, 1) => "trilinear".into(),
            Method::Mip(_, k) => format!("aniso {k}"),
        }
    }
}

/// Runs `m` on backend `b` over all queries: throughput (M queries/s) and the red channel.
fn run<B: Backend>(
    b: &B,
    base: &Texture2d,
    chain: &MipChain2d,
    s: &Sampler,
    m: Method,
    q: &[GradQuery],
) -> ((f64, f64, f64), Vec<f32>) {
    let ch = base.format().channels();
    let mut out = vec![0.0f32; q.len() * ch];
    let mq = q.len() as f64 / 1e6;
    let t = match m {
        Method::Bilinear => {
            let t = b.upload_2d(base).unwrap();
            let uv: Vec<glam::Vec2> = q.iter().map(|g| g.uv).collect();
            b.sample_2d_into(&t, s, &uv, &mut out).unwrap();
            wall_median(|| b.sample_2d_into(&t, s, &uv, &mut out).unwrap())
        }
        Method::Mip(f, k) => {
            let t = b.upload_mip_2d(chain).unwrap();
            let ms = MipSampler::new(*s).with_mip_filter(f).with_max_aniso(k);
            let qq = MipQueries::Grad(q);
            b.sample_2d_mip_into(&t, &ms, qq, &mut out).unwrap();
            wall_median(|| b.sample_2d_mip_into(&t, &ms, qq, &mut out).unwrap())
        }
    };
    let red = out.chunks_exact(ch).map(|c| c[0]).collect();
    ((mq / t.0, mq / t.2, mq / t.1), red)
}

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let cpu_only = common::flag("TEXSAMPLE_BENCH_CPU_ONLY");
    let (w, h) = if quick { (640, 360) } else { (1920, 1080) };
    let plane = Plane {
        width: w,
        height: h,
        pitch_deg: 10.0,
        fov_deg: 60.0,
        uv_per_unit: 0.125,
    };
    let (px, q) = plane.queries();
    // Error pixels: every 16th whose footprint the reference resolves.
    let err_at: Vec<usize> = (0..q.len())
        .step_by(16)
        .filter(|&i| Plane::major_texels(&q[i], SIZE) <= MAX_FOOTPRINT)
        .collect();
    let cpu = Cpu::new();
    let gpu = if cpu_only { None } else { Gpu::new().ok() };
    let mut md = String::new();
    let mut json = String::from("{\n  \"rows\": [\n");
    writeln!(
        md,
        "Plane at 10 deg pitch, {w}x{h} view, {} queries (one a pixel that sees the plane), {SIZE}^2 checkerboard ({CHECK}-texel checks), repeat; RMS error on {} pixels (every 16th with a footprint <= {MAX_FOOTPRINT} texels) against the {SUPER}x{SUPER}-supersampled f64 footprint integral. CPU: {}; GPU: {}.\n",
        q.len(),
        err_at.len(),
        cpu.describe(),
        gpu.as_ref().map_or("not measured".into(), |g| g.describe()),
    )
    .unwrap();
    let mut rows: Vec<Row> = Vec::new();
    for format in [Format::Rgba8Unorm, Format::Rgba32Float] {
        let base = match format {
            Format::Rgba32Float => {
                let c = checkerboard(SIZE, CHECK);
                let v: Vec<glam::Vec4> = (0..SIZE * SIZE)
                    .map(|i| glam::Vec4::splat(c.texel(i % SIZE, i / SIZE).unwrap().x))
                    .collect();
                Texture2d::from_rgba32f(SIZE, SIZE, &v).unwrap()
            }
            _ => {
                let c = checkerboard(SIZE, CHECK);
                let b: Vec<u8> = (0..SIZE * SIZE)
                    .flat_map(|i| [(c.texel(i % SIZE, i / SIZE).unwrap().x * 255.0) as u8; 4])
                    .collect();
                Texture2d::from_rgba8(SIZE, SIZE, &b).unwrap()
            }
        };
        let s = Sampler::new(Filter::Linear, Wrap::Repeat);
        let err_px: Vec<usize> = err_at.iter().map(|&i| px[i]).collect();
        let exact = plane.reference(&base, &s, SUPER, &err_px);
        // The chain's cost: median of RUNS builds on each backend.
        let cpu_build = stats(
            (0..RUNS)
                .map(|_| wall(|| drop(cpu.mip_chain_2d(&base).unwrap())))
                .collect(),
        );
        let chain = cpu.mip_chain_2d(&base).unwrap();
        writeln!(
            md,
            "{}: chain of {} levels, {} bytes ({:.3}x the base); built on the CPU in {:.2} ms{}.\n",
            format.name(),
            chain.levels().len(),
            chain.bytes(),
            chain.bytes() as f64 / base.as_bytes().len() as f64,
            cpu_build.median * 1e3,
            gpu.as_ref().map_or(String::new(), |g| {
                g.mip_chain_2d(&base).unwrap();
                let t = stats(
                    (0..RUNS)
                        .map(|_| wall(|| drop(g.mip_chain_2d(&base).unwrap())))
                        .collect(),
                );
                format!(
                    ", on the GPU in {:.2} ms (levels read back)",
                    t.median * 1e3
                )
            })
        )
        .unwrap();
        let methods = [
            Method::Bilinear,
            Method::Mip(Filter::Nearest, 1),
            Method::Mip(Filter::Linear, 1),
            Method::Mip(Filter::Linear, 4),
            Method::Mip(Filter::Linear, 16),
        ];
        for m in methods {
            let mut go = |backend: &'static str, (t, red): ((f64, f64, f64), Vec<f32>)| {
                let sq: f64 = err_at
                    .iter()
                    .zip(&exact)
                    .map(|(&i, e)| (red[i] as f64 - e).powi(2))
                    .sum();
                let rms = (sq / err_at.len() as f64).sqrt();
                rows.push(Row {
                    backend,
                    method: format!("{} {}", format.name(), m.name()),
                    mqps: t,
                    rms,
                });
            };
            go("cpu", run(&cpu, &base, &chain, &s, m, &q));
            if let Some(g) = &gpu {
                go("gpu end-to-end", run(g, &base, &chain, &s, m, &q));
            }
        }
    }
    writeln!(
        md,
        "| backend | storage, method | M queries/s (min - max) | RMS error |"
    )
    .unwrap();
    writeln!(md, "|---|---|---:|---:|").unwrap();
    for (i, r) in rows.iter().enumerate() {
        writeln!(
            md,
            "| {} | {} | {:.1} ({:.1} - {:.1}) | {:.4} |",
            r.backend, r.method, r.mqps.0, r.mqps.1, r.mqps.2, r.rms
        )
        .unwrap();
        writeln!(
            json,
            "    {{\"backend\": \"{}\", \"method\": \"{}\", \"mqps_median\": {:.3}, \"mqps_min\": {:.3}, \"mqps_max\": {:.3}, \"rms_err\": {:.6}}}{}",
            r.backend,
            r.method,
            r.mqps.0,
            r.mqps.1,
            r.mqps.2,
            r.rms,
            if i + 1 < rows.len() { "," } else { "" }
        )
        .unwrap();
    }
    json.push_str("  ]\n}\n");
    print!("{md}");
    let dir = common::out_dir(quick);
    std::fs::write(dir.join("sample2d_mip.md"), &md).unwrap();
    std::fs::write(dir.join("sample2d_mip.json"), &json).unwrap();
    plot(&rows, &dir.join("sample2d_mip.svg"));
    eprintln!("wrote {}/sample2d_mip.{{md,json,svg}}", dir.display());
}

/// RMS error against throughput, one point a row, labelled; lower right is better.
fn plot(rows: &[Row], path: &std::path::Path) {
    use plotters::prelude::*;
    let (tmax, emax) = rows.iter().fold((0.0f64, 0.0f64), |(t, e), r| {
        (t.max(r.mqps.0), e.max(r.rms))
    });
    let (tmin, emin) = rows.iter().fold((f64::MAX, f64::MAX), |(t, e), r| {
        (t.min(r.mqps.0), e.min(r.rms))
    });
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).unwrap();
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Minified plane: error vs throughput (mips, trilinear, anisotropic)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (tmin * 0.6..tmax * 3.0).log_scale(),
            (emin * 0.6..emax * 1.6).log_scale(),
        )
        .unwrap();
    chart
        .configure_mesh()
        .x_desc("M queries per second (log)")
        .y_desc("RMS error vs supersampled footprint integral (log)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .unwrap();
    for r in rows {
        let c = if r.backend == "cpu" { BLUE } else { GREEN };
        let style = if r.method.starts_with("rgba8") {
            c.stroke_width(2)
        } else {
            c.filled()
        };
        let p = (r.mqps.0, r.rms);
        chart
            .draw_series(std::iter::once(Circle::new(p, 4, style)))
            .unwrap();
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{} {}", r.backend, r.method),
                (p.0 * 1.05, p.1),
                ("sans-serif", 11).into_font(),
            )))
            .unwrap();
    }
    root.present().unwrap();
}
