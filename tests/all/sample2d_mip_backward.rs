//! The mip-mapped 2D backward pass (`kernels/sample2d_mip_backward.wgsl`,
//! `src/cpu/sample2d_mip_backward.rs`): GPU = CPU bit for bit on the texel gradient of every
//! level, the same bits at any thread count and query order, against the explicit f64 scatter
//! (`reference::backward_2d_mip`, at the f32 path's own plan: the lod is a staircase of the
//! footprint), the coordinate gradient against the f64 derivative and f64 central differences,
//! the dot-product test, and the extremes.

use crate::common;

use common::{gpu, random_texture, scatter_tolerance};
use glam::{DVec2, Mat3, Vec2, Vec4};
use texsample::kernels::sample2d_mip_backward::Sample2dMipBackward;
use texsample::prelude::*;
use texsample::reference::{self, Footprint2d, MipPlanRef};
use texsample::{ConeQuery, Cpu, Filter, Format, Grad2d, GradQuery, LevelQuery, MipChain2d};
use texsample::{MipQueries, MipSampler, Sampler, Wrap, Wrt};

fn chain(format: Format, (w, h): (u32, u32), seed: u64) -> MipChain2d {
    Cpu::new()
        .mip_chain_2d(&random_texture(format, w, h, seed))
        .unwrap()
}

/// Every form's queries over [-0.5, 1.5]^2: levels from -1 to beyond the chain (NaN, inf among
/// them), derivatives from a hundredth of a texel to the whole texture, stretched (anisotropic)
/// and rotated, zero and NaN; cones alike; NaN and 1e7 coordinates.
struct Queries {
    level: Vec<LevelQuery>,
    grad: Vec<GradQuery>,
    cone: Vec<ConeQuery>,
}

fn queries(n: usize, seed: u64) -> Queries {
    let mut rng = fastrand::Rng::with_seed(seed);
    let uv = |rng: &mut fastrand::Rng| Vec2::new(rng.f32(), rng.f32()) * 2.0 - 0.5;
    let mut q = Queries {
        level: Vec::new(),
        grad: Vec::new(),
        cone: Vec::new(),
    };
    for i in 0..n {
        let p = uv(&mut rng);
        let lod = match i % 50 {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => -3.0,
            3 => 2.0,
            _ => rng.f32() * 7.0 - 1.0,
        };
        q.level.push(LevelQuery { uv: p, lod });
        let size = 2f32.powf(rng.f32() * 10.0 - 12.0);
        let angle = rng.f32() * std::f32::consts::TAU;
        let stretch = [1.0, 3.0, 9.0, 40.0][i % 4];
        let (s, c) = angle.sin_cos();
        let (mut dx, mut dy) = (Vec2::new(c, s) * size * stretch, Vec2::new(-s, c) * size);
        if i % 97 == 0 {
            (dx, dy) = (Vec2::ZERO, Vec2::ZERO);
        }
        if i % 89 == 0 {
            dx.x = f32::NAN;
        }
        q.grad.push(GradQuery { uv: p, dx, dy });
        q.cone.push(ConeQuery {
            uv: p,
            spread: size,
            distance: rng.f32() * 3.0,
        });
    }
    // NaN and infinite coordinates (the border), and 1e7, where an f32 coordinate's ulp is a
    // whole period: the anisotropic probes' offsets round away (as in the forward), so the f64
    // comparisons below take them out (`far`).
    for s in [f32::NAN, 1e7, -1e-9, f32::INFINITY] {
        let p = Vec2::new(s, 0.4);
        q.level.push(LevelQuery { uv: p, lod: 1.0 });
        let (dx, dy) = (Vec2::new(0.05, 0.0), Vec2::new(0.0, 0.01));
        q.grad.push(GradQuery { uv: p, dx, dy });
        q.cone.push(ConeQuery {
            uv: p,
            spread: 0.01,
            distance: 1.0,
        });
    }
    q
}

impl Queries {
    fn forms(&self) -> [MipQueries<'_>; 3] {
        [
            MipQueries::Level(&self.level),
            MipQueries::Grad(&self.grad),
            MipQueries::Cone(&self.cone),
        ]
    }
}

