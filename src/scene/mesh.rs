//! Triangle meshes in scenes (`shape = "mesh"`): the loaded triangles, their BVH, the ray's hit
//! (f64, Möller-Trumbore) with the surface's uv, normal and tangents, and the lecture's chain
//! from a hit to a texture lookup: the triangle's clip-space vertices through the barycentric
//! kernel ([`crate::Barycentrics`], perspective-correct, on the render's backend) give the uv,
//! and the barycentrics' screen-space derivatives (analytic, from the kernel's barycentrics)
//! give its footprint. Loading (OBJ, glTF) is `mesh_load.rs`.

use super::bvh::{Aabb, Bvh};
use super::shapes::LocalHit;
use crate::{BaryQuery, BaryStatus, Vertex, Viewport};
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

    /// Reads a mesh file (`.obj`, `.gltf`, `.glb`; see the scene guide for what is read).
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Mesh, crate::Error> {
        super::mesh_load::load(path.as_ref()).map(|l| l.mesh)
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

/// World to clip space for the barycentric kernel: the scene camera's pinhole as a projection
/// whose `x/w, y/w` are the normalized device coordinates of the pixel the ray went through
/// (`px = (x/w + 1)/2 W`, `py = (1 - y/w)/2 H`, [`crate::barycentric`]'s convention) and
/// whose `w` is the depth along the view axis.
pub(super) struct ClipSpace {
    pub eye: DVec3,
    pub f: DVec3,
    pub r: DVec3,
    pub u: DVec3,
    /// `tan(fov / 2)`, and that times the aspect ratio.
    pub ty: f64,
    pub tx: f64,
    pub viewport: Viewport,
}

impl ClipSpace {
    pub(super) fn clip(&self, world: DVec3) -> DVec3 {
        let e = world - self.eye;
        DVec3::new(
            e.dot(self.r) / self.tx,
            e.dot(self.u) / self.ty,
            e.dot(self.f),
        )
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

impl super::Scene {
    /// Each sample's uv and its derivatives from the barycentric kernel on `b`, for a mesh
    /// object's group (none for a sample after a mirror, a sample the kernel cannot place,
    /// and every sample of another shape's group: those keep the ray's own).
    pub(super) fn kernel_uv(
        &self,
        g: &super::render::Group,
        b: &crate::AnyBackend,
    ) -> Result<Vec<Option<[DVec2; 3]>>, crate::Error> {
        let mut out = vec![None; g.samples.len()];
        let Some((o, Some(mesh))) = g.object.map(|o| (o, &self.meshes[o])) else {
            return Ok(out);
        };
        let placed = super::shapes::Placed::new(&self.file.objects[o], None);
        let cs = super::shapes::Rays::new(&self.file.camera).clip_space();
        let (at, hits): (Vec<usize>, Vec<KernelHit>) = g
            .samples
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                let tri = s.tri?;
                let (pixel, step) = (s.pixel, s.step);
                Some((i, KernelHit { pixel, tri, step }))
            })
            .unzip();
        let got = kernel_footprints(b, mesh, |p| placed.to_world(p), &cs, &hits)?;
        for (i, f) in at.into_iter().zip(got) {
            out[i] = f;
        }
        Ok(out)
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AnyBackend, Cpu};

    /// A quad tilted 60 degrees away from the camera (strong perspective: its far edge about
    /// half as wide on screen), its uv repeated twice: for every camera hit, the barycentric
    /// kernel's uv equals the ray's own (f64 ray-triangle barycentrics) within 1e-6 (the
    /// kernel's f32 clip coordinates: a few ulps of the ~2 uv units; 2.5e-7 seen), and its
    /// analytic derivatives equal the ray differentials' (Igehy's transfer, then least
    /// squares on the triangle's dp/du, dp/dv: an independent derivation) within 1e-5
    /// relative (the f32 vertices the kernel saw; 2.5e-7 seen), and central differences of the
    /// kernel's own uv a quarter pixel apart within 1e-3 relative (the rational function's
    /// curvature over the step, and f32 noise over 0.5 px; 2.1e-4 seen).
    #[test]
    fn kernel_uv_and_derivatives_match_the_ray_and_finite_differences() {
        let dir = std::env::temp_dir().join(format!("texsample-kernel-uv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("tilted.obj"),
            "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 2 0\nvt 2 2\nvt 0 2\n\
             f 1/1 2/2 3/3 4/4\n",
        )
        .unwrap();
        let scene = super::super::Scene::from_toml(
            r#"
            [camera]
            eye = [0.0, 0.0, -2.2]
            target = [0.0, 0.0, 0.0]
            fov_deg = 60.0
            width = 64
            height = 48
            [textures.c]
            kind = "checker"
            size = 64
            cells = 8
            [[objects]]
            shape = "mesh"
            path = "tilted.obj"
            rotate_deg = [60.0, 0.0, 0.0]
            material = { kind = "texture", texture = "c" }
            "#,
            &dir,
        )
        .unwrap();
        let cast = scene.cast(1, false);
        let g = cast.groups.iter().find(|g| g.object == Some(0)).unwrap();
        let b = AnyBackend::Cpu(Cpu::new());
        let got = scene.kernel_uv(g, &b).unwrap();
        let (mut uv_err, mut d_err, mut fd_err, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
        let mesh = scene.meshes[0].as_ref().unwrap();
        let placed = super::super::shapes::Placed::new(&scene.file.objects[0], None);
        let cs = super::super::shapes::Rays::new(&scene.file.camera).clip_space();
        for (s, k) in g.samples.iter().zip(&got) {
            let Some([uv, dx, dy]) = k else { continue };
            n += 1;
            uv_err = uv_err.max((*uv - s.uv).abs().max_element());
            let scale = s.duvdx.length().max(s.duvdy.length());
            let rel = ((*dx - s.duvdx).length().max((*dy - s.duvdy).length())) / scale;
            d_err = d_err.max(rel);
            let h = 0.25;
            let at = |p: DVec2| {
                let hit = KernelHit {
                    pixel: p,
                    tri: s.tri.unwrap(),
                    step: 1.0,
                };
                let r = kernel_footprints(&b, mesh, |q| placed.to_world(q), &cs, &[hit]);
                r.unwrap()[0].unwrap()[0]
            };
            let fx = (at(s.pixel + DVec2::X * h) - at(s.pixel - DVec2::X * h)) / (2.0 * h);
            let fy = (at(s.pixel + DVec2::Y * h) - at(s.pixel - DVec2::Y * h)) / (2.0 * h);
            fd_err = fd_err.max((fx - *dx).length().max((fy - *dy).length()) / scale);
        }
        println!(
            "kernel vs ray on {n} hits: uv {uv_err:.2e}, derivatives {d_err:.2e} relative; \
             vs central differences {fd_err:.2e} relative"
        );
        assert!(n > 500, "{n}");
        assert!(uv_err <= 1e-6 && d_err <= 1e-5 && fd_err <= 1e-3);
        std::fs::remove_dir_all(&dir).ok();
    }
}
