//! The CPU backend: every kernel's WGSL, mirrored operation for operation in f32, run in
//! parallel over all cores with rayon.

pub(crate) mod barycentric;
#[doc(hidden)]
pub mod common;
pub(crate) mod cube_face;
pub(crate) mod cube_sample;
#[doc(hidden)]
pub mod lanes;
#[doc(hidden)]
pub mod procedural;
pub(crate) mod sample1d;
pub(crate) mod sample2d;
#[doc(hidden)]
pub mod sample3d;
pub(crate) mod sphere_map;
pub(crate) mod texel;

use crate::{Error, Sampler, Texture2d};
use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

/// Queries per task of the fused two-step calls (`mirror_cube`, `sphere_lookup`): the
/// intermediate directions or uv of one task stay in a small local buffer.
const FUSED: usize = 2048;

/// The CPU backend.
///
/// ```
/// use glam::Vec2;
/// use texsample::{Backend, Cpu, Filter, Sampler, Texture2d, Wrap};
/// let tex = Texture2d::from_r32f(2, 1, &[0.0, 1.0])?;
/// let cpu = Cpu::new();
/// let out = cpu.sample_2d(&tex, &Sampler::new(Filter::Linear, Wrap::Clamp), &[Vec2::new(0.5, 0.5)])?;
/// assert_eq!(out[0].x, 0.5); // halfway between the two texel centers
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Debug)]
pub struct Cpu {
    pool: Option<rayon::ThreadPool>,
    simd: bool,
}

impl Default for Cpu {
    fn default() -> Self {
        Cpu::new()
    }
}

impl Cpu {
    /// Runs on all cores (rayon's global pool).
    pub fn new() -> Self {
        Cpu {
            pool: None,
            simd: true,
        }
    }

    /// Runs on `threads` threads (1 for a single-threaded baseline).
    pub fn with_threads(threads: usize) -> Result<Self, Error> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .map_err(|e| Error::Io(format!("cannot start {threads} CPU threads: {e}")))?;
        Ok(Cpu {
            pool: Some(pool),
            simd: true,
        })
    }

    /// The same backend with the AVX2 lanes switched off: one query at a time. Results are
    /// bit-identical either way; this exists to test exactly that.
    #[doc(hidden)]
    pub fn without_simd(mut self) -> Self {
        self.simd = false;
        self
    }

    /// Threads this backend uses.
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }

    /// Runs `f` on this backend's threads (for baselines measured under the same conditions).
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}

impl crate::Backend for Cpu {
    type Texture2d = Texture2d;
    type TextureCube = crate::TextureCube;
    type Texture1d = crate::Texture1d;
    type Texture3d = crate::Texture3d;

    fn upload_1d(&self, tex: &crate::Texture1d) -> Result<crate::Texture1d, Error> {
        Ok(tex.clone())
    }

    fn upload_3d(&self, tex: &crate::Texture3d) -> Result<crate::Texture3d, Error> {
        Ok(tex.clone())
    }

    fn sample_1d_into(
        &self,
        tex: &crate::Texture1d,
        sampler: &Sampler,
        us: &[f32],
        out: &mut [glam::Vec4],
    ) -> Result<(), Error> {
        self.install(|| sample1d::sample_1d(tex, sampler, us, out, self.simd))
    }

    fn sample_3d_into(
        &self,
        tex: &crate::Texture3d,
        sampler: &crate::Sampler3d,
        queries: &[glam::Vec3],
        out: &mut [glam::Vec4],
    ) -> Result<(), Error> {
        self.install(|| sample3d::sample_3d(tex, sampler, None, queries, out, self.simd))
    }

    fn carve_into(
        &self,
        tex: &crate::Texture3d,
        sampler: &crate::Sampler3d,
        bounds: crate::Bounds,
        positions: &[glam::Vec3],
        out: &mut [glam::Vec4],
    ) -> Result<(), Error> {
        let map = bounds.carve_map()?;
        self.install(|| sample3d::sample_3d(tex, sampler, Some(map), positions, out, self.simd))
    }

    fn procedural_into(
        &self,
        proc: &crate::Procedural,
        points: &[glam::Vec3],
        out: &mut [glam::Vec4],
    ) -> Result<(), Error> {
        proc.validate()?;
        crate::backend::check_out4(points.len(), out.len())?;
        self.install(|| procedural::procedural(proc, points, out, self.simd));
        Ok(())
    }

