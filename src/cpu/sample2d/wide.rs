//! The sixteen-query paths of the 2D lookup (wrap modes other than border), in AVX-512 or, on
//! CPUs without it, the same pipeline in AVX2 (`W512 = false`: two halves of eight lanes, two
//! queries' RGBA a vector). The AVX-512 form: sixteen queries at a time
//! through the same steps as `sample`, each the same IEEE or integer operation
//! (`lanes512.rs`), so the indices and weights are bit-identical to the scalar path's
//! (tests/all/cpu_simd.rs); then the footprint's texels of four queries at a time in one vector
//! (`LoadTexel::quads16`, or sixteen reds with `red16`) and the blend as `bilerp` computes it,
//! channel for channel: `((c00 w00 + c01 w01) + c10 w10) + c11 w11`, the same products and sums.
//!
//! Large outputs are written with streaming stores (past the caches: the results of millions of
//! queries do not fit in them, and a plain store reads each line before writing it).

use super::{chunk, Params, TASK};
use crate::cpu::common::*;
use crate::cpu::lanes512::*;
use crate::cpu::tasks::zip_tasks;
use crate::cpu::texel::LoadTexel;
use glam::Vec2;
use std::arch::x86_64::*;

/// Outputs of at least this many bytes are written with streaming stores.
const STREAM_BYTES: usize = 8 << 20;

/// Sixteen queries' footprint: flat texel indices in `bilerp`'s order (c00, c01, c10, c11;
/// nearest uses the first) and the four products of weights, and the lanes that get the
/// border because a coordinate was not finite.
#[repr(C, align(64))]
#[derive(Default)]
struct Batch {
    at: [[u32; 16]; 4],
    w: [[f32; 16]; 4],
    bad: u16,
}

/// A batch's coordinates: in 16 lanes (`W512`) or as two halves of 8 (AVX2), the same bits.
#[inline(always)]
unsafe fn coords16<const W512: bool, const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    q: &[Vec2],
    b: &mut Batch,
) {
    if W512 {
        coords16_512::<FILTER, WRAP_U, WRAP_V>(p, q, b)
    } else {
        for half in 0..2 {
            coords8_256::<FILTER, WRAP_U, WRAP_V>(p, &q[8 * half..8 * half + 8], b, half);
        }
    }
}

