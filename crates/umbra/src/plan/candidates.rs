//! Candidate paths and the scoring of combinations (one path per UAV) against (9)–(12).
//!
//! A [`Candidate`] carries what a combination search needs without recomputing it per
//! combination: the UAV's own (9) term, its per-slot, per-node SNR terms of (3), and its
//! (12) margin. [`score`] then adds them up for a combination in O(L·(M·N + N²)), the
//! cost the paper derives for line 7 of Algorithm 1.
//!
//! **Between slots.** Under (13) a UAV flies a straight segment at constant velocity within a
//! slot. Its distance to a node is convex along the segment, so it is largest at an end: the
//! smaller of the SNR terms at the two ends bounds the UAV's term of (3) from below over the
//! whole slot (`snr_low`), and the sum of those bounds F_j from below, exactly for a lone UAV:
//! (4) between slots. Two UAVs' distance over a slot is the minimum of a quadratic
//! ([`crate::model::constraints::segment_min_distance_sq`]): (5) between slots. [`score_checked`]
//! checks either or both ([`Checks`]).
//!
//! **Deviation.** With `Model::deviation_m` = ρ > 0 (a flown position within ρ of the planned
//! one), the SNR terms are taken at d + ρ and the (12) distances at d − ρ, so the constraints
//! hold for every flown position within ρ.

use super::ops::{NoOps, Ops};
use super::{IntervalPlan, PlanClaim, PlanStatus};
use crate::model::channel::linear_to_db;
use crate::model::disguise::{path_objective, path_objective_along};
use crate::model::dynamics::{Control, UavState};
use crate::model::{Model, Point, distance_sq};
use std::cmp::Ordering;

/// One UAV's candidate path over an interval, with its precomputed terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// States at slots 1..=L.
    pub states: Vec<UavState>,
    /// Controls of slots 1..=L.
    pub controls: Vec<Control>,
    /// This UAV's share of (9): (1/D_i)·Σ_j Σ_l (η|Δα| + |Δd|).
    pub objective: f64,
    /// Linear SNR of this UAV at node j in slot l, at index `l·M + j` (one term of (3)), at
    /// distance d + ρ.
    pub snr: Vec<f64>,
    /// The smaller of the terms at the two ends of slot l's segment, index `l·M + j`: a lower
    /// bound on this UAV's term of (3) at every instant of the slot.
    pub snr_low: Vec<f64>,
    /// The position at the start of the interval (slot 0).
    pub start_m: Point,
    /// min_j (mean_l d_ij − D_i): the (12) margin, m.
    pub mean_distance_margin_m: f64,
    /// Every slot's segment keeps ρ from every obstacle (O2); true when the model does not check
    /// obstacles.
    pub obstacle_clear: bool,
}

impl Candidate {
    /// A candidate for UAV `uav` that starts at `start` and flies `states` by `controls`.
    pub fn new(model: &Model, uav: usize, start: &UavState, states: Vec<UavState>, controls: Vec<Control>) -> Self {
        Self::new_with(model, uav, start, states, controls, &mut NoOps)
    }

    /// [`Candidate::new`] with this UAV's (9) term given (e.g. tracked by its tree, summed in
    /// another order): the constraint terms are still computed from the states.
    pub fn with_objective(
        model: &Model,
        uav: usize,
        start: &UavState,
        states: Vec<UavState>,
        controls: Vec<Control>,
        objective: f64,
    ) -> Self {
        let mut c = Self::build(model, uav, start, states, controls, false, &mut NoOps);
        c.objective = objective;
        c
    }

    /// [`Candidate::new`], counting its operations into `ops` (Table IV).
    pub fn new_with<O: Ops>(
        model: &Model,
        uav: usize,
        start: &UavState,
        states: Vec<UavState>,
        controls: Vec<Control>,
        ops: &mut O,
    ) -> Self {
        Self::build(model, uav, start, states, controls, true, ops)
    }

