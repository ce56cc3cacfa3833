//! 1D and 3D lookups and carving: GPU vs CPU over 1M queries per combination, CPU vs the f64
//! reference, known answers on tiny volumes, the extremes.

use crate::common;

use common::{flat, gpu, max_abs_diff};
use glam::{Mat4, Vec3, Vec4};
use texsample::prelude::*;
use texsample::{
    reference, Backend, Bounds, Cpu, Error, Filter, Format, Sampler, Sampler3d, Texture1d,
    Texture2d, Texture3d, Wrap,
};

fn random_volume(format: Format, w: u32, h: u32, d: u32, seed: u64) -> Texture3d {
    let mut rng = fastrand::Rng::with_seed(seed);
    let n = (w * h * d) as usize;
    match format {
        Format::Rgba8Unorm => {
            let b: Vec<u8> = (0..n * 4).map(|_| rng.u8(..)).collect();
            Texture3d::from_rgba8(w, h, d, &b).unwrap()
        }
        Format::Rgba8UnormSrgb => {
            let b: Vec<u8> = (0..n * 4).map(|_| rng.u8(..)).collect();
            Texture3d::from_bytes(w, h, d, format, &b).unwrap()
        }
        Format::Rgba32Float => {
            let v: Vec<f32> = (0..n * 4).map(|_| rng.f32()).collect();
            Texture3d::from_rgba32f_flat(w, h, d, &v).unwrap()
        }
        Format::R32Float => {
            let v: Vec<f32> = (0..n).map(|_| rng.f32()).collect();
            Texture3d::from_r32f(w, h, d, &v).unwrap()
        }
        Format::R8Unorm => {
            let b: Vec<u8> = (0..n).map(|_| rng.u8(..)).collect();
            Texture3d::from_r8(w, h, d, &b).unwrap()
        }
        Format::Rgba16Float => {
            let v: Vec<Vec4> = (0..n)
                .map(|_| Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()))
                .collect();
            Texture3d::from_rgba16f(w, h, d, &v).unwrap()
        }
    }
}

/// Random points in [lo, hi]^3, with NaN, Inf, subnormal, -0.0 and huge coordinates mixed in.
fn queries_3d(n: usize, lo: f32, hi: f32, seed: u64) -> Vec<Vec3> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let special = [
        f32::NAN,
        f32::INFINITY,
        -f32::INFINITY,
        1e-40,
        -0.0,
        1e7,
        -1e7,
        -1e-9,
        3.5e6,
    ];
    (0..n)
        .map(|i| {
            let mut q = Vec3::new(
                lo + (hi - lo) * rng.f32(),
                lo + (hi - lo) * rng.f32(),
                lo + (hi - lo) * rng.f32(),
            );
            if i % 97 == 0 {
                q[rng.usize(0..3)] = special[rng.usize(0..special.len())];
            }
            q
        })
        .collect()
}

fn queries_1d(n: usize, lo: f32, hi: f32, seed: u64) -> Vec<f32> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let special = [
        f32::NAN,
        f32::INFINITY,
        -f32::INFINITY,
        1e-40,
        -0.0,
        1e7,
        -1e7,
        -1e-9,
    ];
    (0..n)
        .map(|i| {
            if i % 97 == 0 {
                special[rng.usize(0..special.len())]
            } else {
                lo + (hi - lo) * rng.f32()
            }
        })
        .collect()
}

/// GPU results within `tol` of the CPU's, or the test fails; prints the largest difference.
fn check_equal(what: &str, cpu: &[Vec4], gpu: &[Vec4], tol: f32) {
    assert!(
        cpu.iter().any(|c| *c != cpu[0]),
        "{what}: all CPU results are equal: the comparison would be vacuous"
    );
    let (d, at) = max_abs_diff(&flat(cpu), &flat(gpu));
    let differing = cpu.iter().zip(gpu).filter(|(a, b)| a != b).count();
    println!(
        "{what}: max |gpu - cpu| = {d:e} (tolerance {tol:e}), {differing} of {} differ",
        cpu.len()
    );
    assert!(
        d <= tol,
        "{what}: query {}: cpu {} gpu {}",
        at / 4,
        cpu[at / 4],
        gpu[at / 4]
    );
}

/// Tolerance for GPU vs CPU on texel values in [0, 1]: each lerp (a + (b - a) t) and each
/// bilinear sum may be contracted into fma by a GPU compiler (Vulkan allows it), changing it
/// by at most 1 ulp (6e-8 near 1); a trilinear lookup is 7 such blends, so 1e-6 bounds it with
/// margin. Texel indices and weights are integer-exact on every device. lavapipe gives 0.
const TOL: f32 = 1e-6;

const N: usize = 1 << 20;

