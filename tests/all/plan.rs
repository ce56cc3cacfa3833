//! The planner (`src/plan/`): closed-form bounds against measured errors, choices across
//! budgets validated on held-out queries and re-measured through the applied plan against the
//! f64 reference, the held-out step, unreachable budgets, JSON, the run-time [0, 1] check, the
//! calibration cache, and what an applied plan compiles.

use crate::common;

use glam::{Mat3, Vec2, Vec4};
use texsample::prelude::*;
use texsample::{
    AnyBackend, BackendKind, Cpu, Error, Filter, Format, Gpu, GpuOptions, Metric, Plan, PlanTable,
    Planner, Sampler, Texture2d, Wrap,
};

/// White noise in [0, 1]: neighbours differ by up to 1, so nothing but full precision and
/// resolution comes close at tight budgets.
fn noisy(w: u32, h: u32) -> Texture2d {
    common::random_texture(Format::Rgba32Float, w, h, 7)
}

/// The error of `out` against the f64 bilinear lookup of the full-precision texture, both
/// metrics: computed here, not by the planner.
fn error_vs_reference(tex: &Texture2d, s: &Sampler, q: &[Vec2], out: &[Vec4]) -> (f64, f64) {
    let truth = Sampler {
        filter: Filter::Linear,
        weight_bits: 24,
        ..*s
    };
    let ch = tex.format().channels();
    let (mut max, mut sum) = (0.0f64, 0.0f64);
    for (q, o) in q.iter().zip(out) {
        let r = texsample::reference::sample_2d(tex, &truth, *q);
        for c in 0..ch {
            let d = (o[c] as f64 - r[c]).abs();
            max = max.max(d);
            sum += d * d;
        }
    }
    (max, (sum / (q.len() * ch) as f64).sqrt())
}

fn table(tex: &Texture2d, s: Sampler, q: &[Vec2], held: &[Vec2], gpu: Option<&Gpu>) -> PlanTable {
    let cpu = Cpu::new();
    let mut p = Planner::new(tex, s)
        .with_cpu(&cpu)
        .with_holdout(held)
        .with_calibration_ms(2);
    if let Some(g) = gpu {
        p = p.with_gpu(g);
    }
    p.measure(q).unwrap()
}

/// Every bound is an upper bound of the largest error measured on the sample and the held-out
/// set, for every format, filter, weight bits, wrap and backend (the bounds are closed forms
/// from the texture's values; the errors are measured against the f64 reference).
#[test]
fn bounds_hold() {
    let gpu = common::gpu();
    let q = common::random_queries(3000, -1.5, 2.5, 1);
    let held = common::structured_queries(17, 13, -0.2, 1.2, 3);
    let mut checked = 0;
    let mut tightest = f64::MAX;
    for (name, tex) in [("noisy", noisy(17, 13)), ("smooth", common::smooth(17, 13))] {
        for wrap in Wrap::ALL {
            let s = Sampler::new(Filter::Linear, wrap).with_border(Vec4::new(0.2, 0.4, 0.6, 0.8));
            let plan = table(&tex, s, &q, &held, gpu)
                .choose(1e9, Metric::Max)
                .unwrap();
            for c in &plan.candidates {
                let Some(b) = c.bound else {
                    assert!(
                        c.variant.level > 0,
                        "{name} {wrap:?}: no bound for {}",
                        c.variant
                    );
                    continue;
                };
                let e = c.measured_error.max(c.holdout_error);
                assert!(
                    e <= b,
                    "{name} {wrap:?} {}: error {e:e} > bound {b:e}",
                    c.variant
                );
                tightest = tightest.min(b / e.max(1e-30));
                checked += 1;
            }
        }
    }
    eprintln!("{checked} bounds hold; the tightest is {tightest:.2}x the error it bounds");
    assert!(checked >= 2 * 4 * 9);
}

