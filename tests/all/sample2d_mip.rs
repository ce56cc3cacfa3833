//! Mip-mapped 2D lookups (`kernels/sample2d_mip.wgsl`, its CPU twin `src/cpu/sample2d_mip.rs`,
//! its host code `src/gpu/sample2d_mip.rs`, the rules in `src/lod.rs`):
//! - the integer lod (`log2_length`, `lod_fixed`, `footprint` of common.wgsl) against f64;
//! - the CPU against the f64 reference (`reference::sample_2d_mip*`) within derived bounds;
//! - the GPU against the CPU bit for bit over filter x mip filter x wrap x format x query form
//!   x anisotropy, with extreme queries (lod at level boundaries and beyond the chain, NaN/Inf,
//!   zero, huge and negative derivatives), on 1x1, 1000x3 and other chains;
//! - known values: a whole lod reads one level exactly as `sample_2d` of that level.

use crate::common;

use common::*;
use glam::{DVec2, Vec2, Vec4};
use texsample::cpu::common::{flush_subnormal, footprint, lod_fixed, log2_length};
use texsample::cpu::common::{LOD_NEG_INF, LOD_POS_INF};
use texsample::prelude::*;
use texsample::reference::{self, Footprint2d, MipQuery};
use texsample::{ConeQuery, Cpu, Filter, Format, GradQuery, LevelQuery, MipChain2d, MipQueries};
use texsample::{MipSampler, Sampler, Wrap};

/// Chains: one texel, a long thin non-power-of-two one, odd sizes, a square one.
const SIZES: [(u32, u32); 5] = [(1, 1), (1000, 3), (37, 19), (64, 64), (3, 200)];

fn chain(format: Format, (w, h): (u32, u32), seed: u64) -> MipChain2d {
    Cpu::new()
        .mip_chain_2d(&random_texture(format, w, h, seed))
        .unwrap()
}

/// log2_length truncates: at most 1 (the floor to 1/256) + 0.06 (the 16-bit mantissas and the
/// squarings, 2e-4 of a level) units below 256 log2|v|, never above. Measured over every
/// exponent, both orders, equal and very different magnitudes.
#[test]
fn log2_length_is_the_floor_of_the_exact_log() {
    let mut rng = fastrand::Rng::with_seed(7);
    let (mut worst_below, mut worst_above) = (0.0f64, f64::NEG_INFINITY);
    for k in 0..400_000 {
        let any = |rng: &mut fastrand::Rng| {
            f32::from_bits(rng.u32(..) & 0x807f_ffff | (rng.u32(1..255) << 23))
        };
        let x = any(&mut rng);
        // Its inputs are flushed (as `footprint` passes them): a subnormal reads as 0.
        let y = flush_subnormal(match k % 4 {
            0 => any(&mut rng),
            1 => x * (1.0 + rng.f32() * 1e-3),
            2 => 0.0,
            _ => x * 2f32.powi(-rng.i32(0..40)),
        });
        let got = log2_length(x, y) as f64;
        let exact = 256.0 * (x as f64).hypot(y as f64).log2();
        let below = exact - got;
        assert!(
            (-1e-9..=1.06).contains(&below),
            "log2_length({x:e}, {y:e}) = {got}, 256 log2|v| = {exact}"
        );
        worst_below = worst_below.max(below);
        worst_above = worst_above.max(-below);
    }
    println!("log2_length: at most {worst_below:.4} below 256 log2|v|, {worst_above:.2e} above");
    // The CPU reads the squaring loop's results from a table of every 16-bit mantissa.
    let table = texsample::cpu::common::log2_fraction_bits();
    for (i, &f) in table.iter().enumerate() {
        assert_eq!(
            f as u32,
            texsample::cpu::common::log2_fraction_loop(0x8000 + i as u32)
        );
    }
    assert_eq!(log2_length(0.0, 0.0), LOD_NEG_INF);
    assert_eq!(log2_length(1.0, 0.0), 0);
    assert_eq!(log2_length(0.0, 8.0), 3 * 256);
    assert_eq!(log2_length(0.5, 0.0), -256);
    assert_eq!(log2_length(f32::MAX, f32::MAX), 32768 + 127); // 256 log2(sqrt 2 MAX) = 32895.99..
}

