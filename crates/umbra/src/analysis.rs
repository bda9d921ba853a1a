//! Before flying: can a scenario be flown with E = 1?
//!
//! [`diagnose`] gives three kinds of answer:
//!
//! - **Proofs of infeasibility** ([`Obstacle`]), each a bound that no plan can beat:
//!   a node that even the whole team hovering at the altitude floor directly above it
//!   cannot hear at C; a first slot that (10) cannot meet from the start states (every UAV
//!   closes at most one step); a lone UAV whose D_i exceeds its hearing range.
//! - **Whether the start is certified**: whether the team could loiter from its start states
//!   forever with (10)–(12) holding (the terminal set of planner `rrt`).
//! - **A certified loiter placement**, found by a deterministic search: circles, one per UAV,
//!   on which the team can loiter forever. Finding one shows the scenario admits E = 1 once
//!   the team gets there; not finding one is not a proof.

use crate::model::channel::linear_to_db;
use crate::model::dynamics::{Choice, UavState};
use crate::model::{Model, Point, distance};
use crate::plan::loiter::Loiter;
use crate::scenario::Scenario;

/// A proof that no plan meets (10)–(12) throughout.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Obstacle {
    /// Node `node` cannot be heard at `threshold_db` even with every UAV at the altitude
    /// floor directly above it (best possible F_j: `best_db`).
    Unreachable {
        /// Node index.
        node: usize,
        /// The threshold, dB.
        threshold_db: f64,
        /// The best F_j any placement gives, dB.
        best_db: f64,
    },
    /// At step 1, node `node` cannot reach C: each UAV closes at most one step from its start
    /// (best possible F_j: `best_db`).
    FirstSlot {
        /// Node index.
        node: usize,
        /// The threshold at step 1, dB.
        threshold_db: f64,
        /// The best F_j at step 1, dB.
        best_db: f64,
    },
    /// A lone UAV must average at least D_1 from `node` but hears it only within `range_m`.
    LoneRange {
        /// Node index.
        node: usize,
        /// D_1, m.
        mean_distance_min_m: f64,
        /// Hearing range at the largest threshold, m.
        range_m: f64,
    },
}

impl Obstacle {
    /// A sentence for `umbra check`, naming nodes by name.
    pub fn describe(&self, s: &Scenario) -> String {
        let name = |j: usize| s.nodes.get(j).map_or("?", |n| n.name.as_str());
        match self {
            Obstacle::Unreachable { node, threshold_db, best_db } => format!(
                "`{}` cannot be heard at C = {threshold_db} dB even with every UAV at the altitude floor directly above it (best F = {best_db:.2} dB): (10) is infeasible",
                name(*node)
            ),
            Obstacle::FirstSlot { node, threshold_db, best_db } => format!(
                "from the start states, `{}` cannot reach C = {threshold_db} dB at step 1 (best F = {best_db:.2} dB with every UAV closing a full step): (10) fails at once",
                name(*node)
            ),
            Obstacle::LoneRange { node, mean_distance_min_m, range_m } => format!(
                "the lone UAV must average at least D = {mean_distance_min_m} m from `{}` but hears it only within {range_m:.1} m: (10) and (12) cannot both hold",
                name(*node)
            ),
        }
    }
}

/// A certified loiter placement: one circle per UAV.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The circles, in team order.
    pub circles: Vec<Loiter>,
    /// Worst-case (10) margin over every point of every circle, dB, at the largest threshold.
    pub snr_margin_db: f64,
    /// Worst-case (12) margin: min over UAVs and nodes of (closest approach − D_i), m.
    pub distance_margin_m: f64,
    /// Worst-case (11) margin: min over pairs of (closest approach − d_safe), m; `None` for one UAV.
    pub separation_margin_m: Option<f64>,
    /// Sum of every shortfall (dB of (10) per node, hundreds of m of (11) per pair and (12)
    /// per UAV and node): 0 when certified. Guides the search off plateaus.
    shortfall: f64,
}

/// What [`diagnose`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// Proofs that E = 1 is impossible (empty when none was found).
    pub obstacles: Vec<Obstacle>,
    /// The largest threshold of the mission, dB.
    pub max_threshold_db: f64,
    /// The team can loiter from its start states (each UAV turning its better way) for ever.
    pub start_certified: Option<Placement>,
    /// A certified placement found by search, if any.
    pub placement: Option<Placement>,
}

/// The altitude gap between node `q` and the band: the least distance any UAV can have.
fn floor_gap(s: &Scenario, q: &Point) -> f64 {
    (s.airspace.z_min_m - q[2]).max(0.0).max(q[2] - s.airspace.z_max_m)
}

