//! How a texture is read: filter, wrap mode per axis, border color, texture matrix.

use crate::Error;
use crate::{MatrixProblem, SamplerProblem};
use glam::{Mat3, Mat4, Vec4};

/// Texel filter.
///
/// Conventions (Vulkan's): texel `i` spans `[i, i + 1) / n`, its center is `(i + 0.5) / n`.
/// Nearest reads texel `floor(u * n)`; linear blends texels `floor(x)` and `floor(x) + 1` with
/// `x = u * n - 0.5`.
///
/// The cubic filters (2D and 3D lookups and their backward passes only: the others, and the
/// mip-mapped, cube and sphere-map lookups, answer [`Error::BadSampler`]) blend the 4 texels
/// `floor(x) - 1 ..= floor(x) + 2` per axis (16 in 2D, 64 in 3D) with weights `w_k(t)`,
/// `t = x - floor(x)` (rounded to [`Sampler::weight_bits`]), the product of the axes' weights,
/// on the raw texels (no prefilter): each wrap mode wraps each tap's index. The weights are
/// cubic polynomials in `t`, evaluated in f32 by Horner's rule in the same order on every
/// device (`kernels/common.wgsl`, `cubic_weights`).
///
/// | filter | kernel | interpolates texels | continuity | weights |
/// |---|---|---|---|---|
/// | [`CubicBSpline`](Filter::CubicBSpline) | uniform cubic B-spline (Dr.Jit's `eval_cubic`) | no (smooths) | C2 | >= 0, sum 1 |
/// | [`CatmullRom`](Filter::CatmullRom) | Keys cubic convolution, a = -0.5 | yes | C1 | some < 0, sum 1 |
/// | [`CubicA75`](Filter::CubicA75) | Keys cubic convolution, a = -0.75 (PyTorch `grid_sample` bicubic, OpenCV `INTER_CUBIC`) | yes | C1 | some < 0, sum 1 |
///
/// Catmull-Rom (a = -0.5) is the one cubic convolution that reproduces quadratics exactly
/// (third-order accurate, Keys 1981). a = -0.75 reproduces constants only: a ramp of slope s
/// comes back off by `s (2a + 1) t (2t - 1)(1 - t)`, up to 0.048 s; it overshoots more at edges
/// (it sharpens), and is offered to match PyTorch and OpenCV. The B-spline reproduces lines
/// and smooths (x^2 comes back as x^2 + 1/3). `tests/all/cubic.rs` checks each of these.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(u32)]
pub enum Filter {
    /// The texel that contains the query point.
    Nearest = 0,
    /// Bilinear blend of the 2x2 texels around the query point (the lecture's weights).
    #[default]
    Linear = 1,
    /// Uniform cubic B-spline over 4 texels per axis: C2, not interpolating.
    CubicBSpline = 2,
    /// Catmull-Rom: cubic convolution with a = -0.5 over 4 texels per axis; interpolating, C1.
    CatmullRom = 3,
    /// Cubic convolution with a = -0.75 (PyTorch's and OpenCV's bicubic); interpolating, C1.
    CubicA75 = 4,
}

/// What happens to a texel index outside `[0, n)`. Applied to integer indices after the floor,
/// never to the coordinate, so repeat can never produce index `n`, whatever rounding did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(u32)]
pub enum Wrap {
    /// `i mod n`.
    #[default]
    Repeat = 0,
    /// Mirrored repeat: `0, 1, .., n-1, n-1, .., 1, 0, 0, 1, ..` (period `2n`).
    Mirror = 1,
    /// Clamp to edge: `clamp(i, 0, n - 1)`.
    Clamp = 2,
    /// Clamp to border: indices outside the texture read the sampler's border color.
    Border = 3,
}

impl Wrap {
    /// All wrap modes, in discriminant order.
    pub const ALL: [Wrap; 4] = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp, Wrap::Border];

    /// The name used on the command line: `repeat`, `mirror`, `clamp`, `border`.
    pub fn name(self) -> &'static str {
        match self {
            Wrap::Repeat => "repeat",
            Wrap::Mirror => "mirror",
            Wrap::Clamp => "clamp",
            Wrap::Border => "border",
        }
    }
}

impl Filter {
    /// Every filter, in discriminant order.
    pub const ALL: [Filter; 5] = [
        Filter::Nearest,
        Filter::Linear,
        Filter::CubicBSpline,
        Filter::CatmullRom,
        Filter::CubicA75,
    ];

    /// The filters of a hardware texture unit, nearest and linear: the only ones of the 1D,
    /// mip-mapped, cube and sphere-map lookups (and of the mip filter).
    pub const HARDWARE: [Filter; 2] = [Filter::Nearest, Filter::Linear];

    /// The cubic filters (2D and 3D lookups).
    pub const CUBIC: [Filter; 3] = [Filter::CubicBSpline, Filter::CatmullRom, Filter::CubicA75];

