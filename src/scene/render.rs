//! Rendering a scene: paths on the CPU (f64, with ray differentials, through mirrors), one bulk
//! lookup a material by footprint, shading.

use super::footprint::{
    at_hit_local, cube_lod, reflect, sphere_footprint, stripes_coverage, sub_pixel, trace, RayDiff,
    Sample,
};
use super::shapes::{local_bounds, Placed, Rays};
use super::{Background, Material, Scene};
use crate::plan::{cube_to, stored_texture, BackendKind, Kind as _, Variant};
use crate::prelude::*;
use crate::{
    AnyBackend, Bounds, Error, Filter, Format, GradQuery, MipChainCube, MipQueries, MipSampler,
    Procedural, Sampler, Sampler3d, TextureCube, Wrap,
};
use glam::{DVec2, DVec3, Mat3, Vec2, Vec3, Vec4};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// The samples one material shades: `object` `None` is the background; a mirror object's group
/// holds the reflections off it that escaped to its environment.
pub(super) struct Group {
    pub object: Option<usize>,
    pub samples: Vec<Sample>,
}

/// The samples of one render: `k x k` a pixel, grouped by the material that shades them.
pub(super) struct Cast {
    pub k: u32,
    pub groups: Vec<Group>,
}

/// What one lookup of a group gave: colors, the seconds of each timed run (none untimed) and
/// the bytes stored.
pub(super) struct Looked {
    pub colors: Vec<Vec4>,
    pub runs: Vec<f64>,
    pub bytes: u64,
}

/// The fewest lookups a timing runs: smaller groups are timed on their samples repeated.
pub(super) const MIN_TIMED: usize = 1 << 16;

/// One timing of the scene's: after a warm-up, at least 3 runs and on until 5 ms have passed
/// (at most 100), every run's seconds. The planner times every candidate in several rounds,
/// interleaved, the fastest run of each round (see `planning.rs`).
pub(super) fn timed(mut f: impl FnMut() -> Result<(), Error>) -> Result<Vec<f64>, Error> {
    f()?;
    let (start, mut runs) = (Instant::now(), Vec::new());
    while runs.len() < 3 || (start.elapsed() < Duration::from_millis(5) && runs.len() < 100) {
        let t = Instant::now();
        f()?;
        runs.push(t.elapsed().as_secs_f64());
    }
    Ok(runs)
}

impl Scene {
    /// Renders at one sample a pixel with footprints: 2D and sphere-map materials trilinear
    /// with up to 16 anisotropic taps from their uv derivatives, cube environments (mirrors,
    /// the background) trilinear on their mip chain at the lod of the reflected direction's
    /// spread, rough reflections at the larger of the roughness's lod and the footprint's,
    /// stripes box-filtered over the footprint (exact), carved volumes trilinear on the base
    /// (see the [module](super) documentation for every rule). Textures at their stored
    /// precision (rgba8 stays rgba8), 24-bit weights, on `backend`.
    pub fn render(&self, backend: &AnyBackend) -> Result<Image, Error> {
        self.render_samples(backend, 1)
    }

    /// [`Scene::render`] with `k x k` samples a pixel (stratum centers), box-filtered.
    pub fn render_samples(&self, backend: &AnyBackend, k: u32) -> Result<Image, Error> {
        let cast = self.cast(k.clamp(1, 64), false);
        let mut sum = vec![Vec3::ZERO; self.pixel_count()];
        for g in &cast.groups {
            let v = self.default_variant(g, backend);
            let looked = self.lookup(g, v.as_ref(), backend, false)?;
            self.accumulate(g, &looked.colors, cast.k, &mut sum);
        }
        Ok(self.image(sum))
    }

    /// Adds each sample's shaded color, over k^2, to its pixel.
    pub(super) fn accumulate(&self, g: &Group, colors: &[Vec4], k: u32, sum: &mut [Vec3]) {
        let kk = (k * k) as usize;
        for (s, c) in g.samples.iter().zip(self.shade(g, colors)) {
            sum[s.index / kk] += c / kk as f32;
        }
    }

    pub(super) fn pixel_count(&self) -> usize {
        self.file.camera.width as usize * self.file.camera.height as usize
    }

    pub(super) fn image(&self, pixels: Vec<Vec3>) -> Image {
        Image {
            width: self.file.camera.width,
            height: self.file.camera.height,
            pixels,
        }
    }

