// sample2d_mip.wgsl: bulk mip-mapped 2D lookup, one query per invocation: a level of detail
// from an explicit level, screen derivatives or a ray cone; nearest or linear (trilinear)
// between levels; anisotropic taps along the longer derivative.
// CPU mirror: src/cpu/sample2d_mip.rs (same steps, same order). The rules, for users:
// `MipSampler` in src/lod.rs.
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + the format prelude + this file. The prelude
// declares, for the texture's storage format:
//   @group(0) @binding(1) var tex: texture_2d<...>;   (every level of the chain)
//   alias Out = vec4<f32> | f32;
//   fn load_texel_level(x: i32, y: i32, level: i32) -> vec4<f32>;
//   fn to_out(v: vec4<f32>) -> Out;

override FILTER: u32 = FILTER_LINEAR;
override WRAP_U: u32 = WRAP_REPEAT;
override WRAP_V: u32 = WRAP_REPEAT;
override USE_MATRIX: bool = false;
override WEIGHT_BITS: u32 = WEIGHT_BITS_MAX;
override MIP_FILTER: u32 = FILTER_LINEAR;
// Where the lod comes from. Keep in sync with `LodFrom` in src/lod.rs.
override LOD_FROM: u32 = 0u;
override ANISO: bool = false;

const LOD_FROM_LEVEL: u32 = 0u;
const LOD_FROM_GRAD: u32 = 1u;
const LOD_FROM_CONE: u32 = 2u;

// Keep in sync with `Uniforms` in src/kernels/sample2d_mip.rs (tests/all/kernels_validate.rs checks
// the offsets).
struct Params {
    size: vec2<i32>,
    levels: i32,
    max_aniso: i32,
    lod_bias: i32,
    min_lod: i32,
    max_lod: i32,
    cone_scale: f32,
    border: vec4<f32>,
    m0: vec4<f32>,
    m1: vec4<f32>,
    m2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
// LevelQuery (u, v, lod), GradQuery (u, v, du/dx, dv/dx, du/dy, dv/dy) or ConeQuery (u, v,
// spread, distance), packed.
@group(0) @binding(2) var<storage, read> queries: array<f32>;
@group(0) @binding(3) var<storage, read_write> results: array<Out>;

fn query_floats() -> u32 {
    if (LOD_FROM == LOD_FROM_GRAD) {
        return 6u;
    }
    if (LOD_FROM == LOD_FROM_CONE) {
        return 4u;
    }
    return 3u;
}

fn texel_or_border(x: i32, y: i32, level: i32) -> vec4<f32> {
    if (x < 0 || y < 0) {
        return params.border;
    }
    return load_texel_level(x, y, level);
}

// The 2D lookup of sample2d.wgsl in one level (level k is max(1, size >> k) texels a side), for
// a finite, flushed coordinate.
fn sample_level(q: vec2<f32>, level: i32) -> vec4<f32> {
    let n = max(vec2<i32>(1), params.size >> vec2<u32>(u32(level)));
    if (FILTER == FILTER_NEAREST) {
        return texel_or_border(axis_nearest(q.x, n.x, WRAP_U), axis_nearest(q.y, n.y, WRAP_V), level);
    }
    let ax = axis_linear(q.x, n.x, WRAP_U, WEIGHT_BITS);
    let ay = axis_linear(q.y, n.y, WRAP_V, WEIGHT_BITS);
    return bilerp(
        texel_or_border(ax.i0, ay.i0, level),
        texel_or_border(ax.i1, ay.i0, level),
        texel_or_border(ax.i0, ay.i1, level),
        texel_or_border(ax.i1, ay.i1, level),
        ax.w,
        ay.w,
    );
}

// Between levels, for a lod in [0, (levels - 1) * 256]: the level(s) of `mip_pick`.
fn sample_lod(q: vec2<f32>, lod: i32) -> vec4<f32> {
    let m = mip_pick(lod, MIP_FILTER);
    let a = sample_level(q, m.level);
    if (m.t == 0.0f) {
        return a;
    }
    return lerp(a, sample_level(q, m.level + 1), m.t);
}

// The linear part of the texture matrix applied to a derivative (no translation).
fn matrix_linear(d: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(params.m0.x * d.x + params.m1.x * d.y, params.m0.y * d.x + params.m1.y * d.y);
}

fn sample(k: u32) -> vec4<f32> {
    let b = k * query_floats();
    var q = vec2<f32>(flush_subnormal(queries[b]), flush_subnormal(queries[b + 1u]));
    if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
        return params.border;
    }
    var dx = vec2<f32>(0.0f);
    var dy = vec2<f32>(0.0f);
    if (LOD_FROM == LOD_FROM_GRAD) {
        dx = vec2<f32>(queries[b + 2u], queries[b + 3u]);
        dy = vec2<f32>(queries[b + 4u], queries[b + 5u]);
    } else if (LOD_FROM == LOD_FROM_CONE) {
        let w = abs(queries[b + 2u] * queries[b + 3u]) * params.cone_scale;
        dx = vec2<f32>(w, 0.0f);
        dy = vec2<f32>(0.0f, w);
    }
    if (USE_MATRIX) {
        q = apply_matrix(params.m0.xyz, params.m1.xyz, params.m2.xyz, q);
        q = vec2<f32>(flush_subnormal(q.x), flush_subnormal(q.y));
        if (is_nonfinite(q.x) || is_nonfinite(q.y)) {
            return params.border;
        }
        dx = matrix_linear(dx);
        dy = matrix_linear(dy);
    }
    var fp = Footprint(0, 1, vec2<f32>(0.0f));
    if (LOD_FROM == LOD_FROM_LEVEL) {
        fp.lod = lod_fixed(queries[b + 2u]);
    } else {
        fp = footprint(dx, dy, params.size, select(1, params.max_aniso, ANISO));
    }
    let biased = clamp(fp.lod + params.lod_bias, params.min_lod, params.max_lod);
    let lod = clamp(biased, 0, (params.levels - 1) * LOD_ONE);
    if (!ANISO || fp.taps == 1) {
        return sample_lod(q, lod);
    }
    let inv = inv_taps(fp.taps);
    let half_inv = 0.5f * inv;
    var acc = vec4<f32>(0.0f);
    for (var i = 0; i < fp.taps; i = i + 1) {
        let t = f32(2 * i + 1 - fp.taps) * half_inv;
        let p = vec2<f32>(flush_subnormal(q.x + fp.axis.x * t), flush_subnormal(q.y + fp.axis.y * t));
        if (is_nonfinite(p.x) || is_nonfinite(p.y)) {
            acc = acc + params.border;
        } else {
            acc = acc + sample_lod(p, lod);
        }
    }
    return acc * inv;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries) / query_floats()) {
        return;
    }
    results[idx] = to_out(sample(idx));
}
