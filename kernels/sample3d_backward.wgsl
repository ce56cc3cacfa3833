// sample3d_backward.wgsl: the backward pass of sample3d.wgsl (lookups; not carving), one query
// per invocation. CPU mirror: src/cpu/sample3d_backward.rs (same steps, same order).
//
// For upstream gradient g of the lookup's result at query q:
//   - every tap of the trilinear lookup adds (its weight * g) to its texel's gradient in fixed
//     point (backward_common.wgsl). The forward blends lerp(front, back, wz) with front and back
//     bilinear: a front tap weighs bilinear(wx, wy) * (1 - wz), a back tap bilinear * wz;
//   - the coordinate gradient d/dq of sum_c g_c * value_c (binding 3, vec4 a query, w = 0) is the
//     analytic derivative of the trilinear blend, through the texture matrix; at a kink the
//     right-sided one (the cell the forward reads). Nearest, non-finite queries: zero.
// As in sample2d_backward.wgsl, a texture matrix is applied by the host, with the CPU twin's own
// function, before upload (a device may split its fma); the kernel only projects the coordinate
// gradient back through it.
// The module is common.wgsl + the 3D format prelude + backward_common.wgsl + this file.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override WRAP_W: u32 = WRAP_REPEAT;
override USE_MATRIX: bool = false;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;
override COORD_GRAD: bool = true;

