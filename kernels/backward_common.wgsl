// backward_common.wgsl: what every backward kernel shares, after common.wgsl and the format
// prelude: the upstream gradients (binding 4: CHANNELS f32 a query), the accumulator of the
// texel gradient (binding 5: two u32 words, low then high, a texel channel, then the border
// color's channels) and the fixed point it is summed in.
// CPU mirror: src/cpu/backward_common.rs (same steps; there the integer is an i64); the fixed
// point's host side and its rules: src/kernels/backward_common.rs (`to_fixed` is this file's
// `fixed_add` integer, tested equal to round(p * 2^shift)).
//
// Integer sums are the same bits in any order: on any device, thread count and chunking, the
// texel gradient is the same.

override CHANNELS: u32 = 4u;

@group(0) @binding(4) var<storage, read> grads: array<f32>;
@group(0) @binding(5) var<storage, read_write> acc: array<atomic<u32>>;

fn grad_of(idx: u32) -> vec4<f32> {
    if (CHANNELS == 1u) {
        return vec4<f32>(grads[idx], 0.0f, 0.0f, 0.0f);
    }
    let k = 4u * idx;
    return vec4<f32>(grads[k], grads[k + 1u], grads[k + 2u], grads[k + 3u]);
}

// sum_c g_c d_c, in channel order (no fused multiply-add).
fn gdot(g: vec4<f32>, d: vec4<f32>) -> f32 {
    if (CHANNELS == 1u) {
        return g.x * d.x;
    }
    return ((g.x * d.x + g.y * d.y) + g.z * d.z) + g.w * d.w;
}

// Adds round(p * 2^shift) (half away from zero) to slot `slot`: p = m * 2^(e - 150), so the
// integer is m shifted by s = e - 150 + shift (s <= 38 by the choice of shift), formed in two
// u32 words, negated in two's complement, and added with a carry into the high word.
fn fixed_add(slot: u32, p: f32, shift: i32) {
    let b = bitcast<u32>(p);
    let e = i32((b >> 23u) & 255u);
    if (e == 0 || e == 255) {
        return;
    }
    let m = (b & 0x7fffffu) | 0x800000u;
    let s = e - 150 + shift;
    var lo = 0u;
    var hi = 0u;
    if (s >= 32) {
        hi = m << u32(s - 32);
    } else if (s > 0) {
        lo = m << u32(s);
        hi = m >> u32(32 - s);
    } else if (s == 0) {
        lo = m;
    } else if (s >= -24) {
        let t = u32(-s);
        lo = (m + (1u << (t - 1u))) >> t;
    }
    if (lo == 0u && hi == 0u) {
        return;
    }
    if ((b >> 31u) != 0u) {
        lo = ~lo + 1u;
        hi = ~hi + select(0u, 1u, lo == 0u);
    }
    let old = atomicAdd(&acc[2u * slot], lo);
    let h = hi + select(0u, 1u, old + lo < old);
    if (h != 0u) {
        atomicAdd(&acc[2u * slot + 1u], h);
    }
}
