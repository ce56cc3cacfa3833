//! Latitude-longitude panoramas: uv against the defining f64 formulas everywhere (every octant,
//! the seam, the poles and within 1e-7 of them, lengths 1e-30 to 1e30), lookups against the f64
//! reference, GPU = CPU bit for bit, the seam filtered across, the mip-mapped lookup.

use crate::common;

use glam::{Vec3, Vec4};
use texsample::cube::{latlong_grads, latlong_uv};
use texsample::prelude::*;
use texsample::{reference, Cpu, Filter, MipSampler, Sampler, Texture2d, Wrap};

fn directions(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut d: Vec<Vec3> = (0..n)
        .map(|_| {
            let v = Vec3::new(
                rng.f32() * 2.0 - 1.0,
                rng.f32() * 2.0 - 1.0,
                rng.f32() * 2.0 - 1.0,
            );
            v * [1.0f32, 1e-30, 1e30, 7.0][rng.usize(..4)]
        })
        .collect();
    // The seam (z = +-0 behind), the poles exactly and within 1e-7, every octant's diagonal,
    // the axes.
    for sx in [-1.0f32, 1.0] {
        for sy in [-1.0f32, 1.0] {
            for sz in [-1.0f32, 1.0] {
                d.push(Vec3::new(sx, sy, sz));
                d.push(Vec3::new(sx * 1e-7, sy, sz * 1e-7));
                d.push(Vec3::new(sx * 1e-7, sy, 0.0));
            }
        }
    }
    d.extend([
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(-1.0, 0.0, -0.0),
        Vec3::new(-1.0, 0.3, 1e-30),
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::X,
        Vec3::Z,
        Vec3::NEG_Z,
    ]);
    d
}

/// uv vs the f64 formulas (acos for v): the f32 rounding of values in [0, 1], 2^-24, plus the
/// f64 arithmetic's 1e-15.
#[test]
fn uv_matches_the_f64_formulas_everywhere() {
    let dirs = directions(1 << 18, 1);
    let mut worst = 0.0f64;
    for d in &dirs {
        let got = latlong_uv(*d);
        let want = reference::latlong_uv(*d).expect("finite nonzero");
        worst = worst.max((got.as_dvec2() - want).abs().max_element());
    }
    println!(
        "lat-long uv vs f64 over {} directions: max {worst:.2e} (bound 2^-24 + 1e-15)",
        dirs.len()
    );
    assert!(worst <= 2f64.powi(-24) + 1e-15);
    assert_eq!(latlong_uv(Vec3::Y).to_array(), [0.5, 0.0]);
    assert_eq!(latlong_uv(Vec3::NEG_Y).to_array(), [0.5, 1.0]);
    for bad in [
        Vec3::ZERO,
        Vec3::new(f32::NAN, 0.0, 1.0),
        Vec3::new(f32::INFINITY, 0.0, 0.0),
        Vec3::splat(1e-40),
    ] {
        assert!(
            latlong_uv(bad).is_nan() && reference::latlong_uv(bad).is_none(),
            "{bad}"
        );
    }
}

fn panorama(w: u32, h: u32, seed: u64) -> Texture2d {
    let mut rng = fastrand::Rng::with_seed(seed);
    let t: Vec<Vec4> = (0..w * h)
        .map(|_| Vec4::new(rng.f32(), rng.f32(), rng.f32(), 1.0))
        .collect();
    Texture2d::from_rgba32f(w, h, &t).unwrap()
}

/// Lookups vs the f64 reference: uv's f32 rounding (2^-24) moves a position by 2^-24 * W
/// texels, which a blend of values in [0, 1] turns into at most that much; plus the f32 blend
/// itself (1e-6). GPU = CPU: the same uv (made on the host) through the same 2D kernel.
#[test]
fn lookups_match_f64_and_gpu_equals_cpu() {
    let (w, h) = (64, 32);
    let pano = panorama(w, h, 2);
    let mut dirs = directions(1 << 17, 3);
    dirs.extend([Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 0.0)]);
    let none = Vec4::new(0.25, 0.5, 0.75, 1.0);
    let cpu = Cpu::new();
    let t = cpu.upload_2d(&pano).unwrap();
    let gpu = common::gpu();
    for filter in [Filter::Nearest, Filter::Linear, Filter::CatmullRom] {
        let got = cpu.sample_latlong(&t, filter, none, &dirs).unwrap();
        let mut worst = 0.0f64;
        for (d, g) in dirs.iter().zip(&got) {
            let want = reference::sample_latlong(&pano, filter, none, *d);
            // Nearest flips texel where uv's rounding crosses a texel edge: compare it only
            // away from the edges.
            if filter == Filter::Nearest {
                let uv = reference::latlong_uv(*d).unwrap_or_default();
                let fx = (uv.x * w as f64)
                    .fract()
                    .min(1.0 - (uv.x * w as f64).fract());
                let fy = (uv.y * h as f64)
                    .fract()
                    .min(1.0 - (uv.y * h as f64).fract());
                if fx < 1e-5 || fy < 1e-5 {
                    continue;
                }
            }
            worst = worst.max((g.as_dvec4() - want).abs().max_element());
        }
        let bound = 2f64.powi(-24)
            * w as f64
            * if filter == Filter::CatmullRom {
                2.5
            } else {
                1.0
            }
            + 1e-6;
        println!("lat-long {filter:?} vs f64: max {worst:.2e} (bound {bound:.1e})");
        assert!(worst <= bound);
        assert_eq!(got[got.len() - 2], none);
        assert_eq!(got[got.len() - 1], none);
        if let Some(g) = gpu {
            let gt = g.upload_2d(&pano).unwrap();
            let on_gpu = g.sample_latlong(&gt, filter, none, &dirs).unwrap();
            let differ = got
                .iter()
                .zip(&on_gpu)
                .filter(|(a, b)| a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits))
                .count();
            println!(
                "lat-long {filter:?}: {differ} of {} lookups differ between cpu and gpu",
                dirs.len()
            );
            assert_eq!(differ, 0);
        }
    }
}

