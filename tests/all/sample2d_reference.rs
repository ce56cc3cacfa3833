//! CPU (f32) vs the f64 reference, with the error bound derived from the algorithm.
//!
//! Where the f32 path loses accuracy, and by how much:
//! - the texel position is exact: index and 29-bit fraction of the real u * n - 0.5, whatever
//!   the coordinate (`texel_pos`, tests/all/common_math.rs);
//! - the filter weight keeps 24 of those bits, rounded: off by at most 2^-25 per axis, which
//!   moves a linear result by at most that times the largest difference between neighbouring
//!   texels (1 for values in [0, 1]);
//! - the blend (4 products of weights, 4 products with texels, 3 sums) and, for rgba8unorm, the
//!   unpacking multiply round: at most 12 roundings of 2^-24 each, relative to values <= 1.
//!
//! - the cubic filters (`CUBIC_BOUND`, tests/all/common/mod.rs): per axis 4 weights by Horner's rule,
//!   6 roundings each of intermediates up to 3.25 (Keys) or 6 (the B-spline, scaled by 1/6
//!   after): within 20 * 2^-24 each; t rounded to 24 bits moves the weights by at most
//!   sum|dw/dt| <= 3 times 2^-25; the other axis's |w| sums to at most 1.375, and the 16
//!   products and 15 sums of the blend round 12 times at most 1.89 (the |w| sum in 2D).
//!
//! So the bound no longer grows with the texture's size (it did while the coordinate was
//! truncated to 29 fraction bits: n * 2^-29 texel). Nearest returns the reference's texel for
//! every query.

use crate::common;

use common::*;
use texsample::prelude::*;
use texsample::{reference, Cpu, Filter, Format, Sampler, Texture2d, Wrap};

/// The derived bound for values in [0, 1]: two weights off by 2^-25 each, 12 roundings.
const LINEAR_BOUND: f64 = 2.0 * 1.0 / (1u64 << 25) as f64 + 12.0 / (1u64 << 24) as f64;

fn check_against_reference(tex: &Texture2d, s: &Sampler, q: &[glam::Vec2], name: &str) {
    let ch = tex.format().channels();
    let mut out = vec![0.0f32; q.len() * ch];
    Cpu::new().sample_2d_into(tex, s, q, &mut out).unwrap();
    let exact = reference::sample_2d_all(tex, s, q);
    let (mut max_err, mut sum_sq) = (0.0f64, 0.0f64);
    for (i, e) in exact.iter().enumerate() {
        let got = &out[i * ch..(i + 1) * ch];
        let err = got
            .iter()
            .zip(e.to_array())
            .map(|(g, e)| (*g as f64 - e).abs())
            .fold(0.0, f64::max);
        match s.filter {
            Filter::Linear | Filter::CubicBSpline | Filter::CatmullRom | Filter::CubicA75 => {
                max_err = max_err.max(err);
                sum_sq += err * err;
            }
            Filter::Nearest => {
                // A texel's value itself is exact but for rgba8unorm's unpacking multiply
                // (byte * f32(1/255): within 2 ulp of 1, 2^-22); another texel differs by far
                // more (1/255 for rgba8unorm).
                if err <= 2f64.powi(-22) {
                    max_err = max_err.max(err);
                } else {
                    let p = s.matrix.map_or(q[i], |m| m.transform_point2(q[i]));
                    let d = boundary_distance(p.x, tex.width(), s.filter).min(boundary_distance(
                        p.y,
                        tex.height(),
                        s.filter,
                    ));
                    panic!(
                        "{name}: query {:?} picks another texel than the exact position, {d} texel from a boundary",
                        q[i]
                    );
                }
            }
        }
    }
    let bound = if s.filter.is_cubic() {
        CUBIC_BOUND
    } else {
        LINEAR_BOUND
    };
    println!(
        "{name:<40} max err {max_err:.3e}, rms {:.3e} (bound {bound:.3e}); nearest: the reference's texel for every query",
        (sum_sq / q.len() as f64).sqrt()
    );
    assert!(
        max_err <= bound,
        "{name}: error {max_err} above the bound {bound}"
    );
}

#[test]
fn cpu_matches_f64_reference_within_the_derived_bound() {
    for format in Format::ALL {
        for (w, h) in [(61, 37), (1024, 1024), (1, 1), (1000, 3)] {
            let tex = random_texture(format, w, h, 3);
            let q = random_queries(1 << 18, -3.0, 4.0, 4);
            for filter in Filter::ALL {
                for wrap in Wrap::ALL {
                    let s = Sampler::new(filter, wrap).with_border(glam::Vec4::splat(0.5));
                    let name = format!(
                        "{} {w}x{h} {} {}",
                        format.name(),
                        filter.name(),
                        wrap.name()
                    );
                    check_against_reference(&tex, &s, &q, &name);
                }
            }
        }
    }
}

