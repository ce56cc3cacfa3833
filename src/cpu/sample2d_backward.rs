//! The CPU twin of `kernels/sample2d_backward.wgsl`: the backward pass of the 2D lookup, the
//! same steps in the same order; the accumulation is `backward_common.rs`'s.

use super::backward_common::{accumulate, gdot, Acc, Layout};
use super::common::*;
use super::sample2d::{cubic_line, dispatch_2d, Params};
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample2d_backward::Sample2dBackward;
use crate::{Grad2d, Texture2d};
use glam::{Vec2, Vec4};
use std::marker::PhantomData;

#[inline(always)]
fn tap(acc: &mut Acc<'_>, width: i32, x: i32, y: i32, w: f32, g: Vec4) {
    let texel = (x >= 0 && y >= 0).then(|| (y * width + x) as usize);
    acc.tap(texel, w, g);
}

#[inline(always)]
fn texel_or_border(p: &Params, t: &impl LoadTexel, x: i32, y: i32) -> Vec4 {
    if x < 0 || y < 0 {
        return p.border;
    }
    t.load_texel(x, y)
}

/// The cubic filters, as `backward_cubic` in the WGSL: (d/du, d/dv) before the matrix.
#[inline(always)]
fn backward_cubic<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    coords: bool,
    t: &impl LoadTexel,
    acc: &mut Acc<'_>,
    q: Vec2,
    g: Vec4,
) -> Vec2 {
    let w = p.size[0];
    let ax = axis_cubic(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_cubic(q.y, p.size[1], WRAP_V, p.weight_bits);
    let (wx, wy) = (
        cubic_weights(ax.t, FILTER, ONE_SIXTH),
        cubic_weights(ay.t, FILTER, ONE_SIXTH),
    );
    for j in 0..4 {
        for i in 0..4 {
            tap(acc, w, ax.i[i], ay.i[j], wx[i] * wy[j], g);
        }
    }
    if !coords {
        return Vec2::ZERO;
    }
    let (sx, sy) = (cubic_slopes(ax.t, FILTER), cubic_slopes(ay.t, FILTER));
    let [d0, d1, d2, d3] = ay.i.map(|y| cubic_line(p, t, ax.i, y, sx));
    let [r0, r1, r2, r3] = ay.i.map(|y| cubic_line(p, t, ax.i, y, wx));
    let dx = cubic_row(d0, d1, d2, d3, wy);
    let dy = cubic_row(r0, r1, r2, r3, sy);
    let ch = acc.channels;
    Vec2::new(
        gdot(ch, g, dx) * p.size[0] as f32,
        gdot(ch, g, dy) * p.size[1] as f32,
    )
}

/// Nearest and linear, as `backward_linear` in the WGSL: (d/du, d/dv) before the matrix.
#[inline(always)]
fn backward_linear<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    coords: bool,
    t: &impl LoadTexel,
    acc: &mut Acc<'_>,
    q: Vec2,
    g: Vec4,
) -> Vec2 {
    let w = p.size[0];
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], WRAP_U);
        let y = axis_nearest(q.y, p.size[1], WRAP_V);
        tap(acc, w, x, y, 1.0, g);
        return Vec2::ZERO;
    }
    let ax = axis_linear(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], WRAP_V, p.weight_bits);
    let (a, b) = (ax.w, ay.w);
    tap(acc, w, ax.i0, ay.i0, (1.0 - a) * (1.0 - b), g);
    tap(acc, w, ax.i0, ay.i1, (1.0 - a) * b, g);
    tap(acc, w, ax.i1, ay.i0, a * (1.0 - b), g);
    tap(acc, w, ax.i1, ay.i1, a * b, g);
    if !coords {
        return Vec2::ZERO;
    }
    let c00 = texel_or_border(p, t, ax.i0, ay.i0);
    let c10 = texel_or_border(p, t, ax.i1, ay.i0);
    let c01 = texel_or_border(p, t, ax.i0, ay.i1);
    let c11 = texel_or_border(p, t, ax.i1, ay.i1);
    let dx = (c10 - c00) * (1.0 - b) + (c11 - c01) * b;
    let dy = (c01 - c00) * (1.0 - a) + (c11 - c10) * a;
    Vec2::new(
        gdot(acc.channels, g, dx) * p.size[0] as f32,
        gdot(acc.channels, g, dy) * p.size[1] as f32,
    )
}

