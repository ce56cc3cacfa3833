// sphere_map.wgsl: normals (and view directions) -> sphere-map uv, one query per invocation.
// CPU mirror: src/cpu/sphere_map.rs; the math is `sphere_uv_*` in common.wgsl.
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + this file. Bindings as every one-shot kernel
// (see `record_bulk` in src/gpu/dispatch.rs): 2 = the input, 3 = the results (no uniforms).

override VIEW_DEPENDENT: bool = false;

// The normals, one vec4 each; view-dependent: (normal, view direction) pairs, two vec4 each.
@group(0) @binding(2) var<storage, read> input: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> uvs: array<vec2<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&uvs)) {
        return;
    }
    if (VIEW_DEPENDENT) {
        uvs[i] = sphere_uv_view(input[2u * i].xyz, input[2u * i + 1u].xyz);
    } else {
        uvs[i] = sphere_uv_parallel(input[i].xyz);
    }
}
