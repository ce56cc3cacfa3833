//! The CPU twins of `kernels/cube_face.wgsl` and `kernels/cube_sample.wgsl`.

use super::common::*;
use super::sample2d::{LoadTexel, Rgba32F, Rgba8, R32F, R8};
use crate::cube::{CubeCoord, CubeFace, TextureCube};
use crate::Filter;
use glam::{Vec3, Vec4};
use rayon::prelude::*;

pub(crate) fn cube_coords(dirs: &[Vec3]) -> Vec<CubeCoord> {
    dirs.par_iter()
        .with_min_len(4096)
        .map(|d| {
            let c = cube_face(*d);
            CubeCoord {
                face: CubeFace::from_layer(c.face),
                s: c.s,
                t: c.t,
            }
        })
        .collect()
}

/// The six faces' texels, typed once per call (the format prelude of the WGSL).
struct Faces<T: LoadTexel> {
    faces: [T; 6],
    n: i32,
}

fn load_face_texel<T: LoadTexel>(f: &Faces<T>, x: i32, y: i32, face: u32) -> Vec4 {
    f.faces[face as usize].load_texel(x, y)
}

/// As `seamless_texel` in the WGSL.
fn seamless_texel<T: LoadTexel>(cube: &Faces<T>, x: i32, y: i32, face: u32) -> Vec4 {
    let n = cube.n;
    if x >= 0 && x < n && y >= 0 && y < n {
        return load_face_texel(cube, x, y, face);
    }
    let inv = 2.0 / n as f32;
    let sc = (x as f32 + 0.5) * inv - 1.0;
    let tc = (y as f32 + 0.5) * inv - 1.0;
    let c = cube_face(cube_dir(face, sc, tc));
    load_face_texel(
        cube,
        axis_nearest(c.s, n, WRAP_CLAMP),
        axis_nearest(c.t, n, WRAP_CLAMP),
        c.face,
    )
}

/// One lookup, as `cube_sample` in the WGSL.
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
    let n = cube.n;
    let load = |x: i32, y: i32| load_face_texel(cube, x, y, c.face);
    if filter == Filter::Nearest {
        return load(
            axis_nearest(c.s, n, WRAP_CLAMP),
            axis_nearest(c.t, n, WRAP_CLAMP),
        );
    }
    if seamless {
        let px = texel_pos(to_fixed(c.s), n, FIX_HALF);
        let py = texel_pos(to_fixed(c.t), n, FIX_HALF);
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
        let px = texel_pos(to_fixed(c.s), n, FIX_HALF);
        let py = texel_pos(to_fixed(c.t), n, FIX_HALF);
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
/// `LANES` (same bits, `simd.rs`), the rest one by one.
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
                super::simd::prepare_cube8::<MODE>(
                    cube.n,
                    &d[done..done + 8],
                    &mut ring[done..done + 8],
                )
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
/// time in AVX2 lanes (the same IEEE and integer operations, so the same bits: tests/cpu_simd.rs),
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
        faces: cube.faces.each_ref().map(super::simd::Sse41),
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
    let avx2 = simd && super::sample2d::has_avx2();
    out.par_chunks_mut(TASK)
        .zip(dirs.par_chunks(TASK))
        .for_each(|(o, d)| {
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
    filter: Filter,
    seamless: bool,
    none: Vec4,
    dirs: &[Vec3],
    out: &mut [Vec4],
    simd: bool,
) {
    use crate::texture::Texels;
    fn go<T: LoadTexel>(
        f: Faces<T>,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[Vec3],
        out: &mut [Vec4],
        simd: bool,
    ) {
        match (filter, seamless) {
            (Filter::Nearest, _) => run::<MODE_NEAREST, T>(&f, none, dirs, out, simd),
            (Filter::Linear, false) => run::<MODE_LINEAR, T>(&f, none, dirs, out, simd),
            (Filter::Linear, true) => run::<MODE_SEAMLESS, T>(&f, none, dirs, out, simd),
        }
    }
    let faces = cube.faces_raw();
    let n = cube.size() as i32;
    let w = n as usize;
    // The six faces typed once per call, as the WGSL's format prelude.
    macro_rules! typed {
        ($variant:ident) => {{
            let f = std::array::from_fn(|i| match &faces[i].texels {
                Texels::$variant(t) => $variant(t, w),
                _ => unreachable!("TextureCube faces share one format"),
            });
            go(
                Faces { faces: f, n },
                filter,
                seamless,
                none,
                dirs,
                out,
                simd,
            )
        }};
    }
    match &faces[0].texels {
        Texels::Rgba8(_) => typed!(Rgba8),
        Texels::Rgba32F(_) => typed!(Rgba32F),
        Texels::R32F(_) => typed!(R32F),
        Texels::R8(_) => typed!(R8),
    }
}
