//! The backward pass in f64: the explicit weight scatter and the analytic coordinate
//! derivative of the reference lookup (`sample_2d_uv`), written from the formulas, sharing no
//! code with the kernels.

use super::{cubic, matrix_2d, periods_off, position, texel, texel_at, wrap};
use crate::{Filter, Sampler, Sampler3d, Texture2d, Texture3d};
use glam::{DVec2, DVec3, DVec4, Vec2, Vec3};

/// The gradients of a 2D lookup in f64, and what bounds their error.
#[derive(Clone, Debug)]
pub struct Grad2dRef {
    /// `dL/dtexel`, `width * height * channels`, the texture's layout.
    pub texels: Vec<f64>,
    /// `sum |weight * g|` per texel channel: the scale of each entry's rounding.
    pub texels_abs: Vec<f64>,
    /// `sum |g|` over the taps per texel channel, whatever their weight: the scale of the
    /// weights' absolute rounding (a cubic weight near 0 comes out of Horner's rule within a few
    /// ulps of 1, not of itself).
    pub taps_abs: Vec<f64>,
    /// `dL/dborder` (one-channel formats: red only).
    pub border: DVec4,
    /// `dL/dq` per query.
    pub queries: Vec<DVec2>,
    /// Per query, the smallest distance (in texels) of the position `u * n - 0.5` from an
    /// integer on either axis: where bilinear has its kinks, and the cubic filters a jump of
    /// their second (Keys) or third (B-spline) derivative (`f64::INFINITY` for nearest and for
    /// non-finite queries).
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
        taps_abs: vec![0.0; (w * h) as usize * ch],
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
                        r.taps_abs[k + c] += g[c].abs();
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
        let (a, b) = (x - x.floor(), y - y.floor());
        r.kink_distance[i] = a.min(1.0 - a).min(b).min(1.0 - b);
        // Per axis the taps (index, weight, d weight / dx): 2 for linear, 4 for the cubic
        // filters (from their kernels, reference/cubic.rs).
        let tx = cubic::axis_taps(s.filter, x, s.weight_bits);
        let ty = cubic::axis_taps(s.filter, y, s.weight_bits);
        let fetch = |x: i64, y: i64| match (wrap(x, w, s.wrap_u), wrap(y, h, s.wrap_v)) {
            (Some(x), Some(y)) => texel(tex, x, y),
            _ => border,
        };
        let dot = |d: DVec4| (0..ch).map(|c| g[c] * d[c]).sum::<f64>();
        let (mut dx, mut dy) = (0.0, 0.0);
        for &(jy, wy, sy) in &ty {
            for &(ix, wx, sx) in &tx {
                scatter(ix, jy, wx * wy);
                let gv = dot(fetch(ix, jy));
                dx += sx * wy * gv;
                dy += wx * sy * gv;
            }
        }
        let (su, sv) = (dx * w as f64, dy * h as f64);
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
    /// `sum |g|` over the taps per texel channel (as [`Grad2dRef::taps_abs`]).
    pub taps_abs: Vec<f64>,
    /// `dL/dborder`.
    pub border: DVec4,
    /// `dL/dq` per query.
    pub queries: Vec<DVec3>,
    /// Per query, the smallest distance (texels) of the position from an integer (as
    /// [`Grad2dRef::kink_distance`]).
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
        taps_abs: vec![0.0; count],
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
                        r.taps_abs[t * ch + c] += g[c].abs();
                    }
                }
                None => r.border += g,
            }
            continue;
        }
        r.kink_distance[i] = pos
            .iter()
            .map(|x| x - x.floor())
            .fold(f64::INFINITY, |d, t| d.min(t).min(1.0 - t));
        let taps = pos.map(|x| cubic::axis_taps(s.filter, x, s.weight_bits));
        let mut d = [0.0f64; 3];
        for &(iz, wz, sz) in &taps[2] {
            for &(iy, wy, sy) in &taps[1] {
                for &(ix, wx, sx) in &taps[0] {
                    let w = wx * wy * wz;
                    let value = match index([ix, iy, iz]) {
                        Some(t) => {
                            for c in 0..ch {
                                r.texels[t * ch + c] += w * g[c];
                                r.texels_abs[t * ch + c] += (w * g[c]).abs();
                                r.taps_abs[t * ch + c] += g[c].abs();
                            }
                            texel_at(&tex.texels, t)
                        }
                        None => {
                            r.border += g * w;
                            border
                        }
                    };
                    let gv: f64 = (0..ch).map(|c| g[c] * value[c]).sum();
                    d[0] += sx * wy * wz * gv;
                    d[1] += wx * sy * wz * gv;
                    d[2] += wx * wy * sz * gv;
                }
            }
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
