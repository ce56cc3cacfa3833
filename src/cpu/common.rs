//! The shared sampling math, the CPU twin of `kernels/common.wgsl`.
//!
//! Same constants, same functions, same names, same order, operation for operation, so that the
//! CPU and the GPU compute bit-identical texel indices and filter weights.
//! `tests/all/common_math.rs` runs both over the same inputs and requires identical bits. Change one,
//! change the other. The reasons for each choice are written once, in the WGSL file.

pub use crate::conventions::{
    is_nan, is_nonfinite, lod_fixed, unpack_half4, unpack_rgba8, unpack_srgba8, unpack_unorm8,
    INV_255, LOD_FRAC_BITS, LOD_LIMIT, LOD_NEG_INF, LOD_ONE, LOD_POS_INF, LOD_STEP,
};
use glam::{Vec2, Vec3, Vec4};

// The public types own these; the WGSL names them the same (tests/all/kernels_validate.rs).
pub const WRAP_REPEAT: u32 = crate::Wrap::Repeat as u32;
pub const WRAP_MIRROR: u32 = crate::Wrap::Mirror as u32;
pub const WRAP_CLAMP: u32 = crate::Wrap::Clamp as u32;
pub const WRAP_BORDER: u32 = crate::Wrap::Border as u32;

pub const FILTER_NEAREST: u32 = crate::Filter::Nearest as u32;
pub const FILTER_LINEAR: u32 = crate::Filter::Linear as u32;
pub const FILTER_CUBIC_BSPLINE: u32 = crate::Filter::CubicBSpline as u32;
pub const FILTER_CATMULL_ROM: u32 = crate::Filter::CatmullRom as u32;
pub const FILTER_CUBIC_A75: u32 = crate::Filter::CubicA75 as u32;

pub const FIX_SCALE: f32 = 536870912.0; // 2^29
pub const FIX_HALF: i32 = 268435456; // 2^28
pub const FIX_MASK: i32 = 536870911; // 2^29 - 1
pub const WEIGHT_BITS_MAX: u32 = crate::Sampler::MAX_WEIGHT_BITS;

#[inline(always)]
pub fn flush_subnormal(x: f32) -> f32 {
    if (x.to_bits() & 0x7f800000) == 0 {
        return 0.0;
    }
    x
}

