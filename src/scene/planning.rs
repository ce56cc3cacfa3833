//! Planning each material against the reference image: every candidate (filtering, samples a
//! pixel, format, weight bits, stored level, backend) renders the material's pixels, its error
//! is measured against [`Scene::render_reference`] on the pixels chosen by (three in four) and
//! on the held-out ones (every fourth), and the cheapest within budget on both is used.

use super::reference::REFERENCE_K;
use super::render::{Cast, Group};
use super::report::{split_errors, Image, MaterialPlan, PlannedRender, SceneCandidate};
use super::{Background, Material, Scene};
use crate::plan::{formats_for, pick, BackendKind, Cost, Metric, Pick, Variant};
use crate::PlanProblem;
use crate::{AnyBackend, Error, Filter, Format};
use glam::Vec3;
use std::time::Instant;

/// Rounds in which the planner times every candidate at the least, all of them in each round
/// (interleaved; on for longer while the noise is high: see `crate::plan::interleaved`). 12
/// rounds of a warm-up and 2 runs each took twice as long to plan and still flipped 1 to 2 of
/// the brick torus's 9 choices between fresh measurements (4 rounds: 3 of 9), on a 2-core EPYC;
/// the timing cache ([`Scene::plan_table_cached`]) is what holds plans still from run to run.
pub const TIMING_ROUNDS: usize = 4;

/// Samples a pixel the planner tries, per axis: 1, 2 x 2, 4 x 4.
pub const SAMPLE_SIDES: [u32; 3] = [1, 2, 4];

/// One measured candidate of a material, with its pixels' colors.
#[derive(Clone, Debug)]
struct Row {
    candidate: SceneCandidate,
    /// `[max, rms]` x `[seen, held-out]`.
    errors: [[f64; 2]; 2],
    colors: Vec<Vec3>,
}

impl Row {
    /// The candidate with its errors in metric `mi` (0 max, 1 RMS).
    fn in_metric(&self, mi: usize) -> SceneCandidate {
        SceneCandidate {
            error: self.errors[mi][0],
            holdout_error: self.errors[mi][1],
            ..self.candidate.clone()
        }
    }
}

/// A material's measured candidates.
#[derive(Clone, Debug)]
struct MaterialTable {
    name: String,
    /// The pixels it owns (its center ray's path ends on it), in image order.
    pixels: Vec<usize>,
    rows: Vec<Row>,
    /// The default render's row (1 sample a pixel, footprints on).
    default_row: usize,
}

/// Every material's candidates measured against the reference: choose under any budget from
/// one measurement ([`ScenePlanTable::choose`]).
#[derive(Clone, Debug)]
pub struct ScenePlanTable {
    /// The reference the errors are measured against, and its `k`.
    pub reference: Image,
    /// Sub-pixel rays a side of the reference.
    pub reference_k: u32,
    materials: Vec<MaterialTable>,
    size: (u32, u32),
    /// Seconds: the reference render (0 when cached), and measuring the candidates.
    pub secs: (f64, f64),
    /// Timings read from the calibration cache, and all timings (candidates and the other
    /// materials' defaults their pixels reach).
    pub cached_timings: (usize, usize),
}

impl Scene {
    /// Measures every material's candidates against the reference image ([`REFERENCE_K`]) on
    /// `backends` (defaults for the other materials on `backends[0]`), every timing fresh.
    pub fn plan_table(&self, backends: &[AnyBackend]) -> Result<ScenePlanTable, Error> {
        self.plan_table_cached(backends, None)
    }