/// Worst-case margins of (10), (11) and (12) over every point of a set of circles.
fn certify(model: &Model, circles: &[Loiter], c_db: f64) -> Placement {
    let mut shortfall = 0.0;
    let mut snr_margin_db = f64::INFINITY;
    for q in &model.nodes {
        let f: f64 = circles.iter().map(|c| model.budget.snr_at_sq(c.max_distance_m(q).powi(2))).sum();
        let m = linear_to_db(f) - c_db; // (10) at the circles' farthest points
        snr_margin_db = snr_margin_db.min(m);
        shortfall += (-m).max(0.0);
    }
    let mut distance_margin_m = f64::INFINITY;
    for (c, d) in circles.iter().zip(&model.mean_distance_min_m) {
        for q in &model.nodes {
            let m = c.min_distance_m(q) - d; // (12) at the circle's nearest point
            distance_margin_m = distance_margin_m.min(m);
            shortfall += (-m).max(0.0) / 100.0;
        }
    }
    let mut sep: Option<f64> = None;
    for i in 0..circles.len() {
        for h in 0..i {
            let m = circles[i].min_separation_m(&circles[h]) - model.d_safe_m; // (11)
            sep = Some(sep.map_or(m, |s| s.min(m)));
            shortfall += (-m).max(0.0) / 100.0;
        }
    }
    Placement { circles: circles.to_vec(), snr_margin_db, distance_margin_m, separation_margin_m: sep, shortfall }
}

impl Placement {
    /// Every worst-case margin is non-negative.
    pub fn is_certified(&self) -> bool {
        self.snr_margin_db >= 0.0 && self.distance_margin_m >= 0.0 && self.separation_margin_m.is_none_or(|m| m >= 0.0)
    }

    /// Whether `self` is a better placement: smaller total shortfall, then a larger (10) margin.
    fn better_than(&self, other: &Placement) -> bool {
        self.shortfall < other.shortfall - 1e-12
            || (self.shortfall <= other.shortfall + 1e-12 && self.snr_margin_db > other.snr_margin_db + 1e-9)
    }
}

/// Diagnoses a (valid) scenario. Deterministic.
pub fn diagnose(s: &Scenario) -> Diagnosis {
    let model = Model::new(s);
    let e = &s.eavesdropping;
    let max_threshold_db = e.max_threshold_db();
    let mut obstacles = Vec::new();
    let n = s.uavs.len() as f64;
    for (j, q) in model.nodes.iter().enumerate() {
        let h = floor_gap(s, q);
        if h > 0.0 {
            let best_db = linear_to_db(n * model.budget.snr_at_sq(h * h));
            if best_db < max_threshold_db {
                obstacles.push(Obstacle::Unreachable { node: j, threshold_db: max_threshold_db, best_db });
            }
        }
        let c1 = e.threshold_db_at(1);
        let f1: f64 = s
            .uavs
            .iter()
            .zip(&model.kinematics)
            .map(|(u, k)| {
                let d = (distance(&u.start.position_m, q) - k.step_m.hypot(k.climb_m)).max(h);
                if d > 0.0 { model.budget.snr_at_sq(d * d) } else { f64::INFINITY }
            })
            .sum();
        if linear_to_db(f1) < c1 {
            obstacles.push(Obstacle::FirstSlot { node: j, threshold_db: c1, best_db: linear_to_db(f1) });
        }
        if s.uavs.len() == 1 {
            let range_m = model.budget.range_m(max_threshold_db);
            if s.uavs[0].mean_distance_min_m > range_m {
                obstacles.push(Obstacle::LoneRange {
                    node: j,
                    mean_distance_min_m: s.uavs[0].mean_distance_min_m,
                    range_m,
                });
            }
        }
    }
    let start_certified = best_start(&model, &s.start_states(), max_threshold_db).filter(Placement::is_certified);
    Diagnosis { obstacles, max_threshold_db, start_certified, placement: search_placement(s, &model, max_threshold_db) }
}

/// The certified loiter placement [`diagnose`] reports, alone.
#[cfg(feature = "bench")]
pub(crate) fn find_placement(s: &Scenario) -> Option<Placement> {
    search_placement(s, &Model::new(s), s.eavesdropping.max_threshold_db())
}

