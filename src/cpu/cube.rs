//! The CPU twins of `kernels/cube_face.wgsl` and `kernels/cube_sample.wgsl`.

use super::common::*;
use crate::cube::{CubeCoord, CubeFace, TextureCube};
use crate::Filter;
use glam::{Vec3, Vec4};
use rayon::prelude::*;

pub(crate) fn cube_coords(dirs: &[Vec3]) -> Vec<CubeCoord> {
    dirs.par_iter()
        .with_min_len(4096)
        .map(|d| {
            let c = cube_face(*d);
            CubeCoord {
                face: CubeFace::from_layer(c.face),
                s: c.s,
                t: c.t,
            }
        })
        .collect()
}

/// One lookup, as `cube_sample` in the WGSL.
fn cube_sample(cube: &TextureCube, filter: Filter, none: Vec4, d: Vec3) -> Vec4 {
    let c = cube_face(d);
    if c.face == CUBE_NONE {
        return none;
    }
    let n = cube.size() as i32;
    let tex = &cube.faces_raw()[c.face as usize];
    let load = |x: i32, y: i32| tex.texel(x as u32, y as u32).unwrap_or(none);
    if filter == Filter::Nearest {
        return load(
            axis_nearest(c.s, n, WRAP_CLAMP),
            axis_nearest(c.t, n, WRAP_CLAMP),
        );
    }
    let ax = axis_linear(c.s, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
    let ay = axis_linear(c.t, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
    bilerp(
        load(ax.i0, ay.i0),
        load(ax.i1, ay.i0),
        load(ax.i0, ay.i1),
        load(ax.i1, ay.i1),
        ax.w,
        ay.w,
    )
}

pub(crate) fn cube_sample_all(
    cube: &TextureCube,
    filter: Filter,
    none: Vec4,
    dirs: &[Vec3],
) -> Vec<Vec4> {
    dirs.par_iter()
        .with_min_len(4096)
        .map(|d| cube_sample(cube, filter, none, *d))
        .collect()
}
