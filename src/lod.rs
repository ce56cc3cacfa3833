//! Mip-mapped lookups: how a query picks its level of detail ([`MipSampler`]) and the three
//! query forms that carry a footprint ([`LevelQuery`], [`GradQuery`], [`ConeQuery`]).

use crate::SamplerProblem;
use crate::{Error, Filter, Sampler};
use bytemuck::{Pod, Zeroable};
use glam::Vec2;

/// How a mip-mapped 2D lookup reads a [`MipChain2d`](crate::MipChain2d).
///
/// Each query goes through these steps, the same on both backends (kernel `sample2d_mip`):
/// 1. The coordinate is handled as by [`Sampler`]: subnormals read as 0, the matrix maps it,
///    NaN or ±Inf gives the border color.
/// 2. Its footprint gives a level of detail `lod`, in units of 1/256 of a level:
///    - [`LevelQuery`]: the explicit `lod` (as WGSL's `textureSampleLevel`), rounded to 1/256;
///      NaN reads as 0, ±Inf as ±4096;
///    - [`GradQuery`]: the screen derivatives (as `textureSampleGrad`), through the linear part
///      of the matrix; `lod = log2(rho)`, `rho = max(|(du/dx w, dv/dx h)|, |(du/dy w, dv/dy h)|)`
///      for the base's `w x h` texels (Vulkan's isotropic formula), in integer arithmetic
///      (at most 1/256 + 2e-4 of a level below the exact value, never above it);
///    - [`ConeQuery`]: a ray cone of spread angle `a` (radians) at hit distance `t`; its width
///      `|a t|` (the small-angle form of `2 t tan(a / 2)`: 0.08% narrower at a = 0.1) times
///      [`cone_scale`](MipSampler::cone_scale) is the footprint in texture coordinates along
///      both axes, i.e. the derivatives `(width, 0)` and `(0, width)`.
///
///    Zero derivatives give `-inf` (the base level after the clamps), infinite ones `+inf` (the
///    last level); a NaN derivative, spread or distance gives lod 0. Signs do not matter.
/// 3. `lod = clamp(lod + lod_bias, min_lod, max_lod)`, then clamped to `[0, levels - 1]`. A
///    negative lod (magnification) reads the base level with [`Sampler::filter`]: one filter for
///    both, unlike Vulkan's separate magnification filter.
/// 4. [`mip_filter`](MipSampler::mip_filter) nearest reads level `ceil(lod + 0.5) - 1` (ties
///    go to the finer level, as Vulkan); linear blends levels `floor(lod)` and `floor(lod) + 1`
///    with weight `fract(lod)` (trilinear: `a + (b - a) t`, so a whole lod reads one level
///    exactly as [`Lookup2d::sample_2d`](crate::Lookup2d::sample_2d) of that level would).
/// 5. Anisotropic ([`max_aniso`](MipSampler::max_aniso) > 1, derivatives or cones): Vulkan's
///    `N = min(ceil(Pmax / Pmin), max_aniso)` lookups of step 4 at `lod = log2(Pmax / N)`, at the
///    coordinate plus `(2i + 1 - N) / (2N)` times the longer derivative, `i = 0..N`, averaged
///    with equal weights. A tap whose coordinate overflows reads the border color.
///
/// Every wrap mode applies per level (the coordinate is the same; each level has its own size).
///
/// ```
/// use texsample::{Filter, MipSampler, Sampler, Wrap};
/// let s = MipSampler::new(Sampler::new(Filter::Linear, Wrap::Repeat))
///     .with_max_aniso(8)
///     .with_lod_bias(-0.5);
/// assert_eq!(s.mip_filter, Filter::Linear);
/// assert!(s.validate().is_ok());
/// assert!(s.with_max_aniso(17).validate().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MipSampler {
    /// The filter inside a level, the wrap modes, border, matrix and weight bits.
    pub sampler: Sampler,
    /// Between levels: nearest (one level) or linear (two levels: trilinear).
    pub mip_filter: Filter,
    /// Added to every query's lod (levels; rounded to 1/256).
    pub lod_bias: f32,
    /// The lod is clamped to `[min_lod, max_lod]` after the bias (levels; rounded to 1/256).
    pub min_lod: f32,
    /// See [`min_lod`](MipSampler::min_lod).
    pub max_lod: f32,
    /// Anisotropic taps at most, 1 (isotropic) to 16. Explicit-level queries take one tap.
    pub max_aniso: u32,
    /// Texture coordinates per unit of a ray cone's width (the surface's texture-space density:
    /// `sqrt(uv area / world area)` of the triangle hit, for a cone in world units).
    pub cone_scale: f32,
}