/// The better of the team's start circles, each UAV turning the way whose circle is better alone.
fn best_start(model: &Model, start: &[UavState], c_db: f64) -> Option<Placement> {
    let turns = StartTurns::new(model, start)?;
    // Try every direction assignment for small teams; otherwise vary the first 12 UAVs only.
    let n = start.len();
    let mut best: Option<Placement> = None;
    for mask in 0..(1u64 << n.min(12)) {
        let p = turns.certify(model, |i| i < 12 && mask >> i & 1 == 1, c_db);
        if best.as_ref().is_none_or(|b| p.better_than(b)) {
            best = Some(p);
        }
    }
    best.map(|b| certify(model, &b.circles, c_db))
}

/// Every term of [`certify`] for each UAV's two start circles (turning − and +), so that a
/// turn assignment is certified by additions alone, in [`certify`]'s order and from the same
/// terms: the same figures, bit for bit, for O(M·N + N²) additions instead of as many
/// distances and logarithms.
struct StartTurns {
    /// Per UAV, its circle turning − and turning +.
    circles: Vec<[Loiter; 2]>,
    /// Per UAV, turn and node: the worst-case SNR term of (3), linear.
    snr: Vec<[Vec<f64>; 2]>,
    /// Per UAV, turn and node: the (12) margin, m.
    distance: Vec<[Vec<f64>; 2]>,
    /// Per UAV i, earlier UAV h and their turns (2·t_i + t_h): the (11) margin, m.
    separation: Vec<Vec<[f64; 4]>>,
}

impl StartTurns {
    /// `None` when some UAV has no loiter circle.
    fn new(model: &Model, start: &[UavState]) -> Option<Self> {
        let mut circles = Vec::with_capacity(start.len());
        for (k, st) in model.kinematics.iter().zip(start) {
            let minus = Loiter::from_state(k, st, Choice::Minus);
            let plus = Loiter::from_state(k, st, Choice::Plus);
            let first = minus.or(plus)?;
            circles.push([minus.unwrap_or(first), plus.unwrap_or(first)]);
        }
        let per_node = |f: &dyn Fn(&Loiter, &Point) -> f64| -> Vec<[Vec<f64>; 2]> {
            circles.iter().map(|cs| cs.map(|c| model.nodes.iter().map(|q| f(&c, q)).collect())).collect()
        };
        let snr = per_node(&|c, q| model.budget.snr_at_sq(c.max_distance_m(q).powi(2)));
        let distance: Vec<[Vec<f64>; 2]> = per_node(&|c, q| c.min_distance_m(q))
            .into_iter()
            .zip(&model.mean_distance_min_m)
            .map(|(ds, d)| ds.map(|v| v.into_iter().map(|x| x - d).collect())) // (12)
            .collect();
        let separation = (0..circles.len())
            .map(|i| {
                (0..i)
                    .map(|h| {
                        let m =
                            |ti: usize, th: usize| circles[i][ti].min_separation_m(&circles[h][th]) - model.d_safe_m; // (11)
                        [m(0, 0), m(0, 1), m(1, 0), m(1, 1)]
                    })
                    .collect()
            })
            .collect();
        Some(Self { circles, snr, distance, separation })
    }

    /// [`certify`] of the team with UAV i turning + when `plus(i)`, − otherwise.
    fn certify(&self, model: &Model, plus: impl Fn(usize) -> bool, c_db: f64) -> Placement {
        let t: Vec<usize> = (0..self.circles.len()).map(|i| usize::from(plus(i))).collect();
        let mut shortfall = 0.0;
        let mut snr_margin_db = f64::INFINITY;
        for j in 0..model.nodes.len() {
            let f: f64 = self.snr.iter().zip(&t).map(|(s, &ti)| s[ti][j]).sum();
            let m = linear_to_db(f) - c_db; // (10) at the circles' farthest points
            snr_margin_db = snr_margin_db.min(m);
            shortfall += (-m).max(0.0);
        }
        let mut distance_margin_m = f64::INFINITY;
        for (d, &ti) in self.distance.iter().zip(&t) {
            for &m in &d[ti] {
                distance_margin_m = distance_margin_m.min(m);
                shortfall += (-m).max(0.0) / 100.0;
            }
        }
        let mut sep: Option<f64> = None;
        for (i, row) in self.separation.iter().enumerate() {
            for (h, ms) in row.iter().enumerate() {
                let m = ms[2 * t[i] + t[h]];
                sep = Some(sep.map_or(m, |s| s.min(m)));
                shortfall += (-m).max(0.0) / 100.0;
            }
        }
        let circles = self.circles.iter().zip(&t).map(|(c, &ti)| c[ti]).collect();
        Placement { circles, snr_margin_db, distance_margin_m, separation_margin_m: sep, shortfall }
    }
}

