//! `texsample backward`: the backward pass of a 2D, 3D or cube lookup at a file of queries, for
//! a file of upstream gradients: the texel gradient (and the border color's), optionally the
//! coordinate gradient.

use crate::args::{choose_backend, parse_border, BackendChoice, BackwardArgs};
use crate::io::{load_cube, load_texture};
use crate::npy;
use crate::Error;
use glam::{Vec2, Vec3};
use std::time::Instant;
use texsample::prelude::*;
use texsample::{Filter, Sampler, Sampler3d, Wrt};

pub fn backward(a: BackwardArgs) -> Result<(), Error> {
    // Check every argument before touching a file.
    let filter: Filter = a.filter.parse()?;
    let wraps = a.wraps.parse()?;
    let border = parse_border(&a.border)?;
    let choice: BackendChoice = a.backend.parse()?;
    let cube = a.faces.is_some() || a.cross.is_some();
    let (shape, q) = npy::read_f32(
        &a.queries,
        "queries",
        |s| {
            s.len() == 2
                && (if cube {
                    s[1] == 3
                } else {
                    (2..=3).contains(&s[1])
                })
        },
        if cube {
            "an (N, 3) float32 array of directions for a cube map"
        } else {
            "an (N, 2) float32 array of (u, v) for a 2D texture, or (N, 3) of (u, v, w) for a 3D one"
        },
    )?;
    let sampler = Sampler::new(filter, wraps[0])
        .with_wrap_v(wraps[1])
        .with_border(border);
    let wrt = if a.out_queries.is_some() {
        Wrt::TexelsAndQueries
    } else {
        Wrt::Texels
    };
    if cube {
        return backward_cube(&a, &q, filter, border, wrt, choice);
    }
    let texture = a
        .texture
        .as_ref()
        .expect("clap requires --texture without a cube map");
    if shape[1] == 3 {
        return backward_3d(
            &a,
            &q,
            Sampler3d {
                wrap: wraps,
                ..Sampler3d::new(filter, wraps[0]).with_border(border)
            },
            wrt,
            choice,
        );
    }
    let tex = load_texture(texture)?;
    let ch = tex.format().channels();
    let n = shape[0] as usize;
    let g = gradients(&a, n, ch)?;
    let queries: Vec<Vec2> = q.chunks_exact(2).map(Vec2::from_slice).collect();
    let b = choose_backend(choice)?;
    let t = Instant::now();
    let prepared = b.upload_2d(&tex)?;
    let r = b.backward_2d(&prepared, &sampler, &queries, &g, wrt)?;
    let secs = t.elapsed().as_secs_f64();
    let (w, h) = (tex.width() as u64, tex.height() as u64);
    npy::write_f32_shaped(&a.out_texture, &r.texels, &[h, w, ch as u64])?;
    if let Some(path) = &a.out_queries {
        npy::write_f32(path, bytemuck::cast_slice(&r.queries), 2)?;
    }
    eprintln!("backend: {}", b.describe());
    eprintln!("texture: {w}x{h} {}; queries: N = {n}", tex.format().name());
    eprintln!(
        "backward: {secs:.6} s ({:.1} M queries/s, texture upload included); border gradient {:?}; \
         fixed point 2^-{} a tap",
        n as f64 / secs / 1e6,
        &r.border.to_array()[..ch],
        r.shift
    );
    Ok(())
}

/// G.npy: (N, C) float32.
fn gradients(a: &BackwardArgs, n: usize, ch: usize) -> Result<Vec<f32>, Error> {
    let (_, g) = npy::read_f32(
        &a.grad_out,
        "upstream gradients",
        |s| s.len() == 2 && s[0] == n as u64 && s[1] == ch as u64,
        &format!("an (N, C) = ({n}, {ch}) float32 array: one value per query and texture channel"),
    )?;
    Ok(g)
}

/// The 3D form: IMG a .npy (D, H, W, C), DT.npy (D, H, W, C), DQ.npy (N, 3).
fn backward_3d(
    a: &BackwardArgs,
    q: &[f32],
    sampler: Sampler3d,
    wrt: Wrt,
    choice: BackendChoice,
) -> Result<(), Error> {
    let tex = npy::read_texture_3d(a.texture.as_ref().expect("checked by the caller"))?;
    let ch = tex.format().channels();
    let n = q.len() / 3;
    let g = gradients(a, n, ch)?;
    let queries: Vec<Vec3> = q.chunks_exact(3).map(Vec3::from_slice).collect();
    let b = choose_backend(choice)?;
    let t = Instant::now();
    let prepared = b.upload_3d(&tex)?;
    let r = b.backward_3d(&prepared, &sampler, &queries, &g, wrt)?;
    let secs = t.elapsed().as_secs_f64();
    let (w, h, d) = (tex.width() as u64, tex.height() as u64, tex.depth() as u64);
    npy::write_f32_shaped(&a.out_texture, &r.texels, &[d, h, w, ch as u64])?;
    if let Some(path) = &a.out_queries {
        let flat: Vec<f32> = r.queries.iter().flat_map(|v| v.to_array()).collect();
        npy::write_f32(path, &flat, 3)?;
    }
    eprintln!("backend: {}", b.describe());
    eprintln!(
        "texture: {w}x{h}x{d} {}; queries: N = {n}",
        tex.format().name()
    );
    eprintln!(
        "backward: {secs:.6} s ({:.1} M queries/s, texture upload included); border gradient {:?}",
        n as f64 / secs / 1e6,
        &r.border.to_array()[..ch]
    );
    Ok(())
}

/// The cube form: --faces or --cross, directions (N, 3), DT.npy (6, N, N, C), DQ.npy (N, 3).
fn backward_cube(
    a: &BackwardArgs,
    q: &[f32],
    filter: Filter,
    none: glam::Vec4,
    wrt: Wrt,
    choice: BackendChoice,
) -> Result<(), Error> {
    let cube = load_cube(a.faces.as_ref(), a.cross.as_ref())?;
    let ch = cube.format().channels();
    let n = q.len() / 3;
    let g = gradients(a, n, ch)?;
    let g: Vec<glam::Vec4> = g
        .chunks_exact(ch)
        .map(|c| match c {
            [r] => glam::Vec4::new(*r, 0.0, 0.0, 0.0),
            _ => glam::Vec4::from_slice(c),
        })
        .collect();
    let dirs: Vec<Vec3> = q.chunks_exact(3).map(Vec3::from_slice).collect();
    let b = choose_backend(choice)?;
    let t = Instant::now();
    let prepared = b.upload_cube(&cube)?;
    let r = b.backward_cube(&prepared, filter, a.seamless, none, &dirs, &g, wrt)?;
    let secs = t.elapsed().as_secs_f64();
    let side = cube.size() as u64;
    npy::write_f32_shaped(&a.out_texture, &r.texels, &[6, side, side, ch as u64])?;
    if let Some(path) = &a.out_queries {
        let flat: Vec<f32> = r.queries.iter().flat_map(|v| v.to_array()).collect();
        npy::write_f32(path, &flat, 3)?;
    }
    eprintln!("backend: {}", b.describe());
    eprintln!(
        "cube: {side}x{side} faces, {}; directions: N = {n}",
        cube.format().name()
    );
    eprintln!(
        "backward: {secs:.6} s ({:.1} M queries/s, texture upload included); none color \
         gradient {:?}",
        n as f64 / secs / 1e6,
        &r.border.to_array()[..ch]
    );
    Ok(())
}
