// sample3d.wgsl: bulk 3D texture lookup and volumetric carving, one query per invocation.
// CPU mirror: src/cpu/sample3d.rs (`sample_3d`, same steps, same order).
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + the 3D format prelude + this file. The
// prelude declares, for the texture's storage format:
//   @group(0) @binding(1) var tex: texture_3d<...>;
//   alias Out = vec4<f32> | f32;
//   fn load_texel3(x: i32, y: i32, z: i32) -> vec4<f32>;
//   fn to_out(v: vec4<f32>) -> Out;
// Filter, wrap modes, matrix use, carving and weight bits are override constants.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override WRAP_W: u32 = WRAP_REPEAT;
override USE_MATRIX: bool = false;
override CARVE: bool = false;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;
// The derivative kernel: per query three `Out`s, d value / d q.x, d q.y, d q.z of every channel
// (through the matrix and the carving map; linear right-sided at kinks, nearest and non-finite
// queries zero), instead of the value.
override DERIVS: bool = false;

// Keep in sync with `Uniforms` in src/kernels/sample3d.rs (tests/all/kernels_validate.rs checks
// the offsets).
struct Params {
    size: vec4<i32>,
    border: vec4<f32>,
    m0: vec4<f32>,
    m1: vec4<f32>,
    m2: vec4<f32>,
    m3: vec4<f32>,
    // Carving: t = (p - carve_min) * carve_scale per axis; an axis with scale 0 (a flat
    // bounding box) maps every position to t = 0.5.
    carve_min: vec4<f32>,
    carve_scale: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec4<f32>>;

// ONE_SIXTH, opaque to the compiler (common.wgsl's cubic_weights says why).
fn sixth() -> f32 {
    return select(ONE_SIXTH, 0.0f, arrayLength(&queries) == 0u);
}
@group(0) @binding(3) var<storage, read_write> results: array<Out>;

fn texel_or_border3(x: i32, y: i32, z: i32) -> vec4<f32> {
    if (x < 0 || y < 0 || z < 0) {
        return params.border;
    }
    return load_texel3(x, y, z);
}

fn flush3(q: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(flush_subnormal(q.x), flush_subnormal(q.y), flush_subnormal(q.z));
}

fn nonfinite3(q: vec3<f32>) -> bool {
    return is_nonfinite(q.x) || is_nonfinite(q.y) || is_nonfinite(q.z);
}

// Row (y, z) of the 4 x 4 x 4 cubic footprint, blended across x with weights w.
fn cubic_line3(ix: vec4<i32>, y: i32, z: i32, w: vec4<f32>) -> vec4<f32> {
    return cubic_row(
        texel_or_border3(ix.x, y, z),
        texel_or_border3(ix.y, y, z),
        texel_or_border3(ix.z, y, z),
        texel_or_border3(ix.w, y, z),
        w,
    );
}

// Slice z of the footprint, blended across x (weights wx) then y (weights wy).
fn cubic_slice3(ix: vec4<i32>, iy: vec4<i32>, z: i32, wx: vec4<f32>, wy: vec4<f32>) -> vec4<f32> {
    return cubic_row(
        cubic_line3(ix, iy.x, z, wx),
        cubic_line3(ix, iy.y, z, wx),
        cubic_line3(ix, iy.z, z, wx),
        cubic_line3(ix, iy.w, z, wx),
        wy,
    );
}

// The tricubic blend: across x, then y, then z (the cubic filters of common.wgsl).
fn tricubic(q: vec3<f32>) -> vec4<f32> {
    let ax = axis_cubic(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_cubic(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let az = axis_cubic(q.z, params.size.z, WRAP_W, WEIGHT_BITS);
    let wx = cubic_weights(ax.t, FILTER, sixth());
    let wy = cubic_weights(ay.t, FILTER, sixth());
    return tricubic_with(ax.i, ay.i, az.i, wx, wy, cubic_weights(az.t, FILTER, sixth()));
}

// The query after the flush, the carving map and the matrix; `ok` false for a non-finite one.
struct Coords3 {
    q: vec3<f32>,
    ok: bool,
}

fn coords3(q_in: vec3<f32>) -> Coords3 {
    var q = flush3(q_in);
    if (nonfinite3(q)) {
        return Coords3(q, false);
    }
    if (CARVE) {
        let t = (q - params.carve_min.xyz) * params.carve_scale.xyz;
        q = flush3(select(t, vec3<f32>(0.5f), params.carve_scale.xyz == vec3<f32>(0.0f)));
        if (nonfinite3(q)) {
            return Coords3(q, false);
        }
    }
    if (USE_MATRIX) {
        q = flush3(apply_matrix3(params.m0, params.m1, params.m2, params.m3, q));
        if (nonfinite3(q)) {
            return Coords3(q, false);
        }
    }
    return Coords3(q, true);
}

fn sample(q_in: vec3<f32>) -> vec4<f32> {
    let c = coords3(q_in);
    if (!c.ok) {
        return params.border;
    }
    let q = c.q;
    if (FILTER >= FILTER_CUBIC_BSPLINE) {
        return tricubic(q);
    }
    if (FILTER == FILTER_NEAREST) {
        let x = axis_nearest(q.x, params.size.x, WRAP_U);
        let y = axis_nearest(q.y, params.size.y, WRAP_V);
        let z = axis_nearest(q.z, params.size.z, WRAP_W);
        return texel_or_border3(x, y, z);
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let az = axis_linear(q.z, params.size.z, WRAP_W, WEIGHT_BITS);
    let front = bilerp(
        texel_or_border3(ax.i0, ay.i0, az.i0),
        texel_or_border3(ax.i1, ay.i0, az.i0),
        texel_or_border3(ax.i0, ay.i1, az.i0),
        texel_or_border3(ax.i1, ay.i1, az.i0),
        ax.w,
        ay.w,
    );
    let back = bilerp(
        texel_or_border3(ax.i0, ay.i0, az.i1),
        texel_or_border3(ax.i1, ay.i0, az.i1),
        texel_or_border3(ax.i0, ay.i1, az.i1),
        texel_or_border3(ax.i1, ay.i1, az.i1),
        ax.w,
        ay.w,
    );
    return lerp(front, back, az.w);
}

// The tricubic blend with per-axis weights (or slopes) wx, wy, wz: x, then y, then z.
fn tricubic_with(ix: vec4<i32>, iy: vec4<i32>, iz: vec4<i32>, wx: vec4<f32>, wy: vec4<f32>, wz: vec4<f32>) -> vec4<f32> {
    return cubic_row(
        cubic_slice3(ix, iy, iz.x, wx, wy),
        cubic_slice3(ix, iy, iz.y, wx, wy),
        cubic_slice3(ix, iy, iz.z, wx, wy),
        cubic_slice3(ix, iy, iz.w, wx, wy),
        wz,
    );
}

// Per channel (d/du, d/dv, d/dw) at texture coordinates q: the backward pass's formulas
// (sample3d_backward.wgsl) per channel.
fn partials3(q: vec3<f32>) -> array<vec4<f32>, 3> {
    let n = vec3<f32>(params.size.xyz);
    if (FILTER >= FILTER_CUBIC_BSPLINE) {
        let ax = axis_cubic(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
        let ay = axis_cubic(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
        let az = axis_cubic(q.z, params.size.z, WRAP_W, WEIGHT_BITS);
        let wx = cubic_weights(ax.t, FILTER, sixth());
        let wy = cubic_weights(ay.t, FILTER, sixth());
        let wz = cubic_weights(az.t, FILTER, sixth());
        let sx = cubic_slopes(ax.t, FILTER);
        let sy = cubic_slopes(ay.t, FILTER);
        let sz = cubic_slopes(az.t, FILTER);
        return array<vec4<f32>, 3>(
            tricubic_with(ax.i, ay.i, az.i, sx, wy, wz) * n.x,
            tricubic_with(ax.i, ay.i, az.i, wx, sy, wz) * n.y,
            tricubic_with(ax.i, ay.i, az.i, wx, wy, sz) * n.z,
        );
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let az = axis_linear(q.z, params.size.z, WRAP_W, WEIGHT_BITS);
    let a = ax.w;
    let b = ay.w;
    let c = az.w;
    let f00 = texel_or_border3(ax.i0, ay.i0, az.i0);
    let f10 = texel_or_border3(ax.i1, ay.i0, az.i0);
    let f01 = texel_or_border3(ax.i0, ay.i1, az.i0);
    let f11 = texel_or_border3(ax.i1, ay.i1, az.i0);
    let k00 = texel_or_border3(ax.i0, ay.i0, az.i1);
    let k10 = texel_or_border3(ax.i1, ay.i0, az.i1);
    let k01 = texel_or_border3(ax.i0, ay.i1, az.i1);
    let k11 = texel_or_border3(ax.i1, ay.i1, az.i1);
    let fdx = (f10 - f00) * (1.0f - b) + (f11 - f01) * b;
    let kdx = (k10 - k00) * (1.0f - b) + (k11 - k01) * b;
    let fdy = (f01 - f00) * (1.0f - a) + (f11 - f10) * a;
    let kdy = (k01 - k00) * (1.0f - a) + (k11 - k10) * a;
    let dx = fdx * (1.0f - c) + kdx * c;
    let dy = fdy * (1.0f - c) + kdy * c;
    let dz = bilerp(k00, k10, k01, k11, a, b) - bilerp(f00, f10, f01, f11, a, b);
    return array<vec4<f32>, 3>(dx * n.x, dy * n.y, dz * n.z);
}

// d value / d q: through the matrix's transpose, then the carving map's scale.
fn derivs3(q_in: vec3<f32>) -> array<vec4<f32>, 3> {
    let c = coords3(q_in);
    if (!c.ok || FILTER == FILTER_NEAREST) {
        return array<vec4<f32>, 3>(vec4<f32>(0.0f), vec4<f32>(0.0f), vec4<f32>(0.0f));
    }
    var d = partials3(c.q);
    if (USE_MATRIX) {
        let e = d;
        d[0] = e[0] * params.m0.x + e[1] * params.m0.y + e[2] * params.m0.z;
        d[1] = e[0] * params.m1.x + e[1] * params.m1.y + e[2] * params.m1.z;
        d[2] = e[0] * params.m2.x + e[1] * params.m2.y + e[2] * params.m2.z;
    }
    if (CARVE) {
        d[0] = d[0] * params.carve_scale.x;
        d[1] = d[1] * params.carve_scale.y;
        d[2] = d[2] * params.carve_scale.z;
    }
    return d;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    if (DERIVS) {
        let d = derivs3(queries[idx].xyz);
        results[3u * idx] = to_out(d[0]);
        results[3u * idx + 1u] = to_out(d[1]);
        results[3u * idx + 2u] = to_out(d[2]);
        return;
    }
    results[idx] = to_out(sample(queries[idx].xyz));
}
