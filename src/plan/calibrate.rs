//! Throughput calibration: every candidate timed on this machine, on the calibration queries,
//! all of them together in interleaved rounds, each the fastest of its runs, with the noise of
//! that fastest measured from the rounds themselves (and the tie tolerance it gives); cached
//! per machine and adapter in a JSON file when the planner has one.

use super::{PlanSource, Variant, SPEED_TOLERANCE};
use crate::{Cpu, Error, Gpu};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The cache file's contents.
#[derive(Default, serde::Serialize, serde::Deserialize)]
struct CacheFile {
    /// Mq/s by key (see [`Timer::key`]).
    entries: BTreeMap<String, f64>,
}

/// The calibration cache: measured numbers by key, in a JSON file when there is one (the
/// texture planner's throughputs, the scene planner's timings), merged with what the file
/// holds when written back.
pub(crate) struct TimingCache {
    path: Option<PathBuf>,
    file: CacheFile,
    dirty: bool,
}

impl TimingCache {
    /// The cache in `path` (empty if the file is missing or unreadable), or none.
    pub(crate) fn open(path: Option<PathBuf>) -> Self {
        let file = path
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        TimingCache {
            path,
            file,
            dirty: false,
        }
    }

    /// The number stored under `key`.
    pub(crate) fn get(&self, key: &str) -> Option<f64> {
        self.file.entries.get(key).copied()
    }

    /// Stores `value` under `key` (written by [`TimingCache::save`]); a NaN or infinite
    /// value is not stored (JSON has no such number: one would spoil the whole file).
    pub(crate) fn insert(&mut self, key: String, value: f64) {
        if value.is_finite() {
            self.file.entries.insert(key, value);
            self.dirty = true;
        }
    }

    /// Writes the cache back (merged with what the file holds now), when it has a file.
    pub(crate) fn save(&mut self) -> Result<(), Error> {
        let Some(path) = &self.path else {
            return Ok(());
        };
        if !self.dirty {
            return Ok(());
        }
        let mut file: CacheFile = std::fs::read_to_string(path)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        file.entries.extend(std::mem::take(&mut self.file.entries));
        let io = |e: std::io::Error| {
            Error::io(
                format!("cannot write the calibration cache {}", path.display()),
                e,
            )
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let tmp = path.with_extension("json.tmp");
        let text = serde_json::to_string_pretty(&file).expect("a map of numbers serializes");
        std::fs::write(&tmp, text).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)?;
        self.file = file;
        self.dirty = false;
        Ok(())
    }
}

/// Times candidates, reading and filling the cache.
pub(super) struct Timer<Q> {
    cache: TimingCache,
    budget: Duration,
    cpu_name: String,
    gpu_name: Option<String>,
    /// Texture size and queries' fingerprint: the part of the key the variant does not give.
    scene: String,
    queries: Vec<Q>,
    out: Vec<f32>,
    /// Throughputs read from the cache.
    pub(super) cached: usize,
    /// The noise of each throughput timed now (see [`Timing::noise`]).
    pub(super) noises: Vec<f64>,
}

/// The CPU in words: its model (from /proc/cpuinfo where there is one) and the threads used.
pub(crate) fn cpu_name(cpu: &Cpu) -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    format!("cpu: {model}, {} threads", cpu.threads())
}

/// The GPU in words, as the cache keys name it.
pub(crate) fn gpu_name(gpu: &Gpu) -> String {
    format!("gpu: {}", gpu.adapter())
}

/// [`cpu_name`] or [`gpu_name`], whichever `b` is.
pub(crate) fn device_name(b: crate::AnyBackendRef<'_>) -> String {
    match b {
        crate::AnyBackendRef::Cpu(c) => cpu_name(c),
        crate::AnyBackendRef::Gpu(g) => gpu_name(g),
    }
}

