//! The AVX2 path of the 2D lookup: eight queries at a time through the same steps as `sample`
//! (flush, non-finite test, matrix, period reduction, fixed point, texel position, weight, wrap),
//! each the same IEEE or integer operation (`lanes.rs`), so the indices and weights are
//! bit-identical (tests/all/cpu_simd.rs); the texel loads and the blend run per query through the
//! scalar path's own functions.

use super::{finish_linear, finish_nearest, Params};
use crate::cpu::common::*;
use crate::cpu::lanes::*;
use crate::cpu::texel::{LoadTexel, Sse41};
use glam::{Vec2, Vec4};
use std::arch::x86_64::*;

/// Eight queries' coordinate math, as `sample::<FILTER, WRAP_U, WRAP_V>` does it one by one:
/// wrapped indices (x0, x1, y0, y1; nearest uses x0, y0), weights, and the lanes that get the
/// border because a coordinate was not finite.
#[derive(Default)]
struct Batch {
    bad: i32,
    idx: [[i32; 8]; 4],
    wx: [f32; 8],
    wy: [f32; 8],
}

/// Eight queries' coordinate math as `sample::<FILTER, WRAP_U, WRAP_V>` does it one by one, up
/// to the wrapped indices and weights: the one place of it in eight lanes (`coords8` below and
/// the AVX2 form of the sixteen-query path both read it). Nearest fills `x0`, `y0` only.
pub(super) struct Axes8 {
    /// Lanes with a non-finite coordinate (computed on 0.0; they get the border).
    pub bad: __m256,
    pub x0: __m256i,
    pub x1: __m256i,
    pub y0: __m256i,
    pub y1: __m256i,
    /// Weights along x and y.
    pub a: __m256,
    pub c: __m256,
}

#[inline(always)]
pub(super) unsafe fn axes8<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    q: &[Vec2],
) -> Axes8 {
    let (x, y) = load_xy(q);
    let mut x = flush_subnormal8(x);
    let mut y = flush_subnormal8(y);
    let mut bad = _mm256_or_si256(nonfinite8(x), nonfinite8(y));
    if p.use_matrix {
        let m = &p.m;
        let nx = _mm256_fmadd_ps(
            splat_f(m[0].x),
            x,
            _mm256_fmadd_ps(splat_f(m[1].x), y, splat_f(m[2].x)),
        );
        let ny = _mm256_fmadd_ps(
            splat_f(m[0].y),
            x,
            _mm256_fmadd_ps(splat_f(m[1].y), y, splat_f(m[2].y)),
        );
        x = flush_subnormal8(nx);
        y = flush_subnormal8(ny);
        bad = _mm256_or_si256(bad, _mm256_or_si256(nonfinite8(x), nonfinite8(y)));
    }
    let bad = _mm256_castsi256_ps(bad);
    x = _mm256_andnot_ps(bad, x);
    y = _mm256_andnot_ps(bad, y);
    let fx = reduce_period8(x, WRAP_U);
    let fy = reduce_period8(y, WRAP_V);
    let (w, h) = (p.size[0], p.size[1]);
    if FILTER == FILTER_NEAREST {
        let x0 = wrap_index8(texel_pos8(fx, w, 0).0, w, WRAP_U);
        let y0 = wrap_index8(texel_pos8(fy, h, 0).0, h, WRAP_V);
        let zero = _mm256_setzero_ps();
        return Axes8 {
            bad,
            x0,
            x1: x0,
            y0,
            y1: y0,
            a: zero,
            c: zero,
        };
    }
    let (px, fracx) = texel_pos8(fx, w, FIX_HALF);
    let (py, fracy) = texel_pos8(fy, h, FIX_HALF);
    let one = splat_i(1);
    Axes8 {
        bad,
        x0: wrap_index8(px, w, WRAP_U),
        x1: wrap_index8(_mm256_add_epi32(px, one), w, WRAP_U),
        y0: wrap_index8(py, h, WRAP_V),
        y1: wrap_index8(_mm256_add_epi32(py, one), h, WRAP_V),
        a: weight8(fracx, p.weight_bits),
        c: weight8(fracy, p.weight_bits),
    }
}

