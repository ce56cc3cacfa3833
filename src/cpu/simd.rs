//! AVX2 lanes for the coordinate math of the 2D lookup (and of the 3D one, `prepare3_8`): eight
//! queries at a time go through the same steps as `sample` in `sample2d.rs` (`prepare3` in
//! `volume.rs`) (flush, non-finite test, matrix, period reduction,
//! fixed point, texel position, weight, wrap), each step the same IEEE or integer operation as
//! its scalar twin in `common.rs`, so the indices and weights are bit-identical (tested in
//! `tests/cpu_simd.rs`). The texel loads and the blend then run per query through the very
//! functions the scalar path uses.

#![cfg(target_arch = "x86_64")]

use super::common::*;
use super::sample2d::{finish_linear, finish_nearest, LoadTexel, Params};
use glam::{Vec2, Vec4};
use std::arch::x86_64::*;

#[inline(always)]
unsafe fn splat_i(x: i32) -> __m256i {
    _mm256_set1_epi32(x)
}

#[inline(always)]
unsafe fn splat_f(x: f32) -> __m256 {
    _mm256_set1_ps(x)
}

/// `flush_subnormal`: exponent field 0 (subnormal, +-0) becomes +0.0.
#[inline(always)]
unsafe fn flush_subnormal8(x: __m256) -> __m256 {
    let e = _mm256_and_si256(_mm256_castps_si256(x), splat_i(0x7f800000));
    let zero = _mm256_cmpeq_epi32(e, _mm256_setzero_si256());
    _mm256_andnot_ps(_mm256_castsi256_ps(zero), x)
}

/// `is_nonfinite`, as an all-ones lane mask.
#[inline(always)]
unsafe fn nonfinite8(x: __m256) -> __m256i {
    let e = _mm256_and_si256(_mm256_castps_si256(x), splat_i(0x7f800000));
    _mm256_cmpeq_epi32(e, splat_i(0x7f800000))
}

#[inline(always)]
unsafe fn reduce_period8(u: __m256, mode: u32) -> __m256 {
    let abs = _mm256_and_ps(u, _mm256_castsi256_ps(splat_i(0x7fffffff)));
    if mode == WRAP_REPEAT {
        let big = _mm256_cmp_ps::<_CMP_GE_OQ>(abs, splat_f(1.0));
        let r = _mm256_sub_ps(u, _mm256_floor_ps(u));
        return _mm256_blendv_ps(u, r, big);
    }
    if mode == WRAP_MIRROR {
        let big = _mm256_cmp_ps::<_CMP_GE_OQ>(abs, splat_f(2.0));
        let r = _mm256_sub_ps(
            u,
            _mm256_mul_ps(
                splat_f(2.0),
                _mm256_floor_ps(_mm256_mul_ps(u, splat_f(0.5))),
            ),
        );
        return _mm256_blendv_ps(u, r, big);
    }
    _mm256_min_ps(_mm256_max_ps(u, splat_f(-1.0)), splat_f(2.0))
}

#[inline(always)]
unsafe fn to_fixed8(c: __m256) -> __m256i {
    _mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(c, splat_f(FIX_SCALE))))
}

/// `texel_pos`: (index, frac).
#[inline(always)]
unsafe fn texel_pos8(fx: __m256i, n: __m256i, half: i32) -> (__m256i, __m256i) {
    let h = _mm256_mullo_epi32(_mm256_srai_epi32::<16>(fx), n);
    let l = _mm256_mullo_epi32(_mm256_and_si256(fx, splat_i(65535)), n);
    let s = _mm256_sub_epi32(
        _mm256_add_epi32(
            _mm256_slli_epi32::<16>(_mm256_and_si256(h, splat_i(8191))),
            _mm256_and_si256(l, splat_i(FIX_MASK)),
        ),
        splat_i(half),
    );
    let i = _mm256_add_epi32(
        _mm256_add_epi32(_mm256_srai_epi32::<13>(h), _mm256_srai_epi32::<29>(l)),
        _mm256_srai_epi32::<29>(s),
    );
    (i, _mm256_and_si256(s, splat_i(FIX_MASK)))
}

#[inline(always)]
unsafe fn weight8(frac: __m256i, bits: u32) -> __m256 {
    let shift = 29 - bits;
    let q = _mm256_sra_epi32(
        _mm256_add_epi32(frac, splat_i(1 << (shift - 1))),
        _mm_cvtsi32_si128(shift as i32),
    );
    _mm256_mul_ps(
        _mm256_cvtepi32_ps(q),
        splat_f(f32::from_bits((127 - bits) << 23)),
    )
}

