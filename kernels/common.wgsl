// common.wgsl: the sampling math every kernel shares, written once.
//
// Mirror: src/cpu/common.rs has the same constants and functions, with the same names, in the
// same order, operation for operation. tests/all/common_math.rs runs both on the same inputs and
// requires bit-identical answers. Change one, change the other.
//
// Why fixed point: the texel position u * n - 0.5 is a multiply followed by a subtract, and GPU
// compilers may or may not fuse that into one fma (Vulkan allows either), so an f32 position would
// round differently on different devices and on the CPU. Instead the exact product of the
// period-reduced coordinate and n is formed in integers (two u32 words: WGSL has no 64-bit
// integers), and the texel index and the filter weight come from it: every device computes the
// same bits, and they are those of the exact real number u * n - 0.5.

// Wrap modes. Keep in sync with `Wrap` in src/sampler.rs (discriminants).
const WRAP_REPEAT: u32 = 0u;
const WRAP_MIRROR: u32 = 1u;
const WRAP_CLAMP: u32 = 2u;
const WRAP_BORDER: u32 = 3u;

// Filters. Keep in sync with `Filter` in src/sampler.rs (discriminants).
const FILTER_NEAREST: u32 = 0u;
const FILTER_LINEAR: u32 = 1u;
const FILTER_CUBIC_BSPLINE: u32 = 2u;
const FILTER_CATMULL_ROM: u32 = 3u;
const FILTER_CUBIC_A75: u32 = 4u;

// Fixed point: a texel position carries 29 fraction bits (units of 2^-29 texel).
const FIX_SCALE: f32 = 536870912.0f; // 2^29
// Half a texel in fixed point: the "- 0.5" of x = u * n - 0.5.
const FIX_HALF: i32 = 268435456; // 2^28
const FIX_MASK: i32 = 536870911; // 2^29 - 1
// A filter weight keeps at most 24 of the 29 fraction bits, so it converts to f32 exactly.
const WEIGHT_BITS_MAX: u32 = 24u;

// 1/255 rounded to f32 (bits 0x3b808081), used to unpack 8-bit unorm channels.
const INV_255: f32 = 0.003921569f;

// True for NaN and +-Inf, read from the bit pattern: WGSL lets a compiler assume that no float
// is NaN or Inf, so `x != x` may be folded away.
fn is_nonfinite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

// Subnormals and -0.0 become +0.0. GPUs may flush subnormals to zero and CPUs do not; deciding
// it here, on both sides, makes them agree.
fn flush_subnormal(x: f32) -> f32 {
    if ((bitcast<u32>(x) & 0x7f800000u) == 0u) {
        return 0.0f;
    }
    return x;
}

// Takes whole periods off a finite coordinate; the subtraction is exact in floating point.
// Repeat: period 1, result in (-1, 1). Mirror: period 2, result in (-2, 2). Coordinates already
// inside the range are left alone, so that -1e-9 keeps its sign instead of rounding to 1.0.
// Clamp and border: the coordinate is clamped to [-1, 2], which changes no result.
fn reduce_period(u: f32, mode: u32) -> f32 {
    if (mode == WRAP_REPEAT) {
        if (abs(u) >= 1.0f) {
            return u - floor(u);
        }
        return u;
    }
    if (mode == WRAP_MIRROR) {
        if (abs(u) >= 2.0f) {
            return u - 2.0f * floor(u * 0.5f);
        }
        return u;
    }
    return clamp(u, -1.0f, 2.0f);
}

// A texel position: integer index and the fraction above it, in units of 2^-29 texel.
struct TexelPos {
    i: i32,
    frac: i32,
}

