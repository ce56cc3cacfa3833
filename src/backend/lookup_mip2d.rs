//! The mip-mapped 2D lookup family.

use super::check::{self, MipLookup2dCall, TexInfo};
use crate::{Error, GradQuery, MipChain2d, MipQueries, MipSampler};
use glam::{Vec3, Vec4};

/// Mip-mapped 2D textures and their lookups by level of detail (explicit, derivatives or ray
/// cones; nearest or trilinear between levels; anisotropic): kernel `sample2d_mip`, rules in
/// [`MipSampler`].
///
/// ```
/// use glam::Vec2;
/// use texsample::prelude::*;
/// use texsample::{Cpu, LevelQuery, MipQueries, MipSampler, Sampler, Texture2d};
/// let base = Texture2d::from_r32f(2, 2, &[0.0, 1.0, 2.0, 3.0])?;
/// let cpu = Cpu::new();
/// let chain = cpu.upload_mip_2d(&cpu.mip_chain_2d(&base)?)?;
/// let q = [LevelQuery { uv: Vec2::splat(0.25), lod: 1.0 }]; // level 1: the 1x1 average
/// let out = cpu.sample_2d_mip(&chain, &MipSampler::new(Sampler::default()), MipQueries::Level(&q))?;
/// assert_eq!(out[0].x, 1.5);
/// # Ok::<(), texsample::Error>(())
/// ```
pub trait LookupMip2d {
    /// A mip chain as this backend holds it (host memory, or one GPU texture with its levels).
    type MipTexture2d;

    /// Makes a chain ready for sampling (the GPU uploads every level).
    fn upload_mip_2d(&self, chain: &MipChain2d) -> Result<Self::MipTexture2d, Error>;

    /// Format, base size and level count of a prepared chain, or [`Error::WrongDevice`].
    #[doc(hidden)]
    fn info_mip_2d(&self, tex: &Self::MipTexture2d) -> Result<(TexInfo, u32), Error>;

    /// The lookup, checked: `out` holds `queries.len() * channels` floats.
    #[doc(hidden)]
    fn sample_2d_mip_core(
        &self,
        call: MipLookup2dCall<'_, Self::MipTexture2d>,
        out: &mut [f32],
    ) -> Result<(), Error>;

    /// Samples at every query into `out`, which holds `queries.len() * channels` floats (4 per
    /// query, or 1 for the one-channel formats).
    fn sample_2d_mip_into(
        &self,
        tex: &Self::MipTexture2d,
        sampler: &MipSampler,
        queries: MipQueries<'_>,
        out: &mut [f32],
    ) -> Result<(), Error> {
        let (info, levels) = self.info_mip_2d(tex)?;
        let call = check::sample_2d_mip(info, levels, tex, sampler, queries, out.len())?;
        self.sample_2d_mip_core(call, out)
    }

    /// A mip-mapped lat-long lookup (see [`crate::cube`]'s notes): each direction `dirs[i]`
    /// with a ray cone of spread angle `spreads[i]` (radians) is looked up at its lat-long uv
    /// with the footprint [`crate::cube::latlong_grads`] gives, through `sampler` with its
    /// wraps replaced by repeat in u and clamp in v (its filters, anisotropy, bias and lod
    /// range as given; its border is the color of directions that look nowhere), into `out`
    /// as [`LookupMip2d::sample_2d_mip_into`] lays it out.
    fn sample_latlong_mip_into(
        &self,
        tex: &Self::MipTexture2d,
        sampler: &MipSampler,
        dirs: &[Vec3],
        spreads: &[f32],
        out: &mut [f32],
    ) -> Result<(), Error> {
        use rayon::prelude::*;
        if spreads.len() != dirs.len() {
            return Err(Error::InputLength {
                what: "cone spreads (one per direction)",
                expected: dirs.len(),
                got: spreads.len(),
            });
        }
        let q: Vec<GradQuery> = dirs
            .par_iter()
            .zip(spreads.par_iter())
            .map(|(d, a)| {
                let (dx, dy) = crate::cube::latlong_grads(*d, *a);
                GradQuery {
                    uv: crate::cube::latlong_uv(*d),
                    dx,
                    dy,
                }
            })
            .collect();
        let mut s = *sampler;
        s.sampler.wrap_u = crate::Wrap::Repeat;
        s.sampler.wrap_v = crate::Wrap::Clamp;
        self.sample_2d_mip_into(tex, &s, MipQueries::Grad(&q), out)
    }

    /// Samples at every query; single-channel results come back as `(r, 0, 0, 1)`.
    fn sample_2d_mip(
        &self,
        tex: &Self::MipTexture2d,
        sampler: &MipSampler,
        queries: MipQueries<'_>,
    ) -> Result<Vec<Vec4>, Error> {
        let (info, _) = self.info_mip_2d(tex)?;
        let ch = info.format.channels();
        let mut out = vec![0.0f32; queries.len() * ch];
        self.sample_2d_mip_into(tex, sampler, queries, &mut out)?;
        Ok(if ch == 4 {
            bytemuck::cast_slice(&out).to_vec()
        } else {
            out.iter().map(|&r| Vec4::new(r, 0.0, 0.0, 1.0)).collect()
        })
    }
}