#[inline(always)]
unsafe fn wrap_index8(i: __m256i, n: i32, mode: u32) -> __m256i {
    let zero = _mm256_setzero_si256();
    let nn = splat_i(n);
    if mode == WRAP_REPEAT {
        let mut r = _mm256_add_epi32(i, _mm256_and_si256(nn, _mm256_cmpgt_epi32(zero, i)));
        r = _mm256_add_epi32(r, _mm256_and_si256(nn, _mm256_cmpgt_epi32(zero, r)));
        let ge = _mm256_cmpgt_epi32(r, splat_i(n - 1));
        return _mm256_sub_epi32(r, _mm256_and_si256(nn, ge));
    }
    if mode == WRAP_MIRROR {
        let p = splat_i(2 * n);
        let mut r = _mm256_add_epi32(i, _mm256_and_si256(p, _mm256_cmpgt_epi32(zero, i)));
        r = _mm256_add_epi32(r, _mm256_and_si256(p, _mm256_cmpgt_epi32(zero, r)));
        let ge_p = _mm256_cmpgt_epi32(r, splat_i(2 * n - 1));
        r = _mm256_sub_epi32(r, _mm256_and_si256(p, ge_p));
        let ge_n = _mm256_cmpgt_epi32(r, splat_i(n - 1));
        let folded = _mm256_sub_epi32(splat_i(2 * n - 1), r);
        return _mm256_blendv_epi8(r, folded, ge_n);
    }
    if mode == WRAP_CLAMP {
        return _mm256_min_epi32(_mm256_max_epi32(i, zero), splat_i(n - 1));
    }
    let inside = _mm256_andnot_si256(_mm256_cmpgt_epi32(zero, i), _mm256_cmpgt_epi32(nn, i));
    _mm256_blendv_epi8(splat_i(-1), i, inside)
}

/// Eight queries' (x, y) from interleaved Vec2s.
#[inline(always)]
unsafe fn load_xy(q: &[Vec2]) -> (__m256, __m256) {
    let p = q.as_ptr() as *const f32;
    let a = _mm256_loadu_ps(p); // x0 y0 x1 y1 | x2 y2 x3 y3
    let b = _mm256_loadu_ps(p.add(8)); // x4 y4 x5 y5 | x6 y6 x7 y7
    let xs = _mm256_shuffle_ps::<0b10_00_10_00>(a, b); // x0 x1 x4 x5 | x2 x3 x6 x7
    let ys = _mm256_shuffle_ps::<0b11_01_11_01>(a, b);
    let fix =
        |v: __m256| _mm256_castpd_ps(_mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_castps_pd(v)));
    (fix(xs), fix(ys))
}

/// The texel loads of the AVX2 path: the format's SSE4.1 loader where it has one. Built only
/// inside `chunk_avx2`, so the CPU has SSE4.1.
pub(crate) struct Sse41<'a, T>(pub(crate) &'a T);

impl<T: LoadTexel> LoadTexel for Sse41<'_, T> {
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        // SAFETY: Sse41 exists only on the AVX2 path (see chunk_avx2).
        unsafe { self.0.load_texel_sse41(x, y) }
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0.texel_addr(x, y)
    }
    #[inline(always)]
    fn to_out(&self, v: Vec4) -> Vec4 {
        self.0.to_out(v)
    }
}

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
    let (nx, ny) = (splat_i(p.size[0]), splat_i(p.size[1]));
    let fx = to_fixed8(reduce_period8(x, WRAP_U));
    let fy = to_fixed8(reduce_period8(y, WRAP_V));
    let store =
        |dst: &mut [i32; 8], v: __m256i| _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v);
    if FILTER == FILTER_NEAREST {
        store(
            &mut b.idx[0],
            wrap_index8(texel_pos8(fx, nx, 0).0, p.size[0], WRAP_U),
        );
        store(
            &mut b.idx[2],
            wrap_index8(texel_pos8(fy, ny, 0).0, p.size[1], WRAP_V),
        );
        return;
    }
    let (px, fracx) = texel_pos8(fx, nx, FIX_HALF);
    let (py, fracy) = texel_pos8(fy, ny, FIX_HALF);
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
    super::sample2d::chunk::<FILTER, WRAP_U, WRAP_V, _>(
        p,
        t,
        &q[whole..],
        &mut o[whole * channels..],
        channels,
    );
}

/// Eight points' x, y and z lanes, subnormals flushed (`flush3` of each point).
#[inline(always)]
unsafe fn load_points8(q: &[glam::Vec3]) -> [__m256; 3] {
    // No closure here: a closure would be compiled without the caller's AVX2 and call every
    // intrinsic out of line.
    let mut v = [[0.0f32; 8]; 3];
    for (k, q) in q.iter().enumerate().take(8) {
        v[0][k] = q.x;
        v[1][k] = q.y;
        v[2][k] = q.z;
    }
    [
        flush_subnormal8(_mm256_loadu_ps(v[0].as_ptr())),
        flush_subnormal8(_mm256_loadu_ps(v[1].as_ptr())),
        flush_subnormal8(_mm256_loadu_ps(v[2].as_ptr())),
    ]
}

/// `nonfinite3` of eight points, as a lane mask.
#[inline(always)]
unsafe fn nonfinite3_8(c: &[__m256; 3]) -> __m256i {
    _mm256_or_si256(
        nonfinite8(c[0]),
        _mm256_or_si256(nonfinite8(c[1]), nonfinite8(c[2])),
    )
}

