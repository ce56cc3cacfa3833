//! The cubic filters (`Filter::CubicBSpline`, `CatmullRom`, `CubicA75`) against facts that do not
//! come from our own code: interpolating filters return the texel at its center, cubic
//! convolution and the B-spline reproduce straight lines, Catmull-Rom reproduces parabolas
//! (Keys 1981) and the B-spline maps x^2 to x^2 + 1/3 (its variance); the derivative output
//! against f64 central differences of the f64 reference and against the backward pass; on both
//! backends, and 3D too. Where the cubic filters are refused, the error says so.

use crate::common;

use common::{gpu, random_texture};
use glam::{DVec2, Vec2, Vec3, Vec4};
use texsample::prelude::*;
use texsample::{reference, Backend, Cpu, Error, Filter, Format, Sampler, Sampler3d, Texture2d};
use texsample::{Texture3d, TextureCube, Wrap, Wrt};

/// A texture whose texel (i, j) holds f(i) in every channel (the same on every row).
fn columns(w: u32, h: u32, f: impl Fn(f64) -> f64) -> Texture2d {
    let v: Vec<f32> = (0..w * h)
        .flat_map(|k| [f((k % w) as f64) as f32; 4])
        .collect();
    Texture2d::from_rgba32f_flat(w, h, &v).unwrap()
}

/// Texel centers (i + 1/2) / n on power-of-two sides, so that the f32 coordinate is exact and the
/// position's fraction t is 0.
fn interpolation_at_texel_centers<B: Backend>(b: &B) {
    let tex = random_texture(Format::Rgba32Float, 16, 8, 1);
    let t = b.upload_2d(&tex).unwrap();
    let q: Vec<Vec2> = (0..16 * 8)
        .map(|k| Vec2::new((k % 16) as f32 + 0.5, (k / 16) as f32 + 0.5) / Vec2::new(16.0, 8.0))
        .collect();
    for wrap in Wrap::ALL {
        for filter in [Filter::CatmullRom, Filter::CubicA75] {
            // t = 0 on both axes: weights (0, 1, 0, 0), so the texel itself, exactly.
            let got = b.sample_2d(&t, &Sampler::new(filter, wrap), &q).unwrap();
            for (k, g) in got.iter().enumerate() {
                let want = tex.texel(k as u32 % 16, k as u32 / 16).unwrap();
                assert_eq!(*g, want, "{} {filter:?} {wrap:?} texel {k}", b.describe());
            }
        }
        // The B-spline at a center: (T[i-1] + 4 T[i] + T[i+1]) / 6 on each axis (in f64 here,
        // with the wrap's neighbours), within f32 rounding.
        let got = b
            .sample_2d(&t, &Sampler::new(Filter::CubicBSpline, wrap), &q)
            .unwrap();
        let mut worst = 0.0f64;
        for (k, g) in got.iter().enumerate() {
            let (i, j) = ((k % 16) as i64, (k / 16) as i64);
            let mut want = glam::DVec4::ZERO;
            for (dj, wj) in [(-1, 1.0), (0, 4.0), (1, 1.0)] {
                for (di, wi) in [(-1, 1.0), (0, 4.0), (1, 1.0)] {
                    let x = reference::wrap(i + di, 16, wrap);
                    let y = reference::wrap(j + dj, 8, wrap);
                    let v = match (x, y) {
                        (Some(x), Some(y)) => tex.texel(x as u32, y as u32).unwrap().as_dvec4(),
                        _ => glam::DVec4::ZERO,
                    };
                    want += v * (wi * wj / 36.0);
                }
            }
            worst = worst.max((g.as_dvec4() - want).abs().max_element());
        }
        println!(
            "{} b-spline at centers {wrap:?}: max err {worst:e}",
            b.describe()
        );
        assert!(worst <= 1e-6, "{worst}");
    }
}

