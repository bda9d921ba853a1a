//! Experiments: many runs of several planners, per-run seeds, and their statistics.
//!
//! Run r of an experiment uses seed `scenario seed + r` (wrapping), so any single run can
//! be replayed with `umbra run SCENARIO --seed <that seed>`. Runs execute in parallel on
//! rayon's current pool; results are collected in (planner, run) order, so they do not
//! depend on the thread count.

pub mod adoption;
pub mod fig3;
pub mod frontier;
pub mod generate;
pub mod paper;
mod planners;
pub mod shard;
mod summary;
pub mod sweep;
pub mod wide_area;

pub use frontier::{FrontierPoint, frontier};
pub use planners::{planner_kind, planner_list};
pub use shard::{Shard, ShardError};
pub use summary::{
    ContinuousSummary, Metric, PairedDifference, PlanMs, PlannerSummary, Summary, Verdict, paired, paired_difference,
    percentile, pooled_disguise, summarize,
};
pub use sweep::{Comparison, Param, Sweep, SweepError, SweepPoint, comparison, sweep, sweep_values};

use crate::evaluate::continuous::{ContinuousEvaluation, evaluate_record};
use crate::evaluate::{EvaluateError, Evaluation, evaluate};
use crate::mission::{self, IntervalRecord, MissionError, Trajectory};
use crate::plan::{self, Planner};
use crate::scenario::{PlannerKind, Scenario, ScenarioError};
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The most runs per planner an experiment accepts.
pub const MAX_RUNS: usize = 1_000_000;

/// The seed of run `run` of an experiment on a scenario with seed `base`.
pub fn run_seed(base: u64, run: usize) -> u64 {
    base.wrapping_add(run as u64)
}

/// Makes a planner for a scenario: a name and an allocator, as OMPL's
/// `Benchmark::addPlannerAllocator` takes. Built-in planners convert from [`PlannerKind`];
/// any other [`Planner`] enters through [`PlannerFactory::new`].
#[derive(Clone)]
pub struct PlannerFactory {
    name: String,
    alloc: Arc<Allocator>,
}

/// What a [`PlannerFactory`] calls to make a planner for a scenario.
pub type Allocator = dyn Fn(&Scenario) -> Result<Box<dyn Planner>, ScenarioError> + Send + Sync;

impl PlannerFactory {
    /// A factory named `name` (as it appears in results) that builds planners with `alloc`.
    pub fn new(
        name: impl Into<String>,
        alloc: impl Fn(&Scenario) -> Result<Box<dyn Planner>, ScenarioError> + Send + Sync + 'static,
    ) -> Self {
        Self { name: name.into(), alloc: Arc::new(alloc) }
    }

    /// The name results carry.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A fresh planner for `scenario`.
    pub fn build(&self, scenario: &Scenario) -> Result<Box<dyn Planner>, ScenarioError> {
        (self.alloc)(scenario)
    }
}

impl From<PlannerKind> for PlannerFactory {
    fn from(kind: PlannerKind) -> Self {
        Self::new(kind.name(), move |s| plan::build_as(kind, s))
    }
}

impl std::fmt::Debug for PlannerFactory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlannerFactory").field("name", &self.name).finish_non_exhaustive()
    }
}

