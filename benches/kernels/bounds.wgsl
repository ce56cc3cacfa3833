// Bounds for the benchmark, measured on the same device in the same run:
// - stream: read each query, write a result as large as ours (no texture);
// - gather: read the 2x2 texel footprint of each query from the texture texsample uploaded and
//   sum it (indices clamped; no wrap, no weights).
// TEXEL is replaced by the benchmark with `u32` (rgba8unorm, stored packed) or `f32`.

override REPEAT: bool = false;

@group(0) @binding(0) var tex: texture_2d<TEXEL>;
@group(0) @binding(2) var<storage, read> queries: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn stream(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 64u;
    if (i >= arrayLength(&queries)) {
        return;
    }
    let q = queries[i];
    results[i] = vec4<f32>(q, q);
}

@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 64u;
    if (i >= arrayLength(&queries)) {
        return;
    }
    let n = vec2<i32>(textureDimensions(tex));
    let f = vec2<i32>(floor(queries[i] * vec2<f32>(n) - 0.5));
    var p0 = clamp(f, vec2<i32>(0), n - 1);
    var p1 = clamp(f + 1, vec2<i32>(0), n - 1);
    if (REPEAT) {
        p0 = f & (n - 1);
        p1 = (f + 1) & (n - 1);
    }
    let s = textureLoad(tex, p0, 0) + textureLoad(tex, vec2<i32>(p1.x, p0.y), 0)
        + textureLoad(tex, vec2<i32>(p0.x, p1.y), 0) + textureLoad(tex, p1, 0);
    results[i] = vec4<f32>(s);
}
