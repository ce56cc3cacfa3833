//! The planner: the cheapest variant of a 2D lookup within an error budget, measured on the
//! user's own queries.
//!
//! A [`Planner`] holds a texture (the full-precision truth: what the texture means) and the
//! sampler's wrap modes, border and matrix. On a sample of queries it measures every candidate
//! variant — storage format, filter, weight bits, a coarser mip level as the stored base,
//! backend — three ways:
//!
//! - a **bound** from a closed form, where one exists (see [`Candidate::bound`]);
//! - the **error** against the f64 bilinear reconstruction of the full-precision texture, with
//!   the user's wrap modes, on the sample and on held-out queries it did not choose by;
//! - the **throughput** on this machine (CPU threads, or the GPU including the query upload and
//!   the result readback), cached per machine and adapter.
//!
//! The [`Plan`] is the fastest candidate whose sample *and* held-out errors are within the
//! budget (max or RMS over every channel of every query), plus the whole table. It serializes to
//! JSON (`texsample plan` writes it, `texsample sample --plan` applies it) and applies with
//! [`Plan::prepare`]: the texture stored once at the chosen format and level, the sampler with
//! only what the plan uses.
//!
//! ```
//! use glam::{Vec2, Vec4};
//! use texsample::{Cpu, Filter, Metric, Planner, Sampler, Texture2d, Wrap};
//!
//! // A smooth 64x64 gradient: 8-bit storage and 8-bit weights are far within 1e-2.
//! let texels: Vec<Vec4> = (0..64 * 64)
//!     .map(|i| Vec4::splat((i % 64) as f32 / 63.0 * 0.5 + (i / 64) as f32 / 63.0 * 0.5))
//!     .collect();
//! let tex = Texture2d::from_rgba32f(64, 64, &texels)?;
//! let queries: Vec<Vec2> = (0..4000)
//!     .map(|i| Vec2::new(fastrand::f32(), fastrand::f32()))
//!     .collect();
//! let cpu = Cpu::new();
//! let plan = Planner::new(&tex, Sampler::new(Filter::Linear, Wrap::Clamp))
//!     .with_cpu(&cpu)
//!     .with_calibration_ms(5)
//!     .plan(&queries, 1e-2, Metric::Max)?;
//! assert!(plan.chosen().holdout_error <= 1e-2);
//! println!("{}", plan.table());
//!
//! // Apply it: the texture stored once as the plan says, then lookups as usual.
//! let backend = texsample::AnyBackend::Cpu(cpu);
//! let planned = plan.prepare(&backend, &tex)?;
//! let out = planned.sample(&queries)?;
//! assert_eq!(out.len(), queries.len());
//! # Ok::<(), texsample::Error>(())
//! ```

mod apply;
mod bounds;
pub(crate) mod calibrate;
mod kinds;
mod names;

pub(crate) use apply::stored_texture;
pub use apply::{PlannedTexture, PlannedTexture2d};
pub(crate) use kinds::{cube_to, CUBE_MODES, FLAT_MODES};
pub use kinds::{Minified2d, Plannable};

use crate::{Cpu, Error, Filter, Format, Gpu, Texture2d, Wrap};
use glam::{DVec4, Vec4};
pub(crate) use kinds::sealed::Kind;
use kinds::BackendRef;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which error the budget limits: the largest absolute difference over every channel of every
/// query, or the root mean square of those differences.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Largest absolute difference.
    Max,
    /// Root mean square difference.
    Rms,
}

impl Metric {
    /// "max" or "rms".
    pub fn name(self) -> &'static str {
        match self {
            Metric::Max => "max",
            Metric::Rms => "rms",
        }
    }
}

impl std::str::FromStr for Metric {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "max" => Ok(Metric::Max),
            "rms" => Ok(Metric::Rms),
            _ => Err(Error::UnknownName {
                what: "metric",
                got: s.into(),
                expected: "max or rms",
            }),
        }
    }
}

/// The backend a variant runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// [`Cpu`]: all threads of its pool.
    Cpu,
    /// [`Gpu`]: queries uploaded, results read back (the texture is uploaded once, untimed).
    Gpu,
}

