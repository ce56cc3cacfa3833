//! The host code of `kernels/sample1d.wgsl`: 1D textures on the GPU (a `width x 1` 2D texture)
//! and their lookups.

use super::dispatch::{vec4s_into, Pass};
use super::{Gpu, GpuTexture1d, GpuTexture2d};
use crate::backend::{check, Lookup1dCall};
use crate::kernels::{result_stride, sample1d};
use crate::{Error, Sampler, Texture1d};
use glam::Vec4;

impl Gpu {
    /// Uploads a 1D texture (as a `width x 1` 2D texture: its width may reach
    /// [`Gpu::max_texture_size`]).
    pub(super) fn upload_texture_1d(&self, tex: &Texture1d) -> Result<GpuTexture1d, Error> {
        self.upload_texture_2d(tex.as_2d())
            .map(GpuTexture2d::into_kind)
    }

    /// Records a 1D lookup of `count` coordinates on caller-owned buffers: `coords` holds one
    /// `f32` per query from byte 0 (a transfer function's input computed by an earlier kernel,
    /// say), `results` receives `channels` f32 per query (4, or 1 for one-channel formats); both
    /// need `STORAGE` usage. Nothing is submitted.
    pub fn record_sample_1d<'a>(
        &self,
        pass: impl Into<Pass<'a>>,
        tex: &GpuTexture1d,
        s: &Sampler,
        coords: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let d = check::sample_1d_desc(self.info_of(tex)?, s)?;
        let out = (results, result_stride(tex.format()));
        let input = (coords, sample1d::QUERY_STRIDE);
        self.record_described(
            pass.into(),
            d.key,
            bytemuck::bytes_of(&d.uniforms),
            Some(&tex.view),
            input,
            out,
            count,
        )
    }

    /// The checked one-shot 1D lookup (the [`crate::Volumes`] core, in `sample3d.rs`, calls it).
    pub(super) fn sample_1d_run(
        &self,
        c: Lookup1dCall<'_, GpuTexture1d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let ch = c.tex.format().channels();
        self.bulk_described(
            c.desc.key,
            bytemuck::bytes_of(&c.desc.uniforms),
            Some(&c.tex.view),
            c.queries,
            4 * ch,
            &mut vec4s_into(ch, out),
        )
    }
}
