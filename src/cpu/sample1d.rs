//! The CPU twin of `kernels/sample1d.wgsl`: bulk 1D lookup, the same steps in the same order,
//! its AVX2 lanes included. A 1D texture is one row of texels (`texel.rs`).

use super::common::*;
use super::lanes::has_avx2;
use super::tasks::zip_tasks;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample1d::Sample1d;
use crate::Texture1d;
use glam::Vec4;

/// Queries per rayon task.
const TASK: usize = 4096;

/// The description (`kernels::sample1d::Sample1d`) as the CPU loops read it.
struct Params1 {
    size: i32,
    border: Vec4,
    filter: u32,
    wrap_u: u32,
    weight_bits: u32,
    simd: bool,
}

#[inline(always)]
fn texel_or_border1(p: &Params1, t: &impl LoadTexel, x: i32) -> Vec4 {
    if x < 0 {
        return p.border;
    }
    t.load_texel(x, 0)
}

#[inline(always)]
fn sample1<const FILTER: u32>(p: &Params1, t: &impl LoadTexel, u_in: f32) -> Vec4 {
    let u = flush_subnormal(u_in);
    if is_nonfinite(u) {
        return p.border;
    }
    if FILTER == FILTER_NEAREST {
        return texel_or_border1(p, t, axis_nearest(u, p.size, p.wrap_u));
    }
    let a = axis_linear(u, p.size, p.wrap_u, p.weight_bits);
    lerp(
        texel_or_border1(p, t, a.i0),
        texel_or_border1(p, t, a.i1),
        a.w,
    )
}

#[inline(always)]
fn chunk1<const FILTER: u32, const LANES: bool>(
    p: &Params1,
    t: &impl LoadTexel,
    us: &[f32],
    out: &mut [Vec4],
) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if LANES {
        while done + 8 <= us.len() {
            // SAFETY: LANES is true only inside `chunk1_avx2`, on a CPU with AVX2 and FMA.
            let (bad, i0, i1, w) = unsafe {
                avx2::coords1_8::<FILTER>(p.size, p.wrap_u, p.weight_bits, &us[done..done + 8])
            };
            for k in 0..8 {
                out[done + k] = t.to_out(if bad & (1 << k) != 0 {
                    p.border
                } else if FILTER == FILTER_NEAREST {
                    texel_or_border1(p, t, i0[k])
                } else {
                    lerp(
                        texel_or_border1(p, t, i0[k]),
                        texel_or_border1(p, t, i1[k]),
                        w[k],
                    )
                });
            }
            done += 8;
        }
    }
    for (o, u) in out[done..].iter_mut().zip(&us[done..]) {
        *o = t.to_out(sample1::<FILTER>(p, t, *u));
    }
}

/// `chunk1` compiled for AVX2 and FMA, its coordinate math in AVX2 lanes (the same bits), as
/// `chunk3_avx2`.
///
/// # Safety
/// Call only where the CPU has AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chunk1_avx2<const FILTER: u32>(
    p: &Params1,
    t: &impl LoadTexel,
    us: &[f32],
    out: &mut [Vec4],
) {
    chunk1::<FILTER, true>(p, t, us, out)
}

fn chunk1_best<const FILTER: u32>(p: &Params1, t: &impl LoadTexel, us: &[f32], out: &mut [Vec4]) {
    #[cfg(target_arch = "x86_64")]
    if p.simd && has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked).
        unsafe { chunk1_avx2::<FILTER>(p, t, us, out) };
        return;
    }
    chunk1::<FILTER, false>(p, t, us, out)
}

/// Samples a 1D texture at every coordinate.
pub(crate) fn sample_1d(tex: &Texture1d, d: &Sample1d, us: &[f32], out: &mut [Vec4], simd: bool) {
    let p = Params1 {
        size: d.uniforms.size[0],
        border: Vec4::from_array(d.uniforms.border),
        filter: d.key.filter as u32,
        wrap_u: d.key.wrap_u as u32,
        weight_bits: d.key.weight_bits,
        simd,
    };
    fn run<T: LoadTexel>(p: &Params1, t: &T, us: &[f32], out: &mut [Vec4]) {
        zip_tasks(out, TASK, us, TASK, &|o, u| {
            if p.filter == FILTER_NEAREST {
                chunk1_best::<FILTER_NEAREST>(p, t, u, o)
            } else {
                chunk1_best::<FILTER_LINEAR>(p, t, u, o)
            }
        });
    }
    let w = tex.width() as usize;
    with_loader!(&tex.0.texels, w, |t| run(&p, t, us, out));
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use crate::cpu::common::*;
    use crate::cpu::lanes::*;
    use std::arch::x86_64::*;

    /// Eight 1D queries' coordinate math, as `sample1` does it: the lanes whose
    /// coordinate is not finite (bit k set: the border), the wrapped indices i0, i1 (nearest: i0)
    /// and the weights.
    ///
    /// # Safety
    /// Call only from code compiled for AVX2 and FMA (`chunk1_avx2`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn coords1_8<const FILTER: u32>(
        n: i32,
        mode: u32,
        bits: u32,
        u: &[f32],
    ) -> (i32, [i32; 8], [i32; 8], [f32; 8]) {
        let x = flush_subnormal8(_mm256_loadu_ps(u.as_ptr()));
        let bad = _mm256_castsi256_ps(nonfinite8(x));
        let f = reduce_period8(_mm256_andnot_ps(bad, x), mode);
        let (mut i0, mut i1, mut w) = ([0i32; 8], [0i32; 8], [0.0f32; 8]);
        let store = |dst: &mut [i32; 8], v: __m256i| {
            _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v)
        };
        if FILTER == FILTER_NEAREST {
            store(&mut i0, wrap_index8(texel_pos8(f, n, 0).0, n, mode));
        } else {
            let (pos, frac) = texel_pos8(f, n, FIX_HALF);
            store(&mut i0, wrap_index8(pos, n, mode));
            store(
                &mut i1,
                wrap_index8(_mm256_add_epi32(pos, splat_i(1)), n, mode),
            );
            _mm256_storeu_ps(w.as_mut_ptr(), weight8(frac, bits));
        }
        (_mm256_movemask_ps(bad), i0, i1, w)
    }
}
