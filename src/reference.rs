//! The f64 reference: the plain formulas of the conventions, in f64, sharing no code with the
//! f32 path. Slow and obvious on purpose: it is the yardstick for error.
//!
//! For an f32 query, `u * n - 0.5` is exact in f64 (24 + 15 significant bits), so the reference
//! texel indices and weights are exact; only the final blend rounds, at f64 precision.

use crate::texture::Texels;
use crate::{Filter, Sampler, Texture2d, Wrap};
use glam::{DVec2, DVec4, Vec2};

mod backward;
mod cube;
pub mod cubic;
mod lod;
mod mip;
pub use backward::{backward_2d, backward_3d, Grad2dRef, Grad3dRef};
pub use cube::{
    backward_cube, backward_cube_lod, cube_face, cube_level_f64, sample_cube, sample_cube_f64,
    GradCubeRef,
};
pub use lod::{
    backward_2d_mip, footprint_2d, sample_2d_mip, sample_2d_mip_at, Footprint2d, MipPlanRef,
    MipQuery,
};
pub use mip::{mip_chain_2d, mip_chain_3d, prefilter_cube};

/// Wraps integer texel index `i` for a texture `n` texels wide; `None` means "outside"
/// (clamp to border). Written from the Vulkan specification's formulas.
pub fn wrap(i: i64, n: i64, mode: Wrap) -> Option<i64> {
    match mode {
        Wrap::Repeat => Some(i.rem_euclid(n)),
        Wrap::Mirror => {
            // Vulkan: (n - 1) - mirror((i mod 2n) - n), mirror(a) = a >= 0 ? a : -(1 + a).
            let t = i.rem_euclid(2 * n) - n;
            let m = if t >= 0 { t } else { -(1 + t) };
            Some(n - 1 - m)
        }
        Wrap::Clamp => Some(i.clamp(0, n - 1)),
        Wrap::Border => (0..n).contains(&i).then_some(i),
    }
}

fn texel(tex: &Texture2d, x: i64, y: i64) -> DVec4 {
    texel_at(&tex.texels, y as usize * tex.width() as usize + x as usize)
}

/// The exact texel position of coordinate `u` on an axis of `n` texels (no wrapping):
/// `u * n` for nearest, `u * n - 0.5` for linear and the cubic filters.
pub fn position(u: f64, n: u32, filter: Filter) -> f64 {
    match filter {
        Filter::Nearest => u * n as f64,
        _ => u * n as f64 - 0.5,
    }
}

/// Takes whole periods (1 for repeat, 2 for mirror) off a large coordinate, exactly, only so that
/// the integer texel index stays inside i64; a period shifts every index by a multiple of the
/// wrap period, which changes no result.
fn periods_off(u: f64, mode: Wrap) -> f64 {
    match mode {
        Wrap::Repeat if u.abs() >= 1.0 => u - u.floor(),
        Wrap::Mirror if u.abs() >= 2.0 => u - 2.0 * (u / 2.0).floor(),
        _ => u,
    }
}

/// One query, in f64. Non-finite coordinates (before or after the matrix) give the border color.
pub fn sample_2d(tex: &Texture2d, s: &Sampler, q: Vec2) -> DVec4 {
    match matrix_2d(s, q) {
        Some(p) => sample_2d_uv(tex, s, p),
        None => s.border.as_dvec4(),
    }
}

/// The query after the sampler's matrix, in f64; `None` when it is not finite (before or
/// after).
pub fn matrix_2d(s: &Sampler, q: Vec2) -> Option<DVec2> {
    if !q.is_finite() {
        return None;
    }
    let mut p = q.as_dvec2();
    if let Some(m) = s.matrix {
        let m = m.as_dmat3();
        p = DVec2::new(
            m.x_axis.x * p.x + m.y_axis.x * p.y + m.z_axis.x,
            m.x_axis.y * p.x + m.y_axis.y * p.y + m.z_axis.y,
        );
    }
    p.is_finite().then_some(p)
}