// The exact texel position of a coordinate: y = floor(c * n * 2^29) - half, as i = floor(y / 2^29)
// and frac = y mod 2^29, for c in (-4, 4) (finite; a subnormal reads as 0) and 1 <= n <= 2^15.
// c = m * 2^(e - 150) with a 24-bit m, so c * n * 2^29 = m * n * 2^(e - 121): the 40-bit m * n is
// formed in two u32 words and shifted, with the bits shifted out remembered for the floor of a
// negative c. No bit of the coordinate is lost (below 2^-6 an f32 has bits finer than 2^-29).
fn texel_pos(c: f32, n: i32, half: i32) -> TexelPos {
    let b = bitcast<u32>(c);
    let e = i32((b >> 23u) & 255u);
    let m = select((b & 0x7fffffu) | 0x800000u, 0u, e == 0);
    let nn = u32(n);
    // m * n = lo + hi * 2^32, from the 16-bit halves of m.
    let low = (m & 0xffffu) * nn;
    let high = (m >> 16u) * nn;
    let lo = low + (high << 16u);
    let hi = (high >> 16u) + select(0u, 1u, lo < low);
    // q = floor(m * n * 2^sh) for the magnitude, sh = e - 121 <= 7 (|c| < 4); inexact: bits
    // shifted out.
    let sh = e - 121;
    var ql = 0u;
    var qh = 0u;
    var inexact = false;
    if (sh >= 0) {
        let s = u32(sh);
        ql = lo << s;
        qh = (hi << s) | select(lo >> (32u - s), 0u, s == 0u);
    } else if (sh > -32) {
        let s = u32(-sh);
        ql = (lo >> s) | (hi << (32u - s));
        qh = hi >> s;
        inexact = (lo << (32u - s)) != 0u;
    } else if (sh > -64) {
        let s = u32(-sh - 32);
        ql = hi >> s;
        inexact = lo != 0u || (s != 0u && (hi << (32u - s)) != 0u);
    } else {
        inexact = lo != 0u || hi != 0u;
    }
    // A negative c: floor(-x) = -q, or -q - 1 when bits were shifted out (two's complement).
    if ((b >> 31u) != 0u) {
        ql = ~ql;
        qh = ~qh;
        if (!inexact) {
            ql = ql + 1u;
            qh = qh + select(0u, 1u, ql == 0u);
        }
    }
    // y = q - half; |y| < 2^46, so y >> 29 and y mod 2^29 fit an i32 each.
    let hu = u32(half);
    let yl = ql - hu;
    let yh = qh - select(0u, 1u, ql < hu);
    return TexelPos((bitcast<i32>(yh) << 3u) | i32(yl >> 29u), i32(yl & 0x1fffffffu));
}

// Filter weight of the upper texel: the fraction rounded to `bits` bits (1 to 24; 24 is f32's
// full precision, 8 is what hardware texture units keep), in [0, 1], exact in f32.
fn weight(frac: i32, bits: u32) -> f32 {
    let shift = 29u - bits;
    let q = (frac + (1 << (shift - 1u))) >> shift;
    return f32(q) * bitcast<f32>((127u - bits) << 23u);
}

// Wraps an integer texel index into [0, n), per mode. Clamp to border returns -1 for an index
// outside the texture: the caller substitutes the border color. Repeat and mirror fold with
// compares instead of a division: `axis_*` pass indices in [-2n - 1, 2n] (the reduced
// coordinate is within one period of 0), and the folds below are exact for repeat on
// [-2n, 2n) and for mirror on [-4n, 4n).
fn wrap_index(i: i32, n: i32, mode: u32) -> i32 {
    if (mode == WRAP_REPEAT) {
        var r = i + select(0, n, i < 0);
        r = r + select(0, n, r < 0);
        return r - select(0, n, r >= n);
    }
    if (mode == WRAP_MIRROR) {
        let p = 2 * n;
        var r = i + select(0, p, i < 0);
        r = r + select(0, p, r < 0);
        r = r - select(0, p, r >= p);
        return select(r, p - 1 - r, r >= n);
    }
    if (mode == WRAP_CLAMP) {
        return clamp(i, 0, n - 1);
    }
    return select(-1, i, i >= 0 && i < n);
}