    /// `k x k` paths a pixel, grouped by the material that shades their end.
    pub(super) fn cast(&self, k: u32, jitter: bool) -> Cast {
        let c = &self.file.camera;
        let rays = Rays::new(c);
        let placed = self.placed();
        let kk = (k * k) as usize;
        let ends: Vec<_> = (0..self.pixel_count() * kk)
            .into_par_iter()
            .map(|i| {
                let p = i / kk;
                let (x, y) = sub_pixel(
                    p as u32 % c.width,
                    p as u32 / c.width,
                    (i % kk) as u32,
                    k,
                    jitter,
                );
                let ray = RayDiff::camera(&rays, x, y, 1.0 / k as f64);
                let (object, mut s) = at_hit_local(i, &trace(&self.file.objects, &placed, ray));
                (s.pixel, s.step) = (DVec2::new(x, y), 1.0 / k as f64);
                (object, s)
            })
            .collect();
        let mut groups: Vec<Group> = (0..self.file.objects.len())
            .map(Some)
            .chain(std::iter::once(None))
            .map(|object| Group {
                object,
                samples: Vec::new(),
            })
            .collect();
        let bg = groups.len() - 1;
        for (object, s) in ends {
            groups[object.unwrap_or(bg)].samples.push(s);
        }
        groups.retain(|g| !g.samples.is_empty());
        Cast { k, groups }
    }

    pub(super) fn material(&self, g: &Group) -> Option<&Material> {
        g.object.map(|o| &self.file.objects[o].material)
    }

    /// The environment a group's escaping samples read: the mirror's, or the background's.
    fn environment(&self, g: &Group) -> Option<&String> {
        match (self.material(g), &self.file.background) {
            (Some(Material::Mirror { environment }), _) => Some(environment),
            (None, Background::Environment { environment }) => Some(environment),
            _ => None,
        }
    }

    /// The default lookup of a group (`None`: nothing stored to vary: stripes, a color).
    pub(super) fn default_variant(&self, g: &Group, b: &AnyBackend) -> Option<Variant> {
        let backend = BackendKind::from(b);
        // Bilinear, 24-bit weights, level 0; seamless only where it means something (cubes).
        let mut v = Variant {
            backend,
            seamless: false,
            ..Variant::truth(Format::Rgba32Float)
        };
        match self.material(g) {
            Some(Material::Texture {
                texture,
                filter,
                max_aniso,
                ..
            }) => {
                use super::FilterChoice as F;
                v.format = self.textures.flat[texture].format();
                (v.filter, v.mip_filter, v.max_aniso) = match filter {
                    Some(F::Nearest) => (Filter::Nearest, None, 1),
                    Some(F::Linear) => (Filter::Linear, None, 1),
                    Some(F::Trilinear) => (Filter::Linear, Some(Filter::Linear), 1),
                    Some(F::Aniso) => (Filter::Linear, Some(Filter::Linear), *max_aniso),
                    None => (Filter::Linear, Some(Filter::Linear), 16),
                };
            }
            Some(Material::Spheremap { texture, .. }) => {
                v.format = self.textures.flat[texture].format();
                v.mip_filter = Some(Filter::Linear);
                v.max_aniso = 16;
            }
            Some(Material::Volume { .. }) => {}
            Some(Material::Stripes { .. } | Material::Mesh) => return None,
            Some(Material::Rough { .. }) => {
                v.seamless = true;
                v.mip_filter = Some(Filter::Linear);
            }
            Some(Material::Mirror { .. }) | None => {
                self.environment(g)?;
                v.seamless = true;
                v.mip_filter = Some(Filter::Linear);
            }
        }
        Some(v)
    }

    /// The 2D queries of a texture or sphere-map group: uv with its pixel derivatives, and the
    /// sampler (the material's wrap and matrix; sphere maps clamp).
    /// On a mesh, the camera's hits take their uv and its derivatives from the barycentric
    /// kernel on `b` (`mesh.rs`).
    fn flat_queries(&self, g: &Group, b: &AnyBackend) -> Result<(Vec<GradQuery>, Sampler), Error> {
        let q = |uv: DVec2, dx: DVec2, dy: DVec2| GradQuery {
            uv: uv.as_vec2(),
            dx: dx.as_vec2(),
            dy: dy.as_vec2(),
        };
        match self.material(g) {
            Some(Material::Texture {
                repeat,
                offset,
                rotate_deg,
                wrap,
                wrap_v,
                ..
            }) => {
                let wrap: Wrap = wrap.parse()?;
                let wrap_v: Wrap = wrap_v.as_deref().map_or(Ok(wrap), str::parse)?;
                let m = texture_matrix(*repeat, *offset, *rotate_deg);
                let mut s = Sampler::new(Filter::Linear, wrap).with_wrap_v(wrap_v);
                if m != Mat3::IDENTITY {
                    s = s.with_matrix(m);
                }
                let kernel = self.kernel_uv(g, b)?;
                let qs = g
                    .samples
                    .iter()
                    .zip(kernel)
                    .map(|(s, k)| match k {
                        Some([uv, dx, dy]) => q(uv, dx, dy),
                        None => q(s.uv, s.duvdx, s.duvdy),
                    })
                    .collect();
                Ok((qs, s))
            }
            Some(Material::Spheremap { reflect: r, .. }) => {
                let rays = Rays::new(&self.file.camera);
                let qs = g
                    .samples
                    .iter()
                    .map(|s| {
                        let [uv, dx, dy] = sphere_footprint(&rays, s, *r);
                        q(uv, dx, dy)
                    })
                    .collect();
                Ok((qs, Sampler::new(Filter::Linear, Wrap::Clamp)))
            }
            _ => unreachable!("flat queries of a 2D material"),
        }
    }

