//! Procedural textures: the 1/pi table, exact stripe and checker decisions against the f64
//! reference (at |x| up to 1e7 and right at the boundaries), noise error bounds, GPU vs CPU
//! over 1M points per kind, bake, bad input.

use crate::common;

use common::{flat, gpu, max_abs_diff};
use glam::{Vec3, Vec4};
use texsample::cpu::procedural::INV_PI_BITS;
use texsample::prelude::*;
use texsample::{
    reference, Along, Backend, Bounds, Cpu, Error, Filter, Format, Procedural, ProceduralKind,
    Sampler3d, Wrap,
};

// ---- a little fixed-point bignum, little-endian u32 limbs, for the 1/pi check ----

fn big_div_small(a: &mut [u32], d: u32) {
    let mut rem = 0u64;
    for limb in a.iter_mut().rev() {
        let cur = (rem << 32) | *limb as u64;
        *limb = (cur / d as u64) as u32;
        rem = cur % d as u64;
    }
}

fn big_add(a: &mut [u32], b: &[u32], sign: bool) {
    let mut carry = 0i64;
    for (x, y) in a.iter_mut().zip(b) {
        let v = *x as i64 + if sign { *y as i64 } else { -(*y as i64) } + carry;
        *x = v.rem_euclid(1 << 32) as u32;
        carry = v.div_euclid(1 << 32);
    }
}

fn big_mul(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut r = vec![0u64; a.len() + b.len() + 1];
    for (i, &x) in a.iter().enumerate() {
        let mut carry = 0u64;
        for (j, &y) in b.iter().enumerate() {
            let cur = r[i + j] + x as u64 * y as u64 + carry;
            r[i + j] = cur & 0xffff_ffff;
            carry = cur >> 32;
        }
        r[i + b.len()] += carry;
    }
    r.iter().map(|&v| v as u32).collect()
}

fn big_cmp(a: &[u32], b: &[u32]) -> std::cmp::Ordering {
    let n = a.len().max(b.len());
    for i in (0..n).rev() {
        let (x, y) = (*a.get(i).unwrap_or(&0), *b.get(i).unwrap_or(&0));
        if x != y {
            return x.cmp(&y);
        }
    }
    std::cmp::Ordering::Equal
}

/// floor(2^(32 * frac_words) * atan(1 / x)) by the Taylor series (truncation error < terms).
fn atan_inv(x: u32, words: usize) -> Vec<u32> {
    let mut sum = vec![0u32; words + 1];
    let mut power = vec![0u32; words + 1];
    power[words] = 1; // 1.0
    big_div_small(&mut power, x);
    let mut k = 0u32;
    while power.iter().any(|&w| w != 0) {
        let mut term = power.clone();
        big_div_small(&mut term, 2 * k + 1);
        big_add(&mut sum, &term, k.is_multiple_of(2));
        big_div_small(&mut power, x);
        big_div_small(&mut power, x);
        k += 1;
    }
    sum
}

#[test]
fn inv_pi_table_is_floor_of_2_to_352_over_pi() {
    // pi = 16 atan(1/5) - 4 atan(1/239) (Machin), to 448 fraction bits, within 1000 units.
    let words = 14;
    let mut pi = vec![0u32; words + 1];
    let a5 = atan_inv(5, words);
    let a239 = atan_inv(239, words);
    for _ in 0..16 {
        big_add(&mut pi, &a5, true);
    }
    for _ in 0..4 {
        big_add(&mut pi, &a239, false);
    }
    assert_eq!(pi[words], 3, "pi's integer part");
    // T = INV_PI_BITS as a 352-bit integer (most significant word first in the table).
    let t: Vec<u32> = INV_PI_BITS.iter().rev().copied().collect();
    let mut t1 = t.clone();
    big_add(&mut t1, &[1], true);
    let mut pi_hi = pi.clone();
    big_add(&mut pi_hi, &[1000], true);
    // 2^(352 + 448).
    let mut two = vec![0u32; 11 + words + 2];
    two[11 + words] = 1;
    // T = floor(2^352 / pi)  <=>  T pi <= 2^352 < (T + 1) pi.
    assert_ne!(
        big_cmp(&big_mul(&t, &pi), &two),
        std::cmp::Ordering::Greater,
        "T * pi > 2^352"
    );
    assert_eq!(
        big_cmp(&big_mul(&t1, &pi_hi), &two),
        std::cmp::Ordering::Greater,
        "(T + 1) * pi <= 2^352"
    );
    println!("INV_PI_BITS = floor(2^352 / pi): checked against Machin's formula to 448 bits");
}

