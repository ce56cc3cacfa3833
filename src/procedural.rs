//! Procedural textures: a formula evaluated per query point, no texture memory.
//!
//! Each kind maps a point `p` (model or texture space, any magnitude) to a color between
//! [`Procedural::dark`] and [`Procedural::bright`], with `s` the [`Procedural::frequency`]:
//!
//! - **Stripes** (the lecture's): `bright` where `sin(s x) > 0`, else `dark`, with `x` the
//!   coordinate along an axis (`x`, `y` or `z` of p) or a direction (`x = d . p`, d as given,
//!   its length scaling the frequency). Default colors (1, 1, 1, 1) and (0.1, 0.1, 0.1, 1).
//! - **Checker** (3D): `bright` where `floor(s px) + floor(s py) + floor(s pz)` is even, else
//!   `dark`: cubes of side 1/s, the one above the origin bright.
//! - **Noise** (value noise, the smooth one): `dark + (bright - dark) v(p)` with
//!   `v(p) = trilerp(L(i, j, k) at the 8 corners of the cell of s p; w(fx), w(fy), w(fz))`,
//!   where `(i, j, k) = floor(s p) mod 256` (period 256 cells on each axis), `f = s p - floor(s p)`,
//!   `w(t) = t^2 (3 - 2t)` (smoothstep: value and slope continuous across cells) and
//!   `L(i, j, k) = hash(i, j, k, seed) / 2^32` truncated to 24 bits, in [0, 1).
//!
//! **Exactness.** `sin(s x)` of a large argument is inaccurate on GPUs (WGSL promises 2^-11
//! absolute only on [-pi, pi]), and `floor(s * p)` of a rounded f32 product can land in the
//! wrong cell. The kernels never round the product: `s x` of two f32 is an exact 48-bit integer
//! times a power of two, and the stripe decision takes `floor(s x / pi) mod 2` from that
//! integer times a 128-bit window of 1/pi's bits (Payne-Hanek reduction, in u32 arithmetic), the
//! checker and noise cells and the noise fraction (to 2^-24 of a cell) from that integer
//! directly. So stripes and checker agree with the f64 reference (where `s x` is exact too) for
//! every finite input, on every device; noise differs only by f32 rounding in the blend. Along
//! a direction the dot product `d . p` is rounded in f32 first ((dx px + dy py) + dz pz, no fma):
//! the decision is exact for that x.
//!
//! **Ties and bad input.** `sin(s x) = 0` exactly only where `s x = 0` (pi is irrational):
//! that point is dark. A checker boundary belongs to the cell above it (floor). Subnormal
//! coordinates read as 0; a point with a NaN or infinite coordinate (or whose dot product
//! overflows) gives transparent black (0, 0, 0, 0).
//!
//! ```
//! use glam::Vec3;
//! use texsample::prelude::*;
//! use texsample::{Along, Cpu, Procedural};
//! let stripes = Procedural::stripes(1.0, Along::X);
//! let cpu = Cpu::new();
//! let c = cpu.procedural(&stripes, &[Vec3::new(1.0, 0.0, 0.0), Vec3::new(4.0, 0.0, 0.0), Vec3::new(1e6, 0.0, 0.0)])?;
//! assert_eq!(c[0].x, 1.0); // sin(1) > 0
//! assert_eq!(c[1].x, 0.1); // sin(4) < 0
//! assert_eq!(c[2].x, 0.1); // sin(1e6) = -0.35: exact at any size
//! # Ok::<(), texsample::Error>(())
//! ```

use crate::Error;
use crate::ProceduralProblem;
use glam::{Vec3, Vec4};

/// Which procedural texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum ProceduralKind {
    /// The lecture's stripes: bright where sin(s x) > 0.
    Stripes = 0,
    /// A 3D checkerboard of cubes of side 1/s.
    Checker = 1,
    /// Value noise with smoothstep blending, period 256 cells.
    Noise = 2,
}

impl ProceduralKind {
    /// All kinds.
    pub const ALL: [ProceduralKind; 3] = [
        ProceduralKind::Stripes,
        ProceduralKind::Checker,
        ProceduralKind::Noise,
    ];

    /// The name used on the command line: `stripes`, `checker`, `noise`.
    pub fn name(self) -> &'static str {
        match self {
            ProceduralKind::Stripes => "stripes",
            ProceduralKind::Checker => "checker",
            ProceduralKind::Noise => "noise",
        }
    }
}

impl std::str::FromStr for ProceduralKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        ProceduralKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "procedural kind",
                got: s.to_string(),
                expected: "stripes, checker or noise",
            })
    }
}

/// What the stripes' coordinate x is measured along.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Along {
    /// x = px.
    X,
    /// x = py.
    Y,
    /// x = pz.
    Z,
    /// x = d . p, rounded in f32.
    Direction(Vec3),
}

impl std::str::FromStr for Along {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "x" => Ok(Along::X),
            "y" => Ok(Along::Y),
            "z" => Ok(Along::Z),
            _ => Err(Error::UnknownName {
                what: "axis",
                got: s.to_string(),
                expected: "x, y or z",
            }),
        }
    }
}

/// A procedural texture (see the [module documentation](self) for the formulas).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Procedural {
    /// Which formula.
    pub kind: ProceduralKind,
    /// s: the stripes' angular frequency omega (period 2 pi / s), the checker's and the
    /// noise's cells per unit. Finite, nonzero and normal.
    pub frequency: f32,
    /// The stripes' coordinate (ignored by the other kinds).
    pub along: Along,
    /// The color where sin > 0, of even checker cells, and of noise value 1.
    pub bright: Vec4,
    /// The other color (noise value 0).
    pub dark: Vec4,
    /// The noise's seed (ignored by the other kinds).
    pub seed: u32,
}

