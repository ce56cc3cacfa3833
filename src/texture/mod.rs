//! 2D textures held in host memory, in the formats both backends read.

use crate::{Error, TextureProblem};
use glam::Vec4;
use std::path::Path;
use std::sync::Arc;

mod mip;
mod volume;
pub use mip::{MipChain2d, MipChain3d, MipChainCube};
pub use volume::{Texture1d, Texture3d};

/// The largest width or height this library accepts (2^15). The fixed-point texel arithmetic
/// in `kernels/common.wgsl` is exact up to this size. A GPU may allow less: see
/// [`Gpu::max_texture_size`](crate::Gpu::max_texture_size).
pub const MAX_TEXTURE_SIZE: u32 = 1 << 15;

/// How texels are stored. The kernels always compute in f32.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Four 8-bit unsigned normalized channels, kept packed in one `u32` per texel (red in the
    /// low byte), unpacked in the kernel as `byte * (1/255)`. 4 bytes a texel.
    Rgba8Unorm,
    /// Four f32 channels. 16 bytes a texel.
    Rgba32Float,
    /// One f32 channel. 4 bytes a texel; results have one channel.
    R32Float,
    /// Four 8-bit channels, packed as [`Format::Rgba8Unorm`], whose red, green and blue are
    /// sRGB-encoded: each decoded to linear by the exact sRGB transfer function (a 256-entry
    /// f32 table, [`crate::conventions::SRGB_DECODE_BITS`], the same bits on both backends)
    /// before filtering, as the Vulkan specification requires of `_SRGB` formats; alpha is
    /// linear. What 8-bit color images are (PNG, JPEG): [`Texture2d::open`] reads them so.
    /// 4 bytes a texel.
    Rgba8UnormSrgb,
    /// One 8-bit unsigned normalized channel (grayscale images, masks), unpacked in the kernel
    /// as `byte * (1/255)` like each channel of [`Format::Rgba8Unorm`]. 1 byte a texel; results
    /// have one channel.
    R8Unorm,
    /// Four IEEE 754 half-precision channels (binary16: 11 significant bits, largest finite
    /// 65504), read exactly as f32 by the kernels. Values are rounded to nearest, ties to even,
    /// when the texture is made (beyond 65504: infinity). 8 bytes a texel.
    Rgba16Float,
}

impl Format {
    /// All formats.
    pub const ALL: [Format; 6] = [
        Format::Rgba8Unorm,
        Format::Rgba8UnormSrgb,
        Format::Rgba32Float,
        Format::R32Float,
        Format::R8Unorm,
        Format::Rgba16Float,
    ];

    /// Channels in a sampled result: 4, or 1 for [`Format::R32Float`] and [`Format::R8Unorm`].
    pub fn channels(self) -> usize {
        match self {
            Format::Rgba8Unorm
            | Format::Rgba8UnormSrgb
            | Format::Rgba32Float
            | Format::Rgba16Float => 4,
            Format::R32Float | Format::R8Unorm => 1,
        }
    }

    /// Bytes per stored texel.
    pub fn texel_bytes(self) -> usize {
        match self {
            Format::Rgba8Unorm | Format::Rgba8UnormSrgb | Format::R32Float => 4,
            Format::Rgba32Float => 16,
            Format::R8Unorm => 1,
            Format::Rgba16Float => 8,
        }
    }

    /// Lower-case name, as in WebGPU: `rgba8unorm`, `rgba8unorm-srgb`, `rgba32float`,
    /// `r32float`, `r8unorm`, `rgba16float`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Rgba8Unorm => "rgba8unorm",
            Format::Rgba8UnormSrgb => "rgba8unorm-srgb",
            Format::Rgba32Float => "rgba32float",
            Format::R32Float => "r32float",
            Format::R8Unorm => "r8unorm",
            Format::Rgba16Float => "rgba16float",
        }
    }
}

