//! 3D mip chains (`kernels/mipmap3d.wgsl`, its CPU twin `src/cpu/mipmap3d.rs`, its host code
//! `src/gpu/mipmap3d.rs`) and cube-map chains (each face's 2D chain, `mipmap2d`): level sizes,
//! the CPU against the f64 cascade (`reference::mip_chain_3d`, areas in f64, never quantized)
//! within the bound derived as for 2D with one more axis, and the GPU against the CPU bit for bit.

use crate::common;

use common::*;
use glam::Vec4;
use texsample::prelude::*;
use texsample::{
    reference, Cpu, CubeFace, Error, Format, MipChain3d, MipChainCube, Texture3d, TextureCube,
};

const SIZES: [[u32; 3]; 6] = [
    [1, 1, 1],
    [2, 2, 2],
    [5, 3, 7],
    [1, 1, 9],
    [16, 9, 4],
    [33, 32, 31],
];

fn random_volume(format: Format, s: [u32; 3], seed: u64) -> Texture3d {
    let slices: Vec<_> = (0..s[2])
        .map(|z| random_texture(format, s[0], s[1], seed * 1000 + z as u64))
        .collect();
    Texture3d::from_slices(&slices).unwrap()
}

fn random_cube(format: Format, size: u32, seed: u64) -> TextureCube {
    TextureCube::from_faces(std::array::from_fn(|f| {
        random_texture(format, size, size, seed * 10 + f as u64)
    }))
    .unwrap()
}

fn texels(t: &Texture3d) -> Vec<Vec4> {
    let mut v = Vec::new();
    for z in 0..t.depth() {
        for y in 0..t.height() {
            for x in 0..t.width() {
                v.push(t.texel(x, y, z).unwrap());
            }
        }
    }
    v
}

/// Per level (values in [0, 1]): 11 roundings along any path (three weights, the texel product,
/// two adds per axis, the products with the y and z weights) for float formats, k 11 u; 8-bit
/// formats one step (1/510) and one unpack more per level; the base as read, 2 u.
#[test]
fn cpu_3d_chain_is_the_f64_cascade_within_the_bound() {
    let u = f32::EPSILON as f64 / 2.0;
    for format in Format::ALL {
        let per_level = match format {
            Format::Rgba8Unorm | Format::R8Unorm => 0.5 / 255.0 + 12.0 * u,
            // Half the widest step between sRGB codes' decodes (254 to 255: 0.0089).
            Format::Rgba8UnormSrgb => {
                0.5 * (1.0 - texsample::conventions::srgb_decode(254) as f64) + 12.0 * u
            }
            Format::Rgba16Float => 2f64.powi(-12) + 11.0 * u,
            _ => 11.0 * u,
        };
        let mut worst = 0.0f64;
        for s in SIZES {
            let tex = random_volume(format, s, 5);
            let chain = Cpu::new().mip_chain_3d(&tex).unwrap();
            let exact = reference::mip_chain_3d(&tex);
            assert_eq!(chain.levels().len(), exact.len(), "{s:?}");
            assert_eq!(exact.last().unwrap().0, [1, 1, 1]);
            for (k, (l, (es, ev))) in chain.levels().iter().zip(&exact).enumerate() {
                assert_eq!([l.width(), l.height(), l.depth()], *es);
                assert_eq!(*es, s.map(|n| (n >> k).max(1)));
                let m = texels(l)
                    .iter()
                    .zip(ev)
                    .map(|(g, e)| (g.as_dvec4() - *e).abs().max_element())
                    .fold(0.0, f64::max);
                let bound = k as f64 * per_level * 1.01 + 2.0 * u;
                assert!(
                    m <= bound,
                    "{} {s:?} level {k}: {m:e} > {bound:e}",
                    format.name()
                );
                if k > 0 {
                    worst = worst.max(m / k as f64);
                }
            }
        }
        println!(
            "{}: largest difference from the f64 cascade per level {worst:.1e} (bound {per_level:.1e} a level)",
            format.name()
        );
    }
}

#[test]
fn gpu_3d_and_cube_chains_equal_the_cpu_bit_for_bit() {
    let Some(gpu) = gpu() else { return };
    let same = |a: Vec4, b: Vec4| a.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits);
    let mut levels = 0;
    for format in Format::ALL {
        for s in SIZES {
            let tex = random_volume(format, s, 9);
            let (a, b) = (
                Cpu::new().mip_chain_3d(&tex).unwrap(),
                gpu.mip_chain_3d(&tex).unwrap(),
            );
            assert_eq!(a.levels().len(), b.levels().len());
            for (k, (la, lb)) in a.levels().iter().zip(b.levels()).enumerate() {
                let differ = texels(la)
                    .iter()
                    .zip(texels(lb))
                    .filter(|(p, q)| !same(**p, *q))
                    .count();
                assert_eq!(
                    differ,
                    0,
                    "3D {} {s:?} level {k}: {differ} differ",
                    format.name()
                );
                levels += 1;
            }
        }
        for size in [1, 6, 17] {
            let cube = random_cube(format, size, 3);
            let (a, b) = (
                Cpu::new().mip_chain_cube(&cube).unwrap(),
                gpu.mip_chain_cube(&cube).unwrap(),
            );
            assert_eq!(a.levels().len(), b.levels().len());
            for (la, lb) in a.levels().iter().zip(b.levels()) {
                for f in CubeFace::ALL {
                    let (fa, fb) = (la.face(f), lb.face(f));
                    for y in 0..fa.height() {
                        for x in 0..fa.width() {
                            assert!(same(fa.texel(x, y).unwrap(), fb.texel(x, y).unwrap()));
                        }
                    }
                }
                levels += 1;
            }
        }
    }
    println!("{levels} 3D and cube levels, 4 formats: GPU = CPU bit for bit");
}

/// Each cube level is its faces' 2D levels: sizes max(1, size >> k), every face filtered alone.
#[test]
fn cube_levels_are_the_faces_own_chains() {
    let cube = random_cube(Format::Rgba32Float, 13, 4);
    let chain = Cpu::new().mip_chain_cube(&cube).unwrap();
    assert_eq!(chain.levels().len(), 4);
    for f in CubeFace::ALL {
        let own = Cpu::new().mip_chain_2d(cube.face(f)).unwrap();
        for (k, l) in chain.levels().iter().enumerate() {
            assert_eq!(l.size(), (13u32 >> k).max(1));
            let (a, b) = (l.face(f), &own.levels()[k]);
            for y in 0..a.height() {
                for x in 0..a.width() {
                    assert_eq!(a.texel(x, y), b.texel(x, y));
                }
            }
        }
    }
}

#[test]
fn user_levels_are_checked() {
    let v = |s: [u32; 3]| random_volume(Format::R32Float, s, 1);
    assert!(MipChain3d::from_levels(vec![v([5, 3, 7]), v([2, 1, 3]), v([1, 1, 1])]).is_ok());
    let e = MipChain3d::from_levels(vec![v([5, 3, 7]), v([2, 1, 1])]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::MipLevel {
                level: 1,
                expected: [2, 1, 3],
                got: [2, 1, 1],
                ..
            }
        ),
        "{e}"
    );
    println!("{e}");
    let c = |n: u32| random_cube(Format::Rgba8Unorm, n, 2);
    assert!(MipChainCube::from_levels(vec![c(8), c(4), c(2), c(1)]).is_ok());
    let e = MipChainCube::from_levels(vec![c(8), c(2)]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::MipLevel {
                level: 1,
                expected: [4, 4, 1],
                ..
            }
        ),
        "{e}"
    );
    println!("{e}");
}
