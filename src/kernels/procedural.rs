//! `kernels/procedural.wgsl`: procedural textures evaluated per point. One point in
//! (`vec4<f32>`, w ignored: 16 bytes), one `vec4<f32>` out.

use super::{layout_of, with_common};
use crate::Procedural;
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/procedural.wgsl");

/// Bytes of one point in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// Bytes of one result (always RGBA).
pub const RESULT_STRIDE: u64 = 16;

/// `KIND` of the stripes.
pub const PROC_STRIPES: u32 = 0;
/// `KIND` of the checkerboard.
pub const PROC_CHECKER: u32 = 1;
/// `KIND` of value noise.
pub const PROC_NOISE: u32 = 2;
/// `AXIS` of stripes along a direction (0, 1, 2 are x, y, z).
pub const AXIS_DIRECTION: u32 = 3;

/// The full WGSL.
pub fn source() -> String {
    with_common(WGSL)
}

/// What a pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// `KIND`.
    pub kind: u32,
    /// `AXIS`.
    pub axis: u32,
}

impl Key {
    /// Values for the `override` declarations of `procedural.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![("KIND", self.kind as f64), ("AXIS", self.axis as f64)]
    }
}

/// `Params` of `procedural.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct Uniforms {
    /// The stripes' direction (unit), w = 0.
    pub dir: [f32; 4],
    /// The bright color.
    pub bright: [f32; 4],
    /// The dark color.
    pub dark: [f32; 4],
    /// Omega, or cells per unit.
    pub freq: f32,
    /// The noise's seed.
    pub seed: u32,
    /// Padding.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
}
layout_of!(Uniforms, dir, bright, dark, freq, seed, pad0, pad1);

/// One procedural evaluation, described once for both backends.
#[derive(Clone, Copy, Debug)]
pub struct ProceduralEval {
    /// The pipeline key.
    pub key: Key,
    /// The uniforms.
    pub uniforms: Uniforms,
}

impl ProceduralEval {
    /// The evaluation of `p`.
    pub fn new(p: &Procedural) -> Self {
        ProceduralEval {
            key: Key {
                kind: p.kind as u32,
                axis: p.axis_code(),
            },
            uniforms: Uniforms {
                dir: p.direction().extend(0.0).to_array(),
                bright: p.bright.to_array(),
                dark: p.dark.to_array(),
                freq: p.frequency,
                seed: p.seed,
                pad0: 0,
                pad1: 0,
            },
        }
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "procedural";
    fn module(_: Option<crate::Format>) -> String {
        source()
    }
    fn constants(&self) -> Vec<(&'static str, f64)> {
        Key::constants(self)
    }
}
