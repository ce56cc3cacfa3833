//! The CPU twin of `kernels/sample2d_mip_backward.wgsl`: the backward pass of the mip-mapped 2D
//! lookup, the same steps in the same order. The queries are planned by the forward's own
//! `plan` (the GPU's host calls it too, and `probes` and `fold` below); the accumulation is
//! `backward_common.rs`'s.

use super::backward_common::{accumulate, gdot, Acc, Layout};
use super::common::*;
use super::sample2d_mip::{plan, probe_at, texel_or_border, with_levels, MipQuery, Params, Plan};
use super::texel::LoadTexel;
use crate::kernels::sample2d_mip_backward::Sample2dMipBackward;
use crate::lod::MipQueries;
use crate::{Grad2d, MipChain2d};
use glam::{Vec2, Vec4};

/// The first texel of every level among all levels' texels.
fn level_offsets(p: &Params) -> Vec<usize> {
    let mut o = vec![0usize; p.levels as usize + 1];
    for k in 0..p.levels as usize {
        let n = level_size(p, k as i32);
        o[k + 1] = o[k] + n[0] as usize * n[1] as usize;
    }
    o
}

#[inline(always)]
fn level_size(p: &Params, level: i32) -> [i32; 2] {
    [(p.size[0] >> level).max(1), (p.size[1] >> level).max(1)]
}

/// What one pass reads: the parameters, the levels' loaders and first texels.
struct Pass<'a, T> {
    p: &'a Params,
    t: &'a [T],
    offsets: &'a [usize],
    coords: bool,
}

#[inline(always)]
fn tap(acc: &mut Acc<'_>, x: i32, y: i32, offset: usize, width: i32, w: f32, g: Vec4) {
    let texel = (x >= 0 && y >= 0).then(|| offset + y as usize * width as usize + x as usize);
    acc.tap(texel, w, g);
}

/// As `backward_level` in the WGSL.
#[inline(always)]
fn backward_level<T: LoadTexel>(
    c: &Pass<'_, T>,
    acc: &mut Acc<'_>,
    q: Vec2,
    level: i32,
    lw: f32,
    g: Vec4,
) -> Vec2 {
    let p = c.p;
    let n = level_size(p, level);
    let offset = c.offsets[level as usize];
    if p.filter == FILTER_NEAREST {
        let (x, y) = (
            axis_nearest(q.x, n[0], p.wrap_u),
            axis_nearest(q.y, n[1], p.wrap_v),
        );
        tap(acc, x, y, offset, n[0], lw, g);
        return Vec2::ZERO;
    }
    let ax = axis_linear(q.x, n[0], p.wrap_u, p.weight_bits);
    let ay = axis_linear(q.y, n[1], p.wrap_v, p.weight_bits);
    let (a, b) = (ax.w, ay.w);
    tap(
        acc,
        ax.i0,
        ay.i0,
        offset,
        n[0],
        ((1.0 - a) * (1.0 - b)) * lw,
        g,
    );
    tap(acc, ax.i0, ay.i1, offset, n[0], ((1.0 - a) * b) * lw, g);
    tap(acc, ax.i1, ay.i0, offset, n[0], (a * (1.0 - b)) * lw, g);
    tap(acc, ax.i1, ay.i1, offset, n[0], (a * b) * lw, g);
    if !c.coords {
        return Vec2::ZERO;
    }
    let l = |x, y| texel_or_border(p, c.t, x, y, level);
    let (c00, c10, c01, c11) = (
        l(ax.i0, ay.i0),
        l(ax.i1, ay.i0),
        l(ax.i0, ay.i1),
        l(ax.i1, ay.i1),
    );
    let dx = (c10 - c00) * (1.0 - b) + (c11 - c01) * b;
    let dy = (c01 - c00) * (1.0 - a) + (c11 - c10) * a;
    let ch = acc.channels;
    Vec2::new(gdot(ch, g, dx) * n[0] as f32, gdot(ch, g, dy) * n[1] as f32)
}

/// One probe, as `backward` in the WGSL.
#[inline(always)]
fn backward_probe<T: LoadTexel>(
    c: &Pass<'_, T>,
    acc: &mut Acc<'_>,
    (q, lod, w): (Vec2, i32, f32),
    g: Vec4,
) -> Vec2 {
    if is_nonfinite(q.x) || is_nonfinite(q.y) {
        tap(acc, -1, -1, 0, 1, w, g);
        return Vec2::ZERO;
    }
    let m = mip_pick(lod, c.p.mip_filter);
    if m.t == 0.0 {
        return backward_level(c, acc, q, m.level, w, g);
    }
    let da = backward_level(c, acc, q, m.level, w * (1.0 - m.t), g);
    let db = backward_level(c, acc, q, m.level + 1, w * m.t, g);
    da + (db - da) * m.t
}

