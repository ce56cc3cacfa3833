//! The CPU twin of `kernels/barycentric.wgsl`: the same steps in the same order.

use super::common::is_nonfinite;
use crate::barycentric::{BaryQuery, BaryResult, BaryStatus, Interpolation, Triangle, Viewport};
use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

fn to_screen(c: Vec4, vp: Viewport) -> Vec2 {
    Vec2::new(
        (c.x / c.w + 1.0) * 0.5 * vp.width,
        (1.0 - c.y / c.w) * 0.5 * vp.height,
    )
}

fn edge(a: Vec2, b: Vec2, p: Vec2) -> f32 {
    (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)
}

fn vec4_nonfinite(v: Vec4) -> bool {
    is_nonfinite(v.x) || is_nonfinite(v.y) || is_nonfinite(v.z) || is_nonfinite(v.w)
}

fn invalid(status: BaryStatus) -> BaryResult {
    BaryResult {
        b: Vec3::ZERO,
        uv: Vec2::ZERO,
        status,
    }
}

pub(crate) fn barycentric(
    tris: &[Triangle],
    vp: Viewport,
    q: BaryQuery,
    interp: Interpolation,
) -> BaryResult {
    let Some(t) = tris.get(q.tri as usize) else {
        return invalid(BaryStatus::NoTriangle);
    };
    let [v0, v1, v2] = *t;
    if is_nonfinite(q.p.x)
        || is_nonfinite(q.p.y)
        || vec4_nonfinite(v0.clip)
        || vec4_nonfinite(v1.clip)
        || vec4_nonfinite(v2.clip)
    {
        return invalid(BaryStatus::NonFinite);
    }
    if v0.clip.w <= 0.0 || v1.clip.w <= 0.0 || v2.clip.w <= 0.0 {
        return invalid(BaryStatus::Behind);
    }
    let s0 = to_screen(v0.clip, vp);
    let s1 = to_screen(v1.clip, vp);
    let s2 = to_screen(v2.clip, vp);
    let area = edge(s0, s1, s2);
    if is_nonfinite(area) || area == 0.0 {
        return invalid(BaryStatus::Degenerate);
    }
    let l = Vec3::new(edge(s1, s2, q.p), edge(s2, s0, q.p), edge(s0, s1, q.p)) / area;
    let mut b = l;
    if interp == Interpolation::Perspective {
        let r = l / Vec3::new(v0.clip.w, v1.clip.w, v2.clip.w);
        let sum = r.x + r.y + r.z;
        if sum <= 0.0 {
            return invalid(BaryStatus::Behind);
        }
        b = r / sum;
    }
    if is_nonfinite(b.x) || is_nonfinite(b.y) || is_nonfinite(b.z) {
        return invalid(BaryStatus::Degenerate);
    }
    let uv = b.x * v0.uv + b.y * v1.uv + b.z * v2.uv;
    let inside = l.x >= 0.0 && l.y >= 0.0 && l.z >= 0.0;
    BaryResult {
        b,
        uv,
        status: if inside {
            BaryStatus::Inside
        } else {
            BaryStatus::Outside
        },
    }
}

pub(crate) fn barycentric_all(
    tris: &[Triangle],
    vp: Viewport,
    queries: &[BaryQuery],
    interp: Interpolation,
) -> Vec<BaryResult> {
    queries
        .par_iter()
        .with_min_len(4096)
        .map(|q| barycentric(tris, vp, *q, interp))
        .collect()
}
