//! 1D and 3D lookups, and procedural textures against their bakes: throughput and error side
//! by side.
//!
//! `cargo bench --bench volume` (N = 2^22 queries per row); `TEXSAMPLE_BENCH_QUICK=1` for 2^18,
//! `TEXSAMPLE_BENCH_CPU_ONLY=1` to leave the GPU rows out.
//! Clock: host wall time, median of 5 runs after a warm-up (min - max), into a preallocated
//! output (`*_into`); GPU rows end to end (upload of the queries, compute, download; textures
//! uploaded once before). Errors: max and
//! RMS absolute error over all channels against the f64 reference of what the row is meant to
//! compute, on the first 2^16 queries of the row.

use glam::{Vec3, Vec4};
use std::time::Instant;
mod common;

use common::{gpu_copy_gbps, nominal_gbps, stats, wall_median, KernelClock, RUNS};
use texsample::prelude::*;
use texsample::Pass;
use texsample::{
    reference, Along, Backend, Bounds, Cpu, Filter, Format, Gpu, Procedural, Sampler, Sampler3d,
    Texture1d, Texture3d, Wrap,
};

const ERR_QUERIES: usize = 1 << 16;

struct Row {
    name: String,
    time: (f64, f64, f64),
    max_err: f64,
    rms_err: f64,
    /// Bytes one query moves if nothing comes from a cache (GPU kernel rows; 0 = not counted).
    bytes: f64,
}

/// Max and RMS of |got - want| over all channels.
fn errors(got: &[Vec4], want: impl Fn(usize) -> glam::DVec4) -> (f64, f64) {
    let n = got.len().min(ERR_QUERIES);
    let (mut max, mut sq) = (0.0f64, 0.0f64);
    for (i, g) in got.iter().take(n).enumerate() {
        let d = (g.as_dvec4() - want(i)).abs();
        max = max.max(d.max_element());
        sq += d.length_squared() / 4.0;
    }
    (max, (sq / n as f64).sqrt())
}

/// A smooth field plus high-frequency detail, like the 2D benchmark's texture.
fn field(p: Vec3) -> Vec4 {
    let s = |a: f32| (a * std::f32::consts::TAU).sin() * 0.5 + 0.5;
    let detail = ((p.x * 97.0).sin() * (p.y * 89.0).sin() * (p.z * 83.0).sin()) * 0.1;
    Vec4::new(
        (s(p.x) * 0.8 + detail).clamp(0.0, 1.0),
        (s(p.y + 0.3) * 0.8 + detail).clamp(0.0, 1.0),
        (s(p.z + 0.6) * 0.8 + detail).clamp(0.0, 1.0),
        1.0,
    )
}

fn volume(side: u32, format: Format) -> Texture3d {
    let mut v = Vec::with_capacity((side * side * side) as usize);
    for z in 0..side {
        for y in 0..side {
            for x in 0..side {
                let c = (Vec3::new(x as f32, y as f32, z as f32) + 0.5) / side as f32;
                v.push(field(c));
            }
        }
    }
    match format {
        Format::Rgba32Float => Texture3d::from_rgba32f(side, side, side, &v).unwrap(),
        _ => {
            let b: Vec<u8> = v
                .iter()
                .flat_map(|c| (*c * 255.0).round().to_array().map(|x| x as u8))
                .collect();
            Texture3d::from_rgba8(side, side, side, &b).unwrap()
        }
    }
}

