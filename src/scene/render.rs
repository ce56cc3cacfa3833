//! Rendering a scene: rays on the CPU, one bulk lookup a material, shading; and planning each
//! material's lookup against the full-precision render.

use super::report::{split_errors, Image, MaterialPlan, PlannedRender, SceneCandidate};
use super::shapes::{cast, local_bounds, Placed, Rays};
use super::{Background, Material, Scene};
use crate::plan::{
    cube_to, formats_for, order, pick, BackendKind, Cost, Kind as _, Metric, Pick, Variant,
    CUBE_MODES, FLAT_MODES,
};
use crate::prelude::*;
use crate::{
    AnyBackend, Bounds, Error, Format, MipChainCube, Procedural, Sampler, Sampler3d, TextureCube,
    Wrap,
};
use glam::{DVec3, Mat3, Vec2, Vec3, Vec4};
use rayon::prelude::*;

/// What the rays gave one material (or the background): its pixels and their inputs.
struct Group {
    /// `None`: the background.
    object: Option<usize>,
    pixels: Vec<usize>,
    uv: Vec<Vec2>,
    local: Vec<Vec3>,
    normal: Vec<DVec3>,
    view: Vec<DVec3>,
}

impl Group {
    fn new(object: Option<usize>) -> Self {
        Group {
            object,
            pixels: Vec::new(),
            uv: Vec::new(),
            local: Vec::new(),
            normal: Vec::new(),
            view: Vec::new(),
        }
    }

    /// Mirror directions `v - 2 (n.v) n`, or the view itself for the background.
    fn reflected(&self) -> Vec<Vec3> {
        if self.object.is_none() {
            return self.view.iter().map(|v| v.as_vec3()).collect();
        }
        self.normal
            .iter()
            .zip(&self.view)
            .map(|(n, v)| (*v - *n * (2.0 * n.dot(*v))).as_vec3())
            .collect()
    }
}

impl Scene {
    /// Renders with every lookup at full precision (rgba32float or r32float as made, bilinear,
    /// 24-bit weights, level 0, seamless cube filtering) on `backend`.
    pub fn render(&self, backend: &AnyBackend) -> Result<Image, Error> {
        let groups = self.cast();
        let mut pixels = vec![Vec3::ZERO; self.pixel_count()];
        for g in &groups {
            let v = self.full_variant(g, backend);
            let (colors, _, _) = self.lookup(g, &v, backend)?;
            for (p, c) in g.pixels.iter().zip(self.shade(g, &colors)) {
                pixels[*p] = c;
            }
        }
        Ok(self.image(pixels))
    }

    /// Plans each material's lookup under `max_error` (see the [module](super) documentation
    /// for how the error is measured) over the variants each backend of `backends` offers, and
    /// renders with the plans; the full render runs on `backends[0]`.
    pub fn render_planned(
        &self,
        backends: &[AnyBackend],
        max_error: f64,
        metric: Metric,
    ) -> Result<PlannedRender, Error> {
        let first = backends
            .first()
            .ok_or_else(|| Error::BadPlan("no backend to plan for: give at least one".into()))?;
        crate::plan::check_budget(max_error)?;
        let groups = self.cast();
        let n = self.pixel_count();
        let (mut full, mut planned) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
        let (mut secs_full, mut secs_planned) = (0.0, 0.0);
        let (mut bytes_full, mut bytes_planned) = (0u64, 0u64);
        let mut plans = Vec::new();
        for g in &groups {
            let fv = self.full_variant(g, first);
            let (colors, s, full_bytes) = self.lookup(g, &fv, first)?;
            secs_full += s;
            bytes_full += full_bytes;
            let truth = self.shade(g, &colors);
            for (p, c) in g.pixels.iter().zip(&truth) {
                full[*p] = *c;
            }
            let name = self.group_name(g);
            let variants = self.variants(g, backends);
            if variants.is_empty() {
                for (p, c) in g.pixels.iter().zip(&truth) {
                    planned[*p] = *c;
                }
                secs_planned += s;
                bytes_planned += full_bytes;
                plans.push(MaterialPlan {
                    name,
                    queries: g.pixels.len(),
                    choice: None,
                    candidates: Vec::new(),
                });
                continue;
            }
            let mut rows = Vec::new();
            let mut images = Vec::new();
            for (v, bi) in &variants {
                let (colors, secs, bytes) = self.lookup(g, v, &backends[*bi])?;
                let shaded = self.shade(g, &colors);
                let (seen, held) = split_errors(&shaded, &truth, metric);
                rows.push(SceneCandidate {
                    variant: *v,
                    error: seen,
                    holdout_error: held,
                    mq_per_s: g.pixels.len() as f64 / secs.max(1e-9) / 1e6,
                    texture_bytes: bytes,
                });
                images.push((secs, shaded));
            }
            // The planner's choice: faster (5% steps), fewer bytes, smaller error.
            let costs: Vec<Cost> = rows
                .iter()
                .map(|r| Cost {
                    mq_per_s: r.mq_per_s,
                    bytes: r.texture_bytes,
                    seen: r.error,
                    held: r.holdout_error,
                })
                .collect();
            let pick = match pick(&costs, max_error) {
                Pick::Chosen { index, .. } => index,
                Pick::Nothing { best } => {
                    return Err(Error::Budget {
                        metric: metric.name(),
                        budget: max_error,
                        best: rows[best].error.max(rows[best].holdout_error),
                        best_variant: format!("{name}: {}", rows[best].variant),
                    })
                }
            };
            let (secs, shaded) = &images[pick];
            secs_planned += secs;
            bytes_planned += rows[pick].texture_bytes;
            for (p, c) in g.pixels.iter().zip(shaded) {
                planned[*p] = *c;
            }
            plans.push(MaterialPlan {
                name,
                queries: g.pixels.len(),
                choice: Some(rows[pick].variant),
                candidates: order(&costs).iter().map(|&i| rows[i].clone()).collect(),
            });
        }
        let (image, full) = (self.image(planned), self.image(full));
        Ok(PlannedRender {
            image_error: image.error(&full),
            image,
            full,
            plans,
            lookup_secs: (secs_planned, secs_full),
            texture_bytes: (bytes_planned, bytes_full),
        })
    }