impl MipSampler {
    /// Trilinear, isotropic, no bias, lod clamped to the chain only, cone scale 1.
    pub fn new(sampler: Sampler) -> Self {
        MipSampler {
            sampler,
            mip_filter: Filter::Linear,
            lod_bias: 0.0,
            min_lod: -LOD_RANGE,
            max_lod: LOD_RANGE,
            max_aniso: 1,
            cone_scale: 1.0,
        }
    }

    /// Sets the filter between levels.
    pub fn with_mip_filter(mut self, f: Filter) -> Self {
        self.mip_filter = f;
        self
    }

    /// Sets the lod bias.
    pub fn with_lod_bias(mut self, bias: f32) -> Self {
        self.lod_bias = bias;
        self
    }

    /// Sets the lod clamps.
    pub fn with_lod_range(mut self, min_lod: f32, max_lod: f32) -> Self {
        self.min_lod = min_lod;
        self.max_lod = max_lod;
        self
    }

    /// Sets the most anisotropic taps (1 to 16).
    pub fn with_max_aniso(mut self, taps: u32) -> Self {
        self.max_aniso = taps;
        self
    }

    /// Sets the texture coordinates per unit of cone width.
    pub fn with_cone_scale(mut self, scale: f32) -> Self {
        self.cone_scale = scale;
        self
    }

    /// Checks the inner sampler, `max_aniso` (1 to 16), finite bias and scale, and
    /// `min_lod <= max_lod` (neither NaN).
    pub fn validate(&self) -> Result<(), Error> {
        self.sampler.validate()?;
        self.sampler.filter.hardware_only("mip-mapped lookups")?;
        self.mip_filter.hardware_only("mip filters")?;
        if !(1..=16).contains(&self.max_aniso) {
            return Err(Error::BadSampler(SamplerProblem::MaxAniso {
                got: self.max_aniso,
            }));
        }
        if !self.lod_bias.is_finite() {
            return Err(Error::BadSampler(SamplerProblem::LodBias {
                got: self.lod_bias,
            }));
        }
        if self.min_lod.is_nan() || self.max_lod.is_nan() || self.min_lod > self.max_lod {
            return Err(Error::BadSampler(SamplerProblem::LodRange {
                min: self.min_lod,
                max: self.max_lod,
            }));
        }
        if !self.cone_scale.is_finite() || self.cone_scale < 0.0 {
            return Err(Error::BadSampler(SamplerProblem::ConeScale {
                got: self.cone_scale,
            }));
        }
        Ok(())
    }
}

/// The widest lod range (levels): explicit lods, the bias and the clamps are clamped to it.
pub const LOD_RANGE: f32 = 4096.0;

/// A query with an explicit level of detail (levels; 0 is the base).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LevelQuery {
    /// Texture coordinates.
    pub uv: Vec2,
    /// Level of detail.
    pub lod: f32,
}

/// A query with screen-space derivatives of its texture coordinates (per pixel).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GradQuery {
    /// Texture coordinates.
    pub uv: Vec2,
    /// `(du/dx, dv/dx)`.
    pub dx: Vec2,
    /// `(du/dy, dv/dy)`.
    pub dy: Vec2,
}

/// A query with a ray cone: spread angle (radians) and hit distance (see
/// [`MipSampler::cone_scale`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ConeQuery {
    /// Texture coordinates.
    pub uv: Vec2,
    /// The cone's spread angle in radians.
    pub spread: f32,
    /// Distance along the ray to the hit.
    pub distance: f32,
}

/// The queries of a mip-mapped lookup, in one of the three forms.
#[derive(Clone, Copy, Debug)]
pub enum MipQueries<'a> {
    /// Explicit levels.
    Level(&'a [LevelQuery]),
    /// Screen-space derivatives.
    Grad(&'a [GradQuery]),
    /// Ray cones.
    Cone(&'a [ConeQuery]),
}

impl MipQueries<'_> {
    /// Number of queries.
    pub fn len(&self) -> usize {
        match self {
            MipQueries::Level(q) => q.len(),
            MipQueries::Grad(q) => q.len(),
            MipQueries::Cone(q) => q.len(),
        }
    }

    /// No queries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The form, as the kernel's `LOD_FROM` constant names it.
    pub fn form(&self) -> LodFrom {
        match self {
            MipQueries::Level(_) => LodFrom::Level,
            MipQueries::Grad(_) => LodFrom::Grad,
            MipQueries::Cone(_) => LodFrom::Cone,
        }
    }
}

/// Where a query's lod comes from: the kernel's `LOD_FROM` override constant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum LodFrom {
    /// [`LevelQuery`].
    Level = 0,
    /// [`GradQuery`].
    Grad = 1,
    /// [`ConeQuery`].
    Cone = 2,
}

impl LodFrom {
    /// f32 values per query in the kernel's input array.
    pub fn floats(self) -> usize {
        match self {
            LodFrom::Level => 3,
            LodFrom::Grad => 6,
            LodFrom::Cone => 4,
        }
    }
}
