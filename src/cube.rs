//! Environment maps: which cube face a direction looks at and where on it, where a normal
//! looks up a sphere map, and where a direction falls on a latitude-longitude panorama.
//!
//! # Sphere maps
//! Inputs are normalized first (scaled by their largest component, then divided by the
//! length, so lengths from 1e-30 to 1e30 work). Parallel view (the lecture's form): the unit
//! normal n gives `uv = ((1 + nx)/2, (1 + ny)/2)`. View-dependent (OpenGL's `GL_SPHERE_MAP`): the
//! view direction v (eye to point) reflected about n, `r = v - 2 (n.v) n`,
//! `m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2)`, `uv = (rx/m + 1/2, ry/m + 1/2)`. Where `m = 0`
//! (`r = (0, 0, -1)`, the silhouette of a mirror ball seen head-on) and for zero or non-finite
//! inputs the result is `(0.5, 0.5)`, as Mesa's OpenGL returns. Both forms clamp uv to
//! `[0, 1]^2`, the square the map's disc lies in: rounding could otherwise leave it by an ulp
//! (a normalized component of `1 + 2^-23`, or `ry/m` just below `-1/2` near the rim; found by
//! the property test `tests/all/properties.rs`).
//!
//! # Cube maps
//!
//! Face selection follows the Vulkan specification's table (face order +X, -X, +Y, -Y, +Z, -Z;
//! `sc`, `tc`, `ma` as the specification gives them; `s = (sc/|ma| + 1)/2`,
//! `t = (tc/|ma| + 1)/2`). Ties between axes of equal magnitude go to z over y over x, as the
//! specification recommends and D3D requires, on both backends alike; a zero (or -0.0, or
//! subnormal) component counts as +0.0. The zero vector and any NaN or Inf component give
//! `face: None` with `s = t = 0.5`. Directions need no normalization: `(2, 0, 0)` and
//! `(1e-30, 0, 0)` select the same point.
//!
//! ```
//! use glam::Vec3;
//! use texsample::prelude::*;
//! use texsample::{CubeFace, Cpu};
//! let c = Cpu::new().cube_coords(&[Vec3::new(1.0, 1.0, 1.0), Vec3::new(-3.0, 0.0, 0.0), Vec3::ZERO])?;
//! assert_eq!((c[0].face, c[0].s, c[0].t), (Some(CubeFace::PosZ), 1.0, 0.0)); // a corner: z wins
//! assert_eq!((c[1].face, c[1].s, c[1].t), (Some(CubeFace::NegX), 0.5, 0.5)); // the face center
//! assert_eq!(c[2].face, None); // the zero vector looks nowhere
//! # Ok::<(), texsample::Error>(())
//! ```

//! # Latitude-longitude maps
//!
//! An equirectangular panorama (the HDRI format; 2:1 by convention, any size works): direction
//! `d` has `u = atan2(d.z, d.x) / (2 pi) + 1/2` and `v = acos(d.y / |d|) / pi` (v = 0 is the
//! image's first row, +y; the scene's sphere shape maps its surface the same way, so a
//! panorama on a sphere and the same panorama as an environment agree). uv is computed on the
//! host, once for both backends, in f64 from the f32 direction and rounded to f32 (GPUs'
//! atan2 and acos are not correctly rounded): `v` as `atan2(sqrt(x^2 + z^2), y) / pi`, equal
//! to the acos form but accurate near the poles, where `acos` of a rounded `y` loses half its
//! digits. Both are scale-free, so no normalization is needed and lengths from 1e-30 to 1e30
//! work; the result is within one f32 rounding (plus 1e-15) of the exact uv
//! ([`latlong_uv`]). Zero, NaN and infinite directions give NaN uv: the lookup's `none`
//! color. Subnormal components read as 0 (as everywhere in the library). At the poles
//! (`x = z = 0`) `u = 1/2`. The lookup is a 2D lookup with repeat in u (the seam at u = 0 is
//! filtered across) and clamp in v ([`Environments::sample_latlong`](crate::Environments::sample_latlong)).
//!
//! Mip-mapped ([`latlong_grads`]): a ray cone of spread angle `a` (radians) covers `a / pi` in
//! v and `a / (2 pi sin(theta))` in u at polar angle `theta` (a circle of latitude is
//! `2 pi sin(theta)` long), so the footprint's derivatives are `(du, 0)` and `(0, dv)` with
//! `du = min(a / (2 pi sin(theta)), 1)` (at most one turn); the footprint widens toward the
//! poles as the mapping stretches, which an anisotropic lookup follows along u.
//!
//! ```
//! use glam::Vec3;
//! use texsample::cube::latlong_uv;
//! assert_eq!(latlong_uv(Vec3::new(-1.0, 0.0, 0.0)).to_array(), [1.0, 0.5]); // the seam (+pi)
//! assert_eq!(latlong_uv(Vec3::new(0.0, 0.0, 3.0)).to_array(), [0.75, 0.5]);
//! assert_eq!(latlong_uv(Vec3::Y).to_array(), [0.5, 0.0]); // the north pole: the first row
//! assert!(latlong_uv(Vec3::ZERO).is_nan()); // looks nowhere: the none color
//! ```

