//! The 3D backward pass (`kernels/sample3d_backward.wgsl`, `src/cpu/sample3d_backward.rs`):
//! GPU = CPU bit for bit on the texel gradient, the same bits at any thread count and query
//! order, against the explicit f64 trilinear scatter, the coordinate gradient against the f64
//! derivative and f64 central differences, the dot-product test, and the extremes.

use crate::common;

use common::{gpu, scatter_tolerance};
use glam::{DVec3, Mat4, Quat, Vec3, Vec4};
use texsample::prelude::*;
use texsample::reference;
use texsample::{Cpu, Filter, Format, Grad3d, Sampler3d, Texture3d, Wrap, Wrt};

const WRAPS: [Wrap; 4] = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp, Wrap::Border];
const SIZE: [u32; 3] = [7, 5, 6];

fn volume(format: Format, seed: u64) -> Texture3d {
    let mut rng = fastrand::Rng::with_seed(seed);
    let [w, h, d] = SIZE;
    let n = (w * h * d) as usize;
    match format {
        Format::R32Float => {
            Texture3d::from_r32f(w, h, d, &(0..n).map(|_| rng.f32()).collect::<Vec<_>>())
        }
        Format::Rgba8Unorm => {
            Texture3d::from_rgba8(w, h, d, &(0..n * 4).map(|_| rng.u8(..)).collect::<Vec<_>>())
        }
        _ => Texture3d::from_rgba32f_flat(
            w,
            h,
            d,
            &(0..n * 4).map(|_| rng.f32()).collect::<Vec<_>>(),
        ),
    }
    .unwrap()
}

/// Queries over [-1.5, 2.5]^3 with NaN, inf, 1e7, -1e-9 and texel edges mixed in.
fn queries(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut q: Vec<Vec3> = (0..n)
        .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 4.0 - 1.5)
        .collect();
    for s in [
        f32::NAN,
        f32::INFINITY,
        -1e-9,
        1e7,
        0.0,
        1.0,
        0.5 / 7.0,
        1.0 / 6.0,
    ] {
        q.push(Vec3::new(s, 0.3, 0.6));
        q.push(Vec3::new(0.2, s, 0.9));
        q.push(Vec3::new(0.4, 0.7, s));
    }
    q
}

fn grads(n: usize, ch: usize, seed: u64) -> Vec<f32> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n * ch).map(|_| rng.f32() * 2.0 - 1.0).collect()
}