    /// [`Scene::plan_table`], with the timings read from and written to the calibration
    /// cache `cache` (a JSON file, the one `texsample plan` uses: keyed by the CPU or GPU, the
    /// scene description and the candidate): a second plan of the same scene on the same
    /// machine times nothing and chooses the same plans. Fresh measurements differ by the
    /// machine's noise, and a candidate at the tie tolerance's edge can fall either way (1 to 3
    /// of the brick torus's 9 choices between fresh measurements on a 2-core EPYC); the
    /// plan's table says how many timings came from the cache.
    pub fn plan_table_cached(
        &self,
        backends: &[AnyBackend],
        cache: Option<&std::path::Path>,
    ) -> Result<ScenePlanTable, Error> {
        let mut cache = crate::plan::calibrate::TimingCache::open(cache.map(Into::into));
        let scene_key = {
            // The description's fingerprint (camera, size, textures, objects, materials).
            let text = format!("{:?}", self.file);
            let h = crate::plan::calibrate::fingerprint(text.as_bytes());
            format!("scene {h:016x}")
        };
        let device = |b: &AnyBackend| crate::plan::calibrate::device_name(b.by_ref());
        let mut cached_timings = (0, 0);
        let first = backends
            .first()
            .ok_or(Error::BadPlan(PlanProblem::NoBackend))?;
        let t0 = Instant::now();
        let reference = self.render_reference(REFERENCE_K)?;
        let secs_reference = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let casts: Vec<Cast> = SAMPLE_SIDES.iter().map(|&k| self.cast(k, false)).collect();
        let n = self.pixel_count();
        // Who owns each pixel: the group its center path ends in (k = 1).
        let mut owner = vec![0usize; n];
        for (gi, g) in casts[0].groups.iter().enumerate() {
            for s in &g.samples {
                owner[s.index] = gi;
            }
        }
        let mut materials = Vec::new();
        for (gi, g) in casts[0].groups.iter().enumerate() {
            let pixels: Vec<usize> = g.samples.iter().map(|s| s.index).collect();
            let mut at = vec![usize::MAX; n];
            for (i, &p) in pixels.iter().enumerate() {
                at[p] = i;
            }
            let truth: Vec<Vec3> = pixels.iter().map(|&p| reference.pixels[p]).collect();
            let mut rows = Vec::new();
            let mut default_row = 0;
            // Each sample count's parts: this material's sub-samples, and the others' in its
            // pixels (their defaults' colors summed into `base`).
            let mut owns = Vec::new();
            let mut others: Vec<Vec<(Group, Option<Variant>)>> = Vec::new();
            // (cast index, candidate, backend) of every row, for the timing rounds.
            let mut jobs = Vec::new();
            for (ci, cast) in casts.iter().enumerate() {
                let kk = (cast.k * cast.k) as usize;
                let mut own = None;
                let mut base = vec![Vec3::ZERO; pixels.len()];
                let mut rest = Vec::new();
                for h in &cast.groups {
                    let samples: Vec<_> = h
                        .samples
                        .iter()
                        .filter(|s| owner[s.index / kk] == gi)
                        .map(|s| super::footprint::Sample {
                            index: at[s.index / kk] * kk + s.index % kk,
                            ..*s
                        })
                        .collect();
                    if samples.is_empty() {
                        continue;
                    }
                    let part = Group {
                        object: h.object,
                        samples,
                    };
                    if h.object == g.object {
                        own = Some(part);
                        continue;
                    }
                    let v = self.default_variant(&part, first);
                    let looked = self.lookup(&part, v.as_ref(), first, false)?;
                    self.accumulate(&part, &looked.colors, cast.k, &mut base);
                    rest.push((part, v));
                }
                others.push(rest);
                let Some(own) = own else {
                    owns.push(None);
                    continue;
                };
                for (v, bi) in self.candidates(&own, backends, cast.k) {
                    let looked = self.lookup(&own, v.as_ref(), &backends[bi], false)?;
                    let mut colors = base.clone();
                    self.accumulate(&own, &looked.colors, cast.k, &mut colors);
                    let e = [Metric::Max, Metric::Rms].map(|m| {
                        let (a, b) = split_errors(&colors, &truth, m);
                        [a, b]
                    });
                    if cast.k == 1 && v == self.default_variant(&own, first) && bi == 0 {
                        default_row = rows.len();
                    }
                    jobs.push((ci, v, bi));
                    rows.push(Row {
                        candidate: SceneCandidate {
                            variant: v,
                            samples: cast.k * cast.k,
                            error: e[0][0],
                            holdout_error: e[0][1],
                            mpx_per_s: 0.0,
                            noise: 0.0,
                            texture_bytes: looked.bytes,
                        },
                        errors: e,
                        colors,
                    });
                }
                owns.push(Some(own));
            }
            // Timing: every candidate and the others' defaults timed together in interleaved
            // rounds (crate::plan::interleaved): a drift of the machine's speed reaches every
            // candidate alike, and the rounds measure the noise of each fastest run.
            let n_other: usize = others.iter().map(Vec::len).sum();
            let other_at: Vec<(usize, usize)> = others
                .iter()
                .enumerate()
                .flat_map(|(ci, o)| (0..o.len()).map(move |oi| (ci, oi)))
                .collect();
            let n_jobs = n_other + jobs.len();
            let describe =
                |v: &Option<Variant>| v.as_ref().map_or("exact".into(), |v| v.to_string());
            let keys: Vec<String> = (0..n_jobs)
                .map(|j| {
                    let (what, b) = if j < n_other {
                        let (ci, oi) = other_at[j];
                        let (part, v) = &others[ci][oi];
                        (
                            format!("{gi} cast {ci} other {:?} {}", part.object, describe(v)),
                            first,
                        )
                    } else {
                        let (ci, v, bi) = &jobs[j - n_other];
                        (
                            format!("{gi} cast {ci} own {}", describe(v)),
                            &backends[*bi],
                        )
                    };
                    format!("{} | {scene_key} | material {what}", device(b))
                })
                .collect();
            let got: Vec<Option<crate::plan::Timing>> = keys
                .iter()
                .map(|k| {
                    let best = cache.get(&format!("{k} | s"))?;
                    let noise = cache.get(&format!("{k} | noise"))?;
                    Some(crate::plan::Timing { best, noise })
                })
                .collect();
            let todo: Vec<usize> = (0..n_jobs).filter(|&j| got[j].is_none()).collect();
            cached_timings.0 += n_jobs - todo.len();
            cached_timings.1 += n_jobs;
            let budget = std::time::Duration::from_millis(25) * todo.len() as u32;
            let fresh = crate::plan::interleaved(todo.len(), TIMING_ROUNDS, budget, |t| {
                let j = todo[t];
                let runs = if j < n_other {
                    let (ci, oi) = other_at[j];
                    let (part, v) = &others[ci][oi];
                    self.lookup(part, v.as_ref(), first, true)?.runs
                } else {
                    let (ci, v, bi) = &jobs[j - n_other];
                    let own = owns[*ci].as_ref().expect("a job's own part");
                    self.lookup(own, v.as_ref(), &backends[*bi], true)?.runs
                };
                // No lookup at all (a color): no time.
                Ok(runs.into_iter().reduce(f64::min).unwrap_or(0.0))
            })?;
            let mut timings = got;
            for (&j, t) in todo.iter().zip(fresh) {
                cache.insert(format!("{} | s", keys[j]), t.best);
                cache.insert(format!("{} | noise", keys[j]), t.noise);
                timings[j] = Some(t);
            }
            let timings: Vec<crate::plan::Timing> = timings
                .into_iter()
                .map(|t| t.expect("cached or timed"))
                .collect();
            // A timing of no lookup is 0 s, kept as the 1e-12 floor of `interleaved`.
            let secs_of = |t: &crate::plan::Timing| if t.best > 1e-12 { t.best } else { 0.0 };
            let mut others_secs = vec![0.0; others.len()];
            for (&(ci, _), t) in other_at.iter().zip(&timings) {
                others_secs[ci] += secs_of(t);
            }
            for (row, ((ci, _, _), t)) in rows.iter_mut().zip(jobs.iter().zip(&timings[n_other..]))
            {
                let secs = secs_of(t) + others_secs[*ci];
                // No lookup at all (a color): infinitely fast.
                row.candidate.mpx_per_s = if secs > 0.0 {
                    pixels.len() as f64 / secs / 1e6
                } else {
                    f64::INFINITY
                };
                row.candidate.noise = t.noise;
            }
            materials.push(MaterialTable {
                name: self.group_name(g),
                pixels,
                rows,
                default_row,
            });
        }
        cache.save()?;
        Ok(ScenePlanTable {
            reference,
            reference_k: REFERENCE_K,
            materials,
            size: (self.file.camera.width, self.file.camera.height),
            secs: (secs_reference, t1.elapsed().as_secs_f64()),
            cached_timings,
        })
    }

