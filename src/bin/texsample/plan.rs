//! `texsample plan`: measure the variants of a 2D lookup on a file of queries, print the table,
//! write the cheapest within the budget as JSON (`texsample sample --plan` applies it).

use crate::args::{parse_border, PlanArgs};
use crate::io::load_texture;
use crate::npy;
use glam::Vec2;
use std::path::PathBuf;
use texsample::{Cpu, Error, Gpu, Metric, Planner, Sampler, Wrap};

/// Where throughputs are cached: `$XDG_CACHE_HOME/texsample/calibration.json`, else
/// `$HOME/.cache/texsample/calibration.json`.
fn cache_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("texsample").join("calibration.json"))
}

fn read_queries(path: &std::path::Path, what: &str) -> Result<Vec<Vec2>, Error> {
    let (_, q) = npy::read_f32(
        path,
        what,
        |s| s.len() == 2 && s[1] == 2,
        "an (N, 2) float32 array of (u, v): the planner plans 2D lookups",
    )?;
    Ok(q.chunks_exact(2).map(Vec2::from_slice).collect())
}

pub fn plan(a: PlanArgs) -> Result<(), Error> {
    let metric: Metric = a.metric.parse()?;
    let wrap_of = |axis: &Option<String>| -> Result<Wrap, Error> {
        a.wrap
            .as_deref()
            .or(axis.as_deref())
            .unwrap_or("repeat")
            .parse::<Wrap>()
    };
    let sampler = Sampler::default()
        .with_wrap_u(wrap_of(&a.wrap_u)?)
        .with_wrap_v(wrap_of(&a.wrap_v)?)
        .with_border(parse_border(&a.border)?);
    if a.max_error.is_nan() || a.max_error < 0.0 {
        return Err(Error::BadPlan(format!(
            "--max-error is {}: give a number >= 0",
            a.max_error
        )));
    }
    let use_gpu = match a.backends.as_str() {
        "cpu" => false,
        "all" => true,
        other => {
            return Err(Error::UnknownName {
                what: "backends",
                got: other.into(),
                expected: "cpu or all (the CPU, and the GPU when one opens)",
            })
        }
    };
    let tex = load_texture(&a.texture)?;
    let queries = read_queries(&a.queries, "queries")?;
    let holdout = a
        .holdout
        .as_ref()
        .map(|h| read_queries(h, "held-out queries"))
        .transpose()?;
    let cpu = Cpu::new();
    let gpu = match use_gpu.then(Gpu::new) {
        Some(Ok(g)) => Some(g),
        Some(Err(e)) => {
            eprintln!("plan: no GPU ({e}); planning CPU variants only");
            None
        }
        None => None,
    };
    let mut p = Planner::new(&tex, sampler)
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
    let table = p.measure(&queries)?;
    let plan = table.choose(a.max_error, metric)?;
    print!("{}", plan.table());
    std::fs::write(&a.out, plan.to_json())
        .map_err(|e| Error::Io(format!("cannot write {}: {e}", a.out.display())))?;
    eprintln!("plan written to {}", a.out.display());
    Ok(())
}
