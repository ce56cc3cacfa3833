// cube_sample_backward.wgsl: the backward pass of cube_sample.wgsl, one direction per
// invocation: level 0, or (MIPS) the level(s) of each query's lod in a cube mip chain.
// CPU mirror: src/cpu/cube_sample_backward.rs (same steps, same order).
//
// For upstream gradient g (one value per face channel) of the lookup's result for direction d:
//   - every tap of the forward lookup adds (its weight * g) to its texel's gradient, in fixed
//     point with integer atomics (binding 5: two u32 words, low then high, a texel channel; the
//     levels one after another, each its faces in Vulkan order, each row by row; then the
//     channels of the color of directions that select no face): integer sums are the same bits
//     in any order. Between two levels, the finer one's taps weigh (1 - t) and the coarser's t
//     (MIP_FILTER, the lod's fraction), the forward's lerp. Seamless filtering's corner
//     texel, the mean of the three that exist, hands each of them (its weight * f32(1/3)) as a
//     tap of its own;
//   - the coordinate gradient of sum_c g_c * value_c with respect to the face's (s, t)
//     (binding 3): the derivative of the bilinear blend, times the level's n, blended across
//     levels as the lerp blends them. At a texel boundary the right-sided derivative, as
//     sample2d_backward.wgsl; nearest, and no face: zero. The lod (1/256 steps) has none.
// The face selection runs on the host (src/gpu/cube_sample_backward.rs), with the CPU twin's own
// function, and each query arrives as (s, t, face bits, lod bits: lod_fixed of its w, clamped
// to the chain; 0 without MIPS): Vulkan lets a device's division be
// off by 2.5 ulps, which would move s and t, and so the taps' weights, from one device to the
// next; done once on the host, the texel gradient is the same bits on every device. The host
// also takes (d/ds, d/dt) through the projection s = (sc / ma + 1) / 2 of the selected face to
// d/d(direction) (`through_face` of the twin): on a tie between faces, the one-sided derivative
// of the face the tie rule picks.
// The module is common.wgsl + the cube format prelude + backward_common.wgsl + this file; the
// filter, seamless switch, channels and COORD_GRAD are override constants.

override FILTER: u32 = FILTER_LINEAR;
override SEAMLESS: bool = false;
override COORD_GRAD: bool = true;
override MIPS: bool = false;
override MIP_FILTER: u32 = FILTER_LINEAR;