/// Straight lines and parabolas across 32 texels (clamp), queried away from the edges (3 texels:
/// the footprint reaches 2): f(x) at texel position x = u * 32 - 0.5.
fn polynomial_reproduction<B: Backend>(b: &B) {
    let n = 32u32;
    let mut rng = fastrand::Rng::with_seed(5);
    let xs: Vec<f64> = (0..4000).map(|_| 3.0 + rng.f64() * 25.0).collect();
    let q: Vec<Vec2> = xs
        .iter()
        .map(|x| Vec2::new(((x + 0.5) / n as f64) as f32, 0.5))
        .collect();
    // The f32 coordinate is the position: x of the query as the kernel sees it.
    let pos: Vec<f64> = q.iter().map(|q| q.x as f64 * n as f64 - 0.5).collect();
    let check = |f: &dyn Fn(f64) -> f64, filter: Filter, expect: &dyn Fn(f64) -> f64| {
        let tex = b.upload_2d(&columns(n, 2, f)).unwrap();
        let got = b
            .sample_2d(&tex, &Sampler::new(filter, Wrap::Clamp), &q)
            .unwrap();
        let worst = got
            .iter()
            .zip(&pos)
            .map(|(g, &x)| (g.x as f64 - expect(x)).abs())
            .fold(0.0, f64::max);
        worst
    };
    // Texel values up to 3 * 31 + 1 = 94 (line) and 961 (parabola): f32 rounding of the
    // weights and the blend, relative 2^-24 times a few (CUBIC_BOUND for values <= 1) scaled
    // by the largest value.
    let line = |x: f64| 3.0 * x + 1.0;
    let parabola = |x: f64| x * x;
    for filter in [Filter::CubicBSpline, Filter::CatmullRom] {
        let e = check(&line, filter, &line);
        println!(
            "{} {filter:?} reproduces 3x + 1: max err {e:e}",
            b.describe()
        );
        assert!(e <= 94.0 * common::CUBIC_BOUND, "{filter:?} line {e}");
    }
    let e = check(&parabola, Filter::CatmullRom, &parabola);
    println!("{} Catmull-Rom reproduces x^2: max err {e:e}", b.describe());
    assert!(e <= 961.0 * common::CUBIC_BOUND, "catmull-rom parabola {e}");
    let e = check(&parabola, Filter::CubicBSpline, &|x| x * x + 1.0 / 3.0);
    println!(
        "{} B-spline maps x^2 to x^2 + 1/3: max err {e:e}",
        b.describe()
    );
    assert!(e <= 961.0 * common::CUBIC_BOUND, "b-spline parabola {e}");
    // Cubic convolution with a != -1/2 reproduces constants only (Keys 1981): from its weights,
    // sum_k k w_k = t - (2a + 1) t (2t - 1)(t - 1) and sum_k k^2 w_k = (-4a - 2) t^3 + (4a + 3) t^2,
    // so at a = -3/4 a line 3x + 1 comes back as 3x + 1 + 1.5 t (2t - 1)(t - 1) (off by up to
    // 0.144) and x^2 as i^2 + 2 i (t + t (2t - 1)(t - 1) / 2) + t^3, with i = floor(x).
    let e = check(&line, Filter::CubicA75, &|x| {
        let t = x - x.floor();
        3.0 * x + 1.0 + 1.5 * t * (2.0 * t - 1.0) * (t - 1.0)
    });
    println!(
        "{} a = -0.75 on 3x + 1: the derived first-order error term, max err {e:e}",
        b.describe()
    );
    assert!(e <= 94.0 * common::CUBIC_BOUND, "a75 line {e}");
    let e = check(&parabola, Filter::CubicA75, &|x| {
        let (i, t) = (x.floor(), x - x.floor());
        i * i + 2.0 * i * (t + 0.5 * t * (2.0 * t - 1.0) * (t - 1.0)) + t * t * t
    });
    println!(
        "{} a = -0.75 on x^2: the derived error term, max err {e:e}",
        b.describe()
    );
    assert!(e <= 961.0 * common::CUBIC_BOUND, "a75 parabola {e}");
}