impl BackendKind {
    /// "cpu" or "gpu".
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Cpu => "cpu",
            BackendKind::Gpu => "gpu",
        }
    }
}

/// One way to run the lookup: what the planner chooses between.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Variant {
    /// Storage format of the texture (same channel count as the source).
    #[serde(with = "names::format")]
    pub format: Format,
    /// Nearest or bilinear.
    #[serde(with = "names::filter")]
    pub filter: Filter,
    /// Fraction bits of the bilinear weights: 24 or 8 (nearest: 24, unused).
    pub weight_bits: u32,
    /// CPU or GPU.
    pub backend: BackendKind,
    /// The mip level stored as the base: 0 the texture itself, k its box-filtered level k
    /// (`max(1, side >> k)`), read at the same coordinates.
    pub level: u32,
    /// Cube maps: bilinear across face edges (Vulkan's seamless rule); false otherwise.
    #[serde(default)]
    pub seamless: bool,
    /// Mip-mapped lookups ([`Minified2d`]): between levels nearest or linear (trilinear);
    /// `None` reads the stored base only (no mips), as every other kind does.
    #[serde(default, with = "names::opt_filter")]
    pub mip_filter: Option<Filter>,
    /// Anisotropic taps at most (1: isotropic).
    #[serde(default = "one_tap")]
    pub max_aniso: u32,
}

fn one_tap() -> u32 {
    1
}

impl Variant {
    /// What the errors are measured against: full precision (rgba32float, or r32float for
    /// one channel), bilinear, 24-bit weights, level 0, seamless (the CPU's).
    pub fn truth(format: Format) -> Variant {
        Variant {
            format: if format.channels() == 4 {
                Format::Rgba32Float
            } else {
                Format::R32Float
            },
            filter: Filter::Linear,
            weight_bits: 24,
            backend: BackendKind::Cpu,
            level: 0,
            seamless: true,
            mip_filter: None,
            max_aniso: 1,
        }
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} {}-bit {} level {}{}{}{}",
            self.format.name(),
            self.filter.name(),
            self.weight_bits,
            self.backend.name(),
            self.level,
            if self.seamless { " seamless" } else { "" },
            match self.mip_filter {
                Some(Filter::Linear) => " trilinear",
                Some(Filter::Nearest) => " nearest-mip",
                None => "",
            },
            if self.max_aniso > 1 {
                format!(" aniso {}", self.max_aniso)
            } else {
                String::new()
            }
        )
    }
}

/// One row of a plan's table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The variant.
    #[serde(flatten)]
    pub variant: Variant,
    /// The closed-form bound on the largest error against the full-precision bilinear lookup,
    /// `None` where there is none (a coarser level: its error depends on the detail it drops;
    /// a cube map read with nearest or clamped at the face edges). The sum of the terms that
    /// apply, each computed from the texture itself:
    /// - f32 arithmetic: `2^-20 max|t|` (a handful of roundings of values up to `max|t|`) plus
    ///   `2^-24 (Dx + Dy (+ Dz))` (24-bit weights, which the reference takes as exact), with
    ///   `Dx`, `Dy`, `Dz` the largest difference between neighbours along each axis (wrap pairs
    ///   included), over channels (cube maps: the range of their values);
    /// - storage: the largest `|t - stored(t)|` over the texels (half and 8-bit rounding: a
    ///   bilinear blend is a convex combination, so its error is at most its texels' largest);
    /// - 8-bit weights: each weight is off by at most 2^-9, so `2^-9 (Dx + Dy (+ Dz))` (plus
    ///   the storage error twice per axis, the neighbours having been rounded);
    /// - nearest against bilinear: the nearest texel is the corner whose weights are >= 1/2 on
    ///   every axis, so `(Dx + Dy (+ Dz)) / 2`.
    #[serde(with = "names::finite_or_null")]
    pub bound: Option<f64>,
    /// The error on the sample the planner chose by, in the plan's metric.
    #[serde(with = "names::inf_as_null")]
    pub measured_error: f64,
    /// The error on the held-out queries, in the plan's metric.
    #[serde(with = "names::inf_as_null")]
    pub holdout_error: f64,
    /// Millions of queries a second at the calibration size, this machine.
    pub mq_per_s: f64,
    /// Bytes of texture memory the variant stores.
    pub texture_bytes: u64,
}

