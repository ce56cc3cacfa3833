//! The conventions every layer shares, below the backends: how texels unpack, how big mip
//! levels are, which direction a cube face's coordinates name, the fixed-point level of detail,
//! the prefilter's lobe at each level. The texture types, the f64 reference, the kernel
//! descriptions and both backends import them from here (the WGSL has each once more, in
//! `kernels/common.wgsl` and the kernels; `tests/all/common_math.rs` holds the two to the bit);
//! nothing here imports from a backend.

use glam::{DVec3, Vec4};

// ---- Floats by their bits (as the WGSL tests them: no reliance on the compiler's NaN rules) ----

#[inline(always)]
pub fn is_nonfinite(x: f32) -> bool {
    (x.to_bits() & 0x7f800000) == 0x7f800000
}

#[inline(always)]
pub fn is_nan(x: f32) -> bool {
    (x.to_bits() & 0x7fffffff) > 0x7f800000
}

// ---- Texel unpacking ----

pub const INV_255: f32 = 0.003921569;

/// As `unpack_unorm8` in the WGSL: one 8-bit unsigned normalized value, `byte * (1/255)`.
#[inline(always)]
pub fn unpack_unorm8(b: u8) -> f32 {
    b as f32 * INV_255
}

#[inline(always)]
pub fn unpack_rgba8(p: u32) -> Vec4 {
    Vec4::new(
        (p & 255) as f32,
        ((p >> 8) & 255) as f32,
        ((p >> 16) & 255) as f32,
        (p >> 24) as f32,
    ) * INV_255
}

/// Four binary16 bit patterns as f32, exactly (every half is an f32).
#[inline(always)]
pub fn unpack_half4(h: [u16; 4]) -> Vec4 {
    Vec4::from_array(h.map(|b| half::f16::from_bits(b).to_f32()))
}

// ---- Mip levels ----

/// Texels along a side of `n` at mip level `k`: `max(1, n >> k)` (Vulkan).
pub fn level_size(n: u32, k: u32) -> u32 {
    n.checked_shr(k).unwrap_or(0).max(1)
}

/// Levels of a full chain for a `width x height` base: down to 1x1, `1 + floor(log2(max side))`.
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

// ---- Cube faces ----

/// The direction through face coordinates (sc, tc) of face `f` (the inverse of the Vulkan face
/// table), in f64.
pub fn face_dir(f: u32, sc: f64, tc: f64) -> DVec3 {
    match f {
        0 => DVec3::new(1.0, -tc, -sc),
        1 => DVec3::new(-1.0, -tc, sc),
        2 => DVec3::new(sc, 1.0, tc),
        3 => DVec3::new(sc, -1.0, -tc),
        4 => DVec3::new(sc, -tc, 1.0),
        _ => DVec3::new(-sc, -tc, -1.0),
    }
}

// ---- Level of detail in fixed point (1/256 of a level) ----

pub const LOD_FRAC_BITS: u32 = 8;
pub const LOD_ONE: i32 = 256;
pub const LOD_STEP: f32 = 0.00390625;
pub const LOD_NEG_INF: i32 = -16777216;
pub const LOD_POS_INF: i32 = 16777216;
pub const LOD_LIMIT: f32 = 4096.0;

#[inline(always)]
pub fn lod_fixed(lod: f32) -> i32 {
    if is_nan(lod) {
        return 0;
    }
    if is_nonfinite(lod) {
        return if lod > 0.0 {
            4096 * LOD_ONE
        } else {
            -4096 * LOD_ONE
        };
    }
    (lod.clamp(-LOD_LIMIT, LOD_LIMIT) * 256.0 + 0.5).floor() as i32
}

// ---- The prefiltered environment's lobes ----

/// The lobe's exponent at level `k` of `levels`: `round(2 / alpha^2 - 2)`, `alpha =
/// (k / (levels - 1))^2`, at most 2^24 (level 0, the mirror, is not filtered).
pub fn power(k: u32, levels: u32) -> u32 {
    let r = k as f64 / (levels.max(2) - 1) as f64;
    let a = r * r;
    (2.0 / (a * a) - 2.0)
        .round()
        .clamp(0.0, (1u32 << 24) as f64) as u32
}
