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
mod choose;
mod footprint;
mod kinds;
mod names;
mod planner;

pub(crate) use apply::stored_texture;
pub use apply::{PlannedTexture, PlannedTexture2d};
pub(crate) use calibrate::{interleaved, tie_tolerance, Timing};
pub use choose::SPEED_TOLERANCE;
pub(crate) use choose::{by_speed, check_budget, pick, Cost, Pick};
pub use footprint::Minified2d;
pub(crate) use kinds::cube_to;
pub use kinds::Plannable;
pub(crate) use planner::formats_for;
pub use planner::{Planner, MAX_CALIBRATION_QUERIES};

use crate::PlanProblem;
use crate::{Error, Filter, Format, Wrap};
use glam::Vec4;
pub(crate) use kinds::sealed::Kind;
use serde::{Deserialize, Serialize};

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
    /// [`Cpu`](crate::Cpu): all threads of its pool.
    Cpu,
    /// [`Gpu`](crate::Gpu): queries uploaded, results read back (the texture is uploaded once, untimed).
    Gpu,
}

impl From<crate::AnyBackendRef<'_>> for BackendKind {
    fn from(b: crate::AnyBackendRef<'_>) -> Self {
        match b {
            crate::AnyBackendRef::Cpu(_) => BackendKind::Cpu,
            crate::AnyBackendRef::Gpu(_) => BackendKind::Gpu,
        }
    }
}

impl From<&crate::AnyBackend> for BackendKind {
    fn from(b: &crate::AnyBackend) -> Self {
        b.by_ref().into()
    }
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

impl Variant {
    /// What the format, filter, bits and level columns do not say: `seamless`, `trilinear`,
    /// `nearest-mip`, with ` aniso N`; `-` for none.
    pub fn mode(&self) -> String {
        let mut m = String::new();
        if self.seamless {
            m += "seamless";
        }
        match self.mip_filter {
            Some(Filter::Nearest) => m += "nearest-mip",
            Some(_) => m += "trilinear",
            None => {}
        }
        if self.max_aniso > 1 {
            m += &format!(" aniso {}", self.max_aniso);
        }
        if m.is_empty() {
            m.push('-');
        }
        m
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
                Some(Filter::Nearest) => " nearest-mip",
                Some(_) => " trilinear",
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
    /// [`crate::Texture2d`], queries (u, v).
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
    /// The variant chosen: of the candidates whose sample and held-out errors are within
    /// budget, those within the tie tolerance ([`Plan::speed_tolerance`]) of the fastest of
    /// them count as equally fast, and of these the one with the fewest bytes, then the
    /// smallest error, is chosen.
    pub choice: Variant,
    /// Every coordinate of every query of the sample and the held-out set lay in [0, 1] (no
    /// matrix) and a wrap is mirror: the plan runs mirror as clamp (the same bits there), after
    /// checking the queries at run time; a call with a query outside runs the wraps as given.
    pub inside_unit: bool,
    /// Candidates whose sample error was within budget but whose held-out error was not, and
    /// that were at least as fast as the tie tolerance's floor under the fastest within
    /// budget (they would have competed), fastest first.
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
    /// How many candidates' throughputs came from the calibration cache (not timed now).
    #[serde(default)]
    pub cached_timings: usize,
    /// Throughputs within this fraction of the fastest counted as equal: four times the
    /// median noise of the fastest runs measured (how far a candidate's fastest run moves
    /// between the even and the odd timing rounds), at least [`SPEED_TOLERANCE`], at most 50%.
    #[serde(default)]
    pub speed_tolerance: f64,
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
    cached_timings: usize,
    speed_tolerance: f64,
    sample_queries: usize,
    holdout_queries: usize,
    calibration_queries: usize,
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
        serde_json::from_str(text).map_err(|e| {
            Error::BadPlan(PlanProblem::File {
                message: e.to_string(),
            })
        })
    }

    /// The table as text: one line a candidate, the choice marked.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<12} {:<8} {:>4} {:<4} {:>5} {:<14} {:>10} {:>12} {:>12} {:>9} {:>10}\n",
            "format",
            "filter",
            "bits",
            "on",
            "level",
            "mode",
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
                "{:<12} {:<8} {:>4} {:<4} {:>5} {:<14} {:>10} {:>12.3e} {:>12.3e} {:>9.1} {:>10}{mark}\n",
                v.format.name(),
                v.filter.name(),
                v.weight_bits,
                v.backend.name(),
                v.level,
                v.mode(),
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
        let timed = self.candidates.len().saturating_sub(self.cached_timings);
        s += &format!(
            "throughputs: {timed} timed now, {} from the calibration cache{}; speed ties within {:.0}%\n",
            self.cached_timings,
            if self.cached_timings > 0 {
                " (--no-cache times them again)"
            } else {
                ""
            },
            self.speed_tolerance * 100.0
        );
        s
    }
}
