//! Why an interval problem could not be made ([`ProblemError`]) and why a planner refused one
//! ([`PlanError`]).

use super::IllegalControls;
use crate::model::fingerprint::Fingerprint;

/// Why [`super::IntervalProblem::new`] refused its inputs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// Not one start state per UAV of the scenario.
    #[error("{given} start states for the {uavs} UAVs of `{scenario}`")]
    StartCount {
        /// The scenario's name.
        scenario: String,
        /// Start states given.
        given: usize,
        /// UAVs in the scenario.
        uavs: usize,
    },
    /// A start state with a coordinate or heading that is NaN or infinite.
    #[error("`{name}` (uav[{uav}]) has a non-finite start state")]
    NonFiniteStart {
        /// The UAV's index.
        uav: usize,
        /// Its name.
        name: String,
    },
    /// A start state beyond the extent within which distances and SNRs stay finite
    /// ([`crate::scenario::limits::MAX_EXTENT_M`], and
    /// [`crate::scenario::limits::MAX_HEADING_RAD`] for the heading).
    #[error(
        "`{name}` (uav[{uav}]) starts beyond ±{extent_m:e} m (or turned beyond ±{heading_rad:e} rad), \
         the range within which Umbra's distances and SNRs stay finite",
        extent_m = crate::scenario::limits::MAX_EXTENT_M,
        heading_rad = crate::scenario::limits::MAX_HEADING_RAD
    )]
    StartOutOfRange {
        /// The UAV's index.
        uav: usize,
        /// Its name.
        name: String,
    },
    /// An interval index past the mission's last.
    #[error("interval {interval} is not one of the mission's {intervals} (0..{intervals})")]
    Interval {
        /// The interval asked for.
        interval: usize,
        /// K, the mission's intervals.
        intervals: usize,
    },
}

/// Why a planner could not plan an interval.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The problem is of another scenario than the one the planner (or the model, or the
    /// candidates) was built for: its UAVs, limits or nodes would be the wrong ones.
    #[error(
        "planner `{planner}` was built for another scenario (fingerprint {expected}), not this problem's `{scenario}` (fingerprint {found})"
    )]
    ScenarioMismatch {
        /// The planner's name.
        planner: String,
        /// The problem's scenario's name.
        scenario: String,
        /// The fingerprint of the scenario the planner was built for.
        expected: Fingerprint,
        /// The fingerprint of the problem's scenario.
        found: Fingerprint,
    },
    /// Candidates computed for another interval (or another scenario) than the problem's.
    #[error(
        "planner `{planner}`: the candidates are those of step {candidates_step} of scenario {candidates}, not of this problem's step {problem_step} of scenario {problem}"
    )]
    CandidatesMismatch {
        /// The planner's name.
        planner: String,
        /// The fingerprint of the candidates' scenario.
        candidates: Fingerprint,
        /// The first step of the candidates' interval.
        candidates_step: usize,
        /// The fingerprint of the problem's scenario.
        problem: Fingerprint,
        /// The first step of the problem's interval.
        problem_step: usize,
    },
    /// A team memory with not one turn per UAV.
    #[error("planner `{planner}`: a team memory of {turns} turns for {uavs} UAVs")]
    MemoryLength {
        /// The planner's name.
        planner: String,
        /// Turns given.
        turns: usize,
        /// UAVs in the scenario.
        uavs: usize,
    },
    /// The problem could not be made.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// Controls that (13) cannot fly ([`super::plan_from_controls`]).
    #[error(transparent)]
    IllegalControls(#[from] IllegalControls),
    /// A planner outside the library failed (a Python planner raised an exception, …).
    #[error("planner `{planner}`: {detail}")]
    External {
        /// The planner's name.
        planner: String,
        /// What went wrong, in the planner's words.
        detail: String,
    },
}
