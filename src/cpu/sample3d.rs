//! The CPU twin of `kernels/sample3d.wgsl`: bulk 3D lookup and volumetric carving, the same
//! steps in the same order, its AVX2 lanes included. A volume is `depth * height` rows of texels
//! (texel (x, y, z) is row `z * height + y`, `texel.rs`).

use super::common::*;
use super::lanes::has_avx2;
use super::tasks::zip_tasks;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample3d::Sample3d;
use crate::Texture3d;
use glam::{Vec3, Vec4};

/// Queries per rayon task.
const TASK: usize = 4096;
/// The description (`kernels::sample3d::Sample3d`) as the CPU loops read it.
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
    /// Use the AVX2 lanes when the CPU has them (off only to test them against the scalar path).
    pub simd: bool,
}

impl Params3 {
    /// The kernel's description, as the CPU reads it (the GPU gets the same numbers).
    pub fn new(d: &Sample3d) -> Self {
        let (u, k) = (&d.uniforms, &d.key);
        let v3 = |c: &[f32; 4]| Vec3::new(c[0], c[1], c[2]);
        Params3 {
            size: [u.size[0], u.size[1], u.size[2]],
            border: Vec4::from_array(u.border),
            m: [u.m0, u.m1, u.m2, u.m3].map(Vec4::from_array),
            carve_min: v3(&u.carve_min),
            carve_scale: v3(&u.carve_scale),
            filter: k.filter as u32,
            wrap: k.wrap.map(|w| w as u32),
            use_matrix: k.use_matrix,
            carve: k.carve,
            weight_bits: k.weight_bits,
            simd: true,
        }
    }
}

#[inline(always)]
pub(crate) fn texel_or_border3(p: &Params3, t: &impl LoadTexel, x: i32, y: i32, z: i32) -> Vec4 {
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

/// A query after its coordinate math, before its texel loads: either the result already
/// (border, for a non-finite coordinate) or the wrapped indices (x0, x1, y0, y1, z0, z1; nearest
/// uses x0, y0, z0) and the three weights. `sample3` is `finish3(prepare3(q))`, so splitting the
/// two lets the batch loop prefetch a query's texels before it loads them, with the same bits.
#[derive(Clone, Copy, Default)]
pub(crate) struct Prep {
    pub done: Option<Vec4>,
    pub i: [i32; 6],
    pub w: [f32; 3],
}

/// The query after the flush, the carving map and the matrix; `None` for a non-finite
/// coordinate (before or after).
#[inline(always)]
pub(crate) fn coords3(p: &Params3, q_in: Vec3) -> Option<Vec3> {
    let mut q = flush3(q_in);
    if nonfinite3(q) {
        return None;
    }
    if p.carve {
        let c = (q - p.carve_min) * p.carve_scale;
        q = flush3(Vec3::select(
            p.carve_scale.cmpeq(Vec3::ZERO),
            Vec3::splat(0.5),
            c,
        ));
        if nonfinite3(q) {
            return None;
        }
    }
    if p.use_matrix {
        q = flush3(apply_matrix3(p.m[0], p.m[1], p.m[2], p.m[3], q));
        if nonfinite3(q) {
            return None;
        }
    }
    Some(q)
}

#[inline(always)]
pub(crate) fn prepare3<const FILTER: u32>(p: &Params3, q_in: Vec3) -> Prep {
    let Some(q) = coords3(p, q_in) else {
        return Prep {
            done: Some(p.border),
            ..Prep::default()
        };
    };
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], p.wrap[0]);
        let y = axis_nearest(q.y, p.size[1], p.wrap[1]);
        let z = axis_nearest(q.z, p.size[2], p.wrap[2]);
        return Prep {
            done: None,
            i: [x, x, y, y, z, z],
            w: [0.0; 3],
        };
    }
    let ax = axis_linear(q.x, p.size[0], p.wrap[0], p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], p.wrap[1], p.weight_bits);
    let az = axis_linear(q.z, p.size[2], p.wrap[2], p.weight_bits);
    Prep {
        done: None,
        i: [ax.i0, ax.i1, ay.i0, ay.i1, az.i0, az.i1],
        w: [ax.w, ay.w, az.w],
    }
}