#[inline(always)]
unsafe fn coords16_512<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    q: &[Vec2],
    b: &mut Batch,
) {
    let (x, y) = load_xy16(q);
    let mut x = flush_subnormal16(x);
    let mut y = flush_subnormal16(y);
    let mut bad = nonfinite16(x) | nonfinite16(y);
    if p.use_matrix {
        let m = &p.m;
        let nx = _mm512_fmadd_ps(
            splat16_f(m[0].x),
            x,
            _mm512_fmadd_ps(splat16_f(m[1].x), y, splat16_f(m[2].x)),
        );
        let ny = _mm512_fmadd_ps(
            splat16_f(m[0].y),
            x,
            _mm512_fmadd_ps(splat16_f(m[1].y), y, splat16_f(m[2].y)),
        );
        x = flush_subnormal16(nx);
        y = flush_subnormal16(ny);
        bad |= nonfinite16(x) | nonfinite16(y);
    }
    // Lanes with a non-finite coordinate compute on 0.0 and get the border in `finish16`.
    x = _mm512_maskz_mov_ps(!bad, x);
    y = _mm512_maskz_mov_ps(!bad, y);
    b.bad = bad;
    let fx = reduce_period16(x, WRAP_U);
    let fy = reduce_period16(y, WRAP_V);
    let (w, h) = (p.size[0], p.size[1]);
    // The wrapped indices are in range; the min against the last texel keeps the loads
    // inside the texels whatever happens (one operation per vector).
    let last = splat16_i(w * h - 1);
    let flat = |x: __m512i, y: __m512i| {
        _mm512_min_epu32(
            _mm512_add_epi32(_mm512_mullo_epi32(y, splat16_i(w)), x),
            last,
        )
    };
    let store =
        |dst: &mut [u32; 16], v: __m512i| _mm512_store_si512(dst.as_mut_ptr() as *mut __m512i, v);
    if FILTER == FILTER_NEAREST {
        let ix = wrap_index16(texel_pos16(fx, w, 0).0, w, WRAP_U);
        let iy = wrap_index16(texel_pos16(fy, h, 0).0, h, WRAP_V);
        store(&mut b.at[0], flat(ix, iy));
        return;
    }
    let (px, fracx) = texel_pos16(fx, w, FIX_HALF);
    let (py, fracy) = texel_pos16(fy, h, FIX_HALF);
    let one = splat16_i(1);
    let x0 = wrap_index16(px, w, WRAP_U);
    let x1 = wrap_index16(_mm512_add_epi32(px, one), w, WRAP_U);
    let y0 = wrap_index16(py, h, WRAP_V);
    let y1 = wrap_index16(_mm512_add_epi32(py, one), h, WRAP_V);
    store(&mut b.at[0], flat(x0, y0));
    store(&mut b.at[1], flat(x0, y1));
    store(&mut b.at[2], flat(x1, y0));
    store(&mut b.at[3], flat(x1, y1));
    let a = weight16(fracx, p.weight_bits);
    let c = weight16(fracy, p.weight_bits);
    let one = splat16_f(1.0);
    let (na, nc) = (_mm512_sub_ps(one, a), _mm512_sub_ps(one, c));
    _mm512_store_ps(b.w[0].as_mut_ptr(), _mm512_mul_ps(na, nc));
    _mm512_store_ps(b.w[1].as_mut_ptr(), _mm512_mul_ps(na, c));
    _mm512_store_ps(b.w[2].as_mut_ptr(), _mm512_mul_ps(a, nc));
    _mm512_store_ps(b.w[3].as_mut_ptr(), _mm512_mul_ps(a, c));
}

/// Half `half` (queries 8 half .. 8 half + 8) of a batch in AVX2 lanes: `avx2::axes8`, then
/// the same flat indices and weight products as `coords16_512`.
#[inline(always)]
unsafe fn coords8_256<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    q: &[Vec2],
    b: &mut Batch,
    half: usize,
) {
    use crate::cpu::lanes::splat_i;
    let ax = super::avx2::axes8::<FILTER, WRAP_U, WRAP_V>(p, q);
    b.bad |= ((_mm256_movemask_ps(ax.bad) & 0xff) as u16) << (8 * half);
    let (w, h) = (p.size[0], p.size[1]);
    let last = splat_i(w * h - 1);
    let flat = |x: __m256i, y: __m256i| {
        _mm256_min_epu32(_mm256_add_epi32(_mm256_mullo_epi32(y, splat_i(w)), x), last)
    };
    let at = 8 * half;
    let store = |dst: &mut [u32; 16], v: __m256i| {
        _mm256_storeu_si256(dst[at..].as_mut_ptr() as *mut __m256i, v)
    };
    store(&mut b.at[0], flat(ax.x0, ax.y0));
    if FILTER == FILTER_NEAREST {
        return;
    }
    store(&mut b.at[1], flat(ax.x0, ax.y1));
    store(&mut b.at[2], flat(ax.x1, ax.y0));
    store(&mut b.at[3], flat(ax.x1, ax.y1));
    let one = _mm256_set1_ps(1.0);
    let (na, nc) = (_mm256_sub_ps(one, ax.a), _mm256_sub_ps(one, ax.c));
    let mut put = |s: usize, v: __m256| _mm256_storeu_ps(b.w[s][at..].as_mut_ptr(), v);
    put(0, _mm256_mul_ps(na, nc));
    put(1, _mm256_mul_ps(na, ax.c));
    put(2, _mm256_mul_ps(ax.a, nc));
    put(3, _mm256_mul_ps(ax.a, ax.c));
}