#[inline(always)]
pub fn reduce_period(u: f32, mode: u32) -> f32 {
    // Both sides computed and one selected, as the WGSL's `if` may be: no branch to mispredict.
    if mode == WRAP_REPEAT {
        let r = u - u.floor();
        return if u.abs() >= 1.0 { r } else { u };
    }
    if mode == WRAP_MIRROR {
        let r = u - 2.0 * (u * 0.5).floor();
        return if u.abs() >= 2.0 { r } else { u };
    }
    u.clamp(-1.0, 2.0)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TexelPos {
    pub i: i32,
    pub frac: i32,
}

/// As `texel_pos` in the WGSL: y = floor(c n 2^29) - half, i = floor(y / 2^29), frac = y mod 2^29,
/// exact. The WGSL forms the 40-bit product m n in two u32 words (it has no 64-bit types); here
/// it is an f64 product, exact as well (24 + 16 significant bits), so the integers are the same.
#[inline(always)]
pub fn texel_pos(c: f32, n: i32, half: i32) -> TexelPos {
    let x = flush_subnormal(c) as f64 * (n as f64 * FIX_SCALE as f64);
    // floor without a libm call: truncate, then step down where that rounded up.
    let t = x as i64;
    let y = t - ((t as f64) > x) as i64 - half as i64;
    TexelPos {
        i: (y >> 29) as i32,
        frac: (y & FIX_MASK as i64) as i32,
    }
}

#[inline(always)]
pub fn weight(frac: i32, bits: u32) -> f32 {
    let shift = 29 - bits;
    let q = (frac + (1 << (shift - 1))) >> shift;
    q as f32 * f32::from_bits((127 - bits) << 23)
}

/// Precondition (as in the WGSL): repeat `i` in [-2n, 2n), mirror `i` in [-4n, 4n).
#[inline(always)]
pub fn wrap_index(i: i32, n: i32, mode: u32) -> i32 {
    if mode == WRAP_REPEAT {
        let mut r = i + if i < 0 { n } else { 0 };
        r += if r < 0 { n } else { 0 };
        return r - if r >= n { n } else { 0 };
    }
    if mode == WRAP_MIRROR {
        let p = 2 * n;
        let mut r = i + if i < 0 { p } else { 0 };
        r += if r < 0 { p } else { 0 };
        r -= if r >= p { p } else { 0 };
        return if r >= n { p - 1 - r } else { r };
    }
    if mode == WRAP_CLAMP {
        // max/min, not Ord::clamp: LLVM compiles the latter to jumps here, which mispredict
        // on queries spread over both sides of a texture (3D clamp: 17.8 -> 20.5 Mq/s a thread).
        return i.max(0).min(n - 1);
    }
    if i >= 0 && i < n {
        i
    } else {
        -1
    }
}

#[inline(always)]
pub fn axis_nearest(u: f32, n: i32, mode: u32) -> i32 {
    let p = texel_pos(reduce_period(u, mode), n, 0);
    wrap_index(p.i, n, mode)
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisLinear {
    pub i0: i32,
    pub i1: i32,
    pub w: f32,
}

#[inline(always)]
pub fn axis_linear(u: f32, n: i32, mode: u32, bits: u32) -> AxisLinear {
    let p = texel_pos(reduce_period(u, mode), n, FIX_HALF);
    AxisLinear {
        i0: wrap_index(p.i, n, mode),
        i1: wrap_index(p.i + 1, n, mode),
        w: weight(p.frac, bits),
    }
}

pub const ONE_SIXTH: f32 = 0.16666667;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisCubic {
    pub i: [i32; 4],
    pub t: f32,
}

#[inline(always)]
pub fn wrap_tap(i: i32, n: i32, mode: u32) -> i32 {
    if mode == WRAP_REPEAT {
        let r = i % n;
        return r + if r < 0 { n } else { 0 };
    }
    wrap_index(i, n, mode)
}

#[inline(always)]
pub fn reduce_cubic(u: f32, mode: u32) -> f32 {
    if mode == WRAP_CLAMP || mode == WRAP_BORDER {
        return u.clamp(-2.0, 3.0);
    }
    reduce_period(u, mode)
}

#[inline(always)]
pub fn axis_cubic(u: f32, n: i32, mode: u32, bits: u32) -> AxisCubic {
    let p = texel_pos(reduce_cubic(u, mode), n, FIX_HALF);
    AxisCubic {
        i: [-1, 0, 1, 2].map(|k| wrap_tap(p.i + k, n, mode)),
        t: weight(p.frac, bits),
    }
}

#[inline(always)]
pub fn keys_a(kind: u32) -> f32 {
    if kind == FILTER_CATMULL_ROM {
        -0.5
    } else {
        -0.75
    }
}

#[inline(always)]
pub fn cubic_weights(t: f32, kind: u32, sixth: f32) -> Vec4 {
    let v = Vec4::new;
    if kind == FILTER_CUBIC_BSPLINE {
        let p = ((v(-1.0, 3.0, -3.0, 1.0) * t + v(3.0, -6.0, 3.0, 0.0)) * t
            + v(-3.0, 0.0, 3.0, 0.0))
            * t
            + v(1.0, 4.0, 1.0, 0.0);
        return p * sixth;
    }
    let a = keys_a(kind);
    ((v(a, a + 2.0, -a - 2.0, -a) * t + v(-2.0 * a, -a - 3.0, 2.0 * a + 3.0, a)) * t
        + v(a, 0.0, -a, 0.0))
        * t
        + v(0.0, 1.0, 0.0, 0.0)
}

#[inline(always)]
pub fn cubic_slopes(t: f32, kind: u32) -> Vec4 {
    let v = Vec4::new;
    if kind == FILTER_CUBIC_BSPLINE {
        return (v(-0.5, 1.5, -1.5, 0.5) * t + v(1.0, -2.0, 1.0, 0.0)) * t + v(-0.5, 0.0, 0.5, 0.0);
    }
    let a = keys_a(kind);
    (v(3.0 * a, 3.0 * a + 6.0, -3.0 * a - 6.0, -3.0 * a) * t
        + v(-4.0 * a, -2.0 * a - 6.0, 4.0 * a + 6.0, 2.0 * a))
        * t
        + v(a, 0.0, -a, 0.0)
}

#[inline(always)]
pub fn cubic_row(c0: Vec4, c1: Vec4, c2: Vec4, c3: Vec4, w: Vec4) -> Vec4 {
    ((c0 * w.x + c1 * w.y) + c2 * w.z) + c3 * w.w
}

#[inline(always)]
pub fn apply_matrix(m0: Vec3, m1: Vec3, m2: Vec3, q: Vec2) -> Vec2 {
    Vec2::new(
        m0.x.mul_add(q.x, m1.x.mul_add(q.y, m2.x)),
        m0.y.mul_add(q.x, m1.y.mul_add(q.y, m2.y)),
    )
}

#[inline(always)]
pub fn apply_matrix3(m0: Vec4, m1: Vec4, m2: Vec4, m3: Vec4, q: Vec3) -> Vec3 {
    Vec3::new(
        m0.x.mul_add(q.x, m1.x.mul_add(q.y, m2.x.mul_add(q.z, m3.x))),
        m0.y.mul_add(q.x, m1.y.mul_add(q.y, m2.y.mul_add(q.z, m3.y))),
        m0.z.mul_add(q.x, m1.z.mul_add(q.y, m2.z.mul_add(q.z, m3.z))),
    )
}

#[inline(always)]
pub fn bilerp(c00: Vec4, c10: Vec4, c01: Vec4, c11: Vec4, a: f32, b: f32) -> Vec4 {
    c00 * ((1.0 - a) * (1.0 - b)) + c01 * ((1.0 - a) * b) + c10 * (a * (1.0 - b)) + c11 * (a * b)
}

#[inline(always)]
pub fn lerp(a: Vec4, b: Vec4, t: f32) -> Vec4 {
    a + (b - a) * t
}

pub const CUBE_NONE: u32 = 6;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeCoord {
    pub face: u32,
    pub s: f32,
    pub t: f32,
}

#[inline(always)]
pub fn cube_face(d_in: Vec3) -> CubeCoord {
    let d = Vec3::new(
        flush_subnormal(d_in.x),
        flush_subnormal(d_in.y),
        flush_subnormal(d_in.z),
    );
    if is_nonfinite(d.x) || is_nonfinite(d.y) || is_nonfinite(d.z) {
        return CubeCoord {
            face: CUBE_NONE,
            s: 0.5,
            t: 0.5,
        };
    }
    let a = d.abs();
    let (face, sc, tc, ma);
    if a.z >= a.x && a.z >= a.y {
        ma = a.z;
        if d.z >= 0.0 {
            face = 4;
            sc = d.x;
        } else {
            face = 5;
            sc = -d.x;
        }
        tc = -d.y;
    } else if a.y >= a.x {
        ma = a.y;
        if d.y >= 0.0 {
            face = 2;
            tc = d.z;
        } else {
            face = 3;
            tc = -d.z;
        }
        sc = d.x;
    } else {
        ma = a.x;
        if d.x >= 0.0 {
            face = 0;
            sc = -d.z;
        } else {
            face = 1;
            sc = d.z;
        }
        tc = -d.y;
    }
    if ma == 0.0 {
        return CubeCoord {
            face: CUBE_NONE,
            s: 0.5,
            t: 0.5,
        };
    }
    CubeCoord {
        face,
        s: (sc / ma + 1.0) * 0.5,
        t: (tc / ma + 1.0) * 0.5,
    }
}

#[inline(always)]
pub fn normalize_safe(v_in: Vec3) -> Vec3 {
    let v = Vec3::new(
        flush_subnormal(v_in.x),
        flush_subnormal(v_in.y),
        flush_subnormal(v_in.z),
    );
    if is_nonfinite(v.x) || is_nonfinite(v.y) || is_nonfinite(v.z) {
        return Vec3::ZERO;
    }
    let m = v.x.abs().max(v.y.abs().max(v.z.abs()));
    if m == 0.0 {
        return Vec3::ZERO;
    }
    let w = v / m;
    w / w.dot(w).sqrt()
}

#[inline(always)]
pub fn sphere_uv_parallel(n_in: Vec3) -> Vec2 {
    let n = normalize_safe(n_in);
    unit_square(Vec2::new((1.0 + n.x) * 0.5, (1.0 + n.y) * 0.5))
}

/// As `unit_square` in the WGSL: sphere-map uv clamped to [0, 1]^2 (rounding can leave it by an
/// ulp). Its inputs are never NaN or -0.0 (sums `x + 0.5` and `(1 + x) * 0.5` of finite x), where
/// clamp and the WGSL's min/max could differ.
#[inline(always)]
pub fn unit_square(uv: Vec2) -> Vec2 {
    Vec2::new(uv.x.clamp(0.0, 1.0), uv.y.clamp(0.0, 1.0))
}

#[inline(always)]
pub fn sphere_uv_view(n_in: Vec3, v_in: Vec3) -> Vec2 {
    let n = normalize_safe(n_in);
    let v = normalize_safe(v_in);
    let r = v - 2.0 * n.dot(v) * n;
    let m = 2.0 * (r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0)).sqrt();
    if m <= 0.0 || n.dot(n) == 0.0 || v.dot(v) == 0.0 {
        return Vec2::splat(0.5);
    }
    unit_square(Vec2::new(r.x / m + 0.5, r.y / m + 0.5))
}

#[inline(always)]
pub fn cube_dir(face: u32, sc: f32, tc: f32) -> Vec3 {
    match face {
        0 => Vec3::new(1.0, -tc, -sc),
        1 => Vec3::new(-1.0, -tc, sc),
        2 => Vec3::new(sc, 1.0, tc),
        3 => Vec3::new(sc, -1.0, -tc),
        4 => Vec3::new(sc, -tc, 1.0),
        _ => Vec3::new(-sc, -tc, -1.0),
    }
}

/// As `FaceTexel` in the WGSL: a texel of one cube face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FaceTexel {
    pub face: u32,
    pub x: i32,
    pub y: i32,
}

