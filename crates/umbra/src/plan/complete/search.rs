//! The depth-first branch-and-bound of `complete` over every control sequence of an
//! interval: slot-major levels, children best bound first, (10)–(12) checked as UAVs are
//! placed.

use super::bounds::{BOUND_SLACK, UavConst, relaxed_tie};
use crate::model::channel::{db_to_linear, linear_to_db};
use crate::model::constraints::segment_min_distance_sq;
use crate::model::disguise::{bearing, slot_change};
use crate::model::dynamics::{Choice, Control, Kinematics, UavState};
use crate::model::loiter::Loiter;
use crate::model::{Model, Point};
use std::time::Instant;

/// Expansions between two looks at the clock when `budget_s` is set.
const CLOCK_EVERY: u64 = 64;
/// Expansions between two reports of progress.
const REPORT_EVERY: u64 = 1 << 14;

/// Which constraints a search enforces, and whether it maximises (9) or stops at the first
/// plan that meets them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Rules {
    pub(super) eavesdropping: bool,
    pub(super) safety: bool,
    pub(super) mean_distance: bool,
    pub(super) maximise: bool,
}

impl Rules {
    /// The planner's problem: (9) subject to (10), (11) and (12).
    pub(super) const ALL: Rules = Rules { eavesdropping: true, safety: true, mean_distance: true, maximise: true };
}

/// How a search ended.
#[derive(Clone, Debug)]
pub(super) struct Outcome {
    /// The best plan found (level-major controls), if any beat the starting incumbent.
    pub(super) best: Option<Vec<Control>>,
    /// The search space was exhausted (or, for a feasibility search, a plan was found).
    pub(super) complete: bool,
    /// When stopped early: the largest bound over the subtrees not yet explored.
    pub(super) open_bound: f64,
    /// Nodes expanded.
    pub(super) nodes: u64,
    /// With a terminal certificate: the loiter turn of each UAV's certified circle in `best`.
    pub(super) turns: Option<Vec<Choice>>,
    /// The value of `best`, or the starting incumbent's when nothing beat it.
    pub(super) value: f64,
}

/// Per-node buffers reused by every expansion.
#[derive(Clone, Debug, Default)]
pub(super) struct Scratch {
    /// Σd of the UAV being placed, per node, after its new slot.
    pub(super) dsum: Vec<f64>,
    /// Largest distance to each node after the next move.
    pub(super) e1: Vec<f64>,
    /// Distances to each node for one climb.
    pub(super) d: Vec<f64>,
    /// Worst-case SNR of one terminal circle at each node (certified search).
    pub(super) circle_snr: Vec<f64>,
}

/// One child of a node: a control of the UAV placed at this level.
#[derive(Clone, Copy, Debug)]
struct Kid {
    /// Upper bound on (9) of every plan below this child.
    ub: f64,
    /// The order children are tried in, best first: `ub` without the relaxations' caps
    /// (`with_own_bounds`), which would flatten the ordering the bounds give.
    guide: f64,
    /// The placed UAV's remaining bound after the child.
    b: f64,
    /// Index of the child's climb in the level's climb data.
    climb: u8,
    control: Control,
    heading: f64,
    /// The turn of the terminal loiter circle (certified search, last slot), else `Zero`.
    loiter: Choice,
}

const NO_KID: Kid =
    Kid { ub: 0.0, guide: 0.0, b: 0.0, climb: 0, control: Control::STRAIGHT, heading: 0.0, loiter: Choice::Zero };

/// Children per node: 9 controls, times 2 loiter turns at the last slot of a certified search.
const MAX_KIDS: usize = 18;

/// A node's children, best guide first, and the next one to try.
#[derive(Clone, Copy, Debug)]
struct Frame {
    kids: [Kid; MAX_KIDS],
    len: u8,
    next: u8,
}

impl Frame {
    const EMPTY: Frame = Frame { kids: [NO_KID; MAX_KIDS], len: 0, next: 0 };

