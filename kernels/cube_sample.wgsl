// cube_sample.wgsl: cube-map lookup by direction, nearest or bilinear within the selected face
// (clamp to edge), one query per invocation; with MIPS, at a per-query level of detail between
// the levels of a cube mip chain (a prefiltered environment: the lod is the roughness times the
// last level). CPU mirror: src/cpu/cube_sample.rs.
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + the cube format prelude + this file. The
// prelude declares, for the faces' storage format:
//   @group(0) @binding(1) var tex: texture_2d_array<...>;   (layer = face, Vulkan order; levels)
//   fn load_face_texel(x: i32, y: i32, face: i32, level: i32) -> vec4<f32>;
// Results are always vec4 (one-channel faces give (r, 0, 0, 1)).

override FILTER: u32 = FILTER_LINEAR;
// Seamless filtering: a bilinear footprint that crosses a face edge takes those texels from the
// neighbouring face; at a corner, where the fourth texel does not exist, it is the average of
// the three that do (the Vulkan rule).
override SEAMLESS: bool = false;
// A mip chain and a level of detail in each query's w; MIP_FILTER between levels.
override MIPS: bool = false;
override MIP_FILTER: u32 = FILTER_LINEAR;

// Keep in sync with `Uniforms` in src/kernels/cube_sample.rs.
struct CubeParams {
    size: i32,
    levels: i32,
    pad1: i32,
    pad2: i32,
    none_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> cp: CubeParams;
@group(0) @binding(2) var<storage, read> cdirs: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> cresults: array<vec4<f32>>;

// Texel (x, y) of `face`, where x or y (not both) may lie one texel beyond the face
// (common.wgsl's seamless_at says where it is read).
fn seamless_texel(x: i32, y: i32, face: i32, n: i32, level: i32) -> vec4<f32> {
    let p = seamless_at(x, y, u32(face), n);
    return load_face_texel(p.x, p.y, i32(p.face), level);
}

fn outside(i: i32, n: i32) -> bool {
    return i < 0 || i >= n;
}

// The lookup of face coordinates `c` (a face was selected) in one level of n texels a side.
fn cube_sample_level(c: CubeCoord, level: i32) -> vec4<f32> {
    let n = max(1, cp.size >> u32(level));
    let f = i32(c.face);
    if (FILTER == FILTER_NEAREST) {
        return load_face_texel(axis_nearest(c.s, n, WRAP_CLAMP), axis_nearest(c.t, n, WRAP_CLAMP), f, level);
    }
    if (SEAMLESS) {
        // Unwrapped indices: i0 in [-1, n - 1], i1 = i0 + 1 in [0, n].
        let px = texel_pos(c.s, n, FIX_HALF);
        let py = texel_pos(c.t, n, FIX_HALF);
        let xs = vec2<i32>(px.i, px.i + 1);
        let ys = vec2<i32>(py.i, py.i + 1);
        var t: array<vec4<f32>, 4>;
        var corner = -1;
        for (var k = 0; k < 4; k++) {
            let x = xs[k & 1];
            let y = ys[k >> 1u];
            if (outside(x, n) && outside(y, n)) {
                corner = k;
            } else {
                t[k] = seamless_texel(x, y, f, n, level);
            }
        }
        if (corner >= 0) {
            // The three that exist, summed in index order, divided by 3.
            var sum = vec4<f32>(0.0f);
            for (var k = 0; k < 4; k++) {
                if (k != corner) {
                    sum = sum + t[k];
                }
            }
            t[corner] = sum * 0.33333334f; // f32(1/3): a multiply rounds alike everywhere
        }
        return bilerp(t[0], t[1], t[2], t[3], weight(px.frac, WEIGHT_BITS_MAX), weight(py.frac, WEIGHT_BITS_MAX));
    }
    let ax = axis_linear(c.s, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
    let ay = axis_linear(c.t, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
    return bilerp(
        load_face_texel(ax.i0, ay.i0, f, level),
        load_face_texel(ax.i1, ay.i0, f, level),
        load_face_texel(ax.i0, ay.i1, f, level),
        load_face_texel(ax.i1, ay.i1, f, level),
        ax.w,
        ay.w,
    );
}

// A direction's lookup: level 0, or (MIPS) the level(s) `mip_pick` gives for the query's lod
// (lod_fixed, clamped to the chain), as sample2d_mip.wgsl reads them.
fn cube_sample(q: vec4<f32>) -> vec4<f32> {
    let c = cube_face(q.xyz);
    if (c.face == CUBE_NONE) {
        return cp.none_color;
    }
    if (!MIPS) {
        return cube_sample_level(c, 0);
    }
    let lod = clamp(lod_fixed(q.w), 0, (cp.levels - 1) * LOD_ONE);
    let m = mip_pick(lod, MIP_FILTER);
    let a = cube_sample_level(c, m.level);
    if (m.t == 0.0f) {
        return a;
    }
    return lerp(a, cube_sample_level(c, m.level + 1), m.t);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&cdirs)) {
        return;
    }
    cresults[i] = cube_sample(cdirs[i]);
}