/// The derivative output (`derivatives_2d`) against f64 central differences of the f64
/// reference (step 1e-4 texel; queries at least 0.01 texel from an integer position, where the
/// linear filter's derivative and the Keys filters' second derivative jump), with the matrix
/// and without; and equal to the backward pass's dq for a one-hot upstream gradient (the same
/// f32 operations: g = 1 for channel c and 0 elsewhere). Tolerance: 2^-20 * n * 4 * largest
/// matrix entry for texels in [0, 1] (tests/all/sample2d_backward.rs's cubic dq tolerance).
fn derivatives_match_central_differences<B: Backend>(b: &B) {
    let (w, h) = (8u32, 5u32);
    let tex = random_texture(Format::Rgba32Float, w, h, 9);
    let t = b.upload_2d(&tex).unwrap();
    let mut rng = fastrand::Rng::with_seed(3);
    let q: Vec<Vec2> = (0..3000)
        .map(|_| Vec2::new(rng.f32() * 3.0 - 1.0, rng.f32() * 3.0 - 1.0))
        .collect();
    let m =
        glam::Mat3::from_scale_angle_translation(Vec2::new(1.4, 0.8), 0.5, Vec2::new(0.2, -0.1));
    let (mut worst, mut checked, mut differing) = (0.0f64, 0, 0);
    for filter in [
        Filter::Linear,
        Filter::CubicBSpline,
        Filter::CatmullRom,
        Filter::CubicA75,
    ] {
        for wrap in Wrap::ALL {
            for matrix in [None, Some(m)] {
                let s = Sampler {
                    matrix,
                    ..Sampler::new(filter, wrap).with_border(Vec4::new(0.3, 0.6, -0.2, 1.0))
                };
                let d = b.derivatives_2d(&t, &s, &q).unwrap();
                let scale = matrix.map_or(1.0, |m| {
                    m.x_axis
                        .abs()
                        .max_element()
                        .max(m.y_axis.abs().max_element()) as f64
                });
                let tol = 2f64.powi(-20) * w as f64 * 4.0 * scale;
                // The backward pass's dq with g = e_0: the derivative of channel 0.
                let mut g = vec![0.0f32; 4 * q.len()];
                g.iter_mut().step_by(4).for_each(|v| *v = 1.0);
                let bw = b
                    .backward_2d(&t, &s, &q, &g, Wrt::TexelsAndQueries)
                    .unwrap();
                for (i, qi) in q.iter().enumerate() {
                    // The same f32 operations (on the CPU the same bits, every query here); a
                    // driver may fuse or reorder differently in two kernels: within the
                    // tolerance. With a matrix, compared on the CPU only: the GPU's backward
                    // pass applies it on the host, its lookup in the kernel (a device may split
                    // the fma: lavapipe does), and a cubic's derivative moves by that ulp of
                    // position times its second derivative.
                    let gap = (Vec2::new(d[i][0].x, d[i][1].x) - bw.queries[i])
                        .abs()
                        .max_element();
                    differing += (gap != 0.0) as usize;
                    let on_host = b.describe().starts_with("cpu");
                    assert!(
                        gap as f64 <= tol || (matrix.is_some() && !on_host),
                        "{} {s:?} {qi}: derivative {:?} vs backward dq {}",
                        b.describe(),
                        d[i],
                        bw.queries[i]
                    );
                    let p = matrix.map_or(*qi, |m| m.transform_point2(*qi));
                    let x = p * Vec2::new(w as f32, h as f32) - 0.5;
                    // Central differences apply the matrix in f64: for a cubic that differs
                    // from the kernel's f32 position by the ulp times the second derivative
                    // (see above), so with a matrix only linear is compared here.
                    let kink = (x - x.round()).abs().min_element();
                    if kink < 0.01 || (matrix.is_some() && filter.is_cubic()) {
                        continue;
                    }
                    let f = |p: DVec2| {
                        let p = match matrix {
                            Some(m) => m.as_dmat3().transform_point2(p),
                            None => p,
                        };
                        reference::sample_2d_uv(&tex, &s, p)
                    };
                    let hstep = 1e-4 / w as f64 / scale;
                    let pq = qi.as_dvec2();
                    let fx = (f(pq + DVec2::X * hstep) - f(pq - DVec2::X * hstep)) / (2.0 * hstep);
                    let fy = (f(pq + DVec2::Y * hstep) - f(pq - DVec2::Y * hstep)) / (2.0 * hstep);
                    let e = (d[i][0].as_dvec4() - fx)
                        .abs()
                        .max_element()
                        .max((d[i][1].as_dvec4() - fy).abs().max_element());
                    worst = worst.max(e / tol);
                    assert!(
                        e <= tol,
                        "{} {s:?} {qi}: d/dq {:?} vs central differences {fx} {fy}",
                        b.describe(),
                        d[i]
                    );
                    checked += 1;
                }
            }
        }
    }
    println!(
        "{}: derivatives vs central differences ({checked} queries): largest {worst:.3} of tolerance; {differing} differ from the backward dq's bits",
        b.describe()
    );
    assert!(checked > 30_000);
}

