//! The CPU twin of `kernels/mipmap3d.wgsl`: one level of a 3D mip chain from the level above
//! it, the same steps in the same order, reading the same tap table (`kernels::mipmap3d`).

use super::tasks::indexed_tasks;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::mipmap3d::{level_count_3d, Mipmap3d};
use crate::{MipChain3d, Texture3d};
use glam::Vec4;

/// One destination texel, as `filtered` in the WGSL. A volume is `depth * height` rows of the
/// loader: texel (x, y, z) is row `z * height + y`.
#[inline(always)]
fn filtered(t: &impl LoadTexel, d: &Mipmap3d, x: usize, y: usize, z: usize) -> Vec4 {
    let [w, h, _] = d.dst_size().map(|s| s as usize);
    let src_h = d.uniforms.src[1];
    let (tx, ty, tz) = (&d.taps[x], &d.taps[w + y], &d.taps[w + h + z]);
    let mut acc = Vec4::ZERO;
    for kz in 0..tz.count as usize {
        let mut plane = Vec4::ZERO;
        for ky in 0..ty.count as usize {
            let mut row = Vec4::ZERO;
            let r = (tz.start + kz as i32) * src_h + ty.start + ky as i32;
            for kx in 0..tx.count as usize {
                row += t.load_texel(tx.start + kx as i32, r) * tx.w[kx];
            }
            plane += row * ty.w[ky];
        }
        acc += plane * tz.w[kz];
    }
    acc
}

/// The filtered RGBA f32 values of the level below `src` (x fastest), rows in parallel.
pub(crate) fn level(src: &Texture3d, d: &Mipmap3d) -> Vec<Vec4> {
    let [w, h, depth] = d.dst_size().map(|s| s as usize);
    let mut out = vec![Vec4::ZERO; w * h * depth];
    with_loader!(&src.texels, src.width() as usize, |t| {
        indexed_tasks(&mut out, w, &|r, row| {
            let (y, z) = (r % h, r / h);
            for (x, o) in row.iter_mut().enumerate() {
                *o = filtered(t, d, x, y, z);
            }
        })
    });
    out
}

/// The full chain of `base`, each level from the one above, stored in the base's format.
pub(crate) fn mip_chain_3d(base: &Texture3d) -> MipChain3d {
    let mut levels = vec![base.clone()];
    for _ in 1..level_count_3d([base.width(), base.height(), base.depth()]) {
        let src = levels.last().expect("the base is there");
        let d = Mipmap3d::new(src.format(), [src.width(), src.height(), src.depth()]);
        let v = level(src, &d);
        levels.push(Texture3d::from_filtered(src.format(), d.dst_size(), &v));
    }
    MipChain3d::from_built(levels)
}
