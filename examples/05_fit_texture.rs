//! 05: fitting a texture by gradient descent through the backward pass. A hidden 256x256 RGBA
//! texture is observed at 2^20 random points through bilinear lookups, with noise; a texture
//! that starts flat gray is fitted to the observations with Adam (written out below), the
//! gradient of the mean squared error coming from [`Gradients::backward_2d`]. Both backends run
//! the same loop; their texel gradients are the same bits (integer sums), so where their forward
//! lookups agree too (bit-identical on lavapipe) the fitted textures are identical after the
//! last step, which the example checks.
//!
//! Run with `cargo run --release --example 05_fit_texture [STEPS]` (default 60).

use glam::{Vec2, Vec4};
use std::time::Instant;
use texsample::prelude::*;
use texsample::{Backend, Cpu, Filter, Sampler, Texture2d, Wrap, Wrt};

const SIDE: u32 = 256;
const OBSERVATIONS: usize = 1 << 20;
const NOISE: f32 = 0.05;

/// The hidden texture: smooth colour waves and a few sharp discs.
fn hidden() -> Vec<f32> {
    let mut t = Vec::with_capacity((SIDE * SIDE * 4) as usize);
    for y in 0..SIDE {
        for x in 0..SIDE {
            let (u, v) = (
                (x as f32 + 0.5) / SIDE as f32,
                (y as f32 + 0.5) / SIDE as f32,
            );
            let disc = ((u * 5.0).fract() - 0.5).hypot((v * 3.0).fract() - 0.5) < 0.2;
            let r = 0.5 + 0.4 * (6.0 * u + 2.0 * v).sin();
            let g = 0.5 + 0.4 * (9.0 * v).cos();
            let b = if disc { 0.9 } else { 0.2 };
            t.extend_from_slice(&[r, g, b, 1.0]);
        }
    }
    t
}

/// Adam, written out: m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2; x -= lr mhat / (sqrt(vhat) + eps).
struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
    t: i32,
}

impl Adam {
    const LR: f32 = 0.02;
    const B1: f32 = 0.9;
    const B2: f32 = 0.999;
    const EPS: f32 = 1e-8;

    fn new(n: usize) -> Self {
        Adam {
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }

    fn step(&mut self, x: &mut [f32], g: &[f32]) {
        self.t += 1;
        let c1 = 1.0 - Self::B1.powi(self.t);
        let c2 = 1.0 - Self::B2.powi(self.t);
        for i in 0..x.len() {
            self.m[i] = Self::B1 * self.m[i] + (1.0 - Self::B1) * g[i];
            self.v[i] = Self::B2 * self.v[i] + (1.0 - Self::B2) * g[i] * g[i];
            let (mh, vh) = (self.m[i] / c1, self.v[i] / c2);
            x[i] -= Self::LR * mh / (vh.sqrt() + Self::EPS);
        }
    }
}

/// The fit on one backend: the fitted texels and the loss of each step.
fn fit<B: Backend>(b: &B, q: &[Vec2], obs: &[f32], steps: usize) -> (Vec<f32>, Vec<f64>) {
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let mut x = vec![0.5f32; (SIDE * SIDE * 4) as usize];
    let mut adam = Adam::new(x.len());
    let mut pred = vec![0.0f32; obs.len()];
    let mut losses = Vec::new();
    let scale = 2.0 / obs.len() as f32; // d/dpred of the mean of (pred - obs)^2
    for _ in 0..steps {
        let tex = Texture2d::from_rgba32f_flat(SIDE, SIDE, &x).expect("texture");
        let t = b.upload_2d(&tex).expect("upload");
        b.sample_2d_into(&t, &s, q, &mut pred).expect("forward");
        let loss = pred
            .iter()
            .zip(obs)
            .map(|(p, o)| ((p - o) as f64).powi(2))
            .sum::<f64>();
        losses.push(loss / obs.len() as f64);
        let g: Vec<f32> = pred.iter().zip(obs).map(|(p, o)| scale * (p - o)).collect();
        let grad = b.backward_2d(&t, &s, q, &g, Wrt::Texels).expect("backward");
        adam.step(&mut x, &grad.texels);
    }
    (x, losses)
}

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
    let truth = hidden();
    let tex = Texture2d::from_rgba32f_flat(SIDE, SIDE, &truth).expect("texture");
    let mut rng = fastrand::Rng::with_seed(7);
    let q: Vec<Vec2> = (0..OBSERVATIONS)
        .map(|_| Vec2::new(rng.f32(), rng.f32()))
        .collect();
    let cpu = Cpu::new();
    let clean = cpu
        .sample_2d(&tex, &Sampler::new(Filter::Linear, Wrap::Repeat), &q)
        .expect("lookup");
    // Noise: the sum of four uniforms, scaled to standard deviation NOISE.
    let mut noise = || (rng.f32() + rng.f32() + rng.f32() + rng.f32() - 2.0) * NOISE * 3f32.sqrt();
    let obs: Vec<f32> = clean
        .iter()
        .flat_map(|c: &Vec4| c.to_array())
        .map(|v| v + noise())
        .collect();
    println!("fitting a {SIDE}x{SIDE} rgba texture to {OBSERVATIONS} noisy observations (sigma {NOISE}), {steps} Adam steps");
    let mut results = Vec::new();
    let gpu = texsample::Gpu::new().ok();
    let mut run = |name: String, r: (Vec<f32>, Vec<f64>), secs: f64| {
        let rms =
            (r.0.iter()
                .zip(&truth)
                .map(|(a, b)| ((a - b) as f64).powi(2))
                .sum::<f64>()
                / truth.len() as f64)
                .sqrt();
        let curve: Vec<String> =
            r.1.iter()
                .step_by((steps / 10).max(1))
                .map(|l| format!("{l:.5}"))
                .collect();
        println!(
            "{name}: {secs:.1} s ({:.1} ms a step)",
            1e3 * secs / steps as f64
        );
        println!(
            "  loss every {} steps: {}",
            (steps / 10).max(1),
            curve.join(" ")
        );
        println!(
            "  final loss {:.6} (noise floor {:.6}); RMS error of the fitted texels against the hidden ones {rms:.4}",
            r.1.last().unwrap_or(&f64::NAN),
            NOISE * NOISE
        );
        results.push(r.0);
    };
    let t = Instant::now();
    let r = fit(&cpu, &q, &obs, steps);
    run(cpu.describe(), r, t.elapsed().as_secs_f64());
    if let Some(g) = &gpu {
        let t = Instant::now();
        let r = fit(g, &q, &obs, steps);
        run(g.describe(), r, t.elapsed().as_secs_f64());
        let same = results[0]
            .iter()
            .zip(&results[1])
            .filter(|(a, b)| a.to_bits() == b.to_bits())
            .count();
        println!(
            "texels identical between the backends: {same} of {}",
            results[0].len()
        );
        if same != results[0].len() {
            println!("(the forward lookups differ by rounding on this device, so the upstream gradients do)");
            std::process::exit(1);
        }
    } else {
        println!("no GPU adapter: the CPU run only");
    }
}
