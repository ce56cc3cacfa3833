//! The cube backward pass (`kernels/cube_sample_backward.wgsl`, `src/cpu/cube_sample_backward.rs`):
//! GPU = CPU bit for bit on the texel gradient, the same bits at any thread count and query
//! order, against the explicit f64 scatter of the f64 reference's taps, the direction gradient
//! against the f64 derivative and f64 central differences, the dot-product test, and the
//! extremes (1x1 faces, zero/NaN/inf directions, lengths 1e-30 to 1e30, face corners and ties).

use crate::common;

use common::{gpu, scatter_tolerance};
use glam::{DVec3, Vec3, Vec4};
use texsample::prelude::*;
use texsample::reference;
use texsample::{Cpu, Filter, Format, GradCube, TextureCube, Wrt};

/// Nearest, bilinear within the face, seamless.
const MODES: [(Filter, bool); 3] = [
    (Filter::Nearest, false),
    (Filter::Linear, false),
    (Filter::Linear, true),
];

fn faces(format: Format, n: u32, seed: u64) -> TextureCube {
    TextureCube::from_faces(std::array::from_fn(|i| {
        common::random_texture(format, n, n, seed + i as u64)
    }))
    .unwrap()
}

/// Corners, edges, axes, their ulp neighbours (ties between faces), random directions of
/// lengths 1e-30 to 1e30, and the ones that select no face.
fn directions(n: usize) -> Vec<Vec3> {
    let mut d = common::cube_directions(n);
    d.extend([
        Vec3::ZERO,
        Vec3::new(f32::NAN, 1.0, 0.0),
        Vec3::new(0.0, f32::INFINITY, 1.0),
        Vec3::new(1e-40, -1e-40, 0.0),
        Vec3::new(1e7, -1e-9, 3.0),
    ]);
    d
}

fn grads(n: usize, seed: u64) -> Vec<Vec4> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n)
        .map(|_| Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()) * 2.0 - 1.0)
        .collect()
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

const NONE: Vec4 = Vec4::new(0.25, -0.5, 2.0, 1.0);

/// GPU = CPU: texel and none-color gradients bit for bit (integer sums of the same products:
/// the face selection runs on the host for both), direction gradients within 2^-20 of each
/// query's largest component (bit for bit on lavapipe; a fusing GPU may contract the blend's
/// slopes); 4 formats x 3 modes x face sizes 1, 5, 16.
#[test]
fn gpu_equals_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let dirs = directions(20_000);
    let (mut worst, mut cases, mut same) = (0.0f32, 0, 0usize);
    for format in [
        Format::Rgba32Float,
        Format::R32Float,
        Format::Rgba8Unorm,
        Format::Rgba16Float,
    ] {
        for n in [1u32, 5, 16] {
            let cube = faces(format, n, 3);
            let gc = gpu.upload_cube(&cube).unwrap();
            for (mi, (filter, seamless)) in MODES.into_iter().enumerate() {
                let g = grads(dirs.len(), 10 + mi as u64);
                let w = Wrt::TexelsAndQueries;
                let a = cpu
                    .backward_cube(&cube, filter, seamless, NONE, &dirs, &g, w)
                    .unwrap();
                let b = gpu
                    .backward_cube(&gc, filter, seamless, NONE, &dirs, &g, w)
                    .unwrap();
                let what = format!("{format:?} {n} {filter:?} seamless {seamless}");
                assert_eq!(bits(&a.texels), bits(&b.texels), "{what}");
                assert_eq!(
                    a.border.to_array().map(f32::to_bits),
                    b.border.to_array().map(f32::to_bits),
                    "{what}"
                );
                for (x, y) in a.queries.iter().zip(&b.queries) {
                    let d = (*x - *y).abs().max_element();
                    let scale = x.abs().max_element();
                    worst = worst.max(d / scale.max(f32::MIN_POSITIVE));
                    same +=
                        (x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits)) as usize;
                    assert!(d <= scale * 2f32.powi(-20), "{what}: dq {x} vs {y}");
                }
                assert!(a.texels.iter().any(|t| *t != 0.0), "vacuous: {what}");
                cases += 1;
            }
        }
    }
    println!(
        "{cases} cases of {} directions: texel gradients identical; direction gradients \
         identical for {same} of {}, largest difference {worst:e} of the query's largest",
        dirs.len(),
        cases * dirs.len()
    );
}