/// The f32 number nearest to v, and its neighbours up to `k` ulps away.
fn around(v: f64, k: i32) -> Vec<f32> {
    let c = v as f32;
    (-k..=k)
        .map(|d| f32::from_bits((c.to_bits() as i64 + d as i64) as u32))
        .filter(|x| x.is_finite())
        .collect()
}

/// Stripe points: log-uniform |x| in [1e-6, 1e7] of both signs, and points within 3 ulps of
/// the boundaries x = k pi / omega (k up to omega * 1e7 / pi).
fn stripe_cases(n: usize, seed: u64) -> Vec<(f32, f32)> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut v = Vec::with_capacity(n);
    while v.len() < n {
        let omega =
            (10f64.powf(rng.f64() * 6.0 - 3.0) * if rng.bool() { 1.0 } else { -1.0 }) as f32;
        if rng.bool() {
            let x =
                (10f64.powf(rng.f64() * 13.0 - 6.0) * if rng.bool() { 1.0 } else { -1.0 }) as f32;
            v.push((omega, x));
        } else {
            let kmax = (omega.abs() as f64 * 1e7 / std::f64::consts::PI).max(1.0);
            let k = (rng.f64() * kmax).floor().max(1.0);
            let xb = k * std::f64::consts::PI / omega as f64;
            for x in around(xb, 3) {
                v.push((omega, x));
            }
        }
    }
    v.truncate(n);
    v
}

#[test]
fn stripes_decide_exactly_against_f64_at_large_x_and_at_boundaries() {
    let cases = stripe_cases(1 << 20, 1);
    let mut wrong = 0;
    let mut naive_wrong = 0;
    let mut largest = 0.0f32;
    for &(omega, x) in &cases {
        let p = Procedural::stripes(omega, Along::X);
        let ours = texsample::cpu::procedural::stripe_bright(omega, x);
        let exact = reference::procedural(&p, Vec3::new(x, 0.0, 0.0)).x == 1.0;
        if ours != exact {
            wrong += 1;
        }
        if ((omega * x).sin() > 0.0) != exact {
            naive_wrong += 1;
        }
        largest = largest.max(x.abs());
    }
    println!(
        "stripes, {} points (|x| <= {largest:e}, half within 3 ulps of a boundary): {wrong} wrong; \
         naive f32 sin(omega * x) > 0: {naive_wrong} wrong",
        cases.len()
    );
    assert_eq!(wrong, 0);
    assert!(
        naive_wrong > 1000,
        "the cases do not exercise the reduction"
    );
    // Every finite exponent pair: random bit patterns for omega and x.
    let mut rng = fastrand::Rng::with_seed(3);
    let mut wrong = 0;
    for _ in 0..200_000 {
        let omega = f32::from_bits(rng.u32(..));
        let x = f32::from_bits(rng.u32(..));
        if !omega.is_normal() || !x.is_finite() {
            continue;
        }
        let p = Procedural::stripes(omega, Along::Y);
        let ours = texsample::cpu::procedural::stripe_bright(omega, x);
        let exact = reference::procedural(&p, Vec3::new(0.0, x, 0.0)).x == 1.0;
        if ours != exact && !x.is_subnormal() {
            wrong += 1;
        }
    }
    println!("stripes over random bit patterns (every exponent): {wrong} wrong");
    assert_eq!(wrong, 0);
    // The tie: sin(omega * 0) = 0 is dark; the smallest positive x is bright.
    let c = Cpu::new();
    let p = Procedural::stripes(3.0, Along::Z);
    let o = c
        .procedural(
            &p,
            &[
                Vec3::ZERO,
                Vec3::new(0.0, 0.0, f32::MIN_POSITIVE),
                Vec3::new(0.0, 0.0, -f32::MIN_POSITIVE),
                Vec3::new(0.0, 0.0, 1e-40),
            ],
        )
        .unwrap();
    assert_eq!(o[0], p.dark);
    assert_eq!(o[1], p.bright);
    assert_eq!(o[2], p.dark);
    assert_eq!(o[3], p.dark, "a subnormal coordinate reads as 0");
}