// Nearest: texel index floor(u * n), wrapped.
fn axis_nearest(u: f32, n: i32, mode: u32) -> i32 {
    let p = texel_pos(reduce_period(u, mode), n, 0);
    return wrap_index(p.i, n, mode);
}

// Linear: x = u * n - 0.5, i0 = floor(x), w = x - i0; both indices wrapped.
struct AxisLinear {
    i0: i32,
    i1: i32,
    w: f32,
}

fn axis_linear(u: f32, n: i32, mode: u32, bits: u32) -> AxisLinear {
    let p = texel_pos(reduce_period(u, mode), n, FIX_HALF);
    return AxisLinear(wrap_index(p.i, n, mode), wrap_index(p.i + 1, n, mode), weight(p.frac, bits));
}

// ---- Cubic filters (FILTER_CUBIC_BSPLINE, FILTER_CATMULL_ROM, FILTER_CUBIC_A75) ----
//
// Per axis: x = u * n - 0.5 as for linear, taps floor(x) - 1 ..= floor(x) + 2, each index
// wrapped, and t = x - floor(x) rounded to `bits` bits (as the linear weight). The weights are
// cubic polynomials in t, w = ((C3 t + C2) t + C1) t + C0 per tap, by Horner's rule in f32 with
// the same operations on every device (no fused multiply-add on the CPU; a GPU compiler that
// fuses changes an ulp). B-spline: the coefficients times 6 are integers, the sum is scaled by
// 1/6 last. Keys cubic convolution with parameter a: C3 = (a, a + 2, -a - 2, -a),
// C2 = (-2a, -a - 3, 2a + 3, a), C1 = (a, 0, -a, 0), C0 = (0, 1, 0, 0): exact in f32 for
// a = -1/2 (Catmull-Rom) and a = -3/4 (PyTorch's and OpenCV's bicubic).
const ONE_SIXTH: f32 = 0.16666667f;

struct AxisCubic {
    i: vec4<i32>,
    t: f32,
}

// A cubic tap's index wrapped. Repeat folds with a remainder: the taps reach floor(x) + 2, past
// the compare fold's range for n = 1. Mirror's taps stay within [-2n - 2, 2n + 1], inside its fold.
fn wrap_tap(i: i32, n: i32, mode: u32) -> i32 {
    if (mode == WRAP_REPEAT) {
        let r = i % n;
        return r + select(0, n, r < 0);
    }
    return wrap_index(i, n, mode);
}

// The coordinate a cubic axis reads: reduce_period's, but clamp and border clamp to [-2, 3]
// (the footprint reaches 2 texels out, so [-1, 2] would let a 1-texel axis's texel into the
// taps at u = 2), which changes no result; texel_pos is exact on (-4, 4) too.
fn reduce_cubic(u: f32, mode: u32) -> f32 {
    if (mode == WRAP_CLAMP || mode == WRAP_BORDER) {
        return clamp(u, -2.0f, 3.0f);
    }
    return reduce_period(u, mode);
}

fn axis_cubic(u: f32, n: i32, mode: u32, bits: u32) -> AxisCubic {
    let p = texel_pos(reduce_cubic(u, mode), n, FIX_HALF);
    let i = vec4<i32>(
        wrap_tap(p.i - 1, n, mode),
        wrap_tap(p.i, n, mode),
        wrap_tap(p.i + 1, n, mode),
        wrap_tap(p.i + 2, n, mode),
    );
    return AxisCubic(i, weight(p.frac, bits));
}

// Keys' parameter a of a cubic convolution filter.
fn keys_a(kind: u32) -> f32 {
    return select(-0.75f, -0.5f, kind == FILTER_CATMULL_ROM);
}

