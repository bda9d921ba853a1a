//! Receding-horizon missions: plan an interval, fly it, start the next from where it ended.
//!
//! [`fly`] flies a scenario as its `[execution]` table says, with its seed; [`fly_with`] takes
//! any [`Execution`] (e.g. [`execution::Ideal`], which flies (13) exactly, or
//! [`execution::Flight`], which flies the continuous model (1)) and an optional
//! [`MissionObserver`] (`&mut ()` for none).
//!
//! The mission owns the loop, as argmin's executor does: it resets the planner, hands it one
//! interval at a time, checks that each plan has one row of L controls and states per UAV,
//! flies it, and records what was flown. A plan of the wrong shape is an error
//! ([`MissionError::PlanShape`]), never a silently truncated trajectory.

use crate::execution::{self, Execution, ExecutionError, FineTrack};
use crate::model::dynamics::UavState;
use crate::plan::{
    Certification, IngressReport, IntervalPlan, IntervalProblem, PlanClaim, PlanError, PlanStatus, Planner,
    ProblemError, SearchReport,
};
use crate::rng::Streams;
use crate::scenario::{ExecutionKind, ReplanFrom, Scenario, ScenarioError};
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
    /// The transit's targets, when the planner flew one (`rrt`'s ingress).
    pub ingress: Option<IngressReport>,
    /// Whether the interval's end states are certified, and until when.
    pub certification: Certification,
    /// Wall-clock planning time. The only non-deterministic field of a record.
    pub plan_time: Duration,
}

/// A whole flown mission.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionRecord {
    /// The planner's name.
    pub planner: String,
    /// The run's seed (the scenario's `mission.seed`).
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

/// A lapse of a planner that certifies its plans (`rrt`, `complete-certified`): after its
/// first certified interval, a run of intervals that did not end certified (uncertified, a
/// transit, a fallback), as the intervals' [`Certification`] says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lapse {
    /// The first interval of the run (0-based).
    pub interval: usize,
    /// How many intervals it lasted.
    pub intervals: usize,
    /// Whether a certified interval followed (false: the mission ended first).
    pub recovered: bool,
}

impl MissionRecord {
    /// Intervals flown as a transit towards the target formation.
    pub fn ingress_intervals(&self) -> usize {
        self.intervals.iter().filter(|i| matches!(i.status, PlanStatus::Ingress { .. })).count()
    }

    /// The lower bound on arrival of the first transit (from its interval's start), s.
    pub fn arrival_lower_bound_s(&self) -> Option<f64> {
        self.intervals.iter().find_map(|i| i.ingress.as_ref().map(|g| g.lower_bound_s))
    }

    /// The lapses after the first certified interval; empty for planners that never certify.
    pub fn lapses(&self) -> Vec<Lapse> {
        let certified = |i: &IntervalRecord| i.certification.is_certified();
        let Some(first) = self.intervals.iter().position(certified) else { return Vec::new() };
        let mut out = Vec::new();
        let mut k = first;
        while k < self.intervals.len() {
            if certified(&self.intervals[k]) {
                k += 1;
                continue;
            }
            let start = k;
            while k < self.intervals.len() && !certified(&self.intervals[k]) {
                k += 1;
            }
            out.push(Lapse { interval: start, intervals: k - start, recovered: k < self.intervals.len() });
        }
        out
    }
}

