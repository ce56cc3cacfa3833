//! The CPU twin of `kernels/cube_sample_backward.wgsl`: the backward pass of the cube lookup
//! (level 0, or by lod in a chain), the same steps in the same order; the accumulation is
//! `backward_common.rs`'s.

use super::backward_common::{accumulate, gdot, Acc, Layout};
use super::common::*;
use super::cube_sample::{load_face_texel, with_cube_levels, Faces};
use super::texel::LoadTexel;
use crate::kernels::cube_sample_backward::CubeSampleBackward;
use crate::{GradCube, MipChainCube, TextureCube};
use glam::{Vec3, Vec4};

/// As `tap` in the WGSL: texel p of a level of n texels a side whose first texel is `offset`.
#[inline(always)]
fn tap(acc: &mut Acc<'_>, n: i32, offset: usize, p: FaceTexel, w: f32, g: Vec4) {
    let texel = (p.face != CUBE_NONE).then(|| {
        offset + ((p.face as usize * n as usize + p.y as usize) * n as usize) + p.x as usize
    });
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

/// What one pass reads: every level's faces (one without mips), their first texels, the lod's
/// switches.
pub(crate) struct Levels<'a, T: LoadTexel> {
    faces: &'a [Faces<T>],
    offsets: Vec<usize>,
    mips: bool,
    mip_filter: u32,
    coords: bool,
}

/// The lod the kernel receives for a query's w (the GPU's host makes it): `lod_fixed`, clamped
/// to the chain; 0 without mips (as cube_sample.wgsl's `cube_sample`).
#[inline(always)]
pub(crate) fn query_lod(mips: bool, levels: usize, w: f32) -> i32 {
    if !mips {
        return 0;
    }
    lod_fixed(w).max(0).min((levels as i32 - 1) * LOD_ONE)
}

/// One query (a direction, and its lod in w with mips): `cube_face` and `query_lod` (the GPU's
/// host makes both), `backward` of the WGSL, then `through_face` (the GPU's host again).
#[inline(always)]
fn backward_dir<const FILTER: u32, const SEAMLESS: bool, T: LoadTexel>(
    l: &Levels<'_, T>,
    acc: &mut Acc<'_>,
    q: Vec4,
    g: Vec4,
) -> Vec3 {
    let d_in = q.truncate();
    let c = cube_face(d_in);
    let lod = query_lod(l.mips, l.faces.len(), q.w);
    let (gs, gt) = backward::<FILTER, SEAMLESS, T>(l, acc, c, lod, g);
    if c.face == CUBE_NONE || !l.coords || FILTER == FILTER_NEAREST {
        return Vec3::ZERO;
    }
    through_face(c.face, flushed(d_in), gs, gt)
}

/// As `backward` in the WGSL: the none color, one level, or two blended by the lod's fraction.
#[inline(always)]
fn backward<const FILTER: u32, const SEAMLESS: bool, T: LoadTexel>(
    l: &Levels<'_, T>,
    acc: &mut Acc<'_>,
    c: CubeCoord,
    lod: i32,
    g: Vec4,
) -> (f32, f32) {
    if c.face == CUBE_NONE {
        let none = FaceTexel {
            face: CUBE_NONE,
            x: 0,
            y: 0,
        };
        tap(acc, 1, 0, none, 1.0, g);
        return (0.0, 0.0);
    }
    let level = |acc: &mut Acc<'_>, k: i32, lw: f32| {
        let k = k as usize;
        backward_level::<FILTER, SEAMLESS, T>(&l.faces[k], l.offsets[k], l.coords, acc, c, lw, g)
    };
    if !l.mips {
        return level(acc, 0, 1.0);
    }
    let m = mip_pick(lod, l.mip_filter);
    if m.t == 0.0 {
        return level(acc, m.level, 1.0);
    }
    let da = level(acc, m.level, 1.0 - m.t);
    let db = level(acc, m.level + 1, m.t);
    (da.0 + (db.0 - da.0) * m.t, da.1 + (db.1 - da.1) * m.t)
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

