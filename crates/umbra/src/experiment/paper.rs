//! The paper's experiments (Section V) as lists of scenarios, and its published figures, for
//! `umbra reproduce`.
//!
//! Bases are the shipped cases; variants change one thing at a time, through
//! [`generate`](super::generate), so that the middle point of every Table III axis is
//! Case 5 itself (N = 3, M = 3, L = 15), as in the paper. [`published`] holds the paper's own
//! numbers (Tables II–IV, Figs. 3 and 12), transcribed in `data/huang-savkin-ni-2021.toml`.

use super::generate::variant;
use crate::model::Model;
use crate::model::dynamics::Control;
use crate::plan::candidates::{Candidate, score_with};
use crate::plan::ops::OpCount;
use crate::plan::tree::grow_paper_with;
use crate::rng::{Purpose, Streams};
use crate::scenario::{Scenario, ScenarioError};
use serde::Deserialize;

/// One point of a sweep: the axis, its value, the scenario.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// `L`, `N`, `M` or `C`.
    pub axis: &'static str,
    /// The axis value.
    pub value: f64,
    /// The scenario at that value.
    pub scenario: Scenario,
}

fn point(
    axis: &'static str,
    value: f64,
    scenario: Result<Scenario, ScenarioError>,
) -> Result<SweepPoint, ScenarioError> {
    Ok(SweepPoint { axis, value, scenario: scenario? })
}

/// Table III: L ∈ {5, 10, 15, 20} (N = 3, M = 3); N ∈ {1, 2, 3, 4} (L = 15, M = 3);
/// M ∈ {1, 2, 3, 4} (N = 3, L = 15). `case5` is the base.
pub fn table3(case5: &Scenario) -> Result<Vec<SweepPoint>, ScenarioError> {
    let mut out = Vec::new();
    for l in [5, 10, 15, 20] {
        let mut s = case5.clone();
        s.mission.slots = l;
        s.name = format!("{}-l{l}", case5.name);
        out.push(point("L", l as f64, s.validate().map(|()| s))?);
    }
    for n in 1..=4 {
        out.push(point("N", n as f64, variant(case5, Some(n), None))?);
    }
    for m in 1..=4 {
        out.push(point("M", m as f64, variant(case5, None, Some(m)))?);
    }
    Ok(out)
}

/// Fig. 12: C ∈ {1, …, 6} dB (N = 3, M = 3); N ∈ {1, …, 6} (C = 3, M = 3);
/// M ∈ {1, …, 6} (C = 3, N = 3). `case5` is the base.
pub fn fig12(case5: &Scenario) -> Result<Vec<SweepPoint>, ScenarioError> {
    let mut out = Vec::new();
    for c in 1..=6 {
        let mut s = case5.clone();
        s.eavesdropping.threshold_db = c as f64;
        s.eavesdropping.schedule.clear();
        s.name = format!("{}-c{c}", case5.name);
        out.push(point("C", c as f64, s.validate().map(|()| s))?);
    }
    for n in 1..=6 {
        out.push(point("N", n as f64, variant(case5, Some(n), None))?);
    }
    for m in 1..=6 {
        out.push(point("M", m as f64, variant(case5, None, Some(m)))?);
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
    let model = Model::new(case5);
    let mut rng = Streams::new(1).rng(Purpose::Tree, 0, 0);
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
    pub fn planner(self) -> crate::scenario::PlannerKind {
        use crate::scenario::PlannerKind;
        match self {
            PaperMethod::Proposed => PlannerKind::RrtPaper,
            PaperMethod::Random => PlannerKind::Random,
            PaperMethod::Complete => PlannerKind::Complete,
        }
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
    /// The paper's (proposed, complete) seconds at `value` of `axis` (`L`, `N` or `M`); NaN
    /// where it has none.
    pub fn at(&self, axis: &str, value: usize) -> (f64, f64) {
        let (keys, p, c) = match axis {
            "L" => (&self.l, &self.l_proposed_s, &self.l_complete_s),
            "N" => (&self.n, &self.n_proposed_s, &self.n_complete_s),
            "M" => (&self.m, &self.m_proposed_s, &self.m_complete_s),
            _ => return (f64::NAN, f64::NAN),
        };
        match keys.iter().position(|&k| k == value) {
            Some(i) => (p.get(i).copied().unwrap_or(f64::NAN), c.get(i).copied().unwrap_or(f64::NAN)),
            None => (f64::NAN, f64::NAN),
        }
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
        assert_eq!(p.table3.at("N", 3), (0.63, 189.56));
        assert!(p.table3.at("N", 4).1.is_nan());
        assert!(p.table3.at("Q", 4).0.is_nan());
    }

    #[test]
    fn middle_points_are_case5() {
        let c5 = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let t3 = table3(&c5).unwrap();
        assert_eq!(t3.len(), 12);
        for p in t3.iter().filter(|p| (p.axis == "L" && p.value == 15.0) || p.value == 3.0) {
            assert_eq!(p.scenario.uavs, c5.uavs, "{} = {}", p.axis, p.value);
            assert_eq!(p.scenario.nodes, c5.nodes);
            assert_eq!(p.scenario.mission, c5.mission);
        }
        let f12 = fig12(&c5).unwrap();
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
