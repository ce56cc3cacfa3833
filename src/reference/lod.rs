//! The f64 mip-mapped 2D lookup: the footprint from the plain formulas (Vulkan's `rho`, `log2`
//! in f64, `N = min(ceil(Pmax / Pmin), max_aniso)`), exact trilinear weights, taps at exact
//! positions, each level read by [`sample_2d_uv`](super::sample_2d_uv). It shares no code with
//! the integer lod of the f32 path.

use super::{cubic, matrix_2d, periods_off, position, sample_2d_uv, texel, wrap, Grad2dRef};
use crate::{ConeQuery, Filter, GradQuery, LevelQuery, MipChain2d, MipSampler, LOD_RANGE};
use glam::{DVec2, DVec4};

/// One query of a mip-mapped lookup, in any form.
#[derive(Clone, Copy, Debug)]
pub enum MipQuery {
    /// Explicit level.
    Level(LevelQuery),
    /// Screen derivatives.
    Grad(GradQuery),
    /// Ray cone.
    Cone(ConeQuery),
}

/// A footprint: lod (levels, before bias and clamps), anisotropic taps, and the axis they are
/// spread along (texture coordinates, after the matrix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint2d {
    /// `log2` of the footprint's size in base texels (or of `Pmax / N`).
    pub lod: f64,
    /// Taps (1: isotropic).
    pub taps: u32,
    /// The longer derivative.
    pub axis: DVec2,
}

/// The footprint of derivatives `dx`, `dy` on a base of `size` texels, in f64: NaN anywhere
/// gives lod 0 and one tap; a zero footprint lod `-inf`, an infinite one `+inf`, one tap.
pub fn footprint_2d(dx: DVec2, dy: DVec2, size: [u32; 2], max_aniso: u32) -> Footprint2d {
    let n = DVec2::new(size[0] as f64, size[1] as f64);
    let (px, py) = ((dx * n).length(), (dy * n).length());
    if px.is_nan() || py.is_nan() {
        return Footprint2d {
            lod: 0.0,
            taps: 1,
            axis: DVec2::ZERO,
        };
    }
    let (major, minor, axis) = if px >= py { (px, py, dx) } else { (py, px, dy) };
    if max_aniso <= 1 || major.is_infinite() || major == 0.0 {
        return Footprint2d {
            lod: major.log2(),
            taps: 1,
            axis,
        };
    }
    let taps = if minor == 0.0 {
        max_aniso
    } else {
        ((major / minor).ceil().min(max_aniso as f64) as u32).max(1)
    };
    Footprint2d {
        lod: (major / taps as f64).log2(),
        taps,
        axis,
    }
}

/// The query's derivatives after the linear part of the matrix (zero for explicit levels).
fn derivatives(s: &MipSampler, q: &MipQuery) -> (DVec2, DVec2) {
    let (dx, dy) = match q {
        MipQuery::Level(_) => (DVec2::ZERO, DVec2::ZERO),
        MipQuery::Grad(g) => (g.dx.as_dvec2(), g.dy.as_dvec2()),
        MipQuery::Cone(c) => {
            let w = (c.spread as f64 * c.distance as f64).abs() * s.cone_scale as f64;
            (DVec2::new(w, 0.0), DVec2::new(0.0, w))
        }
    };
    match s.sampler.matrix {
        None => (dx, dy),
        Some(m) => {
            let m = m.as_dmat3();
            let lin = |d: DVec2| {
                DVec2::new(
                    m.x_axis.x * d.x + m.y_axis.x * d.y,
                    m.x_axis.y * d.x + m.y_axis.y * d.y,
                )
            };
            (lin(dx), lin(dy))
        }
    }
}

/// A user lod (explicit, bias, clamps) as the rules read it: NaN is 0, the rest clamped to
/// `±LOD_RANGE`.
fn user_lod(l: f32) -> f64 {
    if l.is_nan() {
        0.0
    } else {
        (l as f64).clamp(-LOD_RANGE as f64, LOD_RANGE as f64)
    }
}

