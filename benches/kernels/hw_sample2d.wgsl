// The GPU's own sampler, for comparison with texsample's compute-shader filtering (benchmark
// only). Same bindings shape as sample2d.wgsl: queries in, vec4 results out.

@group(0) @binding(0) var tex: texture_2d<f32>;
@group(0) @binding(1) var samp: sampler;
@group(0) @binding(2) var<storage, read> queries: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 64u;
    if (i >= arrayLength(&queries)) {
        return;
    }
    results[i] = textureSampleLevel(tex, samp, queries[i], 0.0);
}