#[test]
fn lod_fixed_rounds_and_defines_the_extremes() {
    let cases: [(f32, i32); 10] = [
        (0.0, 0),
        (-0.0, 0),
        (1.0, 256),
        (2.5, 640),
        (-1.0 / 512.0, 0), // -0.5 units rounds up
        (1.0 / 512.0, 1),  // +0.5 units rounds up
        (f32::NAN, 0),
        (f32::INFINITY, 4096 * 256),
        (f32::NEG_INFINITY, -4096 * 256),
        (1e30, 4096 * 256),
    ];
    for (l, want) in cases {
        assert_eq!(lod_fixed(l), want, "lod_fixed({l})");
    }
    assert_eq!(lod_fixed(f32::from_bits(1)), 0); // a subnormal
}

/// Random derivatives: log-uniform lengths 2^-16 .. 2^3 in any direction, the second one
/// perpendicular and 1 to 64 times shorter (anisotropy), sometimes swapped; plus the extremes.
fn gradients(n: usize, seed: u64) -> Vec<GradQuery> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut q = Vec::with_capacity(n + 32);
    for _ in 0..n {
        let uv = Vec2::new(rng.f32() * 2.0 - 0.5, rng.f32() * 2.0 - 0.5);
        let len = 2f32.powf(rng.f32() * 19.0 - 16.0);
        let a = rng.f32() * std::f32::consts::TAU;
        let major = Vec2::new(a.cos(), a.sin()) * len;
        let minor = Vec2::new(-major.y, major.x) / (1.0 + rng.f32() * 63.0);
        let (dx, dy) = if rng.bool() {
            (major, minor)
        } else {
            (minor, major)
        };
        q.push(GradQuery { uv, dx, dy });
    }
    let uv = Vec2::new(0.3, 0.6);
    let v = |x: f32, y: f32| Vec2::new(x, y);
    for (dx, dy) in [
        (v(0.0, 0.0), v(0.0, 0.0)),
        (v(0.0, 0.0), v(0.01, 0.0)),
        (v(-0.01, 0.0), v(0.0, -0.02)),
        (v(f32::INFINITY, 0.0), v(0.0, 0.01)),
        (v(f32::NAN, 0.0), v(0.0, 0.01)),
        (v(0.01, 0.0), v(0.0, f32::NAN)),
        (v(1e30, 1e30), v(1e30, -1e30)),
        (v(f32::MAX, 0.0), v(0.0, 0.0)),
        (v(f32::from_bits(5), 0.0), v(0.0, f32::from_bits(7))),
        (v(1e-30, 0.0), v(0.0, 1e-30)),
        (v(0.5, 0.0), v(0.0, 0.5)),
        (v(1.0 / 64.0, 0.0), v(0.0, 1.0 / 64.0)),
        (v(0.25, 0.25), v(-0.25, 0.25)),
    ] {
        q.push(GradQuery { uv, dx, dy });
    }
    for uv in [
        v(f32::NAN, 0.5),
        v(0.5, f32::INFINITY),
        v(1e7, -1e7),
        v(-1e-9, 1e-9),
    ] {
        q.push(GradQuery {
            uv,
            dx: v(0.01, 0.0),
            dy: v(0.0, 0.003),
        });
    }
    q
}

/// Explicit levels: random in [-2, levels + 2], every whole level and half level (the nearest
/// mip filter's ties), and the extremes.
fn levels(n: usize, count: usize, seed: u64) -> Vec<LevelQuery> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let uv = |rng: &mut fastrand::Rng| Vec2::new(rng.f32() * 2.0 - 0.5, rng.f32() * 2.0 - 0.5);
    let mut q: Vec<LevelQuery> = (0..n)
        .map(|_| LevelQuery {
            uv: uv(&mut rng),
            lod: rng.f32() * (count as f32 + 4.0) - 2.0,
        })
        .collect();
    for k in 0..=2 * count + 2 {
        q.push(LevelQuery {
            uv: uv(&mut rng),
            lod: k as f32 * 0.5 - 0.5,
        });
    }
    for lod in [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        -0.0,
        1e30,
        -1e30,
        f32::from_bits(1),
        1.0 - f32::EPSILON,
    ] {
        q.push(LevelQuery {
            uv: uv(&mut rng),
            lod,
        });
    }
    q.push(LevelQuery {
        uv: Vec2::new(f32::NAN, 0.0),
        lod: 1.0,
    });
    q
}