/// The lookup at finite f64 coordinates `p` (after any matrix: the sampler's is not applied).
pub fn sample_2d_uv(tex: &Texture2d, s: &Sampler, p: DVec2) -> DVec4 {
    let border = s.border.as_dvec4();
    let (w, h) = (tex.width() as i64, tex.height() as i64);
    let fetch = |x: i64, y: i64| match (wrap(x, w, s.wrap_u), wrap(y, h, s.wrap_v)) {
        (Some(x), Some(y)) => texel(tex, x, y),
        _ => border,
    };
    let x = position(periods_off(p.x, s.wrap_u), tex.width(), s.filter);
    let y = position(periods_off(p.y, s.wrap_v), tex.height(), s.filter);
    match s.filter {
        Filter::Nearest => fetch(x.floor() as i64, y.floor() as i64),
        Filter::Linear => {
            let (i0, j0) = (x.floor(), y.floor());
            let (mut a, mut b) = (x - i0, y - j0);
            if s.weight_bits < 24 {
                // Weights rounded to `weight_bits` fraction bits are part of the operation asked
                // for; 24 bits means "as exact as f32 allows", which the reference takes as exact.
                let q = 2f64.powi(s.weight_bits as i32);
                a = (a * q + 0.5).floor() / q;
                b = (b * q + 0.5).floor() / q;
            }
            let (i0, j0) = (i0 as i64, j0 as i64);
            fetch(i0, j0) * ((1.0 - a) * (1.0 - b))
                + fetch(i0, j0 + 1) * ((1.0 - a) * b)
                + fetch(i0 + 1, j0) * (a * (1.0 - b))
                + fetch(i0 + 1, j0 + 1) * (a * b)
        }
        _ => {
            let tx = cubic::axis_taps(s.filter, x, s.weight_bits);
            let ty = cubic::axis_taps(s.filter, y, s.weight_bits);
            let mut sum = DVec4::ZERO;
            for &(j, wy, _) in &ty {
                for &(i, wx, _) in &tx {
                    sum += fetch(i, j) * (wx * wy);
                }
            }
            sum
        }
    }
}

/// Every query, in f64.
pub fn sample_2d_all(tex: &Texture2d, s: &Sampler, queries: &[Vec2]) -> Vec<DVec4> {
    use rayon::prelude::*;
    queries.par_iter().map(|&q| sample_2d(tex, s, q)).collect()
}

/// Barycentrics in f64: the plain formula (screen-space edge functions, then `l_i / w_i`
/// normalized), with the same status rules as the kernels. Returns (b, uv, status).
pub fn barycentric(
    tris: &[crate::Triangle],
    vp: crate::Viewport,
    q: crate::BaryQuery,
    interp: crate::Interpolation,
) -> (glam::DVec3, DVec2, crate::BaryStatus) {
    use crate::BaryStatus as S;
    use glam::DVec3;
    let zero = (DVec3::ZERO, DVec2::ZERO);
    let Some(t) = tris.get(q.tri as usize) else {
        return (zero.0, zero.1, S::NoTriangle);
    };
    if !q.p.is_finite() || t.iter().any(|v| !v.clip.is_finite()) {
        return (zero.0, zero.1, S::NonFinite);
    }
    if t.iter().any(|v| v.clip.w <= 0.0) {
        return (zero.0, zero.1, S::Behind);
    }
    let (w, h) = (vp.width as f64, vp.height as f64);
    let s: Vec<DVec2> = t
        .iter()
        .map(|v| {
            let c = v.clip.as_dvec4();
            DVec2::new((c.x / c.w + 1.0) / 2.0 * w, (1.0 - c.y / c.w) / 2.0 * h)
        })
        .collect();
    let p = q.p.as_dvec2();
    let cross = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let area = cross(s[0], s[1], s[2]);
    if area == 0.0 {
        return (zero.0, zero.1, S::Degenerate);
    }
    let l = DVec3::new(
        cross(s[1], s[2], p),
        cross(s[2], s[0], p),
        cross(s[0], s[1], p),
    ) / area;
    let b = match interp {
        crate::Interpolation::Affine => l,
        crate::Interpolation::Perspective => {
            let r = l / DVec3::new(t[0].clip.w as f64, t[1].clip.w as f64, t[2].clip.w as f64);
            let sum = r.x + r.y + r.z;
            if sum <= 0.0 {
                return (zero.0, zero.1, S::Behind);
            }
            r / sum
        }
    };
    let uv = t[0].uv.as_dvec2() * b.x + t[1].uv.as_dvec2() * b.y + t[2].uv.as_dvec2() * b.z;
    let status = if l.min_element() >= 0.0 {
        S::Inside
    } else {
        S::Outside
    };
    (b, uv, status)
}

