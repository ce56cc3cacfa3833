//! The backward pass in f64: the explicit weight scatter and the analytic coordinate
//! derivative of the reference lookup (`sample_2d_uv`), written from the formulas, sharing no
//! code with the kernels.

use super::{matrix_2d, periods_off, position, texel, texel_at, wrap};
use crate::{Filter, Sampler, Sampler3d, Texture2d, Texture3d};
use glam::{DVec2, DVec3, DVec4, Vec2, Vec3};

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

/// The gradients of a 3D lookup in f64 (as [`Grad2dRef`]).
#[derive(Clone, Debug)]
pub struct Grad3dRef {
    /// `dL/dtexel`, `width * height * depth * channels`, the volume's layout.
    pub texels: Vec<f64>,
    /// `sum |weight * g|` per texel channel.
    pub texels_abs: Vec<f64>,
    /// `dL/dborder`.
    pub border: DVec4,
    /// `dL/dq` per query.
    pub queries: Vec<DVec3>,
    /// Per query, the smallest distance (texels) of the linear position from an integer.
    pub kink_distance: Vec<f64>,
}

/// The backward pass of [`super::sample_3d`] (the matrix applied in f64): the explicit scatter
/// of the trilinear weights `Wx Wy Wz` and the derivative `sum dWx Wy Wz T` per axis.
pub fn backward_3d(tex: &Texture3d, s: &Sampler3d, queries: &[Vec3], grads: &[f32]) -> Grad3dRef {
    let ch = tex.format().channels();
    let n = [tex.width() as i64, tex.height() as i64, tex.depth() as i64];
    let count = (n[0] * n[1] * n[2]) as usize * ch;
    let mut r = Grad3dRef {
        texels: vec![0.0; count],
        texels_abs: vec![0.0; count],
        border: DVec4::ZERO,
        queries: vec![DVec3::ZERO; queries.len()],
        kink_distance: vec![f64::INFINITY; queries.len()],
    };
    let border = s.border.as_dvec4();
    let m = s.matrix.map(|m| m.as_dmat4());
    for (i, q) in queries.iter().enumerate() {
        let mut g = DVec4::ZERO;
        for c in 0..ch {
            g[c] = grads[i * ch + c] as f64;
        }
        let mut p = q.as_dvec3();
        if let Some(m) = m {
            p = m.transform_point3(p);
        }
        if !q.is_finite() || !p.is_finite() {
            r.border += g;
            continue;
        }
        let index = |k: [i64; 3]| -> Option<usize> {
            let x = wrap(k[0], n[0], s.wrap[0])?;
            let y = wrap(k[1], n[1], s.wrap[1])?;
            let z = wrap(k[2], n[2], s.wrap[2])?;
            Some(((z * n[1] + y) * n[0] + x) as usize)
        };
        let pos: [f64; 3] =
            std::array::from_fn(|a| position(periods_off(p[a], s.wrap[a]), n[a] as u32, s.filter));
        if s.filter == Filter::Nearest {
            match index(pos.map(|x| x.floor() as i64)) {
                Some(t) => {
                    for c in 0..ch {
                        r.texels[t * ch + c] += g[c];
                        r.texels_abs[t * ch + c] += g[c].abs();
                    }
                }
                None => r.border += g,
            }
            continue;
        }
        let i0 = pos.map(|x| x.floor());
        let mut f: [f64; 3] = std::array::from_fn(|a| pos[a] - i0[a]);
        r.kink_distance[i] = f.iter().fold(f64::INFINITY, |d, &t| d.min(t).min(1.0 - t));
        if s.weight_bits < 24 {
            let k = 2f64.powi(s.weight_bits as i32);
            f = f.map(|t| (t * k + 0.5).floor() / k);
        }
        let mut d = [0.0f64; 3];
        for corner in 0..8 {
            let bit = |a: usize| (corner >> a) & 1;
            let wt = |a: usize| if bit(a) == 1 { f[a] } else { 1.0 - f[a] };
            let dw = |a: usize| if bit(a) == 1 { 1.0 } else { -1.0 };
            let w = wt(0) * wt(1) * wt(2);
            let at = index(std::array::from_fn(|a| i0[a] as i64 + bit(a) as i64));
            let value = match at {
                Some(t) => {
                    for c in 0..ch {
                        r.texels[t * ch + c] += w * g[c];
                        r.texels_abs[t * ch + c] += (w * g[c]).abs();
                    }
                    texel_at(&tex.texels, t)
                }
                None => {
                    r.border += g * w;
                    border
                }
            };
            let gv: f64 = (0..ch).map(|c| g[c] * value[c]).sum();
            d[0] += dw(0) * wt(1) * wt(2) * gv;
            d[1] += wt(0) * dw(1) * wt(2) * gv;
            d[2] += wt(0) * wt(1) * dw(2) * gv;
        }
        let du = DVec3::new(d[0] * n[0] as f64, d[1] * n[1] as f64, d[2] * n[2] as f64);
        r.queries[i] = match m {
            Some(m) => DVec3::new(
                m.x_axis.truncate().dot(du),
                m.y_axis.truncate().dot(du),
                m.z_axis.truncate().dot(du),
            ),
            None => du,
        };
    }
    if ch == 1 {
        r.border = DVec4::new(r.border.x, 0.0, 0.0, 0.0);
    }
    r
}
