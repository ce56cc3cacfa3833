//! Sphere maps: GPU vs CPU vs f64, known answers (axes, a reflection off a normal facing the
//! viewer, the singular reflection), and the extremes.

use crate::common;

use glam::{Vec2, Vec3};
use texsample::prelude::*;
use texsample::{reference, Backend, Cpu};

fn normals(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n)
        .map(|_| {
            let d = Vec3::new(
                rng.f32() * 2.0 - 1.0,
                rng.f32() * 2.0 - 1.0,
                rng.f32() * 2.0 - 1.0,
            );
            d * [1.0f32, 1e-30, 1e30, 7.0][rng.usize(..4)]
        })
        .collect()
}

/// Distance of the reflection from the singular direction (0, 0, -1), as m / 2 in f64: where it
/// is small, uv = r / m + 1/2 amplifies any rounding of r by 1 / m.
fn m_half(n: Vec3, v: Vec3) -> f64 {
    let (n, v) = (n.as_dvec3().normalize(), v.as_dvec3().normalize());
    let r = v - 2.0 * n.dot(v) * n;
    (r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0)).sqrt()
}

/// GPU vs CPU: normalization takes a square root and divisions, which Vulkan allows a device to
/// do to a few ulp, not 0.5; uv then differs by a few ulp of 1, amplified near the singular
/// reflection by 1/m. Tolerance 4e-6 / (m/2) (view-dependent), 4e-6 (parallel); both backends
/// return exactly (0.5, 0.5) at the singularity.
#[test]
fn gpu_matches_cpu_and_f64() {
    let n = normals(1 << 20, 1);
    let v = normals(1 << 20, 2);
    let cpu = Cpu::new();
    let par = cpu.sphere_uv(&n, None).unwrap();
    let dep = cpu.sphere_uv(&n, Some(&v)).unwrap();
    let (mut wp, mut wd) = (0.0f64, 0.0f64);
    for i in 0..n.len() {
        let e = reference::sphere_uv(n[i], None);
        wp = wp.max((par[i].as_dvec2() - e).abs().max_element());
        let e = reference::sphere_uv(n[i], Some(v[i]));
        wd = wd.max((dep[i].as_dvec2() - e).abs().max_element() * m_half(n[i], v[i]).min(1.0));
    }
    println!("cpu vs f64: parallel max {wp:.2e} (bound 1e-6); view-dependent max {wd:.2e} x (m/2) (bound 2e-6)");
    assert!(wp <= 1e-6 && wd <= 2e-6);
    let Some(gpu) = common::gpu() else { return };
    let gp = gpu.sphere_uv(&n, None).unwrap();
    let gd = gpu.sphere_uv(&n, Some(&v)).unwrap();
    let mut dp = 0.0f64;
    let mut dd = 0.0f64;
    for i in 0..n.len() {
        let a = (gp[i].as_dvec2() - par[i].as_dvec2()).abs().max_element();
        let b = (gd[i].as_dvec2() - dep[i].as_dvec2()).abs().max_element();
        dp = dp.max(a);
        dd = dd.max(b * m_half(n[i], v[i]).min(1.0));
    }
    println!(
        "gpu vs cpu: parallel max {dp:.2e}, view-dependent max {dd:.2e} x (m/2) (tolerance 4e-6)"
    );
    assert!(dp <= 4e-6 && dd <= 4e-6);
}

fn known_answers<B: Backend>(b: &B) {
    let n = [Vec3::Z, Vec3::X, -Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
    let got = b.sphere_uv(&n, None).unwrap();
    let h = 0.5 + 0.5 / 2f32.sqrt();
    let want = [
        Vec2::splat(0.5),
        Vec2::new(1.0, 0.5),
        Vec2::new(0.5, 0.0),
        Vec2::splat(h),
    ];
    for (g, w) in got.iter().zip(want) {
        assert!((*g - w).abs().max_element() < 1e-6, "{g} vs {w}");
    }
    // A normal facing the viewer reflects the view back: the map's center. A normal at right
    // angles to the view reflects nothing away: r = (0, 0, -1), the singular point: (0.5, 0.5).
    let v = -Vec3::Z;
    let got = b
        .sphere_uv(
            &[Vec3::Z, Vec3::X, Vec3::new(0.3, -0.2, 0.9)],
            Some(&[v, v, v]),
        )
        .unwrap();
    assert_eq!(got[0], Vec2::splat(0.5));
    assert_eq!(got[1], Vec2::splat(0.5));
    // Seen head-on (v = -z), the view-dependent map equals the parallel one for nz > 0.
    let par = b.sphere_uv(&[Vec3::new(0.3, -0.2, 0.9)], None).unwrap();
    assert!(
        (got[2] - par[0]).abs().max_element() < 1e-6,
        "{} vs {}",
        got[2],
        par[0]
    );
}

fn extremes<B: Backend>(b: &B) {
    let unit = b.sphere_uv(&[Vec3::new(0.2, -0.4, 0.6)], None).unwrap()[0];
    let n = [
        Vec3::new(0.2e-30, -0.4e-30, 0.6e-30),
        Vec3::new(0.2e30, -0.4e30, 0.6e30),
        Vec3::ZERO,
        Vec3::new(1e-40, 0.0, 0.0),
        Vec3::new(f32::NAN, 0.0, 1.0),
        Vec3::new(0.0, f32::INFINITY, 0.0),
        Vec3::new(-0.0, -0.0, 1.0),
    ];
    let g = b.sphere_uv(&n, None).unwrap();
    assert!((g[0] - unit).abs().max_element() < 1e-6 && (g[1] - unit).abs().max_element() < 1e-6);
    assert!(g[2..6].iter().all(|u| *u == Vec2::splat(0.5)), "{g:?}");
    assert_eq!(g[6], Vec2::splat(0.5));
    assert!(g.iter().all(|u| u.is_finite()));
    let bad = b.sphere_uv(&n, Some(&[Vec3::Z]));
    assert!(bad.is_err(), "one view per normal");
}

on_both_backends!(known_answers, extremes);