// The four taps' weights at t. `sixth` is ONE_SIXTH as a value the driver cannot see at compile
// time (each kernel's `sixth()`, from arrayLength): with the literal, a driver's optimizer may
// reassociate a chain of products with constants (lavapipe's NIR does: the B-spline's texel
// gradient came out an ulp off the CPU's), which the opaque value rules out.
fn cubic_weights(t: f32, kind: u32, sixth: f32) -> vec4<f32> {
    if (kind == FILTER_CUBIC_BSPLINE) {
        let p = ((vec4<f32>(-1.0f, 3.0f, -3.0f, 1.0f) * t + vec4<f32>(3.0f, -6.0f, 3.0f, 0.0f)) * t
            + vec4<f32>(-3.0f, 0.0f, 3.0f, 0.0f)) * t + vec4<f32>(1.0f, 4.0f, 1.0f, 0.0f);
        return p * sixth;
    }
    let a = keys_a(kind);
    return ((vec4<f32>(a, a + 2.0f, -a - 2.0f, -a) * t + vec4<f32>(-2.0f * a, -a - 3.0f, 2.0f * a + 3.0f, a)) * t
        + vec4<f32>(a, 0.0f, -a, 0.0f)) * t + vec4<f32>(0.0f, 1.0f, 0.0f, 0.0f);
}

// d/dt of the four weights at t: (3 C3 t + 2 C2) t + C1.
fn cubic_slopes(t: f32, kind: u32) -> vec4<f32> {
    if (kind == FILTER_CUBIC_BSPLINE) {
        // The B-spline's slope coefficients are halves: exact, no 1/6 to scale by.
        return (vec4<f32>(-0.5f, 1.5f, -1.5f, 0.5f) * t + vec4<f32>(1.0f, -2.0f, 1.0f, 0.0f)) * t
            + vec4<f32>(-0.5f, 0.0f, 0.5f, 0.0f);
    }
    let a = keys_a(kind);
    return (vec4<f32>(3.0f * a, 3.0f * a + 6.0f, -3.0f * a - 6.0f, -3.0f * a) * t
        + vec4<f32>(-4.0f * a, -2.0f * a - 6.0f, 4.0f * a + 6.0f, 2.0f * a)) * t + vec4<f32>(a, 0.0f, -a, 0.0f);
}

// One axis of a cubic blend: ((c0 w0 + c1 w1) + c2 w2) + c3 w3, in that order.
fn cubic_row(c0: vec4<f32>, c1: vec4<f32>, c2: vec4<f32>, c3: vec4<f32>, w: vec4<f32>) -> vec4<f32> {
    return ((c0 * w.x + c1 * w.y) + c2 * w.z) + c3 * w.w;
}

// An affine texture matrix (columns m0, m1, m2 of a glam Mat3; the third row is (0, 0, 1)).
// fma is explicit so that devices that honour it round once, as the CPU's mul_add does.
fn apply_matrix(m0: vec3<f32>, m1: vec3<f32>, m2: vec3<f32>, q: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(fma(m0.x, q.x, fma(m1.x, q.y, m2.x)), fma(m0.y, q.x, fma(m1.y, q.y, m2.y)));
}

// An affine 3D texture matrix (columns m0..m3 of a glam Mat4; the bottom row is (0, 0, 0, 1)),
// with explicit fma as in `apply_matrix`.
fn apply_matrix3(m0: vec4<f32>, m1: vec4<f32>, m2: vec4<f32>, m3: vec4<f32>, q: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        fma(m0.x, q.x, fma(m1.x, q.y, fma(m2.x, q.z, m3.x))),
        fma(m0.y, q.x, fma(m1.y, q.y, fma(m2.y, q.z, m3.y))),
        fma(m0.z, q.x, fma(m1.z, q.y, fma(m2.z, q.z, m3.z))),
    );
}

// rgba8unorm, kept packed as one u32 a texel: r in the low byte.
// One 8-bit unsigned normalized value (r8unorm, stored as R8Uint): the same multiply.
fn unpack_unorm8(b: u32) -> f32 {
    return f32(b & 255u) * INV_255;
}

fn unpack_rgba8(p: u32) -> vec4<f32> {
    let b = vec4<u32>(p & 255u, (p >> 8u) & 255u, (p >> 16u) & 255u, p >> 24u);
    return vec4<f32>(b) * INV_255;
}