/// Sphere-map uv in f64 (parallel view without `view`, OpenGL's view-dependent form with it);
/// zero or non-finite inputs and the singular reflection give (0.5, 0.5).
pub fn sphere_uv(n: glam::Vec3, view: Option<glam::Vec3>) -> DVec2 {
    let unit = |v: glam::Vec3| {
        let z = |c: f32| if c.is_subnormal() { 0.0 } else { c as f64 };
        let d = glam::DVec3::new(z(v.x), z(v.y), z(v.z));
        (d.is_finite() && d != glam::DVec3::ZERO).then(|| d / d.length())
    };
    let Some(n) = unit(n) else {
        return DVec2::splat(0.5);
    };
    match view {
        None => DVec2::new((1.0 + n.x) / 2.0, (1.0 + n.y) / 2.0),
        Some(v) => {
            let Some(v) = unit(v) else {
                return DVec2::splat(0.5);
            };
            let r = v - 2.0 * n.dot(v) * n;
            let m = 2.0 * (r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0)).sqrt();
            if m == 0.0 {
                return DVec2::splat(0.5);
            }
            DVec2::new(r.x / m + 0.5, r.y / m + 0.5)
        }
    }
}

/// Lat-long uv in f64 by the defining formulas: `atan2(z, x) / (2 pi) + 1/2` and
/// `acos(y / |d|) / pi` (subnormal components read as 0); `None` for zero, NaN or infinite
/// directions.
pub fn latlong_uv(d: glam::Vec3) -> Option<DVec2> {
    let z = |c: f32| if c.is_subnormal() { 0.0 } else { c as f64 };
    let d = glam::DVec3::new(z(d.x), z(d.y), z(d.z));
    if !d.is_finite() || d == glam::DVec3::ZERO {
        return None;
    }
    let y = (d.y / d.length()).clamp(-1.0, 1.0);
    Some(DVec2::new(
        d.z.atan2(d.x) / std::f64::consts::TAU + 0.5,
        y.acos() / std::f64::consts::PI,
    ))
}

/// A lat-long lookup in f64: [`latlong_uv`], then the 2D lookup with `filter`, repeat in u and
/// clamp in v; `none` for a direction that looks nowhere.
pub fn sample_latlong(tex: &Texture2d, filter: Filter, none: glam::Vec4, d: glam::Vec3) -> DVec4 {
    let s = crate::backend::latlong_sampler(filter, none);
    match latlong_uv(d) {
        Some(p) => sample_2d_uv(tex, &s, p),
        None => none.as_dvec4(),
    }
}

