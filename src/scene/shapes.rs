//! Ray casting against the scene's analytic shapes, in f64: hit point, normal and uv in object
//! space, then the world.

use super::mesh::Mesh;
use super::surface::{ClipSpace, LocalHit};
use super::{Camera, Object, Shape};
use glam::{DMat3, DVec2, DVec3};
use std::sync::Arc;

/// Where a ray first meets an object.
#[derive(Clone, Copy, Debug)]
pub(super) struct Hit {
    /// Distance along the (unit) world ray.
    pub t: f64,
    /// Which object.
    pub object: usize,
    /// The point in object space (before scale, rotation, translation).
    pub local: DVec3,
    /// Unit world normal, facing the ray.
    pub normal: DVec3,
    /// The shape's uv in [0, 1]^2.
    pub uv: DVec2,
    /// The world hit point.
    pub point: DVec3,
    /// World `dp/du`, `dp/dv` of the shape's uv parametrization at the hit.
    pub dpdu: DVec3,
    pub dpdv: DVec3,
    /// World derivative of the (ray-facing) unit normal with respect to the world point, for
    /// displacements along the surface: `dn = dndp * dp` (zero on planes and boxes).
    pub dndp: DMat3,
    /// Object space from world space, for displacements: `d local = to_local * d world`.
    pub to_local: DMat3,
    /// The mesh triangle hit (meshes only).
    pub tri: Option<u32>,
}

/// An object's placement: world = translate + scale * R * local; and its mesh, if a mesh.
pub(super) struct Placed {
    rot: DMat3,
    translate: DVec3,
    scale: f64,
    pub mesh: Option<Arc<Mesh>>,
}

impl Placed {
    pub(super) fn new(o: &Object, mesh: Option<Arc<Mesh>>) -> Self {
        let [x, y, z] = o.rotate_deg.map(f64::to_radians);
        Placed {
            rot: DMat3::from_rotation_z(z) * DMat3::from_rotation_y(y) * DMat3::from_rotation_x(x),
            translate: DVec3::from_array(o.translate),
            scale: o.scale,
            mesh,
        }
    }

    /// The world point of an object-space point.
    pub(super) fn to_world(&self, p: DVec3) -> DVec3 {
        self.translate + self.rot * p * self.scale
    }
}

/// The shape's box in object space (the carving bounds).
pub(super) fn local_bounds(s: &Shape, mesh: Option<&Mesh>) -> (DVec3, DVec3) {
    let h = match *s {
        Shape::Mesh { .. } => return mesh.map_or((DVec3::ZERO, DVec3::ZERO), Mesh::local_bounds),
        Shape::Sphere { radius } => DVec3::splat(radius),
        Shape::Torus { major, minor } => DVec3::new(major + minor, minor, major + minor),
        Shape::Plane { size } => DVec3::new(size[0] / 2.0, 0.0, size[1] / 2.0),
        Shape::Box { size } => DVec3::from_array(size) / 2.0,
    };
    (-h, h)
}