#[test]
fn stripes_along_a_direction_differ_from_f64_only_by_the_rounded_dot_product() {
    let d = Vec3::new(0.6, -0.48, 0.64);
    let p = Procedural::stripes(2.5, Along::Direction(d));
    let mut rng = fastrand::Rng::with_seed(5);
    let pts: Vec<Vec3> = (0..200_000)
        .map(|_| Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * 2e6)
        .collect();
    let o = Cpu::new().procedural(&p, &pts).unwrap();
    let mut wrong = 0;
    for (q, c) in pts.iter().zip(&o) {
        let exact = reference::procedural(&p, *q);
        if exact != c.as_dvec4() {
            // Allowed only within the dot product's rounding of a boundary: 2 roundings of
            // terms up to |d| |p|, so |x_f32 - x| <= 2 * 2^-24 * sum |d_i p_i|.
            let terms: f64 = (0..3).map(|a| (d[a] as f64 * q[a] as f64).abs()).sum();
            let x = d.as_dvec3().dot(q.as_dvec3());
            let dist = ((2.5 * x).sin()).abs() / 2.5; // distance to the boundary in x, to first order
            assert!(
                dist <= 2.0 * terms * 2f64.powi(-24),
                "off by more than the dot product's rounding"
            );
            wrong += 1;
        }
    }
    // At |p| ~ 1e6 the f32 dot product has an ulp of 1/16, 0.16 rad of omega x: a few percent
    // of the points lie that close to a boundary. Each was checked above.
    println!("stripes along a direction, |p| <= 1e6: {wrong} of {} differ from f64, all within the dot product's rounding of a boundary", pts.len());
    assert!(
        wrong > 0,
        "the points do not reach the dot product's rounding"
    );
}

#[test]
fn checker_decides_exactly_against_f64_including_cell_boundaries() {
    let mut rng = fastrand::Rng::with_seed(7);
    let cpu = Cpu::new();
    for s in [1.0f32, 3.0, 0.37, 1e-3, 7.9e4] {
        let p = Procedural::checker(s);
        let mut pts = Vec::new();
        for _ in 0..100_000 {
            let mag = 10f32.powf(rng.f32() * 13.0 - 6.0);
            pts.push(Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * mag * 2.0);
        }
        // Right at cell boundaries k / s and their neighbours.
        for _ in 0..20_000 {
            let k = (rng.f64() * 2e6 - 1e6).floor();
            for x in around(k / s as f64, 2) {
                pts.push(Vec3::new(x, rng.f32(), -x));
            }
        }
        let o = cpu.procedural(&p, &pts).unwrap();
        let wrong = pts
            .iter()
            .zip(&o)
            .filter(|(q, c)| reference::procedural(&p, **q) != c.as_dvec4())
            .count();
        println!("checker s = {s}: {wrong} of {} wrong (|p| up to 1e7, 100k within 2 ulps of a boundary)", pts.len());
        assert_eq!(wrong, 0);
    }
    // Known cells: the cube above the origin is bright, its neighbours dark.
    let p = Procedural::checker(2.0);
    let o = cpu
        .procedural(
            &p,
            &[
                Vec3::splat(0.25),
                Vec3::new(0.75, 0.25, 0.25),
                Vec3::new(-0.25, 0.25, 0.25),
                Vec3::splat(-0.25),
                Vec3::new(0.5, 0.0, 0.0),
            ],
        )
        .unwrap();
    assert_eq!(o, vec![p.bright, p.dark, p.dark, p.dark, p.dark]);
}

#[test]
fn noise_is_within_its_bound_of_f64_and_continuous() {
    let cpu = Cpu::new();
    let p = Procedural::noise(4.0, 17);
    let mut rng = fastrand::Rng::with_seed(9);
    let mut pts: Vec<Vec3> = (0..200_000)
        .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 20.0 - 10.0)
        .collect();
    pts.extend((0..50_000).map(|i| {
        Vec3::new(
            1e7 - i as f32 * 1.37,
            -3e6 + i as f32 * 0.731,
            12345.678 + i as f32 * 0.25,
        )
    }));
    let o = cpu.procedural(&p, &pts).unwrap();
    let worst = pts
        .iter()
        .zip(&o)
        .map(|(q, c)| {
            (reference::procedural(&p, *q) - c.as_dvec4())
                .abs()
                .max_element()
        })
        .fold(0.0, f64::max);
    // The fraction is truncated to 24 bits (2^-24 cell, slope of smoothstep noise <= 1.5 per
    // cell and axis: 2.7e-7 over 3 axes) plus f32 rounding in the blend (~10 operations on
    // values in [0, 1]: 6e-7): 1e-6.
    println!("noise vs f64: max {worst:e} (bound 1e-6), |p| up to 1e7");
    assert!(worst <= 1e-6);
    let vals: Vec<f32> = o.iter().map(|c| c.x).collect();
    assert!(
        vals.iter().cloned().fold(f32::INFINITY, f32::min) < 0.1
            && vals.iter().cloned().fold(0.0, f32::max) > 0.9,
        "noise should span [0, 1]"
    );
    // Continuous across lattice planes: values just below and above x = k / s agree.
    let mut jump = 0.0f32;
    for k in -40..40 {
        let x = k as f32 / 4.0;
        let a = cpu
            .procedural(
                &p,
                &[Vec3::new(x - 1e-5, 0.3, 0.7), Vec3::new(x + 1e-5, 0.3, 0.7)],
            )
            .unwrap();
        jump = jump.max((a[0].x - a[1].x).abs());
    }
    println!("noise: largest jump across a lattice plane (2e-5 apart): {jump:e}");
    assert!(jump < 1e-4);
    // Periodic: 256 cells.
    let a = cpu
        .procedural(
            &p,
            &[
                Vec3::new(0.3125, 1.1, -2.0),
                Vec3::new(0.3125 + 64.0, 1.1, -2.0 - 64.0),
            ],
        )
        .unwrap();
    assert_eq!(a[0], a[1]);
}

