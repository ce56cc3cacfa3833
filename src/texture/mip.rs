//! Mip chains of 2D textures: the levels, each in the base's storage format.

use super::{Format, Texels, Texture2d};
use crate::kernels::mipmap2d::{level_count, level_size};
use crate::Error;
use glam::Vec4;

/// A 2D texture and its mip levels down to 1x1: level k is `max(1, w >> k) x max(1, h >> k)`
/// (Vulkan), in the base's storage format. Built by [`crate::Cpu::mip_chain_2d`] or
/// [`crate::Gpu::mip_chain_2d`] (the area-weighted box filter of
/// [`kernels::mipmap2d`](crate::kernels::mipmap2d), the same bits on both), or from the user's
/// own levels ([`MipChain2d::from_levels`]).
///
/// ```
/// use texsample::{Cpu, Texture2d};
/// let base = Texture2d::from_r32f(5, 2, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])?;
/// let chain = Cpu::new().mip_chain_2d(&base);
/// let sizes: Vec<_> = chain.levels().iter().map(|l| (l.width(), l.height())).collect();
/// assert_eq!(sizes, [(5, 2), (2, 1), (1, 1)]);
/// // Level 1, texel 0 covers source columns [0, 2.5) of both rows: (0 + 1 + 0.5 * 2 + 5 + 6 +
/// // 0.5 * 7) / 5.
/// let t = chain.levels()[1].texel(0, 0).unwrap().x;
/// assert!((t - 3.3).abs() < 1e-6);
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct MipChain2d {
    levels: Vec<Texture2d>,
}

impl MipChain2d {
    /// A chain from levels the user made: `levels[0]` is the base; every level must have the
    /// size its index gives and the base's format. Fewer levels than down to 1x1 are allowed
    /// (lookups then stop at the last one); more, or none, are an error.
    pub fn from_levels(levels: Vec<Texture2d>) -> Result<Self, Error> {
        let Some(base) = levels.first() else {
            return Err(Error::MipLevel {
                level: 0,
                expected: [1, 1],
                got: [0, 0],
                format: Format::Rgba32Float,
                got_format: Format::Rgba32Float,
            });
        };
        let (w, h, format) = (base.width(), base.height(), base.format());
        let full = level_count(w, h) as usize;
        for (k, l) in levels.iter().enumerate() {
            let expected = if k < full {
                [level_size(w, k as u32), level_size(h, k as u32)]
            } else {
                [0, 0]
            };
            if [l.width(), l.height()] != expected || l.format() != format {
                return Err(Error::MipLevel {
                    level: k,
                    expected,
                    got: [l.width(), l.height()],
                    format,
                    got_format: l.format(),
                });
            }
        }
        Ok(MipChain2d { levels })
    }

    /// The levels, the base first.
    pub fn levels(&self) -> &[Texture2d] {
        &self.levels
    }

    /// The base level.
    pub fn base(&self) -> &Texture2d {
        &self.levels[0]
    }

    /// Bytes of texel storage of all levels (about 4/3 of the base).
    pub fn bytes(&self) -> usize {
        self.levels.iter().map(|l| l.texels.as_bytes().len()).sum()
    }

    pub(crate) fn from_built(levels: Vec<Texture2d>) -> Self {
        MipChain2d { levels }
    }
}

/// An 8-bit unorm channel from a filtered f32 value: `floor(clamp(v, 0, 1) * 255 + 0.5)`, the
/// f32 operations in that order (a value exactly halfway rounds up; NaN gives 0).
pub(crate) fn quantize_unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as u8
}

impl Texture2d {
    /// A level of `format` from its filtered RGBA f32 values (row-major): float formats keep
    /// them (one-channel formats the red), 8-bit formats quantize with [`quantize_unorm8`].
    pub(crate) fn from_filtered(format: Format, width: u32, height: u32, v: &[Vec4]) -> Self {
        debug_assert_eq!(v.len(), width as usize * height as usize);
        let texels = match format {
            Format::Rgba32Float => Texels::rgba32f(v),
            Format::R32Float => Texels::R32F(super::texel_storage(v.iter().map(|c| c.x))),
            Format::R8Unorm => {
                Texels::R8(super::texel_storage(v.iter().map(|c| quantize_unorm8(c.x))))
            }
            Format::Rgba8Unorm => Texels::Rgba8(super::texel_storage(
                v.iter()
                    .map(|c| u32::from_le_bytes(c.to_array().map(quantize_unorm8))),
            )),
        };
        Texture2d::new(width, height, texels)
    }
}
