//! 1D and 3D textures in host memory: a 1D texture is a `width x 1` [`Texture2d`]; a volume
//! holds `depth` slices of the 2D layout, `z = 0` first.

use super::{check_size, Format, Texels, Texture2d};
use crate::Error;
use crate::TextureProblem;
use glam::Vec4;

/// A 1D texture in host memory: a row of texels, read with [`Sampler::filter`](crate::Sampler),
/// [`Sampler::wrap_u`](crate::Sampler), the border color and the weight bits (1D lookups take no
/// texture matrix). Held as a `width x 1` [`Texture2d`], so it shares its storage, its upload and
/// its texel loaders. Cloning is cheap.
///
/// ```
/// use texsample::prelude::*;
/// use texsample::{Cpu, Filter, Sampler, Texture1d, Wrap};
/// let ramp = Texture1d::from_r32f(4, &[0.0, 1.0, 2.0, 3.0])?;
/// let cpu = Cpu::new();
/// let out = cpu.sample_1d(&cpu.upload_1d(&ramp)?, &Sampler::new(Filter::Linear, Wrap::Clamp), &[0.5, 0.0])?;
/// assert_eq!(out[0].x, 1.5); // between the centers of texels 1 and 2
/// assert_eq!(out[1].x, 0.0); // clamped to the first texel
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Texture1d(pub(crate) Texture2d);

impl Texture1d {
    /// From 8-bit RGBA bytes, 4 per texel.
    pub fn from_rgba8(width: u32, bytes: &[u8]) -> Result<Self, Error> {
        Texture2d::from_rgba8(width, 1, bytes).map(Texture1d)
    }
    /// From packed 8-bit RGBA texels, red in the low byte.
    pub fn from_rgba8_packed(width: u32, texels: Vec<u32>) -> Result<Self, Error> {
        Texture2d::from_rgba8_packed(width, 1, texels).map(Texture1d)
    }
    /// From the stored bytes of a format.
    pub fn from_bytes(width: u32, format: Format, bytes: &[u8]) -> Result<Self, Error> {
        Texture2d::from_bytes(width, 1, format, bytes).map(Texture1d)
    }
    /// From RGBA f32 texels.
    pub fn from_rgba32f(width: u32, texels: &[Vec4]) -> Result<Self, Error> {
        Texture2d::from_rgba32f(width, 1, texels).map(Texture1d)
    }
    /// From RGBA f32 texels stored as [`crate::Format::Rgba16Float`] (rounded to nearest even).
    pub fn from_rgba16f(width: u32, texels: &[Vec4]) -> Result<Self, Error> {
        Texture2d::from_rgba16f(width, 1, texels).map(Texture1d)
    }
    /// From interleaved RGBA f32 values, 4 per texel.
    pub fn from_rgba32f_flat(width: u32, values: &[f32]) -> Result<Self, Error> {
        Texture2d::from_rgba32f_flat(width, 1, values).map(Texture1d)
    }
    /// From single-channel f32 texels.
    pub fn from_r32f(width: u32, texels: &[f32]) -> Result<Self, Error> {
        Texture2d::from_r32f(width, 1, texels).map(Texture1d)
    }
    /// From single-channel 8-bit texels ([`Format::R8Unorm`]).
    pub fn from_r8(width: u32, bytes: &[u8]) -> Result<Self, Error> {
        Texture2d::from_r8(width, 1, bytes).map(Texture1d)
    }
    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.0.width()
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.0.format()
    }
    /// Texel `x` as RGBA f32 (single-channel: `(r, 0, 0, 1)`); `None` outside.
    pub fn texel(&self, x: u32) -> Option<Vec4> {
        self.0.texel(x, 0)
    }
    /// The same texels as a `width x 1` 2D texture.
    pub fn as_2d(&self) -> &Texture2d {
        &self.0
    }
}

/// A 3D (volume) texture in host memory: `depth` slices of `width x height` texels, slice
/// `z = 0` first, each slice row-major (texel (x, y, z) at index `(z * height + y) * width + x`,
/// the layout of a C-ordered numpy array of shape (D, H, W, C)). Cloning is cheap.
///
/// ```
/// use glam::Vec3;
/// use texsample::prelude::*;
/// use texsample::{Cpu, Filter, Sampler3d, Texture3d, Wrap};
/// // 2x2x2 single-channel volume holding x + 2y + 4z at texel (x, y, z).
/// let v = Texture3d::from_r32f(2, 2, 2, &[0., 1., 2., 3., 4., 5., 6., 7.])?;
/// let cpu = Cpu::new();
/// let s = Sampler3d::new(Filter::Linear, Wrap::Clamp);
/// let out = cpu.sample_3d(&cpu.upload_3d(&v)?, &s, &[Vec3::splat(0.5), Vec3::splat(0.25)])?;
/// assert_eq!(out[0].x, 3.5); // the center: the mean of all eight
/// assert_eq!(out[1].x, 0.0); // texel (0, 0, 0)'s center
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Texture3d {
    width: u32,
    height: u32,
    depth: u32,
    pub(crate) texels: Texels,
}

