//! The paper's experiments (Section V), run as `umbra reproduce` runs them, beside its
//! published figures.
//!
//! - [`table2`], [`table3`], [`table4`], [`fig3`] and [`fig12`] (or [`reproduce`] by name) fly
//!   or count one experiment with the [`Settings`] given and return its rows, typed; the files
//!   `umbra reproduce` writes from them are `umbra::format::experiment::paper`'s.
//! - The sweeps behind Table III and Fig. 12 ([`table3_points`], [`fig12_points`]): bases are
//!   the shipped cases; variants change one thing at a time, through
//!   [`generate`](super::generate), so that the middle point of every Table III axis is Case 5
//!   itself (N = 3, M = 3, L = 15), as in the paper.
//! - [`published`] holds the paper's own numbers (Tables II–IV, Figs. 3 and 12), transcribed in
//!   `data/huang-savkin-ni-2021.toml`; [`PaperMethod`] maps its methods to Umbra's planners.
//!
//! Every experiment is deterministic: the same settings give the same rows (plan times aside)
//! whatever [`Settings::jobs`] is.

mod figures;
mod settings;
mod table2;
mod table3;
mod table4;

pub use figures::{Fig3, Fig3Row, Fig12, Fig12Row, fig3, fig12};
pub use settings::{Experiment, Section, Settings, reproduce};
pub use table2::{PLANNERS as TABLE2_PLANNERS, Table2, Table2Row, table2};
pub use table3::{COMPLETE_INTERVALS, Table3, Table3Row, table3};
pub use table4::{CombinationRow, GrowthExponent, Table4, TreeRow, empirical_exponent, table4};

use super::Param;
use super::generate::variant;
use crate::model::Model;
use crate::model::dynamics::Control;
use crate::plan::candidates::{Candidate, score_with};
use crate::plan::ops::OpCount;
use crate::plan::tree::grow_paper_with;
use crate::rng::{Purpose, Streams};
use crate::scenario::{PlannerKind, Scenario, ScenarioError};
use serde::Deserialize;

/// An axis of the paper's sweeps (Table III, Fig. 12).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// L, slots per interval.
    L,
    /// N, UAVs.
    N,
    /// M, ground nodes.
    M,
    /// C, the eavesdropping threshold of (10), dB.
    C,
}

impl Axis {
    /// The paper's symbol: `L`, `N`, `M` or `C`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::L => "L",
            Axis::N => "N",
            Axis::M => "M",
            Axis::C => "C",
        }
    }

    /// The sweep parameter the axis varies (`mission.slots`, `uavs`, `nodes`,
    /// `eavesdropping.threshold_db`).
    pub fn param(self) -> Param {
        match self {
            Axis::L => Param::Key("mission.slots".into()),
            Axis::N => Param::Uavs,
            Axis::M => Param::Nodes,
            Axis::C => Param::Key("eavesdropping.threshold_db".into()),
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One point of a sweep: the axis, its value, the scenario.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The axis.
    pub axis: Axis,
    /// The axis value.
    pub value: f64,
    /// The scenario at that value.
    pub scenario: Scenario,
}

fn point(axis: Axis, value: f64, scenario: Result<Scenario, ScenarioError>) -> Result<SweepPoint, ScenarioError> {
    Ok(SweepPoint { axis, value, scenario: scenario? })
}

/// Table III: L ∈ {5, 10, 15, 20} (N = 3, M = 3); N ∈ {1, 2, 3, 4} (L = 15, M = 3);
/// M ∈ {1, 2, 3, 4} (N = 3, L = 15). `case5` is the base.
pub fn table3_points(case5: &Scenario) -> Result<Vec<SweepPoint>, ScenarioError> {
    let mut out = Vec::new();
    for l in [5, 10, 15, 20] {
        let mut s = case5.clone();
        s.mission.slots = l;
        s.name = format!("{}-l{l}", case5.name);
        out.push(point(Axis::L, l as f64, s.validate().map(|()| s))?);
    }
    for n in 1..=4 {
        out.push(point(Axis::N, n as f64, variant(case5, Some(n), None))?);
    }
    for m in 1..=4 {
        out.push(point(Axis::M, m as f64, variant(case5, None, Some(m)))?);
    }
    Ok(out)
}

/// Fig. 12: C ∈ {1, …, 6} dB (N = 3, M = 3); N ∈ {1, …, 6} (C = 3, M = 3);
/// M ∈ {1, …, 6} (C = 3, N = 3). `case5` is the base.
pub fn fig12_points(case5: &Scenario) -> Result<Vec<SweepPoint>, ScenarioError> {
    let mut out = Vec::new();
    for c in 1..=6 {
        let mut s = case5.clone();
        s.eavesdropping.threshold_db = c as f64;
        s.eavesdropping.schedule.clear();
        s.name = format!("{}-c{c}", case5.name);
        out.push(point(Axis::C, c as f64, s.validate().map(|()| s))?);
    }
    for n in 1..=6 {
        out.push(point(Axis::N, n as f64, variant(case5, Some(n), None))?);
    }
    for m in 1..=6 {
        out.push(point(Axis::M, m as f64, variant(case5, None, Some(m)))?);
    }
    Ok(out)
}

/// Table IV, line 8 of Algorithm 1: the operations to evaluate one combination of N paths
/// of L slots against M nodes, as Umbra does it (per-path terms precomputed), and the
/// operations of those N per-path precomputations.
pub fn combination_ops(case5: &Scenario, n: usize, m: usize) -> Result<(OpCount, OpCount), ScenarioError> {
    let s = variant(case5, Some(n), Some(m))?;
    let model = Model::new(&s);
    let mut paths = OpCount::default();
    let candidates: Vec<Candidate> = s
        .uavs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let kin = &model.kinematics[i];
            let states: Vec<_> = std::iter::successors(Some(u.start), |st| kin.step(st, Control::STRAIGHT))
                .skip(1)
                .take(model.slots)
                .collect();
            Candidate::new_with(&model, i, &u.start, states, vec![Control::STRAIGHT; model.slots], &mut paths)
        })
        .collect();
    let picks: Vec<&Candidate> = candidates.iter().collect();
    let mut combination = OpCount::default();
    let thresholds = vec![s.eavesdropping.threshold_db; model.slots];
    score_with(&model, &thresholds, &picks, &mut combination);
    Ok((combination, paths))
}

