//! The cubic filters in f64, written from their kernels (functions of the distance from a
//! texel center, Keys 1981 and the uniform B-spline), not from the kernels' Horner
//! coefficients: an independent statement of `cubic_weights` and `cubic_slopes`.

use crate::Filter;

/// The filter's kernel at signed distance `x` (in texels) from a texel center.
pub fn kernel(filter: Filter, x: f64) -> f64 {
    let x = x.abs();
    match filter {
        Filter::CubicBSpline if x < 1.0 => (4.0 - 6.0 * x * x + 3.0 * x * x * x) / 6.0,
        Filter::CubicBSpline if x < 2.0 => (2.0 - x).powi(3) / 6.0,
        Filter::CatmullRom | Filter::CubicA75 => {
            let a = keys_a(filter);
            if x <= 1.0 {
                (a + 2.0) * x.powi(3) - (a + 3.0) * x * x + 1.0
            } else if x < 2.0 {
                a * x.powi(3) - 5.0 * a * x * x + 8.0 * a * x - 4.0 * a
            } else {
                0.0
            }
        }
        _ => 0.0,
    }
}

/// d kernel / dx at signed distance `x`.
pub fn kernel_slope(filter: Filter, x: f64) -> f64 {
    let (s, x) = (x.signum(), x.abs());
    s * match filter {
        Filter::CubicBSpline if x < 1.0 => (-12.0 * x + 9.0 * x * x) / 6.0,
        Filter::CubicBSpline if x < 2.0 => -(2.0 - x).powi(2) / 2.0,
        Filter::CatmullRom | Filter::CubicA75 => {
            let a = keys_a(filter);
            if x <= 1.0 {
                3.0 * (a + 2.0) * x * x - 2.0 * (a + 3.0) * x
            } else if x < 2.0 {
                3.0 * a * x * x - 10.0 * a * x + 8.0 * a
            } else {
                0.0
            }
        }
        _ => 0.0,
    }
}

fn keys_a(filter: Filter) -> f64 {
    if filter == Filter::CatmullRom {
        -0.5
    } else {
        -0.75
    }
}

/// `t` (the position's fraction) rounded to `weight_bits` bits, as the kernels round it; 24
/// means "as exact as f32 allows", which the reference takes as exact.
pub fn round_fraction(t: f64, weight_bits: u32) -> f64 {
    if weight_bits < 24 {
        let q = 2f64.powi(weight_bits as i32);
        (t * q + 0.5).floor() / q
    } else {
        t
    }
}

/// One axis's taps at exact texel position `x` (`u * n - 0.5`): (unwrapped index, weight,
/// d weight / dx) for linear (2 taps) and the cubic filters (4 taps).
pub fn axis_taps(filter: Filter, x: f64, weight_bits: u32) -> Vec<(i64, f64, f64)> {
    let i = x.floor();
    let t = round_fraction(x - i, weight_bits);
    let i = i as i64;
    if !filter.is_cubic() {
        return vec![(i, 1.0 - t, -1.0), (i + 1, t, 1.0)];
    }
    // Tap i + k sits at distance t - k from the position.
    (-1..=2)
        .map(|k| {
            let d = t - k as f64;
            (i + k, kernel(filter, d), kernel_slope(filter, d))
        })
        .collect()
}