    /// The largest bound of the children not tried yet.
    fn open(&self) -> f64 {
        self.kids[self.next as usize..self.len as usize].iter().map(|k| k.ub).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The depth-first branch-and-bound over one interval. Level λ = l·N + i places UAV i's
/// control of slot l + 1; per-level data live in flat vectors indexed by λ (and node j).
pub(super) struct ControlSearch<'m> {
    pub(super) m: &'m Model,
    /// Model indices of the UAVs searched, in team order.
    pub(super) team: Vec<usize>,
    start: Vec<UavState>,
    pub(super) rules: Rules,
    pub(super) uav: Vec<UavConst>,
    pub(super) slots: usize,
    /// C per slot and node (index l·M + j), dB: the same for every node, except in a
    /// relaxation ([`ControlSearch::with_node_thresholds`]).
    thr_db: Vec<f64>,
    /// Per slot and node, the farthest a lone UAV can be from the node and still meet (10)
    /// (∞ otherwise).
    pub(super) cap: Vec<f64>,
    /// `cap_after[l·M + j]`: the largest of `cap` over slots l.. at node j.
    pub(super) cap_after: Vec<f64>,
    /// C per slot and node as a linear ratio, lowered a little: an SNR below it surely breaks (10).
    pub(super) thr_lin_low: Vec<f64>,
    /// Per UAV, an upper bound on its own (9) in every plan the search accepts (∞ unless set by
    /// [`ControlSearch::with_own_bounds`]).
    own_bound: Vec<f64>,
    /// An upper bound on (9) of every plan the search accepts, from a Lagrangian relaxation
    /// (∞ unless set by [`ControlSearch::with_team_bound`]).
    team_bound: f64,
    /// A lone UAV's search with (10) priced into its objective (`relaxation.rs`): Lagrange
    /// multipliers per slot and node on its term of (3) (empty: none), and per node on its
    /// circle's worst-case term.
    pub(super) prices: Vec<f64>,
    pub(super) circle_prices: Vec<f64>,
    /// (α, d) of each UAV at its start, per node.
    root_bear: Vec<(f64, f64)>,
    /// Each UAV's remaining bound at the start.
    root_b: Vec<f64>,

    // Per level: the state reached, the control, (9) so far, the placed UAV's bound.
    pub(super) lv_state: Vec<UavState>,
    lv_control: Vec<Control>,
    lv_obj: Vec<f64>,
    lv_b: Vec<f64>,
    /// The placed UAV's own (9) after the level.
    lv_own: Vec<f64>,
    // Per level and node: bearing and Σd of the placed UAV, partial F_j of the slot, and
    // Σ over the UAVs still to place in the slot of their largest possible SNR.
    lv_bear: Vec<(f64, f64)>,
    lv_dsum: Vec<f64>,
    lv_f: Vec<f64>,
    pub(super) lv_rest: Vec<f64>,
    // Per level and climb (3): the position, and per node its bearing and SNR.
    cd_pos: Vec<Point>,
    cd_bear: Vec<(f64, f64)>,
    cd_snr: Vec<f64>,
    cd_gain: Vec<f64>,
    frames: Vec<Frame>,
    /// The terminal certificate, when the search must end on certified circles (`certified.rs`).
    pub(super) cert: Option<super::certified::Terminal>,
    // Per level at the last slot (certified search): the placed UAV's circle and sagitta, and
    // per node the circles' worst-case SNR summed over the UAVs placed so far.
    pub(super) lv_circle: Vec<Option<(Loiter, f64)>>,
    pub(super) lv_cf: Vec<f64>,

    pub(super) scratch: Scratch,
    max_snr: Vec<f64>,

    best_value: f64,
    best: Option<Vec<Control>>,
    best_turns: Option<Vec<Choice>>,
    nodes: u64,
    /// Told the expansions so far against the budget, every [`REPORT_EVERY`].
    progress: crate::plan::PlanProgress,
    /// Expansions done before this search in the same interval, and the interval's budget
    /// (None: this search's own), for the reports of progress.
    progress_base: u64,
    progress_total: Option<u64>,
    found: bool,
}

impl<'m> ControlSearch<'m> {
    pub(super) fn new(m: &'m Model, team: &[usize], start: &[UavState], thresholds: &[f64], rules: Rules) -> Self {
        let band = |k: &Kinematics| k.airspace.z_max_m - k.airspace.z_min_m >= k.climb_m;
        let uav: Vec<UavConst> = team
            .iter()
            .map(|&i| {
                let kin = m.kinematics[i];
                let w = if band(&kin) { kin.climb_m } else { 0.0 };
                let d_min = m.mean_distance_min_m[i];
                let (turn_sin, turn_cos) = kin.turn_rad.sin_cos();
                UavConst {
                    kin,
                    v: kin.step_m,
                    w,
                    s: (kin.step_m * kin.step_m + w * w).sqrt(),
                    inv_d: 1.0 / d_min,
                    d_min,
                    turn_cos,
                    turn_sin,
                }
            })
            .collect();
        let slots = m.slots;
        let mm = m.nodes.len();
        let thr_db: Vec<f64> =
            (0..slots * mm).map(|k| thresholds.get(k / mm.max(1)).copied().unwrap_or(f64::NEG_INFINITY)).collect();
        let root_bear = start.iter().flat_map(|s| m.nodes.iter().map(move |q| bearing(&s.position_m, q))).collect();
        let n = team.len();
        let levels = n * slots;
        let mut s = Self {
            m,
            team: team.to_vec(),
            start: start.to_vec(),
            rules,
            uav,
            slots,
            thr_db: Vec::new(),
            cap: Vec::new(),
            cap_after: Vec::new(),
            thr_lin_low: Vec::new(),
            own_bound: vec![f64::INFINITY; n],
            team_bound: f64::INFINITY,
            prices: Vec::new(),
            circle_prices: Vec::new(),
            root_bear,
            root_b: vec![0.0; n],
            lv_state: Vec::new(),
            lv_control: Vec::new(),
            lv_obj: Vec::new(),
            lv_b: Vec::new(),
            lv_own: Vec::new(),
            lv_bear: Vec::new(),
            lv_dsum: Vec::new(),
            lv_f: Vec::new(),
            lv_rest: Vec::new(),
            cd_pos: Vec::new(),
            cd_bear: Vec::new(),
            cd_snr: Vec::new(),
            cd_gain: Vec::new(),
            frames: Vec::new(),
            cert: None,
            lv_circle: Vec::new(),
            lv_cf: Vec::new(),
            scratch: Scratch { dsum: vec![0.0; mm], e1: vec![0.0; mm], d: vec![0.0; mm], circle_snr: vec![0.0; mm] },
            max_snr: vec![0.0; n * mm],
            best_value: f64::NEG_INFINITY,
            best: None,
            best_turns: None,
            progress: crate::plan::PlanProgress::default(),
            progress_base: 0,
            progress_total: None,
            nodes: 0,
            found: false,
        };
        s.set_thresholds(thr_db);
        // Small problems get everything up front; deep ones grow as the search descends.
        s.reserve(levels.min(1 << 16));
        s
    }

