//! The per-instant metric kernel: (3), (7), (10), (11) and the distances of (12) at one instant
//! of a flown mission, computed once for the evaluator ([`crate::evaluate()`]), the
//! between-slot checks ([`crate::evaluate::continuous`]) and the per-step series ([`crate::evaluate::series`]).
//!
//! A mission of K intervals of L slots, sampled n times per slot, has instants
//! k = 0, 1, …, K·L·n at t = k·τ/n. Instant k belongs to step ⌈k/n⌉, whose threshold C
//! applies, and instant k·n is slot instant (step) k. With n = 1 the instants are the slots.
//! [`sweep`] computes every figure at every instant in order and hands each instant to a
//! visitor; [`Tally`] is the visitor that aggregates them into a run's figures.

use crate::model::channel::{db_to_linear, linear_to_db};
use crate::model::disguise::{bearing, slot_change};
use crate::model::outage::{chernoff_bound, outage_probability};
use crate::model::{Model, Point, distance, distance_sq};
use crate::scenario::{Criterion, Scenario};
use rayon::prelude::*;

/// The most violations an evaluation lists one by one (it counts them all).
pub const MAX_LISTED_VIOLATIONS: usize = 1000;

/// Every figure at one instant.
pub(crate) struct InstantFigures<'b> {
    /// Instant index k, 0..=K·L·n.
    pub k: usize,
    /// The step it belongs to, ⌈k/n⌉ (0 for k = 0).
    pub step: usize,
    /// C at that step, dB (at k = 0, the threshold of step 1).
    pub threshold_db: f64,
    /// Every UAV's position.
    pub positions: &'b [Point],
    /// 10·log10 F_j of (3), per node, dB.
    pub snr_db: &'b [f64],
    /// Each UAV's term of (3), the mean SNR of link (i, j), linear, index j·N + i (node-major,
    /// unlike `distance`): F_j is the sum of node j's N terms.
    pub link_snr: &'b [f64],
    /// The closest pair (δ_ih of (11), i, h with h < i); `None` for a lone UAV.
    pub closest: Option<(f64, usize, usize)>,
    /// d_ij, index i·M + j.
    pub distance: &'b [f64],
    /// η·|Δα_ij| + |Δd_ij| since instant k − 1, index i·M + j (0 at k = 0): (7) times the
    /// sampling step.
    pub change: &'b [f64],
    /// Under the outage criterion, P(F_j < C) per node (O5); between slots, where the Chernoff
    /// bound (O6) already shows it at most ε, that bound. Empty under the mean criterion.
    pub outage: &'b [f64],
    /// The UAV closest to (or deepest inside) an obstacle: (signed distance (O1), UAV, obstacle);
    /// `None` without obstacles.
    pub obstacle: Option<(f64, usize, usize)>,
    /// Per UAV, its smallest signed distance to any obstacle and that obstacle (empty without
    /// obstacles).
    pub clearances: &'b [(f64, usize)],
}

/// Computes every figure at instants 0..=K·L·n of `scenario`, with `position(i, k)` the
/// position of UAV i at instant k, and calls `visit` with each instant in order.
pub(crate) fn sweep(
    scenario: &Scenario,
    model: &Model,
    n: usize,
    position: impl Fn(usize, usize) -> Point,
    visit: impl FnMut(&InstantFigures<'_>),
) {
    // Enough UAV–node pairs per instant to pay for handing them to the workers.
    let large = model.uav_count() * model.nodes.len() >= PARALLEL_PAIRS;
    sweep_with(scenario, model, n, position, visit, large)
}

/// One UAV's row of [`sweep`]'s per-node changes, last bearings and distances.
type BearingRow<'a> = (&'a mut [f64], (&'a mut [(f64, f64)], &'a mut [f64]));

/// UAV–node pairs per instant from which [`sweep`] computes an instant's figures in parallel.
const PARALLEL_PAIRS: usize = 1 << 14;

