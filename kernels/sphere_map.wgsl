// sphere_map.wgsl: normals (and view directions) -> sphere-map uv, one query per invocation.
// CPU mirror: src/cpu/sphere.rs; the math is `sphere_uv_*` in common.wgsl.
// The registry builds the module as common.wgsl + this file.

override VIEW_DEPENDENT: bool = false;

@group(0) @binding(0) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> views: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> uvs: array<vec2<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&normals)) {
        return;
    }
    if (VIEW_DEPENDENT) {
        uvs[i] = sphere_uv_view(normals[i].xyz, views[i].xyz);
    } else {
        uvs[i] = sphere_uv_parallel(normals[i].xyz);
    }
}
