//! One trait, two implementations: [`Cpu`](crate::Cpu) and [`Gpu`](crate::Gpu).

use crate::{Error, Format, Sampler, Texture2d};
use glam::{Vec2, Vec4};

/// The most texels [`Backend::bake`] evaluates in one call (2^30).
pub const MAX_BAKE_TEXELS: u64 = 1 << 30;

/// Checks that an output slice of `Vec4` holds one per query.
pub(crate) fn check_out4(queries: usize, got: usize) -> Result<(), Error> {
    if got != queries {
        return Err(Error::OutputLength {
            expected: queries,
            got,
        });
    }
    Ok(())
}

/// Checks that an output slice holds `queries * channels` floats.
pub(crate) fn check_output(format: Format, queries: usize, got: usize) -> Result<(), Error> {
    let expected = queries * format.channels();
    if got != expected {
        return Err(Error::OutputLength { expected, got });
    }
    Ok(())
}

/// What every backend does. Tests and the command line are written once against this trait.
pub trait Backend {
    /// A texture as this backend holds it (host memory, or a GPU texture).
    type Texture2d;

    /// A cube texture as this backend holds it.
    type TextureCube;

    /// A 1D texture as this backend holds it.
    type Texture1d;

    /// A 3D texture as this backend holds it.
    type Texture3d;

    /// Makes a 1D texture ready for lookups.
    fn upload_1d(&self, tex: &crate::Texture1d) -> Result<Self::Texture1d, Error>;

    /// Makes a 3D texture ready for lookups.
    fn upload_3d(&self, tex: &crate::Texture3d) -> Result<Self::Texture3d, Error>;

