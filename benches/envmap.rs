//! Environment maps, speed and error side by side: cube-map lookups (nearest, bilinear,
//! seamless bilinear) on two workloads and two storage formats, and sphere-map lookups.
//!
//! `cargo bench --bench envmap` (N = 2^22 directions per row); `TEXSAMPLE_BENCH_QUICK=1` for
//! 2^18; `TEXSAMPLE_BENCH_CPU_ONLY=1` drops the GPU rows. Writes `bench-results/envmap.{md,json}`
//! (quick mode: `target/bench-quick/`).
//!
//! Workloads: `latlong` turns the cube map into a latitude-longitude panorama of sqrt(N) x sqrt(N)
//! pixels (one direction per pixel, row by row: neighbours about one texel apart at the equator,
//! as a bake or a skybox render produces them); `random`, directions uniform in [-1, 1]^3.
//! Faces: 512 x 512 (rgba32float 24 MiB, rgba8unorm 6 MiB), a smooth field plus seeded detail.
//!
//! Clocks: CPU rows and "gpu end-to-end", host wall time of the whole call into a preallocated
//! output; "gpu kernel", GPU timestamps around the pass on GPU-resident buffers where the adapter
//! has them (else submit-and-wait wall time; the row says which). Median of 5 after a warm-up.
//!
//! Error, on every (N / 2^16)-th direction of the row, all channels: against the f64 seamless
//! bilinear lookup of the rgba32float faces (the continuous reconstruction), so nearest,
//! non-seamless and rgba8 rows show what their shortcut costs; and against the f64 reference
//! of the row's own mode and storage.
//!
//! Gather bound (CPU rows): a plain parallel pass on the same threads that picks the face by
//! the major axis, reads the same texel footprint (2x2, or 1 for nearest) clamped to the face and
//! sums it, no filtering math, no prefetch, compiled for the same target features; timed
//! alternately with the row. GPU kernel rows: GB/s of the bytes each query moves if nothing came
//! from a cache, against the GPU's copy bandwidth measured in this run and its data sheet.

mod common;

use common::{cpu_copy_gbps, gpu_copy_gbps, nominal_gbps, stats, wall, KernelClock, Stats, RUNS};
use glam::{DVec4, Vec3, Vec4};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::time::Instant;
use texsample::prelude::*;
use texsample::Pass;
use texsample::{
    reference, Backend, Cpu, Filter, Format, Gpu, GpuTextureCube, Texture2d, TextureCube,
};

const SIDE: u32 = 512;
const ERR_QUERIES: usize = 1 << 16;

/// Seconds of the row (stats) and the median of bound / row over runs timed alternately.
fn measure(
    mut row: impl FnMut() -> f64,
    mut bound: Option<&mut dyn FnMut() -> f64>,
) -> (Stats, f64) {
    row();
    if let Some(b) = bound.as_mut() {
        b();
    }
    let (mut t, mut f) = (Vec::new(), Vec::new());
    for _ in 0..RUNS {
        if let Some(b) = bound.as_mut() {
            let g = b();
            let r = row();
            t.push(r);
            f.push(g / r);
        } else {
            t.push(row());
        }
    }
    let frac = if f.is_empty() {
        f64::NAN
    } else {
        stats(f).median
    };
    (stats(t), frac)
}

// ---------------------------------------------------------------- workloads

/// One face: a smooth field plus seeded high-frequency detail, in [0, 1].
fn face_texels(face: u32) -> Vec<Vec4> {
    let mut rng = fastrand::Rng::with_seed(100 + face as u64);
    (0..SIDE * SIDE)
        .map(|k| {
            let (x, y) = (
                (k % SIDE) as f32 / SIDE as f32,
                (k / SIDE) as f32 / SIDE as f32,
            );
            let f = face as f32;
            let smooth = Vec4::new(
                0.5 + 0.4 * (6.0 * x + f).sin() * (4.0 * y).cos(),
                0.5 + 0.4 * (5.0 * y - f).sin(),
                x * y,
                0.5 + 0.3 * (9.0 * (x + y) + f).cos(),
            );
            let detail = Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()) - 0.5;
            (smooth + 0.1 * detail).clamp(Vec4::ZERO, Vec4::ONE)
        })
        .collect()
}