/// Eight 3D queries' coordinate math, as `prepare3` in `volume.rs` does it one by one (flush,
/// non-finite test, carving map, matrix, period reduction, fixed point, texel position, weight,
/// wrap), into their `Prep`s. `q` and `out` hold eight each.
///
/// # Safety
/// Call only from code compiled for AVX2 and FMA (`chunk3_avx2`).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn prepare3_8<const FILTER: u32>(
    p: &super::volume::Params3,
    q: &[glam::Vec3],
    out: &mut [super::volume::Prep],
) {
    let mut c = load_points8(q);
    let mut bad = nonfinite3_8(&c);
    if p.carve {
        for (a, ca) in c.iter_mut().enumerate() {
            let t = _mm256_mul_ps(
                _mm256_sub_ps(*ca, splat_f(p.carve_min[a])),
                splat_f(p.carve_scale[a]),
            );
            let flat = if p.carve_scale[a] == 0.0 {
                _mm256_castsi256_ps(splat_i(-1))
            } else {
                _mm256_setzero_ps()
            };
            *ca = flush_subnormal8(_mm256_blendv_ps(t, splat_f(0.5), flat));
        }
        bad = _mm256_or_si256(bad, nonfinite3_8(&c));
    }
    if p.use_matrix {
        let m = &p.m;
        let row = |r: usize| {
            _mm256_fmadd_ps(
                splat_f(m[0][r]),
                c[0],
                _mm256_fmadd_ps(
                    splat_f(m[1][r]),
                    c[1],
                    _mm256_fmadd_ps(splat_f(m[2][r]), c[2], splat_f(m[3][r])),
                ),
            )
        };
        c = [
            flush_subnormal8(row(0)),
            flush_subnormal8(row(1)),
            flush_subnormal8(row(2)),
        ];
        bad = _mm256_or_si256(bad, nonfinite3_8(&c));
    }
    // Lanes with a non-finite coordinate compute on 0.0; their Prep says "border".
    let badf = _mm256_castsi256_ps(bad);
    let mask = _mm256_movemask_ps(badf);
    let mut idx = [[0i32; 8]; 6];
    let mut w = [[0.0f32; 8]; 3];
    let store =
        |dst: &mut [i32; 8], v: __m256i| _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v);
    for a in 0..3 {
        let (n, mode) = (p.size[a], p.wrap[a]);
        let f = to_fixed8(reduce_period8(_mm256_andnot_ps(badf, c[a]), mode));
        if FILTER == FILTER_NEAREST {
            let i = wrap_index8(texel_pos8(f, splat_i(n), 0).0, n, mode);
            store(&mut idx[2 * a], i);
            store(&mut idx[2 * a + 1], i);
        } else {
            let (pos, frac) = texel_pos8(f, splat_i(n), FIX_HALF);
            store(&mut idx[2 * a], wrap_index8(pos, n, mode));
            store(
                &mut idx[2 * a + 1],
                wrap_index8(_mm256_add_epi32(pos, splat_i(1)), n, mode),
            );
            _mm256_storeu_ps(w[a].as_mut_ptr(), weight8(frac, p.weight_bits));
        }
    }
    for (k, o) in out.iter_mut().enumerate().take(8) {
        *o = if mask & (1 << k) != 0 {
            super::volume::Prep {
                done: Some(p.border),
                ..Default::default()
            }
        } else {
            super::volume::Prep {
                done: None,
                i: std::array::from_fn(|j| idx[j][k]),
                w: if FILTER == FILTER_NEAREST {
                    [0.0; 3]
                } else {
                    [w[0][k], w[1][k], w[2][k]]
                },
            }
        };
    }
}

/// Eight 1D queries' coordinate math, as `sample1` in `volume.rs` does it: the lanes whose
/// coordinate is not finite (bit k set: the border), the wrapped indices i0, i1 (nearest: i0)
/// and the weights.
///
/// # Safety
/// Call only from code compiled for AVX2 and FMA (`chunk1_avx2`).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn coords1_8<const FILTER: u32>(
    n: i32,
    mode: u32,
    bits: u32,
    u: &[f32],
) -> (i32, [i32; 8], [i32; 8], [f32; 8]) {
    let x = flush_subnormal8(_mm256_loadu_ps(u.as_ptr()));
    let bad = _mm256_castsi256_ps(nonfinite8(x));
    let f = to_fixed8(reduce_period8(_mm256_andnot_ps(bad, x), mode));
    let (mut i0, mut i1, mut w) = ([0i32; 8], [0i32; 8], [0.0f32; 8]);
    let store =
        |dst: &mut [i32; 8], v: __m256i| _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v);
    if FILTER == FILTER_NEAREST {
        store(
            &mut i0,
            wrap_index8(texel_pos8(f, splat_i(n), 0).0, n, mode),
        );
    } else {
        let (pos, frac) = texel_pos8(f, splat_i(n), FIX_HALF);
        store(&mut i0, wrap_index8(pos, n, mode));
        store(
            &mut i1,
            wrap_index8(_mm256_add_epi32(pos, splat_i(1)), n, mode),
        );
        _mm256_storeu_ps(w.as_mut_ptr(), weight8(frac, bits));
    }
    (_mm256_movemask_ps(bad), i0, i1, w)
}

// ---------------------------------------------------------------- cube maps

