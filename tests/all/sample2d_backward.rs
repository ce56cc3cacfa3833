//! The 2D backward pass (`kernels/sample2d_backward.wgsl`, `src/cpu/sample2d_backward.rs`):
//! GPU = CPU bit for bit on the texel gradient, the same bits at any thread count, chunking and
//! query order, against the explicit f64 weight scatter, the coordinate gradient against the
//! f64 analytic derivative and f64 central finite differences, the dot-product test, and the
//! extremes.

use crate::common;

use common::{gpu, gpu_with, random_texture, scatter_tolerance};
use glam::{Mat3, Vec2, Vec4};
use texsample::prelude::*;
use texsample::reference;
use texsample::{Cpu, Error, Filter, Format, GpuOptions, Grad2d, Sampler, Texture2d, Wrap, Wrt};

/// A backend's run: (texture, sampler, queries, upstream gradients) -> gradients.
type Run<'a, R> = Box<dyn Fn(&Texture2d, &Sampler, &[Vec2], &[f32]) -> R + 'a>;
/// A forward lookup's results and the backward pass's gradients.
type Both = (Vec<f32>, Grad2d);

const WRAPS: [Wrap; 4] = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp, Wrap::Border];

/// Queries over [-1.5, 2.5]^2 with the extremes mixed in: texel edges and centers, NaN, +-inf,
/// 1e7, -1e-9, subnormals.
fn queries(n: usize, w: u32, h: u32, seed: u64) -> Vec<Vec2> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut q: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.f32() * 4.0 - 1.5, rng.f32() * 4.0 - 1.5))
        .collect();
    let special = [
        f32::NAN,
        f32::INFINITY,
        -1e-9,
        1e7,
        -1e7,
        1e-40,
        0.0,
        1.0,
        0.5 / w as f32,
        1.0 / h as f32,
    ];
    for (k, &s) in special.iter().enumerate() {
        q.push(Vec2::new(s, 0.3));
        q.push(Vec2::new(0.7, s));
        q.push(Vec2::new(s, special[(k + 3) % special.len()]));
    }
    for i in 0..=2 * w {
        q.push(Vec2::new(i as f32 / (2 * w) as f32, 0.25));
    }
    q
}

fn grads(n: usize, ch: usize, seed: u64) -> Vec<f32> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n * ch).map(|_| rng.f32() * 2.0 - 1.0).collect()
}

fn samplers() -> Vec<Sampler> {
    let mut v = Vec::new();
    for filter in Filter::ALL {
        for (i, &wu) in WRAPS.iter().enumerate() {
            let mut s = Sampler::new(filter, wu);
            s.wrap_v = WRAPS[(i + 1) % 4];
            s.border = Vec4::new(0.25, -0.5, 2.0, 1.0);
            v.push(s);
        }
    }
    let mut m = Sampler::new(Filter::Linear, Wrap::Repeat);
    m.matrix = Some(Mat3::from_scale_angle_translation(
        Vec2::new(1.7, -0.6),
        0.4,
        Vec2::new(0.1, -0.3),
    ));
    v.push(m);
    let mut b8 = Sampler::new(Filter::Linear, Wrap::Mirror);
    b8.weight_bits = 8;
    v.push(b8);
    // The cubic filters with the matrix and with 8-bit (rounded t) weights.
    v.push(Sampler {
        filter: Filter::CatmullRom,
        ..m
    });
    v.push(Sampler {
        filter: Filter::CubicBSpline,
        ..b8
    });
    v
}

