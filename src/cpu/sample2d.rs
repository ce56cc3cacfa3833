//! The CPU twin of `kernels/sample2d.wgsl`: bulk 2D lookup, the same steps in the same order.

use super::common::*;
use super::lanes512::Lanes;
use super::tasks::zip_tasks;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample2d::Sample2d;
use crate::Texture2d;
use glam::{Vec2, Vec3, Vec4};
use std::marker::PhantomData;

/// The kernel's uniforms and override constants as the CPU loops read them: the description
/// (`kernels::sample2d::Sample2d`) in `glam` types.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Params {
    pub size: [i32; 2],
    pub border: Vec4,
    pub m: [Vec3; 3],
    pub filter: u32,
    pub wrap_u: u32,
    pub wrap_v: u32,
    pub use_matrix: bool,
    pub weight_bits: u32,
    /// The widest vector path to take where the CPU has it (less only to test the paths
    /// against each other).
    pub lanes: Lanes,
}

impl Params {
    /// The kernel's description, as the CPU reads it (the GPU gets the same numbers).
    pub fn new(d: &Sample2d) -> Self {
        let (u, k) = (&d.uniforms, &d.key);
        let col = |c: &[f32; 4]| Vec3::new(c[0], c[1], c[2]);
        Params {
            size: u.size,
            border: Vec4::from_array(u.border),
            m: [col(&u.m0), col(&u.m1), col(&u.m2)],
            filter: k.filter as u32,
            wrap_u: k.wrap_u as u32,
            wrap_v: k.wrap_v as u32,
            use_matrix: k.use_matrix,
            weight_bits: k.weight_bits,
            lanes: Lanes::Avx512,
        }
    }
}

#[inline(always)]
fn texel_or_border(p: &Params, t: &impl LoadTexel, x: i32, y: i32) -> Vec4 {
    if x < 0 || y < 0 {
        return p.border;
    }
    t.load_texel(x, y)
}

/// The query after the flush and the matrix, as `coords` in the WGSL; `None` for a non-finite
/// coordinate (before or after).
#[inline(always)]
pub(crate) fn coords(p: &Params, q_in: Vec2) -> Option<Vec2> {
    let mut q = Vec2::new(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if is_nonfinite(q.x) || is_nonfinite(q.y) {
        return None;
    }
    if p.use_matrix {
        q = apply_matrix(p.m[0], p.m[1], p.m[2], q);
        q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
        if is_nonfinite(q.x) || is_nonfinite(q.y) {
            return None;
        }
    }
    Some(q)
}

/// One query, as `sample` in the WGSL. The filter and wrap modes are const parameters, as they
/// are override constants on the GPU: each combination is compiled on its own, with no per-query
/// branch on a mode the scene fixed.
#[inline(always)]
fn sample<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    t: &impl LoadTexel,
    q_in: Vec2,
) -> Vec4 {
    let Some(q) = coords(p, q_in) else {
        return p.border;
    };
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], WRAP_U);
        let y = axis_nearest(q.y, p.size[1], WRAP_V);
        return finish_nearest(p, t, x, y);
    }
    if FILTER >= FILTER_CUBIC_BSPLINE {
        let ax = axis_cubic(q.x, p.size[0], WRAP_U, p.weight_bits);
        let ay = axis_cubic(q.y, p.size[1], WRAP_V, p.weight_bits);
        let wx = cubic_weights(ax.t, FILTER, ONE_SIXTH);
        let [r0, r1, r2, r3] = ay.i.map(|y| cubic_line(p, t, ax.i, y, wx));
        return cubic_row(r0, r1, r2, r3, cubic_weights(ay.t, FILTER, ONE_SIXTH));
    }
    let ax = axis_linear(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], WRAP_V, p.weight_bits);
    finish_linear(p, t, ax, ay)
}

