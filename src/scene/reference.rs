//! The true image: `k x k` stratified sub-pixel paths a pixel, each material read through the
//! f64 reference at full precision, box-filtered over the pixel.

use super::footprint::{at_hit_local, sub_pixel, trace, RayDiff, Sample};
use super::render::{along, texture_matrix};
use super::shapes::{local_bounds, Rays};
use super::{Background, Image, Material, Scene};
use crate::reference::{cube_level_f64, sample_2d_uv, sample_3d_f64, sample_cube_f64};
use crate::{Error, Filter, Procedural, Sampler, Sampler3d, Wrap};
use glam::{DVec2, DVec3, DVec4, Vec3};
use rayon::prelude::*;

impl Scene {
    /// The reference image: `k x k` stratified sub-pixel rays a pixel (one point in each
    /// stratum, placed by a fixed hash: the same image on every run), each followed through
    /// mirrors as the render's and its material read in f64 at full precision: 2D textures
    /// bilinear on the base level (the file's texels, the material's wrap and matrix), sphere
    /// maps likewise at the exact sphere-map uv, stripes exactly (`sin(omega x) > 0` in f64),
    /// carved volumes trilinear on the base, cube environments bilinear and seamless on the
    /// base, rough reflections on the f64 prefiltered environment
    /// ([`crate::reference::prefilter_cube`]) at the roughness's lod; shaded in f64 and
    /// averaged (a box filter over the pixel). Cached: the same `k` again is free.
    ///
    /// How large a `k`: the planner takes [`REFERENCE_K`] (32: 1024 rays a pixel). The
    /// reference's error falls about as 1/k (stratified samples of a pixel that covers
    /// thousands of texels: the grazing plane's far pixels); at k = 16 the grazing plane's
    /// moved by 1e-2 RMS from k = 8, as much as a good 1-sample render's error, so 16 is too
    /// few to judge a 0.02 budget by (README's convergence table: k against 2k for every
    /// scene).
    pub fn render_reference(&self, k: u32) -> Result<Image, Error> {
        let k = k.clamp(1, 64);
        if let Some(img) = self.references.lock().expect("not poisoned").get(&k) {
            return Ok(img.clone());
        }
        let c = &self.file.camera;
        let rays = Rays::new(c);
        let placed = self.placed();
        let rough = self.rough_references();
        let kk = k * k;
        let pixels: Vec<Vec3> = (0..self.pixel_count())
            .into_par_iter()
            .map(|p| {
                let (x, y) = (p as u32 % c.width, p as u32 / c.width);
                let mut acc = DVec3::ZERO;
                for j in 0..kk {
                    let (sx, sy) = sub_pixel(x, y, j, k, true);
                    let ray = RayDiff::camera(&rays, sx, sy, 1.0 / k as f64);
                    let (object, s) = at_hit_local(0, &trace(&self.file.objects, &placed, ray));
                    acc += self.reference_color(object, &s, &rough);
                }
                (acc / kk as f64).as_vec3()
            })
            .collect();
        let img = self.image(pixels);
        self.references
            .lock()
            .expect("not poisoned")
            .insert(k, img.clone());
        Ok(img)
    }

    /// Every rough material's environment prefiltered in f64 (level sides and texels).
    fn rough_references(&self) -> std::collections::BTreeMap<String, Vec<(u32, Vec<DVec4>)>> {
        self.file
            .objects
            .iter()
            .filter_map(|o| match &o.material {
                Material::Rough { environment, .. } => Some(environment.clone()),
                _ => None,
            })
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .map(|e| {
                let levels = crate::reference::prefilter_cube(&self.textures.cubes[&e]);
                (e, levels)
            })
            .collect()
    }