    /// Plans each material under `max_error` against the reference image (see
    /// [`Scene::plan_table`]) and renders with the plans.
    pub fn render_planned(
        &self,
        backends: &[AnyBackend],
        max_error: f64,
        metric: Metric,
    ) -> Result<PlannedRender, Error> {
        crate::plan::check_budget(max_error)?;
        self.plan_table(backends)?.choose(max_error, metric)
    }

    /// The candidates of a group at `k x k` samples a pixel on each backend (`None`: nothing
    /// stored to vary). One sample a pixel: every filtering (no mips nearest, bilinear 8 and
    /// 24 bits; nearest mip, trilinear 8 and 24 bits, anisotropic 2/4/8/16 for 2D; seamless
    /// or not, with or without the mip chain for cubes), stored level 0 to 2 (2D), every
    /// format. More samples: bilinear, trilinear and anisotropic 4 (2D) or seamless with and
    /// without mips (cubes), level 0, every format.
    fn candidates(
        &self,
        g: &Group,
        backends: &[AnyBackend],
        k: u32,
    ) -> Vec<(Option<Variant>, usize)> {
        let m = |filter, bits, seamless, mip, aniso| Variant {
            format: Format::Rgba32Float,
            filter,
            weight_bits: bits,
            backend: BackendKind::Cpu,
            level: 0,
            seamless,
            mip_filter: mip,
            max_aniso: aniso,
        };
        use Filter::{Linear as L, Nearest as N};
        let one = k == 1;
        let (modes, levels, format): (Vec<Variant>, u32, Format) = match self.material(g) {
            Some(Material::Texture { texture, .. } | Material::Spheremap { texture, .. }) => {
                let modes = if one {
                    vec![
                        m(N, 24, false, None, 1),
                        m(L, 8, false, None, 1),
                        m(L, 24, false, None, 1),
                        m(L, 24, false, Some(N), 1),
                        m(L, 8, false, Some(L), 1),
                        m(L, 24, false, Some(L), 1),
                        m(L, 24, false, Some(L), 2),
                        m(L, 24, false, Some(L), 4),
                        m(L, 24, false, Some(L), 8),
                        m(L, 24, false, Some(L), 16),
                    ]
                } else {
                    vec![
                        m(L, 24, false, None, 1),
                        m(L, 24, false, Some(L), 1),
                        m(L, 24, false, Some(L), 4),
                    ]
                };
                (
                    modes,
                    if one { 3 } else { 1 },
                    self.textures.flat[texture].format(),
                )
            }
            Some(Material::Volume { texture }) => {
                let modes = vec![
                    m(N, 24, false, None, 1),
                    m(L, 8, false, None, 1),
                    m(L, 24, false, None, 1),
                ];
                (modes, 1, self.textures.volumes[texture].format())
            }
            // (A mesh's own material is a texture material once loaded.)
            Some(Material::Stripes { .. } | Material::Mesh) => return vec![(None, 0)],
            Some(Material::Rough { .. }) => {
                let modes = vec![
                    m(L, 24, true, None, 1),
                    m(L, 24, false, None, 1),
                    m(L, 24, true, Some(L), 1),
                ];
                (modes, 1, Format::Rgba32Float)
            }
            Some(Material::Mirror { .. }) | None => {
                let env = matches!(
                    (self.material(g), &self.file.background),
                    (Some(Material::Mirror { .. }), _) | (None, Background::Environment { .. })
                );
                if !env {
                    return vec![(None, 0)];
                }
                let modes = if one {
                    // Seamless first: `image_with`'s first match is the seamless lookup.
                    vec![
                        m(L, 24, true, None, 1),
                        m(L, 24, false, None, 1),
                        m(N, 24, false, None, 1),
                        m(L, 24, true, Some(L), 1),
                        m(L, 24, false, Some(L), 1),
                    ]
                } else {
                    vec![m(L, 24, true, None, 1), m(L, 24, true, Some(L), 1)]
                };
                (modes, 1, Format::Rgba32Float)
            }
        };
        let mut out = Vec::new();
        for (bi, b) in backends.iter().enumerate() {
            let backend = BackendKind::from(b);
            for f in formats_for(format) {
                for level in 0..levels {
                    for mode in &modes {
                        out.push((
                            Some(Variant {
                                format: f,
                                backend,
                                level,
                                ..*mode
                            }),
                            bi,
                        ));
                    }
                }
            }
        }
        out
    }

