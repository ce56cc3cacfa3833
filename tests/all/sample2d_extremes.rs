//! Numerical extremes, on both backends, each with its documented expected result.

use crate::common;

use common::*;
use glam::{Mat3, Vec2, Vec4};
use texsample::{reference, Backend, Filter, Format, Sampler, Texture2d, Wrap};

const BORDER: Vec4 = Vec4::new(0.25, 0.5, 0.75, 1.0);

/// A 1000 x 1 texture whose texel i holds i: a result names the texel it came from.
fn ramp(n: u32) -> Texture2d {
    Texture2d::from_r32f(n, 1, &(0..n).map(|i| i as f32).collect::<Vec<_>>()).unwrap()
}

fn all_samplers() -> Vec<Sampler> {
    let mut v = Vec::new();
    for f in Filter::ALL {
        for w in Wrap::ALL {
            v.push(Sampler::new(f, w).with_border(BORDER));
        }
    }
    v
}

fn bits(v: &[Vec4]) -> Vec<[u32; 4]> {
    v.iter().map(|c| c.to_array().map(f32::to_bits)).collect()
}

/// -0.0 and subnormal coordinates are read as +0.0 (documented in `Sampler`): bit-identical.
fn negative_zero_and_subnormals_read_as_zero<B: Backend>(b: &B) {
    let tex = random_texture(Format::Rgba32Float, 7, 5, 1);
    for s in all_samplers() {
        let zero = sample_with(b, &tex, &s, &[Vec2::ZERO]);
        for q in [
            Vec2::new(-0.0, -0.0),
            Vec2::new(1e-40, -1e-40),
            Vec2::new(-1e-45, 1e-45),
            Vec2::new(-1.1e-38, 0.0),
        ] {
            let got = sample_with(b, &tex, &s, &[q]);
            assert_eq!(bits(&got), bits(&zero), "{q} {s:?}");
        }
    }
}

/// -1e-9 lies 1e-6 texel left of u = 0 on a 1000-texel texture. Small coordinates are not
/// period-reduced (that would round -1e-9 + 1 to 1.0), so nearest finds texel 999 under repeat,
/// texel 0 under mirror and clamp, and the border under border; linear blends texel 999 and 0
/// half and half (repeat).
fn minus_1e9<B: Backend>(b: &B) {
    let tex = ramp(1000);
    let q = [Vec2::new(-1e-9, 0.5)];
    let want = [
        (Wrap::Repeat, 999.0),
        (Wrap::Mirror, 0.0),
        (Wrap::Clamp, 0.0),
        (Wrap::Border, 0.25),
    ];
    for (wrap, w) in want {
        let s = Sampler::new(Filter::Nearest, wrap).with_border(BORDER);
        assert_eq!(sample_with(b, &tex, &s, &q)[0].x, w, "{}", wrap.name());
    }
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let got = sample_with(b, &tex, &s, &q)[0].x;
    let exact = reference::sample_2d(&tex, &s, q[0]).x;
    println!(
        "{}: linear repeat at -1e-9: {got} (f64 reference {exact})",
        b.describe()
    );
    assert!((got as f64 - exact).abs() <= 1e-3, "{got} vs {exact}");
    assert!((got - 499.5).abs() < 0.01);
}

/// 1 - 2^-24, the largest f32 below 1: texel n-1 in every mode (it is inside the texture).
/// Exact integers and exact (binary) texel boundaries pick the texel that starts there.
fn one_minus_ulp_integers_and_boundaries<B: Backend>(b: &B) {
    let n = 8;
    let tex = ramp(n);
    for wrap in Wrap::ALL {
        let s = Sampler::new(Filter::Nearest, wrap).with_border(BORDER);
        let got = sample_with(b, &tex, &s, &[Vec2::new(1.0 - f32::EPSILON / 2.0, 0.5)]);
        assert_eq!(got[0].x, 7.0, "{}", wrap.name());
        // Boundaries i/8 are exact in f32: nearest gives texel i.
        let q: Vec<Vec2> = (0..8).map(|i| Vec2::new(i as f32 / 8.0, 0.5)).collect();
        let got: Vec<f32> = sample_with(b, &tex, &s, &q).iter().map(|c| c.x).collect();
        assert_eq!(got, [0., 1., 2., 3., 4., 5., 6., 7.], "{}", wrap.name());
    }
    // Integers: repeat -> texel 0; mirror -> 0 at even, 7 at odd; clamp -> 0 at k <= 0, else 7;
    // border -> texel 0 at k = 0, else border.
    let ks = [-3.0f32, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 1e7, -1e7];
    let q: Vec<Vec2> = ks.iter().map(|&k| Vec2::new(k, 0.5)).collect();
    let want: [(Wrap, [f32; 9]); 4] = [
        (Wrap::Repeat, [0.0; 9]),
        (Wrap::Mirror, [7., 0., 7., 0., 7., 0., 7., 0., 0.]),
        (Wrap::Clamp, [0., 0., 0., 0., 7., 7., 7., 7., 0.]),
        (
            Wrap::Border,
            [0.25, 0.25, 0.25, 0., 0.25, 0.25, 0.25, 0.25, 0.25],
        ),
    ];
    for (wrap, w) in want {
        let s = Sampler::new(Filter::Nearest, wrap).with_border(BORDER);
        let got: Vec<f32> = sample_with(b, &tex, &s, &q).iter().map(|c| c.x).collect();
        assert_eq!(got, w, "{}", wrap.name());
    }
}