/// Nearest gives zero derivatives; non-finite queries too; a one-channel texture's come back in
/// x; the output length is checked.
fn derivative_extremes<B: Backend>(b: &B) {
    let tex = random_texture(Format::R32Float, 5, 4, 2);
    let t = b.upload_2d(&tex).unwrap();
    let q = [
        Vec2::new(0.3, 0.6),
        Vec2::new(f32::NAN, 0.5),
        Vec2::new(1e7, f32::INFINITY),
        Vec2::new(-1e-9, 1e-40),
    ];
    let d = b
        .derivatives_2d(&t, &Sampler::new(Filter::Nearest, Wrap::Repeat), &q)
        .unwrap();
    assert!(d.iter().all(|d| d[0] == Vec4::ZERO && d[1] == Vec4::ZERO));
    let d = b
        .derivatives_2d(&t, &Sampler::new(Filter::CatmullRom, Wrap::Repeat), &q)
        .unwrap();
    assert_ne!(d[0][0].x, 0.0);
    assert_eq!(d[0][0].y, 0.0);
    assert_eq!(d[1], [Vec4::ZERO; 2]);
    assert_eq!(d[2], [Vec4::ZERO; 2]);
    assert!(d[3][0].x.is_finite());
    let mut out = vec![0.0; 7];
    let e = b
        .derivatives_2d_into(&t, &Sampler::default(), &q, &mut out)
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::OutputLength {
                expected: 8,
                got: 7
            }
        ),
        "{e}"
    );
}

/// Tricubic: the interpolating filters return the voxel at its center (power-of-two sides: exact
/// coordinates), and the B-spline and Catmull-Rom reproduce a linear ramp along each axis
/// (values up to 3 * 7 + 2 * 7 + 7 + 1 = 43), at positions 1 to n - 3 (the footprint inside).
fn tricubic_facts<B: Backend>(b: &B) {
    let (w, h, d) = (8u32, 8u32, 8u32);
    let lin = |x: f64, y: f64, z: f64| 3.0 * x + 2.0 * y + z + 1.0;
    let v: Vec<Vec4> = (0..w * h * d)
        .map(|k| {
            let (x, y, z) = (k % w, (k / w) % h, k / (w * h));
            Vec4::splat(lin(x as f64, y as f64, z as f64) as f32)
        })
        .collect();
    let vol = Texture3d::from_rgba32f(w, h, d, &v).unwrap();
    let t = b.upload_3d(&vol).unwrap();
    let n = Vec3::new(w as f32, h as f32, d as f32);
    let centers: Vec<Vec3> = (0..w * h * d)
        .map(|k| (Vec3::new((k % w) as f32, ((k / w) % h) as f32, (k / (w * h)) as f32) + 0.5) / n)
        .collect();
    for filter in [Filter::CatmullRom, Filter::CubicA75] {
        let got = b
            .sample_3d(&t, &Sampler3d::new(filter, Wrap::Repeat), &centers)
            .unwrap();
        assert_eq!(got, v, "{filter:?}");
    }
    let mut rng = fastrand::Rng::with_seed(4);
    let q: Vec<Vec3> = (0..3000)
        .map(|_| (Vec3::new(rng.f32(), rng.f32(), rng.f32()) * (n - 4.0) + 1.5) / n)
        .collect();
    for filter in [Filter::CubicBSpline, Filter::CatmullRom] {
        let got = b
            .sample_3d(&t, &Sampler3d::new(filter, Wrap::Clamp), &q)
            .unwrap();
        let worst = got
            .iter()
            .zip(&q)
            .map(|(g, q)| {
                let x = q.as_dvec3() * n.as_dvec3() - 0.5;
                (g.x as f64 - lin(x.x, x.y, x.z)).abs()
            })
            .fold(0.0, f64::max);
        println!(
            "{} tricubic {filter:?} reproduces a ramp: max err {worst:e}",
            b.describe()
        );
        // CUBIC_BOUND's 2D bound, half again for the third axis, times the largest value.
        assert!(
            worst <= 43.0 * 1.5 * common::CUBIC_BOUND,
            "{filter:?} {worst}"
        );
    }
}

on_both_backends!(
    interpolation_at_texel_centers,
    polynomial_reproduction,
    derivatives_match_central_differences,
    derivative_extremes,
    tricubic_facts,
);