    /// The group's lookup under `v` on `b`: colors and (when `time`) the seconds of the bulk
    /// call's timed runs (storing and uploading the texture, and making its mips, not counted).
    pub(super) fn lookup(
        &self,
        g: &Group,
        v: Option<&Variant>,
        b: &AnyBackend,
        time: bool,
    ) -> Result<Looked, Error> {
        let n = g.samples.len();
        if time && n > 0 && n < MIN_TIMED {
            // Timed on the samples repeated to MIN_TIMED, so that a small material's time is its
            // bulk throughput, not the call's fixed cost and noise; scaled back to its count.
            let reps = MIN_TIMED.div_ceil(n);
            let big = Group {
                object: g.object,
                samples: g.samples.iter().cycle().take(n * reps).copied().collect(),
            };
            let timing = self.lookup(&big, v, b, true)?;
            let mut looked = self.lookup(g, v, b, false)?;
            looked.runs = timing.runs.iter().map(|t| t / reps as f64).collect();
            return Ok(looked);
        }
        let mut out = vec![Vec4::ZERO; n];
        let none = Vec4::ZERO;
        let run = |out: &mut Vec<Vec4>, f: &mut dyn FnMut(&mut [Vec4]) -> Result<(), Error>| {
            if time {
                timed(|| f(out))
            } else {
                f(out).map(|_| Vec::new())
            }
        };
        let (runs, bytes) = match (self.material(g), v) {
            (
                Some(Material::Texture { texture, .. } | Material::Spheremap { texture, .. }),
                Some(v),
            ) => {
                let (q, s) = self.flat_queries(g, b)?;
                let mut s = s.with_weight_bits(v.weight_bits);
                s.filter = v.filter;
                let (stored, chain) = self.stored_flat(texture, v.format, v.level);
                match v.mip_filter {
                    None => {
                        let uv: Vec<Vec2> = q.iter().map(|q| q.uv).collect();
                        let t = b.upload_2d(&stored)?;
                        let r = run(&mut out, &mut |o| b.sample_2d_vec4_into(&t, &s, &uv, o))?;
                        (r, stored.as_bytes().len() as u64)
                    }
                    Some(mf) => {
                        let t = b.upload_mip_2d(&chain)?;
                        let ms = MipSampler::new(s)
                            .with_mip_filter(mf)
                            .with_max_aniso(v.max_aniso);
                        let ch = stored.format().channels();
                        let mut flat = vec![0.0f32; n * ch];
                        let r = run(&mut out, &mut |o| {
                            b.sample_2d_mip_into(&t, &ms, MipQueries::Grad(&q), &mut flat)?;
                            for (o, c) in o.iter_mut().zip(flat.chunks_exact(ch)) {
                                *o = if ch == 1 {
                                    Vec4::new(c[0], 0.0, 0.0, 1.0)
                                } else {
                                    Vec4::from_slice(c)
                                };
                            }
                            Ok(())
                        })?;
                        (r, chain.bytes() as u64)
                    }
                }
            }
            (Some(Material::Volume { texture }), Some(v)) => {
                let obj = &self.file.objects[g.object.expect("an object's material")];
                let (lo, hi) = local_bounds(
                    &obj.shape,
                    self.meshes[g.object.expect("an object")].as_deref(),
                );
                let bounds = Bounds::new(lo.as_vec3(), hi.as_vec3());
                let s = Sampler3d::new(v.filter, Wrap::Clamp).with_weight_bits(v.weight_bits);
                let stored = self.textures.volumes[texture].to_format(v.format);
                let t = b.upload_3d(&stored)?;
                let local: Vec<Vec3> = g.samples.iter().map(|s| s.local.as_vec3()).collect();
                let r = run(&mut out, &mut |o| b.carve_into(&t, &s, bounds, &local, o))?;
                (r, stored.as_bytes().len() as u64)
            }
            (Some(Material::Stripes { omega, axis }), _) => {
                let p = Procedural::stripes(*omega, axis.parse()?);
                let r = run(&mut out, &mut |o| {
                    o.par_iter_mut().zip(&g.samples).for_each(|(o, s)| {
                        let f = stripes_coverage(
                            along(&p, s.local),
                            along(&p, s.dlocalx),
                            along(&p, s.dlocaly),
                            *omega as f64,
                        ) as f32;
                        *o = p.dark + (p.bright - p.dark) * f;
                    });
                    Ok(())
                })?;
                (r, 0)
            }
            (
                Some(Material::Rough {
                    environment,
                    roughness,
                }),
                Some(v),
            ) => {
                let chain = self.prefiltered(environment, v.format)?;
                let bytes = chain.levels().iter().map(cube_bytes).sum();
                let levels = chain.levels().len() as u32;
                let size = chain.levels()[0].size();
                let t = b.upload_cube_mip(&chain)?;
                let base_lod = roughness.clamp(0.0, 1.0) as f64 * (levels - 1) as f64;
                let q: Vec<Vec4> = g
                    .samples
                    .iter()
                    .map(|s| {
                        let [r, rx, ry] = reflect(s.dir, s.normal, s.ddx, s.ddy, s.dnx, s.dny);
                        let lod = match v.mip_filter {
                            Some(_) => base_lod.max(cube_lod(r, rx, ry, size)),
                            None => base_lod,
                        };
                        r.as_vec3().extend(lod as f32)
                    })
                    .collect();
                let r = run(&mut out, &mut |o| {
                    b.sample_cube_lod_into(&t, v.filter, v.seamless, Filter::Linear, none, &q, o)
                })?;
                (r, bytes)
            }
            // (A mesh's own material is a texture material once loaded: never seen here.)
            (Some(Material::Mirror { .. } | Material::Mesh) | None, v) => {
                let (Some(env), Some(v)) = (self.environment(g), v) else {
                    let c = match self.file.background {
                        Background::Color(c) => Vec3::from_array(c).extend(1.0),
                        _ => Vec4::ZERO,
                    };
                    out.fill(c);
                    return Ok(Looked {
                        colors: out,
                        runs: Vec::new(),
                        bytes: 0,
                    });
                };
                let dirs: Vec<Vec3> = g.samples.iter().map(|s| s.dir.as_vec3()).collect();
                match v.mip_filter {
                    None => {
                        let cube = cube_to(&self.textures.cubes[env], v.format);
                        let t = b.upload_cube(&cube)?;
                        let r = run(&mut out, &mut |o| {
                            b.sample_cube_into(&t, v.filter, v.seamless, none, &dirs, o)
                        })?;
                        (r, cube_bytes(&cube))
                    }
                    Some(mf) => {
                        let chain = self.environment_chain(env, v.format)?;
                        let size = chain.levels()[0].size();
                        let t = b.upload_cube_mip(&chain)?;
                        let q: Vec<Vec4> = g
                            .samples
                            .iter()
                            .map(|s| {
                                s.dir
                                    .as_vec3()
                                    .extend(cube_lod(s.dir, s.ddx, s.ddy, size) as f32)
                            })
                            .collect();
                        let r = run(&mut out, &mut |o| {
                            b.sample_cube_lod_into(&t, v.filter, v.seamless, mf, none, &q, o)
                        })?;
                        (r, chain.levels().iter().map(cube_bytes).sum())
                    }
                }
            }
            (_, None) => unreachable!("stored materials have a variant"),
        };
        Ok(Looked {
            colors: out,
            runs,
            bytes,
        })
    }