/// 1 vs 2 threads, shared atomics, reversed directions, GPU: the same bits.
#[test]
fn texel_gradient_is_deterministic() {
    let cube = faces(Format::Rgba32Float, 9, 5);
    let dirs = directions(60_000);
    let g = grads(dirs.len(), 6);
    let (f, s) = (Filter::Linear, true);
    let w = Wrt::Texels;
    let base = Cpu::with_threads(1)
        .unwrap()
        .backward_cube(&cube, f, s, NONE, &dirs, &g, w)
        .unwrap();
    let dr: Vec<Vec3> = dirs.iter().rev().copied().collect();
    let gr: Vec<Vec4> = g.iter().rev().copied().collect();
    let two = Cpu::with_threads(2).unwrap();
    let shared = Cpu::new().with_accumulator_bytes(0);
    let mut runs: Vec<(&str, GradCube)> = vec![
        (
            "2 threads",
            two.backward_cube(&cube, f, s, NONE, &dirs, &g, w).unwrap(),
        ),
        (
            "shared atomics",
            shared
                .backward_cube(&cube, f, s, NONE, &dirs, &g, w)
                .unwrap(),
        ),
        (
            "reversed",
            Cpu::new()
                .backward_cube(&cube, f, s, NONE, &dr, &gr, w)
                .unwrap(),
        ),
    ];
    if let Some(gpu) = gpu() {
        let t = gpu.upload_cube(&cube).unwrap();
        runs.push((
            "gpu reversed",
            gpu.backward_cube(&t, f, s, NONE, &dr, &gr, w).unwrap(),
        ));
    }
    for (name, r) in &runs {
        assert_eq!(bits(&r.texels), bits(&base.texels), "{name}");
        assert_eq!(r.border, base.border, "{name}");
        println!("{name}: identical to 1 thread");
    }
}

/// A texel position's error against f64: the CPU's s, t are within 1.2e-7 of f64 and fixed
/// point floors them to 2^-29 (tests/all/cube_sample.rs), times n texels a face.
fn pos_tol(n: u32) -> f64 {
    n as f64 * (1.2e-7 + 2f64.powi(-29))
}

