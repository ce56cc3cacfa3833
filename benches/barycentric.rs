//! Barycentrics: perspective-correct vs affine (speed and the affine error they trade), and the
//! chain barycentrics -> uv -> 2D lookup kept on the GPU vs the same steps with host round trips.
//!
//! `cargo bench --bench barycentric` (N = 2^22 queries); `TEXSAMPLE_BENCH_QUICK=1` for N = 2^18.
//! Clock: host wall time, median of 5 runs after a warm-up (min and max beside it).

mod common;

use common::{wall_median, RUNS};
use glam::{Mat4, Vec2, Vec3};
use texsample::kernels::barycentric::{GpuBaryQuery, GpuVertex};
use texsample::prelude::*;
use texsample::{
    BaryQuery, Cpu, Filter, Gpu, Interpolation, Sampler, Texture2d, Triangle, Vertex, Viewport,
    Wrap,
};
use wgpu::util::DeviceExt;

const VP: Viewport = Viewport {
    width: 1920.0,
    height: 1080.0,
};

/// A ground plane receding from the eye, as 2 x 64 x 64 triangles, and queries inside them.
fn scene(n: usize) -> (Vec<Triangle>, Vec<BaryQuery>) {
    let m = Mat4::perspective_rh(60f32.to_radians(), VP.width / VP.height, 0.1, 100.0)
        * Mat4::look_at_rh(
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, 0.0, -10.0),
            Vec3::Y,
        );
    let g = 64;
    let mut tris = Vec::new();
    let at = |i: usize, j: usize| {
        let p = Vec3::new(
            i as f32 / g as f32 * 40.0 - 20.0,
            0.0,
            -(j as f32) / g as f32 * 40.0 - 0.5,
        );
        Vertex {
            clip: m * p.extend(1.0),
            uv: Vec2::new(i as f32 / g as f32, j as f32 / g as f32),
        }
    };
    for j in 0..g {
        for i in 0..g {
            tris.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            tris.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    // One query per triangle in turn, at a random point inside it on screen.
    let mut rng = fastrand::Rng::with_seed(1);
    let px = |c: glam::Vec4| {
        Vec2::new(
            (c.x / c.w + 1.0) * 0.5 * VP.width,
            (1.0 - c.y / c.w) * 0.5 * VP.height,
        )
    };
    let q = (0..n)
        .map(|k| {
            let tri = k % tris.len();
            let s = tris[tri].map(|v| px(v.clip));
            let (mut a, mut b) = (rng.f32(), rng.f32());
            if a + b > 1.0 {
                (a, b) = (1.0 - a, 1.0 - b);
            }
            BaryQuery {
                p: s[0] + (s[1] - s[0]) * a + (s[2] - s[0]) * b,
                tri: tri as u32,
            }
        })
        .collect();
    (tris, q)
}

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let n = if quick { 1 << 18 } else { 1 << 22 };
    let (tris, q) = scene(n);
    let tex = Texture2d::from_r32f(
        1024,
        1024,
        &(0..1 << 20)
            .map(|i| (i % 997) as f32 / 997.0)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let cpu = Cpu::new();
    let mut rows: Vec<(String, (f64, f64, f64))> = Vec::new();
    let mq = |t: f64| n as f64 / t / 1e6;
    for interp in [Interpolation::Perspective, Interpolation::Affine] {
        rows.push((
            format!("cpu barycentric, {interp:?}"),
            wall_median(|| drop(cpu.barycentric(&tris, VP, &q, interp).unwrap())),
        ));
    }
    // The affine error in uv (valid queries), the accuracy side of the trade.
    let p = cpu
        .barycentric(&tris, VP, &q, Interpolation::Perspective)
        .unwrap();
    let a = cpu
        .barycentric(&tris, VP, &q, Interpolation::Affine)
        .unwrap();
    let (mut worst, mut sq, mut k) = (0.0f32, 0.0f64, 0usize);
    for (p, a) in p.iter().zip(&a) {
        if p.valid() {
            let d = (p.uv - a.uv).abs().max_element();
            worst = worst.max(d);
            sq += (d as f64).powi(2);
            k += 1;
        }
    }
    let chain_cpu = wall_median(|| {
        let uv: Vec<Vec2> = cpu
            .barycentric(&tris, VP, &q, Interpolation::Perspective)
            .unwrap()
            .iter()
            .map(|r| r.uv)
            .collect();
        drop(cpu.sample_2d(&tex, &s, &uv).unwrap());
    });
    rows.push(("cpu barycentric -> lookup".into(), chain_cpu));
    let mut adapter = "none".to_string();
    if let Ok(gpu) = Gpu::new() {
        adapter = gpu.adapter().to_string();
        let gt = gpu.upload_2d(&tex).unwrap();
        // Round trips: barycentrics back to the host, uv up again, lookup, results back.
        let trips = wall_median(|| {
            let uv: Vec<Vec2> = gpu
                .barycentric(&tris, VP, &q, Interpolation::Perspective)
                .unwrap()
                .iter()
                .map(|r| r.uv)
                .collect();
            let mut out = vec![0.0f32; uv.len()];
            gpu.sample_2d_into(&gt, &s, &uv, &mut out).unwrap();
        });
        // One submission: both kernels on GPU-resident buffers, only the final results come back.
        let dev = gpu.device();
        use wgpu::BufferUsages as U;
        let verts = GpuVertex::from_triangles(&tris);
        let qs = GpuBaryQuery::from_queries(&q);
        let init = |c: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: c,
                usage: U::STORAGE | U::COPY_DST,
            })
        };
        let mk = |size: u64, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let nn = n as u64;
        let (vb, qb) = (
            init(bytemuck::cast_slice(&verts)),
            init(bytemuck::cast_slice(&qs)),
        );
        let (rb, ub, ob, read) = (
            mk(nn * 32, U::STORAGE),
            mk(nn * 8, U::STORAGE),
            mk(nn * 4, U::STORAGE | U::COPY_SRC),
            mk(nn * 4, U::MAP_READ | U::COPY_DST),
        );
        let chained = wall_median(|| {
            gpu.queue().write_buffer(&qb, 0, bytemuck::cast_slice(&qs));
            let mut enc = dev.create_command_encoder(&Default::default());
            gpu.record_barycentric(
                &mut enc,
                &vb,
                tris.len() as u32,
                VP,
                Interpolation::Perspective,
                &qb,
                &rb,
                &ub,
                nn,
            )
            .unwrap();
            gpu.record_sample_2d(&mut enc, &gt, &s, &ub, &ob, nn)
                .unwrap();
            enc.copy_buffer_to_buffer(&ob, 0, &read, 0, None);
            gpu.queue().submit([enc.finish()]);
            drop(gpu.read_buffer(&read).unwrap());
        });
        for interp in [Interpolation::Perspective, Interpolation::Affine] {
            rows.push((
                format!("gpu barycentric end-to-end, {interp:?}"),
                wall_median(|| drop(gpu.barycentric(&tris, VP, &q, interp).unwrap())),
            ));
        }
        rows.push(("gpu barycentric -> lookup, host round trips".into(), trips));
        rows.push((
            "gpu barycentric -> lookup, one submission (queries up, results down)".into(),
            chained,
        ));
    }
    let mut md = format!(
        "Barycentrics benchmark: N = {n} queries over {} triangles of a receding ground plane, {}x{} viewport; GPU adapter: {adapter}.\n\
         Host wall time, median of {RUNS} after a warm-up (min - max).\n\n| what | Mq/s | min - max |\n|---|---:|---:|\n",
        tris.len(), VP.width, VP.height
    );
    for (name, (med, lo, hi)) in &rows {
        md.push_str(&format!(
            "| {name} | {:.1} | {:.1} - {:.1} |\n",
            mq(*med),
            mq(*hi),
            mq(*lo)
        ));
    }
    md.push_str(&format!(
        "\nAffine against perspective-correct uv over the {k} queries inside a triangle: max |du, dv| {worst:.4}, RMS {:.4} (uv units; x1024 for texels of a 1024 texture).\n",
        (sq / k.max(1) as f64).sqrt()
    ));
    println!("{md}");
    let dir = common::out_dir(quick).display().to_string();
    std::fs::write(format!("{dir}/barycentric.md"), md).unwrap();
}