#[inline(always)]
fn finish3<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, r: &Prep) -> Vec4 {
    if let Some(v) = r.done {
        return v;
    }
    let [x0, x1, y0, y1, z0, z1] = r.i;
    if FILTER == FILTER_NEAREST {
        return texel_or_border3(p, t, x0, y0, z0);
    }
    let front = bilerp(
        texel_or_border3(p, t, x0, y0, z0),
        texel_or_border3(p, t, x1, y0, z0),
        texel_or_border3(p, t, x0, y1, z0),
        texel_or_border3(p, t, x1, y1, z0),
        r.w[0],
        r.w[1],
    );
    let back = bilerp(
        texel_or_border3(p, t, x0, y0, z1),
        texel_or_border3(p, t, x1, y0, z1),
        texel_or_border3(p, t, x0, y1, z1),
        texel_or_border3(p, t, x1, y1, z1),
        r.w[0],
        r.w[1],
    );
    lerp(front, back, r.w[2])
}

/// Row (y, z) of the 4 x 4 x 4 cubic footprint blended across x, as `cubic_line3`.
#[inline(always)]
pub(crate) fn cubic_line3(
    p: &Params3,
    t: &impl LoadTexel,
    ix: [i32; 4],
    y: i32,
    z: i32,
    w: Vec4,
) -> Vec4 {
    let [c0, c1, c2, c3] = ix.map(|x| texel_or_border3(p, t, x, y, z));
    cubic_row(c0, c1, c2, c3, w)
}

/// The tricubic blend with per-axis weights (or slopes) `w`, as `tricubic_with` in the WGSL.
#[inline(always)]
pub(crate) fn tricubic_with(
    p: &Params3,
    t: &impl LoadTexel,
    i: [[i32; 4]; 3],
    w: [Vec4; 3],
) -> Vec4 {
    let [s0, s1, s2, s3] = i[2].map(|z| {
        let [r0, r1, r2, r3] = i[1].map(|y| cubic_line3(p, t, i[0], y, z, w[0]));
        cubic_row(r0, r1, r2, r3, w[1])
    });
    cubic_row(s0, s1, s2, s3, w[2])
}

/// The tricubic lookup of one query, as `sample` then `tricubic` in the WGSL.
#[inline(always)]
fn sample3_cubic<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, q_in: Vec3) -> Vec4 {
    let Some(q) = coords3(p, q_in) else {
        return p.border;
    };
    let ax = axis_cubic(q.x, p.size[0], p.wrap[0], p.weight_bits);
    let ay = axis_cubic(q.y, p.size[1], p.wrap[1], p.weight_bits);
    let az = axis_cubic(q.z, p.size[2], p.wrap[2], p.weight_bits);
    let w = [ax.t, ay.t, az.t].map(|t| cubic_weights(t, FILTER, ONE_SIXTH));
    tricubic_with(p, t, [ax.i, ay.i, az.i], w)
}

/// Per channel (d/du, d/dv, d/dw) at texture coordinates `q`, as `partials3` in the WGSL.
#[inline(always)]
fn partials3<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, q: Vec3) -> [Vec4; 3] {
    let n = Vec3::new(p.size[0] as f32, p.size[1] as f32, p.size[2] as f32);
    if FILTER >= FILTER_CUBIC_BSPLINE {
        let ax = axis_cubic(q.x, p.size[0], p.wrap[0], p.weight_bits);
        let ay = axis_cubic(q.y, p.size[1], p.wrap[1], p.weight_bits);
        let az = axis_cubic(q.z, p.size[2], p.wrap[2], p.weight_bits);
        let w = [ax.t, ay.t, az.t].map(|t| cubic_weights(t, FILTER, ONE_SIXTH));
        let s = [ax.t, ay.t, az.t].map(|t| cubic_slopes(t, FILTER));
        let i = [ax.i, ay.i, az.i];
        return [
            tricubic_with(p, t, i, [s[0], w[1], w[2]]) * n.x,
            tricubic_with(p, t, i, [w[0], s[1], w[2]]) * n.y,
            tricubic_with(p, t, i, [w[0], w[1], s[2]]) * n.z,
        ];
    }
    let ax = axis_linear(q.x, p.size[0], p.wrap[0], p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], p.wrap[1], p.weight_bits);
    let az = axis_linear(q.z, p.size[2], p.wrap[2], p.weight_bits);
    let (a, b, c) = (ax.w, ay.w, az.w);
    let l = |x, y, z| texel_or_border3(p, t, x, y, z);
    let (x0, x1, y0, y1, z0, z1) = (ax.i0, ax.i1, ay.i0, ay.i1, az.i0, az.i1);
    let (f00, f10, f01, f11) = (l(x0, y0, z0), l(x1, y0, z0), l(x0, y1, z0), l(x1, y1, z0));
    let (k00, k10, k01, k11) = (l(x0, y0, z1), l(x1, y0, z1), l(x0, y1, z1), l(x1, y1, z1));
    let fdx = (f10 - f00) * (1.0 - b) + (f11 - f01) * b;
    let kdx = (k10 - k00) * (1.0 - b) + (k11 - k01) * b;
    let fdy = (f01 - f00) * (1.0 - a) + (f11 - f10) * a;
    let kdy = (k01 - k00) * (1.0 - a) + (k11 - k10) * a;
    let dx = fdx * (1.0 - c) + kdx * c;
    let dy = fdy * (1.0 - c) + kdy * c;
    let dz = bilerp(k00, k10, k01, k11, a, b) - bilerp(f00, f10, f01, f11, a, b);
    [dx * n.x, dy * n.y, dz * n.z]
}

