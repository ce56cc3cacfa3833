//! `texsample cube`: cube-map lookups by direction.

use crate::args::{choose_backend, BackendChoice, CubeArgs};
use crate::io::{load_texture, read_vec3s};
use crate::npy;
use glam::Vec4;
use std::path::Path;
use std::time::Instant;
use texsample::prelude::*;
use texsample::{AnyBackend, Error, Filter, Texture2d};

pub fn cube(a: CubeArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let filter: Filter = a.filter.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let cube = match (&a.faces, &a.cross) {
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
            texsample::TextureCube::from_faces(faces.try_into().expect("six faces"))?
        }
        (None, Some(p)) => texsample::TextureCube::from_cross(&load_texture(p)?)?,
        (None, None) => unreachable!("clap requires --faces or --cross"),
    };
    let dirs = read_vec3s(&a.dirs, "directions")?;
    let roughness = match &a.roughness {
        Some(p) => {
            let n = dirs.len() as u64;
            let expected = format!("an ({n}, 1) float32 array: one roughness per direction");
            npy::read_f32(p, "roughness values", |s| s == [n, 1], &expected)?.1
        }
        None => vec![0.0; dirs.len()],
    };
    let b = choose_backend(choice)?;
    let t1 = Instant::now();
    let out = if a.mipmap {
        let env = match &b {
            AnyBackend::Cpu(c) => c.prefilter_cube(&cube),
            AnyBackend::Gpu(g) => g.prefilter_cube(&cube)?,
        };
        eprintln!(
            "prefiltered: {} levels in {:.6} s",
            env.levels().len(),
            t1.elapsed().as_secs_f64()
        );
        let env = b.upload_cube_mip(&env)?;
        b.sample_cube_rough(&env, filter, a.seamless, Vec4::ZERO, &dirs, &roughness)?
    } else {
        b.sample_cube(
            &b.upload_cube(&cube)?,
            filter,
            a.seamless,
            Vec4::ZERO,
            &dirs,
        )?
    };
    let name = b.describe();
    let secs = t1.elapsed().as_secs_f64();
    let flat: Vec<f32> = out.iter().flat_map(|c| c.to_array()).collect();
    npy::write_f32(&a.out, &flat, 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "cube: {}x{} faces, {}; directions: N = {}",
        cube.size(),
        cube.size(),
        cube.format().name(),
        dirs.len()
    );
    eprintln!(
        "sampling: {secs:.6} s; total: {:.6} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