/// Why a mission could not be flown.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MissionError {
    /// The scenario is not valid.
    #[error("invalid scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// A planner returned a plan that does not have one row of L controls and L states per UAV
    /// (for example a planner built for another scenario).
    #[error("planner `{planner}`, interval {interval}: {detail}")]
    PlanShape {
        /// The planner's name.
        planner: String,
        /// The 0-based interval.
        interval: usize,
        /// What does not fit.
        detail: String,
    },
    /// The interval's problem could not be made from the states reached (for example, an
    /// execution reached a non-finite state).
    #[error("interval {interval}: {error}")]
    Problem {
        /// The 0-based interval.
        interval: usize,
        /// What is wrong with the problem.
        error: ProblemError,
    },
    /// The planner refused the interval (for example, a planner built for another scenario).
    #[error("planner `{planner}`, interval {interval}: {error}")]
    Plan {
        /// The planner's name.
        planner: String,
        /// The 0-based interval.
        interval: usize,
        /// Why it refused.
        error: PlanError,
    },
    /// A UAV's fallback loiter could not be flown ([`crate::team::fallback_path`]).
    #[error("interval {interval}: {error}")]
    Fallback {
        /// The 0-based interval.
        interval: usize,
        /// Why.
        error: crate::team::FallbackError,
    },
    /// An execution could not fly a plan (for example, a vehicle stopped answering).
    #[error("execution `{execution}`, interval {interval}: {error}")]
    Execution {
        /// The execution's kind.
        execution: ExecutionKind,
        /// The 0-based interval.
        interval: usize,
        /// What went wrong.
        error: ExecutionError,
    },
    /// An execution returned flown states that do not have one row of L states per UAV.
    #[error("execution `{execution}`, interval {interval}: {detail}")]
    FlownShape {
        /// The execution's kind.
        execution: ExecutionKind,
        /// The 0-based interval.
        interval: usize,
        /// What does not fit.
        detail: String,
    },
}

/// Watches a mission as it flies. Every method has a no-op default; `()` watches nothing.
pub trait MissionObserver {
    /// Interval `done − 1` has been planned and flown; `total` is K.
    fn interval_done(&mut self, done: usize, total: usize, record: &IntervalRecord) {
        let _ = (done, total, record);
    }
}

impl MissionObserver for () {}

/// A [`MissionObserver`] that calls a closure with (intervals done, K) after each interval.
pub struct Progress<F: FnMut(usize, usize)>(pub F);

impl<F: FnMut(usize, usize)> MissionObserver for Progress<F> {
    fn interval_done(&mut self, done: usize, total: usize, _: &IntervalRecord) {
        (self.0)(done, total)
    }
}

/// Flies the K intervals of `scenario` with `planner`, seeded by `mission.seed`, executing
/// each plan as the scenario's `[execution]` table says ([`execution::build`]).
pub fn fly(scenario: &Scenario, planner: &mut dyn Planner) -> Result<MissionRecord, MissionError> {
    scenario.validate()?;
    let mut execution = execution::build(scenario)?;
    fly_with(scenario, planner, execution.as_mut(), &mut ())
}

/// Flies the K intervals of `scenario` with `planner`, seeded by `mission.seed`, executing each
/// plan with `execution`: interval k is planned from the states `execution` actually reached
/// at the end of interval k − 1, as the paper's simulation loop (Fig. 4) does, or, with
/// `execution.replan_from = "plan"`, from the end states of interval k − 1's plan (the
/// execution then keeps its vehicles' true states itself). `observer` is told after each
/// interval.
pub fn fly_with(
    scenario: &Scenario,
    planner: &mut dyn Planner,
    execution: &mut dyn Execution,
    observer: &mut dyn MissionObserver,
) -> Result<MissionRecord, MissionError> {
    scenario.validate()?;
    let streams = Streams::new(scenario.mission.seed);
    let k_total = scenario.mission.intervals;
    let mut trajectory = Trajectory::starting_at(&scenario.start_states());
    let mut intervals = Vec::with_capacity(k_total);
    planner.reset();
    // The previous plan's end states, for `execution.replan_from = "plan"`.
    let mut planned_end: Option<Vec<UavState>> = None;
    for k in 0..k_total {
        let start = match (scenario.execution.replan_from, planned_end.take()) {
            (ReplanFrom::Plan, Some(end)) => end,
            _ => trajectory.last_states(),
        };
        let problem =
            IntervalProblem::new(scenario, &start, k).map_err(|error| MissionError::Problem { interval: k, error })?;
        let t0 = Instant::now();
        let plan = planner.plan(&problem, &streams).map_err(|error| MissionError::Plan {
            planner: planner.name().to_string(),
            interval: k,
            error,
        })?;
        let plan_time = t0.elapsed();
        check_plan(scenario, &plan).map_err(|detail| MissionError::PlanShape {
            planner: planner.name().to_string(),
            interval: k,
            detail,
        })?;
        let flown = execution.fly(&problem, &plan, &streams).map_err(|error| MissionError::Execution {
            execution: execution.kind(),
            interval: k,
            error,
        })?;
        check_rows(scenario, &flown, "flown states").map_err(|detail| MissionError::FlownShape {
            execution: execution.kind(),
            interval: k,
            detail,
        })?;
        planned_end = Some(plan.states.iter().filter_map(|row| row.last().copied()).collect());
        for (states, f) in trajectory.states.iter_mut().zip(flown) {
            states.extend(f);
        }
        let record = IntervalRecord {
            status: plan.status,
            claim: plan.claim,
            search: plan.search,
            ingress: plan.ingress,
            certification: plan.certification,
            plan_time,
        };
        observer.interval_done(k + 1, k_total, &record);
        intervals.push(record);
    }
    Ok(MissionRecord {
        planner: planner.name().to_string(),
        seed: scenario.mission.seed,
        trajectory,
        intervals,
        execution: execution.kind(),
        track: execution.take_track(),
    })
}