/// Table IV, line 2 of Algorithm 1: the operations to grow one tree of R samples for Case
/// 5's uav1 from its start state (seed 1, interval 0).
pub fn tree_ops(case5: &Scenario, samples: usize) -> OpCount {
    tree_ops_seeded(case5, samples, 1)
}

/// [`tree_ops`] with the tree's stream drawn from `seed` (interval 0).
pub fn tree_ops_seeded(case5: &Scenario, samples: usize, seed: u64) -> OpCount {
    let model = Model::new(case5);
    let mut rng = Streams::new(seed).rng(Purpose::Tree, 0, 0);
    let mut ops = OpCount::default();
    grow_paper_with(&model.kinematics[0], case5.uavs[0].start, &model.nodes, samples, model.slots, &mut rng, &mut ops);
    ops
}

/// The paper's published figures as TOML (NaN marks an entry the paper leaves blank).
pub const PUBLISHED_TOML: &str = include_str!("../../data/huang-savkin-ni-2021.toml");

/// The paper's published figures ([`PUBLISHED_TOML`]).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[non_exhaustive]
pub struct Published {
    /// The citation.
    pub source: String,
    /// Table II.
    pub table2: PublishedTable2,
    /// Table III.
    pub table3: PublishedTable3,
    /// Table IV.
    pub table4: PublishedTable4,
    /// Fig. 3b.
    pub fig3: PublishedFig3,
    /// Fig. 12's stated trends.
    pub fig12: PublishedFig12,
}

/// Table II: E and D of the three methods on Cases 1–6 (index case − 1; NaN where blank).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)]
pub struct PublishedTable2 {
    pub case: Vec<usize>,
    pub proposed_e: Vec<f64>,
    pub proposed_d: Vec<f64>,
    pub random_e: Vec<f64>,
    pub random_d: Vec<f64>,
    pub complete_e: Vec<f64>,
    pub complete_d: Vec<f64>,
}

/// One method of Table II.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperMethod {
    /// Algorithm 1 (Umbra's `rrt-paper`).
    Proposed,
    /// Random flight (Umbra's `random`).
    Random,
    /// Complete search (Umbra's `complete`).
    Complete,
}

impl PaperMethod {
    /// The three, in the paper's column order.
    pub const ALL: [PaperMethod; 3] = [PaperMethod::Proposed, PaperMethod::Random, PaperMethod::Complete];