/// d value / d q of one query, as `derivs3` in the WGSL.
#[inline(always)]
fn derivs3<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, q_in: Vec3) -> [Vec4; 3] {
    let Some(q) = coords3(p, q_in) else {
        return [Vec4::ZERO; 3];
    };
    if FILTER == FILTER_NEAREST {
        return [Vec4::ZERO; 3];
    }
    let mut d = partials3::<FILTER>(p, t, q);
    if p.use_matrix {
        let e = d;
        let [m0, m1, m2, _] = p.m;
        d[0] = e[0] * m0.x + e[1] * m0.y + e[2] * m0.z;
        d[1] = e[0] * m1.x + e[1] * m1.y + e[2] * m1.z;
        d[2] = e[0] * m2.x + e[1] * m2.y + e[2] * m2.z;
    }
    if p.carve {
        d[0] *= p.carve_scale.x;
        d[1] *= p.carve_scale.y;
        d[2] *= p.carve_scale.z;
    }
    d
}

/// The derivatives of the 3D lookup at every query into `out` (3 `Vec4`s a query: d/dq.x,
/// d/dq.y, d/dq.z; one-channel formats `(d, 0, 0, 0)`; checked by the caller).
pub(crate) fn derivatives_3d(tex: &Texture3d, d: &Sample3d, qs: &[Vec3], out: &mut [Vec4]) {
    let p = Params3::new(d);
    let one = tex.format().channels() == 1;
    let mut run = |f: &(dyn Fn(Vec3) -> [Vec4; 3] + Sync)| {
        zip_tasks(out, 3 * TASK, qs, TASK, &|o, q| {
            for (o, q) in o.chunks_exact_mut(3).zip(q) {
                let d = f(*q);
                for k in 0..3 {
                    o[k] = if one {
                        Vec4::new(d[k].x, 0.0, 0.0, 0.0)
                    } else {
                        d[k]
                    };
                }
            }
        });
    };
    let w = tex.width() as usize;
    with_loader!(&tex.texels, w, |t| match p.filter {
        FILTER_NEAREST => run(&|q| derivs3::<FILTER_NEAREST>(&p, t, q)),
        FILTER_LINEAR => run(&|q| derivs3::<FILTER_LINEAR>(&p, t, q)),
        FILTER_CUBIC_BSPLINE => run(&|q| derivs3::<FILTER_CUBIC_BSPLINE>(&p, t, q)),
        FILTER_CATMULL_ROM => run(&|q| derivs3::<FILTER_CATMULL_ROM>(&p, t, q)),
        _ => run(&|q| derivs3::<FILTER_CUBIC_A75>(&p, t, q)),
    });
}

/// The cubic filters' loop: one query at a time (64 texel loads each).
fn chunk3_cubic<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, q: &[Vec3], out: &mut [Vec4]) {
    for (o, q) in out.iter_mut().zip(q) {
        *o = t.to_out(sample3_cubic::<FILTER>(p, t, *q));
    }
}