// The lecture's bilinear weights: (1-a)(1-b) c00 + (1-a) b c01 + a (1-b) c10 + a b c11, where
// cXY is the texel at (i0 + X, j0 + Y).
fn bilerp(c00: vec4<f32>, c10: vec4<f32>, c01: vec4<f32>, c11: vec4<f32>, a: f32, b: f32) -> vec4<f32> {
    return c00 * ((1.0f - a) * (1.0f - b)) + c01 * ((1.0f - a) * b) + c10 * (a * (1.0f - b)) + c11 * (a * b);
}

// Linear interpolation a + (b - a) t: exact when a = b, so a lerp between equal texels (a clamped
// axis of one texel, say) changes nothing. The 1D filter, and the third axis of the trilinear one.
fn lerp(a: vec4<f32>, b: vec4<f32>, t: f32) -> vec4<f32> {
    return a + (b - a) * t;
}

// Cube-map face selection, per the Vulkan specification's table (face order +X, -X, +Y, -Y,
// +Z, -Z; s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2). Ties go to z over y over x, as the
// specification recommends and D3D requires; a zero component counts as positive (after the
// flush, -0.0 is +0.0). The zero vector and any NaN or Inf component give CUBE_NONE, s = t = 0.5.
// Directions need no normalization.
const CUBE_NONE: u32 = 6u;

struct CubeCoord {
    face: u32,
    s: f32,
    t: f32,
}

fn cube_face(d_in: vec3<f32>) -> CubeCoord {
    let d = vec3<f32>(flush_subnormal(d_in.x), flush_subnormal(d_in.y), flush_subnormal(d_in.z));
    if (is_nonfinite(d.x) || is_nonfinite(d.y) || is_nonfinite(d.z)) {
        return CubeCoord(CUBE_NONE, 0.5f, 0.5f);
    }
    let a = abs(d);
    var face = 0u;
    var sc = 0.0f;
    var tc = 0.0f;
    var ma = 0.0f;
    if (a.z >= a.x && a.z >= a.y) {
        ma = a.z;
        if (d.z >= 0.0f) {
            face = 4u;
            sc = d.x;
        } else {
            face = 5u;
            sc = -d.x;
        }
        tc = -d.y;
    } else if (a.y >= a.x) {
        ma = a.y;
        if (d.y >= 0.0f) {
            face = 2u;
            tc = d.z;
        } else {
            face = 3u;
            tc = -d.z;
        }
        sc = d.x;
    } else {
        ma = a.x;
        if (d.x >= 0.0f) {
            face = 0u;
            sc = -d.z;
        } else {
            face = 1u;
            sc = d.z;
        }
        tc = -d.y;
    }
    if (ma == 0.0f) {
        return CubeCoord(CUBE_NONE, 0.5f, 0.5f);
    }
    return CubeCoord(face, (sc / ma + 1.0f) * 0.5f, (tc / ma + 1.0f) * 0.5f);
}

// v / |v|, scaled by its largest component first so that lengths from 1e-30 to 1e30 neither
// underflow nor overflow; the zero vector (after the flush) and non-finite vectors give 0.
fn normalize_safe(v_in: vec3<f32>) -> vec3<f32> {
    let v = vec3<f32>(flush_subnormal(v_in.x), flush_subnormal(v_in.y), flush_subnormal(v_in.z));
    if (is_nonfinite(v.x) || is_nonfinite(v.y) || is_nonfinite(v.z)) {
        return vec3<f32>(0.0f);
    }
    let m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if (m == 0.0f) {
        return vec3<f32>(0.0f);
    }
    let w = v / m;
    return w / sqrt(dot(w, w));
}

// Sphere map, parallel view (the lecture's form): uv = ((1 + nx) / 2, (1 + ny) / 2) for the
// normalized normal. A zero or non-finite normal gives the map's center (0.5, 0.5).
fn sphere_uv_parallel(n_in: vec3<f32>) -> vec2<f32> {
    let n = normalize_safe(n_in);
    return unit_square(vec2<f32>((1.0f + n.x) * 0.5f, (1.0f + n.y) * 0.5f));
}