fn cube(format: Format) -> TextureCube {
    TextureCube::from_faces(std::array::from_fn(|i| {
        let t = face_texels(i as u32);
        match format {
            Format::Rgba32Float => Texture2d::from_rgba32f(SIDE, SIDE, &t).unwrap(),
            _ => {
                let b: Vec<u8> = t
                    .iter()
                    .flat_map(|c| c.to_array().map(|x| (x * 255.0).round() as u8))
                    .collect();
                Texture2d::from_rgba8(SIDE, SIDE, &b).unwrap()
            }
        }
    }))
    .unwrap()
}

/// The view directions of a side x side latitude-longitude panorama, row by row.
fn latlong(side: usize) -> Vec<Vec3> {
    let mut v = Vec::with_capacity(side * side);
    for j in 0..side {
        let theta = std::f32::consts::PI * (j as f32 + 0.5) / side as f32;
        for i in 0..side {
            let phi = 2.0 * std::f32::consts::PI * (i as f32 + 0.5) / side as f32;
            v.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    v
}

fn random_dirs(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n)
        .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 2.0 - Vec3::ONE)
        .collect()
}

// ---------------------------------------------------------------- CPU gather bound

/// The footprint of each direction on its face, summed: face by the major axis (first of z, y,
/// x on ties), coordinates sc / |ma|, indices clamped to the face, no weights.
#[inline(always)]
fn gather_chunk<T: Copy>(
    faces: &[&[T]; 6],
    d: &[Vec3],
    o: &mut [Vec4],
    linear: bool,
    add: &impl Fn(Vec4, T) -> Vec4,
) {
    let n = SIDE as i32;
    let half = if linear { 0.5 } else { 0.0 };
    for (o, d) in o.iter_mut().zip(d) {
        let a = d.abs();
        let (f, sc, tc, ma) = if a.z >= a.x && a.z >= a.y {
            (if d.z >= 0.0 { 4 } else { 5 }, d.x, -d.y, a.z)
        } else if a.y >= a.x {
            (if d.y >= 0.0 { 2 } else { 3 }, d.x, d.z, a.y)
        } else {
            (if d.x >= 0.0 { 0 } else { 1 }, d.z, -d.y, a.x)
        };
        let inv = 0.5 / ma;
        let x = ((sc * inv + 0.5) * n as f32 - half).floor() as i32;
        let y = ((tc * inv + 0.5) * n as f32 - half).floor() as i32;
        let t = faces[f];
        let at = |x: i32, y: i32| t[(y.clamp(0, n - 1) * n + x.clamp(0, n - 1)) as usize];
        let mut s = add(Vec4::ZERO, at(x, y));
        if linear {
            s = add(add(add(s, at(x + 1, y)), at(x, y + 1)), at(x + 1, y + 1));
        }
        *o = s;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.1,sse4.2")]
unsafe fn gather_chunk_avx2<T: Copy>(
    faces: &[&[T]; 6],
    d: &[Vec3],
    o: &mut [Vec4],
    linear: bool,
    add: &impl Fn(Vec4, T) -> Vec4,
) {
    gather_chunk(faces, d, o, linear, add)
}

fn gather<T: Copy + Sync>(
    faces: &[&[T]; 6],
    d: &[Vec3],
    out: &mut [Vec4],
    linear: bool,
    add: impl Fn(Vec4, T) -> Vec4 + Sync,
) {
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    out.par_chunks_mut(4096)
        .zip(d.par_chunks(4096))
        .for_each(|(o, d)| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: AVX2 and FMA were detected above.
                unsafe { gather_chunk_avx2(faces, d, o, linear, &add) };
                return;
            }
            gather_chunk(faces, d, o, linear, &add)
        });
}

/// The gather bound over `cube`'s own storage (rgba8 texels summed packed, as u32).
fn gather_cube(cube: &TextureCube, d: &[Vec3], out: &mut [Vec4], linear: bool) {
    use texsample::CubeFace;
    let bytes = CubeFace::ALL.map(|f| cube.face(f).as_bytes());
    if cube.format() == Format::Rgba32Float {
        let f = bytes.map(bytemuck::cast_slice::<u8, Vec4>);
        gather(&f, d, out, linear, |s, t| s + t);
    } else {
        let f = bytes.map(bytemuck::cast_slice::<u8, u32>);
        gather(&f, d, out, linear, |s, t| s + Vec4::splat(t as f32));
    }
}

// ---------------------------------------------------------------- rows

