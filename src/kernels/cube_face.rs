//! `kernels/cube_face.wgsl`: the cube face and face coordinates of every direction. One
//! direction in (`vec4<f32>`, w ignored: 16 bytes), one [`FaceCoord`] out.

use super::{layout_of, with_common};
use bytemuck::{Pod, Zeroable};

/// The kernel's WGSL, after `common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/cube_face.wgsl");

/// Bytes of one direction in the kernel's input array.
pub const QUERY_STRIDE: u64 = 16;

/// The full WGSL.
pub fn source() -> String {
    with_common(WGSL)
}

/// The pipeline key: one module, nothing to specialize.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key;

/// `CubeOut` of `cube_face.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct FaceCoord {
    /// The face's layer (Vulkan order), or `CUBE_NONE`.
    pub face: u32,
    /// Face coordinate s.
    pub s: f32,
    /// Face coordinate t.
    pub t: f32,
    /// Padding.
    pub pad: u32,
}
layout_of!(FaceCoord, face, s, t, pad);

impl super::Kernel for Key {
    const NAME: &'static str = "cube_face";
    fn module(_: Option<crate::Format>) -> String {
        source()
    }
}
