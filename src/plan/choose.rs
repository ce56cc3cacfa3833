//! The choice under a budget: the order candidates are tried in and the pick, shared by the
//! planner's [`PlanTable::choose`] and the scenes' per-material plans.

use super::{Candidate, Metric, Plan, PlanTable};
use crate::Error;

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