/// [`sweep`], its per-node and per-UAV figures computed in parallel when `large` (the same
/// figures either way).
fn sweep_with(
    scenario: &Scenario,
    model: &Model,
    n: usize,
    position: impl Fn(usize, usize) -> Point,
    mut visit: impl FnMut(&InstantFigures<'_>),
    large: bool,
) {
    let (uavs, m) = (model.uav_count(), model.nodes.len());
    let total = scenario.mission.total_steps() * n;
    let mut positions: Vec<Point> = vec![[0.0; 3]; uavs];
    let mut snr_db = vec![0.0; m];
    let mut dist = vec![0.0; uavs * m];
    let mut change = vec![0.0; uavs * m];
    let mut prev: Vec<(f64, f64)> = vec![(0.0, 0.0); uavs * m];
    let world = &model.world;
    let moving = world.has_moving_nodes();
    let mut nodes: Vec<Point> = model.nodes.clone();
    let outage_max = scenario.eavesdropping.criterion.outage_max();
    let rician_k = scenario.channel.rician_k;
    let mut outage = vec![0.0; if outage_max.is_some() { m } else { 0 }];
    let mut link_snr = vec![0.0; m * uavs];
    let mut clearances: Vec<(f64, usize)> = Vec::new();
    let step_s = scenario.mission.slot_s / n as f64;
    for k in 0..=total {
        for (i, p) in positions.iter_mut().enumerate() {
            *p = position(i, k);
        }
        let step = k.div_ceil(n);
        let threshold_db = scenario.eavesdropping.threshold_db_at(step.max(1));
        let t_s = k as f64 * step_s;
        if moving {
            for (j, q) in nodes.iter_mut().enumerate() {
                *q = world.node_at(j, t_s, &model.nodes[j]);
            }
        }
        // Per node, independently of the others: in parallel for a large team, with the same
        // sums in the same order either way.
        let node_figures = |j: usize, terms: &mut [f64], snr_db: &mut f64, outage: Option<&mut f64>| {
            let q = &nodes[j];
            for (t, p) in terms.iter_mut().zip(&positions) {
                *t = model.budget.snr(p, q);
            }
            // Summed in UAV order, as `LinkBudget::combined` does.
            *snr_db = linear_to_db(terms.iter().sum()); // (3)
            if let (Some(max), Some(out)) = (outage_max, outage) {
                let c = db_to_linear(threshold_db);
                // (O8): exact at slots; between them the bound decides where it suffices.
                let bound = if n > 1 { chernoff_bound(terms, rician_k, c) } else { 1.0 };
                *out = if bound <= max { bound } else { outage_probability(terms, rician_k, c) };
            }
        };
        let mut outage_of: Vec<Option<&mut f64>> =
            if outage.is_empty() { (0..m).map(|_| None).collect() } else { outage.iter_mut().map(Some).collect() };
        if large {
            link_snr
                .par_chunks_mut(uavs.max(1))
                .zip(snr_db.par_iter_mut())
                .zip(outage_of.par_iter_mut())
                .enumerate()
                .for_each(|(j, ((terms, db), out))| node_figures(j, terms, db, out.as_deref_mut()));
        } else {
            for (j, ((terms, db), out)) in
                link_snr.chunks_mut(uavs.max(1)).zip(snr_db.iter_mut()).zip(outage_of.iter_mut()).enumerate()
            {
                node_figures(j, terms, db, out.as_deref_mut());
            }
        }
        drop(outage_of);
        if world.has_obstacles() {
            clearances.clear();
            clearances.extend(positions.iter().map(|p| world.clearance(p, t_s).unwrap_or((f64::INFINITY, 0))));
        }
        let obstacle = clearances
            .iter()
            .enumerate()
            .map(|(i, &(d, o))| (d, i, o))
            .fold(None, |b: Option<(f64, usize, usize)>, c| if b.is_none_or(|b| c.0 < b.0) { Some(c) } else { b });
        // The first closest pair in (i, h) order, h < i: each UAV's first closest earlier one,
        // then the first UAV with the closest of those (the sequential scan's pick, in parallel).
        let first_closest = |i: usize| -> Option<(f64, usize, usize)> {
            let mut best: Option<(f64, usize, usize)> = None;
            for h in 0..i {
                let d2 = distance_sq(&positions[i], &positions[h]);
                if best.is_none_or(|(c, _, _)| d2 < c) {
                    best = Some((d2, i, h));
                }
            }
            best
        };
        let per_uav: Vec<Option<(f64, usize, usize)>> = if large {
            (0..uavs).into_par_iter().map(first_closest).collect()
        } else {
            (0..uavs).map(first_closest).collect()
        };
        let closest = per_uav.into_iter().flatten().fold(
            None,
            |b: Option<(f64, usize, usize)>, c| {
                if b.is_none_or(|b| c.0 < b.0) { Some(c) } else { b }
            },
        );
        let bearings = |i: usize, (change, (prev, dist)): BearingRow<'_>| {
            let p = &positions[i];
            for (j, q) in nodes.iter().enumerate() {
                let next = bearing(p, q);
                change[j] = if k == 0 { 0.0 } else { slot_change(model.eta, prev[j], next) }; // (7)
                prev[j] = next;
                dist[j] = next.1;
            }
        };
        let rows = m.max(1);
        if large {
            change
                .par_chunks_mut(rows)
                .zip(prev.par_chunks_mut(rows).zip(dist.par_chunks_mut(rows)))
                .enumerate()
                .for_each(|(i, row)| bearings(i, row));
        } else {
            for (i, row) in change.chunks_mut(rows).zip(prev.chunks_mut(rows).zip(dist.chunks_mut(rows))).enumerate() {
                bearings(i, row);
            }
        }
        visit(&InstantFigures {
            k,
            step,
            threshold_db,
            positions: &positions,
            snr_db: &snr_db,
            link_snr: &link_snr,
            closest: closest.map(|(d2, i, h)| (d2.sqrt(), i, h)), // (11)
            distance: &dist,
            change: &change,
            outage: &outage,
            obstacle,
            clearances: &clearances,
        });
    }
}