    /// The paper's name for the method.
    pub fn name(self) -> &'static str {
        match self {
            PaperMethod::Proposed => "proposed",
            PaperMethod::Random => "random",
            PaperMethod::Complete => "complete",
        }
    }

    /// The Umbra planner that implements it.
    pub fn planner(self) -> PlannerKind {
        match self {
            PaperMethod::Proposed => PlannerKind::RrtPaper,
            PaperMethod::Random => PlannerKind::Random,
            PaperMethod::Complete => PlannerKind::Complete,
        }
    }

    /// The method an Umbra planner implements, if it is one of the paper's.
    pub fn of_planner(kind: PlannerKind) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.planner() == kind)
    }

    /// [`PaperMethod::of_planner`] by the planner's name.
    pub fn of_planner_name(name: &str) -> Option<Self> {
        PlannerKind::from_name(name).and_then(Self::of_planner)
    }
}

impl PublishedTable2 {
    /// (E, D) of `method` on case `case` (1-based); NaN where the paper leaves it blank or has
    /// no such case.
    pub fn of(&self, method: PaperMethod, case: usize) -> (f64, f64) {
        let (e, d) = match method {
            PaperMethod::Proposed => (&self.proposed_e, &self.proposed_d),
            PaperMethod::Random => (&self.random_e, &self.random_d),
            PaperMethod::Complete => (&self.complete_e, &self.complete_d),
        };
        let at = |v: &Vec<f64>| case.checked_sub(1).and_then(|k| v.get(k)).copied().unwrap_or(f64::NAN);
        (at(e), at(d))
    }

    /// What the paper's E says of the intervals breaking (10): none when E = 1, at least one
    /// when E < 1, unknown when blank. The paper reports no interval counts of its own.
    pub fn infeasible_intervals(&self, method: PaperMethod, case: usize) -> Option<&'static str> {
        let (e, _) = self.of(method, case);
        if e.is_nan() {
            None
        } else if e >= 1.0 {
            Some("0")
        } else {
            Some("≥ 1")
        }
    }
}

/// Table III: plan times in seconds (MATLAB on the named machine; NaN where blank).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)]
pub struct PublishedTable3 {
    pub machine: String,
    pub l: Vec<usize>,
    pub l_proposed_s: Vec<f64>,
    pub l_complete_s: Vec<f64>,
    pub n: Vec<usize>,
    pub n_proposed_s: Vec<f64>,
    pub n_complete_s: Vec<f64>,
    pub m: Vec<usize>,
    pub m_proposed_s: Vec<f64>,
    pub m_complete_s: Vec<f64>,
}

impl PublishedTable3 {
    /// The paper's (proposed, complete) seconds at `value` of `axis` (L, N or M); NaN where it
    /// has none (and for C, which Table III does not vary).
    pub fn at(&self, axis: Axis, value: usize) -> (f64, f64) {
        let (keys, p, c) = match axis {
            Axis::L => (&self.l, &self.l_proposed_s, &self.l_complete_s),
            Axis::N => (&self.n, &self.n_proposed_s, &self.n_complete_s),
            Axis::M => (&self.m, &self.m_proposed_s, &self.m_complete_s),
            Axis::C => return (f64::NAN, f64::NAN),
        };
        match keys.iter().position(|&k| k == value) {
            Some(i) => (p.get(i).copied().unwrap_or(f64::NAN), c.get(i).copied().unwrap_or(f64::NAN)),
            None => (f64::NAN, f64::NAN),
        }
    }

    /// The paper's seconds for shipped case `case` and planner `kind` at L = 15, when the table
    /// has them: its N rows hold M = 3, i.e. Cases 4 (N = 2) and 5 (N = 3), for the proposed
    /// method (`rrt-paper`) and complete search (`complete`).
    pub fn case_seconds(&self, case: usize, kind: PlannerKind) -> Option<f64> {
        let n = match case {
            4 => 2,
            5 => 3,
            _ => return None,
        };
        let (proposed, complete) = self.at(Axis::N, n);
        let s = match PaperMethod::of_planner(kind)? {
            PaperMethod::Proposed => proposed,
            PaperMethod::Complete => complete,
            PaperMethod::Random => return None,
        };
        s.is_finite().then_some(s)
    }
}

/// Table IV: floating-point operation counts.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)]
pub struct PublishedTable4 {
    pub combination_n: Vec<usize>,
    pub combination_n_fpo: Vec<f64>,
    pub combination_m: Vec<usize>,
    pub combination_m_fpo: Vec<f64>,
    pub tree_r: Vec<usize>,
    pub tree_gfpo: Vec<f64>,
}

/// Fig. 3b: the mean of (7) with η = 1 for three movement patterns.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)]
pub struct PublishedFig3 {
    pub straight: f64,
    pub orbit: f64,
    pub random: f64,
}

