//! Mip chains of 2D, cube and 3D textures: the levels, each in the base's storage format.

use super::{Format, Texels, Texture2d, Texture3d};
use crate::conventions::{level_count, level_size};
use crate::{Error, TextureCube};
use glam::Vec4;

/// A 2D texture and its mip levels down to 1x1: level k is `max(1, w >> k) x max(1, h >> k)`
/// (Vulkan), in the base's storage format. Built by
/// [`MipChains::mip_chain_2d`](crate::MipChains::mip_chain_2d) on either backend (the
/// area-weighted box filter of [`kernels::mipmap2d`](crate::kernels::mipmap2d), the same bits
/// on both), or from the user's own levels ([`MipChain2d::from_levels`]).
///
/// ```
/// use texsample::prelude::*;
/// use texsample::{Cpu, Texture2d};
/// let base = Texture2d::from_r32f(5, 2, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])?;
/// let chain = Cpu::new().mip_chain_2d(&base)?;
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

/// A cube map and its mip levels down to 1x1 faces, each face filtered on its own (the 2D chain
/// of each face: a level's texels near a face edge average only that face's texels, so coarse
/// levels do not blend across edges; a lookup that should, blends at lookup time).
#[derive(Clone, Debug)]
pub struct MipChainCube {
    levels: Vec<TextureCube>,
}

/// A 3D texture and its mip levels down to 1x1x1: level k is `max(1, side >> k)` on each axis,
/// made by the box filter of [`kernels::mipmap3d`](crate::kernels::mipmap3d) (the 2D filter's
/// taps on all three axes), in the base's format.
#[derive(Clone, Debug)]
pub struct MipChain3d {
    levels: Vec<Texture3d>,
}

/// Checks user levels of sizes `sizes` (width, height, depth) and formats against a base's.
fn check_levels(sizes: &[([u32; 3], Format)]) -> Result<(), Error> {
    let Some(&(base, format)) = sizes.first() else {
        return Err(Error::MipLevel {
            level: 0,
            expected: [1, 1, 1],
            got: [0, 0, 0],
            format: Format::Rgba32Float,
            got_format: Format::Rgba32Float,
        });
    };
    let full = base.iter().map(|&s| level_count(s, 1)).max().unwrap_or(1) as usize;
    for (k, &(got, got_format)) in sizes.iter().enumerate() {
        let expected = if k < full {
            base.map(|s| level_size(s, k as u32))
        } else {
            [0, 0, 0]
        };
        if got != expected || got_format != format {
            return Err(Error::MipLevel {
                level: k,
                expected,
                got,
                format,
                got_format,
            });
        }
    }
    Ok(())
}

impl MipChain2d {
    /// A chain from levels the user made: `levels[0]` is the base; every level must have the
    /// size its index gives and the base's format. Fewer levels than down to 1x1 are allowed
    /// (lookups then stop at the last one); more, or none, are an error.
    pub fn from_levels(levels: Vec<Texture2d>) -> Result<Self, Error> {
        let sizes: Vec<_> = levels
            .iter()
            .map(|l| ([l.width(), l.height(), 1], l.format()))
            .collect();
        check_levels(&sizes)?;
        Ok(MipChain2d { levels })
    }

    /// The levels, the base first.
    pub fn levels(&self) -> &[Texture2d] {
        &self.levels
    }

    /// Bytes of texel storage of all levels (about 4/3 of the base).
    pub fn bytes(&self) -> usize {
        self.levels.iter().map(|l| l.texels.as_bytes().len()).sum()
    }

    pub(crate) fn from_built(levels: Vec<Texture2d>) -> Self {
        MipChain2d { levels }
    }
}

impl MipChainCube {
    /// A chain from cube maps the user made, the base first: sizes `max(1, size >> k)`, the
    /// base's format.
    pub fn from_levels(levels: Vec<TextureCube>) -> Result<Self, Error> {
        let sizes: Vec<_> = levels
            .iter()
            .map(|l| ([l.size(), l.size(), 1], l.format()))
            .collect();
        check_levels(&sizes)?;
        Ok(MipChainCube { levels })
    }

