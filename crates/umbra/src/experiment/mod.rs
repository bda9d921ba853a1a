//! Experiments: many runs of several planners, per-run seeds, and their statistics.
//!
//! Run r of an experiment uses seed `scenario seed + r` (wrapping), so any single run can
//! be replayed with `umbra run SCENARIO --seed <that seed>`. Runs execute in parallel on
//! rayon's current pool; results are collected in (planner, run) order, so they do not
//! depend on the thread count.

pub mod fig3;
pub mod generate;
pub mod paper;

use crate::continuous::{ContinuousEvaluation, evaluate_record};
use crate::evaluate::{Evaluation, evaluate};
use crate::mission::{IntervalRecord, Trajectory, fly_scenario};
use crate::plan;
use crate::scenario::{PlannerKind, Scenario};
use rayon::prelude::*;
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The seed of run `run` of an experiment on a scenario with seed `base`.
pub fn run_seed(base: u64, run: usize) -> u64 {
    base.wrapping_add(run as u64)
}

/// One flown run of one planner.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The planner flown.
    pub planner: PlannerKind,
    /// Run index r, from 0.
    pub run: usize,
    /// Its seed, [`run_seed`].
    pub seed: u64,
    /// The evaluator's figures.
    pub evaluation: Evaluation,
    /// The planner's per-interval records (status, claim, search report, plan time).
    pub intervals: Vec<IntervalRecord>,
    /// What was flown (for per-step figures, e.g. [`crate::series::Series`]).
    pub trajectory: Trajectory,
    /// The between-slot figures ([`crate::continuous`]): over the flown track with `flight`,
    /// over (13)'s segments with `ideal`.
    pub continuous: ContinuousEvaluation,
}

impl RunResult {
    /// Intervals the planner itself reported infeasible.
    pub fn planner_infeasible(&self) -> usize {
        self.intervals.iter().filter(|i| i.status.is_infeasible()).count()
    }
}

/// Flies `runs` runs of each planner on `scenario`, in parallel on the current rayon pool.
///
/// `progress` is called (from any thread) with the number of runs finished so far.
/// The results are in planner-major, run-minor order.
pub fn compare(
    scenario: &Scenario,
    planners: &[PlannerKind],
    runs: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<RunResult> {
    let jobs: Vec<(PlannerKind, usize)> = planners.iter().flat_map(|&p| (0..runs).map(move |r| (p, r))).collect();
    let done = AtomicUsize::new(0);
    jobs.into_par_iter()
        .map(|(kind, run)| {
            let result = fly_one(scenario, kind, run);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            result
        })
        .collect()
}

/// Flies run `run` of planner `kind`, with the scenario's `[execution]`.
pub fn fly_one(scenario: &Scenario, kind: PlannerKind, run: usize) -> RunResult {
    let seed = run_seed(scenario.mission.seed, run);
    let mut planner = plan::build(kind, scenario);
    let record = fly_scenario(scenario, planner.as_mut(), seed, &mut |_, _| {});
    // The mission recorded exactly K·L steps (and K·L·n fine steps) for every UAV, so
    // evaluation cannot fail.
    let evaluation = evaluate(scenario, &record.trajectory).unwrap_or_else(|e| unreachable!("{e}"));
    let continuous = evaluate_record(scenario, &record).unwrap_or_else(|e| unreachable!("{e}"));
    RunResult {
        planner: kind,
        run,
        seed,
        evaluation,
        intervals: record.intervals,
        trajectory: record.trajectory,
        continuous,
    }
}

/// Mean with a 95% confidence interval (Student's t), and the extremes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean (summed in input order).
    pub mean: f64,
    /// Half-width of the 95% confidence interval of the mean: t(0.975, n−1)·s/√n; 0 for n < 2.
    pub ci95: f64,
    /// Sample standard deviation (n − 1); 0 for n < 2.
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// Summarises values (NaN when empty).
pub fn summarize(values: &[f64]) -> Summary {
    let n = values.len();
    if n == 0 {
        return Summary { n, mean: f64::NAN, ci95: f64::NAN, sd: f64::NAN, min: f64::NAN, max: f64::NAN };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let (sd, ci95) = if n < 2 {
        (0.0, 0.0)
    } else {
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
        let sd = var.sqrt();
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(f64::NAN, |d| d.inverse_cdf(0.975));
        (sd, t * sd / (n as f64).sqrt())
    };
    Summary {
        n,
        mean,
        ci95,
        sd,
        min: values.iter().copied().fold(f64::INFINITY, f64::min),
        max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Nearest-rank percentile (p in (0, 1]) of unsorted values; NaN when empty.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_by_hand() {
        // Values 1..=5: mean 3, s = √2.5 = 1.5811; t(0.975, 4) = 2.7764; half-width 1.9632.
        let s = summarize(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(s.mean, 3.0);
        assert!((s.sd - 2.5f64.sqrt()).abs() < 1e-12);
        assert!((s.ci95 - 2.776_445 * 2.5f64.sqrt() / 5f64.sqrt()).abs() < 1e-5);
        assert_eq!((s.min, s.max), (1.0, 5.0));
        assert_eq!(summarize(&[4.0]).ci95, 0.0);
        assert!(summarize(&[]).mean.is_nan());
        assert_eq!(percentile(&[5.0, 1.0, 3.0, 2.0, 4.0], 0.5), 3.0);
        assert_eq!(percentile(&[5.0, 1.0, 3.0, 2.0, 4.0], 0.95), 5.0);
        assert_eq!(run_seed(u64::MAX, 2), 1);
    }
}
