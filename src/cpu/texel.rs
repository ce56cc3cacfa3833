//! The texel loaders every CPU twin reads through: the format prelude of the WGSL kernels
//! (`load_texel` and `to_out`), one implementation per storage format, and the SSE4.1 form the
//! AVX2 paths use. A 1D texture is one row; a volume is `depth * height` rows; a cube face is a
//! 2D texture of its own.

use super::common::*;
use glam::Vec4;

/// The format prelude's `load_texel`: one implementation per storage format.
pub(crate) trait LoadTexel: Sync {
    /// Bytes per stored texel.
    const TEXEL_BYTES: usize;
    fn load_texel(&self, x: i32, y: i32) -> Vec4;
    /// `load_texel` at the flat index `y * width + x` (in range: the wrapped indices of a mode
    /// other than border).
    fn load_flat(&self, i: usize) -> Vec4;
    /// The prelude's `to_out`, for the kernels whose results are RGBA on the host (1D, 3D):
    /// one-channel formats keep red only, `(r, 0, 0, 1)`, so a border color (or a blend with
    /// it) keeps only its red channel, as on the GPU.
    #[inline(always)]
    fn to_out(&self, v: Vec4) -> Vec4 {
        v
    }
    /// Where texel (x, y) is stored (for prefetching; never dereferenced through this).
    fn texel_addr(&self, x: i32, y: i32) -> *const u8;
    /// `load_texel` with SSE4.1 where that is faster; the same bits.
    ///
    /// # Safety
    /// Call only where the CPU has SSE4.1 (the AVX2 path).
    #[inline(always)]
    unsafe fn load_texel_sse41(&self, x: i32, y: i32) -> Vec4 {
        self.load_texel(x, y)
    }
    /// The AVX-512 path's loads: the texels at sixteen flat indices (in range), as four vectors
    /// of four RGBA texels (queries 4g..4g + 4 in vector g); the same bits as `load_texel`.
    /// Formats override it with wide loads; this default loads one texel at a time.
    ///
    /// # Safety
    /// Call only where the CPU has AVX-512 F and BW (the AVX-512 path), with every index below
    /// the number of texels.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn quads16(&self, at: &[u32; 16]) -> [std::arch::x86_64::__m512; 4] {
        let mut v = [[0.0f32; 16]; 4];
        for (k, &i) in at.iter().enumerate() {
            v[k / 4][k % 4 * 4..k % 4 * 4 + 4]
                .copy_from_slice(&self.load_flat(i as usize).to_array());
        }
        v.map(|v| std::arch::x86_64::_mm512_loadu_ps(v.as_ptr()))
    }
    /// The AVX2 sixteen-query path's loads: texels `at[k]` and `at[k + 1]` as RGBA f32 in one
    /// vector (the lower half first); the same bits as `load_texel`. Formats override it with
    /// wide loads; this default loads one texel at a time.
    ///
    /// # Safety
    /// Call only where the CPU has AVX2, with `k + 1 < 16` and every index below the number of
    /// texels.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn pair8(&self, at: &[u32; 16], k: usize) -> std::arch::x86_64::__m256 {
        use std::arch::x86_64::*;
        let lo = self.load_flat(at[k] as usize).to_array();
        let hi = self.load_flat(at[k + 1] as usize).to_array();
        _mm256_set_m128(_mm_loadu_ps(hi.as_ptr()), _mm_loadu_ps(lo.as_ptr()))
    }
    /// The AVX2 sixteen-query path's loads of one-channel formats: the red channel of the
    /// texels `at[from..from + 8]`. The default loads one texel at a time.
    ///
    /// # Safety
    /// Call only where the CPU has AVX2, with `from + 8 <= 16` and every index below the
    /// number of texels.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn red8(&self, at: &[u32; 16], from: usize) -> std::arch::x86_64::__m256 {
        let mut v = [0.0f32; 8];
        for (v, &i) in v.iter_mut().zip(&at[from..from + 8]) {
            *v = self.load_flat(i as usize).x;
        }
        std::arch::x86_64::_mm256_loadu_ps(v.as_ptr())
    }
    /// The AVX-512 path's loads of one-channel formats: the red channel of the texels at sixteen
    /// flat indices (in range). The default loads one texel at a time.
    ///
    /// # Safety
    /// Call only where the CPU has AVX-512 F (the AVX-512 path), with every index below the
    /// number of texels.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn red16(&self, at: &[u32; 16]) -> std::arch::x86_64::__m512 {
        let v = at.map(|i| self.load_flat(i as usize).x);
        std::arch::x86_64::_mm512_loadu_ps(v.as_ptr())
    }
}

