//! The environment family: cube maps (face selection, lookups, mirrors) and sphere maps.

use super::check::{self, Call, CubeCall, CubeLodCall, MirrorCall, SphereLookupCall};
use super::check::{SphereUvCall, TexInfo};
use super::lookup2d::Lookup2d;
use crate::{CubeCoord, Error, Filter, MipChainCube, TextureCube};
use glam::{Vec2, Vec3, Vec4};

/// Cube maps and sphere maps (see [`crate::cube`]).
pub trait Environments: Lookup2d {
    /// A cube texture as this backend holds it.
    type TextureCube;

    /// Makes a cube texture ready for lookups.
    fn upload_cube(&self, cube: &TextureCube) -> Result<Self::TextureCube, Error>;

    /// Format and face size of a prepared cube ([`Error::WrongDevice`] for another backend's).
    #[doc(hidden)]
    fn info_cube(&self, cube: &Self::TextureCube) -> Result<TexInfo, Error>;

    /// The cube lookup, checked.
    #[doc(hidden)]
    fn sample_cube_core(
        &self,
        call: CubeCall<'_, Self::TextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// A cube mip chain as this backend holds it (a prefiltered environment, or box levels).
    type MipTextureCube;

    /// Makes a cube mip chain ready for lookups by level of detail (the GPU uploads every
    /// level of every face).
    fn upload_cube_mip(&self, chain: &MipChainCube) -> Result<Self::MipTextureCube, Error>;

    /// Format, face size and level count of a prepared chain, or [`Error::WrongDevice`].
    #[doc(hidden)]
    fn info_cube_mip(&self, chain: &Self::MipTextureCube) -> Result<(TexInfo, u32), Error>;

    /// The cube lookup by level of detail, checked.
    #[doc(hidden)]
    fn sample_cube_lod_core(
        &self,
        call: CubeLodCall<'_, Self::MipTextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// Looks every query up in a cube mip chain at its level of detail: `xyz` the direction
    /// (as [`Environments::sample_cube_into`]), `w` the lod (levels, 0 the base; NaN reads as 0,
    /// beyond the chain as its ends; rounded to 1/256 as in [`crate::MipSampler`]);
    /// `mip_filter` nearest reads level `ceil(lod + 0.5) - 1`, linear blends two levels. Each
    /// level is looked up with `filter` and `seamless` as `sample_cube_into` does.
    #[allow(clippy::too_many_arguments)]
    fn sample_cube_lod_into(
        &self,
        chain: &Self::MipTextureCube,
        filter: Filter,
        seamless: bool,
        mip_filter: Filter,
        none: Vec4,
        queries: &[Vec4],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let (info, levels) = self.info_cube_mip(chain)?;
        let mode = (filter, seamless, none);
        let call =
            check::sample_cube_lod(info, levels, chain, mode, mip_filter, queries, out.len())?;
        self.sample_cube_lod_core(call, out)
    }

    /// The rough-reflection lookup into a prefiltered environment
    /// ([`MipChains::prefilter_cube`](crate::MipChains::prefilter_cube)): direction `dirs[i]` at roughness `roughness[i]` in
    /// [0, 1] (clamped; NaN reads as 0, the mirror), at lod `roughness * (levels - 1)` (computed
    /// on the host, once for both backends), `filter` and `seamless` within each level and
    /// linear between levels.
    ///
    /// ```
    /// use glam::{Vec3, Vec4};
    /// use texsample::prelude::*;
    /// use texsample::{Cpu, Filter, Texture2d, TextureCube};
    /// let faces = std::array::from_fn(|i| Texture2d::from_r32f(4, 4, &[i as f32; 16]).unwrap());
    /// let cpu = Cpu::new();
    /// let env = cpu.upload_cube_mip(&cpu.prefilter_cube(&TextureCube::from_faces(faces)?)?)?;
    /// let dirs = [Vec3::X, Vec3::X];
    /// let out = cpu.sample_cube_rough(&env, Filter::Linear, true, Vec4::ZERO, &dirs, &[0.0, 1.0])?;
    /// assert_eq!(out[0].x, 0.0); // the mirror: face +X holds 0
    /// assert!(out[1].x > 0.5); // fully rough: the hemisphere around +X, faces 0 to 5 mixed
    /// # Ok::<(), texsample::Error>(())
    /// ```
    fn sample_cube_rough(
        &self,
        env: &Self::MipTextureCube,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[Vec3],
        roughness: &[f32],
    ) -> Result<Vec<Vec4>, Error> {
        let (_, levels) = self.info_cube_mip(env)?;
        let q = check::rough_queries(dirs, roughness, levels)?;
        let mut out = vec![Vec4::ZERO; dirs.len()];
        self.sample_cube_lod_into(env, filter, seamless, Filter::Linear, none, &q, &mut out)?;
        Ok(out)
    }

    /// Sphere-map uv, checked.
    #[doc(hidden)]
    fn sphere_uv_core(&self, call: SphereUvCall<'_>) -> Result<Vec<Vec2>, Error>;

    /// The mirror lookup, checked. By default the reflection runs on the host and the lookup
    /// on this backend; the CPU fuses the two per task.
    #[doc(hidden)]
    fn mirror_cube_core(
        &self,
        call: MirrorCall<'_, Self::TextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        use rayon::prelude::*;
        let (normals, views) = call.queries;
        let r: Vec<Vec3> = normals
            .par_iter()
            .zip(views.par_iter())
            .map(|(n, v)| crate::cpu::common::reflect_dir(*n, *v))
            .collect();
        let lookup = Call {
            tex: call.tex,
            desc: call.desc,
            queries: &r[..],
        };
        self.sample_cube_core(lookup, out)
    }

    /// The sphere-map lookup, checked. By default two calls on this backend; the CPU fuses them
    /// per task.
    #[doc(hidden)]
    fn sphere_lookup_core(
        &self,
        call: SphereLookupCall<'_, Self::Texture2d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let (normals, views) = call.queries;
        let uv = self.sphere_uv_core(check::sphere_uv(normals, views)?)?;
        let lookup = Call {
            tex: call.tex,
            desc: call.desc,
            queries: &uv[..],
        };
        if call.desc.key.format.channels() == 4 {
            return self.sample_2d_core(lookup, bytemuck::cast_slice_mut(out));
        }
        let mut r = vec![0.0f32; uv.len()];
        self.sample_2d_core(lookup, &mut r)?;
        for (o, r) in out.iter_mut().zip(r) {
            *o = Vec4::new(r, 0.0, 0.0, 1.0);
        }
        Ok(())
    }

    /// Looks every direction up in a latitude-longitude panorama `tex` (see [`crate::cube`]'s
    /// notes): uv on the host ([`crate::cube::latlong_uv`], the same for both backends), then
    /// the 2D lookup with `filter`, repeat in u (the seam filtered across) and clamp in v,
    /// into `out` (one `Vec4` a direction, else [`Error::OutputLength`]; one-channel textures
    /// give `(r, 0, 0, 1)`). Zero, NaN and infinite directions read `none`.
    ///
    /// ```
    /// use glam::{Vec3, Vec4};
    /// use texsample::prelude::*;
    /// use texsample::{Cpu, Filter, Texture2d};
    /// // 4 x 2: the upper row (+y) holds 1, the lower 0.
    /// let pano = Texture2d::from_r32f(4, 2, &[1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0])?;
    /// let cpu = Cpu::new();
    /// let t = cpu.upload_2d(&pano)?;
    /// let dirs = [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::ZERO];
    /// let out = cpu.sample_latlong(&t, Filter::Linear, Vec4::splat(-1.0), &dirs)?;
    /// assert_eq!([out[0].x, out[1].x, out[2].x, out[3].x], [1.0, 0.0, 0.5, -1.0]);
    /// # Ok::<(), texsample::Error>(())
    /// ```
    fn sample_latlong_into(
        &self,
        tex: &Self::Texture2d,
        filter: Filter,
        none: Vec4,
        dirs: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        use rayon::prelude::*;
        if out.len() != dirs.len() {
            return Err(Error::OutputLength {
                expected: dirs.len(),
                got: out.len(),
            });
        }
        let uv: Vec<Vec2> = dirs
            .par_iter()
            .map(|d| crate::cube::latlong_uv(*d))
            .collect();
        let s = latlong_sampler(filter, none);
        if self.info_2d(tex)?.format.channels() == 4 {
            return self.sample_2d_into(tex, &s, &uv, bytemuck::cast_slice_mut(out));
        }
        let mut r = vec![0.0f32; uv.len()];
        self.sample_2d_into(tex, &s, &uv, &mut r)?;
        for (o, r) in out.iter_mut().zip(r) {
            *o = Vec4::new(r, 0.0, 0.0, 1.0);
        }
        Ok(())
    }

    /// [`Environments::sample_latlong_into`] into a new vector.
    fn sample_latlong(
        &self,
        tex: &Self::Texture2d,
        filter: Filter,
        none: Vec4,
        dirs: &[Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; dirs.len()];
        self.sample_latlong_into(tex, filter, none, dirs, &mut out)?;
        Ok(out)
    }

    /// The cube face and face coordinates of every direction (see [`crate::cube`]).
    fn cube_coords(&self, dirs: &[Vec3]) -> Result<Vec<CubeCoord>, Error>;

    /// Looks every direction up in a cube texture: nearest or bilinear within the selected
    /// face, clamped to its edges, or with `seamless` (linear only) taking the texels beyond a
    /// face edge from the neighbouring face and, at a corner, the average of the three texels
    /// that exist (the Vulkan rule); `none` for directions that select no face (zero, NaN, Inf).
    /// Four channels out (one-channel faces give `(r, 0, 0, 1)`), one per direction into `out`
    /// (else [`Error::OutputLength`]).
    ///
    /// ```
    /// use glam::{Vec3, Vec4};
    /// use texsample::prelude::*;
    /// use texsample::{Cpu, Filter, Texture2d, TextureCube};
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
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let info = self.info_cube(cube)?;
        let mode = (filter, seamless, none);
        let call = check::sample_cube(info, cube, mode, dirs, dirs.len(), out.len())?;
        self.sample_cube_core(call, out)
    }

    /// [`Environments::sample_cube_into`] into a new vector.
    fn sample_cube(
        &self,
        cube: &Self::TextureCube,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; dirs.len()];
        self.sample_cube_into(cube, filter, seamless, none, dirs, &mut out)?;
        Ok(out)
    }

    /// Sphere-map uv of every normal: the parallel-view form, or with `views` (one view
    /// direction, eye to point, per normal) the view-dependent OpenGL form (see [`crate::cube`]).
    fn sphere_uv(&self, normals: &[Vec3], views: Option<&[Vec3]>) -> Result<Vec<Vec2>, Error> {
        self.sphere_uv_core(check::sphere_uv(normals, views)?)
    }

    /// Mirror objects with a cube map: each (normal, view direction) pair reflects the view
    /// about the normal (`r = v - 2 (n.v) n`, n normalized; a zero or non-finite normal reflects
    /// nothing) and writes the environment's color in that direction into `out` (one per pair,
    /// else [`Error::OutputLength`]).
    #[allow(clippy::too_many_arguments)]
    fn mirror_cube_into(
        &self,
        cube: &Self::TextureCube,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        normals: &[Vec3],
        views: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        check::views(normals, Some(views))?;
        let info = self.info_cube(cube)?;
        let mode = (filter, seamless, none);
        let pairs = (normals, views);
        let call = check::sample_cube(info, cube, mode, pairs, normals.len(), out.len())?;
        self.mirror_cube_core(call, out)
    }

    /// [`Environments::mirror_cube_into`] into a new vector.
    fn mirror_cube(
        &self,
        cube: &Self::TextureCube,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        normals: &[Vec3],
        views: &[Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; normals.len()];
        self.mirror_cube_into(cube, filter, seamless, none, normals, views, &mut out)?;
        Ok(out)
    }

    /// Mirror objects with a sphere map (view-dependent form), or, without views, the lecture's
    /// lit-sphere material (a sphere map of a diffuse ball looked up by normal): sphere-map uv,
    /// then a clamped 2D lookup of `tex`, into `out` (one per normal; one-channel textures give
    /// `(r, 0, 0, 1)`).
    fn sphere_lookup_into(
        &self,
        tex: &Self::Texture2d,
        filter: Filter,
        normals: &[Vec3],
        views: Option<&[Vec3]>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let info = self.info_2d(tex)?;
        let call = check::sphere_lookup(info, tex, filter, normals, views, out.len())?;
        self.sphere_lookup_core(call, out)
    }

    /// [`Environments::sphere_lookup_into`] into a new vector.
    fn sphere_lookup(
        &self,
        tex: &Self::Texture2d,
        filter: Filter,
        normals: &[Vec3],
        views: Option<&[Vec3]>,
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; normals.len()];
        self.sphere_lookup_into(tex, filter, normals, views, &mut out)?;
        Ok(out)
    }
}

/// The 2D sampler of a lat-long lookup: `filter`, repeat in u, clamp in v, `none` for
/// directions that look nowhere (their uv is NaN).
pub(crate) fn latlong_sampler(filter: Filter, none: Vec4) -> crate::Sampler {
    crate::Sampler::new(filter, crate::Wrap::Repeat)
        .with_wrap_v(crate::Wrap::Clamp)
        .with_border(none)
}
