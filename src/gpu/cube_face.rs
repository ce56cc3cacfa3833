//! The host code of `kernels/cube_face.wgsl`: face selection on the GPU.

use super::Gpu;
use crate::kernels::{cube_face::FaceCoord, KernelKey};
use crate::{CubeCoord, CubeFace, Error};
use glam::Vec3;

impl Gpu {
    /// The cube face and face coordinates of every direction.
    pub(super) fn cube_coords_run(&self, dirs: &[Vec3]) -> Result<Vec<CubeCoord>, Error> {
        let pipeline = self.pipeline(KernelKey::CubeFace(crate::kernels::cube_face::Key))?;
        let mut out = Vec::with_capacity(dirs.len());
        let stride = std::mem::size_of::<FaceCoord>();
        self.bulk(&pipeline, &[], dirs, stride, &mut |_, bytes| {
            let raw: &[FaceCoord] = bytemuck::cast_slice(bytes);
            out.extend(raw.iter().map(|c| CubeCoord {
                face: CubeFace::from_layer(c.face),
                s: c.s,
                t: c.t,
            }));
        })?;
        Ok(out)
    }
}
