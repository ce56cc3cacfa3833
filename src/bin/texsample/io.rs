//! Files in and out: textures from images or `.npy`, query arrays, result arrays.

use crate::npy;
use glam::Vec4;
use std::path::Path;
use texsample::{Error, Texture2d};

pub fn load_texture(path: &Path) -> Result<Texture2d, Error> {
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if is_npy {
        npy::read_texture(path)
    } else {
        Texture2d::open(path)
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
                return Err(Error::UnknownName {
                    what: "face list",
                    got: list.clone(),
                    expected: "six comma-separated images, +X,-X,+Y,-Y,+Z,-Z",
                });
            }
            let faces: Vec<Texture2d> = paths
                .iter()
                .map(|p| load_texture(Path::new(p)))
                .collect::<Result<_, _>>()?;
            texsample::TextureCube::from_faces(faces.try_into().expect("six faces"))
        }
        (None, Some(p)) => texsample::TextureCube::from_cross(&load_texture(p)?),
        (None, None) => Err(Error::BadTexture(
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