/// Against the f64 reference's taps: the texel gradient against their explicit scatter
/// (tolerance: scatter_tolerance's, plus the weights' move with the position, 2 pos_tol per
/// tap, times sum |g|; nearest: directions within pos_tol of a texel boundary left out, as
/// there f32 and f64 may pick neighbours), the direction gradient against the f64 derivative
/// (away from texel boundaries and face ties, 1e-4 texel) and against f64 central differences
/// (step 1e-3 texel, >= 0.01 texel from them, |d| in [0.5, 2]); tolerance 2^-18 n sum|g| /
/// |ma| (texels in [0, 1]: |d value / d(s, t)| <= n, |d(s, t) / dd| <= 1 / |ma|).
#[test]
fn matches_f64_scatter_derivative_and_central_differences() {
    let cpu = Cpu::new();
    let (mut worst_t, mut worst_q, mut worst_fd) = (0.0f64, 0.0f64, 0.0f64);
    let (mut checked_q, mut checked_fd) = (0usize, 0usize);
    for format in [Format::Rgba32Float, Format::R32Float] {
        let ch = format.channels();
        for n in [1u32, 5, 8] {
            let cube = faces(format, n, 20);
            for (mi, (filter, seamless)) in MODES.into_iter().enumerate() {
                let mut dirs = directions(12_000);
                if filter == Filter::Nearest {
                    dirs.retain(|d| {
                        let (_, s, t) = reference::cube_face(*d);
                        let near = |c: f64| {
                            let p = c * n as f64;
                            (p - p.round()).abs() <= pos_tol(n)
                        };
                        !near(s) && !near(t)
                    });
                }
                let g = grads(dirs.len(), 30 + mi as u64);
                let ours = cpu
                    .backward_cube(
                        &cube,
                        filter,
                        seamless,
                        NONE,
                        &dirs,
                        &g,
                        Wrt::TexelsAndQueries,
                    )
                    .unwrap();
                let r = reference::backward_cube(&cube, filter, seamless, &dirs, &g);
                let what = format!("{format:?} {n} {filter:?} seamless {seamless}");
                for (i, (&o, &e)) in ours.texels.iter().zip(&r.texels).enumerate() {
                    let tol = scatter_tolerance(filter, e, r.texels_abs[i], r.taps_abs[i])
                        + 2.0 * pos_tol(n) * r.taps_abs[i];
                    let d = (o as f64 - e).abs();
                    worst_t = worst_t.max(d / tol.max(1e-300));
                    assert!(d <= tol, "{what} texel channel {i}: {o} vs {e}");
                }
                for c in 0..ch {
                    let d = (ours.border[c] as f64 - r.border[c]).abs();
                    assert!(d <= 1e-5 * dirs.len() as f64, "{what} none color");
                }
                if filter == Filter::Nearest {
                    assert!(ours.queries.iter().all(|q| *q == Vec3::ZERO), "{what}");
                    continue;
                }
                for (i, di) in dirs.iter().enumerate() {
                    let gi = g[i].to_array();
                    let gsum: f64 = gi[..ch].iter().map(|v| v.abs() as f64).sum();
                    let (Some(_), _, _) = reference::cube_face(*di) else {
                        assert_eq!(ours.queries[i], Vec3::ZERO, "{what} no face");
                        continue;
                    };
                    if r.kink_distance[i] < 1e-4 {
                        continue;
                    }
                    let dd = di.as_dvec3();
                    let ma = dd.abs().max_element();
                    let tol = 2f64.powi(-18) * n as f64 * gsum / ma;
                    let o = ours.queries[i].as_dvec3();
                    let d = (o - r.queries[i]).abs().max_element();
                    worst_q = worst_q.max(d / tol);
                    assert!(d <= tol, "{what} {di}: {o} vs f64 {}", r.queries[i]);
                    checked_q += 1;
                    let len = dd.length();
                    if r.kink_distance[i] < 0.01 || !(0.5..=2.0).contains(&len) {
                        continue;
                    }
                    let f = |p: DVec3| {
                        let v = reference::sample_cube_f64(&cube, filter, seamless, NONE, p);
                        (0..ch).map(|c| gi[c] as f64 * v[c]).sum::<f64>()
                    };
                    // 1e-3 texel: a face is 2 |ma| wide over n texels.
                    let h = 1e-3 * 2.0 * ma / n as f64;
                    let fd = DVec3::new(
                        (f(dd + DVec3::X * h) - f(dd - DVec3::X * h)) / (2.0 * h),
                        (f(dd + DVec3::Y * h) - f(dd - DVec3::Y * h)) / (2.0 * h),
                        (f(dd + DVec3::Z * h) - f(dd - DVec3::Z * h)) / (2.0 * h),
                    );
                    let d = (o - fd).abs().max_element();
                    worst_fd = worst_fd.max(d / tol);
                    assert!(d <= tol, "{what} {di}: {o} vs central differences {fd}");
                    checked_fd += 1;
                }
            }
        }
    }
    println!(
        "texels: {worst_t:.3} of tolerance; dq vs f64 ({checked_q} directions): {worst_q:.3}; \
         vs central differences ({checked_fd}): {worst_fd:.3}"
    );
    assert!(checked_fd > 20_000, "{checked_fd}");
}

/// The texels of `cubes` (levels) in the gradient's layout, decoded as the lookups read them.
fn cube_values(cubes: &[TextureCube], ch: usize) -> Vec<f32> {
    let s = texsample::Sampler::new(Filter::Nearest, texsample::Wrap::Clamp);
    let mut v = Vec::new();
    for c in cubes {
        let n = c.size() as usize;
        for f in texsample::CubeFace::ALL {
            for i in 0..n * n {
                let p = glam::Vec2::new((i % n) as f32 + 0.5, (i / n) as f32 + 0.5) / n as f32;
                let t = reference::sample_2d(c.face(f), &s, p);
                v.extend_from_slice(&t.as_vec4().to_array()[..ch]);
            }
        }
    }
    v
}

