//! The CPU twin of `kernels/sample2d_mip.wgsl`: bulk mip-mapped 2D lookup, the same steps in
//! the same order, one query at a time on every core.

use super::common::*;
use super::tasks::zip_tasks;
use super::texel::LoadTexel;
use crate::kernels::sample2d_mip::Sample2dMip;
use crate::lod::{ConeQuery, GradQuery, LevelQuery, LodFrom, MipQueries};
use crate::MipChain2d;
use glam::{Vec2, Vec3, Vec4};

/// The kernel's uniforms and override constants as the CPU reads them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Params {
    pub size: [i32; 2],
    pub levels: i32,
    pub max_aniso: i32,
    pub lod_bias: i32,
    pub min_lod: i32,
    pub max_lod: i32,
    pub cone_scale: f32,
    pub border: Vec4,
    pub m: [Vec3; 3],
    pub filter: u32,
    pub wrap_u: u32,
    pub wrap_v: u32,
    pub use_matrix: bool,
    pub weight_bits: u32,
    pub mip_filter: u32,
    pub aniso: bool,
}

impl Params {
    pub(crate) fn new(d: &Sample2dMip) -> Self {
        let (u, k) = (&d.uniforms, &d.key);
        let col = |c: &[f32; 4]| Vec3::new(c[0], c[1], c[2]);
        Params {
            size: u.size,
            levels: u.levels,
            max_aniso: u.max_aniso,
            lod_bias: u.lod_bias,
            min_lod: u.min_lod,
            max_lod: u.max_lod,
            cone_scale: u.cone_scale,
            border: Vec4::from_array(u.border),
            m: [col(&u.m0), col(&u.m1), col(&u.m2)],
            filter: k.filter as u32,
            wrap_u: k.wrap_u as u32,
            wrap_v: k.wrap_v as u32,
            use_matrix: k.use_matrix,
            weight_bits: k.weight_bits,
            mip_filter: k.mip_filter as u32,
            aniso: k.aniso,
        }
    }
}

/// One query's input as the WGSL reads it from the packed array: (u, v) and the rest.
pub(crate) trait MipQuery: Sync {
    const FROM: LodFrom;
    fn uv(&self) -> Vec2;
    /// The derivatives (grads, cones) before the matrix.
    fn derivatives(&self, _p: &Params) -> (Vec2, Vec2) {
        (Vec2::ZERO, Vec2::ZERO)
    }
    /// The explicit lod (level queries).
    fn lod(&self) -> f32 {
        0.0
    }
}

impl MipQuery for LevelQuery {
    const FROM: LodFrom = LodFrom::Level;
    fn uv(&self) -> Vec2 {
        self.uv
    }
    fn lod(&self) -> f32 {
        self.lod
    }
}

impl MipQuery for GradQuery {
    const FROM: LodFrom = LodFrom::Grad;
    fn uv(&self) -> Vec2 {
        self.uv
    }
    fn derivatives(&self, _p: &Params) -> (Vec2, Vec2) {
        (self.dx, self.dy)
    }
}

impl MipQuery for ConeQuery {
    const FROM: LodFrom = LodFrom::Cone;
    fn uv(&self) -> Vec2 {
        self.uv
    }
    fn derivatives(&self, p: &Params) -> (Vec2, Vec2) {
        let w = (self.spread * self.distance).abs() * p.cone_scale;
        (Vec2::new(w, 0.0), Vec2::new(0.0, w))
    }
}

#[inline(always)]
pub(crate) fn texel_or_border<T: LoadTexel>(
    p: &Params,
    t: &[T],
    x: i32,
    y: i32,
    level: i32,
) -> Vec4 {
    if x < 0 || y < 0 {
        return p.border;
    }
    t[level as usize].load_texel(x, y)
}

#[inline(always)]
fn sample_level<T: LoadTexel>(p: &Params, t: &[T], q: Vec2, level: i32) -> Vec4 {
    let n = [(p.size[0] >> level).max(1), (p.size[1] >> level).max(1)];
    if p.filter == FILTER_NEAREST {
        let x = axis_nearest(q.x, n[0], p.wrap_u);
        let y = axis_nearest(q.y, n[1], p.wrap_v);
        return texel_or_border(p, t, x, y, level);
    }
    let ax = axis_linear(q.x, n[0], p.wrap_u, p.weight_bits);
    let ay = axis_linear(q.y, n[1], p.wrap_v, p.weight_bits);
    bilerp(
        texel_or_border(p, t, ax.i0, ay.i0, level),
        texel_or_border(p, t, ax.i1, ay.i0, level),
        texel_or_border(p, t, ax.i0, ay.i1, level),
        texel_or_border(p, t, ax.i1, ay.i1, level),
        ax.w,
        ay.w,
    )
}

#[inline(always)]
fn sample_lod<T: LoadTexel>(p: &Params, t: &[T], q: Vec2, lod: i32) -> Vec4 {
    let m = mip_pick(lod, p.mip_filter);
    let a = sample_level(p, t, q, m.level);
    if m.t == 0.0 {
        return a;
    }
    lerp(a, sample_level(p, t, q, m.level + 1), m.t)
}

#[inline(always)]
fn matrix_linear(p: &Params, d: Vec2) -> Vec2 {
    Vec2::new(
        p.m[0].x * d.x + p.m[1].x * d.y,
        p.m[0].y * d.x + p.m[1].y * d.y,
    )
}