/// Ray cones: spreads 1e-4 to 0.1 rad at distances 0.01 to 100, and the extremes.
fn cones(n: usize, seed: u64) -> Vec<ConeQuery> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut q: Vec<ConeQuery> = (0..n)
        .map(|_| ConeQuery {
            uv: Vec2::new(rng.f32() * 2.0 - 0.5, rng.f32() * 2.0 - 0.5),
            spread: 10f32.powf(rng.f32() * 3.0 - 4.0),
            distance: 10f32.powf(rng.f32() * 4.0 - 2.0),
        })
        .collect();
    for (spread, distance) in [
        (0.0, 1.0),
        (-0.01, 2.0),
        (f32::NAN, 1.0),
        (0.01, f32::INFINITY),
        (0.0, f32::INFINITY),
        (1e30, 1e30),
    ] {
        q.push(ConeQuery {
            uv: Vec2::new(0.4, 0.7),
            spread,
            distance,
        });
    }
    q
}

fn sampler(filter: Filter, wrap: Wrap) -> Sampler {
    Sampler::new(filter, wrap).with_border(Vec4::new(0.25, 0.5, 0.75, 1.0))
}

fn sample<B: LookupMip2d>(b: &B, c: &MipChain2d, s: &MipSampler, q: MipQueries) -> Vec<f32> {
    let t = b.upload_mip_2d(c).unwrap();
    let ch = c.levels()[0].format().channels();
    let mut out = vec![0.0f32; q.len() * ch];
    b.sample_2d_mip_into(&t, s, q, &mut out).unwrap();
    out
}

/// GPU = CPU bit for bit: integer lods, taps and levels; the same f32 operations in the same
/// order (lavapipe neither fuses nor splits them). Every filter x mip filter x wrap x format,
/// each query form, isotropic and anisotropic (4 and 16 taps). (With a texture matrix, see
/// `texture_matrix_within_the_fma_bound`.)
#[test]
fn gpu_equals_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let mut cases = 0;
    let mut queries = 0;
    let mut combo = 0;
    for format in Format::ALL {
        for filter in Filter::HARDWARE {
            for mip in Filter::HARDWARE {
                for wrap in Wrap::ALL {
                    // Each combination on one of the chains, in turn: all of them meet every size.
                    let size = SIZES[combo % SIZES.len()];
                    combo += 1;
                    let c = chain(format, size, 10 + combo as u64);
                    let n = c.levels().len();
                    let (lv, gr, co) = (levels(300, n, 1), gradients(300, 2), cones(200, 3));
                    let base = MipSampler::new(sampler(filter, wrap)).with_mip_filter(mip);
                    let forms: [(MipSampler, MipQueries); 5] = [
                        (base, MipQueries::Level(&lv)),
                        (base.with_lod_bias(0.75), MipQueries::Grad(&gr)),
                        (base.with_max_aniso(4), MipQueries::Grad(&gr)),
                        (
                            base.with_max_aniso(16).with_lod_range(0.5, 3.25),
                            MipQueries::Grad(&gr),
                        ),
                        (
                            base.with_max_aniso(4).with_cone_scale(0.5),
                            MipQueries::Cone(&co),
                        ),
                    ];
                    for (s, q) in forms {
                        let a = sample(&cpu, &c, &s, q);
                        let b = sample(gpu, &c, &s, q);
                        let same = a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits());
                        if !same {
                            let (d, at) = max_abs_diff(&a, &b);
                            panic!(
                                "{size:?} {format:?} {filter:?}/{mip:?} {wrap:?} {:?} aniso {}: GPU != CPU, max |diff| {d:e} at float {at}",
                                q.form(),
                                s.max_aniso
                            );
                        }
                        cases += 1;
                        queries += q.len();
                    }
                }
            }
        }
    }
    println!("GPU = CPU bit for bit: {cases} cases, {queries} queries, max |diff| 0");
}