/// The f64 reference at the kernel's own f32 coordinates: with a texture matrix, the queries are
/// moved by the f32 matrix first (as the kernels do: `texsample::cpu::common::apply_matrix`),
/// the reference runs without it, and its coordinate gradient is projected back through the
/// matrix in f64. (An f32 matrix product rounds the position by an ulp, which moves a weight by
/// ulp * n: at |q| = 1e7 anything. That rounding is the forward lookup's, not the backward's;
/// the finite-difference test below applies the matrix in f64.)
fn reference_of(tex: &Texture2d, s: &Sampler, q: &[Vec2], g: &[f32]) -> reference::Grad2dRef {
    use texsample::cpu::common::{apply_matrix, flush_subnormal};
    let Some(m) = s.matrix else {
        return reference::backward_2d(tex, s, q, g);
    };
    let moved: Vec<Vec2> = q
        .iter()
        .map(|q| {
            let q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
            if q.is_finite() {
                apply_matrix(m.x_axis, m.y_axis, m.z_axis, q)
            } else {
                q
            }
        })
        .collect();
    let mut r = reference::backward_2d(tex, &Sampler { matrix: None, ..*s }, &moved, g);
    let m = m.as_dmat3();
    for d in &mut r.queries {
        *d = glam::DVec2::new(
            m.x_axis.x * d.x + m.x_axis.y * d.y,
            m.y_axis.x * d.x + m.y_axis.y * d.y,
        );
    }
    r
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every format, filter, wrap pair, a matrix and 8-bit weights: the GPU's texel and border
/// gradients are the CPU's bits (integers summed: any order gives the same sum), and so are its
/// coordinate gradients on lavapipe (the same f32 operations in the same order; a device that
/// fuses a multiply-add may differ there, by rounding: tolerance 2^-20 of the largest).
#[test]
fn gpu_equals_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let (mut worst_dq, mut cases) = (0.0f32, 0);
    for (fi, format) in Format::ALL.into_iter().enumerate() {
        let tex = random_texture(format, 13, 7, 10 + fi as u64);
        let ch = format.channels();
        let gt = gpu.upload_2d(&tex).unwrap();
        for (si, s) in samplers().iter().enumerate() {
            let q = queries(3000, 13, 7, si as u64);
            let g = grads(q.len(), ch, 100 + si as u64);
            let a = cpu
                .backward_2d(&tex, s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            let b = gpu
                .backward_2d(&gt, s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            assert_eq!(
                bits(&a.texels),
                bits(&b.texels),
                "{format:?} {s:?}: texel gradient"
            );
            assert_eq!(
                a.border.to_array().map(f32::to_bits),
                b.border.to_array().map(f32::to_bits)
            );
            assert_eq!(a.shift, b.shift);
            let scale = a
                .queries
                .iter()
                .fold(0.0f32, |m, d| m.max(d.abs().max_element()));
            for (x, y) in a.queries.iter().zip(&b.queries) {
                let d = (*x - *y).abs().max_element();
                worst_dq = worst_dq.max(d / scale.max(1e-30));
                assert!(
                    d <= scale * 2f32.powi(-20),
                    "{format:?} {s:?}: dq {x} vs {y}"
                );
            }
            cases += 1;
        }
    }
    println!("{cases} cases: texel gradients identical; largest dq difference {worst_dq:e} of the largest dq");
}

/// The texel gradient is the same bits at 1 and 2 threads, per-thread accumulators or shared
/// atomics, any GPU chunking, and any order of the queries.
#[test]
fn texel_gradient_is_deterministic() {
    let tex = random_texture(Format::Rgba32Float, 64, 48, 3);
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let q = common::random_queries(50_000, -2.0, 3.0, 4);
    let g = grads(q.len(), 4, 5);
    let base = Cpu::with_threads(1)
        .unwrap()
        .backward_2d(&tex, &s, &q, &g, Wrt::Texels)
        .unwrap();
    let mut runs: Vec<(&str, Grad2d)> = vec![
        (
            "2 threads",
            Cpu::with_threads(2)
                .unwrap()
                .backward_2d(&tex, &s, &q, &g, Wrt::Texels)
                .unwrap(),
        ),
        (
            "2 threads, shared atomics",
            Cpu::with_threads(2)
                .unwrap()
                .with_accumulator_bytes(0)
                .backward_2d(&tex, &s, &q, &g, Wrt::Texels)
                .unwrap(),
        ),
    ];
    // Reversed order: the same sums.
    let qr: Vec<Vec2> = q.iter().rev().copied().collect();
    let gr: Vec<f32> = g.chunks(4).rev().flatten().copied().collect();
    runs.push((
        "reversed queries",
        Cpu::new()
            .backward_2d(&tex, &s, &qr, &gr, Wrt::Texels)
            .unwrap(),
    ));
    if let Some(gpu) = gpu() {
        let t = gpu.upload_2d(&tex).unwrap();
        runs.push(("gpu", gpu.backward_2d(&t, &s, &q, &g, Wrt::Texels).unwrap()));
        runs.push((
            "gpu reversed",
            gpu.backward_2d(&t, &s, &qr, &gr, Wrt::Texels).unwrap(),
        ));
        let small = gpu_with(GpuOptions {
            max_binding_bytes: Some(4096),
            max_workgroups: Some(3),
            ..Default::default()
        })
        .unwrap();
        let t = small.upload_2d(&tex).unwrap();
        runs.push((
            "gpu, 64-query chunks",
            small.backward_2d(&t, &s, &q, &g, Wrt::Texels).unwrap(),
        ));
    }
    for (name, r) in &runs {
        assert_eq!(bits(&r.texels), bits(&base.texels), "{name}");
        println!(
            "{name}: identical to 1 thread ({} texel channels)",
            r.texels.len()
        );
    }
}

/// Against the explicit f64 scatter of the f64 reference's weights. Tolerance per texel
/// channel: 2^-22 of sum |weight * g| over its taps (the kernel's weight is the exact one
/// rounded to 24 bits and its products to f32, about 2^-23 each; the fixed point adds
/// 2^-(shift + 1) a tap, far less) plus one f32 rounding of the result.
#[test]
fn texel_gradient_matches_f64_scatter() {
    let cpu = Cpu::new();
    let mut worst = 0.0f64;
    for format in [Format::Rgba32Float, Format::R32Float, Format::Rgba8Unorm] {
        let tex = random_texture(format, 9, 11, 7);
        let ch = format.channels();
        for (si, s) in samplers().iter().enumerate() {
            let q = queries(4000, 9, 11, 20 + si as u64);
            let g = grads(q.len(), ch, 30 + si as u64);
            let ours = cpu.backward_2d(&tex, s, &q, &g, Wrt::Texels).unwrap();
            let r = reference_of(&tex, s, &q, &g);
            for (i, (&o, &e)) in ours.texels.iter().zip(&r.texels).enumerate() {
                let tol = scatter_tolerance(s.filter, e, r.texels_abs[i], r.taps_abs[i]);
                let d = (o as f64 - e).abs();
                worst = worst.max(d / tol.max(1e-300));
                assert!(
                    d <= tol,
                    "{format:?} {s:?} texel channel {i}: {o} vs {e} (tol {tol:e})"
                );
            }
            for c in 0..ch {
                let d = (ours.border[c] as f64 - r.border[c]).abs();
                assert!(
                    d <= 1e-5 * r.border[c].abs().max(1.0),
                    "border {c}: {} vs {}",
                    ours.border[c],
                    r.border[c]
                );
            }
        }
    }
    println!("largest texel-gradient difference: {worst:.3} of its tolerance");
}

/// The f64 lookup at f64 coordinates q (the sampler's matrix applied in f64).
fn f64_value(tex: &Texture2d, s: &Sampler, q: glam::DVec2, g: &[f32]) -> f64 {
    let p = match s.matrix {
        Some(m) => {
            let m = m.as_dmat3();
            glam::DVec2::new(
                m.x_axis.x * q.x + m.y_axis.x * q.y + m.z_axis.x,
                m.x_axis.y * q.x + m.y_axis.y * q.y + m.z_axis.y,
            )
        }
        None => q,
    };
    let v = reference::sample_2d_uv(tex, s, p);
    (0..g.len()).map(|c| g[c] as f64 * v[c]).sum()
}

/// The coordinate gradient against the f64 analytic derivative and against f64 central
/// finite differences of the f64 reference (step 1e-3 texel; queries at least 0.01 texel from
/// a kink, so the difference quotient of the piecewise-bilinear function is exact up to f64
/// rounding). Tolerance: 2^-20 * n * sum_c |g_c| * (largest matrix entry) for texels in [0, 1]
/// (f32 texel differences, blends and products round by 2^-24 each, a few of them, and the
/// result is scaled by n = 8); measured about 1/7 of it. 8-bit weights are compared with the
/// reference's same rounded weights; the FD check skips them (their lookup is a staircase).
/// The cubic filters: 4 times that (16 taps whose slopes sum to at most 3 in magnitude, each
/// slope from Horner's rule); their FD check skips queries within 0.01 texel of an integer
/// position too, where the second derivative jumps (Keys) and a central difference is off by
/// step * jump.
#[test]
fn coordinate_gradient_matches_f64_derivative_and_finite_differences() {
    let cpu = Cpu::new();
    let (mut worst_ref, mut worst_fd, mut checked) = (0.0f64, 0.0f64, 0);
    for format in [Format::Rgba32Float, Format::R32Float, Format::Rgba16Float] {
        let tex = random_texture(format, 8, 5, 9);
        let ch = format.channels();
        for (si, s) in samplers()
            .iter()
            .enumerate()
            .filter(|(_, s)| s.filter != Filter::Nearest)
        {
            let q = queries(2000, 8, 5, 40 + si as u64);
            let g = grads(q.len(), ch, 50 + si as u64);
            let ours = cpu
                .backward_2d(&tex, s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            let r = reference_of(&tex, s, &q, &g);
            for (i, qi) in q.iter().enumerate() {
                let gi = &g[i * ch..i * ch + ch];
                let gsum: f64 = gi.iter().map(|v| v.abs() as f64).sum();
                let m = s.matrix.map_or(1.0, |m| {
                    m.x_axis
                        .abs()
                        .max_element()
                        .max(m.y_axis.abs().max_element()) as f64
                });
                let cubic = if s.filter.is_cubic() { 4.0 } else { 1.0 };
                let tol = 2f64.powi(-20) * 8.0 * gsum * m * cubic;
                let o = ours.queries[i].as_dvec2();
                let d = (o - r.queries[i]).abs().max_element();
                worst_ref = worst_ref.max(d / tol);
                assert!(
                    d <= tol,
                    "{format:?} {s:?} query {qi}: {o} vs f64 {}",
                    r.queries[i]
                );
                // A cubic with a matrix: the kernel's f32 matrix product moves the position by
                // an ulp, which moves a cubic's derivative by that times its second derivative
                // (bilinear has none inside a cell); the analytic check above covers it at the
                // kernel's own coordinates.
                if s.weight_bits < 24
                    || r.kink_distance[i] < 0.01
                    || !qi.is_finite()
                    || qi.abs().max_element() > 10.0
                    || (s.filter.is_cubic() && s.matrix.is_some())
                {
                    continue;
                }
                let p = qi.as_dvec2();
                let h = 1e-3 / 8.0 / m;
                let fd = glam::DVec2::new(
                    (f64_value(&tex, s, p + glam::DVec2::X * h, gi)
                        - f64_value(&tex, s, p - glam::DVec2::X * h, gi))
                        / (2.0 * h),
                    (f64_value(&tex, s, p + glam::DVec2::Y * h, gi)
                        - f64_value(&tex, s, p - glam::DVec2::Y * h, gi))
                        / (2.0 * h),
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
    println!("dq vs f64 derivative: largest {worst_ref:.3} of tolerance; vs central differences ({checked} queries): {worst_fd:.3}");
    assert!(checked > 10_000);
}

/// <g, J x> = <J^T g, x>: the forward lookup of a random texture x (with a random border)
/// dotted with g equals the texel and border gradients dotted with x and the border, in f64
/// over f32 results. Tolerance 1e-5 of sum |g| |value| (f32 blends and products; measured
/// about 1e-9).
#[test]
fn dot_product_test_both_backends() {
    let cpu = Cpu::new();
    let mut backends: Vec<(&str, Run<Both>)> = vec![(
        "cpu",
        Box::new(|t, s, q, g| {
            let mut out = vec![0.0; g.len()];
            cpu.sample_2d_into(t, s, q, &mut out).unwrap();
            (out, cpu.backward_2d(t, s, q, g, Wrt::Texels).unwrap())
        }),
    )];
    if let Some(gpu) = gpu() {
        backends.push((
            "gpu",
            Box::new(|t, s, q, g| {
                let gt = gpu.upload_2d(t).unwrap();
                let mut out = vec![0.0; g.len()];
                gpu.sample_2d_into(&gt, s, q, &mut out).unwrap();
                (out, gpu.backward_2d(&gt, s, q, g, Wrt::Texels).unwrap())
            }),
        ));
    }
    for (name, run) in backends {
        let mut worst = 0.0f64;
        for format in [Format::Rgba32Float, Format::R32Float] {
            let x = random_texture(format, 17, 12, 60);
            let ch = format.channels();
            for (si, s0) in samplers().iter().enumerate() {
                let mut s = *s0;
                s.border = Vec4::new(0.3, -0.7, 0.9, 0.2);
                let mut q = queries(5000, 17, 12, 70 + si as u64);
                if s.matrix.is_some() {
                    // A device's forward lookup may split the matrix's fma (lavapipe does), the
                    // backward pass applies it once on the host: at |q| = 1e7 the two read other
                    // texels. Below 4 they differ by ulps of a weight.
                    q.retain(|q| q.abs().max_element() <= 4.0);
                }
                let g = grads(q.len(), ch, 80 + si as u64);
                let (out, b) = run(&x, &s, &q, &g);
                let lhs: f64 = g.iter().zip(&out).map(|(&g, &o)| g as f64 * o as f64).sum();
                let scale: f64 = g
                    .iter()
                    .zip(&out)
                    .map(|(&g, &o)| (g as f64 * o as f64).abs())
                    .sum();
                let ch4 = |v: Vec4| v.to_array()[..ch].to_vec();
                let xs: Vec<f32> = (0..17 * 12)
                    .flat_map(|i| ch4(x.texel(i % 17, i / 17).unwrap()))
                    .collect();
                let mut rhs: f64 = b
                    .texels
                    .iter()
                    .zip(&xs)
                    .map(|(&a, &x)| a as f64 * x as f64)
                    .sum();
                for c in 0..ch {
                    rhs += b.border[c] as f64 * s.border[c] as f64;
                }
                let d = (lhs - rhs).abs();
                worst = worst.max(d / scale);
                assert!(
                    d <= 1e-5 * scale,
                    "{name} {format:?} {s:?}: <g, Jx> {lhs} vs <J^T g, x> {rhs}"
                );
            }
        }
        println!("{name}: largest |<g, Jx> - <J^T g, x>| = {worst:e} of sum |g value|");
    }
}

/// Extremes: a 1x1 texture (every tap on one texel: its gradient is sum g, dq = 0), NaN and
/// infinite queries (the border color's gradient), all queries on one texel (the fixed point's
/// bound: within N 2^-(shift+1) of the f64 sum, before the f32 rounding), zero gradients,
/// no queries, and the errors.
#[test]
fn extremes() {
    let cpu = Cpu::new();
    let mut backends: Vec<(&str, Run<Result<Grad2d, Error>>)> = vec![(
        "cpu",
        Box::new(move |t, s, q, g| cpu.backward_2d(t, s, q, g, Wrt::TexelsAndQueries)),
    )];
    if let Some(gpu) = gpu() {
        backends.push((
            "gpu",
            Box::new(move |t, s, q, g| {
                gpu.backward_2d(&gpu.upload_2d(t)?, s, q, g, Wrt::TexelsAndQueries)
            }),
        ));
    }
    for (name, run) in &backends {
        let one = Texture2d::from_r32f(1, 1, &[0.75]).unwrap();
        let q = queries(1000, 1, 1, 1);
        let g = grads(q.len(), 1, 2);
        for (wrap, filter) in WRAPS.into_iter().flat_map(|w| {
            [Filter::Linear]
                .into_iter()
                .chain(Filter::CUBIC)
                .map(move |f| (w, f))
        }) {
            let s = Sampler::new(filter, wrap);
            let r = run(&one, &s, &q, &g).unwrap();
            let e = reference::backward_2d(&one, &s, &q, &g);
            let tol = 1e-6 + scatter_tolerance(filter, 0.0, 0.0, e.taps_abs[0]);
            assert!(
                (r.texels[0] as f64 - e.texels[0]).abs() <= tol,
                "{name} 1x1 {filter:?} {wrap:?}: {} vs {}",
                r.texels[0],
                e.texels[0]
            );
            assert!(
                (r.border.x as f64 - e.border.x).abs() <= tol,
                "{name} 1x1 {filter:?} {wrap:?} border"
            );
            // One texel under every tap: the lookup is constant, dq zero (linear: exactly; the
            // cubic slopes' f32 sum within 2^-20 of their largest, 3, times n = 1).
            if wrap != Wrap::Border {
                let lim = if filter.is_cubic() {
                    3.0 * 2f32.powi(-20)
                } else {
                    0.0
                };
                assert!(
                    r.queries.iter().all(|d| d.abs().max_element() <= lim),
                    "{name} 1x1 {filter:?} {wrap:?}: dq not zero"
                );
            }
        }
        // Non-finite queries: all to the border; dq zero.
        let tex = random_texture(Format::Rgba32Float, 4, 4, 3);
        let s = Sampler::new(Filter::Linear, Wrap::Repeat);
        let q = vec![
            Vec2::new(f32::NAN, 0.5),
            Vec2::new(0.5, f32::INFINITY),
            Vec2::new(f32::NEG_INFINITY, f32::NAN),
        ];
        let g = vec![1.0, 2.0, 3.0, 4.0, 0.5, 0.5, 0.5, 0.5, -1.0, 0.0, 1.0, 2.0];
        let r = run(&tex, &s, &q, &g).unwrap();
        assert_eq!(r.border, Vec4::new(0.5, 2.5, 4.5, 6.5), "{name}");
        assert!(r.texels.iter().all(|&t| t == 0.0));
        assert!(r.queries.iter().all(|d| *d == Vec2::ZERO));
        // Contention: 2^16 queries on one texel center (nearest and linear both weigh it 1).
        let n = 1 << 16;
        let q = vec![Vec2::new(2.5 / 4.0, 1.5 / 4.0); n];
        let g = grads(n, 4, 9);
        for filter in [Filter::Nearest, Filter::Linear] {
            let r = run(&tex, &Sampler::new(filter, Wrap::Clamp), &q, &g).unwrap();
            let k = (4 + 2) * 4;
            for c in 0..4 {
                let exact: f64 = (0..n).map(|i| g[4 * i + c] as f64).sum();
                let bound = n as f64 * 2f64.powi(-(r.shift + 1)) + exact.abs() * 2f64.powi(-24);
                let d = (r.texels[k + c] as f64 - exact).abs();
                assert!(
                    d <= bound,
                    "{name} {filter:?}: one texel {} vs {exact} (bound {bound:e})",
                    r.texels[k + c]
                );
            }
        }
        // Zero gradients; no queries.
        let r = run(&tex, &s, &[Vec2::splat(0.3); 5], &[0.0; 20]).unwrap();
        assert!(r.texels.iter().all(|&t| t == 0.0) && r.border == Vec4::ZERO);
        let r = run(&tex, &s, &[], &[]).unwrap();
        assert_eq!(r.texels.len(), 64);
        assert!(r.queries.is_empty());
        // Errors: a NaN gradient, a wrong length.
        let e = run(
            &tex,
            &s,
            &[Vec2::ZERO; 2],
            &[0.0, 1.0, f32::NAN, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
        .unwrap_err();
        assert!(matches!(e, Error::BadGradient(_)), "{e}");
        assert!(e.to_string().contains("value 2 (query 0)"), "{e}");
        let e = run(&tex, &s, &[Vec2::ZERO; 2], &[0.0; 7]).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InputLength {
                    expected: 8,
                    got: 7,
                    ..
                }
            ),
            "{e}"
        );
        println!("{name}: extremes hold");
    }
}

/// The loop of examples/05_fit_texture.rs in small (32x32 rgba, 2^14 observations, 8 steps of
/// plain gradient descent): the two backends' textures are the same bits after every step
/// (texel gradients are integer sums; the forward lookups are bit-identical on lavapipe, so the
/// upstream gradients are too).
#[test]
fn fitting_loop_is_identical_on_both_backends() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let q = common::random_queries(1 << 14, 0.0, 1.0, 11);
    let truth = random_texture(Format::Rgba32Float, 32, 32, 12);
    let obs: Vec<f32> = common::flat(&cpu.sample_2d(&truth, &s, &q).unwrap());
    let step = |b: &dyn Fn(&Texture2d, &mut [f32]) -> Grad2d, x: &mut Vec<f32>| {
        let tex = Texture2d::from_rgba32f_flat(32, 32, x).unwrap();
        let mut pred = vec![0.0; obs.len()];
        let g = b(&tex, &mut pred);
        for (x, g) in x.iter_mut().zip(&g.texels) {
            *x -= 3000.0 * g;
        }
    };
    let on_cpu = |t: &Texture2d, pred: &mut [f32]| {
        cpu.sample_2d_into(t, &s, &q, pred).unwrap();
        let g: Vec<f32> = pred
            .iter()
            .zip(&obs)
            .map(|(p, o)| 2.0 * (p - o) / obs.len() as f32)
            .collect();
        cpu.backward_2d(t, &s, &q, &g, Wrt::Texels).unwrap()
    };
    let on_gpu = |t: &Texture2d, pred: &mut [f32]| {
        let t = gpu.upload_2d(t).unwrap();
        gpu.sample_2d_into(&t, &s, &q, pred).unwrap();
        let g: Vec<f32> = pred
            .iter()
            .zip(&obs)
            .map(|(p, o)| 2.0 * (p - o) / obs.len() as f32)
            .collect();
        gpu.backward_2d(&t, &s, &q, &g, Wrt::Texels).unwrap()
    };
    let (mut a, mut b) = (vec![0.5f32; 32 * 32 * 4], vec![0.5f32; 32 * 32 * 4]);
    let err = |x: &[f32]| {
        let t = Texture2d::from_rgba32f_flat(32, 32, x).unwrap();
        let p = common::flat(&cpu.sample_2d(&t, &s, &q).unwrap());
        p.iter()
            .zip(&obs)
            .map(|(p, o)| (p - o).powi(2))
            .sum::<f32>()
            / obs.len() as f32
    };
    let before = err(&a);
    for k in 0..8 {
        step(&on_cpu, &mut a);
        step(&on_gpu, &mut b);
        assert_eq!(bits(&a), bits(&b), "step {k}");
    }
    let after = err(&a);
    println!("8 steps: loss {before:.5} -> {after:.5}, textures identical after each");
    assert!(after < 0.5 * before);
}