/// |<g, J x> - <J^T g, x>| / sum |g value|, for the forward results `out` of texels `xs` and
/// the none color, and the backward pass `b` of upstream gradients `g`.
fn dot_product_gap(out: &[Vec4], g: &[Vec4], b: &GradCube, xs: &[f32], ch: usize) -> f64 {
    let (mut lhs, mut scale) = (0.0f64, 0.0f64);
    for (o, gi) in out.iter().zip(g) {
        for c in 0..ch {
            lhs += gi[c] as f64 * o[c] as f64;
            scale += (gi[c] as f64 * o[c] as f64).abs();
        }
    }
    let mut rhs: f64 = b
        .texels
        .iter()
        .zip(xs)
        .map(|(&a, &x)| a as f64 * x as f64)
        .sum();
    for c in 0..ch {
        rhs += b.border[c] as f64 * NONE[c] as f64;
    }
    (lhs - rhs).abs() / scale
}

/// <g, J x> = <J^T g, x> on both backends (x random faces and none color; tolerance 1e-5 of
/// sum |g value|).
#[test]
fn dot_product_test_both_backends() {
    let cpu = Cpu::new();
    let gpu = gpu();
    let dirs = directions(30_000);
    for format in [Format::Rgba32Float, Format::R32Float] {
        let ch = format.channels();
        let x = faces(format, 6, 60);
        let xs = cube_values(std::slice::from_ref(&x), ch);
        for (mi, (filter, seamless)) in MODES.into_iter().enumerate() {
            let g = grads(dirs.len(), 70 + mi as u64);
            let w = Wrt::Texels;
            let mut runs: Vec<(&str, Vec<Vec4>, GradCube)> = vec![(
                "cpu",
                cpu.sample_cube(&x, filter, seamless, NONE, &dirs).unwrap(),
                cpu.backward_cube(&x, filter, seamless, NONE, &dirs, &g, w)
                    .unwrap(),
            )];
            if let Some(gpu) = gpu {
                let t = gpu.upload_cube(&x).unwrap();
                runs.push((
                    "gpu",
                    gpu.sample_cube(&t, filter, seamless, NONE, &dirs).unwrap(),
                    gpu.backward_cube(&t, filter, seamless, NONE, &dirs, &g, w)
                        .unwrap(),
                ));
            }
            for (name, out, b) in runs {
                let rel = dot_product_gap(&out, &g, &b, &xs, ch);
                println!("{name} {format:?} {filter:?} seamless {seamless}: |<g, Jx> - <J^T g, x>| = {rel:.1e} of sum |g value|");
                assert!(rel <= 1e-5, "{name} {format:?} {filter:?} {seamless}");
            }
        }
    }
}

