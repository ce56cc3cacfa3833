//! The CPU twin of `kernels/procedural.wgsl`: the same functions, in the same order, operation
//! for operation (u32 arithmetic wraps as in WGSL). The reasons are written once, in the WGSL.

use super::common::*;
use super::lanes::has_avx2;
use super::tasks::zip_tasks;
use crate::kernels::procedural::ProceduralEval;
use glam::{UVec3, Vec3, Vec4};

pub use crate::kernels::procedural::{AXIS_DIRECTION, PROC_CHECKER, PROC_NOISE, PROC_STRIPES};

/// The description (`kernels::procedural::ProceduralEval`) as the CPU loops read it.
pub(crate) struct Params {
    pub kind: u32,
    pub axis: u32,
    pub dir: Vec3,
    pub bright: Vec4,
    pub dark: Vec4,
    pub freq: f32,
    pub seed: u32,
}

impl Params {
    /// The kernel's description, as the CPU reads it (the GPU gets the same numbers).
    pub fn new(d: &ProceduralEval) -> Self {
        let u = &d.uniforms;
        Params {
            kind: d.key.kind,
            axis: d.key.axis,
            dir: Vec3::new(u.dir[0], u.dir[1], u.dir[2]),
            bright: Vec4::from_array(u.bright),
            dark: Vec4::from_array(u.dark),
            freq: u.freq,
            seed: u.seed,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    pub m: u32,
    pub e: i32,
    pub neg: bool,
}

#[inline(always)]
pub fn split(x: f32) -> Split {
    let b = x.to_bits();
    let ex = ((b >> 23) & 255) as i32;
    if ex == 0 {
        return Split {
            m: 0,
            e: 0,
            neg: false,
        };
    }
    Split {
        m: (b & 0x7fffff) | 0x800000,
        e: ex - 150,
        neg: (b >> 31) == 1,
    }
}

#[inline(always)]
pub fn mul24(a: u32, b: u32) -> UVec3 {
    let a0 = a & 65535;
    let a1 = a >> 16;
    let b0 = b & 65535;
    let b1 = b >> 16;
    let p00 = a0 * b0;
    let mid = a0 * b1 + a1 * b0;
    let mut c = (p00 >> 16) + (mid & 65535);
    let l1 = c & 65535;
    c = (c >> 16) + (mid >> 16) + a1 * b1;
    UVec3::new(p00 & 65535, l1, c)
}

pub const INV_PI_BITS: [u32; 11] = [
    0x517cc1b7, 0x27220a94, 0xfe13abe8, 0xfa9a6ee0, 0x6db14acc, 0x9e21c820, 0xff28b1d5, 0xef5de2b0,
    0xdb92371d, 0x2126e970, 0x03249775,
];

#[inline(always)]
pub fn inv_pi_word(j: i32) -> u32 {
    if j < 1 {
        let sh = (1 - j) as u32;
        return if sh < 32 { INV_PI_BITS[0] >> sh } else { 0 };
    }
    let w = ((j - 1) / 32) as usize;
    let o = ((j - 1) % 32) as u32;
    if o == 0 {
        return INV_PI_BITS[w];
    }
    (INV_PI_BITS[w] << o) | (INV_PI_BITS[w + 1] >> (32 - o))
}

#[inline(always)]
pub fn stripe_bright(omega: f32, x: f32) -> bool {
    let a = split(omega);
    let b = split(x);
    if a.m == 0 || b.m == 0 {
        return false;
    }
    let neg = a.neg != b.neg;
    let e = a.e + b.e;
    if e < -47 {
        return !neg;
    }
    let m = mul24(a.m, b.m);
    let mut wl = [0u32; 8];
    for i in 0..4 {
        let word = inv_pi_word(e + 32 * i as i32);
        wl[7 - 2 * i] = word >> 16;
        wl[6 - 2 * i] = word & 65535;
    }
    let mut acc = [0u32; 9];
    for i in 0..3 {
        for k in 0..8 - i {
            let p = m[i] * wl[k];
            acc[i + k] += p & 65535;
            acc[i + k + 1] += p >> 16;
        }
    }
    for k in 0..7 {
        acc[k + 1] += acc[k] >> 16;
        acc[k] &= 65535;
    }
    let odd = ((acc[7] >> 15) & 1) == 1;
    odd == neg
}

#[inline(always)]
pub fn fixed_mod256(x: f32, s: f32) -> u32 {
    let a = split(x);
    let b = split(s);
    if a.m == 0 || b.m == 0 {
        return 0;
    }
    let m = mul24(a.m, b.m);
    let lo = m.x | (m.y << 16);
    let hi = m.z;
    let sh = a.e + b.e + 24;
    let mut q = 0u32;
    let mut rem = false;
    if sh >= 32 {
        q = 0;
    } else if sh >= 0 {
        q = lo << sh as u32;
    } else if sh > -32 {
        let k = (-sh) as u32;
        q = (lo >> k) | (hi << (32 - k));
        rem = (lo & ((1u32 << k) - 1)) != 0;
    } else if sh > -48 {
        let k = (-sh - 32) as u32;
        q = hi >> k;
        rem = lo != 0 || (hi & ((1u32 << k) - 1)) != 0;
    } else {
        rem = true;
    }
    if a.neg != b.neg {
        return 0u32.wrapping_sub(q).wrapping_sub(rem as u32);
    }
    q
}

#[inline(always)]
pub fn hash3(i: u32, j: u32, k: u32, seed: u32) -> u32 {
    let mut h =
        seed ^ i.wrapping_mul(0x8da6b343) ^ j.wrapping_mul(0xd8163841) ^ k.wrapping_mul(0xcb1ab31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846ca68b);
    h ^= h >> 16;
    h
}

#[inline(always)]
pub fn lattice(i: u32, j: u32, k: u32, seed: u32) -> f32 {
    (hash3(i, j, k, seed) >> 8) as f32 * 5.9604645e-8
}

#[inline(always)]
pub fn smoothstep_weight(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

#[inline(always)]
pub fn lerp1(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

#[inline(always)]
pub fn value_noise(p: Vec3, s: f32, seed: u32) -> f32 {
    let fx = fixed_mod256(p.x, s);
    let fy = fixed_mod256(p.y, s);
    let fz = fixed_mod256(p.z, s);
    let i0 = fx >> 24;
    let j0 = fy >> 24;
    let k0 = fz >> 24;
    let i1 = (i0 + 1) & 255;
    let j1 = (j0 + 1) & 255;
    let k1 = (k0 + 1) & 255;
    let wx = smoothstep_weight((fx & 0xffffff) as f32 * 5.9604645e-8);
    let wy = smoothstep_weight((fy & 0xffffff) as f32 * 5.9604645e-8);
    let wz = smoothstep_weight((fz & 0xffffff) as f32 * 5.9604645e-8);
    let x00 = lerp1(lattice(i0, j0, k0, seed), lattice(i1, j0, k0, seed), wx);
    let x10 = lerp1(lattice(i0, j1, k0, seed), lattice(i1, j1, k0, seed), wx);
    let x01 = lerp1(lattice(i0, j0, k1, seed), lattice(i1, j0, k1, seed), wx);
    let x11 = lerp1(lattice(i0, j1, k1, seed), lattice(i1, j1, k1, seed), wx);
    lerp1(lerp1(x00, x10, wy), lerp1(x01, x11, wy), wz)
}

#[inline(always)]
fn evaluate<const KIND: u32>(p: &Params, q_in: Vec3) -> Vec4 {
    let q = Vec3::new(
        flush_subnormal(q_in.x),
        flush_subnormal(q_in.y),
        flush_subnormal(q_in.z),
    );
    if is_nonfinite(q.x) || is_nonfinite(q.y) || is_nonfinite(q.z) {
        return Vec4::ZERO;
    }
    if KIND == PROC_STRIPES {
        let x;
        if p.axis == AXIS_DIRECTION {
            let d = p.dir;
            x = flush_subnormal(d.x * q.x + d.y * q.y + d.z * q.z);
            if is_nonfinite(x) {
                return Vec4::ZERO;
            }
        } else {
            x = q[p.axis.min(2) as usize];
        }
        return if stripe_bright(p.freq, x) {
            p.bright
        } else {
            p.dark
        };
    }
    if KIND == PROC_CHECKER {
        let parity =
            (fixed_mod256(q.x, p.freq) ^ fixed_mod256(q.y, p.freq) ^ fixed_mod256(q.z, p.freq))
                & 0x1000000;
        return if parity == 0 { p.bright } else { p.dark };
    }
    lerp(p.dark, p.bright, value_noise(q, p.freq, p.seed))
}

#[inline(always)]
fn chunk<const KIND: u32, const LANES: bool>(p: &Params, points: &[Vec3], out: &mut [Vec4]) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if LANES {
        while done + 8 <= points.len() {
            // SAFETY: LANES is true only inside `chunk_avx2`, on a CPU with AVX2 and FMA.
            unsafe {
                avx2::procedural8::<KIND>(p, &points[done..done + 8], &mut out[done..done + 8])
            };
            done += 8;
        }
    }
    for (o, q) in out[done..].iter_mut().zip(&points[done..]) {
        *o = evaluate::<KIND>(p, *q);
    }
}

/// `chunk` compiled for AVX2 and FMA, eight points at a time in AVX2 lanes
/// (`avx2::procedural8`: the same integer and IEEE operations, so the same bits;
/// tests/all/cpu_simd.rs).
///
/// # Safety
/// Call only where the CPU has AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chunk_avx2<const KIND: u32>(p: &Params, points: &[Vec3], out: &mut [Vec4]) {
    chunk::<KIND, true>(p, points, out)
}

/// Evaluates `proc` at every point into `out` (validated and length-checked by the caller);
/// `simd` allows the AVX2 lanes where the CPU has them.
pub(crate) fn procedural(d: &ProceduralEval, points: &[Vec3], out: &mut [Vec4], simd: bool) {
    fn run<const KIND: u32>(p: &Params, points: &[Vec3], out: &mut [Vec4], simd: bool) {
        #[cfg(target_arch = "x86_64")]
        let avx2 = simd && has_avx2();
        #[cfg(not(target_arch = "x86_64"))]
        let _ = simd;
        zip_tasks(out, 4096, points, 4096, &|o, q| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                unsafe { chunk_avx2::<KIND>(p, q, o) };
                return;
            }
            chunk::<KIND, false>(p, q, o)
        });
    }
    let p = Params::new(d);
    match p.kind {
        PROC_STRIPES => run::<PROC_STRIPES>(&p, points, out, simd),
        PROC_CHECKER => run::<PROC_CHECKER>(&p, points, out, simd),
        _ => run::<PROC_NOISE>(&p, points, out, simd),
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Params;
    use crate::cpu::common::*;
    use crate::cpu::lanes::*;
    use glam::Vec4;
    use std::arch::x86_64::*;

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
        let b = super::split(s);
        let zero = _mm256_or_si256(
            _mm256_cmpeq_epi32(ma, _mm256_setzero_si256()),
            splat_i(-((b.m == 0) as i32)),
        );
        let m = mul24_8(ma, b.m);
        let lo = _mm256_or_si256(m[0], _mm256_slli_epi32::<16>(m[1]));
        let hi = m[2];
        let sh = _mm256_add_epi32(ea, splat_i(b.e + 24));
        let one = splat_i(1);
        let nz = |v: __m256i| {
            _mm256_xor_si256(_mm256_cmpeq_epi32(v, _mm256_setzero_si256()), splat_i(-1))
        };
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
        let a = super::split(omega);
        let (mx, ex, negx) = split8(x);
        let zero = _mm256_or_si256(
            _mm256_cmpeq_epi32(mx, _mm256_setzero_si256()),
            splat_i(-((a.m == 0) as i32)),
        );
        let neg = _mm256_xor_si256(negx, splat_i(-(a.neg as i32)));
        let e = _mm256_add_epi32(ex, splat_i(a.e));
        let small = _mm256_cmpgt_epi32(splat_i(-47), e);
        let m = mul24_8(mx, a.m);
        let table = super::INV_PI_BITS.as_ptr() as *const i32;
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
            let t00 = splat_i(super::INV_PI_BITS[0] as i32);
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

    /// Eight points of a procedural texture, as `evaluate::<KIND>`  does them.
    ///
    /// # Safety
    /// Call only from code compiled for AVX2 and FMA (`chunk_avx2`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn procedural8<const KIND: u32>(
        p: &Params,
        q: &[glam::Vec3],
        out: &mut [Vec4],
    ) {
        use super::{AXIS_DIRECTION, PROC_CHECKER, PROC_STRIPES};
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
}