/// Whether `plan` has N rows of L controls and L finite states.
fn check_plan(scenario: &Scenario, plan: &IntervalPlan) -> Result<(), String> {
    check_rows(scenario, &plan.controls, "controls")?;
    check_rows(scenario, &plan.states, "states")?;
    for (i, row) in plan.states.iter().enumerate() {
        if let Some(l) =
            row.iter().position(|s| !s.position_m.iter().all(|x| x.is_finite()) || !s.heading_rad.is_finite())
        {
            return Err(format!("`{}` has a non-finite state at slot {}", scenario.uavs[i].name, l + 1));
        }
    }
    Ok(())
}

/// Whether `rows` has one row of L entries per UAV of the scenario.
fn check_rows<T>(scenario: &Scenario, rows: &[Vec<T>], what: &str) -> Result<(), String> {
    let (n, l) = (scenario.uavs.len(), scenario.mission.slots);
    if rows.len() != n {
        return Err(format!("{what} for {} UAVs, the scenario has {n}", rows.len()));
    }
    match rows.iter().position(|r| r.len() != l) {
        Some(i) => {
            Err(format!("{what}: `{}` has {} slots, an interval has L = {l}", scenario.uavs[i].name, rows[i].len()))
        }
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Infeasibility;

    fn record(status: PlanStatus, certification: Certification) -> IntervalRecord {
        IntervalRecord {
            status,
            claim: PlanClaim::default(),
            search: None,
            ingress: None,
            certification,
            plan_time: Duration::ZERO,
        }
    }

    fn mission(intervals: Vec<IntervalRecord>) -> MissionRecord {
        MissionRecord {
            planner: "test".into(),
            seed: 0,
            trajectory: Trajectory::starting_at(&[]),
            intervals,
            execution: ExecutionKind::Ideal,
            track: None,
        }
    }

    #[test]
    fn lapses_are_runs_of_uncertified_intervals_after_the_first_certified_one() {
        let yes = Certification::Loiter { until_step: None };
        let fallback = PlanStatus::Infeasible(Infeasibility::Eavesdropping);
        let m = mission(vec![
            record(PlanStatus::Ingress { eta_s: 30.0 }, Certification::None), // before: no lapse
            record(PlanStatus::Feasible, yes),
            record(fallback, Certification::None), // lapse at 2, 1 interval
            record(PlanStatus::Feasible, yes),
            record(PlanStatus::FeasibleUncertified, Certification::None), // lapse at 4, 2 intervals
            record(fallback, Certification::None),
            record(PlanStatus::Feasible, yes),
            record(fallback, Certification::None), // lapse at 7, not recovered
        ]);
        assert_eq!(
            m.lapses(),
            vec![
                Lapse { interval: 2, intervals: 1, recovered: true },
                Lapse { interval: 4, intervals: 2, recovered: true },
                Lapse { interval: 7, intervals: 1, recovered: false },
            ]
        );
        // A planner that says `feasible` without certifying never lapses.
        let uncertifying = mission(vec![
            record(PlanStatus::Feasible, Certification::None),
            record(fallback, Certification::None),
            record(PlanStatus::Feasible, Certification::None),
        ]);
        assert!(uncertifying.lapses().is_empty());
    }
}