#[test]
fn gpu_3d_matches_cpu_over_1m_queries_per_combination() {
    let Some(g) = gpu() else { return };
    let cpu = Cpu::new();
    let q = queries_3d(N, -1.5, 2.5, 7);
    // An exactly representable matrix: scale by 2, offset by 0.25, so fused and unfused
    // evaluations agree bit for bit (lavapipe splits WGSL fma; general matrices are covered
    // against the f64 reference below).
    let m = Mat4::from_scale(Vec3::new(2.0, 0.5, 1.0)) * Mat4::from_translation(Vec3::splat(0.25));
    let wraps: [[Wrap; 3]; 5] = [
        [Wrap::Repeat; 3],
        [Wrap::Mirror; 3],
        [Wrap::Clamp; 3],
        [Wrap::Border; 3],
        [Wrap::Repeat, Wrap::Mirror, Wrap::Border],
    ];
    for format in Format::ALL {
        let tex = random_volume(format, 17, 9, 5, 3);
        let gt = g.upload_3d(&tex).unwrap();
        for filter in Filter::ALL {
            for (k, wrap) in wraps.iter().enumerate() {
                let mut s = Sampler3d::new(filter, Wrap::Repeat)
                    .with_border(Vec4::new(0.5, -1.0, 2.0, 0.25));
                s.wrap = *wrap;
                if k == 4 {
                    s = s.with_matrix(m);
                }
                let a = cpu.sample_3d(&tex, &s, &q).unwrap();
                let b = g.sample_3d(&gt, &s, &q).unwrap();
                check_equal(
                    &format!("3d {} {} {wrap:?}", format.name(), filter.name()),
                    &a,
                    &b,
                    TOL,
                );
            }
        }
    }
}