/// FNV-1a over the queries' bits and their count.
pub(crate) fn fingerprint<Q: bytemuck::Pod>(q: &[Q]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ q.len() as u64;
    for b in bytemuck::cast_slice::<Q, u8>(q).chunks(4) {
        let w = b.iter().fold(0u32, |w, &x| (w << 8) | x as u32);
        h = (h ^ w as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl<Q: bytemuck::Pod> Timer<Q> {
    pub(super) fn new(
        path: Option<PathBuf>,
        ms: u64,
        cpu: &Cpu,
        gpu: Option<&Gpu>,
        source: &PlanSource,
        queries: Vec<Q>,
        channels: usize,
    ) -> Self {
        Timer {
            cache: TimingCache::open(path),
            budget: Duration::from_millis(ms),
            cpu_name: cpu_name(cpu),
            gpu_name: gpu.map(gpu_name),
            scene: format!(
                "{:?} {}x{}x{} {} | {} queries {:016x}",
                source.kind,
                source.width,
                source.height,
                source.depth,
                source.format.name(),
                queries.len(),
                fingerprint(&queries)
            ),
            out: vec![0.0; queries.len() * channels],
            queries,
            cached: 0,
            noises: Vec::new(),
        }
    }

    /// The machines timed, in words.
    pub(super) fn devices(&self) -> Vec<String> {
        std::iter::once(self.cpu_name.clone())
            .chain(self.gpu_name.clone())
            .collect()
    }

    fn key(&self, v: &Variant, inside: bool) -> String {
        let device = match v.backend {
            super::BackendKind::Cpu => &self.cpu_name,
            super::BackendKind::Gpu => self.gpu_name.as_ref().unwrap_or(&self.cpu_name),
        };
        format!("{device} | {v} | inside {inside} | {}", self.scene)
    }

    /// The cached throughput of each variant, where the cache has it (counted in
    /// [`Timer::cached`]).
    pub(super) fn cached(&mut self, variants: &[Variant], inside: bool) -> Vec<Option<f64>> {
        let got: Vec<Option<f64>> = variants
            .iter()
            .map(|v| self.cache.get(&self.key(v, inside)))
            .collect();
        self.cached += got.iter().flatten().count();
        got
    }

    /// One timing pass over the variants `todo`: all of them together in interleaved rounds
    /// ([`interleaved`]) on the calibration queries, `run(i, queries, out)` running variant
    /// `i` once.
    pub(super) fn time_pass(
        &mut self,
        todo: &[usize],
        mut run: impl FnMut(usize, &[Q], &mut [f32]) -> Result<(), Error>,
    ) -> Result<Vec<Timing>, Error> {
        let (q, out) = (&self.queries[..], &mut self.out[..]);
        let budget = self.budget * todo.len() as u32 / 2;
        interleaved(todo.len(), MIN_ROUNDS, budget, |j| {
            let t = Instant::now();
            run(todo[j], q, out)?;
            Ok(t.elapsed().as_secs_f64())
        })
    }

    /// New query and result buffers (copies, at new addresses) for a second, independent
    /// pass: a candidate's speed can hang on where its buffers lie (cache-set and 4K
    /// aliasing between the texture, the queries and the results), which no number of rounds
    /// over the same buffers shows.
    pub(super) fn fresh_buffers(&mut self) {
        let q = self.queries.clone();
        let out = vec![0.0; self.out.len()];
        self.queries = q;
        self.out = out;
    }

    /// Throughputs (Mq/s) of the variants `todo` from two independent passes (fresh textures
    /// and buffers in the second): the faster of the two, its noise the larger of the passes'
    /// own and the two passes' disagreement (kept in [`Timer::noises`]); stored in the cache.
    pub(super) fn record(
        &mut self,
        variants: &[Variant],
        inside: bool,
        todo: &[usize],
        passes: [&[Timing]; 2],
    ) -> Vec<f64> {
        let mut mq = Vec::with_capacity(todo.len());
        for (j, &i) in todo.iter().enumerate() {
            let (a, b) = (passes[0][j], passes[1][j]);
            let best = a.best.min(b.best).max(1e-12);
            let apart = (a.best - b.best).abs() / best;
            self.noises.push(apart.max(a.noise).max(b.noise));
            let m = self.queries.len() as f64 / best / 1e6;
            let key = self.key(&variants[i], inside);
            self.cache.insert(key, m);
            mq.push(m);
        }
        mq
    }

    /// Writes the cache back, when it has a file.
    pub(super) fn save(&mut self) -> Result<(), Error> {
        self.cache.save()
    }
}

/// Rounds of the texture planner's timing at the least (each candidate runs once a round).
pub const MIN_ROUNDS: usize = 8;

/// One job's timing from [`interleaved`] rounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Timing {
    /// The fastest run, seconds.
    pub best: f64,
    /// How far the fastest moves when measured again: the fastest of the even rounds against
    /// the fastest of the odd ones, `|a - b| / min(a, b)` (two independent measurements of the
    /// same thing, taken in the same minutes).
    pub noise: f64,
}

/// Times `n` jobs together: after one warm-up run each, in rounds, every job once a round (the
/// round's order rotating, so that no job always follows the same one), for at least
/// `min_rounds` rounds and `budget`; then on, up to three times the budget, while the noise
/// (the median [`Timing::noise`]) asks for a tie tolerance above [`SPEED_TOLERANCE`]: "repeat
/// until the noise is known". A drift of the machine's speed (another process, a clock
/// change) reaches every job alike instead of whichever was being timed, so the ratios of the
/// throughputs, which decide the choice, hold still far better than timing one job after
/// another. `run(j)` gives the seconds of one run of job `j`.
pub(crate) fn interleaved(
    n: usize,
    min_rounds: usize,
    budget: Duration,
    mut run: impl FnMut(usize) -> Result<f64, Error>,
) -> Result<Vec<Timing>, Error> {
    let mut runs = vec![Vec::new(); n];
    for j in 0..n {
        run(j)?;
    }
    let start = Instant::now();
    let min_rounds = min_rounds.max(2);
    for round in 0..1000 {
        for k in 0..n {
            let j = (k + round) % n;
            runs[j].push(run(j)?);
        }
        let done = round + 1 >= min_rounds && start.elapsed() >= budget;
        if done
            && (tie_tolerance(&noises(&runs)) <= SPEED_TOLERANCE || start.elapsed() >= 3 * budget)
        {
            break;
        }
    }
    Ok(runs.iter().map(|r| timing(r)).collect())
}

fn noises(runs: &[Vec<f64>]) -> Vec<f64> {
    runs.iter().map(|r| timing(r).noise).collect()
}

/// A job's [`Timing`] from its runs, one a round.
fn timing(runs: &[f64]) -> Timing {
    let min = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::INFINITY, f64::min);
    let best = min(&mut runs.iter().copied()).max(1e-12);
    let even = min(&mut runs.iter().step_by(2).copied());
    let odd = min(&mut runs.iter().skip(1).step_by(2).copied());
    let noise = if odd.is_finite() {
        (even - odd).abs() / even.min(odd).max(1e-12)
    } else {
        0.0
    };
    Timing { best, noise }
}

/// The tie tolerance of a measurement: four times the median [`Timing::noise`] of the
/// throughputs timed now (so that two candidates equally fast are almost never told apart by
/// noise), at least [`SPEED_TOLERANCE`] and at most 50%. A continuous function of the noise: a
/// ladder of steps moved the tolerance (and the choice) by a whole step whenever the noise sat
/// near one.
pub(crate) fn tie_tolerance(noises: &[f64]) -> f64 {
    let mut s: Vec<f64> = noises.iter().copied().filter(|s| s.is_finite()).collect();
    if s.is_empty() {
        return SPEED_TOLERANCE;
    }
    s.sort_by(f64::total_cmp);
    (4.0 * s[s.len() / 2]).clamp(SPEED_TOLERANCE, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fastest run counts; the noise is the even rounds' fastest against the odd ones'.
    #[test]
    fn timing_best_and_noise() {
        let t = timing(&[2.0, 1.0, 1.5, 1.1, 1.2]);
        assert_eq!(t.best, 1.0);
        // even: min(2.0, 1.5, 1.2) = 1.2; odd: min(1.0, 1.1) = 1.0.
        assert!((t.noise - 0.2).abs() < 1e-12, "{}", t.noise);
        assert_eq!(timing(&[3.0]).noise, 0.0);
    }

    /// Four times the median noise, clamped to [SPEED_TOLERANCE, 50%], continuous; NaN
    /// noises are left out.
    #[test]
    fn tie_tolerance_from_noise() {
        assert_eq!(tie_tolerance(&[]), SPEED_TOLERANCE);
        assert_eq!(tie_tolerance(&[0.0, 0.01, 0.02]), SPEED_TOLERANCE);
        assert!((tie_tolerance(&[0.06, 0.07, f64::NAN, 0.08]) - 0.28).abs() < 1e-12);
        assert_eq!(tie_tolerance(&[0.3, 0.4, 0.5]), 0.5);
    }

    /// Every job runs once a round after its warm-up, at least `min_rounds` rounds.
    #[test]
    fn interleaved_runs_every_job_each_round() {
        let mut calls = vec![0usize; 3];
        let t = interleaved(3, 5, Duration::ZERO, |j| {
            calls[j] += 1;
            Ok(1e-3 * (j + 1) as f64)
        })
        .unwrap();
        assert!(calls.iter().all(|&c| c == calls[0] && c >= 6), "{calls:?}");
        assert_eq!(t[2].best, 3e-3);
        assert_eq!(t[0].noise, 0.0);
    }
}
