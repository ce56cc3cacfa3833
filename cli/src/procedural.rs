//! `texsample procedural`: a procedural texture evaluated at a file of 3D points.

use crate::args::{choose_backend, BackendChoice, ProceduralArgs};
use crate::io::{keep_channels, read_vec3s};
use crate::npy;
use crate::Error;
use std::time::Instant;
use texsample::prelude::*;
use texsample::{Along, Procedural, ProceduralKind};

pub fn procedural(a: ProceduralArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let kind: ProceduralKind = a.kind.parse()?;
    let along: Along = a.axis.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let p = match kind {
        ProceduralKind::Stripes => Procedural::stripes(a.omega, along),
        ProceduralKind::Checker => Procedural::checker(a.omega),
        ProceduralKind::Noise => Procedural::noise(a.omega, a.seed),
    };
    p.validate()?;
    let points = read_vec3s(&a.queries, "points")?;
    let b = choose_backend(choice)?;
    let t1 = Instant::now();
    let out = b.procedural(&p, &points)?;
    let name = b.describe();
    let secs = t1.elapsed().as_secs_f64();
    npy::write_f32(&a.out, &keep_channels(&out, 4), 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "procedural: {} (frequency {}); points: N = {}",
        kind.name(),
        a.omega,
        points.len()
    );
    eprintln!(
        "evaluation: {secs:.6} s ({:.1} M points/s); total: {:.6} s",
        points.len() as f64 / secs / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
