// sample2d_mip_backward.wgsl: the backward pass of sample2d_mip.wgsl, one probe per invocation.
// CPU mirror: src/cpu/sample2d_mip_backward.rs (same steps, same order).
//
// A mip-mapped query reads one probe (isotropic) or `taps` probes along its footprint's axis
// (anisotropic), each a lookup at the query's lod: one level, or two blended by the lod's
// fraction t. The host (src/gpu/sample2d_mip_backward.rs) plans every query with the CPU twin's
// own functions (texture matrix, lod from the footprint, the probes' positions): these are the
// steps where a device may split or fuse an fma and move a probe to another texel, so done once
// on the host the taps, and the texel gradient, are the same bits on every device. Each probe
// arrives as (u, v, the lod's bits, its weight: 1, or 1 / taps) with its query's upstream
// gradient g (binding 4: one a probe; the host repeats a query's for each of its probes), and:
//   - every tap of the probe's lookup adds (its bilinear weight * the level's weight * g) to its
//     texel's gradient, in the fixed point of backward_common.wgsl (binding 5: the levels' texel
//     channels one level after another, each row by row, then the border color's channels); the
//     level weights are w (1 - t) and w t, the f32 products, as the forward's lerp reads them;
//   - the probe's coordinate gradient (binding 3, not weighted): d/d(u, v) of sum_c g_c value_c
//     of its lookup, the bilinear blend's derivative times the level's size, blended across
//     levels as the forward's lerp; right-sided at texel boundaries (sample2d_backward.wgsl).
//     The host adds a query's probes in order, times 1 / taps, and projects through the matrix.
//     The lod is a staircase of 1/256 steps of the footprint: its derivative is zero, and so is
//     that of the footprint's taps and axis; nearest, and non-finite probes: zero.
// The module is common.wgsl + the format prelude (all levels) + backward_common.wgsl + this file.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;
override MIP_FILTER: u32 = FILTER_LINEAR;
override COORD_GRAD: bool = true;

// Keep in sync with `Uniforms` in src/kernels/sample2d_mip_backward.rs (tests/all/kernels_validate.rs
// checks the offsets).
struct Params {
    size: vec2<i32>,
    levels: i32,
    shift: i32,
    slots: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
    border: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<vec2<f32>>;

fn level_size(level: i32) -> vec2<i32> {
    return max(vec2<i32>(1), params.size >> vec2<u32>(u32(level)));
}

// The first texel of `level` among all levels' texels.
fn level_offset(level: i32) -> u32 {
    var o = 0u;
    for (var k = 0; k < level; k = k + 1) {
        let n = level_size(k);
        o = o + u32(n.x) * u32(n.y);
    }
    return o;
}

fn texel_or_border(x: i32, y: i32, level: i32) -> vec4<f32> {
    if (x < 0 || y < 0) {
        return params.border;
    }
    return load_texel_level(x, y, level);
}

// One tap: weight w of texel (x, y) of `level` (base `offset`, `width` texels a row), or of the
// border color when x or y is -1.
fn tap(x: i32, y: i32, offset: u32, width: i32, w: f32, g: vec4<f32>) {
    if (w == 0.0f) {
        return;
    }
    var slot = params.slots;
    if (x >= 0 && y >= 0) {
        slot = (offset + u32(y) * u32(width) + u32(x)) * CHANNELS;
    }
    for (var c = 0u; c < CHANNELS; c = c + 1u) {
        fixed_add(slot + c, flush_subnormal(w * g[c]), params.shift);
    }
}

// One level's lookup at q with weight lw: its taps, and (COORD_GRAD) its d/d(u, v).
fn backward_level(q: vec2<f32>, level: i32, lw: f32, g: vec4<f32>) -> vec2<f32> {
    let n = level_size(level);
    let offset = level_offset(level);
    if (FILTER == FILTER_NEAREST) {
        tap(axis_nearest(q.x, n.x, WRAP_U), axis_nearest(q.y, n.y, WRAP_V), offset, n.x, lw, g);
        return vec2<f32>(0.0f);
    }
    let ax = axis_linear(q.x, n.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, n.y, WRAP_V, WEIGHT_BITS);
    let a = ax.w;
    let b = ay.w;
    // The forward blend's weights, the same f32 products (common.wgsl's bilerp), times lw.
    tap(ax.i0, ay.i0, offset, n.x, ((1.0f - a) * (1.0f - b)) * lw, g);
    tap(ax.i0, ay.i1, offset, n.x, ((1.0f - a) * b) * lw, g);
    tap(ax.i1, ay.i0, offset, n.x, (a * (1.0f - b)) * lw, g);
    tap(ax.i1, ay.i1, offset, n.x, (a * b) * lw, g);
    if (!COORD_GRAD) {
        return vec2<f32>(0.0f);
    }
    let c00 = texel_or_border(ax.i0, ay.i0, level);
    let c10 = texel_or_border(ax.i1, ay.i0, level);
    let c01 = texel_or_border(ax.i0, ay.i1, level);
    let c11 = texel_or_border(ax.i1, ay.i1, level);
    let dx = (c10 - c00) * (1.0f - b) + (c11 - c01) * b;
    let dy = (c01 - c00) * (1.0f - a) + (c11 - c10) * a;
    return vec2<f32>(gdot(g, dx) * f32(n.x), gdot(g, dy) * f32(n.y));
}

// One probe: position q (after the matrix; non-finite: the border), lod (clamped to the chain),
// weight w.
fn backward(q: vec2<f32>, lod: i32, w: f32, g: vec4<f32>) -> vec2<f32> {
    if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
        tap(-1, -1, 0u, 1, w, g);
        return vec2<f32>(0.0f);
    }
    let m = mip_pick(lod, MIP_FILTER);
    if (m.t == 0.0f) {
        return backward_level(q, m.level, w, g);
    }
    let da = backward_level(q, m.level, w * (1.0f - m.t), g);
    let db = backward_level(q, m.level + 1, w * m.t, g);
    // As the forward's lerp: a + (b - a) t.
    return da + (db - da) * m.t;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    let p = queries[idx];
    let dq = backward(p.xy, bitcast<i32>(p.z), p.w, grad_of(idx));
    if (COORD_GRAD) {
        results[idx] = dq;
    }
}
