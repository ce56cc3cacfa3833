//! `kernels/cube_prefilter.wgsl`: one level of a prefiltered environment (a cube chain whose
//! level k holds the environment convolved with a glossy lobe of roughness `k / (levels - 1)`).
//! One query in (the destination texel's index, `u32`), one result out: the weighted sum of the
//! base's texels (RGBA) and the sum of the weights, 32 bytes; the host divides. Bindings 4 and 5
//! hold the texel tables ([`texel_table`]) of the base and of the level: every direction and
//! solid angle computed once, in f64 then rounded, on the host (both backends read them).
//!
//! The lobe, around the destination texel's direction `d`: a source texel of direction `l` and
//! solid angle `omega` weighs `max(0, d . l)^p omega`, the cosine-power (Phong) lobe with
//! `p = round(2 / alpha^2 - 2)`, `alpha = roughness^2` (the Blinn-Phong exponent that matches a
//! GGX distribution of width alpha, Walter et al. 2007; roughness 1 gives p = 0, the cosine-free
//! hemisphere). Texels whose weight is below 1e-4 of the lobe's peak are left out (the lobe's
//! mass beyond that cone is `(cos cut)^(p + 1)` of the whole, so at most 1e-4 of it), except
//! that the cone always reaches 2 pi / n radians (n the base's side: the nearest texels).
//! Level 0 is the base itself (the mirror).

use super::{layout_of, with_prelude, CUBE};
pub use crate::conventions::{face_dir, power};
use crate::Format;
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl` and the cube format prelude.
pub const WGSL: &str = include_str!("../../kernels/cube_prefilter.wgsl");

/// Bytes of one query (a destination texel index).
pub const QUERY_STRIDE: u64 = 4;

/// Bytes of one result: the weighted RGBA sum, then the weight sum (and 3 unused floats).
pub const RESULT_STRIDE: u64 = 32;

/// The full WGSL for one format.
pub fn source(format: Format) -> String {
    with_prelude(format, CUBE, WGSL)
}

/// What a pipeline is specialized for: the base's format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// Storage format (the prelude).
    pub format: Format,
}

/// `Params` of `cube_prefilter.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// The base's side.
    pub src_size: i32,
    /// The level's side.
    pub dst_size: i32,
    /// The lobe's exponent p.
    pub power: u32,
    /// Source texels with `d . l <= cos_cut` weigh nothing.
    pub cos_cut: f32,
}
layout_of!(Uniforms, src_size, dst_size, power, cos_cut);

/// The cone's cosine for exponent `p` on a base of side `n`: where `c^p = 1e-4`, widened to at
/// least 2 pi / n radians (and never beyond the hemisphere).
pub fn cos_cut(p: u32, n: u32) -> f32 {
    let by_weight = if p == 0 {
        0.0
    } else {
        (1e-4f64).powf(1.0 / p as f64)
    };
    let by_texels = (2.0 * std::f64::consts::PI / n as f64)
        .min(std::f64::consts::FRAC_PI_2)
        .cos();
    by_weight.min(by_texels).max(0.0) as f32
}

/// Direction (unit, xyz) and solid angle (w) of every texel of a cube level of side `n`, face by
/// face (Vulkan order), rows top to bottom: texel (x, y) of face f is at `(f * n + y) * n + x`.
/// Computed in f64 (the direction through the texel's center, normalized; the exact solid angle
/// of the texel's square on the unit cube), then rounded to f32.
pub fn texel_table(n: u32) -> Vec<[f32; 4]> {
    // The solid angle of the part of a face [-1, x] x [-1, y]: atan2(x y, sqrt(x^2 + y^2 + 1)).
    let area = |x: f64, y: f64| (x * y).atan2((x * x + y * y + 1.0).sqrt());
    let mut t = Vec::with_capacity(6 * (n * n) as usize);
    for f in 0..6u32 {
        for y in 0..n {
            for x in 0..n {
                let c = |i: u32, e: f64| (i as f64 + e) * 2.0 / n as f64 - 1.0;
                let (sc, tc) = (c(x, 0.5), c(y, 0.5));
                let d = face_dir(f, sc, tc).normalize();
                let (x0, x1, y0, y1) = (c(x, 0.0), c(x, 1.0), c(y, 0.0), c(y, 1.0));
                let omega = area(x0, y0) - area(x0, y1) - area(x1, y0) + area(x1, y1);
                t.push([d.x as f32, d.y as f32, d.z as f32, omega as f32]);
            }
        }
    }
    t
}

/// One prefiltered level, described once for both backends.
#[derive(Clone, Debug)]
pub struct CubePrefilter {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
    /// The base's texel table.
    pub src: Vec<[f32; 4]>,
    /// The level's texel table.
    pub dst: Vec<[f32; 4]>,
}

impl CubePrefilter {
    /// Level `k` (>= 1) of `levels` over a base of side `n` and `format`.
    pub fn new(format: Format, n: u32, k: u32, levels: u32) -> Self {
        let m = (n >> k).max(1);
        let p = power(k, levels);
        CubePrefilter {
            key: Key { format },
            uniforms: Uniforms {
                src_size: n as i32,
                dst_size: m as i32,
                power: p,
                cos_cut: cos_cut(p, n),
            },
            src: texel_table(n),
            dst: texel_table(m),
        }
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "cube_prefilter";
    fn module(format: Option<crate::Format>) -> String {
        source(format.unwrap_or(crate::Format::Rgba32Float))
    }
    fn format(&self) -> Option<crate::Format> {
        Some(self.format)
    }
}
