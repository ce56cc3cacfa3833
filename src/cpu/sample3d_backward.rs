//! The CPU twin of `kernels/sample3d_backward.wgsl`: the backward pass of the 3D lookup, the
//! same steps in the same order (the coordinate math is the forward's own `prepare3`); the
//! accumulation is `backward_common.rs`'s.

use super::backward_common::{accumulate, gdot, Acc, Layout};
use super::common::*;
use super::sample3d::{prepare3, texel_or_border3, Params3};
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample3d_backward::Sample3dBackward;
use crate::{Grad3d, Texture3d};
use glam::{Vec3, Vec4};

#[inline(always)]
fn tap3(acc: &mut Acc<'_>, p: &Params3, x: i32, y: i32, z: i32, w: f32, g: Vec4) {
    let texel =
        (x >= 0 && y >= 0 && z >= 0).then(|| ((z * p.size[1] + y) * p.size[0] + x) as usize);
    acc.tap(texel, w, g);
}

/// One query, as `backward` in the WGSL.
#[inline(always)]
fn backward<const FILTER: u32>(
    p: &Params3,
    coords: bool,
    t: &impl LoadTexel,
    acc: &mut Acc<'_>,
    q: Vec3,
    g: Vec4,
) -> Vec3 {
    let r = prepare3::<FILTER>(p, q);
    if r.done.is_some() {
        tap3(acc, p, -1, -1, -1, 1.0, g);
        return Vec3::ZERO;
    }
    let [x0, x1, y0, y1, z0, z1] = r.i;
    if FILTER == FILTER_NEAREST {
        tap3(acc, p, x0, y0, z0, 1.0, g);
        return Vec3::ZERO;
    }
    let [a, b, c] = r.w;
    let w00 = (1.0 - a) * (1.0 - b);
    let w01 = (1.0 - a) * b;
    let w10 = a * (1.0 - b);
    let w11 = a * b;
    tap3(acc, p, x0, y0, z0, w00 * (1.0 - c), g);
    tap3(acc, p, x0, y1, z0, w01 * (1.0 - c), g);
    tap3(acc, p, x1, y0, z0, w10 * (1.0 - c), g);
    tap3(acc, p, x1, y1, z0, w11 * (1.0 - c), g);
    tap3(acc, p, x0, y0, z1, w00 * c, g);
    tap3(acc, p, x0, y1, z1, w01 * c, g);
    tap3(acc, p, x1, y0, z1, w10 * c, g);
    tap3(acc, p, x1, y1, z1, w11 * c, g);
    if !coords {
        return Vec3::ZERO;
    }
    let l = |x, y, z| texel_or_border3(p, t, x, y, z);
    let (f00, f10, f01, f11) = (l(x0, y0, z0), l(x1, y0, z0), l(x0, y1, z0), l(x1, y1, z0));
    let (k00, k10, k01, k11) = (l(x0, y0, z1), l(x1, y0, z1), l(x0, y1, z1), l(x1, y1, z1));
    let fdx = (f10 - f00) * (1.0 - b) + (f11 - f01) * b;
    let kdx = (k10 - k00) * (1.0 - b) + (k11 - k01) * b;
    let fdy = (f01 - f00) * (1.0 - a) + (f11 - f10) * a;
    let kdy = (k01 - k00) * (1.0 - a) + (k11 - k10) * a;
    let dx = fdx * (1.0 - c) + kdx * c;
    let dy = fdy * (1.0 - c) + kdy * c;
    let dz = bilerp(k00, k10, k01, k11, a, b) - bilerp(f00, f10, f01, f11, a, b);
    let ch = acc.channels;
    let su = gdot(ch, g, dx) * p.size[0] as f32;
    let sv = gdot(ch, g, dy) * p.size[1] as f32;
    let sw = gdot(ch, g, dz) * p.size[2] as f32;
    if p.use_matrix {
        let [m0, m1, m2, _] = p.m;
        return Vec3::new(
            m0.x * su + m0.y * sv + m0.z * sw,
            m1.x * su + m1.y * sv + m1.z * sw,
            m2.x * su + m2.y * sv + m2.z * sw,
        );
    }
    Vec3::new(su, sv, sw)
}

/// The backward pass of `d.lookup` over `queries` with upstream gradients `grads` (checked by
/// the caller). `private_bytes`: as `backward_common::Layout`.
pub(crate) fn backward_3d(
    tex: &Texture3d,
    d: &Sample3dBackward,
    queries: &[Vec3],
    grads: &[f32],
    private_bytes: usize,
) -> Grad3d {
    let channels = tex.format().channels();
    let p = Params3::new(&d.lookup);
    let l = Layout {
        slots: d.slots(),
        channels,
        shift: d.uniforms.shift,
        private_bytes,
    };
    let coords = d.key.coords;
    let mut dq = if coords {
        vec![Vec3::ZERO; queries.len()]
    } else {
        Vec::new()
    };
    let w = tex.width() as usize;
    let sums = with_loader!(&tex.texels, w, |t| {
        if p.filter == FILTER_NEAREST {
            accumulate(l, queries, grads, &mut dq, |acc, q, g| {
                backward::<FILTER_NEAREST>(&p, coords, t, acc, q, g)
            })
        } else {
            accumulate(l, queries, grads, &mut dq, |acc, q, g| {
                backward::<FILTER_LINEAR>(&p, coords, t, acc, q, g)
            })
        }
    });
    Grad3d::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}
