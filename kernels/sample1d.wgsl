// sample1d.wgsl: bulk 1D texture lookup, one query per invocation.
// CPU mirror: src/cpu/sample1d.rs (`sample_1d`, same steps, same order).
//
// A 1D texture is a width x 1 2D texture: `KernelKey::source` (src/kernels/mod.rs) builds the module as
//   common.wgsl + the 2D format prelude (load_texel(x, 0), Out, to_out) + this file.
// The filter, the wrap mode and the weight bits are override constants.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;

// Keep in sync with `Uniforms` in src/kernels/sample1d.rs.
struct Params {
    size: vec4<i32>,
    border: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<f32>;
@group(0) @binding(3) var<storage, read_write> results: array<Out>;

fn texel_or_border(x: i32) -> vec4<f32> {
    if (x < 0) {
        return params.border;
    }
    return load_texel(x, 0);
}

fn sample(u_in: f32) -> vec4<f32> {
    let u = flush_subnormal(u_in);
    if (is_nonfinite(u)) {
        return params.border;
    }
    if (FILTER == FILTER_NEAREST) {
        return texel_or_border(axis_nearest(u, params.size.x, WRAP_U));
    }
    let a = axis_linear(u, params.size.x, WRAP_U, WEIGHT_BITS);
    return lerp(texel_or_border(a.i0), texel_or_border(a.i1), a.w);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    results[idx] = to_out(sample(queries[idx]));
}