    /// Sets C per slot and node (index l·M + j, dB) and what is derived from it.
    fn set_thresholds(&mut self, thr_db: Vec<f64>) {
        let mm = self.m.nodes.len();
        let alone = self.team.len() == 1 && self.rules.eavesdropping;
        // (10) for a lone UAV: 10·log10(snr(d)) ≥ C holds only for d ≤ range_m(C).
        let cap: Vec<f64> = thr_db
            .iter()
            .map(|&c| if alone { self.m.budget.range_m(c) * (1.0 + BOUND_SLACK) + 1e-9 } else { f64::INFINITY })
            .collect();
        let mut cap_after = cap.clone();
        for k in (0..cap_after.len().saturating_sub(mm)).rev() {
            cap_after[k] = cap_after[k].max(cap_after[k + mm]);
        }
        self.thr_lin_low = thr_db.iter().map(|&c| db_to_linear(c) * (1.0 - BOUND_SLACK)).collect();
        self.thr_db = thr_db;
        self.cap = cap;
        self.cap_after = cap_after;
    }

    /// The search with (10) replaced by a threshold per slot and node (index l·M + j, dB): a
    /// relaxation's own share of (10) (`relaxation.rs`).
    pub(super) fn with_node_thresholds(mut self, thr_db: Vec<f64>) -> Self {
        self.set_thresholds(thr_db);
        self
    }

    /// The search told that no plan it accepts has more (9) than `bound`.
    pub(super) fn with_team_bound(mut self, bound: f64) -> Self {
        self.team_bound = bound;
        self
    }