/// Why an experiment could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// The scenario is not valid, or a planner refused it.
    #[error("invalid scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// No planner given.
    #[error("name at least one planner")]
    NoPlanners,
    /// A planner named twice (its runs would be merged into one row).
    #[error("planner `{name}` is named twice; each planner runs once per run index")]
    DuplicatePlanner {
        /// The name given twice.
        name: String,
    },
    /// A name in a list of planners that names no built-in planner.
    #[error("unknown planner `{name}`; expected one of: {}", PlannerKind::names())]
    UnknownPlanner {
        /// The name as given.
        name: String,
    },
    /// A list of planners that names one twice.
    #[error("`{name}` is named twice; each planner runs once per run index (use --runs for more runs)")]
    RepeatedPlanner {
        /// The name given twice.
        name: String,
    },
    /// Runs outside 1..=[`MAX_RUNS`].
    #[error("runs must be between 1 and {max}, got {runs}", max = MAX_RUNS)]
    Runs {
        /// The runs asked for.
        runs: usize,
    },
    /// A wide area that cannot be generated.
    #[error("{0}")]
    WideArea(#[from] wide_area::WideAreaError),
    /// Zero worker threads asked for.
    #[error("must be at least 1")]
    Jobs,
    /// The pool of worker threads could not be made.
    #[error("{0}")]
    Threads(String),
    /// A mission failed (a planner returned a plan of the wrong shape).
    #[error("{planner}, run {run}: {source}")]
    Mission {
        /// The planner's name.
        planner: String,
        /// The run index.
        run: usize,
        /// What went wrong (boxed: a mission's error is large, and rare).
        source: Box<MissionError>,
    },
    /// The evaluator rejected a flown trajectory.
    #[error("{planner}, run {run}: {source}")]
    Evaluate {
        /// The planner's name.
        planner: String,
        /// The run index.
        run: usize,
        /// What went wrong.
        source: EvaluateError,
    },
}

/// One flown run of one planner.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The planner's name.
    pub planner: String,
    /// Run index r, from 0.
    pub run: usize,
    /// Its seed, [`run_seed`].
    pub seed: u64,
    /// The evaluator's figures.
    pub evaluation: Evaluation,
    /// The planner's per-interval records (status, claim, search report, plan time).
    pub intervals: Vec<IntervalRecord>,
    /// What was flown (for per-step figures, e.g. [`crate::evaluate::series::Series`]).
    pub trajectory: Trajectory,
    /// The between-slot figures ([`crate::evaluate::continuous`]): over the flown track with `flight`,
    /// over (13)'s segments with `ideal`.
    pub continuous: ContinuousEvaluation,
}

impl RunResult {
    /// Intervals the planner itself reported infeasible.
    pub fn planner_infeasible(&self) -> usize {
        self.intervals.iter().filter(|i| i.status.is_infeasible()).count()
    }

    /// Intervals the planner flew as feasible but without a certified end state (`rrt`).
    pub fn uncertified(&self) -> usize {
        self.intervals.iter().filter(|i| i.status == crate::plan::PlanStatus::FeasibleUncertified).count()
    }

    /// Plan time of each interval, ms.
    pub fn plan_ms(&self) -> impl Iterator<Item = f64> + '_ {
        self.intervals.iter().map(|i| i.plan_time.as_secs_f64() * 1e3)
    }
}

/// Watches an experiment from any worker thread. `()` watches nothing.
///
/// An experiment of several stages (a sweep's points, the cases of Table II) calls
/// [`begin`](Self::begin) before each stage, [`run_done`](Self::run_done) as its runs finish, and
/// [`end`](Self::end) after it; [`compare`] alone only calls `run_done`.
pub trait ExperimentObserver: Sync {
    /// A stage named `label` (e.g. `table2 case1 complete`) of `total` runs begins.
    fn begin(&self, label: &str, total: usize) {
        let _ = (label, total);
    }

    /// `done` of `total` runs have finished (in any order).
    fn run_done(&self, done: usize, total: usize) {
        let _ = (done, total);
    }

    /// The stage begun last has ended.
    fn end(&self) {}
}

impl ExperimentObserver for () {}

/// Checks an experiment's planners (at least one, no name twice) and run count.
pub fn check_experiment(planners: &[PlannerFactory], runs: usize) -> Result<(), ExperimentError> {
    if planners.is_empty() {
        return Err(ExperimentError::NoPlanners);
    }
    let names: Vec<&str> = planners.iter().map(PlannerFactory::name).collect();
    if let Some(name) = planners::first_repeat(&names) {
        return Err(ExperimentError::DuplicatePlanner { name: name.to_string() });
    }
    if runs == 0 || runs > MAX_RUNS {
        return Err(ExperimentError::Runs { runs });
    }
    Ok(())
}

