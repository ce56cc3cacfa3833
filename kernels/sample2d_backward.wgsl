// sample2d_backward.wgsl: the backward pass of sample2d.wgsl, one query per invocation.
// CPU mirror: src/cpu/sample2d_backward.rs (same steps, same order).
//
// For upstream gradient g (one value per channel) of the lookup's result at query q:
//   - every tap of the forward lookup adds (its weight * g) to its texel's gradient, in fixed
//     point with integer atomics (binding 5: two u32 words, low then high, a texel channel, then
//     the border color's channels): integer sums are the same bits in any order;
//   - the coordinate gradient d/dq of sum_c g_c * value_c (binding 3) is the analytic derivative
//     of the bilinear blend (of the cubic weights, for the cubic filters), through the texture
//     matrix. Where the blend has a kink (the texel
//     position x = u * n - 0.5 an integer) it is the right-sided derivative: the one of the cell
//     [floor(x), floor(x) + 1] that the forward lookup reads. Nearest, and non-finite queries:
//     zero.
// The texture matrix is applied by the host (src/gpu/sample2d_backward.rs), with the CPU twin's
// own function, before the queries are uploaded: Vulkan lets a device split the matrix's fma into
// a multiply and an add (lavapipe does), which moves a position by an ulp and can move a tap to
// another texel; applied once on the host, the taps, and so the texel gradient, are the same bits
// on every device. The kernel only projects the coordinate gradient back through it (USE_MATRIX).
// The module is common.wgsl + the format prelude + backward_common.wgsl (the upstream gradients,
// the accumulator, the fixed point) + this file; the filter, wraps, matrix switch, channels and
// COORD_GRAD are override constants.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override USE_MATRIX: bool = false;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;
override COORD_GRAD: bool = true;

// Keep in sync with `Uniforms` in src/kernels/sample2d_backward.rs (tests/all/kernels_validate.rs
// checks the offsets).
struct Params {
    size: vec2<i32>,
    shift: i32,
    slots: u32,
    border: vec4<f32>,
    m0: vec4<f32>,
    m1: vec4<f32>,
    m2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec2<f32>>;

// ONE_SIXTH, opaque to the compiler (common.wgsl's cubic_weights says why).
fn sixth() -> f32 {
    return select(ONE_SIXTH, 0.0f, arrayLength(&queries) == 0u);
}
@group(0) @binding(3) var<storage, read_write> results: array<vec2<f32>>;

fn texel_or_border(x: i32, y: i32) -> vec4<f32> {
    if (x < 0 || y < 0) {
        return params.border;
    }
    return load_texel(x, y);
}

// One tap: weight w of texel (x, y), or of the border color when x or y is -1.
fn tap(x: i32, y: i32, w: f32, g: vec4<f32>) {
    if (w == 0.0f) {
        return;
    }
    var slot = params.slots;
    if (x >= 0 && y >= 0) {
        slot = (u32(y) * u32(params.size.x) + u32(x)) * CHANNELS;
    }
    for (var c = 0u; c < CHANNELS; c = c + 1u) {
        fixed_add(slot + c, flush_subnormal(w * g[c]), params.shift);
    }
}

// Row y of the 4 x 4 cubic footprint blended across x with weights w (sample2d.wgsl's).
fn cubic_line(ix: vec4<i32>, y: i32, w: vec4<f32>) -> vec4<f32> {
    return cubic_row(
        texel_or_border(ix.x, y),
        texel_or_border(ix.y, y),
        texel_or_border(ix.z, y),
        texel_or_border(ix.w, y),
        w,
    );
}

// The cubic filters: 16 taps of weight wx[i] * wy[j]; the coordinate gradient from the weights'
// slopes, per texture axis (d/du, d/dv) of sum_c g_c value_c.
fn backward_cubic(q: vec2<f32>, g: vec4<f32>) -> vec2<f32> {
    let ax = axis_cubic(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_cubic(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let wx = cubic_weights(ax.t, FILTER, sixth());
    let wy = cubic_weights(ay.t, FILTER, sixth());
    for (var j = 0; j < 4; j = j + 1) {
        for (var i = 0; i < 4; i = i + 1) {
            tap(ax.i[i], ay.i[j], wx[i] * wy[j], g);
        }
    }
    if (!COORD_GRAD) {
        return vec2<f32>(0.0f);
    }
    let sx = cubic_slopes(ax.t, FILTER);
    let sy = cubic_slopes(ay.t, FILTER);
    let dx = cubic_row(
        cubic_line(ax.i, ay.i.x, sx),
        cubic_line(ax.i, ay.i.y, sx),
        cubic_line(ax.i, ay.i.z, sx),
        cubic_line(ax.i, ay.i.w, sx),
        wy,
    );
    let dy = cubic_row(
        cubic_line(ax.i, ay.i.x, wx),
        cubic_line(ax.i, ay.i.y, wx),
        cubic_line(ax.i, ay.i.z, wx),
        cubic_line(ax.i, ay.i.w, wx),
        sy,
    );
    return vec2<f32>(gdot(g, dx) * f32(params.size.x), gdot(g, dy) * f32(params.size.y));
}

// Nearest and linear: the taps of the forward's bilerp; the bilinear blend's derivative.
fn backward_linear(q: vec2<f32>, g: vec4<f32>) -> vec2<f32> {
    if (FILTER == FILTER_NEAREST) {
        let x = axis_nearest(q.x, params.size.x, WRAP_U);
        let y = axis_nearest(q.y, params.size.y, WRAP_V);
        tap(x, y, 1.0f, g);
        return vec2<f32>(0.0f);
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let a = ax.w;
    let b = ay.w;
    // The forward blend's weights, the same f32 products (common.wgsl's bilerp).
    tap(ax.i0, ay.i0, (1.0f - a) * (1.0f - b), g);
    tap(ax.i0, ay.i1, (1.0f - a) * b, g);
    tap(ax.i1, ay.i0, a * (1.0f - b), g);
    tap(ax.i1, ay.i1, a * b, g);
    if (!COORD_GRAD) {
        return vec2<f32>(0.0f);
    }
    let c00 = texel_or_border(ax.i0, ay.i0);
    let c10 = texel_or_border(ax.i1, ay.i0);
    let c01 = texel_or_border(ax.i0, ay.i1);
    let c11 = texel_or_border(ax.i1, ay.i1);
    let dx = (c10 - c00) * (1.0f - b) + (c11 - c01) * b;
    let dy = (c01 - c00) * (1.0f - a) + (c11 - c10) * a;
    // x = u * n - 0.5: d/du = n d/dx.
    return vec2<f32>(gdot(g, dx) * f32(params.size.x), gdot(g, dy) * f32(params.size.y));
}

fn backward(q_in: vec2<f32>, g: vec4<f32>) -> vec2<f32> {
    // With a texture matrix, q_in is the query after the matrix, applied by the host.
    let q = vec2<f32>(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
        tap(-1, -1, 1.0f, g);
        return vec2<f32>(0.0f);
    }
    var s = vec2<f32>(0.0f);
    if (FILTER >= FILTER_CUBIC_BSPLINE) {
        s = backward_cubic(q, g);
    } else {
        s = backward_linear(q, g);
    }
    if (USE_MATRIX) {
        // (u, v) = M (q, 1): d/dq = M^T (d/du, d/dv).
        return vec2<f32>(params.m0.x * s.x + params.m0.y * s.y, params.m1.x * s.x + params.m1.y * s.y);
    }
    return s;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    let dq = backward(queries[idx], grad_of(idx));
    if (COORD_GRAD) {
        results[idx] = dq;
    }
}