/// With a texture matrix the coordinate may round differently (Vulkan lets a device split the
/// matrix's fma; lavapipe does: tests/all/common_math.rs bounds the difference by EPSILON times the
/// terms, du). The derivatives go through the matrix with plain products and sums, so the lod,
/// the taps and their axis are the same bits; each tap's coordinate moves by du at most (its
/// offset along the axis is the same), which moves a linear lookup by at most du times the
/// level's size on each axis (neighbours differ by <= 1), and both sides round their blends:
/// 2 TRILINEAR_BOUND.
#[test]
fn texture_matrix_within_the_fma_bound() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let (w, h) = (61u32, 37u32);
    let c = chain(Format::Rgba32Float, (w, h), 8);
    let m =
        glam::Mat3::from_scale_angle_translation(Vec2::new(1.7, 0.6), 0.7, Vec2::new(-0.3, 0.25));
    let terms = m.x_axis.abs().max(m.y_axis.abs()) * 4.0 + m.z_axis.abs();
    let du = (f32::EPSILON * terms.x.max(terms.y)) as f64;
    let tol = du * (w + h) as f64 + 2.0 * TRILINEAR_BOUND;
    let gr: Vec<GradQuery> = gradients(2000, 6)
        .into_iter()
        .filter(|g| g.uv.abs().max_element() <= 2.0)
        .collect();
    let lv = levels(2000, c.levels().len(), 7);
    for wrap in Wrap::ALL {
        for (aniso, q) in [
            (1, MipQueries::Level(&lv)),
            (1, MipQueries::Grad(&gr)),
            (8, MipQueries::Grad(&gr)),
        ] {
            let s =
                MipSampler::new(sampler(Filter::Linear, wrap).with_matrix(m)).with_max_aniso(aniso);
            let (d, _) = max_abs_diff(&sample(&cpu, &c, &s, q), &sample(gpu, &c, &s, q));
            println!(
                "matrix {wrap:?} {:?} aniso {aniso}: max |gpu - cpu| {d:.3e} (tolerance {tol:.3e})",
                q.form()
            );
            assert!(
                (d as f64) <= tol,
                "{wrap:?} {:?} aniso {aniso}: {d:e} > {tol:e}",
                q.form()
            );
        }
    }
}

/// The f32 blend of one level for values in [0, 1] (tests/all/sample2d_reference.rs): two weights
/// off by 2^-25, 12 roundings of 2^-24.
const LINEAR_BOUND: f64 = 2.0 / (1u64 << 25) as f64 + 12.0 / (1u64 << 24) as f64;
/// Trilinear: the two levels' errors mix with weights (1 - t, t), plus the lerp's 3 roundings
/// (b - a, * t, + a). The blend weight t = fract(lod) is exact (a multiple of 1/256).
const TRILINEAR_BOUND: f64 = LINEAR_BOUND + 3.0 / (1u64 << 24) as f64;

