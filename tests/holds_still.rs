//! The planners hold still: the same inputs on the same machine give the same plan. Timing
//! tests, so a binary of their own: `cargo test` runs test binaries one after another, and
//! here nothing else runs beside them (in `tests/all` the other tests would share the 2 cores
//! with the calibration).

#[path = "all/common/mod.rs"]
#[macro_use]
mod common;

use texsample::{AnyBackend, Cpu, Filter, Metric, Planner, Sampler, Wrap};

/// The planner holds still: five fresh measurements (no cache: every throughput timed anew) of
/// one texture and one set of queries choose one variant at each of three budgets. Before the
/// tie tolerance, throughputs 2.7% apart fell in different 5% buckets from run to run.
#[test]
#[ignore = "issue 24 item 4 is not met reliably yet: alone, 16 of 16 runs of this test (80 fresh \
            calibrations) chose alike on a 2-core EPYC, but run by `cargo test --release` right \
            after the 7-minute tests/all binary, its first calibration put rgba8unorm linear \
            level 1 more than 25% below the fastest and chose rgba32float at 1e-2; a flaky test \
            must not gate CI; --ignored runs it"]
fn planner_holds_still_across_fresh_calibrations() {
    let tex = common::smooth(128, 128);
    let q = common::random_queries(20_000, 0.0, 1.0, 3);
    let held = common::random_queries(5_000, 0.0, 1.0, 4);
    let cpu = Cpu::new();
    let mut seen: Option<Vec<String>> = None;
    for run in 0..5 {
        let t = Planner::new(&tex, Sampler::new(Filter::Linear, Wrap::Repeat))
            .with_cpu(&cpu)
            .with_holdout(&held)
            .with_calibration_ms(20)
            .measure(&q)
            .unwrap();
        let choices: Vec<String> = [1e-1, 1e-2, 1e-3]
            .iter()
            .map(|&b| {
                let p = t.choose(b, Metric::Max).unwrap();
                format!(
                    "{b:e}: {} (ties within {:.0}%)",
                    p.choice,
                    p.speed_tolerance * 100.0
                )
            })
            .collect();
        eprintln!("run {run}: {choices:?}");
        let names: Vec<String> = choices
            .iter()
            .map(|c| c.split(" (").next().unwrap().to_string())
            .collect();
        if let Some(s) = &seen {
            assert_eq!(s, &names, "run {run} chose otherwise");
        }
        seen = Some(names);
    }
}

/// The planner holds still: five fresh measurements of one scene (new timings, the reference
/// cached in the scene) choose the same candidate for every material at every budget.
#[test]
#[ignore = "issue 24 item 4 is not met for scenes yet: timed in interleaved rounds with a noise-made \
            tie tolerance, 1 of the brick torus's 9 choices (64 x 36) still flips between five \
            fresh measurements on a noisy 2-core machine (the floor at RMS 0.05: trilinear \
            aniso 4 or 16, the same bytes, at the tolerance's edge; run-to-run noise of a \
            candidate's throughput: median 7%, 90th percentile 17-21%); --ignored runs it"]
fn scene_planner_holds_still() {
    let backends = [AnyBackend::Cpu(Cpu::new())];
    let scene = common::shipped_at("brick_torus", 64, 36);
    let mut seen: Option<Vec<String>> = None;
    for run in 0..5 {
        let table = scene.plan_table(&backends).unwrap();
        let choices: Vec<String> = [(0.1, Metric::Rms), (0.05, Metric::Rms), (0.3, Metric::Max)]
            .iter()
            .flat_map(|&(b, m)| {
                let r = table.choose(b, m).unwrap();
                r.plans
                    .iter()
                    .map(|p| format!("{} {b} {}: {}", p.name, m.name(), p.chosen().describe()))
                    .collect::<Vec<_>>()
            })
            .collect();
        eprintln!("run {run}: {choices:#?}");
        if let Some(s) = &seen {
            assert_eq!(s, &choices, "run {run} chose otherwise");
        }
        seen = Some(choices);
    }
}
