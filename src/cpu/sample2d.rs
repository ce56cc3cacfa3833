//! The CPU twin of `kernels/sample2d.wgsl`: bulk 2D lookup, the same steps in the same order.

use super::common::*;
use crate::texture::Texels;
use crate::{Error, Sampler, Texture2d};
use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

/// The kernel's uniforms and override constants, resolved for one call. Mirrors `Params` and the
/// `override` declarations in `kernels/sample2d.wgsl`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Params {
    pub size: [i32; 2],
    pub border: Vec4,
    pub m: [Vec3; 3],
    pub filter: u32,
    pub wrap_u: u32,
    pub wrap_v: u32,
    pub use_matrix: bool,
    pub weight_bits: u32,
    /// Use the AVX2 lanes when the CPU has them (off only to test them against the scalar path).
    pub simd: bool,
}

impl Params {
    pub fn new(width: u32, height: u32, s: &Sampler) -> Self {
        let m = s.matrix.unwrap_or(glam::Mat3::IDENTITY);
        Params {
            size: [width as i32, height as i32],
            border: s.border,
            m: [m.x_axis, m.y_axis, m.z_axis],
            filter: s.filter as u32,
            wrap_u: s.wrap_u as u32,
            wrap_v: s.wrap_v as u32,
            use_matrix: s.matrix.is_some(),
            weight_bits: s.weight_bits,
            simd: true,
        }
    }
}

/// The format prelude's `load_texel`: one implementation per storage format.
pub(crate) trait LoadTexel: Sync {
    fn load_texel(&self, x: i32, y: i32) -> Vec4;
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
}

pub(crate) struct Rgba8<'a>(pub(crate) &'a [u32], pub(crate) usize);
pub(crate) struct Rgba32F<'a>(pub(crate) &'a [Vec4], pub(crate) usize);
pub(crate) struct R32F<'a>(pub(crate) &'a [f32], pub(crate) usize);
pub(crate) struct R8<'a>(pub(crate) &'a [u8], pub(crate) usize);

impl LoadTexel for Rgba8<'_> {
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        unpack_rgba8(self.0[y as usize * self.1 + x as usize])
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
}
impl LoadTexel for Rgba32F<'_> {
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        self.0[y as usize * self.1 + x as usize]
    }
    #[inline(always)]
    fn texel_addr(&self, x: i32, y: i32) -> *const u8 {
        self.0
            .as_ptr()
            .wrapping_add(y as usize * self.1 + x as usize) as *const u8
    }
}
impl LoadTexel for R32F<'_> {
    #[inline(always)]
    fn load_texel(&self, x: i32, y: i32) -> Vec4 {
        Vec4::new(self.0[y as usize * self.1 + x as usize], 0.0, 0.0, 1.0)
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

#[inline(always)]
fn texel_or_border(p: &Params, t: &impl LoadTexel, x: i32, y: i32) -> Vec4 {
    if x < 0 || y < 0 {
        return p.border;
    }
    t.load_texel(x, y)
}

/// One query, as `sample` in the WGSL. The filter and wrap modes are const parameters, as they
/// are override constants on the GPU: each combination is compiled on its own, with no per-query
/// branch on a mode the scene fixed.
#[inline(always)]
fn sample<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    t: &impl LoadTexel,
    q_in: Vec2,
) -> Vec4 {
    let mut q = Vec2::new(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if is_nonfinite(q.x) || is_nonfinite(q.y) {
        return p.border;
    }
    if p.use_matrix {
        q = apply_matrix(p.m[0], p.m[1], p.m[2], q);
        q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
        if is_nonfinite(q.x) || is_nonfinite(q.y) {
            return p.border;
        }
    }
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], WRAP_U);
        let y = axis_nearest(q.y, p.size[1], WRAP_V);
        return finish_nearest(p, t, x, y);
    }
    let ax = axis_linear(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], WRAP_V, p.weight_bits);
    finish_linear(p, t, ax, ay)
}

/// The texel (or the border) at wrapped indices: the end of a nearest lookup.
#[inline(always)]
pub(crate) fn finish_nearest(p: &Params, t: &impl LoadTexel, x: i32, y: i32) -> Vec4 {
    texel_or_border(p, t, x, y)
}

