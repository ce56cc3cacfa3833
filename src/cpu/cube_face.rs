//! The CPU twin of `kernels/cube_face.wgsl`: the cube face and face coordinates of every
//! direction (`cube_face` in `common.rs`, shared with the cube lookup).

use super::common::*;
use crate::cube::{CubeCoord, CubeFace};
use glam::Vec3;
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
