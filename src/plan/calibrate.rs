//! Throughput calibration: each candidate timed on this machine, on the calibration queries,
//! the fastest of at least five runs after a warm-up (with the median's spread); cached per machine and adapter in a JSON
//! file when the planner has one.

use super::{PlanSource, Variant};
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

/// Times candidates, reading and filling the cache.
pub(super) struct Timer<'a, Q> {
    path: Option<PathBuf>,
    cache: CacheFile,
    dirty: bool,
    budget: Duration,
    cpu_name: String,
    gpu_name: Option<String>,
    /// Texture size and queries' fingerprint: the part of the key the variant does not give.
    scene: String,
    queries: &'a [Q],
    out: Vec<f32>,
    /// Throughputs read from the cache.
    pub(super) cached: usize,
    /// The run-to-run spread (median over fastest, minus 1) of each throughput timed now.
    pub(super) spreads: Vec<f64>,
}

/// The CPU in words: its model (from /proc/cpuinfo where there is one) and the threads used.
pub(super) fn cpu_name(cpu: &Cpu) -> String {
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

/// FNV-1a over the queries' bits and their count.
fn fingerprint<Q: bytemuck::Pod>(q: &[Q]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ q.len() as u64;
    for b in bytemuck::cast_slice::<Q, u8>(q).chunks(4) {
        let w = b.iter().fold(0u32, |w, &x| (w << 8) | x as u32);
        h = (h ^ w as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl<'a, Q: bytemuck::Pod> Timer<'a, Q> {
    pub(super) fn new(
        path: Option<PathBuf>,
        ms: u64,
        cpu: &Cpu,
        gpu: Option<&Gpu>,
        source: &PlanSource,
        queries: &'a [Q],
        channels: usize,
    ) -> Self {
        let cache = path
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        Timer {
            path,
            cache,
            dirty: false,
            budget: Duration::from_millis(ms),
            cpu_name: cpu_name(cpu),
            gpu_name: gpu.map(|g| format!("gpu: {}", g.adapter())),
            scene: format!(
                "{:?} {}x{}x{} {} | {} queries {:016x}",
                source.kind,
                source.width,
                source.height,
                source.depth,
                source.format.name(),
                queries.len(),
                fingerprint(queries)
            ),
            queries,
            out: vec![0.0; queries.len() * channels],
            cached: 0,
            spreads: Vec::new(),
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

    /// Millions of queries a second of `run` over the calibration queries (from the cache when
    /// it has the key).
    pub(super) fn mq_per_s(
        &mut self,
        v: &Variant,
        inside: bool,
        mut run: impl FnMut(&[Q], &mut [f32]) -> Result<(), Error>,
    ) -> Result<f64, Error> {
        let key = self.key(v, inside);
        if let Some(&m) = self.cache.entries.get(&key) {
            self.cached += 1;
            return Ok(m);
        }
        let (q, out) = (self.queries, &mut self.out[..]);
        // After a warm-up, at least 5 runs and on over the budget (at most 1000): the fastest,
        // and the median's spread over it, so that the choice knows this machine's noise.
        run(q, out)?;
        let (start, mut runs) = (Instant::now(), Vec::new());
        while runs.len() < 5 || (start.elapsed() < self.budget && runs.len() < 1000) {
            let t = Instant::now();
            run(q, out)?;
            runs.push(t.elapsed().as_secs_f64());
        }
        runs.sort_by(f64::total_cmp);
        let best = runs[0].max(1e-9);
        self.spreads.push(runs[runs.len() / 2] / best - 1.0);
        let m = self.queries.len() as f64 / best / 1e6;
        self.cache.entries.insert(key, m);
        self.dirty = true;
        Ok(m)
    }

    /// Writes the cache back (merged with what the file holds now), when it has a file.
    pub(super) fn save(&mut self) -> Result<(), Error> {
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
        file.entries.extend(std::mem::take(&mut self.cache.entries));
        let io = |e: std::io::Error| {
            Error::Io(format!(
                "cannot write the calibration cache {}: {e}",
                path.display()
            ))
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let tmp = path.with_extension("json.tmp");
        let text = serde_json::to_string_pretty(&file).expect("a map of numbers serializes");
        std::fs::write(&tmp, text).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)?;
        self.dirty = false;
        Ok(())
    }
}