/// The local hit: distance, unit normal, uv and the surface's derivatives (object space).
pub(super) fn intersect_local(
    s: &Shape,
    mesh: Option<&Mesh>,
    o: DVec3,
    d: DVec3,
) -> Option<LocalHit> {
    let tau = std::f64::consts::TAU;
    match *s {
        Shape::Mesh { .. } => mesh?.intersect(o, d),
        Shape::Sphere { radius } => {
            let b = o.dot(d);
            let c = o.dot(o) - radius * radius;
            let disc = b * b - c;
            if disc < 0.0 {
                return None;
            }
            let sq = disc.sqrt();
            let t = if -b - sq > 1e-9 { -b - sq } else { -b + sq };
            if t <= 1e-9 {
                return None;
            }
            let p = o + d * t;
            let n = p / radius;
            let uv = DVec2::new(
                n.z.atan2(n.x) / tau + 0.5,
                n.y.clamp(-1.0, 1.0).acos() / std::f64::consts::PI,
            );
            // p = r (sin th cos ph, cos th, sin th sin ph), ph = tau (u - 1/2), th = pi v.
            let (ph, th) = (tau * (uv.x - 0.5), std::f64::consts::PI * uv.y);
            let dpdu = tau * radius * th.sin() * DVec3::new(-ph.sin(), 0.0, ph.cos());
            let dpdv = std::f64::consts::PI
                * radius
                * DVec3::new(th.cos() * ph.cos(), -th.sin(), th.cos() * ph.sin());
            Some(LocalHit {
                t,
                normal: n,
                uv,
                dpdu,
                dpdv,
                dndp: DMat3::from_diagonal(DVec3::splat(1.0 / radius)),
                tri: None,
            })
        }
        Shape::Torus { major, minor } => {
            let sdf =
                |p: DVec3| DVec2::new(DVec2::new(p.x, p.z).length() - major, p.y).length() - minor;
            // Start where the ray enters the bounding sphere, sphere-trace to 1e-10.
            let rb = major + minor;
            let b = o.dot(d);
            let disc = b * b - (o.dot(o) - rb * rb);
            if disc < 0.0 {
                return None;
            }
            let mut t = (-b - disc.sqrt()).max(0.0);
            let t_end = -b + disc.sqrt();
            for _ in 0..500 {
                let p = o + d * t;
                let s = sdf(p);
                if s < 1e-10 {
                    let ring = DVec2::new(p.x, p.z);
                    let c = if ring.length() > 0.0 {
                        ring.normalize() * major
                    } else {
                        DVec2::ZERO
                    };
                    let n = (p - DVec3::new(c.x, 0.0, c.y)).normalize_or_zero();
                    let q = DVec2::new(ring.length() - major, p.y);
                    let uv = DVec2::new(p.z.atan2(p.x) / tau + 0.5, q.y.atan2(q.x) / tau + 0.5);
                    // p = ((R + r cos ps) cos ph, r sin ps, (R + r cos ps) sin ph),
                    // ph = tau (u - 1/2), ps = tau (v - 1/2).
                    let (ph, ps) = (tau * (uv.x - 0.5), tau * (uv.y - 0.5));
                    let rho = major + minor * ps.cos();
                    let dpdu = tau * rho * DVec3::new(-ph.sin(), 0.0, ph.cos());
                    let dpdv = tau
                        * minor
                        * DVec3::new(-ps.sin() * ph.cos(), ps.cos(), -ps.sin() * ph.sin());
                    // n(p) = (p - R rhat(p)) / r, rhat = (x, 0, z) / |(x, z)|:
                    // dn/dp = (I - R (P_xz - rhat rhat^T) / |(x, z)|) / r.
                    let len = ring.length();
                    let dndp = if len > 0.0 {
                        let rh = DVec3::new(p.x / len, 0.0, p.z / len);
                        let pxz = DMat3::from_diagonal(DVec3::new(1.0, 0.0, 1.0));
                        let outer = DMat3::from_cols(rh * rh.x, rh * rh.y, rh * rh.z);
                        (DMat3::IDENTITY - (pxz - outer) * (major / len)) * (1.0 / minor)
                    } else {
                        DMat3::ZERO
                    };
                    return Some(LocalHit {
                        t,
                        normal: n,
                        uv,
                        dpdu,
                        dpdv,
                        dndp,
                        tri: None,
                    });
                }
                t += s;
                if t > t_end {
                    return None;
                }
            }
            None
        }
        Shape::Plane { size } => {
            if d.y.abs() < 1e-300 {
                return None;
            }
            let t = -o.y / d.y;
            let p = o + d * t;
            let (hx, hz) = (size[0] / 2.0, size[1] / 2.0);
            if t <= 1e-9 || p.x.abs() > hx || p.z.abs() > hz {
                return None;
            }
            let uv = DVec2::new(p.x / size[0] + 0.5, p.z / size[1] + 0.5);
            Some(LocalHit {
                t,
                normal: DVec3::Y,
                uv,
                dpdu: DVec3::X * size[0],
                dpdv: DVec3::Z * size[1],
                dndp: DMat3::ZERO,
                tri: None,
            })
        }
        Shape::Box { size } => {
            let h = DVec3::from_array(size) / 2.0;
            let inv = d.recip();
            let (t0, t1) = ((-h - o) * inv, (h - o) * inv);
            let (lo, hi) = (t0.min(t1), t0.max(t1));
            let (near, far) = (lo.max_element(), hi.min_element());
            if near > far || far <= 1e-9 {
                return None;
            }
            let t = if near > 1e-9 { near } else { far };
            let p = o + d * t;
            // The face: the axis where the point is closest to the box's side.
            let r = (p.abs() / h).to_array();
            let axis = (0..3).max_by(|&a, &b| r[a].total_cmp(&r[b])).unwrap_or(0);
            let mut n = DVec3::ZERO;
            n[axis] = p[axis].signum();
            let (a, b) = match axis {
                0 => (2, 1),
                1 => (0, 2),
                _ => (0, 1),
            };
            let uv = DVec2::new(p[a] / size[a] + 0.5, p[b] / size[b] + 0.5);
            let (mut dpdu, mut dpdv) = (DVec3::ZERO, DVec3::ZERO);
            dpdu[a] = size[a];
            dpdv[b] = size[b];
            Some(LocalHit {
                t,
                normal: n,
                uv,
                dpdu,
                dpdv,
                dndp: DMat3::ZERO,
                tri: None,
            })
        }
    }
}