impl std::str::FromStr for Format {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "format",
                got: s.to_string(),
                expected:
                    "rgba8unorm, rgba8unorm-srgb, rgba32float, r32float, r8unorm or rgba16float",
            })
    }
}

/// How an 8-bit image's values are meant: what [`Texture2d::open_as`] and the `color` option of
/// scene textures and the command line take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "plan",
    derive(serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum ColorSpace {
    /// By what the file is: 8-bit color images sRGB, everything else linear.
    #[default]
    Auto,
    /// 8-bit images sRGB-encoded ([`Format::Rgba8UnormSrgb`]).
    Srgb,
    /// Values as stored ([`Format::Rgba8Unorm`] for 8-bit images).
    Linear,
}

impl std::str::FromStr for ColorSpace {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "auto" => Ok(ColorSpace::Auto),
            "srgb" => Ok(ColorSpace::Srgb),
            "linear" => Ok(ColorSpace::Linear),
            _ => Err(Error::UnknownName {
                what: "color space",
                got: s.to_string(),
                expected: "auto, srgb or linear",
            }),
        }
    }
}

/// Texel storage, row-major, first row (v = 0) first.
#[derive(Clone, Debug)]
pub(crate) enum Texels {
    Rgba8(Arc<[u32]>),
    /// Packed as `Rgba8`, red, green and blue sRGB-encoded.
    Srgba8(Arc<[u32]>),
    Rgba32F(Arc<[Vec4]>),
    R32F(Arc<[f32]>),
    R8(Arc<[u8]>),
    /// Four binary16 bit patterns a texel.
    Rgba16F(Arc<[[u16; 4]]>),
}

/// An f32 as binary16 bits, rounded to nearest, ties to even (IEEE 754; beyond 65504: infinity,
/// NaN stays NaN).
pub(crate) fn to_half(v: f32) -> u16 {
    half::f16::from_f32(v).to_bits()
}

/// A 2D texture in host memory. Cloning is cheap (the texels are shared).
///
/// ```
/// use texsample::{Format, Texture2d};
/// let t = Texture2d::from_rgba8(2, 1, &[255, 0, 0, 255, 0, 0, 255, 255])?;
/// assert_eq!((t.width(), t.height(), t.format()), (2, 1, Format::Rgba8Unorm));
/// assert!(Texture2d::from_r32f(0, 4, &[]).is_err()); // zero width: a typed error, no panic
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Texture2d {
    width: u32,
    height: u32,
    pub(crate) texels: Texels,
}

/// Texel storage: an `Arc<[T]>` filled from `src`. On Linux, storage of 2 MiB or more is
/// marked for transparent huge pages before it is first written, so that lookups all over a
/// large texture do not miss the TLB on every query (4 KiB pages: a 16 MiB texture spans 4096 of
/// them). It changes nothing but speed.
fn texel_storage<T: Copy>(src: impl ExactSizeIterator<Item = T>) -> Arc<[T]> {
    let mut arc: Arc<[std::mem::MaybeUninit<T>]> = Arc::new_uninit_slice(src.len());
    let slots = Arc::get_mut(&mut arc).expect("fresh Arc is unique");
    #[cfg(target_os = "linux")]
    {
        let bytes = std::mem::size_of_val(slots);
        if bytes >= 2 << 20 {
            let start = slots.as_mut_ptr() as usize;
            let aligned = (start + (2 << 20) - 1) & !((2 << 20) - 1);
            let end = (start + bytes) & !((2 << 20) - 1);
            if end > aligned {
                // SAFETY: the range lies inside our own allocation; MADV_HUGEPAGE is advice
                // only and never changes the memory's contents or validity.
                unsafe {
                    libc::madvise(
                        aligned as *mut libc::c_void,
                        end - aligned,
                        libc::MADV_HUGEPAGE,
                    );
                }
            }
        }
    }
    let mut n = 0;
    for (slot, v) in slots.iter_mut().zip(src) {
        slot.write(v);
        n += 1;
    }
    assert_eq!(n, slots.len(), "iterator shorter than its reported length");
    // SAFETY: every element was written above.
    unsafe { arc.assume_init() }
}

