// cube_sample.wgsl: cube-map lookup by direction, nearest or bilinear within the selected face
// (clamp to edge), one query per invocation. CPU mirror: src/cpu/cube.rs.
//
// The registry builds the module as common.wgsl + the cube format prelude + this file. The
// prelude declares, for the faces' storage format:
//   @group(0) @binding(1) var tex: texture_2d_array<...>;   (layer = face, Vulkan order)
//   fn load_face_texel(x: i32, y: i32, face: i32) -> vec4<f32>;
// Results are always vec4 (one-channel faces give (r, 0, 0, 1)).

override FILTER: u32 = FILTER_LINEAR;

// Keep in sync with `CubeUniforms` in src/gpu/kernels.rs.
struct CubeParams {
    size: i32,
    pad0: i32,
    pad1: i32,
    pad2: i32,
    none_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> cp: CubeParams;
@group(0) @binding(2) var<storage, read> cdirs: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> cresults: array<vec4<f32>>;

fn cube_sample(d: vec3<f32>) -> vec4<f32> {
    let c = cube_face(d);
    if (c.face == CUBE_NONE) {
        return cp.none_color;
    }
    let f = i32(c.face);
    if (FILTER == FILTER_NEAREST) {
        return load_face_texel(axis_nearest(c.s, cp.size, WRAP_CLAMP), axis_nearest(c.t, cp.size, WRAP_CLAMP), f);
    }
    let ax = axis_linear(c.s, cp.size, WRAP_CLAMP, WEIGHT_BITS_MAX);
    let ay = axis_linear(c.t, cp.size, WRAP_CLAMP, WEIGHT_BITS_MAX);
    return bilerp(
        load_face_texel(ax.i0, ay.i0, f),
        load_face_texel(ax.i1, ay.i0, f),
        load_face_texel(ax.i0, ay.i1, f),
        load_face_texel(ax.i1, ay.i1, f),
        ax.w,
        ay.w,
    );
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&cdirs)) {
        return;
    }
    cresults[i] = cube_sample(cdirs[i].xyz);
}
