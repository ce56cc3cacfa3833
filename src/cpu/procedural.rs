//! The CPU twin of `kernels/procedural.wgsl`: the same functions, in the same order, operation
//! for operation (u32 arithmetic wraps as in WGSL). The reasons are written once, in the WGSL.

use super::common::*;
use crate::{Procedural, ProceduralKind};
use glam::{UVec3, Vec3, Vec4};
use rayon::prelude::*;

pub const PROC_STRIPES: u32 = 0;
pub const PROC_CHECKER: u32 = 1;
pub const PROC_NOISE: u32 = 2;
pub const AXIS_DIRECTION: u32 = 3;

/// Mirrors `Params` and the overrides of `procedural.wgsl`.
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
    pub fn new(p: &Procedural) -> Self {
        Params {
            kind: p.kind as u32,
            axis: p.axis_code(),
            dir: p.direction(),
            bright: p.bright,
            dark: p.dark,
            freq: p.frequency,
            seed: p.seed,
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
                super::simd::procedural8::<KIND>(
                    p,
                    &points[done..done + 8],
                    &mut out[done..done + 8],
                )
            };
            done += 8;
        }
    }
    for (o, q) in out[done..].iter_mut().zip(&points[done..]) {
        *o = evaluate::<KIND>(p, *q);
    }
}

/// `chunk` compiled for AVX2 and FMA, eight points at a time in AVX2 lanes
/// (`simd::procedural8`: the same integer and IEEE operations, so the same bits;
/// tests/cpu_simd.rs).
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
pub(crate) fn procedural(proc: &Procedural, points: &[Vec3], out: &mut [Vec4], simd: bool) {
    fn run<const KIND: u32>(p: &Params, points: &[Vec3], out: &mut [Vec4], simd: bool) {
        #[cfg(target_arch = "x86_64")]
        let avx2 = simd && super::sample2d::has_avx2();
        #[cfg(not(target_arch = "x86_64"))]
        let _ = simd;
        out.par_chunks_mut(4096)
            .zip(points.par_chunks(4096))
            .for_each(|(o, q)| {
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the CPU has AVX2 and FMA (checked above).
                    unsafe { chunk_avx2::<KIND>(p, q, o) };
                    return;
                }
                chunk::<KIND, false>(p, q, o)
            });
    }
    let p = Params::new(proc);
    match proc.kind {
        ProceduralKind::Stripes => run::<PROC_STRIPES>(&p, points, out, simd),
        ProceduralKind::Checker => run::<PROC_CHECKER>(&p, points, out, simd),
        ProceduralKind::Noise => run::<PROC_NOISE>(&p, points, out, simd),
    }
}