fn samplers() -> Vec<Sampler3d> {
    let mut v = Vec::new();
    for filter in Filter::ALL {
        for i in 0..4 {
            let mut s = Sampler3d::new(filter, WRAPS[i]);
            s.wrap = [WRAPS[i], WRAPS[(i + 1) % 4], WRAPS[(i + 2) % 4]];
            s.border = Vec4::new(0.25, -0.5, 2.0, 1.0);
            v.push(s);
        }
    }
    let m = Mat4::from_scale_rotation_translation(
        Vec3::new(1.3, 0.7, -0.9),
        Quat::from_euler(glam::EulerRot::XYZ, 0.3, -0.5, 0.8),
        Vec3::new(0.1, -0.2, 0.3),
    );
    v.push(Sampler3d::new(Filter::Linear, Wrap::Repeat).with_matrix(m));
    let mut b8 = Sampler3d::new(Filter::Linear, Wrap::Mirror);
    b8.weight_bits = 8;
    v.push(b8);
    v.push(Sampler3d::new(Filter::CubicA75, Wrap::Repeat).with_matrix(m));
    v.push(Sampler3d {
        filter: Filter::CatmullRom,
        ..b8
    });
    v
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The f64 reference at the kernels' own f32 coordinates (with a matrix: moved by the f32
/// matrix as the kernels do, the reference without it, its dq projected back in f64), as in
/// tests/all/sample2d_backward.rs.
fn reference_of(tex: &Texture3d, s: &Sampler3d, q: &[Vec3], g: &[f32]) -> reference::Grad3dRef {
    use texsample::cpu::common::{apply_matrix3, flush_subnormal};
    let Some(m) = s.matrix else {
        return reference::backward_3d(tex, s, q, g);
    };
    let moved: Vec<Vec3> = q
        .iter()
        .map(|q| {
            let f = Vec3::new(
                flush_subnormal(q.x),
                flush_subnormal(q.y),
                flush_subnormal(q.z),
            );
            if f.is_finite() {
                apply_matrix3(m.x_axis, m.y_axis, m.z_axis, m.w_axis, f)
            } else {
                f
            }
        })
        .collect();
    let mut r = reference::backward_3d(tex, &Sampler3d { matrix: None, ..*s }, &moved, g);
    let m = m.as_dmat4();
    for d in &mut r.queries {
        *d = DVec3::new(
            m.x_axis.truncate().dot(*d),
            m.y_axis.truncate().dot(*d),
            m.z_axis.truncate().dot(*d),
        );
    }
    r
}

/// GPU = CPU: texel and border gradients bit for bit (integer sums), dq within 2^-20 of the
/// largest (bit for bit on lavapipe); 3 formats x 10 samplers.
#[test]
fn gpu_equals_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let (mut worst, mut cases) = (0.0f32, 0);
    for (fi, format) in [Format::Rgba32Float, Format::R32Float, Format::Rgba8Unorm]
        .into_iter()
        .enumerate()
    {
        let tex = volume(format, fi as u64);
        let gt = gpu.upload_3d(&tex).unwrap();
        let ch = format.channels();
        for (si, s) in samplers().iter().enumerate() {
            let q = queries(3000, si as u64);
            let g = grads(q.len(), ch, 50 + si as u64);
            let a = cpu
                .backward_3d(&tex, s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            let b = gpu
                .backward_3d(&gt, s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            assert_eq!(bits(&a.texels), bits(&b.texels), "{format:?} {s:?}");
            assert_eq!(
                a.border.to_array().map(f32::to_bits),
                b.border.to_array().map(f32::to_bits)
            );
            let scale = a
                .queries
                .iter()
                .fold(0.0f32, |m, d| m.max(d.abs().max_element()));
            for (x, y) in a.queries.iter().zip(&b.queries) {
                let d = (*x - *y).abs().max_element();
                worst = worst.max(d / scale.max(1e-30));
                assert!(
                    d <= scale * 2f32.powi(-20),
                    "{format:?} {s:?}: dq {x} vs {y}"
                );
            }
            cases += 1;
        }
    }
    println!(
        "{cases} cases: texel gradients identical; largest dq difference {worst:e} of the largest"
    );
}

/// 1 vs 2 threads, shared atomics, reversed queries, GPU: the same bits.
#[test]
fn texel_gradient_is_deterministic() {
    let tex = volume(Format::Rgba32Float, 9);
    let s = Sampler3d::new(Filter::Linear, Wrap::Repeat);
    let q = queries(40_000, 10);
    let g = grads(q.len(), 4, 11);
    let base = Cpu::with_threads(1)
        .unwrap()
        .backward_3d(&tex, &s, &q, &g, Wrt::Texels)
        .unwrap();
    let qr: Vec<Vec3> = q.iter().rev().copied().collect();
    let gr: Vec<f32> = g.chunks(4).rev().flatten().copied().collect();
    let mut runs: Vec<(&str, Grad3d)> = vec![
        (
            "2 threads",
            Cpu::with_threads(2)
                .unwrap()
                .backward_3d(&tex, &s, &q, &g, Wrt::Texels)
                .unwrap(),
        ),
        (
            "shared atomics",
            Cpu::new()
                .with_accumulator_bytes(0)
                .backward_3d(&tex, &s, &q, &g, Wrt::Texels)
                .unwrap(),
        ),
        (
            "reversed",
            Cpu::new()
                .backward_3d(&tex, &s, &qr, &gr, Wrt::Texels)
                .unwrap(),
        ),
    ];
    if let Some(gpu) = gpu() {
        let t = gpu.upload_3d(&tex).unwrap();
        runs.push((
            "gpu reversed",
            gpu.backward_3d(&t, &s, &qr, &gr, Wrt::Texels).unwrap(),
        ));
    }
    for (name, r) in &runs {
        assert_eq!(bits(&r.texels), bits(&base.texels), "{name}");
        println!("{name}: identical to 1 thread");
    }
}

/// Against the f64 scatter (tolerance 2^-22 of sum |w g| plus one f32 rounding, as in 2D: an
/// eight-tap weight is three rounded factors) and the dq against the f64 derivative and f64
/// central differences (step 1e-3 texel, queries >= 0.01 texel from a kink; tolerance
/// 2^-20 * n * sum|g| * largest matrix entry, texels in [0, 1]).
#[test]
fn matches_f64_scatter_derivative_and_central_differences() {
    let cpu = Cpu::new();
    let (mut worst_t, mut worst_q, mut worst_fd, mut checked) = (0.0f64, 0.0f64, 0.0f64, 0);
    for format in [Format::Rgba32Float, Format::R32Float] {
        let tex = volume(format, 20);
        let ch = format.channels();
        for (si, s) in samplers().iter().enumerate() {
            let q = queries(3000, 30 + si as u64);
            let g = grads(q.len(), ch, 40 + si as u64);
            let ours = cpu
                .backward_3d(&tex, s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            let r = reference_of(&tex, s, &q, &g);
            for (i, (&o, &e)) in ours.texels.iter().zip(&r.texels).enumerate() {
                let tol = scatter_tolerance(s.filter, e, r.texels_abs[i], r.taps_abs[i]);
                let d = (o as f64 - e).abs();
                worst_t = worst_t.max(d / tol.max(1e-300));
                assert!(d <= tol, "{format:?} {s:?} texel channel {i}: {o} vs {e}");
            }
            if s.filter == Filter::Nearest {
                continue;
            }
            let m = s.matrix.map_or(1.0, |m| {
                m.abs()
                    .to_cols_array()
                    .iter()
                    .fold(0.0f32, |a, &b| a.max(b)) as f64
            });
            for (i, qi) in q.iter().enumerate() {
                let gi = &g[i * ch..i * ch + ch];
                let gsum: f64 = gi.iter().map(|v| v.abs() as f64).sum();
                // The cubic filters: 4 times (64 taps, slopes summing to at most 3), as in 2D.
                let cubic = if s.filter.is_cubic() { 4.0 } else { 1.0 };
                let tol = 2f64.powi(-20) * 7.0 * gsum * m * 3.0 * cubic;
                let o = ours.queries[i].as_dvec3();
                let d = (o - r.queries[i]).abs().max_element();
                worst_q = worst_q.max(d / tol.max(1e-300));
                assert!(
                    d <= tol,
                    "{format:?} {s:?} query {qi}: {o} vs f64 {}",
                    r.queries[i]
                );
                // A cubic with a matrix: see tests/all/sample2d_backward.rs (the f32 matrix's ulp
                // times the second derivative); checked analytically above.
                if s.weight_bits < 24
                    || r.kink_distance[i] < 0.01
                    || !qi.is_finite()
                    || qi.abs().max_element() > 10.0
                    || (s.filter.is_cubic() && s.matrix.is_some())
                {
                    continue;
                }
                let f = |p: DVec3| {
                    let v = reference::sample_3d_f64(&tex, s, p);
                    (0..ch).map(|c| gi[c] as f64 * v[c]).sum::<f64>()
                };
                let h = 1e-3 / 7.0 / m;
                let p = qi.as_dvec3();
                let fd = DVec3::new(
                    (f(p + DVec3::X * h) - f(p - DVec3::X * h)) / (2.0 * h),
                    (f(p + DVec3::Y * h) - f(p - DVec3::Y * h)) / (2.0 * h),
                    (f(p + DVec3::Z * h) - f(p - DVec3::Z * h)) / (2.0 * h),
                );
                let d = (o - fd).abs().max_element();
                worst_fd = worst_fd.max(d / tol);
                assert!(
                    d <= tol,
                    "{format:?} {s:?} query {qi}: {o} vs central differences {fd}"
                );
                checked += 1;
            }
        }
    }
    println!("texels: {worst_t:.3} of tolerance; dq vs f64: {worst_q:.3}; vs central differences ({checked} queries): {worst_fd:.3}");
    assert!(checked > 5000);
}

/// <g, J x> = <J^T g, x> on both backends (x a random volume and border; tolerance 1e-5 of
/// sum |g value|). With a matrix, |q| <= 4 only (a device's forward may split the matrix's fma).
#[test]
fn dot_product_test_both_backends() {
    let cpu = Cpu::new();
    let gpu = gpu();
    for format in [Format::Rgba32Float, Format::R32Float] {
        let x = volume(format, 60);
        let ch = format.channels();
        let [w, h, d] = SIZE;
        let xs: Vec<f32> = (0..w * h * d)
            .flat_map(|i| {
                let v = reference::sample_3d(
                    &x,
                    &Sampler3d::new(Filter::Nearest, Wrap::Clamp),
                    (Vec3::new((i % w) as f32, (i / w % h) as f32, (i / (w * h)) as f32) + 0.5)
                        / Vec3::new(w as f32, h as f32, d as f32),
                );
                v.as_vec4().to_array()[..ch].to_vec()
            })
            .collect();
        for (si, s0) in samplers().iter().enumerate() {
            let mut s = *s0;
            s.border = Vec4::new(0.3, -0.7, 0.9, 0.2);
            let mut q = queries(4000, 70 + si as u64);
            if s.matrix.is_some() {
                q.retain(|q| q.abs().max_element() <= 4.0);
            }
            let g = grads(q.len(), ch, 80 + si as u64);
            let mut runs: Vec<(&str, Vec<Vec4>, Grad3d)> = vec![(
                "cpu",
                cpu.sample_3d(&x, &s, &q).unwrap(),
                cpu.backward_3d(&x, &s, &q, &g, Wrt::Texels).unwrap(),
            )];
            if let Some(gpu) = gpu {
                let t = gpu.upload_3d(&x).unwrap();
                runs.push((
                    "gpu",
                    gpu.sample_3d(&t, &s, &q).unwrap(),
                    gpu.backward_3d(&t, &s, &q, &g, Wrt::Texels).unwrap(),
                ));
            }
            for (name, out, b) in runs {
                let (mut lhs, mut scale) = (0.0f64, 0.0f64);
                for (i, o) in out.iter().enumerate() {
                    for c in 0..ch {
                        lhs += g[i * ch + c] as f64 * o[c] as f64;
                        scale += (g[i * ch + c] as f64 * o[c] as f64).abs();
                    }
                }
                let mut rhs: f64 = b
                    .texels
                    .iter()
                    .zip(&xs)
                    .map(|(&a, &x)| a as f64 * x as f64)
                    .sum();
                for c in 0..ch {
                    rhs += b.border[c] as f64 * s.border[c] as f64;
                }
                assert!(
                    (lhs - rhs).abs() <= 1e-5 * scale,
                    "{name} {format:?} {s:?}: {lhs} vs {rhs}"
                );
            }
        }
    }
}

/// A 1x1x1 volume (every tap on its texel: gradient = sum g, dq = 0 except through the border),
/// NaN queries (border), wrong lengths and NaN gradients as errors.
#[test]
fn extremes() {
    let cpu = Cpu::new();
    let one = Texture3d::from_r32f(1, 1, 1, &[0.5]).unwrap();
    let q = queries(500, 1);
    let g = grads(q.len(), 1, 2);
    for wrap in [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp] {
        let s = Sampler3d::new(Filter::Linear, wrap);
        let r = cpu
            .backward_3d(&one, &s, &q, &g, Wrt::TexelsAndQueries)
            .unwrap();
        let e = reference::backward_3d(&one, &s, &q, &g);
        assert!((r.texels[0] as f64 - e.texels[0]).abs() <= 1e-6, "{wrap:?}");
        assert!((r.border.x as f64 - e.border.x).abs() <= 1e-6, "{wrap:?}");
        assert!(r.queries.iter().all(|d| *d == Vec3::ZERO), "{wrap:?}");
        if let Some(gpu) = gpu() {
            let t = gpu.upload_3d(&one).unwrap();
            let b = gpu
                .backward_3d(&t, &s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            assert_eq!(bits(&b.texels), bits(&r.texels));
        }
    }
    let s = Sampler3d::default();
    let e = cpu
        .backward_3d(&one, &s, &[Vec3::ZERO], &[f32::INFINITY], Wrt::Texels)
        .unwrap_err();
    assert!(matches!(e, texsample::Error::BadGradient(_)), "{e}");
    let e = cpu
        .backward_3d(&one, &s, &[Vec3::ZERO], &[0.0, 1.0], Wrt::Texels)
        .unwrap_err();
    assert!(matches!(e, texsample::Error::InputLength { .. }), "{e}");
    let r = cpu.backward_3d(&one, &s, &[], &[], Wrt::Texels).unwrap();
    assert_eq!(r.texels, [0.0]);
}
