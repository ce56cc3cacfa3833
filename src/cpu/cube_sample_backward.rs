//! The CPU twin of `kernels/cube_sample_backward.wgsl`: the backward pass of the cube lookup
//! (level 0), the same steps in the same order; the accumulation is `backward_common.rs`'s.

use super::backward_common::{accumulate, gdot, Acc, Layout};
use super::common::*;
use super::cube_sample::{load_face_texel, with_faces, Faces};
use super::texel::LoadTexel;
use crate::kernels::cube_sample_backward::CubeSampleBackward;
use crate::{GradCube, TextureCube};
use glam::{Vec3, Vec4};

/// As `tap` in the WGSL.
#[inline(always)]
fn tap(acc: &mut Acc<'_>, n: i32, p: FaceTexel, w: f32, g: Vec4) {
    let texel = (p.face != CUBE_NONE)
        .then(|| ((p.face as usize * n as usize + p.y as usize) * n as usize) + p.x as usize);
    acc.tap(texel, w, g);
}

/// d/dd from the gradient (gs, gt) in the face's (s, t) (the GPU's host calls this too): with
/// the face's axes (major: ma = d . major > 0; sa, ta: sc = d . sa, tc = d . ta, each a unit
/// axis with a sign), s = (sc / ma + 1) / 2 gives ds/dd = (sa - (sc / ma) major) / (2 ma), and t
/// alike. The axes' components are 0 or +-1, one non-zero a component: the dot products and the
/// sum are exact, whatever the order. `d` flushed as `cube_face` flushes it.
#[inline(always)]
pub(crate) fn through_face(face: u32, d: Vec3, gs: f32, gt: f32) -> Vec3 {
    let major = cube_dir(face, 0.0, 0.0);
    let sa = cube_dir(face, 1.0, 0.0) - major;
    let ta = cube_dir(face, 0.0, 1.0) - major;
    let dot = |a: Vec3, b: Vec3| a.x * b.x + a.y * b.y + a.z * b.z;
    let ma = dot(d, major);
    let gsc = (gs * 0.5) / ma;
    let gtc = (gt * 0.5) / ma;
    let gma = -(gsc * (dot(d, sa) / ma) + gtc * (dot(d, ta) / ma));
    sa * gsc + ta * gtc + major * gma
}

/// As `blend_slopes` in the WGSL.
#[inline(always)]
fn blend_slopes(ch: usize, n: i32, v: &[Vec4; 4], a: f32, b: f32, g: Vec4) -> (f32, f32) {
    let dx = (v[1] - v[0]) * (1.0 - b) + (v[3] - v[2]) * b;
    let dy = (v[2] - v[0]) * (1.0 - a) + (v[3] - v[1]) * a;
    (gdot(ch, g, dx) * n as f32, gdot(ch, g, dy) * n as f32)
}

/// One direction: `cube_face` (the GPU's host makes it), `backward` of the WGSL, then
/// `through_face` (the GPU's host again).
#[inline(always)]
fn backward_dir<const FILTER: u32, const SEAMLESS: bool, T: LoadTexel>(
    f: &Faces<T>,
    coords: bool,
    acc: &mut Acc<'_>,
    d_in: Vec3,
    g: Vec4,
) -> Vec3 {
    let c = cube_face(d_in);
    let (gs, gt) = backward::<FILTER, SEAMLESS, T>(f, coords, acc, c, g);
    if c.face == CUBE_NONE || !coords || FILTER == FILTER_NEAREST {
        return Vec3::ZERO;
    }
    through_face(c.face, flushed(d_in), gs, gt)
}

/// `d` with subnormal components flushed, as `cube_face` reads it.
#[inline(always)]
pub(crate) fn flushed(d: Vec3) -> Vec3 {
    Vec3::new(
        flush_subnormal(d.x),
        flush_subnormal(d.y),
        flush_subnormal(d.z),
    )
}

