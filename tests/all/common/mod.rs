//! Helpers shared by the integration tests: the GPU context, seeded data, difference reports.
#![allow(dead_code)]

pub mod plane;
pub mod torus;

use glam::{Vec2, Vec3, Vec4};
use std::sync::OnceLock;
use texsample::prelude::*;
use texsample::{Format, Gpu, GpuOptions, Texture2d};

/// The shared GPU context, or `None` after a loud skip notice. With `TEXSAMPLE_REQUIRE_GPU=1`
/// (as CI sets it) a missing adapter fails the test instead.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    let g = GPU.get_or_init(|| {
        let g = Gpu::with_options(GpuOptions::default()).map_err(|e| e.to_string());
        if let Ok(g) = &g {
            eprintln!("GPU adapter: {}", g.adapter());
        }
        g
    });
    match g {
        Ok(g) => Some(g),
        Err(e) => {
            if std::env::var("TEXSAMPLE_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("TEXSAMPLE_REQUIRE_GPU=1 but no GPU adapter: {e}");
            }
            eprintln!("\n*** SKIPPED GPU TEST: no GPU adapter ({e}) ***\n");
            None
        }
    }
}

/// A GPU context of its own, with options (for the chunking tests).
pub fn gpu_with(opts: GpuOptions) -> Option<Gpu> {
    gpu()?;
    Some(Gpu::with_options(opts).expect("second GPU context"))
}

/// A seeded texture with values in [0, 1].
pub fn random_texture(format: Format, w: u32, h: u32, seed: u64) -> Texture2d {
    let mut rng = fastrand::Rng::with_seed(seed);
    let n = (w * h) as usize;
    match format {
        Format::Rgba8Unorm => {
            let bytes: Vec<u8> = (0..n * 4).map(|_| rng.u8(..)).collect();
            Texture2d::from_rgba8(w, h, &bytes).unwrap()
        }
        Format::Rgba8UnormSrgb => {
            let bytes: Vec<u8> = (0..n * 4).map(|_| rng.u8(..)).collect();
            Texture2d::from_srgba8(w, h, &bytes).unwrap()
        }
        Format::Rgba32Float => {
            let v: Vec<f32> = (0..n * 4).map(|_| rng.f32()).collect();
            Texture2d::from_rgba32f_flat(w, h, &v).unwrap()
        }
        Format::R32Float => {
            let v: Vec<f32> = (0..n).map(|_| rng.f32()).collect();
            Texture2d::from_r32f(w, h, &v).unwrap()
        }
        Format::R8Unorm => {
            let b: Vec<u8> = (0..n).map(|_| rng.u8(..)).collect();
            Texture2d::from_r8(w, h, &b).unwrap()
        }
        Format::Rgba16Float => {
            let v: Vec<Vec4> = (0..n)
                .map(|_| Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()))
                .collect();
            Texture2d::from_rgba16f(w, h, &v).unwrap()
        }
    }
}

/// Uniform random queries in [lo, hi]^2.
pub fn random_queries(n: usize, lo: f32, hi: f32, seed: u64) -> Vec<Vec2> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n)
        .map(|_| Vec2::new(lo + (hi - lo) * rng.f32(), lo + (hi - lo) * rng.f32()))
        .collect()
}

/// Structured queries in [lo, hi]^2: a grid through texel centers, texel edges and the points
/// between, for a texture of w x h texels (the places where rounding decides a texel).
pub fn structured_queries(w: u32, h: u32, lo: f32, hi: f32, per_texel: u32) -> Vec<Vec2> {
    let mut xs = Vec::new();
    let steps = ((hi - lo) * w as f32 * per_texel as f32) as i64;
    for k in 0..=steps {
        xs.push(lo + k as f32 / (w * per_texel) as f32);
    }
    let mut ys = Vec::new();
    let steps = ((hi - lo) * h as f32 * per_texel as f32) as i64;
    for k in 0..=steps {
        ys.push(lo + k as f32 / (h * per_texel) as f32);
    }
    let mut q = Vec::with_capacity(xs.len() * ys.len());
    for &y in &ys {
        for &x in &xs {
            q.push(Vec2::new(x, y));
        }
    }
    q
}

