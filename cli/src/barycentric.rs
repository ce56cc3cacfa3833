//! `texsample barycentric`: perspective-correct (or affine) barycentrics for pixels.

use crate::args::{choose_backend, parse_viewport, BackendChoice, BaryArgs};
use crate::npy;
use crate::Error;
use glam::{Vec2, Vec4};
use std::time::Instant;
use texsample::prelude::*;

pub fn barycentric(a: BaryArgs) -> Result<(), Error> {
    use texsample::{BaryQuery, Interpolation, Vertex};
    let t0 = Instant::now();
    let viewport = parse_viewport(&a.viewport)?;
    let choice: BackendChoice = a.backend.parse()?;
    let interp = if a.affine {
        Interpolation::Affine
    } else {
        Interpolation::Perspective
    };
    let (_, t) = npy::read_f32(
        &a.triangles,
        "triangles",
        |s| s.len() == 3 && s[1] == 3 && s[2] == 6,
        "an (M, 3, 6) float32 array: per vertex x, y, z, w, u, v",
    )?;
    let (_, q) = npy::read_f32(
        &a.queries,
        "queries",
        |s| s.len() == 2 && s[1] == 3,
        "an (N, 3) float32 array: pixel x, pixel y, triangle index",
    )?;
    let tris: Vec<texsample::Triangle> = t
        .chunks_exact(18)
        .map(|c| {
            [0, 1, 2].map(|k| {
                let v = &c[k * 6..k * 6 + 6];
                Vertex {
                    clip: Vec4::from_slice(&v[..4]),
                    uv: Vec2::new(v[4], v[5]),
                }
            })
        })
        .collect();
    // A triangle index that is not a whole number in range reads as "no such triangle".
    let queries: Vec<BaryQuery> = q
        .chunks_exact(3)
        .map(|c| {
            let i = c[2];
            let tri = if i >= 0.0 && i.fract() == 0.0 && i < u32::MAX as f32 {
                i as u32
            } else {
                u32::MAX
            };
            BaryQuery {
                p: Vec2::new(c[0], c[1]),
                tri,
            }
        })
        .collect();
    let b = choose_backend(choice)?;
    let t1 = Instant::now();
    let res = b.barycentric(&tris, viewport, &queries, interp)?;
    let name = b.describe();
    let secs = t1.elapsed().as_secs_f64();
    let out: Vec<f32> = res
        .iter()
        .flat_map(|r| {
            [
                r.b.x,
                r.b.y,
                r.b.z,
                r.uv.x,
                r.uv.y,
                r.valid() as u32 as f32,
                r.status as u32 as f32,
            ]
        })
        .collect();
    npy::write_f32(&a.out, &out, 7)?;
    eprintln!("backend: {name}");
    eprintln!(
        "triangles: M = {}; queries: N = {}; {interp:?}",
        tris.len(),
        queries.len()
    );
    eprintln!(
        "computing: {secs:.6} s ({:.1} M queries/s); total: {:.6} s",
        queries.len() as f64 / secs / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