fn grads(n: usize, ch: usize, seed: u64) -> Vec<f32> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n * ch).map(|_| rng.f32() * 2.0 - 1.0).collect()
}

fn samplers() -> Vec<MipSampler> {
    let m = Mat3::from_scale_angle_translation(Vec2::new(1.3, -0.8), 0.6, Vec2::new(0.1, -0.2));
    let mut b8 = Sampler::new(Filter::Linear, Wrap::Mirror);
    b8.weight_bits = 8;
    vec![
        MipSampler::new(Sampler::new(Filter::Linear, Wrap::Repeat)),
        MipSampler::new(Sampler::new(Filter::Linear, Wrap::Clamp)).with_max_aniso(8),
        MipSampler::new(
            Sampler::new(Filter::Linear, Wrap::Border).with_border(Vec4::new(0.3, -0.5, 2.0, 1.0)),
        )
        .with_max_aniso(16)
        .with_lod_bias(0.3),
        MipSampler::new(Sampler::new(Filter::Nearest, Wrap::Mirror))
            .with_mip_filter(Filter::Nearest),
        MipSampler::new(Sampler::new(Filter::Linear, Wrap::Repeat))
            .with_mip_filter(Filter::Nearest)
            .with_max_aniso(4),
        MipSampler::new(Sampler::new(Filter::Linear, Wrap::Repeat).with_matrix(m))
            .with_max_aniso(4),
        MipSampler::new(b8).with_lod_range(0.5, 3.0),
    ]
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// GPU = CPU: every level's texel gradient and the border's bit for bit (the host plans the
/// probes for both), coordinate gradients within 2^-20 of each query's largest component (bit
/// for bit on lavapipe); 3 formats x 7 samplers x 3 query forms.
#[test]
fn gpu_equals_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let cpu = Cpu::new();
    let (mut worst, mut cases, mut same, mut total) = (0.0f32, 0, 0usize, 0usize);
    for (fi, format) in [Format::Rgba32Float, Format::R32Float, Format::Rgba8Unorm]
        .into_iter()
        .enumerate()
    {
        let c = chain(format, (37, 19), fi as u64);
        let gc = gpu.upload_mip_2d(&c).unwrap();
        let ch = format.channels();
        for (si, s) in samplers().iter().enumerate() {
            let q = queries(2000, si as u64);
            for form in q.forms() {
                let g = grads(form.len(), ch, 50 + si as u64);
                let w = Wrt::TexelsAndQueries;
                let a = cpu.backward_2d_mip(&c, s, form, &g, w).unwrap();
                let b = gpu.backward_2d_mip(&gc, s, form, &g, w).unwrap();
                let what = format!("{format:?} {s:?} {:?}", form.form());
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
                total += a.queries.len();
                assert!(a.texels.iter().any(|t| *t != 0.0), "vacuous: {what}");
                cases += 1;
            }
        }
    }
    println!(
        "{cases} cases: texel gradients identical; coordinate gradients identical for {same} of \
         {total}, largest difference {worst:e} of the query's largest"
    );
}

/// 1 vs 2 threads, shared atomics, reversed queries, GPU: the same bits (anisotropic trilinear).
#[test]
fn texel_gradient_is_deterministic() {
    let c = chain(Format::Rgba32Float, (64, 64), 9);
    let s = MipSampler::new(Sampler::new(Filter::Linear, Wrap::Repeat)).with_max_aniso(8);
    let q = queries(30_000, 10).grad;
    let g = grads(q.len(), 4, 11);
    let w = Wrt::Texels;
    let base = Cpu::with_threads(1)
        .unwrap()
        .backward_2d_mip(&c, &s, MipQueries::Grad(&q), &g, w)
        .unwrap();
    let qr: Vec<GradQuery> = q.iter().rev().copied().collect();
    let gr: Vec<f32> = g.chunks(4).rev().flatten().copied().collect();
    let (fwd, rev) = (MipQueries::Grad(&q), MipQueries::Grad(&qr));
    let mut runs: Vec<(&str, Grad2d)> = vec![
        (
            "2 threads",
            Cpu::with_threads(2)
                .unwrap()
                .backward_2d_mip(&c, &s, fwd, &g, w)
                .unwrap(),
        ),
        (
            "shared atomics",
            Cpu::new()
                .with_accumulator_bytes(0)
                .backward_2d_mip(&c, &s, fwd, &g, w)
                .unwrap(),
        ),
        (
            "reversed",
            Cpu::new().backward_2d_mip(&c, &s, rev, &gr, w).unwrap(),
        ),
    ];
    if let Some(gpu) = gpu() {
        let t = gpu.upload_mip_2d(&c).unwrap();
        runs.push((
            "gpu reversed",
            gpu.backward_2d_mip(&t, &s, rev, &gr, w).unwrap(),
        ));
    }
    for (name, r) in &runs {
        assert_eq!(bits(&r.texels), bits(&base.texels), "{name}");
        println!("{name}: identical to 1 thread");
    }
}