/// One constraint broken at one place, as the evaluator names it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Violation {
    /// (10) (or (4) between slots): F_j < C at an instant.
    Eavesdropping {
        /// The step (slot) it belongs to.
        step: usize,
        /// Instant index (equal to `step` at one sample per slot).
        instant: usize,
        /// Node index.
        node: usize,
        /// 10·log10 F_j − C, dB (negative).
        margin_db: f64,
    },
    /// (11) (or (5) between slots): two UAVs closer than d_safe at an instant.
    Safety {
        /// The step (slot) it belongs to.
        step: usize,
        /// Instant index.
        instant: usize,
        /// The pair (i, h), h < i.
        uavs: (usize, usize),
        /// δ_ih − d_safe, m (negative).
        margin_m: f64,
    },
    /// (12) (or (6) between slots): an interval's mean distance below D_i.
    MeanDistance {
        /// The 0-based interval.
        interval: usize,
        /// UAV index.
        uav: usize,
        /// Node index.
        node: usize,
        /// mean d_ij − D_i, m (negative).
        margin_m: f64,
    },
    /// A recorded step that is not a move of (13).
    Dynamics {
        /// The step (the move from step − 1 to step).
        step: usize,
        /// UAV index.
        uav: usize,
        /// Distance from the nearest position (13) allows, m.
        position_error_m: f64,
        /// Distance from the nearest heading change (13) allows, rad.
        turn_error_rad: f64,
        /// The altitude is outside [Z_min, Z_max].
        outside_band: bool,
    },
    /// Under the outage criterion: P(F_j < C) > ε at an instant (O8).
    Outage {
        /// The step (slot) it belongs to.
        step: usize,
        /// Instant index.
        instant: usize,
        /// Node index.
        node: usize,
        /// P(F_j < C) (between slots, where only the bound was needed, the bound).
        probability: f64,
    },
    /// A UAV strictly inside an obstacle at an instant (O1).
    Obstacle {
        /// The step (slot) it belongs to.
        step: usize,
        /// Instant index.
        instant: usize,
        /// UAV index.
        uav: usize,
        /// Obstacle index.
        obstacle: usize,
        /// Its signed distance to the obstacle, m (negative: minus the depth).
        clearance_m: f64,
    },
    /// Step 0 is not the scenario's start state.
    Start {
        /// UAV index.
        uav: usize,
        /// Distance from the scenario's start position, m.
        position_error_m: f64,
        /// |wrapped heading difference|, rad.
        heading_error_rad: f64,
    },
}

