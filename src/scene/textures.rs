//! The textures a scene names: loaded from files or made procedurally, at full precision.

use super::{Background, Material, SceneFile, TextureDesc};
use crate::SceneProblem;
use crate::{CubeFace, Error, Texture2d, Texture3d, TextureCube};
use glam::{Vec3, Vec4};
use std::collections::BTreeMap;
use std::path::Path;

/// A scene's textures by name, each in the one kind its materials read.
pub(super) struct Textures {
    pub flat: BTreeMap<String, Texture2d>,
    pub volumes: BTreeMap<String, Texture3d>,
    pub cubes: BTreeMap<String, TextureCube>,
}

/// A `size x size` rgba8 brick wall that tiles: 8 bricks a row, 16 rows, every other row
/// shifted by half a brick, 2-texel mortar lines, each brick its own shade (the lecture's
/// brick torus texture).
pub fn bricks(size: u32) -> Texture2d {
    let (bw, bh) = ((size / 8).max(1), (size / 16).max(1));
    let mut rng = fastrand::Rng::with_seed(11);
    let shades: Vec<f32> = (0..8 * 16 * 2).map(|_| 0.75 + 0.25 * rng.f32()).collect();
    let mut b = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        let row = y / bh;
        let shift = if row % 2 == 1 { bw / 2 } else { 0 };
        for x in 0..size {
            let xs = (x + shift) % size;
            let mortar = y % bh < 2 || xs % bw < 2;
            let rgb = if mortar {
                [0.85, 0.85, 0.8]
            } else {
                let s = shades[((row * 8 + xs / bw) % 256) as usize];
                [0.7 * s, 0.25 * s, 0.15 * s]
            };
            for c in rgb {
                b.push((c * 255.0f32).round() as u8);
            }
            b.push(255);
        }
    }
    Texture2d::from_rgba8(size, size, &b).expect("a square of size^2 texels")
}

fn checker(size: u32, cells: u32) -> Texture2d {
    let cell = (size / cells.max(1)).max(1);
    let b: Vec<u8> = (0..size * size)
        .flat_map(|i| {
            let (x, y) = (i % size / cell, i / size / cell);
            if (x + y) % 2 == 0 {
                [235, 235, 225, 255]
            } else {
                [40, 60, 110, 255]
            }
        })
        .collect();
    Texture2d::from_rgba8(size, size, &b).expect("a square of size^2 texels")
}

/// The test pattern, `size x size` rgba8: 8 x 8 checks, fine stripes (a 2-texel period
/// along x in the upper half, along y in the lower) and value noise, mixed: every frequency a
/// texture has, so that aliasing shows.
fn pattern(size: u32) -> Texture2d {
    let mut rng = fastrand::Rng::with_seed(7);
    let noise: Vec<f32> = (0..size * size).map(|_| rng.f32()).collect();
    let cell = (size / 8).max(1);
    let b: Vec<u8> = (0..size * size)
        .flat_map(|i| {
            let (x, y) = (i % size, i / size);
            let check = if (x / cell + y / cell).is_multiple_of(2) {
                0.85
            } else {
                0.15
            };
            let stripe = if y < size / 2 { x % 2 } else { y % 2 } as f32;
            let n = noise[i as usize];
            let rgb = [
                0.6 * check + 0.4 * stripe,
                0.7 * check + 0.3 * n,
                0.5 * check + 0.25 * stripe + 0.25 * n,
            ];
            let q = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
            [q(rgb[0]), q(rgb[1]), q(rgb[2]), 255]
        })
        .collect();
    Texture2d::from_rgba8(size, size, &b).expect("a square of size^2 texels")
}

/// Rings around the z axis, disturbed by a few sines: light and dark wood, rgba32float.
fn wood(size: u32) -> Result<Texture3d, Error> {
    let n = size as usize;
    let mut t = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let p = (Vec3::new(x as f32, y as f32, z as f32) + 0.5) / size as f32 - 0.5;
                let wobble = 0.03 * (p.z * 17.0).sin() + 0.02 * (p.x * 23.0 + p.y * 11.0).sin();
                let r = (p.x * p.x + p.y * p.y).sqrt() + wobble;
                let ring = 0.5 + 0.5 * (r * 60.0).sin();
                let light = Vec4::new(0.78, 0.56, 0.32, 1.0);
                let dark = Vec4::new(0.45, 0.26, 0.12, 1.0);
                t.push(dark + (light - dark) * ring.powf(0.6));
            }
        }
    }
    Texture3d::from_rgba32f(size, size, size, &t)
}

/// A room: tiled walls (a window on +Z), a checker floor (-Y), a bright ceiling (+Y).
fn room(size: u32) -> Result<TextureCube, Error> {
    let face = |f: u32| {
        let v: Vec<Vec4> = (0..size * size)
            .map(|i| {
                let (s, t) = (
                    ((i % size) as f32 + 0.5) / size as f32,
                    ((i / size) as f32 + 0.5) / size as f32,
                );
                let tile = |k: f32| {
                    let (a, b) = ((s * k).fract(), (t * k).fract());
                    a < 0.125 || b < 0.125
                };
                let rgb = match CubeFace::from_layer(f) {
                    Some(CubeFace::PosY) => Vec3::new(0.95, 0.93, 0.88),
                    Some(CubeFace::NegY) => {
                        let c = ((s * 6.0) as u32 + (t * 6.0) as u32).is_multiple_of(2);
                        if c {
                            Vec3::new(0.8, 0.78, 0.72)
                        } else {
                            Vec3::new(0.2, 0.15, 0.12)
                        }
                    }
                    Some(CubeFace::PosZ) if (0.4..0.6).contains(&s) && (0.3..0.55).contains(&t) => {
                        Vec3::new(1.0, 0.97, 0.85)
                    }
                    _ if tile(8.0) => Vec3::new(0.9, 0.9, 0.9),
                    Some(CubeFace::PosX | CubeFace::NegX) => Vec3::new(0.55, 0.2, 0.18),
                    _ => Vec3::new(0.2, 0.35, 0.55),
                };
                rgb.extend(1.0)
            })
            .collect();
        Texture2d::from_rgba32f(size, size, &v)
    };
    TextureCube::from_faces([face(0)?, face(1)?, face(2)?, face(3)?, face(4)?, face(5)?])
}

