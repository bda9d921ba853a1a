//! Which planner flies a mission, and the settings each planner reads (`[planner]`).

use super::params::{self, Param};
use super::{NodeTracks, ScenarioError};
use std::fmt;

macro_rules! define_planner_kind {
    ($($variant:ident, $name:literal, $ty:path, $summary:literal;)*) => {
        /// The planners Umbra ships (the list is in `planners.rs`; `plan::build` makes
        /// one).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum PlannerKind {
            $(
                #[doc = concat!("`", $name, "`: ", $summary, " (`", stringify!($ty), "`).")]
                $variant,
            )*
        }

        impl PlannerKind {
            /// Every kind, in the order they are documented.
            pub const ALL: &'static [PlannerKind] = &[$(PlannerKind::$variant),*];

            /// Every kind's name, in the same order.
            pub const NAMES: &'static [&'static str] = &[$($name),*];

            /// The name used in files and on the command line.
            pub fn name(self) -> &'static str {
                match self {
                    $(PlannerKind::$variant => $name,)*
                }
            }

            /// A one-line description, for help texts.
            pub fn summary(self) -> &'static str {
                match self {
                    $(PlannerKind::$variant => $summary,)*
                }
            }
        }
    };
}

with_planners!(define_planner_kind);

impl PlannerKind {
    /// Parses a name as written in files and on the command line.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name)
    }

    /// The valid names, comma-separated, for error messages.
    pub fn names() -> String {
        Self::ALL.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The `[planner]` table: which planner flies the mission, the settings each planner reads,
/// and the margins and knowledge that all of them share.
///
/// The file keeps one flat `[planner]` table (its keys are declared in [`params`]); here the
/// keys are grouped by what reads them, so that a planner's constructor takes only its own
/// group. Each group's `KEYS` lists its declarations, and its `Default` is theirs.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerParams {
    /// Which planner flies the mission.
    pub kind: PlannerKind,
    /// Algorithm 1's trees and combinations: R, β, γ (`rrt-paper`; `rrt`'s paths and its
    /// escalation; `complete`'s warm start).
    pub tree: TreeSettings,
    /// `rrt`'s own settings.
    pub rrt: RrtSettings,
    /// The exhaustive search of `complete` and `complete-certified`.
    pub search: SearchSettings,
    /// Planners require F_j ≥ C + `margin_db` at slots (key `margin_db`, dB, default 0). The
    /// evaluator still judges against C.
    pub margin_db: f64,
    /// Planners require δ_ih ≥ d_safe + `margin_m` (key `margin_m`, m, default 0), and those
    /// that check obstacles (`rrt`, `complete`) keep `margin_m` from them.
    pub margin_m: f64,
    /// `node_tracks`: whether planners know moving nodes' tracks in advance (`known`, the
    /// default) or predict them (`unknown`).
    pub node_tracks: NodeTracks,
    /// `rrt`, `complete-certified`: H, the most intervals over which a terminal certificate
    /// holds moving nodes (key `certify_intervals`, default [`params::CERTIFY_INTERVALS`]). A
    /// plan is certified for the longest horizon h ≤ H it can be, so a team that certified h
    /// intervals ahead can loiter safely for h intervals whatever it finds later
    /// (docs/planners.md). Without moving nodes loiter circles hear the nodes for ever, and H
    /// does not matter.
    pub certify_intervals: usize,
}

impl PlannerParams {
    /// The keys read by every planner (or by every one that checks the constraint they name),
    /// besides `kind`.
    pub const SHARED_KEYS: &'static [&'static Param] =
        &[&params::MARGIN_DB, &params::MARGIN_M, &params::NODE_TRACKS, &params::CERTIFY_INTERVALS];

    /// `Ok` when every key is within its declared range; the error names the key.
    pub fn check(&self) -> Result<(), ScenarioError> {
        self.tree.check()?;
        self.rrt.check()?;
        self.search.check()?;
        params::CERTIFY_INTERVALS.check_count(self.certify_intervals as u64)?;
        params::MARGIN_DB.check_real(self.margin_db)?;
        params::MARGIN_M.check_real(self.margin_m)
    }

    /// `kind` with every other key at its declared default.
    pub fn with_defaults(kind: PlannerKind) -> Self {
        Self {
            kind,
            tree: TreeSettings::default(),
            rrt: RrtSettings::default(),
            search: SearchSettings::default(),
            margin_db: params::MARGIN_DB.default_real(),
            margin_m: params::MARGIN_M.default_real(),
            node_tracks: NodeTracks::Known,
            certify_intervals: params::CERTIFY_INTERVALS.default_count() as usize,
        }
    }
}

/// Algorithm 1's trees and combinations (keys `samples`, `paths`, `combinations`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TreeSettings {
    /// R, random samples per tree of Algorithm 1 (`rrt-paper`, and `complete`'s warm start).
    /// Paper: 5000.
    pub samples: usize,
    /// β, candidate paths kept per UAV. Paper: 20.
    pub paths: usize,
    /// γ, random combinations tested per interval. Paper: 100.
    pub combinations: usize,
}