struct Row {
    workload: &'static str,
    storage: &'static str,
    mode: &'static str,
    variant: String,
    clock: &'static str,
    mqps: Stats,
    frac_gather: f64,
    /// Bytes per query if nothing came from a cache, and the device's copy GB/s (GPU kernel rows).
    bytes: f64,
    copy_gbps: f64,
    max_err: f64,
    rms_err: f64,
    own_max: f64,
}

fn errors(got: &[Vec4], ideal: &[DVec4], own: &[DVec4]) -> (f64, f64, f64) {
    let (mut max, mut sq, mut own_max) = (0.0f64, 0.0f64, 0.0f64);
    for ((g, i), o) in got.iter().zip(ideal).zip(own) {
        let g = g.as_dvec4();
        let e = (g - *i).abs();
        max = max.max(e.max_element());
        sq += e.dot(e);
        own_max = own_max.max((g - *o).abs().max_element());
    }
    (max, (sq / (4 * ideal.len()) as f64).sqrt(), own_max)
}

const MODES: [(&str, Filter, bool); 3] = [
    ("nearest", Filter::Nearest, false),
    ("bilinear", Filter::Linear, false),
    ("seamless bilinear", Filter::Linear, true),
];

/// GPU-resident directions and results for the kernel rows.
struct GpuBufs {
    dirs: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
    n: u64,
}

impl GpuBufs {
    fn new(gpu: &Gpu, d: &[Vec3]) -> Self {
        use wgpu::util::DeviceExt;
        use wgpu::BufferUsages as U;
        let dev = gpu.device();
        let padded: Vec<[f32; 4]> = d.iter().map(|v| v.extend(0.0).to_array()).collect();
        let n = d.len() as u64;
        let mk = |usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: n * 16,
                usage,
                mapped_at_creation: false,
            })
        };
        GpuBufs {
            dirs: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("dirs"),
                contents: bytemuck::cast_slice(&padded),
                usage: U::STORAGE,
            }),
            results: mk(U::STORAGE | U::COPY_SRC),
            readback: mk(U::MAP_READ | U::COPY_DST),
            n,
        }
    }

    fn read(&self, gpu: &Gpu, count: usize) -> Vec<Vec4> {
        let mut enc = gpu.device().create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(&self.results, 0, &self.readback, 0, self.n * 16);
        gpu.queue().submit([enc.finish()]);
        let w = gpu.read_buffer(&self.readback).unwrap();
        bytemuck::cast_slice::<u32, f32>(&w)
            .chunks_exact(4)
            .take(count)
            .map(Vec4::from_slice)
            .collect()
    }
}