/// 1x1 faces (every tap on a face's one texel: the gradients sum to sum g; no direction
/// gradient without seamless), a seamless corner by hand, the directions that select no face
/// (to the none color), the 1/|d| scaling of the direction gradient, and the errors.
#[test]
fn extremes() {
    let cpu = Cpu::new();
    let dirs = directions(3000);
    let g = grads(dirs.len(), 2);
    let one = faces(Format::R32Float, 1, 9);
    for (filter, seamless) in MODES {
        let r = cpu
            .backward_cube(
                &one,
                filter,
                seamless,
                NONE,
                &dirs,
                &g,
                Wrt::TexelsAndQueries,
            )
            .unwrap();
        let e = reference::backward_cube(&one, filter, seamless, &dirs, &g);
        let total: f64 = r.texels.iter().map(|&v| v as f64).sum::<f64>() + r.border.x as f64;
        let want: f64 = g.iter().map(|v| v.x as f64).sum();
        assert!(
            (total - want).abs() <= 1e-4,
            "{filter:?} {seamless}: {total} vs {want}"
        );
        for (a, b) in r.texels.iter().zip(&e.texels) {
            assert!(
                (*a as f64 - b).abs() <= 1e-4,
                "{filter:?} {seamless}: {a} vs {b}"
            );
        }
        if !seamless {
            assert!(r.queries.iter().all(|d| *d == Vec3::ZERO), "{filter:?}");
        }
        assert!(
            r.queries.iter().all(|d| d.is_finite()),
            "{filter:?} {seamless}"
        );
        if let Some(gpu) = gpu() {
            let t = gpu.upload_cube(&one).unwrap();
            let b = gpu
                .backward_cube(&t, filter, seamless, NONE, &dirs, &g, Wrt::TexelsAndQueries)
                .unwrap();
            assert_eq!(bits(&b.texels), bits(&r.texels), "{filter:?} {seamless}");
        }
    }
    // The corner (1, 1, 1) of 4x4 faces, seamless: +Z (the tie rule), texel (3, 0) and the two
    // beyond its edges; the fourth, on no face, hands a third of its weight to each.
    let cube = faces(Format::R32Float, 4, 1);
    let corner = [Vec3::ONE];
    let r = cpu
        .backward_cube(
            &cube,
            Filter::Linear,
            true,
            NONE,
            &corner,
            &[Vec4::X],
            Wrt::Texels,
        )
        .unwrap();
    let hit: Vec<(usize, f32)> = r
        .texels
        .iter()
        .enumerate()
        .filter(|(_, v)| **v != 0.0)
        .map(|(i, v)| (i, *v))
        .collect();
    assert_eq!(hit.len(), 3, "{hit:?}");
    for (i, v) in &hit {
        assert!((v - 1.0 / 3.0).abs() <= 1e-7, "texel {i}: {v}");
    }
    assert!(hit.iter().any(|(i, _)| i / 16 == 4), "{hit:?}: one on +Z");
    // No face: the none color takes it all.
    let none_dirs = [
        Vec3::ZERO,
        Vec3::new(f32::NAN, 0.0, 1.0),
        Vec3::splat(f32::INFINITY),
    ];
    let r = cpu
        .backward_cube(
            &cube,
            Filter::Linear,
            true,
            NONE,
            &none_dirs,
            &[Vec4::ONE; 3],
            Wrt::TexelsAndQueries,
        )
        .unwrap();
    assert_eq!(r.border.x, 3.0);
    assert!(r.texels.iter().all(|v| *v == 0.0));
    assert!(r.queries.iter().all(|d| *d == Vec3::ZERO));
    // The direction gradient is orthogonal to the direction and scales as 1 / |d|.
    let cube4 = faces(Format::Rgba32Float, 8, 2);
    let d = Vec3::new(0.3, -0.2, 0.9);
    let at = |k: f32| {
        cpu.backward_cube(
            &cube4,
            Filter::Linear,
            false,
            NONE,
            &[d * k],
            &[Vec4::ONE],
            Wrt::TexelsAndQueries,
        )
        .unwrap()
        .queries[0]
    };
    let (q1, q8) = (at(1.0), at(8.0));
    assert!(
        q1.dot(d).abs() <= 1e-5 * q1.length() * d.length(),
        "{q1} . {d}"
    );
    assert!(
        (q1 - q8 * 8.0).abs().max_element() <= 1e-5 * q1.abs().max_element(),
        "{q1} vs 8 x {q8}"
    );
    assert!(q1.length() > 0.0);
    // Errors: the length, a NaN gradient, a cubic filter.
    let e = cpu
        .backward_cube(
            &cube,
            Filter::Linear,
            false,
            NONE,
            &corner,
            &[],
            Wrt::Texels,
        )
        .unwrap_err();
    assert!(matches!(e, texsample::Error::InputLength { .. }), "{e}");
    let e = cpu
        .backward_cube(
            &cube,
            Filter::Linear,
            false,
            NONE,
            &corner,
            &[Vec4::NAN],
            Wrt::Texels,
        )
        .unwrap_err();
    assert!(matches!(e, texsample::Error::BadGradient(_)), "{e}");
    let e = cpu
        .backward_cube(
            &cube,
            Filter::CatmullRom,
            false,
            NONE,
            &corner,
            &[Vec4::X],
            Wrt::Texels,
        )
        .unwrap_err();
    assert!(matches!(e, texsample::Error::BadSampler(_)), "{e}");
    let r = cpu
        .backward_cube(&cube, Filter::Linear, false, NONE, &[], &[], Wrt::Texels)
        .unwrap();
    assert_eq!(r.texels.len(), 6 * 16);
    assert!(r.texels.iter().all(|v| *v == 0.0));
}