/// The CPU against the f64 reference evaluated at the CPU's own footprint (lod in 1/256, taps,
/// axis): what is left is f32 rounding only. Per query, the bound: TRILINEAR_BOUND per tap; for
/// N taps the sum's N - 1 roundings (relative to partial sums <= k) and the scaling by 1/N (two
/// roundings), (N / 2 + 2) 2^-24; and the tap positions, rounded twice in f32 (|axis s| and the
/// sum, 2^-24 each, plus 1/N's rounding, 2^-24 |axis| / 2), which move a linear lookup by at most
/// the position error in texels of the finer level times 1 (neighbours differ by <= 1).
#[test]
fn cpu_matches_the_reference_at_its_own_footprint() {
    let cpu = Cpu::new();
    let mut worst = [(0.0f64, 0.0f64); 2]; // (error, its bound): one tap, several
    let (mut count, mut far) = (0, 0);
    for (k, &size) in SIZES.iter().enumerate() {
        for format in [Format::Rgba32Float, Format::R32Float, Format::Rgba8Unorm] {
            let c = chain(format, size, 20 + k as u64);
            let gr = gradients(2000, 5 + k as u64);
            for wrap in Wrap::ALL {
                for aniso in [1, 16] {
                    let s = MipSampler::new(sampler(Filter::Linear, wrap))
                        .with_max_aniso(aniso)
                        .with_lod_bias(0.25);
                    let got = sample(&cpu, &c, &s, MipQueries::Grad(&gr));
                    let ch = format.channels();
                    for (i, g) in gr.iter().enumerate() {
                        let uv = Vec2::new(g.uv.x, g.uv.y);
                        if !uv.is_finite() {
                            continue;
                        }
                        let fp =
                            footprint(g.dx, g.dy, [size.0 as i32, size.1 as i32], aniso as i32);
                        let ref_fp = Footprint2d {
                            lod: fp.lod as f64 / 256.0,
                            taps: fp.taps as u32,
                            axis: fp.axis.as_dvec2(),
                        };
                        let e = reference::sample_2d_mip_at(&c, &s, uv.as_dvec2(), ref_fp);
                        let n = fp.taps as f64;
                        let lod = (fp.lod + 64).clamp(0, (c.levels().len() as i32 - 1) * 256);
                        let finer = &c.levels()[(lod >> 8) as usize];
                        let reach = uv.as_dvec2().abs() + fp.axis.as_dvec2().abs() * 0.5;
                        let pos = (reach * 2f64.powi(-24)
                            + fp.axis.as_dvec2().abs() * 2f64.powi(-25))
                            * DVec2::new(finer.width() as f64, finer.height() as f64);
                        let spread = if fp.taps > 1 { pos.x + pos.y } else { 0.0 };
                        if spread > 1e-4 {
                            // Taps spread over so many texels that an f32 ulp of their position
                            // is a visible step: no rounding-floor bound to hold (GPU = CPU
                            // still holds for them, and they are counted).
                            far += 1;
                            continue;
                        }
                        let bound = TRILINEAR_BOUND + (n / 2.0 + 2.0) * 2f64.powi(-24) + spread;
                        for (j, ev) in e.to_array().iter().take(ch).enumerate() {
                            let err = (got[i * ch + j] as f64 - ev).abs();
                            assert!(
                                err <= bound,
                                "{size:?} {format:?} {wrap:?} aniso {aniso}: query {g:?} error {err:e} > bound {bound:e}"
                            );
                            let w = &mut worst[(fp.taps > 1) as usize];
                            if err > w.0 {
                                *w = (err, bound);
                            }
                        }
                        count += 1;
                    }
                }
            }
        }
    }
    println!(
        "CPU vs f64 at the CPU's footprint: {count} queries; one tap: max error {:.3e} (its bound {:.3e}); several taps: max error {:.3e} (its bound {:.3e}); {far} queries with taps spread too far for a rounding bound",
        worst[0].0, worst[0].1, worst[1].0, worst[1].1
    );
}

