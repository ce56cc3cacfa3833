//! Triangle meshes in scenes (`shape = "mesh"`): the loaded triangles, their BVH, the ray's hit
//! (f64, Möller-Trumbore) with the surface's uv, normal and tangents, and the lecture's chain
//! from a hit to a texture lookup: the triangle's clip-space vertices through the barycentric
//! kernel ([`crate::Barycentrics`], perspective-correct, on the render's backend) give the uv,
//! and the barycentrics' screen-space derivatives (analytic, from the kernel's barycentrics)
//! give its footprint. Loading (OBJ, glTF) is `mesh_load.rs`.

use super::bvh::{Aabb, Bvh};
use super::surface::{ClipSpace, LocalHit};
use crate::{BaryQuery, BaryStatus, Vertex};
use glam::{DMat3, DVec2, DVec3, Vec4};
use std::path::PathBuf;

/// A mesh ready to intersect: triangles over shared vertices, each vertex with a uv and
/// (smooth shading) a normal.
#[derive(Debug)]
pub struct Mesh {
    /// The file it came from (for messages).
    pub path: PathBuf,
    pub(super) positions: Vec<DVec3>,
    /// Unit per-vertex normals, or none (flat shading by the triangles' own normals).
    pub(super) normals: Option<Vec<DVec3>>,
    /// Texture coordinates, v = 0 the image's first row (OBJ's bottom-up `vt` flipped).
    pub(super) uvs: Vec<DVec2>,
    /// Vertex indices of each triangle.
    pub(super) tris: Vec<[u32; 3]>,
    /// Triangles the file had that were dropped: a NaN or infinite coordinate, or zero area.
    pub dropped: usize,
    pub(super) bounds: Aabb,
    bvh: Bvh,
}

impl Mesh {
    /// A mesh over `positions`, `uvs` and optional `normals` (one per vertex) and triangles;
    /// triangles with a non-finite vertex, uv or an out-of-range index, and zero-area ones,
    /// are dropped (counted in `dropped`); at least one must remain.
    pub(super) fn new(
        path: PathBuf,
        positions: Vec<DVec3>,
        uvs: Vec<DVec2>,
        normals: Option<Vec<DVec3>>,
        tris: Vec<[u32; 3]>,
    ) -> Result<Mesh, String> {
        let n = positions.len();
        if uvs.len() != n || normals.as_ref().is_some_and(|v| v.len() != n) {
            return Err("its texture coordinates or normals do not cover every vertex".into());
        }
        let total = tris.len();
        let kept: Vec<[u32; 3]> = tris
            .into_iter()
            .filter(|t| {
                if t.iter().any(|&i| i as usize >= n) {
                    return false;
                }
                let [a, b, c] = t.map(|i| positions[i as usize]);
                let finite = [a, b, c].iter().all(|p| p.is_finite())
                    && t.iter().all(|&i| uvs[i as usize].is_finite());
                finite && (b - a).cross(c - a).length_squared() > 0.0
            })
            .collect();
        if kept.is_empty() {
            return Err(format!(
                "none of its {total} triangles has finite corners and a nonzero area"
            ));
        }
        let boxes: Vec<Aabb> = kept
            .iter()
            .map(|t| {
                t.iter()
                    .fold(Aabb::EMPTY, |b, &i| b.grow(positions[i as usize]))
            })
            .collect();
        let bounds = boxes.iter().fold(Aabb::EMPTY, |a, b| a.join(*b));
        // A normal that is zero or not finite cannot shade: that vertex's triangles go flat.
        let normals = normals.map(|v| {
            v.into_iter()
                .map(|n| n.try_normalize().unwrap_or(DVec3::ZERO))
                .collect()
        });
        Ok(Mesh {
            path,
            dropped: total - kept.len(),
            bvh: Bvh::build(&boxes),
            positions,
            normals,
            uvs,
            tris: kept,
            bounds,
        })
    }

    /// Triangles kept.
    pub fn triangles(&self) -> usize {
        self.tris.len()
    }