impl TreeSettings {
    /// The declarations of this group's keys.
    pub const KEYS: &'static [&'static Param] = &[&params::SAMPLES, &params::PATHS, &params::COMBINATIONS];

    /// `Ok` when every key is within its declared range; the error names the key.
    pub fn check(&self) -> Result<(), ScenarioError> {
        params::SAMPLES.check_count(self.samples as u64)?;
        params::PATHS.check_count(self.paths as u64)?;
        params::COMBINATIONS.check_count(self.combinations as u64)
    }
}

impl Default for TreeSettings {
    fn default() -> Self {
        Self {
            samples: params::SAMPLES.default_count() as usize,
            paths: params::PATHS.default_count() as usize,
            combinations: params::COMBINATIONS.default_count() as usize,
        }
    }
}

/// `rrt`'s own settings (keys `rrt_samples`, `search_nodes`, `polish`, `polish_window`,
/// `primitives`, `deviation_m`, `robust`, `local`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RrtSettings {
    /// Samples per tree (key `rrt_samples`, default [`params::RRT_SAMPLES`]): its local
    /// improvement ([`RrtSettings::polish`]) makes small trees enough (docs/planners.md).
    pub samples: usize,
    /// Candidates its exact combination search may try per interval (key `search_nodes`,
    /// default [`params::SEARCH_NODES`]). Deterministic.
    pub search_nodes: u64,
    /// Passes of local improvement over the chosen combination (key `polish`, default
    /// [`params::POLISH`]; 0 turns it off). Deterministic.
    pub polish: u32,
    /// The longest window of slots whose turns the local improvement re-chooses together (key
    /// `polish_window`, default [`params::POLISH_WINDOW`]; 1: single-slot changes and swaps).
    pub polish_window: usize,
    /// Paths per UAV added to its tree's candidates from the family "turn one way for the first
    /// a slots, then fly straight, at one climb choice" (key `primitives`, default
    /// [`params::PRIMITIVES`]; 0: tree paths only). Deterministic.
    pub primitives: usize,
    /// ρ, how far a flown position may be from its planned one (key `deviation_m`, m, default
    /// 0): plans keep (10)–(12) for every position within ρ of the planned ones, and
    /// certificates for every start within ρ of the planned end (docs/planners.md).
    pub deviation_m: f64,
    /// Which combinations it accepts (key `robust`, default false: plain): robust acceptance
    /// takes a combination only if (10)–(12) hold whichever UAVs fly it while the others
    /// loiter their last certified circles, as agents that may miss a plan need
    /// (docs/team.md).
    pub acceptance: Acceptance,
    /// Whether a wide team is planned by parts, each against its neighbours, and the parts joined
    /// exactly (key `local`, default [`params::LOCAL`]; docs/planners.md).
    pub local: bool,
}

impl RrtSettings {
    /// The declarations of this group's keys.
    pub const KEYS: &'static [&'static Param] = &[
        &params::RRT_SAMPLES,
        &params::SEARCH_NODES,
        &params::POLISH,
        &params::POLISH_WINDOW,
        &params::PRIMITIVES,
        &params::DEVIATION_M,
        &params::ROBUST,
        &params::LOCAL,
    ];
    /// Default of `rrt_samples`.
    pub const DEFAULT_SAMPLES: usize = params::RRT_SAMPLES.default_count() as usize;
    /// Default of `search_nodes`.
    pub const DEFAULT_SEARCH_NODES: u64 = params::SEARCH_NODES.default_count();
    /// Default of `polish`.
    pub const DEFAULT_POLISH: u32 = params::POLISH.default_count() as u32;
    /// Default of `polish_window`.
    pub const DEFAULT_POLISH_WINDOW: usize = params::POLISH_WINDOW.default_count() as usize;
    /// Default of `primitives`.
    pub const DEFAULT_PRIMITIVES: usize = params::PRIMITIVES.default_count() as usize;

    /// `Ok` when every key is within its declared range; the error names the key.
    pub fn check(&self) -> Result<(), ScenarioError> {
        params::RRT_SAMPLES.check_count(self.samples as u64)?;
        params::SEARCH_NODES.check_count(self.search_nodes)?;
        params::POLISH.check_count(u64::from(self.polish))?;
        params::POLISH_WINDOW.check_count(self.polish_window as u64)?;
        params::PRIMITIVES.check_count(self.primitives as u64)?;
        params::DEVIATION_M.check_real(self.deviation_m)
    }
}

