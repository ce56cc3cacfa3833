//! Cube maps in f64: face selection, the lookup as a list of taps (face texel, weight, and the
//! weight's derivatives in the face's (s, t)), the lookup and its backward pass from those taps,
//! written from the Vulkan rules, sharing no code with the kernels.

use super::texel_at;
use crate::{CubeFace, Filter, TextureCube};
use glam::{DVec3, DVec4, Vec3, Vec4};

/// Cube face selection in f64, from the Vulkan table with the z-over-y-over-x tie rule; zero or
/// non-finite directions give `None` and (0.5, 0.5). Subnormal components count as zero, as in
/// the kernels (a modelling choice, not an approximation).
pub fn cube_face(d: Vec3) -> (Option<CubeFace>, f64, f64) {
    face_of(flushed(d))
}

/// `d` in f64 with subnormal components as zero (non-finite ones kept).
fn flushed(d: Vec3) -> DVec3 {
    let z = |v: f32| if v.is_subnormal() { 0.0 } else { v as f64 };
    DVec3::new(z(d.x), z(d.y), z(d.z))
}

/// The Vulkan face-selection table in f64 (ties: z over y over x).
fn face_of(d: DVec3) -> (Option<CubeFace>, f64, f64) {
    use crate::CubeFace as F;
    if !d.is_finite() {
        return (None, 0.5, 0.5);
    }
    let (x, y, zz) = (d.x, d.y, d.z);
    let (ax, ay, az) = (x.abs(), y.abs(), zz.abs());
    let (face, sc, tc, ma) = if az >= ax && az >= ay {
        if zz >= 0.0 {
            (F::PosZ, x, -y, az)
        } else {
            (F::NegZ, -x, -y, az)
        }
    } else if ay >= ax {
        if y >= 0.0 {
            (F::PosY, x, zz, ay)
        } else {
            (F::NegY, x, -zz, ay)
        }
    } else if x >= 0.0 {
        (F::PosX, -zz, -y, ax)
    } else {
        (F::NegX, zz, -y, ax)
    };
    if ma == 0.0 {
        return (None, 0.5, 0.5);
    }
    (Some(face), (sc / ma + 1.0) / 2.0, (tc / ma + 1.0) / 2.0)
}

/// The direction through face-local (sc, tc) of `face` (the Vulkan table's inverse): `A + sc S
/// + tc T` for the face's major axis A and its s and t axes S, T.
fn face_dir(face: CubeFace, sc: f64, tc: f64) -> DVec3 {
    use crate::CubeFace as F;
    match face {
        F::PosX => DVec3::new(1.0, -tc, -sc),
        F::NegX => DVec3::new(-1.0, -tc, sc),
        F::PosY => DVec3::new(sc, 1.0, tc),
        F::NegY => DVec3::new(sc, -1.0, -tc),
        F::PosZ => DVec3::new(sc, -tc, 1.0),
        F::NegZ => DVec3::new(-sc, -tc, -1.0),
    }
}

/// One tap of a cube lookup: texel (x, y) of `face`, its weight, and the weight's derivatives
/// with respect to the selected face's s and t.
#[derive(Clone, Copy, Debug)]
pub struct CubeTap {
    pub face: CubeFace,
    pub x: i64,
    pub y: i64,
    pub w: f64,
    pub dw: [f64; 2],
}

/// A direction's lookup as taps, and the distance (in texels) of the position `(s, t) n - 0.5`
/// from a texel boundary (`f64::INFINITY` for nearest).
pub struct CubeTaps {
    pub taps: Vec<CubeTap>,
    pub kink_distance: f64,
}