/// Budgets 1e-1 .. 1e-5 on a noisy and a smooth texture: the choice's held-out error is within
/// budget, the plan applied (stored and sampled again, on its backend) gives that error again
/// against the f64 reference on the held-out queries, and looser budgets choose variants at
/// least as fast (one measurement, four choices).
#[test]
fn budgets_choose_within_and_faster_when_looser() {
    let gpu = common::gpu();
    let cpu_backend = AnyBackend::Cpu(Cpu::new());
    let gpu_backend = gpu.map(|_| AnyBackend::Gpu(Gpu::new().unwrap()));
    let q = common::random_queries(12000, 0.0, 1.0, 2);
    let held = common::random_queries(6000, 0.0, 1.0, 3);
    for (name, tex) in [("noisy", noisy(64, 64)), ("smooth", common::smooth(64, 64))] {
        let s = Sampler::new(Filter::Linear, Wrap::Repeat);
        let t = table(&tex, s, &q, &held, gpu);
        for metric in [Metric::Max, Metric::Rms] {
            let mut last_speed = f64::MAX;
            let mut chosen = Vec::new();
            for budget in [1e-5, 1e-3, 1e-2, 1e-1] {
                let plan = t.choose(budget, metric).unwrap();
                let c = plan.chosen();
                assert!(c.holdout_error <= budget && c.measured_error <= budget);
                let backend = match (plan.choice.backend, &gpu_backend) {
                    (BackendKind::Gpu, Some(g)) => g,
                    _ => &cpu_backend,
                };
                let out = plan.prepare(backend, &tex).unwrap().sample(&held).unwrap();
                let (max, rms) = error_vs_reference(&tex, &s, &held, &out);
                let again = if metric == Metric::Max { max } else { rms };
                // The same variant on the same queries: the same error (the GPU's own bits
                // may differ from lavapipe's by rounding on other devices; 1e-6 covers it).
                assert!(
                    (again - c.holdout_error).abs() <= 1e-6 + 1e-3 * again,
                    "{name} {metric:?} {budget:e}: applied plan's error {again:e}, table {:e}",
                    c.holdout_error
                );
                assert!(again <= budget + 1e-6);
                // Looser budgets are visited in increasing order: never slower, to within the
                // tie tolerance the plan measured (the looser choice is within it of the
                // looser fastest, at least as fast as anything the tighter budget keeps).
                if last_speed != f64::MAX {
                    assert!(
                        c.mq_per_s * (1.0 + plan.speed_tolerance) >= last_speed,
                        "{name}: a looser budget chose slower: {} < {last_speed}",
                        c.mq_per_s
                    );
                }
                last_speed = c.mq_per_s;
                eprintln!(
                    "{name} {} {budget:e}: {} held-out {:.2e} (re-measured {again:.2e}) {:.1} Mq/s, {} of {} bytes",
                    metric.name(), plan.choice, c.holdout_error, c.mq_per_s, plan.texture_bytes, plan.source_bytes
                );
                chosen.push(plan.choice);
            }
            // 1e-5 on noise needs float storage at full resolution and bilinear.
            if name == "noisy" {
                let v = chosen[0];
                assert_eq!((v.level, v.filter), (0, Filter::Linear), "{v}");
                assert_ne!(v.format, Format::Rgba8Unorm);
            }
        }
    }
}

/// A sample whose every query sits on a texel center (where nearest and 8-bit weights are
/// exact) says nearest is perfect; the held-out queries between centers say otherwise, and the
/// planner steps past every such candidate to one that holds.
#[test]
fn holdout_steps_past_what_the_sample_flattered() {
    let tex = noisy(16, 16);
    let centers: Vec<Vec2> = (0..16 * 16)
        .map(|i| Vec2::new((i % 16) as f32 + 0.5, (i / 16) as f32 + 0.5) / 16.0)
        .collect();
    let held = common::random_queries(2000, 0.0, 1.0, 4);
    let t = table(
        &tex,
        Sampler::new(Filter::Linear, Wrap::Clamp),
        &centers,
        &held,
        None,
    );
    let plan = t.choose(1e-4, Metric::Max).unwrap();
    let stepped = &plan.holdout_rejected;
    eprintln!(
        "stepped past {} candidates to {}",
        stepped.len(),
        plan.choice
    );
    assert!(stepped.iter().any(|v| v.filter == Filter::Nearest));
    assert!(plan.chosen().holdout_error <= 1e-4);
    assert_eq!(plan.choice.filter, Filter::Linear);
}

