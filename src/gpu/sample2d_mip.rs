//! The host code of `kernels/sample2d_mip.wgsl`: mip chains on the GPU (one texture holding
//! every level) and their lookups by level of detail.

use super::dispatch::{f32s_into, BulkSource};
use super::{Gpu, GpuMipTexture2d};
use crate::backend::{MipLookup2dCall, TexInfo};
use crate::lod::{ConeQuery, GradQuery, LevelQuery};
use crate::{Error, MipChain2d, MipQueries};

/// The three query forms, packed as the kernel's `array<f32>` reads them.
macro_rules! pod_source {
    ($($t:ty => $stride:expr),*) => {$(
        impl BulkSource for [$t] {
            const STRIDE: usize = $stride;
            fn count(&self) -> usize {
                self.len()
            }
            fn write(&self, first: usize, dst: &mut [u8]) {
                let n = dst.len() / $stride;
                dst.copy_from_slice(bytemuck::cast_slice(&self[first..first + n]));
            }
        }
    )*};
}
pod_source!(LevelQuery => 12, GradQuery => 24, ConeQuery => 16);

impl Gpu {
    /// Records the mip-mapped lookup of `count` queries of form `form`, read from `queries`
    /// (packed from byte 0 as [`LevelQuery`], [`GradQuery`] or [`ConeQuery`]: 12, 24 or 16
    /// bytes) into `results` (`count * channels` f32 from byte 0), on buffers the caller owns
    /// (`STORAGE` usage). Nothing is submitted, as [`Gpu::record_sample_2d`].
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use texsample::prelude::*;
    /// use texsample::{Gpu, LodFrom, MipSampler, Sampler, Texture2d};
    /// let Ok(gpu) = Gpu::new() else { return Ok(()) };
    /// let base = Texture2d::from_r32f(4, 4, &[0.5; 16])?;
    /// let tex = gpu.upload_mip_2d(&gpu.mip_chain_2d(&base)?)?;
    /// let dev = gpu.device();
    /// let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
    /// let q = dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 24 * 256, usage, mapped_at_creation: false });
    /// let r = dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 4 * 256, usage, mapped_at_creation: false });
    /// let mut enc = dev.create_command_encoder(&Default::default());
    /// let s = MipSampler::new(Sampler::default()).with_max_aniso(4);
    /// gpu.record_sample_2d_mip(&mut enc, &tex, &s, LodFrom::Grad, &q, &r, 256)?;
    /// gpu.queue().submit([enc.finish()]);
    /// # Ok(()) }
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_2d_mip<'a>(
        &self,
        pass: impl Into<super::Pass<'a>>,
        tex: &GpuMipTexture2d,
        sampler: &crate::MipSampler,
        form: crate::LodFrom,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        use crate::LookupMip2d;
        let (info, levels) = self.info_mip_2d(tex)?;
        let d = crate::backend::check::sample_2d_mip_desc(info, levels, sampler, form)?;
        let stride = crate::kernels::result_stride(tex.format());
        self.record_described(
            pass.into(),
            d.key,
            bytemuck::bytes_of(&d.uniforms),
            Some(&tex.view),
            (queries, 4 * form.floats() as u64),
            (results, stride),
            count,
        )
    }
}

impl crate::LookupMip2d for Gpu {
    type MipTexture2d = GpuMipTexture2d;

    /// Uploads every level into one texture. Fails with [`Error::TooLarge`] when a side exceeds
    /// [`Gpu::max_texture_size`].
    fn upload_mip_2d(&self, chain: &MipChain2d) -> Result<GpuMipTexture2d, Error> {
        let levels = chain.levels();
        let base = &levels[0];
        let (width, height) = (base.width(), base.height());
        self.check_size_2d(width, height)?;
        let format = base.format();
        let texture = self.create_texture_levels(
            [width, height, 1],
            wgpu::TextureDimension::D2,
            format,
            levels.len() as u32,
            |k, _| levels[k as usize].as_bytes(),
        )?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let count = levels.len() as u32;
        Ok(GpuMipTexture2d::new(
            self,
            texture,
            view,
            [width, height, 1],
            count,
            format,
        ))
    }

    fn info_mip_2d(&self, tex: &GpuMipTexture2d) -> Result<(TexInfo, u32), Error> {
        Ok((self.info_of(tex)?, tex.levels()))
    }

    fn sample_2d_mip_core(
        &self,
        c: MipLookup2dCall<'_, GpuMipTexture2d>,
        out: &mut [f32],
    ) -> Result<(), Error> {
        let ch = c.tex.format().channels();
        let (key, u) = (c.desc.key, bytemuck::bytes_of(&c.desc.uniforms));
        let view = Some(&c.tex.view);
        let take = &mut f32s_into(ch, out);
        match c.queries {
            MipQueries::Level(q) => self.bulk_described(key, u, view, q, 4 * ch, take),
            MipQueries::Grad(q) => self.bulk_described(key, u, view, q, 4 * ch, take),
            MipQueries::Cone(q) => self.bulk_described(key, u, view, q, 4 * ch, take),
        }
    }
}
