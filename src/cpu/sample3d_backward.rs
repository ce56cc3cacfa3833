//! The CPU twin of `kernels/sample3d_backward.wgsl`: the backward pass of the 3D lookup, the
//! same steps in the same order (the coordinate math is the forward's own `prepare3`); the
//! accumulation is `backward_common.rs`'s.

use super::backward_common::{accumulate, gdot, Acc, Layout};
use super::common::*;
use super::sample3d::{coords3, prepare3, texel_or_border3, tricubic_with, Params3};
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

/// The cubic filters, as `backward_cubic` in the WGSL (the query after the matrix).
#[inline(always)]
fn backward_cubic<const FILTER: u32>(
    p: &Params3,
    coords: bool,
    t: &impl LoadTexel,
    acc: &mut Acc<'_>,
    q: Vec3,
    g: Vec4,
) -> Vec3 {
    let ax = axis_cubic(q.x, p.size[0], p.wrap[0], p.weight_bits);
    let ay = axis_cubic(q.y, p.size[1], p.wrap[1], p.weight_bits);
    let az = axis_cubic(q.z, p.size[2], p.wrap[2], p.weight_bits);
    let w = [ax.t, ay.t, az.t].map(|t| cubic_weights(t, FILTER, ONE_SIXTH));
    for k in 0..4 {
        for j in 0..4 {
            for i in 0..4 {
                let wt = (w[0][i] * w[1][j]) * w[2][k];
                tap3(acc, p, ax.i[i], ay.i[j], az.i[k], wt, g);
            }
        }
    }
    if !coords {
        return Vec3::ZERO;
    }
    let s = [ax.t, ay.t, az.t].map(|t| cubic_slopes(t, FILTER));
    let idx = [ax.i, ay.i, az.i];
    let dx = tricubic_with(p, t, idx, [s[0], w[1], w[2]]);
    let dy = tricubic_with(p, t, idx, [w[0], s[1], w[2]]);
    let dz = tricubic_with(p, t, idx, [w[0], w[1], s[2]]);
    let ch = acc.channels;
    let su = gdot(ch, g, dx) * p.size[0] as f32;
    let sv = gdot(ch, g, dy) * p.size[1] as f32;
    let sw = gdot(ch, g, dz) * p.size[2] as f32;
    project(p, Vec3::new(su, sv, sw))
}

/// d/dq = M^T (d/du, d/dv, d/dw) when there is a matrix.
#[inline(always)]
fn project(p: &Params3, s: Vec3) -> Vec3 {
    if p.use_matrix {
        let [m0, m1, m2, _] = p.m;
        return Vec3::new(
            m0.x * s.x + m0.y * s.y + m0.z * s.z,
            m1.x * s.x + m1.y * s.y + m1.z * s.z,
            m2.x * s.x + m2.y * s.y + m2.z * s.z,
        );
    }
    s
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
    if FILTER >= FILTER_CUBIC_BSPLINE {
        let Some(q) = coords3(p, q) else {
            tap3(acc, p, -1, -1, -1, 1.0, g);
            return Vec3::ZERO;
        };
        return backward_cubic::<FILTER>(p, coords, t, acc, q, g);
    }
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
    project(p, Vec3::new(su, sv, sw))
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
    macro_rules! run {
        ($t:expr, $f:ident) => {
            accumulate(l, queries, grads, &mut dq, |acc, q, g| {
                backward::<$f>(&p, coords, $t, acc, q, g)
            })
        };
    }
    let sums = with_loader!(&tex.texels, w, |t| match p.filter {
        FILTER_NEAREST => run!(t, FILTER_NEAREST),
        FILTER_LINEAR => run!(t, FILTER_LINEAR),
        FILTER_CUBIC_BSPLINE => run!(t, FILTER_CUBIC_BSPLINE),
        FILTER_CATMULL_ROM => run!(t, FILTER_CATMULL_ROM),
        _ => run!(t, FILTER_CUBIC_A75),
    });
    Grad3d::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}