    /// The environment prefiltered at full precision (CPU), its levels stored in `format`.
    fn prefiltered(&self, environment: &str, format: Format) -> Result<MipChainCube, Error> {
        let full = {
            let mut cache = self.prefiltered.lock().expect("not poisoned");
            cache
                .entry(environment.to_string())
                .or_insert_with(|| {
                    crate::cpu::cube_prefilter::prefilter_cube(&self.textures.cubes[environment])
                })
                .clone()
        };
        let levels = full.levels().iter().map(|l| cube_to(l, format)).collect();
        MipChainCube::from_levels(levels)
    }

    /// A 2D texture stored as `format` at `level`, and its box-filtered mip chain (CPU), made
    /// once a scene (the planner asks for each many times).
    fn stored_flat(
        &self,
        texture: &str,
        format: Format,
        level: u32,
    ) -> (crate::Texture2d, crate::MipChain2d) {
        let mut cache = self.stored.lock().expect("not poisoned");
        cache
            .entry((texture.to_string(), format.name(), level))
            .or_insert_with(|| {
                let stored = stored_texture(&self.textures.flat[texture], format, level);
                let chain = crate::cpu::mipmap2d::mip_chain_2d(&stored);
                (stored, chain)
            })
            .clone()
    }

    /// The environment's box-filtered mip chain (CPU, from the base in `format`).
    fn environment_chain(&self, environment: &str, format: Format) -> Result<MipChainCube, Error> {
        let mut cache = self.chains.lock().expect("not poisoned");
        let chain = cache
            .entry((environment.to_string(), format.name()))
            .or_insert_with(|| {
                crate::cpu::mipmap2d::mip_chain_cube(&cube_to(
                    &self.textures.cubes[environment],
                    format,
                ))
            });
        Ok(chain.clone())
    }

