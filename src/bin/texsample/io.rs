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