/// Row `y` of the 4 x 4 cubic footprint blended across x with weights `w`, as `cubic_line`.
#[inline(always)]
pub(crate) fn cubic_line(p: &Params, t: &impl LoadTexel, ix: [i32; 4], y: i32, w: Vec4) -> Vec4 {
    let [c0, c1, c2, c3] = ix.map(|x| texel_or_border(p, t, x, y));
    cubic_row(c0, c1, c2, c3, w)
}

/// Per channel (d/du, d/dv) at texture coordinates `q`, as `partials` in the WGSL.
#[inline(always)]
pub(crate) fn partials<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    t: &impl LoadTexel,
    q: Vec2,
) -> (Vec4, Vec4) {
    let n = Vec2::new(p.size[0] as f32, p.size[1] as f32);
    if FILTER >= FILTER_CUBIC_BSPLINE {
        let ax = axis_cubic(q.x, p.size[0], WRAP_U, p.weight_bits);
        let ay = axis_cubic(q.y, p.size[1], WRAP_V, p.weight_bits);
        let (wx, sx) = (
            cubic_weights(ax.t, FILTER, ONE_SIXTH),
            cubic_slopes(ax.t, FILTER),
        );
        let (wy, sy) = (
            cubic_weights(ay.t, FILTER, ONE_SIXTH),
            cubic_slopes(ay.t, FILTER),
        );
        let [r0, r1, r2, r3] = ay.i.map(|y| cubic_line(p, t, ax.i, y, wx));
        let [d0, d1, d2, d3] = ay.i.map(|y| cubic_line(p, t, ax.i, y, sx));
        return (
            cubic_row(d0, d1, d2, d3, wy) * n.x,
            cubic_row(r0, r1, r2, r3, sy) * n.y,
        );
    }
    let ax = axis_linear(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], WRAP_V, p.weight_bits);
    let (a, b) = (ax.w, ay.w);
    let c00 = texel_or_border(p, t, ax.i0, ay.i0);
    let c10 = texel_or_border(p, t, ax.i1, ay.i0);
    let c01 = texel_or_border(p, t, ax.i0, ay.i1);
    let c11 = texel_or_border(p, t, ax.i1, ay.i1);
    let dx = (c10 - c00) * (1.0 - b) + (c11 - c01) * b;
    let dy = (c01 - c00) * (1.0 - a) + (c11 - c10) * a;
    (dx * n.x, dy * n.y)
}

/// d value / d q of one query, as `derivs` in the WGSL (through the matrix's transpose).
#[inline(always)]
fn derivs<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    t: &impl LoadTexel,
    q_in: Vec2,
) -> (Vec4, Vec4) {
    let Some(q) = coords(p, q_in) else {
        return (Vec4::ZERO, Vec4::ZERO);
    };
    if FILTER == FILTER_NEAREST {
        return (Vec4::ZERO, Vec4::ZERO);
    }
    let (du, dv) = partials::<FILTER, WRAP_U, WRAP_V>(p, t, q);
    if p.use_matrix {
        let (m0, m1) = (p.m[0], p.m[1]);
        return (du * m0.x + dv * m0.y, du * m1.x + dv * m1.y);
    }
    (du, dv)
}

/// The texel (or the border) at wrapped indices: the end of a nearest lookup.
#[inline(always)]
pub(crate) fn finish_nearest(p: &Params, t: &impl LoadTexel, x: i32, y: i32) -> Vec4 {
    texel_or_border(p, t, x, y)
}

/// The blend of the 2x2 footprint: the end of a linear lookup.
#[inline(always)]
pub(crate) fn finish_linear(
    p: &Params,
    t: &impl LoadTexel,
    ax: AxisLinear,
    ay: AxisLinear,
) -> Vec4 {
    bilerp(
        texel_or_border(p, t, ax.i0, ay.i0),
        texel_or_border(p, t, ax.i1, ay.i0),
        texel_or_border(p, t, ax.i0, ay.i1),
        texel_or_border(p, t, ax.i1, ay.i1),
        ax.w,
        ay.w,
    )
}

/// Queries per rayon task: large enough to amortize scheduling, small enough to balance.
const TASK: usize = 4096;

