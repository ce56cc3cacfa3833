//! The CPU twin of `kernels/sphere_map.wgsl`, and the mirror reflection of `mirror_cube`, their
//! AVX2 lanes included.

use super::common::{sphere_uv_parallel, sphere_uv_view};
use super::lanes::has_avx2;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// The uv of `normals` (and `views`, same length) into `out`: eight at a time through the AVX2
/// lanes when `simd` and the CPU has them (the same bits, the `avx2` module below), the rest one by one.
pub(crate) fn uv_into(normals: &[Vec3], views: Option<&[Vec3]>, out: &mut [Vec2], simd: bool) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if simd && has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked).
        unsafe { uv_lanes(normals, views, out, &mut done) };
    }
    let _ = simd;
    match views {
        None => {
            for (o, n) in out[done..].iter_mut().zip(&normals[done..]) {
                *o = sphere_uv_parallel(*n);
            }
        }
        Some(v) => {
            for ((o, n), v) in out[done..].iter_mut().zip(&normals[done..]).zip(&v[done..]) {
                *o = sphere_uv_view(*n, *v);
            }
        }
    }
}

/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn uv_lanes(normals: &[Vec3], views: Option<&[Vec3]>, out: &mut [Vec2], done: &mut usize) {
    while *done + 8 <= normals.len() {
        let r = *done..*done + 8;
        avx2::sphere_uv8(
            &normals[r.clone()],
            views.map(|v| &v[r.clone()]),
            &mut out[r],
        );
        *done += 8;
    }
}

pub(crate) fn sphere_uv(normals: &[Vec3], views: Option<&[Vec3]>, simd: bool) -> Vec<Vec2> {
    const TASK: usize = 4096;
    let mut out = vec![Vec2::ZERO; normals.len()];
    out.par_chunks_mut(TASK).enumerate().for_each(|(k, o)| {
        let r = k * TASK..k * TASK + o.len();
        uv_into(&normals[r.clone()], views.map(|v| &v[r]), o, simd);
    });
    out
}

/// `reflect_dir` of each (normal, view) pair into `out`: eight at a time through the AVX2 lanes
/// when `simd` and the CPU has them (the same bits), the rest one by one.
pub(crate) fn reflect_into(normals: &[Vec3], views: &[Vec3], out: &mut [Vec3], simd: bool) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if simd && has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked).
        unsafe { reflect_lanes(normals, views, out, &mut done) };
    }
    let _ = simd;
    for ((o, n), v) in out[done..]
        .iter_mut()
        .zip(&normals[done..])
        .zip(&views[done..])
    {
        *o = super::common::reflect_dir(*n, *v);
    }
}

/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn reflect_lanes(normals: &[Vec3], views: &[Vec3], out: &mut [Vec3], done: &mut usize) {
    while *done + 8 <= normals.len() {
        let r = *done..*done + 8;
        avx2::reflect8(&normals[r.clone()], &views[r.clone()], &mut out[r]);
        *done += 8;
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use crate::cpu::lanes::*;
    use glam::Vec2;
    use std::arch::x86_64::*;

    /// Eight reflections `reflect_dir(n, v)` (`common.rs`): `v - (2 (n . v)) n` for the normalized
    /// normal (zero or non-finite normal: `v` unchanged), `v` as given (not flushed), the same bits.
    /// `n`, `v` and `out` hold eight each.
    ///
    /// # Safety
    /// Call only from code compiled for AVX2 and FMA.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn reflect8(n: &[glam::Vec3], v: &[glam::Vec3], out: &mut [glam::Vec3]) {
        let nn = normalize_safe8(load_points8(n));
        let mut raw = [[0.0f32; 8]; 3];
        for (k, q) in v.iter().enumerate().take(8) {
            raw[0][k] = q.x;
            raw[1][k] = q.y;
            raw[2][k] = q.z;
        }
        let vv = [
            _mm256_loadu_ps(raw[0].as_ptr()),
            _mm256_loadu_ps(raw[1].as_ptr()),
            _mm256_loadu_ps(raw[2].as_ptr()),
        ];
        let k = _mm256_mul_ps(splat_f(2.0), dot8(nn, vv));
        for (a, r) in raw.iter_mut().enumerate() {
            _mm256_storeu_ps(
                r.as_mut_ptr(),
                _mm256_sub_ps(vv[a], _mm256_mul_ps(k, nn[a])),
            );
        }
        for (k, o) in out.iter_mut().enumerate().take(8) {
            *o = glam::Vec3::new(raw[0][k], raw[1][k], raw[2][k]);
        }
    }

    /// Eight normals' sphere-map uv, as `sphere_uv_parallel` (no views) or `sphere_uv_view` in
    /// `common.rs` compute them one by one: the same bits (tests/all/cpu_simd.rs). `n`, `v` and `out`
    /// hold eight each.
    ///
    /// # Safety
    /// Call only from code compiled for AVX2 and FMA .
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn sphere_uv8(n: &[glam::Vec3], v: Option<&[glam::Vec3]>, out: &mut [Vec2]) {
        let nn = normalize_safe8(load_points8(n));
        let half = splat_f(0.5);
        let one = splat_f(1.0);
        let (u, w) = match v {
            None => (
                _mm256_mul_ps(_mm256_add_ps(one, nn[0]), half),
                _mm256_mul_ps(_mm256_add_ps(one, nn[1]), half),
            ),
            Some(v) => {
                let vv = normalize_safe8(load_points8(v));
                // r = v - (2 (n . v)) n
                let k = _mm256_mul_ps(splat_f(2.0), dot8(nn, vv));
                let r = [
                    _mm256_sub_ps(vv[0], _mm256_mul_ps(k, nn[0])),
                    _mm256_sub_ps(vv[1], _mm256_mul_ps(k, nn[1])),
                    _mm256_sub_ps(vv[2], _mm256_mul_ps(k, nn[2])),
                ];
                let z1 = _mm256_add_ps(r[2], one);
                let sum = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(r[0], r[0]), _mm256_mul_ps(r[1], r[1])),
                    _mm256_mul_ps(z1, z1),
                );
                let m = _mm256_mul_ps(splat_f(2.0), _mm256_sqrt_ps(sum));
                let zero = _mm256_setzero_ps();
                let singular = _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_LE_OQ>(m, zero),
                    _mm256_or_ps(
                        _mm256_cmp_ps::<_CMP_EQ_OQ>(dot8(nn, nn), zero),
                        _mm256_cmp_ps::<_CMP_EQ_OQ>(dot8(vv, vv), zero),
                    ),
                );
                let m = _mm256_blendv_ps(m, one, singular);
                (
                    _mm256_blendv_ps(_mm256_add_ps(_mm256_div_ps(r[0], m), half), half, singular),
                    _mm256_blendv_ps(_mm256_add_ps(_mm256_div_ps(r[1], m), half), half, singular),
                )
            }
        };
        // `unit_square`.
        let unit = |x: __m256| _mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), one);
        let (u, w) = (unit(u), unit(w));
        let (mut us, mut ws) = ([0.0f32; 8], [0.0f32; 8]);
        _mm256_storeu_ps(us.as_mut_ptr(), u);
        _mm256_storeu_ps(ws.as_mut_ptr(), w);
        for (k, o) in out.iter_mut().enumerate().take(8) {
            *o = Vec2::new(us[k], ws[k]);
        }
    }
}
