//! `texsample cube`: cube-map lookups by direction.

use crate::args::{choose_backend, BackendChoice, CubeArgs};
use crate::io::{load_cube, read_vec3s};
use crate::npy;
use crate::Error;
use glam::Vec4;
use std::path::Path;
use std::time::Instant;
use texsample::prelude::*;
use texsample::Filter;

pub fn cube(a: CubeArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let filter: Filter = a.filter.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let cube = load_cube(a.faces.as_ref(), a.cross.as_ref())?;
    if let Some(plan) = &a.plan {
        return cube_planned(&a, &cube, plan);
    }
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
        let env = b.prefilter_cube(&cube)?;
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

/// `cube --plan`: the cube stored and looked up as the plan says, on its backend.
fn cube_planned(a: &CubeArgs, cube: &texsample::TextureCube, path: &Path) -> Result<(), Error> {
    let plan = crate::io::read_plan(path)?;
    let dirs = read_vec3s(&a.dirs, "directions")?;
    let b = crate::io::backend_of(&plan)?;
    let t = Instant::now();
    let planned = plan.prepare(&b, cube)?;
    let out = planned.sample(&dirs)?;
    let secs = t.elapsed().as_secs_f64();
    let flat: Vec<f32> = out.iter().flat_map(|c| c.to_array()).collect();
    npy::write_f32(&a.out, &flat, 4)?;
    eprintln!("backend: {}", b.describe());
    eprintln!(
        "plan: {} ({} bytes stored of {} as given); sampling: {secs:.6} s",
        plan.choice,
        planned.texture_bytes(),
        plan.source_bytes
    );
    Ok(())
}
