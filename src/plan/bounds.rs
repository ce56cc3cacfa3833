//! The closed-form error bounds of the planner's candidates (see [`Candidate::bound`]), from
//! the texture's own values and neighbour differences.
//!
//! [`Candidate::bound`]: super::Candidate::bound

use super::Variant;
use crate::{Filter, Wrap};
use glam::Vec4;

/// What the bounds read of the full-precision texture.
pub struct Stats {
    /// Largest `|t|` over texels and channels (and the border, where border wraps read it).
    max_abs: f64,
    /// The largest neighbour difference along each axis (wrap pairs included), over channels.
    d: Vec<f64>,
    /// A cube map: only seamless bilinear has a bound.
    cube: bool,
}

/// The largest per-channel difference of two texels (NaN when either is not finite).
pub(crate) fn diff(a: Vec4, b: Vec4) -> f64 {
    (a - b).abs().max_element() as f64
}

/// Largest neighbour difference along one axis of `n` texels read by `at(i)`, with the pairs
/// the wrap adds: repeat the last with the first, border both ends with the border color.
pub(crate) fn axis_max(n: u32, wrap: Wrap, border: Vec4, at: impl Fn(u32) -> Vec4) -> f64 {
    let mut d = 0.0f64;
    for i in 1..n {
        d = d.max(diff(at(i), at(i - 1)));
    }
    match wrap {
        Wrap::Repeat => d = d.max(diff(at(0), at(n - 1))),
        Wrap::Border => d = d.max(diff(at(0), border)).max(diff(at(n - 1), border)),
        Wrap::Mirror | Wrap::Clamp => {}
    }
    d
}

impl Stats {
    /// A 2D or 3D texture's: its largest value and one neighbour difference an axis.
    pub(crate) fn new(max_abs: f64, d: &[f64]) -> Stats {
        Stats {
            max_abs,
            d: d.to_vec(),
            cube: false,
        }
    }

    /// No closed form for any variant (mip-mapped lookups: their error is the filter's).
    pub(crate) fn none() -> Stats {
        Stats {
            max_abs: f64::NAN,
            d: Vec::new(),
            cube: false,
        }
    }

    /// A cube map's: its largest value and the range of its values (standing in for the
    /// neighbour differences on both face axes).
    pub(crate) fn cube(max_abs: f64, range: f64) -> Stats {
        Stats {
            max_abs,
            d: vec![range, range],
            cube: true,
        }
    }

    /// The bound of a full-resolution variant whose stored texels differ from the source's by
    /// at most `storage` (`None` when the texture or the border is not finite, or the variant
    /// has no closed form).
    pub(crate) fn bound(&self, v: &Variant, storage: f64) -> Option<f64> {
        let d: f64 = self.d.iter().sum();
        if !(self.max_abs.is_finite() && d.is_finite() && storage.is_finite()) {
            return None;
        }
        if self.cube && !(v.filter == Filter::Linear && v.seamless) {
            return None;
        }
        // f32 arithmetic: a few roundings of values up to max|t|, and 24-bit weights (the
        // reference's are exact) off by at most 2^-25 an axis.
        let mut e = 2f64.powi(-20) * self.max_abs + 2f64.powi(-24) * d + storage;
        let axes = self.d.len() as f64;
        match v.filter {
            Filter::Nearest => e += 0.5 * d,
            Filter::Linear if v.weight_bits < 24 => {
                e += 2f64.powi(-(v.weight_bits as i32) - 1) * (d + 2.0 * axes * storage)
            }
            Filter::Linear => {}
            // Horner's f32 weights (each within a few ulps, |w| summing to at most 1.9 an axis)
            // and, with fewer weight bits, t rounded by up to 2^-(bits + 1): the weights' slopes
            // sum to at most 3 an axis.
            // Storage errors add with |w|, not w: up to 1.9^axes of them.
            _ => {
                e += 2f64.powi(-20) * 2.0 * axes * self.max_abs
                    + storage * (1.9f64.powf(axes) - 1.0);
                if v.weight_bits < 24 {
                    e += 3.0 * axes * 2f64.powi(-(v.weight_bits as i32) - 1) * self.max_abs;
                }
            }
        }
        Some(e)
    }
}
