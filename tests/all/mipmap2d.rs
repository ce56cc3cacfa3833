//! 2D mip chains (`kernels/mipmap2d.wgsl`, its CPU twin `src/cpu/mipmap2d.rs`, its host code
//! `src/gpu/mipmap2d.rs`): level sizes, the tap table, hand-computed levels, the CPU against the
//! f64 cascade of `reference::mip_chain_2d` (areas computed independently, in f64, never
//! quantized) within a derived bound, and the GPU against the CPU bit for bit.

use crate::common;

use common::*;
use glam::Vec4;
use texsample::kernels::mipmap2d::{axis_taps, level_count, level_size};
use texsample::prelude::*;
use texsample::{reference, Cpu, Error, Format, MipChain2d, Texture2d};

const SIZES: [(u32, u32); 9] = [
    (1, 1),
    (2, 2),
    (3, 3),
    (5, 3),
    (7, 1),
    (1, 9),
    (64, 37),
    (255, 256),
    (1000, 999),
];

#[test]
fn level_sizes_follow_vulkan() {
    assert_eq!(level_count(1, 1), 1);
    assert_eq!(level_count(1024, 1), 11);
    assert_eq!(level_count(1000, 999), 10);
    assert_eq!(level_count(32768, 3), 16);
    for (w, h) in SIZES {
        let chain = Cpu::new()
            .mip_chain_2d(&random_texture(Format::R32Float, w, h, 1))
            .unwrap();
        assert_eq!(chain.levels().len() as u32, level_count(w, h));
        for (k, l) in chain.levels().iter().enumerate() {
            let k = k as u32;
            assert_eq!(
                (l.width(), l.height()),
                (level_size(w, k), level_size(h, k))
            );
            assert_eq!((l.width(), l.height()), ((w >> k).max(1), (h >> k).max(1)));
        }
        let last = chain.levels().last().unwrap();
        assert_eq!((last.width(), last.height()), (1, 1));
    }
}

/// Every tap: 1 to 3 texels inside the level above, weights in (0, 1] summing to 1 within the
/// rounding of each weight (count ulps of 1), and the integer overlaps they come from: even n 1/2
/// each, n = 1 one texel, odd n the exact areas (checked against hand values for 3, 5 and 7).
#[test]
fn taps_are_the_exact_area_weights() {
    let w = |n| -> Vec<Vec<f32>> {
        axis_taps(n)
            .iter()
            .map(|t| t.w[..t.count as usize].to_vec())
            .collect()
    };
    assert_eq!(w(1), vec![vec![1.0]]);
    assert_eq!(w(4), vec![vec![0.5, 0.5]; 2]);
    assert_eq!(w(3), vec![vec![1.0 / 3.0; 3]]);
    assert_eq!(w(5), vec![vec![0.4, 0.4, 0.2], vec![0.2, 0.4, 0.4]]);
    let s = |k: f64| (k / 7.0) as f32;
    assert_eq!(
        w(7),
        vec![
            vec![s(3.0), s(3.0), s(1.0)],
            vec![s(2.0), s(3.0), s(2.0)],
            vec![s(1.0), s(3.0), s(3.0)]
        ]
    );
    let mut worst = 0.0f64;
    for n in 1..=600u32 {
        let taps = axis_taps(n);
        assert_eq!(taps.len() as u32, level_size(n, 1));
        for t in &taps {
            assert!((1..=3).contains(&t.count), "n = {n}: {t:?}");
            assert!(
                t.start >= 0 && t.start as u32 + t.count <= n,
                "n = {n}: {t:?}"
            );
            let ws = &t.w[..t.count as usize];
            assert!(ws.iter().all(|&w| w > 0.0 && w <= 1.0), "n = {n}: {t:?}");
            assert!(t.w[t.count as usize..].iter().all(|&w| w == 0.0));
            let sum: f64 = ws.iter().map(|&w| w as f64).sum();
            worst = worst.max((sum - 1.0).abs());
            assert!(
                (sum - 1.0).abs() <= 3.0 * f32::EPSILON as f64 / 2.0,
                "n = {n}: sum {sum}"
            );
        }
    }
    println!("taps of n = 1..600: weights sum to 1 within {worst:.1e} (bound 3 half-ulps of 1)");
}