/// Asks for the cache lines of a batch's footprint (rows y0 and y1 at x0) ahead of use.
#[inline(always)]
unsafe fn prefetch16<T: LoadTexel>(t: &T, b: &Batch, linear: bool) {
    let (w, base) = (T::TEXEL_BYTES, t.texel_addr(0, 0));
    for k in 0..16 {
        _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(b.at[0][k] as usize * w) as *const i8);
        if linear {
            let at = b.at[1][k] as usize * w;
            _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(at) as *const i8);
        }
    }
}

#[inline(always)]
unsafe fn put<const STREAM: bool>(o: *mut f32, v: __m512) {
    if STREAM {
        _mm512_stream_ps(o, v)
    } else {
        _mm512_storeu_ps(o, v)
    }
}

/// The texels and the blend of a batch, written to `o` (16 queries' results): four queries
/// a vector (`W512`) or two (AVX2), the same products and sums.
#[inline(always)]
unsafe fn finish16<const W512: bool, const FILTER: u32, const STREAM: bool, T: LoadTexel>(
    p: &Params,
    t: &T,
    b: &Batch,
    o: &mut [f32],
    channels: usize,
) {
    if W512 {
        finish16_512::<FILTER, STREAM, T>(p, t, b, o, channels)
    } else {
        finish16_256::<FILTER, STREAM, T>(p, t, b, o, channels)
    }
    if b.bad != 0 {
        for k in 0..16 {
            if b.bad & (1 << k) != 0 {
                let r = &mut o[k * channels..(k + 1) * channels];
                r.copy_from_slice(&p.border.to_array()[..channels]);
            }
        }
    }
}

#[inline(always)]
#[expect(
    clippy::needless_range_loop,
    reason = "vector g of each footprint texel, as the spread of the weights for g"
)]
unsafe fn finish16_512<const FILTER: u32, const STREAM: bool, T: LoadTexel>(
    _p: &Params,
    t: &T,
    b: &Batch,
    o: &mut [f32],
    channels: usize,
) {
    debug_assert!(o.len() >= 16 * channels);
    let w = |s: usize| _mm512_load_ps(b.w[s].as_ptr());
    if channels == 1 {
        let v = if FILTER == FILTER_NEAREST {
            t.red16(&b.at[0])
        } else {
            let mut acc = _mm512_mul_ps(t.red16(&b.at[0]), w(0));
            acc = _mm512_add_ps(acc, _mm512_mul_ps(t.red16(&b.at[1]), w(1)));
            acc = _mm512_add_ps(acc, _mm512_mul_ps(t.red16(&b.at[2]), w(2)));
            _mm512_add_ps(acc, _mm512_mul_ps(t.red16(&b.at[3]), w(3)))
        };
        put::<STREAM>(o.as_mut_ptr(), v);
    } else if FILTER == FILTER_NEAREST {
        let c = t.quads16(&b.at[0]);
        for (g, c) in c.into_iter().enumerate() {
            put::<STREAM>(o.as_mut_ptr().add(16 * g), c);
        }
    } else {
        let c = [
            t.quads16(&b.at[0]),
            t.quads16(&b.at[1]),
            t.quads16(&b.at[2]),
            t.quads16(&b.at[3]),
        ];
        let ws = [w(0), w(1), w(2), w(3)];
        for g in 0..4 {
            // Each query's weight in its four channels.
            let spread = _mm512_add_epi32(
                _mm512_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3),
                _mm512_set1_epi32(4 * g as i32),
            );
            let wg = |s: usize| _mm512_permutexvar_ps(spread, ws[s]);
            let mut acc = _mm512_mul_ps(c[0][g], wg(0));
            acc = _mm512_add_ps(acc, _mm512_mul_ps(c[1][g], wg(1)));
            acc = _mm512_add_ps(acc, _mm512_mul_ps(c[2][g], wg(2)));
            acc = _mm512_add_ps(acc, _mm512_mul_ps(c[3][g], wg(3)));
            put::<STREAM>(o.as_mut_ptr().add(16 * g), acc);
        }
    }
}

