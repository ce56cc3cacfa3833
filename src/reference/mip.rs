//! The f64 mip cascades: areas computed in f64, never quantized (the ideal the stored levels
//! of `Cpu::mip_chain_*` approximate).

use super::texel_at;
use crate::Texture2d;
use glam::DVec4;
use rayon::prelude::*;

/// The weights of a box filter from `n` texels to `m`, from the areas themselves: destination
/// texel i covers [i n / m, (i + 1) n / m) and source texel j weighs its overlap with that
/// interval over the interval's width (computed in f64, independently of the integer table of
/// `kernels::mipmap2d::axis_taps`).
fn box_weights(n: u32, m: u32) -> Vec<Vec<(usize, f64)>> {
    (0..m)
        .map(|i| {
            let a = i as f64 * n as f64 / m as f64;
            let b = (i + 1) as f64 * n as f64 / m as f64;
            (a.floor() as usize..(b.ceil() as usize).min(n as usize))
                .filter_map(|j| {
                    let o = b.min(j as f64 + 1.0) - a.max(j as f64);
                    (o > 1e-12).then_some((j, o / (b - a)))
                })
                .collect()
        })
        .collect()
}

/// The f64 mip cascade of a 2D texture: level 0 is the stored texels (unpacked exactly), each
/// next level (`max(1, side / 2)` per axis) the area-weighted box filter of the one above, in f64
/// and never quantized (the ideal the stored levels approximate). Levels as (width, height,
/// texels row-major).
pub fn mip_chain_2d(tex: &Texture2d) -> Vec<(u32, u32, Vec<DVec4>)> {
    let (mut w, mut h) = (tex.width(), tex.height());
    let cur: Vec<DVec4> = (0..w as usize * h as usize)
        .map(|i| texel_at(&tex.texels, i))
        .collect();
    let mut out = vec![(w, h, cur)];
    while w > 1 || h > 1 {
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let (wx, wy) = (box_weights(w, nw), box_weights(h, nh));
        let cur = &out.last().expect("level 0 is there").2;
        let mut next = vec![DVec4::ZERO; nw as usize * nh as usize];
        for (y, ty) in wy.iter().enumerate() {
            for (x, tx) in wx.iter().enumerate() {
                let mut s = DVec4::ZERO;
                for &(j, b) in ty {
                    for &(i, a) in tx {
                        s += cur[j * w as usize + i] * (a * b);
                    }
                }
                next[y * nw as usize + x] = s;
            }
        }
        out.push((nw, nh, next));
        (w, h) = (nw, nh);
    }
    out
}

/// The f64 mip cascade of a 3D texture, as [`mip_chain_2d`] on three axes: levels as
/// ([width, height, depth], texels x fastest).
pub fn mip_chain_3d(tex: &crate::Texture3d) -> Vec<([u32; 3], Vec<DVec4>)> {
    let mut size = [tex.width(), tex.height(), tex.depth()];
    let n = size.iter().map(|&s| s as usize).product::<usize>();
    let mut out = vec![(
        size,
        (0..n).map(|i| texel_at(&tex.texels, i)).collect::<Vec<_>>(),
    )];
    while size.iter().any(|&s| s > 1) {
        let next_size = size.map(|s| (s / 2).max(1));
        let [wx, wy, wz] = [0, 1, 2].map(|a| box_weights(size[a], next_size[a]));
        let cur = &out.last().expect("level 0 is there").1;
        let (w, h) = (size[0] as usize, size[1] as usize);
        let mut next = Vec::with_capacity(next_size.iter().map(|&s| s as usize).product());
        for tz in &wz {
            for ty in &wy {
                for tx in &wx {
                    let mut s = DVec4::ZERO;
                    for &(k, c) in tz {
                        for &(j, b) in ty {
                            for &(i, a) in tx {
                                s += cur[(k * h + j) * w + i] * (a * b * c);
                            }
                        }
                    }
                    next.push(s);
                }
            }
        }
        out.push((next_size, next));
        size = next_size;
    }
    out
}

/// The f64 prefiltered environment of a cube map (`kernels::cube_prefilter`'s lobe with the
/// same integer exponent, no cone: every texel of the base weighs in), written from the
/// formulas with no table shared with the f32 path: level 0 the base's texels, level k the
/// normalized sum of texel * max(0, d . l)^p * omega. Levels as (side, texels face by face, rows
/// top to bottom).
pub fn prefilter_cube(base: &crate::TextureCube) -> Vec<(u32, Vec<DVec4>)> {
    use crate::conventions::{face_dir, power};
    use glam::DVec3;
    let n = base.size();
    let levels = crate::conventions::level_count(n, n);
    let texels: Vec<DVec4> = crate::CubeFace::ALL
        .iter()
        .flat_map(|&f| {
            let t = base.face(f);
            (0..n * n).map(move |i| texel_at(&t.texels, i as usize))
        })
        .collect();
    // Center direction and solid angle of each texel of a side-m level, in f64.
    let geometry = |m: u32| -> Vec<(DVec3, f64)> {
        let mut g = Vec::new();
        for f in 0..6 {
            for y in 0..m {
                for x in 0..m {
                    let c = |i: u32, e: f64| (i as f64 + e) * 2.0 / m as f64 - 1.0;
                    let d = face_dir(f, c(x, 0.5), c(y, 0.5)).normalize();
                    // The solid angle by numerical integration of dA / (1 + s^2 + t^2)^(3/2)
                    // over the texel's square (16 x 16 midpoints), independent of the closed
                    // form.
                    let (mut omega, k) = (0.0, 16);
                    let h = 2.0 / m as f64 / k as f64;
                    for j in 0..k {
                        for i in 0..k {
                            let s = c(x, 0.0) + (i as f64 + 0.5) * h;
                            let t = c(y, 0.0) + (j as f64 + 0.5) * h;
                            omega += h * h / (1.0 + s * s + t * t).powf(1.5);
                        }
                    }
                    g.push((d, omega));
                }
            }
        }
        g
    };
    let src = geometry(n);
    let mut out = vec![(n, texels.clone())];
    for k in 1..levels {
        let m = (n >> k).max(1);
        let p = power(k, levels) as i32;
        let dst = geometry(m);
        let level = dst
            .par_iter()
            .map(|(d, _)| {
                let (mut acc, mut wsum) = (DVec4::ZERO, 0.0);
                for ((l, omega), t) in src.iter().zip(&texels) {
                    let c = d.dot(*l);
                    if c > 0.0 {
                        let w = c.powi(p) * omega;
                        acc += *t * w;
                        wsum += w;
                    }
                }
                acc / wsum
            })
            .collect();
        out.push((m, level));
    }
    out
}
