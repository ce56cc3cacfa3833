//! 1D and 3D textures, and volumetric carving.
//!
//! A 1D lookup ([`Volumes::sample_1d`](crate::Volumes::sample_1d)) and a 3D lookup
//! ([`Volumes::sample_3d`](crate::Volumes::sample_3d)) follow the 2D conventions on every axis:
//! texel `i` spans `[i, i + 1) / n`, nearest reads `floor(u * n)`, linear blends around
//! `u * n - 0.5`, wrap modes act on integer indices after exact period reduction.
//!
//! **Carving** ("use model coordinates scaled to 0...1 as texture coordinates ... carving the
//! model from a block of material"): [`Volumes::carve`](crate::Volumes::carve) maps each
//! model-space position p into the block with the model's bounding box,
//! `t = (p - min) * (1 / (max - min))` per axis (the reciprocal computed once in f64 and
//! rounded to f32, so both backends use the same f32 factor; `p - min` is exact wherever p lies
//! within a factor of 2 of min), then samples the volume at t exactly as `sample_3d` does (the
//! sampler's matrix, if any, applies to t). An axis on which the box is flat (`max = min`: a
//! planar model) maps every position to t = 0.5, the middle of the block; a position whose
//! mapping overflows gives the border color, like any non-finite coordinate.

use crate::BoundsProblem;
use crate::Error;
use glam::Vec3;

/// An axis-aligned bounding box, for [`Volumes::carve`](crate::Volumes::carve).
///
/// ```
/// use glam::Vec3;
/// use texsample::Bounds;
/// let b = Bounds::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(1.0, 4.0, 2.0));
/// let (min, scale) = b.carve_map()?;
/// assert_eq!(scale, Vec3::new(0.5, 0.25, 0.0)); // z is flat: every position maps to t = 0.5
/// assert!(Bounds::new(Vec3::ONE, Vec3::ZERO).carve_map().is_err()); // max below min
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

impl Bounds {
    /// A box from its two corners (checked when used).
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Bounds { min, max }
    }

    /// The box around `points` (finite ones only); `None` if there is none.
    pub fn around(points: &[Vec3]) -> Option<Self> {
        let mut it = points.iter().filter(|p| p.is_finite());
        let first = *it.next()?;
        let (min, max) = it.fold((first, first), |(a, b), p| (a.min(*p), b.max(*p)));
        Some(Bounds { min, max })
    }

    /// The carving map `t = (p - min) * scale`: `min`, and per axis `scale = 1 / (max - min)`
    /// (in f64, rounded to f32), or 0 where the box is flat. Errors: a non-finite corner, max
    /// below min, or an extent whose reciprocal is not a normal f32 (wider than about 8.5e37 or
    /// narrower than about 2.9e-39).
    pub fn carve_map(&self) -> Result<(Vec3, Vec3), Error> {
        if !self.min.is_finite() || !self.max.is_finite() {
            return Err(Error::BadBounds(BoundsProblem::NotFinite {
                min: self.min.to_array(),
                max: self.max.to_array(),
            }));
        }
        let mut scale = [0.0f32; 3];
        for (axis, s) in scale.iter_mut().enumerate() {
            let (lo, hi) = (self.min[axis] as f64, self.max[axis] as f64);
            if hi < lo {
                return Err(Error::BadBounds(BoundsProblem::Inverted {
                    axis,
                    min: self.min[axis],
                    max: self.max[axis],
                }));
            }
            if hi > lo {
                let r = (1.0 / (hi - lo)) as f32;
                if !r.is_normal() {
                    return Err(Error::BadBounds(BoundsProblem::Extent {
                        axis,
                        extent: hi - lo,
                    }));
                }
                *s = r;
            }
        }
        Ok((self.min, Vec3::from_array(scale)))
    }
}
