//! Pixel footprints as ray differentials (Igehy, "Tracing Ray Differentials", SIGGRAPH 1999;
//! the form of pbrt-v4's `RayDifferential`): every ray carries the derivatives of its origin
//! and unit direction with respect to the pixel position x and y, transferred to the hit's
//! tangent plane and through mirror reflections with the analytic normal's derivative.
//!
//! Why differentials and not ray cones (Akenine-Möller et al. 2019/2021): a cone is one width,
//! isotropic, and a grazing plane's footprint is a long thin ellipse: the anisotropic lookups
//! need the two axes `(du/dx, dv/dx)`, `(du/dy, dv/dy)` that [`crate::GradQuery`] takes, which
//! differentials give and a cone does not. Their cost (six vectors a ray) is nothing beside the
//! lookups here.
//!
//! The rules, each with its source:
//! - camera: `D = d / |d|`, `d = f + r nx + u ny`: `dD/dx = (dd/dx - D (D . dd/dx)) / |d|`
//!   (Igehy eq. 11), origin fixed (pinhole);
//! - transfer to a hit at distance t with normal N: `dp = do + t dD + dt D`,
//!   `dt = -((do + t dD) . N) / (D . N)` (Igehy eq. 12: the offset ray meets the tangent plane);
//! - uv: the least-squares solution of `dp = dp/du du + dp/dv dv` (pbrt-v4
//!   `SurfaceInteraction::ComputeDifferentials`) with the shape's analytic tangents;
//! - mirror: `R = D - 2 (D . N) N`, `dR = dD - 2 ((D . N) dN + (dD . N + D . dN) N)`,
//!   `dN = (dN/dp) dp` from the analytic normal (Igehy eq. 14-15), origin differential `dp`.
//!
//! A footprint is per pixel (one pixel step); with k x k sub-pixel samples every derivative is
//! scaled by 1/k, the sub-pixel spacing.

use super::shapes::{cast, Hit, Placed, Rays};
use super::{Material, Object};
use glam::{DVec2, DVec3};

/// Mirror bounces a path follows at most; the last reflected ray then reads the environment.
pub(super) const MAX_BOUNCES: u32 = 4;

/// A ray with its differentials (unit direction).
#[derive(Clone, Copy, Debug)]
pub(super) struct RayDiff {
    pub o: DVec3,
    pub d: DVec3,
    pub dox: DVec3,
    pub doy: DVec3,
    pub ddx: DVec3,
    pub ddy: DVec3,
}

impl RayDiff {
    /// The camera ray through pixel position (x, y), its differentials scaled by `step` (1 a
    /// pixel; 1/k for k x k sub-pixel samples).
    pub(super) fn camera(rays: &Rays, x: f64, y: f64, step: f64) -> RayDiff {
        let (d, ddx, ddy) = rays.ray_differential(x, y);
        RayDiff {
            o: rays.eye(),
            d,
            dox: DVec3::ZERO,
            doy: DVec3::ZERO,
            ddx: ddx * step,
            ddy: ddy * step,
        }
    }
}

/// The footprint at a hit: the point's and the normal's derivatives, and the uv's.
#[derive(Clone, Copy, Debug)]
pub(super) struct HitFootprint {
    pub dpdx: DVec3,
    pub dpdy: DVec3,
    pub dndx: DVec3,
    pub dndy: DVec3,
    pub duvdx: DVec2,
    pub duvdy: DVec2,
}

/// Transfers the ray's differentials to its hit (Igehy eq. 12, then the least-squares uv).
pub(super) fn at_hit(ray: &RayDiff, hit: &Hit) -> HitFootprint {
    let n = hit.normal;
    let dn = ray.d.dot(n);
    let transfer = |dox: DVec3, ddx: DVec3| {
        let a = dox + ddx * hit.t;
        // A ray parallel to the surface has no finite footprint there: treat as none.
        if dn.abs() < 1e-12 {
            return DVec3::ZERO;
        }
        a - ray.d * (a.dot(n) / dn)
    };
    let dpdx = transfer(ray.dox, ray.ddx);
    let dpdy = transfer(ray.doy, ray.ddy);
    let normal_d = |dp: DVec3| {
        let j = hit.dndp * dp;
        j - n * n.dot(j)
    };
    HitFootprint {
        dpdx,
        dpdy,
        dndx: normal_d(dpdx),
        dndy: normal_d(dpdy),
        duvdx: uv_step(hit.dpdu, hit.dpdv, dpdx),
        duvdy: uv_step(hit.dpdu, hit.dpdv, dpdy),
    }
}