impl Default for RrtSettings {
    fn default() -> Self {
        Self {
            samples: Self::DEFAULT_SAMPLES,
            search_nodes: Self::DEFAULT_SEARCH_NODES,
            polish: Self::DEFAULT_POLISH,
            polish_window: Self::DEFAULT_POLISH_WINDOW,
            primitives: Self::DEFAULT_PRIMITIVES,
            deviation_m: params::DEVIATION_M.default_real(),
            acceptance: Acceptance::robust_if(params::ROBUST.default_flag()),
            local: params::LOCAL.default_flag(),
        }
    }
}

/// The exhaustive search of `complete` and `complete-certified` (keys `budget_nodes`,
/// `budget_s`, `warm_start`, `relaxation_share`, `dual_rounds`, `dual_step`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchSettings {
    /// Stop an interval's search after this many search nodes (key `budget_nodes`, default
    /// [`params::BUDGET_NODES`]). Deterministic.
    pub budget_nodes: u64,
    /// Stop an interval's search after this many seconds of wall time (key `budget_s`,
    /// default none). Makes results depend on machine speed.
    pub budget_s: Option<f64>,
    /// Whether the search starts from a heuristic planner's plan as the incumbent (key
    /// `warm_start`, default true: [`WarmStart::Heuristic`]).
    pub warm_start: WarmStart,
    /// The share of `budget_nodes` that the per-UAV relaxations and their dual may use (key
    /// `relaxation_share`, default [`params::RELAXATION_SHARE`]; 0: none). Deterministic.
    pub relaxation_share: f64,
    /// The most priced rounds of the dual (key `dual_rounds`, default [`params::DUAL_ROUNDS`]).
    pub dual_rounds: u32,
    /// The dual's first step, a fraction of Polyak's (key `dual_step`, default
    /// [`params::DUAL_STEP`]).
    pub dual_step: f64,
}

impl SearchSettings {
    /// The declarations of this group's keys.
    pub const KEYS: &'static [&'static Param] = &[
        &params::BUDGET_NODES,
        &params::BUDGET_S,
        &params::WARM_START,
        &params::RELAXATION_SHARE,
        &params::DUAL_ROUNDS,
        &params::DUAL_STEP,
    ];
    /// Default of `budget_nodes`.
    pub const DEFAULT_BUDGET_NODES: u64 = params::BUDGET_NODES.default_count();

    /// `Ok` when every key is within its declared range; the error names the key.
    pub fn check(&self) -> Result<(), ScenarioError> {
        params::BUDGET_NODES.check_count(self.budget_nodes)?;
        params::RELAXATION_SHARE.check_real(self.relaxation_share)?;
        params::DUAL_ROUNDS.check_count(u64::from(self.dual_rounds))?;
        params::DUAL_STEP.check_real(self.dual_step)?;
        match self.budget_s {
            Some(b) => params::BUDGET_S.check_real(b),
            None => Ok(()),
        }
    }
}

impl Default for SearchSettings {
    fn default() -> Self {
        Self {
            budget_nodes: Self::DEFAULT_BUDGET_NODES,
            budget_s: None,
            warm_start: WarmStart::heuristic_if(params::WARM_START.default_flag()),
            relaxation_share: params::RELAXATION_SHARE.default_real(),
            dual_rounds: params::DUAL_ROUNDS.default_count() as u32,
            dual_step: params::DUAL_STEP.default_real(),
        }
    }
}

/// Which combinations `rrt` accepts (`planner.robust`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Acceptance {
    /// (10)–(12) hold when every UAV flies the plan (the paper's rule; `robust = false`).
    #[default]
    Plain,
    /// (10)–(12) hold whichever UAVs fly it, the others loitering (`robust = true`).
    Robust,
}

impl Acceptance {
    /// The word used in outputs: `plain` or `robust`.
    pub fn name(self) -> &'static str {
        match self {
            Acceptance::Plain => "plain",
            Acceptance::Robust => "robust",
        }
    }

    /// `Robust` when `robust`, else `Plain`.
    pub fn robust_if(robust: bool) -> Self {
        if robust { Acceptance::Robust } else { Acceptance::Plain }
    }

    /// Whether this is robust acceptance.
    pub fn is_robust(self) -> bool {
        self == Acceptance::Robust
    }
}

/// Where the exhaustive search of `complete` and `complete-certified` starts
/// (`planner.warm_start`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum WarmStart {
    /// The search starts from the heuristic planner's plan when it meets the constraints:
    /// rrt-paper's for `complete`, rrt's for `complete-certified` (`warm_start = true`).
    #[default]
    Heuristic,
    /// The search starts with no incumbent but its own (`warm_start = false`).
    Cold,
}

impl WarmStart {
    /// `Heuristic` when `warm`, else `Cold`.
    pub fn heuristic_if(warm: bool) -> Self {
        if warm { WarmStart::Heuristic } else { WarmStart::Cold }
    }

    /// Whether the search starts from the heuristic planner's plan.
    pub fn is_heuristic(self) -> bool {
        self == WarmStart::Heuristic
    }
}
