//! Scenes through the mip-mapped lookup, measured, not assumed: one query per pixel with its
//! screen derivatives, each method's RMS error against the supersampled f64 integral of the
//! pixel's footprint.
//! - A checkerboard plane at grazing angles (`tests/all/common/plane.rs`): anisotropic taps must
//!   beat isotropic trilinear, and both must beat bilinear without mips, at every pitch (the
//!   table this prints is README's).
//! - The lecture's brick torus (`tests/all/common/torus.rs`) against its 16x16-supersampled render.

use crate::common;

use common::plane::{checkerboard, Plane};
use common::torus::{bricks, Torus};
use texsample::prelude::*;
use texsample::{Cpu, Filter, MipQueries, MipSampler, Sampler, Wrap};

/// Base size, check size (texels), reference samples per pixel side.
const SIZE: u32 = 256;
const CHECK: u32 = 16;
const SUPER: u32 = 32;
/// Pixels whose footprint's longer side exceeds this many base texels are left out: there the
/// reference's own samples (SUPER per pixel side) would be more than 2 texels apart, an eighth
/// of a check, and the reference itself would alias.
const MAX_FOOTPRINT: f32 = 64.0;

fn rms(a: &[f32], b: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(a, b)| (*a as f64 - b).powi(2)).sum();
    (s / a.len() as f64).sqrt()
}

#[test]
fn aniso_beats_trilinear_beats_bilinear_at_grazing_angles() {
    let cpu = Cpu::new();
    let tex = checkerboard(SIZE, CHECK);
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let chain = cpu.upload_mip_2d(&cpu.mip_chain_2d(&tex).unwrap()).unwrap();
    let base = cpu.upload_2d(&tex).unwrap();
    println!(
        "| camera pitch | pixels | bilinear, no mips | trilinear | aniso 4 | aniso 16 | mean taps (16) |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for pitch in [5.0, 15.0, 30.0] {
        let plane = Plane {
            width: 240,
            height: 135,
            pitch_deg: pitch,
            fov_deg: 60.0,
            uv_per_unit: 0.25,
        };
        let (px, q) = plane.queries();
        let keep: Vec<usize> = (0..q.len())
            .filter(|&i| Plane::major_texels(&q[i], SIZE) <= MAX_FOOTPRINT)
            .collect();
        let q: Vec<_> = keep.iter().map(|&i| q[i]).collect();
        let px: Vec<usize> = keep.iter().map(|&i| px[i]).collect();
        let exact = plane.reference(&tex, &s, SUPER, &px);
        let uv: Vec<glam::Vec2> = q.iter().map(|g| g.uv).collect();
        let bilinear: Vec<f32> = cpu
            .sample_2d(&base, &s, &uv)
            .unwrap()
            .iter()
            .map(|v| v.x)
            .collect();
        let mip = |aniso: u32| -> Vec<f32> {
            let ms = MipSampler::new(s).with_max_aniso(aniso);
            let out = cpu
                .sample_2d_mip(&chain, &ms, MipQueries::Grad(&q))
                .unwrap();
            out.iter().map(|v| v.x).collect()
        };
        let (tri, a4, a16) = (mip(1), mip(4), mip(16));
        let taps: f64 = q
            .iter()
            .map(|g| {
                texsample::cpu::common::footprint(g.dx, g.dy, [SIZE as i32; 2], 16).taps as f64
            })
            .sum::<f64>()
            / q.len() as f64;
        let e = [
            rms(&bilinear, &exact),
            rms(&tri, &exact),
            rms(&a4, &exact),
            rms(&a16, &exact),
        ];
        println!(
            "| {pitch} deg | {} | {:.4} | {:.4} | {:.4} | {:.4} | {taps:.1} |",
            q.len(),
            e[0],
            e[1],
            e[2],
            e[3]
        );
        if pitch == 5.0 {
            // The reference's own error: against twice the samples per side, every 4th pixel.
            let some: Vec<usize> = px.iter().step_by(4).copied().collect();
            let finer = plane.reference(&tex, &s, 2 * SUPER, &some);
            let coarse: Vec<f32> = exact.iter().step_by(4).map(|&v| v as f32).collect();
            let r = rms(&coarse, &finer);
            println!(
                "(reference {SUPER}x{SUPER} vs {0}x{0} samples a pixel: RMS {r:.4})",
                2 * SUPER
            );
            assert!(r < 0.005, "the reference is not converged: {r}");
        }
        assert!(q.len() > 5000, "pitch {pitch}: {} pixels", q.len());
        assert!(
            e[3] < e[1] && e[2] < e[1],
            "pitch {pitch}: aniso {e:?} not below trilinear"
        );
        assert!(
            e[1] < e[0],
            "pitch {pitch}: trilinear {e:?} not below bilinear"
        );
    }
}

/// The brick torus at one sample per pixel against its 16x16-supersampled render, over the
/// pixels the torus covers entirely (silhouette pixels mix in the background, which no texture
/// filter can fix): RMS over RGB. Trilinear and anisotropic must beat bilinear without mips;
/// anisotropic must beat trilinear.
#[test]
fn brick_torus_at_one_sample_per_pixel() {
    let cpu = Cpu::new();
    let tex = bricks(256);
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let chain = cpu.upload_mip_2d(&cpu.mip_chain_2d(&tex).unwrap()).unwrap();
    let base = cpu.upload_2d(&tex).unwrap();
    let scene = Torus::seed(192, 108);
    let (px, q) = scene.queries();
    let exact = scene.reference(&tex, &s, 16, &px);
    let inside: Vec<usize> = (0..q.len()).filter(|&i| exact[i].1).collect();
    let rms = |got: &[glam::Vec4]| {
        let sq: f64 = inside
            .iter()
            .map(|&i| (got[i].truncate().as_dvec3() - exact[i].0.truncate()).length_squared() / 3.0)
            .sum();
        (sq / inside.len() as f64).sqrt()
    };
    let uv: Vec<glam::Vec2> = q.iter().map(|g| g.uv).collect();
    let bilinear = rms(&cpu.sample_2d(&base, &s, &uv).unwrap());
    let mip = |aniso: u32| {
        let ms = MipSampler::new(s).with_max_aniso(aniso);
        rms(&cpu
            .sample_2d_mip(&chain, &ms, MipQueries::Grad(&q))
            .unwrap())
    };
    let (tri, a16) = (mip(1), mip(16));
    println!(
        "brick torus, {}x{}, {} pixels covered: RMS bilinear no mips {bilinear:.4}, trilinear {tri:.4}, aniso 16 {a16:.4}",
        scene.width,
        scene.height,
        inside.len()
    );
    assert!(inside.len() > 3000, "{} pixels", inside.len());
    assert!(tri < bilinear && a16 < tri, "{bilinear} {tri} {a16}");
}
