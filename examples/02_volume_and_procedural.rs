//! 02: a block of material carved by a model, a procedural texture, and its bake: speed is in
//! the benchmark; this shows the calls and what each answer's error is.
//!
//! Run with `cargo run --release --example 02_volume_and_procedural`.

use glam::{Vec3, Vec4};
use texsample::prelude::*;
use texsample::{
    reference, Along, Backend, Bounds, Cpu, Filter, Format, Gpu, Procedural, Sampler3d, Texture3d,
    Wrap,
};

/// Max |a - b| over all channels.
fn max_diff(a: &[Vec4], b: &[Vec4]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max)
}

fn main() -> Result<(), texsample::Error> {
    // 1. A 64^3 block of "marble": value noise baked into an rgba8unorm volume over [0, 1]^3.
    let cpu = Cpu::new();
    let unit = Bounds::new(Vec3::ZERO, Vec3::ONE);
    let marble = Procedural::noise(6.0, 7).with_colors(
        Vec4::new(0.95, 0.93, 0.9, 1.0),
        Vec4::new(0.35, 0.3, 0.3, 1.0),
    );
    let block: Texture3d = cpu.bake(&marble, [64, 64, 64], unit, Format::Rgba8Unorm)?;

    // 2. A model: points on a sphere of radius 3 around (10, 0, -5), in model space.
    let points: Vec<Vec3> = (0..1 << 18)
        .map(|i| {
            let (a, b) = (
                i as f32 * 0.618_034 * std::f32::consts::TAU,
                i as f32 / (1 << 18) as f32,
            );
            let z = 1.0 - 2.0 * b;
            let r = (1.0 - z * z).sqrt();
            Vec3::new(10.0 + 3.0 * r * a.cos(), 3.0 * r * a.sin(), -5.0 + 3.0 * z)
        })
        .collect();
    let bounds = Bounds::around(&points).expect("finite points");

    // 3. Carve: each point's position in its bounding box is its texture coordinate.
    let s = Sampler3d::new(Filter::Linear, Wrap::Clamp);
    let carved = cpu.carve(&cpu.upload_3d(&block)?, &s, bounds, &points)?;

    // 4. The same carving without the bake: evaluate the procedural at the mapped points.
    let (min, scale) = bounds.carve_map()?;
    let mapped: Vec<Vec3> = points.iter().map(|p| (*p - min) * scale).collect();
    let direct = cpu.procedural(&marble, &mapped)?;
    println!(
        "carving {} points: bake (64^3 rgba8, trilinear) vs evaluated: max difference {:.2e}",
        points.len(),
        max_diff(&carved, &direct)
    );

    // 5. The error of the evaluated answer, against the f64 reference.
    let err = mapped
        .iter()
        .zip(&direct)
        .map(|(q, c)| {
            (reference::procedural(&marble, *q) - c.as_dvec4())
                .abs()
                .max_element()
        })
        .fold(0.0, f64::max);
    println!("evaluated noise vs f64: max error {err:.2e}");

    // 6. The lecture's stripes stay right far from the origin. The f32 product 0.7 * x rounds
    //    (an ulp of 1/16 near 7e5), which moves the naive sin(omega x) > 0 across boundaries;
    //    ours decides from the exact product.
    let stripes = Procedural::stripes(0.7, Along::X);
    let far: Vec<Vec3> = (0..100_000)
        .map(|k| Vec3::new(1e6 + k as f32 * 0.0173, 0.0, 0.0))
        .collect();
    let ours = cpu.procedural(&stripes, &far)?;
    let (mut ours_wrong, mut naive_wrong) = (0, 0);
    for (p, c) in far.iter().zip(&ours) {
        let exact = reference::procedural(&stripes, *p).x == 1.0;
        ours_wrong += ((c.x == 1.0) != exact) as u32;
        naive_wrong += (((0.7 * p.x).sin() > 0.0) != exact) as u32;
    }
    println!(
        "stripes at x = 1e6..1e6+1730, 100,000 points: {ours_wrong} wrong (exact reduction), \
         {naive_wrong} wrong (f32 sin(omega * x) > 0)"
    );

    // 7. On the GPU, when there is one: the same answers.
    match Gpu::new() {
        Ok(gpu) => {
            let on_gpu = gpu.carve(&gpu.upload_3d(&block)?, &s, bounds, &points)?;
            println!(
                "{}: carving, largest difference from the CPU {:e}",
                gpu.describe(),
                max_diff(&on_gpu, &carved)
            );
        }
        Err(e) => println!("no GPU: {e}"),
    }
    Ok(())
}