/// Largest absolute difference, elementwise; NaN on one side only counts as infinite.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> (f32, usize) {
    assert_eq!(a.len(), b.len());
    let mut worst = (0.0f32, 0usize);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let d = if x.is_nan() && y.is_nan() {
            0.0
        } else if x.is_nan() || y.is_nan() {
            f32::INFINITY
        } else {
            (x - y).abs()
        };
        if d > worst.0 {
            worst = (d, i);
        }
    }
    worst
}

pub fn flat(v: &[Vec4]) -> Vec<f32> {
    v.iter().flat_map(|c| c.to_array()).collect()
}

/// GPU vs CPU over one texture, sampler and query set.
pub struct Comparison {
    /// Largest |gpu - cpu| over all channels.
    pub max_diff: f32,
    /// Where it was (query index).
    pub at: usize,
    /// Queries whose results differ at all.
    pub differing: usize,
    /// Of those, queries farther than `boundary_tol` texels from every texel boundary.
    pub differing_off_boundary: usize,
}

/// The cubic filters' f32 error against the f64 reference, 2D, for texel values in [-1, 1]
/// (derived in tests/all/sample2d_reference.rs): 2 axes x 1.375 x (4 weights x 20 ulps of 2^-24 +
/// 3 x 2^-25 from t's rounding) + 1.89 x 12 x 2^-24 from the blend.
#[allow(dead_code)]
pub const CUBIC_BOUND: f64 =
    2.0 * 1.375 * (80.0 / 16777216.0 + 3.0 / 33554432.0) + 1.89 * 12.0 / 16777216.0;

/// The texel gradient's tolerance against the f64 scatter: one f32 rounding of the result, the
/// taps' f32 products (2^-24 each, a few: 2^-22 of sum |w g|), and for the cubic filters the
/// weights' absolute rounding: each of Horner's 6 steps rounds intermediates up to 6 (the
/// B-spline's, scaled by 1/6 after) or 3.25 (Keys'), 20 ulps of 1 a weight at most, a product of
/// two (three in 3D: 3 x 20 + 2 ulps) such weights at most 64 ulps: 2^-18 sum |g| over the
/// taps. Used by the 2D and 3D backward tests.
pub fn scatter_tolerance(filter: texsample::Filter, e: f64, texels_abs: f64, taps_abs: f64) -> f64 {
    let cubic = if filter.is_cubic() {
        2f64.powi(-18) * taps_abs
    } else {
        0.0
    };
    2f64.powi(-22) * texels_abs + e.abs() * 2f64.powi(-24) + cubic
}

/// Distance in texels from texel position `u * n` (nearest) or `u * n - 0.5` (linear) to the
/// closest integer, i.e. to the closest place where rounding can change a texel.
pub fn boundary_distance(u: f32, n: u32, filter: texsample::Filter) -> f64 {
    let p = texsample::reference::position(u as f64, n, filter);
    (p - p.round()).abs()
}

pub fn compare_backends(
    gpu: &Gpu,
    tex: &Texture2d,
    s: &texsample::Sampler,
    q: &[Vec2],
    boundary_tol: f64,
) -> Comparison {
    let ch = tex.format().channels();
    let mut a = vec![0.0f32; q.len() * ch];
    let mut b = a.clone();
    texsample::Cpu::new()
        .sample_2d_into(tex, s, q, &mut a)
        .expect("cpu sample");
    let gt = gpu.upload_2d(tex).expect("upload");
    gpu.sample_2d_into(&gt, s, q, &mut b).expect("gpu sample");
    // A comparison of constant outputs would prove nothing.
    assert!(
        a.iter().any(|&x| x.to_bits() != a[0].to_bits()),
        "all CPU results are equal: the comparison would be vacuous"
    );
    let (max_diff, at) = max_abs_diff(&a, &b);
    let mut differing = 0;
    let mut off = 0;
    for (i, qq) in q.iter().enumerate() {
        let (x, y) = (&a[i * ch..(i + 1) * ch], &b[i * ch..(i + 1) * ch]);
        if x.iter().zip(y).any(|(p, r)| p.to_bits() != r.to_bits()) {
            differing += 1;
            let p = s.matrix.map_or(*qq, |m| m.transform_point2(*qq));
            let du = boundary_distance(p.x, tex.width(), s.filter);
            let dv = boundary_distance(p.y, tex.height(), s.filter);
            if du.min(dv) > boundary_tol {
                off += 1;
            }
        }
    }
    Comparison {
        max_diff,
        at: at / ch,
        differing,
        differing_off_boundary: off,
    }
}