    /// A lone UAV's search that maximises its (9) plus `prices[l·M + j]` times its term of (3)
    /// at node j in slot l + 1, plus `circle_prices[j]` times its terminal circle's worst-case
    /// term (a certified search); the bounds price both.
    pub(super) fn with_prices(mut self, prices: Vec<f64>, circle_prices: Vec<f64>) -> Self {
        debug_assert_eq!(self.team.len(), 1, "prices are for a lone UAV's relaxation");
        self.prices = prices;
        self.circle_prices = circle_prices;
        self
    }

    /// The search told that no plan it accepts gives UAV k more than `bounds[k]` of (9) (the
    /// per-UAV relaxations of `relaxation.rs`): each UAV's remaining bound is capped by what its
    /// own bound leaves.
    pub(super) fn with_own_bounds(mut self, bounds: &[f64]) -> Self {
        for (own, &b) in self.own_bound.iter_mut().zip(bounds) {
            *own = b;
        }
        self
    }

    fn levels(&self) -> usize {
        self.team.len() * self.slots
    }

    /// Makes room for levels 0..count.
    fn reserve(&mut self, count: usize) {
        if self.frames.len() >= count {
            return;
        }
        let mm = self.m.nodes.len();
        let st = UavState { position_m: [0.0; 3], heading_rad: 0.0 };
        self.lv_state.resize(count, st);
        self.lv_control.resize(count, Control::STRAIGHT);
        self.lv_obj.resize(count, 0.0);
        self.lv_b.resize(count, 0.0);
        self.lv_own.resize(count, 0.0);
        self.lv_bear.resize(count * mm, (0.0, 0.0));
        self.lv_dsum.resize(count * mm, 0.0);
        self.lv_f.resize(count * mm, 0.0);
        self.lv_rest.resize(count * mm, 0.0);
        self.cd_pos.resize(count * 3, [0.0; 3]);
        self.cd_bear.resize(count * 3 * mm, (0.0, 0.0));
        self.cd_snr.resize(count * 3 * mm, 0.0);
        self.cd_gain.resize(count * 3, 0.0);
        self.frames.resize(count, Frame::EMPTY);
        self.lv_circle.resize(count, None);
        self.lv_cf.resize(count * mm, 0.0);
    }

    /// The search, reporting to `progress` after `base` expansions of the interval's `total`.
    pub(super) fn with_progress_after(mut self, progress: crate::plan::PlanProgress, base: u64, total: u64) -> Self {
        self.progress = progress;
        self.progress_base = base;
        self.progress_total = Some(total);
        self
    }

    /// Runs the search from an incumbent value; stops after `budget` expansions or at `deadline`.
    pub(super) fn run(&mut self, incumbent: f64, budget: u64, deadline: Option<Instant>) -> Outcome {
        self.best_value = incumbent;
        let n = self.team.len();
        let mm = self.m.nodes.len();
        let zeros = vec![0.0; mm];
        let mut root_ub: f64 = 0.0;
        for k in 0..n {
            let st = self.start[k];
            let mut sc = std::mem::take(&mut self.scratch);
            let b = self.bound_uav(k, &st, &self.root_bear[k * mm..(k + 1) * mm], &zeros, 0, &mut sc);
            self.scratch = sc;
            match b {
                Some(b) => {
                    let b = b.min(self.own_bound[k]);
                    self.root_b[k] = b;
                    root_ub += b;
                }
                // Some UAV cannot meet (12) (or a lone UAV (10)) whatever it does.
                None => return self.outcome(true, f64::NEG_INFINITY),
            }
        }
        root_ub = root_ub.min(self.team_bound);
        let relaxed = self.team_bound.is_finite() || self.own_bound.iter().all(|b| b.is_finite());
        let tie = if relaxed && self.best_value.is_finite() { relaxed_tie(self.best_value, n) } else { 0.0 };
        if self.levels() == 0 || (self.rules.maximise && root_ub <= self.best_value + tie) {
            return self.outcome(true, f64::NEG_INFINITY);
        }
        let out_of_budget = |nodes: u64| {
            nodes >= budget || (nodes.is_multiple_of(CLOCK_EVERY) && deadline.is_some_and(|d| Instant::now() >= d))
        };
        if budget == 0 {
            return self.outcome(false, root_ub);
        }
        self.nodes = 1;
        self.expand(0);
        if self.found {
            return self.outcome(true, f64::NEG_INFINITY);
        }
        let mut d = 0usize;
        loop {
            let kid = {
                let best = self.best_value;
                let maximise = self.rules.maximise;
                let f = &mut self.frames[d];
                let mut pick = None;
                while f.next < f.len {
                    let k = f.kids[f.next as usize];
                    f.next += 1;
                    // A child whose bound cannot beat the incumbent is skipped; sorted by guide,
                    // a later one may still have a higher bound.
                    if !maximise || k.ub > best {
                        pick = Some(k);
                        break;
                    }
                }
                pick
            };
            let Some(kid) = kid else {
                if d == 0 {
                    return self.outcome(true, f64::NEG_INFINITY);
                }
                d -= 1;
                continue;
            };
            self.assign(d, &kid);
            if out_of_budget(self.nodes) {
                let open = self.frames[..=d].iter().map(Frame::open).fold(kid.ub, f64::max);
                return self.outcome(false, open);
            }
            self.nodes += 1;
            if self.nodes.is_multiple_of(REPORT_EVERY) {
                self.progress.report(self.progress_base + self.nodes, self.progress_total.unwrap_or(budget));
            }
            self.expand(d + 1);
            if self.found {
                return self.outcome(true, f64::NEG_INFINITY);
            }
            d += 1;
        }
    }

