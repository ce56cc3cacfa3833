//! What a render gives back: the image, and each material's plan with its table.

use crate::plan::{Metric, Variant};
use crate::Error;
use glam::Vec3;

/// A rendered image: linear RGB, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// One linear RGB value a pixel.
    pub pixels: Vec<Vec3>,
}

impl Image {
    /// Max and RMS of the per-channel difference to `other` (same size).
    pub fn error(&self, other: &Image) -> (f64, f64) {
        let (mut max, mut sum) = (0.0f64, 0.0f64);
        for (a, b) in self.pixels.iter().zip(&other.pixels) {
            for c in 0..3 {
                let d = (a[c] as f64 - b[c] as f64).abs();
                max = max.max(d);
                sum += d * d;
            }
        }
        (max, (sum / (3 * self.pixels.len().max(1)) as f64).sqrt())
    }

    /// Writes an 8-bit sRGB-encoded PNG, what a display expects of linear light: each channel
    /// the nearest sRGB code ([`crate::conventions::srgb_encode`]; NaN and below 0 give 0, above
    /// 1 gives 255).
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), Error> {
        self.write_png(path, crate::conventions::srgb_encode)
    }

    /// Writes an 8-bit PNG of the linear values as they are (`round(clamp(c, 0, 1) * 255)`, no
    /// transfer function: what the renderer wrote before sRGB output; displays too dark).
    pub fn save_png_linear(&self, path: &std::path::Path) -> Result<(), Error> {
        self.write_png(path, |c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
    }

    fn write_png(&self, path: &std::path::Path, encode: impl Fn(f32) -> u8) -> Result<(), Error> {
        let bytes: Vec<u8> = self
            .pixels
            .iter()
            .flat_map(|p| p.to_array().map(&encode))
            .collect();
        image::RgbImage::from_raw(self.width, self.height, bytes)
            .expect("width * height pixels")
            .save(path)
            .map_err(|e| Error::image(format!("cannot write {}", path.display()), e))
    }
}

/// One row of a material's plan table.
#[derive(Clone, Debug)]
pub struct SceneCandidate {
    /// The lookup; `None` where nothing stored varies (procedural stripes, a color).
    pub variant: Option<Variant>,
    /// Samples a pixel (1, 4, 16), box-filtered.
    pub samples: u32,
    /// Image error against the reference on the pixels chosen by (three in four), in the plan's
    /// metric.
    pub error: f64,
    /// Image error against the reference on the held-out pixels (every fourth).
    pub holdout_error: f64,
    /// Millions of the material's pixels a second: its lookups, and those of the other
    /// materials its sub-pixel samples reach (at their defaults).
    pub mpx_per_s: f64,
    /// The timing's noise: how far its fastest run moved between the even and the odd timing
    /// rounds (relative); the material's tie tolerance is four times the median.
    pub noise: f64,
    /// Bytes of texture memory the variant stores.
    pub texture_bytes: u64,
}

impl SceneCandidate {
    /// The candidate in words: its variant (or "exact") and its samples a pixel.
    pub fn describe(&self) -> String {
        let v = self
            .variant
            .map_or("exact (nothing stored)".to_string(), |v| v.to_string());
        format!("{v}, {} sample(s) a pixel", self.samples)
    }
}

/// The plan of one material's lookup.
#[derive(Clone, Debug)]
pub struct MaterialPlan {
    /// Which object (or the background) and material, in words.
    pub name: String,
    /// The pixels it owns (its center ray's path ends on it).
    pub pixels: usize,
    /// The index of the chosen candidate in `candidates`.
    pub choice: usize,
    /// Every candidate, in the order tried (fastest first, ties by bytes, then error).
    pub candidates: Vec<SceneCandidate>,
    /// The relative throughput tolerance ties were judged with.
    pub tolerance: f64,
}

impl MaterialPlan {
    /// The chosen candidate.
    pub fn chosen(&self) -> &SceneCandidate {
        &self.candidates[self.choice]
    }
}