#[test]
fn gpu_matches_cpu_over_1m_points_per_kind() {
    let Some(g) = gpu() else { return };
    let cpu = Cpu::new();
    let mut rng = fastrand::Rng::with_seed(11);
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
    let pts: Vec<Vec3> = (0..1 << 20)
        .map(|i| {
            let mag = 10f32.powf(rng.f32() * 10.0 - 3.0);
            let mut q = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * mag;
            if i % 97 == 0 {
                q[rng.usize(0..3)] = special[rng.usize(0..special.len())];
            }
            q
        })
        .collect();
    let procs = [
        Procedural::stripes(1.0, Along::X),
        Procedural::stripes(-37.5, Along::Z),
        Procedural::stripes(0.01, Along::Direction(Vec3::new(1.0, 2.0, -0.5))),
        Procedural::checker(3.0),
        Procedural::noise(0.7, 5)
            .with_colors(Vec4::new(1.0, 0.5, 0.0, 1.0), Vec4::new(0.0, 0.2, 0.9, 0.5)),
    ];
    for p in procs {
        let a = cpu.procedural(&p, &pts).unwrap();
        let b = g.procedural(&p, &pts).unwrap();
        assert!(a.iter().any(|c| *c != a[0]), "vacuous");
        let (d, at) = max_abs_diff(&flat(&a), &flat(&b));
        let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        // Stripes and checker are integer decisions: exactly equal (the direction's dot product
        // is plain mul/add, which a GPU may contract: then boundary points may differ; none on
        // lavapipe). Noise: the blend may be contracted into fma: 1e-6.
        let tol = if p.kind == ProceduralKind::Noise {
            1e-6
        } else {
            0.0
        };
        println!("{:?} s = {} {:?}: max |gpu - cpu| = {d:e} (tolerance {tol:e}), {differing} of {} differ", p.kind, p.frequency, p.along, a.len());
        let allowed = if matches!(p.along, Along::Direction(_)) {
            a.len() / 10_000
        } else {
            0
        };
        if tol == 0.0 {
            assert!(
                differing <= allowed,
                "query {}: {} vs {}",
                at / 4,
                a[at / 4],
                b[at / 4]
            );
        } else {
            assert!(d <= tol);
        }
    }
}

