//! GPU vs CPU for the 2D lookup: every (filter, wrap, format) combination, over a million
//! random and a million structured queries each, coordinates in [-3, 4].

use crate::common;

use common::*;
use glam::{Mat3, Vec2};
use texsample::{Filter, Format, Sampler, Wrap};

/// Linear: the texel indices and weights are bit-identical by construction (integer math,
/// tests/all/common_math.rs); only the blend's 4 products and 3 sums may be fused into fmas
/// differently. Each fusion moves the result by at most 1 ulp of a value <= 1, so the blend
/// differs by at most about 4 * 2^-24 = 2.4e-7. 2e-6 is the bound we promise, for texel values in
/// [0, 1].
const LINEAR_TOL: f32 = 2e-6;

/// The cubic filters: each backend within CUBIC_BOUND of the f64 value (tests/all/common), so
/// within twice that of each other, however a device fuses the weights' Horner steps and the
/// 16-tap blend (bit-identical where it fuses none: lavapipe).
const CUBIC_TOL: f64 = 2.0 * CUBIC_BOUND;

/// Nearest: results are texel values, so any difference is a different texel. That may only
/// happen within 1e-5 texel of a texel boundary, and rarely.
const NEAREST_BOUNDARY_TOL: f64 = 1e-5;
/// At most this fraction of queries may differ in nearest (all of them on a boundary).
const NEAREST_MAX_DIFFERING: f64 = 1e-4;

const N: usize = 1 << 20;

fn check(name: &str, c: &Comparison, filter: Filter, n: usize) {
    println!(
        "{name:<48} max |gpu-cpu| {:.3e} (at query {}); differing {} of {n}, off-boundary {}",
        c.max_diff, c.at, c.differing, c.differing_off_boundary
    );
    match filter {
        Filter::Linear => assert!(
            c.max_diff <= LINEAR_TOL,
            "{name}: max difference {} > {LINEAR_TOL}",
            c.max_diff
        ),
        Filter::CubicBSpline | Filter::CatmullRom | Filter::CubicA75 => assert!(
            c.max_diff as f64 <= CUBIC_TOL,
            "{name}: max difference {} > {CUBIC_TOL}",
            c.max_diff
        ),
        Filter::Nearest => {
            assert_eq!(
                c.differing_off_boundary, 0,
                "{name}: nearest differs off a boundary"
            );
            assert!(
                c.differing as f64 <= NEAREST_MAX_DIFFERING * n as f64,
                "{name}: {} nearest results differ",
                c.differing
            );
        }
    }
}

fn every_combination(format: Format) {
    let Some(gpu) = gpu() else { return };
    // Non-power-of-two on both axes, so that texel boundaries are not binary fractions.
    let tex = random_texture(format, 61, 37, 1 + format as u64);
    let random = random_queries(N, -3.0, 4.0, 2);
    let structured = structured_queries(61, 37, -3.0, 4.0, 4);
    assert!(structured.len() >= 1_000_000);
    for filter in Filter::ALL {
        for wrap in Wrap::ALL {
            let s = Sampler::new(filter, wrap).with_border(glam::Vec4::new(0.2, 0.4, 0.6, 0.8));
            for (pattern, q) in [("random", &random), ("structured", &structured)] {
                let name = format!(
                    "{} {} {} {pattern}",
                    format.name(),
                    filter.name(),
                    wrap.name()
                );
                let c = compare_backends(gpu, &tex, &s, q, NEAREST_BOUNDARY_TOL);
                check(&name, &c, filter, q.len());
            }
        }
    }
}

#[test]
fn rgba8unorm_every_filter_and_wrap() {
    every_combination(Format::Rgba8Unorm);
}

#[test]
fn rgba32float_every_filter_and_wrap() {
    every_combination(Format::Rgba32Float);
}

#[test]
fn r32float_every_filter_and_wrap() {
    every_combination(Format::R32Float);
}

#[test]
fn r8unorm_every_filter_and_wrap() {
    every_combination(Format::R8Unorm);
}

#[test]
fn rgba16float_every_filter_and_wrap() {
    every_combination(Format::Rgba16Float);
}

