//! Why `complete` found no plan: feasibility searches over relaxations of (10)–(12).

use super::search::{ControlSearch, Rules};
use crate::model::Model;
use crate::model::dynamics::{Control, UavState};
use crate::plan::Infeasibility;
use std::time::Instant;

/// What the relaxed searches found when no plan meets (10)–(12).
pub(super) struct Diagnosis {
    pub(super) cause: Infeasibility,
    /// Plans (level-major controls) that meet some of the constraints, as fallbacks.
    pub(super) plans: Vec<Vec<Control>>,
    pub(super) nodes: u64,
}

/// Decides the cause, as rrt-paper does, by which relaxations have a plan (all searched with
/// one shared node budget): (10)+(11) first (only for a fallback), then (12) for each UAV
/// alone → `MeanDistance`, then (10)+(12) → `Eavesdropping`, then (11)+(12) → `Safety`,
/// else `EavesdroppingOrSafety`. A relaxation stopped by the budget counts as having no plan.
pub(super) fn diagnose(
    model: &Model,
    start: &[UavState],
    thresholds: &[f64],
    budget: u64,
    deadline: Option<Instant>,
) -> Diagnosis {
    let n = start.len();
    let team: Vec<usize> = (0..n).collect();
    let mut left = budget;
    let mut plans = Vec::new();
    let relaxed = |uavs: &[usize], rules: Rules, left: &mut u64| -> Option<Vec<Control>> {
        if *left == 0 {
            return None;
        }
        let sub: Vec<UavState> = uavs.iter().map(|&i| start[i]).collect();
        let mut s = ControlSearch::new(model, uavs, &sub, thresholds, rules);
        let out = s.run(f64::NEG_INFINITY, *left, deadline);
        *left = left.saturating_sub(out.nodes);
        out.best
    };
    let nodes_used = |left: u64| budget - left;

    let both = Rules { eavesdropping: true, safety: true, mean_distance: false, maximise: false };
    if let Some(p) = relaxed(&team, both, &mut left) {
        plans.push(p);
    }
    let alone = Rules { eavesdropping: false, safety: false, mean_distance: true, maximise: false };
    for i in 0..n {
        if relaxed(&[i], alone, &mut left).is_none() {
            return Diagnosis { cause: Infeasibility::MeanDistance { uav: i }, plans, nodes: nodes_used(left) };
        }
    }
    let eaves = Rules { eavesdropping: true, safety: false, mean_distance: true, maximise: false };
    let Some(p) = relaxed(&team, eaves, &mut left) else {
        return Diagnosis { cause: Infeasibility::Eavesdropping, plans, nodes: nodes_used(left) };
    };
    plans.push(p);
    let safe = Rules { eavesdropping: false, safety: true, mean_distance: true, maximise: false };
    let Some(p) = relaxed(&team, safe, &mut left) else {
        return Diagnosis { cause: Infeasibility::Safety, plans, nodes: nodes_used(left) };
    };
    plans.push(p);
    Diagnosis { cause: Infeasibility::EavesdroppingOrSafety, plans, nodes: nodes_used(left) }
}
