// cube_prefilter.wgsl: one level of a prefiltered environment, one destination texel per
// invocation: the sum over the base's texels of texel * max(0, d . l)^p * omega inside the
// lobe's cone, and the sum of the weights (the host divides). The lobe, the exponent and the
// cone: src/kernels/cube_prefilter.rs. CPU mirror: src/cpu/cube_prefilter.rs.
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + the cube format prelude + this file
// (load_face_texel(x, y, face, level) reads the base, a cube texture of one level).

// Keep in sync with `Uniforms` in src/kernels/cube_prefilter.rs.
struct Params {
    src_size: i32,
    dst_size: i32,
    power: u32,
    cos_cut: f32,
}

// Keep in sync with `RESULT_STRIDE` in src/kernels/cube_prefilter.rs.
struct Sums {
    acc: vec4<f32>,
    weight: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> texels: array<u32>;
@group(0) @binding(3) var<storage, read_write> sums: array<Sums>;
// Direction (xyz) and solid angle (w) of every texel of the base (4) and of the level (5).
@group(0) @binding(4) var<storage, read> src_table: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> dst_table: array<vec4<f32>>;

// c^p by squaring: the bits of p from the lowest, the same multiplications in the same order
// as the CPU's.
fn pow_int(c: f32, p: u32) -> f32 {
    var r = 1.0f;
    var b = c;
    var e = p;
    loop {
        if (e == 0u) {
            break;
        }
        if ((e & 1u) != 0u) {
            r = r * b;
        }
        e = e >> 1u;
        if (e != 0u) {
            b = b * b;
        }
    }
    return r;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if (k >= arrayLength(&texels)) {
        return;
    }
    let d = dst_table[texels[k]].xyz;
    let n = params.src_size;
    var acc = vec4<f32>(0.0f);
    var wsum = 0.0f;
    for (var f = 0; f < 6; f = f + 1) {
        for (var y = 0; y < n; y = y + 1) {
            for (var x = 0; x < n; x = x + 1) {
                let l = src_table[(f * n + y) * n + x];
                let c = d.x * l.x + d.y * l.y + d.z * l.z;
                if (c > params.cos_cut) {
                    let w = pow_int(c, params.power) * l.w;
                    acc = acc + load_face_texel(x, y, f, 0) * w;
                    wsum = wsum + w;
                }
            }
        }
    }
    sums[k] = Sums(acc, vec4<f32>(wsum, 0.0f, 0.0f, 0.0f));
}