#[test]
fn large_coordinates_keep_full_precision() {
    // 1000 texels: not a power of two. Coordinates up to 1e6 carry fractions of 1/16 (their
    // f32 resolution); the reduction keeps every bit, so the error stays at its small-u level.
    let tex = random_texture(Format::R32Float, 1000, 7, 5);
    let mut rng = fastrand::Rng::with_seed(6);
    for mag in [1e4f32, 1e5, 1e6, 4e6, 8e6] {
        let q: Vec<glam::Vec2> = (0..1 << 16)
            .map(|_| {
                let s = if rng.bool() { 1.0 } else { -1.0 };
                glam::Vec2::new(s * (mag + rng.f32() * mag * 0.1), rng.f32())
            })
            .collect();
        for filter in Filter::ALL {
            for wrap in [Wrap::Repeat, Wrap::Mirror] {
                let s = Sampler::new(filter, wrap);
                check_against_reference(
                    &tex,
                    &s,
                    &q,
                    &format!("|u| ~ {mag:e} {} {}", filter.name(), wrap.name()),
                );
            }
        }
    }
}

/// What the reduction buys: the naive f32 formula floor(u * n) picks the wrong texel for many
/// queries near |u| = 1e6 on a 1000-texel texture; ours picks the reference's texel every time.
#[test]
fn naive_f32_picks_wrong_texels_where_we_do_not() {
    let n = 1000u32;
    let tex = Texture2d::from_r32f(n, 1, &(0..n).map(|i| i as f32).collect::<Vec<_>>()).unwrap();
    let mut rng = fastrand::Rng::with_seed(8);
    let q: Vec<glam::Vec2> = (0..100_000)
        .map(|_| glam::Vec2::new(1e6 + rng.f32() * 1e5, 0.5))
        .collect();
    let s = Sampler::new(Filter::Nearest, Wrap::Repeat);
    let ours = Cpu::new().sample_2d(&tex, &s, &q).unwrap();
    let (mut naive_wrong, mut ours_wrong) = (0, 0);
    for (i, p) in q.iter().enumerate() {
        let truth = reference::sample_2d(&tex, &s, *p).x as f32;
        let naive = ((p.x * n as f32).floor() as i64).rem_euclid(n as i64) as f32;
        naive_wrong += (naive != truth) as usize;
        ours_wrong += (ours[i].x != truth) as usize;
    }
    println!(
        "of {} queries near u = 1e6: naive f32 wrong {naive_wrong}, texsample wrong {ours_wrong}",
        q.len()
    );
    assert!(
        naive_wrong > 1000,
        "the naive formula should visibly fail here"
    );
    assert_eq!(ours_wrong, 0);
}

/// A noisy texture (a smooth field plus uniform noise of +-0.1 per texel, in [0, 1]), where
/// neighbours differ by up to 0.2: any error in the texel position shows in the value. With exact
/// positions the bilinear error is the blend's rounding: at most 2e-7 measured (the derived bound
/// is `LINEAR_BOUND`), in every wrap mode, at 1024^2 and at a size that is no power of two, over
/// random queries and over queries within 2^-6 of u = 0 or v = 0 (where the coordinate has bits
/// finer than 2^-29: the truncated position erred by up to n * 2^-29 texel there, 6.4e-7 in
/// value at 1024 texels).
#[test]
fn noisy_texture_bilinear_is_at_the_rounding_floor() {
    const FLOOR: f64 = 2e-7;
    for (w, h) in [(1024u32, 1024u32), (1000, 999)] {
        let mut rng = fastrand::Rng::with_seed(21);
        for format in [Format::Rgba32Float, Format::R32Float] {
            let texels: Vec<f32> = (0..w * h * format.channels() as u32)
                .map(|k| {
                    let t = k as f32 / (w * h) as f32;
                    let smooth = 0.5 + 0.3 * (t * 40.0).sin();
                    (smooth + (rng.f32() - 0.5) * 0.2).clamp(0.0, 1.0)
                })
                .collect();
            let tex = match format {
                Format::R32Float => Texture2d::from_r32f(w, h, &texels).unwrap(),
                _ => Texture2d::from_rgba32f_flat(w, h, &texels).unwrap(),
            };
            let mut q = random_queries(1 << 18, -0.5, 1.5, 22);
            q.extend((0..1 << 16).map(|_| {
                let small = |r: &mut fastrand::Rng| (r.f32() - 0.5) * 2f32.powi(-r.i32(6..30));
                if rng.bool() {
                    glam::Vec2::new(small(&mut rng), rng.f32())
                } else {
                    glam::Vec2::new(rng.f32(), small(&mut rng))
                }
            }));
            for wrap in Wrap::ALL {
                let s = Sampler::new(Filter::Linear, wrap).with_border(glam::Vec4::splat(0.25));
                let ch = format.channels();
                let mut out = vec![0.0f32; q.len() * ch];
                Cpu::new().sample_2d_into(&tex, &s, &q, &mut out).unwrap();
                let exact = reference::sample_2d_all(&tex, &s, &q);
                let max_err = exact
                    .iter()
                    .enumerate()
                    .flat_map(|(i, e)| {
                        let e = e.to_array();
                        (0..ch).map(move |c| (i, c, e[c]))
                    })
                    .map(|(i, c, e)| (out[i * ch + c] as f64 - e).abs())
                    .fold(0.0, f64::max);
                println!(
                    "noisy {} {w}x{h} {}: max err {max_err:.3e} (floor {FLOOR:e}, bound {LINEAR_BOUND:.3e})",
                    format.name(),
                    wrap.name()
                );
                assert!(max_err <= FLOOR, "{w}x{h} {}: {max_err}", wrap.name());
            }
        }
    }
}