/// A query as the forward plans it, before any texel is read: its position after the matrix,
/// its lod (biased, clamped to the chain) and its probes: one at `q`, or (anisotropic) `taps`
/// along `axis`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plan {
    pub q: Vec2,
    pub lod: i32,
    pub taps: i32,
    pub axis: Vec2,
}

/// `sample` of the WGSL up to its texel reads; `None`: the border color (a non-finite query).
#[inline(always)]
pub(crate) fn plan<Q: MipQuery>(p: &Params, query: &Q) -> Option<Plan> {
    let uv = query.uv();
    let mut q = Vec2::new(flush_subnormal(uv.x), flush_subnormal(uv.y));
    if is_nonfinite(q.x) || is_nonfinite(q.y) {
        return None;
    }
    let (mut dx, mut dy) = query.derivatives(p);
    if p.use_matrix {
        q = apply_matrix(p.m[0], p.m[1], p.m[2], q);
        q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
        if is_nonfinite(q.x) || is_nonfinite(q.y) {
            return None;
        }
        dx = matrix_linear(p, dx);
        dy = matrix_linear(p, dy);
    }
    let fp = if Q::FROM == LodFrom::Level {
        Footprint {
            lod: lod_fixed(query.lod()),
            taps: 1,
            axis: Vec2::ZERO,
        }
    } else {
        footprint(dx, dy, p.size, if p.aniso { p.max_aniso } else { 1 })
    };
    let biased = (fp.lod + p.lod_bias).max(p.min_lod).min(p.max_lod);
    let lod = biased.max(0).min((p.levels - 1) * LOD_ONE);
    let taps = if p.aniso { fp.taps } else { 1 };
    Some(Plan {
        q,
        lod,
        taps,
        axis: fp.axis,
    })
}

/// Probe `i` of an anisotropic plan (`taps > 1`): `q + axis (2 i + 1 - taps) / (2 taps)`.
#[inline(always)]
pub(crate) fn probe_at(pl: &Plan, i: i32) -> Vec2 {
    let half_inv = 0.5 * inv_taps(pl.taps);
    let s = (2 * i + 1 - pl.taps) as f32 * half_inv;
    Vec2::new(
        flush_subnormal(pl.q.x + pl.axis.x * s),
        flush_subnormal(pl.q.y + pl.axis.y * s),
    )
}

#[inline(always)]
fn sample<T: LoadTexel, Q: MipQuery>(p: &Params, t: &[T], query: &Q) -> Vec4 {
    let Some(pl) = plan(p, query) else {
        return p.border;
    };
    if pl.taps == 1 {
        return sample_lod(p, t, pl.q, pl.lod);
    }
    let mut acc = Vec4::ZERO;
    for i in 0..pl.taps {
        let pt = probe_at(&pl, i);
        if is_nonfinite(pt.x) || is_nonfinite(pt.y) {
            acc += p.border;
        } else {
            acc += sample_lod(p, t, pt, pl.lod);
        }
    }
    acc * inv_taps(pl.taps)
}

/// Queries per rayon task.
const TASK: usize = 1024;

fn run<T: LoadTexel, Q: MipQuery>(p: &Params, t: &[T], q: &[Q], out: &mut [f32], ch: usize) {
    zip_tasks(out, TASK * ch, q, TASK, &|o, q| {
        if ch == 4 {
            for (o, q) in o.chunks_exact_mut(4).zip(q) {
                o.copy_from_slice(&sample(p, t, q).to_array());
            }
        } else {
            for (o, q) in o.iter_mut().zip(q) {
                *o = sample(p, t, q).x;
            }
        }
    });
}

fn by_form<T: LoadTexel>(p: &Params, t: &[T], q: MipQueries<'_>, out: &mut [f32], ch: usize) {
    match q {
        MipQueries::Level(q) => run(p, t, q, out, ch),
        MipQueries::Grad(q) => run(p, t, q, out, ch),
        MipQueries::Cone(q) => run(p, t, q, out, ch),
    }
}

/// Calls `$body` with `$t` bound to one typed loader per level of the chain `$chain` (all levels
/// share the base's format): the one place a chain's format is matched to its loader.
macro_rules! with_levels {
    ($chain:expr, |$t:ident| $body:expr) => {{
        use $crate::cpu::texel::{Rgba16F, Rgba32F, Rgba8, Srgba8, R32F, R8};
        use $crate::texture::Texels;
        let levels = $chain.levels();
        macro_rules! arm {
            ($v:ident) => {{
                let loaders: Vec<_> = levels
                    .iter()
                    .map(|l| match &l.texels {
                        Texels::$v(d) => $v(d, l.width() as usize),
                        _ => unreachable!("every level of a chain has the base's format"),
                    })
                    .collect();
                let $t = &loaders[..];
                $body
            }};
        }
        match &levels[0].texels {
            Texels::Rgba8(_) => arm!(Rgba8),
            Texels::Srgba8(_) => arm!(Srgba8),
            Texels::Rgba32F(_) => arm!(Rgba32F),
            Texels::R32F(_) => arm!(R32F),
            Texels::R8(_) => arm!(R8),
            Texels::Rgba16F(_) => arm!(Rgba16F),
        }
    }};
}
pub(crate) use with_levels;

/// Samples `chain` at every query into `out` (`queries.len() * channels` floats, checked by the
/// caller, as the description).
pub(crate) fn sample_2d_mip(
    chain: &MipChain2d,
    d: &Sample2dMip,
    q: MipQueries<'_>,
    out: &mut [f32],
) {
    let p = Params::new(d);
    let ch = chain.levels()[0].format().channels();
    with_levels!(chain, |t| by_form(&p, t, q, out, ch))
}