/// The integer footprint against the f64 one (`reference::footprint_2d`): the lod at most
/// 1.06/256 below (log2_length twice: Pmax, and log2 N), never above by more than log2 N's own
/// truncation; the tap count equal except where Pmax / Pmin lies within 0.5% of a whole number
/// (the integer ratio is off by up to 1/256 in log2).
#[test]
fn integer_footprint_follows_the_f64_one() {
    let gr = gradients(100_000, 9);
    let (mut worst_lod, mut near_ties, mut count) = (0.0f64, 0, 0);
    for size in [[1024, 1024], [1000, 3], [1, 1]] {
        for aniso in [1, 2, 8, 16] {
            for g in &gr {
                let fp = footprint(g.dx, g.dy, size, aniso);
                let e = reference::footprint_2d(
                    g.dx.as_dvec2(),
                    g.dy.as_dvec2(),
                    [size[0] as u32, size[1] as u32],
                    aniso as u32,
                );
                if !e.lod.is_finite() || fp.lod == LOD_NEG_INF || fp.lod == LOD_POS_INF {
                    // Zero and infinite footprints: the sentinels, and -inf/+inf in f64 (or a
                    // subnormal product flushed to zero in f32, ~-130 levels in f64).
                    assert!(fp.lod == LOD_NEG_INF || fp.lod == LOD_POS_INF || fp.lod == 0);
                    assert!(e.lod.is_infinite() || e.lod < -100.0 || e.lod > 100.0 || e.lod == 0.0);
                    continue;
                }
                let n = Vec2::new(size[0] as f32, size[1] as f32);
                let (px, py) = ((g.dx * n).length() as f64, (g.dy * n).length() as f64);
                let ratio = px.max(py) / px.min(py);
                if fp.taps as u32 != e.taps {
                    assert!(
                        (ratio - ratio.round()).abs() < 0.005 * ratio,
                        "{size:?} aniso {aniso} {g:?}: {} taps, f64 {} (ratio {ratio})",
                        fp.taps,
                        e.taps
                    );
                    near_ties += 1;
                    continue;
                }
                let d = e.lod - fp.lod as f64 / 256.0;
                assert!(
                    (-1.06 / 256.0..=2.12 / 256.0).contains(&d),
                    "{size:?} aniso {aniso} {g:?}: lod {} vs f64 {}",
                    fp.lod as f64 / 256.0,
                    e.lod
                );
                worst_lod = worst_lod.max(d.abs());
                if ratio > 1.01 {
                    // (Nearly equal lengths can compare either way.)
                    assert_eq!(fp.axis.as_dvec2(), e.axis, "the longer derivative");
                }
                count += 1;
            }
        }
    }
    println!(
        "integer footprint vs f64: {count} footprints, lod within {:.5} levels ({:.2}/256), {near_ties} tap counts differ at ratios within 0.5% of a whole number",
        worst_lod,
        worst_lod * 256.0
    );
}

/// With the exact lod of the reference, trilinear and isotropic: the CPU differs by the blend's
/// rounding plus the lod's error (<= 2.12/256 of a level: 1.06/256 from log2_length, the
/// rest from the bias's 1/256 rounding, 0 here) times the difference between the two levels the
/// lod falls between (trilinear is continuous in the lod, so this holds across whole levels).
#[test]
fn cpu_matches_the_exact_reference_trilinear() {
    let cpu = Cpu::new();
    let (mut worst, mut count) = ((0.0f64, 0.0f64), 0);
    for (k, &size) in SIZES.iter().enumerate() {
        let c = chain(Format::Rgba32Float, size, 30 + k as u64);
        let gr = gradients(3000, 40 + k as u64);
        let lv = levels(3000, c.levels().len(), 50 + k as u64);
        for wrap in Wrap::ALL {
            let s = MipSampler::new(sampler(Filter::Linear, wrap));
            for q in [MipQueries::Grad(&gr), MipQueries::Level(&lv)] {
                let got = sample(&cpu, &c, &s, q);
                for i in 0..q.len() {
                    let mq = match q {
                        MipQueries::Grad(g) => MipQuery::Grad(g[i]),
                        MipQueries::Level(l) => MipQuery::Level(l[i]),
                        MipQueries::Cone(c) => MipQuery::Cone(c[i]),
                    };
                    let e = reference::sample_2d_mip(&c, &s, mq);
                    // The level differences around the query, from the reference's levels.
                    let uv = match mq {
                        MipQuery::Grad(g) => g.uv,
                        MipQuery::Level(l) => l.uv,
                        MipQuery::Cone(c) => c.uv,
                    };
                    let lvl = |k: usize| {
                        if uv.is_finite() {
                            reference::sample_2d_uv(&c.levels()[k], &s.sampler, uv.as_dvec2())
                        } else {
                            s.sampler.border.as_dvec4()
                        }
                    };
                    let steps: Vec<f64> = (1..c.levels().len())
                        .map(|k| (lvl(k) - lvl(k - 1)).abs().max_element())
                        .collect();
                    let step = steps.iter().copied().fold(0.0, f64::max);
                    let bound = TRILINEAR_BOUND + 2.12 / 256.0 * step;
                    let err = (0..4)
                        .map(|j| (got[i * 4 + j] as f64 - e[j]).abs())
                        .fold(0.0, f64::max);
                    assert!(
                        err <= bound,
                        "{size:?} {wrap:?}: {mq:?} error {err:e} > {bound:e}"
                    );
                    if err > worst.0 {
                        worst = (err, bound);
                    }
                    count += 1;
                }
            }
        }
    }
    println!(
        "CPU vs exact f64 (trilinear, isotropic): {count} queries, max error {:.3e} (its bound {:.3e})",
        worst.0, worst.1
    );
}

