//! The choice under a budget: the rule that picks among measured candidates, shared by the
//! planner's [`PlanTable::choose`] and the scenes' per-material plans.

use super::{Candidate, Metric, Plan, PlanTable};
use crate::Error;
use crate::PlanProblem;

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
        return Err(Error::BadPlan(PlanProblem::Budget { got: max_error }));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn c(mq_per_s: f64, bytes: u64, seen: f64, held: f64) -> Cost {
        Cost {
            mq_per_s,
            bytes,
            seen,
            held,
        }
    }

    fn chosen(costs: &[Cost], max: f64, tol: f64) -> usize {
        match pick(costs, max, tol) {
            Pick::Chosen { index, .. } => index,
            Pick::Nothing { best } => panic!("nothing within {max}; best {best}"),
        }
    }

    /// Within the tolerance of the fastest, fewer bytes win, then the smaller error; outside
    /// it, speed wins; a candidate out of budget takes no part, however fast.
    #[test]
    fn ties_go_to_bytes_then_error() {
        let costs = [
            c(114.3, 4 << 20, 1e-3, 1e-3), // fastest, 4x the bytes
            c(111.2, 1 << 20, 2e-3, 2e-3), // 2.7% slower, a quarter of the bytes
            c(111.0, 1 << 20, 1e-3, 1e-3), // as few bytes, smaller error
            c(500.0, 1 << 10, 1.0, 1.0),   // far faster, far out of budget
            c(50.0, 1 << 8, 1e-3, 1e-3),   // fewest bytes, but 2.3x slower
        ];
        assert_eq!(chosen(&costs, 1e-2, 0.2), 2);
        // A zero tolerance is plain speed.
        assert_eq!(chosen(&costs, 1e-2, 0.0), 0);
        // Wide enough to tie the slow one: its bytes win.
        assert_eq!(chosen(&costs, 1e-2, 1.5), 4);
    }

    /// Held-out failures are stepped past and listed when they would have competed; a budget
    /// nothing meets names the smallest error; NaN throughput counts as the slowest.
    #[test]
    fn held_out_nothing_and_nan() {
        let costs = [
            c(100.0, 10, 1e-3, 5e-2),   // the sample flatters it
            c(f64::NAN, 1, 1e-3, 1e-3), // failed timing
            c(95.0, 20, 1e-3, 1e-3),
        ];
        match pick(&costs, 1e-2, 0.2) {
            Pick::Chosen { index, rejected } => {
                assert_eq!(index, 2);
                assert_eq!(rejected, vec![0]);
            }
            Pick::Nothing { .. } => panic!("candidate 2 is within budget"),
        }
        match pick(&costs, 1e-4, 0.2) {
            Pick::Nothing { best } => assert!(best == 1 || best == 2),
            Pick::Chosen { index, .. } => panic!("chose {index} under 1e-4"),
        }
    }

    /// For every budget and a pseudo-random table: the choice is within budget, and a
    /// tighter budget never chooses one faster than the looser choice times 1 + tol.
    #[test]
    fn tighter_budgets_are_never_faster_beyond_the_tolerance() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let costs: Vec<Cost> = (0..12)
                .map(|_| {
                    let e = 10f64.powf(-4.0 * r());
                    c(
                        50.0 + 300.0 * r(),
                        1 << (4 + (r() * 8.0) as u32),
                        e,
                        e * (0.8 + 0.4 * r()),
                    )
                })
                .collect();
            let tol = 0.2;
            let mut looser: Option<f64> = None;
            for max in [1.0, 1e-1, 1e-2, 1e-3, 1e-4] {
                let Pick::Chosen { index, .. } = pick(&costs, max, tol) else {
                    break;
                };
                assert!(costs[index].worst() <= max);
                if let Some(l) = looser {
                    worst = worst.max(costs[index].mq_per_s / l);
                    assert!(costs[index].mq_per_s <= l * (1.0 + tol));
                }
                looser = Some(costs[index].mq_per_s);
            }
        }
        eprintln!(
            "largest tighter / looser throughput: {worst:.3} (bound {:.3})",
            1.2
        );
    }
}