    /// Lit albedo, or the reflection as looked up.
    pub(super) fn shade(&self, g: &Group, colors: &[Vec4]) -> Vec<Vec3> {
        let (lit, gray) = self.shading_of(g);
        let l = DVec3::from_array(self.file.light.direction).normalize_or_zero();
        let amb = self.file.light.ambient;
        colors
            .iter()
            .zip(&g.samples)
            .map(|(c, s)| {
                let rgb = if gray { Vec3::splat(c.x) } else { c.truncate() };
                if lit {
                    rgb * (amb + (1.0 - amb) * s.normal.dot(l).max(0.0)) as f32
                } else {
                    rgb
                }
            })
            .collect()
    }

    /// Whether a group's color is lit, and whether it is one channel (gray).
    pub(super) fn shading_of(&self, g: &Group) -> (bool, bool) {
        self.shading_of_object(g.object)
    }

    /// [`Scene::shading_of`] by the group's object.
    pub(super) fn shading_of_object(&self, object: Option<usize>) -> (bool, bool) {
        let material = object.map(|o| &self.file.objects[o].material);
        let lit = matches!(
            material,
            Some(Material::Texture { .. } | Material::Volume { .. } | Material::Stripes { .. })
        );
        let gray = match material {
            Some(Material::Texture { texture, .. } | Material::Spheremap { texture, .. }) => {
                self.textures.flat[texture].format().channels() == 1
            }
            _ => false,
        };
        (lit, gray)
    }
}

/// A texture material's matrix `uv' = T(offset) R(rotate) S(repeat) uv`.
pub(super) fn texture_matrix(repeat: [f32; 2], offset: [f32; 2], rotate_deg: f32) -> Mat3 {
    Mat3::from_translation(Vec2::from_array(offset))
        * Mat3::from_angle(rotate_deg.to_radians())
        * Mat3::from_scale(Vec2::from_array(repeat))
}

/// The stripes' coordinate of a point (or of a displacement: the map is linear).
pub(super) fn along(p: &Procedural, v: DVec3) -> f64 {
    match p.along {
        crate::Along::X => v.x,
        crate::Along::Y => v.y,
        crate::Along::Z => v.z,
        crate::Along::Direction(d) => d.as_dvec3().dot(v),
    }
}

pub(super) fn cube_bytes(c: &TextureCube) -> u64 {
    6 * (c.size() as u64).pow(2) * c.format().texel_bytes() as u64
}

pub use super::report::Image;

impl Scene {
    /// Each sample's uv and its derivatives from the barycentric kernel on `b`, for a mesh
    /// object's group (none for a sample after a mirror, a sample the kernel cannot place,
    /// and every sample of another shape's group: those keep the ray's own).
    pub(super) fn kernel_uv(
        &self,
        g: &Group,
        b: &crate::AnyBackend,
    ) -> Result<Vec<Option<[DVec2; 3]>>, crate::Error> {
        let mut out = vec![None; g.samples.len()];
        let Some((o, Some(mesh))) = g.object.map(|o| (o, &self.meshes[o])) else {
            return Ok(out);
        };
        let placed = Placed::new(&self.file.objects[o], None);
        let cs = Rays::new(&self.file.camera).clip_space();
        let (at, hits): (Vec<usize>, Vec<super::mesh::KernelHit>) = g
            .samples
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                let tri = s.tri?;
                let (pixel, step) = (s.pixel, s.step);
                Some((i, super::mesh::KernelHit { pixel, tri, step }))
            })
            .unzip();
        let got = super::mesh::kernel_footprints(b, mesh, |p| placed.to_world(p), &cs, &hits)?;
        for (i, f) in at.into_iter().zip(got) {
            out[i] = f;
        }
        Ok(out)
    }
}
