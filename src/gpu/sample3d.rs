//! The host code of `kernels/sample3d.wgsl`: 3D textures on the GPU, their lookups and
//! volumetric carving; and the [`crate::Volumes`] family on the GPU (with `sample1d.rs`).

use super::dispatch::{vec4s_into, Pass};
use super::{Gpu, GpuTexture3d};
use crate::backend::{check, Lookup1dCall, Lookup3dCall, TexInfo};
use crate::kernels::{result_stride, sample3d};
use crate::{Bounds, Error, Sampler3d, Texture1d, Texture3d};
use glam::Vec4;

impl Gpu {
    /// Uploads a 3D texture. Fails with [`Error::TooLarge`] when a side exceeds the device's
    /// `max_texture_dimension_3d` (2048 on most).
    pub(super) fn upload_texture_3d(&self, tex: &Texture3d) -> Result<GpuTexture3d, Error> {
        let (w, h, d) = (tex.width(), tex.height(), tex.depth());
        let max = self.max_texture_size_3d();
        if w > max || h > max || d > max {
            return Err(Error::TooLarge {
                width: w,
                height: h,
                depth: d,
                max,
                limit: "this GPU (max_texture_dimension_3d)",
            });
        }
        let format = tex.format();
        let bytes = tex.as_bytes();
        let slice = w as usize * h as usize * format.texel_bytes();
        let texture = self.create_texture([w, h, d], wgpu::TextureDimension::D3, format, |z| {
            &bytes[z as usize * slice..(z as usize + 1) * slice]
        })?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(GpuTexture3d::new(self, texture, view, [w, h, d], 1, format))
    }

    /// Records a 3D lookup (or, with `bounds`, carving) of `count` queries on caller-owned
    /// buffers: `queries` holds `vec4<f32>` per query (x, y, z, ignored w) from byte 0,
    /// `results` receives `channels` f32 per query (4, or 1 for r32float); both need `STORAGE`
    /// usage. Nothing is submitted: a kernel that computes the queries (hit points, say) can
    /// run before it in the same submission, without a trip through host memory. `pass` is the
    /// caller's encoder, or a [`Pass`] that also writes GPU timestamps.
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_3d<'a>(
        &self,
        pass: impl Into<Pass<'a>>,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: Option<Bounds>,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let d = check::sample_3d_desc(self.info_of(tex)?, s, bounds)?;
        let out = (results, result_stride(tex.format()));
        let input = (queries, sample3d::QUERY_STRIDE);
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
}

impl crate::Volumes for Gpu {
    type Texture1d = super::GpuTexture1d;
    type Texture3d = GpuTexture3d;

    fn upload_1d(&self, tex: &Texture1d) -> Result<super::GpuTexture1d, Error> {
        self.upload_texture_1d(tex)
    }

    fn upload_3d(&self, tex: &Texture3d) -> Result<GpuTexture3d, Error> {
        self.upload_texture_3d(tex)
    }

    fn info_1d(&self, tex: &super::GpuTexture1d) -> Result<TexInfo, Error> {
        self.info_of(tex)
    }

    fn info_3d(&self, tex: &GpuTexture3d) -> Result<TexInfo, Error> {
        self.info_of(tex)
    }

    fn sample_1d_core(
        &self,
        c: Lookup1dCall<'_, super::GpuTexture1d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.sample_1d_run(c, out)
    }

    fn sample_3d_core(
        &self,
        c: Lookup3dCall<'_, GpuTexture3d>,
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

    /// As the lookup, with three results a query (`DERIVS`); one-channel results as
    /// `(d, 0, 0, 0)`.
    fn derivatives_3d_core(
        &self,
        c: Lookup3dCall<'_, GpuTexture3d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let ch = c.tex.format().channels();
        self.bulk_described(
            c.desc.key,
            bytemuck::bytes_of(&c.desc.uniforms),
            Some(&c.tex.view),
            c.queries,
            3 * 4 * ch,
            &mut |first, bytes| {
                let f: &[f32] = bytemuck::cast_slice(bytes);
                for (k, v) in f.chunks_exact(ch).enumerate() {
                    out[3 * first + k] = if ch == 4 {
                        Vec4::from_slice(v)
                    } else {
                        Vec4::new(v[0], 0.0, 0.0, 0.0)
                    };
                }
            },
        )
    }
}