/// The lookup by lod in a chain (`backward_cube_lod`, the kernel's MIPS): GPU = CPU bits (texel
/// gradient of every level; direction gradients within 2^-20 of the query's largest, bit for
/// bit on lavapipe), against the f64 scatter and derivative (`reference::backward_cube_lod`,
/// tolerances as the level-0 test's with the base's n), and the dot-product test against the
/// forward `sample_cube_lod_into` on both backends; lods from -1 to beyond the chain, NaN, inf.
#[test]
fn lod_lookups_match_gpu_f64_and_the_forward() {
    let cpu = Cpu::new();
    let gpu = gpu();
    let mut rng = fastrand::Rng::with_seed(8);
    let mut q: Vec<Vec4> = directions(8000)
        .into_iter()
        .map(|d| d.extend(rng.f32() * 6.0 - 1.0))
        .collect();
    for (k, w) in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.5, 4.0]
        .iter()
        .enumerate()
    {
        q[k * 7].w = *w;
    }
    let (mut worst_t, mut worst_q, mut worst_dot, mut checked) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for format in [Format::Rgba32Float, Format::R32Float] {
        let ch = format.channels();
        let n = 16u32;
        let chain = cpu.mip_chain_cube(&faces(format, n, 40)).unwrap();
        for mip_filter in [Filter::Linear, Filter::Nearest] {
            for (mi, (filter, seamless)) in MODES.into_iter().enumerate() {
                let g = grads(q.len(), 90 + mi as u64);
                let w = Wrt::TexelsAndQueries;
                let a = cpu
                    .backward_cube_lod(&chain, filter, seamless, mip_filter, NONE, &q, &g, w)
                    .unwrap();
                let what = format!("{format:?} {filter:?} seamless {seamless} mip {mip_filter:?}");
                let mut out = vec![Vec4::ZERO; q.len()];
                cpu.sample_cube_lod_into(&chain, filter, seamless, mip_filter, NONE, &q, &mut out)
                    .unwrap();
                let mut runs = vec![("cpu", out, a.clone())];
                if let Some(gpu) = gpu {
                    let t = gpu.upload_cube_mip(&chain).unwrap();
                    let b = gpu
                        .backward_cube_lod(&t, filter, seamless, mip_filter, NONE, &q, &g, w)
                        .unwrap();
                    assert_eq!(bits(&a.texels), bits(&b.texels), "{what}");
                    for (x, y) in a.queries.iter().zip(&b.queries) {
                        let d = (*x - *y).abs().max_element();
                        assert!(
                            d <= x.abs().max_element() * 2f32.powi(-20),
                            "{what}: {x} vs {y}"
                        );
                    }
                    let mut out = vec![Vec4::ZERO; q.len()];
                    gpu.sample_cube_lod_into(&t, filter, seamless, mip_filter, NONE, &q, &mut out)
                        .unwrap();
                    runs.push(("gpu", out, b));
                }
                // The dot-product test: x the chain's texels (every level), the none color.
                let xs = cube_values(chain.levels(), ch);
                for (name, out, b) in &runs {
                    let rel = dot_product_gap(out, &g, b, &xs, ch);
                    worst_dot = worst_dot.max(rel);
                    assert!(rel <= 1e-5, "{name} {what}");
                }
                // Against f64.
                let r = reference::backward_cube_lod(&chain, filter, seamless, mip_filter, &q, &g);
                for (i, (&o, &e)) in a.texels.iter().zip(&r.texels).enumerate() {
                    let tol = scatter_tolerance(filter, e, r.texels_abs[i], r.taps_abs[i])
                        + 2.0 * pos_tol(n) * r.taps_abs[i];
                    let d = (o as f64 - e).abs();
                    worst_t = worst_t.max(d / tol.max(1e-300));
                    assert!(d <= tol, "{what} texel channel {i}: {o} vs {e}");
                }
                if filter == Filter::Nearest {
                    continue;
                }
                for (i, qi) in q.iter().enumerate() {
                    if r.kink_distance[i] < 1e-4 || reference::cube_face(qi.truncate()).0.is_none()
                    {
                        continue;
                    }
                    let gsum: f64 = g[i].to_array()[..ch].iter().map(|v| v.abs() as f64).sum();
                    let ma = qi.truncate().as_dvec3().abs().max_element();
                    let tol = 2f64.powi(-18) * n as f64 * gsum / ma;
                    let o = a.queries[i].as_dvec3();
                    let d = (o - r.queries[i]).abs().max_element();
                    worst_q = worst_q.max(d / tol);
                    assert!(d <= tol, "{what} {qi}: {o} vs f64 {}", r.queries[i]);
                    checked += 1;
                }
            }
        }
    }
    println!(
        "lod lookups: texels {worst_t:.3} of tolerance; dq vs f64 ({checked} queries) {worst_q:.3}; \
         dot-product test {worst_dot:.1e} of sum |g value|"
    );
    assert!(checked > 50_000, "{checked}");
}