/// |u| from 1e4 to 8.4e6 with fractional parts, on a 1000-texel texture: nearest picks exactly
/// the f64 reference's texel, linear is within 1e-4 of it (texel values up to 999, so 1e-7
/// relative).
fn large_coordinates<B: Backend>(b: &B) {
    let tex = ramp(1000);
    let mut q = Vec::new();
    for base in [1e4f32, 1e5, 1e6, 8388607.0] {
        for frac in [0.0f32, 0.0625, 0.4375, 0.5, 0.9375] {
            for sign in [1.0f32, -1.0] {
                q.push(Vec2::new(sign * (base + frac), 0.5));
            }
        }
    }
    for s in all_samplers() {
        let got = sample_with(b, &tex, &s, &q);
        let mut worst = 0.0f64;
        for (g, p) in got.iter().zip(&q) {
            let e = reference::sample_2d(&tex, &s, *p).x;
            worst = worst.max((g.x as f64 - e).abs());
            match s.filter {
                Filter::Nearest => assert_eq!(g.x as f64, e, "{p} {s:?}"),
                Filter::Linear => assert!((g.x as f64 - e).abs() <= 1e-4, "{p}: {} vs {e}", g.x),
                // Values up to 999: the cubic bound of tests/all/sample2d_reference.rs (values
                // <= 1) times 1000.
                _ => assert!(
                    (g.x as f64 - e).abs() <= 1000.0 * CUBIC_BOUND,
                    "{p} {s:?}: {} vs {e}",
                    g.x
                ),
            }
        }
        println!(
            "{} large |u| {} {}: max err {worst:e}",
            b.describe(),
            s.filter.name(),
            s.wrap_u.name()
        );
    }
}

/// NaN and +-Inf, in either coordinate or produced by the matrix: the border color, exactly,
/// in every mode, never a texel index outside the texture.
fn non_finite_gives_border<B: Backend>(b: &B) {
    let bad = [
        f32::NAN,
        -f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::from_bits(0x7f800001),
    ];
    let mut q = Vec::new();
    for &x in &bad {
        q.push(Vec2::new(x, 0.5));
        q.push(Vec2::new(0.5, x));
        q.push(Vec2::new(x, x));
    }
    for format in Format::ALL {
        let tex = random_texture(format, 5, 3, 2);
        for s in all_samplers() {
            let got = sample_with(b, &tex, &s, &q);
            let want = if format.channels() == 4 {
                BORDER
            } else {
                Vec4::new(BORDER.x, 0.0, 0.0, 1.0)
            };
            assert!(got.iter().all(|c| *c == want), "{format:?} {s:?}: {got:?}");
            // Overflow inside the matrix (1e38 * 10 = Inf) also gives the border.
            let m = Mat3::from_scale(Vec2::new(1e38, 1.0));
            let got = sample_with(
                b,
                &tex,
                &s.with_matrix(m),
                &[Vec2::new(10.0, 0.5), Vec2::new(0.0, 0.5)],
            );
            assert_eq!(got[0], want);
            assert_ne!(got[1], want);
        }
    }
    // A NaN border passes NaN queries through as NaN.
    let tex = random_texture(Format::Rgba32Float, 5, 3, 2);
    let s = Sampler::default().with_border(Vec4::splat(f32::NAN));
    assert!(sample_with(b, &tex, &s, &[Vec2::new(f32::NAN, 0.0)])[0].is_nan());
}

/// 1x1, 1xN, Nx1 and non-power-of-two textures against the f64 reference.
fn thin_and_odd_sizes<B: Backend>(b: &B) {
    let q = random_queries(1 << 14, -3.0, 4.0, 9);
    for (w, h) in [(1, 1), (1, 4099), (4099, 1), (3, 1), (1, 3), (127, 129)] {
        let tex = random_texture(Format::Rgba32Float, w, h, 3);
        for s in all_samplers() {
            let got = sample_with(b, &tex, &s, &q);
            let bound = if s.filter.is_cubic() {
                CUBIC_BOUND
            } else {
                (w + h) as f64 * 2f64.powi(-29) + 14.0 * 2f64.powi(-24)
            };
            for (g, p) in got.iter().zip(&q) {
                let e = reference::sample_2d(&tex, &s, *p);
                let err = (g.as_dvec4() - e).abs().max_element();
                let near = boundary_distance(p.x, w, s.filter)
                    .min(boundary_distance(p.y, h, s.filter))
                    <= (w.max(h) as f64) * 2f64.powi(-29);
                assert!(
                    err <= bound || (s.filter == Filter::Nearest && near),
                    "{w}x{h} {s:?} at {p}: {err}"
                );
            }
        }
    }
}

on_both_backends!(
    negative_zero_and_subnormals_read_as_zero,
    minus_1e9,
    one_minus_ulp_integers_and_boundaries,
    large_coordinates,
    non_finite_gives_border,
    thin_and_odd_sizes,
);