/// A planned query's probes as the kernel receives them, in order: (position, lod, weight).
/// The border (`None`) is one probe at NaN of weight 1.
pub(crate) fn probes(pl: Option<Plan>) -> impl Iterator<Item = (Vec2, i32, f32)> {
    let (taps, w) = match pl {
        Some(pl) if pl.taps > 1 => (pl.taps, inv_taps(pl.taps)),
        _ => (1, 1.0),
    };
    (0..taps).map(move |i| match pl {
        None => (Vec2::NAN, 0, 1.0),
        Some(pl) if pl.taps == 1 => (pl.q, pl.lod, 1.0),
        Some(pl) => (probe_at(&pl, i), pl.lod, w),
    })
}

/// The number of probes of a planned query.
pub(crate) fn probe_count(pl: &Option<Plan>) -> usize {
    pl.map_or(1, |pl| pl.taps as usize)
}

/// A query's coordinate gradient from its probes' (in order): their sum, times 1 / taps, then
/// d/dq = M^T (d/du, d/dv) when there is a matrix.
pub(crate) fn fold(p: &Params, pl: &Option<Plan>, mut dv: impl Iterator<Item = Vec2>) -> Vec2 {
    let Some(pl) = pl else {
        return Vec2::ZERO;
    };
    let mut s = dv.next().unwrap_or(Vec2::ZERO);
    for d in dv {
        s += d;
    }
    if pl.taps > 1 {
        s *= inv_taps(pl.taps);
    }
    if p.use_matrix {
        let [m0, m1, _] = p.m;
        return Vec2::new(m0.x * s.x + m0.y * s.y, m1.x * s.x + m1.y * s.y);
    }
    s
}

/// Every query planned, as the GPU's host uploads them.
pub(crate) fn plans(p: &Params, q: MipQueries<'_>) -> Vec<Option<Plan>> {
    use rayon::prelude::*;
    fn go<Q: MipQuery>(p: &Params, q: &[Q]) -> Vec<Option<Plan>> {
        q.par_iter().map(|q| plan(p, q)).collect()
    }
    match q {
        MipQueries::Level(q) => go(p, q),
        MipQueries::Grad(q) => go(p, q),
        MipQueries::Cone(q) => go(p, q),
    }
}

/// Every query's plan as (position after the matrix, lod in 1/256 of a level, taps, axis), or
/// `None` for the border: for tests that hold the f64 reference at the f32 path's own plan.
#[doc(hidden)]
pub fn planned(d: &Sample2dMipBackward, q: MipQueries<'_>) -> Vec<Option<(Vec2, i32, i32, Vec2)>> {
    let p = Params::new(&d.lookup);
    plans(&p, q)
        .into_iter()
        .map(|pl| pl.map(|pl| (pl.q, pl.lod, pl.taps, pl.axis)))
        .collect()
}

/// The backward pass of `d.lookup` over `queries` with upstream gradients `grads` (checked by
/// the caller); the texel gradient of every level, one after another. `private_bytes`: as
/// `backward_common::Layout`.
pub(crate) fn backward_2d_mip(
    chain: &MipChain2d,
    d: &Sample2dMipBackward,
    queries: MipQueries<'_>,
    grads: &[f32],
    private_bytes: usize,
) -> Grad2d {
    let channels = chain.levels()[0].format().channels();
    let p = Params::new(&d.lookup);
    let offsets = level_offsets(&p);
    let l = Layout {
        slots: d.slots(),
        channels,
        shift: d.uniforms.shift,
        private_bytes,
    };
    let coords = d.key.coords;
    let mut dq = if coords {
        vec![Vec2::ZERO; queries.len()]
    } else {
        Vec::new()
    };
    let sums = with_levels!(chain, |t| {
        let c = Pass {
            p: &p,
            t,
            offsets: &offsets,
            coords,
        };
        let per_query = |acc: &mut Acc<'_>, pl: Option<Plan>, g: Vec4| {
            let mut dv = [Vec2::ZERO; MAX_ANISO as usize];
            for (k, probe) in probes(pl).enumerate() {
                dv[k] = backward_probe(&c, acc, probe, g);
            }
            fold(&p, &pl, dv[..probe_count(&pl)].iter().copied())
        };
        let planned = plans(&p, queries);
        accumulate(l, &planned, grads, &mut dq, per_query)
    });
    Grad2d::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}