/// A direction's component in f64, subnormals read as 0 (signed zeros kept: the seam's side).
fn wide(c: f32) -> f64 {
    if c.is_subnormal() {
        0.0
    } else {
        c as f64
    }
}

/// Lat-long uv of a direction (see the [module](self) notes): `(atan2(z, x) / (2 pi) + 1/2,
/// atan2(sqrt(x^2 + z^2), y) / pi)` in f64, rounded to f32; NaN for zero, NaN or infinite
/// directions.
pub fn latlong_uv(d: glam::Vec3) -> glam::Vec2 {
    let (x, y, zc) = (wide(d.x), wide(d.y), wide(d.z));
    if !(x.is_finite() && y.is_finite() && zc.is_finite()) || (x == 0.0 && y == 0.0 && zc == 0.0) {
        return glam::Vec2::NAN;
    }
    use std::f64::consts::{PI, TAU};
    let u = zc.atan2(x) / TAU + 0.5;
    let v = x.hypot(zc).atan2(y) / PI;
    glam::Vec2::new(u as f32, v as f32)
}

/// The screen-space derivatives of a lat-long lookup for a ray cone of spread angle `spread`
/// (radians) along direction `d`: `((du, 0), (0, dv))` as the [module](self) notes give them,
/// for [`crate::GradQuery`]. A NaN direction or spread gives NaN derivatives (lod 0).
pub fn latlong_grads(d: glam::Vec3, spread: f32) -> (glam::Vec2, glam::Vec2) {
    let (x, y, zc, a) = (wide(d.x), wide(d.y), wide(d.z), (spread as f64).abs());
    let r = x.hypot(zc);
    let len = r.hypot(y);
    use std::f64::consts::{PI, TAU};
    let dv = a / PI;
    // sin(theta) = r / |d|; at the pole the whole row is one point: one turn (none for a
    // zero spread).
    let du = if r > 0.0 {
        (a * len / (TAU * r)).min(1.0)
    } else if a > 0.0 {
        1.0
    } else {
        0.0
    };
    let du = if a.is_nan() || !len.is_finite() || len == 0.0 {
        f64::NAN
    } else {
        du
    };
    (
        glam::Vec2::new(du as f32, 0.0),
        glam::Vec2::new(0.0, dv as f32),
    )
}

/// A cube face, in the Vulkan layer order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum CubeFace {
    /// Layer 0, major axis +x.
    PosX = 0,
    /// Layer 1, major axis -x.
    NegX = 1,
    /// Layer 2, major axis +y.
    PosY = 2,
    /// Layer 3, major axis -y.
    NegY = 3,
    /// Layer 4, major axis +z.
    PosZ = 4,
    /// Layer 5, major axis -z.
    NegZ = 5,
}

impl CubeFace {
    /// All faces, in layer order.
    pub const ALL: [CubeFace; 6] = [
        CubeFace::PosX,
        CubeFace::NegX,
        CubeFace::PosY,
        CubeFace::NegY,
        CubeFace::PosZ,
        CubeFace::NegZ,
    ];

    /// From a layer index; `None` for anything but 0 to 5.
    pub fn from_layer(i: u32) -> Option<CubeFace> {
        CubeFace::ALL.get(i as usize).copied()
    }
}

/// Where a direction meets the cube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeCoord {
    /// The face, or `None` for the zero vector and non-finite directions.
    pub face: Option<CubeFace>,
    /// Face coordinate along sc, in [0, 1].
    pub s: f32,
    /// Face coordinate along tc, in [0, 1].
    pub t: f32,
}

/// Six square faces of one size and format, in the Vulkan layer order (+X, -X, +Y, -Y, +Z, -Z).
/// Cloning is cheap.
#[derive(Clone, Debug)]
pub struct TextureCube {
    faces: [crate::Texture2d; 6],
}

impl TextureCube {
    /// From six faces; they must be square, of one size and of one format.
    pub fn from_faces(faces: [crate::Texture2d; 6]) -> Result<Self, crate::Error> {
        let (w, f) = (faces[0].width(), faces[0].format());
        for (i, t) in faces.iter().enumerate() {
            if t.width() != t.height() {
                return Err(crate::Error::BadTexture(
                    crate::TextureProblem::FaceNotSquare {
                        face: i,
                        width: t.width(),
                        height: t.height(),
                    },
                ));
            }
            if t.width() != w || t.format() != f {
                return Err(crate::Error::BadTexture(
                    crate::TextureProblem::FacesDiffer {
                        face: i,
                        side: t.width(),
                        format: t.format(),
                        first_side: w,
                        first_format: f,
                    },
                ));
            }
        }
        Ok(TextureCube { faces })
    }

