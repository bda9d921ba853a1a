//! Planners: one interval of L slots at a time, for the whole team.
//!
//! A [`Planner`] turns an [`IntervalProblem`] (the scenario, the team's start states and
//! the interval's index) into an [`IntervalPlan`]: L controls and states per UAV, a
//! [`PlanStatus`] that says whether the planner believes (10)–(12) hold and why not, and
//! the planner's own [`PlanClaim`]. Claims are for diagnosis only: every reported metric
//! comes from the evaluator (`evaluate()`, a higher layer), which looks at what was flown.
//!
//! [`formation`] finds the target formation, one certified loiter circle per UAV, that
//! `rrt` and the ingress transit fly to.
//!
//! "No valid plan" is an answer, not an error: the planner still returns the plan it would
//! fly (eavesdropping and safety ranked above disguise) with an infeasible status.

pub(crate) mod candidates;
pub(crate) mod certificate;
pub mod complete;
mod error;
pub mod formation;
pub(crate) mod given;
pub(crate) mod index;
pub(crate) mod ingress;
pub mod ops;
pub mod random;
pub mod random_walk;
pub mod rrt;
pub mod rrt_paper;
pub mod tree;

pub use complete::{Complete, CompleteCertified};
pub use error::{PlanError, ProblemError};
pub use given::{IllegalControls, plan_from_controls};
pub use index::NearestIndex;
pub use random::RandomFlight;
pub use random_walk::RandomWalk;
pub use rrt::Rrt;
pub use rrt_paper::RrtPaper;

use crate::model::dynamics::{Control, UavState};
use crate::model::fingerprint::Fingerprint;
use crate::rng::Streams;
use crate::scenario::{PlannerKind, Scenario, ScenarioError};
use std::fmt;

/// One interval to plan: slots `first_step ..= first_step + L − 1` of the mission.
///
/// Made only by [`IntervalProblem::new`], which checks that there is one finite start state per
/// UAV and that the interval is one of the mission's, and records the scenario's
/// [`Fingerprint`] so that planners can refuse a problem of another scenario.
#[derive(Clone, Copy, Debug)]
pub struct IntervalProblem<'a> {
    scenario: &'a Scenario,
    start: &'a [UavState],
    interval: usize,
    first_step: usize,
    fingerprint: Fingerprint,
}

impl<'a> IntervalProblem<'a> {
    /// The problem of interval `k` of `scenario`, starting from `start`: an error unless `start`
    /// has one finite state per UAV (within [`crate::scenario::limits::MAX_EXTENT_M`]) and
    /// `interval` is below K.
    pub fn new(scenario: &'a Scenario, start: &'a [UavState], interval: usize) -> Result<Self, ProblemError> {
        let m = &scenario.mission;
        if start.len() != scenario.uavs.len() {
            return Err(ProblemError::StartCount {
                scenario: scenario.name.clone(),
                given: start.len(),
                uavs: scenario.uavs.len(),
            });
        }
        let first_step = match interval.checked_mul(m.slots).and_then(|s| s.checked_add(1)) {
            Some(step) if interval < m.intervals => step,
            _ => return Err(ProblemError::Interval { interval, intervals: m.intervals }),
        };
        use crate::scenario::limits::{MAX_EXTENT_M, MAX_HEADING_RAD};
        for (uav, s) in start.iter().enumerate() {
            let name = || scenario.uavs[uav].name.clone();
            if !(s.position_m.iter().all(|x| x.is_finite()) && s.heading_rad.is_finite()) {
                return Err(ProblemError::NonFiniteStart { uav, name: name() });
            }
            if s.position_m.iter().any(|x| x.abs() > MAX_EXTENT_M) || s.heading_rad.abs() > MAX_HEADING_RAD {
                return Err(ProblemError::StartOutOfRange { uav, name: name() });
            }
        }
        Ok(Self { scenario, start, interval, first_step, fingerprint: scenario.fingerprint() })
    }