#[test]
fn different_wrap_modes_per_axis() {
    let Some(gpu) = gpu() else { return };
    let tex = random_texture(Format::Rgba32Float, 17, 5, 9);
    let q = random_queries(1 << 18, -3.0, 4.0, 3);
    for filter in Filter::ALL {
        for wu in Wrap::ALL {
            for wv in Wrap::ALL {
                let s = Sampler::new(filter, wu).with_wrap_v(wv);
                let name = format!("{} u:{} v:{}", filter.name(), wu.name(), wv.name());
                let c = compare_backends(gpu, &tex, &s, &q, NEAREST_BOUNDARY_TOL);
                check(&name, &c, filter, q.len());
            }
        }
    }
}

/// With a texture matrix the coordinate itself may round differently: Vulkan lets a device split
/// our fma into a multiply and an add (lavapipe does; tests/all/common_math.rs bounds the difference
/// by EPSILON times the size of the terms). A coordinate that moves by du moves the texel position
/// by du * n texels and a linear result by at most that times the largest step between texels (1
/// here), on each axis, plus the blend's LINEAR_TOL. Nearest may then differ within du * n texels
/// of a boundary.
#[test]
fn texture_matrix() {
    let Some(gpu) = gpu() else { return };
    let (w, h) = (61u32, 37u32);
    let tex = random_texture(Format::Rgba32Float, w, h, 4);
    let q = random_queries(N, -1.0, 2.0, 5);
    let m = Mat3::from_scale_angle_translation(Vec2::new(1.7, 0.6), 0.7, Vec2::new(-0.3, 0.25));
    // |terms| of each output coordinate: |m00 u| + |m01 v| + |m02| with |u|, |v| <= 2.
    let terms = m.x_axis.abs().max(m.y_axis.abs()) * 4.0 + m.z_axis.abs();
    let du = f32::EPSILON * terms.x.max(terms.y);
    let linear_tol = du * (w + h) as f32 + LINEAR_TOL;
    for filter in Filter::ALL {
        for wrap in Wrap::ALL {
            let s = Sampler::new(filter, wrap).with_matrix(m);
            let name = format!("matrix {} {}", filter.name(), wrap.name());
            let c = compare_backends(gpu, &tex, &s, &q, (du * w.max(h) as f32) as f64 * 2.0);
            println!(
                "{name:<30} max |gpu-cpu| {:.3e} (tolerance {linear_tol:.3e}); differing {}, off-boundary {}",
                c.max_diff, c.differing, c.differing_off_boundary
            );
            match filter {
                Filter::Linear => assert!(c.max_diff <= linear_tol, "{name}"),
                // The cubic blend's slope is at most sum |dw/dt| <= 3 a texel per axis.
                Filter::CubicBSpline | Filter::CatmullRom | Filter::CubicA75 => assert!(
                    c.max_diff as f64 <= 3.0 * (linear_tol - LINEAR_TOL) as f64 + CUBIC_TOL,
                    "{name}"
                ),
                Filter::Nearest => {
                    assert_eq!(c.differing_off_boundary, 0, "{name}");
                    assert!(c.differing as f64 <= 1e-3 * q.len() as f64, "{name}");
                }
            }
        }
    }
}

/// Weights rounded to 8 fraction bits, as hardware texture units keep them: the same integer
/// math on both sides, so the same bound as full-precision weights.
#[test]
fn eight_bit_weights() {
    let Some(gpu) = gpu() else { return };
    for format in [Format::Rgba8Unorm, Format::Rgba32Float] {
        let tex = random_texture(format, 61, 37, 12);
        let q = random_queries(N, -3.0, 4.0, 13);
        for wrap in Wrap::ALL {
            let s = Sampler::new(Filter::Linear, wrap).with_weight_bits(8);
            let name = format!("{} linear {} 8-bit weights", format.name(), wrap.name());
            let c = compare_backends(gpu, &tex, &s, &q, NEAREST_BOUNDARY_TOL);
            check(&name, &c, Filter::Linear, q.len());
        }
    }
}