/// Checks the sides (1 to [`MAX_TEXTURE_SIZE`] each) and the data length
/// (`width * height * depth * per_texel`) of any texture, 1D (height = depth = 1), 2D (depth = 1)
/// or 3D.
pub(crate) fn check_size(
    width: u32,
    height: u32,
    depth: u32,
    per_texel: usize,
    got: usize,
) -> Result<(), Error> {
    if width == 0 || height == 0 || depth == 0 {
        return Err(Error::ZeroSize {
            width,
            height,
            depth,
        });
    }
    if width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE || depth > MAX_TEXTURE_SIZE {
        return Err(Error::TooLarge {
            width,
            height,
            depth,
            max: MAX_TEXTURE_SIZE,
            limit: "texsample",
        });
    }
    let expected = (width as usize)
        .checked_mul(height as usize)
        .and_then(|v| v.checked_mul(depth as usize))
        .and_then(|v| v.checked_mul(per_texel))
        .unwrap_or(usize::MAX);
    if got != expected {
        return Err(Error::DataLength {
            width,
            height,
            depth,
            channels: per_texel,
            expected,
            got,
        });
    }
    Ok(())
}

/// Texel storage from the inputs every texture constructor takes, already length-checked.
impl Texels {
    pub(crate) fn rgba8(bytes: &[u8]) -> Texels {
        Texels::Rgba8(texel_storage(
            bytes
                .chunks_exact(4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        ))
    }

    pub(crate) fn rgba8_packed(texels: Vec<u32>) -> Texels {
        Texels::Rgba8(texel_storage(texels.into_iter()))
    }

    pub(crate) fn rgba32f(texels: &[Vec4]) -> Texels {
        Texels::Rgba32F(texel_storage(texels.iter().copied()))
    }

    pub(crate) fn rgba32f_flat(values: &[f32]) -> Texels {
        Texels::Rgba32F(texel_storage(values.chunks_exact(4).map(Vec4::from_slice)))
    }

    pub(crate) fn r32f(texels: &[f32]) -> Texels {
        Texels::R32F(texel_storage(texels.iter().copied()))
    }

    pub(crate) fn r8(bytes: &[u8]) -> Texels {
        Texels::R8(texel_storage(bytes.iter().copied()))
    }

    pub(crate) fn rgba16f(texels: &[Vec4]) -> Texels {
        Texels::Rgba16F(texel_storage(
            texels.iter().map(|c| c.to_array().map(to_half)),
        ))
    }

    /// From the stored bytes of `format` (4-byte words, little-endian; bytes for r8unorm; 2-byte
    /// halves for rgba16float).
    pub(crate) fn from_bytes(format: Format, bytes: &[u8]) -> Texels {
        if format == Format::R8Unorm {
            return Texels::r8(bytes);
        }
        if format == Format::Rgba16Float {
            let h = |b: &[u8]| u16::from_le_bytes([b[0], b[1]]);
            return Texels::Rgba16F(texel_storage(
                bytes
                    .chunks_exact(8)
                    .map(|t| [h(&t[0..2]), h(&t[2..4]), h(&t[4..6]), h(&t[6..8])]),
            ));
        }
        let words = bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        match format {
            Format::Rgba8Unorm => Texels::rgba8_packed(words.collect()),
            Format::Rgba8UnormSrgb => Texels::Srgba8(texel_storage(words)),
            Format::R32Float => Texels::R32F(texel_storage(words.map(f32::from_bits))),
            Format::R8Unorm | Format::Rgba16Float => unreachable!("handled above"),
            Format::Rgba32Float => {
                let v: Vec<f32> = words.map(f32::from_bits).collect();
                Texels::rgba32f_flat(&v)
            }
        }
    }

    pub(crate) fn format(&self) -> Format {
        match self {
            Texels::Rgba8(_) => Format::Rgba8Unorm,
            Texels::Srgba8(_) => Format::Rgba8UnormSrgb,
            Texels::Rgba32F(_) => Format::Rgba32Float,
            Texels::R32F(_) => Format::R32Float,
            Texels::R8(_) => Format::R8Unorm,
            Texels::Rgba16F(_) => Format::Rgba16Float,
        }
    }

    /// Texel `i` (in storage order) as RGBA f32, unpacked as the kernels do.
    pub(crate) fn get(&self, i: usize) -> Vec4 {
        match self {
            Texels::Rgba8(t) => crate::conventions::unpack_rgba8(t[i]),
            Texels::Srgba8(t) => crate::conventions::unpack_srgba8(t[i]),
            Texels::Rgba32F(t) => t[i],
            Texels::R32F(t) => Vec4::new(t[i], 0.0, 0.0, 1.0),
            Texels::R8(t) => Vec4::new(crate::conventions::unpack_unorm8(t[i]), 0.0, 0.0, 1.0),
            Texels::Rgba16F(t) => crate::conventions::unpack_half4(t[i]),
        }
    }

    pub(crate) fn as_bytes(&self) -> &[u8] {
        match self {
            Texels::Rgba8(t) | Texels::Srgba8(t) => bytemuck::cast_slice(t),
            Texels::Rgba32F(t) => bytemuck::cast_slice(t),
            Texels::R32F(t) => bytemuck::cast_slice(t),
            Texels::R8(t) => t,
            Texels::Rgba16F(t) => bytemuck::cast_slice(t),
        }
    }
}

impl Texture2d {
    fn new(width: u32, height: u32, texels: Texels) -> Self {
        Texture2d {
            width,
            height,
            texels,
        }
    }