/// How many times each constraint broke.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ViolationCounts {
    /// Instants (steps at one sample per slot) at which some node has F_j < C.
    pub eavesdropping: usize,
    /// Instants at which some pair is closer than d_safe.
    pub safety: usize,
    /// (interval, UAV, node) triples whose mean distance is below D_i.
    pub mean_distance: usize,
    /// UAV-steps that are not moves of (13) (slot evaluation only).
    pub dynamics: usize,
    /// UAVs whose step 0 is not the scenario's start (slot evaluation only).
    pub start: usize,
    /// Instants at which some UAV is strictly inside an obstacle.
    pub obstacle: usize,
}

impl ViolationCounts {
    /// The sum of all counts: 0 for a healthy run.
    pub fn total(&self) -> usize {
        self.eavesdropping + self.safety + self.mean_distance + self.dynamics + self.start + self.obstacle
    }
}

/// Per-interval figures accumulated by [`Tally`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct IntervalTally {
    /// Σ (9) terms: change / D_i, over the interval's instants, UAVs and nodes.
    pub objective: f64,
    /// min 10·log10 F_j − C over its instants and nodes, dB.
    pub min_snr_margin_db: f64,
    /// min δ_ih over its instants, m.
    pub min_separation_m: Option<f64>,
    /// min over UAVs and nodes of (mean d_ij − D_i), m.
    pub min_mean_distance_margin_m: f64,
    /// Instants at which (10) holds for every node.
    pub eavesdropping_instants: usize,
    /// Instants at which some UAV is inside an obstacle.
    pub obstacle_instants: usize,
}

/// Aggregates [`sweep`]'s instants t > 0 into a run's figures.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Tally {
    per_interval: usize,
    per_slot: usize,
    m: usize,
    d_safe_m: f64,
    mean_distance_min_m: Vec<f64>,
    /// Instants with t > 0 seen.
    pub instants: usize,
    /// Instants at which every node has F_j ≥ C.
    pub eavesdropping_instants: usize,
    /// Σ change over instants, UAVs and nodes (divide by the step and the count for D).
    pub change_sum: f64,
    /// Per UAV: Σ change over instants and nodes.
    pub uav_change: Vec<f64>,
    /// Per node: instants with F_j ≥ C.
    pub node_ok: Vec<usize>,
    /// Per node: min 10·log10 F_j − C, dB.
    pub node_min_margin_db: Vec<f64>,
    /// Per UAV: min over intervals and nodes of (mean d_ij − D_i), m.
    pub uav_mean_distance_margin_m: Vec<f64>,
    /// Per (interval, i·M + j): the mean of d_ij over the interval's instants, m.
    pub interval_mean_distance_m: Vec<Vec<f64>>,
    /// Per interval.
    pub intervals: Vec<IntervalTally>,
    /// How many times each constraint broke.
    pub counts: ViolationCounts,
    /// The first [`MAX_LISTED_VIOLATIONS`] violations, in order.
    pub violations: Vec<Violation>,
    /// The first instant at which every node has F_j ≥ C.
    pub first_eavesdropping_instant: Option<usize>,
    /// The last instant at which some node has F_j < C.
    pub last_lapse_instant: Option<usize>,
    /// min over instants, UAVs and obstacles of the signed distance (O1), m; `None` without
    /// obstacles.
    pub min_obstacle_clearance_m: Option<f64>,
    /// Under the outage criterion, per node: the largest P(F_j < C) over instants.
    pub node_max_outage: Vec<f64>,
    /// Under the outage criterion at one sample per slot: P(F_j < C) at steps 1..=K·L, index
    /// (step − 1)·M + j.
    pub outage_series: Vec<f64>,
    /// Σ over slot instants of UAV i's share of F_j ([`add_shares`]), index j·N + i.
    pub share_sums: Vec<f64>,
    criterion: Criterion,
    sums: Vec<f64>,
}