/// The sampler settings a plan keeps from the user's (the planner chooses the filter, the
/// weight bits and, for cubes, seamless).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanSampler {
    /// Wrap modes, u, v (, w); none for cube maps.
    #[serde(with = "names::wraps")]
    pub wrap: Vec<Wrap>,
    /// Border color, and for cube maps the color of directions that select no face (NaN
    /// written as null).
    #[serde(with = "names::vec4_nan_null")]
    pub border: Vec4,
    /// The texture matrix, columns first (9 or 16 numbers); `None` also when the user's was
    /// the identity (no matrix path).
    pub matrix: Option<Vec<f32>>,
}

impl PlanSampler {
    /// Some wrap runs cheaper when every query is in [0, 1].
    fn inside_changes(&self) -> bool {
        self.wrap.iter().any(|w| wrap_for(*w, true) != *w)
    }
}

/// The wrap mode to run for `w`; with `inside` (every coordinate in [0, 1]) the one that reads
/// the same texels for such coordinates: mirror's index arithmetic (a period of 2n, a
/// reflection) gives clamp's indices there (-1 -> 0, n -> n - 1, the rest unchanged), so it
/// becomes clamp; the others stay.
pub(crate) fn wrap_for(w: Wrap, inside: bool) -> Wrap {
    match w {
        Wrap::Mirror if inside => Wrap::Clamp,
        w => w,
    }
}

/// Which kind of texture a plan is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TextureKind {
    /// [`Texture2d`], queries (u, v).
    #[serde(rename = "2d")]
    D2,
    /// [`crate::Texture3d`], queries (u, v, w).
    #[serde(rename = "3d")]
    D3,
    /// [`crate::TextureCube`], queries are directions.
    #[serde(rename = "cube")]
    Cube,
    /// [`Minified2d`]: a 2D texture looked up by footprint, queries (u, v) and derivatives.
    #[serde(rename = "2d-footprint")]
    Minified2d,
}

/// The texture a plan was made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanSource {
    /// 2D, 3D or cube.
    pub kind: TextureKind,
    /// Width in texels (cube maps: the face side).
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Depth in texels (1 for 2D, 6 faces for cube maps).
    pub depth: u32,
    /// Its format.
    #[serde(with = "names::format")]
    pub format: Format,
}

/// The planner's answer: the chosen variant and the table it was chosen from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The metric the budget limits.
    pub metric: Metric,
    /// The budget.
    pub max_error: f64,
    /// The variant chosen: the cheapest whose sample and held-out errors are within budget
    /// (fastest, throughputs within [`SPEED_STEP`] counting as equal; then fewest bytes; then
    /// smallest error).
    pub choice: Variant,
    /// Every coordinate of every query of the sample and the held-out set lay in [0, 1] (no
    /// matrix) and a wrap is mirror: the plan runs mirror as clamp (the same bits there), after
    /// checking the queries at run time; a call with a query outside runs the wraps as given.
    pub inside_unit: bool,
    /// Candidates whose sample error was within budget but whose held-out error was not, in
    /// the order the planner stepped past them.
    pub holdout_rejected: Vec<Variant>,
    /// The texture the plan was made for.
    pub source: PlanSource,
    /// Wrap modes, border, matrix.
    pub sampler: PlanSampler,
    /// Where the throughputs were measured: the CPU and (if any) the GPU adapter.
    pub devices: Vec<String>,
    /// Queries in the sample and held out, and the calibration size.
    pub sample_queries: usize,
    /// Held-out queries.
    pub holdout_queries: usize,
    /// Queries each calibration run timed.
    pub calibration_queries: usize,
    /// Bytes the chosen variant stores, and what the full-precision texture takes.
    pub texture_bytes: u64,
    /// Bytes of the texture as given.
    pub source_bytes: u64,
    /// Every candidate, fastest first.
    pub candidates: Vec<Candidate>,
}

/// Both metrics of one candidate on one set of queries.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Errors {
    max: f64,
    rms: f64,
}

impl Errors {
    fn get(&self, m: Metric) -> f64 {
        match m {
            Metric::Max => self.max,
            Metric::Rms => self.rms,
        }
    }
}