/// Asks for the cache lines of a prepared query's texels (a hint: never dereferenced).
#[inline(always)]
fn prefetch3<const FILTER: u32>(p: &Params3, t: &impl LoadTexel, r: &Prep) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        if r.done.is_some() {
            return;
        }
        let [x0, x1, y0, y1, z0, z1] = r.i.map(|v| v.max(0));
        let h = p.size[1];
        let rows: &[(i32, i32)] = if FILTER == FILTER_NEAREST {
            &[(y0, z0)]
        } else {
            &[(y0, z0), (y1, z0), (y0, z1), (y1, z1)]
        };
        for &(y, z) in rows {
            // SAFETY: prefetch is a hint; it never faults, whatever the address.
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(t.texel_addr(x0, z * h + y) as *const i8);
                if FILTER != FILTER_NEAREST {
                    _mm_prefetch::<_MM_HINT_T0>(t.texel_addr(x1, z * h + y) as *const i8);
                }
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, t, r);
}

/// Queries per batch of the software pipeline: batch k + 1 is prepared and its texels
/// prefetched before batch k's are loaded, so that the loads of random lookups in a large
/// volume overlap instead of waiting one after the other.
const BATCH: usize = 16;

/// Prepares (and prefetches) one batch: eight queries at a time through the AVX2 lanes when
/// `LANES` (same bits, the `avx2` module below), the rest one by one.
#[inline(always)]
fn fill3<const FILTER: u32, const LANES: bool>(
    p: &Params3,
    t: &impl LoadTexel,
    q: &[Vec3],
    ring: &mut [Prep; BATCH],
) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if LANES {
        while done + 8 <= q.len() {
            // SAFETY: LANES is true only inside `chunk3_avx2`, on a CPU with AVX2 and FMA.
            unsafe { avx2::prepare3_8::<FILTER>(p, &q[done..done + 8], &mut ring[done..done + 8]) };
            done += 8;
        }
    }
    for (r, qq) in ring[done..].iter_mut().zip(&q[done..]) {
        *r = prepare3::<FILTER>(p, *qq);
    }
    for r in &ring[..q.len()] {
        prefetch3::<FILTER>(p, t, r);
    }
}

#[inline(always)]
fn chunk3<const FILTER: u32, const LANES: bool>(
    p: &Params3,
    t: &impl LoadTexel,
    q: &[Vec3],
    out: &mut [Vec4],
) {
    let mut ring = [[Prep::default(); BATCH]; 2];
    let batches = q.len().div_ceil(BATCH);
    let part = |b: usize| &q[b * BATCH..((b + 1) * BATCH).min(q.len())];
    if batches > 0 {
        fill3::<FILTER, LANES>(p, t, part(0), &mut ring[0]);
    }
    for b in 0..batches {
        if b + 1 < batches {
            fill3::<FILTER, LANES>(p, t, part(b + 1), &mut ring[(b + 1) % 2]);
        }
        let n = BATCH.min(q.len() - b * BATCH);
        let cur = &ring[b % 2];
        for (o, r) in out[b * BATCH..b * BATCH + n].iter_mut().zip(cur) {
            *o = t.to_out(finish3::<FILTER>(p, t, r));
        }
    }
}

/// `chunk3` compiled for AVX2 and FMA, with the coordinate math eight queries at a time in
/// AVX2 lanes: `floor` and `mul_add` become single instructions instead of libm calls, and
/// every step is the same IEEE or integer operation as the scalar one, so the bits are the same
/// (tests/all/cpu_simd.rs).
///
/// # Safety
/// Call only where the CPU has AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chunk3_avx2<const FILTER: u32>(
    p: &Params3,
    t: &impl LoadTexel,
    q: &[Vec3],
    out: &mut [Vec4],
) {
    chunk3::<FILTER, true>(p, t, q, out)
}

fn chunk3_best<const FILTER: u32>(
    p: &Params3,
    t: &impl LoadTexel,
    q: &[Vec3],
    out: &mut [Vec4],
    simd: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if simd && has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked).
        unsafe { chunk3_avx2::<FILTER>(p, t, q, out) };
        return;
    }
    let _ = simd;
    chunk3::<FILTER, false>(p, t, q, out)
}

