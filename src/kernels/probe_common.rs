//! `kernels/probe_common.wgsl`: a test probe that runs every function of `common.wgsl` on
//! [`ProbeInput`]s and writes [`PROBE_OUTPUTS`] u32 each (tests/all/common_math.rs holds them to the
//! CPU twins in `src/cpu/common.rs` bit for bit).

use super::with_common;
use bytemuck::{Pod, Zeroable};

/// The probe's WGSL, after `common.wgsl`.
pub const WGSL: &str = include_str!("../../kernels/probe_common.wgsl");

/// The full WGSL.
pub fn source() -> String {
    with_common(WGSL)
}

/// The pipeline key: one module, nothing to specialize.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key;

/// `ProbeInput` of `probe_common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, Default)]
pub struct ProbeInput {
    pub u: f32,
    pub n: i32,
    pub mode: u32,
    pub fx: i32,
    pub i: i32,
    pub packed: u32,
    pub m: f32,
    pub bits: u32,
}

impl ProbeInput {
    /// Field names and byte offsets, in declaration order, to compare with the WGSL struct.
    pub fn layout() -> [(&'static str, usize); 8] {
        use std::mem::offset_of;
        [
            ("u", offset_of!(Self, u)),
            ("n", offset_of!(Self, n)),
            ("mode", offset_of!(Self, mode)),
            ("fx", offset_of!(Self, fx)),
            ("i", offset_of!(Self, i)),
            ("packed", offset_of!(Self, packed)),
            ("m", offset_of!(Self, m)),
            ("bits", offset_of!(Self, bits)),
        ]
    }
}

/// u32 outputs per probe input (`PROBE_OUTPUTS` in the WGSL).
pub const PROBE_OUTPUTS: usize = 23;

impl super::Kernel for Key {
    const NAME: &'static str = "probe_common";
    fn module(_: Option<crate::Format>) -> String {
        source()
    }
}
