// cube_face.wgsl: direction -> (face, s, t), one query per invocation. CPU mirror:
// src/cpu/cube_face.rs; the math itself is `cube_face` in common.wgsl.
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + this file. Bindings as every one-shot kernel
// (see `record_bulk` in src/gpu/dispatch.rs): 2 = the input, 3 = the results (no uniforms).

// Keep in sync with `FaceCoord` in src/kernels/cube_face.rs.
struct CubeOut {
    face: u32,
    s: f32,
    t: f32,
    pad: u32,
}

@group(0) @binding(2) var<storage, read> dirs: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> coords: array<CubeOut>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&dirs)) {
        return;
    }
    let c = cube_face(dirs[i].xyz);
    coords[i] = CubeOut(c.face, c.s, c.t, 0u);
}