// Keep in sync with `Uniforms` in src/kernels/sample3d_backward.rs (tests/all/kernels_validate.rs
// checks the offsets).
struct Params {
    size: vec4<i32>,
    shift: i32,
    slots: u32,
    pad: vec2<u32>,
    border: vec4<f32>,
    m0: vec4<f32>,
    m1: vec4<f32>,
    m2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec4<f32>>;

// ONE_SIXTH, opaque to the compiler (common.wgsl's cubic_weights says why).
fn sixth() -> f32 {
    return select(ONE_SIXTH, 0.0f, arrayLength(&queries) == 0u);
}
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;

fn texel_or_border3(x: i32, y: i32, z: i32) -> vec4<f32> {
    if (x < 0 || y < 0 || z < 0) {
        return params.border;
    }
    return load_texel3(x, y, z);
}

// One tap: weight w of texel (x, y, z), or of the border color when an index is -1.
fn tap3(x: i32, y: i32, z: i32, w: f32, g: vec4<f32>) {
    if (w == 0.0f) {
        return;
    }
    var slot = params.slots;
    if (x >= 0 && y >= 0 && z >= 0) {
        slot = ((u32(z) * u32(params.size.y) + u32(y)) * u32(params.size.x) + u32(x)) * CHANNELS;
    }
    for (var c = 0u; c < CHANNELS; c = c + 1u) {
        fixed_add(slot + c, flush_subnormal(w * g[c]), params.shift);
    }
}

// Row (y, z) of the 4 x 4 x 4 cubic footprint blended across x (sample3d.wgsl's).
fn cubic_line3(ix: vec4<i32>, y: i32, z: i32, w: vec4<f32>) -> vec4<f32> {
    return cubic_row(
        texel_or_border3(ix.x, y, z),
        texel_or_border3(ix.y, y, z),
        texel_or_border3(ix.z, y, z),
        texel_or_border3(ix.w, y, z),
        w,
    );
}

// The tricubic blend with per-axis weights wx, wy, wz (weights or slopes): x, then y, then z.
fn tricubic_with(ix: vec4<i32>, iy: vec4<i32>, iz: vec4<i32>, wx: vec4<f32>, wy: vec4<f32>, wz: vec4<f32>) -> vec4<f32> {
    var s: array<vec4<f32>, 4>;
    for (var k = 0; k < 4; k = k + 1) {
        s[k] = cubic_row(
            cubic_line3(ix, iy.x, iz[k], wx),
            cubic_line3(ix, iy.y, iz[k], wx),
            cubic_line3(ix, iy.z, iz[k], wx),
            cubic_line3(ix, iy.w, iz[k], wx),
            wy,
        );
    }
    return cubic_row(s[0], s[1], s[2], s[3], wz);
}

// The cubic filters: 64 taps of weight (wx[i] * wy[j]) * wz[k]; the coordinate gradient
// (d/du, d/dv, d/dw, before the matrix) from the weights' slopes.
fn backward_cubic(q: vec3<f32>, g: vec4<f32>) -> vec3<f32> {
    let ax = axis_cubic(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_cubic(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let az = axis_cubic(q.z, params.size.z, WRAP_W, WEIGHT_BITS);
    let wx = cubic_weights(ax.t, FILTER, sixth());
    let wy = cubic_weights(ay.t, FILTER, sixth());
    let wz = cubic_weights(az.t, FILTER, sixth());
    for (var k = 0; k < 4; k = k + 1) {
        for (var j = 0; j < 4; j = j + 1) {
            for (var i = 0; i < 4; i = i + 1) {
                tap3(ax.i[i], ay.i[j], az.i[k], (wx[i] * wy[j]) * wz[k], g);
            }
        }
    }
    if (!COORD_GRAD) {
        return vec3<f32>(0.0f);
    }
    let sx = cubic_slopes(ax.t, FILTER);
    let sy = cubic_slopes(ay.t, FILTER);
    let sz = cubic_slopes(az.t, FILTER);
    let dx = tricubic_with(ax.i, ay.i, az.i, sx, wy, wz);
    let dy = tricubic_with(ax.i, ay.i, az.i, wx, sy, wz);
    let dz = tricubic_with(ax.i, ay.i, az.i, wx, wy, sz);
    return vec3<f32>(
        gdot(g, dx) * f32(params.size.x),
        gdot(g, dy) * f32(params.size.y),
        gdot(g, dz) * f32(params.size.z),
    );
}

fn backward(q_in: vec3<f32>, g: vec4<f32>) -> vec3<f32> {
    let q = vec3<f32>(flush_subnormal(q_in.x), flush_subnormal(q_in.y), flush_subnormal(q_in.z));
    if (is_nonfinite(q.x) || is_nonfinite(q.y) || is_nonfinite(q.z)) {
        tap3(-1, -1, -1, 1.0f, g);
        return vec3<f32>(0.0f);
    }
    if (FILTER >= FILTER_CUBIC_BSPLINE) {
        let s = backward_cubic(q, g);
        if (USE_MATRIX) {
            return vec3<f32>(
                params.m0.x * s.x + params.m0.y * s.y + params.m0.z * s.z,
                params.m1.x * s.x + params.m1.y * s.y + params.m1.z * s.z,
                params.m2.x * s.x + params.m2.y * s.y + params.m2.z * s.z,
            );
        }
        return s;
    }
    if (FILTER == FILTER_NEAREST) {
        let x = axis_nearest(q.x, params.size.x, WRAP_U);
        let y = axis_nearest(q.y, params.size.y, WRAP_V);
        let z = axis_nearest(q.z, params.size.z, WRAP_W);
        tap3(x, y, z, 1.0f, g);
        return vec3<f32>(0.0f);
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let az = axis_linear(q.z, params.size.z, WRAP_W, WEIGHT_BITS);
    let a = ax.w;
    let b = ay.w;
    let c = az.w;
    // The bilinear weights of bilerp, then the lerp's (1 - c) and c.
    let w00 = (1.0f - a) * (1.0f - b);
    let w01 = (1.0f - a) * b;
    let w10 = a * (1.0f - b);
    let w11 = a * b;
    tap3(ax.i0, ay.i0, az.i0, w00 * (1.0f - c), g);
    tap3(ax.i0, ay.i1, az.i0, w01 * (1.0f - c), g);
    tap3(ax.i1, ay.i0, az.i0, w10 * (1.0f - c), g);
    tap3(ax.i1, ay.i1, az.i0, w11 * (1.0f - c), g);
    tap3(ax.i0, ay.i0, az.i1, w00 * c, g);
    tap3(ax.i0, ay.i1, az.i1, w01 * c, g);
    tap3(ax.i1, ay.i0, az.i1, w10 * c, g);
    tap3(ax.i1, ay.i1, az.i1, w11 * c, g);
    if (!COORD_GRAD) {
        return vec3<f32>(0.0f);
    }
    let f00 = texel_or_border3(ax.i0, ay.i0, az.i0);
    let f10 = texel_or_border3(ax.i1, ay.i0, az.i0);
    let f01 = texel_or_border3(ax.i0, ay.i1, az.i0);
    let f11 = texel_or_border3(ax.i1, ay.i1, az.i0);
    let k00 = texel_or_border3(ax.i0, ay.i0, az.i1);
    let k10 = texel_or_border3(ax.i1, ay.i0, az.i1);
    let k01 = texel_or_border3(ax.i0, ay.i1, az.i1);
    let k11 = texel_or_border3(ax.i1, ay.i1, az.i1);
    // Per face: the bilinear blend's x and y derivatives; the lerp between the faces.
    let fdx = (f10 - f00) * (1.0f - b) + (f11 - f01) * b;
    let kdx = (k10 - k00) * (1.0f - b) + (k11 - k01) * b;
    let fdy = (f01 - f00) * (1.0f - a) + (f11 - f10) * a;
    let kdy = (k01 - k00) * (1.0f - a) + (k11 - k10) * a;
    let dx = fdx * (1.0f - c) + kdx * c;
    let dy = fdy * (1.0f - c) + kdy * c;
    let dz = bilerp(k00, k10, k01, k11, a, b) - bilerp(f00, f10, f01, f11, a, b);
    let su = gdot(g, dx) * f32(params.size.x);
    let sv = gdot(g, dy) * f32(params.size.y);
    let sw = gdot(g, dz) * f32(params.size.z);
    if (USE_MATRIX) {
        // (u, v, w) = M (q, 1): d/dq = M^T (d/du, d/dv, d/dw).
        return vec3<f32>(
            params.m0.x * su + params.m0.y * sv + params.m0.z * sw,
            params.m1.x * su + params.m1.y * sv + params.m1.z * sw,
            params.m2.x * su + params.m2.y * sv + params.m2.z * sw,
        );
    }
    return vec3<f32>(su, sv, sw);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    let dq = backward(queries[idx].xyz, grad_of(idx));
    if (COORD_GRAD) {
        results[idx] = vec4<f32>(dq, 0.0f);
    }
}
