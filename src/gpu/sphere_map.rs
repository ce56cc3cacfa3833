//! The host code of `kernels/sphere_map.wgsl`: sphere-map uv on the GPU.

use super::dispatch::Pairs;
use super::Gpu;
use crate::backend::SphereUvCall;
use crate::kernels::sphere_map::RESULT_STRIDE;
use crate::Error;
use glam::Vec2;

impl Gpu {
    /// Sphere-map uv of every normal, parallel-view or view-dependent (see [`crate::cube`]).
    pub(super) fn sphere_uv_run(&self, c: SphereUvCall<'_>) -> Result<Vec<Vec2>, Error> {
        let (normals, views) = c.queries;
        let pipeline = self.pipeline(c.desc)?;
        let mut out = Vec::with_capacity(normals.len());
        let mut take = |_: usize, bytes: &[u8]| {
            let f: &[f32] = bytemuck::cast_slice(bytes);
            out.extend(f.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
        };
        let stride = RESULT_STRIDE as usize;
        match views {
            Some(v) => self.bulk(&pipeline, &[], &Pairs(normals, v), stride, &mut take)?,
            None => self.bulk(&pipeline, &[], normals, stride, &mut take)?,
        }
        Ok(out)
    }
}
