//! The AVX2 lanes every CPU twin shares: eight f32 or i32 lanes through the steps of `common.rs`
//! (flush, non-finite test, period reduction, fixed point, texel position, weight, wrap,
//! normalization), each step the same IEEE or integer operation as its scalar twin, so indices
//! and weights are bit-identical (tests/all/cpu_simd.rs). The twins (`sample2d.rs`, `sample1d.rs`,
//! `sample3d.rs`, `cube_sample.rs`, `sphere_map.rs`, `procedural.rs`) import these; nothing here
//! imports a twin.
//!
//! Soundness: every function in `src/cpu/` that enables a `target_feature` enables only features
//! of [`CHECKED_FEATURES`], and is called only after [`has_avx2`] found all of them at run time
//! (`tests/all/cpu_simd.rs` reads the sources and holds every `target_feature` list to this one).

/// The features the AVX2 paths may enable; [`has_avx2`] checks every one before any is used.
pub const CHECKED_FEATURES: [&str; 8] = [
    "avx2", "fma", "bmi1", "bmi2", "lzcnt", "popcnt", "sse4.1", "sse4.2",
];

/// True when the CPU has every feature of [`CHECKED_FEATURES`] (detected once, then cached).
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static HAS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *HAS.get_or_init(|| {
            std::is_x86_feature_detected!("avx2")
                && std::is_x86_feature_detected!("fma")
                && std::is_x86_feature_detected!("bmi1")
                && std::is_x86_feature_detected!("bmi2")
                && std::is_x86_feature_detected!("lzcnt")
                && std::is_x86_feature_detected!("popcnt")
                && std::is_x86_feature_detected!("sse4.1")
                && std::is_x86_feature_detected!("sse4.2")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::*;

#[cfg(target_arch = "x86_64")]
mod x86 {
    use crate::cpu::common::*;
    use glam::Vec2;
    use std::arch::x86_64::*;

    #[inline(always)]
    pub(crate) unsafe fn splat_i(x: i32) -> __m256i {
        _mm256_set1_epi32(x)
    }

    #[inline(always)]
    pub(crate) unsafe fn splat_f(x: f32) -> __m256 {
        _mm256_set1_ps(x)
    }

    /// `flush_subnormal`: exponent field 0 (subnormal, +-0) becomes +0.0.
    #[inline(always)]
    pub(crate) unsafe fn flush_subnormal8(x: __m256) -> __m256 {
        let e = _mm256_and_si256(_mm256_castps_si256(x), splat_i(0x7f800000));
        let zero = _mm256_cmpeq_epi32(e, _mm256_setzero_si256());
        _mm256_andnot_ps(_mm256_castsi256_ps(zero), x)
    }

    /// `is_nonfinite`, as an all-ones lane mask.
    #[inline(always)]
    pub(crate) unsafe fn nonfinite8(x: __m256) -> __m256i {
        let e = _mm256_and_si256(_mm256_castps_si256(x), splat_i(0x7f800000));
        _mm256_cmpeq_epi32(e, splat_i(0x7f800000))
    }

    #[inline(always)]
    pub(crate) unsafe fn reduce_period8(u: __m256, mode: u32) -> __m256 {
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

    /// `texel_pos` of eight coordinates (finite, in [-2, 2]): y = floor(c n 2^29) - half in f64,
    /// where the product is exact (24 + 16 significant bits), then i = floor(y / 2^29) and
    /// frac = y - i 2^29, exact integers converted to i32: the scalar path's bits.
    #[inline(always)]
    pub(crate) unsafe fn texel_pos8(c: __m256, n: i32, half: i32) -> (__m256i, __m256i) {
        let c = flush_subnormal8(c);
        let scale = _mm256_set1_pd(n as f64 * FIX_SCALE as f64);
        let (i0, f0) = texel_pos4(_mm256_castps256_ps128(c), scale, half);
        let (i1, f1) = texel_pos4(_mm256_extractf128_ps::<1>(c), scale, half);
        (_mm256_set_m128i(i1, i0), _mm256_set_m128i(f1, f0))
    }

    /// Four lanes of `texel_pos8`, in f64.
    #[inline(always)]
    unsafe fn texel_pos4(c: __m128, scale: __m256d, half: i32) -> (__m128i, __m128i) {
        let x = _mm256_mul_pd(_mm256_cvtps_pd(c), scale);
        let y = _mm256_sub_pd(_mm256_floor_pd(x), _mm256_set1_pd(half as f64));
        let i = _mm256_floor_pd(_mm256_mul_pd(y, _mm256_set1_pd(1.0 / FIX_SCALE as f64)));
        let frac = _mm256_sub_pd(y, _mm256_mul_pd(i, _mm256_set1_pd(FIX_SCALE as f64)));
        (_mm256_cvtpd_epi32(i), _mm256_cvtpd_epi32(frac))
    }

    #[inline(always)]
    pub(crate) unsafe fn weight8(frac: __m256i, bits: u32) -> __m256 {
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
    pub(crate) unsafe fn wrap_index8(i: __m256i, n: i32, mode: u32) -> __m256i {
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
    pub(crate) unsafe fn load_xy(q: &[Vec2]) -> (__m256, __m256) {
        let p = q.as_ptr() as *const f32;
        let a = _mm256_loadu_ps(p); // x0 y0 x1 y1 | x2 y2 x3 y3
        let b = _mm256_loadu_ps(p.add(8)); // x4 y4 x5 y5 | x6 y6 x7 y7
        let xs = _mm256_shuffle_ps::<0b10_00_10_00>(a, b); // x0 x1 x4 x5 | x2 x3 x6 x7
        let ys = _mm256_shuffle_ps::<0b11_01_11_01>(a, b);
        let fix = |v: __m256| {
            _mm256_castpd_ps(_mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_castps_pd(v)))
        };
        (fix(xs), fix(ys))
    }

    /// Eight points' x, y and z lanes, subnormals flushed (`flush3` of each point).
    #[inline(always)]
    pub(crate) unsafe fn load_points8(q: &[glam::Vec3]) -> [__m256; 3] {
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
    pub(crate) unsafe fn nonfinite3_8(c: &[__m256; 3]) -> __m256i {
        _mm256_or_si256(
            nonfinite8(c[0]),
            _mm256_or_si256(nonfinite8(c[1]), nonfinite8(c[2])),
        )
    }

    /// `normalize_safe` of eight vectors (already flushed by `load_points8`): zero for a zero or
    /// non-finite vector, else `w / sqrt(dot(w, w))` with `w = v / max|v_i|`, the same IEEE
    /// operations in the same order (the dot product as `(x x + y y) + z z`, no fma).
    #[inline(always)]
    pub(crate) unsafe fn normalize_safe8(v: [__m256; 3]) -> [__m256; 3] {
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
    pub(crate) unsafe fn dot8(a: [__m256; 3], b: [__m256; 3]) -> __m256 {
        _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(a[0], b[0]), _mm256_mul_ps(a[1], b[1])),
            _mm256_mul_ps(a[2], b[2]),
        )
    }
}
