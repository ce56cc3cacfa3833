//! Speed vs accuracy of 2D lookups. See README.md ("Benchmark") for what each column means.
//! `TEXSAMPLE_BENCH_QUICK=1 cargo bench` for the quick mode.

use glam::{Vec2, Vec4};
use rayon::prelude::*;
use std::time::Instant;
use texsample::{Backend, Cpu, Filter, Format, Sampler, Texture2d, Wrap};

const SIDE: u32 = 1024;

fn texture_field(seed: u64) -> Vec<Vec4> {
    // A smooth field plus high-frequency detail, in [0, 1].
    let mut rng = fastrand::Rng::with_seed(seed);
    let n = SIDE as usize;
    let mut v = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let (u, w) = (x as f32 / n as f32, y as f32 / n as f32);
            let t = std::f32::consts::TAU;
            let smooth = Vec4::new(
                (t * (u * 2.0 + w)).sin(),
                (t * (w * 3.0 - u)).cos(),
                (t * (u * w * 4.0)).sin(),
                (t * (u + w) * 1.5).cos(),
            ) * 0.3
                + 0.5;
            let detail = Vec4::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()) - 0.5;
            v.push((smooth + detail * 0.4).clamp(Vec4::ZERO, Vec4::ONE));
        }
    }
    v
}

fn coherent_queries(n: usize) -> Vec<Vec2> {
    let side = (n as f64).sqrt() as usize;
    let (s, c) = (0.5236f32.sin(), 0.5236f32.cos()); // 30 degrees
    let mut q = Vec::with_capacity(n);
    for i in 0..n {
        let (x, y) = (i % side, i / side);
        let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / side as f32 - 0.5;
        let r = Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) * 2.0 / 1.3660 + 0.5;
        q.push(r);
    }
    q
}

fn random_queries(n: usize, seed: u64) -> Vec<Vec2> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n)
        .map(|_| Vec2::new(rng.f32() * 2.0 - 0.5, rng.f32() * 2.0 - 0.5))
        .collect()
}

struct Timing {
    median: f64,
    min: f64,
    max: f64,
}

fn time(runs: usize, mut f: impl FnMut()) -> Timing {
    f(); // warm-up
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    Timing {
        median: t[t.len() / 2],
        min: t[0],
        max: t[t.len() - 1],
    }
}

/// The streaming bound: read each query, write a result of the same size as ours.
fn stream_bound(q: &[Vec2], out: &mut [f32]) {
    out.par_chunks_mut(4 * 4096)
        .zip(q.par_chunks(4096))
        .for_each(|(o, q)| {
            for (o, q) in o.chunks_exact_mut(4).zip(q) {
                o.copy_from_slice(&[q.x, q.y, q.x, q.y]);
            }
        });
}

/// The gather bound: read the 2x2 texel footprint of every query and sum it; no wrap, no
/// weights, indices clamped to the texture.
fn gather_bound_f32(t: &[Vec4], q: &[Vec2], out: &mut [f32]) {
    let n = SIDE as i32;
    out.par_chunks_mut(4 * 4096)
        .zip(q.par_chunks(4096))
        .for_each(|(o, q)| {
            for (o, q) in o.chunks_exact_mut(4).zip(q) {
                let x = ((q.x * n as f32 - 0.5).floor() as i32).clamp(0, n - 2) as usize;
                let y = ((q.y * n as f32 - 0.5).floor() as i32).clamp(0, n - 2) as usize;
                let i = y * SIDE as usize + x;
                let s = t[i] + t[i + 1] + t[i + SIDE as usize] + t[i + SIDE as usize + 1];
                o.copy_from_slice(&s.to_array());
            }
        });
}

fn gather_bound_u8(t: &[u32], q: &[Vec2], out: &mut [f32]) {
    let n = SIDE as i32;
    out.par_chunks_mut(4 * 4096)
        .zip(q.par_chunks(4096))
        .for_each(|(o, q)| {
            for (o, q) in o.chunks_exact_mut(4).zip(q) {
                let x = ((q.x * n as f32 - 0.5).floor() as i32).clamp(0, n - 2) as usize;
                let y = ((q.y * n as f32 - 0.5).floor() as i32).clamp(0, n - 2) as usize;
                let i = y * SIDE as usize + x;
                let s = t[i]
                    .wrapping_add(t[i + 1])
                    .wrapping_add(t[i + SIDE as usize])
                    .wrapping_add(t[i + SIDE as usize + 1]);
                o.copy_from_slice(&[s as f32, 0.0, 0.0, 0.0]);
            }
        });
}

fn main() {
    let quick = std::env::var("TEXSAMPLE_BENCH_QUICK").is_ok_and(|v| v != "0");
    let n = if quick { 1 << 18 } else { 1 << 22 };
    let runs = 5;
    let field = texture_field(1);
    let tex32 = Texture2d::from_rgba32f(SIDE, SIDE, &field).unwrap();
    let bytes: Vec<u8> = field
        .iter()
        .flat_map(|c| c.to_array().map(|x| (x * 255.0).round() as u8))
        .collect();
    let tex8 = Texture2d::from_rgba8(SIDE, SIDE, &bytes).unwrap();
    let packed: Vec<u32> = bytes
        .chunks(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let cpu1 = Cpu::with_threads(1).unwrap();
    let cpun = Cpu::new();
    for (wname, q) in [
        ("coherent", coherent_queries(n)),
        ("random", random_queries(n, 2)),
    ] {
        let mut out = vec![0.0f32; n * 4];
        let mq = |t: &Timing| n as f64 / t.median / 1e6;
        for (cname, cpu) in [("cpu-1", &cpu1), ("cpu-all", &cpun)] {
            let sb = time(runs, || cpu.install(|| stream_bound(&q, &mut out)));
            let gb32 = time(runs, || {
                cpu.install(|| gather_bound_f32(&field, &q, &mut out))
            });
            let gb8 = time(runs, || {
                cpu.install(|| gather_bound_u8(&packed, &q, &mut out))
            });
            println!(
                "{wname} {cname}: stream {:.1} Mq/s, gather f32 {:.1}, gather u8 {:.1}",
                mq(&sb),
                mq(&gb32),
                mq(&gb8)
            );
            for (fname, tex) in [("rgba32float", &tex32), ("rgba8unorm", &tex8)] {
                for filter in Filter::ALL {
                    for wrap in [Wrap::Clamp, Wrap::Repeat] {
                        let s = Sampler::new(filter, wrap);
                        let t = time(runs, || cpu.sample_2d_into(tex, &s, &q, &mut out).unwrap());
                        let gb = if fname == "rgba32float" { &gb32 } else { &gb8 };
                        println!(
                            "  {fname} {} {}: {:.1} Mq/s ({:.0}% of gather)",
                            filter.name(),
                            wrap.name(),
                            mq(&t),
                            100.0 * gb.median / t.median
                        );
                    }
                }
            }
        }
    }
    let _ = Format::ALL;
}