/// Eight directions through `prepare_cube::<MODE>` (`cube.rs`): `cube_face` as selects instead of
/// branches (the same comparisons, the same negations, the same division, add and multiply), then
/// the face coordinates' fixed-point steps. `d` and `out` hold eight each.
///
/// # Safety
/// Call only from code compiled for AVX2 and FMA (`chunk_avx2` in `cube.rs`).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn prepare_cube8<const MODE: u32>(
    n: i32,
    d: &[glam::Vec3],
    out: &mut [super::cube::CubePrep],
) {
    use super::cube::{MODE_LINEAR, MODE_NEAREST};
    let [x, y, z] = load_points8(d);
    let bad = nonfinite3_8(&[x, y, z]);
    let abs = |v: __m256| _mm256_and_ps(v, _mm256_castsi256_ps(splat_i(0x7fffffff)));
    let neg = |v: __m256| _mm256_xor_ps(v, splat_f(-0.0));
    let (ax, ay, az) = (abs(x), abs(y), abs(z));
    let ge = |a: __m256, b: __m256| _mm256_cmp_ps::<_CMP_GE_OQ>(a, b);
    let zero = _mm256_setzero_ps();
    // The branches of `cube_face`: z if az >= ax && az >= ay, else y if ay >= ax, else x.
    let zsel = _mm256_and_ps(ge(az, ax), ge(az, ay));
    let ysel = _mm256_andnot_ps(zsel, ge(ay, ax));
    let (xpos, ypos, zpos) = (ge(x, zero), ge(y, zero), ge(z, zero));
    let pick = |on_x: __m256, on_y: __m256, on_z: __m256| {
        _mm256_blendv_ps(_mm256_blendv_ps(on_x, on_y, ysel), on_z, zsel)
    };
    let ma = pick(ax, ay, az);
    let sc = pick(
        _mm256_blendv_ps(z, neg(z), xpos),
        x,
        _mm256_blendv_ps(neg(x), x, zpos),
    );
    let tc = pick(neg(y), _mm256_blendv_ps(neg(z), z, ypos), neg(y));
    let facei = |pos: __m256, plus: i32| {
        _mm256_sub_epi32(
            splat_i(plus + 1),
            _mm256_and_si256(_mm256_castps_si256(pos), splat_i(1)),
        )
    };
    let face = _mm256_castps_si256(pick(
        _mm256_castsi256_ps(facei(xpos, 0)),
        _mm256_castsi256_ps(facei(ypos, 2)),
        _mm256_castsi256_ps(facei(zpos, 4)),
    ));
    let none = _mm256_or_si256(
        bad,
        _mm256_castps_si256(_mm256_cmp_ps::<_CMP_EQ_OQ>(ma, zero)),
    );
    let face = _mm256_blendv_epi8(face, splat_i(CUBE_NONE as i32), none);
    let half = splat_f(0.5);
    let one = splat_f(1.0);
    // Lanes that select no face divide by 1 instead (their results are not used).
    let ma = _mm256_blendv_ps(ma, one, _mm256_castsi256_ps(none));
    let s = _mm256_mul_ps(_mm256_add_ps(_mm256_div_ps(sc, ma), one), half);
    let t = _mm256_mul_ps(_mm256_add_ps(_mm256_div_ps(tc, ma), one), half);
    let s = _mm256_blendv_ps(s, half, _mm256_castsi256_ps(none));
    let t = _mm256_blendv_ps(t, half, _mm256_castsi256_ps(none));
    let nn = splat_i(n);
    let mut idx = [[0i32; 8]; 4];
    let mut w = [[0.0f32; 8]; 2];
    let mut faces = [0u32; 8];
    let store =
        |dst: &mut [i32; 8], v: __m256i| _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v);
    _mm256_storeu_si256(faces.as_mut_ptr() as *mut __m256i, face);
    let mut edge = 0;
    if MODE == MODE_NEAREST {
        for (a, c) in [s, t].into_iter().enumerate() {
            let f = to_fixed8(reduce_period8(c, WRAP_CLAMP));
            store(
                &mut idx[2 * a],
                wrap_index8(texel_pos8(f, nn, 0).0, n, WRAP_CLAMP),
            );
        }
    } else {
        let mut outside = _mm256_setzero_si256();
        for (a, c) in [s, t].into_iter().enumerate() {
            let c = if MODE == MODE_LINEAR {
                reduce_period8(c, WRAP_CLAMP)
            } else {
                c
            };
            let (pos, frac) = texel_pos8(to_fixed8(c), nn, FIX_HALF);
            let pos1 = _mm256_add_epi32(pos, splat_i(1));
            if MODE == MODE_LINEAR {
                store(&mut idx[2 * a], wrap_index8(pos, n, WRAP_CLAMP));
                store(&mut idx[2 * a + 1], wrap_index8(pos1, n, WRAP_CLAMP));
            } else {
                store(&mut idx[2 * a], pos);
                store(&mut idx[2 * a + 1], pos1);
                outside = _mm256_or_si256(
                    outside,
                    _mm256_or_si256(
                        _mm256_cmpgt_epi32(_mm256_setzero_si256(), pos),
                        _mm256_cmpgt_epi32(pos1, splat_i(n - 1)),
                    ),
                );
            }
            _mm256_storeu_ps(w[a].as_mut_ptr(), weight8(frac, WEIGHT_BITS_MAX));
        }
        edge = _mm256_movemask_ps(_mm256_castsi256_ps(outside));
    }
    for (k, o) in out.iter_mut().enumerate().take(8) {
        *o = super::cube::CubePrep {
            face: faces[k],
            i: [idx[0][k], idx[1][k], idx[2][k], idx[3][k]],
            w: [w[0][k], w[1][k]],
            edge: faces[k] != CUBE_NONE && edge & (1 << k) != 0,
        };
    }
}

// ---------------------------------------------------------------- sphere maps

