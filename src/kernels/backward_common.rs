//! `kernels/backward_common.wgsl`: what the backward kernels share (upstream gradients,
//! accumulator, fixed point), and the fixed point's host side.
//!
//! ## The fixed point
//!
//! Every tap adds `p = flush_subnormal(weight * g)` (one f32 product) to its texel channel as the
//! integer `round(p * 2^shift)` (half away from zero), in 64-bit two's complement. Integer
//! addition is associative, so the sums are the same bits in any order: on any thread count,
//! chunking, device, and between GPU (two u32 atomics with a carry) and CPU (i64). `shift` is
//! chosen per call from the largest upstream gradient and the number of queries
//! ([`fixed_shift`]) so that no sum can reach 2^62; each tap is then off by at most
//! `2^-(shift + 1)` from its f32 product, which is `max|g| * N * 2^-62` or less. The cubic
//! filters' weights are not all positive: |w| sums to up to 1.89 a query in 2D (a = -0.75) and
//! 2.6 in 3D, so their passes count each query 2 (2D) or 4 (3D) times ([`weight_sum_bound`]).

/// The shared WGSL, after the format prelude and before a backward kernel.
pub const WGSL: &str = include_str!("../../kernels/backward_common.wgsl");

/// A power of two at least the sum of |weight| of one query's taps: 1 for nearest and linear
/// (positive weights summing to 1); for the cubic filters, (sum_k |w_k|)^axes, whose largest is
/// 1.375^2 = 1.89 in 2D and 2.6 in 3D (a = -0.75, t = 1/2; Catmull-Rom 1.25 an axis, the
/// B-spline 1): 2 or 4. [`fixed_shift`] is given `queries * weight_sum_bound`.
pub fn weight_sum_bound(filter: crate::Filter, axes: u32) -> usize {
    if filter.is_cubic() {
        1 << (axes - 1)
    } else {
        1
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