/// As `seamless_at` in the WGSL: where a seamless footprint reads texel (x, y) of `face`.
#[inline(always)]
pub fn seamless_at(x: i32, y: i32, face: u32, n: i32) -> FaceTexel {
    if x >= 0 && x < n && y >= 0 && y < n {
        return FaceTexel { face, x, y };
    }
    let inv = 2.0 / n as f32;
    let sc = (x as f32 + 0.5) * inv - 1.0;
    let tc = (y as f32 + 0.5) * inv - 1.0;
    let c = cube_face(cube_dir(face, sc, tc));
    FaceTexel {
        face: c.face,
        x: axis_nearest(c.s, n, WRAP_CLAMP),
        y: axis_nearest(c.t, n, WRAP_CLAMP),
    }
}

/// The mirror direction: `v - 2 (n . v) n` for the normalized normal n (`normalize_safe`); the
/// view direction v is not normalized (cube lookups need no unit directions). A zero or
/// non-finite normal reflects nothing: r = v.
#[inline(always)]
pub fn reflect_dir(n_in: Vec3, v: Vec3) -> Vec3 {
    let n = normalize_safe(n_in);
    v - 2.0 * n.dot(v) * n
}

// ---- Level of detail (the mip-mapped lookups) ----

pub const MAX_ANISO: i32 = 16;