/// One query of a mip-mapped lookup, in f64 ([`MipSampler`]'s rules with an exact lod).
pub fn sample_2d_mip(chain: &MipChain2d, s: &MipSampler, q: MipQuery) -> DVec4 {
    let uv = match q {
        MipQuery::Level(l) => l.uv,
        MipQuery::Grad(g) => g.uv,
        MipQuery::Cone(c) => c.uv,
    };
    let Some(p) = matrix_2d(&s.sampler, uv) else {
        return s.sampler.border.as_dvec4();
    };
    let fp = match q {
        MipQuery::Level(l) => Footprint2d {
            lod: user_lod(l.lod),
            taps: 1,
            axis: DVec2::ZERO,
        },
        _ => {
            let (dx, dy) = derivatives(s, &q);
            let base = &chain.levels()[0];
            footprint_2d(dx, dy, [base.width(), base.height()], s.max_aniso)
        }
    };
    sample_2d_mip_at(chain, s, p, fp)
}

/// The lookup at f64 coordinates `p` (after the matrix) with footprint `fp`: bias and clamps,
/// the levels, the taps, in f64.
pub fn sample_2d_mip_at(chain: &MipChain2d, s: &MipSampler, p: DVec2, fp: Footprint2d) -> DVec4 {
    let last = (chain.levels().len() - 1) as f64;
    let lod = (fp.lod + user_lod(s.lod_bias))
        .max(user_lod(s.min_lod))
        .min(user_lod(s.max_lod))
        .clamp(0.0, last);
    let level = |k: f64, p: DVec2| sample_2d_uv(&chain.levels()[k as usize], &s.sampler, p);
    let tap = |p: DVec2| match s.mip_filter {
        Filter::Nearest => level(((lod + 0.5).ceil() - 1.0).max(0.0), p),
        // Linear (a cubic mip filter is refused by MipSampler::validate).
        _ => {
            let l0 = lod.floor();
            let t = lod - l0;
            if t == 0.0 {
                level(l0, p)
            } else {
                level(l0, p) * (1.0 - t) + level(l0 + 1.0, p) * t
            }
        }
    };
    if fp.taps <= 1 {
        return tap(p);
    }
    let n = fp.taps as f64;
    let mut acc = DVec4::ZERO;
    for i in 0..fp.taps {
        let pt = p + fp.axis * ((2.0 * i as f64 + 1.0 - n) / (2.0 * n));
        acc += if pt.is_finite() {
            tap(pt)
        } else {
            s.sampler.border.as_dvec4()
        };
    }
    acc / n
}

/// A query as the f32 path plans it (tests hand that plan over: the lod is a staircase of the
/// footprint, so the reference is held at the same step): position after the matrix, lod in
/// levels (after bias and clamps, within the chain), probes and their axis.
#[derive(Clone, Copy, Debug)]
pub struct MipPlanRef {
    /// Texture coordinates after the matrix.
    pub q: DVec2,
    /// Level of detail, in levels.
    pub lod: f64,
    /// Probes (1: isotropic, at `q`).
    pub taps: u32,
    /// The footprint's longer axis.
    pub axis: DVec2,
}

