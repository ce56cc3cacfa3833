//! 01: bilinear lookups on both backends, and what each answer's error is.
//!
//! Run with `cargo run --release --example 01_bilinear`.

use glam::{Vec2, Vec4};
use texsample::prelude::*;
use texsample::{reference, Backend, Cpu, Filter, Gpu, Sampler, Texture2d, Wrap};

fn main() -> Result<(), texsample::Error> {
    // 1. A texture: 256 x 128 rgba32float texels, row v = 0 first. Any `image` file works too:
    //    `Texture2d::open("albedo.png")?`.
    let (w, h) = (256u32, 128u32);
    let texels: Vec<Vec4> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            Vec4::new(x, y, (x * 20.0).sin() * 0.5 + 0.5, 1.0)
        })
        .collect();
    let tex = Texture2d::from_rgba32f(w, h, &texels)?;

    // 2. How to read it: bilinear, repeat across u, clamp across v. Nothing else is paid for:
    //    the backends compile a loop (CPU) or a pipeline (GPU) for exactly this combination.
    let sampler = Sampler::new(Filter::Linear, Wrap::Repeat).with_wrap_v(Wrap::Clamp);

    // 3. A million query points, as a renderer would produce them.
    let queries: Vec<Vec2> = (0..1 << 20)
        .map(|i| Vec2::new((i % 1024) as f32 / 512.0 - 0.5, (i / 1024) as f32 / 1024.0))
        .collect();

    // 4. The CPU backend: f32, all cores.
    let cpu = Cpu::new();
    let on_cpu = cpu.sample_2d(&cpu.upload_2d(&tex)?, &sampler, &queries)?;

    // 5. The error of every answer, against the f64 reference of the same conventions.
    let exact = reference::sample_2d_all(&tex, &sampler, &queries);
    let max_err = on_cpu
        .iter()
        .zip(&exact)
        .map(|(c, e)| (c.as_dvec4() - *e).abs().max_element())
        .fold(0.0, f64::max);
    println!(
        "{}: {} queries, max error vs f64 {max_err:.2e}",
        cpu.describe(),
        queries.len()
    );

    // 6. The GPU backend, when there is one: the same answers.
    match Gpu::new() {
        Ok(gpu) => {
            let on_gpu = gpu.sample_2d(&gpu.upload_2d(&tex)?, &sampler, &queries)?;
            let diff = on_gpu
                .iter()
                .zip(&on_cpu)
                .map(|(g, c)| (*g - *c).abs().max_element())
                .fold(0.0f32, f32::max);
            println!(
                "{}: largest difference from the CPU {diff:e}",
                gpu.describe()
            );
        }
        Err(e) => println!("no GPU: {e}"),
    }
    Ok(())
}