#[inline(always)]
pub fn log2_length(x: f32, y: f32) -> i32 {
    let ax = x.to_bits() & 0x7fffffff;
    let ay = y.to_bits() & 0x7fffffff;
    let hi = ax.max(ay);
    let lo = ax.min(ay);
    if hi == 0 {
        return LOD_NEG_INF;
    }
    let eh = (hi >> 23) as i32;
    let d = (2 * (eh - (lo >> 23) as i32)) as u32;
    let mh = ((hi & 0x7fffff) | 0x800000) >> 8;
    let ml = ((lo & 0x7fffff) | 0x800000) >> 8;
    let sl = if lo != 0 && d < 32 {
        (ml * ml) >> d.min(31)
    } else {
        0
    };
    let s = ((mh * mh) >> 1) + (sl >> 1);
    let lz = s.leading_zeros();
    let m = (s << lz) >> 16;
    let f = log2_fraction_bits()[(m - 0x8000) as usize] as u32;
    ((2 * eh - 252 - lz as i32) * 512 + f as i32) >> 2
}

/// The squaring loop of `log2_length` in the WGSL: 9 fraction bits of log2(m / 2^15) for a
/// 16-bit m in [2^15, 2^16).
pub fn log2_fraction_loop(mut m: u32) -> u32 {
    let mut f = 0u32;
    for _ in 0..9 {
        let sq = m * m;
        let top = sq >> 31;
        f = (f << 1) | top;
        m = sq >> (15 + top);
    }
    f
}