/// The f32 path's plans, for the f64 reference (lod in levels).
fn plans(c: &MipChain2d, s: &MipSampler, form: MipQueries<'_>) -> Vec<Option<MipPlanRef>> {
    let base = &c.levels()[0];
    let d = Sample2dMipBackward::new(
        base.format(),
        [base.width(), base.height()],
        c.levels().len() as u32,
        s,
        form.form(),
        true,
        1.0,
        1,
    );
    texsample::cpu::sample2d_mip_backward::planned(&d, form)
        .into_iter()
        .map(|p| {
            p.map(|(q, lod, taps, axis)| MipPlanRef {
                q: q.as_dvec2(),
                lod: lod as f64 / 256.0,
                taps: taps as u32,
                axis: axis.as_dvec2(),
            })
        })
        .collect()
}

/// Against the f64 scatter at the f32 path's plan (tolerance: scatter_tolerance's, plus, for
/// anisotropic probes, whose f32 positions q + axis s are within an ulp of (|q| + |axis|) of the
/// exact ones, 2 x 2^-23 (|q| + |axis|) n texels of weight per tap times sum |g|), the
/// coordinate gradient against the f64 derivative (isotropic, or 1e-4 texel from a kink) and
/// f64 central differences in the query (the f64 matrix; step 1e-3 texel of the finest level
/// read, 0.01 texel or more from every kink); tolerance 2^-18 n0 sum|g| max|M| (texels in
/// [0, 1]: each level's slope is at most its size, n0 the base's).
#[test]
fn matches_f64_scatter_derivative_and_central_differences() {
    let cpu = Cpu::new();
    let (mut worst_t, mut worst_q, mut worst_fd) = (0.0f64, 0.0f64, 0.0f64);
    let (mut checked_q, mut checked_fd) = (0usize, 0usize);
    for format in [Format::Rgba32Float, Format::R32Float] {
        let ch = format.channels();
        for size in [(37u32, 19u32), (16, 16), (1, 1)] {
            let c = chain(format, size, 20);
            let n0 = size.0.max(size.1) as f64;
            for (si, s) in samplers().iter().enumerate() {
                let q = queries(1500, 30 + si as u64);
                for form in q.forms() {
                    let g = grads(form.len(), ch, 40 + si as u64);
                    // Coordinates of 1e7: f32 probes collapse there (see `queries`): left out.
                    let pl: Vec<Option<MipPlanRef>> = plans(&c, s, form)
                        .into_iter()
                        .map(|p| p.filter(|p| p.q.abs().max_element() < 10.0))
                        .collect();
                    let far: Vec<bool> = plans(&c, s, form)
                        .iter()
                        .zip(&pl)
                        .map(|(a, b)| a.is_some() && b.is_none())
                        .collect();
                    let g: Vec<f32> = g
                        .chunks(ch)
                        .zip(&far)
                        .flat_map(|(v, &f)| v.iter().map(move |x| if f { 0.0 } else { *x }))
                        .collect();
                    let ours = cpu
                        .backward_2d_mip(&c, s, form, &g, Wrt::TexelsAndQueries)
                        .unwrap();
                    let r = reference::backward_2d_mip(&c, s, &pl, &g);
                    let what = format!("{format:?} {size:?} {s:?} {:?}", form.form());
                    let reach = pl.iter().flatten().fold(0.0f64, |m, p| {
                        m.max(p.q.abs().max_element() + p.axis.abs().max_element())
                    });
                    let pos = 2.0 * 2f64.powi(-23) * reach * n0;
                    for (i, (&o, &e)) in ours.texels.iter().zip(&r.texels).enumerate() {
                        let tol =
                            scatter_tolerance(s.sampler.filter, e, r.texels_abs[i], r.taps_abs[i])
                                + pos * r.taps_abs[i];
                        let d = (o as f64 - e).abs();
                        worst_t = worst_t.max(d / tol.max(1e-300));
                        assert!(d <= tol, "{what} texel channel {i}: {o} vs {e}");
                    }
                    if s.sampler.filter == Filter::Nearest {
                        assert!(ours.queries.iter().all(|d| *d == Vec2::ZERO), "{what}");
                        continue;
                    }
                    let m = s.sampler.matrix.map_or(1.0, |m| {
                        m.to_cols_array().iter().fold(0.0f32, |a, b| a.max(b.abs())) as f64
                    });
                    for (i, p) in pl.iter().enumerate() {
                        let Some(p) = p else {
                            assert!(far[i] || ours.queries[i] == Vec2::ZERO, "{what}: border");
                            continue;
                        };
                        if p.taps > 1 && r.kink_distance[i] < 1e-4 {
                            continue;
                        }
                        let gi = &g[i * ch..i * ch + ch];
                        let gsum: f64 = gi.iter().map(|v| v.abs() as f64).sum();
                        let tol = 2f64.powi(-18) * n0 * gsum * m.max(1.0);
                        let o = ours.queries[i].as_dvec2();
                        let d = (o - r.queries[i]).abs().max_element();
                        worst_q = worst_q.max(d / tol);
                        assert!(d <= tol, "{what} query {i}: {o} vs f64 {}", r.queries[i]);
                        checked_q += 1;
                        let uv = match form {
                            MipQueries::Level(v) => v[i].uv,
                            MipQueries::Grad(v) => v[i].uv,
                            MipQueries::Cone(v) => v[i].uv,
                        };
                        if r.kink_distance[i] < 0.01
                            || s.sampler.weight_bits < 24
                            || uv.abs().max_element() > 10.0
                        {
                            continue;
                        }
                        let neutral = MipSampler {
                            lod_bias: 0.0,
                            min_lod: -1e4,
                            max_lod: 1e4,
                            ..*s
                        };
                        let fp = Footprint2d {
                            lod: p.lod,
                            taps: p.taps,
                            axis: p.axis,
                        };
                        let mm = s.sampler.matrix.map(|m| m.as_dmat3());
                        let f = |u: DVec2| {
                            let at = mm.map_or(u, |m| m.transform_point2(u));
                            let v = reference::sample_2d_mip_at(&c, &neutral, at, fp);
                            (0..ch).map(|k| gi[k] as f64 * v[k]).sum::<f64>()
                        };
                        let h = 1e-3 / n0 / m.max(1.0);
                        let u0 = uv.as_dvec2();
                        let fd = DVec2::new(
                            (f(u0 + DVec2::X * h) - f(u0 - DVec2::X * h)) / (2.0 * h),
                            (f(u0 + DVec2::Y * h) - f(u0 - DVec2::Y * h)) / (2.0 * h),
                        );
                        let d = (o - fd).abs().max_element();
                        worst_fd = worst_fd.max(d / tol);
                        assert!(
                            d <= tol,
                            "{what} query {i} {uv}: {o} vs central differences {fd}"
                        );
                        checked_fd += 1;
                    }
                }
            }
        }
    }
    println!(
        "texels: {worst_t:.3} of tolerance; dq vs f64 ({checked_q} queries): {worst_q:.3}; vs \
         central differences ({checked_fd}): {worst_fd:.3}"
    );
    assert!(checked_fd > 20_000, "{checked_fd}");
}