    /// The scenario being flown.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// Each UAV's state at the start of the interval (slot 0), in team order.
    pub fn start(&self) -> &'a [UavState] {
        self.start
    }

    /// k, the interval's 0-based index (names its random streams).
    pub fn interval(&self) -> usize {
        self.interval
    }

    /// The mission step of the interval's first slot, k·L + 1.
    pub fn first_step(&self) -> usize {
        self.first_step
    }

    /// The fingerprint of the problem's scenario ([`Scenario::fingerprint`]).
    pub fn fingerprint(&self) -> Fingerprint {
        self.fingerprint
    }

    /// `Ok` when the problem is of the scenario whose fingerprint is `expected` (the one
    /// `planner` was built for), else [`PlanError::ScenarioMismatch`]. Every built-in planner
    /// calls it first; out-of-tree planners can too.
    pub fn expect_scenario(&self, planner: &str, expected: Fingerprint) -> Result<(), PlanError> {
        if self.fingerprint == expected {
            Ok(())
        } else {
            Err(PlanError::ScenarioMismatch {
                planner: planner.to_string(),
                scenario: self.scenario.name.clone(),
                expected,
                found: self.fingerprint,
            })
        }
    }

    /// `Ok` when candidates made `of` (fingerprint, first step) are this problem's, else
    /// [`PlanError::CandidatesMismatch`]: the check of the planners that grow candidates and
    /// choose among them in two calls.
    pub fn expect_candidates(&self, planner: &str, of: (Fingerprint, usize)) -> Result<(), PlanError> {
        if of == (self.fingerprint, self.first_step) {
            Ok(())
        } else {
            Err(PlanError::CandidatesMismatch {
                planner: planner.to_string(),
                candidates: of.0,
                candidates_step: of.1,
                problem: self.fingerprint,
                problem_step: self.first_step,
            })
        }
    }

    /// The largest threshold a planner must meet at any step after this interval (the one a
    /// plan's end state must be ready for): C + `[planner] margin_db`, dB.
    pub fn max_future_threshold_db(&self) -> f64 {
        let next = self.first_step + self.scenario.mission.slots;
        self.scenario.eavesdropping.max_threshold_db_from(next) + self.scenario.planner.margin_db
    }

    /// The threshold a planner must meet at each slot l = 1..=L of the interval (index l − 1):
    /// C from the schedule plus `[planner] margin_db`, dB.
    pub fn thresholds_db(&self) -> Vec<f64> {
        let margin = self.scenario.planner.margin_db;
        (0..self.scenario.mission.slots)
            .map(|l| self.scenario.eavesdropping.threshold_db_at(self.first_step + l) + margin)
            .collect()
    }
}

/// Why a planner found no plan meeting (10)–(12).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Infeasibility {
    /// The tree of this UAV reached no vertex L slots deep.
    NoPath {
        /// UAV index.
        uav: usize,
    },
    /// No candidate path of this UAV met (12).
    MeanDistance {
        /// UAV index.
        uav: usize,
    },
    /// No combination tried met (10).
    Eavesdropping,
    /// Some combination tried met (10), none met (11).
    Safety,
    /// Every combination tried broke (10) or (11); some broke only one of them.
    EavesdroppingOrSafety,
    /// No route around the stationary obstacles leads this UAV to its target circle, at any
    /// altitude of the band (a transit).
    Unreachable {
        /// UAV index.
        uav: usize,
    },
    /// Every move of (13) this UAV had in some slot entered an obstacle (a transit).
    Obstacle {
        /// UAV index.
        uav: usize,
    },
}

impl Infeasibility {
    /// A short machine-readable cause for intervals.csv, naming UAVs by name.
    pub fn code(&self, scenario: &Scenario) -> String {
        let name = |i: usize| scenario.uavs.get(i).map_or("?", |u| u.name.as_str()).to_string();
        match *self {
            Infeasibility::NoPath { uav } => format!("no-path:{}", name(uav)),
            Infeasibility::MeanDistance { uav } => format!("mean-distance:{}", name(uav)),
            Infeasibility::Eavesdropping => "eavesdropping".into(),
            Infeasibility::Safety => "safety".into(),
            Infeasibility::EavesdroppingOrSafety => "eavesdropping-or-safety".into(),
            Infeasibility::Unreachable { uav } => format!("unreachable:{}", name(uav)),
            Infeasibility::Obstacle { uav } => format!("obstacle:{}", name(uav)),
        }
    }

    /// The cause that [`Infeasibility::code`] wrote as `code`, or `None` when `code` is not
    /// one (or names no UAV of `scenario`).
    pub fn from_code(code: &str, scenario: &Scenario) -> Option<Self> {
        let (head, name) = code.split_once(':').unwrap_or((code, ""));
        let uav = || scenario.uav_index(name);
        Some(match head {
            "no-path" => Infeasibility::NoPath { uav: uav()? },
            "mean-distance" => Infeasibility::MeanDistance { uav: uav()? },
            "unreachable" => Infeasibility::Unreachable { uav: uav()? },
            "obstacle" => Infeasibility::Obstacle { uav: uav()? },
            "eavesdropping" if name.is_empty() => Infeasibility::Eavesdropping,
            "safety" if name.is_empty() => Infeasibility::Safety,
            "eavesdropping-or-safety" if name.is_empty() => Infeasibility::EavesdroppingOrSafety,
            _ => return None,
        })
    }
}

