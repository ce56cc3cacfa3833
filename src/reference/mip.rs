//! The f64 mip cascades: areas computed in f64, never quantized (the ideal the stored levels
//! of `Cpu::mip_chain_*` approximate).

use super::texel_at;
use crate::Texture2d;
use glam::DVec4;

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