/// A budget below every candidate's error is [`Error::Budget`], whose message names the best
/// error reachable and the variant that reaches it.
#[test]
fn unreachable_budget_names_the_best() {
    let tex = noisy(8, 8);
    let q = common::random_queries(400, 0.0, 1.0, 5);
    let t = Planner::new(&tex, Sampler::default())
        .with_calibration_ms(1)
        .measure(&q)
        .unwrap();
    let err = t
        .choose(0.0, Metric::Max)
        .expect_err("0 is below f32 rounding");
    let msg = err.to_string();
    eprintln!("{msg}");
    let Error::Budget { best, .. } = err else {
        panic!("not a budget error: {err:?}")
    };
    assert!(best > 0.0 && best < 1e-5, "best {best:e}");
    assert!(msg.contains("rgba32float linear 24-bit") && msg.contains("at least"));
    assert!(t.choose(best, Metric::Max).is_ok());
    assert!(matches!(
        t.choose(f64::NAN, Metric::Max),
        Err(Error::BadPlan(_))
    ));
}

/// The JSON has the shape and reads back as the same plan.
#[test]
fn json_round_trip() {
    let tex = common::smooth(32, 16);
    let q = common::random_queries(800, -0.5, 1.5, 6);
    let s =
        Sampler::new(Filter::Linear, Wrap::Border).with_border(Vec4::new(f32::NAN, 0.0, 1.0, 0.5));
    let plan = Planner::new(&tex, s)
        .with_calibration_ms(1)
        .plan(&q, 1e-2, Metric::Rms)
        .unwrap();
    let text = plan.to_json();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["metric"], "rms");
    assert_eq!(v["max_error"], 1e-2);
    for k in ["format", "filter", "weight_bits", "backend", "level"] {
        assert!(!v["choice"][k].is_null(), "choice.{k}");
    }
    for k in [
        "format",
        "filter",
        "weight_bits",
        "backend",
        "level",
        "bound",
        "measured_error",
        "holdout_error",
        "mq_per_s",
        "texture_bytes",
    ] {
        assert!(v["candidates"][0].get(k).is_some(), "candidates[0].{k}");
    }
    let back = Plan::from_json(&text).unwrap();
    assert_eq!(back.choice, plan.choice);
    assert_eq!(back.candidates.len(), plan.candidates.len());
    assert!(back.sampler.border.x.is_nan() && back.sampler.border.z == 1.0);
    assert!(matches!(
        Plan::from_json("{\"metric\": 1}"),
        Err(Error::BadPlan(_))
    ));
}