    fn outcome(&mut self, complete: bool, open_bound: f64) -> Outcome {
        Outcome {
            best: self.best.take(),
            complete,
            open_bound: open_bound.min(self.team_bound),
            nodes: self.nodes,
            turns: self.best_turns.take(),
            value: self.best_value,
        }
    }

    /// UAV k's state before level λ, and the level that holds its data (None: the start).
    fn before(&self, lambda: usize) -> (UavState, Option<usize>) {
        let n = self.team.len();
        if lambda < n { (self.start[lambda], None) } else { (self.lv_state[lambda - n], Some(lambda - n)) }
    }

    /// Writes child `kid` of level λ into the path.
    fn assign(&mut self, lambda: usize, kid: &Kid) {
        let n = self.team.len();
        let mm = self.m.nodes.len();
        let i = lambda % n;
        let (_, prev) = self.before(lambda);
        let c = kid.climb as usize;
        self.lv_state[lambda] = UavState { position_m: self.cd_pos[lambda * 3 + c], heading_rad: kid.heading };
        self.lv_control[lambda] = kid.control;
        self.lv_obj[lambda] = if lambda == 0 { 0.0 } else { self.lv_obj[lambda - 1] } + self.cd_gain[lambda * 3 + c];
        self.lv_b[lambda] = kid.b;
        self.lv_own[lambda] = prev.map_or(0.0, |p| self.lv_own[p]) + self.cd_gain[lambda * 3 + c];
        for j in 0..mm {
            let bear = self.cd_bear[(lambda * 3 + c) * mm + j];
            let snr = self.cd_snr[(lambda * 3 + c) * mm + j];
            self.lv_bear[lambda * mm + j] = bear;
            let prev_sum = prev.map_or(0.0, |p| self.lv_dsum[p * mm + j]);
            self.lv_dsum[lambda * mm + j] = prev_sum + bear.1;
            let f = if i > 0 { self.lv_f[(lambda - 1) * mm + j] } else { 0.0 };
            self.lv_f[lambda * mm + j] = f + snr; // (3)
        }
        if kid.loiter != Choice::Zero {
            self.assign_circle(lambda, kid.loiter);
        }
    }

    /// Generates the children of the node at level λ (the path holds levels 0..λ); at the last
    /// level, evaluates them as complete plans instead.
    fn expand(&mut self, lambda: usize) {
        let mut sc = std::mem::take(&mut self.scratch);
        self.expand_with(lambda, &mut sc);
        self.scratch = sc;
    }