/// `(du, dv)` with `dp = dpdu du + dpdv dv` in the least-squares sense (zero where the
/// parametrization is degenerate, as at a sphere's pole).
pub(super) fn uv_step(dpdu: DVec3, dpdv: DVec3, dp: DVec3) -> DVec2 {
    let (a, b, c) = (dpdu.dot(dpdu), dpdu.dot(dpdv), dpdv.dot(dpdv));
    let det = a * c - b * b;
    if det.abs() <= 1e-300 || !det.is_finite() {
        return DVec2::ZERO;
    }
    let (pu, pv) = (dpdu.dot(dp), dpdv.dot(dp));
    DVec2::new((c * pu - b * pv) / det, (a * pv - b * pu) / det)
}

/// The mirror reflection of `d` about the unit normal `n`, with its differentials (Igehy eq.
/// 14-15): `dR = dD - 2 ((D . N) dN + (dD . N + D . dN) N)`.
pub(super) fn reflect(
    d: DVec3,
    n: DVec3,
    ddx: DVec3,
    ddy: DVec3,
    dnx: DVec3,
    dny: DVec3,
) -> [DVec3; 3] {
    let dn = d.dot(n);
    let r = d - n * (2.0 * dn);
    let dr = |dd: DVec3, dnn: DVec3| dd - (dnn * dn + n * (dd.dot(n) + d.dot(dnn))) * 2.0;
    [r, dr(ddx, dnx), dr(ddy, dny)]
}

/// One path's end as a material reads it: the sample's index (pixel * k^2 + sub-sample), the
/// hit's uv, object-space point and world normal with their pixel differentials, and the ray's
/// direction (arriving at the hit, or escaping) with its differentials.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Sample {
    pub index: usize,
    pub uv: DVec2,
    pub duvdx: DVec2,
    pub duvdy: DVec2,
    pub local: DVec3,
    pub dlocalx: DVec3,
    pub dlocaly: DVec3,
    pub normal: DVec3,
    pub dnx: DVec3,
    pub dny: DVec3,
    pub dir: DVec3,
    pub ddx: DVec3,
    pub ddy: DVec3,
    /// The sub-pixel position of the camera ray (pixels) and the sub-pixel spacing (1 / k),
    /// set by the render's cast.
    pub pixel: DVec2,
    pub step: f64,
    /// The mesh triangle the camera ray hit directly (none after a mirror bounce: the
    /// barycentric kernel's screen-space chain is the camera's).
    pub tri: Option<u32>,
}

/// The sample of path `index`'s end, and the object whose group shades it.
pub(super) fn at_hit_local(index: usize, end: &PathEnd) -> (Option<usize>, Sample) {
    let mut s = Sample {
        index,
        dir: end.ray.d,
        ddx: end.ray.ddx,
        ddy: end.ray.ddy,
        ..Default::default()
    };
    if let Some((h, fp)) = &end.hit {
        s.uv = h.uv;
        s.duvdx = fp.duvdx;
        s.duvdy = fp.duvdy;
        s.local = h.local;
        s.dlocalx = h.to_local * fp.dpdx;
        s.dlocaly = h.to_local * fp.dpdy;
        s.normal = h.normal;
        s.dnx = fp.dndx;
        s.dny = fp.dndy;
        s.tri = if end.bounces == 0 { h.tri } else { None };
    }
    (end.object, s)
}

/// Where a path ends: on an object whose material is not a mirror (`object`, with the hit and
/// its footprint and the ray that arrived), or escaping (`hit` none) after `object`'s mirror
/// (`object` the last mirror) or from the camera (`object` none: the background).
#[derive(Clone, Copy, Debug)]
pub(super) struct PathEnd {
    pub object: Option<usize>,
    pub hit: Option<(Hit, HitFootprint)>,
    pub ray: RayDiff,
    /// Mirror reflections on the way.
    pub bounces: u32,
}

