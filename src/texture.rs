//! 2D textures held in host memory, in the formats both backends read.

use crate::Error;
use glam::Vec4;
use std::path::Path;
use std::sync::Arc;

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
}

impl Format {
    /// All formats.
    pub const ALL: [Format; 3] = [Format::Rgba8Unorm, Format::Rgba32Float, Format::R32Float];

    /// Channels in a sampled result: 4, or 1 for [`Format::R32Float`].
    pub fn channels(self) -> usize {
        match self {
            Format::Rgba8Unorm | Format::Rgba32Float => 4,
            Format::R32Float => 1,
        }
    }

    /// Bytes per stored texel.
    pub fn texel_bytes(self) -> usize {
        match self {
            Format::Rgba8Unorm | Format::R32Float => 4,
            Format::Rgba32Float => 16,
        }
    }

    /// Lower-case name, as in WebGPU: `rgba8unorm`, `rgba32float`, `r32float`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Rgba8Unorm => "rgba8unorm",
            Format::Rgba32Float => "rgba32float",
            Format::R32Float => "r32float",
        }
    }
}

/// Texel storage, row-major, first row (v = 0) first.
#[derive(Clone, Debug)]
pub(crate) enum Texels {
    Rgba8(Arc<[u32]>),
    Rgba32F(Arc<[Vec4]>),
    R32F(Arc<[f32]>),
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

fn check_size(width: u32, height: u32, channels: usize, got: usize) -> Result<(), Error> {
    if width == 0 || height == 0 {
        return Err(Error::ZeroSize { width, height });
    }
    if width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE {
        return Err(Error::TooLarge {
            width,
            height,
            max: MAX_TEXTURE_SIZE,
            limit: "texsample",
        });
    }
    let expected = width as usize * height as usize * channels;
    if got != expected {
        return Err(Error::DataLength {
            width,
            height,
            channels,
            expected,
            got,
        });
    }
    Ok(())
}

impl Texture2d {
    /// From 8-bit RGBA bytes, 4 per texel, row-major.
    pub fn from_rgba8(width: u32, height: u32, bytes: &[u8]) -> Result<Self, Error> {
        check_size(width, height, 4, bytes.len())?;
        let texels = texel_storage(
            bytes
                .chunks_exact(4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
        Ok(Texture2d {
            width,
            height,
            texels: Texels::Rgba8(texels),
        })
    }

    /// From packed 8-bit RGBA texels, one `u32` per texel, red in the low byte.
    pub fn from_rgba8_packed(width: u32, height: u32, texels: Vec<u32>) -> Result<Self, Error> {
        check_size(width, height, 1, texels.len())?;
        Ok(Texture2d {
            width,
            height,
            texels: Texels::Rgba8(texel_storage(texels.into_iter())),
        })
    }

    /// From the stored bytes of a format (as [`Texture2d::as_bytes`] gives them), row-major.
    pub fn from_bytes(
        width: u32,
        height: u32,
        format: Format,
        bytes: &[u8],
    ) -> Result<Self, Error> {
        check_size(width, height, format.texel_bytes(), bytes.len())?;
        let words = bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        Ok(match format {
            Format::Rgba8Unorm => Texture2d::from_rgba8_packed(width, height, words.collect())?,
            Format::R32Float => Texture2d::from_r32f(
                width,
                height,
                &words.map(f32::from_bits).collect::<Vec<_>>(),
            )?,
            Format::Rgba32Float => {
                let v: Vec<f32> = words.map(f32::from_bits).collect();
                Texture2d::from_rgba32f_flat(width, height, &v)?
            }
        })
    }

    /// From RGBA f32 texels, row-major.
    pub fn from_rgba32f(width: u32, height: u32, texels: &[Vec4]) -> Result<Self, Error> {
        check_size(width, height, 1, texels.len())?;
        Ok(Texture2d {
            width,
            height,
            texels: Texels::Rgba32F(texel_storage(texels.iter().copied())),
        })
    }

    /// From interleaved RGBA f32 values, 4 per texel, row-major.
    pub fn from_rgba32f_flat(width: u32, height: u32, values: &[f32]) -> Result<Self, Error> {
        check_size(width, height, 4, values.len())?;
        let texels = texel_storage(values.chunks_exact(4).map(Vec4::from_slice));
        Ok(Texture2d {
            width,
            height,
            texels: Texels::Rgba32F(texels),
        })
    }

    /// From single-channel f32 texels, row-major.
    pub fn from_r32f(width: u32, height: u32, texels: &[f32]) -> Result<Self, Error> {
        check_size(width, height, 1, texels.len())?;
        Ok(Texture2d {
            width,
            height,
            texels: Texels::R32F(texel_storage(texels.iter().copied())),
        })
    }

    /// From a decoded image. 8-bit images (PNG, JPEG; gray, gray+alpha, RGB, RGBA) become
    /// [`Format::Rgba8Unorm`], their bytes kept as they are (sRGB-encoded values are not
    /// linearized); 16-bit images become [`Format::Rgba32Float`] (value / 65535); float images
    /// (Radiance HDR, OpenEXR) become [`Format::Rgba32Float`]. Missing channels follow the
    /// usual rules: gray is copied to r, g, b; alpha is 1.
    pub fn from_image(img: &image::DynamicImage) -> Result<Self, Error> {
        use image::DynamicImage as D;
        match img {
            D::ImageLuma8(_) | D::ImageLumaA8(_) | D::ImageRgb8(_) | D::ImageRgba8(_) => {
                let rgba = img.to_rgba8();
                Texture2d::from_rgba8(rgba.width(), rgba.height(), rgba.as_raw())
            }
            _ => {
                let rgba = img.to_rgba32f();
                Texture2d::from_rgba32f_flat(rgba.width(), rgba.height(), rgba.as_raw())
            }
        }
    }

    /// Reads an image file (png, jpg, hdr, exr) with [`Texture2d::from_image`].
    pub fn open(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        let img = image::open(path).map_err(|e| {
            Error::Image(format!(
                "cannot read '{}': {e}; give a png, jpg, hdr or exr file",
                path.display()
            ))
        })?;
        Texture2d::from_image(&img)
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
        match self.texels {
            Texels::Rgba8(_) => Format::Rgba8Unorm,
            Texels::Rgba32F(_) => Format::Rgba32Float,
            Texels::R32F(_) => Format::R32Float,
        }
    }

    /// The texel at column `x`, row `y`, as RGBA f32 (single-channel: `(r, 0, 0, 1)`), unpacked
    /// as the kernels do; `None` outside the texture.
    pub fn texel(&self, x: u32, y: u32) -> Option<Vec4> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = y as usize * self.width as usize + x as usize;
        Some(match &self.texels {
            Texels::Rgba8(t) => crate::cpu::common::unpack_rgba8(t[i]),
            Texels::Rgba32F(t) => t[i],
            Texels::R32F(t) => Vec4::new(t[i], 0.0, 0.0, 1.0),
        })
    }

    /// The stored texels as bytes, row-major (what the GPU uploads).
    pub fn as_bytes(&self) -> &[u8] {
        match &self.texels {
            Texels::Rgba8(t) => bytemuck::cast_slice(t),
            Texels::Rgba32F(t) => bytemuck::cast_slice(t),
            Texels::R32F(t) => bytemuck::cast_slice(t),
        }
    }
}
