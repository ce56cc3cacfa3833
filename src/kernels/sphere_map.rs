//! `kernels/sphere_map.wgsl`: sphere-map uv. One normal in (`vec4<f32>`, 16 bytes), or with
//! `VIEW_DEPENDENT` one (normal, view) pair (two `vec4<f32>`, 32 bytes); one `vec2<f32>` out.

use super::with_common;

/// The kernel's WGSL, after `common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/sphere_map.wgsl");

/// Bytes of one uv result.
pub const RESULT_STRIDE: u64 = 8;

/// The full WGSL.
pub fn source() -> String {
    with_common(WGSL)
}

/// What a pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// `VIEW_DEPENDENT`: the OpenGL form with a view direction per normal.
    pub view_dependent: bool,
}

impl Key {
    /// Bytes of one query in the kernel's input array.
    pub fn query_stride(&self) -> u64 {
        if self.view_dependent {
            32
        } else {
            16
        }
    }

    /// Values for the `override` declarations of `sphere_map.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![("VIEW_DEPENDENT", self.view_dependent as u32 as f64)]
    }
}

impl super::Kernel for Key {
    const NAME: &'static str = "sphere_map";
    fn module(_: Option<crate::Format>) -> String {
        source()
    }
    fn constants(&self) -> Vec<(&'static str, f64)> {
        Key::constants(self)
    }
}