/// A batch of this path: `axes8`, stored per axis.
#[inline(always)]
unsafe fn coords8<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    q: &[Vec2],
    b: &mut Batch,
) {
    let ax = axes8::<FILTER, WRAP_U, WRAP_V>(p, q);
    b.bad = _mm256_movemask_ps(ax.bad);
    let store =
        |dst: &mut [i32; 8], v: __m256i| _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v);
    store(&mut b.idx[0], ax.x0);
    store(&mut b.idx[2], ax.y0);
    if FILTER == FILTER_NEAREST {
        return;
    }
    store(&mut b.idx[1], ax.x1);
    store(&mut b.idx[3], ax.y1);
    _mm256_storeu_ps(b.wx.as_mut_ptr(), ax.a);
    _mm256_storeu_ps(b.wy.as_mut_ptr(), ax.c);
}

/// Asks for the cache lines of a batch's footprint (rows y0 and y1 at x0) ahead of use.
#[inline(always)]
unsafe fn prefetch8<T: LoadTexel>(t: &T, b: &Batch, linear: bool) {
    for k in 0..8 {
        let (x, y0) = (b.idx[0][k].max(0), b.idx[2][k].max(0));
        _mm_prefetch::<_MM_HINT_T0>(t.texel_addr(x, y0) as *const i8);
        if linear {
            _mm_prefetch::<_MM_HINT_T0>(t.texel_addr(x, b.idx[3][k].max(0)) as *const i8);
        }
    }
}

/// The texel loads and the blend of a batch, per query, through the scalar path's functions.
#[inline(always)]
#[expect(
    clippy::needless_range_loop,
    reason = "lane k of every array in the batch, as the scalar path does query k"
)]
fn finish8<const FILTER: u32>(p: &Params, t: &impl LoadTexel, b: &Batch, out: &mut [Vec4; 8]) {
    for k in 0..8 {
        out[k] = if b.bad & (1 << k) != 0 {
            p.border
        } else if FILTER == FILTER_NEAREST {
            finish_nearest(p, t, b.idx[0][k], b.idx[2][k])
        } else {
            let ax = AxisLinear {
                i0: b.idx[0][k],
                i1: b.idx[1][k],
                w: b.wx[k],
            };
            let ay = AxisLinear {
                i0: b.idx[2][k],
                i1: b.idx[3][k],
                w: b.wy[k],
            };
            finish_linear(p, t, ax, ay)
        };
    }
}

/// One task's queries: eight at a time, the remainder through the scalar path.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.1,sse4.2")]
pub(crate) unsafe fn chunk_avx2<
    const FILTER: u32,
    const WRAP_U: u32,
    const WRAP_V: u32,
    T: LoadTexel,
>(
    p: &Params,
    t: &T,
    q: &[Vec2],
    o: &mut [f32],
    channels: usize,
) {
    let t = &Sse41(t);
    let whole = q.len() / 8 * 8;
    let mut res = [Vec4::ZERO; 8];
    let write = |k: usize, res: &[Vec4; 8], o: &mut [f32]| {
        if channels == 4 {
            for (o, r) in o[k * 32..k * 32 + 32].chunks_exact_mut(4).zip(res) {
                o.copy_from_slice(&r.to_array());
            }
        } else {
            for (o, r) in o[k * 8..k * 8 + 8].iter_mut().zip(res) {
                *o = r.x;
            }
        }
    };
    // Software pipeline: the coordinates of batch k + AHEAD are computed, and its texels
    // prefetched, before batch k's texels are loaded and blended.
    const AHEAD: usize = 2;
    let batches = whole / 8;
    let mut ring: [Batch; AHEAD + 1] = Default::default();
    for k in 0..batches.min(AHEAD) {
        coords8::<FILTER, WRAP_U, WRAP_V>(p, &q[k * 8..k * 8 + 8], &mut ring[k]);
        prefetch8(t, &ring[k], FILTER == FILTER_LINEAR);
    }
    for k in 0..batches {
        let ahead = k + AHEAD;
        if ahead < batches {
            // The query stream too: random texel misses can crowd out the hardware prefetcher.
            _mm_prefetch::<_MM_HINT_T0>(q.as_ptr().wrapping_add((k + 32) * 8) as *const i8);
            let b = &mut ring[ahead % (AHEAD + 1)];
            coords8::<FILTER, WRAP_U, WRAP_V>(p, &q[ahead * 8..ahead * 8 + 8], b);
            prefetch8(t, b, FILTER == FILTER_LINEAR);
        }
        finish8::<FILTER>(p, t, &ring[k % (AHEAD + 1)], &mut res);
        write(k, &res, o);
    }
    super::chunk::<FILTER, WRAP_U, WRAP_V, _>(
        p,
        t,
        &q[whole..],
        &mut o[whole * channels..],
        channels,
    );
}