/// Runs `f` on a rayon pool of `jobs` worker threads, or on the current pool when `None`.
pub fn on_threads<T: Send>(jobs: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, ExperimentError> {
    match jobs {
        None => Ok(f()),
        Some(0) => Err(ExperimentError::Jobs),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| ExperimentError::Threads(e.to_string()))?;
            Ok(pool.install(f))
        }
    }
}

/// Flies `runs` runs of each planner on `scenario`, in parallel on the current rayon pool.
///
/// `observer` is told (from any thread) how many runs have finished. The results are in
/// planner-major, run-minor order, whatever the thread count.
pub fn compare(
    scenario: &Scenario,
    planners: &[PlannerFactory],
    runs: usize,
    observer: &dyn ExperimentObserver,
) -> Result<Vec<RunResult>, ExperimentError> {
    compare_runs(scenario, planners, runs, Shard::WHOLE, observer)
}

/// [`compare`] of only the runs of `shard` ([`Shard::runs`]) among `runs` per planner, in
/// planner-major, run-minor order. Each run is the one [`compare`] flies at its index.
pub fn compare_runs(
    scenario: &Scenario,
    planners: &[PlannerFactory],
    runs: usize,
    shard: Shard,
    observer: &dyn ExperimentObserver,
) -> Result<Vec<RunResult>, ExperimentError> {
    check_experiment(planners, runs)?;
    scenario.validate()?;
    let slice = shard.runs(runs);
    let total = planners.len() * slice.len();
    let jobs: Vec<(&PlannerFactory, usize)> =
        planners.iter().flat_map(|p| slice.clone().map(move |r| (p, r))).collect();
    let done = AtomicUsize::new(0);
    jobs.into_par_iter()
        .map(|(factory, run)| {
            let result = fly_one(scenario, factory, run);
            observer.run_done(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            result
        })
        .collect()
}

/// Flies run `run` of `factory`'s planner on `scenario` with seed [`run_seed`], with the
/// scenario's `[execution]`, and evaluates it.
pub fn fly_one(scenario: &Scenario, factory: &PlannerFactory, run: usize) -> Result<RunResult, ExperimentError> {
    let mut s = scenario.clone();
    s.mission.seed = run_seed(scenario.mission.seed, run);
    let name = factory.name().to_string();
    let mut planner = factory.build(&s)?;
    let record = mission::fly(&s, planner.as_mut()).map_err(|source| ExperimentError::Mission {
        planner: name.clone(),
        run,
        source: Box::new(source),
    })?;
    let evaluation = evaluate(&s, &record.trajectory).map_err(|source| ExperimentError::Evaluate {
        planner: name.clone(),
        run,
        source: source.clone(),
    })?;
    let continuous = evaluate_record(&s, &record).map_err(|source| ExperimentError::Evaluate {
        planner: name.clone(),
        run,
        source,
    })?;
    Ok(RunResult {
        planner: name,
        run,
        seed: s.mission.seed,
        evaluation,
        intervals: record.intervals,
        trajectory: record.trajectory,
        continuous,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_wrap() {
        assert_eq!(run_seed(u64::MAX, 2), 1);
    }

    #[test]
    fn duplicate_planners_are_refused() {
        let p: Vec<PlannerFactory> = [PlannerKind::Random, PlannerKind::Random].into_iter().map(Into::into).collect();
        assert_eq!(check_experiment(&p, 3), Err(ExperimentError::DuplicatePlanner { name: "random".into() }));
        assert_eq!(
            check_experiment(&p, 3).unwrap_err().to_string(),
            "planner `random` is named twice; each planner runs once per run index"
        );
        assert_eq!(check_experiment(&[], 3), Err(ExperimentError::NoPlanners));
        assert_eq!(ExperimentError::NoPlanners.to_string(), "name at least one planner");
        assert!(matches!(check_experiment(&p[..1], 0), Err(ExperimentError::Runs { runs: 0 })));
        assert!(matches!(check_experiment(&p[..1], usize::MAX), Err(ExperimentError::Runs { .. })));
        assert!(check_experiment(&p[..1], 3).is_ok());
    }
}