    /// Samples a 1D texture at every coordinate u into `out` (one `Vec4` per query) with the
    /// sampler's filter, `wrap_u`, border and weight bits (a texture matrix is an error).
    /// Single-channel results come back as `(r, 0, 0, 1)`. See [`crate::volume`].
    fn sample_1d_into(
        &self,
        tex: &Self::Texture1d,
        sampler: &Sampler,
        us: &[f32],
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// Samples a 3D texture at every (u, v, w) into `out`: nearest or trilinear, a wrap mode
    /// per axis, an optional affine matrix. Single-channel results come back as `(r, 0, 0, 1)`.
    fn sample_3d_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &crate::Sampler3d,
        queries: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// Volumetric carving into `out`: every model-space position is mapped into [0, 1]^3 by
    /// the model's bounding box and the volume is sampled there (see [`crate::volume`] for the
    /// mapping and the rule for a flat box).
    fn carve_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &crate::Sampler3d,
        bounds: crate::Bounds,
        positions: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// Evaluates a procedural texture at every point into `out` (see [`crate::procedural`]).
    fn procedural_into(
        &self,
        proc: &crate::Procedural,
        points: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// [`Backend::sample_1d_into`] into a new vector.
    fn sample_1d(
        &self,
        tex: &Self::Texture1d,
        sampler: &Sampler,
        us: &[f32],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; us.len()];
        self.sample_1d_into(tex, sampler, us, &mut out)?;
        Ok(out)
    }

    /// [`Backend::sample_3d_into`] into a new vector.
    fn sample_3d(
        &self,
        tex: &Self::Texture3d,
        sampler: &crate::Sampler3d,
        queries: &[glam::Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; queries.len()];
        self.sample_3d_into(tex, sampler, queries, &mut out)?;
        Ok(out)
    }

    /// [`Backend::carve_into`] into a new vector.
    fn carve(
        &self,
        tex: &Self::Texture3d,
        sampler: &crate::Sampler3d,
        bounds: crate::Bounds,
        positions: &[glam::Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; positions.len()];
        self.carve_into(tex, sampler, bounds, positions, &mut out)?;
        Ok(out)
    }

    /// [`Backend::procedural_into`] into a new vector.
    fn procedural(
        &self,
        proc: &crate::Procedural,
        points: &[glam::Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; points.len()];
        self.procedural_into(proc, points, &mut out)?;
        Ok(out)
    }

    /// Bakes a procedural texture into a volume of `size` texels spanning `bounds`: texel
    /// (i, j, k) holds the texture at its center, `min + (i + 0.5) / n * (max - min)` per axis
    /// (on a flat axis: `min`), evaluated on this backend and stored in `format`
    /// (rgba8unorm rounds `clamp(c, 0, 1) * 255`; r32float keeps red; r8unorm rounds red). Look the bake up with
    /// [`Backend::carve`] over the same `bounds` to set it against [`Backend::procedural`].
    /// At most [`MAX_BAKE_TEXELS`] texels a call (a typed error beyond, not an allocation
    /// failure).
    fn bake(
        &self,
        proc: &crate::Procedural,
        size: [u32; 3],
        bounds: crate::Bounds,
        format: Format,
    ) -> Result<crate::Texture3d, Error> {
        proc.validate()?;
        bounds.carve_map()?;
        let texels: u64 = size.iter().map(|&n| n as u64).product();
        crate::texture::check_size(size[0], size[1], size[2], 1, texels as usize)?;
        if texels > MAX_BAKE_TEXELS {
            return Err(Error::BadTexture(format!(
                "a bake of {}x{}x{} = {texels} texels is more than texsample bakes at once \
                 ({MAX_BAKE_TEXELS}, 16 GiB of rgba32float): bake a smaller volume, or in slabs",
                size[0], size[1], size[2]
            )));
        }
        let centers = crate::procedural::texel_centers(size, bounds);
        let colors = self.procedural(proc, &centers)?;
        crate::procedural::pack_volume(size, format, &colors)
    }

    /// Makes a cube texture ready for lookups.
    fn upload_cube(&self, cube: &crate::TextureCube) -> Result<Self::TextureCube, Error>;

    /// Looks every direction up in a cube texture: nearest or bilinear within the selected
    /// face, clamped to its edges, or with `seamless` (linear only) taking the texels beyond a
    /// face edge from the neighbouring face and, at a corner, the average of the three texels
    /// that exist (the Vulkan rule); `none` for directions that select no face (zero, NaN, Inf).
    /// Four channels out (one-channel faces give `(r, 0, 0, 1)`), one per direction into `out`
    /// (else [`Error::OutputLength`]).
    ///
    /// ```
    /// use glam::{Vec3, Vec4};
    /// use texsample::{Backend, Cpu, Filter, Texture2d, TextureCube};
    /// // Face i (Vulkan order +X, -X, +Y, -Y, +Z, -Z) holds the value i.
    /// let faces = std::array::from_fn(|i| Texture2d::from_r32f(1, 1, &[i as f32]).unwrap());
    /// let cube = TextureCube::from_faces(faces)?;
    /// let none = Vec4::splat(-1.0);
    /// let mut out = [Vec4::ZERO; 3];
    /// let dirs = [Vec3::new(0.2, 0.1, -3.0), Vec3::X, Vec3::ZERO];
    /// Cpu::new().sample_cube_into(&cube, Filter::Nearest, false, none, &dirs, &mut out)?;
    /// assert_eq!(out, [Vec4::new(5.0, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.0, 0.0, 1.0), none]);
    /// # Ok::<(), texsample::Error>(())
    /// ```
    fn sample_cube_into(
        &self,
        cube: &Self::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// [`Backend::sample_cube_into`] into a new vector.
    fn sample_cube(
        &self,
        cube: &Self::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[glam::Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; dirs.len()];
        self.sample_cube_into(cube, filter, seamless, none, dirs, &mut out)?;
        Ok(out)
    }

    /// A one-line description: backend, adapter, threads.
    fn describe(&self) -> String;

    /// Makes a texture ready for sampling (the GPU uploads it; the CPU shares it).
    fn upload_2d(&self, tex: &Texture2d) -> Result<Self::Texture2d, Error>;

    /// The format of a prepared texture.
    fn format_of(tex: &Self::Texture2d) -> Format;

    /// Barycentrics and interpolated uv for every query (see [`crate::barycentric`]).
    fn barycentric(
        &self,
        tris: &[crate::Triangle],
        viewport: crate::Viewport,
        queries: &[crate::BaryQuery],
        interp: crate::Interpolation,
    ) -> Result<Vec<crate::BaryResult>, Error>;

    /// The cube face and face coordinates of every direction (see [`crate::cube`]).
    fn cube_coords(&self, dirs: &[glam::Vec3]) -> Result<Vec<crate::CubeCoord>, Error>;

    /// Sphere-map uv of every normal: the parallel-view form, or with `views` (one view
    /// direction, eye to point, per normal) the view-dependent OpenGL form (see [`crate::cube`]).
    fn sphere_uv(
        &self,
        normals: &[glam::Vec3],
        views: Option<&[glam::Vec3]>,
    ) -> Result<Vec<glam::Vec2>, Error>;

    /// Mirror objects with a cube map: each (normal, view direction) pair reflects the view
    /// about the normal (`r = v - 2 (n.v) n`, n normalized; a zero or non-finite normal reflects
    /// nothing) and writes the environment's color in that direction into `out` (one per pair,
    /// else [`Error::OutputLength`]). By default the reflection runs on the host and the lookup
    /// on this backend; the CPU fuses the two per task.
    #[allow(clippy::too_many_arguments)]
    fn mirror_cube_into(
        &self,
        cube: &Self::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: Vec4,
        normals: &[glam::Vec3],
        views: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::cube::check_views(normals, Some(views))?;
        check_out4(normals.len(), out.len())?;
        use rayon::prelude::*;
        let r: Vec<glam::Vec3> = normals
            .par_iter()
            .zip(views.par_iter())
            .map(|(n, v)| crate::cpu::common::reflect_dir(*n, *v))
            .collect();
        self.sample_cube_into(cube, filter, seamless, none, &r, out)
    }

    /// [`Backend::mirror_cube_into`] into a new vector.
    fn mirror_cube(
        &self,
        cube: &Self::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: Vec4,
        normals: &[glam::Vec3],
        views: &[glam::Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; normals.len()];
        self.mirror_cube_into(cube, filter, seamless, none, normals, views, &mut out)?;
        Ok(out)
    }

    /// Mirror objects with a sphere map (view-dependent form), or, without views, the lecture's
    /// lit-sphere material (a sphere map of a diffuse ball looked up by normal): sphere-map uv,
    /// then a clamped 2D lookup of `tex`, into `out` (one per normal; one-channel textures give
    /// `(r, 0, 0, 1)`). By default two calls on this backend; the CPU fuses them per task.
    fn sphere_lookup_into(
        &self,
        tex: &Self::Texture2d,
        filter: crate::Filter,
        normals: &[glam::Vec3],
        views: Option<&[glam::Vec3]>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        check_out4(normals.len(), out.len())?;
        let uv = self.sphere_uv(normals, views)?;
        self.sample_2d_vec4_into(tex, &Sampler::new(filter, crate::Wrap::Clamp), &uv, out)
    }

    /// [`Backend::sphere_lookup_into`] into a new vector.
    fn sphere_lookup(
        &self,
        tex: &Self::Texture2d,
        filter: crate::Filter,
        normals: &[glam::Vec3],
        views: Option<&[glam::Vec3]>,
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; normals.len()];
        self.sphere_lookup_into(tex, filter, normals, views, &mut out)?;
        Ok(out)
    }

    /// Samples at every query into `out`, which holds `queries.len() * channels` floats
    /// (4 per query, or 1 for the one-channel formats [`Format::R32Float`], [`Format::R8Unorm`]).
    fn sample_2d_into(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error>;

    /// Samples at every query; single-channel results come back as `(r, 0, 0, 1)`.
    fn sample_2d(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; queries.len()];
        self.sample_2d_vec4_into(tex, sampler, queries, &mut out)?;
        Ok(out)
    }

    /// [`Backend::sample_2d_into`] with one `Vec4` per query (`(r, 0, 0, 1)` for one-channel
    /// textures).
    fn sample_2d_vec4_into(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        check_out4(queries.len(), out.len())?;
        if Self::format_of(tex).channels() == 4 {
            // Written in place: no second pass.
            self.sample_2d_into(tex, sampler, queries, bytemuck::cast_slice_mut(out))
        } else {
            let mut r = vec![0.0f32; queries.len()];
            self.sample_2d_into(tex, sampler, queries, &mut r)?;
            for (o, r) in out.iter_mut().zip(r) {
                *o = Vec4::new(r, 0.0, 0.0, 1.0);
            }
            Ok(())
        }
    }
}

impl Backend for crate::Gpu {
    type Texture2d = crate::GpuTexture2d;
    type TextureCube = crate::gpu::GpuTextureCube;
    type Texture1d = crate::gpu::GpuTexture1d;
    type Texture3d = crate::gpu::GpuTexture3d;