pub(crate) struct Rgba8<'a>(pub(crate) &'a [u32], pub(crate) usize);
pub(crate) struct Srgba8<'a>(pub(crate) &'a [u32], pub(crate) usize);
pub(crate) struct Rgba32F<'a>(pub(crate) &'a [Vec4], pub(crate) usize);
pub(crate) struct R32F<'a>(pub(crate) &'a [f32], pub(crate) usize);
pub(crate) struct R8<'a>(pub(crate) &'a [u8], pub(crate) usize);
pub(crate) struct Rgba16F<'a>(pub(crate) &'a [[u16; 4]], pub(crate) usize);

/// rgba8unorm-srgb: the table's decode of red, green and blue (the lane paths take the
/// trait's one-texel-at-a-time defaults: the same bits).
impl LoadTexel for Srgba8<'_> {
    const TEXEL_BYTES: usize = 4;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        unpack_srgba8(self.0[y as usize * self.1 + x as usize])
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        unpack_srgba8(self.0[i])
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize) as *const u8
    }
}

impl LoadTexel for Rgba8<'_> {
    const TEXEL_BYTES: usize = 4;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        unpack_rgba8(self.0[y as usize * self.1 + x as usize])
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        unpack_rgba8(self.0[i])
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize) as *const u8
    }
    /// `unpack_rgba8` as one zero-extension, one conversion and one multiply of four lanes:
    /// exact conversions of 0..255, then the same f32 multiply by INV_255.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn load_texel_sse41(&self, x: i32, y: i32) -> Vec4 {
        use std::arch::x86_64::*;
        let p = self.0[y as usize * self.1 + x as usize];
        let v = _mm_cvtepu8_epi32(_mm_cvtsi32_si128(p as i32));
        Vec4::from(_mm_mul_ps(_mm_cvtepi32_ps(v), _mm_set1_ps(INV_255)))
    }
    /// One 16-lane gather of the packed texels, then per vector g the four of queries
    /// 4g..4g + 4 zero-extended, converted (exact for 0..255) and multiplied by INV_255.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn quads16(&self, at: &[u32; 16]) -> [std::arch::x86_64::__m512; 4] {
        use std::arch::x86_64::*;
        let idx = _mm512_loadu_si512(at.as_ptr() as *const _);
        let packed = _mm512_i32gather_epi32::<4>(idx, self.0.as_ptr() as *const i32);
        let unpack = |v: __m128i| {
            _mm512_mul_ps(
                _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(v)),
                _mm512_set1_ps(INV_255),
            )
        };
        [
            unpack(_mm512_castsi512_si128(packed)),
            unpack(_mm512_extracti32x4_epi32::<1>(packed)),
            unpack(_mm512_extracti32x4_epi32::<2>(packed)),
            unpack(_mm512_extracti32x4_epi32::<3>(packed)),
        ]
    }
    /// The two packed texels zero-extended, converted (exact for 0..255) and multiplied by
    /// INV_255, eight lanes at once.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn pair8(&self, at: &[u32; 16], k: usize) -> std::arch::x86_64::__m256 {
        use std::arch::x86_64::*;
        let (lo, hi) = (self.0[at[k] as usize], self.0[at[k + 1] as usize]);
        let v = _mm_set_epi32(0, 0, hi as i32, lo as i32);
        _mm256_mul_ps(
            _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v)),
            _mm256_set1_ps(INV_255),
        )
    }
}
impl LoadTexel for Rgba32F<'_> {
    const TEXEL_BYTES: usize = 16;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        self.0[y as usize * self.1 + x as usize]
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        self.0[i]
    }
    /// Four 16-byte loads a vector.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn quads16(&self, at: &[u32; 16]) -> [std::arch::x86_64::__m512; 4] {
        use std::arch::x86_64::*;
        let p = |k: usize| self.0.as_ptr().add(at[k] as usize) as *const f32;
        let quad = |k: usize| {
            let v = _mm512_castps128_ps512(_mm_loadu_ps(p(k)));
            let v = _mm512_insertf32x4::<1>(v, _mm_loadu_ps(p(k + 1)));
            let v = _mm512_insertf32x4::<2>(v, _mm_loadu_ps(p(k + 2)));
            _mm512_insertf32x4::<3>(v, _mm_loadu_ps(p(k + 3)))
        };
        [quad(0), quad(4), quad(8), quad(12)]
    }
    /// Two 16-byte loads.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn pair8(&self, at: &[u32; 16], k: usize) -> std::arch::x86_64::__m256 {
        use std::arch::x86_64::*;
        let p = |k: usize| self.0.as_ptr().add(at[k] as usize) as *const f32;
        _mm256_loadu2_m128(p(k + 1), p(k))
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize) as *const u8
    }
}
impl LoadTexel for R32F<'_> {
    const TEXEL_BYTES: usize = 4;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        Vec4::new(self.0[y as usize * self.1 + x as usize], 0.0, 0.0, 1.0)
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        Vec4::new(self.0[i], 0.0, 0.0, 1.0)
    }
    /// One 16-lane gather.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn red16(&self, at: &[u32; 16]) -> std::arch::x86_64::__m512 {
        use std::arch::x86_64::*;
        let idx = _mm512_loadu_si512(at.as_ptr() as *const _);
        _mm512_i32gather_ps::<4>(idx, self.0.as_ptr())
    }
    /// One 8-lane gather.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn red8(&self, at: &[u32; 16], from: usize) -> std::arch::x86_64::__m256 {
        use std::arch::x86_64::*;
        let idx = _mm256_loadu_si256(at[from..].as_ptr() as *const __m256i);
        _mm256_i32gather_ps::<4>(self.0.as_ptr(), idx)
    }
    #[inline(always)]
    fn to_out(&self, v: Vec4) -> Vec4 {
        Vec4::new(v.x, 0.0, 0.0, 1.0)
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize) as *const u8
    }
}

