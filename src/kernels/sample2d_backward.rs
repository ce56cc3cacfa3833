//! `kernels/sample2d_backward.wgsl`: the backward pass of the 2D lookup (`sample2d.wgsl`). One
//! query in (`vec2<f32>`, 8 bytes) with its upstream gradient (`channels` f32, binding 4), the
//! coordinate gradient out (`vec2<f32>`, binding 3), and the texel gradient accumulated in
//! fixed point into binding 5 (two u32 words a texel channel, then the border color's).
//!
//! ## The fixed point
//!
//! Every tap adds `p = flush_subnormal(weight * g)` (one f32 product, the forward's own weight)
//! to its texel channel as the integer `round(p * 2^shift)` (half away from zero), in 64-bit
//! two's complement. Integer addition is associative, so the sums are the same bits in any order:
//! on any thread count, chunking, device, and between GPU (two u32 atomics with a carry) and CPU
//! (i64). `shift` is chosen per call from the largest upstream gradient and the number of
//! queries ([`fixed_shift`]) so that no sum can reach 2^62; each tap is then off by at most
//! `2^-(shift + 1)` from its f32 product, which is `max|g| * N * 2^-62` or less.

use super::sample2d::{self, Sample2d};
use super::{layout_of, with_prelude, D2};
use crate::{Format, Sampler};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the format prelude.
pub const WGSL: &str = include_str!("../../kernels/sample2d_backward.wgsl");

/// Bytes of one query in the kernel's input array.
pub const QUERY_STRIDE: u64 = 8;

/// Bytes of one coordinate gradient in the result array.
pub const RESULT_STRIDE: u64 = 8;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, D2, WGSL)
}

/// What a pipeline is specialized for: the forward lookup's key, and whether coordinate
/// gradients are computed (`COORD_GRAD`; `CHANNELS` follows from the format).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The forward lookup's key (format, filter, wraps, matrix, weight bits).
    pub lookup: sample2d::Key,
    /// `COORD_GRAD`.
    pub coords: bool,
}

impl Key {
    /// Values for the `override` declarations of `sample2d_backward.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let mut c = self.lookup.constants();
        c.push(("CHANNELS", self.lookup.format.channels() as f64));
        c.push(("COORD_GRAD", if self.coords { 1.0 } else { 0.0 }));
        c
    }
}

/// `Params` of `sample2d_backward.wgsl`. Keep in sync (tests/kernels_validate.rs checks the
/// offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Uniforms {
    /// Width and height in texels.
    pub size: [i32; 2],
    /// Fraction bits of the fixed point ([`fixed_shift`]).
    pub shift: i32,
    /// Texel channels (`width * height * channels`): the border color's first slot.
    pub slots: u32,
    /// Border color.
    pub border: [f32; 4],
    /// Texture matrix column 0 (identity when unused).
    pub m0: [f32; 4],
    /// Column 1.
    pub m1: [f32; 4],
    /// Column 2 (the translation).
    pub m2: [f32; 4],
}
layout_of!(Uniforms, size, shift, slots, border, m0, m1, m2);

/// One 2D backward pass, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct Sample2dBackward {
    /// The forward lookup it differentiates.
    pub lookup: Sample2d,
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl Sample2dBackward {
    /// The backward pass of the lookup of a `width x height` texture of `format` with sampler
    /// `s`, for upstream gradients whose largest magnitude is `max_g`, over `queries` queries.
    pub fn new(
        format: Format,
        [width, height]: [u32; 2],
        s: &Sampler,
        coords: bool,
        max_g: f32,
        queries: usize,
    ) -> Self {
        let lookup = Sample2d::new(format, width, height, s);
        let u = &lookup.uniforms;
        let slots = width * height * format.channels() as u32;
        Sample2dBackward {
            lookup,
            key: Key {
                lookup: lookup.key,
                coords,
            },
            uniforms: Uniforms {
                size: u.size,
                shift: fixed_shift(max_g, queries),
                slots,
                border: u.border,
                m0: u.m0,
                m1: u.m1,
                m2: u.m2,
            },
        }
    }

    /// Accumulator slots: every texel channel, then the border color's channels.
    pub fn slots(&self) -> usize {
        self.uniforms.slots as usize + self.lookup.key.format.channels()
    }
}

/// The fraction bits of the fixed point for upstream gradients of largest magnitude `max_g`
/// (finite) over `queries` queries whose weights sum to at most 1 each: the largest shift for
/// which `queries * max_g * 2^shift < 2^62`, so that no texel's sum nears 2^63. 0 when every
/// gradient is zero.
pub fn fixed_shift(max_g: f32, queries: usize) -> i32 {
    let bits = max_g.abs().to_bits();
    let e = (bits >> 23) as i32; // biased exponent: |g| < 2^(e - 126)
    if max_g == 0.0 || e == 0 {
        return 0;
    }
    let log_n = usize::BITS as i32 - (queries.max(1) - 1).leading_zeros() as i32; // ceil(log2 n)
    62 - (e - 126) - log_n
}

/// One tap's product as the fixed point adds it: `round(p * 2^shift)`, half away from zero,
/// for `|p| 2^shift < 2^62` (zero and subnormal p give 0). Formed from the bits as the WGSL
/// forms it in two u32 words: p = m 2^(e - 150), shifted by s = e - 150 + shift (no float
/// rounding call: this is the CPU's inner loop). Equal to `(p as f64 * 2^shift).round()`
/// (tested).
#[inline(always)]
pub fn to_fixed(p: f32, shift: i32) -> i64 {
    let b = p.to_bits();
    let e = ((b >> 23) & 255) as i32;
    if e == 0 || e == 255 {
        return 0;
    }
    let m = ((b & 0x7f_ffff) | 0x80_0000) as i64;
    let s = e - 150 + shift;
    let v = if s >= 0 {
        m << s.min(39)
    } else if s >= -24 {
        let t = -s;
        (m + (1 << (t - 1))) >> t
    } else {
        0
    };
    if (b >> 31) != 0 {
        -v
    } else {
        v
    }
}

/// A texel's sum back in f32: `v * 2^-shift`, rounded once to f64 and once to f32.
#[inline(always)]
pub fn from_fixed(v: i64, shift: i32) -> f32 {
    (v as f64 * pow2(-shift)) as f32
}

/// 2^k in f64, exactly (k within f64's normal range here: |k| < 1000).
fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k as i64) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bit form equals the f64 rounding it documents, over random and edge values.
    #[test]
    fn to_fixed_is_f64_round() {
        let mut rng = fastrand::Rng::with_seed(1);
        let pow2 = |k: i32| f64::from_bits(((1023 + k as i64) as u64) << 52);
        for _ in 0..200_000 {
            let p = f32::from_bits(rng.u32(..));
            if !p.is_finite() || p.abs() < f32::MIN_POSITIVE {
                assert_eq!(to_fixed(p, 10), 0);
                continue;
            }
            let shift = fixed_shift(p, 1 + rng.usize(..1 << 20)) - rng.i32(0..40);
            let want = (p as f64 * pow2(shift)).round() as i64;
            assert_eq!(to_fixed(p, shift), want, "{p:e} shift {shift}");
        }
        // Halves round away from zero.
        assert_eq!(to_fixed(1.5, 0), 2);
        assert_eq!(to_fixed(-1.5, 0), -2);
        assert_eq!(to_fixed(0.5, 0), 1);
        assert_eq!(to_fixed(0.49999997, 0), 0);
    }
}