    pub(super) fn group_name(&self, g: &Group) -> String {
        match (g.object, self.material(g)) {
            (Some(o), Some(m)) => {
                let obj = &self.file.objects[o];
                let shape = match obj.shape {
                    super::Shape::Sphere { .. } => "sphere",
                    super::Shape::Torus { .. } => "torus",
                    super::Shape::Plane { .. } => "plane",
                    super::Shape::Box { .. } => "box",
                    super::Shape::Mesh { .. } => "mesh",
                };
                let what = match m {
                    Material::Texture { texture, .. } => format!("texture {texture}"),
                    Material::Volume { texture } => format!("volume {texture}"),
                    Material::Stripes { .. } => "stripes".into(),
                    Material::Mesh => "the mesh's own texture".into(),
                    Material::Mirror { environment } => {
                        format!("mirror, reflections escaping to {environment}")
                    }
                    Material::Rough {
                        environment,
                        roughness,
                    } => format!("rough {roughness} reflection of {environment}"),
                    Material::Spheremap { texture, reflect } => {
                        let how = if *reflect { "mirror of" } else { "lit by" };
                        format!("sphere map: {how} {texture}")
                    }
                };
                format!("object {o} ({shape}): {what}")
            }
            _ => match &self.file.background {
                Background::Environment { environment } => format!("background: {environment}"),
                Background::Color(_) => "background: color".into(),
            },
        }
    }
}