    fn expand_with(&mut self, lambda: usize, sc: &mut Scratch) {
        if lambda + 1 > self.frames.len() {
            let want = (lambda + 1).max(2 * self.frames.len()).min(self.levels());
            self.reserve(want);
        }
        let n = self.team.len();
        let mm = self.m.nodes.len();
        let (l, i) = (lambda / n, lambda % n);
        let last_slot = l + 1 == self.slots;
        let leaf = lambda + 1 == self.levels();
        let u = self.uav[i];
        let eta = self.m.eta;
        let (st, prev) = self.before(lambda);
        let prev_obj = if lambda == 0 { 0.0 } else { self.lv_obj[lambda - 1] };
        let prev_own = prev.map_or(0.0, |a| self.lv_own[a]);
        if i == 0 && self.rules.eavesdropping && n > 1 {
            self.slot_look_ahead(lambda);
        }
        // The other UAVs' current bounds.
        let mut others = 0.0;
        for h in 0..n {
            if h == i {
                continue;
            }
            let at = if h < i { Some(l * n + h) } else { (l > 0).then(|| (l - 1) * n + h) };
            others += at.map_or(self.root_b[h], |a| self.lv_b[a]);
        }
        let mut frame = Frame::EMPTY;
        let level = u.kin.advance(&st, st.position_m[2]);
        for (ci, w) in Choice::ALL.into_iter().enumerate() {
            let Some(z) = u.kin.climb_to(st.position_m[2], w) else { continue };
            let p = [level[0], level[1], z]; // (13), as Kinematics::step computes it
            let base = (lambda * 3 + ci) * mm;
            let mut gain = 0.0;
            for (j, q) in self.m.nodes.iter().enumerate() {
                let b = bearing(&p, q);
                let prev_b = prev.map_or(self.root_bear[i * mm + j], |a| self.lv_bear[a * mm + j]);
                gain += slot_change(eta, prev_b, b);
                self.cd_bear[base + j] = b;
                self.cd_snr[base + j] = self.m.budget.snr(&p, q);
            }
            let gain = gain * u.inv_d + self.price_of(l, &self.cd_snr[base..base + mm]); // (9)
            self.cd_pos[lambda * 3 + ci] = p;
            self.cd_gain[lambda * 3 + ci] = gain;

            if self.rules.safety && !self.safe(l, i, &st.position_m, &p) {
                continue;
            }
            if !self.m.slot_clear(l + 1, &st.position_m, &p, 0.0) {
                continue; // an obstacle on the segment (O2)
            }
            if self.rules.eavesdropping && !self.eavesdrops(lambda, i, base) {
                continue;
            }
            for j in 0..mm {
                let prev_sum = prev.map_or(0.0, |a| self.lv_dsum[a * mm + j]);
                sc.dsum[j] = prev_sum + self.cd_bear[base + j].1;
            }
            // What UAV i's own bound leaves for its later slots; below zero no plan is accepted.
            let own_left = (self.own_bound[i] - (prev_own + gain)) * (1.0 + BOUND_SLACK);
            if own_left < 0.0 {
                continue;
            }
            if last_slot && self.rules.mean_distance {
                let len = self.slots as f64;
                if sc.dsum.iter().any(|&s| s / len - u.d_min < 0.0) {
                    continue; // (12)
                }
            }
            // The turn of the last slot acts only after the interval: one stands for all three,
            // unless the end state must be certified (the turn moves the terminal circle).
            let certify = last_slot && self.cert.is_some();
            let turns: &[Choice] = if last_slot && !certify { &[Choice::Zero] } else { &Choice::ALL };
            let loiters: &[Choice] = if certify { &[Choice::Minus, Choice::Plus] } else { &[Choice::Zero] };
            for &t in turns {
                let heading = u.kin.turned(st.heading_rad, t);
                let child = UavState { position_m: p, heading_rad: heading };
                let raw = if last_slot {
                    0.0
                } else {
                    let dsum = std::mem::take(&mut sc.dsum);
                    let r = self.bound_uav(i, &child, &self.cd_bear[base..base + mm], &dsum, l + 1, sc);
                    sc.dsum = dsum;
                    match r {
                        Some(b) => b,
                        None => continue,
                    }
                };
                let b = raw.min(own_left);
                let control = Control { turn: t, climb: w };
                for &loiter in loiters {
                    // The terminal circle: (12) and clearance, (11) against the circles placed, (10).
                    if loiter != Choice::Zero && !self.circle_ok(lambda, &child, loiter, sc) {
                        continue;
                    }
                    if leaf {
                        let value = prev_obj + gain + self.circle_price(loiter, sc);
                        if value > self.best_value || !self.rules.maximise {
                            self.best_value = value;
                            let mut controls = self.lv_control[..lambda].to_vec();
                            controls.push(control);
                            self.best = Some(controls);
                            if certify {
                                self.best_turns = Some(self.leaf_turns(lambda, loiter));
                            }
                            if !self.rules.maximise {
                                self.found = true;
                                return;
                            }
                        }
                        continue;
                    }
                    let ub = prev_obj + gain + others + b;
                    if self.rules.maximise && ub <= self.best_value {
                        continue;
                    }
                    let guide = prev_obj + gain + others + raw;
                    frame.kids[frame.len as usize] = Kid { ub, guide, b, climb: ci as u8, control, heading, loiter };
                    frame.len += 1;
                }
            }
        }
        // Best guide first; ties in Control::ALL order, so the search is deterministic.
        let order = |k: &Kid| (Control::ALL.iter().position(|c| *c == k.control).unwrap_or(0), k.loiter);
        frame.kids[..frame.len as usize].sort_by(|a, b| b.guide.total_cmp(&a.guide).then(order(a).cmp(&order(b))));
        self.frames[lambda] = frame;
    }

