// Bounds for the benchmark, measured on the same device in the same run:
// - stream: read each query, write a result as large as ours (no texture);
// - gather: read the 2x2 texel footprint of each query from the texture texsample uploaded and
//   sum it (indices clamped; no wrap, no weights).
// TEXEL is replaced by the benchmark with `u32` (rgba8unorm, stored packed) or `f32`.

@group(0) @binding(0) var tex: texture_2d<TEXEL>;
@group(0) @binding(2) var<storage, read> queries: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn stream(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&queries)) {
        return;
    }
    let q = queries[i];
    results[i] = vec4<f32>(q, q);
}

@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&queries)) {
        return;
    }
    let n = vec2<i32>(textureDimensions(tex));
    let p = clamp(vec2<i32>(floor(queries[i] * vec2<f32>(n) - 0.5)), vec2<i32>(0), n - 2);
    let s = textureLoad(tex, p, 0) + textureLoad(tex, p + vec2<i32>(1, 0), 0)
        + textureLoad(tex, p + vec2<i32>(0, 1), 0) + textureLoad(tex, p + vec2<i32>(1, 1), 0);
    results[i] = vec4<f32>(s);
}
