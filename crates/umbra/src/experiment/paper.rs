//! The paper's experiments (Section V) as lists of scenarios, for `umbra reproduce`.
//!
//! Bases are the shipped cases; variants change one thing at a time, through
//! [`generate`](super::generate), so that the middle point of every Table III axis is
//! Case 5 itself (N = 3, M = 3, L = 15), as in the paper.

use super::generate::{case_nodes, variant};
use crate::model::Model;
use crate::model::dynamics::Control;
use crate::plan::candidates::{Candidate, score_with};
use crate::plan::ops::OpCount;
use crate::plan::tree::grow_paper_with;
use crate::rng::{Purpose, Streams};
use crate::scenario::{Scenario, ScenarioError};

/// One point of a sweep: the axis, its value, the scenario.
#[derive(Clone, Debug)]
pub struct Point {
    /// `L`, `N`, `M` or `C`.
    pub axis: &'static str,
    /// The axis value.
    pub value: f64,
    /// The scenario at that value.
    pub scenario: Scenario,
}

fn point(axis: &'static str, value: f64, scenario: Result<Scenario, ScenarioError>) -> Result<Point, ScenarioError> {
    Ok(Point { axis, value, scenario: scenario? })
}

/// Table III: L ∈ {5, 10, 15, 20} (N = 3, M = 3); N ∈ {1, 2, 3, 4} (L = 15, M = 3);
/// M ∈ {1, 2, 3, 4} (N = 3, L = 15). `case5` is the base.
pub fn table3(case5: &Scenario) -> Result<Vec<Point>, ScenarioError> {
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
        out.push(point("M", m as f64, variant(case5, None, Some(case_nodes(m))))?);
    }
    Ok(out)
}

/// Fig. 12: C ∈ {1, …, 6} dB (N = 3, M = 3); N ∈ {1, …, 6} (C = 3, M = 3);
/// M ∈ {1, …, 6} (C = 3, N = 3). `case5` is the base.
pub fn fig12(case5: &Scenario) -> Result<Vec<Point>, ScenarioError> {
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
        out.push(point("M", m as f64, variant(case5, None, Some(case_nodes(m))))?);
    }
    Ok(out)
}

/// Table IV, line 8 of Algorithm 1: the operations to evaluate one combination of N paths
/// of L slots against M nodes, as Umbra does it (per-path terms precomputed), and the
/// operations of those N per-path precomputations.
pub fn combination_ops(case5: &Scenario, n: usize, m: usize) -> Result<(OpCount, OpCount), ScenarioError> {
    let s = variant(case5, Some(n), Some(case_nodes(m)))?;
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

#[cfg(test)]
mod tests {
    use super::*;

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