/// The seam: column W - 1 holds 0, column 0 holds 1; the direction at u = 0 (-x, z = -0) and
/// at u = 1 (-x, z = +0) reads halfway between them (bilinear across the seam), and so does
/// the f64 reference.
#[test]
fn the_seam_is_filtered_across() {
    let (w, h) = (8u32, 4u32);
    let t: Vec<f32> = (0..w * h)
        .map(|i| match i % w {
            0 => 1.0,
            x if x == w - 1 => 0.0,
            _ => 0.5,
        })
        .collect();
    let pano = Texture2d::from_r32f(w, h, &t).unwrap();
    let cpu = Cpu::new();
    let tex = cpu.upload_2d(&pano).unwrap();
    let dirs = [
        Vec3::new(-1.0, 0.0, -0.0),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(-1.0, 0.2, 1e-3),
    ];
    let out = cpu
        .sample_latlong(&tex, Filter::Linear, Vec4::ZERO, &dirs)
        .unwrap();
    println!(
        "at the seam: {:?}",
        out.iter().map(|v| v.x).collect::<Vec<_>>()
    );
    assert_eq!(out[0].x, 0.5);
    assert_eq!(out[1].x, 0.5);
    let want = reference::sample_latlong(&pano, Filter::Linear, Vec4::ZERO, dirs[2]).x;
    assert!(
        (out[2].x as f64 - want).abs() <= 1e-6,
        "{} vs {want}",
        out[2].x
    );
}

/// The mip-mapped lookup: no spread reads the base exactly as the plain lookup; the footprint
/// widens toward the poles (du = a / (2 pi sin theta), capped at one turn); GPU = CPU bits.
#[test]
fn mip_mapped_lookup() {
    let pano = panorama(128, 64, 4);
    let cpu = Cpu::new();
    let chain = cpu
        .upload_mip_2d(&cpu.mip_chain_2d(&pano).unwrap())
        .unwrap();
    let base = cpu.upload_2d(&pano).unwrap();
    let dirs = directions(1 << 15, 5);
    let s = MipSampler::new(Sampler::new(Filter::Linear, Wrap::Mirror)).with_max_aniso(8);
    let zero = vec![0.0f32; dirs.len()];
    let mut a = vec![0.0f32; dirs.len() * 4];
    cpu.sample_latlong_mip_into(&chain, &s, &dirs, &zero, &mut a)
        .unwrap();
    let b = cpu
        .sample_latlong(&base, Filter::Linear, Vec4::ZERO, &dirs)
        .unwrap();
    let b: &[f32] = bytemuck::cast_slice(&b);
    let differ = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    println!("mip lat-long at spread 0 vs the plain lookup: {differ} floats differ");
    assert_eq!(differ, 0);
    let (du_eq, dv_eq) = latlong_grads(Vec3::X, 0.1);
    let (du_pole, _) = latlong_grads(Vec3::new(0.01, 1.0, 0.0), 0.1);
    println!(
        "du at the equator {:.4}, near the pole {:.4}; dv {:.4}",
        du_eq.x, du_pole.x, dv_eq.y
    );
    assert!((du_eq.x as f64 - 0.1 / std::f64::consts::TAU).abs() < 1e-8);
    assert!((dv_eq.y as f64 - 0.1 / std::f64::consts::PI).abs() < 1e-8);
    assert!(du_pole.x > 50.0 * du_eq.x && latlong_grads(Vec3::Y, 0.1).0.x == 1.0);
    let spreads: Vec<f32> = (0..dirs.len()).map(|i| (i % 7) as f32 * 0.02).collect();
    let mut c = vec![0.0f32; dirs.len() * 4];
    cpu.sample_latlong_mip_into(&chain, &s, &dirs, &spreads, &mut c)
        .unwrap();
    assert!(cpu
        .sample_latlong_mip_into(&chain, &s, &dirs, &spreads[1..], &mut c)
        .is_err());
    let Some(g) = common::gpu() else { return };
    let gc = g.upload_mip_2d(&g.mip_chain_2d(&pano).unwrap()).unwrap();
    let mut d = vec![0.0f32; dirs.len() * 4];
    g.sample_latlong_mip_into(&gc, &s, &dirs, &spreads, &mut d)
        .unwrap();
    let differ = c
        .iter()
        .zip(&d)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    println!(
        "mip lat-long: {differ} of {} floats differ between cpu and gpu",
        c.len()
    );
    assert_eq!(differ, 0);
}

