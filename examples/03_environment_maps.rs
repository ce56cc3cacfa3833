//! 03: environment maps. A cube map baked into a latitude-longitude panorama, with and without
//! seamless filtering, a mirror sphere reflecting it, and what each answer's error is against
//! the f64 reference; speed is in `cargo bench --bench envmap`.
//!
//! Run with `cargo run --release --example 03_environment_maps`.

use glam::{Vec3, Vec4};
use texsample::prelude::*;
use texsample::{reference, Cpu, Filter, Gpu, Texture2d, TextureCube};

fn main() -> Result<(), texsample::Error> {
    // 1. A cube map: six 64 x 64 faces, each a gradient with its own tint, so a face edge shows
    //    as a jump unless the lookup is seamless.
    let n = 64u32;
    let faces: [Texture2d; 6] = std::array::from_fn(|f| {
        let texels: Vec<Vec4> = (0..n * n)
            .map(|k| {
                let (x, y) = ((k % n) as f32 / n as f32, (k / n) as f32 / n as f32);
                Vec4::new(x, y, f as f32 / 5.0, 1.0)
            })
            .collect();
        Texture2d::from_rgba32f(n, n, &texels).expect("64 x 64 texels")
    });
    let cube = TextureCube::from_faces(faces)?;

    // 2. The directions of a 512 x 256 latitude-longitude panorama, row by row.
    let (w, h) = (512usize, 256usize);
    let dirs: Vec<Vec3> = (0..w * h)
        .map(|i| {
            let theta = std::f32::consts::PI * ((i / w) as f32 + 0.5) / h as f32;
            let phi = std::f32::consts::TAU * ((i % w) as f32 + 0.5) / w as f32;
            Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            )
        })
        .collect();

    // 3. The bake, into a caller's buffer: bilinear within each face, then seamless.
    let cpu = Cpu::new();
    let none = Vec4::ZERO; // the color of a direction that selects no face (zero, NaN)
    let mut plain = vec![Vec4::ZERO; dirs.len()];
    let mut seamless = vec![Vec4::ZERO; dirs.len()];
    cpu.sample_cube_into(&cube, Filter::Linear, false, none, &dirs, &mut plain)?;
    cpu.sample_cube_into(&cube, Filter::Linear, true, none, &dirs, &mut seamless)?;

    // 4. Against the f64 seamless lookup (the continuous reconstruction) on every 16th pixel:
    //    within-face filtering is wrong along the face edges, seamless is not.
    let error = |got: &[Vec4]| {
        got.iter()
            .zip(&dirs)
            .step_by(16)
            .map(|(g, d)| {
                let want = reference::sample_cube(&cube, Filter::Linear, true, none, *d);
                (g.as_dvec4() - want).abs().max_element()
            })
            .fold(0.0, f64::max)
    };
    println!(
        "panorama bake {w} x {h}: max error against f64 seamless: within-face {:.1e}, seamless {:.1e}",
        error(&plain),
        error(&seamless)
    );

    // 5. A mirror ball seen from +z: one (normal, view) pair per pixel of a 256 x 256 image of
    //    the ball; the reflection and the lookup run fused per task on the CPU.
    let side = 256usize;
    let (mut normals, mut views) = (Vec::new(), Vec::new());
    for i in 0..side * side {
        let x = ((i % side) as f32 + 0.5) / side as f32 * 2.0 - 1.0;
        let y = 1.0 - ((i / side) as f32 + 0.5) / side as f32 * 2.0;
        let z2 = 1.0 - x * x - y * y;
        // Outside the ball the normal is zero: the view passes unreflected.
        normals.push(if z2 > 0.0 {
            Vec3::new(x, y, z2.sqrt())
        } else {
            Vec3::ZERO
        });
        views.push(Vec3::new(0.0, 0.0, -1.0));
    }
    let mut ball = vec![Vec4::ZERO; normals.len()];
    cpu.mirror_cube_into(
        &cube,
        Filter::Linear,
        true,
        none,
        &normals,
        &views,
        &mut ball,
    )?;
    println!(
        "mirror ball {side} x {side}: center pixel reflects back toward +z: {:?}",
        ball[side * side / 2 + side / 2]
    );

    // 6. The GPU, when there is one, gives the same answers (to within the 2.5-ulp division a
    //    device may use for the face coordinates).
    if let Ok(gpu) = Gpu::new() {
        let gcube = gpu.upload_cube(&cube)?;
        let mut on_gpu = vec![Vec4::ZERO; dirs.len()];
        gpu.sample_cube_into(&gcube, Filter::Linear, true, none, &dirs, &mut on_gpu)?;
        let worst = on_gpu
            .iter()
            .zip(&seamless)
            .map(|(g, c)| (*g - *c).abs().max_element())
            .fold(0.0, f32::max);
        println!(
            "GPU ({}): max |gpu - cpu| over the panorama {worst:.1e}",
            gpu.adapter()
        );
    }
    Ok(())
}