/// One query's face coordinates, as `backward` in the WGSL: (d/ds, d/dt).
#[inline(always)]
fn backward<const FILTER: u32, const SEAMLESS: bool, T: LoadTexel>(
    f: &Faces<T>,
    coords: bool,
    acc: &mut Acc<'_>,
    c: CubeCoord,
    g: Vec4,
) -> (f32, f32) {
    let n = f.n;
    let none = FaceTexel {
        face: CUBE_NONE,
        x: 0,
        y: 0,
    };
    if c.face == CUBE_NONE {
        tap(acc, n, none, 1.0, g);
        return (0.0, 0.0);
    }
    if FILTER == FILTER_NEAREST {
        let p = FaceTexel {
            face: c.face,
            x: axis_nearest(c.s, n, WRAP_CLAMP),
            y: axis_nearest(c.t, n, WRAP_CLAMP),
        };
        tap(acc, n, p, 1.0, g);
        return (0.0, 0.0);
    }
    let mut p = [none; 4];
    let (a, b);
    let mut corner = None;
    if SEAMLESS {
        let px = texel_pos(c.s, n, FIX_HALF);
        let py = texel_pos(c.t, n, FIX_HALF);
        a = weight(px.frac, WEIGHT_BITS_MAX);
        b = weight(py.frac, WEIGHT_BITS_MAX);
        let (xs, ys) = ([px.i, px.i + 1], [py.i, py.i + 1]);
        let outside = |i: i32| i < 0 || i >= n;
        for (k, pk) in p.iter_mut().enumerate() {
            let (x, y) = (xs[k & 1], ys[k >> 1]);
            if outside(x) && outside(y) {
                corner = Some(k);
            } else {
                *pk = seamless_at(x, y, c.face, n);
            }
        }
    } else {
        let ax = axis_linear(c.s, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
        let ay = axis_linear(c.t, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
        (a, b) = (ax.w, ay.w);
        let at = |x, y| FaceTexel { face: c.face, x, y };
        p = [
            at(ax.i0, ay.i0),
            at(ax.i1, ay.i0),
            at(ax.i0, ay.i1),
            at(ax.i1, ay.i1),
        ];
    }
    // The forward blend's weights, the same f32 products (common.rs's bilerp).
    let w = [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b];
    let others = |k: &usize| Some(*k) != corner;
    for k in (0..4).filter(others) {
        tap(acc, n, p[k], w[k], g);
    }
    if let Some(c) = corner {
        let third = w[c] * 0.33333334;
        for k in (0..4).filter(others) {
            tap(acc, n, p[k], third, g);
        }
    }
    if !coords {
        return (0.0, 0.0);
    }
    let mut v = [Vec4::ZERO; 4];
    for k in (0..4).filter(others) {
        v[k] = load_face_texel(f, p[k].x, p[k].y, p[k].face);
    }
    if let Some(c) = corner {
        let mut sum = Vec4::ZERO;
        for k in (0..4).filter(others) {
            sum += v[k];
        }
        v[c] = sum * 0.33333334;
    }
    blend_slopes(acc.channels, n, &v, a, b, g)
}

/// The backward pass of `d.lookup` over directions `dirs` with upstream gradients `grads`
/// (`channels` a direction; checked by the caller). `private_bytes`: as
/// `backward_common::Layout`.
pub(crate) fn backward_cube(
    cube: &TextureCube,
    d: &CubeSampleBackward,
    dirs: &[Vec3],
    grads: &[f32],
    private_bytes: usize,
) -> GradCube {
    let channels = cube.format().channels();
    let l = Layout {
        slots: d.slots(),
        channels,
        shift: d.uniforms.shift,
        private_bytes,
    };
    let coords = d.key.coords;
    let mut dq = if coords {
        vec![Vec3::ZERO; dirs.len()]
    } else {
        Vec::new()
    };
    macro_rules! run {
        ($f:expr, $filter:ident, $seamless:expr) => {
            accumulate(l, dirs, grads, &mut dq, |acc, q, g| {
                backward_dir::<$filter, $seamless, _>($f, coords, acc, q, g)
            })
        };
    }
    let (filter, seamless) = (d.key.lookup.filter as u32, d.key.lookup.seamless);
    let sums = with_faces!(cube, |f| match (filter, seamless) {
        (FILTER_NEAREST, _) => run!(f, FILTER_NEAREST, false),
        (_, false) => run!(f, FILTER_LINEAR, false),
        (_, true) => run!(f, FILTER_LINEAR, true),
    });
    GradCube::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}
