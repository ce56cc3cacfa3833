//! Holds kernels/common.wgsl and src/cpu/common.rs together: the GPU probe kernel runs every
//! shared function on the same inputs as the Rust mirror, and the answers must be identical
//! bit for bit (integer arithmetic and single correctly-rounded f32 operations: no tolerance),
//! except `apply_matrix`, whose fma Vulkan allows a device to split into a multiply and an add
//! (lavapipe does split it).

use crate::common;

use texsample::cpu::common::*;
use texsample::cpu::probe_common::probe;
use texsample::kernels::probe_common::{ProbeInput, PROBE_OUTPUTS};

/// `apply_matrix`: two nested fmas, 2 roundings; a device that splits them rounds 4 times. Each
/// rounding errs by at most 2^-24 of the magnitude of the terms, S = |m u| + |u / 4| + 1e-3,
/// so the two answers differ by at most 6 * 2^-24 * S. Bound: EPSILON (8 * 2^-24) times S.
/// In ulps of the result this can be large (the terms can cancel), so the bound is absolute.
const MATRIX_TOL_PER_MAGNITUDE: f32 = f32::EPSILON;

/// A coordinate for `texel_pos` (finite, flushed, in [-2, 2]): every exponent, the ends of the
/// range, coordinates below 2^-6 (bits finer than 2^-29), values next to texel boundaries.
fn position_coordinate(rng: &mut fastrand::Rng, k: usize) -> f32 {
    let c = match k % 6 {
        0 => f32::from_bits(rng.u32(..) & 0x807f_ffff | (rng.u32(1..=128) << 23)), // any exponent up to 2
        1 => (rng.f32() - 0.5) * 4.0,
        2 => (rng.f32() - 0.5) * 2f32.powi(-rng.i32(6..40)),
        3 => [
            0.0,
            2.0,
            -2.0,
            1.0,
            -1.0,
            0.5,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
        ][k / 6 % 8],
        4 => {
            // A few ulps from a multiple of 1/64 (texel boundaries of small textures).
            let v = rng.i32(-127..128) as f32 / 64.0;
            let d = rng.i32(-3..=3);
            if v == 0.0 {
                v
            } else {
                f32::from_bits((v.to_bits() as i32 + d) as u32)
            }
        }
        _ => 1e-9 * (rng.f32() - 0.5),
    };
    let c = if c.is_finite() { c } else { 0.5 };
    flush_subnormal(c.clamp(-2.0, 2.0))
}

/// Inputs that reach every branch: coordinates near 0, +-1, +-2, period edges, large values,
/// subnormals, -0.0, NaN, Inf; sizes 1 to 2^15; every mode; position coordinates of every exponent.
fn inputs() -> Vec<ProbeInput> {
    let mut rng = fastrand::Rng::with_seed(7);
    let special: Vec<f32> = vec![
        0.0,
        -0.0,
        1e-45,
        -1e-45,
        1e-39,
        -1e-39,
        1.17e-38,
        -1e-9,
        1e-9,
        0.5,
        -0.5,
        1.0 - f32::EPSILON / 2.0,
        1.0,
        -1.0,
        -1.0 + f32::EPSILON / 2.0,
        1.0 + f32::EPSILON,
        2.0,
        -2.0,
        1.999_999_9,
        -1.999_999_9,
        3.0,
        -3.0,
        1e4 + 0.37,
        -1e4 - 0.37,
        1e6 + 0.8125,
        -1e6 - 0.8125,
        8388607.5,
        -8388607.5,
        1e7,
        -1e7,
        3e38,
        -3e38,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
    ];
    let sizes = [1, 2, 3, 7, 64, 1000, 1024, 4099, 16384, 32768];
    let mut v = Vec::new();
    for k in 0..200_000usize {
        let u = if k < special.len() * 40 {
            special[k % special.len()]
        } else {
            match k % 4 {
                0 => rng.f32() * 8.0 - 4.0,
                1 => f32::from_bits(rng.u32(..)), // any bit pattern
                2 => (rng.f32() - 0.5) * 2e7,
                _ => (rng.i32(-64..64) as f32) / 64.0 + rng.f32() * 1e-6,
            }
        };
        let n = sizes[k % sizes.len()];
        v.push(ProbeInput {
            u,
            n,
            mode: (k / sizes.len() % 4) as u32,
            fx: position_coordinate(&mut rng, k).to_bits() as i32,
            i: rng.i32(-2 * n..2 * n), // wrap_index's precondition for repeat
            packed: rng.u32(..),
            m: rng.f32() * 4.0 - 2.0,
            bits: [24, 8, 1, 12, 23][k % 5],
        });
    }
    v
}

