// sample2d.wgsl: bulk 2D texture lookup, one query per invocation.
// CPU mirror: src/cpu/sample2d.rs (same steps, same order).
//
// The registry (src/gpu/kernels.rs) builds the module as
//   common.wgsl + the format prelude + this file.
// The prelude declares, for the texture's storage format:
//   @group(0) @binding(1) var tex: texture_2d<...>;
//   alias Out = vec4<f32> | f32;
//   fn load_texel(x: i32, y: i32) -> vec4<f32>;
//   fn to_out(v: vec4<f32>) -> Out;
// The filter, the wrap modes and the matrix switch are override constants, so each scene gets a
// pipeline compiled for exactly what it uses, with no per-query branch on a fixed mode.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override USE_MATRIX: bool = false;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;

// Keep in sync with `Sample2dUniforms` in src/gpu/kernels.rs (tests/kernels_validate.rs checks
// the offsets).
struct Params {
    size: vec2<i32>,
    pad: vec2<i32>,
    border: vec4<f32>,
    m0: vec4<f32>,
    m1: vec4<f32>,
    m2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<Out>;

fn texel_or_border(x: i32, y: i32) -> vec4<f32> {
    if (x < 0 || y < 0) {
        return params.border;
    }
    return load_texel(x, y);
}

fn sample(q_in: vec2<f32>) -> vec4<f32> {
    var q = vec2<f32>(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
        return params.border;
    }
    if (USE_MATRIX) {
        q = apply_matrix(params.m0.xyz, params.m1.xyz, params.m2.xyz, q);
        q = vec2<f32>(flush_subnormal(q.x), flush_subnormal(q.y));
        if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
            return params.border;
        }
    }
    if (FILTER == FILTER_NEAREST) {
        let x = axis_nearest(q.x, params.size.x, WRAP_U);
        let y = axis_nearest(q.y, params.size.y, WRAP_V);
        return texel_or_border(x, y);
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    return bilerp(
        texel_or_border(ax.i0, ay.i0),
        texel_or_border(ax.i1, ay.i0),
        texel_or_border(ax.i0, ay.i1),
        texel_or_border(ax.i1, ay.i1),
        ax.w,
        ay.w,
    );
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    results[idx] = to_out(sample(queries[idx]));
}