/// `normalize_safe` of eight vectors (already flushed by `load_points8`): zero for a zero or
/// non-finite vector, else `w / sqrt(dot(w, w))` with `w = v / max|v_i|`, the same IEEE
/// operations in the same order (the dot product as `(x x + y y) + z z`, no fma).
#[inline(always)]
unsafe fn normalize_safe8(v: [__m256; 3]) -> [__m256; 3] {
    let bad = nonfinite3_8(&v);
    let abs = _mm256_castsi256_ps(splat_i(0x7fffffff));
    let m = _mm256_max_ps(
        _mm256_and_ps(v[0], abs),
        _mm256_max_ps(_mm256_and_ps(v[1], abs), _mm256_and_ps(v[2], abs)),
    );
    let zero = _mm256_or_ps(
        _mm256_castsi256_ps(bad),
        _mm256_cmp_ps::<_CMP_EQ_OQ>(m, _mm256_setzero_ps()),
    );
    // Lanes that give zero divide by 1 instead.
    let m = _mm256_blendv_ps(m, splat_f(1.0), zero);
    let w = [
        _mm256_div_ps(v[0], m),
        _mm256_div_ps(v[1], m),
        _mm256_div_ps(v[2], m),
    ];
    let len = _mm256_sqrt_ps(dot8(w, w));
    let len = _mm256_blendv_ps(len, splat_f(1.0), zero);
    [
        _mm256_andnot_ps(zero, _mm256_div_ps(w[0], len)),
        _mm256_andnot_ps(zero, _mm256_div_ps(w[1], len)),
        _mm256_andnot_ps(zero, _mm256_div_ps(w[2], len)),
    ]
}

/// glam's `Vec3::dot`: `(a.x b.x + a.y b.y) + a.z b.z`, three multiplies and two adds.
#[inline(always)]
unsafe fn dot8(a: [__m256; 3], b: [__m256; 3]) -> __m256 {
    _mm256_add_ps(
        _mm256_add_ps(_mm256_mul_ps(a[0], b[0]), _mm256_mul_ps(a[1], b[1])),
        _mm256_mul_ps(a[2], b[2]),
    )
}

/// Eight reflections `reflect_dir(n, v)` (`common.rs`): `v - (2 (n . v)) n` for the normalized
/// normal (zero or non-finite normal: `v` unchanged), `v` as given (not flushed), the same bits.
/// `n`, `v` and `out` hold eight each.
///
/// # Safety
/// Call only from code compiled for AVX2 and FMA.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn reflect8(n: &[glam::Vec3], v: &[glam::Vec3], out: &mut [glam::Vec3]) {
    let nn = normalize_safe8(load_points8(n));
    let mut raw = [[0.0f32; 8]; 3];
    for (k, q) in v.iter().enumerate().take(8) {
        raw[0][k] = q.x;
        raw[1][k] = q.y;
        raw[2][k] = q.z;
    }
    let vv = [
        _mm256_loadu_ps(raw[0].as_ptr()),
        _mm256_loadu_ps(raw[1].as_ptr()),
        _mm256_loadu_ps(raw[2].as_ptr()),
    ];
    let k = _mm256_mul_ps(splat_f(2.0), dot8(nn, vv));
    for (a, r) in raw.iter_mut().enumerate() {
        _mm256_storeu_ps(
            r.as_mut_ptr(),
            _mm256_sub_ps(vv[a], _mm256_mul_ps(k, nn[a])),
        );
    }
    for (k, o) in out.iter_mut().enumerate().take(8) {
        *o = glam::Vec3::new(raw[0][k], raw[1][k], raw[2][k]);
    }
}

/// Eight normals' sphere-map uv, as `sphere_uv_parallel` (no views) or `sphere_uv_view` in
/// `common.rs` compute them one by one: the same bits (tests/cpu_simd.rs). `n`, `v` and `out`
/// hold eight each.
///
/// # Safety
/// Call only from code compiled for AVX2 and FMA (`sphere.rs`).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn sphere_uv8(n: &[glam::Vec3], v: Option<&[glam::Vec3]>, out: &mut [Vec2]) {
    let nn = normalize_safe8(load_points8(n));
    let half = splat_f(0.5);
    let one = splat_f(1.0);
    let (u, w) = match v {
        None => (
            _mm256_mul_ps(_mm256_add_ps(one, nn[0]), half),
            _mm256_mul_ps(_mm256_add_ps(one, nn[1]), half),
        ),
        Some(v) => {
            let vv = normalize_safe8(load_points8(v));
            // r = v - (2 (n . v)) n
            let k = _mm256_mul_ps(splat_f(2.0), dot8(nn, vv));
            let r = [
                _mm256_sub_ps(vv[0], _mm256_mul_ps(k, nn[0])),
                _mm256_sub_ps(vv[1], _mm256_mul_ps(k, nn[1])),
                _mm256_sub_ps(vv[2], _mm256_mul_ps(k, nn[2])),
            ];
            let z1 = _mm256_add_ps(r[2], one);
            let sum = _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(r[0], r[0]), _mm256_mul_ps(r[1], r[1])),
                _mm256_mul_ps(z1, z1),
            );
            let m = _mm256_mul_ps(splat_f(2.0), _mm256_sqrt_ps(sum));
            let zero = _mm256_setzero_ps();
            let singular = _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_LE_OQ>(m, zero),
                _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_EQ_OQ>(dot8(nn, nn), zero),
                    _mm256_cmp_ps::<_CMP_EQ_OQ>(dot8(vv, vv), zero),
                ),
            );
            let m = _mm256_blendv_ps(m, one, singular);
            (
                _mm256_blendv_ps(_mm256_add_ps(_mm256_div_ps(r[0], m), half), half, singular),
                _mm256_blendv_ps(_mm256_add_ps(_mm256_div_ps(r[1], m), half), half, singular),
            )
        }
    };
    // `unit_square`.
    let unit = |x: __m256| _mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), one);
    let (u, w) = (unit(u), unit(w));
    let (mut us, mut ws) = ([0.0f32; 8], [0.0f32; 8]);
    _mm256_storeu_ps(us.as_mut_ptr(), u);
    _mm256_storeu_ps(ws.as_mut_ptr(), w);
    for (k, o) in out.iter_mut().enumerate().take(8) {
        *o = Vec2::new(us[k], ws[k]);
    }
}