/// One measured candidate, both metrics.
#[derive(Clone, Debug)]
struct Row {
    variant: Variant,
    bound: Option<f64>,
    sample: Errors,
    holdout: Errors,
    mq_per_s: f64,
    texture_bytes: u64,
}

/// Every candidate measured once: choose from it under any budget and metric
/// ([`PlanTable::choose`]) without measuring again.
#[derive(Clone, Debug)]
pub struct PlanTable {
    rows: Vec<Row>,
    inside_unit: bool,
    source: PlanSource,
    sampler: PlanSampler,
    devices: Vec<String>,
    sample_queries: usize,
    holdout_queries: usize,
    calibration_queries: usize,
}

/// Where the held-out queries come from.
#[derive(Clone, Copy, Debug)]
enum Holdout<'a, Q> {
    /// Every fourth query of the sample (index 3 mod 4) is held out.
    Split,
    /// The caller's.
    Given(&'a [Q]),
}

/// Measures the candidates of a lookup on a sample of queries and plans under a budget; see
/// the [module](crate::plan) documentation. `T` is [`Texture2d`] (queries `Vec2`, a
/// [`crate::Sampler`]), [`crate::Texture3d`] (`Vec3`, a [`crate::Sampler3d`]) or
/// [`crate::TextureCube`] (directions `Vec3`, the color of directions that select no face).
pub struct Planner<'a, T: Plannable = Texture2d> {
    texture: &'a T,
    sampler: T::UserSampler,
    cpu: Option<&'a Cpu>,
    gpu: Option<&'a Gpu>,
    holdout: Holdout<'a, T::Query>,
    scene_queries: Option<usize>,
    calibration_ms: u64,
    cache: Option<PathBuf>,
    max_level: u32,
}

/// Throughputs within one step of this ratio count as equal when choosing: the run-to-run noise
/// of a shared machine (5%).
pub const SPEED_STEP: f64 = 1.05;

/// The step of a throughput on the [`SPEED_STEP`] ladder: equal steps are equally fast.
pub(crate) fn speed_step(mq_per_s: f64) -> i64 {
    (mq_per_s.max(1e-12).ln() / SPEED_STEP.ln()).floor() as i64
}

/// What the choice reads of a candidate: its throughput, its bytes, and its errors on the
/// sample and on the held-out set, in the budget's metric.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cost {
    pub mq_per_s: f64,
    pub bytes: u64,
    pub seen: f64,
    pub held: f64,
}

impl Cost {
    fn worst(&self) -> f64 {
        self.seen.max(self.held)
    }
}

/// The order candidates are tried in: faster steps first, then fewer bytes, then the smaller
/// error (what equal speed buys for free).
pub(crate) fn order(costs: &[Cost]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| {
        let (a, b) = (&costs[a], &costs[b]);
        speed_step(b.mq_per_s)
            .cmp(&speed_step(a.mq_per_s))
            .then(a.bytes.cmp(&b.bytes))
            .then(a.worst().total_cmp(&b.worst()))
    });
    order
}

/// The choice under a budget, for the 2D/3D/cube planner and the scenes' alike.
pub(crate) enum Pick {
    /// The first candidate in [`order`] within budget on both sets, and those before it that
    /// only the held-out set rejected.
    Chosen { index: usize, rejected: Vec<usize> },
    /// None is: the one with the smallest error on either set.
    Nothing { best: usize },
}

/// Picks under `max_error` (at least one candidate).
pub(crate) fn pick(costs: &[Cost], max_error: f64) -> Pick {
    let mut rejected = Vec::new();
    for i in order(costs) {
        if costs[i].seen > max_error {
            continue;
        }
        if costs[i].held > max_error {
            rejected.push(i);
            continue;
        }
        return Pick::Chosen { index: i, rejected };
    }
    let best = (0..costs.len())
        .min_by(|&a, &b| costs[a].worst().total_cmp(&costs[b].worst()))
        .expect("at least one candidate");
    Pick::Nothing { best }
}

/// A budget must be a number >= 0.
pub(crate) fn check_budget(max_error: f64) -> Result<(), Error> {
    if max_error.is_nan() || max_error < 0.0 {
        return Err(Error::BadPlan(format!(
            "the error budget is {max_error}: give a number >= 0"
        )));
    }
    Ok(())
}