/// A whole lod reads one level, exactly as the 2D lookup of that level: every wrap, both
/// filters, both mip filters, on both backends.
#[test]
fn whole_lods_read_one_level_exactly() {
    let cpu = Cpu::new();
    let c = chain(Format::Rgba32Float, (37, 19), 3);
    let q = random_queries(500, -0.5, 1.5, 4);
    for filter in Filter::HARDWARE {
        for mip in Filter::HARDWARE {
            for wrap in Wrap::ALL {
                let s = sampler(filter, wrap);
                let ms = MipSampler::new(s).with_mip_filter(mip);
                for (k, level) in c.levels().iter().enumerate() {
                    let lq: Vec<LevelQuery> = q
                        .iter()
                        .map(|&uv| LevelQuery { uv, lod: k as f32 })
                        .collect();
                    let want = cpu.sample_2d(level, &s, &q).unwrap();
                    let got = sample(&cpu, &c, &ms, MipQueries::Level(&lq));
                    assert_eq!(flat(&want), got, "{filter:?}/{mip:?} {wrap:?} level {k}");
                    if let Some(gpu) = gpu() {
                        let g = sample(gpu, &c, &ms, MipQueries::Level(&lq));
                        assert_eq!(got, g, "GPU {filter:?}/{mip:?} {wrap:?} level {k}");
                    }
                }
            }
        }
    }
}

/// Known answers: the rules of MipSampler's docs on a 4x4 chain of r32float.
#[test]
fn known_answers() {
    let cpu = Cpu::new();
    let base =
        texsample::Texture2d::from_r32f(4, 4, &(0..16).map(|i| i as f32).collect::<Vec<_>>())
            .unwrap();
    let c = cpu.mip_chain_2d(&base).unwrap();
    let t = cpu.upload_mip_2d(&c).unwrap();
    let s = MipSampler::new(Sampler::new(Filter::Nearest, Wrap::Clamp));
    let at = |s: &MipSampler, lod: f32| {
        let q = [LevelQuery {
            uv: Vec2::splat(0.1),
            lod,
        }];
        cpu.sample_2d_mip(&t, s, MipQueries::Level(&q)).unwrap()[0].x
    };
    // Level 0 texel (0, 0) = 0; level 1 texel (0, 0) = mean of 0, 1, 4, 5 = 2.5; level 2 = 7.5.
    assert_eq!(at(&s, 0.0), 0.0);
    assert_eq!(at(&s, 1.0), 2.5);
    assert_eq!(at(&s, 2.0), 7.5);
    assert_eq!(at(&s, 9.0), 7.5, "beyond the chain: the last level");
    assert_eq!(at(&s, -3.0), 0.0, "magnification: the base");
    assert_eq!(at(&s, 0.5), 1.25, "trilinear halfway");
    assert_eq!(at(&s, f32::NAN), 0.0, "NaN lod reads as 0");
    let near = s.with_mip_filter(Filter::Nearest);
    assert_eq!(at(&near, 0.5), 0.0, "ties go to the finer level");
    assert_eq!(at(&near, 0.5 + 1.0 / 256.0), 2.5);
    assert_eq!(at(&s.with_lod_bias(1.0), 0.0), 2.5);
    assert_eq!(at(&s.with_lod_range(0.0, 1.0), 2.0), 2.5);
    // Derivatives: one texel per pixel at level 0 is lod 0; 2 texels lod 1; 8 texels the last.
    let g = |d: f32, s: &MipSampler| {
        let q = [GradQuery {
            uv: Vec2::splat(0.1),
            dx: Vec2::new(d, 0.0),
            dy: Vec2::new(0.0, d),
        }];
        cpu.sample_2d_mip(&t, s, MipQueries::Grad(&q)).unwrap()[0].x
    };
    assert_eq!(g(0.25, &s), 0.0);
    assert_eq!(g(0.5, &s), 2.5);
    assert_eq!(g(2.0, &s), 7.5);
    assert_eq!(g(-0.5, &s), 2.5, "signs do not matter");
    // A cone of width 0.5 (spread 0.05 at distance 10): level 1.
    let q = [ConeQuery {
        uv: Vec2::splat(0.1),
        spread: 0.05,
        distance: 10.0,
    }];
    let v = cpu.sample_2d_mip(&t, &s, MipQueries::Cone(&q)).unwrap()[0].x;
    assert!((v - 2.5).abs() < 0.02, "cone width 0.5 -> lod ~1: {v}");
    // Errors name what to change.
    let e = cpu
        .sample_2d_mip(&t, &s.with_max_aniso(0), MipQueries::Level(&[]))
        .unwrap_err();
    assert!(e.to_string().contains("max_aniso"), "{e}");
    let e = cpu
        .sample_2d_mip(&t, &s.with_lod_range(2.0, 1.0), MipQueries::Level(&[]))
        .unwrap_err();
    assert!(e.to_string().contains("min_lod"), "{e}");
}

