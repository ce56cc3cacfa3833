//! The backward pass in f64: the explicit weight scatter and the analytic coordinate
//! derivative of the reference lookup (`sample_2d_uv`), written from the formulas, sharing no
//! code with the kernels.

use super::{matrix_2d, periods_off, position, texel, wrap};
use crate::{Filter, Sampler, Texture2d};
use glam::{DVec2, DVec4, Vec2};

/// The gradients of a 2D lookup in f64, and what bounds their error.
#[derive(Clone, Debug)]
pub struct Grad2dRef {
    /// `dL/dtexel`, `width * height * channels`, the texture's layout.
    pub texels: Vec<f64>,
    /// `sum |weight * g|` per texel channel: the scale of each entry's rounding.
    pub texels_abs: Vec<f64>,
    /// `dL/dborder` (one-channel formats: red only).
    pub border: DVec4,
    /// `dL/dq` per query.
    pub queries: Vec<DVec2>,
    /// Per query, the smallest distance (in texels) of the linear position from an integer on
    /// either axis: the kinks of bilinear are at 0 (`f64::INFINITY` for nearest and for
    /// non-finite queries, which have none).
    pub kink_distance: Vec<f64>,
}

/// The backward pass of [`super::sample_2d`] for upstream gradients `grads` (`channels` per
/// query). Kinks take the right-sided derivative, as the kernels document.
pub fn backward_2d(tex: &Texture2d, s: &Sampler, queries: &[Vec2], grads: &[f32]) -> Grad2dRef {
    let ch = tex.format().channels();
    let (w, h) = (tex.width() as i64, tex.height() as i64);
    let mut r = Grad2dRef {
        texels: vec![0.0; (w * h) as usize * ch],
        texels_abs: vec![0.0; (w * h) as usize * ch],
        border: DVec4::ZERO,
        queries: vec![DVec2::ZERO; queries.len()],
        kink_distance: vec![f64::INFINITY; queries.len()],
    };
    let border = s.border.as_dvec4();
    let m = s.matrix.map(|m| m.as_dmat3());
    for (i, q) in queries.iter().enumerate() {
        let mut g = DVec4::ZERO;
        for c in 0..ch {
            g[c] = grads[i * ch + c] as f64;
        }
        let Some(p) = matrix_2d(s, *q) else {
            r.border += g;
            continue;
        };
        let mut scatter =
            |x: i64, y: i64, wt: f64| match (wrap(x, w, s.wrap_u), wrap(y, h, s.wrap_v)) {
                (Some(x), Some(y)) => {
                    let k = (y * w + x) as usize * ch;
                    for c in 0..ch {
                        r.texels[k + c] += wt * g[c];
                        r.texels_abs[k + c] += (wt * g[c]).abs();
                    }
                }
                _ => r.border += g * wt,
            };
        let x = position(periods_off(p.x, s.wrap_u), tex.width(), s.filter);
        let y = position(periods_off(p.y, s.wrap_v), tex.height(), s.filter);
        if s.filter == Filter::Nearest {
            scatter(x.floor() as i64, y.floor() as i64, 1.0);
            continue;
        }
        let (i0, j0) = (x.floor(), y.floor());
        let (mut a, mut b) = (x - i0, y - j0);
        r.kink_distance[i] = a.min(1.0 - a).min(b).min(1.0 - b);
        if s.weight_bits < 24 {
            let k = 2f64.powi(s.weight_bits as i32);
            a = (a * k + 0.5).floor() / k;
            b = (b * k + 0.5).floor() / k;
        }
        let (i0, j0) = (i0 as i64, j0 as i64);
        scatter(i0, j0, (1.0 - a) * (1.0 - b));
        scatter(i0, j0 + 1, (1.0 - a) * b);
        scatter(i0 + 1, j0, a * (1.0 - b));
        scatter(i0 + 1, j0 + 1, a * b);
        let fetch = |x: i64, y: i64| match (wrap(x, w, s.wrap_u), wrap(y, h, s.wrap_v)) {
            (Some(x), Some(y)) => texel(tex, x, y),
            _ => border,
        };
        let (c00, c10) = (fetch(i0, j0), fetch(i0 + 1, j0));
        let (c01, c11) = (fetch(i0, j0 + 1), fetch(i0 + 1, j0 + 1));
        let dx = (c10 - c00) * (1.0 - b) + (c11 - c01) * b;
        let dy = (c01 - c00) * (1.0 - a) + (c11 - c10) * a;
        let dot = |d: DVec4| (0..ch).map(|c| g[c] * d[c]).sum::<f64>();
        let (su, sv) = (dot(dx) * w as f64, dot(dy) * h as f64);
        r.queries[i] = match m {
            Some(m) => DVec2::new(
                m.x_axis.x * su + m.x_axis.y * sv,
                m.y_axis.x * su + m.y_axis.y * sv,
            ),
            None => DVec2::new(su, sv),
        };
    }
    if ch == 1 {
        r.border = DVec4::new(r.border.x, 0.0, 0.0, 0.0);
    }
    r
}
