// sample2d.wgsl: bulk 2D texture lookup, one query per invocation.
// CPU mirror: src/cpu/sample2d.rs (same steps, same order).
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as
//   common.wgsl + the format prelude + this file.
// The prelude declares, for the texture's storage format:
//   @group(0) @binding(1) var tex: texture_2d<...>;
//   alias Out = vec4<f32> | f32;
//   fn load_texel(x: i32, y: i32) -> vec4<f32>;
//   fn to_out(v: vec4<f32>) -> Out;
// The filter, the wrap modes and the matrix switch are override constants, so each scene gets a
// pipeline compiled for exactly what it uses, with no per-query branch on a fixed mode.
// DERIVS makes it the derivative kernel: per query, d value / d q.x then d value / d q.y (two
// `Out`s: the partial derivatives of every channel with respect to the query, through the
// texture matrix), instead of the value. Linear: the derivative of the bilinear blend, right-sided
// where it has a kink (x = u * n - 0.5 an integer: the cell the lookup reads); nearest: zero;
// cubic: the derivative of the cubic weights; non-finite queries: zero.

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override USE_MATRIX: bool = false;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;
override DERIVS: bool = false;

// Keep in sync with `Uniforms` in src/kernels/sample2d.rs (tests/all/kernels_validate.rs checks
// the offsets).
struct Params {
    size: vec2<i32>,
    pad: vec2<i32>,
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
@group(0) @binding(3) var<storage, read_write> results: array<Out>;

fn texel_or_border(x: i32, y: i32) -> vec4<f32> {
    if (x < 0 || y < 0) {
        return params.border;
    }
    return load_texel(x, y);
}

// The query after the flush and the matrix; None (a non-finite coordinate, before or after) is
// `ok == false`.
struct Coords {
    q: vec2<f32>,
    ok: bool,
}

fn coords(q_in: vec2<f32>) -> Coords {
    var q = vec2<f32>(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
        return Coords(q, false);
    }
    if (USE_MATRIX) {
        q = apply_matrix(params.m0.xyz, params.m1.xyz, params.m2.xyz, q);
        q = vec2<f32>(flush_subnormal(q.x), flush_subnormal(q.y));
        if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
            return Coords(q, false);
        }
    }
    return Coords(q, true);
}

// The 4 x 4 cubic footprint's row j (fixed y index), blended across x with weights w.
fn cubic_line(ix: vec4<i32>, y: i32, w: vec4<f32>) -> vec4<f32> {
    return cubic_row(
        texel_or_border(ix.x, y),
        texel_or_border(ix.y, y),
        texel_or_border(ix.z, y),
        texel_or_border(ix.w, y),
        w,
    );
}

fn sample(q_in: vec2<f32>) -> vec4<f32> {
    let c = coords(q_in);
    if (!c.ok) {
        return params.border;
    }
    let q = c.q;
    if (FILTER == FILTER_NEAREST) {
        let x = axis_nearest(q.x, params.size.x, WRAP_U);
        let y = axis_nearest(q.y, params.size.y, WRAP_V);
        return texel_or_border(x, y);
    }
    if (FILTER >= FILTER_CUBIC_BSPLINE) {
        let ax = axis_cubic(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
        let ay = axis_cubic(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
        let wx = cubic_weights(ax.t, FILTER, sixth());
        return cubic_row(
            cubic_line(ax.i, ay.i.x, wx),
            cubic_line(ax.i, ay.i.y, wx),
            cubic_line(ax.i, ay.i.z, wx),
            cubic_line(ax.i, ay.i.w, wx),
            cubic_weights(ay.t, FILTER, sixth()),
        );
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    return bilerp(
        texel_or_border(ax.i0, ay.i0),
        texel_or_border(ax.i1, ay.i0),
        texel_or_border(ax.i0, ay.i1),
        texel_or_border(ax.i1, ay.i1),
        ax.w,
        ay.w,
    );
}

// Per channel (d/du, d/dv) of the value, in texture coordinates (before the matrix's transpose).
struct Partials {
    du: vec4<f32>,
    dv: vec4<f32>,
}

fn partials(q: vec2<f32>) -> Partials {
    let n = vec2<f32>(params.size);
    if (FILTER >= FILTER_CUBIC_BSPLINE) {
        let ax = axis_cubic(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
        let ay = axis_cubic(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
        let wx = cubic_weights(ax.t, FILTER, sixth());
        let sx = cubic_slopes(ax.t, FILTER);
        let wy = cubic_weights(ay.t, FILTER, sixth());
        let sy = cubic_slopes(ay.t, FILTER);
        let r0 = cubic_line(ax.i, ay.i.x, wx);
        let r1 = cubic_line(ax.i, ay.i.y, wx);
        let r2 = cubic_line(ax.i, ay.i.z, wx);
        let r3 = cubic_line(ax.i, ay.i.w, wx);
        let d0 = cubic_line(ax.i, ay.i.x, sx);
        let d1 = cubic_line(ax.i, ay.i.y, sx);
        let d2 = cubic_line(ax.i, ay.i.z, sx);
        let d3 = cubic_line(ax.i, ay.i.w, sx);
        return Partials(cubic_row(d0, d1, d2, d3, wy) * n.x, cubic_row(r0, r1, r2, r3, sy) * n.y);
    }
    let ax = axis_linear(q.x, params.size.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, params.size.y, WRAP_V, WEIGHT_BITS);
    let a = ax.w;
    let b = ay.w;
    let c00 = texel_or_border(ax.i0, ay.i0);
    let c10 = texel_or_border(ax.i1, ay.i0);
    let c01 = texel_or_border(ax.i0, ay.i1);
    let c11 = texel_or_border(ax.i1, ay.i1);
    let dx = (c10 - c00) * (1.0f - b) + (c11 - c01) * b;
    let dy = (c01 - c00) * (1.0f - a) + (c11 - c10) * a;
    return Partials(dx * n.x, dy * n.y);
}

// d value / d q (through the matrix: (u, v) = M (q, 1), d/dq = M^T (d/du, d/dv)).
fn derivs(q_in: vec2<f32>) -> Partials {
    let c = coords(q_in);
    if (!c.ok || FILTER == FILTER_NEAREST) {
        return Partials(vec4<f32>(0.0f), vec4<f32>(0.0f));
    }
    let p = partials(c.q);
    if (USE_MATRIX) {
        return Partials(p.du * params.m0.x + p.dv * params.m0.y, p.du * params.m1.x + p.dv * params.m1.y);
    }
    return p;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    if (DERIVS) {
        let d = derivs(queries[idx]);
        results[2u * idx] = to_out(d.du);
        results[2u * idx + 1u] = to_out(d.dv);
        return;
    }
    results[idx] = to_out(sample(queries[idx]));
}
