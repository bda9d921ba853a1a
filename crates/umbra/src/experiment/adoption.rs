//! Robust acceptance under partial adoption: every UAV flies each interval's plan or loiters
//! its fallback circle, as agents that miss plans do (docs/team.md), with the team memory
//! carried exactly as the agents carry it.

use crate::mission::{MissionError, Trajectory};
use crate::model::dynamics::UavState;
use crate::plan::rrt::{Rrt, TeamMemory};
use crate::plan::{IntervalProblem, PlanStatus, Planner};
use crate::rng::{Purpose, Streams};
use crate::scenario::Scenario;
use rand::RngExt;

/// A mission flown with partial adoption ([`fly_adopting`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AdoptionRun {
    /// The states every UAV flew.
    pub trajectory: Trajectory,
    /// Intervals whose plan `rrt` reported `feasible` (robustly certified, under robust
    /// acceptance).
    pub certified_intervals: usize,
    /// (interval, UAV) pairs that loitered instead of flying the plan.
    pub missed: usize,
}

/// Flies `scenario` with `rrt` (robust acceptance as the scenario says), each UAV flying
/// interval k's plan when `adopt(k, i)` is true and loitering its last certified circle
/// otherwise; the memory of the next interval takes each adopter's new turn and keeps each
/// other UAV's old one.
pub fn fly_adopting_with(
    scenario: &Scenario,
    mut adopt: impl FnMut(usize, usize) -> bool,
) -> Result<AdoptionRun, MissionError> {
    let mut rrt = Rrt::new(scenario)?;
    let streams = Streams::new(scenario.mission.seed);
    let start = scenario.start_states();
    let mut trajectory = Trajectory::starting_at(&start);
    fn problem<'a>(s: &'a Scenario, start: &'a [UavState], k: usize) -> Result<IntervalProblem<'a>, MissionError> {
        IntervalProblem::new(s, start, k).map_err(|error| MissionError::Problem { interval: k, error })
    }
    let planning = |k: usize| move |error| MissionError::Plan { planner: "rrt".into(), interval: k, error };
    let mut memory = rrt.initial_memory(&problem(scenario, &start, 0)?).map_err(planning(0))?;
    let (mut certified_intervals, mut missed) = (0, 0);
    for k in 0..scenario.mission.intervals {
        let start = trajectory.last_states();
        rrt.set_team_memory(memory.clone()).map_err(planning(k))?;
        let plan = rrt.plan(&problem(scenario, &start, k)?, &streams).map_err(planning(k))?;
        certified_intervals += usize::from(plan.status == PlanStatus::Feasible);
        let next = rrt.team_memory().unwrap_or_else(|| memory.clone());
        let mut turns = memory.turns.clone();
        for (i, states) in trajectory.states.iter_mut().enumerate() {
            if adopt(k, i) {
                states.extend(plan.states[i].iter().copied());
                turns[i] = next.turns[i];
            } else {
                missed += 1;
                let (path, _) = crate::team::fallback_path(scenario, i, &start[i], memory.turns[i])
                    .map_err(|error| MissionError::Fallback { interval: k, error })?;
                states.extend(path);
            }
        }
        memory = TeamMemory { turns, certified: memory.certified && next.certified };
    }
    Ok(AdoptionRun { trajectory, certified_intervals, missed })
}

/// [`fly_adopting_with`] where each UAV adopts each plan with probability `p`, drawn from the
/// scenario seed's [`Purpose::Adoption`] stream of (interval, UAV).
pub fn fly_adopting(scenario: &Scenario, p: f64) -> Result<AdoptionRun, MissionError> {
    let streams = Streams::new(scenario.mission.seed);
    let p = if p.is_finite() { p.clamp(0.0, 1.0) } else { 1.0 };
    fly_adopting_with(scenario, |k, i| streams.rng(Purpose::Adoption, k, i).random_bool(p))
}
