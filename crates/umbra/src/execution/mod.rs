//! Executing plans: how a mission turns each interval's plan into flown states.
//!
//! The planners plan with the discrete model (13). The paper then flies every plan in a
//! simulator (CoppeliaSim, Fig. 4): embedded controllers track the planned positions and the
//! actual positions return to the planner for the next interval. An [`Execution`] is that
//! step of the loop:
//!
//! - [`Ideal`] flies (13) exactly: the flown states are the planned ones (the default).
//! - [`Flight`] integrates the continuous model (1) at a fine step, with a tracking
//!   controller ([`controller`]), wind, gusts and measurement noise ([`disturbance`]), and
//!   records the fine-step track ([`FineTrack`]). The next interval is planned from the
//!   actual state at the end of the interval, or from the plan's end state when the scenario
//!   says `execution.replan_from = "plan"`; the true state carries over either way.
//!
//! - `mavlink` (the `umbra-team` crate) flies external vehicles behind MAVLink; the library
//!   does no I/O, so [`build`] cannot make it.
//!
//! `mission::fly_with`, one layer up, runs a mission with any execution; [`build`] makes the one a
//! scenario's `[execution]` table asks for. docs/flight.md describes the model, the
//! controller and its gains, and the disturbances.

pub mod controller;
pub mod disturbance;
mod flight;

pub use crate::scenario::ExecutionKind;
pub use flight::Flight;

use crate::model::Point;
use crate::model::dynamics::UavState;
use crate::model::fingerprint::Fingerprint;
use crate::plan::{IntervalPlan, IntervalProblem};
use crate::rng::Streams;
use crate::scenario::Scenario;

/// One UAV at one fine instant of a flown track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FineSample {
    /// True position [x, y, z], m.
    pub position_m: Point,
    /// True heading θ, rad, in (−π, π].
    pub heading_rad: f64,
    /// Airspeed v of (1) held over the fine step that ends at this instant, m/s (at t = 0:
    /// V_i, the speed (13) flies).
    pub speed_mps: f64,
    /// The planned position r(t) at this instant ([`controller::Reference`]), m.
    pub reference_m: Point,
}

/// A fine-step track: every UAV at every fine instant 0, h, 2h, …, K·L·τ.
#[derive(Clone, Debug, PartialEq)]
pub struct FineTrack {
    /// h, the fine step, s: τ / `per_slot`.
    pub step_s: f64,
    /// Fine steps per slot, ⌈τ/fine_step_s⌉.
    pub per_slot: usize,
    /// `samples[i][k]`: UAV i at instant k·h; instant k·`per_slot` is slot instant (step) k.
    pub samples: Vec<Vec<FineSample>>,
}

impl FineTrack {
    /// The number of fine instants recorded per UAV (including t = 0).
    pub fn instants(&self) -> usize {
        self.samples.first().map_or(0, Vec::len)
    }

    /// The time of instant k, s.
    pub fn time_s(&self, k: usize) -> f64 {
        k as f64 * self.step_s
    }
}

/// Why an execution could not fly a plan.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ExecutionError {
    /// The problem is of another scenario than the one the execution was built for: its UAVs'
    /// limits would be the wrong ones.
    #[error(
        "execution `{execution}` was built for another scenario (fingerprint {expected}), not this problem's `{scenario}` (fingerprint {found})"
    )]
    ScenarioMismatch {
        /// The execution's kind.
        execution: ExecutionKind,
        /// The problem's scenario's name.
        scenario: String,
        /// The fingerprint of the scenario the execution was built for.
        expected: Fingerprint,
        /// The fingerprint of the problem's scenario.
        found: Fingerprint,
    },
    /// A plan without one row of planned states per UAV.
    #[error("plan states for {rows} UAVs, the problem has {uavs}")]
    PlanUavs {
        /// Rows of states in the plan.
        rows: usize,
        /// UAVs in the problem.
        uavs: usize,
    },
    /// A plan whose row of states for a UAV is not L long.
    #[error("plan states: `{name}` has {slots} slots, an interval has L = {expected}")]
    PlanSlots {
        /// The UAV's index.
        uav: usize,
        /// Its name.
        name: String,
        /// States in its row.
        slots: usize,
        /// L.
        expected: usize,
    },
    /// An external vehicle failed (for example, it stopped answering), in its driver's words.
    #[error("{0}")]
    Vehicle(String),
}

impl ExecutionError {
    /// `Ok` when `plan` has one row of L planned states per UAV of `problem`'s scenario.
    pub fn check_plan(problem: &IntervalProblem<'_>, plan: &IntervalPlan) -> Result<(), ExecutionError> {
        let s = problem.scenario();
        let (n, l) = (s.uavs.len(), s.mission.slots);
        if plan.states.len() != n {
            return Err(ExecutionError::PlanUavs { rows: plan.states.len(), uavs: n });
        }
        match plan.states.iter().position(|r| r.len() != l) {
            Some(uav) => Err(ExecutionError::PlanSlots {
                uav,
                name: s.uavs[uav].name.clone(),
                slots: plan.states[uav].len(),
                expected: l,
            }),
            None => Ok(()),
        }
    }
}

/// How a mission flies each interval's plan.
pub trait Execution: Send {
    /// The kind, as named on the command line.
    fn kind(&self) -> ExecutionKind;

    /// Flies `plan`, whose reference starts at `problem.start`; returns each UAV's actual
    /// states at slots 1..=L (`states[i][l − 1]`). The vehicles start where the previous
    /// interval's flight left them: that is `problem.start` unless the mission plans from the
    /// plans' end states (`execution.replan_from`). An error ends the mission.
    fn fly(
        &mut self,
        problem: &IntervalProblem<'_>,
        plan: &IntervalPlan,
        streams: &Streams,
    ) -> Result<Vec<Vec<UavState>>, ExecutionError>;

    /// The fine-step track flown so far (taken, leaving none), if this execution records one.
    fn take_track(&mut self) -> Option<FineTrack>;
}

/// Flies (13) exactly: the flown states are the planned states (an error for a plan without
/// one row of L states per UAV).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ideal;

impl Execution for Ideal {
    fn kind(&self) -> ExecutionKind {
        ExecutionKind::Ideal
    }

    fn fly(
        &mut self,
        problem: &IntervalProblem<'_>,
        plan: &IntervalPlan,
        _: &Streams,
    ) -> Result<Vec<Vec<UavState>>, ExecutionError> {
        ExecutionError::check_plan(problem, plan)?;
        Ok(plan.states.clone())
    }

    fn take_track(&mut self) -> Option<FineTrack> {
        None
    }
}

/// The execution a (valid) scenario's `[execution]` table asks for; an error naming
/// `execution.kind` for `mavlink`, whose vehicles live outside the library.
pub fn build(scenario: &Scenario) -> Result<Box<dyn Execution>, crate::ScenarioError> {
    match scenario.execution.kind {
        ExecutionKind::Ideal => Ok(Box::new(Ideal)),
        ExecutionKind::Flight => Ok(Box::new(Flight::new(scenario))),
        ExecutionKind::Mavlink => Err(crate::ScenarioError::new(
            "execution.kind",
            "`mavlink` flies external vehicles: run it with `umbra run --execution mavlink --mavlink URL` (the umbra-team crate), not in-process",
        )),
    }
}