impl Tally {
    /// An empty tally for `n` samples per slot.
    pub fn new(scenario: &Scenario, model: &Model, n: usize) -> Self {
        let (uavs, m) = (model.uav_count(), model.nodes.len());
        Self {
            per_interval: scenario.mission.slots * n,
            per_slot: n,
            m,
            d_safe_m: model.d_safe_m,
            mean_distance_min_m: model.mean_distance_min_m.clone(),
            instants: 0,
            eavesdropping_instants: 0,
            change_sum: 0.0,
            uav_change: vec![0.0; uavs],
            node_ok: vec![0; m],
            node_min_margin_db: vec![f64::INFINITY; m],
            uav_mean_distance_margin_m: vec![f64::INFINITY; uavs],
            interval_mean_distance_m: Vec::with_capacity(scenario.mission.intervals),
            intervals: Vec::with_capacity(scenario.mission.intervals),
            counts: ViolationCounts::default(),
            violations: Vec::new(),
            first_eavesdropping_instant: None,
            last_lapse_instant: None,
            min_obstacle_clearance_m: None,
            node_max_outage: vec![0.0; m],
            outage_series: Vec::new(),
            criterion: scenario.eavesdropping.criterion,
            sums: vec![0.0; uavs * m],
            share_sums: vec![0.0; m * uavs],
        }
    }

    fn list(&mut self, v: Violation) {
        if self.violations.len() < MAX_LISTED_VIOLATIONS {
            self.violations.push(v);
        }
    }

    /// Adds a violation found outside the sweep (dynamics, start).
    pub fn add(&mut self, v: Violation) {
        match v {
            Violation::Dynamics { .. } => self.counts.dynamics += 1,
            Violation::Start { .. } => self.counts.start += 1,
            Violation::Eavesdropping { .. }
            | Violation::Safety { .. }
            | Violation::MeanDistance { .. }
            | Violation::Outage { .. }
            | Violation::Obstacle { .. } => {}
        }
        self.list(v);
    }

