//! A checkerboard ground plane seen by a pinhole camera at grazing angles: one query per pixel
//! with its screen derivatives, and the supersampled f64 reference of each pixel's footprint
//! integral (the mean of the texture over the pixel's square, mapped onto the plane). Shared by
//! tests/all/sample2d_mip_scenes.rs and benches/sample2d_mip.rs (one place).
#![allow(dead_code)]

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use texsample::{GradQuery, Sampler, Texture2d};

/// The camera: at height 1 above the plane y = 0, looking along +z pitched down by `pitch_deg`;
/// the texture repeats every `1 / uv_per_unit` units of the plane.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    pub width: u32,
    pub height: u32,
    pub pitch_deg: f64,
    pub fov_deg: f64,
    pub uv_per_unit: f64,
}

/// A `size x size` r32float checkerboard of 0 and 1, checks `check` texels wide.
pub fn checkerboard(size: u32, check: u32) -> Texture2d {
    let v: Vec<f32> = (0..size * size)
        .map(|i| (((i % size) / check + (i / size) / check) % 2) as f32)
        .collect();
    Texture2d::from_r32f(size, size, &v).unwrap()
}

impl Plane {
    /// Texture coordinates where the ray through pixel position (x, y) (pixels, y down, (0, 0)
    /// the top-left corner) meets the plane; `None` for rays that miss it (the sky).
    pub fn uv(&self, x: f64, y: f64) -> Option<DVec2> {
        let (w, h) = (self.width as f64, self.height as f64);
        let t = (self.fov_deg.to_radians() * 0.5).tan();
        let (nx, ny) = ((2.0 * x / w - 1.0) * t * w / h, (1.0 - 2.0 * y / h) * t);
        let p = self.pitch_deg.to_radians();
        let forward = DVec3::new(0.0, -p.sin(), p.cos());
        let up = DVec3::new(0.0, p.cos(), p.sin());
        let d = forward + DVec3::X * nx + up * ny;
        if d.y >= -1e-9 {
            return None;
        }
        let s = 1.0 / -d.y;
        Some(DVec2::new(d.x * s, d.z * s) * self.uv_per_unit)
    }

    /// One query per pixel center that sees the plane, with derivatives per pixel (central
    /// differences of `uv` over 1e-3 pixel), and the pixel index of each.
    pub fn queries(&self) -> (Vec<usize>, Vec<GradQuery>) {
        let e = 1e-3;
        let mut px = Vec::new();
        let mut q = Vec::new();
        for y in 0..self.height {
            for x in 0..self.width {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let all = [
                    self.uv(cx, cy),
                    self.uv(cx + e, cy),
                    self.uv(cx - e, cy),
                    self.uv(cx, cy + e),
                    self.uv(cx, cy - e),
                ];
                let [Some(c), Some(xp), Some(xm), Some(yp), Some(ym)] = all else {
                    continue;
                };
                let f = |v: DVec2| v.as_vec2();
                px.push((y * self.width + x) as usize);
                q.push(GradQuery {
                    uv: f(c),
                    dx: f((xp - xm) / (2.0 * e)),
                    dy: f((yp - ym) / (2.0 * e)),
                });
            }
        }
        (px, q)
    }

    /// The reference of each pixel: the mean over `s x s` stratified positions in its square
    /// (the centers of an s x s grid) of the f64 bilinear reconstruction of `tex` under `sampler`.
    pub fn reference(
        &self,
        tex: &Texture2d,
        sampler: &Sampler,
        s: u32,
        pixels: &[usize],
    ) -> Vec<f64> {
        pixels
            .par_iter()
            .map(|&i| {
                let (x, y) = (
                    (i as u32 % self.width) as f64,
                    (i as u32 / self.width) as f64,
                );
                let mut acc = 0.0;
                let mut n = 0;
                for j in 0..s {
                    for k in 0..s {
                        let sx = x + (k as f64 + 0.5) / s as f64;
                        let sy = y + (j as f64 + 0.5) / s as f64;
                        if let Some(uv) = self.uv(sx, sy) {
                            acc += texsample::reference::sample_2d_uv(tex, sampler, uv).x;
                            n += 1;
                        }
                    }
                }
                acc / n.max(1) as f64
            })
            .collect()
    }

    /// The footprint's longer side in base texels of a `size`-texel texture.
    pub fn major_texels(q: &GradQuery, size: u32) -> f32 {
        (q.dx.length().max(q.dy.length())) * size as f32
    }
}