/// Mirror wraps with every query in [0, 1]: the plan runs them as clamp after checking the
/// queries, with the same bits as mirror; a call with a query outside falls back to mirror.
#[test]
fn inside_unit_runs_mirror_as_clamp_and_falls_back() {
    let tex = noisy(9, 7);
    let q = common::structured_queries(9, 7, 0.0, 1.0, 4);
    let s = Sampler::new(Filter::Linear, Wrap::Mirror);
    let plan = Planner::new(&tex, s)
        .with_calibration_ms(1)
        .plan(&q, 1e-5, Metric::Max)
        .unwrap();
    assert!(plan.inside_unit);
    let cpu = Cpu::new();
    let backend = AnyBackend::Cpu(Cpu::new());
    let planned = plan.prepare(&backend, &tex).unwrap();
    let as_given =
        Sampler::new(plan.choice.filter, Wrap::Mirror).with_weight_bits(plan.choice.weight_bits);
    let stored = match planned.texture() {
        texsample::AnyTexture2d::Cpu(t) => t.clone(),
        _ => unreachable!(),
    };
    let want = cpu.sample_2d(&stored, &as_given, &q).unwrap();
    assert_eq!(planned.sample(&q).unwrap(), want);
    assert_eq!(planned.fallbacks(), 0);
    let mut outside = q.clone();
    outside.push(Vec2::new(1.25, -0.5));
    let want = cpu.sample_2d(&stored, &as_given, &outside).unwrap();
    let got = planned.sample(&outside).unwrap();
    assert_eq!(got, want);
    assert_eq!(planned.fallbacks(), 1);
    // The equivalence itself, at both filters, every edge and between.
    for filter in Filter::HARDWARE {
        let m = cpu
            .sample_2d(&stored, &Sampler::new(filter, Wrap::Mirror), &q)
            .unwrap();
        let c = cpu
            .sample_2d(&stored, &Sampler::new(filter, Wrap::Clamp), &q)
            .unwrap();
        assert_eq!(m, c, "{filter:?}");
    }
}

/// An identity texture matrix is dropped from the plan (no matrix path); another is kept.
#[test]
fn identity_matrix_is_dropped() {
    let tex = common::smooth(8, 8);
    let q = common::random_queries(200, 0.0, 1.0, 8);
    let plan_of = |m: Mat3| {
        Planner::new(&tex, Sampler::default().with_matrix(m))
            .with_calibration_ms(1)
            .plan(&q, 1e-2, Metric::Max)
            .unwrap()
    };
    assert_eq!(plan_of(Mat3::IDENTITY).sampler.matrix, None);
    let m = Mat3::from_scale(Vec2::splat(2.0));
    assert_eq!(plan_of(m).sampler.matrix, Some(m.to_cols_array().to_vec()));
    let backend = AnyBackend::Cpu(Cpu::new());
    let planned = plan_of(Mat3::IDENTITY).prepare(&backend, &tex).unwrap();
    assert_eq!(planned.sample(&q).unwrap().len(), q.len());
}