/// One task's queries, one at a time (the baseline path, and the tail of the AVX2 path in
/// AVX2 path in `sample2d/avx2.rs`, which computes the same bits eight queries at a time).
#[inline(always)]
pub(crate) fn chunk<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    q: &[Vec2],
    o: &mut [f32],
    channels: usize,
) {
    if channels == 4 {
        for (o, q) in o.chunks_exact_mut(4).zip(q) {
            o.copy_from_slice(&sample::<FILTER, WRAP_U, WRAP_V>(p, t, *q).to_array());
        }
    } else {
        for (o, q) in o.iter_mut().zip(q) {
            *o = sample::<FILTER, WRAP_U, WRAP_V>(p, t, *q).x;
        }
    }
}

/// A loop over every query, compiled for one combination of modes.
type RunFn<T> = fn(&Params, &T, &[Vec2], &mut [f32], usize);

/// The loop a combination of modes takes: cubic filters one query at a time (`run_scalar`),
/// border wraps eight queries at a time (`run_border`), the rest sixteen at a time
/// (`run_wide`). A constant, not a branch on the const parameters in `run`: rustc compiles every
/// function a generic function calls, for every combination, before constant branches fold, so
/// a branch compiled the sixteen-query paths for the cubic and border modes too (62 of each 80
/// combinations, dead code that took build time). A constant's value names one function only.
struct Path<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T>(PhantomData<T>);

impl<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>
    Path<FILTER, WRAP_U, WRAP_V, T>
{
    const RUN: RunFn<T> = if FILTER >= FILTER_CUBIC_BSPLINE {
        run_scalar::<FILTER, WRAP_U, WRAP_V, T>
    } else if WRAP_U == WRAP_BORDER || WRAP_V == WRAP_BORDER {
        run_border::<FILTER, WRAP_U, WRAP_V, T>
    } else {
        run_wide::<FILTER, WRAP_U, WRAP_V, T>
    };
}

fn run<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    (Path::<FILTER, WRAP_U, WRAP_V, T>::RUN)(p, t, queries, out, channels)
}

/// Nearest and linear with a border wrap: the sixteen-query paths take in-range indices only,
/// so these take the AVX2 path of `mod avx2` (one query's loads and blend at a time, eight
/// queries' coordinates) where the CPU's widest path is AVX2, else one query at a time.
fn run_border<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    let lanes = p.lanes.widest();
    zip_tasks(out, TASK * channels, queries, TASK, &|o, q| {
        #[cfg(target_arch = "x86_64")]
        if lanes == Lanes::Avx2 {
            // SAFETY: the CPU has every feature of lanes::CHECKED_FEATURES (`widest`).
            unsafe { avx2::chunk_avx2::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels) };
            return;
        }
        chunk::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels)
    });
}

/// Nearest and linear with the other wraps: sixteen queries at a time in AVX-512 or AVX2
/// (`mod wide`), or one at a time.
fn run_wide<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    #[cfg(target_arch = "x86_64")]
    match p.lanes.widest() {
        Lanes::Avx512 => {
            return wide::run::<true, FILTER, WRAP_U, WRAP_V, T>(p, t, queries, out, channels)
        }
        Lanes::Avx2 => {
            return wide::run::<false, FILTER, WRAP_U, WRAP_V, T>(p, t, queries, out, channels)
        }
        Lanes::Scalar => {}
    }
    run_scalar::<FILTER, WRAP_U, WRAP_V, T>(p, t, queries, out, channels)
}

/// One query at a time: the cubic filters' loop (16 texel loads each; no vector path yet), and
/// the others' where the CPU has no vector path.
fn run_scalar<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    zip_tasks(out, TASK * channels, queries, TASK, &|o, q| {
        chunk::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels)
    });
}

