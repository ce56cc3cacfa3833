// procedural.wgsl: procedural textures evaluated per query, no texture memory.
// CPU mirror: src/cpu/procedural.rs (same functions, same order, operation for operation).
// Types, formulas and the f64 reference: src/procedural.rs, src/reference.rs.
//
// Every decision (which stripe, which checker cell, which noise lattice cell and the position
// inside it) is made from the exact product of two f32 values, as integers, so that it is right
// for coordinates of any size and identical on every device: no sin(), floor() or fract() of a
// rounded product is involved.

// Kinds. Keep in sync with `ProceduralKind` in src/procedural.rs (discriminants).
const PROC_STRIPES: u32 = 0u;
const PROC_CHECKER: u32 = 1u;
const PROC_NOISE: u32 = 2u;
// Axes of the stripes: 0, 1, 2 = x, y, z; AXIS_DIRECTION = along params.dir.
const AXIS_DIRECTION: u32 = 3u;

override KIND: u32 = PROC_STRIPES;
override AXIS: u32 = 0u;

// Keep in sync with `Uniforms` in src/kernels/procedural.rs.
struct Params {
    dir: vec4<f32>,
    bright: vec4<f32>,
    dark: vec4<f32>,
    freq: f32,
    seed: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> queries: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;

// A finite f32 as sign, 24-bit integer significand and exponent: |x| = m * 2^e. Zero (and a
// subnormal, which the callers have flushed already) gives m = 0.
struct Split {
    m: u32,
    e: i32,
    neg: bool,
}

fn split(x: f32) -> Split {
    let b = bitcast<u32>(x);
    let ex = i32((b >> 23u) & 255u);
    if (ex == 0) {
        return Split(0u, 0, false);
    }
    return Split((b & 0x7fffffu) | 0x800000u, ex - 150, (b >> 31u) == 1u);
}

// The exact product of two integers below 2^24, as three 16-bit limbs, least significant first.
fn mul24(a: u32, b: u32) -> vec3<u32> {
    let a0 = a & 65535u;
    let a1 = a >> 16u;
    let b0 = b & 65535u;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let mid = a0 * b1 + a1 * b0;
    var c = (p00 >> 16u) + (mid & 65535u);
    let l1 = c & 65535u;
    c = (c >> 16u) + (mid >> 16u) + a1 * b1;
    return vec3<u32>(p00 & 65535u, l1, c);
}

// 1/pi in binary: word k holds bits 32k + 1 .. 32k + 32 after the binary point, most
// significant first (tests/all/procedural.rs recomputes them from Machin's formula).
var<private> INV_PI_BITS: array<u32, 11> = array<u32, 11>(
    0x517cc1b7u, 0x27220a94u, 0xfe13abe8u, 0xfa9a6ee0u, 0x6db14accu, 0x9e21c820u,
    0xff28b1d5u, 0xef5de2b0u, 0xdb92371du, 0x2126e970u, 0x03249775u,
);

// The 32 bits of 1/pi from bit j on (-47 <= j <= 305; bits at j <= 0, before the binary
// point, are 0).
fn inv_pi_word(j: i32) -> u32 {
    if (j < 1) {
        let sh = u32(1 - j);
        return select(0u, INV_PI_BITS[0] >> (sh & 31u), sh < 32u);
    }
    let w = (j - 1) / 32;
    let o = u32((j - 1) % 32);
    if (o == 0u) {
        return INV_PI_BITS[w];
    }
    return (INV_PI_BITS[w] << o) | (INV_PI_BITS[w + 1] >> (32u - o));
}

// sin(omega * x) > 0, decided exactly (Payne-Hanek argument reduction in integers). With
// |omega x| = M 2^E (M < 2^48 the exact product of the significands), sin > 0 iff
// floor(|omega x| / pi) is even (for omega x > 0). With W the 128-bit window of 1/pi's bits
// from bit E on (W = sum of c_k 2^(E + 127 - k), k = E .. E + 127), |omega x| / pi =
// M W 2^-127 + (an even integer, from the bits before the window) + (less than 2^-79, from the
// bits after it), so floor(|omega x| / pi) mod 2 is bit 127 of the integer M W: a fixed bit,
// so every index below is a constant once the loops unroll. The tie, sin = 0, happens only at
// omega x = 0 (pi is irrational), and goes to dark.
fn stripe_bright(omega: f32, x: f32) -> bool {
    let a = split(omega);
    let b = split(x);
    if (a.m == 0u || b.m == 0u) {
        return false;
    }
    let neg = a.neg != b.neg;
    let e = a.e + b.e;
    if (e < -47) {
        // |omega x| < 2^48 2^-48 = 1 < pi: the sign decides.
        return !neg;
    }
    let m = mul24(a.m, b.m);
    var wl: array<u32, 8>;
    for (var i = 0; i < 4; i++) {
        let word = inv_pi_word(e + 32 * i);
        wl[7 - 2 * i] = word >> 16u;
        wl[6 - 2 * i] = word & 65535u;
    }
    // 16-bit limbs of M W up to limb 7 (bit 127 is its top bit), carries included.
    var acc: array<u32, 9>;
    for (var i = 0; i < 9; i++) {
        acc[i] = 0u;
    }
    for (var i = 0; i < 3; i++) {
        for (var k = 0; k < 8; k++) {
            if (i + k < 8) {
                let p = m[i] * wl[k];
                acc[i + k] += p & 65535u;
                acc[i + k + 1] += p >> 16u;
            }
        }
    }
    for (var k = 0; k < 7; k++) {
        acc[k + 1] += acc[k] >> 16u;
        acc[k] &= 65535u;
    }
    let odd = ((acc[7] >> 15u) & 1u) == 1u;
    return odd == neg;
}

// floor(x * s * 2^24) mod 2^32, exactly: the product modulo 256 in 8.24 fixed point (the
// integer part of x s modulo 256 in the top 8 bits, its fraction, truncated to 24 bits, below).
fn fixed_mod256(x: f32, s: f32) -> u32 {
    let a = split(x);
    let b = split(s);
    if (a.m == 0u || b.m == 0u) {
        return 0u;
    }
    let m = mul24(a.m, b.m);
    let lo = m.x | (m.y << 16u);
    let hi = m.z;
    let sh = a.e + b.e + 24;
    var q = 0u;
    var rem = false;
    if (sh >= 32) {
        q = 0u;
    } else if (sh >= 0) {
        q = lo << u32(sh);
    } else if (sh > -32) {
        let k = u32(-sh);
        q = (lo >> k) | (hi << (32u - k));
        rem = (lo & ((1u << k) - 1u)) != 0u;
    } else if (sh > -48) {
        let k = u32(-sh - 32);
        q = hi >> k;
        rem = lo != 0u || (hi & ((1u << k) - 1u)) != 0u;
    } else {
        rem = true;
    }
    if (a.neg != b.neg) {
        // floor(-v) = -ceil(v).
        return 0u - q - select(0u, 1u, rem);
    }
    return q;
}

// An integer hash of a lattice point (a mix of multiplies and xor-shifts, all mod 2^32).
fn hash3(i: u32, j: u32, k: u32, seed: u32) -> u32 {
    var h = seed ^ (i * 0x8da6b343u) ^ (j * 0xd8163841u) ^ (k * 0xcb1ab31fu);
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    h *= 0x846ca68bu;
    h ^= h >> 16u;
    return h;
}

// The lattice value at (i, j, k): the hash's top 24 bits as a fraction in [0, 1).
fn lattice(i: u32, j: u32, k: u32, seed: u32) -> f32 {
    return f32(hash3(i, j, k, seed) >> 8u) * 5.9604645e-8f; // 2^-24
}

fn smoothstep_weight(t: f32) -> f32 {
    return t * t * (3.0f - 2.0f * t);
}

fn lerp1(a: f32, b: f32, t: f32) -> f32 {
    return a + (b - a) * t;
}

// Value noise, period 256 cells on each axis: the lattice values at the 8 corners of the
// cell around p * s, blended trilinearly with smoothstep weights.
fn value_noise(p: vec3<f32>, s: f32, seed: u32) -> f32 {
    let fx = fixed_mod256(p.x, s);
    let fy = fixed_mod256(p.y, s);
    let fz = fixed_mod256(p.z, s);
    let i0 = fx >> 24u;
    let j0 = fy >> 24u;
    let k0 = fz >> 24u;
    let i1 = (i0 + 1u) & 255u;
    let j1 = (j0 + 1u) & 255u;
    let k1 = (k0 + 1u) & 255u;
    let wx = smoothstep_weight(f32(fx & 0xffffffu) * 5.9604645e-8f);
    let wy = smoothstep_weight(f32(fy & 0xffffffu) * 5.9604645e-8f);
    let wz = smoothstep_weight(f32(fz & 0xffffffu) * 5.9604645e-8f);
    let x00 = lerp1(lattice(i0, j0, k0, seed), lattice(i1, j0, k0, seed), wx);
    let x10 = lerp1(lattice(i0, j1, k0, seed), lattice(i1, j1, k0, seed), wx);
    let x01 = lerp1(lattice(i0, j0, k1, seed), lattice(i1, j0, k1, seed), wx);
    let x11 = lerp1(lattice(i0, j1, k1, seed), lattice(i1, j1, k1, seed), wx);
    return lerp1(lerp1(x00, x10, wy), lerp1(x01, x11, wy), wz);
}

fn evaluate(q_in: vec3<f32>) -> vec4<f32> {
    let q = vec3<f32>(flush_subnormal(q_in.x), flush_subnormal(q_in.y), flush_subnormal(q_in.z));
    if (is_nonfinite(q.x) || is_nonfinite(q.y) || is_nonfinite(q.z)) {
        return vec4<f32>(0.0f);
    }
    if (KIND == PROC_STRIPES) {
        var x = 0.0f;
        if (AXIS == AXIS_DIRECTION) {
            let d = params.dir.xyz;
            x = flush_subnormal(d.x * q.x + d.y * q.y + d.z * q.z);
            if (is_nonfinite(x)) {
                return vec4<f32>(0.0f);
            }
        } else {
            // min(): with AXIS = AXIS_DIRECTION this branch is dead, but a constant index 3 into
            // a vec3 would not validate.
            x = q[min(AXIS, 2u)];
        }
        return select(params.dark, params.bright, stripe_bright(params.freq, x));
    }
    if (KIND == PROC_CHECKER) {
        let parity = (fixed_mod256(q.x, params.freq) ^ fixed_mod256(q.y, params.freq) ^ fixed_mod256(q.z, params.freq)) & 0x1000000u;
        return select(params.dark, params.bright, parity == 0u);
    }
    return lerp(params.dark, params.bright, value_noise(q, params.freq, params.seed));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    results[idx] = evaluate(queries[idx].xyz);
}
