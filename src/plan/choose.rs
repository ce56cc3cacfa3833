//! The choice under a budget: the order candidates are tried in and the pick, shared by the
//! planner's [`PlanTable::choose`] and the scenes' per-material plans.

use super::{Candidate, Metric, Plan, PlanTable};
use crate::Error;

/// Throughputs within this fraction of a faster one count as equal when choosing, unless the
/// measured run-to-run spread asks for more: the floor of the tie tolerance (5%).
pub const SPEED_TOLERANCE: f64 = 0.05;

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

/// The order candidates are tried in: by throughput, fastest first, in clusters of near-ties:
/// the fastest candidate not yet placed leads a cluster of every remaining one within `tol` of
/// its throughput (relative), and inside a cluster fewer bytes come first, then the smaller
/// error, then the faster. The order is fixed by the measurements alone, so a tighter budget
/// (fewer candidates within it) never picks one earlier in it; and a near-tie is decided by
/// bytes and error, not by which run was lucky.
pub(crate) fn order(costs: &[Cost], tol: f64) -> Vec<usize> {
    // NaN (a failed timing) counts as the slowest; +inf (nothing to time) as the fastest.
    let speed = |i: usize| {
        let s = costs[i].mq_per_s;
        if s.is_nan() {
            0.0
        } else {
            s
        }
    };
    let mut by_speed: Vec<usize> = (0..costs.len()).collect();
    by_speed.sort_by(|&a, &b| speed(b).total_cmp(&speed(a)).then(a.cmp(&b)));
    let mut out = Vec::with_capacity(costs.len());
    let mut placed = vec![false; costs.len()];
    for &lead in &by_speed {
        if placed[lead] {
            continue;
        }
        let floor = speed(lead) / (1.0 + tol.max(0.0));
        let mut cluster: Vec<usize> = by_speed
            .iter()
            .copied()
            .filter(|&i| !placed[i] && speed(i) >= floor)
            .collect();
        cluster.sort_by(|&a, &b| {
            let (ca, cb) = (&costs[a], &costs[b]);
            ca.bytes
                .cmp(&cb.bytes)
                .then(ca.worst().total_cmp(&cb.worst()))
                .then(speed(b).total_cmp(&speed(a)))
                .then(a.cmp(&b))
        });
        for &i in &cluster {
            placed[i] = true;
        }
        out.extend(cluster);
    }
    out
}

/// The choice under a budget, for the 2D/3D/cube planner and the scenes' alike.
pub(crate) enum Pick {
    /// The first candidate in [`order`] within budget on both sets, and those before it that
    /// only the held-out set rejected.
    Chosen { index: usize, rejected: Vec<usize> },
    /// None is: the one with the smallest error on either set.
    Nothing { best: usize },
}

/// Picks under `max_error` (at least one candidate), ties within `tol` (see [`order`]).
pub(crate) fn pick(costs: &[Cost], max_error: f64, tol: f64) -> Pick {
    let mut rejected = Vec::new();
    for i in order(costs, tol) {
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
    /// `max_error`: the fastest, throughputs within the measured tie tolerance (three times the
    /// median run-to-run spread, at least [`SPEED_TOLERANCE`]) of a faster one counting as equal, then the fewest bytes, then the smallest error (see
    /// [`order`]); [`Error::Budget`] (naming the best error reachable) when none is.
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