impl Texture3d {
    pub(super) fn new(width: u32, height: u32, depth: u32, texels: Texels) -> Self {
        Texture3d {
            width,
            height,
            depth,
            texels,
        }
    }

    /// From 8-bit RGBA bytes, 4 per texel.
    pub fn from_rgba8(width: u32, height: u32, depth: u32, bytes: &[u8]) -> Result<Self, Error> {
        check_size(width, height, depth, 4, bytes.len())?;
        Ok(Texture3d::new(width, height, depth, Texels::rgba8(bytes)))
    }

    /// From packed 8-bit RGBA texels, one `u32` per texel, red in the low byte.
    pub fn from_rgba8_packed(
        width: u32,
        height: u32,
        depth: u32,
        texels: Vec<u32>,
    ) -> Result<Self, Error> {
        check_size(width, height, depth, 1, texels.len())?;
        Ok(Texture3d::new(
            width,
            height,
            depth,
            Texels::rgba8_packed(texels),
        ))
    }

    /// From the stored bytes of a format (as [`Texture3d::as_bytes`] gives them).
    pub fn from_bytes(
        width: u32,
        height: u32,
        depth: u32,
        format: Format,
        bytes: &[u8],
    ) -> Result<Self, Error> {
        check_size(width, height, depth, format.texel_bytes(), bytes.len())?;
        let t = Texels::from_bytes(format, bytes);
        Ok(Texture3d::new(width, height, depth, t))
    }

    /// From RGBA f32 texels.
    pub fn from_rgba32f(width: u32, height: u32, depth: u32, t: &[Vec4]) -> Result<Self, Error> {
        check_size(width, height, depth, 1, t.len())?;
        Ok(Texture3d::new(width, height, depth, Texels::rgba32f(t)))
    }

    /// From RGBA f32 texels stored as [`crate::Format::Rgba16Float`] (rounded to nearest even),
    /// (z * height + y) * width + x.
    pub fn from_rgba16f(width: u32, height: u32, depth: u32, t: &[Vec4]) -> Result<Self, Error> {
        check_size(width, height, depth, 1, t.len())?;
        Ok(Texture3d::new(width, height, depth, Texels::rgba16f(t)))
    }

    /// From interleaved RGBA f32 values, 4 per texel.
    pub fn from_rgba32f_flat(
        width: u32,
        height: u32,
        depth: u32,
        values: &[f32],
    ) -> Result<Self, Error> {
        check_size(width, height, depth, 4, values.len())?;
        Ok(Texture3d::new(
            width,
            height,
            depth,
            Texels::rgba32f_flat(values),
        ))
    }

    /// From single-channel f32 texels.
    pub fn from_r32f(width: u32, height: u32, depth: u32, t: &[f32]) -> Result<Self, Error> {
        check_size(width, height, depth, 1, t.len())?;
        Ok(Texture3d::new(width, height, depth, Texels::r32f(t)))
    }

    /// From single-channel 8-bit texels ([`Format::R8Unorm`]), (z * height + y) * width + x.
    pub fn from_r8(width: u32, height: u32, depth: u32, bytes: &[u8]) -> Result<Self, Error> {
        check_size(width, height, depth, 1, bytes.len())?;
        Ok(Texture3d::new(width, height, depth, Texels::r8(bytes)))
    }

    /// Stacks 2D slices (slice 0 at z = 0): all of one size and one format, else
    /// [`Error::BadTexture`].
    pub fn from_slices(slices: &[Texture2d]) -> Result<Self, Error> {
        let first = slices.first().ok_or(Error::ZeroSize {
            width: 1,
            height: 1,
            depth: 0,
        })?;
        let (w, h, f) = (first.width(), first.height(), first.format());
        if let Some((i, s)) = slices
            .iter()
            .enumerate()
            .find(|(_, s)| (s.width(), s.height(), s.format()) != (w, h, f))
        {
            return Err(Error::BadTexture(TextureProblem::SlicesDiffer {
                slice: i,
                size: [s.width(), s.height()],
                format: s.format(),
                first_size: [w, h],
                first_format: f,
            }));
        }
        let bytes: Vec<u8> = slices.iter().flat_map(|s| s.as_bytes()).copied().collect();
        let depth = u32::try_from(slices.len()).unwrap_or(u32::MAX);
        Texture3d::from_bytes(w, h, depth, f, &bytes)
    }

    /// Width in texels (along u, the x axis).
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels (along v, the y axis).
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Depth in texels (along w, the z axis).
    pub fn depth(&self) -> u32 {
        self.depth
    }
    /// Storage format.
    pub fn format(&self) -> Format {
        self.texels.format()
    }
    /// Texel (x, y, z) as RGBA f32 (single-channel: `(r, 0, 0, 1)`); `None` outside.
    pub fn texel(&self, x: u32, y: u32, z: u32) -> Option<Vec4> {
        if x >= self.width || y >= self.height || z >= self.depth {
            return None;
        }
        let (w, h) = (self.width as usize, self.height as usize);
        Some(
            self.texels
                .get((z as usize * h + y as usize) * w + x as usize),
        )
    }
    /// The stored texels as bytes (what the GPU uploads).
    pub fn as_bytes(&self) -> &[u8] {
        self.texels.as_bytes()
    }
}