// ---------------------------------------------------------------- procedural textures

/// `split` of eight floats: (24-bit significand, 0 for zero/subnormal; exponent; sign mask).
#[inline(always)]
unsafe fn split8(x: __m256) -> (__m256i, __m256i, __m256i) {
    let b = _mm256_castps_si256(x);
    let ex = _mm256_and_si256(_mm256_srli_epi32::<23>(b), splat_i(255));
    let zero = _mm256_cmpeq_epi32(ex, _mm256_setzero_si256());
    let m = _mm256_or_si256(_mm256_and_si256(b, splat_i(0x7fffff)), splat_i(0x800000));
    let m = _mm256_andnot_si256(zero, m);
    let e = _mm256_andnot_si256(zero, _mm256_sub_epi32(ex, splat_i(150)));
    let neg = _mm256_andnot_si256(zero, _mm256_srai_epi32::<31>(b));
    (m, e, neg)
}

/// `mul24` of eight significands by one: the three 16-bit limbs.
#[inline(always)]
unsafe fn mul24_8(a: __m256i, b: u32) -> [__m256i; 3] {
    let lo16 = splat_i(65535);
    let a0 = _mm256_and_si256(a, lo16);
    let a1 = _mm256_srli_epi32::<16>(a);
    let (b0, b1) = (splat_i((b & 65535) as i32), splat_i((b >> 16) as i32));
    let p00 = _mm256_mullo_epi32(a0, b0);
    let mid = _mm256_add_epi32(_mm256_mullo_epi32(a0, b1), _mm256_mullo_epi32(a1, b0));
    let c = _mm256_add_epi32(_mm256_srli_epi32::<16>(p00), _mm256_and_si256(mid, lo16));
    let l1 = _mm256_and_si256(c, lo16);
    let c = _mm256_add_epi32(
        _mm256_add_epi32(_mm256_srli_epi32::<16>(c), _mm256_srli_epi32::<16>(mid)),
        _mm256_mullo_epi32(a1, b1),
    );
    [_mm256_and_si256(p00, lo16), l1, c]
}

/// `fixed_mod256` of eight coordinates by one frequency (every case computed, then selected).
#[inline(always)]
unsafe fn fixed_mod256_8(x: __m256, s: f32) -> __m256i {
    let (ma, ea, nega) = split8(x);
    let b = super::procedural::split(s);
    let zero = _mm256_or_si256(
        _mm256_cmpeq_epi32(ma, _mm256_setzero_si256()),
        splat_i(-((b.m == 0) as i32)),
    );
    let m = mul24_8(ma, b.m);
    let lo = _mm256_or_si256(m[0], _mm256_slli_epi32::<16>(m[1]));
    let hi = m[2];
    let sh = _mm256_add_epi32(ea, splat_i(b.e + 24));
    let one = splat_i(1);
    let nz =
        |v: __m256i| _mm256_xor_si256(_mm256_cmpeq_epi32(v, _mm256_setzero_si256()), splat_i(-1));
    // sh >= 32: q = 0. 0 <= sh < 32: q = lo << sh.
    let q_b = _mm256_sllv_epi32(lo, sh);
    // -32 < sh < 0: k = -sh.
    let k = _mm256_sub_epi32(_mm256_setzero_si256(), sh);
    let q_c = _mm256_or_si256(
        _mm256_srlv_epi32(lo, k),
        _mm256_sllv_epi32(hi, _mm256_sub_epi32(splat_i(32), k)),
    );
    let rem_c = nz(_mm256_and_si256(
        lo,
        _mm256_sub_epi32(_mm256_sllv_epi32(one, k), one),
    ));
    // -48 < sh <= -32: k2 = -sh - 32.
    let k2 = _mm256_sub_epi32(k, splat_i(32));
    let q_d = _mm256_srlv_epi32(hi, k2);
    let rem_d = _mm256_or_si256(
        nz(lo),
        nz(_mm256_and_si256(
            hi,
            _mm256_sub_epi32(_mm256_sllv_epi32(one, k2), one),
        )),
    );
    let ge32 = _mm256_cmpgt_epi32(sh, splat_i(31));
    let ge0 = _mm256_cmpgt_epi32(sh, splat_i(-1));
    let gtm32 = _mm256_cmpgt_epi32(sh, splat_i(-32));
    let gtm48 = _mm256_cmpgt_epi32(sh, splat_i(-48));
    let mut q = _mm256_setzero_si256(); // sh <= -48
    let mut rem = splat_i(-1);
    q = _mm256_blendv_epi8(q, q_d, gtm48);
    rem = _mm256_blendv_epi8(rem, rem_d, gtm48);
    q = _mm256_blendv_epi8(q, q_c, gtm32);
    rem = _mm256_blendv_epi8(rem, rem_c, gtm32);
    q = _mm256_blendv_epi8(q, q_b, ge0);
    rem = _mm256_andnot_si256(ge0, rem);
    q = _mm256_andnot_si256(ge32, q);
    let neg = _mm256_xor_si256(nega, splat_i(-((b.neg) as i32)));
    // floor(-v) = -ceil(v): 0 - q - rem (rem is 0 or -1 as a mask: subtracting 1 = adding it).
    let negated = _mm256_add_epi32(_mm256_sub_epi32(_mm256_setzero_si256(), q), rem);
    let r = _mm256_blendv_epi8(q, negated, neg);
    _mm256_andnot_si256(zero, r)
}