/// The lookups of a hardware texture unit's filters (1D, mip-mapped, cube, sphere map, the mip
/// filter) refuse the cubic filters with an error that names the way out.
#[test]
fn cubic_filters_are_refused_where_unsupported() {
    let cpu = Cpu::new();
    let t1 = texsample::Texture1d::from_r32f(2, &[0.0, 1.0]).unwrap();
    let e = cpu
        .sample_1d(&t1, &Sampler::new(Filter::CatmullRom, Wrap::Clamp), &[0.5])
        .unwrap_err();
    assert!(
        matches!(e, Error::BadSampler(_)) && e.to_string().contains("nearest or linear"),
        "{e}"
    );
    let faces: [Texture2d; 6] =
        std::array::from_fn(|i| random_texture(Format::Rgba32Float, 2, 2, i as u64));
    let cube = TextureCube::from_faces(faces).unwrap();
    let e = cpu
        .sample_cube(&cube, Filter::CubicBSpline, true, Vec4::ZERO, &[Vec3::X])
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("cube lookups take nearest or linear"),
        "{e}"
    );
    let tex = random_texture(Format::Rgba32Float, 4, 4, 1);
    let e = cpu
        .sphere_lookup(&tex, Filter::CubicA75, &[Vec3::Z], None)
        .unwrap_err();
    assert!(e.to_string().contains("sphere-map"), "{e}");
    let ms = texsample::MipSampler::new(Sampler::new(Filter::CatmullRom, Wrap::Repeat));
    assert!(ms
        .validate()
        .unwrap_err()
        .to_string()
        .contains("mip-mapped"));
    let ms = texsample::MipSampler::new(Sampler::default()).with_mip_filter(Filter::CubicBSpline);
    assert!(ms
        .validate()
        .unwrap_err()
        .to_string()
        .contains("mip filters"));
    if let Some(g) = gpu() {
        let gc = g.upload_cube(&cube).unwrap();
        assert!(g
            .sample_cube(&gc, Filter::CatmullRom, false, Vec4::ZERO, &[Vec3::X])
            .is_err());
    }
}

/// The derivative output and the backward pass's dq, GPU against CPU, over every filter and
/// wrap: the same f32 operations in the same order (a device that fuses a multiply-add may move
/// them by rounding: tolerance 2^-20 of the largest derivative).
#[test]
fn derivatives_gpu_equal_cpu() {
    let Some(g) = gpu() else { return };
    let cpu = Cpu::new();
    let tex = random_texture(Format::Rgba32Float, 11, 6, 4);
    let gt = g.upload_2d(&tex).unwrap();
    let mut rng = fastrand::Rng::with_seed(8);
    let q: Vec<Vec2> = (0..20_000)
        .map(|_| Vec2::new(rng.f32() * 3.0 - 1.0, rng.f32() * 3.0 - 1.0))
        .collect();
    let grads: Vec<f32> = (0..4 * q.len()).map(|_| rng.f32() * 2.0 - 1.0).collect();
    let (mut worst_d, mut worst_q, mut differing) = (0.0f32, 0.0f32, 0usize);
    for filter in Filter::ALL {
        for wrap in Wrap::ALL {
            let s = Sampler::new(filter, wrap).with_border(Vec4::new(0.3, 0.6, -0.2, 1.0));
            let a: Vec<f32> = cpu
                .derivatives_2d(&tex, &s, &q)
                .unwrap()
                .iter()
                .flat_map(|d| [d[0].to_array(), d[1].to_array()].concat())
                .collect();
            let b: Vec<f32> = g
                .derivatives_2d(&gt, &s, &q)
                .unwrap()
                .iter()
                .flat_map(|d| [d[0].to_array(), d[1].to_array()].concat())
                .collect();
            let scale = a.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-30);
            for (x, y) in a.iter().zip(&b) {
                let d = (x - y).abs();
                differing += (d != 0.0) as usize;
                worst_d = worst_d.max(d / scale);
            }
            let ca = cpu
                .backward_2d(&tex, &s, &q, &grads, Wrt::TexelsAndQueries)
                .unwrap();
            let cb = g
                .backward_2d(&gt, &s, &q, &grads, Wrt::TexelsAndQueries)
                .unwrap();
            let scale = ca
                .queries
                .iter()
                .fold(0.0f32, |m, v| m.max(v.abs().max_element()))
                .max(1e-30);
            for (x, y) in ca.queries.iter().zip(&cb.queries) {
                let d = (*x - *y).abs().max_element();
                differing += (d != 0.0) as usize;
                worst_q = worst_q.max(d / scale);
            }
        }
    }
    println!("derivatives gpu vs cpu: largest {worst_d:e}, backward dq {worst_q:e} of the largest; {differing} values differ");
    assert!(worst_d <= 2f32.powi(-20) && worst_q <= 2f32.powi(-20));
}