#[test]
fn wgsl_common_functions_equal_rust_mirror_bit_for_bit() {
    let Some(gpu) = common::gpu() else { return };
    let inputs = inputs();
    let gpu_out = gpu.run_probe(&inputs).expect("probe kernel");
    let names = [
        "is_nonfinite",
        "flush_subnormal",
        "texel_pos.i",
        "texel_pos.frac",
        "texel_pos(half).i",
        "texel_pos(half).frac",
        "weight",
        "wrap_index",
        "unpack.r",
        "unpack.g",
        "unpack.b",
        "unpack.a",
        "INV_255",
        "reduce_period",
        "texel_pos(reduced).i",
        "axis_nearest",
        "axis_linear.i0",
        "axis_linear.i1",
        "axis_linear.w",
        "apply_matrix",
        "unpack_unorm8",
        "unit_square",
        "texel_pos(reduced).frac",
    ];
    let mut mismatches = [0usize; PROBE_OUTPUTS];
    let mut worst_matrix = 0f32; // difference as a fraction of the tolerance
    for (k, a) in inputs.iter().enumerate() {
        let cpu = probe(a);
        let g = &gpu_out[k * PROBE_OUTPUTS..(k + 1) * PROBE_OUTPUTS];
        for j in 0..PROBE_OUTPUTS {
            if j == 19 {
                let (c, gg) = (f32::from_bits(cpu[j]), f32::from_bits(g[j]));
                let u = flush_subnormal(a.u);
                let mag = (a.m * u).abs() + (0.25 * u).abs() + 1e-3;
                let ok = if !c.is_finite() || !gg.is_finite() || !mag.is_finite() {
                    // Overflowing inputs: both sides must overflow alike.
                    !mag.is_finite() || c.to_bits() == gg.to_bits()
                } else {
                    let r = (c - gg).abs() / (MATRIX_TOL_PER_MAGNITUDE * mag);
                    worst_matrix = worst_matrix.max(r);
                    r <= 1.0
                };
                if !ok {
                    mismatches[j] += 1;
                }
            } else if cpu[j] != g[j] {
                if mismatches[j] < 5 {
                    eprintln!(
                        "{}: input {a:?}: cpu {:#x} gpu {:#x}",
                        names[j], cpu[j], g[j]
                    );
                }
                mismatches[j] += 1;
            }
        }
    }
    println!(
        "{} inputs; apply_matrix largest difference {worst_matrix:.3} of its tolerance \
         (EPSILON x |terms|)",
        inputs.len()
    );
    for (j, n) in mismatches.iter().enumerate() {
        println!("  {:<22} mismatches: {n}", names[j]);
    }
    assert!(
        mismatches.iter().all(|&n| n == 0),
        "WGSL and Rust disagree: {mismatches:?}"
    );
}

