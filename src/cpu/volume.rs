//! The CPU twins of `kernels/sample1d.wgsl` and `kernels/sample3d.wgsl`: bulk 1D and 3D lookup
//! and volumetric carving, the same steps in the same order. Texels are read through the 2D
//! path's loaders (`LoadTexel`): a 1D texture is one row, and a volume is `depth * height` rows
//! (texel (x, y, z) is row `z * height + y`).

use super::common::*;
use super::sample2d::{LoadTexel, Rgba32F, Rgba8, R32F};
use crate::texture::Texels;
use crate::{Error, Sampler, Sampler3d, Texture1d, Texture3d};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// Queries per rayon task.
const TASK: usize = 4096;

/// One-channel results as `(r, 0, 0, 1)`: the kernel's `to_out` keeps red only, so a border
/// color (or a blend with it) keeps only its red channel too.
fn one_channel(mut v: Vec<Vec4>) -> Vec<Vec4> {
    for c in &mut v {
        *c = Vec4::new(c.x, 0.0, 0.0, 1.0);
    }
    v
}

/// Mirrors `Params` and the overrides of `sample1d.wgsl`.
struct Params1 {
    size: i32,
    border: Vec4,
    filter: u32,
    wrap_u: u32,
    weight_bits: u32,
}

#[inline(always)]
fn texel_or_border1(p: &Params1, t: &impl LoadTexel, x: i32) -> Vec4 {
    if x < 0 {
        return p.border;
    }
    t.load_texel(x, 0)
}

#[inline(always)]
fn sample1<const FILTER: u32>(p: &Params1, t: &impl LoadTexel, u_in: f32) -> Vec4 {
    let u = flush_subnormal(u_in);
    if is_nonfinite(u) {
        return p.border;
    }
    if FILTER == FILTER_NEAREST {
        return texel_or_border1(p, t, axis_nearest(u, p.size, p.wrap_u));
    }
    let a = axis_linear(u, p.size, p.wrap_u, p.weight_bits);
    lerp(
        texel_or_border1(p, t, a.i0),
        texel_or_border1(p, t, a.i1),
        a.w,
    )
}

/// Checks what a 1D lookup accepts: the sampler's weight bits, and no texture matrix.
pub(crate) fn check_1d(s: &Sampler) -> Result<(), Error> {
    s.validate()?;
    if s.matrix.is_some() {
        return Err(Error::BadSampler(
            "1D lookups take no texture matrix: scale and offset the coordinates instead".into(),
        ));
    }
    Ok(())
}

/// Samples a 1D texture at every coordinate.
pub(crate) fn sample_1d(tex: &Texture1d, s: &Sampler, us: &[f32]) -> Result<Vec<Vec4>, Error> {
    check_1d(s)?;
    let p = Params1 {
        size: tex.width() as i32,
        border: s.border,
        filter: s.filter as u32,
        wrap_u: s.wrap_u as u32,
        weight_bits: s.weight_bits,
    };
    fn run<T: LoadTexel>(p: &Params1, t: &T, us: &[f32]) -> Vec<Vec4> {
        if p.filter == FILTER_NEAREST {
            us.par_iter()
                .with_min_len(TASK)
                .map(|&u| sample1::<FILTER_NEAREST>(p, t, u))
                .collect()
        } else {
            us.par_iter()
                .with_min_len(TASK)
                .map(|&u| sample1::<FILTER_LINEAR>(p, t, u))
                .collect()
        }
    }
    let w = tex.width() as usize;
    Ok(match &tex.0.texels {
        Texels::Rgba8(d) => run(&p, &Rgba8(d, w), us),
        Texels::Rgba32F(d) => run(&p, &Rgba32F(d, w), us),
        Texels::R32F(d) => one_channel(run(&p, &R32F(d, w), us)),
    })
}

/// Mirrors `Params` and the overrides of `sample3d.wgsl`.
pub struct Params3 {
    pub size: [i32; 3],
    pub border: Vec4,
    pub m: [Vec4; 4],
    pub carve_min: Vec3,
    pub carve_scale: Vec3,
    pub filter: u32,
    pub wrap: [u32; 3],
    pub use_matrix: bool,
    pub carve: bool,
    pub weight_bits: u32,
}

