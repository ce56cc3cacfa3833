//! Cube face selection: GPU vs CPU vs f64 over a million directions (corners, edges, axes, near
//! axes, random), known answers, and the extremes.

use crate::common;

use glam::Vec3;
use texsample::prelude::*;
use texsample::{reference, Backend, Cpu, CubeFace};

/// GPU vs CPU: the face is chosen by comparisons, identical everywhere; s and t divide, which
/// Vulkan allows a device to do to 2.5 ulp instead of 0.5: |s_gpu - s_cpu| <= 2.5 ulp of 1 on
/// sc/|ma|, halved by the final * 0.5, plus the rounding of + 1: tolerance 4 * 2^-24 = 2.4e-7.
const ST_TOL: f32 = 4.0 * f32::EPSILON / 2.0;

#[test]
fn gpu_matches_cpu_and_f64() {
    let dirs = common::cube_directions(1 << 20);
    let cpu = Cpu::new().cube_coords(&dirs).unwrap();
    // CPU vs f64: the same faces; s, t within one rounding of the quotient and one of the sum.
    let mut worst_ref = 0.0f64;
    for (c, d) in cpu.iter().zip(&dirs) {
        let (f, s, t) = reference::cube_face(*d);
        assert_eq!(c.face, f, "{d}");
        worst_ref = worst_ref
            .max((c.s as f64 - s).abs())
            .max((c.t as f64 - t).abs());
    }
    println!(
        "{} directions: max |cpu - f64| in s, t {worst_ref:.2e} (bound 1.2e-7)",
        dirs.len()
    );
    assert!(worst_ref <= 1.2e-7);
    let Some(gpu) = common::gpu() else { return };
    let g = gpu.cube_coords(&dirs).unwrap();
    let mut worst = 0.0f32;
    for ((a, b), d) in cpu.iter().zip(&g).zip(&dirs) {
        assert_eq!(a.face, b.face, "face differs for {d}");
        worst = worst.max((a.s - b.s).abs()).max((a.t - b.t).abs());
    }
    println!("max |gpu - cpu| in s, t {worst:.2e} (tolerance {ST_TOL:.2e}); faces identical");
    assert!(worst <= ST_TOL);
}

/// Face centers, corners (z wins), edges (z over y over x), known s and t.
fn known_answers<B: Backend>(b: &B) {
    use CubeFace::*;
    let cases: [(Vec3, Option<CubeFace>, f32, f32); 12] = [
        (Vec3::X, Some(PosX), 0.5, 0.5),
        (-Vec3::X, Some(NegX), 0.5, 0.5),
        (Vec3::Y, Some(PosY), 0.5, 0.5),
        (-Vec3::Y, Some(NegY), 0.5, 0.5),
        (Vec3::Z * 7.0, Some(PosZ), 0.5, 0.5),
        (-Vec3::Z, Some(NegZ), 0.5, 0.5),
        // Corner (1, 1, 1): +Z, sc = x = 1, tc = -y = -1.
        (Vec3::ONE, Some(PosZ), 1.0, 0.0),
        // Corner (-1, -1, -1): -Z, sc = -x = 1, tc = -y = 1.
        (-Vec3::ONE, Some(NegZ), 1.0, 1.0),
        // Edge (1, 1, 0): y over x: +Y, sc = x = 1, tc = z = 0.
        (Vec3::new(1.0, 1.0, 0.0), Some(PosY), 1.0, 0.5),
        // Edge (-1, 0, 1): z over x: +Z, sc = x = -1, tc = -y = 0.
        (Vec3::new(-1.0, 0.0, 1.0), Some(PosZ), 0.0, 0.5),
        // (2, -1, 0.5): +X, sc = -z = -0.5, tc = -y = 1: s = 0.375, t = 0.75.
        (Vec3::new(2.0, -1.0, 0.5), Some(PosX), 0.375, 0.75),
        // -0.0 counts as +0.0: (0, -0, 0)... is the zero vector.
        (Vec3::new(0.0, -0.0, 0.0), None, 0.5, 0.5),
    ];
    let got = b
        .cube_coords(&cases.iter().map(|c| c.0).collect::<Vec<_>>())
        .unwrap();
    for (g, (d, face, s, t)) in got.iter().zip(&cases) {
        println!("{}: {d} -> {g:?}", b.describe());
        assert_eq!((g.face, g.s, g.t), (*face, *s, *t), "{d}");
    }
}

/// Extremes: subnormal components count as zero, lengths 1e-30 and 1e30 select like length 1,
/// NaN and Inf look nowhere, -0.0 components count as +0.0.
fn extremes<B: Backend>(b: &B) {
    use CubeFace::*;
    let d = [
        Vec3::new(1e-40, 0.0, 0.0),
        Vec3::new(1e-40, 1e-30, 0.0),
        Vec3::new(1e-30, -2e-30, 0.5e-30),
        Vec3::new(1e30, -2e30, 0.5e30),
        Vec3::new(f32::NAN, 1.0, 0.0),
        Vec3::new(0.0, f32::INFINITY, 0.0),
        Vec3::new(f32::NEG_INFINITY, 0.0, 0.0),
        Vec3::new(-0.0, -0.0, 1.0),
        Vec3::new(-0.0, 1.0, -0.0),
    ];
    let g = b.cube_coords(&d).unwrap();
    let unit = b.cube_coords(&[Vec3::new(1.0, -2.0, 0.5)]).unwrap()[0];
    assert_eq!(g[0].face, None);
    assert_eq!((g[1].face, g[1].s, g[1].t), (Some(PosY), 0.5, 0.5));
    assert_eq!(g[2], unit);
    assert_eq!(g[3], unit);
    assert!(g[4..7]
        .iter()
        .all(|c| c.face.is_none() && c.s == 0.5 && c.t == 0.5));
    assert_eq!((g[7].face, g[7].s, g[7].t), (Some(PosZ), 0.5, 0.5));
    assert_eq!((g[8].face, g[8].s, g[8].t), (Some(PosY), 0.5, 0.5));
}

on_both_backends!(known_answers, extremes);
