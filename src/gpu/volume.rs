//! The wgpu side of 1D and 3D lookups, carving and procedural textures: uploads and pipelines
//! (one per kernel, format and set of override constants, cached by key); their one-shot and
//! recorded dispatch is `bulk.rs`'s.

use super::bulk::vec4s_into;
use super::{kernels, Gpu, GpuTexture2d};
use crate::cpu::sample3d::Params3;
use crate::{Error, Format, Procedural, Sampler, Sampler3d, Texture1d, Texture3d};
use glam::{Vec3, Vec4};

/// A 1D texture uploaded to a [`Gpu`] (a `width x 1` 2D texture).
#[derive(Debug)]
pub struct GpuTexture1d(pub(crate) GpuTexture2d);

impl GpuTexture1d {
    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.0.width()
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.0.format()
    }
}

/// A 3D texture uploaded to a [`Gpu`].
#[derive(Debug)]
pub struct GpuTexture3d {
    #[allow(dead_code)]
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: [u32; 3],
    format: Format,
    context: u64,
}

impl GpuTexture3d {
    /// Width, height and depth in texels.
    pub fn size(&self) -> [u32; 3] {
        self.size
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.format
    }
}

impl Gpu {
    /// The pipeline of `key`, compiled from `source()` with `constants` on first use.
    fn keyed_pipeline(
        &self,
        key: String,
        source: impl FnOnce() -> String,
        constants: &[(&str, f64)],
    ) -> Result<wgpu::ComputePipeline, Error> {
        if let Some(p) = self.keyed_pipelines.lock().unwrap().get(&key) {
            return Ok(p.clone());
        }
        let module = self.compile_module(&key, source())?;
        let p = self.compile_pipeline(&key, &module, constants)?;
        self.keyed_pipelines.lock().unwrap().insert(key, p.clone());
        Ok(p)
    }

    /// Uploads a 1D texture (as a `width x 1` 2D texture: its width may reach
    /// [`Gpu::max_texture_size`]).
    pub fn upload_1d(&self, tex: &Texture1d) -> Result<GpuTexture1d, Error> {
        self.upload_2d(tex.as_2d()).map(GpuTexture1d)
    }