/// `hash3` of eight lattice points.
#[inline(always)]
unsafe fn hash3_8(i: __m256i, j: __m256i, k: __m256i, seed: u32) -> __m256i {
    let c = |v: u32| splat_i(v as i32);
    let mut h = _mm256_xor_si256(
        _mm256_xor_si256(c(seed), _mm256_mullo_epi32(i, c(0x8da6b343))),
        _mm256_xor_si256(
            _mm256_mullo_epi32(j, c(0xd8163841)),
            _mm256_mullo_epi32(k, c(0xcb1ab31f)),
        ),
    );
    h = _mm256_xor_si256(h, _mm256_srli_epi32::<16>(h));
    h = _mm256_mullo_epi32(h, c(0x7feb352d));
    h = _mm256_xor_si256(h, _mm256_srli_epi32::<15>(h));
    h = _mm256_mullo_epi32(h, c(0x846ca68b));
    _mm256_xor_si256(h, _mm256_srli_epi32::<16>(h))
}

#[inline(always)]
unsafe fn lattice8(i: __m256i, j: __m256i, k: __m256i, seed: u32) -> __m256 {
    let h = _mm256_srli_epi32::<8>(hash3_8(i, j, k, seed));
    _mm256_mul_ps(_mm256_cvtepi32_ps(h), splat_f(5.9604645e-8))
}

#[inline(always)]
unsafe fn lerp1_8(a: __m256, b: __m256, t: __m256) -> __m256 {
    _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t))
}

/// `value_noise` of eight points.
#[inline(always)]
unsafe fn value_noise8(c: &[__m256; 3], s: f32, seed: u32) -> __m256 {
    let mut i0 = [_mm256_setzero_si256(); 3];
    let mut i1 = i0;
    let mut w = [_mm256_setzero_ps(); 3];
    for a in 0..3 {
        let f = fixed_mod256_8(c[a], s);
        i0[a] = _mm256_srli_epi32::<24>(f);
        i1[a] = _mm256_and_si256(_mm256_add_epi32(i0[a], splat_i(1)), splat_i(255));
        let t = _mm256_mul_ps(
            _mm256_cvtepi32_ps(_mm256_and_si256(f, splat_i(0xffffff))),
            splat_f(5.9604645e-8),
        );
        w[a] = _mm256_mul_ps(
            _mm256_mul_ps(t, t),
            _mm256_sub_ps(splat_f(3.0), _mm256_mul_ps(splat_f(2.0), t)),
        );
    }
    let l = |x: __m256i, y: __m256i, z: __m256i| lattice8(x, y, z, seed);
    let x00 = lerp1_8(l(i0[0], i0[1], i0[2]), l(i1[0], i0[1], i0[2]), w[0]);
    let x10 = lerp1_8(l(i0[0], i1[1], i0[2]), l(i1[0], i1[1], i0[2]), w[0]);
    let x01 = lerp1_8(l(i0[0], i0[1], i1[2]), l(i1[0], i0[1], i1[2]), w[0]);
    let x11 = lerp1_8(l(i0[0], i1[1], i1[2]), l(i1[0], i1[1], i1[2]), w[0]);
    lerp1_8(lerp1_8(x00, x10, w[1]), lerp1_8(x01, x11, w[1]), w[2])
}