    /// One sub-pixel path's shaded color in f64.
    fn reference_color(
        &self,
        object: Option<usize>,
        s: &Sample,
        rough: &std::collections::BTreeMap<String, Vec<(u32, Vec<DVec4>)>>,
    ) -> DVec3 {
        let none = glam::Vec4::ZERO;
        let env = |e: &String, d: DVec3| {
            sample_cube_f64(&self.textures.cubes[e], Filter::Linear, true, none, d)
        };
        let material = object.map(|o| &self.file.objects[o].material);
        let color = match material {
            None => match &self.file.background {
                Background::Color(c) => Vec3::from_array(*c).as_dvec3().extend(1.0),
                Background::Environment { environment } => env(environment, s.dir),
            },
            Some(Material::Mirror { environment }) => env(environment, s.dir),
            // A mesh's own material is a texture material once loaded: never seen here.
            Some(Material::Mesh) => DVec4::ZERO,
            Some(Material::Texture {
                texture,
                repeat,
                offset,
                rotate_deg,
                wrap,
                wrap_v,
                ..
            }) => {
                let wrap: Wrap = wrap.parse().unwrap_or(Wrap::Repeat);
                let wrap_v = wrap_v
                    .as_deref()
                    .map_or(wrap, |w| w.parse().unwrap_or(wrap));
                let m = texture_matrix(*repeat, *offset, *rotate_deg).as_dmat3();
                let uv = (m * s.uv.extend(1.0)).truncate();
                let sampler = Sampler::new(Filter::Linear, wrap).with_wrap_v(wrap_v);
                sample_2d_uv(&self.textures.flat[texture], &sampler, uv)
            }
            Some(Material::Spheremap { texture, reflect }) => {
                let rays = Rays::new(&self.file.camera);
                let uv = sphere_uv_f64(rays.to_eye(s.normal), reflect.then(|| rays.to_eye(s.dir)));
                let clamp = Sampler::new(Filter::Linear, Wrap::Clamp);
                sample_2d_uv(&self.textures.flat[texture], &clamp, uv)
            }
            Some(Material::Volume { texture }) => {
                let obj = &self.file.objects[object.expect("a material's object")];
                let (lo, hi) = local_bounds(
                    &obj.shape,
                    self.meshes[object.expect("an object")].as_deref(),
                );
                let t = DVec3::from_array(std::array::from_fn(|a| {
                    if hi[a] > lo[a] {
                        (s.local[a] - lo[a]) / (hi[a] - lo[a])
                    } else {
                        0.5
                    }
                }));
                let s3 = Sampler3d::new(Filter::Linear, Wrap::Clamp);
                sample_3d_f64(&self.textures.volumes[texture], &s3, t)
            }
            Some(Material::Stripes { omega, axis }) => {
                let p = Procedural::stripes(*omega, axis.parse().unwrap_or(crate::Along::X));
                let y = along(&p, s.local) * *omega as f64 / std::f64::consts::TAU;
                let f = y - y.floor();
                if f > 0.0 && f < 0.5 {
                    p.bright.as_dvec4()
                } else {
                    p.dark.as_dvec4()
                }
            }
            Some(Material::Rough {
                environment,
                roughness,
            }) => {
                let levels = &rough[environment];
                let d = s.dir - s.normal * (2.0 * s.dir.dot(s.normal));
                let lod = (*roughness as f64).clamp(0.0, 1.0) * (levels.len() - 1) as f64;
                let (l0, t) = (lod.floor() as usize, lod - lod.floor());
                let l1 = (l0 + 1).min(levels.len() - 1);
                let at = |l: usize| cube_level_f64(levels[l].0, &levels[l].1, d);
                at(l0) * (1.0 - t) + at(l1) * t
            }
        };
        let (lit, gray) = self.shading_of_object(object);
        let rgb = if gray {
            DVec3::splat(color.x)
        } else {
            color.truncate()
        };
        if lit {
            let l = DVec3::from_array(self.file.light.direction).normalize_or_zero();
            let amb = self.file.light.ambient;
            rgb * (amb + (1.0 - amb) * s.normal.dot(l).max(0.0))
        } else {
            rgb
        }
    }
}

/// [`crate::reference::sphere_uv`] at f64 unit vectors.
fn sphere_uv_f64(n: DVec3, view: Option<DVec3>) -> DVec2 {
    match view {
        None => DVec2::new((1.0 + n.x) / 2.0, (1.0 + n.y) / 2.0),
        Some(v) => {
            let r = v - 2.0 * n.dot(v) * n;
            let m = 2.0 * (r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0)).sqrt();
            if m == 0.0 {
                return DVec2::splat(0.5);
            }
            DVec2::new(r.x / m + 0.5, r.y / m + 0.5)
        }
    }
}

/// The sample count a pixel of the planner's reference, per axis: 32 x 32 (README: the
/// convergence of every shipped scene, k against 2k).
pub const REFERENCE_K: u32 = 32;
