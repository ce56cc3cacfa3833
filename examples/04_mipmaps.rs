//! 04: mip maps. The lecture's brick torus at one sample per pixel without mips, trilinear and
//! anisotropic, beside its 16x16-supersampled render, with each one's RMS error; then a mirror
//! ball and rough balls lit by a prefiltered environment. Writes `mipmaps-torus.png` and
//! `mipmaps-spheres.png` (README's pictures: `bench-results/`), both rendered by the library.
//!
//! Run with `cargo run --release --example 04_mipmaps [OUT_DIR]`.

#[path = "../tests/all/common/torus.rs"]
mod torus;

use glam::{Vec2, Vec3, Vec4};
use std::time::Instant;
use texsample::prelude::*;
use texsample::{Cpu, Filter, MipQueries, MipSampler, Sampler, Texture2d, TextureCube, Wrap};
use torus::{bricks, Torus};

/// Panels side by side, each `w x h` RGB in [0, 1], into one PNG.
fn save(path: &std::path::Path, w: u32, h: u32, panels: &[Vec<Vec3>]) {
    let mut img = image::RgbImage::new(w * panels.len() as u32, h);
    for (k, p) in panels.iter().enumerate() {
        for (i, c) in p.iter().enumerate() {
            let to8 = |v: f32| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5) as u8;
            let px = image::Rgb([to8(c.x), to8(c.y), to8(c.z)]);
            img.put_pixel(k as u32 * w + i as u32 % w, i as u32 / w, px);
        }
    }
    img.save(path).expect("writing the picture");
    println!("wrote {}", path.display());
}

/// A synthetic sky: a blue gradient, a warm sun, a checkered floor, a red and a green band.
fn environment(n: u32) -> TextureCube {
    let sun = Vec3::new(0.4, 0.6, 0.7).normalize();
    let faces: [Texture2d; 6] = std::array::from_fn(|f| {
        let texels: Vec<Vec4> = (0..n * n)
            .map(|k| {
                let c = |i: u32| (i as f32 + 0.5) * 2.0 / n as f32 - 1.0;
                let (sc, tc) = (c(k % n), c(k / n));
                let d = texsample::cpu::common::normalize_safe(texsample::cpu::common::cube_dir(
                    f as u32, sc, tc,
                ));
                let mut col = if d.y > 0.0 {
                    Vec3::new(0.25, 0.45, 0.9).lerp(Vec3::new(0.8, 0.9, 1.0), 1.0 - d.y)
                } else {
                    let p = Vec2::new(d.x, d.z) / -d.y.min(-1e-3);
                    let check = ((p.x.floor() + p.y.floor()) as i32).rem_euclid(2) as f32;
                    Vec3::splat(0.15 + 0.6 * check)
                };
                if d.x.abs() < 0.08 && d.y > 0.0 {
                    col = Vec3::new(0.9, 0.1, 0.1);
                }
                if d.z.abs() < 0.08 && d.y > 0.0 {
                    col = Vec3::new(0.1, 0.8, 0.2);
                }
                if d.dot(sun) > 0.995 {
                    col = Vec3::new(6.0, 5.0, 3.5);
                }
                col.extend(1.0)
            })
            .collect();
        Texture2d::from_rgba32f(n, n, &texels).expect("square faces")
    });
    TextureCube::from_faces(faces).expect("six faces")
}

