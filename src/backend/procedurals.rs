//! The procedural family: evaluation per point, and bakes into volumes.

use super::check::{self, ProceduralCall};
use crate::TextureProblem;
use crate::{Bounds, Error, Format, Procedural, Texture3d};
use glam::{Vec3, Vec4};

/// The most texels [`Procedurals::bake`] evaluates in one call (2^30).
pub const MAX_BAKE_TEXELS: u64 = 1 << 30;

/// Procedural textures (see [`crate::procedural`]).
pub trait Procedurals {
    /// The evaluation, checked: one `Vec4` per point into `out`.
    #[doc(hidden)]
    fn procedural_core(&self, call: ProceduralCall<'_>, out: &mut [Vec4]) -> Result<(), Error>;

    /// Evaluates a procedural texture at every point into `out` (see [`crate::procedural`]).
    fn procedural_into(
        &self,
        proc: &Procedural,
        points: &[Vec3],
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let call = check::procedural(proc, points, out.len())?;
        self.procedural_core(call, out)
    }

    /// [`Procedurals::procedural_into`] into a new vector.
    fn procedural(&self, proc: &Procedural, points: &[Vec3]) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![Vec4::ZERO; points.len()];
        self.procedural_into(proc, points, &mut out)?;
        Ok(out)
    }

    /// Bakes a procedural texture into a volume of `size` texels spanning `bounds`: texel
    /// (i, j, k) holds the texture at its center, `min + (i + 0.5) / n * (max - min)` per axis
    /// (on a flat axis: `min`), evaluated on this backend and stored in `format`
    /// (rgba8unorm rounds `clamp(c, 0, 1) * 255`; r32float keeps red; r8unorm rounds red). Look the bake up with
    /// [`crate::Volumes::carve`] over the same `bounds` to set it against [`Procedurals::procedural`].
    /// At most [`MAX_BAKE_TEXELS`] texels a call (a typed error beyond, not an allocation
    /// failure).
    fn bake(
        &self,
        proc: &Procedural,
        size: [u32; 3],
        bounds: Bounds,
        format: Format,
    ) -> Result<Texture3d, Error> {
        proc.validate()?;
        bounds.carve_map()?;
        let texels: u64 = size.iter().map(|&n| n as u64).product();
        crate::texture::check_size(size[0], size[1], size[2], 1, texels as usize)?;
        if texels > MAX_BAKE_TEXELS {
            return Err(Error::BadTexture(TextureProblem::BakeTooLarge {
                size,
                max_texels: MAX_BAKE_TEXELS,
            }));
        }
        let centers = crate::procedural::texel_centers(size, bounds);
        let colors = self.procedural(proc, &centers)?;
        crate::procedural::pack_volume(size, format, &colors)
    }
}