#[test]
fn hand_computed_levels() {
    let t = Texture2d::from_r32f(5, 1, &[0.0, 1.0, 2.0, 3.0, 4.0]).unwrap();
    let c = Cpu::new().mip_chain_2d(&t).unwrap();
    let l1: Vec<f32> = (0..2)
        .map(|x| c.levels()[1].texel(x, 0).unwrap().x)
        .collect();
    // (0 * 2 + 1 * 2 + 2 * 1) / 5 and (2 * 1 + 3 * 2 + 4 * 2) / 5, then their average.
    assert!(
        (l1[0] - 0.8).abs() < 1e-6 && (l1[1] - 3.2).abs() < 1e-6,
        "{l1:?}"
    );
    assert!((c.levels()[2].texel(0, 0).unwrap().x - 2.0).abs() < 1e-6);
    // 2x2 rgba8: the average of the four, rounded to the nearest step (halves up).
    let t = Texture2d::from_rgba8(
        2,
        2,
        &[0, 10, 255, 1, 1, 10, 255, 2, 2, 20, 0, 3, 2, 21, 0, 4],
    )
    .unwrap();
    let c = Cpu::new().mip_chain_2d(&t).unwrap();
    let got = c.levels()[1].texel(0, 0).unwrap() * 255.0;
    // Means 1.25, 15.25, 127.5, 2.5: steps 1, 15, 128, 3.
    assert_eq!(got.round(), Vec4::new(1.0, 15.0, 128.0, 3.0), "{got}");
    // 3x3: the mean of nine.
    let v: Vec<f32> = (0..9).map(|i| i as f32).collect();
    let c = Cpu::new()
        .mip_chain_2d(&Texture2d::from_r32f(3, 3, &v).unwrap())
        .unwrap();
    assert!((c.levels()[1].texel(0, 0).unwrap().x - 4.0).abs() < 1e-6);
}

/// The CPU's chain against the f64 cascade. Bound per level, for values in [0, 1] (the largest
/// magnitude M = 1): each level rounds along any path at most 8 times (the two weights' f32
/// rounding, the product with the texel, two adds of a row, the product with the y weight, two
/// adds of the column: 8 u M, u = 2^-24), and an average (positive weights summing to 1) passes
/// the errors of the level above on without growing them: level k is within k 8 u of the f64
/// cascade. 8-bit formats also round every stored level to a step (1/510 at most) and unpack
/// with one more rounding: k (1/510 + 9 u) (rgba8unorm-srgb: half its widest step in linear
/// light, 0.0045, for the 1/510); rgba16float rounds every stored level to the
/// nearest half, 2^-12 at most for values below 1: k (2^-12 + 8 u). Level 0 (the base as both
/// read it): 2 u.
#[test]
fn cpu_chain_is_the_f64_cascade_within_the_bound() {
    let u = f32::EPSILON as f64 / 2.0;
    for format in Format::ALL {
        let per_level = match format {
            Format::Rgba8Unorm | Format::R8Unorm => 0.5 / 255.0 + 9.0 * u,
            // Half the widest step between sRGB codes' decodes (254 to 255: 0.0089).
            Format::Rgba8UnormSrgb => {
                0.5 * (1.0 - texsample::conventions::srgb_decode(254) as f64) + 9.0 * u
            }
            Format::Rgba16Float => 2f64.powi(-12) + 8.0 * u,
            _ => 8.0 * u,
        };
        let mut worst = vec![0.0f64; level_count(1000, 999) as usize];
        for (w, h) in SIZES {
            let tex = random_texture(format, w, h, 7);
            let chain = Cpu::new().mip_chain_2d(&tex).unwrap();
            let exact = reference::mip_chain_2d(&tex);
            assert_eq!(chain.levels().len(), exact.len());
            for (k, (l, (ew, eh, ev))) in chain.levels().iter().zip(&exact).enumerate() {
                assert_eq!((l.width(), l.height()), (*ew, *eh));
                let mut m = 0.0f64;
                for y in 0..*eh {
                    for x in 0..*ew {
                        let got = l.texel(x, y).unwrap().as_dvec4();
                        m = m.max((got - ev[(y * ew + x) as usize]).abs().max_element());
                    }
                }
                worst[k] = worst[k].max(m);
                // Level 0: the stored texels as both read them (8-bit: b * (1/255) in f32
                // against b / 255, within 2 u).
                let bound = k as f64 * per_level * 1.01 + 2.0 * u;
                assert!(
                    m <= bound,
                    "{} {w}x{h} level {k}: {m:e} > bound {bound:e}",
                    format.name()
                );
            }
        }
        let report: Vec<String> = worst
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, m)| format!("L{k} {m:.1e} (bound {:.1e})", k as f64 * per_level))
            .collect();
        println!(
            "{}: largest difference from the f64 cascade: {}",
            format.name(),
            report.join(", ")
        );
    }
}