/// The backward pass of the mip-mapped lookup in f64 at the given plans (`None`: the border),
/// for upstream gradients `grads` (`channels` a query): probes at exact positions
/// `q + axis (2 i + 1 - n) / (2 n)`, each of weight `1 / n`; levels `floor(lod)` and the next
/// with weights `1 - t`, `t` (mip nearest: `ceil(lod + 0.5) - 1`); in each level the bilinear
/// (or nearest) taps, scattered explicitly, and the derivative `sum dW T` times the level's size.
/// The texel gradient covers every level, one after another; `queries` are `d/dq` through the
/// f64 matrix. `kink_distance`: the nearest texel boundary over every probe and level.
pub fn backward_2d_mip(
    chain: &MipChain2d,
    s: &MipSampler,
    plans: &[Option<MipPlanRef>],
    grads: &[f32],
) -> Grad2dRef {
    let levels = chain.levels();
    let ch = levels[0].format().channels();
    let mut offsets = vec![0usize];
    for l in levels {
        offsets.push(offsets.last().unwrap() + (l.width() * l.height()) as usize);
    }
    let count = offsets.last().unwrap() * ch;
    let mut r = Grad2dRef {
        texels: vec![0.0; count],
        texels_abs: vec![0.0; count],
        taps_abs: vec![0.0; count],
        border: DVec4::ZERO,
        queries: vec![DVec2::ZERO; plans.len()],
        kink_distance: vec![f64::INFINITY; plans.len()],
    };
    let t = &s.sampler;
    let border = t.border.as_dvec4();
    for (i, pl) in plans.iter().enumerate() {
        let mut g = DVec4::ZERO;
        for c in 0..ch {
            g[c] = grads[i * ch + c] as f64;
        }
        let Some(pl) = pl else {
            r.border += g;
            continue;
        };
        let n = pl.taps.max(1) as f64;
        let wp = 1.0 / n;
        let picks: Vec<(usize, f64)> = match s.mip_filter {
            Filter::Nearest => vec![(((pl.lod + 0.5).ceil() - 1.0).max(0.0) as usize, 1.0)],
            _ => {
                let l0 = pl.lod.floor();
                let f = pl.lod - l0;
                if f == 0.0 {
                    vec![(l0 as usize, 1.0)]
                } else {
                    vec![(l0 as usize, 1.0 - f), (l0 as usize + 1, f)]
                }
            }
        };
        let mut du = DVec2::ZERO;
        for k in 0..pl.taps.max(1) {
            let p = if pl.taps <= 1 {
                pl.q
            } else {
                pl.q + pl.axis * ((2.0 * k as f64 + 1.0 - n) / (2.0 * n))
            };
            if !p.is_finite() {
                r.border += g * wp;
                continue;
            }
            for &(level, lw) in &picks {
                let tex = &levels[level];
                let (w, h) = (tex.width() as i64, tex.height() as i64);
                let x = position(periods_off(p.x, t.wrap_u), tex.width(), t.filter);
                let y = position(periods_off(p.y, t.wrap_v), tex.height(), t.filter);
                let mut scatter = |ix: i64, iy: i64, wt: f64| -> DVec4 {
                    match (wrap(ix, w, t.wrap_u), wrap(iy, h, t.wrap_v)) {
                        (Some(ix), Some(iy)) => {
                            let k = (offsets[level] + (iy * w + ix) as usize) * ch;
                            for c in 0..ch {
                                r.texels[k + c] += wt * g[c];
                                r.texels_abs[k + c] += (wt * g[c]).abs();
                                r.taps_abs[k + c] += g[c].abs();
                            }
                            texel(tex, ix, iy)
                        }
                        _ => {
                            r.border += g * wt;
                            border
                        }
                    }
                };
                if t.filter == Filter::Nearest {
                    scatter(x.floor() as i64, y.floor() as i64, wp * lw);
                    continue;
                }
                let (a, b) = (x - x.floor(), y - y.floor());
                r.kink_distance[i] = r.kink_distance[i].min(a.min(1.0 - a).min(b).min(1.0 - b));
                let tx = cubic::axis_taps(t.filter, x, t.weight_bits);
                let ty = cubic::axis_taps(t.filter, y, t.weight_bits);
                for &(jy, wy, sy) in &ty {
                    for &(ix, wx, sx) in &tx {
                        let v = scatter(ix, jy, wp * lw * wx * wy);
                        let gv: f64 = (0..ch).map(|c| g[c] * v[c]).sum();
                        du.x += wp * lw * sx * wy * gv * w as f64;
                        du.y += wp * lw * wx * sy * gv * h as f64;
                    }
                }
            }
        }
        r.queries[i] = match t.matrix {
            Some(m) => {
                let m = m.as_dmat3();
                DVec2::new(
                    m.x_axis.x * du.x + m.x_axis.y * du.y,
                    m.y_axis.x * du.x + m.y_axis.y * du.y,
                )
            }
            None => du,
        };
    }
    if ch == 1 {
        r.border = DVec4::new(r.border.x, 0.0, 0.0, 0.0);
    }
    r
}