// Sphere-map uv lie in [0, 1]^2 (the map is the disc of radius 1/2 around (1/2, 1/2)); rounding
// can leave it by an ulp (a normalized component of 1 + 2^-23, or r.y / m = -1/2 - 2^-24 at the
// rim), so both forms clamp to it.
fn unit_square(uv: vec2<f32>) -> vec2<f32> {
    return min(max(uv, vec2<f32>(0.0f)), vec2<f32>(1.0f));
}

// Sphere map, view-dependent (OpenGL's GL_SPHERE_MAP): r = v - 2 (n . v) n for the normalized
// view direction v (eye to point) and normal n, m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2),
// uv = (rx / m + 1/2, ry / m + 1/2). Where m = 0 (r = (0, 0, -1): the silhouette of a mirror
// ball seen head-on), and for zero or non-finite inputs, uv = (0.5, 0.5), as Mesa returns.
fn sphere_uv_view(n_in: vec3<f32>, v_in: vec3<f32>) -> vec2<f32> {
    let n = normalize_safe(n_in);
    let v = normalize_safe(v_in);
    let r = v - 2.0f * dot(n, v) * n;
    let m = 2.0f * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0f) * (r.z + 1.0f));
    if (m <= 0.0f || dot(n, n) == 0.0f || dot(v, v) == 0.0f) {
        return vec2<f32>(0.5f);
    }
    return unit_square(vec2<f32>(r.x / m + 0.5f, r.y / m + 0.5f));
}

// The direction through face-local coordinates (sc, tc) in [-1, 1] (beyond it: onto the
// neighbouring faces) of `face`: the inverse of the Vulkan table used by `cube_face`.
fn cube_dir(face: u32, sc: f32, tc: f32) -> vec3<f32> {
    switch face {
        case 0u: { return vec3<f32>(1.0f, -tc, -sc); }
        case 1u: { return vec3<f32>(-1.0f, -tc, sc); }
        case 2u: { return vec3<f32>(sc, 1.0f, tc); }
        case 3u: { return vec3<f32>(sc, -1.0f, -tc); }
        case 4u: { return vec3<f32>(sc, -tc, 1.0f); }
        default: { return vec3<f32>(-sc, -tc, -1.0f); }
    }
}

// Where a seamless cube footprint reads texel (x, y) of `face` (n texels a side), x or y (not
// both) possibly one texel beyond the face: inside, that texel; beyond, the neighbouring face's
// texel under the direction of its center (cube_sample.wgsl and its backward pass).
struct FaceTexel {
    face: u32,
    x: i32,
    y: i32,
}

fn seamless_at(x: i32, y: i32, face: u32, n: i32) -> FaceTexel {
    if (x >= 0 && x < n && y >= 0 && y < n) {
        return FaceTexel(face, x, y);
    }
    let inv = 2.0f / f32(n);
    let sc = (f32(x) + 0.5f) * inv - 1.0f;
    let tc = (f32(y) + 0.5f) * inv - 1.0f;
    let c = cube_face(cube_dir(face, sc, tc));
    return FaceTexel(c.face, axis_nearest(c.s, n, WRAP_CLAMP), axis_nearest(c.t, n, WRAP_CLAMP));
}

// One destination index's taps along one axis of a mip level (mipmap2d.wgsl, mipmap3d.wgsl):
// `count` (1 to 3) source texels from `start`, with weights w[0..count] (their overlaps with the
// destination texel over its width). Keep in sync with `Tap` in src/kernels/mipmap2d.rs
// (tests/all/kernels_validate.rs checks the offsets).
struct Tap {
    start: i32,
    count: u32,
    pad0: u32,
    pad1: u32,
    w: vec4<f32>,
}