    /// The hit of triangle `t` by `o + s d` nearer than `t_max`: (distance, b1, b2)
    /// (Möller-Trumbore; hits at distance <= 1e-9 ignored, as the analytic shapes do).
    fn hit_triangle(&self, t: u32, o: DVec3, d: DVec3, t_max: f64) -> Option<(f64, f64, f64)> {
        let [a, b, c] = self.tris[t as usize].map(|i| self.positions[i as usize]);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = d.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let dist = e2.dot(q) * inv;
        (dist > 1e-9 && dist < t_max).then_some((dist, u, v))
    }

    /// The nearest hit of the object-space ray `o + t d` over every triangle, through the BVH:
    /// (distance, triangle index).
    pub fn nearest(&self, o: DVec3, d: DVec3) -> Option<(f64, u32)> {
        self.bvh.nearest(o, d, |t, t_max| {
            self.hit_triangle(t, o, d, t_max).map(|h| h.0)
        })
    }

    /// The same by testing every triangle (the BVH's check in the tests).
    pub fn nearest_brute_force(&self, o: DVec3, d: DVec3) -> Option<(f64, u32)> {
        let mut best = None;
        for t in 0..self.tris.len() as u32 {
            let t_max = best.map_or(f64::INFINITY, |b: (f64, u32)| b.0);
            if let Some(h) = self.hit_triangle(t, o, d, t_max) {
                best = Some((h.0, t));
            }
        }
        best
    }

    /// The local hit of the ray: uv and normal interpolated by the barycentrics, `dp/du`,
    /// `dp/dv` of the triangle's uv parametrization (zero where its uv has no area), and the
    /// shading normal's derivative along the triangle (zero when flat).
    pub(super) fn intersect(&self, o: DVec3, d: DVec3) -> Option<LocalHit> {
        let (_, tri) = self.nearest(o, d)?;
        let (t, b1, b2) = self.hit_triangle(tri, o, d, f64::INFINITY)?;
        let idx = self.tris[tri as usize];
        let [p0, p1, p2] = idx.map(|i| self.positions[i as usize]);
        let [t0, t1, t2] = idx.map(|i| self.uvs[i as usize]);
        let b0 = 1.0 - b1 - b2;
        let (e1, e2) = (p1 - p0, p2 - p0);
        let ng = e1.cross(e2).normalize();
        // dp/du, dp/dv from the uv deltas (pbrt-v4's Triangle::InteractionFromIntersection).
        let (duv1, duv2) = (t1 - t0, t2 - t0);
        let det = duv1.x * duv2.y - duv1.y * duv2.x;
        let (dpdu, dpdv) = if det.abs() > 1e-300 && det.is_finite() {
            (
                (e1 * duv2.y - e2 * duv1.y) / det,
                (e2 * duv1.x - e1 * duv2.x) / det,
            )
        } else {
            (DVec3::ZERO, DVec3::ZERO)
        };
        let (mut normal, mut dndp) = (ng, DMat3::ZERO);
        if let Some(ns) = &self.normals {
            let [n0, n1, n2] = idx.map(|i| ns[i as usize]);
            let raw = n0 * b0 + n1 * b1 + n2 * b2;
            if n0 != DVec3::ZERO && n1 != DVec3::ZERO && n2 != DVec3::ZERO {
                if let Some(n) = raw.try_normalize() {
                    normal = n;
                    // b1, b2 along the plane: [db1, db2] = G^-1 [e1 . dp, e2 . dp].
                    let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
                    let gd = g11 * g22 - g12 * g12;
                    let grad1 = (e1 * g22 - e2 * g12) / gd;
                    let grad2 = (e2 * g11 - e1 * g12) / gd;
                    let outer = |a: DVec3, v: DVec3| DMat3::from_cols(a * v.x, a * v.y, a * v.z);
                    let draw = outer(n1 - n0, grad1) + outer(n2 - n0, grad2);
                    let proj = DMat3::IDENTITY - outer(n, n);
                    dndp = proj * draw * (1.0 / raw.length());
                }
            }
        }
        Some(LocalHit {
            t,
            normal,
            uv: t0 * b0 + t1 * b1 + t2 * b2,
            dpdu,
            dpdv,
            dndp,
            tri: Some(tri),
        })
    }