/// Throughputs come from the cache file on a second measurement (the same numbers), and the
/// file keys them by machine and variant.
#[test]
fn calibration_is_cached() {
    let dir = std::env::temp_dir().join(format!("texsample-plan-cache-{}", std::process::id()));
    let path = dir.join("calibration.json");
    let _ = std::fs::remove_file(&path);
    let tex = noisy(16, 16);
    let q = common::random_queries(1000, 0.0, 1.0, 9);
    let measure = || {
        Planner::new(&tex, Sampler::default())
            .with_calibration_ms(1)
            .with_cache_file(&path)
            .plan(&q, 1.0, Metric::Max)
            .unwrap()
    };
    let a = measure();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("cpu: ") && text.contains("rgba16float nearest 24-bit cpu level 0"));
    assert_eq!(a.cached_timings, 0);
    let b = measure();
    for (x, y) in a.candidates.iter().zip(&b.candidates) {
        assert_eq!((x.variant, x.mq_per_s), (y.variant, y.mq_per_s));
    }
    // The second plan says every throughput came from the cache, and its table says so.
    assert_eq!(b.cached_timings, b.candidates.len());
    assert!(
        b.table().contains("from the calibration cache (--no-cache"),
        "{}",
        b.table()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Extremes: a 1x1 texture, NaN and huge queries, an r32float source (one-channel candidates
/// only), a texture of a size the plan was not made for (a clear error).
#[test]
fn extremes() {
    let one = Texture2d::from_r32f(1, 1, &[0.25]).unwrap();
    let mut q = common::random_queries(100, -1e7, 1e7, 10);
    q.extend([
        Vec2::NAN,
        Vec2::new(-1e-9, 0.5),
        Vec2::new(f32::INFINITY, 0.0),
    ]);
    let plan = Planner::new(&one, Sampler::new(Filter::Linear, Wrap::Repeat))
        .with_calibration_ms(1)
        .plan(&q, 1e-3, Metric::Max)
        .unwrap();
    assert!(plan
        .candidates
        .iter()
        .all(|c| matches!(c.variant.format, Format::R32Float | Format::R8Unorm)));
    // 0.25 is not a multiple of 1/255: r8 errs by 0.0010 and fails 1e-3... unless it lands;
    // whatever is chosen, its error is within budget on both sets.
    assert!(plan.chosen().measured_error <= 1e-3 && plan.chosen().holdout_error <= 1e-3);
    let backend = AnyBackend::Cpu(Cpu::new());
    let other = Texture2d::from_r32f(2, 1, &[0.0, 1.0]).unwrap();
    let err = plan.prepare(&backend, &other).err().unwrap();
    assert!(err.to_string().contains("plan again"), "{err}");
    assert!(matches!(
        Planner::new(&one, Sampler::default()).measure(&q[..2]),
        Err(Error::BadPlan(_))
    ));
}

/// A plan applied on a fresh GPU context compiles exactly one pipeline: the chosen variant's.
#[test]
fn applied_plan_compiles_only_its_kernel() {
    let Some(_) = common::gpu() else { return };
    let tex = common::smooth(32, 32);
    let q = common::random_queries(2000, 0.0, 1.0, 11);
    let plan = Planner::new(&tex, Sampler::new(Filter::Linear, Wrap::Clamp))
        .with_calibration_ms(1)
        .plan(&q, 1e-2, Metric::Max)
        .unwrap();
    let fresh = Gpu::with_options(GpuOptions::default()).unwrap();
    let backend = AnyBackend::Gpu(fresh);
    let planned = plan.prepare(&backend, &tex).unwrap();
    planned.sample(&q).unwrap();
    planned.sample(&q).unwrap();
    let AnyBackend::Gpu(g) = &backend else {
        unreachable!()
    };
    let compiled = g.compiled_pipelines();
    eprintln!("{compiled:?} for {}", plan.choice);
    assert_eq!(compiled.len(), 1);
    assert!(compiled[0].starts_with("sample2d"));
}

fn noisy_3d(w: u32, h: u32, d: u32, seed: u64) -> texsample::Texture3d {
    let mut rng = fastrand::Rng::with_seed(seed);
    let v: Vec<f32> = (0..w * h * d * 4).map(|_| rng.f32()).collect();
    texsample::Texture3d::from_rgba32f_flat(w, h, d, &v).unwrap()
}

fn smooth_cube(n: u32) -> texsample::TextureCube {
    let faces = std::array::from_fn(|f| {
        let v: Vec<Vec4> = (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as f32 / n as f32, (i / n) as f32 / n as f32);
                Vec4::new(
                    0.2 + 0.1 * f as f32,
                    0.5 + 0.3 * (6.0 * x).sin(),
                    0.5 * y,
                    1.0,
                )
            })
            .collect();
        Texture2d::from_rgba32f(n, n, &v).unwrap()
    });
    texsample::TextureCube::from_faces(faces).unwrap()
}