/// Follows the camera ray through mirrors (at most [`MAX_BOUNCES`] reflections).
pub(super) fn trace(objects: &[Object], placed: &[Placed], mut ray: RayDiff) -> PathEnd {
    let mut last_mirror = None;
    for bounce in 0..=MAX_BOUNCES {
        let Some(hit) = cast(objects, placed, ray.o, ray.d) else {
            return PathEnd {
                object: last_mirror,
                hit: None,
                ray,
                bounces: bounce,
            };
        };
        let fp = at_hit(&ray, &hit);
        let mirror = matches!(objects[hit.object].material, Material::Mirror { .. });
        if !mirror {
            return PathEnd {
                object: Some(hit.object),
                hit: Some((hit, fp)),
                ray,
                bounces: bounce,
            };
        }
        let [r, drx, dry] = reflect(ray.d, hit.normal, ray.ddx, ray.ddy, fp.dndx, fp.dndy);
        last_mirror = Some(hit.object);
        // Leave the surface by a relative epsilon, so the reflected ray does not hit it again.
        let o = hit.point + hit.normal * (1e-9 * (1.0 + hit.point.length()));
        ray = RayDiff {
            o,
            d: r.normalize(),
            dox: fp.dpdx,
            doy: fp.dpdy,
            ddx: drx,
            ddy: dry,
        };
        if bounce == MAX_BOUNCES {
            break;
        }
    }
    PathEnd {
        object: last_mirror,
        hit: None,
        ray,
        bounces: MAX_BOUNCES + 1,
    }
}

/// The level of detail of a cube lookup of direction `d` with differentials `ddx`, `ddy` on
/// faces of `n` texels: `log2(rho)`, rho the longer of the face-coordinate steps in texels
/// (Vulkan's isotropic rule), the face's `s = (sc / |ma| + 1) / 2` differentiated:
/// `ds = (dsc |ma| - sc d|ma|) / (2 ma^2)`. The face is the one Vulkan's rule selects (ties to
/// z, then y, as the kernels).
pub(super) fn cube_lod(d: DVec3, ddx: DVec3, ddy: DVec3, n: u32) -> f64 {
    let a = d.abs();
    let (k, i, j) = if a.z >= a.x && a.z >= a.y {
        (2, 0, 1)
    } else if a.y >= a.x {
        (1, 0, 2)
    } else {
        (0, 2, 1)
    };
    let ma = d[k];
    if ma == 0.0 || !ma.is_finite() {
        return 0.0;
    }
    let step = |dd: DVec3| {
        let ds = (dd[i] * ma - d[i] * dd[k]) / (2.0 * ma * ma);
        let dt = (dd[j] * ma - d[j] * dd[k]) / (2.0 * ma * ma);
        DVec2::new(ds, dt).length()
    };
    let rho = step(ddx).max(step(ddy)) * n as f64;
    if rho > 0.0 && rho.is_finite() {
        rho.log2()
    } else {
        0.0
    }
}