    fn upload_1d(&self, tex: &crate::Texture1d) -> Result<Self::Texture1d, Error> {
        crate::Gpu::upload_1d(self, tex)
    }

    fn upload_3d(&self, tex: &crate::Texture3d) -> Result<Self::Texture3d, Error> {
        crate::Gpu::upload_3d(self, tex)
    }

    fn sample_1d_into(
        &self,
        tex: &Self::Texture1d,
        sampler: &Sampler,
        us: &[f32],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::Gpu::sample_1d_into(self, tex, sampler, us, out)
    }

    fn sample_3d_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &crate::Sampler3d,
        queries: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::Gpu::sample_3d_into(self, tex, sampler, queries, out)
    }

    fn carve_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &crate::Sampler3d,
        bounds: crate::Bounds,
        positions: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::Gpu::carve_into(self, tex, sampler, bounds, positions, out)
    }

    fn procedural_into(
        &self,
        proc: &crate::Procedural,
        points: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::Gpu::procedural_into(self, proc, points, out)
    }

    fn upload_cube(&self, cube: &crate::TextureCube) -> Result<Self::TextureCube, Error> {
        crate::Gpu::upload_cube(self, cube)
    }

    fn sample_cube_into(
        &self,
        cube: &Self::TextureCube,
        filter: crate::Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[glam::Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        crate::Gpu::sample_cube_into(self, cube, filter, seamless, none, dirs, out)
    }

    fn describe(&self) -> String {
        format!("gpu: {}", self.adapter())
    }

    fn upload_2d(&self, tex: &Texture2d) -> Result<crate::GpuTexture2d, Error> {
        crate::Gpu::upload_2d(self, tex)
    }

    fn format_of(tex: &crate::GpuTexture2d) -> Format {
        tex.format()
    }

    fn barycentric(
        &self,
        tris: &[crate::Triangle],
        viewport: crate::Viewport,
        queries: &[crate::BaryQuery],
        interp: crate::Interpolation,
    ) -> Result<Vec<crate::BaryResult>, Error> {
        crate::Gpu::barycentric(self, tris, viewport, queries, interp)
    }

    fn cube_coords(&self, dirs: &[glam::Vec3]) -> Result<Vec<crate::CubeCoord>, Error> {
        crate::Gpu::cube_coords(self, dirs)
    }

    fn sphere_uv(
        &self,
        normals: &[glam::Vec3],
        views: Option<&[glam::Vec3]>,
    ) -> Result<Vec<glam::Vec2>, Error> {
        crate::Gpu::sphere_uv(self, normals, views)
    }

    fn sample_2d_into(
        &self,
        tex: &crate::GpuTexture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        crate::Gpu::sample_2d_into(self, tex, sampler, queries, out)
    }
}