#[test]
fn gpu_1d_matches_cpu_over_1m_queries_per_combination() {
    let Some(g) = gpu() else { return };
    let cpu = Cpu::new();
    let q = queries_1d(N, -2.5, 3.5, 11);
    for format in Format::ALL {
        let tex = Texture1d::from_rgba32f(
            37,
            &(0..37)
                .map(|i| Vec4::new(i as f32 / 37.0, 0.5, 1.0 - i as f32 / 37.0, 1.0))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let tex = match format {
            Format::Rgba32Float => tex,
            Format::Rgba16Float => Texture1d::from_rgba16f(
                37,
                &(0..37)
                    .map(|i| Vec4::new(i as f32 / 37.0, 0.5, 1.0 - i as f32 / 37.0, 1.0))
                    .collect::<Vec<_>>(),
            )
            .unwrap(),
            Format::Rgba8Unorm => Texture1d::from_rgba8(
                37,
                &(0..37 * 4)
                    .map(|i| (i * 37 % 256) as u8)
                    .collect::<Vec<_>>(),
            )
            .unwrap(),
            Format::Rgba8UnormSrgb => Texture1d::from_bytes(
                37,
                format,
                &(0..37 * 4)
                    .map(|i| (i * 37 % 256) as u8)
                    .collect::<Vec<_>>(),
            )
            .unwrap(),
            Format::R32Float => Texture1d::from_r32f(
                37,
                &(0..37)
                    .map(|i| ((i * 7) % 37) as f32 / 37.0)
                    .collect::<Vec<_>>(),
            )
            .unwrap(),
            Format::R8Unorm => Texture1d::from_r8(
                37,
                &(0..37).map(|i| (i * 53 % 256) as u8).collect::<Vec<_>>(),
            )
            .unwrap(),
        };
        let gt = g.upload_1d(&tex).unwrap();
        for filter in Filter::HARDWARE {
            for wrap in Wrap::ALL {
                let s = Sampler::new(filter, wrap).with_border(Vec4::new(0.5, -1.0, 2.0, 0.25));
                let a = cpu.sample_1d(&tex, &s, &q).unwrap();
                let b = g.sample_1d(&gt, &s, &q).unwrap();
                check_equal(
                    &format!("1d {} {} {}", format.name(), filter.name(), wrap.name()),
                    &a,
                    &b,
                    TOL,
                );
            }
        }
    }
}

#[test]
fn gpu_carving_matches_cpu_over_1m_positions() {
    let Some(g) = gpu() else { return };
    let cpu = Cpu::new();
    let tex = random_volume(Format::Rgba32Float, 16, 8, 12, 5);
    let gt = g.upload_3d(&tex).unwrap();
    let b = Bounds::new(Vec3::new(-3.0, 100.0, 0.5), Vec3::new(5.0, 104.0, 0.5)); // flat in z
    let mut rng = fastrand::Rng::with_seed(2);
    let p: Vec<Vec3> = (0..N)
        .map(|_| Vec3::new(-4.0 + 10.0 * rng.f32(), 99.0 + 6.0 * rng.f32(), rng.f32()))
        .collect();
    for filter in Filter::ALL {
        let s = Sampler3d::new(filter, Wrap::Clamp);
        let a = cpu.carve(&tex, &s, b, &p).unwrap();
        let r = g.carve(&gt, &s, b, &p).unwrap();
        check_equal(&format!("carve {}", filter.name()), &a, &r, TOL);
    }
}

/// Error bound of the f32 lookup against f64 on values in [0, 1]: rgba8 texels are rounded to
/// f32 (3e-8), a trilinear blend is 7 blends of <= 4 rounded terms (about 1.5e-7 each at
/// worst); 2e-6 bounds their sum with margin. Nearest reads the same texel: only the texel's
/// own rounding (3e-8) remains.
const REF_BOUND: f64 = 2e-6;

/// The tricubic filters' bound, as tests/common's 2D `CUBIC_BOUND` with a third axis: 3 axes x
/// 1.89 (the other two axes' |w| sum) x (4 weights x 20 ulps + t's rounding) + 2.6 (the |w| sum
/// in 3D) x 14 roundings of the blend, in units of 2^-24.
const CUBIC_BOUND_3D: f64 =
    3.0 * 1.89 * (80.0 / 16777216.0 + 3.0 / 33554432.0) + 2.6 * 14.0 / 16777216.0;

#[test]
fn cpu_3d_and_1d_match_the_f64_reference() {
    let cpu = Cpu::new();
    let q = queries_3d(200_000, -1.5, 2.5, 9);
    // A general matrix (rounded products): the reference applies it in f64.
    let m = Mat4::from_rotation_z(0.3)
        * Mat4::from_scale(Vec3::new(1.3, 0.7, 1.1))
        * Mat4::from_translation(Vec3::new(0.1, -0.2, 0.05));
    for format in Format::ALL {
        let tex = random_volume(format, 13, 6, 7, 1);
        for filter in Filter::ALL {
            for wrap in Wrap::ALL {
                for matrix in [None, Some(m)] {
                    let mut s = Sampler3d::new(filter, wrap).with_border(Vec4::splat(0.75));
                    s.matrix = matrix;
                    let a = cpu.sample_3d(&tex, &s, &q).unwrap();
                    // With a matrix the f32 products round (3 fma, <= 6e-8 relative each, on
                    // coordinates up to 3): the position moves by <= 1e-6 of a unit, 1.3e-5
                    // texel on 13 texels; linear results move by at most that (values in
                    // [0, 1]), nearest may pick the neighbour within it of a boundary. Queries
                    // beyond |100| are left out there: at 1e7 an f32 product has ulp 1, and no
                    // f32 matrix can keep sub-texel position (without a matrix they are in).
                    // The tricubic filters: CUBIC_BOUND_3D; with the matrix the position's 1.3e-5
                    // texel moves them by at most 2 (their slope's sum) times that.
                    let bound = match (matrix.is_some(), filter) {
                        (true, Filter::Linear) => REF_BOUND + 1.5e-5,
                        (false, f) if f.is_cubic() => CUBIC_BOUND_3D,
                        (true, f) if f.is_cubic() => CUBIC_BOUND_3D + 3e-5,
                        _ => REF_BOUND,
                    };
                    let mut worst = 0.0f64;
                    let mut off = 0;
                    let mut counted = 0;
                    for (qq, r) in q.iter().zip(&a) {
                        if matrix.is_some() && qq.abs().max_element() > 100.0 {
                            continue;
                        }
                        counted += 1;
                        let mut e = reference::sample_3d(&tex, &s, *qq);
                        if format.channels() == 1 {
                            e = glam::DVec4::new(e.x, 0.0, 0.0, 1.0);
                        }
                        let d = (e - r.as_dvec4()).abs().max_element();
                        if matrix.is_some() && filter == Filter::Nearest && d > bound {
                            off += 1;
                            continue;
                        }
                        worst = worst.max(d);
                    }
                    println!("3d {} {} {} matrix {}: max |cpu - f64| = {worst:e} (bound {bound:e}); {off} of {counted} nearest picks across a boundary", format.name(), filter.name(), wrap.name(), matrix.is_some());
                    assert!(worst <= bound);
                    assert!(off <= counted / 10_000, "{off} queries off with the matrix");
                    if matrix.is_none() {
                        assert_eq!(off, 0);
                    }
                }
            }
        }
    }
    let t1 = Texture1d::from_r32f(5, &[0.1, 0.9, 0.3, 0.7, 0.5]).unwrap();
    let q1 = queries_1d(200_000, -3.0, 4.0, 5);
    for filter in Filter::HARDWARE {
        for wrap in Wrap::ALL {
            let s = Sampler::new(filter, wrap).with_border(Vec4::splat(0.25));
            let a = cpu.sample_1d(&t1, &s, &q1).unwrap();
            let worst = q1
                .iter()
                .zip(&a)
                .map(|(u, r)| (reference::sample_1d(&t1, &s, *u).x - r.x as f64).abs())
                .fold(0.0, f64::max);
            println!(
                "1d {} {}: max |cpu - f64| = {worst:e} (bound {REF_BOUND:e})",
                filter.name(),
                wrap.name()
            );
            assert!(worst <= REF_BOUND);
        }
    }
}

fn known_answers<B: Backend>(b: &B) {
    // 2x2x2: texel (x, y, z) holds x + 2y + 4z.
    let v = Texture3d::from_r32f(2, 2, 2, &[0., 1., 2., 3., 4., 5., 6., 7.]).unwrap();
    let t = b.upload_3d(&v).unwrap();
    let lin = Sampler3d::new(Filter::Linear, Wrap::Clamp);
    let q = [
        Vec3::splat(0.25),             // center of texel (0,0,0)
        Vec3::splat(0.75),             // center of texel (1,1,1)
        Vec3::splat(0.5),              // the middle: mean of all eight
        Vec3::new(0.5, 0.25, 0.25),    // between (0,0,0) and (1,0,0)
        Vec3::new(0.25, 0.25, 0.5),    // between z = 0 and z = 1
        Vec3::new(0.375, 0.625, 0.75), // x + 2y + 4z is linear: 0.25 + 2*0.75 + 4*1
        Vec3::new(-5.0, 9.0, 0.75),    // clamped: texel (0, 1, 1) = 6
    ];
    let out = b.sample_3d(&t, &lin, &q).unwrap();
    let want = [0.0, 7.0, 3.5, 0.5, 2.0, 0.25 + 1.5 + 4.0, 6.0];
    for ((o, w), qq) in out.iter().zip(want).zip(q) {
        println!("2x2x2 linear at {qq}: {} (want {w})", o.x);
        assert!((o.x - w).abs() <= 1e-6, "{qq}: {} vs {w}", o.x);
    }
    let near = b
        .sample_3d(
            &t,
            &Sampler3d::new(Filter::Nearest, Wrap::Repeat),
            &[Vec3::new(0.7, 0.2, 0.6), Vec3::new(-0.1, 1.2, 2.6)],
        )
        .unwrap();
    assert_eq!(near[0].x, 5.0); // texel (1, 0, 1)
    assert_eq!(near[1].x, 1.0 + 0.0 + 4.0); // repeat: (-0.1 -> 0.9, 1.2 -> 0.2, 2.6 -> 0.6): (1, 0, 1)
                                            // 1x1x1: every finite query reads the texel, except outside under border.
    let one = Texture3d::from_rgba32f(1, 1, 1, &[Vec4::new(0.2, 0.4, 0.6, 0.8)]).unwrap();
    let t1 = b.upload_3d(&one).unwrap();
    for wrap in [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp] {
        for filter in Filter::HARDWARE {
            let o = b
                .sample_3d(
                    &t1,
                    &Sampler3d::new(filter, wrap),
                    &[Vec3::new(0.3, -7.2, 1e6), Vec3::splat(0.5)],
                )
                .unwrap();
            // Nearest reads the texel; linear blends it with itself, which the lecture's
            // four-weight sum does not keep exact (1 ulp).
            for c in o {
                let d = (c - Vec4::new(0.2, 0.4, 0.6, 0.8)).abs().max_element();
                assert!(
                    d <= if filter == Filter::Nearest { 0.0 } else { 2e-7 },
                    "{filter:?} {wrap:?}: {c}"
                );
            }
        }
    }
    let o = b
        .sample_3d(
            &t1,
            &Sampler3d::new(Filter::Linear, Wrap::Border).with_border(Vec4::ONE),
            &[
                Vec3::splat(0.5),
                Vec3::new(0.5, 0.5, 1.0),
                Vec3::new(2.0, 0.5, 0.5),
            ],
        )
        .unwrap();
    assert!((o[0] - Vec4::new(0.2, 0.4, 0.6, 0.8)).abs().max_element() <= 2e-7);
    // At w = 1.0 the blend is half texel, half border.
    assert!(
        (o[1] - (Vec4::new(0.2, 0.4, 0.6, 0.8) + Vec4::ONE) * 0.5)
            .abs()
            .max_element()
            < 1e-6
    );
    assert_eq!(o[2], Vec4::ONE);
    // 3x1x2: texel (x, 0, z) holds 10 z + x.
    let v = Texture3d::from_r32f(3, 1, 2, &[0., 1., 2., 10., 11., 12.]).unwrap();
    let t = b.upload_3d(&v).unwrap();
    let q = [
        Vec3::new(1.0 / 6.0, 0.5, 0.25),
        Vec3::new(0.5, 0.9, 0.75),
        Vec3::new(2.0 / 3.0, 0.1, 0.5),
        Vec3::new(5.0 / 6.0, 0.5, 0.75),
    ];
    let out = b.sample_3d(&t, &lin, &q).unwrap();
    for (o, w) in out.iter().zip([0.0, 11.0, 1.5 + 5.0, 12.0]) {
        assert!((o.x - w).abs() <= 1e-5, "{} vs {w}", o.x);
    }
    // 1D: texels 0, 1, 2, 3.
    let r = Texture1d::from_r32f(4, &[0., 1., 2., 3.]).unwrap();
    let t = b.upload_1d(&r).unwrap();
    let out = b
        .sample_1d(
            &t,
            &Sampler::new(Filter::Linear, Wrap::Repeat),
            &[0.125, 0.25, 0.0, 1.0, -0.125],
        )
        .unwrap();
    let got: Vec<f32> = out.iter().map(|c| c.x).collect();
    assert_eq!(got, vec![0.0, 0.5, 1.5, 1.5, 3.0]);
    let out = b
        .sample_1d(
            &t,
            &Sampler::new(Filter::Nearest, Wrap::Mirror),
            &[1.1, -0.1, 0.99],
        )
        .unwrap();
    let got: Vec<f32> = out.iter().map(|c| c.x).collect();
    assert_eq!(got, vec![3.0, 0.0, 3.0]);
}

fn extremes<B: Backend>(b: &B) {
    // A depth-1 volume reads as the 2D lookup of its slice, bit for bit (the z lerp is between
    // equal values), under every wrap mode on w but border.
    let slice = common::random_texture(Format::Rgba32Float, 11, 7, 4);
    let vol = Texture3d::from_slices(std::slice::from_ref(&slice)).unwrap();
    let tv = b.upload_3d(&vol).unwrap();
    let t2 = b.upload_2d(&slice).unwrap();
    let q2 = common::random_queries(20_000, -1.5, 2.5, 8);
    for filter in Filter::HARDWARE {
        for wrap in Wrap::ALL {
            for wrap_w in [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp] {
                let s3 = Sampler3d::new(filter, wrap).with_wrap(2, wrap_w);
                let q3: Vec<Vec3> = q2
                    .iter()
                    .enumerate()
                    .map(|(i, q)| q.extend(i as f32 * 0.37 - 3000.0))
                    .collect();
                let a = b.sample_3d(&tv, &s3, &q3).unwrap();
                let r = b.sample_2d(&t2, &Sampler::new(filter, wrap), &q2).unwrap();
                // The 2D kernel blends with the lecture's four weights, the 3D one too for
                // each slice: identical.
                assert_eq!(a, r, "{filter:?} {wrap:?} {wrap_w:?}");
            }
        }
    }
    // NaN / Inf anywhere: the border color (NaN border propagates NaN).
    let s = Sampler3d::new(Filter::Linear, Wrap::Repeat).with_border(Vec4::new(9.0, 8.0, 7.0, 6.0));
    let bad = [
        Vec3::new(f32::NAN, 0.0, 0.0),
        Vec3::new(0.0, f32::INFINITY, 0.0),
        Vec3::new(0.0, 0.0, -f32::INFINITY),
    ];
    let o = b.sample_3d(&tv, &s, &bad).unwrap();
    assert!(o.iter().all(|c| *c == Vec4::new(9.0, 8.0, 7.0, 6.0)));
    // An overflowing matrix result is non-finite too.
    let big = s.with_matrix(Mat4::from_scale(Vec3::splat(3e38)));
    assert_eq!(
        b.sample_3d(&tv, &big, &[Vec3::splat(10.0)]).unwrap()[0],
        Vec4::new(9.0, 8.0, 7.0, 6.0)
    );
    // |coordinate| up to 1e7: exact period reduction, nearest picks the reference's texel.
    let v = random_volume(Format::R32Float, 7, 5, 3, 2);
    let t = b.upload_3d(&v).unwrap();
    let huge: Vec<Vec3> = (0..10_000)
        .map(|i| {
            Vec3::new(
                1e7 - i as f32 * 0.37,
                -9.9e6 + i as f32 * 1.1,
                5e6 + i as f32 * 0.5,
            )
        })
        .collect();
    for wrap in [Wrap::Repeat, Wrap::Mirror] {
        let s = Sampler3d::new(Filter::Nearest, wrap);
        let o = b.sample_3d(&t, &s, &huge).unwrap();
        let wrong = huge
            .iter()
            .zip(&o)
            .filter(|(q, r)| reference::sample_3d(&v, &s, **q).x as f32 != r.x)
            .count();
        println!(
            "|q| ~ 1e7, {wrap:?}: {wrong} of {} differ from the f64 reference",
            huge.len()
        );
        assert_eq!(wrong, 0);
    }
    // A matrix on 1D lookups is refused; bad matrices on 3D are typed errors.
    let r = Texture1d::from_r32f(2, &[0., 1.]).unwrap();
    let t1 = b.upload_1d(&r).unwrap();
    let e = b
        .sample_1d(
            &t1,
            &Sampler::default().with_matrix(glam::Mat3::IDENTITY),
            &[0.5],
        )
        .unwrap_err();
    assert!(matches!(e, Error::BadSampler(_)), "{e}");
    let mut notaffine = Mat4::IDENTITY;
    notaffine.x_axis.w = 1.0;
    let e = b
        .sample_3d(&tv, &s.with_matrix(notaffine), &[Vec3::ZERO])
        .unwrap_err();
    assert!(e.to_string().contains("bottom row"), "{e}");
    // Output slices of the wrong length are typed errors.
    let e = b
        .sample_3d_into(&tv, &s, &[Vec3::ZERO; 3], &mut [Vec4::ZERO; 2])
        .unwrap_err();
    assert_eq!(
        e,
        Error::OutputLength {
            expected: 3,
            got: 2
        }
    );
    let e = b
        .sample_1d_into(&t1, &Sampler::default(), &[0.5; 2], &mut [Vec4::ZERO; 3])
        .unwrap_err();
    assert!(matches!(e, Error::OutputLength { .. }), "{e}");
    let e = b
        .procedural_into(&texsample::Procedural::checker(1.0), &[Vec3::ZERO], &mut [])
        .unwrap_err();
    assert!(matches!(e, Error::OutputLength { .. }), "{e}");
    // Empty query lists are fine.
    assert!(b.sample_3d(&tv, &s, &[]).unwrap().is_empty());
    assert!(b
        .sample_1d(&t1, &Sampler::default(), &[])
        .unwrap()
        .is_empty());
}

fn carving<B: Backend>(b: &B) {
    let v = random_volume(Format::Rgba32Float, 8, 4, 6, 12);
    let t = b.upload_3d(&v).unwrap();
    let s = Sampler3d::new(Filter::Linear, Wrap::Clamp);
    // Positions mapped by hand (exact here: the extents are powers of two) equal the carve.
    let bounds = Bounds::new(Vec3::new(-2.0, 10.0, 1.0), Vec3::new(2.0, 12.0, 9.0));
    let p: Vec<Vec3> = (0..1000)
        .map(|i| {
            Vec3::new(
                -2.5 + i as f32 * 0.005,
                10.0 + i as f32 * 0.002,
                1.0 + i as f32 * 0.008,
            )
        })
        .collect();
    let mapped: Vec<Vec3> = p
        .iter()
        .map(|p| (*p - bounds.min) / (bounds.max - bounds.min))
        .collect();
    assert_eq!(
        b.carve(&t, &s, bounds, &p).unwrap(),
        b.sample_3d(&t, &s, &mapped).unwrap()
    );
    // The box's corners map to the block's corners; a flat axis maps to its middle.
    let flat = Bounds::new(Vec3::new(0.0, 0.0, 3.0), Vec3::new(4.0, 4.0, 3.0));
    let o = b
        .carve(
            &t,
            &s,
            flat,
            &[Vec3::new(0.0, 0.0, 3.0), Vec3::new(0.0, 0.0, -100.0)],
        )
        .unwrap();
    let want = b.sample_3d(&t, &s, &[Vec3::new(0.0, 0.0, 0.5)]).unwrap()[0];
    assert_eq!(
        o,
        vec![want, want],
        "a flat z axis maps every position to t = 0.5"
    );
    // Against the f64 reference with a box whose reciprocal extent rounds.
    let odd = Bounds::new(Vec3::new(-1.3, 0.1, 7.0), Vec3::new(2.9, 0.4, 7.7));
    let mut rng = fastrand::Rng::with_seed(4);
    let p: Vec<Vec3> = (0..20_000)
        .map(|_| {
            Vec3::new(
                -1.5 + 4.6 * rng.f32(),
                0.05 + 0.4 * rng.f32(),
                6.9 + rng.f32(),
            )
        })
        .collect();
    let o = b.carve(&t, &s, odd, &p).unwrap();
    let worst = p
        .iter()
        .zip(&o)
        .map(|(q, r)| {
            (reference::carve(&v, &s, odd, *q) - r.as_dvec4())
                .abs()
                .max_element()
        })
        .fold(0.0, f64::max);
    // t is off by 2 roundings (<= 2.4e-7 relative) of the f32 map; times texels per unit
    // (<= 8) and the slope of values in [0, 1] across a texel (<= 1): 2e-6, plus REF_BOUND.
    println!("carve vs f64: max {worst:e} (bound 4e-6)");
    assert!(worst <= 4e-6);
    // Bad boxes are typed errors with the fix in the message.
    for (bx, what) in [
        (Bounds::new(Vec3::ONE, Vec3::ZERO), "swap"),
        (Bounds::new(Vec3::splat(f32::NAN), Vec3::ONE), "finite"),
        (
            Bounds::new(Vec3::splat(-3e38), Vec3::splat(3e38)),
            "rescale",
        ),
        (Bounds::new(Vec3::ZERO, Vec3::splat(1e-40)), "rescale"),
    ] {
        let e = b.carve(&t, &s, bx, &[Vec3::ZERO]).unwrap_err();
        assert!(
            matches!(e, Error::BadBounds(_)) && e.to_string().contains(what),
            "{e}"
        );
    }
    // A position whose map overflows gives the border.
    let wide = Bounds::new(Vec3::ZERO, Vec3::splat(1e-30));
    let o = b
        .carve(
            &t,
            &s.with_border(Vec4::splat(3.0)),
            wide,
            &[Vec3::splat(3e38)],
        )
        .unwrap();
    assert_eq!(o[0], Vec4::splat(3.0));
}

on_both_backends!(known_answers, extremes, carving);

#[test]
fn bad_volumes_are_typed_errors() {
    let e = Texture3d::from_r32f(2, 2, 0, &[]).unwrap_err();
    assert_eq!(
        e,
        Error::ZeroSize {
            width: 2,
            height: 2,
            depth: 0
        }
    );
    assert!(e.to_string().contains("2x2x0"), "{e}");
    let e = Texture3d::from_rgba8(2, 2, 2, &[0; 31]).unwrap_err();
    assert!(e.to_string().contains("needs exactly 32"), "{e}");
    let e = Texture3d::from_slices(&[
        common::random_texture(Format::R32Float, 2, 2, 1),
        common::random_texture(Format::R32Float, 2, 3, 1),
    ])
    .unwrap_err();
    assert!(matches!(e, Error::BadTexture(_)), "{e}");
    assert!(Texture3d::from_slices(&[]).is_err());
    let e = Texture1d::from_r32f(0, &[]).unwrap_err();
    assert!(matches!(e, Error::ZeroSize { .. }), "{e}");
    let e = Texture3d::from_r32f(1, 1, texsample::MAX_TEXTURE_SIZE + 1, &[]).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e}");
    if let Some(g) = gpu() {
        let max = g.device().limits().max_texture_dimension_3d;
        if max < texsample::MAX_TEXTURE_SIZE {
            let v = Texture3d::from_r32f(1, 1, max + 1, &vec![0.0; max as usize + 1]).unwrap();
            let e = g.upload_3d(&v).unwrap_err();
            println!("{e}");
            assert!(e.to_string().contains("max_texture_dimension_3d"), "{e}");
        }
        // A volume from another context.
        let other = common::gpu_with(Default::default()).unwrap();
        let t = g
            .upload_3d(&Texture3d::from_r32f(1, 1, 1, &[0.0]).unwrap())
            .unwrap();
        assert_eq!(
            other
                .sample_3d(&t, &Sampler3d::default(), &[Vec3::ZERO])
                .unwrap_err(),
            Error::WrongDevice
        );
    }
    // Texel accessors agree with the layout: (x, y, z) at (z * h + y) * w + x.
    let v = Texture3d::from_r32f(3, 2, 2, &(0..12).map(|i| i as f32).collect::<Vec<_>>()).unwrap();
    assert_eq!(v.texel(2, 1, 1), Some(Vec4::new(11.0, 0.0, 0.0, 1.0)));
    assert_eq!(v.texel(3, 0, 0), None);
    let _ = Texture2d::from_r32f(1, 1, &[0.0]).unwrap();
}

