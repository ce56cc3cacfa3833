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
