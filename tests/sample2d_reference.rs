//! CPU (f32) vs the f64 reference, with the error bound derived from the algorithm.
//!
//! Where the f32 path loses accuracy, and by how much:
//! - the coordinate, after an exact period reduction, is truncated to 29 fraction bits: the
//!   texel position is low by less than n * 2^-29 texel (n: texels on that axis);
//! - the filter weight keeps 24 of those bits: low by less than 2^-24;
//! - so each axis' weight errs by less than n * 2^-29 + 2^-24, which moves a linear result by
//!   at most that times the largest difference between neighbouring texels (1 for values in
//!   [0, 1]);
//! - the blend (4 products, 3 sums, weights from 1 - a) and, for rgba8unorm, the unpacking
//!   multiply round: at most 12 roundings of 2^-24 each, relative to values <= 1.
//!
//! Nearest returns the reference's texel except within n * 2^-29 texel of a texel boundary,
//! where the truncated position can fall on the other side.

mod common;

use common::*;
use texsample::prelude::*;
use texsample::{reference, Cpu, Filter, Format, Sampler, Texture2d, Wrap};

fn linear_bound(w: u32, h: u32) -> f64 {
    let axis = |n: u32| n as f64 * 2f64.powi(-29) + 2f64.powi(-24);
    axis(w) + axis(h) + 12.0 * 2f64.powi(-24)
}

fn check_against_reference(tex: &Texture2d, s: &Sampler, q: &[glam::Vec2], name: &str) {
    let ch = tex.format().channels();
    let mut out = vec![0.0f32; q.len() * ch];
    Cpu::new().sample_2d_into(tex, s, q, &mut out).unwrap();
    let exact = reference::sample_2d_all(tex, s, q);
    let (mut max_err, mut sum_sq, mut mismatches) = (0.0f64, 0.0f64, 0usize);
    let nearest_slack = tex.width().max(tex.height()) as f64 * 2f64.powi(-29);
    for (i, e) in exact.iter().enumerate() {
        let got = &out[i * ch..(i + 1) * ch];
        let err = got
            .iter()
            .zip(e.to_array())
            .map(|(g, e)| (*g as f64 - e).abs())
            .fold(0.0, f64::max);
        match s.filter {
            Filter::Linear => {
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
                    mismatches += 1;
                    let p = s.matrix.map_or(q[i], |m| m.transform_point2(q[i]));
                    let d = boundary_distance(p.x, tex.width(), s.filter).min(boundary_distance(
                        p.y,
                        tex.height(),
                        s.filter,
                    ));
                    assert!(
                        d <= nearest_slack,
                        "{name}: query {:?} picks another texel {d} texel from a boundary",
                        q[i]
                    );
                }
            }
        }
    }
    let bound = linear_bound(tex.width(), tex.height());
    println!(
        "{name:<40} max err {max_err:.3e}, rms {:.3e} (bound {bound:.3e}); nearest mismatches {mismatches}",
        (sum_sq / q.len() as f64).sqrt()
    );
    assert!(
        max_err <= bound,
        "{name}: error {max_err} above the bound {bound}"
    );
    assert!(
        mismatches as f64 <= 1e-4 * q.len() as f64,
        "{name}: {mismatches} mismatches"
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