    /// Samples a 1D texture at every coordinate into `out` (see [`crate::volume`]).
    pub fn sample_1d_into(
        &self,
        tex: &GpuTexture1d,
        s: &Sampler,
        us: &[f32],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(us.len(), out.len())?;
        let (pipeline, u) = self.prepare_1d(tex, s)?;
        let ch = tex.0.format.channels();
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            Some(&tex.0.view),
            us,
            4 * ch,
            &mut vec4s_into(ch, out),
        )
    }

    /// The pipeline and uniforms of a 1D lookup, checked.
    fn prepare_1d(
        &self,
        tex: &GpuTexture1d,
        s: &Sampler,
    ) -> Result<(wgpu::ComputePipeline, kernels::Sample1dUniforms), Error> {
        crate::cpu::sample1d::check_1d(s)?;
        let t = &tex.0;
        if t.context != self.context {
            return Err(Error::WrongDevice);
        }
        let (f, w, b) = (s.filter as u32, s.wrap_u as u32, s.weight_bits);
        let key = format!("sample1d/{}/f{f}/w{w}/b{b}", t.format.name());
        let c = [
            ("FILTER", f as f64),
            ("WRAP_U", w as f64),
            ("WEIGHT_BITS", b as f64),
        ];
        let pipeline = self.keyed_pipeline(key, || kernels::sample1d_source(t.format), &c)?;
        let u = kernels::Sample1dUniforms {
            size: [t.width as i32, 1, 1, 0],
            border: s.border.to_array(),
        };
        Ok((pipeline, u))
    }

    /// Records a 1D lookup of `count` coordinates on caller-owned buffers: `coords` holds one
    /// `f32` per query from byte 0 (a transfer function's input computed by an earlier kernel,
    /// say), `results` receives `channels` f32 per query (4, or 1 for one-channel formats); both
    /// need `STORAGE` usage. Nothing is submitted.
    pub fn record_sample_1d(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture1d,
        s: &Sampler,
        coords: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let (pipeline, u) = self.prepare_1d(tex, s)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        let out_stride = 4 * tex.0.format.channels() as u64;
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            Some(&tex.0.view),
            (coords, 4),
            (results, out_stride),
            count,
            None,
        )
    }

    /// Uploads a 3D texture. Fails with [`Error::TooLarge`] when a side exceeds the device's
    /// `max_texture_dimension_3d` (2048 on most).
    pub fn upload_3d(&self, tex: &Texture3d) -> Result<GpuTexture3d, Error> {
        let (w, h, d) = (tex.width(), tex.height(), tex.depth());
        let max = self
            .limits
            .max_texture_dimension_3d
            .min(crate::MAX_TEXTURE_SIZE);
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
        let size = [w, h, d];
        let texture =
            self.create_texture(size, wgpu::TextureDimension::D3, format, tex.as_bytes())?;
        self.take_errors()?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(GpuTexture3d {
            texture,
            view,
            size: [w, h, d],
            format,
            context: self.context,
        })
    }

    /// The pipeline and uniforms of a 3D lookup (carving with `carve`), checked.
    fn prepare_3d(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        carve: Option<(Vec3, Vec3)>,
    ) -> Result<(wgpu::ComputePipeline, kernels::Sample3dUniforms), Error> {
        s.validate()?;
        if tex.context != self.context {
            return Err(Error::WrongDevice);
        }
        let p = Params3::new(tex.size, s, carve);
        let c = kernels::Sample3dUniforms::constants(&p);
        let key = format!("sample3d/{}/{c:?}", tex.format.name());
        let pipeline = self.keyed_pipeline(key, || kernels::sample3d_source(tex.format), &c)?;
        Ok((pipeline, kernels::Sample3dUniforms::new(&p)))
    }

    fn run_3d(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        carve: Option<(Vec3, Vec3)>,
        qs: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(qs.len(), out.len())?;
        let (pipeline, u) = self.prepare_3d(tex, s, carve)?;
        let ch = tex.format.channels();
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            Some(&tex.view),
            qs,
            4 * ch,
            &mut vec4s_into(ch, out),
        )
    }

    /// Records a 3D lookup (or, with `bounds`, carving) of `count` queries on caller-owned
    /// buffers: `queries` holds `vec4<f32>` per query (x, y, z, ignored w) from byte 0,
    /// `results` receives `channels` f32 per query (4, or 1 for r32float); both need `STORAGE`
    /// usage. Nothing is submitted: a kernel that computes the queries (hit points, say) can
    /// run before it in the same submission, without a trip through host memory.
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_3d(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: Option<crate::Bounds>,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        self.record_sample_3d_timed(encoder, tex, s, bounds, queries, results, count, None)
    }

    /// [`Gpu::record_sample_3d`] with GPU timestamps around the pass (for the benchmark).
    #[doc(hidden)]
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_3d_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: Option<crate::Bounds>,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        let carve = bounds.map(|b| b.carve_map()).transpose()?;
        let (pipeline, u) = self.prepare_3d(tex, s, carve)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        let out_stride = 4 * tex.format.channels() as u64;
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            Some(&tex.view),
            (queries, 16),
            (results, out_stride),
            count,
            timestamps,
        )
    }

    /// Samples a 3D texture at every query into `out` (see [`crate::volume`]).
    pub fn sample_3d_into(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        qs: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.run_3d(tex, s, None, qs, out)
    }

    /// Volumetric carving into `out`: model-space positions mapped into the block by `bounds`, then
    /// sampled (see [`crate::volume`]).
    pub fn carve_into(
        &self,
        tex: &GpuTexture3d,
        s: &Sampler3d,
        bounds: crate::Bounds,
        positions: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let map = bounds.carve_map()?;
        self.run_3d(tex, s, Some(map), positions, out)
    }

    /// The pipeline and uniforms of a procedural texture, checked.
    fn prepare_procedural(
        &self,
        proc: &Procedural,
    ) -> Result<(wgpu::ComputePipeline, kernels::ProceduralUniforms), Error> {
        proc.validate()?;
        let p = crate::cpu::procedural::Params::new(proc);
        let c = [("KIND", p.kind as f64), ("AXIS", p.axis as f64)];
        let key = format!("procedural/{}/{}", p.kind, p.axis);
        let pipeline = self.keyed_pipeline(key, kernels::procedural_source, &c)?;
        let u = kernels::ProceduralUniforms {
            dir: p.dir.extend(0.0).to_array(),
            bright: p.bright.to_array(),
            dark: p.dark.to_array(),
            freq: p.freq,
            seed: p.seed,
            pad0: 0,
            pad1: 0,
        };
        Ok((pipeline, u))
    }

    /// Evaluates a procedural texture at every point into `out` (see [`crate::procedural`]).
    pub fn procedural_into(
        &self,
        proc: &Procedural,
        points: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(points.len(), out.len())?;
        let (pipeline, u) = self.prepare_procedural(proc)?;
        self.bulk(
            &pipeline,
            Some(bytemuck::bytes_of(&u)),
            None,
            points,
            16,
            &mut vec4s_into(4, out),
        )
    }

    /// Records a procedural texture at `count` points on caller-owned buffers: `points` holds
    /// `vec4<f32>` per point (w ignored), `results` receives `vec4<f32>` per point; both need
    /// `STORAGE` usage. Nothing is submitted.
    pub fn record_procedural(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        proc: &Procedural,
        points: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        self.record_procedural_timed(encoder, proc, points, results, count, None)
    }

    /// [`Gpu::record_procedural`] with GPU timestamps around the pass (for the benchmark).
    #[doc(hidden)]
    pub fn record_procedural_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        proc: &Procedural,
        points: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<(), Error> {
        let (pipeline, u) = self.prepare_procedural(proc)?;
        let ub = self.uniform_buffer(bytemuck::bytes_of(&u));
        self.record_bulk(
            encoder,
            &pipeline,
            Some(&ub),
            None,
            (points, 16),
            (results, 16),
            count,
            timestamps,
        )
    }
}
