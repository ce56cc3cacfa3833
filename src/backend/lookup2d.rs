//! The 2D lookup family.

use super::check::{self, Lookup2dCall, TexInfo};
use crate::{Error, Format, Sampler, Texture2d};
use glam::{Vec2, Vec4};

/// 2D textures and their lookups.
pub trait Lookup2d {
    /// A 2D texture as this backend holds it (host memory, or a GPU texture).
    type Texture2d;

    /// Makes a texture ready for sampling (the GPU uploads it; the CPU shares it).
    fn upload_2d(&self, tex: &Texture2d) -> Result<Self::Texture2d, Error>;

    /// The format of a prepared texture.
    fn format_of(tex: &Self::Texture2d) -> Format;

    /// Format and size of a prepared texture, or [`Error::WrongDevice`] when another backend
    /// (another GPU context) prepared it.
    #[doc(hidden)]
    fn info_2d(&self, tex: &Self::Texture2d) -> Result<TexInfo, Error>;

    /// The lookup, checked: `out` holds `queries.len() * channels` floats.
    #[doc(hidden)]
    fn sample_2d_core(
        &self,
        call: Lookup2dCall<'_, Self::Texture2d>,
        out: &mut [f32],
    ) -> Result<(), Error>;

    /// The derivative kernel, checked: `out` holds `queries.len() * 2 * channels` floats.
    #[doc(hidden)]
    fn derivatives_2d_core(
        &self,
        call: Lookup2dCall<'_, Self::Texture2d>,
        out: &mut [f32],
    ) -> Result<(), Error>;

    /// The first derivatives of the lookup with respect to the query, into `out`
    /// (`queries.len() * 2 * channels` floats): per query d value / d q.x of every channel,
    /// then d value / d q.y. Through the texture matrix when the sampler has one
    /// (d/dq = M^T (d/du, d/dv)). For normal mapping and height fields, or to differentiate a
    /// lookup by hand.
    ///
    /// - Linear: the derivative of the bilinear blend, continuous inside a cell; where it has
    ///   a kink (the texel position `u * n - 0.5` an integer) the right-sided one, that of the
    ///   cell the lookup reads.
    /// - The cubic filters: the derivative of their weights; continuous everywhere (C1 for
    ///   Catmull-Rom and a = -0.75, C2 for the B-spline).
    /// - Nearest: zero (piecewise constant). Non-finite queries: zero.
    ///
    /// With 8-bit weights ([`Sampler::weight_bits`]) it is the derivative of the blend at the
    /// rounded weight, not of the staircase the rounding makes.
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use glam::Vec2;
    /// use texsample::{Cpu, Filter, Lookup2d, Sampler, Texture2d, Wrap};
    /// // A ramp 0, 1, 2, 3 across 4 texels: its value rises by 4 per unit of u.
    /// let tex = Texture2d::from_r32f(4, 1, &[0.0, 1.0, 2.0, 3.0])?;
    /// let s = Sampler::new(Filter::CatmullRom, Wrap::Clamp);
    /// let d = Cpu::new().derivatives_2d(&tex, &s, &[Vec2::new(0.5, 0.5)])?;
    /// assert_eq!(d[0][0].x, 4.0); // d/du (Catmull-Rom reproduces a ramp)
    /// assert_eq!(d[0][1].x, 0.0); // d/dv
    /// # Ok(()) }
    /// ```
    fn derivatives_2d_into(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let call = check::derivatives_2d(self.info_2d(tex)?, tex, sampler, queries, out.len())?;
        self.derivatives_2d_core(call, out)
    }

    /// [`Lookup2d::derivatives_2d_into`] into a new `[d/dq.x, d/dq.y]` pair a query
    /// (`(d, 0, 0, 0)` for one-channel textures).
    fn derivatives_2d(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
    ) -> Result<Vec<[Vec4; 2]>, Error> {
        let ch = Self::format_of(tex).channels();
        let mut out = vec![0.0f32; queries.len() * 2 * ch];
        self.derivatives_2d_into(tex, sampler, queries, &mut out)?;
        let v = |c: &[f32]| Vec4::from_slice(&[c, &[0.0; 3]].concat()[..4]);
        Ok(out
            .chunks_exact(2 * ch)
            .map(|d| [v(&d[..ch]), v(&d[ch..])])
            .collect())
    }

    /// Samples at every query into `out`, which holds `queries.len() * channels` floats
    /// (4 per query, or 1 for the one-channel formats [`Format::R32Float`], [`Format::R8Unorm`]).
    ///
    /// The fast path for repeated calls: a buffer used again has its pages mapped already,
    /// while a fresh allocation pays a page fault per 4 KiB on first write (on the CPU backend,
    /// 1M queries: 101-240 Mq/s into a reused buffer, 59-181 allocating, same run).
    fn sample_2d_into(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let call = check::sample_2d(self.info_2d(tex)?, tex, sampler, queries, out.len())?;
        self.sample_2d_core(call, out)
    }

    /// Samples at every query; single-channel results come back as `(r, 0, 0, 1)`. Allocates
    /// the result: for repeated calls, [`Lookup2d::sample_2d_into`] a buffer of your own.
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

    /// [`Lookup2d::sample_2d_into`] with one `Vec4` per query (`(r, 0, 0, 1)` for one-channel
    /// textures).
    fn sample_2d_vec4_into(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        check::out_len(queries.len(), out.len())?;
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