#[test]
fn gpu_volume_larger_than_one_upload_piece() {
    // 256 x 256 x 80 rgba32float = 80 MiB: uploaded in two slabs (64 + 16 slices) of at most
    // 64 MiB; every slice must land where it belongs.
    let Some(g) = gpu() else { return };
    let v = random_volume(Format::Rgba32Float, 256, 256, 80, 21);
    let t = g.upload_3d(&v).unwrap();
    let s = Sampler3d::new(Filter::Nearest, Wrap::Clamp);
    let q: Vec<Vec3> = (0..80 * 64)
        .map(|i| {
            Vec3::new(
                (i % 64) as f32 / 64.0 + 0.001,
                ((i * 7) % 256) as f32 / 256.0 + 0.001,
                ((i / 64) as f32 + 0.5) / 80.0,
            )
        })
        .collect();
    let a = Cpu::new().sample_3d(&v, &s, &q).unwrap();
    let b = g.sample_3d(&t, &s, &q).unwrap();
    let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    println!(
        "80 MiB volume: {differing} of {} texels differ (tolerance 0: nearest reads stored values)",
        q.len()
    );
    assert_eq!(differing, 0);
}

#[test]
fn gpu_bulk_calls_split_into_chunks_correctly() {
    // Lowered limits: 4096-byte bindings (256 queries of 16 bytes) and 3 workgroups (192
    // queries) per dispatch, so 10,000 queries take 53 dispatches; results must equal the CPU's.
    let Some(g) = common::gpu_with(texsample::GpuOptions {
        max_binding_bytes: Some(4096),
        max_workgroups: Some(3),
        ..Default::default()
    }) else {
        return;
    };
    let cpu = Cpu::new();
    let v = random_volume(Format::Rgba8Unorm, 9, 7, 5, 3);
    let t = g.upload_3d(&v).unwrap();
    let q = queries_3d(10_000, -1.0, 2.0, 4);
    let s = Sampler3d::new(Filter::Linear, Wrap::Mirror);
    assert_eq!(
        cpu.sample_3d(&v, &s, &q).unwrap(),
        g.sample_3d(&t, &s, &q).unwrap()
    );
    let r = Texture1d::from_r32f(5, &[0.1, 0.9, 0.3, 0.7, 0.5]).unwrap();
    let tr = g.upload_1d(&r).unwrap();
    let u = queries_1d(10_000, -2.0, 3.0, 6);
    let s1 = Sampler::new(Filter::Linear, Wrap::Repeat);
    assert_eq!(
        cpu.sample_1d(&r, &s1, &u).unwrap(),
        g.sample_1d(&tr, &s1, &u).unwrap()
    );
    let p = texsample::Procedural::checker(3.0);
    assert_eq!(
        cpu.procedural(&p, &q).unwrap(),
        g.procedural(&p, &q).unwrap()
    );
    // The cube and sphere-map calls go through the same path (the sphere's view-dependent input
    // is 32 bytes a query: 128 a binding, 79 chunks). Faces and uv: the same as the CPU within
    // the divisions' 2.5 ulp (identical on lavapipe; see tests/all/cube_sample.rs and tests/all/sphere_map.rs).
    let faces = texsample::TextureCube::from_faces(std::array::from_fn(|i| {
        common::random_texture(Format::Rgba8Unorm, 8, 8, 20 + i as u64)
    }))
    .unwrap();
    let gc = g.upload_cube(&faces).unwrap();
    let none = Vec4::splat(-1.0);
    let (a, b) = (
        cpu.sample_cube(&faces, Filter::Linear, true, none, &q)
            .unwrap(),
        g.sample_cube(&gc, Filter::Linear, true, none, &q).unwrap(),
    );
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max);
    assert!(worst <= 1e-5, "cube lookup off by {worst}");
    let (ca, cb) = (cpu.cube_coords(&q).unwrap(), g.cube_coords(&q).unwrap());
    assert!(ca.iter().zip(&cb).all(|(x, y)| x.face == y.face
        && (x.s - y.s).abs() <= 2.4e-7
        && (x.t - y.t).abs() <= 2.4e-7));
    let views: Vec<Vec3> = q.iter().rev().copied().collect();
    for v in [None, Some(&views[..])] {
        let (ua, ub) = (cpu.sphere_uv(&q, v).unwrap(), g.sphere_uv(&q, v).unwrap());
        assert_eq!(ua.len(), ub.len());
        let worst = ua
            .iter()
            .zip(&ub)
            .map(|(x, y)| (*x - *y).abs().max_element())
            .fold(0.0, f32::max);
        // The view-dependent form divides by m, up to 1/m amplified near the singularity.
        assert!(worst <= 1e-4, "sphere uv off by {worst}");
    }
    println!("10,000 queries in 53-79 chunks: 3D, 1D, procedural, cube lookup, cube coords and sphere uv equal to the CPU");
}