/// The procedural rows' points: the 3D queries ([-0.5, 1.5]^3) folded into [0, 1]^3, which
/// the bakes span.
fn unit_points(q3: &[Vec3]) -> Vec<Vec3> {
    q3.iter()
        .map(|q| (*q - 0.5 * Vec3::ONE) * 0.5 + 0.5 * Vec3::ONE)
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn rows<B: Backend>(
    b: &B,
    label: &str,
    ramp: &Texture1d,
    vols: &[(Texture3d, String)],
    us: &[f32],
    q3: &[Vec3],
    procs: &[(Procedural, String)],
    bakes: &[(Texture3d, usize, String)],
    out: &mut Vec<Row>,
) {
    let bounds = Bounds::new(Vec3::ZERO, Vec3::ONE);
    // One output buffer for every row, as a caller that streams queries would keep one: the
    // rows time the lookups, not the allocation and first-touch page faults of 64 MiB.
    let mut buf = vec![Vec4::ZERO; us.len()];
    // 1D linear and nearest.
    let t1 = b.upload_1d(ramp).unwrap();
    for filter in Filter::HARDWARE {
        let s = Sampler::new(filter, Wrap::Repeat);
        let time = wall_median(|| b.sample_1d_into(&t1, &s, us, &mut buf).unwrap());
        let got = b.sample_1d(&t1, &s, &us[..ERR_QUERIES]).unwrap();
        let lin = Sampler::new(Filter::Linear, Wrap::Repeat);
        // Error against the f64 linear reconstruction: the trade nearest makes.
        let (max_err, rms_err) = errors(&got, |i| reference::sample_1d(ramp, &lin, us[i]));
        out.push(Row {
            name: format!(
                "{label}: 1D {} {} 4096, repeat",
                filter.name(),
                ramp.format().name()
            ),
            time,
            max_err,
            rms_err,
            bytes: 0.0,
        });
    }
    // 3D nearest and trilinear, clamp and repeat.
    for (vol, vname) in vols {
        let t = b.upload_3d(vol).unwrap();
        for wrap in [Wrap::Repeat, Wrap::Clamp] {
            for filter in Filter::HARDWARE {
                let s = Sampler3d::new(filter, wrap);
                let time = wall_median(|| b.sample_3d_into(&t, &s, q3, &mut buf).unwrap());
                let got = b.sample_3d(&t, &s, &q3[..ERR_QUERIES]).unwrap();
                let lin = Sampler3d::new(Filter::Linear, wrap);
                let (max_err, rms_err) = errors(&got, |i| reference::sample_3d(vol, &lin, q3[i]));
                out.push(Row {
                    name: format!(
                        "{label}: 3D {} {vname}, {}",
                        if filter == Filter::Linear {
                            "trilinear"
                        } else {
                            "nearest"
                        },
                        wrap.name()
                    ),
                    time,
                    max_err,
                    rms_err,
                    bytes: 0.0,
                });
            }
        }
    }
    // Procedural evaluation, and lookups of its bakes, against the f64 procedural.
    let pts = unit_points(q3);
    for (p, pname) in procs {
        let time = wall_median(|| b.procedural_into(p, &pts, &mut buf).unwrap());
        let got = b.procedural(p, &pts[..ERR_QUERIES]).unwrap();
        let (max_err, rms_err) = errors(&got, |i| reference::procedural(p, pts[i]));
        out.push(Row {
            name: format!("{label}: {pname}, evaluated"),
            time,
            max_err,
            rms_err,
            bytes: 0.0,
        });
        for (bake, which, bname) in bakes {
            if procs[*which].1 != *pname {
                continue;
            }
            let t = b.upload_3d(bake).unwrap();
            for filter in Filter::HARDWARE {
                let s = Sampler3d::new(filter, Wrap::Clamp);
                let time = wall_median(|| b.carve_into(&t, &s, bounds, &pts, &mut buf).unwrap());
                let got = b.carve(&t, &s, bounds, &pts[..ERR_QUERIES]).unwrap();
                let (max_err, rms_err) = errors(&got, |i| reference::procedural(p, pts[i]));
                out.push(Row {
                    name: format!("{label}: {pname}, {bname} bake, {} lookup", filter.name()),
                    time,
                    max_err,
                    rms_err,
                    bytes: 0.0,
                });
            }
        }
    }
}

fn texel_bytes(f: Format) -> f64 {
    match f {
        Format::Rgba32Float => 16.0,
        _ => 4.0,
    }
}

/// GPU kernel rows: the 3D lookups and the procedurals on GPU-resident buffers, with the
/// bytes each query moves if nothing came from a cache (16 in, 16 out, the texel footprint), for
/// the bandwidth columns.
fn kernel_rows(
    gpu: &Gpu,
    vols: &[(Texture3d, String)],
    q3: &[Vec3],
    procs: &[(Procedural, String)],
    out: &mut Vec<Row>,
) {
    use wgpu::util::DeviceExt;
    let clock = KernelClock::new(gpu);
    let dev = gpu.device();
    let n = q3.len() as u64;
    let padded: Vec<[f32; 4]> = q3.iter().map(|q| q.extend(0.0).to_array()).collect();
    let qb = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&padded),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let rb = dev.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: n * 16,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let cpu = Cpu::new();
    for (vol, vname) in vols {
        let t = gpu.upload_3d(vol).unwrap();
        for filter in Filter::HARDWARE {
            let s = Sampler3d::new(filter, Wrap::Repeat);
            let time = clock.median(&|enc, tw| {
                gpu.record_sample_3d(
                    Pass::new(enc).with_timestamps(tw),
                    &t,
                    &s,
                    None,
                    &qb,
                    &rb,
                    n,
                )
                .unwrap()
            });
            // Results equal the CPU's (tests/all/volume.rs); the error is the CPU row's.
            let got = cpu.sample_3d(vol, &s, &q3[..ERR_QUERIES]).unwrap();
            let lin = Sampler3d::new(Filter::Linear, Wrap::Repeat);
            let (max_err, rms_err) = errors(&got, |i| reference::sample_3d(vol, &lin, q3[i]));
            out.push(Row {
                name: format!(
                    "gpu kernel ({}): 3D {} {vname}, repeat",
                    clock.name(),
                    if filter == Filter::Linear {
                        "trilinear"
                    } else {
                        "nearest"
                    }
                ),
                time,
                max_err,
                rms_err,
                // 16-byte query and result, and the 2x2x2 or 1 texels.
                bytes: 32.0
                    + texel_bytes(vol.format()) * if filter == Filter::Linear { 8.0 } else { 1.0 },
            });
        }
    }
    let pts = unit_points(q3);
    let padded: Vec<[f32; 4]> = pts.iter().map(|q| q.extend(0.0).to_array()).collect();
    let pb = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&padded),
        usage: wgpu::BufferUsages::STORAGE,
    });
    for (p, pname) in procs {
        let time = clock.median(&|enc, tw| {
            gpu.record_procedural(Pass::new(enc).with_timestamps(tw), p, &pb, &rb, n)
                .unwrap()
        });
        let got = cpu.procedural(p, &pts[..ERR_QUERIES]).unwrap();
        let (max_err, rms_err) = errors(&got, |i| reference::procedural(p, pts[i]));
        out.push(Row {
            name: format!("gpu kernel ({}): {pname}, evaluated", clock.name()),
            time,
            max_err,
            rms_err,
            bytes: 32.0,
        });
    }
}