    /// The object-space box of the kept triangles (the carving bounds).
    pub(super) fn local_bounds(&self) -> (DVec3, DVec3) {
        (self.bounds.lo, self.bounds.hi)
    }
}

/// One camera-ray hit on a mesh as the kernel sees it: the sub-pixel position, the triangle,
/// the sub-pixel spacing its derivatives are per.
#[derive(Clone, Copy, Debug)]
pub(super) struct KernelHit {
    pub pixel: DVec2,
    pub tri: u32,
    pub step: f64,
}

/// The uv and its derivatives per sub-pixel step (1 / k of a pixel for k x k samples) of
/// each hit, from the barycentric kernel's perspective-correct barycentrics `b` at the hit's
/// pixel and their analytic screen-space derivatives: with `l_i` the screen-linear weights
/// (gradients `g_i`, constant on the triangle) and `b_i = (l_i / w_i) / S`, `S = sum l_j / w_j
/// = 1 / sum b_j w_j`, `db_i/dp = (sum b_j w_j) (g_i / w_i - b_i sum_j g_j / w_j)`. A result
/// that is not `Inside` or `Outside` (a vertex behind the eye, a triangle edge-on) gives `None`:
/// the caller keeps the ray's own uv and footprint.
pub(super) fn kernel_footprints(
    backend: &crate::AnyBackend,
    mesh: &Mesh,
    to_world: impl Fn(DVec3) -> DVec3,
    cs: &ClipSpace,
    hits: &[KernelHit],
) -> Result<Vec<Option<[DVec2; 3]>>, crate::Error> {
    use crate::prelude::*;
    let clip: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|&p| cs.clip(to_world(p)))
        .collect();
    let vertex = |i: u32| {
        let c = clip[i as usize].as_vec3();
        Vertex {
            clip: Vec4::new(c.x, c.y, 0.0, c.z),
            uv: mesh.uvs[i as usize].as_vec2(),
        }
    };
    let tris: Vec<crate::Triangle> = mesh.tris.iter().map(|t| t.map(vertex)).collect();
    let queries: Vec<BaryQuery> = hits
        .iter()
        .map(|h| BaryQuery {
            p: h.pixel.as_vec2(),
            tri: h.tri,
        })
        .collect();
    let res = backend.barycentric(
        &tris,
        cs.viewport,
        &queries,
        crate::Interpolation::Perspective,
    )?;
    let (w, h) = (cs.viewport.width as f64, cs.viewport.height as f64);
    Ok(hits
        .iter()
        .zip(&res)
        .map(|(hit, r)| {
            if !matches!(r.status, BaryStatus::Inside | BaryStatus::Outside) {
                return None;
            }
            let t = &tris[hit.tri as usize];
            // Screen positions and w of the f32 vertices the kernel saw.
            let s: [DVec2; 3] = t.map(|v| {
                let c = v.clip.as_dvec4();
                DVec2::new((c.x / c.w + 1.0) * 0.5 * w, (1.0 - c.y / c.w) * 0.5 * h)
            });
            let wv: [f64; 3] = t.map(|v| v.clip.w as f64);
            let edge_grad = |a: DVec2, b: DVec2| DVec2::new(-(b - a).y, (b - a).x);
            let area = (s[1] - s[0]).perp_dot(s[2] - s[0]);
            let g = [
                edge_grad(s[1], s[2]) / area,
                edge_grad(s[2], s[0]) / area,
                edge_grad(s[0], s[1]) / area,
            ];
            let b = r.b.as_dvec3().to_array();
            let wp: f64 = (0..3).map(|i| b[i] * wv[i]).sum();
            let gs: DVec2 = (0..3).map(|i| g[i] / wv[i]).sum();
            let db = |i: usize| (g[i] / wv[i] - gs * b[i]) * wp;
            let uv = t.map(|v| v.uv.as_dvec2());
            let d: DVec2 = (0..3).map(|i| uv[i] * db(i).x).sum();
            let e: DVec2 = (0..3).map(|i| uv[i] * db(i).y).sum();
            let out = [r.uv.as_dvec2(), d * hit.step, e * hit.step];
            out.iter().all(|v| v.is_finite()).then_some(out)
        })
        .collect())
}
