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
    /// Nodes expanded by all the relaxed searches together, at most the budget given.
    pub(super) nodes: u64,
}

/// What a relaxed search showed.
enum Relaxed {
    /// A plan meets the relaxation.
    Plan(Vec<Control>),
    /// The search was exhausted: no plan meets it.
    Impossible,
    /// The budget ran out first.
    Undecided,
}

/// Decides the cause, as rrt-paper does, by which relaxations have a plan, searching them
/// with what is left of the interval's budget (`budget` nodes and the planner's deadline):
/// (10)+(11) first (only for a fallback), then (12) for each UAV alone → `MeanDistance`, then
/// (10)+(12) → `Eavesdropping`, then (11)+(12) → `Safety`, else `EavesdroppingOrSafety`.
///
/// When the budget runs out before a relaxation is decided, the cause is unproven: a UAV is
/// named for (12) only when its (12) is proven out of reach, and an undecided (10)+(12) or
/// (11)+(12) counts as having no plan. With nothing left the cause is `Eavesdropping`: the
/// searches still make their root checks, which expand no node, but those cannot rule out
/// (12) for a UAV when the main search's did not.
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
    let relaxed = |uavs: &[usize], rules: Rules, left: &mut u64| -> Relaxed {
        // Past the deadline nothing more is expanded; the root checks cost nothing.
        let allowed = if deadline.is_some_and(|d| Instant::now() >= d) { 0 } else { *left };
        let sub: Vec<UavState> = uavs.iter().map(|&i| start[i]).collect();
        let mut s = ControlSearch::new(model, uavs, &sub, thresholds, rules);
        let out = s.run(f64::NEG_INFINITY, allowed, deadline);
        *left = left.saturating_sub(out.nodes);
        match out.best {
            Some(p) => Relaxed::Plan(p),
            None if out.complete => Relaxed::Impossible,
            None => Relaxed::Undecided,
        }
    };
    let diagnosis =
        |cause: Infeasibility, plans: Vec<Vec<Control>>, left: u64| Diagnosis { cause, plans, nodes: budget - left };

    let both = Rules { eavesdropping: true, safety: true, mean_distance: false, maximise: false };
    if let Relaxed::Plan(p) = relaxed(&team, both, &mut left) {
        plans.push(p);
    }
    let alone = Rules { eavesdropping: false, safety: false, mean_distance: true, maximise: false };
    for i in 0..n {
        if let Relaxed::Impossible = relaxed(&[i], alone, &mut left) {
            return diagnosis(Infeasibility::MeanDistance { uav: i }, plans, left);
        }
    }
    let eaves = Rules { eavesdropping: true, safety: false, mean_distance: true, maximise: false };
    let Relaxed::Plan(p) = relaxed(&team, eaves, &mut left) else {
        return diagnosis(Infeasibility::Eavesdropping, plans, left);
    };
    plans.push(p);
    let safe = Rules { eavesdropping: false, safety: true, mean_distance: true, maximise: false };
    let Relaxed::Plan(p) = relaxed(&team, safe, &mut left) else {
        return diagnosis(Infeasibility::Safety, plans, left);
    };
    plans.push(p);
    diagnosis(Infeasibility::EavesdroppingOrSafety, plans, left)
}