/// `stripe_bright` of eight coordinates for one omega, as a lane mask.
#[inline(always)]
unsafe fn stripe_bright8(omega: f32, x: __m256) -> __m256i {
    let a = super::procedural::split(omega);
    let (mx, ex, negx) = split8(x);
    let zero = _mm256_or_si256(
        _mm256_cmpeq_epi32(mx, _mm256_setzero_si256()),
        splat_i(-((a.m == 0) as i32)),
    );
    let neg = _mm256_xor_si256(negx, splat_i(-(a.neg as i32)));
    let e = _mm256_add_epi32(ex, splat_i(a.e));
    let small = _mm256_cmpgt_epi32(splat_i(-47), e);
    let m = mul24_8(mx, a.m);
    let table = super::procedural::INV_PI_BITS.as_ptr() as *const i32;
    let one = splat_i(1);
    let word = |j: __m256i| {
        // j >= 1: bits from word (j - 1) / 32 at offset (j - 1) % 32 (a count of 32 shifts
        // everything out, as the scalar path's o = 0 case keeps the word alone).
        let jm1 = _mm256_sub_epi32(j, one);
        let w = _mm256_max_epi32(_mm256_srai_epi32::<5>(jm1), _mm256_setzero_si256());
        let w = _mm256_min_epi32(w, splat_i(9));
        let o = _mm256_and_si256(jm1, splat_i(31));
        let t0 = _mm256_i32gather_epi32::<4>(table, w);
        let t1 = _mm256_i32gather_epi32::<4>(table, _mm256_add_epi32(w, one));
        let pos = _mm256_or_si256(
            _mm256_sllv_epi32(t0, o),
            _mm256_srlv_epi32(t1, _mm256_sub_epi32(splat_i(32), o)),
        );
        // j < 1: the first word shifted right by 1 - j (0 from 32 on).
        let t00 = splat_i(super::procedural::INV_PI_BITS[0] as i32);
        let before = _mm256_srlv_epi32(t00, _mm256_sub_epi32(one, j));
        _mm256_blendv_epi8(pos, before, _mm256_cmpgt_epi32(one, j))
    };
    let lo16 = splat_i(65535);
    let mut wl = [_mm256_setzero_si256(); 8];
    for i in 0..4 {
        let wd = word(_mm256_add_epi32(e, splat_i(32 * i as i32)));
        wl[7 - 2 * i] = _mm256_srli_epi32::<16>(wd);
        wl[6 - 2 * i] = _mm256_and_si256(wd, lo16);
    }
    let mut acc = [_mm256_setzero_si256(); 9];
    for i in 0..3 {
        for k in 0..8 - i {
            let p = _mm256_mullo_epi32(m[i], wl[k]);
            acc[i + k] = _mm256_add_epi32(acc[i + k], _mm256_and_si256(p, lo16));
            acc[i + k + 1] = _mm256_add_epi32(acc[i + k + 1], _mm256_srli_epi32::<16>(p));
        }
    }
    for k in 0..7 {
        acc[k + 1] = _mm256_add_epi32(acc[k + 1], _mm256_srli_epi32::<16>(acc[k]));
        acc[k] = _mm256_and_si256(acc[k], lo16);
    }
    let odd = _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_srli_epi32::<15>(acc[7]), one), one);
    // bright = (odd == neg); small: !neg; zero: false.
    let big = _mm256_xor_si256(_mm256_xor_si256(odd, neg), splat_i(-1));
    let notneg = _mm256_xor_si256(neg, splat_i(-1));
    _mm256_andnot_si256(zero, _mm256_blendv_epi8(big, notneg, small))
}

/// Eight points of a procedural texture, as `evaluate::<KIND>` in `procedural.rs` does them.
///
/// # Safety
/// Call only from code compiled for AVX2 and FMA (`chunk_avx2` there).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn procedural8<const KIND: u32>(
    p: &super::procedural::Params,
    q: &[glam::Vec3],
    out: &mut [Vec4],
) {
    use super::procedural::{AXIS_DIRECTION, PROC_CHECKER, PROC_STRIPES};
    let c = load_points8(q);
    let mut bad = nonfinite3_8(&c);
    let c = c.map(|v| _mm256_andnot_ps(_mm256_castsi256_ps(bad), v));
    let pick: __m256i; // bright lanes (stripes, checker)
    let mut v = [0.0f32; 8]; // noise values
    if KIND == PROC_STRIPES {
        let x = if p.axis == AXIS_DIRECTION {
            let d = p.dir;
            let x = _mm256_add_ps(
                _mm256_add_ps(
                    _mm256_mul_ps(splat_f(d.x), c[0]),
                    _mm256_mul_ps(splat_f(d.y), c[1]),
                ),
                _mm256_mul_ps(splat_f(d.z), c[2]),
            );
            let x = flush_subnormal8(x);
            bad = _mm256_or_si256(bad, nonfinite8(x));
            _mm256_andnot_ps(_mm256_castsi256_ps(bad), x)
        } else {
            c[p.axis.min(2) as usize]
        };
        pick = stripe_bright8(p.freq, x);
    } else if KIND == PROC_CHECKER {
        let par = _mm256_and_si256(
            _mm256_xor_si256(
                fixed_mod256_8(c[0], p.freq),
                _mm256_xor_si256(fixed_mod256_8(c[1], p.freq), fixed_mod256_8(c[2], p.freq)),
            ),
            splat_i(0x1000000),
        );
        pick = _mm256_cmpeq_epi32(par, _mm256_setzero_si256());
    } else {
        _mm256_storeu_ps(v.as_mut_ptr(), value_noise8(&c, p.freq, p.seed));
        pick = _mm256_setzero_si256();
    }
    let bad = _mm256_movemask_ps(_mm256_castsi256_ps(bad));
    let pick = _mm256_movemask_ps(_mm256_castsi256_ps(pick));
    for k in 0..8 {
        out[k] = if bad & (1 << k) != 0 {
            Vec4::ZERO
        } else if KIND == PROC_STRIPES || KIND == PROC_CHECKER {
            if pick & (1 << k) != 0 {
                p.bright
            } else {
                p.dark
            }
        } else {
            lerp(p.dark, p.bright, v[k])
        };
    }
}