    fn pixel_count(&self) -> usize {
        self.file.camera.width as usize * self.file.camera.height as usize
    }

    fn image(&self, pixels: Vec<Vec3>) -> Image {
        Image {
            width: self.file.camera.width,
            height: self.file.camera.height,
            pixels,
        }
    }

    /// One ray a pixel center; the pixels grouped by the object they hit (the rest: the
    /// background).
    fn cast(&self) -> Vec<Group> {
        let c = &self.file.camera;
        let rays = Rays::new(c);
        let placed: Vec<Placed> = self.file.objects.iter().map(Placed::new).collect();
        let hits: Vec<_> = (0..self.pixel_count())
            .into_par_iter()
            .map(|i| {
                let (x, y) = (
                    (i % c.width as usize) as f64 + 0.5,
                    (i / c.width as usize) as f64 + 0.5,
                );
                let d = rays.ray(x, y);
                (d, cast(&self.file.objects, &placed, rays.eye(), d))
            })
            .collect();
        let mut groups: Vec<Group> = (0..self.file.objects.len())
            .map(|o| Group::new(Some(o)))
            .chain(std::iter::once(Group::new(None)))
            .collect();
        let bg = groups.len() - 1;
        for (i, (d, h)) in hits.into_iter().enumerate() {
            let g = &mut groups[h.map_or(bg, |h| h.object)];
            g.pixels.push(i);
            g.view.push(d);
            match h {
                Some(h) => {
                    g.uv.push(h.uv.as_vec2());
                    g.local.push(h.local.as_vec3());
                    g.normal.push(h.normal);
                }
                None => {
                    g.uv.push(Vec2::ZERO);
                    g.local.push(Vec3::ZERO);
                    g.normal.push(DVec3::ZERO);
                }
            }
        }
        groups.retain(|g| !g.pixels.is_empty());
        groups
    }

    fn material(&self, g: &Group) -> Option<&Material> {
        g.object.map(|o| &self.file.objects[o].material)
    }

    fn group_name(&self, g: &Group) -> String {
        match (g.object, self.material(g)) {
            (Some(o), Some(m)) => {
                let obj = &self.file.objects[o];
                let shape = match obj.shape {
                    super::Shape::Sphere { .. } => "sphere",
                    super::Shape::Torus { .. } => "torus",
                    super::Shape::Plane { .. } => "plane",
                    super::Shape::Box { .. } => "box",
                };
                let what = match m {
                    Material::Texture { texture, .. } => format!("texture {texture}"),
                    Material::Volume { texture } => format!("volume {texture}"),
                    Material::Stripes { .. } => "stripes".into(),
                    Material::Mirror { environment } => format!("mirror of {environment}"),
                    Material::Rough {
                        environment,
                        roughness,
                    } => format!("rough {roughness} reflection of {environment}"),
                    Material::Spheremap { texture, reflect } => {
                        let how = if *reflect { "mirror of" } else { "lit by" };
                        format!("sphere map: {how} {texture}")
                    }
                };
                format!("object {o} ({shape}): {what}")
            }
            _ => match &self.file.background {
                Background::Environment { environment } => format!("background: {environment}"),
                Background::Color(_) => "background: color".into(),
            },
        }
    }