/// The most queries a calibration run times (the sample repeated up to the scene's size).
pub const MAX_CALIBRATION_QUERIES: usize = 1 << 22;

impl<'a, T: Plannable> Planner<'a, T> {
    /// A planner for lookups of `texture` (the truth the errors are measured against) with
    /// `sampler`'s wrap modes, border and matrix (its filter and weight bits are what the
    /// planner chooses). Without [`Planner::with_cpu`] it plans for a [`Cpu::new`] of its own;
    /// GPU candidates come with [`Planner::with_gpu`].
    pub fn new(texture: &'a T, sampler: T::UserSampler) -> Self {
        Planner {
            texture,
            sampler,
            cpu: None,
            gpu: None,
            holdout: Holdout::Split,
            scene_queries: None,
            calibration_ms: 30,
            cache: None,
            max_level: 3,
        }
    }

    /// Includes CPU candidates run on `cpu`.
    pub fn with_cpu(mut self, cpu: &'a Cpu) -> Self {
        self.cpu = Some(cpu);
        self
    }

    /// Includes GPU candidates run on `gpu`.
    pub fn with_gpu(mut self, gpu: &'a Gpu) -> Self {
        self.gpu = Some(gpu);
        self
    }

    /// Validates on `holdout` instead of every fourth query of the sample.
    pub fn with_holdout(mut self, holdout: &'a [T::Query]) -> Self {
        self.holdout = Holdout::Given(holdout);
        self
    }

    /// Times each candidate on `n` queries (the sample repeated; at most
    /// [`MAX_CALIBRATION_QUERIES`]): the scene's size, where per-call costs (GPU transfers,
    /// thread start-up) weigh differently than on the sample.
    pub fn with_scene_queries(mut self, n: usize) -> Self {
        self.scene_queries = Some(n);
        self
    }

    /// Time spent timing each candidate (default 30 ms; at least two runs after a warm-up,
    /// the fastest counts).
    pub fn with_calibration_ms(mut self, ms: u64) -> Self {
        self.calibration_ms = ms;
        self
    }

    /// Keeps throughputs in `path` (JSON), keyed by machine, adapter, variant, texture size and
    /// the queries' fingerprint, and reads them from there instead of timing again.
    pub fn with_cache_file(mut self, path: impl Into<PathBuf>) -> Self {
        self.cache = Some(path.into());
        self
    }

    /// The coarsest mip level tried as the stored base (default 3; 0 keeps full resolution).
    pub fn with_max_level(mut self, level: u32) -> Self {
        self.max_level = level;
        self
    }