/// What a planner says of its plan.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum PlanStatus {
    /// The plan meets (10)–(12) as far as the planner checked.
    Feasible,
    /// The plan meets (10)–(12), but its end state is not certified to keep the next
    /// interval feasible (planner `rrt` only).
    FeasibleUncertified,
    /// The plan meets (10)–(12) and is proven to maximise (9) over every control sequence.
    Optimal,
    /// A search stopped at its budget with a feasible plan whose optimality is not proven.
    BestFound,
    /// The planner does not check constraints (random flight); the evaluator decides.
    Unchecked,
    /// No plan meeting (10)–(12) was found; the plan returned is the planner's fallback.
    Infeasible(Infeasibility),
    /// No certified plan was within reach: the plan is a transit towards the target formation
    /// (planner `rrt`, docs/planners.md); `eta_s` is the latest estimated time to arrival after it.
    Ingress {
        /// Seconds to arrival after this interval, for the latest UAV.
        eta_s: f64,
    },
}

impl PlanStatus {
    /// The status word written to intervals.csv.
    pub fn word(&self) -> &'static str {
        match self {
            PlanStatus::Feasible => "feasible",
            PlanStatus::FeasibleUncertified => "feasible-uncertified",
            PlanStatus::Optimal => "optimal",
            PlanStatus::BestFound => "best-found",
            PlanStatus::Unchecked => "unchecked",
            PlanStatus::Infeasible(_) => "infeasible",
            PlanStatus::Ingress { .. } => "ingress",
        }
    }

    /// Whether the planner reports no plan meeting the constraints.
    pub fn is_infeasible(&self) -> bool {
        matches!(self, PlanStatus::Infeasible(_))
    }
}

impl fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.word())
    }
}

/// Whether a plan's end states are certified: whether, and until when, the team is proven able
/// to go on meeting (10)–(12) after the interval without planning again.
///
/// Statuses say what a planner believes of the interval it planned; the certification says what
/// it proved of the intervals after it. Planners that never certify (`rrt-paper`, `random`,
/// `complete`) always report [`Certification::None`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Certification {
    /// Nothing is proven beyond the interval.
    #[default]
    None,
    /// The end states lie on certified loiter circles ([`crate::model::loiter`]): every UAV loitering its
    /// circle keeps (10)–(12), (11) between the circles and clear of every obstacle, up to and
    /// including mission step `until_step` (`None`: for ever, when nothing in the world moves).
    /// `rrt` and `complete-certified` certify this way.
    Loiter {
        /// The last mission step the certificate covers; `None`: every step.
        until_step: Option<usize>,
    },
}

impl Certification {
    /// Whether the end states are certified at all.
    pub fn is_certified(&self) -> bool {
        !matches!(self, Certification::None)
    }
}

/// The planner's own figures for its plan; the evaluator recomputes them from the flight.
/// Margins are relative to what the planner planned for (C + `margin_db`, d_safe + `margin_m`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PlanClaim {
    /// (9) of the plan.
    pub objective: f64,
    /// Smallest 10·log10 F_j − C over slots and nodes, dB.
    pub min_snr_margin_db: f64,
    /// Smallest δ_ih over slots, m; `None` for a lone UAV.
    pub min_separation_m: Option<f64>,
    /// Smallest mean d_ij − D_i over UAVs and nodes, m.
    pub min_mean_distance_margin_m: f64,
}

/// What an exhaustive search reports about an interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchReport {
    /// A proven upper bound on (9) over all feasible plans.
    pub bound: f64,
    /// bound − objective of the plan returned (0 when proven optimal).
    pub gap: f64,
    /// Search nodes expanded.
    pub nodes: u64,
}

/// A plan for one interval: for each UAV, L controls and the L states they lead to.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalPlan {
    /// `controls[i][l]` is UAV i's control in slot l + 1.
    pub controls: Vec<Vec<Control>>,
    /// `states[i][l]` is UAV i's state at slot l + 1 under (13).
    pub states: Vec<Vec<UavState>>,
    /// Whether the planner believes the plan meets (10)–(12), and why not.
    pub status: PlanStatus,
    /// The planner's own figures.
    pub claim: PlanClaim,
    /// Bound, gap and node count, for exhaustive search.
    pub search: Option<SearchReport>,
    /// The transit's targets, when the plan is one ([`PlanStatus::Ingress`]).
    pub ingress: Option<IngressReport>,
    /// Whether the plan's end states are certified, and until when.
    pub certification: Certification,
}

impl IntervalPlan {
    /// A plan of `controls` and the `states` they lead to, with `status`, no claims, no
    /// search report and no certificate: what an out-of-tree planner needs to build.
    pub fn new(controls: Vec<Vec<Control>>, states: Vec<Vec<UavState>>, status: PlanStatus) -> Self {
        Self {
            controls,
            states,
            status,
            claim: PlanClaim::default(),
            search: None,
            ingress: None,
            certification: Certification::None,
        }
    }
}