/// How [`ascend`] judges a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Trials {
    /// From the other UAVs' terms in O(M + N) ([`Others`]); [`certify`] only when that cannot
    /// decide, and for each accepted move.
    Incremental,
    /// [`certify`] of the whole team, O(M·N + N²), for every trial: the reference.
    #[cfg(test)]
    FromScratch,
}

/// What [`ascend`] did.
#[derive(Clone, Debug, PartialEq)]
struct Ascent {
    /// The last accepted placement ([`certify`]'s figures), certified or not.
    best: Placement,
    /// Each accepted move: the UAV and the grid point.
    moves: Vec<(usize, usize)>,
    /// Trials judged, and trials judged by [`certify`].
    trials: usize,
    certified: usize,
}

/// Coordinate ascent over circle centres on a grid around the nodes (50 m, coarser for wide
/// layouts, at most about 3000 centres per altitude), at three altitudes: each UAV in turn
/// moves to the centre that most improves the team's worst margin.
///
/// A trial moves one UAV, so it is judged in O(M + N) from the other UAVs' terms ([`Others`]),
/// which stay fixed while that UAV tries every centre; [`certify`] runs only for the trials
/// those bounds cannot reject (in practice, the accepted moves). The moves, the placement and
/// its figures are those of certifying every trial from scratch, bit for bit.
fn search_placement(s: &Scenario, model: &Model, c_db: f64) -> Option<Placement> {
    ascend(s, model, c_db, Trials::Incremental).map(|a| a.best).filter(Placement::is_certified)
}

/// The search of [`search_placement`]; `None` when some UAV has no grid point meeting (12).
/// Both kinds of [`Trials`] accept the same moves and end on the same placement: an
/// incremental trial only rejects what its bounds prove [`certify`] would reject.
fn ascend(s: &Scenario, model: &Model, c_db: f64, how: Trials) -> Option<Ascent> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in &model.nodes {
        for a in 0..2 {
            lo[a] = lo[a].min(q[a]);
            hi[a] = hi[a].max(q[a]);
        }
    }
    let reach = model.budget.range_m(c_db).min(5000.0);
    let area = (hi[0] - lo[0] + 2.0 * reach) * (hi[1] - lo[1] + 2.0 * reach);
    let step = (area / 3000.0).sqrt().max(50.0);
    let zs = [s.airspace.z_min_m, 0.5 * (s.airspace.z_min_m + s.airspace.z_max_m), s.airspace.z_max_m];
    let mut grid = Vec::new();
    let (nx, ny) =
        (((hi[0] - lo[0] + 2.0 * reach) / step) as usize + 1, ((hi[1] - lo[1] + 2.0 * reach) / step) as usize + 1);
    for ix in 0..nx {
        for iy in 0..ny {
            for &z in &zs {
                grid.push([lo[0] - reach + ix as f64 * step, lo[1] - reach + iy as f64 * step, z]);
            }
        }
    }
    // Each UAV's circle, centred on a grid point at its altitude: the radius does not depend
    // on the point.
    let shapes: Vec<Option<Loiter>> = model
        .kinematics
        .iter()
        .map(|k| Loiter::from_state(k, &UavState { position_m: [0.0; 3], heading_rad: 0.0 }, Choice::Plus))
        .collect();
    let circle = |i: usize, p: &Point| shapes[i].map(|l| Loiter { centre: [p[0], p[1]], z_m: p[2], ..l });
    // Start: each UAV at the grid point that maximises its own worst SNR among those meeting (12).
    let mut circles: Vec<Loiter> = Vec::new();
    for i in 0..s.uavs.len() {
        let best = grid
            .iter()
            .filter_map(|p| circle(i, p))
            .filter(|c| model.nodes.iter().all(|q| c.min_distance_m(q) >= model.mean_distance_min_m[i]))
            .max_by(|a, b| {
                let own = |c: &Loiter| model.nodes.iter().map(|q| c.max_distance_m(q)).fold(0.0, f64::max);
                own(b).total_cmp(&own(a))
            })?;
        circles.push(best);
    }
    let mut current = certify(model, &circles, c_db);
    let (mut moves, mut trials, mut certified) = (Vec::new(), 0, 0);
    for _sweep in 0..6 {
        let mut improved = false;
        for i in 0..circles.len() {
            // The other UAVs stay put while UAV i tries every grid point.
            let others = (how == Trials::Incremental).then(|| Others::new(model, &circles, i, c_db));
            let mut own_clear = others.as_ref().is_some_and(|o| o.trial(&circles[i]).own_clear);
            for (g, p) in grid.iter().enumerate() {
                let Some(c) = circle(i, p) else { continue };
                trials += 1;
                let quick = others.as_ref().map(|o| o.trial(&c));
                if quick.is_some_and(|t| t.better_than(&current, own_clear) == Some(false)) {
                    continue;
                }
                certified += 1;
                let old = circles[i];
                circles[i] = c;
                let trial = certify(model, &circles, c_db);
                if trial.better_than(&current) {
                    current = trial;
                    own_clear = quick.is_some_and(|t| t.own_clear);
                    moves.push((i, g));
                    improved = true;
                } else {
                    circles[i] = old;
                }
            }
        }
        if !improved {
            break;
        }
    }
    Some(Ascent { best: current, moves, trials, certified })
}

