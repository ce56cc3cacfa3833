//! The CPU twin of `kernels/sample2d.wgsl`: bulk 2D lookup, the same steps in the same order.

use super::common::*;
use super::lanes::has_avx2;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample2d::Sample2d;
use crate::Texture2d;
use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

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
    /// Use the AVX2 lanes when the CPU has them (off only to test them against the scalar path).
    pub simd: bool,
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
            simd: true,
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

/// One query, as `sample` in the WGSL. The filter and wrap modes are const parameters, as they
/// are override constants on the GPU: each combination is compiled on its own, with no per-query
/// branch on a mode the scene fixed.
#[inline(always)]
fn sample<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    t: &impl LoadTexel,
    q_in: Vec2,
) -> Vec4 {
    let mut q = Vec2::new(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if is_nonfinite(q.x) || is_nonfinite(q.y) {
        return p.border;
    }
    if p.use_matrix {
        q = apply_matrix(p.m[0], p.m[1], p.m[2], q);
        q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
        if is_nonfinite(q.x) || is_nonfinite(q.y) {
            return p.border;
        }
    }
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], WRAP_U);
        let y = axis_nearest(q.y, p.size[1], WRAP_V);
        return finish_nearest(p, t, x, y);
    }
    let ax = axis_linear(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], WRAP_V, p.weight_bits);
    finish_linear(p, t, ax, ay)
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
/// `avx2` module below, which computes the same bits eight queries at a time).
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

fn run<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    let avx2 = p.simd && has_avx2();
    out.par_chunks_mut(TASK * channels)
        .zip(queries.par_chunks(TASK))
        .for_each(|(o, q)| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                unsafe { avx2::chunk_avx2::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels) };
                return;
            }
            let _ = avx2;
            chunk::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels)
        });
}

/// Picks the compiled loop for the sampler's filter and wrap modes.
fn dispatch<T: LoadTexel>(p: &Params, t: &T, q: &[Vec2], out: &mut [f32], ch: usize) {
    macro_rules! wrap_v {
        ($f:ident, $u:ident) => {
            match p.wrap_v {
                WRAP_REPEAT => run::<$f, $u, WRAP_REPEAT, T>(p, t, q, out, ch),
                WRAP_MIRROR => run::<$f, $u, WRAP_MIRROR, T>(p, t, q, out, ch),
                WRAP_CLAMP => run::<$f, $u, WRAP_CLAMP, T>(p, t, q, out, ch),
                _ => run::<$f, $u, WRAP_BORDER, T>(p, t, q, out, ch),
            }
        };
    }
    macro_rules! wrap_u {
        ($f:ident) => {
            match p.wrap_u {
                WRAP_REPEAT => wrap_v!($f, WRAP_REPEAT),
                WRAP_MIRROR => wrap_v!($f, WRAP_MIRROR),
                WRAP_CLAMP => wrap_v!($f, WRAP_CLAMP),
                _ => wrap_v!($f, WRAP_BORDER),
            }
        };
    }
    if p.filter == FILTER_NEAREST {
        wrap_u!(FILTER_NEAREST)
    } else {
        wrap_u!(FILTER_LINEAR)
    }
}

/// Samples `tex` at every query into `out` (`queries.len() * channels` floats, checked by the
/// caller, as the description).
pub(crate) fn sample_2d(
    tex: &Texture2d,
    d: &Sample2d,
    queries: &[Vec2],
    out: &mut [f32],
    simd: bool,
) {
    let channels = tex.format().channels();
    let mut p = Params::new(d);
    p.simd = simd;
    let w = tex.width() as usize;
    with_loader!(&tex.texels, w, |t| dispatch(&p, t, queries, out, channels));
}

/// The AVX2 path of the 2D lookup: eight queries at a time through the same steps as `sample`
/// (flush, non-finite test, matrix, period reduction, fixed point, texel position, weight, wrap),
/// each the same IEEE or integer operation (`lanes.rs`), so the indices and weights are
/// bit-identical (tests/cpu_simd.rs); the texel loads and the blend run per query through the
/// scalar path's own functions.
#[cfg(target_arch = "x86_64")]
mod avx2 {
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

    #[inline(always)]
    unsafe fn coords8<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
        p: &Params,
        q: &[Vec2],
        b: &mut Batch,
    ) {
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
        // Lanes with a non-finite coordinate compute on 0.0 and get the border in `finish8`.
        let badf = _mm256_castsi256_ps(bad);
        x = _mm256_andnot_ps(badf, x);
        y = _mm256_andnot_ps(badf, y);
        b.bad = _mm256_movemask_ps(badf);
        let fx = reduce_period8(x, WRAP_U);
        let fy = reduce_period8(y, WRAP_V);
        let store = |dst: &mut [i32; 8], v: __m256i| {
            _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v)
        };
        if FILTER == FILTER_NEAREST {
            store(
                &mut b.idx[0],
                wrap_index8(texel_pos8(fx, p.size[0], 0).0, p.size[0], WRAP_U),
            );
            store(
                &mut b.idx[2],
                wrap_index8(texel_pos8(fy, p.size[1], 0).0, p.size[1], WRAP_V),
            );
            return;
        }
        let (px, fracx) = texel_pos8(fx, p.size[0], FIX_HALF);
        let (py, fracy) = texel_pos8(fy, p.size[1], FIX_HALF);
        let one = splat_i(1);
        store(&mut b.idx[0], wrap_index8(px, p.size[0], WRAP_U));
        store(
            &mut b.idx[1],
            wrap_index8(_mm256_add_epi32(px, one), p.size[0], WRAP_U),
        );
        store(&mut b.idx[2], wrap_index8(py, p.size[1], WRAP_V));
        store(
            &mut b.idx[3],
            wrap_index8(_mm256_add_epi32(py, one), p.size[1], WRAP_V),
        );
        _mm256_storeu_ps(b.wx.as_mut_ptr(), weight8(fracx, p.weight_bits));
        _mm256_storeu_ps(b.wy.as_mut_ptr(), weight8(fracy, p.weight_bits));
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
}