    /// The name used on the command line: `nearest`, `linear`, `cubic-bspline`,
    /// `catmull-rom`, `cubic-a75`.
    pub fn name(self) -> &'static str {
        match self {
            Filter::Nearest => "nearest",
            Filter::Linear => "linear",
            Filter::CubicBSpline => "cubic-bspline",
            Filter::CatmullRom => "catmull-rom",
            Filter::CubicA75 => "cubic-a75",
        }
    }

    /// True for the three cubic filters.
    pub fn is_cubic(self) -> bool {
        Filter::CUBIC.contains(&self)
    }

    /// [`Error::BadSampler`] for a cubic filter in a lookup (`what`) that has nearest and
    /// linear only.
    pub(crate) fn hardware_only(self, what: &'static str) -> Result<(), Error> {
        if self.is_cubic() {
            return Err(Error::BadSampler(SamplerProblem::CubicFilter {
                lookup: what,
                filter: self,
            }));
        }
        Ok(())
    }
}

impl std::str::FromStr for Wrap {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Wrap::ALL
            .into_iter()
            .find(|w| w.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "wrap mode",
                got: s.to_string(),
                expected: "repeat, mirror, clamp or border",
            })
    }
}

impl std::str::FromStr for Filter {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Filter::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "filter",
                got: s.to_string(),
                expected: "nearest, linear, cubic-bspline, catmull-rom or cubic-a75",
            })
    }
}

/// How queries read a texture.
///
/// Every query `q` is handled the same way on both backends:
/// 1. Subnormal coordinates and `-0.0` are read as `+0.0`.
/// 2. If a [`matrix`](Sampler::matrix) is set, `q` becomes `M * (q, 1)` (then step 1 again).
/// 3. A coordinate that is NaN or ±Inf (before or after the matrix) makes the result the
///    [`border`](Sampler::border) color, in every wrap mode. Set the border to NaN to have NaN
///    queries come back as NaN.
/// 4. Whole periods are taken off for repeat (period 1) and mirror (period 2), exactly; then
///    the texel position is exact: the index and the fraction (29 bits, from which the weight
///    is rounded to [`weight_bits`](Sampler::weight_bits)) of the real number `u * n - 0.5`
///    (linear) or `u * n` (nearest), computed in integers; then the integer indices are wrapped.
///
/// ```
/// use texsample::{Filter, Sampler, Wrap};
/// let s = Sampler::new(Filter::Linear, Wrap::Clamp).with_wrap_v(Wrap::Repeat);
/// assert_eq!(s.wrap_u, Wrap::Clamp);
/// assert_eq!(s.wrap_v, Wrap::Repeat);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler {
    /// Nearest, linear or one of the cubic filters.
    pub filter: Filter,
    /// Wrap mode across the width (u).
    pub wrap_u: Wrap,
    /// Wrap mode across the height (v).
    pub wrap_v: Wrap,
    /// The color of texels outside the texture under [`Wrap::Border`], and the result of a
    /// non-finite query. Not quantized, whatever the texture's format.
    pub border: Vec4,
    /// Optional affine texture matrix applied to every query first. Its bottom row must be
    /// `(0, 0, 1)` and its entries finite.
    pub matrix: Option<Mat3>,
    /// Fraction bits kept in linear-filter weights, 1 to 24 (default 24: f32's full precision).
    /// 8 emulates hardware texture units (NVIDIA documents 8 fraction bits; D3D requires at
    /// least 8). The weight is rounded to the nearest multiple of 2^-bits. For the cubic
    /// filters it is `t` that is rounded, before the cubic weights are formed from it.
    pub weight_bits: u32,
}

impl Default for Sampler {
    fn default() -> Self {
        Sampler::new(Filter::Linear, Wrap::Repeat)
    }
}

impl Sampler {
    /// The most fraction bits a linear weight keeps (full f32 precision); 8 is what hardware
    /// samplers keep.
    pub const MAX_WEIGHT_BITS: u32 = 24;

    /// A sampler with one wrap mode on both axes, transparent black border, no matrix.
    pub fn new(filter: Filter, wrap: Wrap) -> Self {
        Sampler {
            filter,
            wrap_u: wrap,
            wrap_v: wrap,
            border: Vec4::ZERO,
            matrix: None,
            weight_bits: Sampler::MAX_WEIGHT_BITS,
        }
    }

    /// Sets the wrap mode across the width.
    pub fn with_wrap_u(mut self, wrap: Wrap) -> Self {
        self.wrap_u = wrap;
        self
    }

    /// Sets the wrap mode across the height.
    pub fn with_wrap_v(mut self, wrap: Wrap) -> Self {
        self.wrap_v = wrap;
        self
    }

    /// Sets the border color.
    pub fn with_border(mut self, border: Vec4) -> Self {
        self.border = border;
        self
    }

    /// Sets the affine texture matrix (checked when sampling).
    pub fn with_matrix(mut self, matrix: Mat3) -> Self {
        self.matrix = Some(matrix);
        self
    }