/// Every level's texels in the gradient's layout, decoded as the lookups read them.
fn chain_values(c: &MipChain2d, ch: usize) -> Vec<f32> {
    c.levels()
        .iter()
        .flat_map(|l| {
            let n = Vec2::new(l.width() as f32, l.height() as f32);
            (0..l.width() * l.height())
                .flat_map(|i| {
                    let p = Vec2::new((i % l.width()) as f32 + 0.5, (i / l.width()) as f32 + 0.5);
                    let s = Sampler::new(Filter::Nearest, Wrap::Clamp);
                    let v = reference::sample_2d(l, &s, p / n);
                    v.as_vec4().to_array()[..ch].to_vec()
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// <g, J x> = <J^T g, x> on both backends: x the chain's levels (each level its own texels) and
/// the border color; tolerance 1e-5 of sum |g value|.
#[test]
fn dot_product_test_both_backends() {
    let cpu = Cpu::new();
    let gpu = gpu();
    for format in [Format::Rgba32Float, Format::R32Float] {
        let ch = format.channels();
        let c = chain(format, (37, 19), 60);
        let xs = chain_values(&c, ch);
        for (si, s) in samplers().iter().enumerate() {
            let q = queries(3000, 70 + si as u64);
            for form in q.forms() {
                let g = grads(form.len(), ch, 80 + si as u64);
                let w = Wrt::Texels;
                let mut runs: Vec<(&str, Vec<Vec4>, Grad2d)> = vec![(
                    "cpu",
                    cpu.sample_2d_mip(&c, s, form).unwrap(),
                    cpu.backward_2d_mip(&c, s, form, &g, w).unwrap(),
                )];
                if let Some(gpu) = gpu {
                    let t = gpu.upload_mip_2d(&c).unwrap();
                    runs.push((
                        "gpu",
                        gpu.sample_2d_mip(&t, s, form).unwrap(),
                        gpu.backward_2d_mip(&t, s, form, &g, w).unwrap(),
                    ));
                }
                for (name, out, b) in runs {
                    let (mut lhs, mut scale) = (0.0f64, 0.0f64);
                    for (i, o) in out.iter().enumerate() {
                        for k in 0..ch {
                            lhs += g[i * ch + k] as f64 * o[k] as f64;
                            scale += (g[i * ch + k] as f64 * o[k] as f64).abs();
                        }
                    }
                    let mut rhs: f64 = b
                        .texels
                        .iter()
                        .zip(&xs)
                        .map(|(&a, &x)| a as f64 * x as f64)
                        .sum();
                    for k in 0..ch {
                        rhs += b.border[k] as f64 * s.sampler.border[k] as f64;
                    }
                    let rel = (lhs - rhs).abs() / scale.max(1e-300);
                    assert!(
                        rel <= 1e-5,
                        "{name} {format:?} {s:?} {:?}: {lhs} vs {rhs}",
                        form.form()
                    );
                }
            }
        }
    }
}

/// A 1x1 chain (one level: every tap on its texel), a lookup halfway between two levels by hand,
/// the level a huge footprint reads (the last), and the errors.
#[test]
fn extremes() {
    let cpu = Cpu::new();
    let one = chain(Format::R32Float, (1, 1), 3);
    let q = queries(500, 1);
    for s in samplers() {
        for form in q.forms() {
            let g = grads(form.len(), 1, 2);
            let r = cpu
                .backward_2d_mip(&one, &s, form, &g, Wrt::TexelsAndQueries)
                .unwrap();
            let total = r.texels[0] as f64 + r.border.x as f64;
            let want: f64 = g.iter().map(|v| *v as f64).sum();
            assert!((total - want).abs() <= 1e-4, "{s:?}: {total} vs {want}");
            if s.sampler.wrap_u != Wrap::Border {
                assert!(r.queries.iter().all(|d| *d == Vec2::ZERO), "{s:?}");
            }
            if let Some(gpu) = gpu() {
                let t = gpu.upload_mip_2d(&one).unwrap();
                let b = gpu
                    .backward_2d_mip(&t, &s, form, &g, Wrt::TexelsAndQueries)
                    .unwrap();
                assert_eq!(bits(&b.texels), bits(&r.texels), "{s:?}");
            }
        }
    }
    // 4x4 base: lod 0.25 at a texel center of level 1 hands 3/4 to level 0's four texels around
    // it and 1/4 to that one texel of level 1.
    let c = chain(Format::R32Float, (4, 4), 4);
    let s = MipSampler::new(Sampler::new(Filter::Linear, Wrap::Clamp));
    let lq = [LevelQuery {
        uv: Vec2::splat(0.25),
        lod: 0.25,
    }];
    let r = cpu
        .backward_2d_mip(&c, &s, MipQueries::Level(&lq), &[1.0], Wrt::Texels)
        .unwrap();
    assert_eq!(r.texels.len(), 16 + 4 + 1);
    assert_eq!(&r.texels[..16].iter().sum::<f32>(), &0.75);
    for k in [0usize, 1, 4, 5] {
        assert_eq!(r.texels[k], 0.1875, "level 0 texel {k}");
    }
    assert_eq!(r.texels[16], 0.25, "level 1 texel (0, 0)");
    assert_eq!(r.texels[17..].iter().sum::<f32>(), 0.0);
    // A footprint of the whole texture and more: the last level only.
    let big = [GradQuery {
        uv: Vec2::splat(0.3),
        dx: Vec2::new(50.0, 0.0),
        dy: Vec2::new(0.0, 50.0),
    }];
    let r = cpu
        .backward_2d_mip(&c, &s, MipQueries::Grad(&big), &[1.0], Wrt::Texels)
        .unwrap();
    assert_eq!(r.texels[20], 1.0);
    assert_eq!(r.texels[..20].iter().sum::<f32>(), 0.0);
    // Errors: the length, a NaN gradient.
    let e = cpu
        .backward_2d_mip(&c, &s, MipQueries::Level(&lq), &[], Wrt::Texels)
        .unwrap_err();
    assert!(matches!(e, texsample::Error::InputLength { .. }), "{e}");
    let e = cpu
        .backward_2d_mip(&c, &s, MipQueries::Level(&lq), &[f32::NAN], Wrt::Texels)
        .unwrap_err();
    assert!(matches!(e, texsample::Error::BadGradient(_)), "{e}");
}

/// The chain's adjoint (`Cpu::mip_chain_2d_backward`): <G, chain(x)> = <chain^T G, x> for random
/// f32 bases x and level gradients G (odd, thin and square sizes; tolerance 1e-6 of sum |G
/// chain(x)|: the chain is f32, the adjoint f64), and the sum of a level's gradient is kept
/// (the box weights of a destination texel sum to 1).
#[test]
fn chain_adjoint_is_the_transpose() {
    let cpu = Cpu::new();
    for (w, h) in [(37u32, 19u32), (1000, 3), (16, 16), (1, 1), (5, 1)] {
        for format in [Format::R32Float, Format::Rgba32Float] {
            let ch = format.channels();
            let base = random_texture(format, w, h, 5);
            let c = cpu.mip_chain_2d(&base).unwrap();
            let values = chain_values(&c, ch);
            let g = grads(values.len() / ch, ch, 6);
            let back = cpu.mip_chain_2d_backward(w, h, ch, &g).unwrap();
            assert_eq!(back.len(), values.len().min((w * h) as usize * ch));
            let lhs: f64 = g
                .iter()
                .zip(&values)
                .map(|(a, b)| *a as f64 * *b as f64)
                .sum();
            let scale: f64 = g
                .iter()
                .zip(&values)
                .map(|(a, b)| (*a as f64 * *b as f64).abs())
                .sum();
            let rhs: f64 = back
                .iter()
                .zip(&values[..back.len()])
                .map(|(a, b)| *a as f64 * *b as f64)
                .sum();
            let rel = (lhs - rhs).abs() / scale;
            println!("{w}x{h} {format:?}: |<G, chain x> - <chain^T G, x>| = {rel:.1e} of sum");
            assert!(rel <= 1e-6, "{w}x{h} {format:?}: {lhs} vs {rhs}");
            let total: f64 = g.iter().map(|v| *v as f64).sum();
            let kept: f64 = back.iter().map(|v| *v as f64).sum();
            // f32 box weights (each within 2^-24 of exact), |G| <= 1: 1e-6 a value at most.
            assert!(
                (total - kept).abs() <= 1e-6 * g.len() as f64,
                "{total} vs {kept}"
            );
        }
    }
    let e = cpu.mip_chain_2d_backward(4, 4, 1, &[0.0; 16]).unwrap_err();
    assert!(matches!(e, texsample::Error::InputLength { .. }), "{e}");
}