fn bake_and_bad_input<B: Backend>(b: &B) {
    // A checker of 4 cells per unit baked at 8 texels per unit: each texel inside one cell.
    let p = Procedural::checker(4.0);
    let bounds = Bounds::new(Vec3::ZERO, Vec3::ONE);
    let v = b.bake(&p, [8, 8, 8], bounds, Format::Rgba32Float).unwrap();
    assert_eq!((v.width(), v.height(), v.depth()), (8, 8, 8));
    let t = b.upload_3d(&v).unwrap();
    let mut rng = fastrand::Rng::with_seed(1);
    let pts: Vec<Vec3> = (0..10_000)
        .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()))
        .collect();
    let baked = b
        .carve(
            &t,
            &Sampler3d::new(Filter::Nearest, Wrap::Clamp),
            bounds,
            &pts,
        )
        .unwrap();
    let direct = b.procedural(&p, &pts).unwrap();
    let wrong = baked.iter().zip(&direct).filter(|(a, c)| a != c).count();
    assert_eq!(
        wrong, 0,
        "nearest lookups of the aligned bake equal the procedural"
    );
    // Noise baked at two resolutions: trilinear error falls with the texel size squared.
    let n = Procedural::noise(2.0, 3);
    let mut errs = Vec::new();
    for res in [8u32, 32] {
        let v = b.bake(&n, [res; 3], bounds, Format::Rgba32Float).unwrap();
        let t = b.upload_3d(&v).unwrap();
        let o = b
            .carve(
                &t,
                &Sampler3d::new(Filter::Linear, Wrap::Clamp),
                bounds,
                &pts,
            )
            .unwrap();
        let e = pts
            .iter()
            .zip(&o)
            .map(|(q, c)| {
                (reference::procedural(&n, *q) - c.as_dvec4())
                    .abs()
                    .max_element()
            })
            .fold(0.0, f64::max);
        println!("noise baked at {res}^3, trilinear: max error {e:e}");
        errs.push(e);
    }
    assert!(errs[1] < errs[0] / 4.0, "{errs:?}");
    // rgba8 and r32 bakes quantize and keep red.
    let v8 = b.bake(&n, [4, 4, 4], bounds, Format::Rgba8Unorm).unwrap();
    let vf = b.bake(&n, [4, 4, 4], bounds, Format::Rgba32Float).unwrap();
    let vr = b.bake(&n, [4, 4, 4], bounds, Format::R32Float).unwrap();
    for i in 0..4 {
        let (a, c, r) = (
            v8.texel(i, 1, 2).unwrap(),
            vf.texel(i, 1, 2).unwrap(),
            vr.texel(i, 1, 2).unwrap(),
        );
        assert!((a - c).abs().max_element() <= 0.5 / 255.0 + 1e-7);
        assert_eq!(r.x, c.x);
    }
    // Bad input: typed errors, never a panic.
    for bad in [
        Procedural::stripes(0.0, Along::X),
        Procedural::checker(f32::NAN),
        Procedural::noise(1e-40, 0),
        Procedural::stripes(1.0, Along::Direction(Vec3::ZERO)),
    ] {
        let e = b.procedural(&bad, &[Vec3::ZERO]).unwrap_err();
        assert!(matches!(e, Error::BadProcedural(_)), "{e}");
    }
    assert!(matches!(
        b.bake(&p, [0, 4, 4], bounds, Format::R32Float),
        Err(Error::ZeroSize { .. })
    ));
    let e = b
        .bake(&p, [32768, 32768, 2], bounds, Format::R32Float)
        .unwrap_err();
    assert!(
        matches!(e, Error::BadTexture(_)) && e.to_string().contains("in slabs"),
        "{e}"
    );
    assert!(matches!(
        b.bake(
            &p,
            [4, 4, 4],
            Bounds::new(Vec3::ONE, Vec3::ZERO),
            Format::R32Float
        ),
        Err(Error::BadBounds(_))
    ));
    // Non-finite points: transparent black.
    let o = b
        .procedural(
            &Procedural::noise(1.0, 0),
            &[
                Vec3::new(f32::NAN, 0.0, 0.0),
                Vec3::new(0.0, f32::INFINITY, 0.0),
            ],
        )
        .unwrap();
    assert_eq!(o, vec![Vec4::ZERO; 2]);
    assert!(b.procedural(&p, &[]).unwrap().is_empty());
    assert_eq!(
        "checker".parse::<ProceduralKind>().unwrap(),
        ProceduralKind::Checker
    );
    assert!("plaid"
        .parse::<ProceduralKind>()
        .unwrap_err()
        .to_string()
        .contains("stripes, checker or noise"));
}

on_both_backends!(bake_and_bad_input);

#[test]
fn gpu_stripes_are_exact_at_boundaries_and_every_exponent() {
    let Some(g) = gpu() else { return };
    let mut rng = fastrand::Rng::with_seed(13);
    for omega in [1.0f32, -37.5, 1e-3, 6.02e23] {
        let mut xs = Vec::new();
        let kmax = (omega.abs() as f64 * 1e7 / std::f64::consts::PI).max(1.0);
        while xs.len() < 300_000 {
            let k = (rng.f64() * kmax).floor().max(1.0);
            xs.extend(around(k * std::f64::consts::PI / omega as f64, 3));
        }
        // Random bit patterns: every exponent of x.
        xs.extend(
            (0..100_000)
                .map(|_| f32::from_bits(rng.u32(..)))
                .filter(|x| x.is_finite()),
        );
        let pts: Vec<Vec3> = xs.iter().map(|&x| Vec3::new(x, 0.0, 0.0)).collect();
        let p = Procedural::stripes(omega, Along::X);
        let o = g.procedural(&p, &pts).unwrap();
        let wrong = pts
            .iter()
            .zip(&o)
            .filter(|(q, c)| reference::procedural(&p, **q) != c.as_dvec4())
            .count();
        println!("GPU stripes omega = {omega}: {wrong} of {} wrong against f64 (within 3 ulps of boundaries up to |x| = 1e7, and random bit patterns)", pts.len());
        assert_eq!(wrong, 0);
    }
}