/// The taps of the lookup of `d` (None: no face): nearest, or bilinear on the selected face with
/// texel centers at (i + 0.5) / n, clamped to the face; with `seamless` (linear only), a
/// footprint texel beyond an edge is the neighbouring face's texel under the direction of its
/// center, and the corner texel that exists on no face is the mean of the three others (its
/// weight goes to them in thirds).
/// `d` as the kernels read it: [`cube_face`]'s flush applied by the caller.
fn cube_taps(n: i64, filter: Filter, seamless: bool, d: DVec3) -> Option<CubeTaps> {
    let (Some(face), s, t) = face_of(d) else {
        return None;
    };
    let nf = n as f64;
    let pick = |c: f64| ((c * nf).floor() as i64).clamp(0, n - 1);
    if filter == Filter::Nearest {
        let taps = vec![CubeTap {
            face,
            x: pick(s),
            y: pick(t),
            w: 1.0,
            dw: [0.0; 2],
        }];
        return Some(CubeTaps {
            taps,
            kink_distance: f64::INFINITY,
        });
    }
    let (x, y) = (s * nf - 0.5, t * nf - 0.5);
    let (i0, j0) = (x.floor() as i64, y.floor() as i64);
    let (a, b) = (x - x.floor(), y - y.floor());
    let inside = |i: i64| (0..n).contains(&i);
    let locate = |i: i64, j: i64| -> Option<(CubeFace, i64, i64)> {
        if !seamless {
            return Some((face, i.clamp(0, n - 1), j.clamp(0, n - 1)));
        }
        match (inside(i), inside(j)) {
            (true, true) => Some((face, i, j)),
            (false, false) => None,
            _ => {
                let sc = (i as f64 + 0.5) * 2.0 / nf - 1.0;
                let tc = (j as f64 + 0.5) * 2.0 / nf - 1.0;
                let (f2, s2, t2) = face_of(face_dir(face, sc, tc));
                Some((f2.expect("a texel center has a face"), pick(s2), pick(t2)))
            }
        }
    };
    // x0 y0, x1 y0, x0 y1, x1 y1: weight, d/ds, d/dt (x = s n - 0.5).
    let corners = [
        (i0, j0, (1.0 - a) * (1.0 - b), -(1.0 - b), -(1.0 - a)),
        (i0 + 1, j0, a * (1.0 - b), 1.0 - b, -a),
        (i0, j0 + 1, (1.0 - a) * b, -b, 1.0 - a),
        (i0 + 1, j0 + 1, a * b, b, a),
    ];
    let mut taps = Vec::with_capacity(7);
    let mut missing = None;
    for &(i, j, w, ds, dt) in &corners {
        match locate(i, j) {
            Some((f, x, y)) => taps.push(CubeTap {
                face: f,
                x,
                y,
                w,
                dw: [ds * nf, dt * nf],
            }),
            None => missing = Some((w, ds * nf, dt * nf)),
        }
    }
    if let Some((w, ds, dt)) = missing {
        for k in 0..3 {
            taps.push(CubeTap {
                w: w / 3.0,
                dw: [ds / 3.0, dt / 3.0],
                ..taps[k]
            });
        }
    }
    Some(CubeTaps {
        taps,
        kink_distance: a.min(1.0 - a).min(b).min(1.0 - b),
    })
}

/// Texel (x, y) of `face` in f64 (one-channel faces: (r, 0, 0, 1)).
fn cube_texel(cube: &TextureCube, face: CubeFace, x: i64, y: i64) -> DVec4 {
    let tex = cube.face(face);
    let v = texel_at(&tex.texels, (y * cube.size() as i64 + x) as usize);
    if tex.format().channels() == 1 {
        DVec4::new(v.x, 0.0, 0.0, 1.0)
    } else {
        v
    }
}

/// One cube-map lookup in f64: the taps (nearest, or bilinear on the selected face with texel
/// centers at (i + 0.5) / n, clamped to the face; with `seamless`, a footprint texel beyond an
/// edge is the neighbouring face's texel under the direction of its center, and the corner
/// texel that exists on no face the mean of the three others) blended; `none` for directions
/// that select no face. Subnormal components count as zero, as in the kernels.
pub fn sample_cube(
    cube: &TextureCube,
    filter: Filter,
    seamless: bool,
    none: Vec4,
    d: Vec3,
) -> DVec4 {
    sample_cube_f64(cube, filter, seamless, none, flushed(d))
}