/// The same functions against their definitions, on the CPU alone (no adapter needed).
#[test]
fn common_functions_meet_their_definitions() {
    let mut rng = fastrand::Rng::with_seed(11);
    for _ in 0..1_000_000 {
        // texel_pos against its definition: `texel_pos_is_the_exact_position` below.
        let n = rng.i32(1..=32768);
        let frac = rng.i32(0..1 << 29);
        for bits in [1, 8, 12, 24] {
            let q = 2f64.powi(bits);
            let want = ((frac as f64 / 2f64.powi(29)) * q + 0.5).floor() / q;
            assert_eq!(
                weight(frac, bits as u32) as f64,
                want,
                "frac {frac} bits {bits}"
            );
        }
        let i = rng.i32(-2 * n..2 * n); // wrap_index's precondition for repeat
        for mode in [WRAP_REPEAT, WRAP_MIRROR, WRAP_CLAMP, WRAP_BORDER] {
            let w = wrap_index(i, n, mode);
            let wrap = [
                texsample::Wrap::Repeat,
                texsample::Wrap::Mirror,
                texsample::Wrap::Clamp,
                texsample::Wrap::Border,
            ][mode as usize];
            let r = texsample::reference::wrap(i as i64, n as i64, wrap);
            assert_eq!(w as i64, r.unwrap_or(-1), "i {i} n {n} mode {mode}");
        }
        // The indices axis_* hand to wrap_index stay inside its precondition.
        let uu = f32::from_bits(rng.u32(..));
        if uu.is_finite() {
            let uu = flush_subnormal(uu);
            for (mode, lo, hi) in [(WRAP_REPEAT, -2 * n, 2 * n), (WRAP_MIRROR, -4 * n, 4 * n)] {
                for half in [0, FIX_HALF] {
                    let p = texel_pos(reduce_period(uu, mode), n, half);
                    assert!(
                        p.i >= lo && p.i + 1 < hi,
                        "u {uu} n {n} mode {mode}: {}",
                        p.i
                    );
                }
            }
        }
        // Period reduction is exact: u - r is a whole number of periods.
        let u = (rng.f32() - 0.5) * 1e7;
        let u = if rng.bool() { u } else { u / 1e7 };
        for (mode, period) in [(WRAP_REPEAT, 1.0f64), (WRAP_MIRROR, 2.0)] {
            let r = reduce_period(u, mode) as f64;
            let k = (u as f64 - r) / period;
            assert_eq!(k, k.round(), "u {u} mode {mode}");
            assert!(r > -period && r < period, "u {u} -> {r}");
        }
    }
}

/// `texel_pos` is exact: the index and the 29-bit fraction of floor(c n 2^29) - half for the real
/// product, checked against integer arithmetic on the coordinate's bits (i128, independent of
/// the f64 product the CPU uses and of the two u32 words of the WGSL), for coordinates of every
/// exponent in [-2, 2], sizes 1 to 2^15, both halves. No tolerance: integers.
#[test]
fn texel_pos_is_the_exact_position() {
    fn exact(c: f32, n: i32, half: i32) -> (i32, i32) {
        let b = c.to_bits();
        let e = ((b >> 23) & 255) as i32;
        if e == 0 {
            let y = -(half as i128);
            return ((y >> 29) as i32, (y & ((1 << 29) - 1)) as i32);
        }
        let m = ((b & 0x7f_ffff) | 0x80_0000) as i128 * n as i128;
        let sh = e - 121; // c n 2^29 = m n 2^(e - 150 + 29)
        let mag = if sh >= 0 {
            m << sh
        } else {
            m >> (-sh).min(100)
        };
        let inexact = sh < 0 && (mag << (-sh).min(100)) != m;
        let x = if b >> 31 == 1 {
            -mag - inexact as i128
        } else {
            mag
        };
        let y = x - half as i128;
        ((y >> 29) as i32, (y & ((1 << 29) - 1)) as i32)
    }
    let mut rng = fastrand::Rng::with_seed(11);
    let sizes = [1, 2, 3, 7, 1000, 1024, 4099, 16384, 32767, 32768];
    let (mut checked, mut fine) = (0usize, 0usize);
    for k in 0..2_000_000usize {
        let c = position_coordinate(&mut rng, k);
        let n = sizes[k % sizes.len()];
        for half in [0, FIX_HALF] {
            let got = texel_pos(c, n, half);
            assert_eq!(
                (got.i, got.frac),
                exact(c, n, half),
                "c = {c:e} ({:#x}), n = {n}, half = {half}",
                c.to_bits()
            );
            checked += 1;
        }
        // The case the 29-bit truncation of c got wrong: bits of c below 2^-29.
        if c != 0.0 && c.abs() < 2f32.powi(-6) {
            fine += 1;
        }
    }
    println!("{checked} positions exact, {fine} of them from coordinates below 2^-6");
    assert!(fine > 100_000);
}