/// The fraction of the stripes' bright phase (`sin(omega x) > 0`) over the footprint
/// `x0 + a A + b B`, `a, b` uniform in (-1/2, 1/2) (the pixel's parallelogram projected on the
/// axis): the exact box integral of the square wave. With `y = omega x / tau` (period 1) the
/// bright indicator is `1/2 + s(y)`, `s` of zero mean; its integral `F = y/2 + S` and twice
/// integrated `G = y^2/4 + T(frac y)` up to linear terms, `T` periodic, so the mean over the
/// parallelogram is `1/2 + (T(y++) - T(y+-) - T(y-+) + T(y--)) / (A B)` (periods), and
/// `1/2 + (S(y+) - S(y-)) / W` when `A B < 1e-10` (where the double difference loses its
/// digits); the point value when both are below 1e-9 periods.
pub(super) fn stripes_coverage(x0: f64, ax: f64, bx: f64, omega: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    // No point: the dark phase; no footprint: the point value.
    if !(x0 * omega).is_finite() {
        return 0.0;
    }
    let (ax, bx) = if (ax * omega).is_finite() && (bx * omega).is_finite() {
        (ax, bx)
    } else {
        (0.0, 0.0)
    };
    let (y, a, b) = (x0 * omega / tau, ax * omega / tau, bx * omega / tau);
    let frac = |y: f64| y - y.floor();
    // S(y) = min(f, 1/2) - f/2 - 1/8 (zero mean); T(f) = its integral from 0 (T(1) = 0).
    let s = |y: f64| {
        let f = frac(y);
        f.min(0.5) - 0.5 * f - 0.125
    };
    let t = |y: f64| {
        let f = frac(y);
        if f < 0.5 {
            f * f / 4.0 - f / 8.0
        } else {
            f / 2.0 - f * f / 4.0 - 0.125 - f / 8.0
        }
    };
    let (a, b) = (a.abs(), b.abs());
    let point = || {
        if frac(y) > 0.0 && frac(y) < 0.5 {
            1.0
        } else {
            0.0
        }
    };
    let (small, large) = (a.min(b), a.max(b));
    let v = if large < 1e-9 {
        point()
    } else if small * large < 1e-10 {
        0.5 + (s(y + large / 2.0) - s(y - large / 2.0)) / large
    } else {
        let (h, k) = (a / 2.0, b / 2.0);
        0.5 + (t(y + h + k) - t(y + h - k) - t(y - h + k) + t(y - h - k)) / (a * b)
    };
    v.clamp(0.0, 1.0)
}