/// The terms of [`certify`] that do not involve UAV `i`: fixed while UAV i alone moves, so a
/// trial circle for it is judged from them and its own O(M + N) terms.
struct Others<'a> {
    model: &'a Model,
    /// The team's circles (UAV i's is not read).
    circles: Vec<Loiter>,
    i: usize,
    c_db: f64,
    /// Per node: Σ over the other UAVs of the worst-case SNR term of (3), linear.
    snr: Vec<f64>,
    /// The (12) shortfall summed over the other UAVs.
    distance: f64,
    /// The (11) shortfall summed over the pairs without UAV i.
    separation: f64,
    /// Relative error allowed for a sum of N positive SNR terms, and for the sum of all
    /// (10)–(12) shortfall terms, each way: four times the worst case of recursive summation.
    snr_rel: f64,
    shortfall_rel: f64,
}

/// What [`Others::trial`] knows of the [`certify`] result when UAV i flies circle `c`.
#[derive(Clone, Copy, Debug)]
struct Trial {
    /// Bounds on the (10) margin, dB.
    snr_db: (f64, f64),
    /// Bounds on the shortfall.
    shortfall: (f64, f64),
    /// UAV i's own (11) and (12) shortfall terms are all 0 and every (10) term certainly is.
    clear: bool,
    /// UAV i's own (11) and (12) shortfall terms are all 0.
    own_clear: bool,
}

impl<'a> Others<'a> {
    fn new(model: &'a Model, circles: &[Loiter], i: usize, c_db: f64) -> Self {
        let others = || circles.iter().enumerate().filter(move |(k, _)| *k != i);
        let snr = model
            .nodes
            .iter()
            .map(|q| others().map(|(_, c)| model.budget.snr_at_sq(c.max_distance_m(q).powi(2))).sum()) // (3)
            .collect();
        let mut distance = 0.0;
        for (k, c) in others() {
            for q in &model.nodes {
                distance += (-(c.min_distance_m(q) - model.mean_distance_min_m[k])).max(0.0) / 100.0; // (12)
            }
        }
        let mut separation = 0.0;
        for (a, ca) in others() {
            for (_, cb) in others().take_while(|(b, _)| *b < a) {
                separation += (-(ca.min_separation_m(cb) - model.d_safe_m)).max(0.0) / 100.0; // (11)
            }
        }
        let (n, nodes) = (circles.len() as f64, model.nodes.len() as f64);
        let terms = nodes + nodes * n + n * (n - 1.0) / 2.0;
        Self {
            model,
            circles: circles.to_vec(),
            i,
            c_db,
            snr,
            distance,
            separation,
            snr_rel: 4.0 * (n + 2.0) * f64::EPSILON,
            shortfall_rel: 4.0 * (terms + 8.0) * f64::EPSILON,
        }
    }

