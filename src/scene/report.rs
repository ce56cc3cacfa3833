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

    /// Writes an 8-bit PNG (values clamped to [0, 1], no gamma: what the lookups returned).
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), Error> {
        let bytes: Vec<u8> = self
            .pixels
            .iter()
            .flat_map(|p| {
                p.to_array()
                    .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
            })
            .collect();
        image::RgbImage::from_raw(self.width, self.height, bytes)
            .expect("width * height pixels")
            .save(path)
            .map_err(|e| Error::Image(format!("cannot write {}: {e}", path.display())))
    }
}

/// One row of a material's plan table.
#[derive(Clone, Debug)]
pub struct SceneCandidate {
    /// The variant.
    pub variant: Variant,
    /// Image error on the pixels chosen by (three in four), in the plan's metric.
    pub error: f64,
    /// Image error on the held-out pixels (every fourth).
    pub holdout_error: f64,
    /// Millions of lookups a second (the bulk call only).
    pub mq_per_s: f64,
    /// Bytes of texture memory the variant stores.
    pub texture_bytes: u64,
}

/// The plan of one material's lookup.
#[derive(Clone, Debug)]
pub struct MaterialPlan {
    /// Which object (or the background) and material, in words.
    pub name: String,
    /// Its pixels (lookups).
    pub queries: usize,
    /// The variant chosen; `None` for a procedural material (exact, nothing to choose).
    pub choice: Option<Variant>,
    /// Every variant, fastest first.
    pub candidates: Vec<SceneCandidate>,
}

/// [`Scene::render_planned`]'s answer.
#[derive(Clone, Debug)]
pub struct PlannedRender {
    /// The image with every material's planned lookup.
    pub image: Image,
    /// The full-precision render it is measured against.
    pub full: Image,
    /// One plan a material.
    pub plans: Vec<MaterialPlan>,
    /// The whole image's error against the full render: max and RMS.
    pub image_error: (f64, f64),
    /// Seconds in the lookups: planned, full precision (the same backends, measured alike).
    pub lookup_secs: (f64, f64),
    /// Bytes of texture memory: planned, full precision.
    pub texture_bytes: (u64, u64),
}

impl PlannedRender {
    /// Every material's table as text.
    pub fn table(&self) -> String {
        let mut s = String::new();
        for p in &self.plans {
            s += &format!("{} ({} lookups)\n", p.name, p.queries);
            if p.choice.is_none() {
                s += "  procedural: exact, nothing to choose\n";
                continue;
            }
            s += &format!(
                "  {:<12} {:<8} {:>4} {:<4} {:>5} {:<8} {:>10} {:>10} {:>8} {:>9}\n",
                "format",
                "filter",
                "bits",
                "on",
                "level",
                "seamless",
                "error",
                "held-out",
                "Mq/s",
                "bytes"
            );
            for c in &p.candidates {
                let v = &c.variant;
                let mark = if Some(c.variant) == p.choice {
                    " <- chosen"
                } else {
                    ""
                };
                s += &format!(
                    "  {:<12} {:<8} {:>4} {:<4} {:>5} {:<8} {:>10.2e} {:>10.2e} {:>8.1} {:>9}{mark}\n",
                    v.format.name(),
                    v.filter.name(),
                    v.weight_bits,
                    v.backend.name(),
                    v.level,
                    c.variant.seamless,
                    c.error,
                    c.holdout_error,
                    c.mq_per_s,
                    c.texture_bytes
                );
            }
        }
        s += &format!(
            "image error vs full precision: max {:.2e}, rms {:.2e}; lookups {:.4} s planned, \
             {:.4} s full; texture memory {} bytes planned, {} full\n",
            self.image_error.0,
            self.image_error.1,
            self.lookup_secs.0,
            self.lookup_secs.1,
            self.texture_bytes.0,
            self.texture_bytes.1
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
