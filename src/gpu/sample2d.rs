//! The host code of `kernels/sample2d.wgsl`: 2D textures on the GPU and their lookups.

use super::dispatch::{f32s_into, Pass};
use super::{Gpu, GpuTexture2d};
use crate::backend::{check, Lookup2dCall, TexInfo};
use crate::kernels::{result_stride, sample2d};
use crate::{Error, Format, Sampler, Texture2d};

impl Gpu {
    /// Uploads a texture. Fails with [`Error::TooLarge`] when a side exceeds
    /// [`Gpu::max_texture_size`], and with [`Error::Gpu`] when the device is out of memory.
    pub(super) fn upload_texture_2d(&self, tex: &Texture2d) -> Result<GpuTexture2d, Error> {
        let (width, height) = (tex.width(), tex.height());
        self.check_size_2d(width, height)?;
        let format = tex.format();
        let bytes = tex.as_bytes();
        let texture = self.create_texture(
            [width, height, 1],
            wgpu::TextureDimension::D2,
            format,
            |_| bytes,
        )?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(GpuTexture2d::new(
            self,
            texture,
            view,
            [width, height, 1],
            1,
            format,
        ))
    }

    /// [`Error::TooLarge`] when a side exceeds [`Gpu::max_texture_size`].
    pub(super) fn check_size_2d(&self, width: u32, height: u32) -> Result<(), Error> {
        let max = self.max_texture_size();
        if width > max || height > max {
            return Err(Error::TooLarge {
                width,
                height,
                depth: 1,
                max,
                limit: "this GPU (max_texture_dimension_2d)",
            });
        }
        Ok(())
    }

    /// Records the lookup of `count` queries, read from `queries` (packed `vec2<f32>` from byte 0)
    /// into `results` (`count * channels` f32 from byte 0), on buffers the caller owns: both
    /// need `STORAGE` usage. Nothing is submitted; later kernels can read `results` in the same
    /// submission. Chunked to the device's binding and dispatch limits. `pass` is the caller's
    /// encoder, or a [`Pass`] that also writes GPU timestamps.
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use texsample::prelude::*;
    /// use texsample::{Gpu, Sampler, Texture2d};
    /// let Ok(gpu) = Gpu::new() else { return Ok(()) };
    /// let tex = gpu.upload_2d(&Texture2d::from_r32f(2, 2, &[0.0, 1.0, 2.0, 3.0])?)?;
    /// let dev = gpu.device();
    /// let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    /// let q = dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 8 * 1024, usage, mapped_at_creation: false });
    /// let r = dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 4 * 1024, usage, mapped_at_creation: false });
    /// let mut enc = dev.create_command_encoder(&Default::default());
    /// gpu.record_sample_2d(&mut enc, &tex, &Sampler::default(), &q, &r, 1024)?;
    /// gpu.queue().submit([enc.finish()]);
    /// # Ok(()) }
    /// ```
    pub fn record_sample_2d<'a>(
        &self,
        pass: impl Into<Pass<'a>>,
        tex: &GpuTexture2d,
        sampler: &Sampler,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let d = check::sample_2d_desc(self.info_of(tex)?, sampler)?;
        let stride = result_stride(tex.format());
        let input = (queries, sample2d::QUERY_STRIDE);
        self.record_described(
            pass.into(),
            d.key,
            bytemuck::bytes_of(&d.uniforms),
            Some(&tex.view),
            input,
            (results, stride),
            count,
        )
    }
}

impl crate::Lookup2d for Gpu {
    type Texture2d = GpuTexture2d;

    fn upload_2d(&self, tex: &Texture2d) -> Result<GpuTexture2d, Error> {
        self.upload_texture_2d(tex)
    }

    fn format_of(tex: &GpuTexture2d) -> Format {
        tex.format()
    }

    fn info_2d(&self, tex: &GpuTexture2d) -> Result<TexInfo, Error> {
        self.info_of(tex)
    }

    /// Uploads, computes and downloads chunk by chunk on two sets of reused buffers, so that one
    /// chunk's download overlaps the next chunk's upload and compute.
    fn sample_2d_core(
        &self,
        c: Lookup2dCall<'_, GpuTexture2d>,
        out: &mut [f32],
    ) -> Result<(), Error> {
        let ch = c.tex.format().channels();
        self.bulk_described(
            c.desc.key,
            bytemuck::bytes_of(&c.desc.uniforms),
            Some(&c.tex.view),
            c.queries,
            4 * ch,
            &mut f32s_into(ch, out),
        )
    }

    /// As the lookup, with two results a query (`DERIVS`).
    fn derivatives_2d_core(
        &self,
        c: Lookup2dCall<'_, GpuTexture2d>,
        out: &mut [f32],
    ) -> Result<(), Error> {
        let ch = c.tex.format().channels();
        self.bulk_described(
            c.desc.key,
            bytemuck::bytes_of(&c.desc.uniforms),
            Some(&c.tex.view),
            c.queries,
            8 * ch,
            &mut f32s_into(2 * ch, out),
        )
    }
}
