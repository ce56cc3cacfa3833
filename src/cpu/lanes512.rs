//! The AVX-512 lanes: sixteen f32 or i32 lanes through the steps of `common.rs` (flush,
//! non-finite test, period reduction, texel position, weight, wrap), each step the same IEEE or
//! integer operation as its scalar twin and as its eight-lane twin in `lanes.rs`, so indices and
//! weights are bit-identical (tests/all/cpu_simd.rs runs all three paths). `sample2d.rs` imports
//! these; nothing here imports a twin.
//!
//! Soundness: every function that enables an AVX-512 feature enables only features of
//! [`CHECKED_FEATURES`] and [`lanes::CHECKED_FEATURES`](super::lanes::CHECKED_FEATURES), and is
//! called only after [`has_avx512`] found all of them at run time (`tests/all/cpu_simd.rs` reads the
//! sources and holds every `target_feature` list to these).

/// The vector paths of the CPU twins, narrowest first. [`Lanes::widest`] is the one a call takes:
/// the widest the CPU has, at most the one asked for (tests ask for each in turn).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Lanes {
    /// One query at a time.
    Scalar,
    /// Eight lanes (AVX2, FMA and the features of `lanes::CHECKED_FEATURES`).
    Avx2,
    /// Sixteen lanes (AVX-512 F, BW, DQ, VL on top of AVX2: [`CHECKED_FEATURES`]).
    Avx512,
}

impl Lanes {
    /// The widest path this CPU runs, at most `self`.
    pub fn widest(self) -> Lanes {
        if self >= Lanes::Avx512 && has_avx512() {
            Lanes::Avx512
        } else if self >= Lanes::Avx2 && super::lanes::has_avx2() {
            Lanes::Avx2
        } else {
            Lanes::Scalar
        }
    }
}

/// The features the AVX-512 paths may enable on top of the AVX2 ones; [`has_avx512`] checks every
/// one of both lists.
pub const CHECKED_FEATURES: [&str; 4] = ["avx512f", "avx512bw", "avx512dq", "avx512vl"];