/// The blend of the 2x2 footprint: the end of a linear lookup.
#[inline(always)]
pub(crate) fn finish_linear(
    p: &Params,
    t: &impl LoadTexel,
    ax: AxisLinear,
    ay: AxisLinear,
) -> Vec4 {
    bilerp(
        texel_or_border(p, t, ax.i0, ay.i0),
        texel_or_border(p, t, ax.i1, ay.i0),
        texel_or_border(p, t, ax.i0, ay.i1),
        texel_or_border(p, t, ax.i1, ay.i1),
        ax.w,
        ay.w,
    )
}

/// Queries per rayon task: large enough to amortize scheduling, small enough to balance.
const TASK: usize = 4096;

/// One task's queries, one at a time (the baseline path, and the tail of the AVX2 path in
/// `simd.rs`, which computes the same bits eight queries at a time).
#[inline(always)]
pub(crate) fn chunk<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    q: &[Vec2],
    o: &mut [f32],
    channels: usize,
) {
    if channels == 4 {
        for (o, q) in o.chunks_exact_mut(4).zip(q) {
            o.copy_from_slice(&sample::<FILTER, WRAP_U, WRAP_V>(p, t, *q).to_array());
        }
    } else {
        for (o, q) in o.iter_mut().zip(q) {
            *o = sample::<FILTER, WRAP_U, WRAP_V>(p, t, *q).x;
        }
    }
}

pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn run<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    t: &T,
    queries: &[Vec2],
    out: &mut [f32],
    channels: usize,
) {
    let avx2 = p.simd && has_avx2();
    out.par_chunks_mut(TASK * channels)
        .zip(queries.par_chunks(TASK))
        .for_each(|(o, q)| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                unsafe {
                    super::simd::chunk_avx2::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels)
                };
                return;
            }
            let _ = avx2;
            chunk::<FILTER, WRAP_U, WRAP_V, T>(p, t, q, o, channels)
        });
}

/// Picks the compiled loop for the sampler's filter and wrap modes.
fn dispatch<T: LoadTexel>(p: &Params, t: &T, q: &[Vec2], out: &mut [f32], ch: usize) {
    macro_rules! wrap_v {
        ($f:ident, $u:ident) => {
            match p.wrap_v {
                WRAP_REPEAT => run::<$f, $u, WRAP_REPEAT, T>(p, t, q, out, ch),
                WRAP_MIRROR => run::<$f, $u, WRAP_MIRROR, T>(p, t, q, out, ch),
                WRAP_CLAMP => run::<$f, $u, WRAP_CLAMP, T>(p, t, q, out, ch),
                _ => run::<$f, $u, WRAP_BORDER, T>(p, t, q, out, ch),
            }
        };
    }
    macro_rules! wrap_u {
        ($f:ident) => {
            match p.wrap_u {
                WRAP_REPEAT => wrap_v!($f, WRAP_REPEAT),
                WRAP_MIRROR => wrap_v!($f, WRAP_MIRROR),
                WRAP_CLAMP => wrap_v!($f, WRAP_CLAMP),
                _ => wrap_v!($f, WRAP_BORDER),
            }
        };
    }
    if p.filter == FILTER_NEAREST {
        wrap_u!(FILTER_NEAREST)
    } else {
        wrap_u!(FILTER_LINEAR)
    }
}

/// Samples `tex` at every query into `out` (`queries.len() * channels` floats).
pub(crate) fn sample_2d(
    tex: &Texture2d,
    sampler: &Sampler,
    queries: &[Vec2],
    out: &mut [f32],
    simd: bool,
) -> Result<(), Error> {
    sampler.validate()?;
    let channels = tex.format().channels();
    crate::backend::check_output(tex.format(), queries.len(), out.len())?;
    let mut p = Params::new(tex.width(), tex.height(), sampler);
    p.simd = simd;
    let w = tex.width() as usize;
    match &tex.texels {
        Texels::Rgba8(d) => dispatch(&p, &Rgba8(d, w), queries, out, channels),
        Texels::Rgba32F(d) => dispatch(&p, &Rgba32F(d, w), queries, out, channels),
        Texels::R32F(d) => dispatch(&p, &R32F(d, w), queries, out, channels),
        Texels::R8(d) => dispatch(&p, &R8(d, w), queries, out, channels),
    }
    Ok(())
}