    fn build<O: Ops>(
        model: &Model,
        uav: usize,
        start: &UavState,
        states: Vec<UavState>,
        controls: Vec<Control>,
        with_objective: bool,
        ops: &mut O,
    ) -> Self {
        // Per node: the start bearing (14 FPO; sqrt, atan2, sqrt) and the (12) mean
        // (divide, subtract, min); per slot and node: a bearing (14; 3 calls), its (9)
        // change (6), an SNR term (9) and a distance for (12) (9; sqrt); then 1/D_i.
        let (l, m) = (states.len() as u64, model.nodes.len() as u64);
        ops.fpo(m * (14 + 3) + l * m * (14 + 6 + 9 + 9) + 1);
        ops.calls(m * 3 + l * m * 4);
        let mut points: Vec<Point> = Vec::with_capacity(states.len() + 1);
        points.push(start.position_m);
        points.extend(states.iter().map(|s| s.position_m));
        let d_min = model.mean_distance_min_m[uav];
        let moving = !model.interval_nodes.nodes.is_empty();
        let objective = if with_objective { objective_of(model, uav, &points) } else { 0.0 };
        let rho = model.deviation_m;
        let term = |p: &Point, q: &Point| {
            if rho > 0.0 {
                let d = crate::model::distance(p, q) + rho;
                model.budget.snr_at_sq(d * d)
            } else {
                model.budget.snr(p, q)
            }
        };
        let m = model.nodes.len();
        let mut snr = Vec::with_capacity(states.len() * m);
        for (l, s) in states.iter().enumerate() {
            snr.extend(model.nodes_at(l + 1).iter().map(|q| term(&s.position_m, q))); // (3)
        }
        let mut snr_low = Vec::with_capacity(snr.len());
        snr_low.extend(model.nodes_at(0).iter().zip(&snr).map(|(q, s)| s.min(term(&start.position_m, q))));
        for l in 1..states.len() {
            snr_low.extend((0..m).map(|j| snr[l * m + j].min(snr[(l - 1) * m + j]))); // (4) over the slot
        }
        // Where a node track turns inside a slot, the relative motion bends: the distance is
        // convex on each side, so the turn is one more place its maximum may be.
        for (l, frac, at) in model.interval_nodes.breaks.iter().filter(|b| b.0 <= states.len()) {
            let (a, b) = (&points[l - 1], &points[*l]);
            let p = [0, 1, 2].map(|x| a[x] + frac * (b[x] - a[x]));
            for (j, q) in at.iter().enumerate() {
                let e = &mut snr_low[(l - 1) * m + j];
                *e = e.min(term(&p, q));
            }
        }
        let mean_distance_margin_m = if moving {
            (0..m)
                .map(|j| {
                    let sum: f64 =
                        (1..points.len()).map(|l| crate::model::distance(&points[l], &model.nodes_at(l)[j])).sum();
                    sum / (points.len() - 1) as f64 - rho - d_min // (12)
                })
                .fold(f64::INFINITY, f64::min)
        } else {
            model
                .nodes
                .iter()
                .map(|q| crate::model::constraints::mean_distance_m(&points[1..], q) - rho - d_min) // (12)
                .fold(f64::INFINITY, f64::min)
        };
        let obstacle_clear = (1..points.len()).all(|l| model.slot_clear(l, &points[l - 1], &points[l], rho));
        Self {
            states,
            controls,
            objective,
            snr,
            snr_low,
            start_m: start.position_m,
            mean_distance_margin_m,
            obstacle_clear,
        }
    }
}

/// UAV `uav`'s share of (9) along `points` (the start, then one point per slot), against the
/// nodes where the model's interval puts them.
pub fn objective_of(model: &Model, uav: usize, points: &[Point]) -> f64 {
    let d_min = model.mean_distance_min_m[uav];
    let own = if model.interval_nodes.nodes.is_empty() {
        path_objective(model.eta, d_min, points, &model.nodes)
    } else {
        path_objective_along(model.eta, d_min, points, |l| model.nodes_at(l))
    };
    // A part of the team: the estimate for the nodes left out.
    match model.far_field(uav) {
        Some(far) => own + far.path_change(points) / d_min,
        None => own,
    }
}