impl ScenePlanTable {
    /// Each material's cheapest candidate within `max_error` on both its pixel sets (the rule
    /// of [`crate::plan::PlanTable::choose`]: of those within budget, the ones within the tie
    /// tolerance of the fastest count as equally fast, and the fewest bytes among them wins,
    /// then the smaller error), the image assembled from them and measured against the reference;
    /// [`Error::Budget`] naming the best error reachable when a material has none.
    pub fn choose(&self, max_error: f64, metric: Metric) -> Result<PlannedRender, Error> {
        crate::plan::check_budget(max_error)?;
        let mi = (metric == Metric::Rms) as usize;
        let n = (self.size.0 * self.size.1) as usize;
        let (mut planned, mut default) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
        let (mut secs, mut bytes) = ((0.0, 0.0), (0u64, 0u64));
        let mut plans = Vec::new();
        for m in &self.materials {
            let costs: Vec<Cost> = m
                .rows
                .iter()
                .map(|r| Cost {
                    mq_per_s: r.candidate.mpx_per_s,
                    bytes: r.candidate.texture_bytes,
                    seen: r.errors[mi][0],
                    held: r.errors[mi][1],
                })
                .collect();
            let noises: Vec<f64> = m.rows.iter().map(|r| r.candidate.noise).collect();
            let tol = crate::plan::tie_tolerance(&noises);
            let chosen = match pick(&costs, max_error, tol) {
                Pick::Chosen { index, .. } => index,
                Pick::Nothing { best } => {
                    let r = &m.rows[best];
                    return Err(Error::Budget {
                        metric: metric.name(),
                        budget: max_error,
                        best: r.errors[mi][0].max(r.errors[mi][1]),
                        best_variant: format!("{}: {}", m.name, r.candidate.describe()),
                    });
                }
            };
            let (c, d) = (&m.rows[chosen], &m.rows[m.default_row]);
            for (i, &p) in m.pixels.iter().enumerate() {
                planned[p] = c.colors[i];
                default[p] = d.colors[i];
            }
            let px = m.pixels.len() as f64 / 1e6;
            secs.0 += px / c.candidate.mpx_per_s; // 0 where infinitely fast
            secs.1 += px / d.candidate.mpx_per_s;
            bytes.0 += c.candidate.texture_bytes;
            bytes.1 += d.candidate.texture_bytes;
            let order = crate::plan::by_speed(&costs);
            let candidates: Vec<SceneCandidate> = m.rows.iter().map(|r| r.in_metric(mi)).collect();
            plans.push(MaterialPlan {
                name: m.name.clone(),
                pixels: m.pixels.len(),
                choice: order.iter().position(|&i| i == chosen).unwrap_or(0),
                candidates: order.iter().map(|&i| candidates[i].clone()).collect(),
                tolerance: tol,
            });
        }
        let image = Image {
            width: self.size.0,
            height: self.size.1,
            pixels: planned,
        };
        let default = Image {
            width: self.size.0,
            height: self.size.1,
            pixels: default,
        };
        Ok(PlannedRender {
            image_error: image.error(&self.reference),
            default_error: default.error(&self.reference),
            image,
            default,
            reference: self.reference.clone(),
            reference_k: self.reference_k,
            metric,
            max_error,
            plans,
            lookup_secs: secs,
            texture_bytes: bytes,
            planning_secs: self.secs,
            cached_timings: self.cached_timings,
        })
    }
}