    /// Measures every candidate on `queries` (and the held-out set).
    pub fn measure(&self, queries: &[T::Query]) -> Result<PlanTable, Error> {
        let sampler = T::plan_sampler(&self.sampler)?;
        let (seen, held): (Vec<T::Query>, Vec<T::Query>) = match self.holdout {
            Holdout::Split => {
                let seen = queries
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| i % 4 != 3)
                    .map(|(_, q)| *q);
                let held = queries.iter().skip(3).step_by(4).copied();
                (seen.collect(), held.collect())
            }
            Holdout::Given(h) => (queries.to_vec(), h.to_vec()),
        };
        if seen.is_empty() || held.is_empty() {
            return Err(Error::BadPlan(format!(
                "{} sample and {} held-out queries: give at least one of each (without a \
                 held-out set, at least 4 queries, every fourth is held out)",
                seen.len(),
                held.len()
            )));
        }
        let own_cpu;
        let cpu = match self.cpu {
            Some(c) => c,
            None => {
                own_cpu = Cpu::new();
                &own_cpu
            }
        };
        let inside_unit = sampler.matrix.is_none()
            && sampler.inside_changes()
            && T::inside(&seen)
            && T::inside(&held);
        let ref_seen = self.texture.truth(&sampler, &seen);
        let ref_held = self.texture.truth(&sampler, &held);
        let stats = self.texture.stats(&sampler);
        let n_cal = self
            .scene_queries
            .unwrap_or(seen.len())
            .clamp(1, MAX_CALIBRATION_QUERIES);
        let calib: Vec<T::Query> = seen.iter().copied().cycle().take(n_cal).collect();
        let source = self.texture.source();
        let channels = self.texture.out_channels();
        let mut timer = calibrate::Timer::new(
            self.cache.clone(),
            self.calibration_ms,
            cpu,
            self.gpu,
            &source,
            &calib,
            channels,
        );
        let mut rows = Vec::new();
        let mut backends = vec![(BackendKind::Cpu, BackendRef::Cpu(cpu))];
        backends.extend(self.gpu.map(|g| (BackendKind::Gpu, BackendRef::Gpu(g))));
        for (level, base) in self.texture.levels(self.max_level).into_iter().enumerate() {
            for format in formats_for(source.format) {
                let stored = base.to_format(format);
                // Closed forms exist at full resolution only.
                let store_err = (level == 0).then(|| self.texture.storage_error(&stored));
                for &(kind, b) in &backends {
                    let tex = T::upload(b, &stored)?;
                    for m in T::modes() {
                        let variant = Variant {
                            format,
                            backend: kind,
                            level: level as u32,
                            ..*m
                        };
                        let run = |q: &[T::Query]| -> Result<Vec<f32>, Error> {
                            let mut out = vec![0.0; q.len() * channels];
                            T::sample_into(b, &tex, &sampler, &variant, false, q, &mut out)?;
                            Ok(out)
                        };
                        let ch = source.format.channels();
                        let err_seen = errors(&run(&seen)?, &ref_seen, channels, ch);
                        let err_held = errors(&run(&held)?, &ref_held, channels, ch);
                        let mq_per_s = timer.mq_per_s(&variant, inside_unit, |q, out| {
                            let inside = inside_unit && T::inside(q);
                            T::sample_into(b, &tex, &sampler, &variant, inside, q, out)
                        })?;
                        rows.push(Row {
                            variant,
                            bound: store_err.and_then(|e| stats.bound(&variant, e)),
                            sample: err_seen,
                            holdout: err_held,
                            mq_per_s,
                            texture_bytes: stored.bytes(),
                        });
                    }
                }
            }
        }
        timer.save()?;
        rows.sort_by(|a, b| {
            b.mq_per_s
                .total_cmp(&a.mq_per_s)
                .then(a.texture_bytes.cmp(&b.texture_bytes))
        });
        Ok(PlanTable {
            rows,
            inside_unit,
            source,
            sampler,
            devices: timer.devices(),
            sample_queries: seen.len(),
            holdout_queries: held.len(),
            calibration_queries: n_cal,
        })
    }

    /// [`Planner::measure`], then [`PlanTable::choose`].
    pub fn plan(
        &self,
        queries: &[T::Query],
        max_error: f64,
        metric: Metric,
    ) -> Result<Plan, Error> {
        self.measure(queries)?.choose(max_error, metric)
    }
}

/// The storage formats with the source's channel count.
pub(crate) fn formats_for(source: Format) -> Vec<Format> {
    if source.channels() == 4 {
        vec![Format::Rgba32Float, Format::Rgba16Float, Format::Rgba8Unorm]
    } else {
        vec![Format::R32Float, Format::R8Unorm]
    }
}

/// Max and RMS of `|out - truth|` over the first `channels` floats of each `stride` (the
/// texture's channels) of every query (a NaN where the truth is NaN counts as no error;
/// anywhere else as an infinite one).
fn errors(out: &[f32], truth: &[DVec4], stride: usize, channels: usize) -> Errors {
    let (mut max, mut sum) = (0.0f64, 0.0f64);
    for (o, t) in out.chunks_exact(stride).zip(truth) {
        for (c, &v) in o.iter().take(channels).enumerate() {
            let t = t[c];
            let d = match (t.is_nan(), v.is_nan()) {
                (true, true) => 0.0,
                (false, false) if t == v as f64 => 0.0,
                (false, false) => (v as f64 - t).abs(),
                _ => f64::INFINITY,
            };
            max = max.max(d);
            sum += d * d;
        }
    }
    let n = (truth.len() * channels).max(1) as f64;
    Errors {
        max,
        rms: (sum / n).sqrt(),
    }
}