    /// The levels, the base first.
    pub fn levels(&self) -> &[TextureCube] {
        &self.levels
    }

    pub(crate) fn from_built(levels: Vec<TextureCube>) -> Self {
        MipChainCube { levels }
    }

    /// From the 2D chains of the six faces (+X, -X, +Y, -Y, +Z, -Z), of one length.
    pub(crate) fn from_faces(faces: [MipChain2d; 6]) -> Self {
        let levels = (0..faces[0].levels.len())
            .map(|k| {
                TextureCube::from_faces(std::array::from_fn(|f| faces[f].levels[k].clone()))
                    .expect("the faces' levels are square, of one size and format")
            })
            .collect();
        MipChainCube { levels }
    }
}

impl MipChain3d {
    /// A chain from volumes the user made, the base first: sizes `max(1, side >> k)` per axis,
    /// the base's format.
    pub fn from_levels(levels: Vec<Texture3d>) -> Result<Self, Error> {
        let sizes: Vec<_> = levels
            .iter()
            .map(|l| ([l.width(), l.height(), l.depth()], l.format()))
            .collect();
        check_levels(&sizes)?;
        Ok(MipChain3d { levels })
    }

    /// The levels, the base first.
    pub fn levels(&self) -> &[Texture3d] {
        &self.levels
    }

    pub(crate) fn from_built(levels: Vec<Texture3d>) -> Self {
        MipChain3d { levels }
    }
}

/// An 8-bit unorm channel from a filtered f32 value: `floor(clamp(v, 0, 1) * 255 + 0.5)`, the
/// f32 operations in that order (a value exactly halfway rounds up; NaN gives 0).
fn quantize_unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as u8
}

/// A level's storage from its filtered RGBA f32 values: f32 formats keep them (one-channel
/// formats the red), rgba16float rounds each to the nearest half (ties to even), 8-bit formats
/// quantize with [`quantize_unorm8`] (rgba8unorm-srgb's color channels to the nearest sRGB code,
/// [`crate::conventions::srgb_encode`]).
fn filtered_texels(format: Format, v: &[Vec4]) -> Texels {
    match format {
        Format::Rgba32Float => Texels::rgba32f(v),
        Format::Rgba16Float => Texels::rgba16f(v),
        Format::R32Float => Texels::R32F(super::texel_storage(v.iter().map(|c| c.x))),
        Format::R8Unorm => Texels::R8(super::texel_storage(v.iter().map(|c| quantize_unorm8(c.x)))),
        Format::Rgba8Unorm => Texels::Rgba8(super::texel_storage(
            v.iter()
                .map(|c| u32::from_le_bytes(c.to_array().map(quantize_unorm8))),
        )),
        // Filtered in linear light, encoded back: the nearest code (alpha linear).
        Format::Rgba8UnormSrgb => Texels::Srgba8(super::texel_storage(v.iter().map(|c| {
            use crate::conventions::srgb_encode;
            u32::from_le_bytes([
                srgb_encode(c.x),
                srgb_encode(c.y),
                srgb_encode(c.z),
                quantize_unorm8(c.w),
            ])
        }))),
    }
}

impl Texture2d {
    /// A level of `format` from its filtered RGBA f32 values (row-major).
    pub(crate) fn from_filtered(format: Format, width: u32, height: u32, v: &[Vec4]) -> Self {
        debug_assert_eq!(v.len(), width as usize * height as usize);
        Texture2d::new(width, height, filtered_texels(format, v))
    }
}

impl Texture3d {
    /// A level of `format` from its filtered RGBA f32 values (x fastest, then y, then z).
    pub(crate) fn from_filtered(format: Format, size: [u32; 3], v: &[Vec4]) -> Self {
        debug_assert_eq!(v.len(), size.iter().map(|&s| s as usize).product::<usize>());
        Texture3d::new(size[0], size[1], size[2], filtered_texels(format, v))
    }
}