/// A panorama resampled into a cube map (`TextureCube::from_latlong`) against the panorama
/// looked up directly, for a panorama of a function linear in the direction, `0.5 + 0.4 d.x`
/// (smooth on the sphere, poles included). Away from the poles each side reconstructs
/// bilinearly from texels `h = pi / 2 / 64` (cube) and `2 pi / 256` (panorama) apart:
/// bilinear's error on a function of second derivative `<= 0.4` (per radian^2) is
/// `h^2 / 8 * 0.4` per axis, and the face's gnomonic stretch (up to 3x at the corners) and the
/// box average of the resampling add a few of those: bound 2e-4. Within a texel of a face edge
/// the seamless cube lookup's own rule (faces blended; at corners the mean of three texels
/// for the fourth) errs by up to the function's change over a texel, `0.4 h` (1e-2): measured
/// 1.2e-3, and the lookup against the panorama is held to 2e-3. Within half a panorama row of
/// a pole (polar angle < pi / 256) the panorama's clamp in v reads its first row, whose centers
/// are half a row from the pole: an error up to `0.4 * pi / 256 = 4.9e-3` there, on both sides.
#[test]
fn cube_from_latlong_matches_the_panorama() {
    let (w, h) = (256u32, 128u32);
    let texels: Vec<Vec4> = (0..w * h)
        .map(|i| {
            let (u, v) = (
                ((i % w) as f64 + 0.5) / w as f64,
                ((i / w) as f64 + 0.5) / h as f64,
            );
            let phi = std::f64::consts::TAU * (u - 0.5);
            let x = (std::f64::consts::PI * v).sin() * phi.cos();
            Vec4::new((0.5 + 0.4 * x) as f32, 0.0, 0.0, 1.0)
        })
        .collect();
    let pano = Texture2d::from_rgba32f(w, h, &texels).unwrap();
    let cube = texsample::TextureCube::from_latlong(&pano, 64).unwrap();
    let cpu = Cpu::new();
    let (c, p) = (
        cpu.upload_cube(&cube).unwrap(),
        cpu.upload_2d(&pano).unwrap(),
    );
    let dirs = directions(1 << 16, 6);
    let a = cpu
        .sample_cube(&c, Filter::Linear, true, Vec4::ZERO, &dirs)
        .unwrap();
    let b = cpu
        .sample_latlong(&p, Filter::Linear, Vec4::ZERO, &dirs)
        .unwrap();
    let cap = (std::f64::consts::PI / h as f64).cos();
    let (mut away, mut exact, mut polar, mut edges) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for ((d, x), y) in dirs.iter().zip(&a).zip(&b) {
        let n = d.as_dvec3().normalize();
        let truth = 0.5 + 0.4 * n.x;
        let e = (x.x as f64 - y.x as f64).abs();
        if n.y.abs() < cap {
            away = away.max(e);
            // Within a texel of a face edge the seamless lookup blends faces (and at corners
            // stands in the mean of three texels for the missing fourth): the cube's own
            // approximation, not the resampling's; measured apart.
            let m = n.abs();
            let (hi, mid) = (
                m.max_element(),
                m.x + m.y + m.z - m.max_element() - m.min_element(),
            );
            if mid / hi < 1.0 - 2.0 / 64.0 {
                exact = exact.max((x.x as f64 - truth).abs());
            } else {
                edges = edges.max((x.x as f64 - truth).abs());
            }
        } else {
            polar = polar.max(e.max((y.x as f64 - truth).abs()));
        }
    }
    println!(
        "cube from lat-long (64^2 faces from 256 x 128): vs the exact function {exact:.2e} (bound 2e-4) away from the poles and face edges, {edges:.2e} within a texel of face edges; vs the panorama {away:.2e} away from the poles; within the polar caps {polar:.2e} (bound 4.9e-3)"
    );
    assert!(exact <= 2e-4 && away <= 2e-3 && polar <= 0.4 * std::f64::consts::PI / h as f64 + 1e-6);
    assert!(texsample::TextureCube::from_latlong(&pano, 0).is_err());
}