/// Instantiates a test body, generic over the backend, for the CPU, for the GPU, and for
/// `AnyBackend` holding each (the command line's run-time choice goes through the same checks
/// and cores, so it must give the same answers). The body is `fn name<B: Backend>(b: &B)`.
#[macro_export]
macro_rules! on_both_backends {
    ($($name:ident),* $(,)?) => {
        mod cpu_backend {
            $(#[test] fn $name() { super::$name(&texsample::Cpu::new()); })*
        }
        mod gpu_backend {
            $(#[test] fn $name() {
                if let Some(g) = $crate::common::gpu() { super::$name(g); }
            })*
        }
        mod any_backend {
            $(#[test] fn $name() {
                super::$name(&texsample::AnyBackend::Cpu(texsample::Cpu::new()));
                if let Some(g) = $crate::common::gpu_with(Default::default()) {
                    super::$name(&texsample::AnyBackend::Gpu(g));
                }
            })*
        }
    };
}

/// Samples through any backend (upload included).
pub fn sample_with<B: texsample::Backend>(
    b: &B,
    tex: &Texture2d,
    s: &texsample::Sampler,
    q: &[Vec2],
) -> Vec<Vec4> {
    let t = b.upload_2d(tex).expect("upload");
    b.sample_2d(&t, s, q).expect("sample")
}

/// `n` directions that land on every face, edge and corner, and next to them (each nudged by
/// 1-2 ulps on one component), then random ones at lengths 1e-30 to 1e30.
pub fn cube_directions(n: usize) -> Vec<Vec3> {
    let mut v = Vec::new();
    let signs = [-1.0f32, 1.0];
    for &x in &signs {
        for &y in &signs {
            for &z in &signs {
                v.push(Vec3::new(x, y, z)); // 8 corners
                v.push(Vec3::new(x, y, 0.0)); // 12 edges (each twice over the loop)
                v.push(Vec3::new(x, 0.0, z));
                v.push(Vec3::new(0.0, y, z));
            }
        }
        v.extend([Vec3::X * x, Vec3::Y * x, Vec3::Z * x]); // axes
    }
    let mut rng = fastrand::Rng::with_seed(5);
    let base = v.clone();
    // Near-ties: each of those nudged by a few ulps on one component.
    for d in &base {
        for k in 0..3 {
            for ulps in [-2i32, -1, 1, 2] {
                let mut e = *d;
                let c = &mut e[k];
                *c = f32::from_bits((c.to_bits() as i32 + ulps) as u32);
                v.push(e);
            }
        }
    }
    while v.len() < n {
        let d = Vec3::new(
            rng.f32() * 2.0 - 1.0,
            rng.f32() * 2.0 - 1.0,
            rng.f32() * 2.0 - 1.0,
        );
        let scale = [1.0f32, 1e-30, 1e30, 3.0][rng.usize(..4)];
        v.push(d * scale);
    }
    v
}

/// Two periods of a sinusoid across the texture (tileable): neighbours differ by ~0.1 at 64^2.
pub fn smooth(w: u32, h: u32) -> Texture2d {
    let tau = std::f32::consts::TAU;
    let v: Vec<Vec4> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            let a = 0.5 + 0.4 * (tau * 2.0 * x).sin() * (tau * y).cos();
            Vec4::new(a, 1.0 - a, 0.5 * a, 1.0)
        })
        .collect();
    Texture2d::from_rgba32f(w, h, &v).unwrap()
}

/// A shipped scene at `w x h` pixels (the same camera and field of view), for tests that render
/// many candidates or references.
pub fn shipped_at(name: &str, w: u32, h: u32) -> texsample::scene::Scene {
    let file = format!("scenes/{name}.toml");
    let built = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(&file);
    let path = if built.exists() {
        built
    } else {
        std::path::Path::new(&file).to_path_buf()
    };
    let text: String = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with("width =") {
                format!("width = {w}\n")
            } else if l.starts_with("height =") {
                format!("height = {h}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    texsample::scene::Scene::from_toml(&text, path.parent().unwrap()).unwrap()
}
