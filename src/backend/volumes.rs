//! The 1D and 3D lookup family: 1D lookups, 3D lookups and volumetric carving.

use super::check::{self, Lookup1dCall, Lookup3dCall, TexInfo};
use crate::{Bounds, Error, Sampler, Sampler3d, Texture1d, Texture3d};
use glam::{Vec3, Vec4};

/// 1D and 3D textures and their lookups (see [`crate::volume`]).
pub trait Volumes {
    /// A 1D texture as this backend holds it.
    type Texture1d;

    /// A 3D texture as this backend holds it.
    type Texture3d;

    /// Makes a 1D texture ready for lookups.
    fn upload_1d(&self, tex: &Texture1d) -> Result<Self::Texture1d, Error>;

    /// Makes a 3D texture ready for lookups.
    fn upload_3d(&self, tex: &Texture3d) -> Result<Self::Texture3d, Error>;

    /// Format and size of a prepared 1D texture ([`Error::WrongDevice`] for another backend's).
    #[doc(hidden)]
    fn info_1d(&self, tex: &Self::Texture1d) -> Result<TexInfo, Error>;

    /// Format and size of a prepared 3D texture ([`Error::WrongDevice`] for another backend's).
    #[doc(hidden)]
    fn info_3d(&self, tex: &Self::Texture3d) -> Result<TexInfo, Error>;

    /// The 1D lookup, checked: one `Vec4` per coordinate into `out`.
    #[doc(hidden)]
    fn sample_1d_core(
        &self,
        call: Lookup1dCall<'_, Self::Texture1d>,
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// The 3D lookup or carving, checked: one `Vec4` per query into `out`.
    #[doc(hidden)]
    fn sample_3d_core(
        &self,
        call: Lookup3dCall<'_, Self::Texture3d>,
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// The 3D derivative kernel, checked: three `Vec4`s per query into `out`.
    #[doc(hidden)]
    fn derivatives_3d_core(
        &self,
        call: Lookup3dCall<'_, Self::Texture3d>,
        out: &mut [Vec4],
    ) -> Result<(), Error>;

    /// The first derivatives of the 3D lookup with respect to the query, into `out` (three
    /// `Vec4`s a query: d value / d q.x, d q.y, d q.z of every channel; one-channel formats
    /// `(d, 0, 0, 0)`), through the texture matrix. As [`crate::Lookup2d::derivatives_2d_into`]:
    /// linear right-sided at texel boundaries, the cubic filters continuous, nearest and
    /// non-finite queries zero.
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use glam::{Vec3, Vec4};
    /// use texsample::{Cpu, Filter, Sampler3d, Texture3d, Volumes, Wrap};
    /// // A ramp along z: 0, 1, 2, 3 over 4 slices (values rise by 4 per unit of w).
    /// let v: Vec<Vec4> = (0..4).map(|z| Vec4::splat(z as f32)).collect();
    /// let vol = Texture3d::from_rgba32f(1, 1, 4, &v)?;
    /// let s = Sampler3d::new(Filter::Linear, Wrap::Clamp);
    /// let d = Cpu::new().derivatives_3d(&vol, &s, &[Vec3::new(0.5, 0.5, 0.5)])?;
    /// assert_eq!(d[0][2], Vec4::splat(4.0)); // d/dw
    /// assert_eq!(d[0][0], Vec4::ZERO); // d/du
    /// # Ok(()) }
    /// ```
    fn derivatives_3d_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        queries: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let info = self.info_3d(tex)?;
        let call = check::derivatives_3d(info, tex, sampler, queries, out.len())?;
        self.derivatives_3d_core(call, out)
    }

    /// [`Volumes::derivatives_3d_into`] into a new `[d/dq.x, d/dq.y, d/dq.z]` a query.
    fn derivatives_3d(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        queries: &[Vec3],
    ) -> Result<Vec<[Vec4; 3]>, Error> {
        let mut out = vec![Vec4::ZERO; 3 * queries.len()];
        self.derivatives_3d_into(tex, sampler, queries, &mut out)?;
        Ok(out.chunks_exact(3).map(|d| [d[0], d[1], d[2]]).collect())
    }

    /// Samples a 1D texture at every coordinate u into `out` (one `Vec4` per query) with the
    /// sampler's filter, `wrap_u`, border and weight bits (a texture matrix is an error).
    /// Single-channel results come back as `(r, 0, 0, 1)`. See [`crate::volume`].
    fn sample_1d_into(
        &self,
        tex: &Self::Texture1d,
        sampler: &Sampler,
        us: &[f32],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let call = check::sample_1d(self.info_1d(tex)?, tex, sampler, us, out.len())?;
        self.sample_1d_core(call, out)
    }

    /// Samples a 3D texture at every (u, v, w) into `out`: nearest or trilinear, a wrap mode
    /// per axis, an optional affine matrix. Single-channel results come back as `(r, 0, 0, 1)`.
    fn sample_3d_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        queries: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let info = self.info_3d(tex)?;
        let call = check::sample_3d(info, tex, sampler, None, queries, out.len())?;
        self.sample_3d_core(call, out)
    }

    /// Volumetric carving into `out`: every model-space position is mapped into [0, 1]^3 by
    /// the model's bounding box and the volume is sampled there (see [`crate::volume`] for the
    /// mapping and the rule for a flat box).
    fn carve_into(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        bounds: Bounds,
        positions: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let info = self.info_3d(tex)?;
        let call = check::sample_3d(info, tex, sampler, Some(bounds), positions, out.len())?;
        self.sample_3d_core(call, out)
    }

    /// [`Volumes::sample_1d_into`] into a new vector.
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

    /// [`Volumes::sample_3d_into`] into a new vector.
    fn sample_3d(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        queries: &[Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; queries.len()];
        self.sample_3d_into(tex, sampler, queries, &mut out)?;
        Ok(out)
    }

    /// [`Volumes::carve_into`] into a new vector.
    fn carve(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        bounds: Bounds,
        positions: &[Vec3],
    ) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; positions.len()];
        self.carve_into(tex, sampler, bounds, positions, &mut out)?;
        Ok(out)
    }
}
