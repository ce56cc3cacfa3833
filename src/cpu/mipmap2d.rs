//! The CPU twin of `kernels/mipmap2d.wgsl`: one level of a 2D mip chain from the level above it,
//! the same steps in the same order, reading the same tap table (`kernels::mipmap2d`).

use super::tasks::indexed_tasks;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::mipmap2d::{level_count, Mipmap2d};
use crate::{MipChain2d, MipChainCube, Texture2d, TextureCube};
use glam::Vec4;

/// One destination texel, as `filtered` in the WGSL: rows of taps along x, weighted along y.
#[inline(always)]
fn filtered(t: &impl LoadTexel, d: &Mipmap2d, x: usize, y: usize) -> Vec4 {
    let w = d.uniforms.dst[0] as usize;
    let (tx, ty) = (&d.taps[x], &d.taps[w + y]);
    let mut acc = Vec4::ZERO;
    for ky in 0..ty.count as usize {
        let mut row = Vec4::ZERO;
        for kx in 0..tx.count as usize {
            row += t.load_texel(tx.start + kx as i32, ty.start + ky as i32) * tx.w[kx];
        }
        acc += row * ty.w[ky];
    }
    acc
}

/// The filtered RGBA f32 values of the level below `src` (row-major), rows in parallel.
pub(crate) fn level(src: &Texture2d, d: &Mipmap2d) -> Vec<Vec4> {
    let w = d.uniforms.dst[0] as usize;
    let h = d.uniforms.dst[1] as usize;
    let mut out = vec![Vec4::ZERO; w * h];
    with_loader!(&src.texels, src.width() as usize, |t| {
        indexed_tasks(&mut out, w, &|y, row| {
            for (x, o) in row.iter_mut().enumerate() {
                *o = filtered(t, d, x, y);
            }
        })
    });
    out
}

/// The full chain of `base`, each level from the one above, stored in the base's format.
pub(crate) fn mip_chain_2d(base: &Texture2d) -> MipChain2d {
    let mut levels = vec![base.clone()];
    for _ in 1..level_count(base.width(), base.height()) {
        let src = levels.last().expect("the base is there");
        let d = Mipmap2d::new(src.format(), src.width(), src.height());
        let v = level(src, &d);
        let [w, h] = d.uniforms.dst.map(|s| s as u32);
        levels.push(Texture2d::from_filtered(src.format(), w, h, &v));
    }
    MipChain2d::from_built(levels)
}

/// The adjoint of [`mip_chain_2d`] (linear in the base for the f32 formats; the other formats'
/// rounding of each level is passed straight through): the gradients of every level of a
/// `width x height` chain (`channels` a texel, the levels one after another, as the mip-mapped
/// backward pass returns them) summed down into the base's. Coarsest level first, each level's
/// gradient scattered through the same tap table onto the level above it, in f64 and in one
/// fixed order (deterministic; one rounding to f32 at the end).
pub(crate) fn mip_chain_2d_backward(
    width: u32,
    height: u32,
    channels: usize,
    grads: &[f32],
) -> Vec<f32> {
    use crate::kernels::mipmap2d::level_size;
    let levels = level_count(width, height);
    let sizes: Vec<[usize; 2]> = (0..levels)
        .map(|k| {
            [
                level_size(width, k) as usize,
                level_size(height, k) as usize,
            ]
        })
        .collect();
    let mut starts = vec![0usize];
    for s in &sizes {
        starts.push(starts.last().unwrap() + s[0] * s[1] * channels);
    }
    let mut g: Vec<f64> = grads.iter().map(|&v| v as f64).collect();
    for k in (1..levels as usize).rev() {
        let [sw, sh] = sizes[k - 1];
        let [dw, dh] = sizes[k];
        let d = Mipmap2d::new(crate::Format::R32Float, sw as u32, sh as u32);
        let (src, dst) = g.split_at_mut(starts[k]);
        let src = &mut src[starts[k - 1]..];
        for y in 0..dh {
            let ty = &d.taps[dw + y];
            for x in 0..dw {
                let tx = &d.taps[x];
                let at = (y * dw + x) * channels;
                for ky in 0..ty.count as usize {
                    for kx in 0..tx.count as usize {
                        let w = tx.w[kx] as f64 * ty.w[ky] as f64;
                        let (sx, sy) = (tx.start as usize + kx, ty.start as usize + ky);
                        let to = (sy * sw + sx) * channels;
                        for c in 0..channels {
                            src[to + c] += w * dst[at + c];
                        }
                    }
                }
            }
        }
    }
    g[..starts[1]].iter().map(|&v| v as f32).collect()
}

/// The chain of a cube map: each face's 2D chain (no filtering across the face edges).
pub(crate) fn mip_chain_cube(base: &TextureCube) -> MipChainCube {
    MipChainCube::from_faces(crate::CubeFace::ALL.map(|f| mip_chain_2d(base.face(f))))
}
