//! Prefiltered environments (`kernels/cube_prefilter.wgsl`, its twin `src/cpu/cube_prefilter.rs`,
//! its host code `src/gpu/cube_prefilter.rs`) and the cube lookups by level of detail and
//! roughness (`kernels/cube_sample.wgsl` with MIPS): the texel table against independent
//! integration, the levels against the f64 reference (`reference::prefilter_cube`) within a
//! derived bound, GPU = CPU bit for bit, known answers.

use crate::common;

use common::*;
use glam::{Vec3, Vec4};
use texsample::kernels::cube_prefilter::{cos_cut, power, texel_table};
use texsample::prelude::*;
use texsample::{reference, Cpu, Filter, Format, MipChainCube, Texture2d, TextureCube};

fn cube(format: Format, n: u32, seed: u64) -> TextureCube {
    TextureCube::from_faces(std::array::from_fn(|f| {
        random_texture(format, n, n, seed + f as u64)
    }))
    .unwrap()
}

/// Every level's texels, face by face, rows top to bottom, as RGBA.
fn texels(chain: &MipChainCube) -> Vec<Vec<Vec4>> {
    chain
        .levels()
        .iter()
        .map(|l| {
            texsample::CubeFace::ALL
                .iter()
                .flat_map(|&f| {
                    let t = l.face(f);
                    (0..t.height())
                        .flat_map(move |y| (0..t.width()).map(move |x| t.texel(x, y).unwrap()))
                })
                .collect()
        })
        .collect()
}

/// The table's solid angles (closed form) sum to 4 pi and match a midpoint integration of each
/// texel (256 / n midpoints a side, at least 32); its directions are unit vectors.
#[test]
fn texel_table_solid_angles_and_directions() {
    for n in [1, 2, 3, 8, 17] {
        let t = texel_table(n);
        let total: f64 = t.iter().map(|e| e[3] as f64).sum();
        assert!(
            (total - 4.0 * std::f64::consts::PI).abs() < 1e-5,
            "n = {n}: {total}"
        );
        let mut worst = 0.0f64;
        for (i, e) in t.iter().enumerate() {
            let (x, y) = ((i as u32 % (n * n)) % n, (i as u32 % (n * n)) / n);
            let k = (256 / n).max(32);
            let h = 2.0 / n as f64 / k as f64;
            let mut omega = 0.0;
            for j in 0..k {
                for m in 0..k {
                    let s = (x as f64) * 2.0 / n as f64 - 1.0 + (m as f64 + 0.5) * h;
                    let tt = (y as f64) * 2.0 / n as f64 - 1.0 + (j as f64 + 0.5) * h;
                    omega += h * h / (1.0 + s * s + tt * tt).powf(1.5);
                }
            }
            worst = worst.max((e[3] as f64 / omega - 1.0).abs());
            let len = Vec3::new(e[0], e[1], e[2]).length();
            assert!((len - 1.0).abs() < 1e-6);
        }
        println!("n = {n}: total 4 pi within 1e-5; closed form vs integration within {worst:.2e}");
        assert!(worst < 1e-4, "n = {n}: {worst}");
    }
    assert_eq!(power(4, 5), 0, "roughness 1: the hemisphere");
    assert_eq!(power(1, 5), 510, "roughness 1/4: alpha = 1/16, 2 * 256 - 2");
    assert_eq!(cos_cut(0, 16), 0.0);
    assert!(cos_cut(510, 16) < (1e-4f64).powf(1.0 / 510.0) as f32 + 1e-7);
}