/// What a transit flies to.
#[derive(Clone, Debug, PartialEq)]
pub struct IngressReport {
    /// UAV i's target circle, in team order.
    pub targets: Vec<crate::model::loiter::Loiter>,
    /// The least time the latest UAV needs from the interval's start to reach its circle, s
    /// (the latest over the team of [`formation::uav_arrival_lower_bound_around_s`]).
    pub lower_bound_s: f64,
    /// The latest estimated time to arrival after this interval, s.
    pub eta_s: f64,
}

/// A planner for one interval at a time; missions call it once per interval.
///
/// Implement it to fly your own method through Umbra's missions, evaluator and experiments
/// (`experiment::PlannerFactory`): return L controls and states per UAV, with the
/// status you believe. The mission checks the plan's shape; the evaluator judges the rest.
pub trait Planner: Send {
    /// The planner's name as used on the command line and in output files.
    fn name(&self) -> &str;

    /// Plans interval `problem.interval()`, drawing randomness only from `streams`.
    ///
    /// "No valid plan" is a plan with an infeasible status, not an error; an error says the
    /// problem cannot be planned at all, e.g. [`PlanError::ScenarioMismatch`] for a problem of
    /// another scenario than the one the planner was built for.
    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError>;

    /// Forgets everything learned in earlier intervals, as OMPL's `clear()`: the next plan is
    /// the one a freshly built planner would make. Missions call it before their first
    /// interval.
    fn reset(&mut self) {}

    /// Where to report work within each plan from now on. Planners whose plans take bounded,
    /// short time ignore it; `complete` and `complete-certified` report their expanded nodes
    /// against `budget_nodes`.
    fn observe(&mut self, progress: PlanProgress) {
        let _ = progress;
    }
}

/// Where a planner reports its work within one plan: (work done, the most it may do), in the
/// planner's own unit (expanded nodes for a search bounded by `budget_nodes`), now and then
/// from the planning thread. It never changes what the planner computes. The default reports
/// nowhere.
#[derive(Clone, Default)]
pub struct PlanProgress(Option<std::sync::Arc<dyn Fn(u64, u64) + Send + Sync>>);

impl PlanProgress {
    /// Reports to `report`.
    pub fn to(report: impl Fn(u64, u64) + Send + Sync + 'static) -> Self {
        Self(Some(std::sync::Arc::new(report)))
    }

    /// Reports `done` of at most `most`.
    #[inline]
    pub fn report(&self, done: u64, most: u64) {
        if let Some(f) = &self.0 {
            f(done, most);
        }
    }
}

impl fmt::Debug for PlanProgress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() { "PlanProgress(reporting)" } else { "PlanProgress(none)" })
    }
}

macro_rules! define_build {
    ($($variant:ident, $name:literal, $ty:path, $summary:literal;)*) => {
        /// The planner of `kind`, set up for `scenario` (each constructor validates it).
        fn build_kind(kind: PlannerKind, scenario: &Scenario) -> Result<Box<dyn Planner>, ScenarioError> {
            Ok(match kind {
                $(PlannerKind::$variant => Box::new(<$ty>::new(scenario)?),)*
            })
        }
    };
}

with_planners!(define_build);

/// The planner `scenario.planner.kind` names, set up with the scenario's `[planner]` settings,
/// after validating the scenario (as OMPL's `Planner::setup` does).
pub fn build(scenario: &Scenario) -> Result<Box<dyn Planner>, ScenarioError> {
    build_as(scenario.planner.kind, scenario)
}

/// The planner of `kind` (whatever `scenario.planner.kind` says), set up with the scenario's
/// other `[planner]` settings, after validating the scenario.
pub fn build_as(kind: PlannerKind, scenario: &Scenario) -> Result<Box<dyn Planner>, ScenarioError> {
    build_kind(kind, scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cause_reads_back_from_its_code() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let causes = [
            Infeasibility::NoPath { uav: 1 },
            Infeasibility::MeanDistance { uav: 2 },
            Infeasibility::Eavesdropping,
            Infeasibility::Safety,
            Infeasibility::EavesdroppingOrSafety,
            Infeasibility::Unreachable { uav: 0 },
            Infeasibility::Obstacle { uav: 2 },
        ];
        for c in causes {
            assert_eq!(Infeasibility::from_code(&c.code(&s), &s), Some(c), "{}", c.code(&s));
        }
        assert_eq!(Infeasibility::from_code("obstacle:nobody", &s), None);
        assert_eq!(Infeasibility::from_code("safety:uav1", &s), None);
        assert_eq!(Infeasibility::from_code("", &s), None);
    }
}