    /// From 8-bit RGBA bytes, 4 per texel, row-major.
    pub fn from_rgba8(width: u32, height: u32, bytes: &[u8]) -> Result<Self, Error> {
        check_size(width, height, 1, 4, bytes.len())?;
        Ok(Texture2d::new(width, height, Texels::rgba8(bytes)))
    }

    /// From 8-bit RGBA texels whose red, green and blue are sRGB-encoded (row-major, 4 bytes a
    /// texel), stored as [`Format::Rgba8UnormSrgb`]: sampled in linear light.
    ///
    /// ```
    /// use texsample::{Format, Texture2d};
    /// let t = Texture2d::from_srgba8(1, 1, &[188, 188, 188, 255])?;
    /// assert_eq!(t.format(), Format::Rgba8UnormSrgb);
    /// // sRGB 188 is about half the light of 255.
    /// assert!((t.texel(0, 0).unwrap().x - 0.5).abs() < 0.005);
    /// # Ok::<(), texsample::Error>(())
    /// ```
    pub fn from_srgba8(width: u32, height: u32, bytes: &[u8]) -> Result<Self, Error> {
        check_size(width, height, 1, 4, bytes.len())?;
        let texels = Texels::from_bytes(Format::Rgba8UnormSrgb, bytes);
        Ok(Texture2d::new(width, height, texels))
    }

    /// From packed 8-bit RGBA texels, one `u32` per texel, red in the low byte.
    pub fn from_rgba8_packed(width: u32, height: u32, texels: Vec<u32>) -> Result<Self, Error> {
        check_size(width, height, 1, 1, texels.len())?;
        Ok(Texture2d::new(width, height, Texels::rgba8_packed(texels)))
    }

    /// From the stored bytes of a format (as [`Texture2d::as_bytes`] gives them), row-major.
    pub fn from_bytes(
        width: u32,
        height: u32,
        format: Format,
        bytes: &[u8],
    ) -> Result<Self, Error> {
        check_size(width, height, 1, format.texel_bytes(), bytes.len())?;
        Ok(Texture2d::new(
            width,
            height,
            Texels::from_bytes(format, bytes),
        ))
    }