/// The nearest hit of the ray `o + t d` (d unit) over every object.
pub(super) fn cast(objects: &[Object], placed: &[Placed], o: DVec3, d: DVec3) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (i, (obj, p)) in objects.iter().zip(placed).enumerate() {
        let inv = p.rot.transpose();
        let lo = inv * (o - p.translate) / p.scale;
        let ld = inv * d;
        // A degenerate placement (scale 0 or not finite) has no surface to hit.
        if !(p.scale.is_finite() && p.scale > 0.0) {
            continue;
        }
        let Some(h) = intersect_local(&obj.shape, p.mesh.as_deref(), lo, ld) else {
            continue;
        };
        let t_world = h.t * p.scale;
        if !t_world.is_finite() {
            continue;
        }
        if best.as_ref().is_some_and(|b| b.t <= t_world) {
            continue;
        }
        let mut normal = (p.rot * h.normal).normalize();
        // World dn/dp = R (dn/dp local) R^T / scale; flipped with the normal.
        let mut dndp = p.rot * h.dndp * inv * (1.0 / p.scale);
        if normal.dot(d) > 0.0 {
            normal = -normal;
            dndp = -dndp;
        }
        best = Some(Hit {
            t: t_world,
            object: i,
            local: lo + ld * h.t,
            normal,
            uv: h.uv,
            point: o + d * t_world,
            dpdu: p.rot * h.dpdu * p.scale,
            dpdv: p.rot * h.dpdv * p.scale,
            dndp,
            to_local: inv * (1.0 / p.scale),
            tri: h.tri,
        });
    }
    best
}

/// The camera's frame: the unit ray through pixel position (x, y) (pixels, y down).
pub(super) struct Rays {
    eye: DVec3,
    f: DVec3,
    r: DVec3,
    u: DVec3,
    t: f64,
    w: f64,
    h: f64,
}

impl Rays {
    pub(super) fn new(c: &Camera) -> Self {
        let eye = DVec3::from_array(c.eye);
        let f = (DVec3::from_array(c.target) - eye).normalize();
        let r = f.cross(DVec3::from_array(c.up)).normalize();
        let u = r.cross(f);
        Rays {
            eye,
            f,
            r,
            u,
            t: (c.fov_deg.to_radians() * 0.5).tan(),
            w: c.width as f64,
            h: c.height as f64,
        }
    }

    pub(super) fn eye(&self) -> DVec3 {
        self.eye
    }

    fn unnormalized(&self, x: f64, y: f64) -> DVec3 {
        let nx = (2.0 * x / self.w - 1.0) * self.t * self.w / self.h;
        let ny = (1.0 - 2.0 * y / self.h) * self.t;
        self.f + self.r * nx + self.u * ny
    }

    /// The unit ray through (x, y) and its derivatives with respect to x and y (one pixel),
    /// from the unnormalized `d = f + r nx + u ny`: `d(d/|d|) = (dd - D (D . dd)) / |d|`.
    pub(super) fn ray_differential(&self, x: f64, y: f64) -> (DVec3, DVec3, DVec3) {
        let d = self.unnormalized(x, y);
        let len = d.length();
        let unit = d / len;
        let ddx = self.r * (2.0 * self.t / self.h);
        let ddy = self.u * (-2.0 * self.t / self.h);
        let project = |dd: DVec3| (dd - unit * unit.dot(dd)) / len;
        (unit, project(ddx), project(ddy))
    }

    /// The camera as the barycentric kernel's clip space.
    pub(super) fn clip_space(&self) -> ClipSpace {
        ClipSpace {
            eye: self.eye,
            f: self.f,
            r: self.r,
            u: self.u,
            ty: self.t,
            tx: self.t * self.w / self.h,
            viewport: crate::Viewport {
                width: self.w as f32,
                height: self.h as f32,
            },
        }
    }

    /// A world direction in eye space (x right, y up, z towards the viewer), for sphere maps.
    pub(super) fn to_eye(&self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.r), v.dot(self.u), -v.dot(self.f))
    }
}