    fn upload_cube(&self, cube: &crate::TextureCube) -> Result<crate::TextureCube, Error> {
        Ok(cube.clone())
    }

    fn sample_cube_into(
        &self,
        cube: &crate::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: glam::Vec4,
        dirs: &[glam::Vec3],
        out: &mut [glam::Vec4],
    ) -> Result<(), Error> {
        crate::backend::check_out4(dirs.len(), out.len())?;
        let simd = self.simd;
        self.install(|| {
            cube_sample::cube_sample_into(cube, filter, seamless, none, dirs, out, simd)
        });
        Ok(())
    }

    /// Fused on the CPU: each task reflects its directions into a small local buffer and looks
    /// them up at once (no intermediate vector of directions).
    fn mirror_cube_into(
        &self,
        cube: &crate::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: Vec4,
        normals: &[Vec3],
        views: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::cube::check_views(normals, Some(views))?;
        crate::backend::check_out4(normals.len(), out.len())?;
        let simd = self.simd;
        self.install(|| {
            out.par_chunks_mut(FUSED)
                .zip(normals.par_chunks(FUSED).zip(views.par_chunks(FUSED)))
                .for_each(|(o, (n, v))| {
                    let mut r = [Vec3::ZERO; FUSED];
                    let r = &mut r[..n.len()];
                    sphere_map::reflect_into(n, v, r, simd);
                    cube_sample::cube_sample_into(cube, filter, seamless, none, r, o, simd);
                })
        });
        Ok(())
    }

    /// Fused on the CPU: each task computes its sphere-map uv into a small local buffer and
    /// looks them up at once (no intermediate vector of uv).
    fn sphere_lookup_into(
        &self,
        tex: &Texture2d,
        filter: crate::Filter,
        normals: &[Vec3],
        views: Option<&[Vec3]>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::cube::check_views(normals, views)?;
        crate::backend::check_out4(normals.len(), out.len())?;
        let s = Sampler::new(filter, crate::Wrap::Clamp);
        let simd = self.simd;
        let one = tex.format().channels() == 1;
        self.install(|| {
            out.par_chunks_mut(FUSED)
                .enumerate()
                .try_for_each(|(k, o)| {
                    let r = k * FUSED..k * FUSED + o.len();
                    let mut uv = [Vec2::ZERO; FUSED];
                    let uv = &mut uv[..o.len()];
                    sphere_map::uv_into(&normals[r.clone()], views.map(|v| &v[r]), uv, simd);
                    let uv = &*uv;
                    if one {
                        let mut red = [0.0f32; FUSED];
                        sample2d::sample_2d(tex, &s, uv, &mut red[..o.len()], simd)?;
                        for (o, r) in o.iter_mut().zip(red) {
                            *o = Vec4::new(r, 0.0, 0.0, 1.0);
                        }
                        Ok(())
                    } else {
                        sample2d::sample_2d(tex, &s, uv, bytemuck::cast_slice_mut(o), simd)
                    }
                })
        })
    }

    fn describe(&self) -> String {
        format!("cpu ({} threads)", self.threads())
    }

    fn upload_2d(&self, tex: &Texture2d) -> Result<Texture2d, Error> {
        Ok(tex.clone())
    }

    fn format_of(tex: &Texture2d) -> crate::Format {
        tex.format()
    }

    fn barycentric(
        &self,
        tris: &[crate::Triangle],
        viewport: crate::Viewport,
        queries: &[crate::BaryQuery],
        interp: crate::Interpolation,
    ) -> Result<Vec<crate::BaryResult>, Error> {
        crate::barycentric::check_viewport(viewport)?;
        Ok(self.install(|| barycentric::barycentric_all(tris, viewport, queries, interp)))
    }

    fn cube_coords(&self, dirs: &[glam::Vec3]) -> Result<Vec<crate::CubeCoord>, Error> {
        Ok(self.install(|| cube_face::cube_coords(dirs)))
    }

    fn sphere_uv(
        &self,
        normals: &[glam::Vec3],
        views: Option<&[glam::Vec3]>,
    ) -> Result<Vec<glam::Vec2>, Error> {
        crate::cube::check_views(normals, views)?;
        let simd = self.simd;
        Ok(self.install(|| sphere_map::sphere_uv(normals, views, simd)))
    }

    fn sample_2d_into(
        &self,
        tex: &Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.install(|| sample2d::sample_2d(tex, sampler, queries, out, self.simd))
    }
}