/// Fig. 12: the trends the text states (the figure gives curves only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)]
pub struct PublishedFig12 {
    pub c_trend: String,
    pub n_trend: String,
    pub m_trend: String,
}

/// The paper's published figures, parsed from [`PUBLISHED_TOML`].
pub fn published() -> Published {
    // The text is part of the library and a test parses it, so this cannot fail at run time.
    toml::from_str(PUBLISHED_TOML).unwrap_or_else(|e| unreachable!("embedded paper data: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_figures_parse_and_read_by_case() {
        let p = published();
        let t2 = &p.table2;
        assert_eq!(t2.of(PaperMethod::Proposed, 5), (1.0, 2.11));
        assert_eq!(t2.of(PaperMethod::Random, 2), (0.20, 2.11));
        assert!(t2.of(PaperMethod::Complete, 6).0.is_nan());
        assert!(t2.of(PaperMethod::Complete, 7).0.is_nan());
        assert_eq!(t2.infeasible_intervals(PaperMethod::Proposed, 1), Some("0"));
        assert_eq!(t2.infeasible_intervals(PaperMethod::Random, 1), Some("≥ 1"));
        assert_eq!(t2.infeasible_intervals(PaperMethod::Complete, 6), None);
        assert_eq!(p.table3.at(Axis::N, 3), (0.63, 189.56));
        assert!(p.table3.at(Axis::N, 4).1.is_nan());
        assert!(p.table3.at(Axis::N, 9).0.is_nan());
        assert!(p.table3.at(Axis::C, 3).0.is_nan());
        assert_eq!(p.table3.case_seconds(5, PlannerKind::RrtPaper), Some(0.63));
        assert_eq!(p.table3.case_seconds(5, PlannerKind::Complete), Some(189.56));
        assert_eq!(p.table3.case_seconds(4, PlannerKind::RrtPaper), Some(0.52));
        assert_eq!(p.table3.case_seconds(5, PlannerKind::Rrt), None);
        assert_eq!(p.table3.case_seconds(1, PlannerKind::RrtPaper), None);
    }

    #[test]
    fn paper_methods_map_to_planners_both_ways() {
        for m in PaperMethod::ALL {
            assert_eq!(PaperMethod::of_planner(m.planner()), Some(m));
        }
        assert_eq!(PaperMethod::of_planner_name("rrt-paper"), Some(PaperMethod::Proposed));
        assert_eq!(PaperMethod::of_planner_name("rrt"), None);
        assert_eq!(PaperMethod::of_planner_name("nonsense"), None);
        assert_eq!(Axis::N.param(), Param::Uavs);
        assert_eq!(Axis::C.param().name(), "eavesdropping.threshold_db");
    }

    #[test]
    fn middle_points_are_case5() {
        let c5 = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let t3 = table3_points(&c5).unwrap();
        assert_eq!(t3.len(), 12);
        for p in t3.iter().filter(|p| (p.axis == Axis::L && p.value == 15.0) || p.value == 3.0) {
            assert_eq!(p.scenario.uavs, c5.uavs, "{} = {}", p.axis, p.value);
            assert_eq!(p.scenario.nodes, c5.nodes);
            assert_eq!(p.scenario.mission, c5.mission);
        }
        let f12 = fig12_points(&c5).unwrap();
        assert_eq!(f12.len(), 18);
        assert_eq!(f12[2].scenario.eavesdropping, c5.eavesdropping);
    }

    #[test]
    fn operation_counts_grow_as_the_loops_say() {
        let c5 = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        // score: L·(M·(N+2) + pairs·9) + 2N − 1 FPO: N = 3, M = 4, L = 15 → 15·(20 + 27) + 5 = 710.
        let (c, _) = combination_ops(&c5, 3, 4).unwrap();
        assert_eq!(c.fpo, 710);
        assert_eq!(c.calls, 15 * 4 + 1);
        let (c8, p8) = combination_ops(&c5, 8, 4).unwrap();
        assert!(c8.fpo > c.fpo && p8.fpo > 0);
        // Umbra's own work in tree growth is linear in R: one query per sample.
        let (a, b) = (tree_ops(&c5, 1000), tree_ops(&c5, 4000));
        assert_eq!((a.queries, b.queries), (1000, 4000));
        assert!(b.fpo > 3 * a.fpo && b.fpo < 5 * a.fpo, "{a:?} {b:?}");
        assert!(b.inserts > a.inserts && b.inserts < 4000);
    }
}
