//! `texsample demo` (and plain `cargo run --release`): one texture and a rotated query grid
//! sampled on both backends, their throughput and their largest difference, and a PNG.

use crate::Error;
use glam::Vec2;
use std::path::Path;
use std::time::Instant;
use texsample::prelude::*;
use texsample::{Cpu, Filter, Gpu, Sampler, Texture2d, Wrap};

/// A 1024x1024 texture: a smooth color field with a fine checker on top.
fn demo_texture() -> Result<Texture2d, Error> {
    let n = 1024u32;
    let mut bytes = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let (u, v) = (x as f32 / n as f32, y as f32 / n as f32);
            let check = if ((x / 32) + (y / 32)) % 2 == 0 {
                1.0
            } else {
                0.75
            };
            let r = (0.5 + 0.5 * (std::f32::consts::TAU * u).sin()) * check;
            let g = (0.5 + 0.5 * (std::f32::consts::TAU * v * 2.0).cos()) * check;
            let b = (u * v) * check;
            for c in [r, g, b, 1.0] {
                bytes.push((c * 255.0).round().clamp(0.0, 255.0) as u8);
            }
        }
    }
    Ok(Texture2d::from_rgba8(n, n, &bytes)?)
}

/// A rotated, scaled raster grid, as a render produces.
fn demo_queries(side: u32) -> Vec<Vec2> {
    let (s, c) = (0.5f32.sin(), 0.5f32.cos());
    let mut q = Vec::with_capacity((side * side) as usize);
    for y in 0..side {
        for x in 0..side {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / side as f32 - 0.5;
            let r = Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) * 1.6 + 0.5;
            q.push(r);
        }
    }
    q
}

fn time_backend<B: Backend>(
    b: &B,
    tex: &Texture2d,
    s: &Sampler,
    q: &[Vec2],
) -> Result<(Vec<f32>, f64), Error> {
    let prepared = b.upload_2d(tex)?;
    let mut out = vec![0.0f32; q.len() * 4];
    b.sample_2d_into(&prepared, s, q, &mut out)?; // warm-up: pipeline compile, buffers
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        b.sample_2d_into(&prepared, s, q, &mut out)?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok((out, best))
}

pub fn demo(out_path: &Path, side: u32) -> Result<(), Error> {
    let side = side.clamp(1, 8192);
    let tex = demo_texture()?;
    let queries = demo_queries(side);
    let sampler = Sampler::new(Filter::Linear, Wrap::Mirror);
    println!(
        "texsample demo: {}x{} rgba8unorm texture, {} queries (rotated grid), linear filter, mirror wrap",
        tex.width(),
        tex.height(),
        queries.len()
    );
    let cpu = Cpu::new();
    let (cpu_out, cpu_s) = time_backend(&cpu, &tex, &sampler, &queries)?;
    let mq = |s: f64| queries.len() as f64 / s / 1e6;
    println!(
        "  {:<60} {:>8.1} M queries/s  (best of 3: {:.4} s)",
        cpu.describe(),
        mq(cpu_s),
        cpu_s
    );
    match Gpu::new() {
        Ok(gpu) => {
            let (gpu_out, gpu_s) = time_backend(&gpu, &tex, &sampler, &queries)?;
            println!(
                "  {:<60} {:>8.1} M queries/s  (best of 3: {:.4} s, upload + compute + download)",
                gpu.describe(),
                mq(gpu_s),
                gpu_s
            );
            let diff = cpu_out
                .iter()
                .zip(&gpu_out)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            println!("  largest |gpu - cpu| over all channels: {diff:e}");
        }
        Err(e) => println!("  gpu: not run ({e})"),
    }
    let img = image::RgbaImage::from_fn(side, side, |x, y| {
        let i = ((y * side + x) * 4) as usize;
        let px = |c: f32| (c * 255.0).round().clamp(0.0, 255.0) as u8;
        image::Rgba([
            px(cpu_out[i]),
            px(cpu_out[i + 1]),
            px(cpu_out[i + 2]),
            px(cpu_out[i + 3]),
        ])
    });
    img.save(out_path).map_err(|e| {
        texsample::Error::image(format!("cannot write '{}'", out_path.display()), e)
    })?;
    println!("  wrote {}", out_path.display());
    Ok(())
}
