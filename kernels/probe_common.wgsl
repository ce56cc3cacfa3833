// probe_common.wgsl: runs every function of common.wgsl on a batch of inputs, so that
// tests/all/common_math.rs can hold them bit for bit against src/cpu/common.rs. Not a public kernel.
// `KernelKey::source` (src/kernels/mod.rs) builds it as common.wgsl + this file.

// Keep in sync with `ProbeInput` in src/kernels/probe_common.rs. `fx` holds the bits of a
// coordinate in [-2, 2] for `texel_pos`.
struct ProbeInput {
    u: f32,
    n: i32,
    mode: u32,
    fx: i32,
    i: i32,
    packed: u32,
    m: f32,
    bits: u32,
}

// Keep in sync with `PROBE_OUTPUTS` in src/kernels/probe_common.rs.
const PROBE_OUTPUTS: u32 = 23u;

@group(0) @binding(0) var<storage, read> inputs: array<ProbeInput>;
@group(0) @binding(1) var<storage, read_write> outputs: array<u32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if (k >= arrayLength(&inputs)) {
        return;
    }
    let a = inputs[k];
    let o = k * PROBE_OUTPUTS;
    outputs[o + 0u] = select(0u, 1u, is_nonfinite(a.u));
    outputs[o + 1u] = bitcast<u32>(flush_subnormal(a.u));
    let tp0 = texel_pos(bitcast<f32>(a.fx), a.n, 0);
    let tp1 = texel_pos(bitcast<f32>(a.fx), a.n, FIX_HALF);
    outputs[o + 2u] = bitcast<u32>(tp0.i);
    outputs[o + 3u] = bitcast<u32>(tp0.frac);
    outputs[o + 4u] = bitcast<u32>(tp1.i);
    outputs[o + 5u] = bitcast<u32>(tp1.frac);
    outputs[o + 6u] = bitcast<u32>(weight(tp1.frac, a.bits));
    outputs[o + 7u] = bitcast<u32>(wrap_index(a.i, a.n, a.mode));
    let c = unpack_rgba8(a.packed);
    outputs[o + 8u] = bitcast<u32>(c.x);
    outputs[o + 9u] = bitcast<u32>(c.y);
    outputs[o + 10u] = bitcast<u32>(c.z);
    outputs[o + 11u] = bitcast<u32>(c.w);
    outputs[o + 12u] = bitcast<u32>(INV_255);
    outputs[o + 20u] = bitcast<u32>(unpack_unorm8(a.packed));
    // The coordinate functions take finite, flushed coordinates only (as the kernels call them).
    let u = flush_subnormal(a.u);
    if (!is_nonfinite(u)) {
        let r = reduce_period(u, a.mode);
        outputs[o + 13u] = bitcast<u32>(r);
        let tr = texel_pos(r, a.n, FIX_HALF);
        outputs[o + 14u] = bitcast<u32>(tr.i);
        outputs[o + 22u] = bitcast<u32>(tr.frac);
        outputs[o + 15u] = bitcast<u32>(axis_nearest(u, a.n, a.mode));
        let al = axis_linear(u, a.n, a.mode, a.bits);
        outputs[o + 16u] = bitcast<u32>(al.i0);
        outputs[o + 17u] = bitcast<u32>(al.i1);
        outputs[o + 18u] = bitcast<u32>(al.w);
        // An affine map with the input as both coordinates: (m u + 0.25 u + 1e-3, ...).
        let q = apply_matrix(vec3<f32>(a.m, 0.25f, 0.0f), vec3<f32>(0.25f, a.m, 0.0f), vec3<f32>(1e-3f, -1e-3f, 1.0f), vec2<f32>(u, u));
        outputs[o + 19u] = bitcast<u32>(q.x);
        // The sphere map's clamp, on (u, u + 0.5) (its inputs are finite, never -0.0).
        outputs[o + 21u] = bitcast<u32>(unit_square(vec2<f32>(u, u + 0.5f)).y);
    }
}