/// Samples a volume at every query (carving when the description says so: the queries are
/// model-space positions mapped by the box first, see [`crate::Bounds`]).
pub(crate) fn sample_3d(tex: &Texture3d, d: &Sample3d, qs: &[Vec3], out: &mut [Vec4], simd: bool) {
    let mut p = Params3::new(d);
    p.simd = simd;
    fn run<T: LoadTexel>(p: &Params3, t: &T, qs: &[Vec3], out: &mut [Vec4]) {
        zip_tasks(out, TASK, qs, TASK, &|o, q| match p.filter {
            FILTER_NEAREST => chunk3_best::<FILTER_NEAREST>(p, t, q, o, p.simd),
            FILTER_LINEAR => chunk3_best::<FILTER_LINEAR>(p, t, q, o, p.simd),
            FILTER_CUBIC_BSPLINE => chunk3_cubic::<FILTER_CUBIC_BSPLINE>(p, t, q, o),
            FILTER_CATMULL_ROM => chunk3_cubic::<FILTER_CATMULL_ROM>(p, t, q, o),
            _ => chunk3_cubic::<FILTER_CUBIC_A75>(p, t, q, o),
        });
    }
    let w = tex.width() as usize;
    with_loader!(&tex.texels, w, |t| run(&p, t, qs, out));
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Params3, Prep};
    use crate::cpu::common::*;
    use crate::cpu::lanes::*;
    use std::arch::x86_64::*;

    /// Eight 3D queries' coordinate math, as `prepare3` does it one by one (flush,
    /// non-finite test, carving map, matrix, period reduction, fixed point, texel position, weight,
    /// wrap), into their `Prep`s. `q` and `out` hold eight each.
    ///
    /// # Safety
    /// Call only from code compiled for AVX2 and FMA (`chunk3_avx2`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn prepare3_8<const FILTER: u32>(
        p: &Params3,
        q: &[glam::Vec3],
        out: &mut [Prep],
    ) {
        let mut c = load_points8(q);
        let mut bad = nonfinite3_8(&c);
        if p.carve {
            for (a, ca) in c.iter_mut().enumerate() {
                let t = _mm256_mul_ps(
                    _mm256_sub_ps(*ca, splat_f(p.carve_min[a])),
                    splat_f(p.carve_scale[a]),
                );
                let flat = if p.carve_scale[a] == 0.0 {
                    _mm256_castsi256_ps(splat_i(-1))
                } else {
                    _mm256_setzero_ps()
                };
                *ca = flush_subnormal8(_mm256_blendv_ps(t, splat_f(0.5), flat));
            }
            bad = _mm256_or_si256(bad, nonfinite3_8(&c));
        }
        if p.use_matrix {
            let m = &p.m;
            let row = |r: usize| {
                _mm256_fmadd_ps(
                    splat_f(m[0][r]),
                    c[0],
                    _mm256_fmadd_ps(
                        splat_f(m[1][r]),
                        c[1],
                        _mm256_fmadd_ps(splat_f(m[2][r]), c[2], splat_f(m[3][r])),
                    ),
                )
            };
            c = [
                flush_subnormal8(row(0)),
                flush_subnormal8(row(1)),
                flush_subnormal8(row(2)),
            ];
            bad = _mm256_or_si256(bad, nonfinite3_8(&c));
        }
        // Lanes with a non-finite coordinate compute on 0.0; their Prep says "border".
        let badf = _mm256_castsi256_ps(bad);
        let mask = _mm256_movemask_ps(badf);
        let mut idx = [[0i32; 8]; 6];
        let mut w = [[0.0f32; 8]; 3];
        let store = |dst: &mut [i32; 8], v: __m256i| {
            _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v)
        };
        for a in 0..3 {
            let (n, mode) = (p.size[a], p.wrap[a]);
            let f = reduce_period8(_mm256_andnot_ps(badf, c[a]), mode);
            if FILTER == FILTER_NEAREST {
                let i = wrap_index8(texel_pos8(f, n, 0).0, n, mode);
                store(&mut idx[2 * a], i);
                store(&mut idx[2 * a + 1], i);
            } else {
                let (pos, frac) = texel_pos8(f, n, FIX_HALF);
                store(&mut idx[2 * a], wrap_index8(pos, n, mode));
                store(
                    &mut idx[2 * a + 1],
                    wrap_index8(_mm256_add_epi32(pos, splat_i(1)), n, mode),
                );
                _mm256_storeu_ps(w[a].as_mut_ptr(), weight8(frac, p.weight_bits));
            }
        }
        for (k, o) in out.iter_mut().enumerate().take(8) {
            *o = if mask & (1 << k) != 0 {
                Prep {
                    done: Some(p.border),
                    ..Default::default()
                }
            } else {
                Prep {
                    done: None,
                    i: std::array::from_fn(|j| idx[j][k]),
                    w: if FILTER == FILTER_NEAREST {
                        [0.0; 3]
                    } else {
                        [w[0][k], w[1][k], w[2][k]]
                    },
                }
            };
        }
    }
}