/// One level's lookup of face coordinates `c` (a face was selected) with weight `lw`, as
/// `backward_level` in the WGSL: its taps and (d/ds, d/dt).
#[inline(always)]
fn backward_level<const FILTER: u32, const SEAMLESS: bool, T: LoadTexel>(
    f: &Faces<T>,
    offset: usize,
    coords: bool,
    acc: &mut Acc<'_>,
    c: CubeCoord,
    lw: f32,
    g: Vec4,
) -> (f32, f32) {
    let n = f.n;
    let none = FaceTexel {
        face: CUBE_NONE,
        x: 0,
        y: 0,
    };
    if FILTER == FILTER_NEAREST {
        let p = FaceTexel {
            face: c.face,
            x: axis_nearest(c.s, n, WRAP_CLAMP),
            y: axis_nearest(c.t, n, WRAP_CLAMP),
        };
        tap(acc, n, offset, p, lw, g);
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
    // The forward blend's weights, the same f32 products (common.rs's bilerp), times lw.
    let w = [
        ((1.0 - a) * (1.0 - b)) * lw,
        (a * (1.0 - b)) * lw,
        ((1.0 - a) * b) * lw,
        (a * b) * lw,
    ];
    let others = |k: &usize| Some(*k) != corner;
    for k in (0..4).filter(others) {
        tap(acc, n, offset, p[k], w[k], g);
    }
    if let Some(c) = corner {
        let third = w[c] * 0.33333334;
        for k in (0..4).filter(others) {
            tap(acc, n, offset, p[k], third, g);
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

/// The backward pass of `d.lookup` over `queries` (directions; with mips, the lod in w) with
/// upstream gradients `grads` (`channels` a query; checked by the caller) on `cubes` (level 0,
/// or every level of a chain), `as_query` giving each as (direction, w). `private_bytes`: as
/// `backward_common::Layout`.
fn backward_levels<Q: Copy + Sync>(
    cubes: &[TextureCube],
    d: &CubeSampleBackward,
    queries: &[Q],
    as_query: fn(Q) -> Vec4,
    grads: &[f32],
    private_bytes: usize,
) -> GradCube {
    let channels = cubes[0].format().channels();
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
    let mut offsets = vec![0usize];
    for c in cubes {
        offsets.push(offsets.last().unwrap() + 6 * (c.size() as usize).pow(2));
    }
    let key = d.key.lookup;
    macro_rules! run {
        ($lv:expr, $filter:ident, $seamless:expr) => {
            accumulate(l, queries, grads, &mut dq, |acc, q, g| {
                backward_dir::<$filter, $seamless, _>($lv, acc, as_query(q), g)
            })
        };
    }
    let sums = with_cube_levels!(cubes, |faces| {
        let lv = &Levels {
            faces,
            offsets: offsets.clone(),
            mips: key.mips,
            mip_filter: key.mip_filter as u32,
            coords,
        };
        match (key.filter as u32, key.seamless) {
            (FILTER_NEAREST, _) => run!(lv, FILTER_NEAREST, false),
            (_, false) => run!(lv, FILTER_LINEAR, false),
            (_, true) => run!(lv, FILTER_LINEAR, true),
        }
    });
    GradCube::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}

/// The backward pass of the level-0 lookup over directions `dirs` (see `backward_levels`).
pub(crate) fn backward_cube(
    cube: &TextureCube,
    d: &CubeSampleBackward,
    dirs: &[Vec3],
    grads: &[f32],
    private_bytes: usize,
) -> GradCube {
    let cubes = std::slice::from_ref(cube);
    backward_levels(cubes, d, dirs, |q| q.extend(0.0), grads, private_bytes)
}

/// The backward pass of the lookup by lod into a chain over `queries` (direction, lod).
pub(crate) fn backward_cube_lod(
    chain: &MipChainCube,
    d: &CubeSampleBackward,
    queries: &[Vec4],
    grads: &[f32],
    private_bytes: usize,
) -> GradCube {
    backward_levels(chain.levels(), d, queries, |q| q, grads, private_bytes)
}