/// The derivative loop (`DERIVS`): `2 * channels` floats a query, d/dq.x then d/dq.y.
fn run_derivs<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    zip_tasks(out, TASK * 2 * channels, queries, TASK, &|o, q| {
        for (o, q) in o.chunks_exact_mut(2 * channels).zip(q) {
            let (du, dv) = derivs::<FILTER, WRAP_U, WRAP_V>(p, t, *q);
            o[..channels].copy_from_slice(&du.to_array()[..channels]);
            o[channels..].copy_from_slice(&dv.to_array()[..channels]);
        }
    });
}

/// Calls `$run::<FILTER, WRAP_U, WRAP_V, T>($args)` compiled for the filter and wrap modes of
/// `$p` (a `Params`): one copy of the loop per combination, as the GPU's override constants.
macro_rules! dispatch_2d {
    ($p:expr, $run:ident, $T:ty, ($($arg:expr),*)) => {{
        macro_rules! wrap_v {
            ($f:ident, $u:ident) => {
                match $p.wrap_v {
                    WRAP_REPEAT => $run::<$f, $u, WRAP_REPEAT, $T>($($arg),*),
                    WRAP_MIRROR => $run::<$f, $u, WRAP_MIRROR, $T>($($arg),*),
                    WRAP_CLAMP => $run::<$f, $u, WRAP_CLAMP, $T>($($arg),*),
                    _ => $run::<$f, $u, WRAP_BORDER, $T>($($arg),*),
                }
            };
        }
        macro_rules! wrap_u {
            ($f:ident) => {
                match $p.wrap_u {
                    WRAP_REPEAT => wrap_v!($f, WRAP_REPEAT),
                    WRAP_MIRROR => wrap_v!($f, WRAP_MIRROR),
                    WRAP_CLAMP => wrap_v!($f, WRAP_CLAMP),
                    _ => wrap_v!($f, WRAP_BORDER),
                }
            };
        }
        match $p.filter {
            FILTER_NEAREST => wrap_u!(FILTER_NEAREST),
            FILTER_LINEAR => wrap_u!(FILTER_LINEAR),
            FILTER_CUBIC_BSPLINE => wrap_u!(FILTER_CUBIC_BSPLINE),
            FILTER_CATMULL_ROM => wrap_u!(FILTER_CATMULL_ROM),
            _ => wrap_u!(FILTER_CUBIC_A75),
        }
    }};
}
pub(crate) use dispatch_2d;

/// Picks the compiled loop for the sampler's filter and wrap modes.
fn dispatch<T: LoadTexel>(p: &Params, t: &T, q: &[Vec2], out: &mut [f32], ch: usize) {
    dispatch_2d!(p, run, T, (p, t, q, out, ch))
}

/// Samples `tex` at every query into `out` (`queries.len() * channels` floats, checked by the
/// caller, as the description).
pub(crate) fn sample_2d(
    tex: &Texture2d,
    d: &Sample2d,
    queries: &[Vec2],
    out: &mut [f32],
    lanes: Lanes,
) {
    let channels = tex.format().channels();
    let mut p = Params::new(d);
    p.lanes = lanes;
    let w = tex.width() as usize;
    with_loader!(&tex.texels, w, |t| dispatch(&p, t, queries, out, channels));
}

/// The derivatives of the lookup at every query into `out` (`queries.len() * 2 * channels`
/// floats, checked by the caller): per query d/dq.x of every channel, then d/dq.y.
pub(crate) fn derivatives_2d(tex: &Texture2d, d: &Sample2d, queries: &[Vec2], out: &mut [f32]) {
    let channels = tex.format().channels();
    let p = Params::new(d);
    let w = tex.width() as usize;
    with_loader!(&tex.texels, w, |t| dispatch_2d!(
        p,
        run_derivs,
        _,
        (&p, t, queries, out, channels)
    ));
}

/// The AVX2 path, eight queries at a time (border wraps, and CPUs with AVX2 where the
/// sixteen-query path does not apply): `sample2d/avx2.rs`.
#[cfg(target_arch = "x86_64")]
mod avx2;

/// The sixteen-query paths (wrap modes other than border), in AVX-512 or AVX2:
/// `sample2d/wide.rs`.
#[cfg(target_arch = "x86_64")]
mod wide;