impl PlanTable {
    /// The cheapest candidate whose sample and held-out errors (in `metric`) are at most
    /// `max_error`: the fastest, throughputs on one step of the [`SPEED_STEP`] ladder (5%)
    /// counting as equal, then the fewest bytes, then the smallest error; [`Error::Budget`]
    /// (naming the best error reachable) when none is.
    pub fn choose(&self, max_error: f64, metric: Metric) -> Result<Plan, Error> {
        check_budget(max_error)?;
        let costs: Vec<Cost> = self
            .rows
            .iter()
            .map(|r| Cost {
                mq_per_s: r.mq_per_s,
                bytes: r.texture_bytes,
                seen: r.sample.get(metric),
                held: r.holdout.get(metric),
            })
            .collect();
        let (choice, rejected) = match pick(&costs, max_error) {
            Pick::Chosen { index, rejected } => (
                &self.rows[index],
                rejected.iter().map(|&i| self.rows[i].variant).collect(),
            ),
            Pick::Nothing { best } => {
                return Err(Error::Budget {
                    metric: metric.name(),
                    budget: max_error,
                    best: costs[best].worst(),
                    best_variant: self.rows[best].variant.to_string(),
                })
            }
        };
        Ok(Plan {
            metric,
            max_error,
            choice: choice.variant,
            inside_unit: self.inside_unit,
            holdout_rejected: rejected,
            source: self.source,
            sampler: self.sampler.clone(),
            devices: self.devices.clone(),
            sample_queries: self.sample_queries,
            holdout_queries: self.holdout_queries,
            calibration_queries: self.calibration_queries,
            texture_bytes: choice.texture_bytes,
            source_bytes: (self.source.width as u64)
                * (self.source.height as u64)
                * (self.source.depth as u64)
                * self.source.format.texel_bytes() as u64,
            candidates: self
                .rows
                .iter()
                .map(|r| Candidate {
                    variant: r.variant,
                    bound: r.bound,
                    measured_error: r.sample.get(metric),
                    holdout_error: r.holdout.get(metric),
                    mq_per_s: r.mq_per_s,
                    texture_bytes: r.texture_bytes,
                })
                .collect(),
        })
    }
}

impl Plan {
    /// The chosen candidate's row.
    pub fn chosen(&self) -> &Candidate {
        self.candidates
            .iter()
            .find(|c| c.variant == self.choice)
            .expect("the choice is one of the candidates")
    }

    /// The plan as JSON (`texsample plan --out`).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a plan always serializes")
    }

    /// A plan from [`Plan::to_json`]'s text.
    pub fn from_json(text: &str) -> Result<Plan, Error> {
        serde_json::from_str(text).map_err(|e| Error::BadPlan(format!("cannot read the plan: {e}")))
    }

    /// The table as text: one line a candidate, the choice marked.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<12} {:<8} {:>4} {:<4} {:>5} {:>10} {:>12} {:>12} {:>9} {:>10}\n",
            "format",
            "filter",
            "bits",
            "on",
            "level",
            "bound",
            "sample",
            "held-out",
            "Mq/s",
            "bytes"
        );
        for c in &self.candidates {
            let v = &c.variant;
            let bound = c.bound.map_or("none".to_string(), |b| format!("{b:.2e}"));
            let mark = if *v == self.choice { " <- chosen" } else { "" };
            s += &format!(
                "{:<12} {:<8} {:>4} {:<4} {:>5} {:>10} {:>12.3e} {:>12.3e} {:>9.1} {:>10}{mark}\n",
                v.format.name(),
                v.filter.name(),
                v.weight_bits,
                v.backend.name(),
                v.level,
                bound,
                c.measured_error,
                c.holdout_error,
                c.mq_per_s,
                c.texture_bytes
            );
        }
        s += &format!(
            "{} error budget {:e}: {} ({:.1} Mq/s, {} bytes of {} as given){}\n",
            self.metric.name(),
            self.max_error,
            self.choice,
            self.chosen().mq_per_s,
            self.texture_bytes,
            self.source_bytes,
            if self.inside_unit {
                "; every query in [0, 1]: mirror runs as clamp"
            } else {
                ""
            }
        );
        s
    }
}