    /// From RGBA f32 texels, row-major.
    pub fn from_rgba32f(width: u32, height: u32, texels: &[Vec4]) -> Result<Self, Error> {
        check_size(width, height, 1, 1, texels.len())?;
        Ok(Texture2d::new(width, height, Texels::rgba32f(texels)))
    }

    /// From interleaved RGBA f32 values, 4 per texel, row-major.
    pub fn from_rgba32f_flat(width: u32, height: u32, values: &[f32]) -> Result<Self, Error> {
        check_size(width, height, 1, 4, values.len())?;
        Ok(Texture2d::new(width, height, Texels::rgba32f_flat(values)))
    }

    /// From RGBA f32 texels, row-major, stored as [`Format::Rgba16Float`]: each channel rounded
    /// to the nearest half (ties to even), half the memory of rgba32float.
    ///
    /// ```
    /// use glam::Vec4;
    /// use texsample::{Format, Texture2d};
    /// let t = Texture2d::from_rgba16f(1, 1, &[Vec4::new(0.1, 1.0, 65504.0, 1e6)])?;
    /// assert_eq!(t.format(), Format::Rgba16Float);
    /// let v = t.texel(0, 0).unwrap();
    /// assert_eq!(v.x, 0.0999755859375); // 0.1 to 11 significant bits
    /// assert_eq!((v.y, v.z, v.w), (1.0, 65504.0, f32::INFINITY));
    /// # Ok::<(), texsample::Error>(())
    /// ```
    pub fn from_rgba16f(width: u32, height: u32, texels: &[Vec4]) -> Result<Self, Error> {
        check_size(width, height, 1, 1, texels.len())?;
        Ok(Texture2d::new(width, height, Texels::rgba16f(texels)))
    }

    /// From single-channel f32 texels, row-major.
    pub fn from_r32f(width: u32, height: u32, texels: &[f32]) -> Result<Self, Error> {
        check_size(width, height, 1, 1, texels.len())?;
        Ok(Texture2d::new(width, height, Texels::r32f(texels)))
    }

    /// From single-channel 8-bit texels (a grayscale image), one byte each, row-major:
    /// [`Format::R8Unorm`], a quarter of the memory of the same values as r32float.
    ///
    /// ```
    /// use glam::Vec2;
    /// use texsample::prelude::*;
    /// use texsample::{Cpu, Filter, Sampler, Texture2d, Wrap};
    /// let gray = Texture2d::from_r8(2, 1, &[0, 255])?;
    /// let mut out = [0.0f32; 1]; // one channel a query
    /// let s = Sampler::new(Filter::Linear, Wrap::Clamp);
    /// Cpu::new().sample_2d_into(&gray, &s, &[Vec2::new(0.5, 0.5)], &mut out)?;
    /// assert_eq!(out[0], 0.5); // halfway between 0/255 and 255/255
    /// # Ok::<(), texsample::Error>(())
    /// ```
    pub fn from_r8(width: u32, height: u32, bytes: &[u8]) -> Result<Self, Error> {
        check_size(width, height, 1, 1, bytes.len())?;
        Ok(Texture2d::new(width, height, Texels::r8(bytes)))
    }

    /// From a decoded image, read by what it is ([`ColorSpace::Auto`]): 8-bit color images
    /// (RGB, RGBA: PNG, JPEG) become [`Format::Rgba8UnormSrgb`] (their bytes kept; decoded to
    /// linear light when sampled), 8-bit gray images (gray, gray + alpha: masks, height maps)
    /// [`Format::Rgba8Unorm`] (linear), 16-bit images [`Format::Rgba32Float`] (value / 65535,
    /// linear), float images (Radiance HDR, OpenEXR) [`Format::Rgba32Float`]. Missing channels
    /// follow the usual rules: gray is copied to r, g, b; alpha is 1.
    pub fn from_image(img: &image::DynamicImage) -> Result<Self, Error> {
        Texture2d::from_image_as(img, ColorSpace::Auto)
    }

