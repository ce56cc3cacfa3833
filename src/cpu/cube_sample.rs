//! The CPU twin of `kernels/cube_sample.wgsl`: cube-map lookup (nearest, bilinear within the
//! face, seamless), the same steps in the same order, its AVX2 lanes included.

use super::common::*;
use super::lanes::has_avx2;
use super::tasks::zip_tasks;
use super::texel::LoadTexel;
use crate::cube::TextureCube;
use crate::kernels::cube_sample::CubeSample;
use crate::Filter;
use glam::{Vec3, Vec4};

/// The six faces' texels, typed once per call (the format prelude of the WGSL).
pub(crate) struct Faces<T: LoadTexel> {
    pub faces: [T; 6],
    pub n: i32,
}

pub(crate) fn load_face_texel<T: LoadTexel>(f: &Faces<T>, x: i32, y: i32, face: u32) -> Vec4 {
    f.faces[face as usize].load_texel(x, y)
}

/// The six faces of `faces` (one format), each typed by `pick`.
pub(crate) fn typed_faces<'a, T: LoadTexel>(
    faces: &'a [crate::Texture2d; 6],
    n: i32,
    pick: impl Fn(&'a crate::texture::Texels) -> Option<T>,
) -> Faces<T> {
    let f = std::array::from_fn(|i| {
        pick(&faces[i].texels).expect("the faces of a cube share one format")
    });
    Faces { faces: f, n }
}

/// Calls `$body` with `$f` bound to the typed faces of the cube `$cube` (a [`TextureCube`] or
/// one level of a chain): the one place a cube's format is matched to its loader.
macro_rules! with_faces {
    ($cube:expr, |$f:ident| $body:expr) => {
        $crate::cpu::cube_sample::with_cube_levels!(std::slice::from_ref($cube), |levels| {
            let $f = &levels[0];
            $body
        })
    };
}

/// Calls `$body` with `$l` bound to the typed faces of every cube of `$cubes` (the levels of a
/// chain, which share one format), as a slice.
macro_rules! with_cube_levels {
    ($cubes:expr, |$l:ident| $body:expr) => {{
        use $crate::cpu::texel::{Rgba16F, Rgba32F, Rgba8, Srgba8, R32F, R8};
        use $crate::texture::Texels;
        let cubes: &[$crate::TextureCube] = $cubes;
        macro_rules! arm {
            ($v:ident) => {{
                let typed: Vec<_> = cubes
                    .iter()
                    .map(|c| {
                        let n = c.size() as i32;
                        $crate::cpu::cube_sample::typed_faces(c.faces_raw(), n, |t| match t {
                            Texels::$v(d) => Some($v(d, n as usize)),
                            _ => None,
                        })
                    })
                    .collect();
                let $l = &typed[..];
                $body
            }};
        }
        match &cubes[0].faces_raw()[0].texels {
            Texels::Rgba8(_) => arm!(Rgba8),
            Texels::Srgba8(_) => arm!(Srgba8),
            Texels::Rgba32F(_) => arm!(Rgba32F),
            Texels::R32F(_) => arm!(R32F),
            Texels::R8(_) => arm!(R8),
            Texels::Rgba16F(_) => arm!(Rgba16F),
        }
    }};
}
pub(crate) use with_cube_levels;

/// As `seamless_texel` in the WGSL.
fn seamless_texel<T: LoadTexel>(cube: &Faces<T>, x: i32, y: i32, face: u32) -> Vec4 {
    let p = seamless_at(x, y, face, cube.n);
    load_face_texel(cube, p.x, p.y, p.face)
}

/// One lookup, as `cube_sample` in the WGSL without `MIPS`.
fn cube_sample<T: LoadTexel>(
    cube: &Faces<T>,
    filter: Filter,
    seamless: bool,
    none: Vec4,
    d: Vec3,
) -> Vec4 {
    let c = cube_face(d);
    if c.face == CUBE_NONE {
        return none;
    }
    cube_sample_level(cube, filter, seamless, c)
}

