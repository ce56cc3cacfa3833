//! `texsample sample`: a 1D, 2D or 3D lookup at a file of queries; the queries' shape says which.

use crate::args::{choose_backend, parse_border, BackendChoice, SampleArgs};
use crate::io::{keep_channels, load_texture};
use crate::npy;
use crate::Error;
use glam::{Vec2, Vec3};
use std::path::Path;
use std::time::Instant;
use texsample::prelude::*;
use texsample::{Filter, GradQuery, LevelQuery, MipQueries, MipSampler};
use texsample::{Sampler, Sampler3d};

pub fn sample(a: SampleArgs) -> Result<(), Error> {
    if let Some(plan) = &a.plan {
        return sample_planned(&a, plan);
    }
    if a.grads.is_some() && !a.mipmap {
        return Err(crate::Error::Usage(
            "--grads reads a mip chain: give --mipmap too (or a footprint --plan)".into(),
        ));
    }
    let t0 = Instant::now();
    // Check every argument before touching a file.
    let filter: Filter = a.filter.parse()?;
    let wraps = a.wraps.parse()?;
    let border = parse_border(&a.border)?;
    let choice: BackendChoice = a.backend.parse()?;
    let (shape, q) = npy::read_f32(
        &a.queries,
        "queries",
        |s| s.len() == 2 && (1..=3).contains(&s[1]),
        "an (N, 2) float32 array of (u, v) for a 2D texture, (N, 1) for 1D or (N, 3) for 3D",
    )?;
    let dims = shape[1] as usize;
    if a.out_derivatives.is_some() && dims != 2 {
        return Err(crate::Error::Usage(
            "--out-derivatives is for 2D lookups: give (N, 2) queries".into(),
        ));
    }
    let sampler = Sampler::new(filter, wraps[0])
        .with_wrap_v(wraps[1])
        .with_border(border);
    let (out, secs, name, channels, what) = match dims {
        2 if a.mipmap => {
            let tex = load_texture(&a.texture)?;
            let ms = MipSampler::new(sampler)
                .with_mip_filter(a.mip_filter.parse()?)
                .with_max_aniso(a.max_aniso)
                .with_lod_bias(a.lod_bias);
            ms.validate()?;
            let n = q.len() / 2;
            let uv = |i: usize| Vec2::new(q[2 * i], q[2 * i + 1]);
            let (levels, grads): (Vec<LevelQuery>, Vec<GradQuery>) = match (&a.lod, &a.grads) {
                (_, Some(g)) => {
                    let d = per_query(g, "derivatives", 4, n, "(du/dx, dv/dx, du/dy, dv/dy)")?;
                    let grads = (0..n)
                        .map(|i| GradQuery {
                            uv: uv(i),
                            dx: Vec2::new(d[4 * i], d[4 * i + 1]),
                            dy: Vec2::new(d[4 * i + 2], d[4 * i + 3]),
                        })
                        .collect();
                    (Vec::new(), grads)
                }
                (Some(l), None) => {
                    let l = per_query(l, "levels of detail", 1, n, "one lod")?;
                    let lv = (0..n).map(|i| LevelQuery {
                        uv: uv(i),
                        lod: l[i],
                    });
                    (lv.collect(), Vec::new())
                }
                (None, None) => {
                    let lv = (0..n).map(|i| LevelQuery {
                        uv: uv(i),
                        lod: 0.0,
                    });
                    (lv.collect(), Vec::new())
                }
            };
            let queries = if a.grads.is_some() {
                MipQueries::Grad(&grads)
            } else {
                MipQueries::Level(&levels)
            };
            let b = choose_backend(choice)?;
            let t = Instant::now();
            let chain = b.mip_chain_2d(&tex)?;
            let build = t.elapsed().as_secs_f64();
            let prepared = b.upload_mip_2d(&chain)?;
            let mut o = vec![0.0f32; n * tex.format().channels()];
            b.sample_2d_mip_into(&prepared, &ms, queries, &mut o)?;
            let (s, name) = (t.elapsed().as_secs_f64(), b.describe());
            let what = format!(
                "{}x{} {}, {} mip levels (built in {build:.6} s), mip filter {}, max aniso {}",
                tex.width(),
                tex.height(),
                tex.format().name(),
                chain.levels().len(),
                ms.mip_filter.name(),
                ms.max_aniso
            );
            (o, s, name, tex.format().channels(), what)
        }
        _ if a.mipmap => {
            return Err(crate::Error::Usage(
                "--mipmap samples 2D textures: give (N, 2) queries".into(),
            ))
        }
        2 => {
            let tex = load_texture(&a.texture)?;
            let queries: Vec<Vec2> = q.chunks_exact(2).map(Vec2::from_slice).collect();
            let b = choose_backend(choice)?;
            let t = Instant::now();
            let prepared = b.upload_2d(&tex)?;
            let mut o = vec![0.0f32; queries.len() * tex.format().channels()];
            b.sample_2d_into(&prepared, &sampler, &queries, &mut o)?;
            let (s, name) = (t.elapsed().as_secs_f64(), b.describe());
            if let Some(path) = &a.out_derivatives {
                let ch = tex.format().channels();
                let mut d = vec![0.0f32; queries.len() * 2 * ch];
                b.derivatives_2d_into(&prepared, &sampler, &queries, &mut d)?;
                npy::write_f32(path, &d, 2 * ch)?;
            }
            let what = format!("{}x{} {}", tex.width(), tex.height(), tex.format().name());
            (o, s, name, tex.format().channels(), what)
        }
        1 => {
            let tex = npy::read_texture_1d(&a.texture)?;
            let b = choose_backend(choice)?;
            let t = Instant::now();
            let o = b.sample_1d(&b.upload_1d(&tex)?, &sampler, &q)?;
            let name = b.describe();
            let ch = tex.format().channels();
            let what = format!("1D {} {}", tex.width(), tex.format().name());
            (
                keep_channels(&o, ch),
                t.elapsed().as_secs_f64(),
                name,
                ch,
                what,
            )
        }
        _ => {
            let tex = npy::read_texture_3d(&a.texture)?;
            let mut s3 = Sampler3d::new(filter, wraps[0]).with_border(border);
            s3.wrap = wraps;
            let queries: Vec<Vec3> = q.chunks_exact(3).map(Vec3::from_slice).collect();
            let b = choose_backend(choice)?;
            let t = Instant::now();
            let o = b.sample_3d(&b.upload_3d(&tex)?, &s3, &queries)?;
            let name = b.describe();
            let ch = tex.format().channels();
            let what = format!(
                "{}x{}x{} {}",
                tex.width(),
                tex.height(),
                tex.depth(),
                tex.format().name()
            );
            (
                keep_channels(&o, ch),
                t.elapsed().as_secs_f64(),
                name,
                ch,
                what,
            )
        }
    };
    let n = out.len() / channels;
    npy::write_f32(&a.out, &out, channels)?;
    eprintln!("backend: {name}");
    eprintln!("texture: {what}; queries: N = {n}");
    eprintln!(
        "sampling: {secs:.6} s ({:.1} M queries/s, texture upload included); total: {:.6} s",
        n as f64 / secs / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A per-query .npy of `cols` float32 columns for `n` queries.
fn per_query(path: &Path, what: &str, cols: u64, n: usize, each: &str) -> Result<Vec<f32>, Error> {
    let expected = format!("an ({n}, {cols}) float32 array: {each} per query");
    let (_, v) = npy::read_f32(
        path,
        what,
        |s| s.len() == 2 && s[0] == n as u64 && s[1] == cols,
        &expected,
    )?;
    Ok(v)
}

/// `sample --plan`: the texture stored and sampled as the plan says, on its backend.
fn sample_planned(a: &SampleArgs, path: &Path) -> Result<(), Error> {
    let plan = crate::io::read_plan(path)?;
    let b = crate::io::backend_of(&plan)?;
    let t = Instant::now();
    let (out, channels, bytes, fallbacks) = match plan.source.kind {
        texsample::TextureKind::D2 => {
            let (_, q) = npy::read_f32(
                &a.queries,
                "queries",
                |s| s.len() == 2 && s[1] == 2,
                "an (N, 2) float32 array of (u, v): the plan is for a 2D texture",
            )?;
            let queries: Vec<Vec2> = q.chunks_exact(2).map(Vec2::from_slice).collect();
            let planned = plan.prepare(&b, &load_texture(&a.texture)?)?;
            let mut out = vec![0.0f32; queries.len() * planned.channels()];
            planned.sample_into(&queries, &mut out)?;
            let c = planned.channels();
            (out, c, planned.texture_bytes(), planned.fallbacks())
        }
        texsample::TextureKind::D3 => {
            let (_, q) = npy::read_f32(
                &a.queries,
                "queries",
                |s| s.len() == 2 && s[1] == 3,
                "an (N, 3) float32 array of (u, v, w): the plan is for a 3D texture",
            )?;
            let queries: Vec<Vec3> = q.chunks_exact(3).map(Vec3::from_slice).collect();
            let planned = plan.prepare(&b, &npy::read_texture_3d(&a.texture)?)?;
            let mut out = vec![0.0f32; queries.len() * 4];
            planned.sample_into(&queries, &mut out)?;
            let ch = plan.source.format.channels();
            let kept = if ch == 4 {
                out
            } else {
                out.chunks_exact(4).map(|c| c[0]).collect()
            };
            (kept, ch, planned.texture_bytes(), planned.fallbacks())
        }
        texsample::TextureKind::Minified2d => {
            let (_, q) = npy::read_f32(
                &a.queries,
                "queries",
                |s| s.len() == 2 && s[1] == 2,
                "an (N, 2) float32 array of (u, v): the plan is for a 2D texture",
            )?;
            let n = q.len() / 2;
            let Some(g) = &a.grads else {
                return Err(crate::Error::Usage(
                    "the plan reads footprints: give --grads G.npy (N, 4) with the queries".into(),
                ));
            };
            let d = per_query(g, "derivatives", 4, n, "(du/dx, dv/dx, du/dy, dv/dy)")?;
            let queries = crate::io::grad_queries(&q, &d);
            let tex = texsample::Minified2d(load_texture(&a.texture)?);
            let planned = plan.prepare(&b, &tex)?;
            let mut out = vec![0.0f32; n * planned.channels()];
            planned.sample_into(&queries, &mut out)?;
            let c = planned.channels();
            (out, c, planned.texture_bytes(), planned.fallbacks())
        }
        texsample::TextureKind::Cube => {
            return Err(crate::Error::Usage(
                "the plan is for a cube map: apply it with texsample cube --plan".into(),
            ))
        }
    };
    let secs = t.elapsed().as_secs_f64();
    let n = out.len() / channels;
    npy::write_f32(&a.out, &out, channels)?;
    eprintln!("backend: {}", b.describe());
    eprintln!(
        "plan: {} ({bytes} bytes stored of {} as given){}",
        plan.choice,
        plan.source_bytes,
        if fallbacks > 0 {
            "; a query left [0, 1]: the wraps ran as given"
        } else {
            ""
        }
    );
    eprintln!(
        "sampling: {secs:.6} s ({:.1} M queries/s, texture preparation included)",
        n as f64 / secs / 1e6
    );
    Ok(())
}