    /// [`certify`]'s (10) margin and shortfall for the team with UAV i on `c`, in O(M + N):
    /// within bounds, since the sums here run in another order than certify's (the terms
    /// themselves are certify's, bit for bit).
    fn trial(&self, c: &Loiter) -> Trial {
        let model = self.model;
        let (mut lo, mut hi) = (f64::INFINITY, f64::INFINITY);
        let (mut snr_shortfall, mut snr_err, mut snr_clear) = (0.0, 0.0, true);
        for (q, rest) in model.nodes.iter().zip(&self.snr) {
            let f = rest + model.budget.snr_at_sq(c.max_distance_m(q).powi(2));
            let m = linear_to_db(f) - self.c_db; // (10)
            // f is within snr_rel·f of certify's sum; 10·log10 turns that into at most
            // 4.343·snr_rel dB, and the rounding of log10, ×10 and −C stays below
            // 64·ε·(|m| + |C| + 1).
            let e = if f.is_finite() && f > 0.0 {
                4.35 * self.snr_rel / (1.0 - self.snr_rel) + 64.0 * f64::EPSILON * (m.abs() + self.c_db.abs() + 1.0)
            } else {
                f64::INFINITY
            };
            lo = lo.min(if e.is_finite() { m - e } else { f64::NEG_INFINITY });
            hi = hi.min(m + e);
            snr_shortfall += (-m).max(0.0);
            // Certainly met (a NaN is not): both this term and certify's are 0.
            let met = m - e >= 0.0;
            if !met {
                snr_clear = false;
                snr_err += e;
            }
        }
        let i = self.i;
        let (mut own, mut own_clear) = (0.0, true);
        for q in &model.nodes {
            let t = (-(c.min_distance_m(q) - model.mean_distance_min_m[i])).max(0.0) / 100.0; // (12)
            own += t;
            own_clear &= t == 0.0;
        }
        let d = model.d_safe_m;
        for (k, other) in self.circles.iter().enumerate().filter(|(k, _)| *k != i) {
            // Clearly more than d_safe apart, vertically or between the circles: the (11) term
            // is 0 however min_separation_m rounds (a relative 1e-9 dwarfs its few ulps).
            let (dx, dy, dz) = (c.centre[0] - other.centre[0], c.centre[1] - other.centre[1], c.z_m - other.z_m);
            let reach = c.radius_m + other.radius_m + d;
            if dz.abs() > d * (1.0 + 1e-9) || dx * dx + dy * dy > reach * reach * (1.0 + 1e-9) {
                continue;
            }
            // The same operand order as certify: the later UAV's circle first.
            let gap = if k < i { c.min_separation_m(other) } else { other.min_separation_m(c) };
            let t = (-(gap - model.d_safe_m)).max(0.0) / 100.0; // (11)
            own += t;
            own_clear &= t == 0.0;
        }
        let sum = snr_shortfall + self.distance + self.separation + own;
        let err = if sum.is_finite() { self.shortfall_rel * (sum + snr_err) + 2.0 * snr_err } else { f64::INFINITY };
        Trial { snr_db: (lo, hi), shortfall: (sum - err, sum + err), clear: own_clear && snr_clear, own_clear }
    }
}

impl Trial {
    /// Whether [`certify`] of this trial is [`Placement::better_than`] `current` (whose own
    /// terms for UAV i are all 0 when `current_own_clear`): `Some` when the bounds decide it,
    /// `None` when only the exact sums can.
    fn better_than(&self, current: &Placement, current_own_clear: bool) -> Option<bool> {
        // When every term that can differ between the two placements (the (10) terms and UAV
        // i's own) is 0 in both, certify adds the same nonzero terms in the same order: the
        // shortfalls are equal bit for bit.
        let (lo, hi) = if self.clear && current_own_clear && current.snr_margin_db >= 0.0 {
            (current.shortfall, current.shortfall)
        } else {
            self.shortfall
        };
        // A comparison with t: known when the whole interval lies on one side.
        let below = |t: f64| decided(hi < t, lo >= t);
        let at_most = |t: f64| decided(hi <= t, lo > t);
        let t = current.snr_margin_db + 1e-9;
        let snr_above = decided(self.snr_db.0 > t, self.snr_db.1 <= t);
        // Placement::better_than in three-valued logic.
        let tied = match (at_most(current.shortfall + 1e-12), snr_above) {
            (Some(false), _) | (_, Some(false)) => Some(false),
            (Some(true), Some(true)) => Some(true),
            _ => None,
        };
        match (below(current.shortfall - 1e-12), tied) {
            (Some(true), _) | (_, Some(true)) => Some(true),
            (Some(false), Some(false)) => Some(false),
            _ => None,
        }
    }
}