/// How a combination fares against (9)–(12).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// min over slots and nodes of 10·log10 F_j − C: (10) holds iff ≥ 0.
    pub snr_margin_db: f64,
    /// min over slots and pairs of δ_ih, m (`None` for one UAV): (11) holds iff ≥ d_safe.
    pub separation_m: Option<f64>,
    /// min over UAVs of the (12) margin, m: (12) holds iff ≥ 0.
    pub mean_distance_margin_m: f64,
    /// (9).
    pub objective: f64,
    /// Every candidate keeps clear of every obstacle (O2) (always, for planners that leave
    /// obstacles to the evaluator).
    pub obstacle_clear: bool,
    /// d_safe, kept to judge (11).
    d_safe_m: f64,
}

impl Score {
    /// (10) holds at every slot and node.
    pub fn meets_eavesdropping(&self) -> bool {
        self.snr_margin_db >= 0.0
    }

    /// (11) holds at every slot.
    pub fn meets_safety(&self) -> bool {
        self.separation_m.is_none_or(|d| d >= self.d_safe_m)
    }

    /// (12) holds for every UAV and node.
    pub fn meets_mean_distance(&self) -> bool {
        self.mean_distance_margin_m >= 0.0
    }

    /// (10), (11) and (12) all hold, and no obstacle is entered.
    pub fn is_feasible(&self) -> bool {
        self.meets_eavesdropping() && self.meets_safety() && self.meets_mean_distance() && self.obstacle_clear
    }

    /// Compares fallbacks: clear of obstacles first, then the smaller shortfall on (10), then on
    /// (11), then on (12), then the larger (9). `Greater` means `self` is the better fallback.
    pub fn fallback_cmp(&self, other: &Score) -> Ordering {
        let shortfalls = |s: &Score| {
            [
                if s.obstacle_clear { 0.0 } else { -1.0 },
                s.snr_margin_db.min(0.0),
                s.separation_m.map_or(0.0, |d| (d - s.d_safe_m).min(0.0)),
                s.mean_distance_margin_m.min(0.0),
                s.objective,
            ]
        };
        let (a, b) = (shortfalls(self), shortfalls(other));
        a.iter().zip(&b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(Ordering::Equal)
    }

    /// The claim a planner reports for the combination.
    pub fn claim(&self) -> PlanClaim {
        PlanClaim {
            objective: self.objective,
            min_snr_margin_db: self.snr_margin_db,
            min_separation_m: self.separation_m,
            min_mean_distance_margin_m: self.mean_distance_margin_m,
        }
    }
}

/// Which constraints a score also checks between slots, on (13)'s straight segments (the
/// default: none, slot instants only, as the paper's (10)–(12)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Checks {
    /// (10) on segments, through `snr_low`: (4) at every instant.
    pub segment_eavesdropping: bool,
    /// (11) on segments, through the closed-form closest approach: (5) at every instant.
    pub segment_safety: bool,
}

impl Checks {
    /// (10) and (11) at every instant.
    pub const CONTINUOUS: Checks = Checks { segment_eavesdropping: true, segment_safety: true };
}

/// Scores a combination (one candidate per UAV, in team order) over slots with thresholds
/// `thresholds_db` (C at each slot, dB).
pub fn score(model: &Model, thresholds_db: &[f64], picks: &[&Candidate]) -> Score {
    score_with(model, thresholds_db, picks, &mut NoOps)
}

/// [`score`], with (10) and (11) also checked between slots as `checks` says: the margins
/// are then the smallest over slots and segments.
pub fn score_checked(model: &Model, thresholds_db: &[f64], picks: &[&Candidate], checks: Checks) -> Score {
    let mut s = score(model, thresholds_db, picks);
    let m = model.nodes.len();
    if checks.segment_eavesdropping {
        for (l, c_db) in thresholds_db.iter().enumerate() {
            for j in 0..m {
                let f: f64 = picks.iter().map(|c| c.snr_low[l * m + j]).sum(); // (3) bounded over the slot
                s.snr_margin_db = s.snr_margin_db.min(linear_to_db(f) - c_db); // (4)
            }
        }
    }
    if checks.segment_safety && picks.len() > 1 {
        let mut sep_sq = f64::INFINITY;
        for i in 0..picks.len() {
            for h in 0..i {
                sep_sq = sep_sq.min(segment_separation_sq(picks[i], picks[h])); // (5)
            }
        }
        s.separation_m = s.separation_m.map(|d| d.min(sep_sq.sqrt()));
    }
    s
}

