//! The lecture's brick torus (a tilable brick texture glued into a cylinder, then a torus), ray
//! traced in f64: one query per pixel with its screen derivatives, and the supersampled f64
//! render of each pixel (the mean of the texture's bilinear reconstruction over s x s positions
//! in the pixel's square). Shared by tests/all/sample2d_mip_scenes.rs and examples/04_mipmaps.rs (one place).
#![allow(dead_code)]

use glam::{DVec2, DVec3, DVec4};
use rayon::prelude::*;
use texsample::{GradQuery, Sampler, Texture2d};

/// The lecture's brick wall (`size x size` rgba8, tileable): the scene module's, one place.
pub fn bricks(size: u32) -> Texture2d {
    texsample::scene::bricks(size)
}

/// A torus around the y axis (tube radius `minor` at distance `major`), the texture repeated
/// `repeats` times around the ring and around the tube, seen by a pinhole camera.
#[derive(Clone, Copy, Debug)]
pub struct Torus {
    pub width: u32,
    pub height: u32,
    pub major: f64,
    pub minor: f64,
    pub repeats: [f64; 2],
    pub eye: DVec3,
    pub target: DVec3,
    pub fov_deg: f64,
}

impl Torus {
    /// The lecture's scene: the ring seen from above at a slant, its far side at grazing angles.
    pub fn seed(width: u32, height: u32) -> Self {
        Torus {
            width,
            height,
            major: 1.0,
            minor: 0.35,
            repeats: [6.0, 2.0],
            eye: DVec3::new(0.0, 0.9, -2.5),
            target: DVec3::new(0.0, -0.15, 0.3),
            fov_deg: 47.0,
        }
    }

    fn sdf(&self, p: DVec3) -> f64 {
        DVec2::new(DVec2::new(p.x, p.z).length() - self.major, p.y).length() - self.minor
    }

    /// The ray through pixel position (x, y) (pixels, y down).
    fn ray(&self, x: f64, y: f64) -> DVec3 {
        let (w, h) = (self.width as f64, self.height as f64);
        let t = (self.fov_deg.to_radians() * 0.5).tan();
        let f = (self.target - self.eye).normalize();
        let r = f.cross(DVec3::Y).normalize() * -1.0;
        let u = r.cross(f) * -1.0;
        let (nx, ny) = ((2.0 * x / w - 1.0) * t * w / h, (1.0 - 2.0 * y / h) * t);
        (f + r * nx + u * ny).normalize()
    }

    /// Where the ray through (x, y) first meets the torus (sphere tracing to 1e-10), if it does.
    fn hit(&self, x: f64, y: f64) -> Option<DVec3> {
        let d = self.ray(x, y);
        let mut t = 0.0;
        for _ in 0..400 {
            let p = self.eye + d * t;
            let s = self.sdf(p);
            if s < 1e-10 {
                return Some(p);
            }
            t += s;
            if t > 20.0 {
                return None;
            }
        }
        None
    }

    /// Texture coordinates at the hit of the ray through (x, y): around the ring (u) and around
    /// the tube (v), each in [0, repeats).
    pub fn uv(&self, x: f64, y: f64) -> Option<DVec2> {
        let p = self.hit(x, y)?;
        let tau = std::f64::consts::TAU;
        let a = p.z.atan2(p.x) / tau + 0.5;
        let q = DVec2::new(DVec2::new(p.x, p.z).length() - self.major, p.y);
        let b = q.y.atan2(q.x) / tau + 0.5;
        Some(DVec2::new(a * self.repeats[0], b * self.repeats[1]))
    }

    /// One query per pixel center whose ray and its four neighbours at 1e-3 pixel hit the
    /// torus, with central-difference derivatives (differences taken across the seam of each
    /// repeat period), and each one's pixel index.
    pub fn queries(&self) -> (Vec<usize>, Vec<GradQuery>) {
        let e = 1e-3;
        let period = |d: f64, p: f64| d - p * (d / p).round();
        let diff = |a: DVec2, b: DVec2| {
            let d = a - b;
            DVec2::new(period(d.x, self.repeats[0]), period(d.y, self.repeats[1])) / (2.0 * e)
        };
        let all: Vec<Option<(usize, GradQuery)>> = (0..self.width * self.height)
            .into_par_iter()
            .map(|i| {
                let (cx, cy) = ((i % self.width) as f64 + 0.5, (i / self.width) as f64 + 0.5);
                let c = self.uv(cx, cy)?;
                let (xp, xm) = (self.uv(cx + e, cy)?, self.uv(cx - e, cy)?);
                let (yp, ym) = (self.uv(cx, cy + e)?, self.uv(cx, cy - e)?);
                Some((
                    i as usize,
                    GradQuery {
                        uv: c.as_vec2(),
                        dx: diff(xp, xm).as_vec2(),
                        dy: diff(yp, ym).as_vec2(),
                    },
                ))
            })
            .collect();
        all.into_iter().flatten().unzip()
    }

    /// Per pixel: the mean over `s x s` positions in its square (an s x s grid's centers) of
    /// the f64 bilinear reconstruction of `tex` under `sampler`, and whether every position hit
    /// the torus (silhouette pixels mix in the background and say false).
    pub fn reference(
        &self,
        tex: &Texture2d,
        sampler: &Sampler,
        s: u32,
        pixels: &[usize],
    ) -> Vec<(DVec4, bool)> {
        pixels
            .par_iter()
            .map(|&i| {
                let (x, y) = (
                    (i as u32 % self.width) as f64,
                    (i as u32 / self.width) as f64,
                );
                let (mut acc, mut all) = (DVec4::ZERO, true);
                for j in 0..s {
                    for k in 0..s {
                        let sx = x + (k as f64 + 0.5) / s as f64;
                        let sy = y + (j as f64 + 0.5) / s as f64;
                        match self.uv(sx, sy) {
                            Some(uv) => acc += texsample::reference::sample_2d_uv(tex, sampler, uv),
                            None => all = false,
                        }
                    }
                }
                (acc / (s * s) as f64, all)
            })
            .collect()
    }
}