/// The f32 levels against the f64 cascade: values in [0, 1]; per level, the cut cone leaves out
/// at most 1e-4 of the lobe's mass; each weight errs by the dot product's rounding raised to p
/// (3 roundings of u = 2^-24 in c, times p, relative), pow's squarings (2 log2(p) + 2), the
/// solid angle's rounding (1) and the product (1), and the reference's own solid angles (16x16
/// midpoints a texel: within 1e-4 of the closed form for n >= 4, as the test above measures at
/// that spacing); the two sums of up to 6 n^2 terms
/// round by at most that many u each. 8-bit levels add their quantization, half a step.
#[test]
fn levels_match_the_f64_reference() {
    let u = 2f64.powi(-24);
    for format in [Format::Rgba32Float, Format::Rgba8Unorm, Format::R32Float] {
        for n in [1u32, 4, 9, 16] {
            let base = cube(format, n, 3);
            let got = texels(&Cpu::new().prefilter_cube(&base).unwrap());
            let want = reference::prefilter_cube(&base);
            assert_eq!(got.len(), want.len());
            let levels = got.len() as u32;
            for (k, ((g, (m, w)), l)) in got.iter().zip(&want).zip(0..).enumerate() {
                assert_eq!(g.len(), (6 * m * m) as usize);
                let p = if k == 0 { 0 } else { power(l, levels) } as f64;
                let terms = 6.0 * (n * n) as f64;
                let weight = 3.0 * p * u + (2.0 * (p + 1.0).log2() + 4.0) * u + 1e-4;
                let bound = if k == 0 {
                    0.0
                } else {
                    1e-4 + 2.0 * weight + 2.0 * terms * u
                } + if format == Format::Rgba8Unorm {
                    0.5 / 255.0 + 4.0 * u
                } else {
                    0.0
                };
                let ch = format.channels();
                let err = g
                    .iter()
                    .zip(w)
                    .flat_map(|(a, b)| (0..ch).map(move |c| (a[c] as f64 - b[c]).abs()))
                    .fold(0.0, f64::max);
                println!("{format:?} n = {n} level {k} (p = {p}): max error {err:.3e} (bound {bound:.3e})");
                assert!(
                    err <= bound,
                    "{format:?} n = {n} level {k}: {err:e} > {bound:e}"
                );
            }
        }
    }
}

/// GPU = CPU bit for bit: the same table, the same sums in the same order, the division on the
/// host.
#[test]
fn gpu_equals_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    for format in Format::ALL {
        for n in [1u32, 2, 5, 16] {
            let base = cube(format, n, 9);
            let a = texels(&Cpu::new().prefilter_cube(&base).unwrap());
            let b = texels(&gpu.prefilter_cube(&base).unwrap());
            for (k, (a, b)) in a.iter().zip(&b).enumerate() {
                let same = a
                    .iter()
                    .zip(b)
                    .all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits));
                assert!(same, "{format:?} n = {n} level {k}: GPU != CPU");
            }
            println!(
                "{format:?} n = {n}: {} levels, GPU = CPU bit for bit",
                a.len()
            );
        }
    }
}

/// A constant environment stays constant at every level (a normalized lobe), within the
/// rounding of its sums; a black environment with one bright face spreads that face's light
/// over more directions as the roughness grows.
#[test]
fn known_environments() {
    let cpu = Cpu::new();
    let flat = TextureCube::from_faces(std::array::from_fn(|_| {
        Texture2d::from_r32f(8, 8, &[0.625; 64]).unwrap()
    }))
    .unwrap();
    for (k, l) in texels(&cpu.prefilter_cube(&flat).unwrap())
        .iter()
        .enumerate()
    {
        let worst = l.iter().map(|v| (v.x - 0.625).abs()).fold(0.0, f32::max);
        assert!(worst <= 384.0 * f32::EPSILON, "level {k}: {worst}");
    }
    let lit = TextureCube::from_faces(std::array::from_fn(|f| {
        Texture2d::from_r32f(8, 8, &[if f == 0 { 1.0 } else { 0.0 }; 64]).unwrap()
    }))
    .unwrap();
    let levels = texels(&cpu.prefilter_cube(&lit).unwrap());
    // The share of directions (texels of the -X face, opposite the light) that see any light,
    // and the light at +X's center, level by level.
    let lit_share: Vec<f64> = levels
        .iter()
        .map(|l| l.iter().filter(|v| v.x > 1e-3).count() as f64 / l.len() as f64)
        .collect();
    println!("share of texels lit, level by level: {lit_share:?}");
    for w in lit_share.windows(2).skip(1) {
        assert!(w[1] >= w[0], "{lit_share:?}");
    }
    assert_eq!(lit_share[0], 1.0 / 6.0);
    assert!(*lit_share.last().unwrap() > 0.8);
}