    /// The variants a material offers on each backend (none: procedural or a plain color):
    /// the planner's formats and modes for its kind of lookup (2D: levels 0 to 2; sphere maps
    /// have no weight bits; 3D and cubes: level 0).
    fn variants(&self, g: &Group, backends: &[AnyBackend]) -> Vec<(Variant, usize)> {
        let flat = |t: &String, bits| (FLAT_MODES, 3, bits, self.textures.flat[t].format());
        let (modes, levels, bits, format) = match self.material(g) {
            Some(Material::Texture { texture, .. }) => flat(texture, true),
            Some(Material::Spheremap { texture, .. }) => flat(texture, false),
            Some(Material::Volume { texture }) => {
                (FLAT_MODES, 1, true, self.textures.volumes[texture].format())
            }
            Some(Material::Mirror { environment } | Material::Rough { environment, .. }) => (
                CUBE_MODES,
                1,
                true,
                self.textures.cubes[environment].format(),
            ),
            None => match &self.file.background {
                Background::Environment { environment } => (
                    CUBE_MODES,
                    1,
                    true,
                    self.textures.cubes[environment].format(),
                ),
                Background::Color(_) => return Vec::new(),
            },
            Some(Material::Stripes { .. }) => return Vec::new(),
        };
        let mut out = Vec::new();
        for (bi, b) in backends.iter().enumerate() {
            let backend = match b {
                AnyBackend::Cpu(_) => BackendKind::Cpu,
                AnyBackend::Gpu(_) => BackendKind::Gpu,
            };
            for format in formats_for(format) {
                for level in 0..levels {
                    for m in modes.iter().filter(|m| bits || m.weight_bits == 24) {
                        let v = Variant {
                            format,
                            backend,
                            level,
                            ..*m
                        };
                        out.push((v, bi));
                    }
                }
            }
        }
        out
    }

    fn full_variant(&self, g: &Group, b: &AnyBackend) -> Variant {
        let format = match self.material(g) {
            Some(Material::Texture { texture, .. } | Material::Spheremap { texture, .. }) => {
                self.textures.flat[texture].format()
            }
            _ => Format::Rgba32Float,
        };
        Variant {
            backend: match b {
                AnyBackend::Cpu(_) => BackendKind::Cpu,
                AnyBackend::Gpu(_) => BackendKind::Gpu,
            },
            ..Variant::truth(format)
        }
    }