#[test]
fn gpu_resident_records_chain_in_one_submission() {
    use wgpu::util::DeviceExt;
    let Some(g) = gpu() else { return };
    let v = random_volume(Format::Rgba32Float, 10, 6, 8, 30);
    let t = g.upload_3d(&v).unwrap();
    let pts = queries_3d(50_000, -0.2, 1.2, 31);
    let padded: Vec<[f32; 4]> = pts.iter().map(|q| q.extend(0.0).to_array()).collect();
    let dev = g.device();
    use wgpu::BufferUsages as U;
    let qb = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&padded),
        usage: U::STORAGE,
    });
    let n = pts.len() as u64;
    let mk = |usage| {
        dev.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: n * 16,
            usage,
            mapped_at_creation: false,
        })
    };
    let (r3, rc, rp) = (
        mk(U::STORAGE | U::COPY_SRC),
        mk(U::STORAGE | U::COPY_SRC),
        mk(U::STORAGE | U::COPY_SRC),
    );
    let reads: Vec<wgpu::Buffer> = (0..3).map(|_| mk(U::MAP_READ | U::COPY_DST)).collect();
    let s = Sampler3d::new(Filter::Linear, Wrap::Repeat);
    let bounds = Bounds::new(Vec3::splat(-0.2), Vec3::splat(1.2));
    let proc = texsample::Procedural::noise(3.0, 9);
    let mut enc = dev.create_command_encoder(&Default::default());
    g.record_sample_3d(&mut enc, &t, &s, None, &qb, &r3, n)
        .unwrap();
    g.record_sample_3d(&mut enc, &t, &s, Some(bounds), &qb, &rc, n)
        .unwrap();
    g.record_procedural(&mut enc, &proc, &qb, &rp, n).unwrap();
    for (r, read) in [&r3, &rc, &rp].iter().zip(&reads) {
        enc.copy_buffer_to_buffer(r, 0, read, 0, n * 16);
    }
    g.queue().submit([enc.finish()]);
    let got: Vec<Vec<Vec4>> = reads
        .iter()
        .map(|b| {
            let w = g.read_buffer(b).unwrap();
            bytemuck::cast_slice::<u32, f32>(&w)
                .chunks(4)
                .map(Vec4::from_slice)
                .collect()
        })
        .collect();
    let cpu = Cpu::new();
    assert_eq!(got[0], cpu.sample_3d(&v, &s, &pts).unwrap());
    assert_eq!(got[1], cpu.carve(&v, &s, bounds, &pts).unwrap());
    let want = cpu.procedural(&proc, &pts).unwrap();
    let (d, _) = max_abs_diff(&flat(&got[2]), &flat(&want));
    println!("recorded 3D lookup, carving and noise in one submission: lookups identical to the CPU, noise within {d:e} (tolerance 1e-6)");
    assert!(d <= 1e-6);
    // A recorded 1D lookup (a transfer function, say) on its own coordinate buffer.
    let ramp = Texture1d::from_r8(6, &[0, 40, 90, 160, 220, 255]).unwrap();
    let gr = g.upload_1d(&ramp).unwrap();
    let us = queries_1d(50_000, -0.5, 1.5, 32);
    let ub = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&us),
        usage: U::STORAGE,
    });
    let (r1, read1) = (mk(U::STORAGE | U::COPY_SRC), mk(U::MAP_READ | U::COPY_DST));
    let s1 = Sampler::new(Filter::Linear, Wrap::Mirror);
    let mut enc = dev.create_command_encoder(&Default::default());
    g.record_sample_1d(&mut enc, &gr, &s1, &ub, &r1, us.len() as u64)
        .unwrap();
    enc.copy_buffer_to_buffer(&r1, 0, &read1, 0, us.len() as u64 * 4);
    g.queue().submit([enc.finish()]);
    let w = g.read_buffer(&read1).unwrap();
    let got: Vec<f32> = w[..us.len()].iter().map(|b| f32::from_bits(*b)).collect();
    let want: Vec<f32> = cpu
        .sample_1d(&ramp, &s1, &us)
        .unwrap()
        .iter()
        .map(|v| v.x)
        .collect();
    assert_eq!(got, want, "recorded 1D lookup");
    println!("recorded r8unorm 1D lookup of 50,000 coordinates: identical to the CPU");
    // A result buffer too small for the count is a typed error, nothing recorded.
    let small = dev.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 64,
        usage: U::STORAGE,
        mapped_at_creation: false,
    });
    let mut enc = dev.create_command_encoder(&Default::default());
    let e = g
        .record_sample_3d(&mut enc, &t, &s, None, &qb, &small, n)
        .unwrap_err();
    assert!(e.to_string().contains("bytes for 50000 queries"), "{e}");
}