/// The gather bound of a 3D lookup: a plain parallel pass that reads each query's texels (the
/// 2x2x2 footprint, or the one texel of nearest) and sums them, with the same repeat addressing
/// in f32 and no filtering math and no prefetching; rgba8 texels are summed packed, as u32. Built
/// for AVX2+FMA like the lookup it bounds.
fn gather_bound_3d(vol: &Texture3d, q: &[Vec3], footprint: bool, out: &mut [Vec4]) {
    use rayon::prelude::*;
    #[inline(always)]
    fn chunk<T: Copy + Sync>(
        t: &[T],
        dims: [i32; 3],
        q: &[Vec3],
        o: &mut [Vec4],
        footprint: bool,
        add: impl Fn(Vec4, T) -> Vec4,
    ) {
        let [w, h, d] = dims;
        for (o, q) in o.iter_mut().zip(q) {
            let axis = |u: f32, n: i32, half: f32| {
                let i = ((u * n as f32 - half).floor() as i32).rem_euclid(n);
                (i, if i + 1 == n { 0 } else { i + 1 })
            };
            let half = if footprint { 0.5 } else { 0.0 };
            let (x0, x1) = axis(q.x, w, half);
            let (y0, y1) = axis(q.y, h, half);
            let (z0, z1) = axis(q.z, d, half);
            let at = |x: i32, y: i32, z: i32| t[((z * h + y) * w + x) as usize];
            let mut s = add(Vec4::ZERO, at(x0, y0, z0));
            if footprint {
                for (x, y, z) in [
                    (x1, y0, z0),
                    (x0, y1, z0),
                    (x1, y1, z0),
                    (x0, y0, z1),
                    (x1, y0, z1),
                    (x0, y1, z1),
                    (x1, y1, z1),
                ] {
                    s = add(s, at(x, y, z));
                }
            }
            *o = s;
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn chunk_avx2<T: Copy + Sync>(
        t: &[T],
        dims: [i32; 3],
        q: &[Vec3],
        o: &mut [Vec4],
        footprint: bool,
        add: impl Fn(Vec4, T) -> Vec4,
    ) {
        chunk(t, dims, q, o, footprint, add)
    }
    fn run<T: Copy + Sync>(
        t: &[T],
        dims: [i32; 3],
        q: &[Vec3],
        out: &mut [Vec4],
        footprint: bool,
        add: impl Fn(Vec4, T) -> Vec4 + Sync + Copy,
    ) {
        out.par_chunks_mut(4096)
            .zip(q.par_chunks(4096))
            .for_each(|(o, q)| {
                #[cfg(target_arch = "x86_64")]
                if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                    // SAFETY: the CPU has AVX2 and FMA (checked).
                    unsafe { chunk_avx2(t, dims, q, o, footprint, add) };
                    return;
                }
                chunk(t, dims, q, o, footprint, add)
            });
    }
    let dims = [vol.width() as i32, vol.height() as i32, vol.depth() as i32];
    match vol.format() {
        Format::Rgba32Float => {
            let t: &[Vec4] = bytemuck::cast_slice(vol.as_bytes());
            run(t, dims, q, out, footprint, |s, v| s + v)
        }
        _ => {
            let t: &[u32] = bytemuck::cast_slice(vol.as_bytes());
            run(t, dims, q, out, footprint, |s, v| s + Vec4::splat(v as f32))
        }
    }
}

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let n = if quick { 1 << 18 } else { 1 << 22 };
    let mut rng = fastrand::Rng::with_seed(5);
    let us: Vec<f32> = (0..n).map(|_| rng.f32() * 2.0 - 0.5).collect();
    let q3: Vec<Vec3> = (0..n)
        .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 2.0 - 0.5 * Vec3::ONE)
        .collect();
    let ramp_v: Vec<Vec4> = (0..4096)
        .map(|i| field(Vec3::new(i as f32 / 4096.0, 0.2, 0.7)))
        .collect();
    let ramp = Texture1d::from_rgba32f(4096, &ramp_v).unwrap();
    let side = 128;
    let vols = vec![
        (
            volume(side, Format::Rgba32Float),
            format!("{side}^3 rgba32float (32 MiB)"),
        ),
        (
            volume(side, Format::Rgba8Unorm),
            format!("{side}^3 rgba8unorm (8 MiB)"),
        ),
    ];
    let procs = vec![
        (
            Procedural::noise(8.0, 1),
            "value noise, 8 cells per unit".to_string(),
        ),
        (
            Procedural::stripes(40.0, Along::X),
            "stripes, omega = 40".to_string(),
        ),
        (
            Procedural::checker(4.0),
            "checker, 4 cells per unit".to_string(),
        ),
    ];
    let cpu = Cpu::new();
    let bounds = Bounds::new(Vec3::ZERO, Vec3::ONE);
    let mut bakes = Vec::new();
    let mut bake_notes = Vec::new();
    for (k, res) in [(0usize, 32u32), (0, 128), (1, 128), (2, 128)] {
        let t = Instant::now();
        let v = cpu
            .bake(&procs[k].0, [res; 3], bounds, Format::Rgba32Float)
            .unwrap();
        bake_notes.push(format!(
            "{} at {res}^3 rgba32float: {:.3} s on the CPU",
            procs[k].1,
            t.elapsed().as_secs_f64()
        ));
        bakes.push((v, k, format!("{res}^3")));
    }
    let mut out = Vec::new();
    rows(
        &cpu,
        &cpu.describe(),
        &ramp,
        &vols,
        &us,
        &q3,
        &procs,
        &bakes,
        &mut out,
    );
    // The 3D rows against their gather bound: the two measured alternately (a row run, a bound
    // run, five times after a warm-up of each) on the same threads, so that the machine's
    // drift hits both alike.
    let mut bound_rows = Vec::new();
    let mut gbuf = vec![Vec4::ZERO; q3.len()];
    let mut rbuf = vec![Vec4::ZERO; q3.len()];
    for (vol, vname) in &vols {
        for filter in Filter::HARDWARE {
            let kind = if filter == Filter::Linear {
                "trilinear"
            } else {
                "nearest"
            };
            let s = Sampler3d::new(filter, Wrap::Repeat);
            let linear = filter == Filter::Linear;
            let (mut rt, mut bt) = (Vec::new(), Vec::new());
            for k in 0..=RUNS {
                let t = Instant::now();
                cpu.sample_3d_into(vol, &s, &q3, &mut rbuf).unwrap();
                let r = t.elapsed().as_secs_f64();
                let t = Instant::now();
                cpu.install(|| gather_bound_3d(vol, &q3, linear, &mut gbuf));
                let b = t.elapsed().as_secs_f64();
                if k > 0 {
                    rt.push(r);
                    bt.push(b);
                }
            }
            bound_rows.push((
                format!("3D {kind} {vname}, repeat"),
                stats(rt).median,
                stats(bt).median,
            ));
        }
    }
    let mut adapter = "none".to_string();
    let mut gpu_bw = (f64::NAN, None);
    let cpu_only = common::flag("TEXSAMPLE_BENCH_CPU_ONLY");
    if let Some(gpu) = (!cpu_only).then(Gpu::new).and_then(Result::ok) {
        adapter = gpu.adapter().to_string();
        gpu_bw = (gpu_copy_gbps(&gpu), nominal_gbps(&gpu.adapter().name));
        kernel_rows(&gpu, &vols, &q3, &procs, &mut out);
        rows(
            &gpu,
            "gpu end-to-end",
            &ramp,
            &vols,
            &us,
            &q3,
            &procs,
            &bakes,
            &mut out,
        );
    }
    let mut md = format!(
        "Volume and procedural benchmark: N = {n} queries per row; 1D: 4096 rgba32float texels, u uniform in [-0.5, 1.5]; \
         3D: 128^3 volumes of a smooth field plus detail, queries uniform in [-0.5, 1.5]^3; procedural and bakes: points uniform in [0, 1]^3 (the bakes span it, clamp). \
         GPU adapter: {adapter}. Host wall time, median of {RUNS} after a warm-up (min - max). \
         Errors on the first {ERR_QUERIES} queries, all channels, against f64: lookups against the linear (trilinear) reconstruction of the same texels \
         (so nearest rows show what nearest gives up), procedural rows and bakes against the f64 procedural.\n\
         GPU kernel rows: GB/s of the bytes each query moves if nothing came from a cache (16-byte query and result, \
         the texel footprint), and that as a fraction of the GPU's memory bandwidth as a plain copy kernel reaches it in this run \
         ({:.1} GB/s read + written) and of the card's data sheet ({}); above 100% means caches served part of it (a 128^3 rgba32float volume is 32 MiB).\n\n\
         | what | Mq/s | min - max | max error | RMS error | GB/s (uncached) | % copy bw / % data sheet |\n|---|---:|---:|---:|---:|---:|---:|\n",
        gpu_bw.0,
        gpu_bw.1.as_ref().map_or("not known for this adapter".to_string(), |(b, w): &(f64, String)| format!("{b:.0} GB/s, {w}"))
    );
    let mut json = String::from("[\n");
    for (i, r) in out.iter().enumerate() {
        let (med, lo, hi) = r.time;
        let gbps = n as f64 / med * r.bytes / 1e9;
        let (bw, sheet) = if r.bytes > 0.0 {
            (
                format!("{gbps:.1}"),
                format!(
                    "{:.1}% / {}",
                    100.0 * gbps / gpu_bw.0,
                    gpu_bw.1.as_ref().map_or("-".to_string(), |(b, _)| format!(
                        "{:.1}%",
                        100.0 * gbps / b
                    ))
                ),
            )
        } else {
            ("-".into(), "-".into())
        };
        md.push_str(&format!(
            "| {} | {:.1} | {:.1} - {:.1} | {:.1e} | {:.1e} | {bw} | {sheet} |\n",
            r.name,
            n as f64 / med / 1e6,
            n as f64 / hi / 1e6,
            n as f64 / lo / 1e6,
            r.max_err,
            r.rms_err
        ));
        json.push_str(&format!(
            "  {{\"what\": {:?}, \"mqps\": {:.3}, \"mqps_min\": {:.3}, \"mqps_max\": {:.3}, \"max_err\": {:e}, \"rms_err\": {:e}, \"bytes_per_query\": {}, \"gpu_copy_gbps\": {}}}{}\n",
            r.name,
            n as f64 / med / 1e6,
            n as f64 / hi / 1e6,
            n as f64 / lo / 1e6,
            r.max_err,
            r.rms_err,
            r.bytes,
            if gpu_bw.0.is_finite() { format!("{}", gpu_bw.0) } else { "null".into() },
            if i + 1 < out.len() { "," } else { "" }
        ));
    }
    json.push_str("]\n");
    md.push_str(
        "\nCPU 3D rows against the gather bound (a plain parallel pass reading the same texels, \
         2x2x2 or 1, and summing them; same threads, AVX2 build, no prefetch), the row and the bound \
         timed alternately, five each after a warm-up (so the row figures here are their own runs):\n\n\
         | row | row Mq/s | gather bound Mq/s | row / bound |\n|---|---:|---:|---:|\n",
    );
    for (name, row, bound) in &bound_rows {
        md.push_str(&format!(
            "| {name} | {:.1} | {:.1} | {:.0}% |\n",
            n as f64 / row / 1e6,
            n as f64 / bound / 1e6,
            100.0 * bound / row
        ));
    }
    md.push_str(&format!("\nBake cost (once): {}.\n", bake_notes.join("; ")));
    println!("{md}");
    let dir = common::out_dir(quick).display().to_string();
    std::fs::write(format!("{dir}/volume.md"), md).unwrap();
    std::fs::write(format!("{dir}/volume.json"), json).unwrap();
}
