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

/// The sRGB transfer function's decode of each 8-bit code, as f32 bits: `c / 255 / 12.92` for
/// `c / 255 <= 0.04045`, else `((c / 255 + 0.055) / 1.055)^2.4` (IEC 61966-2-1), each the f32
/// nearest the exact value (computed once with 50 significant digits; `tests/all/srgb.rs`
/// holds every entry to the f64 formula, and the WGSL prelude is written from this table).
pub const SRGB_DECODE_BITS: [u32; 256] = [
    0x00000000, 0x399f22b4, 0x3a1f22b4, 0x3a6eb40e, 0x3a9f22b4, 0x3ac6eb61, 0x3aeeb40e, 0x3b0b3e5d,
    0x3b1f22b4, 0x3b33070a, 0x3b46eb61, 0x3b5b518e, 0x3b70f18f, 0x3b83e1c6, 0x3b8fe616, 0x3b9c87fd,
    0x3ba9c9b6, 0x3bb7ad6f, 0x3bc6354a, 0x3bd56360, 0x3be539c1, 0x3bf5ba71, 0x3c0373b6, 0x3c0c6153,
    0x3c15a705, 0x3c1f45be, 0x3c293e6b, 0x3c3391f7, 0x3c3e4149, 0x3c494d44, 0x3c54b6c9, 0x3c607eb4,
    0x3c6ca5df, 0x3c792d22, 0x3c830aa9, 0x3c89af9f, 0x3c9085dc, 0x3c978dc6, 0x3c9ec7c2, 0x3ca63433,
    0x3cadd37d, 0x3cb5a602, 0x3cbdac21, 0x3cc5e63a, 0x3cce54ac, 0x3cd6f7d5, 0x3cdfd010, 0x3ce8ddba,
    0x3cf2212d, 0x3cfb9ac3, 0x3d02a56a, 0x3d0798dd, 0x3d0ca7e6, 0x3d11d2af, 0x3d171964, 0x3d1c7c30,
    0x3d21fb3c, 0x3d2796b2, 0x3d2d4ebb, 0x3d332381, 0x3d39152b, 0x3d3f23e4, 0x3d454fd2, 0x3d4b991d,
    0x3d51ffec, 0x3d588468, 0x3d5f26b6, 0x3d65e6fd, 0x3d6cc563, 0x3d73c20e, 0x3d7add24, 0x3d810b65,
    0x3d84b793, 0x3d88732e, 0x3d8c3e48, 0x3d9018f4, 0x3d940344, 0x3d97fd49, 0x3d9c0715, 0x3da020ba,
    0x3da44a4a, 0x3da883d6, 0x3daccd6f, 0x3db12727, 0x3db5910f, 0x3dba0b38, 0x3dbe95b3, 0x3dc33090,
    0x3dc7dbe0, 0x3dcc97b4, 0x3dd1641d, 0x3dd6412b, 0x3ddb2eee, 0x3de02d76, 0x3de53cd4, 0x3dea5d18,
    0x3def8e51, 0x3df4d090, 0x3dfa23e5, 0x3dff885e, 0x3e027f06, 0x3e05427f, 0x3e080ea2, 0x3e0ae377,
    0x3e0dc104, 0x3e10a753, 0x3e13966a, 0x3e168e51, 0x3e198f0f, 0x3e1c98ac, 0x3e1fab30, 0x3e22c6a1,
    0x3e25eb07, 0x3e29186a, 0x3e2c4ed0, 0x3e2f8e42, 0x3e32d6c5, 0x3e362862, 0x3e39831f, 0x3e3ce703,
    0x3e405417, 0x3e43ca60, 0x3e4749e6, 0x3e4ad2af, 0x3e4e64c3, 0x3e520029, 0x3e55a4e7, 0x3e595305,
    0x3e5d0a89, 0x3e60cb7a, 0x3e6495df, 0x3e6869be, 0x3e6c471f, 0x3e702e07, 0x3e741e7e, 0x3e78188b,
    0x3e7c1c33, 0x3e8014bf, 0x3e822039, 0x3e84308b, 0x3e8645b8, 0x3e885fc3, 0x3e8a7eb0, 0x3e8ca281,
    0x3e8ecb3b, 0x3e90f8df, 0x3e932b72, 0x3e9562f6, 0x3e979f6f, 0x3e99e0e0, 0x3e9c274c, 0x3e9e72b6,
    0x3ea0c321, 0x3ea31890, 0x3ea57307, 0x3ea7d288, 0x3eaa3716, 0x3eaca0b6, 0x3eaf0f68, 0x3eb18332,
    0x3eb3fc15, 0x3eb67a14, 0x3eb8fd34, 0x3ebb8576, 0x3ebe12de, 0x3ec0a56e, 0x3ec33d2a, 0x3ec5da14,
    0x3ec87c30, 0x3ecb2380, 0x3ecdd008, 0x3ed081ca, 0x3ed338c9, 0x3ed5f508, 0x3ed8b68a, 0x3edb7d52,
    0x3ede4963, 0x3ee11abf, 0x3ee3f169, 0x3ee6cd65, 0x3ee9aeb5, 0x3eec955b, 0x3eef815c, 0x3ef272b8,
    0x3ef56974, 0x3ef86593, 0x3efb6716, 0x3efe6e00, 0x3f00bd2b, 0x3f02460c, 0x3f03d1a5, 0x3f055ff7,
    0x3f06f104, 0x3f0884cd, 0x3f0a1b54, 0x3f0bb499, 0x3f0d509f, 0x3f0eef65, 0x3f1090ef, 0x3f12353d,
    0x3f13dc50, 0x3f15862a, 0x3f1732cc, 0x3f18e237, 0x3f1a946e, 0x3f1c4970, 0x3f1e0140, 0x3f1fbbde,
    0x3f21794d, 0x3f23398c, 0x3f24fc9f, 0x3f26c285, 0x3f288b41, 0x3f2a56d2, 0x3f2c253c, 0x3f2df67f,
    0x3f2fca9c, 0x3f31a194, 0x3f337b6a, 0x3f35581d, 0x3f3737b0, 0x3f391a24, 0x3f3aff7a, 0x3f3ce7b2,
    0x3f3ed2cf, 0x3f40c0d2, 0x3f42b1bc, 0x3f44a58e, 0x3f469c49, 0x3f4895ef, 0x3f4a9280, 0x3f4c91ff,
    0x3f4e946c, 0x3f5099c9, 0x3f52a216, 0x3f54ad56, 0x3f56bb88, 0x3f58ccaf, 0x3f5ae0cc, 0x3f5cf7df,
    0x3f5f11ea, 0x3f612eef, 0x3f634eee, 0x3f6571e9, 0x3f6797e0, 0x3f69c0d5, 0x3f6becca, 0x3f6e1bbf,
    0x3f704db5, 0x3f7282ae, 0x3f74baab, 0x3f76f5ae, 0x3f7933b6, 0x3f7b74c6, 0x3f7db8de, 0x3f800000,
];