    /// The material's lookup under `v` on `b`: colors, seconds in the bulk call (the fastest
    /// of three; storing and uploading the texture not counted), bytes stored.
    fn lookup(
        &self,
        g: &Group,
        v: &Variant,
        b: &AnyBackend,
    ) -> Result<(Vec<Vec4>, f64, u64), Error> {
        let n = g.pixels.len();
        let mut out = vec![Vec4::ZERO; n];
        // The planner's timing: the fastest run after a warm-up, at least 3 runs over 20 ms.
        let timed = |out: &mut Vec<Vec4>, f: &mut dyn FnMut(&mut [Vec4]) -> Result<(), Error>| {
            let budget = std::time::Duration::from_millis(20);
            crate::plan::calibrate::fastest_run(budget, 3, || f(out)).map(|d| d.as_secs_f64())
        };
        let none = Vec4::ZERO;
        let (secs, bytes) = match self.material(g) {
            Some(Material::Texture {
                texture,
                repeat,
                offset,
                rotate_deg,
                wrap,
            }) => {
                let wrap: Wrap = wrap.parse()?;
                let m = Mat3::from_translation(Vec2::from_array(*offset))
                    * Mat3::from_angle(rotate_deg.to_radians())
                    * Mat3::from_scale(Vec2::from_array(*repeat));
                let mut s = Sampler::new(v.filter, wrap).with_weight_bits(v.weight_bits);
                if m != Mat3::IDENTITY {
                    s = s.with_matrix(m);
                }
                let stored =
                    crate::plan::stored_texture(&self.textures.flat[texture], v.format, v.level);
                let t = b.upload_2d(&stored)?;
                let secs = timed(&mut out, &mut |o| b.sample_2d_vec4_into(&t, &s, &g.uv, o))?;
                (secs, stored.as_bytes().len() as u64)
            }
            Some(Material::Spheremap { texture, reflect }) => {
                let rays = Rays::new(&self.file.camera);
                let normals: Vec<Vec3> =
                    g.normal.iter().map(|n| rays.to_eye(*n).as_vec3()).collect();
                let views: Vec<Vec3> = g.view.iter().map(|v| rays.to_eye(*v).as_vec3()).collect();
                let views = reflect.then_some(&views[..]);
                let stored =
                    crate::plan::stored_texture(&self.textures.flat[texture], v.format, v.level);
                let t = b.upload_2d(&stored)?;
                let secs = timed(&mut out, &mut |o| {
                    b.sphere_lookup_into(&t, v.filter, &normals, views, o)
                })?;
                (secs, stored.as_bytes().len() as u64)
            }
            Some(Material::Volume { texture }) => {
                let obj = &self.file.objects[g.object.expect("an object's material")];
                let (lo, hi) = local_bounds(&obj.shape);
                let bounds = Bounds::new(lo.as_vec3(), hi.as_vec3());
                let s = Sampler3d::new(v.filter, Wrap::Clamp).with_weight_bits(v.weight_bits);
                let stored = self.textures.volumes[texture].to_format(v.format);
                let t = b.upload_3d(&stored)?;
                let secs = timed(&mut out, &mut |o| b.carve_into(&t, &s, bounds, &g.local, o))?;
                (secs, stored.as_bytes().len() as u64)
            }
            Some(Material::Stripes { omega, axis }) => {
                let p = Procedural::stripes(*omega, axis.parse()?);
                let secs = timed(&mut out, &mut |o| b.procedural_into(&p, &g.local, o))?;
                (secs, 0)
            }
            Some(Material::Rough {
                environment,
                roughness,
            }) => {
                let chain = self.prefiltered(environment, v.format)?;
                let bytes = chain.levels().iter().map(cube_bytes).sum();
                let t = b.upload_cube_mip(&chain)?;
                let dirs = g.reflected();
                let r = vec![*roughness; n];
                let secs = timed(&mut out, &mut |o| {
                    let c = b.sample_cube_rough(&t, v.filter, v.seamless, none, &dirs, &r)?;
                    o.copy_from_slice(&c);
                    Ok(())
                })?;
                (secs, bytes)
            }
            Some(Material::Mirror { .. }) | None => {
                let environment = match (self.material(g), &self.file.background) {
                    (Some(Material::Mirror { environment }), _) => environment,
                    (_, Background::Environment { environment }) => environment,
                    _ => {
                        let Background::Color(c) = self.file.background else {
                            unreachable!("an environment background is matched above")
                        };
                        out.fill(Vec3::from_array(c).extend(1.0));
                        return Ok((out, 0.0, 0));
                    }
                };
                let cube = cube_to(&self.textures.cubes[environment], v.format);
                let t = b.upload_cube(&cube)?;
                let dirs = g.reflected();
                let secs = timed(&mut out, &mut |o| {
                    b.sample_cube_into(&t, v.filter, v.seamless, none, &dirs, o)
                })?;
                (secs, cube_bytes(&cube))
            }
        };
        Ok((out, secs, bytes))
    }

    /// The environment prefiltered at full precision (CPU), its levels stored in `format`.
    fn prefiltered(&self, environment: &str, format: Format) -> Result<MipChainCube, Error> {
        let full = {
            let mut cache = self.prefiltered.lock().expect("not poisoned");
            cache
                .entry(environment.to_string())
                .or_insert_with(|| {
                    crate::Cpu::new().prefilter_cube(&self.textures.cubes[environment])
                })
                .clone()
        };
        let levels = full.levels().iter().map(|l| cube_to(l, format)).collect();
        MipChainCube::from_levels(levels)
    }

    /// Lit albedo, or the reflection as looked up.
    fn shade(&self, g: &Group, colors: &[Vec4]) -> Vec<Vec3> {
        let lit = matches!(
            self.material(g),
            Some(Material::Texture { .. } | Material::Volume { .. } | Material::Stripes { .. })
        );
        let gray = match self.material(g) {
            Some(Material::Texture { texture, .. } | Material::Spheremap { texture, .. }) => {
                self.textures.flat[texture].format().channels() == 1
            }
            _ => false,
        };
        let l = DVec3::from_array(self.file.light.direction).normalize_or_zero();
        let amb = self.file.light.ambient;
        colors
            .iter()
            .zip(&g.normal)
            .map(|(c, n)| {
                let rgb = if gray { Vec3::splat(c.x) } else { c.truncate() };
                if lit {
                    rgb * (amb + (1.0 - amb) * n.dot(l).max(0.0)) as f32
                } else {
                    rgb
                }
            })
            .collect()
    }
}

fn cube_bytes(c: &TextureCube) -> u64 {
    6 * (c.size() as u64).pow(2) * c.format().texel_bytes() as u64
}
