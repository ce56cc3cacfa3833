//! The planner: candidates measured on the user's queries (errors against the kind's f64
//! truth, bounds, throughput), into a [`PlanTable`].

use super::calibrate;
use super::{BackendKind, Errors, Metric, Plan, PlanTable, Plannable, Row, Variant};
use crate::AnyBackendRef;
use crate::PlanProblem;
use crate::{Cpu, Error, Format, Gpu, Texture2d};
use glam::DVec4;
use std::path::PathBuf;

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

    /// Time spent timing each candidate (default 30 ms): all candidates are timed together, in
    /// two independent passes of half that each (the second on textures uploaded anew), each
    /// at least 8 interleaved rounds after a warm-up and on up to three times as long while
    /// the noise is high; the fastest run counts.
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
            return Err(Error::BadPlan(PlanProblem::Queries {
                sample: seen.len(),
                held_out: held.len(),
            }));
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
            calib,
            channels,
        );
        let mut backends = vec![(BackendKind::Cpu, AnyBackendRef::Cpu(cpu))];
        backends.extend(self.gpu.map(|g| (BackendKind::Gpu, AnyBackendRef::Gpu(g))));
        let levels = self.texture.levels(self.max_level);
        // Every stored texture (level x format) on every backend, uploaded anew for each timing
        // pass.
        let store_all = || -> Result<Vec<Stored<T>>, Error> {
            let mut all = Vec::new();
            for (level, base) in levels.iter().enumerate() {
                for format in formats_for(source.format) {
                    let stored = base.to_format(format);
                    for &(kind, b) in &backends {
                        all.push(Stored {
                            level: level as u32,
                            format,
                            kind,
                            b,
                            bytes: stored.bytes(),
                            tex: T::upload(b, &stored)?,
                            // Closed forms exist at full resolution only.
                            store_err: (level == 0).then(|| self.texture.storage_error(&stored)),
                        });
                    }
                }
            }
            Ok(all)
        };
        let mut stored = store_all()?;
        // Errors now; throughputs below, all candidates timed together.
        let mut rows = Vec::new();
        let mut row_stored = Vec::new();
        for (si, st) in stored.iter().enumerate() {
            for m in T::modes() {
                let variant = Variant {
                    format: st.format,
                    backend: st.kind,
                    level: st.level,
                    ..*m
                };
                let run = |q: &[T::Query]| -> Result<Vec<f32>, Error> {
                    let mut out = vec![0.0; q.len() * channels];
                    T::sample_into(st.b, &st.tex, &sampler, &variant, false, q, &mut out)?;
                    Ok(out)
                };
                let ch = source.format.channels();
                rows.push(Row {
                    variant,
                    bound: st.store_err.and_then(|e| stats.bound(&variant, e)),
                    sample: errors(&run(&seen)?, &ref_seen, channels, ch),
                    holdout: errors(&run(&held)?, &ref_held, channels, ch),
                    mq_per_s: f64::NAN,
                    texture_bytes: st.bytes,
                });
                row_stored.push(si);
            }
        }
        let variants: Vec<Variant> = rows.iter().map(|r| r.variant).collect();
        let cached = timer.cached(&variants, inside_unit);
        let todo: Vec<usize> = (0..rows.len()).filter(|&i| cached[i].is_none()).collect();
        for (r, c) in rows.iter_mut().zip(&cached) {
            r.mq_per_s = c.unwrap_or(f64::NAN);
        }
        if !todo.is_empty() {
            // Two independent passes: the second on textures uploaded anew and buffers at new
            // addresses, so that the noise the tie tolerance is made of includes what changes
            // from one calibration to the next, not only from one round to the next.
            let mut passes = Vec::new();
            for pass in 0..2 {
                if pass == 1 {
                    drop(std::mem::take(&mut stored));
                    stored = store_all()?;
                    timer.fresh_buffers();
                }
                passes.push(timer.time_pass(&todo, |i, q, out| {
                    let st = &stored[row_stored[i]];
                    let inside = inside_unit && T::inside(q);
                    T::sample_into(st.b, &st.tex, &sampler, &variants[i], inside, q, out)
                })?);
            }
            let mq = timer.record(&variants, inside_unit, &todo, [&passes[0], &passes[1]]);
            for (&i, m) in todo.iter().zip(mq) {
                rows[i].mq_per_s = m;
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
            cached_timings: timer.cached,
            speed_tolerance: calibrate::tie_tolerance(&timer.noises),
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

/// One stored texture of the candidates: a level at a format on a backend.
struct Stored<'a, T: Plannable> {
    level: u32,
    format: Format,
    kind: BackendKind,
    b: AnyBackendRef<'a>,
    bytes: u64,
    tex: T::Any,
    store_err: Option<f64>,
}

/// The storage formats with the source's channel count (four channels: both 8-bit encodings,
/// linear and sRGB, whichever the source is: their error against it is measured).
pub(crate) fn formats_for(source: Format) -> Vec<Format> {
    if source.channels() == 4 {
        vec![
            Format::Rgba32Float,
            Format::Rgba16Float,
            Format::Rgba8UnormSrgb,
            Format::Rgba8Unorm,
        ]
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
