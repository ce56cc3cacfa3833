//! The closed-form error bounds of the planner's candidates (see [`Candidate::bound`]), from
//! the texture's own values and neighbour differences.
//!
//! [`Candidate::bound`]: super::Candidate::bound

use super::{PlanSampler, Variant};
use crate::{Filter, Texture2d, Wrap};
use glam::Vec4;

/// What the bounds read of the full-precision texture.
pub(super) struct Stats {
    /// Largest `|t|` over texels and channels (and the border, where border wraps read it).
    max_abs: f64,
    /// Largest difference between horizontal neighbours (the wrap's pairs included), over
    /// channels.
    dx: f64,
    /// The same between vertical neighbours.
    dy: f64,
}

/// The largest per-channel difference of two texels (NaN when either is not finite).
fn diff(a: Vec4, b: Vec4) -> f64 {
    (a - b).abs().max_element() as f64
}

/// Largest neighbour difference along one axis of `n` texels read by `at(i)`, with the pairs
/// the wrap adds: repeat the last with the first, border both ends with the border color.
fn axis_max(n: u32, wrap: Wrap, border: Vec4, at: impl Fn(u32) -> Vec4) -> f64 {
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
    pub(super) fn new(tex: &Texture2d, s: &PlanSampler) -> Stats {
        let (w, h) = (tex.width(), tex.height());
        let t = tex.texels_rgba();
        let at = |x: u32, y: u32| t[y as usize * w as usize + x as usize];
        let mut max_abs = t
            .iter()
            .map(|v| v.abs().max_element() as f64)
            .fold(0.0, f64::max);
        if s.wrap_u == Wrap::Border || s.wrap_v == Wrap::Border {
            max_abs = max_abs.max(s.border.abs().max_element() as f64);
        }
        let mut dx = 0.0f64;
        for y in 0..h {
            dx = dx.max(axis_max(w, s.wrap_u, s.border, |x| at(x, y)));
        }
        let mut dy = 0.0f64;
        for x in 0..w {
            dy = dy.max(axis_max(h, s.wrap_v, s.border, |y| at(x, y)));
        }
        Stats { max_abs, dx, dy }
    }

    /// The bound of a full-resolution variant whose stored texels differ from the source's by
    /// at most `storage` (`None` when the texture or the border is not finite).
    pub(super) fn bound(&self, v: &Variant, storage: f64) -> Option<f64> {
        let d = self.dx + self.dy;
        if !(self.max_abs.is_finite() && d.is_finite() && storage.is_finite()) {
            return None;
        }
        // f32 arithmetic: a few roundings of values up to max|t|, and 24-bit weights (the
        // reference's are exact) off by at most 2^-25 per axis.
        let mut e = 2f64.powi(-20) * self.max_abs + 2f64.powi(-24) * d + storage;
        match v.filter {
            Filter::Nearest => e += 0.5 * d,
            Filter::Linear if v.weight_bits < 24 => {
                e += 2f64.powi(-(v.weight_bits as i32) - 1) * (d + 4.0 * storage)
            }
            Filter::Linear => {}
        }
        Some(e)
    }
}

/// The largest `|source - stored|` over texels and channels: the storage term of the bound.
pub(super) fn storage_error(source: &Texture2d, stored: &Texture2d) -> f64 {
    let (a, b) = (source.texels_rgba(), stored.texels_rgba());
    a.iter()
        .zip(&b)
        .map(|(a, b)| {
            let d = diff(*a, *b);
            if d.is_nan() && a.abs().max_element().is_nan() && b.abs().max_element().is_nan() {
                0.0
            } else {
                d
            }
        })
        .fold(0.0, |m, d| if d.is_nan() { f64::NAN } else { m.max(d) })
}