/// True when the CPU has every feature of [`CHECKED_FEATURES`] and every AVX2-path feature
/// ([`super::lanes::has_avx2`]); detected once, then cached.
pub fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static HAS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *HAS.get_or_init(|| {
            super::lanes::has_avx2()
                && std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512bw")
                && std::is_x86_feature_detected!("avx512dq")
                && std::is_x86_feature_detected!("avx512vl")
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
    pub(crate) unsafe fn splat16_i(x: i32) -> __m512i {
        _mm512_set1_epi32(x)
    }

    #[inline(always)]
    pub(crate) unsafe fn splat16_f(x: f32) -> __m512 {
        _mm512_set1_ps(x)
    }

    /// `flush_subnormal`: exponent field 0 (subnormal, +-0) becomes +0.0.
    #[inline(always)]
    pub(crate) unsafe fn flush_subnormal16(x: __m512) -> __m512 {
        let normal = _mm512_test_epi32_mask(_mm512_castps_si512(x), splat16_i(0x7f800000));
        _mm512_maskz_mov_ps(normal, x)
    }

    /// `is_nonfinite`, as a lane mask.
    #[inline(always)]
    pub(crate) unsafe fn nonfinite16(x: __m512) -> __mmask16 {
        let e = _mm512_and_si512(_mm512_castps_si512(x), splat16_i(0x7f800000));
        _mm512_cmpeq_epi32_mask(e, splat16_i(0x7f800000))
    }

    #[inline(always)]
    unsafe fn floor16(x: __m512) -> __m512 {
        _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x)
    }

    #[inline(always)]
    pub(crate) unsafe fn reduce_period16(u: __m512, mode: u32) -> __m512 {
        let abs = _mm512_abs_ps(u);
        if mode == WRAP_REPEAT {
            let big = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(abs, splat16_f(1.0));
            let r = _mm512_sub_ps(u, floor16(u));
            return _mm512_mask_mov_ps(u, big, r);
        }
        if mode == WRAP_MIRROR {
            let big = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(abs, splat16_f(2.0));
            let h = floor16(_mm512_mul_ps(u, splat16_f(0.5)));
            let r = _mm512_sub_ps(u, _mm512_mul_ps(splat16_f(2.0), h));
            return _mm512_mask_mov_ps(u, big, r);
        }
        _mm512_min_ps(_mm512_max_ps(u, splat16_f(-1.0)), splat16_f(2.0))
    }

    /// `texel_pos` of sixteen coordinates (finite, in [-2, 2]), as `lanes::texel_pos8`: in f64,
    /// eight lanes at a time, where the product c n 2^29 is exact (24 + 16 significant bits).
    #[inline(always)]
    pub(crate) unsafe fn texel_pos16(c: __m512, n: i32, half: i32) -> (__m512i, __m512i) {
        let c = flush_subnormal16(c);
        let scale = _mm512_set1_pd(n as f64 * FIX_SCALE as f64);
        let lo = _mm512_castps512_ps256(c);
        let hi = _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(c)));
        let (i0, f0) = texel_pos8(lo, scale, half);
        let (i1, f1) = texel_pos8(hi, scale, half);
        let join = |a: __m256i, b: __m256i| _mm512_inserti64x4::<1>(_mm512_castsi256_si512(a), b);
        (join(i0, i1), join(f0, f1))
    }

    /// Eight lanes of `texel_pos16`, in f64.
    #[inline(always)]
    unsafe fn texel_pos8(c: __m256, scale: __m512d, half: i32) -> (__m256i, __m256i) {
        let floor = |x| _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x);
        let x = _mm512_mul_pd(_mm512_cvtps_pd(c), scale);
        let y = _mm512_sub_pd(floor(x), _mm512_set1_pd(half as f64));
        let i = floor(_mm512_mul_pd(y, _mm512_set1_pd(1.0 / FIX_SCALE as f64)));
        let frac = _mm512_sub_pd(y, _mm512_mul_pd(i, _mm512_set1_pd(FIX_SCALE as f64)));
        (_mm512_cvtpd_epi32(i), _mm512_cvtpd_epi32(frac))
    }

    #[inline(always)]
    pub(crate) unsafe fn weight16(frac: __m512i, bits: u32) -> __m512 {
        let shift = 29 - bits;
        let q = _mm512_sra_epi32(
            _mm512_add_epi32(frac, splat16_i(1 << (shift - 1))),
            _mm_cvtsi32_si128(shift as i32),
        );
        _mm512_mul_ps(
            _mm512_cvtepi32_ps(q),
            splat16_f(f32::from_bits((127 - bits) << 23)),
        )
    }

    /// `wrap_index` of sixteen indices (the same preconditions).
    #[inline(always)]
    pub(crate) unsafe fn wrap_index16(i: __m512i, n: i32, mode: u32) -> __m512i {
        let zero = _mm512_setzero_si512();
        let nn = splat16_i(n);
        if mode == WRAP_REPEAT {
            let r = _mm512_mask_add_epi32(i, _mm512_cmplt_epi32_mask(i, zero), i, nn);
            let r = _mm512_mask_add_epi32(r, _mm512_cmplt_epi32_mask(r, zero), r, nn);
            return _mm512_mask_sub_epi32(r, _mm512_cmpge_epi32_mask(r, nn), r, nn);
        }
        if mode == WRAP_MIRROR {
            let p = splat16_i(2 * n);
            let r = _mm512_mask_add_epi32(i, _mm512_cmplt_epi32_mask(i, zero), i, p);
            let r = _mm512_mask_add_epi32(r, _mm512_cmplt_epi32_mask(r, zero), r, p);
            let r = _mm512_mask_sub_epi32(r, _mm512_cmpge_epi32_mask(r, p), r, p);
            let folded = _mm512_sub_epi32(splat16_i(2 * n - 1), r);
            return _mm512_mask_mov_epi32(r, _mm512_cmpge_epi32_mask(r, nn), folded);
        }
        if mode == WRAP_CLAMP {
            return _mm512_min_epi32(_mm512_max_epi32(i, zero), splat16_i(n - 1));
        }
        let inside = _mm512_cmpge_epi32_mask(i, zero) & _mm512_cmplt_epi32_mask(i, nn);
        _mm512_mask_mov_epi32(splat16_i(-1), inside, i)
    }

    /// Sixteen queries' (x, y) from interleaved Vec2s.
    #[inline(always)]
    pub(crate) unsafe fn load_xy16(q: &[Vec2]) -> (__m512, __m512) {
        debug_assert!(q.len() >= 16);
        let p = q.as_ptr() as *const f32;
        let a = _mm512_loadu_ps(p);
        let b = _mm512_loadu_ps(p.add(16));
        let even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
        let odd = _mm512_add_epi32(even, splat16_i(1));
        (
            _mm512_permutex2var_ps(a, even, b),
            _mm512_permutex2var_ps(a, odd, b),
        )
    }
}