impl Procedural {
    fn new(kind: ProceduralKind, frequency: f32) -> Self {
        Procedural {
            kind,
            frequency,
            along: Along::X,
            bright: Vec4::ONE,
            dark: Vec4::new(0.1, 0.1, 0.1, 1.0),
            seed: 0,
        }
    }

    /// The lecture's stripes: (1, 1, 1) where sin(omega x) > 0, else (0.1, 0.1, 0.1); alpha 1.
    pub fn stripes(omega: f32, along: Along) -> Self {
        Procedural {
            along,
            ..Procedural::new(ProceduralKind::Stripes, omega)
        }
    }

    /// A 3D checkerboard with `cells_per_unit` cells per unit length, white and 0.1 gray.
    pub fn checker(cells_per_unit: f32) -> Self {
        Procedural::new(ProceduralKind::Checker, cells_per_unit)
    }

    /// Value noise from black (0) to white (1), `cells_per_unit` lattice cells per unit.
    pub fn noise(cells_per_unit: f32, seed: u32) -> Self {
        Procedural {
            seed,
            dark: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..Procedural::new(ProceduralKind::Noise, cells_per_unit)
        }
    }

    /// Sets the two colors.
    pub fn with_colors(mut self, bright: Vec4, dark: Vec4) -> Self {
        self.bright = bright;
        self.dark = dark;
        self
    }

    /// Checks the frequency (finite, nonzero, normal) and the direction (finite, nonzero).
    pub fn validate(&self) -> Result<(), Error> {
        if !self.frequency.is_normal() {
            return Err(Error::BadProcedural(ProceduralProblem::Frequency {
                got: self.frequency,
            }));
        }
        if let Along::Direction(d) = self.along {
            if !d.is_finite() || d == Vec3::ZERO {
                return Err(Error::BadProcedural(ProceduralProblem::Direction {
                    got: d.to_array(),
                }));
            }
        }
        Ok(())
    }

    /// The kernel's AXIS override: 0, 1, 2 for x, y, z, 3 for a direction.
    pub(crate) fn axis_code(&self) -> u32 {
        match self.along {
            Along::X => 0,
            Along::Y => 1,
            Along::Z => 2,
            Along::Direction(_) => 3,
        }
    }

    /// The direction the kernel reads (zero unless along a direction).
    pub(crate) fn direction(&self) -> Vec3 {
        match self.along {
            Along::Direction(d) => d,
            _ => Vec3::ZERO,
        }
    }
}

/// The texel centers of a `size` grid over `bounds`, x fastest, then y, then z (the order of
/// [`crate::Texture3d`]'s texels): `min + (i + 0.5) / n * (max - min)` per axis, in f64, rounded.
pub(crate) fn texel_centers(size: [u32; 3], bounds: crate::Bounds) -> Vec<Vec3> {
    let axis = |a: usize| -> Vec<f32> {
        let (lo, hi) = (bounds.min[a] as f64, bounds.max[a] as f64);
        (0..size[a])
            .map(|i| (lo + (i as f64 + 0.5) / size[a] as f64 * (hi - lo)) as f32)
            .collect()
    };
    let (xs, ys, zs) = (axis(0), axis(1), axis(2));
    let mut out = Vec::with_capacity(xs.len() * ys.len() * zs.len());
    for &z in &zs {
        for &y in &ys {
            for &x in &xs {
                out.push(Vec3::new(x, y, z));
            }
        }
    }
    out
}

/// Packs evaluated colors into a volume of `format`: rgba32float as they are, rgba8unorm as
/// `round(clamp(c, 0, 1) * 255)`, rgba8unorm-srgb as the nearest sRGB code, r32float the red channel, r8unorm the red channel as rgba8's.
pub(crate) fn pack_volume(
    size: [u32; 3],
    format: crate::Format,
    colors: &[Vec4],
) -> Result<crate::Texture3d, Error> {
    let [w, h, d] = size;
    match format {
        crate::Format::Rgba32Float => crate::Texture3d::from_rgba32f(w, h, d, colors),
        crate::Format::Rgba16Float => crate::Texture3d::from_rgba16f(w, h, d, colors),
        crate::Format::R32Float => {
            let r: Vec<f32> = colors.iter().map(|c| c.x).collect();
            crate::Texture3d::from_r32f(w, h, d, &r)
        }
        crate::Format::Rgba8Unorm => {
            let b: Vec<u8> = colors
                .iter()
                .flat_map(|c| {
                    (c.clamp(Vec4::ZERO, Vec4::ONE) * 255.0)
                        .round()
                        .to_array()
                        .map(|v| v as u8)
                })
                .collect();
            crate::Texture3d::from_rgba8(w, h, d, &b)
        }
        // Encoded to the nearest sRGB code (the mip levels' rule).
        crate::Format::Rgba8UnormSrgb => Ok(crate::Texture3d::from_filtered(format, size, colors)),
        crate::Format::R8Unorm => {
            let b: Vec<u8> = colors
                .iter()
                .map(|c| (c.x.clamp(0.0, 1.0) * 255.0).round() as u8)
                .collect();
            crate::Texture3d::from_r8(w, h, d, &b)
        }
    }
}