// ---- Level of detail (the mip-mapped lookups) ----
//
// A lod is an integer in units of 2^-8 of a level (LOD_FRAC_BITS: the fraction bits of the
// blend between two levels, as hardware keeps them), computed from the footprint with integer
// operations and correctly rounded f32 products only, so that every device and the CPU pick the
// same levels, taps and blend weights.
const LOD_FRAC_BITS: u32 = 8u;
const LOD_ONE: i32 = 256;
// 2^-8: a lod fraction to a blend weight, exactly.
const LOD_STEP: f32 = 0.00390625f;
// The lod of a footprint of zero or of infinite size: below and above any level.
const LOD_NEG_INF: i32 = -16777216; // -2^24
const LOD_POS_INF: i32 = 16777216; // 2^24
// Explicit lods, the bias and the clamps are clamped to +-4096 levels first.
const LOD_LIMIT: f32 = 4096.0f;
// The most anisotropic taps.
const MAX_ANISO: i32 = 16;

// True for NaN only, read from the bits.
fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

// log2(sqrt(x^2 + y^2)) in units of 2^-8 for finite, flushed x and y; LOD_NEG_INF for (0, 0).
// In integers: the two magnitudes' top 16 mantissa bits squared (exact in u32), the smaller
// shifted to the larger's exponent, summed; the sum normalized to 16 bits m in [2^15, 2^16);
// then the fraction bits of log2(m / 2^15) one at a time by squaring (m^2 >= 2^31: the bit is
// 1 and m^2 / 2 carries on). Every step truncates: the result is at most 2^-8 + 2e-4 below
// the exact value, never above it (tests/all/sample2d_mip.rs measures it against f64).
fn log2_length(x: f32, y: f32) -> i32 {
    let ax = bitcast<u32>(x) & 0x7fffffffu;
    let ay = bitcast<u32>(y) & 0x7fffffffu;
    let hi = max(ax, ay);
    let lo = min(ax, ay);
    if (hi == 0u) {
        return LOD_NEG_INF;
    }
    let eh = i32(hi >> 23u);
    let d = u32(2 * (eh - i32(lo >> 23u)));
    let mh = ((hi & 0x7fffffu) | 0x800000u) >> 8u;
    let ml = ((lo & 0x7fffffu) | 0x800000u) >> 8u;
    let sl = select(0u, (ml * ml) >> min(d, 31u), lo != 0u && d < 32u);
    let s = ((mh * mh) >> 1u) + (sl >> 1u);
    let lz = countLeadingZeros(s);
    var m = (s << lz) >> 16u;
    var f = 0u;
    for (var k = 0u; k < 9u; k = k + 1u) {
        let sq = m * m;
        let top = sq >> 31u;
        f = (f << 1u) | top;
        m = sq >> (15u + top);
    }
    // x^2 + y^2 = (m / 2^15) * 2^(2 eh - 252 - lz), and f holds 9 fraction bits of log2(m / 2^15):
    // log2(x^2 + y^2) in units of 2^-9 is 4 times 256 log2|v|.
    return ((2 * eh - 252 - i32(lz)) * 512 + i32(f)) >> 2u;
}

// A user's f32 lod (explicit level, bias, clamps) in units of 2^-8, rounded to nearest: NaN
// reads as 0, +-Inf and anything beyond +-4096 levels as +-4096.
fn lod_fixed(lod: f32) -> i32 {
    if (is_nan(lod)) {
        return 0;
    }
    if (is_nonfinite(lod)) {
        return select(-4096 * LOD_ONE, 4096 * LOD_ONE, lod > 0.0f);
    }
    return i32(floor(clamp(lod, -LOD_LIMIT, LOD_LIMIT) * 256.0f + 0.5f));
}

// The level(s) a lod in [0, (levels - 1) * 256] reads (Vulkan): mip filter nearest, level
// ceil(lod + 0.5) - 1 (ties to the finer level), alone; linear, floor(lod) blended with the next
// by the lod's fraction t (t = 0 at a whole lod: that level alone, exactly).
struct MipPick {
    level: i32,
    t: f32,
}