/// [`sample_cube`] at an f64 direction (for central differences).
pub fn sample_cube_f64(
    cube: &TextureCube,
    filter: Filter,
    seamless: bool,
    none: Vec4,
    d: DVec3,
) -> DVec4 {
    let Some(l) = cube_taps(cube.size() as i64, filter, seamless, d) else {
        return none.as_dvec4();
    };
    l.taps
        .iter()
        .map(|t| cube_texel(cube, t.face, t.x, t.y) * t.w)
        .sum()
}

/// A bilinear, seamless lookup of one f64 cube level (`size` a side, texels face by face in
/// Vulkan order, rows top to bottom, as [`super::prefilter_cube`] gives them) at direction `d`;
/// zero where `d` selects no face.
pub fn cube_level_f64(size: u32, texels: &[DVec4], d: DVec3) -> DVec4 {
    let n = size as i64;
    let Some(l) = cube_taps(n, Filter::Linear, true, d) else {
        return DVec4::ZERO;
    };
    l.taps
        .iter()
        .map(|t| texels[((t.face as i64 * n + t.y) * n + t.x) as usize] * t.w)
        .sum()
}

/// The gradients of a cube lookup in f64 (as [`super::Grad2dRef`]).
#[derive(Clone, Debug)]
pub struct GradCubeRef {
    /// `dL/dtexel`, the six faces in Vulkan order, each `size * size * channels`.
    pub texels: Vec<f64>,
    /// `sum |weight * g|` per texel channel.
    pub texels_abs: Vec<f64>,
    /// `sum |g|` over the taps per texel channel.
    pub taps_abs: Vec<f64>,
    /// `dL/dnone`: the none color's share.
    pub border: DVec4,
    /// `dL/dd` per direction.
    pub queries: Vec<DVec3>,
    /// Per direction, the distance in texels from a texel boundary of the selected face or from
    /// the boundary to another face (`(ma - the next largest |component|) / ma * n / 2`),
    /// whichever is nearer (`f64::INFINITY` for nearest and for no face).
    pub kink_distance: Vec<f64>,
}

/// The backward pass of [`sample_cube`] for upstream gradients `grads` (one `Vec4` a
/// direction; one-channel faces use `x`): the explicit scatter of the taps' weights, and
/// `dL/dd = Gs ds/dd + Gt dt/dd` with `G = sum_taps dw * <g, texel>` and
/// `ds/dd = (S - (sc / ma) A) / (2 ma)` for the face's axes A (major), S, T.
pub fn backward_cube(
    cube: &TextureCube,
    filter: Filter,
    seamless: bool,
    dirs: &[Vec3],
    grads: &[Vec4],
) -> GradCubeRef {
    let q: Vec<Vec4> = dirs.iter().map(|d| d.extend(0.0)).collect();
    backward_levels(
        std::slice::from_ref(cube),
        filter,
        seamless,
        None,
        &q,
        grads,
    )
}

/// A lookup's lod by the documented rule: w rounded to 1/256 of a level (NaN reads as 0),
/// clamped to the chain's levels.
fn rule_lod(w: f32, levels: usize) -> f64 {
    let l = if w.is_nan() {
        0.0
    } else {
        ((w as f64).clamp(-4096.0, 4096.0) * 256.0 + 0.5).floor() / 256.0
    };
    l.clamp(0.0, (levels - 1) as f64)
}

/// The backward pass of the cube lookup by lod into a chain (queries: direction, lod), as
/// [`backward_cube`] in each level it reads: `floor(lod)` and the next, weighted `1 - t` and
/// `t` (`mip_filter` nearest: level `ceil(lod + 0.5) - 1` alone); the texel gradient covers
/// every level, one after another, each its six faces.
pub fn backward_cube_lod(
    chain: &crate::MipChainCube,
    filter: Filter,
    seamless: bool,
    mip_filter: Filter,
    queries: &[Vec4],
    grads: &[Vec4],
) -> GradCubeRef {
    let levels = chain.levels();
    backward_levels(levels, filter, seamless, Some(mip_filter), queries, grads)
}

