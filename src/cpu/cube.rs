//! The CPU twins of `kernels/cube_face.wgsl` and `kernels/cube_sample.wgsl`.

use super::common::*;
use super::sample2d::{LoadTexel, Rgba32F, Rgba8, R32F};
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

pub(crate) fn cube_sample_all(
    cube: &TextureCube,
    filter: Filter,
    seamless: bool,
    none: Vec4,
    dirs: &[Vec3],
) -> Vec<Vec4> {
    use crate::texture::Texels;
    fn run<T: LoadTexel>(
        f: Faces<T>,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[Vec3],
    ) -> Vec<Vec4> {
        dirs.par_iter()
            .with_min_len(4096)
            .map(|d| cube_sample(&f, filter, seamless, none, *d))
            .collect()
    }
    let faces = cube.faces_raw();
    let n = cube.size() as i32;
    let w = n as usize;
    match &faces[0].texels {
        Texels::Rgba8(_) => {
            let f = std::array::from_fn(|i| match &faces[i].texels {
                Texels::Rgba8(t) => Rgba8(t, w),
                _ => unreachable!("TextureCube faces share one format"),
            });
            run(Faces { faces: f, n }, filter, seamless, none, dirs)
        }
        Texels::Rgba32F(_) => {
            let f = std::array::from_fn(|i| match &faces[i].texels {
                Texels::Rgba32F(t) => Rgba32F(t, w),
                _ => unreachable!("TextureCube faces share one format"),
            });
            run(Faces { faces: f, n }, filter, seamless, none, dirs)
        }
        Texels::R32F(_) => {
            let f = std::array::from_fn(|i| match &faces[i].texels {
                Texels::R32F(t) => R32F(t, w),
                _ => unreachable!("TextureCube faces share one format"),
            });
            run(Faces { faces: f, n }, filter, seamless, none, dirs)
        }
    }
}