    /// Takes one instant of [`sweep`] (instant 0 is the start and is skipped).
    pub fn visit(&mut self, at: &InstantFigures<'_>) {
        if at.k == 0 {
            return;
        }
        let m = self.m;
        if (at.k - 1).is_multiple_of(self.per_interval) {
            self.intervals.push(IntervalTally {
                objective: 0.0,
                min_snr_margin_db: f64::INFINITY,
                min_separation_m: None,
                min_mean_distance_margin_m: f64::INFINITY,
                eavesdropping_instants: 0,
                obstacle_instants: 0,
            });
        }
        self.instants += 1;
        let mut all_ok = true;
        let mut broken = Vec::new();
        {
            let iv = self.intervals.last_mut().expect("pushed above");
            for (j, s) in at.snr_db.iter().enumerate() {
                let margin = s - at.threshold_db; // (10)
                self.node_min_margin_db[j] = self.node_min_margin_db[j].min(margin);
                iv.min_snr_margin_db = iv.min_snr_margin_db.min(margin);
                let ok = match self.criterion {
                    Criterion::Outage { max } => {
                        let p = at.outage[j];
                        self.node_max_outage[j] = self.node_max_outage[j].max(p);
                        if p > max {
                            broken.push(Violation::Outage { step: at.step, instant: at.k, node: j, probability: p });
                        }
                        p <= max // (O8)
                    }
                    _ => {
                        if margin < 0.0 {
                            broken.push(Violation::Eavesdropping {
                                step: at.step,
                                instant: at.k,
                                node: j,
                                margin_db: margin,
                            });
                        }
                        margin >= 0.0
                    }
                };
                if ok {
                    self.node_ok[j] += 1;
                } else {
                    all_ok = false;
                }
            }
            if let Some((d, _, _)) = at.obstacle {
                self.min_obstacle_clearance_m = Some(self.min_obstacle_clearance_m.map_or(d, |c: f64| c.min(d)));
                if d < 0.0 {
                    iv.obstacle_instants += 1;
                }
            }
            if all_ok {
                self.eavesdropping_instants += 1;
                iv.eavesdropping_instants += 1;
            }
            if let Some((d, _, _)) = at.closest {
                iv.min_separation_m = Some(iv.min_separation_m.map_or(d, |s: f64| s.min(d))); // (11)
            }
            for (ij, c) in at.change.iter().enumerate() {
                iv.objective += c / self.mean_distance_min_m[ij / m]; // (9)
                self.uav_change[ij / m] += c;
                self.change_sum += c;
                self.sums[ij] += at.distance[ij];
            }
        }
        if all_ok {
            self.first_eavesdropping_instant.get_or_insert(at.k);
        } else {
            self.counts.eavesdropping += 1;
            self.last_lapse_instant = Some(at.k);
        }
        if at.closest.is_some_and(|(d, _, _)| d < self.d_safe_m) {
            self.counts.safety += 1;
            let p = at.positions;
            for i in 0..p.len() {
                for h in 0..i {
                    let d = distance(&p[i], &p[h]);
                    if d < self.d_safe_m {
                        broken.push(Violation::Safety {
                            step: at.step,
                            instant: at.k,
                            uavs: (i, h),
                            margin_m: d - self.d_safe_m,
                        });
                    }
                }
            }
        }
        if at.obstacle.is_some_and(|(d, _, _)| d < 0.0) {
            self.counts.obstacle += 1;
            for (uav, &(d, obstacle)) in at.clearances.iter().enumerate() {
                if d < 0.0 {
                    broken.push(Violation::Obstacle { step: at.step, instant: at.k, uav, obstacle, clearance_m: d });
                }
            }
        }
        let uavs = at.positions.len();
        if at.k.is_multiple_of(self.per_slot) && uavs > 0 {
            for (terms, sums) in at.link_snr.chunks_exact(uavs).zip(self.share_sums.chunks_exact_mut(uavs)) {
                add_shares(terms, sums); // (3)
            }
        }
        if !at.outage.is_empty() && self.per_slot == 1 {
            self.outage_series.extend_from_slice(at.outage);
        }
        for v in broken {
            self.list(v);
        }
        if at.k.is_multiple_of(self.per_interval) {
            self.close_interval();
        }
    }

    /// (12) (or (6)) at the end of an interval.
    fn close_interval(&mut self) {
        let k = self.intervals.len() - 1;
        let count = self.per_interval as f64;
        let means: Vec<f64> = self.sums.iter().map(|s| s / count).collect();
        let mut worst = f64::INFINITY;
        for (ij, mean) in means.iter().enumerate() {
            let (i, j) = (ij / self.m, ij % self.m);
            let margin = mean - self.mean_distance_min_m[i]; // (12)
            worst = worst.min(margin);
            self.uav_mean_distance_margin_m[i] = self.uav_mean_distance_margin_m[i].min(margin);
            if margin < 0.0 {
                self.counts.mean_distance += 1;
                self.list(Violation::MeanDistance { interval: k, uav: i, node: j, margin_m: margin });
            }
        }
        self.intervals[k].min_mean_distance_margin_m = worst;
        self.interval_mean_distance_m.push(means);
        self.sums.iter_mut().for_each(|s| *s = 0.0);
    }