/// The smallest squared distance between two candidates over every slot's segment (slot
/// instants included): (11) at every instant of the interval.
pub fn segment_separation_sq(a: &Candidate, b: &Candidate) -> f64 {
    let mut prev = (a.start_m, b.start_m);
    let mut best = f64::INFINITY;
    for (sa, sb) in a.states.iter().zip(&b.states) {
        let (pa, pb) = (sa.position_m, sb.position_m);
        best = best.min(crate::model::constraints::segment_min_distance_sq(&prev.0, &pa, &prev.1, &pb));
        prev = (pa, pb);
    }
    best
}

/// [`score`], counting its operations into `ops` (Table IV).
pub fn score_with<O: Ops>(model: &Model, thresholds_db: &[f64], picks: &[&Candidate], ops: &mut O) -> Score {
    let m = model.nodes.len();
    let n = picks.len() as u64;
    let pairs = n * n.saturating_sub(1) / 2;
    let slots = thresholds_db.len() as u64;
    // Per slot and node: N − 1 adds, a log10, a multiply, a subtract and a min (10);
    // per slot and pair: a squared distance (8) and a min (11); then a sqrt, N mins (12)
    // and N − 1 adds (9).
    ops.fpo(slots * (m as u64 * (n.saturating_sub(1) + 3) + pairs * 9) + n + n.saturating_sub(1));
    ops.calls(slots * m as u64 + 1);
    let mut snr_margin_db = f64::INFINITY;
    let mut sep_sq = f64::INFINITY;
    for (l, c_db) in thresholds_db.iter().enumerate() {
        for j in 0..m {
            let f: f64 = picks.iter().map(|c| c.snr[l * m + j]).sum(); // (3)
            snr_margin_db = snr_margin_db.min(linear_to_db(f) - c_db); // (10)
        }
        for i in 0..picks.len() {
            for h in 0..i {
                let d2 = distance_sq(&picks[i].states[l].position_m, &picks[h].states[l].position_m);
                sep_sq = sep_sq.min(d2); // (11)
            }
        }
    }
    Score {
        snr_margin_db,
        separation_m: (picks.len() > 1).then(|| sep_sq.sqrt()),
        mean_distance_margin_m: picks.iter().map(|c| c.mean_distance_margin_m).fold(f64::INFINITY, f64::min),
        objective: picks.iter().map(|c| c.objective).sum(), // (9)
        obstacle_clear: picks.iter().all(|c| c.obstacle_clear),
        d_safe_m: model.d_safe_m,
    }
}

/// Whether a combination meets the outage criterion the model plans for (O8), by the Chernoff
/// bound (O6) on each UAV's lowest term over each slot (`snr_low`): since the bound only falls
/// as any term grows, that covers every instant of the slot, slot instants included. True under
/// the mean criterion.
pub fn meets_outage(model: &Model, thresholds_db: &[f64], picks: &[&Candidate]) -> bool {
    let Some(limit) = model.outage else { return true };
    let m = model.nodes.len();
    let mut terms = vec![0.0; picks.len()];
    thresholds_db.iter().enumerate().all(|(l, c_db)| {
        (0..m).all(|j| {
            for (t, c) in terms.iter_mut().zip(picks) {
                *t = c.snr_low[l * m + j];
            }
            limit.meets(&terms, *c_db)
        })
    })
}

/// The plan that flies `picks`, with the given status and the combination's score as claim.
pub fn plan_of(picks: &[&Candidate], score: &Score, status: PlanStatus) -> IntervalPlan {
    IntervalPlan {
        controls: picks.iter().map(|c| c.controls.clone()).collect(),
        states: picks.iter().map(|c| c.states.clone()).collect(),
        status,
        claim: score.claim(),
        search: None,
        ingress: None,
        certification: super::Certification::None,
    }
}
