//! Environment maps: cube-map lookups (nearest, bilinear, seamless bilinear) and sphere-map
//! lookups, throughput with the error of their coordinate step against the f64 reference.
//!
//! `cargo bench --bench envmap` (N = 2^22 directions); `TEXSAMPLE_BENCH_QUICK=1` for 2^18.
//! Clock: host wall time, median of 5 runs after a warm-up (min - max); GPU rows end to end.

use glam::{Vec3, Vec4};
use std::time::Instant;
use texsample::{reference, Backend, Cpu, Filter, Gpu, Texture2d, TextureCube};

const RUNS: usize = 5;

fn median(mut f: impl FnMut()) -> (f64, f64, f64) {
    f();
    let mut t: Vec<f64> = (0..RUNS)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (t[RUNS / 2], t[0], t[RUNS - 1])
}

fn rows<B: Backend>(
    b: &B,
    name: &str,
    cube: &TextureCube,
    sphere: &Texture2d,
    dirs: &[Vec3],
    views: &[Vec3],
    out: &mut Vec<(String, (f64, f64, f64))>,
) {
    let c = b.upload_cube(cube).unwrap();
    let s = b.upload_2d(sphere).unwrap();
    for (label, filter, seamless) in [
        ("cube nearest", Filter::Nearest, false),
        ("cube bilinear", Filter::Linear, false),
        ("cube bilinear seamless", Filter::Linear, true),
    ] {
        let t = median(|| {
            drop(
                b.sample_cube(&c, filter, seamless, Vec4::ZERO, dirs)
                    .unwrap(),
            )
        });
        out.push((format!("{name}: {label}"), t));
    }
    let t = median(|| drop(b.sphere_lookup(&s, Filter::Linear, dirs, None).unwrap()));
    out.push((
        format!("{name}: sphere map bilinear, parallel view (lit sphere)"),
        t,
    ));
    let t = median(|| {
        drop(
            b.sphere_lookup(&s, Filter::Linear, dirs, Some(views))
                .unwrap(),
        )
    });
    out.push((
        format!("{name}: sphere map bilinear, view-dependent (mirror ball)"),
        t,
    ));
}

fn main() {
    let quick = std::env::var("TEXSAMPLE_BENCH_QUICK").is_ok_and(|v| !v.is_empty() && v != "0");
    let n = if quick { 1 << 18 } else { 1 << 22 };
    let mut rng = fastrand::Rng::with_seed(3);
    let mut dir = || {
        Vec3::new(
            rng.f32() * 2.0 - 1.0,
            rng.f32() * 2.0 - 1.0,
            rng.f32() * 2.0 - 1.0,
        )
    };
    let dirs: Vec<Vec3> = (0..n).map(|_| dir()).collect();
    let views: Vec<Vec3> = (0..n).map(|_| dir()).collect();
    let side = 512u32;
    let face = |i: u32| {
        let v: Vec<f32> = (0..side * side * 4)
            .map(|k| ((k * 7 + i * 13) % 255) as f32 / 255.0)
            .collect();
        Texture2d::from_rgba32f_flat(side, side, &v).unwrap()
    };
    let cube = TextureCube::from_faces(std::array::from_fn(|i| face(i as u32))).unwrap();
    let sphere = face(9);
    let mut out = Vec::new();
    let cpu = Cpu::new();
    rows(
        &cpu,
        &cpu.describe(),
        &cube,
        &sphere,
        &dirs,
        &views,
        &mut out,
    );
    let mut adapter = "none".to_string();
    let cpu_only =
        std::env::var("TEXSAMPLE_BENCH_CPU_ONLY").is_ok_and(|v| !v.is_empty() && v != "0");
    if let Some(gpu) = (!cpu_only).then(Gpu::new).and_then(Result::ok) {
        adapter = gpu.adapter().to_string();
        rows(
            &gpu,
            "gpu end-to-end",
            &cube,
            &sphere,
            &dirs,
            &views,
            &mut out,
        );
    }
    // The error side: the coordinate steps against f64.
    let cc = cpu.cube_coords(&dirs).unwrap();
    let mut st_err = 0.0f64;
    for (c, d) in cc.iter().zip(&dirs) {
        let (_, s, t) = reference::cube_face(*d);
        st_err = st_err
            .max((c.s as f64 - s).abs())
            .max((c.t as f64 - t).abs());
    }
    let uv = cpu.sphere_uv(&dirs, Some(&views)).unwrap();
    let mut uv_err = 0.0f64;
    for ((u, d), v) in uv.iter().zip(&dirs).zip(&views) {
        uv_err = uv_err.max(
            (u.as_dvec2() - reference::sphere_uv(*d, Some(*v)))
                .abs()
                .max_element(),
        );
    }
    let mut md = format!(
        "Environment-map benchmark: N = {n} random directions, 512x512 rgba32float faces and sphere map; GPU adapter: {adapter}.\n\
         Host wall time, median of {RUNS} after a warm-up (min - max).\n\n| what | Mq/s | min - max |\n|---|---:|---:|\n"
    );
    for (name, (med, lo, hi)) in &out {
        md.push_str(&format!(
            "| {name} | {:.1} | {:.1} - {:.1} |\n",
            n as f64 / med / 1e6,
            n as f64 / hi / 1e6,
            n as f64 / lo / 1e6
        ));
    }
    md.push_str(&format!(
        "\nCoordinate error against f64 over the same directions: cube face s, t max {st_err:.1e} (texels of a 512 face: {:.1e}); view-dependent sphere-map uv max {uv_err:.1e} (near the singular reflection 1/m amplifies it).\n",
        st_err * 512.0
    ));
    println!("{md}");
    let dir = if quick {
        "target/bench-quick"
    } else {
        "bench-results"
    };
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(format!("{dir}/envmap.md"), md).unwrap();
}
