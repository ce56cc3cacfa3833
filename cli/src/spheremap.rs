//! `texsample spheremap`: sphere-map lookups by normal (and view direction).

use crate::args::{choose_backend, BackendChoice, SphereArgs};
use crate::io::{load_texture, read_vec3s};
use crate::npy;
use crate::Error;
use std::time::Instant;
use texsample::prelude::*;
use texsample::Filter;

pub fn spheremap(a: SphereArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let filter: Filter = a.filter.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let tex = load_texture(&a.texture)?;
    let normals = read_vec3s(&a.normals, "normals")?;
    let views = match &a.view {
        Some(p) => Some(read_vec3s(p, "view directions")?),
        None => None,
    };
    let b = choose_backend(choice)?;
    let t1 = Instant::now();
    let prepared = b.upload_2d(&tex)?;
    let rgba = b.sphere_lookup(&prepared, filter, &normals, views.as_deref())?;
    let out: Vec<f32> = rgba.iter().flat_map(|c| c.to_array()).collect();
    let name = b.describe();
    let secs = t1.elapsed().as_secs_f64();
    npy::write_f32(&a.out, &out, 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "normals: N = {}; {}",
        normals.len(),
        if views.is_some() {
            "view-dependent"
        } else {
            "parallel view"
        }
    );
    eprintln!(
        "sampling: {secs:.6} s; total: {:.6} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
