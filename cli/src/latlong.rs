//! `texsample latlong`: latitude-longitude (equirectangular) panorama lookups by direction.

use crate::args::{choose_backend, BackendChoice, LatlongArgs};
use crate::io::{load_texture, read_vec3s};
use crate::npy;
use crate::Error;
use glam::Vec4;
use std::time::Instant;
use texsample::prelude::*;
use texsample::Filter;

pub fn latlong(a: LatlongArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let filter: Filter = a.filter.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let tex = load_texture(&a.texture)?;
    let dirs = read_vec3s(&a.dirs, "directions")?;
    let b = choose_backend(choice)?;
    let t1 = Instant::now();
    let prepared = b.upload_2d(&tex)?;
    let rgba = b.sample_latlong(&prepared, filter, Vec4::ZERO, &dirs)?;
    let out: Vec<f32> = rgba.iter().flat_map(|c| c.to_array()).collect();
    let name = b.describe();
    let secs = t1.elapsed().as_secs_f64();
    npy::write_f32(&a.out, &out, 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "panorama: {}x{}; directions: N = {}",
        tex.width(),
        tex.height(),
        dirs.len()
    );
    eprintln!(
        "sampling: {secs:.6} s; total: {:.6} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