/// A two-step row (sphere map, cube mirror): time, max and RMS error against `ideal` (the first
/// `ERR_QUERIES` queries).
fn two_step_row(
    b: &dyn Fn(&mut [Vec4]),
    n: usize,
    ideal: &[DVec4],
    name: String,
) -> (String, Stats, f64, f64) {
    let mut got = vec![Vec4::ZERO; n];
    let (t, _) = measure(|| wall(|| b(&mut got)), None);
    let (max, rms, _) = errors(&got[..ERR_QUERIES], ideal, ideal);
    (name, t, max, rms)
}

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let cpu_only = common::flag("TEXSAMPLE_BENCH_CPU_ONLY");
    let side = if quick { 512 } else { 2048 };
    let n = side * side;
    let started = Instant::now();
    let cubes = [
        ("rgba32float", cube(Format::Rgba32Float)),
        ("rgba8unorm", cube(Format::Rgba8Unorm)),
    ];
    let cpu1 = Cpu::with_threads(1).unwrap();
    let cpun = Cpu::new();
    let gpu = (!cpu_only).then(Gpu::new).and_then(Result::ok);
    let clock = gpu.as_ref().map(KernelClock::new);
    let gcubes: Option<Vec<GpuTextureCube>> = gpu.as_ref().map(|g| {
        cubes
            .iter()
            .map(|(_, c)| g.upload_cube(c).unwrap())
            .collect()
    });
    let cpu1_bw = cpu1.install(cpu_copy_gbps);
    let cpun_bw = cpun.install(cpu_copy_gbps);
    let nominal = gpu.as_ref().and_then(|g| nominal_gbps(&g.adapter().name));
    let gpu_bw = gpu.as_ref().map_or(f64::NAN, gpu_copy_gbps);
    let none = Vec4::ZERO;
    let mut rows: Vec<Row> = Vec::new();
    let mut out = vec![Vec4::ZERO; n];
    let mut bound_out = vec![Vec4::ZERO; n];
    for (workload, dirs) in [("latlong", latlong(side)), ("random", random_dirs(n, 3))] {
        let stride = n / ERR_QUERIES;
        let e: Vec<Vec3> = dirs.iter().step_by(stride).copied().collect();
        let ideal: Vec<DVec4> = e
            .par_iter()
            .map(|d| reference::sample_cube(&cubes[0].1, Filter::Linear, true, none, *d))
            .collect();
        let bufs = gpu.as_ref().map(|g| GpuBufs::new(g, &dirs));
        for (ci, (storage, cube)) in cubes.iter().enumerate() {
            for (mode, filter, seamless) in MODES {
                let own: Vec<DVec4> = e
                    .par_iter()
                    .map(|d| reference::sample_cube(cube, filter, seamless, none, *d))
                    .collect();
                let linear = filter == Filter::Linear;
                let texel = if *storage == "rgba32float" { 16.0 } else { 4.0 };
                let bytes = 32.0 + texel * if linear { 4.0 } else { 1.0 };
                let mut push = |variant: String,
                                clock: &'static str,
                                (t, fg): (Stats, f64),
                                got: &[Vec4],
                                bw: f64| {
                    let sampled: Vec<Vec4> = got.iter().step_by(stride).copied().collect();
                    let (max_err, rms_err, own_max) = errors(&sampled, &ideal, &own);
                    let r = Row {
                        workload,
                        storage,
                        mode,
                        variant,
                        clock,
                        mqps: Stats {
                            median: n as f64 / t.median / 1e6,
                            min: n as f64 / t.max / 1e6,
                            max: n as f64 / t.min / 1e6,
                        },
                        frac_gather: fg,
                        bytes,
                        copy_gbps: bw,
                        max_err,
                        rms_err,
                        own_max,
                    };
                    eprintln!(
                        "{:>5.0}s {workload} {storage} {mode} {:<22} {:>7.1} Mq/s  {:>4.0}% gather  max err {:.1e}  own {:.1e}",
                        started.elapsed().as_secs_f64(), r.variant, r.mqps.median, 100.0 * r.frac_gather, r.max_err, r.own_max
                    );
                    rows.push(r);
                };
                for (cpu, bw) in [(&cpu1, cpu1_bw), (&cpun, cpun_bw)] {
                    let m = measure(
                        || {
                            wall(|| {
                                cpu.sample_cube_into(cube, filter, seamless, none, &dirs, &mut out)
                                    .unwrap()
                            })
                        },
                        Some(&mut || {
                            wall(|| {
                                cpu.install(|| gather_cube(cube, &dirs, &mut bound_out, linear))
                            })
                        }),
                    );
                    let t = cpu.threads();
                    push(
                        format!("cpu, {t} thread{}", if t > 1 { "s" } else { "" }),
                        "host wall",
                        m,
                        &out,
                        bw,
                    );
                }
                if let (Some(g), Some(clock), Some(gc), Some(b)) = (&gpu, &clock, &gcubes, &bufs) {
                    let gc = &gc[ci];
                    let m = measure(
                        || {
                            clock.seconds(&|enc, tw| {
                                g.record_sample_cube(
                                    Pass::new(enc).with_timestamps(tw),
                                    gc,
                                    filter,
                                    seamless,
                                    none,
                                    &b.dirs,
                                    &b.results,
                                    b.n,
                                )
                                .unwrap()
                            })
                        },
                        None,
                    );
                    let got = b.read(g, n);
                    push("gpu kernel".into(), clock.name(), m, &got, gpu_bw);
                    let m = measure(
                        || {
                            wall(|| {
                                g.sample_cube_into(gc, filter, seamless, none, &dirs, &mut out)
                                    .unwrap()
                            })
                        },
                        None,
                    );
                    push("gpu end-to-end".into(), "host wall", m, &out, gpu_bw);
                }
            }
        }
    }
    // Sphere maps: the lit sphere (parallel view) and the mirror ball (view-dependent), bilinear,
    // uv on the backend then a clamped 2D lookup; error against f64 uv + f64 bilinear.
    let sphere = cubes[0].1.face(texsample::CubeFace::PosZ).clone();
    let normals = random_dirs(n, 7);
    let views = random_dirs(n, 8);
    let mut sphere_rows = Vec::new();
    let s = texsample::Sampler::new(Filter::Linear, texsample::Wrap::Clamp);
    for (label, v) in [
        ("sphere map bilinear, parallel view (lit sphere)", None),
        (
            "sphere map bilinear, view-dependent (mirror ball)",
            Some(&views[..]),
        ),
    ] {
        let ideal: Vec<DVec4> = (0..ERR_QUERIES)
            .into_par_iter()
            .map(|i| {
                let uv = reference::sphere_uv(normals[i], v.map(|v| v[i]));
                reference::sample_2d(&sphere, &s, uv.as_vec2())
            })
            .collect();
        let mut one = |b: &dyn Fn(&mut [Vec4]), name: String| {
            sphere_rows.push(two_step_row(b, n, &ideal, format!("{name}: {label}")));
        };
        one(
            &|o| {
                cpun.sphere_lookup_into(&sphere, Filter::Linear, &normals, v, o)
                    .unwrap()
            },
            cpun.describe(),
        );
        if let Some(g) = &gpu {
            let gs = g.upload_2d(&sphere).unwrap();
            one(
                &|o| {
                    g.sphere_lookup_into(&gs, Filter::Linear, &normals, v, o)
                        .unwrap()
                },
                "gpu end-to-end".into(),
            );
        }
    }
    // Mirror objects with the cube map: reflect (normal, view) pairs, then a seamless bilinear
    // lookup; error against f64 reflection (of the f32 normalized normal's formula, in f64) and the
    // f64 seamless lookup.
    {
        let c = &cubes[0].1;
        let ideal: Vec<DVec4> = (0..ERR_QUERIES)
            .into_par_iter()
            .map(|i| {
                let (nn, vv) = (normals[i].as_dvec3(), views[i].as_dvec3());
                let nn = nn / nn.length();
                let r = vv - 2.0 * nn.dot(vv) * nn;
                reference::sample_cube(c, Filter::Linear, true, none, r.as_vec3())
            })
            .collect();
        let label = "cube mirror (reflect, then seamless bilinear), rgba32float";
        let mut one = |b: &dyn Fn(&mut [Vec4]), name: String| {
            sphere_rows.push(two_step_row(b, n, &ideal, format!("{name}: {label}")));
        };
        one(
            &|o| {
                cpun.mirror_cube_into(c, Filter::Linear, true, none, &normals, &views, o)
                    .unwrap()
            },
            cpun.describe(),
        );
        if let (Some(g), Some(gc)) = (&gpu, &gcubes) {
            one(
                &|o| {
                    g.mirror_cube_into(&gc[0], Filter::Linear, true, none, &normals, &views, o)
                        .unwrap()
                },
                "gpu end-to-end".into(),
            );
        }
    }
    // Coordinate error against f64 over the random directions.
    let dirs = random_dirs(n, 3);
    let cc = cpun.cube_coords(&dirs).unwrap();
    let mut st_err = 0.0f64;
    for (c, d) in cc.iter().zip(&dirs) {
        let (_, s, t) = reference::cube_face(*d);
        st_err = st_err
            .max((c.s as f64 - s).abs())
            .max((c.t as f64 - t).abs());
    }

    let cpu_name = common::cpu_name();
    let adapter = gpu
        .as_ref()
        .map_or("none".to_string(), |g| g.adapter().to_string());
    let mut md = String::new();
    writeln!(
        md,
        "Environment-map benchmark: N = {n} directions per row; cube faces {SIDE}x{SIDE}; workloads latlong ({side}x{side} panorama, row by row) and random. \
         CPU: {cpu_name}, {} threads; GPU adapter: {adapter}. Median of {RUNS} after a warm-up (min - max). \
         Errors on every {}-th direction ({ERR_QUERIES} of them), all channels: \"max/RMS err\" against the f64 seamless bilinear lookup of the rgba32float faces, \
         \"own\" against the f64 reference of the row's mode and storage. \"% gather\": CPU rows against a plain pass reading the same footprint (timed alternately). \
         Memory bandwidth as a plain copy reaches it in this run: CPU {cpu1_bw:.1} GB/s (1 thread), {cpun_bw:.1} GB/s (all); GPU {gpu_bw:.1} GB/s; data sheet: {}. \
         GPU kernel rows: GB/s of the bytes each query moves if nothing came from a cache (16-byte direction and result, the texel footprint), as % of the copy bandwidth / of the data sheet.\n",
        cpun.threads(),
        n / ERR_QUERIES,
        nominal.as_ref().map_or("not known for this adapter".to_string(), |(b, w)| format!("{b:.0} GB/s ({w})"))
    )
    .unwrap();
    md.push_str("| workload | storage | mode | variant | clock | Mq/s | min - max | % gather | GB/s (uncached) | % copy bw / % data sheet | max err | RMS err | max err vs own f64 |\n|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut json = String::from("{\n");
    writeln!(json, "  \"n\": {n}, \"cpu\": {cpu_name:?}, \"adapter\": {adapter:?}, \"cpu_copy_gbps_1_thread\": {cpu1_bw}, \"cpu_copy_gbps_all_threads\": {cpun_bw}, \"gpu_copy_gbps\": {}, \"gpu_nominal_gbps\": {},",
        if gpu_bw.is_finite() { gpu_bw.to_string() } else { "null".into() },
        nominal.as_ref().map_or("null".to_string(), |(b, _)| b.to_string())).unwrap();
    json.push_str("  \"rows\": [\n");
    let num = |x: f64| {
        if x.is_finite() {
            format!("{x:e}")
        } else {
            "null".into()
        }
    };
    for (i, r) in rows.iter().enumerate() {
        let gbps = r.mqps.median * r.bytes / 1e3;
        let kernel = r.variant == "gpu kernel";
        let (bw, frac) = if kernel {
            (
                format!("{gbps:.1}"),
                format!(
                    "{:.1}% / {}",
                    100.0 * gbps / r.copy_gbps,
                    nominal.as_ref().map_or("-".to_string(), |(b, _)| format!(
                        "{:.1}%",
                        100.0 * gbps / b
                    ))
                ),
            )
        } else {
            ("-".into(), "-".into())
        };
        let fg = if r.frac_gather.is_finite() {
            format!("{:.0}%", 100.0 * r.frac_gather)
        } else {
            "-".into()
        };
        writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.1} | {:.1} - {:.1} | {fg} | {bw} | {frac} | {:.1e} | {:.1e} | {:.1e} |",
            r.workload, r.storage, r.mode, r.variant, r.clock, r.mqps.median, r.mqps.min, r.mqps.max, r.max_err, r.rms_err, r.own_max
        )
        .unwrap();
        writeln!(
            json,
            "    {{\"workload\": \"{}\", \"storage\": \"{}\", \"mode\": \"{}\", \"variant\": \"{}\", \"clock\": \"{}\", \"mqps_median\": {}, \"mqps_min\": {}, \"mqps_max\": {}, \
             \"frac_gather_bound\": {}, \"bytes_per_query\": {}, \"gbps\": {}, \"copy_gbps\": {}, \"max_err\": {}, \"rms_err\": {}, \"max_err_vs_own_reference\": {}}}{}",
            r.workload, r.storage, r.mode, r.variant, r.clock, num(r.mqps.median), num(r.mqps.min), num(r.mqps.max),
            num(r.frac_gather), r.bytes, num(gbps), num(r.copy_gbps), num(r.max_err), num(r.rms_err), num(r.own_max),
            if i + 1 < rows.len() { "," } else { "" }
        )
        .unwrap();
    }
    json.push_str("  ]\n}\n");
    md.push_str("\nTwo-step lookups, random normals and views: sphere maps (rgba32float 512x512; uv, then a clamped bilinear 2D lookup; error against f64 uv and f64 bilinear) and cube mirrors (reflection, then the seamless cube lookup; error against the f64 reflection and f64 lookup). Into a preallocated output (`*_into`). The CPU fuses each pair per task; the GPU runs two calls (the mirror reflection on the host):\n\n| what | Mq/s | min - max | max err | RMS err |\n|---|---:|---:|---:|---:|\n");
    for (name, t, max, rms) in &sphere_rows {
        writeln!(
            md,
            "| {name} | {:.1} | {:.1} - {:.1} | {max:.1e} | {rms:.1e} |",
            n as f64 / t.median / 1e6,
            n as f64 / t.max / 1e6,
            n as f64 / t.min / 1e6
        )
        .unwrap();
    }
    writeln!(
        md,
        "\nFace coordinates against f64 over the random directions: s, t max {st_err:.1e} (texels of a {SIDE} face: {:.1e}).",
        st_err * SIDE as f64
    )
    .unwrap();
    println!("{md}");
    let dir = common::out_dir(quick).display().to_string();
    std::fs::write(format!("{dir}/envmap.md"), &md).unwrap();
    std::fs::write(format!("{dir}/envmap.json"), json).unwrap();
    eprintln!(
        "wrote {dir}/envmap.{{md,json}} in {:.0} s",
        started.elapsed().as_secs_f64()
    );
}