    /// A cube map of `size x size` rgba32float faces resampled from a latitude-longitude
    /// panorama (see the [module](self) notes), for what reads environments as cubes: the scene
    /// renderer's background, mirrors and prefiltered rough reflections. Each face texel is the
    /// mean of `k x k` bilinear lookups of the panorama (repeat in u, clamp in v) at evenly
    /// spaced points of the texel, `k = ceil(width / (4 size))` up to 8 (a face texel spans
    /// about `width / (4 size)` panorama texels along the equator), computed in f64
    /// ([`crate::reference::sample_latlong`]) and rounded once. The resampling's error against
    /// the panorama looked up directly is measured in `tests/all/latlong.rs`.
    ///
    /// ```
    /// use texsample::{Texture2d, TextureCube};
    /// let pano = Texture2d::from_r32f(8, 4, &[0.25; 32])?;
    /// let cube = TextureCube::from_latlong(&pano, 4)?;
    /// assert_eq!((cube.size(), cube.format().name()), (4, "rgba32float"));
    /// # Ok::<(), texsample::Error>(())
    /// ```
    pub fn from_latlong(pano: &crate::Texture2d, size: u32) -> Result<Self, crate::Error> {
        use rayon::prelude::*;
        crate::texture::check_size(size, size, 1, 1, size as usize * size as usize)?;
        let k = pano.width().div_ceil(4 * size).clamp(1, 8);
        let n = size as f64;
        let face = |f: u32| -> Result<crate::Texture2d, crate::Error> {
            let texels: Vec<glam::Vec4> = (0..size * size)
                .into_par_iter()
                .map(|i| {
                    let (x, y) = ((i % size) as f64, (i / size) as f64);
                    let mut sum = glam::DVec4::ZERO;
                    for a in 0..k {
                        for b in 0..k {
                            let s = (x + (a as f64 + 0.5) / k as f64) / n * 2.0 - 1.0;
                            let t = (y + (b as f64 + 0.5) / k as f64) / n * 2.0 - 1.0;
                            let d = crate::conventions::face_dir(f, s, t).as_vec3();
                            sum += crate::reference::sample_latlong(
                                pano,
                                crate::Filter::Linear,
                                glam::Vec4::ZERO,
                                d,
                            );
                        }
                    }
                    (sum / (k * k) as f64).as_vec4()
                })
                .collect();
            crate::Texture2d::from_rgba32f(size, size, &texels)
        };
        TextureCube::from_faces([face(0)?, face(1)?, face(2)?, face(3)?, face(4)?, face(5)?])
    }

    /// From one image in the horizontal-cross layout, 4 faces wide and 3 tall:
    ///
    /// ```text
    ///        +Y
    ///   -X   +Z   +X   -Z
    ///        -Y
    /// ```
    ///
    /// With the Vulkan face orientations (s right, t down in every face image) the faces sit in
    /// the cross unrotated: each shares its edges with its neighbours in the picture.
    pub fn from_cross(img: &crate::Texture2d) -> Result<Self, crate::Error> {
        let (w, h) = (img.width(), img.height());
        if w % 4 != 0 || h % 3 != 0 || w / 4 != h / 3 || w == 0 {
            return Err(crate::Error::BadTexture(crate::TextureProblem::CrossSize {
                width: w,
                height: h,
            }));
        }
        let n = w / 4;
        // (column, row) of +X, -X, +Y, -Y, +Z, -Z.
        let cells = [(2u32, 1u32), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];
        let bytes = img.as_bytes();
        let tb = img.format().texel_bytes();
        let faces: Vec<crate::Texture2d> = cells
            .iter()
            .map(|&(c, r)| {
                let mut face = Vec::with_capacity((n * n) as usize * tb);
                for y in 0..n {
                    let start = (((r * n + y) * w + c * n) as usize) * tb;
                    face.extend_from_slice(&bytes[start..start + n as usize * tb]);
                }
                crate::Texture2d::from_bytes(n, n, img.format(), &face)
            })
            .collect::<Result<_, _>>()?;
        TextureCube::from_faces(faces.try_into().expect("six faces"))
    }

    /// Texels per face side.
    pub fn size(&self) -> u32 {
        self.faces[0].width()
    }

    /// Storage format of every face.
    pub fn format(&self) -> crate::Format {
        self.faces[0].format()
    }

    /// One face.
    pub fn face(&self, f: CubeFace) -> &crate::Texture2d {
        &self.faces[f as usize]
    }

    pub(crate) fn faces_raw(&self) -> &[crate::Texture2d; 6] {
        &self.faces
    }
}