/// Sub-pixel position `j` of `k x k` in pixel `(x, y)`: stratum centers, or (`jitter`) a fixed
/// hash's point in each stratum (stratified sampling, the same on every run).
pub(super) fn sub_pixel(x: u32, y: u32, j: u32, k: u32, jitter: bool) -> (f64, f64) {
    let (i, l) = (j % k, j / k);
    let (a, b) = if jitter {
        let h = |s: u64| {
            let mut z = s.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0xd1b5_4a32_d192_ed03;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let seed = ((y as u64) << 40) ^ ((x as u64) << 16) ^ j as u64;
        (h(2 * seed), h(2 * seed + 1))
    } else {
        (0.5, 0.5)
    };
    (
        x as f64 + (i as f64 + a) / k as f64,
        y as f64 + (l as f64 + b) / k as f64,
    )
}

/// The sphere-map uv of a sample and its pixel derivatives: by the eye-space normal
/// (`((1 + n.x) / 2, (1 + n.y) / 2)`), or (`reflect`) OpenGL's sphere map of the eye-space view
/// reflected about it (`r / m + 1/2`, `m = 2 |r + (0, 0, 1)|`), differentiated through the
/// normal's and the reflection's differentials.
pub(super) fn sphere_footprint(rays: &Rays, s: &Sample, reflect_view: bool) -> [DVec2; 3] {
    let (n, nx, ny) = (
        rays.to_eye(s.normal),
        rays.to_eye(s.dnx),
        rays.to_eye(s.dny),
    );
    if !reflect_view {
        let uv = |v: DVec3| DVec2::new(v.x, v.y) * 0.5;
        return [DVec2::splat(0.5) + uv(n), uv(nx), uv(ny)];
    }
    let (d, dx, dy) = (rays.to_eye(s.dir), rays.to_eye(s.ddx), rays.to_eye(s.ddy));
    let [r, rx, ry] = reflect(d, n, dx, dy, nx, ny);
    let q = r + DVec3::Z;
    let m = 2.0 * q.length();
    if m == 0.0 {
        return [DVec2::splat(0.5), DVec2::ZERO, DVec2::ZERO];
    }
    let step = |dr: DVec3| {
        let dm = 4.0 * q.dot(dr) / m;
        DVec2::new(
            (dr.x * m - r.x * dm) / (m * m),
            (dr.y * m - r.y * dm) / (m * m),
        )
    };
    [DVec2::new(r.x / m + 0.5, r.y / m + 0.5), step(rx), step(ry)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Camera, Shape};

    fn object(shape: Shape, material: Material) -> Object {
        // Planes tilted towards the camera (at -z, above), the rest turned every way.
        let plane = matches!(shape, Shape::Plane { .. });
        Object {
            shape,
            translate: [0.2, -0.1, 0.3],
            rotate_deg: if plane {
                [-35.0, 25.0, -10.0]
            } else {
                [20.0, 35.0, -10.0]
            },
            scale: 1.3,
            material,
        }
    }

    fn shapes() -> Vec<(&'static str, Shape)> {
        vec![
            ("sphere", Shape::Sphere { radius: 0.9 }),
            (
                "torus",
                Shape::Torus {
                    major: 0.8,
                    minor: 0.3,
                },
            ),
            ("plane", Shape::Plane { size: [3.0, 2.0] }),
            (
                "box",
                Shape::Box {
                    size: [1.0, 0.8, 1.2],
                },
            ),
        ]
    }

    fn camera() -> Rays {
        Rays::new(&Camera {
            eye: [0.3, 1.4, -3.5],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_deg: 45.0,
            width: 64,
            height: 48,
        })
    }

    /// Each shape's uv derivatives (ray differentials through the analytic tangents) against
    /// central differences of the f64 hit function (h = 1e-3 and 5e-4 pixel, Richardson-
    /// extrapolated: the h^2 terms cancel), away from silhouettes (|D . N| > 0.15), seams (the
    /// uv moved by less than 0.25) and edges (both neighbours' normals within 0.8 degrees).
    /// Tolerance 1e-4 of the derivative's size + 1e-9: the extrapolation's own error (below
    /// 1e-7 relative) and the torus's sphere-traced hit (1e-10 deep: a few 1e-6 relative at
    /// 5e-4 pixel) are below it.
    #[test]
    fn uv_derivatives_match_central_differences() {
        let rays = camera();
        let tex = Material::Stripes {
            omega: 1.0,
            axis: "x".into(),
        };
        for (name, shape) in shapes() {
            let objects = vec![object(shape, tex.clone())];
            let placed: Vec<Placed> = objects.iter().map(|o| Placed::new(o, None)).collect();
            let (mut checked, mut worst) = (0, 0.0f64);
            for py in 0..48 {
                for px in 0..64 {
                    let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
                    let ray = RayDiff::camera(&rays, x, y, 1.0);
                    let Some(hit) = cast(&objects, &placed, ray.o, ray.d) else {
                        continue;
                    };
                    if ray.d.dot(hit.normal).abs() < 0.15 {
                        continue;
                    }
                    let fp = at_hit(&ray, &hit);
                    let h = 1e-3;
                    let at = |x: f64, y: f64| {
                        let r = RayDiff::camera(&rays, x, y, 1.0);
                        cast(&objects, &placed, r.o, r.d)
                    };
                    for (axis, want) in [(0, fp.duvdx), (1, fp.duvdy)] {
                        // Central differences at h and h/2, Richardson-extrapolated (the h^2
                        // terms cancel).
                        let central = |h: f64| {
                            let (a, b) = if axis == 0 {
                                (at(x + h, y), at(x - h, y))
                            } else {
                                (at(x, y + h), at(x, y - h))
                            };
                            let (a, b) = (a?, b?);
                            let same = |n: DVec3| n.dot(hit.normal) >= 0.999_9;
                            let du = a.uv - b.uv;
                            (same(a.normal) && same(b.normal) && du.abs().max_element() <= 0.25)
                                .then(|| du / (2.0 * h))
                        };
                        let (Some(d1), Some(d2)) = (central(h), central(h / 2.0)) else {
                            continue;
                        };
                        let fd = (d2 * 4.0 - d1) / 3.0;
                        let err = (fd - want).length();
                        let tol = 1e-4 * want.length() + 1e-9;
                        worst = worst.max(err / tol);
                        assert!(
                            err <= tol,
                            "{name} ({px}, {py}) axis {axis}: {want} vs {fd}"
                        );
                        checked += 1;
                    }
                }
            }
            eprintln!("{name}: {checked} uv derivatives, worst {worst:.2e} of tolerance");
            assert!(checked > 300, "{name}: {checked}");
        }
    }

    /// The reflected direction's differential off a mirror sphere and torus against central
    /// differences of the reflected directions (1e-3 and 5e-4 pixel, Richardson-extrapolated),
    /// away from silhouettes. Tolerance 1e-4 of the derivative's size + 1e-9.
    #[test]
    fn reflected_differentials_match_central_differences() {
        let rays = camera();
        let mirror = Material::Mirror {
            environment: "env".into(),
        };
        for (name, shape) in shapes().into_iter().take(2) {
            let objects = vec![object(shape, mirror.clone())];
            let placed: Vec<Placed> = objects.iter().map(|o| Placed::new(o, None)).collect();
            let reflected = |x: f64, y: f64| {
                let r = RayDiff::camera(&rays, x, y, 1.0);
                let hit = cast(&objects, &placed, r.o, r.d)?;
                let fp = at_hit(&r, &hit);
                Some((
                    hit,
                    reflect(r.d, hit.normal, r.ddx, r.ddy, fp.dndx, fp.dndy),
                ))
            };
            let (mut checked, mut worst) = (0, 0.0f64);
            for py in 0..48 {
                for px in 0..64 {
                    let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
                    let Some((hit, [r, rx, ry])) = reflected(x, y) else {
                        continue;
                    };
                    let d = RayDiff::camera(&rays, x, y, 1.0).d;
                    if d.dot(hit.normal).abs() < 0.15 {
                        continue;
                    }
                    let h = 1e-3;
                    for (axis, want) in [(0, rx), (1, ry)] {
                        // Richardson-extrapolated central differences, as for the uv.
                        let central = |h: f64| {
                            let (a, b) = if axis == 0 {
                                (reflected(x + h, y), reflected(x - h, y))
                            } else {
                                (reflected(x, y + h), reflected(x, y - h))
                            };
                            let ((_, [a, ..]), (_, [b, ..])) = (a?, b?);
                            Some((a - b) / (2.0 * h))
                        };
                        let (Some(d1), Some(d2)) = (central(h), central(h / 2.0)) else {
                            continue;
                        };
                        let fd = (d2 * 4.0 - d1) / 3.0;
                        let err = (fd - want).length();
                        let tol = 1e-4 * want.length() + 1e-9;
                        worst = worst.max(err / tol);
                        assert!(err <= tol, "{name} ({px}, {py}): {want} vs {fd} (r {r})");
                        checked += 1;
                    }
                }
            }
            eprintln!("{name}: {checked} reflected differentials, worst {worst:.2e} of tolerance");
            assert!(checked > 300, "{name}: {checked}");
        }
    }

    /// The closed-form coverage against the mean of a fine grid over the parallelogram.
    #[test]
    fn stripes_coverage_is_the_box_integral() {
        let omega = 40.0;
        let tau = std::f64::consts::TAU;
        let bright = |x: f64| ((x * omega / tau).rem_euclid(1.0) < 0.5) as u32 as f64;
        let mut worst = 0.0f64;
        for (x0, a, b) in [
            (0.013, 0.05, 0.02),
            (0.3, 0.4, -0.1),
            (-1.7, 0.001, 0.3),
            (2.0, 0.0, 0.07),
            (0.9, 0.2, 0.2),
            (5.1, 1e-4, 2e-4),
        ] {
            let k = 2000;
            let mut acc = 0.0;
            for i in 0..k {
                for j in 0..k {
                    let (u, v) = (
                        (i as f64 + 0.5) / k as f64 - 0.5,
                        (j as f64 + 0.5) / k as f64 - 0.5,
                    );
                    acc += bright(x0 + u * a + v * b);
                }
            }
            let grid = acc / (k * k) as f64;
            let got = stripes_coverage(x0, a, b, omega);
            worst = worst.max((got - grid).abs());
            assert!(
                (got - grid).abs() < 2e-3,
                "{x0} {a} {b}: {got} vs grid {grid}"
            );
        }
        eprintln!("stripes coverage vs a 2000^2 grid: worst {worst:.2e} (grid error ~1/2000)");
    }
}