    /// Whether interval `k` meets (10), (11) and (12) at every instant.
    pub fn interval_feasible(&self, k: usize) -> bool {
        let iv = &self.intervals[k];
        iv.eavesdropping_instants == self.per_interval
            && iv.min_separation_m.is_none_or(|d| d >= self.d_safe_m)
            && iv.min_mean_distance_margin_m >= 0.0
            && iv.obstacle_instants == 0
    }

    /// min over instants and nodes of 10·log10 F_j − C, dB.
    pub fn min_snr_margin_db(&self) -> f64 {
        self.node_min_margin_db.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// min over instants and pairs of δ_ih, m; `None` for a lone UAV.
    pub fn min_separation_m(&self) -> Option<f64> {
        self.intervals.iter().filter_map(|iv| iv.min_separation_m).reduce(f64::min)
    }

    /// min over intervals, UAVs and nodes of (mean d_ij − D_i), m.
    pub fn min_mean_distance_margin_m(&self) -> f64 {
        self.uav_mean_distance_margin_m.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// Adds to `sums[i]` UAV i's share of one node's combined SNR F_j of (3): its term over their
/// sum, `terms[i] / Σ terms`. The shares lie in [0, 1] and add up to 1. When some terms are
/// infinite (a UAV at the node), those share 1 equally; when every term is 0, all N share it.
pub(crate) fn add_shares(terms: &[f64], sums: &mut [f64]) {
    let total: f64 = terms.iter().sum(); // (3)
    if total.is_finite() && total > 0.0 {
        for (s, t) in sums.iter_mut().zip(terms) {
            *s += (t / total).clamp(0.0, 1.0);
        }
    } else {
        let infinite = terms.iter().filter(|t| t.is_infinite()).count();
        let (count, pick): (usize, fn(f64) -> bool) =
            if infinite > 0 { (infinite, f64::is_infinite) } else { (terms.len(), |_| true) };
        for (s, &t) in sums.iter_mut().zip(terms) {
            if pick(t) {
                *s += 1.0 / count as f64;
            }
        }
    }
}

/// Tallies the instants of `position` at `n` samples per slot.
pub(crate) fn tally(scenario: &Scenario, model: &Model, n: usize, position: impl Fn(usize, usize) -> Point) -> Tally {
    let mut t = Tally::new(scenario, model, n);
    sweep(scenario, model, n, position, |at| t.visit(at));
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_team_s_instants_in_parallel_are_the_sequential_ones() {
        // 130 UAVs over 130 nodes (above the parallel threshold), each flying its own straight
        // line, under both criteria.
        let base = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let mut s = crate::experiment::generate::variant(&base, Some(130), Some(130)).unwrap();
        s.mission.intervals = 1;
        s.mission.slots = 4;
        const { assert!(130 * 130 >= PARALLEL_PAIRS) };
        let fly = |i: usize, k: usize| {
            let p = s.uavs[i].start.position_m;
            let (t, a) = (k as f64 * 0.25, 0.7 * i as f64);
            [p[0] + 25.0 * t * a.cos(), p[1] + 25.0 * t * a.sin(), p[2] + t]
        };
        for criterion in [Criterion::Mean, Criterion::Outage { max: 0.05 }] {
            s.eavesdropping.criterion = criterion;
            let model = Model::new(&s);
            let tally = |large: bool| {
                let mut t = Tally::new(&s, &model, 4);
                sweep_with(&s, &model, 4, fly, |at| t.visit(at), large);
                t
            };
            let (parallel, sequential) = (tally(true), tally(false));
            assert_eq!(parallel, sequential, "{criterion:?}");
            assert!(parallel.min_separation_m().is_some_and(|d| d > 0.0));
        }
    }
}