fn main() -> Result<(), texsample::Error> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&out)
        .map_err(|e| texsample::Error::io(format!("cannot make {}", out.display()), e))?;
    let cpu = Cpu::new();

    // 1. The torus: one query per pixel with its derivatives, against 16 x 16 samples a pixel.
    let (w, h) = (320u32, 180u32);
    let scene = Torus::seed(w, h);
    let tex = bricks(256);
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let (px, q) = scene.queries();
    let t = Instant::now();
    let exact = scene.reference(&tex, &s, 16, &px);
    println!(
        "reference: {} pixels x 256 samples in {:.1} s",
        px.len(),
        t.elapsed().as_secs_f64()
    );
    let chain = cpu.upload_mip_2d(&cpu.mip_chain_2d(&tex)?)?;
    let base = cpu.upload_2d(&tex)?;
    let uv: Vec<Vec2> = q.iter().map(|g| g.uv).collect();
    let bilinear = cpu.sample_2d(&base, &s, &uv)?;
    let mip = |aniso: u32| {
        cpu.sample_2d_mip(
            &chain,
            &MipSampler::new(s).with_max_aniso(aniso),
            MipQueries::Grad(&q),
        )
    };
    let (tri, aniso) = (mip(1)?, mip(16)?);
    let background = Vec3::splat(0.1);
    let image = |v: &dyn Fn(usize) -> Vec3| {
        let mut img = vec![background; (w * h) as usize];
        for (k, &p) in px.iter().enumerate() {
            img[p] = v(k);
        }
        img
    };
    let inside: Vec<usize> = (0..px.len()).filter(|&k| exact[k].1).collect();
    let rms = |got: &[Vec4]| {
        let sq: f64 = inside
            .iter()
            .map(|&k| (got[k].truncate().as_dvec3() - exact[k].0.truncate()).length_squared() / 3.0)
            .sum();
        (sq / inside.len() as f64).sqrt()
    };
    println!(
        "brick torus {w}x{h}, {} pixels covered: RMS bilinear (no mips) {:.4}, trilinear {:.4}, aniso 16 {:.4}",
        inside.len(),
        rms(&bilinear),
        rms(&tri),
        rms(&aniso)
    );
    save(
        &out.join("mipmaps-torus.png"),
        w,
        h,
        &[
            image(&|k| bilinear[k].truncate()),
            image(&|k| tri[k].truncate()),
            image(&|k| aniso[k].truncate()),
            image(&|k| exact[k].0.truncate().as_vec3()),
        ],
    );

    // 2. Balls in a prefiltered environment, seen along -z (parallel view): the mirror
    //    (roughness 0, the unfiltered level) and rougher ones.
    let env = environment(64);
    let t = Instant::now();
    let pre = cpu.prefilter_cube(&env)?;
    println!(
        "prefiltered 64^2 environment: {} levels in {:.2} s",
        pre.levels().len(),
        t.elapsed().as_secs_f64()
    );
    let env = cpu.upload_cube_mip(&pre)?;
    let side = 200u32;
    let mut panels = Vec::new();
    for r in [0.0f32, 0.35, 0.6, 0.85] {
        let mut dirs = Vec::with_capacity((side * side) as usize);
        let mut rough = Vec::with_capacity((side * side) as usize);
        for i in 0..side * side {
            let p = Vec2::new((i % side) as f32 + 0.5, (i / side) as f32 + 0.5) / side as f32 * 2.2
                - 1.1;
            let (x, y) = (p.x, -p.y);
            let v = Vec3::new(0.0, 0.0, -1.0);
            if x * x + y * y < 1.0 {
                let n = Vec3::new(x, y, (1.0 - x * x - y * y).sqrt());
                dirs.push(v - 2.0 * n.dot(v) * n);
                rough.push(r);
            } else {
                // The background (painted flat below).
                dirs.push(v);
                rough.push(0.0);
            }
        }
        let c = cpu.sample_cube_rough(&env, Filter::Linear, true, Vec4::ZERO, &dirs, &rough)?;
        // Tone-mapped (c / (1 + c): the sun is 6 times white); the background painted flat.
        let on_ball = |i: usize| dirs[i].z > -1.0 || rough[i] > 0.0;
        let tone = |i: usize| c[i].truncate() / (1.0 + c[i].truncate());
        panels.push(
            (0..c.len())
                .map(|i| if on_ball(i) { tone(i) } else { background })
                .collect(),
        );
        println!("ball at roughness {r}: {} lookups", dirs.len());
    }
    save(&out.join("mipmaps-spheres.png"), side, side, &panels);
    Ok(())
}