    /// The priced terms of (3) of a move in slot l + 1 with SNR `snr` at each node (0 without
    /// prices).
    fn price_of(&self, l: usize, snr: &[f64]) -> f64 {
        let mm = snr.len();
        if self.prices.is_empty() { 0.0 } else { snr.iter().zip(&self.prices[l * mm..]).map(|(s, w)| s * w).sum() }
    }

    /// The priced worst-case terms of the circle that `circle_ok` just checked (`sc.circle_snr`).
    fn circle_price(&self, loiter: Choice, sc: &Scratch) -> f64 {
        if loiter == Choice::Zero || self.circle_prices.is_empty() {
            return 0.0;
        }
        sc.circle_snr.iter().zip(&self.circle_prices).map(|(s, w)| s * w).sum()
    }

    /// (11) at every instant of slot l + 1, between UAV i flying from `p0` to `p1` and the UAVs
    /// already placed in that slot: their closest approach on (13)'s straight segments ((5)
    /// between slots), which includes the slot instants.
    fn safe(&self, l: usize, i: usize, p0: &Point, p1: &Point) -> bool {
        let n = self.team.len();
        let d2 = self.m.d_safe_m * self.m.d_safe_m;
        (0..i).all(|h| {
            let (h0, _) = self.before(l * n + h);
            segment_min_distance_sq(p0, p1, &h0.position_m, &self.lv_state[l * n + h].position_m) >= d2
        })
    }

    /// (10) once the slot is complete; before that, whether the UAVs still to place could
    /// lift every node to C at their closest.
    fn eavesdrops(&self, lambda: usize, i: usize, base: usize) -> bool {
        let n = self.team.len();
        let mm = self.m.nodes.len();
        let l = lambda / n;
        (0..mm).all(|j| {
            let before = if i > 0 { self.lv_f[(lambda - 1) * mm + j] } else { 0.0 };
            let f = before + self.cd_snr[base + j]; // (3)
            if i + 1 == n {
                linear_to_db(f) - self.thr_db[l * mm + j] >= 0.0 // (10)
            } else {
                f + self.lv_rest[lambda * mm + j] >= self.thr_lin_low[l * mm + j]
            }
        })
    }

    /// At the first level of a slot: for each UAV, the largest SNR it can have at each node in
    /// this slot (its move is fixed but for the climb), summed over the UAVs after each one.
    fn slot_look_ahead(&mut self, lambda: usize) {
        let n = self.team.len();
        let mm = self.m.nodes.len();
        for h in 0..n {
            let (st, _) = self.before(lambda + h);
            let kin = self.uav[h].kin;
            for j in 0..mm {
                self.max_snr[h * mm + j] = 0.0;
            }
            let level = kin.advance(&st, st.position_m[2]);
            for w in Choice::ALL {
                let Some(z) = kin.climb_to(st.position_m[2], w) else { continue };
                let p = [level[0], level[1], z];
                for (j, q) in self.m.nodes.iter().enumerate() {
                    let v = self.m.budget.snr(&p, q);
                    if v > self.max_snr[h * mm + j] {
                        self.max_snr[h * mm + j] = v;
                    }
                }
            }
        }
        for j in 0..mm {
            let mut rest = 0.0;
            for h in (0..n).rev() {
                self.lv_rest[(lambda + h) * mm + j] = rest;
                rest += self.max_snr[h * mm + j];
            }
        }
    }
}
