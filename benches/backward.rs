//! The 2D, 3D and cube backward passes beside the forward lookups: throughput (Mq/s) of forward and
//! backward per filter (the cubic ones included), each forward row with its error against the f64
//! lookup, the contention cases of the fixed-point accumulation (all queries on one texel,
//! all in one 2x2 block, spread over the texture), each backward row with its error against the
//! f64 adjoint (`reference::backward_2d`: the explicit f64 scatter and the analytic derivative)
//! and whether two runs gave the same bits.
//!
//! Data: a 512x512 rgba32float texture of uniform noise, 2^21 queries (quick: 2^16), upstream
//! gradients uniform in [-1, 1], clamp on both axes; then a 64^3 rgba32float volume with as many
//! queries spread over it (trilinear and tricubic Catmull-Rom, clamp); then a cube map of six
//! 128x128 rgba32float faces and as many random directions (bilinear, seamless); then the
//! texture's mip chain with as many derivative queries (trilinear, isotropic and 8 anisotropic
//! probes). The 2D rows are
//! what torch's `grid_sample` and Dr.Jit's `Texture2f` also have, for benches/peers/backward.py. Timing: host wall time of the whole
//! call (the GPU's includes uploading queries and gradients and reading the gradients back; the
//! texture is prepared once beforehand), median of 5 after a warm-up. GPU rows only where an
//! adapter opens (lavapipe here: software, labelled so) and not with TEXSAMPLE_BENCH_CPU_ONLY=1.
//!
//! `cargo bench --bench backward`; writes `bench-results/backward.{md,json}`
//! (`TEXSAMPLE_BENCH_QUICK=1`: under `target/bench-quick/`). With `TEXSAMPLE_BENCH_DUMP=DIR` it
//! also writes the texture, queries, gradients and f64 adjoints as .npy for the peers.

mod common;

use common::write_npy;
use glam::Vec2;
use std::fmt::Write as _;
use texsample::prelude::*;
use texsample::{reference, AnyBackend, Cpu, Filter, Gpu, Sampler, Texture2d, Wrap, Wrt};

const SIDE: u32 = 512;

/// The three workloads: spread (uniform over the texture), one 2x2 block (every query between
/// the same four texel centers), one texel (every query on one texel's center: one tap).
fn workloads(n: usize) -> Vec<(&'static str, Vec<Vec2>)> {
    let mut rng = fastrand::Rng::with_seed(1);
    let s = SIDE as f32;
    let spread = (0..n).map(|_| Vec2::new(rng.f32(), rng.f32())).collect();
    let block = (0..n)
        .map(|_| Vec2::new((200.5 + rng.f32()) / s, (300.5 + rng.f32()) / s))
        .collect();
    let one = vec![Vec2::new(200.5 / s, 300.5 / s); n];
    vec![("spread", spread), ("2x2 block", block), ("one texel", one)]
}

struct Row {
    backend: String,
    workload: &'static str,
    op: String,
    mqps: f64,
    min_max: (f64, f64),
    /// Forward rows: max |ours - f64| / max |f64| of the looked-up values.
    err_value: Option<f64>,
    /// Texel gradient: max |ours - f64| / max |f64|; coordinate gradient likewise.
    err_texels: Option<f64>,
    err_dq: Option<f64>,
    deterministic: Option<bool>,
}

/// max |ours - exact| / max |exact|, over the entries where `exact` is not NaN (NaN: left out).
fn rel_err(ours: &[f32], exact: &[f64]) -> f64 {
    let m = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let d = ours
        .iter()
        .zip(exact)
        .filter(|(_, e)| !e.is_nan())
        .fold(0.0f64, |d, (&o, &e)| d.max((o as f64 - e).abs()));
    d / m.max(f64::MIN_POSITIVE)
}

/// The f64 coordinate gradients, NaN (left out by `rel_err`) where the query lies within 1e-3
/// texel of a texel boundary (`kink_distance`): there an f32 position an ulp off the exact one
/// may read the other cell, where the derivative jumps.
fn away_from_kinks<const N: usize>(
    dq: impl Iterator<Item = [f64; N]>,
    kink_distance: &[f64],
) -> Vec<f64> {
    dq.zip(kink_distance)
        .flat_map(|(v, k)| if *k < 1e-3 { [f64::NAN; N] } else { v })
        .collect()
}

/// A backend's name in the rows (software GPUs labelled so).
fn label(b: &AnyBackend) -> String {
    match b {
        AnyBackend::Gpu(g) if g.adapter().software => {
            format!("gpu {} (software)", g.adapter().name)
        }
        _ => b.describe(),
    }
}