/// 3D textures and cube maps plan the same way: every bound holds (3D: 4 wraps x 3 formats x
/// 3 modes x 2 backends at full resolution; cubes: seamless bilinear, the one mode with a
/// closed form), the choice's held-out error is within budget at 1e-1 .. 1e-5 and the applied
/// plan gives it again against the f64 reference; on a cube whose faces differ, a tight budget
/// needs seamless filtering (the truth is continuous across the edges).
#[test]
fn volumes_and_cubes_plan_alike() {
    let gpu = common::gpu();
    let cpu = Cpu::new();
    let backend = AnyBackend::Cpu(Cpu::new());
    let vol = noisy_3d(9, 7, 5, 12);
    let q3: Vec<glam::Vec3> = (0..6000)
        .map(|i| {
            let r = common::random_queries(1, -0.5, 1.5, 100 + i);
            glam::Vec3::new(r[0].x, r[0].y, ((i * 37) % 101) as f32 / 50.0 - 0.5)
        })
        .collect();
    let mut bounds = 0;
    for wrap in Wrap::ALL {
        let s = texsample::Sampler3d::new(Filter::Linear, wrap).with_border(Vec4::splat(0.3));
        let mut p = Planner::new(&vol, s).with_cpu(&cpu).with_calibration_ms(1);
        if let Some(g) = gpu {
            p = p.with_gpu(g);
        }
        let t = p.measure(&q3).unwrap();
        let plan = t.choose(1e9, Metric::Max).unwrap();
        for c in &plan.candidates {
            if let Some(b) = c.bound {
                let e = c.measured_error.max(c.holdout_error);
                assert!(e <= b, "3D {wrap:?} {}: {e:e} > {b:e}", c.variant);
                bounds += 1;
            }
        }
        for budget in [1e-1, 1e-2, 1e-3, 1e-5] {
            let Ok(plan) = t.choose(budget, Metric::Rms) else {
                panic!("3D {wrap:?}: nothing within {budget:e}")
            };
            let held: Vec<glam::Vec3> = q3.iter().skip(3).step_by(4).copied().collect();
            let out = plan.prepare(&backend, &vol).unwrap().sample(&held).unwrap();
            let truth = texsample::Sampler3d {
                filter: Filter::Linear,
                weight_bits: 24,
                ..s
            };
            let sq: f64 = held
                .iter()
                .zip(&out)
                .map(|(q, o)| {
                    let r = texsample::reference::sample_3d(&vol, &truth, *q);
                    (0..4).map(|c| (o[c] as f64 - r[c]).powi(2)).sum::<f64>()
                })
                .sum();
            let rms = (sq / (4 * held.len()) as f64).sqrt();
            assert!(rms <= budget + 1e-9, "3D {wrap:?} {budget:e}: {rms:e}");
            assert!((rms - plan.chosen().holdout_error).abs() <= 1e-6 + 1e-3 * rms);
        }
    }
    // 4 wraps x 4 formats (rgba32float, rgba16float, rgba8unorm-srgb, rgba8unorm) x 3.
    assert_eq!(bounds, 4 * 4 * 3 * if gpu.is_some() { 2 } else { 1 });

    let cube = smooth_cube(8);
    let dirs = common::cube_directions(8000);
    let mut p = Planner::new(&cube, Vec4::ZERO)
        .with_cpu(&cpu)
        .with_calibration_ms(1);
    if let Some(g) = gpu {
        p = p.with_gpu(g);
    }
    let t = p.measure(&dirs).unwrap();
    let loose = t.choose(1e9, Metric::Max).unwrap();
    for c in &loose.candidates {
        assert_eq!(
            c.bound.is_some(),
            c.variant.level == 0 && c.variant.seamless,
            "{}",
            c.variant
        );
        if let Some(b) = c.bound {
            assert!(
                c.measured_error.max(c.holdout_error) <= b,
                "cube {}",
                c.variant
            );
        }
    }
    let tight = t.choose(1e-4, Metric::Max).unwrap();
    eprintln!(
        "cube at 1e-4: {} (held-out {:.2e})",
        tight.choice,
        tight.chosen().holdout_error
    );
    assert!(tight.choice.seamless && tight.choice.filter == Filter::Linear);
    let clamped = loose
        .candidates
        .iter()
        .find(|c| c.variant.level == 0 && !c.variant.seamless && c.variant.filter == Filter::Linear)
        .unwrap();
    eprintln!("clamped edges: max error {:.2e}", clamped.measured_error);
    assert!(
        clamped.measured_error > 1e-2,
        "the faces differ by 0.1: edges show it"
    );
    let out = tight
        .prepare(&backend, &cube)
        .unwrap()
        .sample(&dirs)
        .unwrap();
    let worst = dirs
        .iter()
        .zip(&out)
        .map(|(d, o)| {
            let r = texsample::reference::sample_cube(&cube, Filter::Linear, true, Vec4::ZERO, *d);
            (0..4)
                .map(|c| (o[c] as f64 - r[c]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(worst <= 1e-4, "applied cube plan: {worst:e}");
    let json = tight.to_json();
    assert!(json.contains("\"kind\": \"cube\"") && json.contains("\"seamless\": true"));
}

/// Lookups by footprint (`Minified2d`, queries with derivatives) on the checkerboard plane at
/// 5 degrees (`tests/all/common/plane.rs`, the README's anisotropy table): the planner's truth is
/// the footprint's box integral; a tight RMS budget needs anisotropic taps, a loose one takes
/// no mips at all, and the chosen variant's error against the plane's own supersampled
/// integral over each pixel (perspective, not the planner's linearized parallelogram) is within
/// the budget to 25% (the two references differ by the footprint's linearization and the
/// planner's cap of 32 x 32 samples).
#[test]
fn footprints_plan_mip_mapped_lookups() {
    use common::plane::{checkerboard, Plane};
    let tex = checkerboard(256, 16);
    let plane = Plane {
        width: 160,
        height: 90,
        pitch_deg: 5.0,
        fov_deg: 60.0,
        uv_per_unit: 0.25,
    };
    let (px, q) = plane.queries();
    let keep: Vec<usize> = (0..q.len())
        .filter(|&i| Plane::major_texels(&q[i], 256) <= 64.0)
        .collect();
    let q: Vec<_> = keep.iter().map(|&i| q[i]).collect();
    let px: Vec<usize> = keep.iter().map(|&i| px[i]).collect();
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let m = texsample::Minified2d(tex.clone());
    let t = Planner::new(&m, s)
        .with_calibration_ms(2)
        .measure(&q)
        .unwrap();
    let loose = t.choose(1.0, Metric::Rms).unwrap();
    for c in &loose.candidates {
        assert!(c.bound.is_none());
        eprintln!(
            "{:<60} held-out rms {:.4}",
            c.variant.to_string(),
            c.holdout_error
        );
    }
    let tight = t.choose(0.05, Metric::Rms).unwrap();
    eprintln!("rms 0.05: {}", tight.choice);
    assert!(tight.choice.max_aniso > 1, "{}", tight.choice);
    let tri = loose
        .candidates
        .iter()
        .find(|c| {
            c.variant.level == 0
                && c.variant.max_aniso == 1
                && c.variant.mip_filter == Some(Filter::Linear)
                && c.variant.weight_bits == 24
                && c.variant.format == Format::R32Float
        })
        .unwrap();
    let no_mips = loose
        .candidates
        .iter()
        .find(|c| {
            c.variant.level == 0
                && c.variant.mip_filter.is_none()
                && c.variant.filter == Filter::Linear
                && c.variant.format == Format::R32Float
        })
        .unwrap();
    assert!(tight.chosen().holdout_error < tri.holdout_error);
    assert!(tri.holdout_error < no_mips.holdout_error);
    let backend = AnyBackend::Cpu(Cpu::new());
    let out = tight.prepare(&backend, &m).unwrap().sample(&q).unwrap();
    let exact = plane.reference(&tex, &s, 32, &px);
    let rms = (out
        .iter()
        .zip(&exact)
        .map(|(o, e)| (o.x as f64 - e).powi(2))
        .sum::<f64>()
        / out.len() as f64)
        .sqrt();
    eprintln!("chosen vs the plane's supersampled pixels: rms {rms:.4}");
    assert!(rms <= 0.05 * 1.25, "{rms}");
}