/// [`Scene::render_planned`](super::Scene::render_planned)'s answer.
#[derive(Clone, Debug)]
pub struct PlannedRender {
    /// The image with every material's planned lookup.
    pub image: Image,
    /// The default render (1 sample a pixel, footprints on), from the same measurement.
    pub default: Image,
    /// The reference it is measured against.
    pub reference: Image,
    /// Sub-pixel rays a side of the reference.
    pub reference_k: u32,
    /// The budget's metric.
    pub metric: Metric,
    /// The budget.
    pub max_error: f64,
    /// One plan a material.
    pub plans: Vec<MaterialPlan>,
    /// The whole image's error against the reference: max and RMS.
    pub image_error: (f64, f64),
    /// The default render's error against the reference: max and RMS.
    pub default_error: (f64, f64),
    /// Seconds in the lookups: planned, default.
    pub lookup_secs: (f64, f64),
    /// Bytes of texture memory: planned, default.
    pub texture_bytes: (u64, u64),
    /// Seconds planning took: the reference render (0 when cached), measuring the candidates.
    pub planning_secs: (f64, f64),
    /// Timings read from the calibration cache, and all timings.
    pub cached_timings: (usize, usize),
}

impl PlannedRender {
    /// Every material's table as text.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let k = self.reference_k;
        for p in &self.plans {
            s += &format!(
                "{} ({} pixels; speed ties within {:.0}%)\n",
                p.name,
                p.pixels,
                p.tolerance * 100.0
            );
            s +=
                &format!(
                "  {:>3} {:<12} {:<8} {:<18} {:>4} {:<4} {:>5} {:>10} {:>10} {:>8} {:>6} {:>9}\n",
                "spp", "format", "filter", "mode", "bits", "on", "level", "error", "held-out",
                "Mpx/s", "noise", "bytes"
            );
            for (i, c) in p.candidates.iter().enumerate() {
                let mark = if i == p.choice { " <- chosen" } else { "" };
                let (f, fi, mode, bits, on, level) = match &c.variant {
                    Some(v) => (
                        v.format.name().to_string(),
                        v.filter.name().to_string(),
                        v.mode(),
                        v.weight_bits.to_string(),
                        v.backend.name().to_string(),
                        v.level.to_string(),
                    ),
                    None => (
                        "-".into(),
                        "exact".into(),
                        "-".into(),
                        "-".into(),
                        "-".into(),
                        "-".into(),
                    ),
                };
                let speed = if c.mpx_per_s.is_finite() {
                    format!("{:.2}", c.mpx_per_s)
                } else {
                    "-".into()
                };
                s += &format!(
                    "  {:>3} {f:<12} {fi:<8} {mode:<18} {bits:>4} {on:<4} {level:>5} {:>10.2e} {:>10.2e} {speed:>8} {:>5.1}% {:>9}{mark}\n",
                    c.samples,
                    c.error,
                    c.holdout_error,
                    c.noise * 100.0,
                    c.texture_bytes
                );
            }
        }
        s += &format!(
            "image error vs reference ({k} x {k}): planned max {:.2e}, rms {:.2e} ({} budget {:e}); \
             default (1 spp, footprints) max {:.2e}, rms {:.2e}\n\
             lookups {:.4} s planned, {:.4} s default; texture memory {} bytes planned, {} default; \
             planning {:.2} s (reference {:.2} s, candidates {:.2} s)\n",
            self.image_error.0,
            self.image_error.1,
            self.metric.name(),
            self.max_error,
            self.default_error.0,
            self.default_error.1,
            self.lookup_secs.0,
            self.lookup_secs.1,
            self.texture_bytes.0,
            self.texture_bytes.1,
            self.planning_secs.0 + self.planning_secs.1,
            self.planning_secs.0,
            self.planning_secs.1,
        );
        let (cached, all) = self.cached_timings;
        s += &format!(
            "timings: {} timed now, {cached} from the calibration cache{}\n",
            all - cached,
            if cached > 0 {
                " (--no-cache times them again)"
            } else {
                ""
            }
        );
        s
    }
}

/// The error of `got` against `truth` on the pixels chosen by (index not 3 mod 4) and on the
/// held-out ones (3 mod 4), over RGB.
pub(super) fn split_errors(got: &[Vec3], truth: &[Vec3], metric: Metric) -> (f64, f64) {
    let mut acc = [(0.0f64, 0.0f64, 0usize); 2];
    for (i, (a, b)) in got.iter().zip(truth).enumerate() {
        let k = (i % 4 == 3) as usize;
        for c in 0..3 {
            let d = (a[c] as f64 - b[c] as f64).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            acc[k].0 = acc[k].0.max(d);
            acc[k].1 += d * d;
            acc[k].2 += 1;
        }
    }
    let get = |(max, sum, n): (f64, f64, usize)| match metric {
        Metric::Max => max,
        Metric::Rms => (sum / n.max(1) as f64).sqrt(),
    };
    (get(acc[0]), get(acc[1]))
}