/// `Some(true)` when `yes`, `Some(false)` when `no`, else unknown.
fn decided(yes: bool, no: bool) -> Option<bool> {
    if yes {
        Some(true)
    } else if no {
        Some(false)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::generate::variant;

    /// The paper's cases, Case 6's team grown to 8 and 20 UAVs, Case 6 at C = 14 dB, where the
    /// search runs without certifying a placement, and 8 UAVs kept 150 m apart, where (11)
    /// binds; with whether the search certifies a placement.
    fn scenarios() -> Vec<(Scenario, bool)> {
        let mut out: Vec<(Scenario, bool)> =
            crate::scenarios::PAPER_CASES.iter().map(|(_, t)| (Scenario::from_toml_str(t).unwrap(), true)).collect();
        let case6 = out[5].0.clone();
        for n in [8, 20] {
            out.push((variant(&case6, Some(n), None).unwrap(), true));
        }
        let mut hard = case6.clone();
        hard.eavesdropping.threshold_db = 14.0;
        hard.name = "case6-c14".into();
        out.push((hard, false));
        let mut apart = variant(&case6, Some(8), None).unwrap();
        apart.safety.d_safe_m = 150.0;
        apart.name = "case6-n8-apart".into();
        out.push((apart, true));
        out
    }

    /// [`best_start`] as it was: every turn assignment certified from scratch.
    fn best_start_from_scratch(model: &Model, start: &[UavState], c_db: f64) -> Option<Placement> {
        let mut circles = Vec::new();
        for (k, st) in model.kinematics.iter().zip(start) {
            let options: Vec<Loiter> =
                [Choice::Minus, Choice::Plus].iter().filter_map(|t| Loiter::from_state(k, st, *t)).collect();
            circles.push(*options.first()?);
        }
        let n = circles.len();
        let mut best: Option<Placement> = None;
        for mask in 0..(1u64 << n.min(12)) {
            let cs: Vec<Loiter> = (0..n)
                .map(|i| {
                    let turn = if i < 12 && mask >> i & 1 == 1 { Choice::Plus } else { Choice::Minus };
                    Loiter::from_state(&model.kinematics[i], &start[i], turn).unwrap_or(circles[i])
                })
                .collect();
            let p = certify(model, &cs, c_db);
            if best.as_ref().is_none_or(|b| p.better_than(b)) {
                best = Some(p);
            }
        }
        best
    }

    #[test]
    fn incremental_search_matches_the_from_scratch_search() {
        let mut searched = 0;
        for (s, placed) in scenarios() {
            let model = Model::new(&s);
            let c_db = s.eavesdropping.threshold_db;
            let fast = ascend(&s, &model, c_db, Trials::Incremental).unwrap();
            let slow = ascend(&s, &model, c_db, Trials::FromScratch).unwrap();
            // The same moves, in the same order, to the same placement with the same figures.
            assert_eq!(fast.moves, slow.moves, "{}", s.name);
            assert_eq!(fast.best, slow.best, "{}", s.name);
            assert_eq!(fast.best.shortfall.to_bits(), slow.best.shortfall.to_bits(), "{}", s.name);
            assert_eq!(fast.best, certify(&model, &fast.best.circles, c_db), "{}", s.name);
            assert_eq!((fast.trials, slow.certified), (slow.trials, slow.trials), "{}", s.name);
            // The bounds decide nearly every trial: certify runs for little more than the moves.
            assert!(fast.certified >= fast.moves.len() && fast.certified <= fast.moves.len() + fast.trials / 100);
            assert_eq!(fast.best.is_certified(), placed, "{}", s.name);
            searched += fast.trials;
        }
        assert!(searched > 100_000);
    }

    #[test]
    fn trial_bounds_hold_certify_and_decide_like_it() {
        let (mut decided, mut judged, mut tied) = (0, 0, 0);
        for (s, _) in scenarios().into_iter().filter(|(s, _)| s.uavs.len() <= 8) {
            let model = Model::new(&s);
            let c_db = s.eavesdropping.threshold_db;
            let searched = ascend(&s, &model, c_db, Trials::Incremental).unwrap().best.circles;
            let start = best_start(&model, &s.start_states(), c_db).unwrap().circles;
            // Everyone on UAV 0's circle: every pair breaks (11).
            let stacked: Vec<Loiter> =
                searched.iter().map(|c| Loiter { radius_m: c.radius_m, ..searched[0] }).collect();
            for team in [searched, start, stacked] {
                let current = certify(&model, &team, c_db);
                for i in 0..team.len() {
                    let others = Others::new(&model, &team, i, c_db);
                    let clear = |c: &Loiter| {
                        model.nodes.iter().all(|q| c.min_distance_m(q) >= model.mean_distance_min_m[i])
                            && team.iter().enumerate().all(|(k, o)| k == i || c.min_separation_m(o) >= model.d_safe_m)
                    };
                    let current_own_clear = clear(&team[i]);
                    assert_eq!(others.trial(&team[i]).own_clear, current_own_clear);
                    let grid = (0..11).flat_map(|a| (0..11).map(move |b| (a, b))).flat_map(|(a, b)| {
                        [200.0, 400.0, 600.0].map(|z| Loiter {
                            centre: [-1500.0 + 300.0 * a as f64, -1500.0 + 300.0 * b as f64],
                            z_m: z,
                            ..team[i]
                        })
                    });
                    // The grid, the other UAVs' circles, and UAV i's own circle nudged by 1 mm and not at all.
                    let near = team.iter().map(|o| Loiter { radius_m: team[i].radius_m, ..*o });
                    let nudged =
                        [0.0, 1e-3].map(|e| Loiter { centre: [team[i].centre[0] + e, team[i].centre[1]], ..team[i] });
                    for c in grid.chain(near).chain(nudged) {
                        let mut trial_team = team.clone();
                        trial_team[i] = c;
                        let exact = certify(&model, &trial_team, c_db);
                        let t = others.trial(&c);
                        let name = &s.name;
                        assert!(
                            t.snr_db.0 <= exact.snr_margin_db && exact.snr_margin_db <= t.snr_db.1,
                            "{name}: {t:?} {exact:?}"
                        );
                        assert!(t.snr_db.1 - t.snr_db.0 < 1e-9, "{name}: {t:?}");
                        assert!(
                            t.shortfall.0 <= exact.shortfall && exact.shortfall <= t.shortfall.1,
                            "{name}: {t:?} {exact:?}"
                        );
                        assert_eq!(t.own_clear, clear(&c), "{name}");
                        if t.clear && current_own_clear && current.snr_margin_db >= 0.0 {
                            assert_eq!(exact.shortfall.to_bits(), current.shortfall.to_bits(), "{name}");
                            tied += 1;
                        }
                        judged += 1;
                        if let Some(v) = t.better_than(&current, current_own_clear) {
                            assert_eq!(v, exact.better_than(&current), "{name}: {t:?} {exact:?} {current:?}");
                            decided += 1;
                        }
                    }
                }
            }
        }
        assert!(tied > 1000 && decided * 100 > judged * 99, "{tied} ties, {decided} of {judged} decided");
    }

    #[test]
    fn start_turns_certify_like_certify() {
        for (s, _) in scenarios() {
            let model = Model::new(&s);
            let (start, c_db) = (s.start_states(), s.eavesdropping.threshold_db);
            assert_eq!(best_start(&model, &start, c_db), best_start_from_scratch(&model, &start, c_db), "{}", s.name);
            let turns = StartTurns::new(&model, &start).unwrap();
            let n = start.len();
            for mask in (0..1u64 << n.min(12)).step_by(7) {
                let plus = |i: usize| i < 12 && mask >> i & 1 == 1;
                let circles: Vec<Loiter> = (0..n)
                    .map(|i| {
                        let turn = if plus(i) { Choice::Plus } else { Choice::Minus };
                        Loiter::from_state(&model.kinematics[i], &start[i], turn).unwrap()
                    })
                    .collect();
                let p = turns.certify(&model, plus, c_db);
                assert_eq!(p, certify(&model, &circles, c_db), "{}", s.name);
                assert_eq!(p.shortfall.to_bits(), certify(&model, &circles, c_db).shortfall.to_bits());
            }
        }
    }

    #[test]
    fn shipped_cases_have_certified_placements_and_no_obstacles() {
        for (stem, text) in crate::scenarios::PAPER_CASES {
            let s = Scenario::from_toml_str(text).unwrap();
            let d = diagnose(&s);
            assert!(d.obstacles.is_empty(), "{stem}: {:?}", d.obstacles);
            let p = d.placement.unwrap_or_else(|| panic!("{stem}: no placement found"));
            assert!(p.is_certified());
        }
    }

    #[test]
    fn proofs_fire_when_they_should() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        // C = 30 dB: one UAV at 200 m gives 10·log10(1e6/4e4) = 13.98 dB at best.
        s.eavesdropping.threshold_db = 30.0;
        let d = diagnose(&s);
        assert!(
            matches!(d.obstacles[0], Obstacle::Unreachable { node: 0, best_db, .. } if (best_db - 13.979).abs() < 1e-3)
        );
        assert!(d.placement.is_none() && d.start_certified.is_none());
        // A lone UAV with D = 800 m cannot stay within 708 m.
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.uavs[0].mean_distance_min_m = 800.0;
        assert!(diagnose(&s).obstacles.iter().any(|o| matches!(o, Obstacle::LoneRange { .. })));
        // Starting 2 km away: step 1 cannot reach 3 dB.
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.uavs[0].start.position_m = [2000.0, 0.0, 400.0];
        assert!(diagnose(&s).obstacles.iter().any(|o| matches!(o, Obstacle::FirstSlot { .. })));
    }
}