/// The sRGB transfer function's decode in f64 (IEC 61966-2-1): `c / 12.92` up to 0.04045,
/// else `((c + 0.055) / 1.055)^2.4`: the reference's, not the kernels' table.
pub fn srgb_decode_f64(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Texel `i` (storage order) of any texture, in f64.
fn texel_at(t: &Texels, i: usize) -> DVec4 {
    match t {
        Texels::Rgba8(t) => {
            let b = t[i].to_le_bytes();
            DVec4::new(b[0] as f64, b[1] as f64, b[2] as f64, b[3] as f64) / 255.0
        }
        Texels::Srgba8(t) => {
            let b = t[i].to_le_bytes();
            let d = |c: u8| srgb_decode_f64(c as f64 / 255.0);
            DVec4::new(d(b[0]), d(b[1]), d(b[2]), b[3] as f64 / 255.0)
        }
        Texels::Rgba32F(t) => t[i].as_dvec4(),
        Texels::R32F(t) => DVec4::new(t[i] as f64, 0.0, 0.0, 1.0),
        Texels::R8(t) => DVec4::new(t[i] as f64 / 255.0, 0.0, 0.0, 1.0),
        Texels::Rgba16F(t) => DVec4::from_array(t[i].map(half_to_f64)),
    }
}

/// An IEEE binary16 bit pattern's value, from the format's definition: sign, 5 exponent bits
/// (bias 15; 0 subnormal, 31 infinity or NaN), 10 fraction bits.
pub fn half_to_f64(h: u16) -> f64 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let e = ((h >> 10) & 31) as i32;
    let m = (h & 1023) as f64;
    sign * match e {
        0 => m * 2f64.powi(-24),
        31 if m == 0.0 => f64::INFINITY,
        31 => f64::NAN,
        _ => (1.0 + m / 1024.0) * 2f64.powi(e - 15),
    }
}

/// A lookup on a grid of any number of axes (`dims` fastest first), in f64: per axis the exact
/// position, then the nearest texel or the 2^N-corner blend with product weights.
#[allow(clippy::too_many_arguments)]
fn sample_grid(
    texels: &Texels,
    dims: &[u32],
    wraps: &[Wrap],
    filter: Filter,
    weight_bits: u32,
    border: DVec4,
    coord: &[f64],
) -> DVec4 {
    let pos: Vec<f64> = coord
        .iter()
        .zip(dims)
        .zip(wraps)
        .map(|((&c, &n), &w)| position(periods_off(c, w), n, filter))
        .collect();
    let fetch = |idx: &[i64]| -> DVec4 {
        let mut linear = 0usize;
        for a in (0..dims.len()).rev() {
            match wrap(idx[a], dims[a] as i64, wraps[a]) {
                Some(i) => linear = linear * dims[a] as usize + i as usize,
                None => return border,
            }
        }
        texel_at(texels, linear)
    };
    match filter {
        Filter::Nearest => {
            let idx: Vec<i64> = pos.iter().map(|x| x.floor() as i64).collect();
            fetch(&idx)
        }
        _ => {
            // Per axis its taps (2 linear, 4 cubic), then every combination, product weights.
            let taps: Vec<_> = pos
                .iter()
                .map(|&x| cubic::axis_taps(filter, x, weight_bits))
                .collect();
            let mut sum = DVec4::ZERO;
            let combos: usize = taps.iter().map(|t| t.len()).product();
            for mut c in 0..combos {
                let mut w = 1.0;
                let idx: Vec<i64> = taps
                    .iter()
                    .map(|t| {
                        let (i, wk, _) = t[c % t.len()];
                        c /= t.len();
                        w *= wk;
                        i
                    })
                    .collect();
                if w != 0.0 {
                    sum += fetch(&idx) * w;
                }
            }
            sum
        }
    }
}

/// One 1D query, in f64 (the sampler's filter, `wrap_u`, border and weight bits).
pub fn sample_1d(tex: &crate::Texture1d, s: &Sampler, u: f32) -> DVec4 {
    if !u.is_finite() {
        return s.border.as_dvec4();
    }
    let t = tex.as_2d();
    sample_grid(
        &t.texels,
        &[t.width()],
        &[s.wrap_u],
        s.filter,
        s.weight_bits,
        s.border.as_dvec4(),
        &[u as f64],
    )
}

/// One 3D query, in f64.
pub fn sample_3d(tex: &crate::Texture3d, s: &crate::Sampler3d, q: glam::Vec3) -> DVec4 {
    sample_3d_at(tex, s, q.is_finite().then(|| q.as_dvec3()))
}

/// One query at f64 coordinates (the sampler's matrix applied in f64): for finite differences.
pub fn sample_3d_f64(tex: &crate::Texture3d, s: &crate::Sampler3d, q: glam::DVec3) -> DVec4 {
    sample_3d_at(tex, s, q.is_finite().then_some(q))
}