#[inline(always)]
unsafe fn put8<const STREAM: bool>(o: *mut f32, v: __m256) {
    if STREAM {
        _mm256_stream_ps(o, v)
    } else {
        _mm256_storeu_ps(o, v)
    }
}

/// `finish16_512` in AVX2: eight reds, or two queries' RGBA, a vector.
#[inline(always)]
unsafe fn finish16_256<const FILTER: u32, const STREAM: bool, T: LoadTexel>(
    _p: &Params,
    t: &T,
    b: &Batch,
    o: &mut [f32],
    channels: usize,
) {
    debug_assert!(o.len() >= 16 * channels);
    if channels == 1 {
        for half in 0..2 {
            let at = 8 * half;
            let w = |s: usize| _mm256_loadu_ps(b.w[s][at..].as_ptr());
            let r = |s: usize| t.red8(&b.at[s], at);
            let v = if FILTER == FILTER_NEAREST {
                r(0)
            } else {
                let mut acc = _mm256_mul_ps(r(0), w(0));
                acc = _mm256_add_ps(acc, _mm256_mul_ps(r(1), w(1)));
                acc = _mm256_add_ps(acc, _mm256_mul_ps(r(2), w(2)));
                _mm256_add_ps(acc, _mm256_mul_ps(r(3), w(3)))
            };
            put8::<STREAM>(o.as_mut_ptr().add(at), v);
        }
        return;
    }
    for g in 0..8 {
        let k = 2 * g;
        let c = |s: usize| t.pair8(&b.at[s], k);
        let v = if FILTER == FILTER_NEAREST {
            c(0)
        } else {
            // Each of the two queries' weight in its four channels.
            let wg = |s: usize| _mm256_set_m128(_mm_set1_ps(b.w[s][k + 1]), _mm_set1_ps(b.w[s][k]));
            let mut acc = _mm256_mul_ps(c(0), wg(0));
            acc = _mm256_add_ps(acc, _mm256_mul_ps(c(1), wg(1)));
            acc = _mm256_add_ps(acc, _mm256_mul_ps(c(2), wg(2)));
            _mm256_add_ps(acc, _mm256_mul_ps(c(3), wg(3)))
        };
        put8::<STREAM>(o.as_mut_ptr().add(8 * g), v);
    }
}

/// One task's queries: sixteen at a time, the remainder through the scalar path.
#[inline(always)]
unsafe fn pipeline<
    const W512: bool,
    const FILTER: u32,
    const WRAP_U: u32,
    const WRAP_V: u32,
    const STREAM: bool,
    T: LoadTexel,
>(
    p: &Params,
    t: &T,
    q: &[Vec2],
    o: &mut [f32],
    channels: usize,
) {
    let batches = q.len() / 16;
    // Software pipeline: the coordinates of batch k + AHEAD are computed, and its texels
    // prefetched, before batch k's texels are loaded and blended.
    const AHEAD: usize = 3;
    let mut ring: [Batch; AHEAD + 1] = Default::default();
    for k in 0..batches.min(AHEAD) {
        ring[k].bad = 0;
        coords16::<W512, FILTER, WRAP_U, WRAP_V>(p, &q[k * 16..k * 16 + 16], &mut ring[k]);
        prefetch16(t, &ring[k], FILTER == FILTER_LINEAR);
    }
    for k in 0..batches {
        let ahead = k + AHEAD;
        if ahead < batches {
            // The query stream too (two lines a batch): random texel misses can crowd out
            // the hardware prefetcher.
            let next = q.as_ptr().wrapping_add((k + 16) * 16) as *const i8;
            _mm_prefetch::<_MM_HINT_T0>(next);
            _mm_prefetch::<_MM_HINT_T0>(next.wrapping_add(64));
            let b = &mut ring[ahead % (AHEAD + 1)];
            b.bad = 0;
            coords16::<W512, FILTER, WRAP_U, WRAP_V>(p, &q[ahead * 16..ahead * 16 + 16], b);
            prefetch16(t, b, FILTER == FILTER_LINEAR);
        }
        let o = &mut o[k * 16 * channels..(k + 1) * 16 * channels];
        finish16::<W512, FILTER, STREAM, T>(p, t, &ring[k % (AHEAD + 1)], o, channels);
    }
    if STREAM {
        // Streaming stores are weakly ordered: make them visible before the task ends.
        _mm_sfence();
    }
    let whole = batches * 16;
    chunk::<FILTER, WRAP_U, WRAP_V, _>(p, t, &q[whole..], &mut o[whole * channels..], channels);
}