impl ScenePlanTable {
    /// The image with, for every material, the first measured candidate that `want` accepts
    /// (its default, 1 sample a pixel with footprints, where none does): e.g. the point-sampled
    /// or the all-anisotropic image, from the same measurement; with its lookups' seconds.
    pub fn image_with(&self, want: impl Fn(&SceneCandidate) -> bool) -> (Image, f64) {
        let mut pixels = vec![Vec3::ZERO; (self.size.0 * self.size.1) as usize];
        let mut secs = 0.0;
        for m in &self.materials {
            let row = m
                .rows
                .iter()
                .find(|r| want(&r.candidate))
                .unwrap_or(&m.rows[m.default_row]);
            for (i, &p) in m.pixels.iter().enumerate() {
                pixels[p] = row.colors[i];
            }
            secs += m.pixels.len() as f64 / 1e6 / row.candidate.mpx_per_s;
        }
        let image = Image {
            width: self.size.0,
            height: self.size.1,
            pixels,
        };
        (image, secs)
    }

    /// Each material's candidates as measured (error in `metric`), in measurement order.
    pub fn candidates(&self, metric: Metric) -> Vec<(String, Vec<SceneCandidate>)> {
        let mi = (metric == Metric::Rms) as usize;
        self.materials
            .iter()
            .map(|m| {
                let rows = m.rows.iter().map(|r| r.in_metric(mi)).collect();
                (m.name.clone(), rows)
            })
            .collect()
    }
}