/// A sphere map of a ball lit by a warm key light and a cool rim, black outside the disc.
fn studio(size: u32) -> Result<Texture2d, Error> {
    let key = Vec3::new(-0.5, 0.6, 0.62).normalize();
    let rim = Vec3::new(0.7, -0.3, 0.2).normalize();
    let v: Vec<Vec4> = (0..size * size)
        .map(|i| {
            let x = 2.0 * ((i % size) as f32 + 0.5) / size as f32 - 1.0;
            let y = 2.0 * ((i / size) as f32 + 0.5) / size as f32 - 1.0;
            let r2 = x * x + y * y;
            if r2 > 1.0 {
                return Vec4::new(0.0, 0.0, 0.0, 1.0);
            }
            let n = Vec3::new(x, y, (1.0 - r2).sqrt());
            let base = Vec3::new(0.3, 0.55, 0.35);
            let spec = n.dot((key + Vec3::Z).normalize()).max(0.0).powi(40);
            let c = base * (0.12 + 0.8 * n.dot(key).max(0.0))
                + Vec3::new(0.3, 0.4, 0.6) * n.dot(rim).max(0.0)
                + Vec3::splat(0.6 * spec);
            c.min(Vec3::ONE).extend(1.0)
        })
        .collect();
    Texture2d::from_rgba32f(size, size, &v)
}

fn check_size(name: &str, size: u32, max: u32) -> Result<(), Error> {
    if size == 0 || size > max {
        return Err(Error::BadScene(SceneProblem::TextureSize {
            name: name.to_string(),
            size,
            max,
        }));
    }
    Ok(())
}

impl Textures {
    /// Makes every texture the file names, each in the kind its materials read (a name read
    /// as two kinds, or used and not defined, is an error).
    /// `own`: the meshes' own textures (already named).
    pub(super) fn make(
        file: &SceneFile,
        dir: &Path,
        own: BTreeMap<String, Texture2d>,
    ) -> Result<Textures, Error> {
        let mut t = Textures {
            flat: own,
            volumes: BTreeMap::new(),
            cubes: BTreeMap::new(),
        };
        for (name, desc) in &file.textures {
            match desc {
                TextureDesc::File { path, color } => {
                    let p = dir.join(path);
                    t.flat.insert(name.clone(), Texture2d::open_as(&p, *color)?);
                }
                TextureDesc::Bricks { size } => {
                    check_size(name, *size, 8192)?;
                    t.flat.insert(name.clone(), bricks(*size));
                }
                TextureDesc::Checker { size, cells } => {
                    check_size(name, *size, 8192)?;
                    t.flat.insert(name.clone(), checker(*size, *cells));
                }
                TextureDesc::Pattern { size } => {
                    check_size(name, *size, 8192)?;
                    t.flat.insert(name.clone(), pattern(*size));
                }
                TextureDesc::Studio { size } => {
                    check_size(name, *size, 8192)?;
                    t.flat.insert(name.clone(), studio(*size)?);
                }
                TextureDesc::Wood { size } => {
                    check_size(name, *size, 256)?;
                    t.volumes.insert(name.clone(), wood(*size)?);
                }
                TextureDesc::Room { size } => {
                    check_size(name, *size, 1024)?;
                    t.cubes.insert(name.clone(), room(*size)?);
                }
                TextureDesc::Latlong { path, size, color } => {
                    check_size(name, *size, 1024)?;
                    let pano = Texture2d::open_as(dir.join(path), *color)?;
                    t.cubes
                        .insert(name.clone(), TextureCube::from_latlong(&pano, *size)?);
                }
            }
        }
        let need = |map_has: bool, name: &str, kind: &str| {
            if map_has {
                Ok(())
            } else {
                Err(Error::BadScene(SceneProblem::UnknownTexture {
                    kind: kind.to_string(),
                    name: name.to_string(),
                }))
            }
        };
        for o in &file.objects {
            match &o.material {
                Material::Texture { texture, .. } | Material::Spheremap { texture, .. } => {
                    need(t.flat.contains_key(texture), texture, "2D")?
                }
                Material::Volume { texture } => {
                    need(t.volumes.contains_key(texture), texture, "3D")?
                }
                Material::Mirror { environment } | Material::Rough { environment, .. } => {
                    need(t.cubes.contains_key(environment), environment, "cube")?
                }
                Material::Stripes { .. } | Material::Mesh => {}
            }
        }
        if let Background::Environment { environment } = &file.background {
            need(t.cubes.contains_key(environment), environment, "cube")?;
        }
        Ok(t)
    }
}