#[test]
fn gpu_chain_equals_cpu_chain_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let mut levels = 0;
    for format in Format::ALL {
        for (w, h) in SIZES {
            let tex = random_texture(format, w, h, 11);
            let a = Cpu::new().mip_chain_2d(&tex).unwrap();
            let b = gpu.mip_chain_2d(&tex).unwrap();
            assert_eq!(a.levels().len(), b.levels().len());
            for (k, (la, lb)) in a.levels().iter().zip(b.levels()).enumerate() {
                assert_eq!((la.width(), la.height()), (lb.width(), lb.height()));
                let mut differ = 0;
                for y in 0..la.height() {
                    for x in 0..la.width() {
                        let (p, q) = (la.texel(x, y).unwrap(), lb.texel(x, y).unwrap());
                        if p.to_array().map(f32::to_bits) != q.to_array().map(f32::to_bits) {
                            differ += 1;
                        }
                    }
                }
                assert_eq!(
                    differ,
                    0,
                    "{} {w}x{h} level {k}: {differ} texels differ",
                    format.name()
                );
                levels += 1;
            }
        }
    }
    println!(
        "{levels} levels of 4 formats x {} sizes: GPU = CPU bit for bit",
        SIZES.len()
    );
}

#[test]
fn user_levels_are_checked() {
    let base = random_texture(Format::Rgba32Float, 5, 3, 2);
    let l1 = random_texture(Format::Rgba32Float, 2, 1, 3);
    let l2 = random_texture(Format::Rgba32Float, 1, 1, 4);
    let ok = MipChain2d::from_levels(vec![base.clone(), l1.clone(), l2.clone()]).unwrap();
    assert_eq!(ok.levels().len(), 3);
    assert!(
        MipChain2d::from_levels(vec![base.clone()]).is_ok(),
        "a partial chain is allowed"
    );
    let e = MipChain2d::from_levels(vec![base.clone(), l2.clone()]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::MipLevel {
                level: 1,
                expected: [2, 1, 1],
                got: [1, 1, 1],
                ..
            }
        ),
        "{e}"
    );
    println!("{e}");
    let wrong = random_texture(Format::Rgba8Unorm, 2, 1, 3);
    let e = MipChain2d::from_levels(vec![base.clone(), wrong]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::MipLevel {
                level: 1,
                got_format: Format::Rgba8Unorm,
                ..
            }
        ),
        "{e}"
    );
    let e = MipChain2d::from_levels(vec![base, l1, l2.clone(), l2]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::MipLevel {
                level: 3,
                expected: [0, 0, 0],
                ..
            }
        ),
        "{e}"
    );
    println!("{e}");
    assert!(matches!(
        MipChain2d::from_levels(vec![]),
        Err(Error::MipLevel { .. })
    ));
}