fn flat(v: &[glam::Vec4]) -> Vec<f32> {
    v.iter().flat_map(|v| v.to_array()).collect()
}

/// One lookup on one backend: its forward row (with the value error) and its backward rows,
/// texels only and texels + dq (errors against the f64 adjoint, and whether two runs gave the
/// same bits). `backward` returns the texel and the flattened coordinate gradients; `refs` the
/// f64 values, texel gradient and coordinate gradient.
#[allow(clippy::too_many_arguments)]
fn measure(
    rows: &mut Vec<Row>,
    backend: &str,
    workload: &'static str,
    fname: &str,
    n: usize,
    mut forward: impl FnMut() -> Vec<f32>,
    mut backward: impl FnMut(Wrt) -> (Vec<f32>, Vec<f32>),
    (value_ref, texel_ref, dq_ref): (&[f64], &[f64], &[f64]),
) {
    let mq = |s: f64| n as f64 / s / 1e6;
    let mut out = Vec::new();
    let (med, lo, hi) = common::wall_median(|| out = forward());
    rows.push(Row {
        backend: backend.into(),
        workload,
        op: format!("forward {fname}"),
        mqps: mq(med),
        min_max: (mq(hi), mq(lo)),
        err_value: Some(rel_err(&out, value_ref)),
        err_texels: None,
        err_dq: None,
        deterministic: None,
    });
    for wrt in [Wrt::Texels, Wrt::TexelsAndQueries] {
        let mut last = None;
        let (med, lo, hi) = common::wall_median(|| last = Some(backward(wrt)));
        let first = backward(wrt);
        let (texels, dq) = last.unwrap();
        let same = first
            .0
            .iter()
            .zip(&texels)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        rows.push(Row {
            backend: backend.into(),
            workload,
            op: match wrt {
                Wrt::Texels => format!("backward {fname}, texels"),
                Wrt::TexelsAndQueries => format!("backward {fname}, texels + dq"),
            },
            mqps: mq(med),
            min_max: (mq(hi), mq(lo)),
            err_value: None,
            err_texels: Some(rel_err(&texels, texel_ref)),
            err_dq: (wrt == Wrt::TexelsAndQueries).then(|| rel_err(&dq, dq_ref)),
            deterministic: Some(same),
        });
    }
}

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let n = if quick { 1 << 16 } else { 1 << 21 };
    let mut rng = fastrand::Rng::with_seed(2);
    let texels: Vec<f32> = (0..SIDE * SIDE * 4).map(|_| rng.f32()).collect();
    let tex = Texture2d::from_rgba32f_flat(SIDE, SIDE, &texels).unwrap();
    let grads: Vec<f32> = (0..n * 4).map(|_| rng.f32() * 2.0 - 1.0).collect();
    let mut backends = vec![AnyBackend::Cpu(Cpu::new())];
    if !common::flag("TEXSAMPLE_BENCH_CPU_ONLY") {
        if let Ok(g) = Gpu::new() {
            backends.push(AnyBackend::Gpu(g));
        }
    }
    let dump = std::env::var("TEXSAMPLE_BENCH_DUMP")
        .ok()
        .filter(|s| !s.is_empty())
        .map(std::path::PathBuf::from);
    if let Some(d) = &dump {
        std::fs::create_dir_all(d).unwrap();
        write_npy(
            &d.join("texture.npy"),
            &[SIDE as u64, SIDE as u64, 4],
            &texels,
        );
        write_npy(&d.join("grads.npy"), &[n as u64, 4], &grads);
    }
    let mut rows: Vec<Row> = Vec::new();
    for (workload, q) in workloads(n) {
        // Per workload the filters measured: on spread every filter (the cubic ones with the
        // texel and coordinate gradients), on the contention cases linear only.
        let filters: &[Filter] = if workload == "spread" {
            &Filter::ALL
        } else {
            &[Filter::Linear]
        };
        for &filter in filters {
            let s = Sampler::new(filter, Wrap::Clamp);
            let r = reference::backward_2d(&tex, &s, &q, &grads);
            let value_ref = reference::sample_2d_all(&tex, &s, &q);
            let value_ref: Vec<f64> = value_ref.iter().flat_map(|v| v.to_array()).collect();
            let dq_ref: Vec<f64> = r.queries.iter().flat_map(|v| v.to_array()).collect();
            if let Some(d) = &dump {
                // The peers' data: the queries, and the f64 adjoints of the filters they have
                // (bilinear: torch and Dr.Jit; a = -0.75: torch's bicubic; the B-spline: Dr.Jit's
                // eval_cubic).
                let tag = workload.replace(' ', "_");
                let suffix = match filter {
                    Filter::Linear => Some(""),
                    Filter::CubicA75 => Some("_cubic-a75"),
                    Filter::CubicBSpline => Some("_cubic-bspline"),
                    _ => None,
                };
                if filter == Filter::Linear {
                    let flat: Vec<f32> = q.iter().flat_map(|v| v.to_array()).collect();
                    write_npy(&d.join(format!("queries_{tag}.npy")), &[n as u64, 2], &flat);
                }
                if let Some(suffix) = suffix {
                    let side = [SIDE as u64, SIDE as u64, 4];
                    write_npy(
                        &d.join(format!("ref_texels_{tag}{suffix}.npy")),
                        &side,
                        &r.texels,
                    );
                    write_npy(
                        &d.join(format!("ref_dq_{tag}{suffix}.npy")),
                        &[n as u64, 2],
                        &dq_ref,
                    );
                }
            }
            for b in &backends {
                let name = label(b);
                let t = b.upload_2d(&tex).unwrap();
                let mut out = vec![0.0f32; n * 4];
                let fname = filter.name();
                let (med, lo, hi) =
                    common::wall_median(|| b.sample_2d_into(&t, &s, &q, &mut out).unwrap());
                let mq = |s: f64| n as f64 / s / 1e6;
                rows.push(Row {
                    backend: name.clone(),
                    workload,
                    op: format!("forward {fname}"),
                    mqps: mq(med),
                    min_max: (mq(hi), mq(lo)),
                    err_value: Some(rel_err(&out, &value_ref)),
                    err_texels: None,
                    err_dq: None,
                    deterministic: None,
                });
                let wrts: &[Wrt] = if filter != Filter::Nearest && workload == "spread" {
                    &[Wrt::Texels, Wrt::TexelsAndQueries]
                } else {
                    &[Wrt::Texels]
                };
                for &wrt in wrts {
                    let mut last = None;
                    let (med, lo, hi) = common::wall_median(|| {
                        last = Some(b.backward_2d(&t, &s, &q, &grads, wrt).unwrap());
                    });
                    let first = b.backward_2d(&t, &s, &q, &grads, wrt).unwrap();
                    let last = last.unwrap();
                    let same = first
                        .texels
                        .iter()
                        .zip(&last.texels)
                        .all(|(a, b)| a.to_bits() == b.to_bits());
                    let dq: Vec<f32> = last.queries.iter().flat_map(|v| v.to_array()).collect();
                    rows.push(Row {
                        backend: name.clone(),
                        workload,
                        op: match wrt {
                            Wrt::Texels => format!("backward {fname}, texels"),
                            Wrt::TexelsAndQueries => format!("backward {fname}, texels + dq"),
                        },
                        mqps: mq(med),
                        min_max: (mq(hi), mq(lo)),
                        err_value: None,
                        err_texels: Some(rel_err(&last.texels, &r.texels)),
                        err_dq: (wrt == Wrt::TexelsAndQueries).then(|| rel_err(&dq, &dq_ref)),
                        deterministic: Some(same),
                    });
                }
                eprintln!("{name}: {workload} {fname} done");
            }
        }
    }
    // 3D: a 64^3 rgba32float volume of noise, the same number of queries spread over it,
    // trilinear, clamp.
    {
        let side = 64u32;
        let vox: Vec<f32> = (0..side * side * side * 4).map(|_| rng.f32()).collect();
        let vol = texsample::Texture3d::from_rgba32f_flat(side, side, side, &vox).unwrap();
        let q: Vec<glam::Vec3> = (0..n)
            .map(|_| glam::Vec3::new(rng.f32(), rng.f32(), rng.f32()))
            .collect();
        for filter in [Filter::Linear, Filter::CatmullRom] {
            let s = texsample::Sampler3d::new(filter, Wrap::Clamp);
            let fname = if filter == Filter::Linear {
                "trilinear"
            } else {
                "tricubic catmull-rom"
            };
            let r = reference::backward_3d(&vol, &s, &q, &grads);
            let value_ref: Vec<f64> = {
                use rayon::prelude::*;
                q.par_iter()
                    .flat_map_iter(|p| reference::sample_3d(&vol, &s, *p).to_array())
                    .collect()
            };
            let dq_ref: Vec<f64> = r.queries.iter().flat_map(|v| v.to_array()).collect();
            for b in &backends {
                let t = b.upload_3d(&vol).unwrap();
                let flat3 = |v: &[glam::Vec3]| v.iter().flat_map(|v| v.to_array()).collect();
                measure(
                    &mut rows,
                    &label(b),
                    "3D spread",
                    fname,
                    n,
                    || flat(&b.sample_3d(&t, &s, &q).unwrap()),
                    |wrt| {
                        let g = b.backward_3d(&t, &s, &q, &grads, wrt).unwrap();
                        (g.texels, flat3(&g.queries))
                    },
                    (&value_ref, &r.texels, &dq_ref),
                );
                eprintln!("{}: 3D {fname} done", label(b));
            }
        }
    }
    // Cube maps: six 128x128 rgba32float faces of noise, as many random directions, bilinear
    // within the face and seamless (the upstream gradients' 4 values a direction).
    {
        let side = 128u32;
        let faces = std::array::from_fn(|_| {
            let t: Vec<f32> = (0..side * side * 4).map(|_| rng.f32()).collect();
            Texture2d::from_rgba32f_flat(side, side, &t).unwrap()
        });
        let cube = texsample::TextureCube::from_faces(faces).unwrap();
        let dirs: Vec<glam::Vec3> = (0..n)
            .map(|_| glam::Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 2.0 - 1.0)
            .collect();
        let g4: Vec<glam::Vec4> = grads.chunks_exact(4).map(glam::Vec4::from_slice).collect();
        let none = glam::Vec4::ZERO;
        for seamless in [false, true] {
            let fname = if seamless {
                "cube seamless"
            } else {
                "cube bilinear"
            };
            let f = Filter::Linear;
            let r = reference::backward_cube(&cube, f, seamless, &dirs, &g4);
            // The direction gradient jumps at texel boundaries and face ties, and an f32
            // direction's (s, t) is 1.2e-7 off the exact one (15e-6 texel on 128 texels): its
            // error is taken over the directions 1e-3 texel or more from them.
            let dq_ref = away_from_kinks(r.queries.iter().map(|v| v.to_array()), &r.kink_distance);
            let value_ref: Vec<f64> = {
                use rayon::prelude::*;
                dirs.par_iter()
                    .flat_map_iter(|d| {
                        reference::sample_cube(&cube, f, seamless, none, *d).to_array()
                    })
                    .collect()
            };
            for b in &backends {
                let t = b.upload_cube(&cube).unwrap();
                let flat3 = |v: &[glam::Vec3]| v.iter().flat_map(|v| v.to_array()).collect();
                measure(
                    &mut rows,
                    &label(b),
                    "cube spread",
                    fname,
                    n,
                    || flat(&b.sample_cube(&t, f, seamless, none, &dirs).unwrap()),
                    |wrt| {
                        let g = b
                            .backward_cube(&t, f, seamless, none, &dirs, &g4, wrt)
                            .unwrap();
                        (g.texels, flat3(&g.queries))
                    },
                    (&value_ref, &r.texels, &dq_ref),
                );
                eprintln!("{}: {fname} done", label(b));
            }
        }
    }
    // Mip-mapped: the 512x512 texture's chain, the same number of queries spread over it with
    // screen derivatives (lod 0 to 4, stretched up to 8:1 and rotated), trilinear isotropic and
    // with 8 anisotropic probes, clamp. Values and gradients against f64 at the f32 path's own
    // plan (its lod is a 1/256 staircase of the footprint).
    {
        let chain = Cpu::new().mip_chain_2d(&tex).unwrap();
        let q: Vec<texsample::GradQuery> = (0..n)
            .map(|_| {
                let size = 2f32.powf(rng.f32() * 4.0) / SIDE as f32;
                let (sn, cs) = (rng.f32() * std::f32::consts::TAU).sin_cos();
                let stretch = 1.0 + rng.f32() * 7.0;
                texsample::GradQuery {
                    uv: Vec2::new(rng.f32(), rng.f32()),
                    dx: Vec2::new(cs, sn) * size * stretch,
                    dy: Vec2::new(-sn, cs) * size,
                }
            })
            .collect();
        let form = texsample::MipQueries::Grad(&q);
        for aniso in [1u32, 8] {
            let s = texsample::MipSampler::new(Sampler::new(Filter::Linear, Wrap::Clamp))
                .with_max_aniso(aniso);
            let fname = if aniso == 1 {
                "mip trilinear".to_string()
            } else {
                format!("mip trilinear aniso {aniso}")
            };
            let d = texsample::kernels::sample2d_mip_backward::Sample2dMipBackward::new(
                tex.format(),
                [SIDE, SIDE],
                chain.levels().len() as u32,
                &s,
                texsample::LodFrom::Grad,
                true,
                1.0,
                1,
            );
            let plans: Vec<Option<reference::MipPlanRef>> =
                texsample::cpu::sample2d_mip_backward::planned(&d, form)
                    .into_iter()
                    .map(|p| {
                        p.map(|(q, lod, taps, axis)| reference::MipPlanRef {
                            q: q.as_dvec2(),
                            lod: lod as f64 / 256.0,
                            taps: taps as u32,
                            axis: axis.as_dvec2(),
                        })
                    })
                    .collect();
            let r = reference::backward_2d_mip(&chain, &s, &plans, &grads);
            // The values at the same plan (lod, taps, axis: the 1/256 staircase's error against
            // the exact lod is benches/sample2d_mip.rs's to measure).
            let value_ref: Vec<f64> = {
                use rayon::prelude::*;
                let neutral = texsample::MipSampler {
                    lod_bias: 0.0,
                    min_lod: -1e4,
                    max_lod: 1e4,
                    ..s
                };
                plans
                    .par_iter()
                    .flat_map_iter(|p| {
                        let p = p.expect("finite queries");
                        let fp = reference::Footprint2d {
                            lod: p.lod,
                            taps: p.taps,
                            axis: p.axis,
                        };
                        reference::sample_2d_mip_at(&chain, &neutral, p.q, fp).to_array()
                    })
                    .collect()
            };
            // The f32 probes q + axis s lie within an ulp of the exact ones (3e-5 texel on 512):
            // next to a texel boundary they may read the other cell, where the derivative jumps:
            // the dq error is taken 1e-3 texel or more from them.
            let dq_ref = away_from_kinks(r.queries.iter().map(|v| v.to_array()), &r.kink_distance);
            for b in &backends {
                let t = b.upload_mip_2d(&chain).unwrap();
                let flat2 = |v: &[Vec2]| v.iter().flat_map(|v| v.to_array()).collect();
                measure(
                    &mut rows,
                    &label(b),
                    "mip spread",
                    &fname,
                    n,
                    || flat(&b.sample_2d_mip(&t, &s, form).unwrap()),
                    |wrt| {
                        let g = b.backward_2d_mip(&t, &s, form, &grads, wrt).unwrap();
                        (g.texels, flat2(&g.queries))
                    },
                    (&value_ref, &r.texels, &dq_ref),
                );
                eprintln!("{}: {fname} done", label(b));
            }
        }
    }
    let cpu = common::cpu_name();
    let mut md = String::new();
    writeln!(
        md,
        "# Backward passes (2D, 3D, cube, mip-mapped): throughput and error\n"
    )
    .unwrap();
    writeln!(
        md,
        "{SIDE}x{SIDE} rgba32float noise, {n} queries, clamp; CPU: {cpu}. Mq/s: median of 5 host \
         wall-time runs (min..max); errors: max |ours - f64 adjoint| / max |f64 adjoint| over the \
         texel gradient and the coordinate gradient (value err: the forward's looked-up values); \"same bits\": two runs of the call compared.\n"
    )
    .unwrap();
    writeln!(
        md,
        "| backend | workload | op | Mq/s | range | value err | texel grad err | dq err | same bits |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---:|---|---:|---:|---:|---|").unwrap();
    let opt = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1e}"));
    for r in &rows {
        writeln!(
            md,
            "| {} | {} | {} | {:.1} | {:.1}..{:.1} | {} | {} | {} | {} |",
            r.backend,
            r.workload,
            r.op,
            r.mqps,
            r.min_max.0,
            r.min_max.1,
            opt(r.err_value),
            opt(r.err_texels),
            opt(r.err_dq),
            r.deterministic
                .map_or("-", |d| if d { "yes" } else { "NO" })
        )
        .unwrap();
    }
    let json: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "backend": r.backend, "workload": r.workload, "op": r.op, "mqps": r.mqps,
                "mqps_min": r.min_max.0, "mqps_max": r.min_max.1, "err_value": r.err_value,
                "err_texels": r.err_texels,
                "err_dq": r.err_dq, "deterministic": r.deterministic,
            })
        })
        .collect();
    let dir = common::out_dir(quick);
    std::fs::write(dir.join("backward.md"), &md).unwrap();
    let doc = serde_json::json!({"cpu": cpu, "side": SIDE, "queries": n, "rows": json});
    std::fs::write(
        dir.join("backward.json"),
        serde_json::to_string_pretty(&doc).unwrap(),
    )
    .unwrap();
    print!("{md}");
}
