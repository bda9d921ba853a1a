//! The declarations of the `[planner]` keys: which planner flies, the trees of Algorithm 1,
//! the exhaustive search, `rrt`'s own settings and the margins every planner shares.

use super::{Default, Param, Range, above, at_least, count};
use crate::scenario::{PlannerKind, limits};

/// `planner.kind`.
pub const KIND: Param = Param {
    key: "planner.kind",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Word(PlannerKind::NAMES),
    default: Default::Required,
    applies_to: "all",
    doc: "Which planner flies the mission (docs/planners.md).",
};
/// `planner.samples`.
pub const SAMPLES: Param = Param {
    key: "planner.samples",
    symbol: "R",
    label: "R, samples per tree",
    unit: "",
    range: count(1, limits::MAX_SAMPLES),
    default: Default::Required,
    applies_to: "rrt-paper, complete, rrt",
    doc: "Random samples per tree of Algorithm 1 (paper: 5000); complete's warm start; rrt grows on to it only when its own trees find no certified plan.",
};
/// `planner.paths`.
pub const PATHS: Param = Param {
    key: "planner.paths",
    symbol: "β",
    label: "β, candidate paths per UAV",
    unit: "",
    range: count(1, 1_000_000),
    default: Default::Required,
    applies_to: "rrt-paper, rrt",
    doc: "Candidate paths kept per UAV (paper: 20).",
};
/// `planner.combinations`.
pub const COMBINATIONS: Param = Param {
    key: "planner.combinations",
    symbol: "γ",
    label: "γ, combinations",
    unit: "",
    range: count(1, 1_000_000_000),
    default: Default::Required,
    applies_to: "rrt-paper",
    doc: "Random combinations tested per interval (paper: 100).",
};
/// `planner.budget_nodes`.
pub const BUDGET_NODES: Param = Param {
    key: "planner.budget_nodes",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Count { min: 1, max: u64::MAX },
    default: Default::Count(2_000_000),
    applies_to: "complete, complete-certified",
    doc: "Search nodes per interval of the exhaustive search; deterministic.",
};
/// `planner.budget_s`.
pub const BUDGET_S: Param = Param {
    key: "planner.budget_s",
    symbol: "",
    label: "",
    unit: "s",
    range: above(0.0, 1e9),
    default: Default::Absent,
    applies_to: "complete, complete-certified",
    doc: "Wall-clock seconds per interval of the exhaustive search; makes results depend on the machine.",
};
/// `planner.warm_start`.
pub const WARM_START: Param = Param {
    key: "planner.warm_start",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Flag,
    default: Default::Flag(true),
    applies_to: "complete",
    doc: "Start the exhaustive search from rrt-paper's plan as the incumbent.",
};
/// `planner.relaxation_share`.
pub const RELAXATION_SHARE: Param = Param {
    key: "planner.relaxation_share",
    symbol: "",
    label: "",
    unit: "",
    range: at_least(0.0, 1.0),
    default: Default::Real(0.8),
    applies_to: "complete, complete-certified",
    doc: "Share of an interval's budget_nodes that the per-UAV relaxations and their dual may use before the team search (0: no relaxations; teams of two or more UAVs).",
};
/// `planner.dual_rounds`.
pub const DUAL_ROUNDS: Param = Param {
    key: "planner.dual_rounds",
    symbol: "",
    label: "",
    unit: "",
    range: count(0, limits::MAX_DUAL_ROUNDS),
    default: Default::Count(24),
    applies_to: "complete, complete-certified",
    doc: "Most priced rounds of the Lagrangian dual after the unpriced relaxations (0: the unpriced bound only).",
};
/// `planner.dual_step`.
pub const DUAL_STEP: Param = Param {
    key: "planner.dual_step",
    symbol: "",
    label: "",
    unit: "",
    range: above(0.0, 2.0),
    default: Default::Real(0.25),
    applies_to: "complete, complete-certified",
    doc: "The dual's first step as a fraction of Polyak's; halved whenever a round does not lower the bound.",
};
/// `planner.search_nodes`.
pub const SEARCH_NODES: Param = Param {
    key: "planner.search_nodes",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Count { min: 1, max: u64::MAX },
    default: Default::Count(20_000),
    applies_to: "rrt",
    doc: "Candidates the exact combination search may try per interval; deterministic.",
};
/// `planner.rrt_samples`.
pub const RRT_SAMPLES: Param = Param {
    key: "planner.rrt_samples",
    symbol: "",
    label: "",
    unit: "",
    range: count(1, limits::MAX_SAMPLES),
    default: Default::Count(50),
    applies_to: "rrt",
    doc: "Samples per tree that rrt grows first; its local improvement makes small trees enough.",
};
/// `planner.polish`.
pub const POLISH: Param = Param {
    key: "planner.polish",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Count { min: 0, max: limits::MAX_POLISH as u64 },
    default: Default::Count(3),
    applies_to: "rrt",
    doc: "Passes of local improvement over the chosen combination (0: none); each pass tries every single-control change, swap and window of turns.",
};
/// `planner.polish_window`.
pub const POLISH_WINDOW: Param = Param {
    key: "planner.polish_window",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Count { min: 1, max: limits::MAX_POLISH_WINDOW as u64 },
    default: Default::Count(2),
    applies_to: "rrt",
    doc: "Longest window of slots whose turns the local improvement re-chooses together (1: single-slot changes and swaps only); 3^w tries per slot.",
};
/// `planner.primitives`.
pub const PRIMITIVES: Param = Param {
    key: "planner.primitives",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Count { min: 0, max: limits::MAX_PRIMITIVES as u64 },
    default: Default::Count(10),
    applies_to: "rrt",
    doc: "Paths per UAV added to its tree's candidates from a fixed family (turn one way for the first slots, then fly straight, at one climb choice): the best that meet (12) and can meet (10) (0: tree paths only).",
};
/// `planner.margin_db`.
pub const MARGIN_DB: Param = Param {
    key: "planner.margin_db",
    symbol: "",
    label: "planning SNR margin",
    unit: "dB",
    range: at_least(0.0, limits::MAX_LEVEL_DB),
    default: Default::Real(0.0),
    applies_to: "all that check (10)",
    doc: "Planners require F_j ≥ C + margin_db at slots; the evaluator still judges against C.",
};
/// `planner.margin_m`.
pub const MARGIN_M: Param = Param {
    key: "planner.margin_m",
    symbol: "",
    label: "planning separation margin",
    unit: "m",
    range: at_least(0.0, limits::MAX_EXTENT_M),
    default: Default::Real(0.0),
    applies_to: "all that check (11)",
    doc: "Planners require δ_ih ≥ d_safe + margin_m; rrt and complete also keep it from obstacles.",
};
/// `planner.deviation_m`.
pub const DEVIATION_M: Param = Param {
    key: "planner.deviation_m",
    symbol: "ρ",
    label: "",
    unit: "m",
    range: at_least(0.0, limits::MAX_EXTENT_M),
    default: Default::Real(0.0),
    applies_to: "rrt",
    doc: "How far a flown position may be from its planned one: plans keep (10)–(12) for every position within ρ (docs/planners.md).",
};
/// `planner.node_tracks`.
pub const NODE_TRACKS: Param = Param {
    key: "planner.node_tracks",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Word(&["known", "unknown"]),
    default: Default::Word("known"),
    applies_to: "all",
    doc: "Whether planners know moving nodes' tracks in advance (known) or predict them at constant velocity (unknown).",
};
/// `planner.robust`.
pub const ROBUST: Param = Param {
    key: "planner.robust",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Flag,
    default: Default::Flag(false),
    applies_to: "rrt",
    doc: "Accept only plans that hold whichever UAVs fly them, the others loitering on their last certified circles (docs/team.md).",
};
/// `planner.local`.
pub const LOCAL: Param = Param {
    key: "planner.local",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Flag,
    default: Default::Flag(true),
    applies_to: "rrt",
    doc: "Plan a wide team by parts, each against its neighbours, in parallel, and join them exactly (docs/planners.md).",
};
/// `planner.certify_intervals`.
pub const CERTIFY_INTERVALS: Param = Param {
    key: "planner.certify_intervals",
    symbol: "H",
    label: "",
    unit: "",
    range: count(1, limits::MAX_CERTIFY_INTERVALS),
    default: Default::Count(4),
    applies_to: "rrt, complete-certified",
    doc: "With moving nodes, the most intervals over which a terminal certificate holds them (docs/planners.md).",
};