/// One query, as `backward` in the WGSL: its taps into `acc` (`taps`, the filter's, at the
/// query's texture coordinates), its coordinate gradient back.
#[inline(always)]
fn backward(
    p: &Params,
    acc: &mut Acc<'_>,
    q_in: Vec2,
    g: Vec4,
    taps: impl FnOnce(&mut Acc<'_>, Vec2) -> Vec2,
) -> Vec2 {
    let Some(q) = super::sample2d::coords(p, q_in) else {
        tap(acc, p.size[0], -1, -1, 1.0, g);
        return Vec2::ZERO;
    };
    let s = taps(acc, q);
    if p.use_matrix {
        let (m0, m1) = (p.m[0], p.m[1]);
        return Vec2::new(m0.x * s.x + m0.y * s.y, m1.x * s.x + m1.y * s.y);
    }
    s
}

/// A whole pass, compiled for one combination of modes: the integer sums, in parts.
type RunFn<T> = fn(&Params, Layout, &T, &[Vec2], &[f32], &mut [Vec2]) -> Vec<Vec<i64>>;

/// The pass a combination of modes takes, cubic or not, as a constant (a branch on `FILTER`
/// would compile both filters' taps for every combination: `sample2d.rs`'s `Path` says why).
struct Path<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T>(PhantomData<T>);

impl<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>
    Path<FILTER, WRAP_U, WRAP_V, T>
{
    const RUN: RunFn<T> = if FILTER >= FILTER_CUBIC_BSPLINE {
        run_cubic::<FILTER, WRAP_U, WRAP_V, T>
    } else {
        run_linear::<FILTER, WRAP_U, WRAP_V, T>
    };
}

fn run<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    l: Layout,
    t: &T,
    queries: &[Vec2],
    grads: &[f32],
    dq: &mut [Vec2],
) -> Vec<Vec<i64>> {
    (Path::<FILTER, WRAP_U, WRAP_V, T>::RUN)(p, l, t, queries, grads, dq)
}

/// The pass of the cubic filters.
fn run_cubic<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    l: Layout,
    t: &T,
    queries: &[Vec2],
    grads: &[f32],
    dq: &mut [Vec2],
) -> Vec<Vec<i64>> {
    let coords = !dq.is_empty();
    accumulate(l, queries, grads, dq, |acc, q, g| {
        backward(p, acc, q, g, |acc, q| {
            backward_cubic::<FILTER, WRAP_U, WRAP_V>(p, coords, t, acc, q, g)
        })
    })
}

/// The pass of nearest and linear.
fn run_linear<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    l: Layout,
    t: &T,
    queries: &[Vec2],
    grads: &[f32],
    dq: &mut [Vec2],
) -> Vec<Vec<i64>> {
    let coords = !dq.is_empty();
    accumulate(l, queries, grads, dq, |acc, q, g| {
        backward(p, acc, q, g, |acc, q| {
            backward_linear::<FILTER, WRAP_U, WRAP_V>(p, coords, t, acc, q, g)
        })
    })
}

/// Picks the compiled loop for the sampler's filter and wrap modes.
fn dispatch<T: LoadTexel>(
    p: &Params,
    l: Layout,
    t: &T,
    q: &[Vec2],
    g: &[f32],
    dq: &mut [Vec2],
) -> Vec<Vec<i64>> {
    dispatch_2d!(p, run, T, (p, l, t, q, g, dq))
}

/// The backward pass of `d.lookup` over `queries` with upstream gradients `grads` (checked by
/// the caller: `queries.len() * channels` finite floats). `private_bytes`: the largest
/// per-thread accumulators in all (above it, or 0, shared atomics).
pub(crate) fn backward_2d(
    tex: &Texture2d,
    d: &Sample2dBackward,
    queries: &[Vec2],
    grads: &[f32],
    private_bytes: usize,
) -> Grad2d {
    let channels = tex.format().channels();
    let p = Params::new(&d.lookup);
    let l = Layout {
        slots: d.slots(),
        channels,
        shift: d.uniforms.shift,
        private_bytes,
    };
    let mut dq = if d.key.coords {
        vec![Vec2::ZERO; queries.len()]
    } else {
        Vec::new()
    };
    let w = tex.width() as usize;
    let sums = with_loader!(&tex.texels, w, |t| dispatch(
        &p, l, t, queries, grads, &mut dq
    ));
    Grad2d::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}
