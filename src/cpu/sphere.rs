//! The CPU twin of `kernels/sphere_map.wgsl`.

use super::common::{sphere_uv_parallel, sphere_uv_view};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

pub(crate) fn sphere_uv(normals: &[Vec3], views: Option<&[Vec3]>) -> Vec<Vec2> {
    match views {
        None => normals
            .par_iter()
            .with_min_len(4096)
            .map(|n| sphere_uv_parallel(*n))
            .collect(),
        Some(v) => normals
            .par_iter()
            .zip(v.par_iter())
            .with_min_len(4096)
            .map(|(n, v)| sphere_uv_view(*n, *v))
            .collect(),
    }
}