fn sample_3d_at(tex: &crate::Texture3d, s: &crate::Sampler3d, q: Option<glam::DVec3>) -> DVec4 {
    let border = s.border.as_dvec4();
    let Some(mut p) = q else {
        return border;
    };
    if let Some(m) = s.matrix {
        p = m.as_dmat4().transform_point3(p);
        if !p.is_finite() {
            return border;
        }
    }
    sample_grid(
        &tex.texels,
        &[tex.width(), tex.height(), tex.depth()],
        &s.wrap,
        s.filter,
        s.weight_bits,
        border,
        &p.to_array(),
    )
}

/// One carving query, in f64: `t = (p - min) / (max - min)` per axis (0.5 on a flat axis),
/// then the 3D lookup.
pub fn carve(
    tex: &crate::Texture3d,
    s: &crate::Sampler3d,
    b: crate::Bounds,
    p: glam::Vec3,
) -> DVec4 {
    if !p.is_finite() {
        return s.border.as_dvec4();
    }
    let (lo, hi, p) = (b.min.as_dvec3(), b.max.as_dvec3(), p.as_dvec3());
    let t = glam::DVec3::from_array(std::array::from_fn(|a| {
        if hi[a] > lo[a] {
            (p[a] - lo[a]) / (hi[a] - lo[a])
        } else {
            0.5
        }
    }));
    sample_3d_at(tex, s, Some(t))
}

/// A procedural texture at one point, in f64: `sin` of the exact f64 product for the stripes,
/// `floor` of the exact product for the checker and the noise cells (see
/// [`crate::procedural`]). Subnormal coordinates count as 0, as in the kernels.
pub fn procedural(p: &crate::Procedural, q: glam::Vec3) -> DVec4 {
    use crate::{Along, ProceduralKind as K};
    if !q.is_finite() {
        return DVec4::ZERO;
    }
    let z = |c: f32| if c.is_subnormal() { 0.0 } else { c as f64 };
    let q = glam::DVec3::new(z(q.x), z(q.y), z(q.z));
    let s = p.frequency as f64;
    let (bright, dark) = (p.bright.as_dvec4(), p.dark.as_dvec4());
    match p.kind {
        K::Stripes => {
            let x = match p.along {
                Along::X => q.x,
                Along::Y => q.y,
                Along::Z => q.z,
                Along::Direction(d) => d.as_dvec3().dot(q),
            };
            if (s * x).sin() > 0.0 {
                bright
            } else {
                dark
            }
        }
        K::Checker => {
            let sum: f64 = (0..3).map(|a| (s * q[a]).floor().rem_euclid(2.0)).sum();
            if sum.rem_euclid(2.0) == 0.0 {
                bright
            } else {
                dark
            }
        }
        K::Noise => {
            let hash = |i: u32, j: u32, k: u32| -> f64 {
                let mut h = p.seed
                    ^ i.wrapping_mul(0x8da6b343)
                    ^ j.wrapping_mul(0xd8163841)
                    ^ k.wrapping_mul(0xcb1ab31f);
                h ^= h >> 16;
                h = h.wrapping_mul(0x7feb352d);
                h ^= h >> 15;
                h = h.wrapping_mul(0x846ca68b);
                h ^= h >> 16;
                (h >> 8) as f64 / 16777216.0
            };
            let t = q * s;
            let cell = t.floor();
            let f = t - cell;
            let i0 = cell.to_array().map(|c| c.rem_euclid(256.0) as u32);
            let w = f.to_array().map(|f| f * f * (3.0 - 2.0 * f));
            let mut v = 0.0;
            for corner in 0..8u32 {
                let mut wt = 1.0;
                let idx: [u32; 3] = std::array::from_fn(|a| {
                    let up = (corner >> a) & 1 == 1;
                    wt *= if up { w[a] } else { 1.0 - w[a] };
                    (i0[a] + up as u32) % 256
                });
                v += wt * hash(idx[0], idx[1], idx[2]);
            }
            dark + (bright - dark) * v
        }
    }
}
