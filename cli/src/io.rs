//! Files in and out: textures from images or `.npy`, query arrays, result arrays.

use crate::npy;
use crate::Error;
use glam::Vec4;
use std::path::Path;
use texsample::{ColorSpace, Texture2d};

/// The `--color` the command line was given (how 8-bit image files are read).
static COLOR: std::sync::OnceLock<ColorSpace> = std::sync::OnceLock::new();

pub fn set_color_space(space: ColorSpace) {
    let _ = COLOR.set(space);
}

/// A texture from an image file (read as `--color` says) or a .npy array (linear).
pub fn load_texture(path: &Path) -> Result<Texture2d, Error> {
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if is_npy {
        npy::read_texture(path)
    } else {
        let space = COLOR.get().copied().unwrap_or_default();
        Ok(Texture2d::open_as(path, space)?)
    }
}

/// A cube map from six face images (`PX,NX,PY,NY,PZ,NZ`) or one horizontal cross.
pub fn load_cube(
    faces: Option<&String>,
    cross: Option<&std::path::PathBuf>,
) -> Result<texsample::TextureCube, Error> {
    match (faces, cross) {
        (Some(list), _) => {
            let paths: Vec<&str> = list.split(',').map(str::trim).collect();
            if paths.len() != 6 {
                return Err(texsample::Error::UnknownName {
                    what: "face list",
                    got: list.clone(),
                    expected: "six comma-separated images, +X,-X,+Y,-Y,+Z,-Z",
                }
                .into());
            }
            let faces: Vec<Texture2d> = paths
                .iter()
                .map(|p| load_texture(Path::new(p)))
                .collect::<Result<_, _>>()?;
            Ok(texsample::TextureCube::from_faces(
                faces.try_into().expect("six faces"),
            )?)
        }
        (None, Some(p)) => Ok(texsample::TextureCube::from_cross(&load_texture(p)?)?),
        (None, None) => Err(crate::Error::Usage(
            "no cube map: give --faces PX,NX,PY,NY,PZ,NZ or --cross IMG".into(),
        )),
    }
}

pub fn read_vec3s(path: &Path, what: &str) -> Result<Vec<glam::Vec3>, Error> {
    let (_, v) = npy::read_f32(
        path,
        what,
        |s| s.len() == 2 && s[1] == 3,
        "an (N, 3) float32 array",
    )?;
    Ok(v.chunks_exact(3).map(glam::Vec3::from_slice).collect())
}

/// Values of `channels` per result, from RGBA.
pub fn keep_channels(v: &[Vec4], channels: usize) -> Vec<f32> {
    if channels == 4 {
        v.iter().flat_map(|c| c.to_array()).collect()
    } else {
        v.iter().map(|c| c.x).collect()
    }
}

/// A plan file.
pub fn read_plan(path: &Path) -> Result<texsample::Plan, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| texsample::Error::io(format!("cannot read the plan {}", path.display()), e))?;
    Ok(texsample::Plan::from_json(&text)?)
}

/// The backend the plan chose (a GPU plan needs a GPU).
pub fn backend_of(plan: &texsample::Plan) -> Result<texsample::AnyBackend, Error> {
    Ok(match plan.choice.backend {
        texsample::BackendKind::Cpu => texsample::AnyBackend::Cpu(texsample::Cpu::new()),
        texsample::BackendKind::Gpu => texsample::AnyBackend::Gpu(texsample::Gpu::new()?),
    })
}

/// Queries with their derivatives, from (N, 2) uv and (N, 4) (du/dx, dv/dx, du/dy, dv/dy).
pub fn grad_queries(uv: &[f32], d: &[f32]) -> Vec<texsample::GradQuery> {
    uv.chunks_exact(2)
        .zip(d.chunks_exact(4))
        .map(|(q, d)| texsample::GradQuery {
            uv: glam::Vec2::new(q[0], q[1]),
            dx: glam::Vec2::new(d[0], d[1]),
            dy: glam::Vec2::new(d[2], d[3]),
        })
        .collect()
}