/// [`pipeline`] in AVX-512.
///
/// # Safety
/// The CPU must have every feature of `lanes512::CHECKED_FEATURES` and
/// `lanes::CHECKED_FEATURES`; with `STREAM`, `o` must be 64-byte aligned.
#[target_feature(
    enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.1,sse4.2"
)]
unsafe fn chunk_avx512<
    const FILTER: u32,
    const WRAP_U: u32,
    const WRAP_V: u32,
    const STREAM: bool,
    T: LoadTexel,
>(
    p: &Params,
    t: &T,
    q: &[Vec2],
    o: &mut [f32],
    channels: usize,
) {
    pipeline::<true, FILTER, WRAP_U, WRAP_V, STREAM, T>(p, t, q, o, channels)
}

/// [`pipeline`] in AVX2 (CPUs without AVX-512, or a test's choice).
///
/// # Safety
/// The CPU must have every feature of `lanes::CHECKED_FEATURES`; with `STREAM`, `o` must be
/// 64-byte aligned.
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.1,sse4.2")]
unsafe fn chunk16_avx2<
    const FILTER: u32,
    const WRAP_U: u32,
    const WRAP_V: u32,
    const STREAM: bool,
    T: LoadTexel,
>(
    p: &Params,
    t: &T,
    q: &[Vec2],
    o: &mut [f32],
    channels: usize,
) {
    pipeline::<false, FILTER, WRAP_U, WRAP_V, STREAM, T>(p, t, q, o, channels)
}

/// All queries: the leading ones (up to the first 64-byte aligned result) through the scalar
/// path, then tasks of `TASK` queries in parallel, with streaming stores for large outputs.
pub(super) fn run<
    const W512: bool,
    const FILTER: u32,
    const WRAP_U: u32,
    const WRAP_V: u32,
    T: LoadTexel,
>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    let stream = out.len() * 4 >= STREAM_BYTES;
    // Results of a query are `channels` floats: with 4, 16-byte steps reach an aligned
    // address only from a 16-byte aligned start.
    let misalign = out.as_ptr() as usize % 64;
    let lead = if !stream || !misalign.is_multiple_of(4 * channels) {
        0
    } else {
        ((64 - misalign) % 64 / (4 * channels)).min(queries.len())
    };
    let stream = stream && (out.as_ptr() as usize + lead * 4 * channels).is_multiple_of(64);
    let (head_o, out) = out.split_at_mut(lead * channels);
    let (head_q, queries) = queries.split_at(lead);
    chunk::<FILTER, WRAP_U, WRAP_V, T>(p, t, head_q, head_o, channels);
    zip_tasks(out, TASK * channels, queries, TASK, &|o, q| {
        // SAFETY: `Lanes::widest` found every feature of the path taken; with `stream`, every
        // task's results start 64-byte aligned (TASK * 4 bytes a channel is a multiple of 64).
        unsafe {
            match (W512, stream) {
                (true, true) => {
                    chunk_avx512::<FILTER, WRAP_U, WRAP_V, true, T>(p, t, q, o, channels)
                }
                (true, false) => {
                    chunk_avx512::<FILTER, WRAP_U, WRAP_V, false, T>(p, t, q, o, channels)
                }
                (false, true) => {
                    chunk16_avx2::<FILTER, WRAP_U, WRAP_V, true, T>(p, t, q, o, channels)
                }
                (false, false) => {
                    chunk16_avx2::<FILTER, WRAP_U, WRAP_V, false, T>(p, t, q, o, channels)
                }
            }
        }
    });
}