// Keep in sync with `Uniforms` in src/kernels/cube_sample_backward.rs (tests/all/kernels_validate.rs
// checks the offsets).
struct Params {
    size: i32,
    shift: i32,
    slots: u32,
    levels: i32,
    none_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<vec2<f32>>;

fn level_size(level: i32) -> i32 {
    return max(1, params.size >> u32(level));
}

// The first texel of `level`'s faces among all levels'.
fn level_offset(level: i32) -> u32 {
    var o = 0u;
    for (var k = 0; k < level; k = k + 1) {
        let n = u32(level_size(k));
        o = o + 6u * n * n;
    }
    return o;
}

// One tap: weight w of texel p of `level` (first texel `offset`), or of the none color when
// p.face is CUBE_NONE.
fn tap(p: FaceTexel, level: i32, offset: u32, w: f32, g: vec4<f32>) {
    if (w == 0.0f) {
        return;
    }
    var slot = params.slots;
    if (p.face != CUBE_NONE) {
        let n = u32(level_size(level));
        slot = (offset + (p.face * n + u32(p.y)) * n + u32(p.x)) * CHANNELS;
    }
    for (var c = 0u; c < CHANNELS; c = c + 1u) {
        fixed_add(slot + c, flush_subnormal(w * g[c]), params.shift);
    }
}

fn texel(p: FaceTexel, level: i32) -> vec4<f32> {
    return load_face_texel(p.x, p.y, i32(p.face), level);
}

// The bilinear blend's derivative in (s, t) (x = s n - 0.5: times n), dotted with g: values v of
// the texels x0 y0, x1 y0, x0 y1, x1 y1, weights a across and b down.
fn blend_slopes(v: array<vec4<f32>, 4>, a: f32, b: f32, n_level: i32, g: vec4<f32>) -> vec2<f32> {
    let n = f32(n_level);
    let dx = (v[1] - v[0]) * (1.0f - b) + (v[3] - v[2]) * b;
    let dy = (v[2] - v[0]) * (1.0f - a) + (v[3] - v[1]) * a;
    return vec2<f32>(gdot(g, dx) * n, gdot(g, dy) * n);
}

// One level's lookup of face coordinates c (a face was selected) with weight lw: its taps and
// its d/d(s, t).
fn backward_level(c: CubeCoord, level: i32, lw: f32, g: vec4<f32>) -> vec2<f32> {
    let n = level_size(level);
    let offset = level_offset(level);
    if (FILTER == FILTER_NEAREST) {
        tap(FaceTexel(c.face, axis_nearest(c.s, n, WRAP_CLAMP), axis_nearest(c.t, n, WRAP_CLAMP)), level, offset, lw, g);
        return vec2<f32>(0.0f);
    }
    var p: array<FaceTexel, 4>;
    var a = 0.0f;
    var b = 0.0f;
    var corner = -1;
    if (SEAMLESS) {
        let px = texel_pos(c.s, n, FIX_HALF);
        let py = texel_pos(c.t, n, FIX_HALF);
        a = weight(px.frac, WEIGHT_BITS_MAX);
        b = weight(py.frac, WEIGHT_BITS_MAX);
        let xs = vec2<i32>(px.i, px.i + 1);
        let ys = vec2<i32>(py.i, py.i + 1);
        for (var k = 0; k < 4; k++) {
            let x = xs[k & 1];
            let y = ys[k >> 1u];
            if ((x < 0 || x >= n) && (y < 0 || y >= n)) {
                corner = k;
            } else {
                p[k] = seamless_at(x, y, c.face, n);
            }
        }
    } else {
        let ax = axis_linear(c.s, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
        let ay = axis_linear(c.t, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
        a = ax.w;
        b = ay.w;
        p = array<FaceTexel, 4>(
            FaceTexel(c.face, ax.i0, ay.i0),
            FaceTexel(c.face, ax.i1, ay.i0),
            FaceTexel(c.face, ax.i0, ay.i1),
            FaceTexel(c.face, ax.i1, ay.i1),
        );
    }
    // The forward blend's weights, the same f32 products (common.wgsl's bilerp), times lw.
    let w = array<f32, 4>(((1.0f - a) * (1.0f - b)) * lw, (a * (1.0f - b)) * lw, ((1.0f - a) * b) * lw, (a * b) * lw);
    for (var k = 0; k < 4; k++) {
        if (k != corner) {
            tap(p[k], level, offset, w[k], g);
        }
    }
    if (corner >= 0) {
        let third = w[corner] * 0.33333334f;
        for (var k = 0; k < 4; k++) {
            if (k != corner) {
                tap(p[k], level, offset, third, g);
            }
        }
    }
    if (!COORD_GRAD) {
        return vec2<f32>(0.0f);
    }
    var v: array<vec4<f32>, 4>;
    for (var k = 0; k < 4; k++) {
        if (k != corner) {
            v[k] = texel(p[k], level);
        }
    }
    if (corner >= 0) {
        // As cube_sample.wgsl: the three that exist, summed in index order, times f32(1/3).
        var sum = vec4<f32>(0.0f);
        for (var k = 0; k < 4; k++) {
            if (k != corner) {
                sum = sum + v[k];
            }
        }
        v[corner] = sum * 0.33333334f;
    }
    return blend_slopes(v, a, b, n, g);
}

// One query: the face and (s, t) that common.wgsl's cube_face gives its direction, and (MIPS)
// its lod (both made on the host).
fn backward(c: CubeCoord, lod: i32, g: vec4<f32>) -> vec2<f32> {
    if (c.face == CUBE_NONE) {
        tap(FaceTexel(CUBE_NONE, 0, 0), 0, 0u, 1.0f, g);
        return vec2<f32>(0.0f);
    }
    if (!MIPS) {
        return backward_level(c, 0, 1.0f, g);
    }
    let m = mip_pick(lod, MIP_FILTER);
    if (m.t == 0.0f) {
        return backward_level(c, m.level, 1.0f, g);
    }
    let da = backward_level(c, m.level, 1.0f - m.t, g);
    let db = backward_level(c, m.level + 1, m.t, g);
    // As the forward's lerp: a + (b - a) t.
    return da + (db - da) * m.t;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    let q = queries[idx];
    let dq = backward(CubeCoord(bitcast<u32>(q.z), q.x, q.y), bitcast<i32>(q.w), grad_of(idx));
    if (COORD_GRAD) {
        results[idx] = dq;
    }
}
