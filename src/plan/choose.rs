//! The choice under a budget: the rule that picks among measured candidates, shared by the
//! planner's [`PlanTable::choose`] and the scenes' per-material plans.

use super::{Candidate, Metric, Plan, PlanTable};
use crate::Error;

/// Throughputs within this fraction of the fastest count as equal when choosing, unless the
/// measured noise asks for more: the floor of the tie tolerance (20%). Two fresh
/// calibrations of one candidate on a 2-core EPYC disagreed by up to 11% (nearest lookups of
/// a 32 x 32 texture), scene candidates by a median 7% and a 90th percentile of 17-21%: a
/// difference smaller than what the machine disagrees with itself by is no difference, and
/// a fifth of the speed is rarely worth four times the memory. With a 10% floor, 1 in 12
/// runs of the five-calibration test chose otherwise (two 16 KB candidates 1% apart in
/// speed, one of them measured 10% below the fastest).
pub const SPEED_TOLERANCE: f64 = 0.20;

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

    /// NaN (a failed timing) counts as the slowest; +inf (nothing to time) as the fastest.
    fn speed(&self) -> f64 {
        if self.mq_per_s.is_nan() {
            0.0
        } else {
            self.mq_per_s
        }
    }
}

/// Candidates fastest first (ties by index): the order tables list them in.
pub(crate) fn by_speed(costs: &[Cost]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| {
        costs[b]
            .speed()
            .total_cmp(&costs[a].speed())
            .then(a.cmp(&b))
    });
    order
}

/// The choice under a budget, for the 2D/3D/cube planner and the scenes' alike.
pub(crate) enum Pick {
    /// The chosen candidate, and those the held-out set kept from competing (fastest first).
    Chosen { index: usize, rejected: Vec<usize> },
    /// None is within budget: the one with the smallest error on either set.
    Nothing { best: usize },
}

/// Picks under `max_error` with tie tolerance `tol`: of the candidates within budget on both
/// sets, those at least as fast as the fastest of them over `1 + tol` count as equally fast,
/// and of these the fewest bytes wins, then the smaller error, then the faster.
///
/// Only the candidates within budget take part, and the only measured comparison is each
/// one's throughput against the fastest's, so a noisy timing of a candidate the budget rules
/// out, or of one far slower, cannot move the choice. A tighter budget (a subset of the
/// candidates) never chooses one faster than the looser budget's choice times `1 + tol`: the
/// looser choice is at least the looser fastest over `1 + tol`, and that is at least as fast
/// as anything in the subset.
pub(crate) fn pick(costs: &[Cost], max_error: f64, tol: f64) -> Pick {
    let seen_ok = |c: &Cost| c.seen <= max_error;
    let within: Vec<usize> = (0..costs.len())
        .filter(|&i| seen_ok(&costs[i]) && costs[i].held <= max_error)
        .collect();
    let Some(fastest) = within.iter().map(|&i| costs[i].speed()).reduce(f64::max) else {
        let best = (0..costs.len())
            .min_by(|&a, &b| costs[a].worst().total_cmp(&costs[b].worst()))
            .expect("at least one candidate");
        return Pick::Nothing { best };
    };
    let floor = fastest / (1.0 + tol.max(0.0));
    let index = within
        .iter()
        .copied()
        .filter(|&i| costs[i].speed() >= floor)
        .min_by(|&a, &b| {
            let (ca, cb) = (&costs[a], &costs[b]);
            ca.bytes
                .cmp(&cb.bytes)
                .then(ca.worst().total_cmp(&cb.worst()))
                .then(cb.speed().total_cmp(&ca.speed()))
                .then(a.cmp(&b))
        })
        .expect("the fastest is at least its own floor");
    let rejected = by_speed(costs)
        .into_iter()
        .filter(|&i| seen_ok(&costs[i]) && costs[i].held > max_error)
        .filter(|&i| costs[i].speed() >= floor)
        .collect();
    Pick::Chosen { index, rejected }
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
    /// `max_error`: of those, the ones within the measured tie tolerance
    /// ([`Plan::speed_tolerance`], at least [`SPEED_TOLERANCE`]) of the fastest count as
    /// equally fast, and the fewest bytes among them wins, then the smallest error (see
    /// `pick`); [`Error::Budget`] (naming the best error reachable) when none is.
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
        let (choice, rejected) = match pick(&costs, max_error, self.speed_tolerance) {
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
            cached_timings: self.cached_timings,
            speed_tolerance: self.speed_tolerance,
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