fn backward_levels(
    cubes: &[TextureCube],
    filter: Filter,
    seamless: bool,
    mip_filter: Option<Filter>,
    queries: &[Vec4],
    grads: &[Vec4],
) -> GradCubeRef {
    let ch = cubes[0].format().channels();
    let mut offsets = vec![0usize];
    for c in cubes {
        offsets.push(offsets.last().unwrap() + 6 * (c.size() as usize).pow(2));
    }
    let count = offsets.last().unwrap() * ch;
    let mut r = GradCubeRef {
        texels: vec![0.0; count],
        texels_abs: vec![0.0; count],
        taps_abs: vec![0.0; count],
        border: DVec4::ZERO,
        queries: vec![DVec3::ZERO; queries.len()],
        kink_distance: vec![f64::INFINITY; queries.len()],
    };
    for (i, q) in queries.iter().enumerate() {
        let mut g = grads[i].as_dvec4();
        if ch == 1 {
            g = DVec4::new(g.x, 0.0, 0.0, 0.0);
        }
        let dd = flushed(q.truncate());
        let (Some(face), _, _) = face_of(dd) else {
            r.border += g;
            continue;
        };
        let lod = rule_lod(q.w, cubes.len());
        let picks: Vec<(usize, f64)> = match mip_filter {
            None => vec![(0, 1.0)],
            Some(Filter::Nearest) => vec![(((lod + 0.5).ceil() - 1.0).max(0.0) as usize, 1.0)],
            Some(_) => {
                let (l0, t) = (lod.floor(), lod - lod.floor());
                if t == 0.0 {
                    vec![(l0 as usize, 1.0)]
                } else {
                    vec![(l0 as usize, 1.0 - t), (l0 as usize + 1, t)]
                }
            }
        };
        let mut gst = [0.0f64; 2];
        for (level, lw) in picks {
            let cube = &cubes[level];
            let n = cube.size() as i64;
            let l = cube_taps(n, filter, seamless, dd).expect("a face was selected");
            if filter != Filter::Nearest {
                // The face's boundary: (ma - the next largest |component|) / ma, in texels.
                let a = dd.abs();
                let ma = a.max_element();
                let next = (a.x + a.y + a.z) - ma - a.min_element();
                let face_gap = (ma - next) / ma * n as f64 / 2.0;
                r.kink_distance[i] = r.kink_distance[i].min(l.kink_distance).min(face_gap);
            }
            for t in &l.taps {
                let k = (offsets[level] + ((t.face as i64 * n + t.y) * n + t.x) as usize) * ch;
                for c in 0..ch {
                    r.texels[k + c] += lw * t.w * g[c];
                    r.texels_abs[k + c] += (lw * t.w * g[c]).abs();
                    r.taps_abs[k + c] += g[c].abs();
                }
                let gv: f64 = (0..ch)
                    .map(|c| g[c] * cube_texel(cube, t.face, t.x, t.y)[c])
                    .sum();
                gst[0] += lw * t.dw[0] * gv;
                gst[1] += lw * t.dw[1] * gv;
            }
        }
        let major = face_dir(face, 0.0, 0.0);
        let sa = face_dir(face, 1.0, 0.0) - major;
        let ta = face_dir(face, 0.0, 1.0) - major;
        let ma = dd.dot(major);
        let ds = (sa - major * (dd.dot(sa) / ma)) / (2.0 * ma);
        let dt = (ta - major * (dd.dot(ta) / ma)) / (2.0 * ma);
        r.queries[i] = ds * gst[0] + dt * gst[1];
    }
    if ch == 1 {
        r.border = DVec4::new(r.border.x, 0.0, 0.0, 0.0);
    }
    r
}