/// The loop's result for every m (32768 of them, 64 KiB), computed by the loop itself at first
/// use: `log2_length` reads it instead of running 9 dependent multiplies (40% of a trilinear
/// lookup's time), the same bits.
pub fn log2_fraction_bits() -> &'static [u16; 32768] {
    static TABLE: std::sync::OnceLock<Box<[u16; 32768]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Box::new([0u16; 32768]);
        for (i, e) in t.iter_mut().enumerate() {
            *e = log2_fraction_loop(0x8000 + i as u32) as u16;
        }
        t
    })
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MipPick {
    pub level: i32,
    pub t: f32,
}

#[inline(always)]
pub fn mip_pick(lod: i32, mip_filter: u32) -> MipPick {
    if mip_filter == FILTER_NEAREST {
        return MipPick {
            level: (lod + LOD_ONE / 2 - 1) >> LOD_FRAC_BITS,
            t: 0.0,
        };
    }
    MipPick {
        level: lod >> LOD_FRAC_BITS,
        t: (lod & (LOD_ONE - 1)) as f32 * LOD_STEP,
    }
}

#[inline(always)]
pub fn inv_taps(n: i32) -> f32 {
    match n {
        1 => 1.0,
        2 => 0.5,
        3 => 0.33333334,
        4 => 0.25,
        5 => 0.2,
        6 => 0.16666667,
        7 => 0.14285715,
        8 => 0.125,
        9 => 0.11111111,
        10 => 0.1,
        11 => 0.09090909,
        12 => 0.083333336,
        13 => 0.07692308,
        14 => 0.071428575,
        15 => 0.06666667,
        _ => 0.0625,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub lod: i32,
    pub taps: i32,
    pub axis: Vec2,
}

#[inline(always)]
pub fn footprint(dx: Vec2, dy: Vec2, size: [i32; 2], max_aniso: i32) -> Footprint {
    let n = Vec2::new(size[0] as f32, size[1] as f32);
    let px = Vec2::new(flush_subnormal(dx.x * n.x), flush_subnormal(dx.y * n.y));
    let py = Vec2::new(flush_subnormal(dy.x * n.x), flush_subnormal(dy.y * n.y));
    if is_nan(px.x) || is_nan(px.y) || is_nan(py.x) || is_nan(py.y) {
        return Footprint {
            lod: 0,
            taps: 1,
            axis: Vec2::ZERO,
        };
    }
    let mut lx = LOD_POS_INF;
    if !is_nonfinite(px.x) && !is_nonfinite(px.y) {
        lx = log2_length(px.x, px.y);
    }
    let mut ly = LOD_POS_INF;
    if !is_nonfinite(py.x) && !is_nonfinite(py.y) {
        ly = log2_length(py.x, py.y);
    }
    let major = lx.max(ly);
    let minor = lx.min(ly);
    let axis = if lx >= ly { dx } else { dy };
    if max_aniso <= 1 || major >= LOD_POS_INF || major <= LOD_NEG_INF {
        return Footprint {
            lod: major,
            taps: 1,
            axis,
        };
    }
    let d = major - minor;
    let mut taps = 1;
    let mut log_taps = 0;
    while !(taps >= max_aniso || log_taps >= d) {
        taps += 1;
        log_taps = log2_length(taps as f32, 0.0);
    }
    Footprint {
        lod: major - log_taps,
        taps,
        axis,
    }
}