impl LoadTexel for R8<'_> {
    const TEXEL_BYTES: usize = 1;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        Vec4::new(
            unpack_unorm8(self.0[y as usize * self.1 + x as usize]),
            0.0,
            0.0,
            1.0,
        )
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        Vec4::new(unpack_unorm8(self.0[i]), 0.0, 0.0, 1.0)
    }
    #[inline(always)]
    fn to_out(&self, v: Vec4) -> Vec4 {
        Vec4::new(v.x, 0.0, 0.0, 1.0)
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize)
    }
}

impl LoadTexel for Rgba16F<'_> {
    const TEXEL_BYTES: usize = 8;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        unpack_half4(self.0[y as usize * self.1 + x as usize])
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        unpack_half4(self.0[i])
    }
    /// Four 8-byte loads a vector, widened by one `vcvtph2ps` (exact, as `unpack_half4`).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn quads16(&self, at: &[u32; 16]) -> [std::arch::x86_64::__m512; 4] {
        use std::arch::x86_64::*;
        let p = |k: usize| (self.0.as_ptr().add(at[k] as usize) as *const i64).read_unaligned();
        let quad =
            |k: usize| _mm512_cvtph_ps(_mm256_set_epi64x(p(k + 3), p(k + 2), p(k + 1), p(k)));
        [quad(0), quad(4), quad(8), quad(12)]
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize) as *const u8
    }
}

/// The texel loads of the AVX2 path: the format's SSE4.1 loader where it has one. Built only
/// on the AVX2 paths, which run after `lanes::has_avx2` found SSE4.1.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Sse41<'a, T>(pub(crate) &'a T);

#[cfg(target_arch = "x86_64")]
impl<T: LoadTexel> LoadTexel for Sse41<'_, T> {
    const TEXEL_BYTES: usize = T::TEXEL_BYTES;
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        // SAFETY: Sse41 exists only on the AVX2 path (see chunk_avx2).
        unsafe { self.0.load_texel_sse41(x, y) }
    }
    #[inline(always)]
    fn load_flat(&self, i: usize) -> Vec4 {
        self.0.load_flat(i)
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0.texel_addr(x, y)
    }
    #[inline(always)]
    fn to_out(&self, v: Vec4) -> Vec4 {
        self.0.to_out(v)
    }
}

/// Calls `$body` with `$t` bound to the typed loader of `$texels` (rows of `$width` texels):
/// the one place a format is matched to its loader, as the GPU picks its format prelude.
macro_rules! with_loader {
    ($texels:expr, $width:expr, |$t:ident| $body:expr) => {
        match $texels {
            $crate::texture::Texels::Rgba8(d) => {
                let $t = &$crate::cpu::texel::Rgba8(d, $width);
                $body
            }
            $crate::texture::Texels::Srgba8(d) => {
                let $t = &$crate::cpu::texel::Srgba8(d, $width);
                $body
            }
            $crate::texture::Texels::Rgba32F(d) => {
                let $t = &$crate::cpu::texel::Rgba32F(d, $width);
                $body
            }
            $crate::texture::Texels::R32F(d) => {
                let $t = &$crate::cpu::texel::R32F(d, $width);
                $body
            }
            $crate::texture::Texels::R8(d) => {
                let $t = &$crate::cpu::texel::R8(d, $width);
                $body
            }
            $crate::texture::Texels::Rgba16F(d) => {
                let $t = &$crate::cpu::texel::Rgba16F(d, $width);
                $body
            }
        }
    };
}
pub(crate) use with_loader;