/// One level's lookup of face coordinates `c`, as `cube_sample_level` in the WGSL (`cube` is
/// the level: its faces and side).
fn cube_sample_level<T: LoadTexel>(
    cube: &Faces<T>,
    filter: Filter,
    seamless: bool,
    c: CubeCoord,
) -> Vec4 {
    let n = cube.n;
    let load = |x: i32, y: i32| load_face_texel(cube, x, y, c.face);
    if filter == Filter::Nearest {
        return load(
            axis_nearest(c.s, n, WRAP_CLAMP),
            axis_nearest(c.t, n, WRAP_CLAMP),
        );
    }
    if seamless {
        let px = texel_pos(c.s, n, FIX_HALF);
        let py = texel_pos(c.t, n, FIX_HALF);
        let (xs, ys) = ([px.i, px.i + 1], [py.i, py.i + 1]);
        let outside = |i: i32| i < 0 || i >= n;
        let mut t = [Vec4::ZERO; 4];
        let mut corner = None;
        for (k, tk) in t.iter_mut().enumerate() {
            let (x, y) = (xs[k & 1], ys[k >> 1]);
            if outside(x) && outside(y) {
                corner = Some(k);
            } else {
                *tk = seamless_texel(cube, x, y, c.face);
            }
        }
        if let Some(corner) = corner {
            let mut sum = Vec4::ZERO;
            for (k, tk) in t.iter().enumerate() {
                if k != corner {
                    sum += *tk;
                }
            }
            t[corner] = sum * 0.33333334;
        }
        return bilerp(
            t[0],
            t[1],
            t[2],
            t[3],
            weight(px.frac, WEIGHT_BITS_MAX),
            weight(py.frac, WEIGHT_BITS_MAX),
        );
    }
    let ax = axis_linear(c.s, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
    let ay = axis_linear(c.t, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
    bilerp(
        load(ax.i0, ay.i0),
        load(ax.i1, ay.i0),
        load(ax.i0, ay.i1),
        load(ax.i1, ay.i1),
        ax.w,
        ay.w,
    )
}

/// One lookup at a lod (the query's w), as `cube_sample` in the WGSL with `MIPS`: `levels` are
/// the chain's levels, each its faces and side.
fn cube_sample_mip<T: LoadTexel>(
    levels: &[Faces<T>],
    filter: Filter,
    seamless: bool,
    mip_filter: Filter,
    none: Vec4,
    q: Vec4,
) -> Vec4 {
    let c = cube_face(q.truncate());
    if c.face == CUBE_NONE {
        return none;
    }
    let lod = lod_fixed(q.w)
        .max(0)
        .min((levels.len() as i32 - 1) * LOD_ONE);
    let level = |l: i32| cube_sample_level(&levels[l as usize], filter, seamless, c);
    let m = mip_pick(lod, mip_filter as u32);
    let a = level(m.level);
    if m.t == 0.0 {
        return a;
    }
    lerp(a, level(m.level + 1), m.t)
}

/// Looks every (direction, lod) up in a cube mip chain into `out` (checked by the caller): one
/// query at a time on every core.
pub(crate) fn cube_sample_lod_into(
    chain: &crate::MipChainCube,
    d: &CubeSample,
    queries: &[Vec4],
    out: &mut [Vec4],
) {
    let (filter, seamless, mip) = (d.key.filter, d.key.seamless, d.key.mip_filter);
    let none = Vec4::from_array(d.uniforms.none_color);
    fn go<T: LoadTexel>(
        levels: &[Faces<T>],
        (filter, seamless, mip, none): (Filter, bool, Filter, Vec4),
        queries: &[Vec4],
        out: &mut [Vec4],
    ) {
        zip_tasks(out, TASK, queries, TASK, &|o, q| {
            for (o, q) in o.iter_mut().zip(q) {
                *o = cube_sample_mip(levels, filter, seamless, mip, none, *q);
            }
        });
    }
    let mode = (filter, seamless, mip, none);
    // Every level's six faces typed once per call, as the WGSL's format prelude.
    with_cube_levels!(chain.levels(), |levels| go(levels, mode, queries, out))
}

/// Lookup modes, compiled apart as the GPU compiles its override constants apart.
pub(crate) const MODE_NEAREST: u32 = 0;
pub(crate) const MODE_LINEAR: u32 = 1;
pub(crate) const MODE_SEAMLESS: u32 = 2;

/// One query's coordinate math, done ahead of its texel loads (`cube_sample` split in two, so the
/// batch loop can prefetch a query's texels before it loads them; the same bits).
#[derive(Clone, Copy, Default)]
pub(crate) struct CubePrep {
    /// The selected face, or `CUBE_NONE`.
    pub face: u32,
    /// Texel x0, x1, y0, y1 within the face (nearest: x0, y0).
    pub i: [i32; 4],
    pub w: [f32; 2],
    /// Seamless only: the footprint leaves the face, so the query is finished by `cube_sample`.
    pub edge: bool,
}

/// `cube_sample` up to the texel loads: the face, then clamped indices and weights (nearest and
/// linear), or the unwrapped footprint of seamless filtering, which either lies inside the face
/// (then it is the same blend of four texels of that face) or is marked `edge`.
#[inline(always)]
pub(crate) fn prepare_cube<const MODE: u32>(n: i32, d: Vec3) -> CubePrep {
    let c = cube_face(d);
    let mut r = CubePrep {
        face: c.face,
        ..CubePrep::default()
    };
    if c.face == CUBE_NONE {
        return r;
    }
    if MODE == MODE_NEAREST {
        r.i[0] = axis_nearest(c.s, n, WRAP_CLAMP);
        r.i[2] = axis_nearest(c.t, n, WRAP_CLAMP);
    } else if MODE == MODE_LINEAR {
        let ax = axis_linear(c.s, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
        let ay = axis_linear(c.t, n, WRAP_CLAMP, WEIGHT_BITS_MAX);
        r.i = [ax.i0, ax.i1, ay.i0, ay.i1];
        r.w = [ax.w, ay.w];
    } else {
        let px = texel_pos(c.s, n, FIX_HALF);
        let py = texel_pos(c.t, n, FIX_HALF);
        r.i = [px.i, px.i + 1, py.i, py.i + 1];
        r.w = [
            weight(px.frac, WEIGHT_BITS_MAX),
            weight(py.frac, WEIGHT_BITS_MAX),
        ];
        r.edge = px.i < 0 || px.i + 1 >= n || py.i < 0 || py.i + 1 >= n;
    }
    r
}

/// The rest of `cube_sample`: the texel loads and the blend.
#[inline(always)]
fn finish_cube<const MODE: u32, T: LoadTexel>(
    cube: &Faces<T>,
    none: Vec4,
    r: &CubePrep,
    d: Vec3,
) -> Vec4 {
    if r.face == CUBE_NONE {
        return none;
    }
    if MODE == MODE_NEAREST {
        return load_face_texel(cube, r.i[0], r.i[2], r.face);
    }
    if r.edge {
        return cube_sample(cube, Filter::Linear, true, none, d);
    }
    let [x0, x1, y0, y1] = r.i;
    bilerp(
        load_face_texel(cube, x0, y0, r.face),
        load_face_texel(cube, x1, y0, r.face),
        load_face_texel(cube, x0, y1, r.face),
        load_face_texel(cube, x1, y1, r.face),
        r.w[0],
        r.w[1],
    )
}

/// Asks for the cache lines of a prepared query's texels (rows y0 and y1 at x0; a hint, never
/// dereferenced).
#[inline(always)]
fn prefetch_cube<const MODE: u32, T: LoadTexel>(cube: &Faces<T>, r: &CubePrep) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        if r.face == CUBE_NONE || r.edge {
            return;
        }
        let f = &cube.faces[r.face as usize];
        // SAFETY: prefetch is a hint; it never faults, whatever the address.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(f.texel_addr(r.i[0], r.i[2]) as *const i8);
            if MODE != MODE_NEAREST {
                _mm_prefetch::<_MM_HINT_T0>(f.texel_addr(r.i[0], r.i[3]) as *const i8);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (cube, r);
}

/// Queries per batch of the software pipeline: batch k + 1 is prepared and its texels prefetched
/// before batch k's are loaded, so that the misses of lookups all over six faces overlap.
const BATCH: usize = 16;

/// Prepares (and prefetches) one batch: eight directions at a time through the AVX2 lanes when
/// `LANES` (same bits, the `avx2` module below), the rest one by one.
#[inline(always)]
fn fill<const MODE: u32, const LANES: bool, T: LoadTexel>(
    cube: &Faces<T>,
    d: &[Vec3],
    ring: &mut [CubePrep; BATCH],
) {
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if LANES {
        while done + 8 <= d.len() {
            // SAFETY: LANES is true only inside `chunk_avx2`, on a CPU with AVX2 and FMA.
            unsafe {
                avx2::prepare_cube8::<MODE>(cube.n, &d[done..done + 8], &mut ring[done..done + 8])
            };
            done += 8;
        }
    }
    for (r, dd) in ring[done..].iter_mut().zip(&d[done..]) {
        *r = prepare_cube::<MODE>(cube.n, *dd);
    }
    for r in &ring[..d.len()] {
        prefetch_cube::<MODE, T>(cube, r);
    }
}

#[inline(always)]
fn chunk<const MODE: u32, const LANES: bool, T: LoadTexel>(
    cube: &Faces<T>,
    none: Vec4,
    d: &[Vec3],
    out: &mut [Vec4],
) {
    let mut ring = [[CubePrep::default(); BATCH]; 2];
    let batches = d.len().div_ceil(BATCH);
    let part = |b: usize| &d[b * BATCH..((b + 1) * BATCH).min(d.len())];
    if batches > 0 {
        fill::<MODE, LANES, T>(cube, part(0), &mut ring[0]);
    }
    for b in 0..batches {
        if b + 1 < batches {
            fill::<MODE, LANES, T>(cube, part(b + 1), &mut ring[(b + 1) % 2]);
        }
        let dirs = part(b);
        let out = &mut out[b * BATCH..b * BATCH + dirs.len()];
        for ((o, r), dd) in out.iter_mut().zip(&ring[b % 2]).zip(dirs) {
            *o = finish_cube::<MODE, T>(cube, none, r, *dd);
        }
    }
}

/// `chunk` compiled for AVX2 and FMA, the face selection and coordinates eight directions at a
/// time in AVX2 lanes (the same IEEE and integer operations, so the same bits: tests/all/cpu_simd.rs),
/// texels loaded with the format's SSE4.1 loader.
///
/// # Safety
/// Call only where the CPU has AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,sse4.1")]
unsafe fn chunk_avx2<const MODE: u32, T: LoadTexel>(
    cube: &Faces<T>,
    none: Vec4,
    d: &[Vec3],
    out: &mut [Vec4],
) {
    let f = Faces {
        faces: cube.faces.each_ref().map(super::texel::Sse41),
        n: cube.n,
    };
    chunk::<MODE, true, _>(&f, none, d, out)
}

/// Queries per rayon task.
const TASK: usize = 4096;

fn run<const MODE: u32, T: LoadTexel>(
    cube: &Faces<T>,
    none: Vec4,
    dirs: &[Vec3],
    out: &mut [Vec4],
    simd: bool,
) {
    let avx2 = simd && has_avx2();
    zip_tasks(out, TASK, dirs, TASK, &|o, d| {
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: the CPU has AVX2 and FMA (checked above).
            unsafe { chunk_avx2::<MODE, T>(cube, none, d, o) };
            return;
        }
        let _ = avx2;
        chunk::<MODE, false, T>(cube, none, d, o)
    });
}

/// Looks every direction up into `out` (one `Vec4` per direction, checked by the caller).
pub(crate) fn cube_sample_into(
    cube: &TextureCube,
    d: &CubeSample,
    dirs: &[Vec3],
    out: &mut [Vec4],
    simd: bool,
) {
    let (filter, seamless) = (d.key.filter, d.key.seamless);
    let none = Vec4::from_array(d.uniforms.none_color);
    // The cubic filters never get here: check::sample_cube_desc refuses them.
    with_faces!(cube, |f| match (filter, seamless) {
        (Filter::Nearest, _) => run::<MODE_NEAREST, _>(f, none, dirs, out, simd),
        (_, false) => run::<MODE_LINEAR, _>(f, none, dirs, out, simd),
        (_, true) => run::<MODE_SEAMLESS, _>(f, none, dirs, out, simd),
    })
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{CubePrep, MODE_LINEAR, MODE_NEAREST};
    use crate::cpu::common::*;
    use crate::cpu::lanes::*;
    use std::arch::x86_64::*;

    /// Eight directions through `prepare_cube::<MODE>` : `cube_face` as selects instead of
    /// branches (the same comparisons, the same negations, the same division, add and multiply), then
    /// the face coordinates' fixed-point steps. `d` and `out` hold eight each.
    ///
    /// # Safety
    /// Call only from code compiled for AVX2 and FMA (`chunk_avx2`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn prepare_cube8<const MODE: u32>(
        n: i32,
        d: &[glam::Vec3],
        out: &mut [CubePrep],
    ) {
        let [x, y, z] = load_points8(d);
        let bad = nonfinite3_8(&[x, y, z]);
        let abs = |v: __m256| _mm256_and_ps(v, _mm256_castsi256_ps(splat_i(0x7fffffff)));
        let neg = |v: __m256| _mm256_xor_ps(v, splat_f(-0.0));
        let (ax, ay, az) = (abs(x), abs(y), abs(z));
        let ge = |a: __m256, b: __m256| _mm256_cmp_ps::<_CMP_GE_OQ>(a, b);
        let zero = _mm256_setzero_ps();
        // The branches of `cube_face`: z if az >= ax && az >= ay, else y if ay >= ax, else x.
        let zsel = _mm256_and_ps(ge(az, ax), ge(az, ay));
        let ysel = _mm256_andnot_ps(zsel, ge(ay, ax));
        let (xpos, ypos, zpos) = (ge(x, zero), ge(y, zero), ge(z, zero));
        let pick = |on_x: __m256, on_y: __m256, on_z: __m256| {
            _mm256_blendv_ps(_mm256_blendv_ps(on_x, on_y, ysel), on_z, zsel)
        };
        let ma = pick(ax, ay, az);
        let sc = pick(
            _mm256_blendv_ps(z, neg(z), xpos),
            x,
            _mm256_blendv_ps(neg(x), x, zpos),
        );
        let tc = pick(neg(y), _mm256_blendv_ps(neg(z), z, ypos), neg(y));
        let facei = |pos: __m256, plus: i32| {
            _mm256_sub_epi32(
                splat_i(plus + 1),
                _mm256_and_si256(_mm256_castps_si256(pos), splat_i(1)),
            )
        };
        let face = _mm256_castps_si256(pick(
            _mm256_castsi256_ps(facei(xpos, 0)),
            _mm256_castsi256_ps(facei(ypos, 2)),
            _mm256_castsi256_ps(facei(zpos, 4)),
        ));
        let none = _mm256_or_si256(
            bad,
            _mm256_castps_si256(_mm256_cmp_ps::<_CMP_EQ_OQ>(ma, zero)),
        );
        let face = _mm256_blendv_epi8(face, splat_i(CUBE_NONE as i32), none);
        let half = splat_f(0.5);
        let one = splat_f(1.0);
        // Lanes that select no face divide by 1 instead (their results are not used).
        let ma = _mm256_blendv_ps(ma, one, _mm256_castsi256_ps(none));
        let s = _mm256_mul_ps(_mm256_add_ps(_mm256_div_ps(sc, ma), one), half);
        let t = _mm256_mul_ps(_mm256_add_ps(_mm256_div_ps(tc, ma), one), half);
        let s = _mm256_blendv_ps(s, half, _mm256_castsi256_ps(none));
        let t = _mm256_blendv_ps(t, half, _mm256_castsi256_ps(none));
        let mut idx = [[0i32; 8]; 4];
        let mut w = [[0.0f32; 8]; 2];
        let mut faces = [0u32; 8];
        let store = |dst: &mut [i32; 8], v: __m256i| {
            _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v)
        };
        _mm256_storeu_si256(faces.as_mut_ptr() as *mut __m256i, face);
        let mut edge = 0;
        if MODE == MODE_NEAREST {
            for (a, c) in [s, t].into_iter().enumerate() {
                let f = reduce_period8(c, WRAP_CLAMP);
                store(
                    &mut idx[2 * a],
                    wrap_index8(texel_pos8(f, n, 0).0, n, WRAP_CLAMP),
                );
            }
        } else {
            let mut outside = _mm256_setzero_si256();
            for (a, c) in [s, t].into_iter().enumerate() {
                let c = if MODE == MODE_LINEAR {
                    reduce_period8(c, WRAP_CLAMP)
                } else {
                    c
                };
                let (pos, frac) = texel_pos8(c, n, FIX_HALF);
                let pos1 = _mm256_add_epi32(pos, splat_i(1));
                if MODE == MODE_LINEAR {
                    store(&mut idx[2 * a], wrap_index8(pos, n, WRAP_CLAMP));
                    store(&mut idx[2 * a + 1], wrap_index8(pos1, n, WRAP_CLAMP));
                } else {
                    store(&mut idx[2 * a], pos);
                    store(&mut idx[2 * a + 1], pos1);
                    outside = _mm256_or_si256(
                        outside,
                        _mm256_or_si256(
                            _mm256_cmpgt_epi32(_mm256_setzero_si256(), pos),
                            _mm256_cmpgt_epi32(pos1, splat_i(n - 1)),
                        ),
                    );
                }
                _mm256_storeu_ps(w[a].as_mut_ptr(), weight8(frac, WEIGHT_BITS_MAX));
            }
            edge = _mm256_movemask_ps(_mm256_castsi256_ps(outside));
        }
        for (k, o) in out.iter_mut().enumerate().take(8) {
            *o = CubePrep {
                face: faces[k],
                i: [idx[0][k], idx[1][k], idx[2][k], idx[3][k]],
                w: [w[0][k], w[1][k]],
                edge: faces[k] != CUBE_NONE && edge & (1 << k) != 0,
            };
        }
    }
}