    /// Sets the fraction bits of linear-filter weights (1 to 24; checked when sampling).
    pub fn with_weight_bits(mut self, bits: u32) -> Self {
        self.weight_bits = bits;
        self
    }

    /// Checks the matrix (finite entries, affine bottom row) and the weight bits (1 to 24).
    pub fn validate(&self) -> Result<(), Error> {
        check_weight_bits(self.weight_bits)?;
        if let Some(m) = self.matrix {
            if !m.is_finite() {
                return Err(Error::BadMatrix(MatrixProblem::NotFinite { dims: 2 }));
            }
            let row = m.row(2);
            if row != glam::Vec3::new(0.0, 0.0, 1.0) {
                return Err(Error::BadMatrix(MatrixProblem::NotAffine {
                    dims: 2,
                    bottom_row: row.to_array().to_vec(),
                }));
            }
        }
        Ok(())
    }
}

fn check_weight_bits(bits: u32) -> Result<(), Error> {
    if !(1..=Sampler::MAX_WEIGHT_BITS).contains(&bits) {
        return Err(Error::BadSampler(SamplerProblem::WeightBits { got: bits }));
    }
    Ok(())
}

/// How queries read a 3D texture: a [`Sampler`] with a wrap mode per axis (u, v, w) and an
/// affine 4x4 texture matrix.
///
/// Every query is handled as in 2D (see [`Sampler`]): subnormals and `-0.0` read as `+0.0`, the
/// matrix maps `(q, 1)` first, a non-finite coordinate gives the border color, whole periods
/// come off exactly for repeat and mirror, positions are computed in fixed point. Linear is
/// trilinear: `lerp(bilerp(slice k0), bilerp(slice k0 + 1), c)` with the lecture's bilinear
/// weights in each slice and `lerp(a, b, c) = a + (b - a) c`, which is exact when `a = b`, so
/// a volume of depth 1 reads exactly as the 2D lookup of its slice (unless `wrap[2]` is border,
/// which blends the border in).
///
/// ```
/// use glam::{Mat4, Vec3};
/// use texsample::{Filter, Sampler3d, Wrap};
/// let s = Sampler3d::new(Filter::Linear, Wrap::Repeat)
///     .with_wrap(2, Wrap::Clamp)
///     .with_matrix(Mat4::from_scale(Vec3::splat(2.0)));
/// assert_eq!(s.wrap, [Wrap::Repeat, Wrap::Repeat, Wrap::Clamp]);
/// assert!(s.validate().is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler3d {
    /// Nearest, (tri)linear or one of the (tri)cubic filters.
    pub filter: Filter,
    /// Wrap modes across width (u), height (v) and depth (w).
    pub wrap: [Wrap; 3],
    /// The color outside the texture under [`Wrap::Border`], and of non-finite queries.
    pub border: Vec4,
    /// Optional affine texture matrix: bottom row `(0, 0, 0, 1)`, finite entries.
    pub matrix: Option<Mat4>,
    /// Fraction bits of the linear weights, 1 to 24 (see [`Sampler::weight_bits`]).
    pub weight_bits: u32,
}

impl Default for Sampler3d {
    fn default() -> Self {
        Sampler3d::new(Filter::Linear, Wrap::Repeat)
    }
}

impl Sampler3d {
    /// One wrap mode on all three axes, transparent black border, no matrix, full weights.
    pub fn new(filter: Filter, wrap: Wrap) -> Self {
        Sampler3d {
            filter,
            wrap: [wrap; 3],
            border: Vec4::ZERO,
            matrix: None,
            weight_bits: Sampler::MAX_WEIGHT_BITS,
        }
    }

    /// Sets the wrap mode of one axis (0 = u, 1 = v, 2 = w; larger values name w).
    pub fn with_wrap(mut self, axis: usize, wrap: Wrap) -> Self {
        self.wrap[axis.min(2)] = wrap;
        self
    }

    /// Sets the border color.
    pub fn with_border(mut self, border: Vec4) -> Self {
        self.border = border;
        self
    }

    /// Sets the affine texture matrix (checked when sampling).
    pub fn with_matrix(mut self, matrix: Mat4) -> Self {
        self.matrix = Some(matrix);
        self
    }

    /// Sets the fraction bits of the linear weights (1 to 24).
    pub fn with_weight_bits(mut self, bits: u32) -> Self {
        self.weight_bits = bits;
        self
    }

    /// Checks the matrix (finite, affine bottom row) and the weight bits.
    pub fn validate(&self) -> Result<(), Error> {
        check_weight_bits(self.weight_bits)?;
        if let Some(m) = self.matrix {
            if !m.is_finite() {
                return Err(Error::BadMatrix(MatrixProblem::NotFinite { dims: 3 }));
            }
            let row = m.row(3);
            if row != glam::Vec4::new(0.0, 0.0, 0.0, 1.0) {
                return Err(Error::BadMatrix(MatrixProblem::NotAffine {
                    dims: 3,
                    bottom_row: row.to_array().to_vec(),
                }));
            }
        }
        Ok(())
    }
}
