//! The CPU twin of `kernels/probe_common.wgsl` (tests only): every function of `common.rs` on
//! a [`ProbeInput`], output for output as the WGSL probe writes them, so that
//! `tests/all/common_math.rs` can hold the two languages together bit for bit.

use super::common::*;
use crate::kernels::probe_common::{ProbeInput, PROBE_OUTPUTS};

/// The CPU side of probe_common.wgsl, line for line.
pub fn probe(a: &ProbeInput) -> [u32; PROBE_OUTPUTS] {
    let mut o = [0u32; PROBE_OUTPUTS];
    o[0] = is_nonfinite(a.u) as u32;
    o[1] = flush_subnormal(a.u).to_bits();
    let tp0 = texel_pos(f32::from_bits(a.fx as u32), a.n, 0);
    let tp1 = texel_pos(f32::from_bits(a.fx as u32), a.n, FIX_HALF);
    o[2] = tp0.i as u32;
    o[3] = tp0.frac as u32;
    o[4] = tp1.i as u32;
    o[5] = tp1.frac as u32;
    o[6] = weight(tp1.frac, a.bits).to_bits();
    o[7] = wrap_index(a.i, a.n, a.mode) as u32;
    let c = unpack_rgba8(a.packed);
    o[8] = c.x.to_bits();
    o[9] = c.y.to_bits();
    o[10] = c.z.to_bits();
    o[11] = c.w.to_bits();
    o[12] = INV_255.to_bits();
    o[20] = unpack_unorm8(a.packed as u8).to_bits();
    let u = flush_subnormal(a.u);
    if !is_nonfinite(u) {
        let r = reduce_period(u, a.mode);
        o[13] = r.to_bits();
        let tr = texel_pos(r, a.n, FIX_HALF);
        o[14] = tr.i as u32;
        o[22] = tr.frac as u32;
        o[15] = axis_nearest(u, a.n, a.mode) as u32;
        let al = axis_linear(u, a.n, a.mode, a.bits);
        o[16] = al.i0 as u32;
        o[17] = al.i1 as u32;
        o[18] = al.w.to_bits();
        let q = apply_matrix(
            glam::Vec3::new(a.m, 0.25, 0.0),
            glam::Vec3::new(0.25, a.m, 0.0),
            glam::Vec3::new(1e-3, -1e-3, 1.0),
            glam::Vec2::new(u, u),
        );
        o[19] = q.x.to_bits();
        o[21] = unit_square(glam::Vec2::new(u, u + 0.5)).y.to_bits();
    }
    o
}
