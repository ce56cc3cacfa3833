//! The host code of `kernels/procedural.wgsl`: procedural textures on the GPU.

use super::dispatch::{vec4s_into, Pass};
use super::Gpu;
use crate::backend::{check, ProceduralCall};
use crate::kernels::procedural::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{Error, Procedural};
use glam::Vec4;

impl Gpu {
    /// Records a procedural texture at `count` points on caller-owned buffers: `points` holds
    /// `vec4<f32>` per point (w ignored), `results` receives `vec4<f32>` per point; both need
    /// `STORAGE` usage. Nothing is submitted. `pass` is the caller's encoder, or a [`Pass`] that
    /// also writes GPU timestamps.
    pub fn record_procedural<'a>(
        &self,
        pass: impl Into<Pass<'a>>,
        proc: &Procedural,
        points: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let d = check::procedural_desc(proc)?;
        let io = ((points, QUERY_STRIDE), (results, RESULT_STRIDE));
        self.record_described(
            pass.into(),
            d.key,
            bytemuck::bytes_of(&d.uniforms),
            None,
            io.0,
            io.1,
            count,
        )
    }
}

impl crate::Procedurals for Gpu {
    fn procedural_core(&self, c: ProceduralCall<'_>, out: &mut [Vec4]) -> Result<(), Error> {
        self.bulk_described(
            c.desc.key,
            bytemuck::bytes_of(&c.desc.uniforms),
            None,
            c.queries,
            16,
            &mut vec4s_into(4, out),
        )
    }
}