/// One sRGB-encoded 8-bit channel as linear f32 (the table's entry).
#[inline(always)]
pub fn srgb_decode(c: u8) -> f32 {
    f32::from_bits(SRGB_DECODE_BITS[c as usize])
}

/// rgba8unorm-srgb, packed as rgba8unorm (r in the low byte): red, green and blue decoded by
/// [`srgb_decode`], alpha linear (`byte * (1/255)`, as rgba8unorm).
#[inline(always)]
pub fn unpack_srgba8(p: u32) -> Vec4 {
    Vec4::new(
        srgb_decode(p as u8),
        srgb_decode((p >> 8) as u8),
        srgb_decode((p >> 16) as u8),
        (p >> 24) as f32 * INV_255,
    )
}

/// The 8-bit sRGB code whose decode is nearest the linear value `v`: the number of midpoints
/// between consecutive codes' decodes (the exact mean of the two f32 values, in f64) that `v`
/// exceeds, so a value exactly on a midpoint takes the lower code; NaN and below 0 give 0,
/// above 1 gives 255. Exact comparisons only: the same code on every machine.
pub fn srgb_encode(v: f32) -> u8 {
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    let mid = |i: usize| (srgb_decode(i as u8) as f64 + srgb_decode(i as u8 + 1) as f64) / 2.0;
    // The first code whose upper midpoint is not below v (binary search on a monotone table).
    let (mut lo, mut hi) = (0usize, 255usize);
    while lo < hi {
        let m = (lo + hi) / 2;
        if v as f64 > mid(m) {
            lo = m + 1;
        } else {
            hi = m;
        }
    }
    lo as u8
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
