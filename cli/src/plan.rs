//! `texsample plan`: measure the variants of a 2D, 3D or cube lookup on a file of queries,
//! print the table, write the cheapest within the budget as JSON (`texsample sample --plan`
//! and `texsample cube --plan` apply it).

use crate::args::{parse_border, PlanArgs};
use crate::io::{load_cube, load_texture};
use crate::npy;
use crate::Error;
use std::path::{Path, PathBuf};
use texsample::{Cpu, Gpu, Metric, Plan, Plannable, Planner, Sampler, Sampler3d};

/// Where throughputs are cached: `$XDG_CACHE_HOME/texsample/calibration.json`, else
/// `$HOME/.cache/texsample/calibration.json`.
pub(crate) fn cache_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("texsample").join("calibration.json"))
}

/// (N, cols) float32 queries as `cols`-float records.
fn read_queries<Q: bytemuck::Pod>(path: &Path, what: &str, cols: u64) -> Result<Vec<Q>, Error> {
    let expected =
        format!("an (N, {cols}) float32 array: (N, 2) uv for 2D, (N, 3) for 3D and cubes");
    let (_, q) = npy::read_f32(path, what, |s| s.len() == 2 && s[1] == cols, &expected)?;
    Ok(bytemuck::cast_slice(&q).to_vec())
}

/// Columns of a query file.
fn columns(path: &Path) -> Result<u64, Error> {
    let (shape, _) = npy::read_f32(
        path,
        "queries",
        |s| s.len() == 2 && (2..=3).contains(&s[1]),
        "an (N, 2) float32 array of (u, v) for 2D, (N, 3) for 3D textures and cube maps",
    )?;
    Ok(shape[1])
}

fn run<T: Plannable>(
    a: &PlanArgs,
    tex: &T,
    sampler: T::UserSampler,
    cols: u64,
    metric: Metric,
) -> Result<Plan, Error> {
    let queries: Vec<T::Query> = read_queries(&a.queries, "queries", cols)?;
    let holdout: Option<Vec<T::Query>> = a
        .holdout
        .as_ref()
        .map(|h| read_queries(h, "held-out queries", cols))
        .transpose()?;
    run_with(a, tex, sampler, queries, holdout, metric)
}

fn run_with<T: Plannable>(
    a: &PlanArgs,
    tex: &T,
    sampler: T::UserSampler,
    queries: Vec<T::Query>,
    holdout: Option<Vec<T::Query>>,
    metric: Metric,
) -> Result<Plan, Error> {
    let use_gpu = match a.backends.as_str() {
        "cpu" => false,
        "all" => true,
        other => {
            return Err(texsample::Error::UnknownName {
                what: "backends",
                got: other.into(),
                expected: "cpu or all (the CPU, and the GPU when one opens)",
            }
            .into())
        }
    };
    let cpu = Cpu::new();
    let gpu = match use_gpu.then(Gpu::new) {
        Some(Ok(g)) => Some(g),
        Some(Err(e)) => {
            eprintln!("plan: no GPU ({e}); planning CPU variants only");
            None
        }
        None => None,
    };
    let mut p = Planner::new(tex, sampler)
        .with_cpu(&cpu)
        .with_calibration_ms(a.calibration_ms);
    if let Some(g) = &gpu {
        p = p.with_gpu(g);
    }
    if let Some(h) = &holdout {
        p = p.with_holdout(h);
    }
    if let Some(n) = a.scene_queries {
        p = p.with_scene_queries(n);
    }
    if !a.no_cache {
        if let Some(c) = cache_path() {
            p = p.with_cache_file(c);
        }
    }
    Ok(p.plan(&queries, a.max_error, metric)?)
}

pub fn plan(a: PlanArgs) -> Result<(), Error> {
    let metric: Metric = a.metric.parse()?;
    let wraps = a.wraps.parse()?;
    let border = parse_border(&a.border)?;
    if a.max_error.is_nan() || a.max_error < 0.0 {
        return Err(crate::Error::Usage(format!(
            "--max-error is {}: give a number >= 0",
            a.max_error
        )));
    }
    let cols = columns(&a.queries)?;
    let cross = if a.cube {
        a.texture.as_ref()
    } else {
        a.cross.as_ref()
    };
    let texture = if a.cube { None } else { a.texture.as_ref() };
    let plan = match (texture, cols) {
        (None, _) => {
            if cols != 3 {
                return Err(crate::Error::Usage(
                    "a cube map's queries are directions: give an (N, 3) array".into(),
                ));
            }
            let cube = load_cube(a.faces.as_ref(), cross)?;
            run(&a, &cube, border, 3, metric)?
        }
        (Some(t), 2) => {
            let tex = load_texture(t)?;
            let s = Sampler::default()
                .with_wrap_u(wraps[0])
                .with_wrap_v(wraps[1])
                .with_border(border);
            match &a.grads {
                None => run(&a, &tex, s, 2, metric)?,
                Some(g) => {
                    let (_, uv) = npy::read_f32(&a.queries, "queries", |_| true, "")?;
                    let n = uv.len() / 2;
                    let expected =
                        format!("an ({n}, 4) float32 array: (du/dx, dv/dx, du/dy, dv/dy)");
                    let (_, d) =
                        npy::read_f32(g, "derivatives", |s| s == [n as u64, 4], &expected)?;
                    let queries = crate::io::grad_queries(&uv, &d);
                    run_with(&a, &texsample::Minified2d(tex), s, queries, None, metric)?
                }
            }
        }
        (Some(t), _) => {
            let tex = npy::read_texture_3d(t)?;
            let mut s = Sampler3d::default().with_border(border);
            s.wrap = wraps;
            run(&a, &tex, s, 3, metric)?
        }
    };
    print!("{}", plan.table());
    std::fs::write(&a.out, plan.to_json())
        .map_err(|e| texsample::Error::io(format!("cannot write {}", a.out.display()), e))?;
    eprintln!("plan written to {}", a.out.display());
    Ok(())
}