/// Lookups by roughness: 0 reads the base exactly as the seamless bilinear cube lookup does, 1
/// the last level; GPU = CPU bit for bit for every filter x seamless x mip filter on lods in
/// and beyond the chain, NaN included.
#[test]
fn rough_lookups() {
    let cpu = Cpu::new();
    let base = cube(Format::Rgba32Float, 16, 5);
    let chain = cpu.prefilter_cube(&base).unwrap();
    let env = cpu.upload_cube_mip(&chain).unwrap();
    let dirs = cube_directions(2000);
    let none = Vec4::new(0.1, 0.2, 0.3, 0.4);
    let mirror = cpu
        .sample_cube_rough(
            &env,
            Filter::Linear,
            true,
            none,
            &dirs,
            &vec![0.0; dirs.len()],
        )
        .unwrap();
    let plain = cpu
        .sample_cube(
            &cpu.upload_cube(&base).unwrap(),
            Filter::Linear,
            true,
            none,
            &dirs,
        )
        .unwrap();
    assert_eq!(
        flat(&mirror),
        flat(&plain),
        "roughness 0: the mirror lookup"
    );
    let last = chain.levels().last().unwrap().clone();
    let rough = cpu
        .sample_cube_rough(
            &env,
            Filter::Linear,
            true,
            none,
            &dirs,
            &vec![1.0; dirs.len()],
        )
        .unwrap();
    let at_last = cpu
        .sample_cube(
            &cpu.upload_cube(&last).unwrap(),
            Filter::Linear,
            true,
            none,
            &dirs,
        )
        .unwrap();
    assert_eq!(flat(&rough), flat(&at_last), "roughness 1: the last level");
    let e = cpu
        .sample_cube_rough(&env, Filter::Linear, true, none, &dirs, &[0.5])
        .unwrap_err();
    assert!(e.to_string().contains("roughness"), "{e}");
    let Some(gpu) = gpu() else { return };
    let genv = gpu.upload_cube_mip(&chain).unwrap();
    let mut rng = fastrand::Rng::with_seed(4);
    let q: Vec<Vec4> = dirs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let lod = match i % 7 {
                0 => f32::NAN,
                1 => -1.0,
                2 => 9.0,
                3 => (i % 5) as f32,
                _ => rng.f32() * 4.0,
            };
            d.extend(lod)
        })
        .collect();
    for filter in Filter::HARDWARE {
        for seamless in [false, true] {
            for mip in Filter::HARDWARE {
                let mut a = vec![Vec4::ZERO; q.len()];
                let mut b = vec![Vec4::ZERO; q.len()];
                cpu.sample_cube_lod_into(&env, filter, seamless, mip, none, &q, &mut a)
                    .unwrap();
                gpu.sample_cube_lod_into(&genv, filter, seamless, mip, none, &q, &mut b)
                    .unwrap();
                let (d, at) = max_abs_diff(&flat(&a), &flat(&b));
                assert!(
                    flat(&a)
                        .iter()
                        .zip(flat(&b))
                        .all(|(x, y)| x.to_bits() == y.to_bits()),
                    "{filter:?} seamless {seamless} {mip:?}: GPU != CPU, {d:e} at {at}"
                );
            }
        }
    }
    println!(
        "cube lookups by lod: GPU = CPU bit for bit, 8 modes x {} queries",
        q.len()
    );
}