/// The `record_*` form on the caller's buffers: the same bits as the one-shot call, for each
/// query form; a short buffer is a typed error.
#[test]
fn recorded_lookups_equal_the_one_shot_ones() {
    let Some(gpu) = gpu() else { return };
    use wgpu::util::DeviceExt;
    let c = chain(Format::Rgba32Float, (37, 19), 12);
    let tex = gpu.upload_mip_2d(&c).unwrap();
    let (lv, gr, co) = (
        levels(1000, c.levels().len(), 13),
        gradients(1000, 14),
        cones(1000, 15),
    );
    let s = MipSampler::new(sampler(Filter::Linear, Wrap::Mirror)).with_max_aniso(8);
    let dev = gpu.device();
    use wgpu::BufferUsages as U;
    for (q, bytes) in [
        (
            MipQueries::Level(&lv),
            bytemuck::cast_slice::<_, u8>(&lv).to_vec(),
        ),
        (
            MipQueries::Grad(&gr),
            bytemuck::cast_slice::<_, u8>(&gr).to_vec(),
        ),
        (
            MipQueries::Cone(&co),
            bytemuck::cast_slice::<_, u8>(&co).to_vec(),
        ),
    ] {
        let n = q.len() as u64;
        let qb = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: &bytes,
            usage: U::STORAGE,
        });
        let mk = |size, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let r = mk(16 * n, U::STORAGE | U::COPY_SRC);
        let m = mk(16 * n, U::MAP_READ | U::COPY_DST);
        let mut enc = dev.create_command_encoder(&Default::default());
        gpu.record_sample_2d_mip(&mut enc, &tex, &s, q.form(), &qb, &r, n)
            .unwrap();
        enc.copy_buffer_to_buffer(&r, 0, &m, 0, None);
        gpu.queue().submit([enc.finish()]);
        let got: Vec<u32> = gpu.read_buffer(&m).unwrap();
        let want: Vec<u32> = sample(gpu, &c, &s, q).iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, want, "{:?}", q.form());
        let small = mk(64, U::STORAGE);
        let mut enc = dev.create_command_encoder(&Default::default());
        let e = gpu.record_sample_2d_mip(&mut enc, &tex, &s, q.form(), &qb, &small, n);
        assert!(
            matches!(
                e,
                Err(texsample::Error::BufferTooSmall {
                    buffer: "result",
                    ..
                })
            ),
            "{e:?}"
        );
    }
}