impl Params3 {
    pub fn new(size: [u32; 3], s: &Sampler3d, carve: Option<(Vec3, Vec3)>) -> Self {
        let m = s.matrix.unwrap_or(glam::Mat4::IDENTITY);
        let (carve_min, carve_scale) = carve.unwrap_or((Vec3::ZERO, Vec3::ONE));
        Params3 {
            size: size.map(|n| n as i32),
            border: s.border,
            m: [m.x_axis, m.y_axis, m.z_axis, m.w_axis],
            carve_min,
            carve_scale,
            filter: s.filter as u32,
            wrap: s.wrap.map(|w| w as u32),
            use_matrix: s.matrix.is_some(),
            carve: carve.is_some(),
            weight_bits: s.weight_bits,
        }
    }
}

#[inline(always)]
fn texel_or_border3(p: &Params3, t: &impl LoadTexel, x: i32, y: i32, z: i32) -> Vec4 {
    if x < 0 || y < 0 || z < 0 {
        return p.border;
    }
    t.load_texel(x, z * p.size[1] + y)
}

#[inline(always)]
fn flush3(q: Vec3) -> Vec3 {
    Vec3::new(
        flush_subnormal(q.x),
        flush_subnormal(q.y),
        flush_subnormal(q.z),
    )
}

#[inline(always)]
fn nonfinite3(q: Vec3) -> bool {
    is_nonfinite(q.x) || is_nonfinite(q.y) || is_nonfinite(q.z)
}

#[inline(always)]
fn sample3<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, q_in: Vec3) -> Vec4 {
    let mut q = flush3(q_in);
    if nonfinite3(q) {
        return p.border;
    }
    if p.carve {
        let c = (q - p.carve_min) * p.carve_scale;
        q = flush3(Vec3::select(
            p.carve_scale.cmpeq(Vec3::ZERO),
            Vec3::splat(0.5),
            c,
        ));
        if nonfinite3(q) {
            return p.border;
        }
    }
    if p.use_matrix {
        q = flush3(apply_matrix3(p.m[0], p.m[1], p.m[2], p.m[3], q));
        if nonfinite3(q) {
            return p.border;
        }
    }
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], p.wrap[0]);
        let y = axis_nearest(q.y, p.size[1], p.wrap[1]);
        let z = axis_nearest(q.z, p.size[2], p.wrap[2]);
        return texel_or_border3(p, t, x, y, z);
    }
    let ax = axis_linear(q.x, p.size[0], p.wrap[0], p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], p.wrap[1], p.weight_bits);
    let az = axis_linear(q.z, p.size[2], p.wrap[2], p.weight_bits);
    let front = bilerp(
        texel_or_border3(p, t, ax.i0, ay.i0, az.i0),
        texel_or_border3(p, t, ax.i1, ay.i0, az.i0),
        texel_or_border3(p, t, ax.i0, ay.i1, az.i0),
        texel_or_border3(p, t, ax.i1, ay.i1, az.i0),
        ax.w,
        ay.w,
    );
    let back = bilerp(
        texel_or_border3(p, t, ax.i0, ay.i0, az.i1),
        texel_or_border3(p, t, ax.i1, ay.i0, az.i1),
        texel_or_border3(p, t, ax.i0, ay.i1, az.i1),
        texel_or_border3(p, t, ax.i1, ay.i1, az.i1),
        ax.w,
        ay.w,
    );
    lerp(front, back, az.w)
}

/// Samples a volume at every query; with `carve`, the queries are model-space positions mapped
/// by `(min, scale)` first (see [`crate::Bounds`]).
pub(crate) fn sample_3d(
    tex: &Texture3d,
    s: &Sampler3d,
    carve: Option<(Vec3, Vec3)>,
    qs: &[Vec3],
) -> Result<Vec<Vec4>, Error> {
    s.validate()?;
    let p = Params3::new([tex.width(), tex.height(), tex.depth()], s, carve);
    fn run<T: LoadTexel>(p: &Params3, t: &T, qs: &[Vec3]) -> Vec<Vec4> {
        if p.filter == FILTER_NEAREST {
            qs.par_iter()
                .with_min_len(TASK)
                .map(|&q| sample3::<FILTER_NEAREST>(p, t, q))
                .collect()
        } else {
            qs.par_iter()
                .with_min_len(TASK)
                .map(|&q| sample3::<FILTER_LINEAR>(p, t, q))
                .collect()
        }
    }
    let w = tex.width() as usize;
    Ok(match &tex.texels {
        Texels::Rgba8(d) => run(&p, &Rgba8(d, w), qs),
        Texels::Rgba32F(d) => run(&p, &Rgba32F(d, w), qs),
        Texels::R32F(d) => one_channel(run(&p, &R32F(d, w), qs)),
    })
}