/// The 3D derivative output (`derivatives_3d`) for trilinear and the tricubic filters: against
/// f64 central differences of the f64 reference (queries 0.01 texel or more from an integer
/// position on every axis), equal to the backward pass's dq for a one-hot upstream gradient on
/// the CPU, and GPU = CPU (tolerance 2^-20 of the largest derivative; lavapipe: the bits).
/// Tolerance against the differences: 2^-20 * n * 4 for texels in [0, 1] (as in 2D).
#[test]
fn derivatives_3d_match_central_differences_and_backends() {
    let cpu = Cpu::new();
    let mut rng = fastrand::Rng::with_seed(12);
    let (w, h, d) = (7u32, 5u32, 6u32);
    let v: Vec<Vec4> = (0..w * h * d)
        .map(|_| Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()))
        .collect();
    let vol = Texture3d::from_rgba32f(w, h, d, &v).unwrap();
    let q: Vec<Vec3> = (0..2000)
        .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 2.0 - 0.5)
        .collect();
    let n = Vec3::new(w as f32, h as f32, d as f32);
    let gt = gpu().map(|g| (g, g.upload_3d(&vol).unwrap()));
    let (mut worst, mut checked, mut worst_gpu) = (0.0f64, 0, 0.0f32);
    for filter in [
        Filter::Linear,
        Filter::CubicBSpline,
        Filter::CatmullRom,
        Filter::CubicA75,
    ] {
        for wrap in Wrap::ALL {
            let s = Sampler3d::new(filter, wrap).with_border(Vec4::new(0.3, 0.6, -0.2, 1.0));
            let dd = cpu.derivatives_3d(&vol, &s, &q).unwrap();
            let tol = 2f64.powi(-20) * w as f64 * 4.0;
            let mut g = vec![0.0f32; 4 * q.len()];
            g.iter_mut().step_by(4).for_each(|x| *x = 1.0);
            let bw = cpu
                .backward_3d(&vol, &s, &q, &g, Wrt::TexelsAndQueries)
                .unwrap();
            for (i, qi) in q.iter().enumerate() {
                let mine = Vec3::new(dd[i][0].x, dd[i][1].x, dd[i][2].x);
                assert_eq!(mine, bw.queries[i], "{s:?} {qi}: derivative vs backward dq");
                let x = *qi * n - 0.5;
                if (x - x.round()).abs().min_element() < 0.01 {
                    continue;
                }
                let f = |p: glam::DVec3| reference::sample_3d_f64(&vol, &s, p);
                let hs = 1e-4 / w as f64;
                let p = qi.as_dvec3();
                for (k, axis) in [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z]
                    .iter()
                    .enumerate()
                {
                    let fd = (f(p + *axis * hs) - f(p - *axis * hs)) / (2.0 * hs);
                    let e = (dd[i][k].as_dvec4() - fd).abs().max_element();
                    worst = worst.max(e / tol);
                    assert!(
                        e <= tol,
                        "{s:?} {qi} axis {k}: {:?} vs central differences {fd}",
                        dd[i][k]
                    );
                }
                checked += 1;
            }
            if let Some((g, t)) = &gt {
                let gd = g.derivatives_3d(t, &s, &q).unwrap();
                let scale = dd
                    .iter()
                    .flatten()
                    .fold(0.0f32, |m, v| m.max(v.abs().max_element()));
                for (a, b) in dd.iter().flatten().zip(gd.iter().flatten()) {
                    worst_gpu = worst_gpu.max((*a - *b).abs().max_element() / scale.max(1e-30));
                }
            }
        }
    }
    println!("3D derivatives vs central differences ({checked} queries): largest {worst:.3} of tolerance; = backward dq bits; GPU vs CPU: {worst_gpu:e} of the largest");
    assert!(checked > 10_000);
    assert!(worst_gpu <= 2f32.powi(-20));
}