    /// [`Texture2d::from_image`] with the color space given: `Srgb` reads any 8-bit image as
    /// [`Format::Rgba8UnormSrgb`], `Linear` as [`Format::Rgba8Unorm`] (the bytes as linear
    /// values); images of more than 8 bits are linear (`Srgb` on one is an error: decode it
    /// before).
    pub fn from_image_as(img: &image::DynamicImage, space: ColorSpace) -> Result<Self, Error> {
        Texture2d::from_image_named(img, space, || format!("an image of {:?}", img.color()))
    }

    fn from_image_named(
        img: &image::DynamicImage,
        space: ColorSpace,
        name: impl FnOnce() -> String,
    ) -> Result<Self, Error> {
        use image::DynamicImage as D;
        let color = matches!(img, D::ImageRgb8(_) | D::ImageRgba8(_));
        let eight = color || matches!(img, D::ImageLuma8(_) | D::ImageLumaA8(_));
        if !eight {
            if space == ColorSpace::Srgb {
                return Err(Error::BadTexture(TextureProblem::SrgbNotEightBit {
                    image: name(),
                }));
            }
            let rgba = img.to_rgba32f();
            return Texture2d::from_rgba32f_flat(rgba.width(), rgba.height(), rgba.as_raw());
        }
        let rgba = img.to_rgba8();
        let srgb = match space {
            ColorSpace::Auto => color,
            ColorSpace::Srgb => true,
            ColorSpace::Linear => false,
        };
        if srgb {
            Texture2d::from_srgba8(rgba.width(), rgba.height(), rgba.as_raw())
        } else {
            Texture2d::from_rgba8(rgba.width(), rgba.height(), rgba.as_raw())
        }
    }

    /// Reads an image file (png, jpg, hdr, exr) with [`Texture2d::from_image`]: 8-bit color
    /// images as sRGB.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, Error> {
        Texture2d::open_as(path, ColorSpace::Auto)
    }

    /// [`Texture2d::open`] with the color space given ([`Texture2d::from_image_as`]).
    pub fn open_as(path: impl AsRef<Path>, space: ColorSpace) -> Result<Self, Error> {
        let path = path.as_ref();
        let img = image::open(path).map_err(|e| {
            Error::image(
                format!(
                    "cannot read '{}' (give a png, jpg, hdr or exr file)",
                    path.display()
                ),
                e,
            )
        })?;
        Texture2d::from_image_named(&img, space, || format!("'{}'", path.display()))
    }

    /// Width in texels (along u).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels (along v).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Storage format.
    pub fn format(&self) -> Format {
        self.texels.format()
    }

    /// The texel at column `x`, row `y`, as RGBA f32 (single-channel: `(r, 0, 0, 1)`), unpacked
    /// as the kernels do; `None` outside the texture.
    pub fn texel(&self, x: u32, y: u32) -> Option<Vec4> {
        if x >= self.width || y >= self.height {
            return None;
        }
        Some(
            self.texels
                .get(y as usize * self.width as usize + x as usize),
        )
    }

    /// Every texel as RGBA f32 (one-channel formats as `(r, 0, 0, 1)`), row-major.
    #[cfg(feature = "plan")]
    pub(crate) fn texels_rgba(&self) -> Vec<Vec4> {
        let n = self.width as usize * self.height as usize;
        (0..n).map(|i| self.texels.get(i)).collect()
    }

    /// The same texture stored in `format` (its values rounded or quantized as the format's
    /// constructor does; a one-channel format keeps the red).
    #[cfg(feature = "plan")]
    pub(crate) fn to_format(&self, format: Format) -> Texture2d {
        Texture2d::from_filtered(format, self.width, self.height, &self.texels_rgba())
    }

    /// The stored texels as bytes, row-major (what the GPU uploads).
    pub fn as_bytes(&self) -> &[u8] {
        self.texels.as_bytes()
    }
}