fn mip_pick(lod: i32, mip_filter: u32) -> MipPick {
    if (mip_filter == FILTER_NEAREST) {
        return MipPick((lod + LOD_ONE / 2 - 1) >> LOD_FRAC_BITS, 0.0f);
    }
    return MipPick(lod >> LOD_FRAC_BITS, f32(lod & (LOD_ONE - 1)) * LOD_STEP);
}

// 1 / n for the tap counts 1 to 16, as f32 (both languages read these literals: no division,
// which WGSL does not round correctly).
fn inv_taps(n: i32) -> f32 {
    switch n {
        case 1: { return 1.0f; }
        case 2: { return 0.5f; }
        case 3: { return 0.33333334f; }
        case 4: { return 0.25f; }
        case 5: { return 0.2f; }
        case 6: { return 0.16666667f; }
        case 7: { return 0.14285715f; }
        case 8: { return 0.125f; }
        case 9: { return 0.11111111f; }
        case 10: { return 0.1f; }
        case 11: { return 0.09090909f; }
        case 12: { return 0.083333336f; }
        case 13: { return 0.07692308f; }
        case 14: { return 0.071428575f; }
        case 15: { return 0.06666667f; }
        default: { return 0.0625f; }
    }
}

// The footprint of one query: its lod (units of 2^-8, before bias and clamps), the number of
// anisotropic taps and the axis they are spread along (texture coordinates).
struct Footprint {
    lod: i32,
    taps: i32,
    axis: vec2<f32>,
}

// Vulkan's footprint of the derivatives dx = (du/dx, dv/dx), dy = (du/dy, dv/dy) on a level-0
// size of `size` texels: Px = |(dx.x w, dx.y h)|, Py = |(dy.x w, dy.y h)|. Isotropic
// (max_aniso 1): lod = log2(max(Px, Py)), one tap. Anisotropic: N = min(ceil(Pmax / Pmin),
// max_aniso) taps along the longer derivative, lod = log2(Pmax / N), with the ratio and log2(N)
// from `log2_length` (N is the smallest count with log2_length(N) >= log2 Pmax - log2 Pmin).
// Signs do not matter; a zero derivative is a zero-size footprint (LOD_NEG_INF: the base level
// after the clamps); an infinite or overflowing one, LOD_POS_INF (the last level), one tap; a
// NaN anywhere: lod 0, one tap (a documented choice: NaN never reaches the result).
fn footprint(dx: vec2<f32>, dy: vec2<f32>, size: vec2<i32>, max_aniso: i32) -> Footprint {
    let n = vec2<f32>(size);
    let px = vec2<f32>(flush_subnormal(dx.x * n.x), flush_subnormal(dx.y * n.y));
    let py = vec2<f32>(flush_subnormal(dy.x * n.x), flush_subnormal(dy.y * n.y));
    if (is_nan(px.x) || is_nan(px.y) || is_nan(py.x) || is_nan(py.y)) {
        return Footprint(0, 1, vec2<f32>(0.0f));
    }
    var lx = LOD_POS_INF;
    if (!is_nonfinite(px.x) && !is_nonfinite(px.y)) {
        lx = log2_length(px.x, px.y);
    }
    var ly = LOD_POS_INF;
    if (!is_nonfinite(py.x) && !is_nonfinite(py.y)) {
        ly = log2_length(py.x, py.y);
    }
    let major = max(lx, ly);
    let minor = min(lx, ly);
    let axis = select(dy, dx, lx >= ly);
    if (max_aniso <= 1 || major >= LOD_POS_INF || major <= LOD_NEG_INF) {
        return Footprint(major, 1, axis);
    }
    let d = major - minor;
    var taps = 1;
    var log_taps = 0;
    loop {
        if (taps >= max_aniso || log_taps >= d) {
            break;
        }
        taps = taps + 1;
        log_taps = log2_length(f32(taps), 0.0f);
    }
    return Footprint(major - log_taps, taps, axis);
}
