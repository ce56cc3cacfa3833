//! The CPU twin of `kernels/sphere_map.wgsl`, and the mirror reflection of `mirror_cube`.

use super::common::{sphere_uv_parallel, sphere_uv_view};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// The uv of `normals` (and `views`, same length) into `out`: eight at a time through the AVX2
/// lanes when `simd` and the CPU has them (the same bits, `simd.rs`), the rest one by one.
pub(crate) fn uv_into(normals: &[Vec3], views: Option<&[Vec3]>, out: &mut [Vec2], simd: bool) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if simd && super::sample2d::has_avx2() {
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
        super::simd::sphere_uv8(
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
    if simd && super::sample2d::has_avx2() {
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
        super::simd::reflect8(&normals[r.clone()], &views[r.clone()], &mut out[r]);
        *done += 8;
    }
}
