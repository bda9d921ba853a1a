//! Receding-horizon missions: plan an interval, fly it, start the next from where it ended.
//!
//! [`fly`] executes plans exactly as (13) predicts; [`fly_with`] takes any
//! [`Execution`] (e.g. [`execution::Flight`], which flies the continuous model (1)), and
//! [`fly_scenario`] the one the scenario's `[execution]` table names.

use crate::execution::{self, Execution, FineTrack, Ideal};
use crate::model::dynamics::UavState;
use crate::plan::{IntervalProblem, PlanClaim, PlanStatus, Planner, SearchReport};
use crate::rng::Streams;
use crate::scenario::{ExecutionKind, Scenario};
use std::time::{Duration, Instant};

/// What was flown: `states[i][step]` for UAV i at steps 0..=K·L (step 0 is the start).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Per UAV, per step.
    pub states: Vec<Vec<UavState>>,
}

impl Trajectory {
    /// A trajectory holding only the start states.
    pub fn starting_at(start: &[UavState]) -> Self {
        Self { states: start.iter().map(|s| vec![*s]).collect() }
    }

    /// The last recorded state of each UAV.
    pub fn last_states(&self) -> Vec<UavState> {
        self.states.iter().filter_map(|s| s.last().copied()).collect()
    }

    /// The number of steps flown (recorded states per UAV minus the start).
    pub fn steps(&self) -> usize {
        self.states.first().map_or(0, |s| s.len().saturating_sub(1))
    }
}

/// One interval of a mission, as the planner saw it.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalRecord {
    /// The planner's status and cause.
    pub status: PlanStatus,
    /// The planner's own figures (diagnostic; reports use the evaluator).
    pub claim: PlanClaim,
    /// Bound, gap and node count, from exhaustive search.
    pub search: Option<SearchReport>,
    /// Wall-clock planning time. The only non-deterministic field of a record.
    pub plan_time: Duration,
}

/// A whole flown mission.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionRecord {
    /// The planner's name.
    pub planner: String,
    /// The run's seed.
    pub seed: u64,
    /// States at every step.
    pub trajectory: Trajectory,
    /// One record per interval.
    pub intervals: Vec<IntervalRecord>,
    /// How the plans were flown.
    pub execution: ExecutionKind,
    /// The fine-step track, when the execution records one (`flight`).
    pub track: Option<FineTrack>,
}

/// Flies the K intervals of `scenario` with `planner` and `seed`, executing each plan
/// exactly as (13) predicts ([`Ideal`], whatever the scenario's `[execution]` says); calls
/// `progress(done, total)` after each interval.
pub fn fly(
    scenario: &Scenario,
    planner: &mut dyn Planner,
    seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> MissionRecord {
    fly_with(scenario, planner, seed, &mut Ideal, progress)
}

/// Flies `scenario` with the execution its `[execution]` table asks for
/// ([`execution::build`]): [`fly`] for `ideal`, [`fly_with`] a [`execution::Flight`] for
/// `flight`.
pub fn fly_scenario(
    scenario: &Scenario,
    planner: &mut dyn Planner,
    seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> MissionRecord {
    let mut execution = execution::build(scenario);
    fly_with(scenario, planner, seed, execution.as_mut(), progress)
}

/// Flies the K intervals of `scenario` with `planner` and `seed`, executing each plan with
/// `execution`: interval k is planned from the states `execution` actually reached at the
/// end of interval k − 1, as the paper's simulation loop (Fig. 4) does. Calls
/// `progress(done, total)` after each interval.
pub fn fly_with(
    scenario: &Scenario,
    planner: &mut dyn Planner,
    seed: u64,
    execution: &mut dyn Execution,
    progress: &mut dyn FnMut(usize, usize),
) -> MissionRecord {
    let streams = Streams::new(seed);
    let k_total = scenario.mission.intervals;
    let mut trajectory = Trajectory::starting_at(&scenario.start_states());
    let mut intervals = Vec::with_capacity(k_total);
    for k in 0..k_total {
        let start = trajectory.last_states();
        let problem = IntervalProblem::new(scenario, &start, k);
        let t0 = Instant::now();
        let plan = planner.plan(&problem, &streams);
        let plan_time = t0.elapsed();
        let flown = execution.fly(&problem, &plan, &streams);
        for (states, f) in trajectory.states.iter_mut().zip(flown) {
            states.extend(f);
        }
        intervals.push(IntervalRecord { status: plan.status, claim: plan.claim, search: plan.search, plan_time });
        progress(k + 1, k_total);
    }
    MissionRecord {
        planner: planner.name().to_string(),
        seed,
        trajectory,
        intervals,
        execution: execution.kind(),
        track: execution.take_track(),
    }
}
