//! Target formations: one certified loiter circle per UAV, a place the team can fly to and
//! then eavesdrop from for ever.
//!
//! A [`Formation`] is certified when every worst case holds over every point of every circle
//! (and every chord flown between slots), at a threshold C: (10) at each circle's farthest
//! point from each node, (12) at its nearest, (11) between every two circles' closest points
//! less both chords' sagittas. A `slack_m` ε makes the certificate cover every circle within ε
//! of the formation's (a UAV that arrives a little off, or flies a little off): SNR terms at
//! the farthest point + ε, (12) at the nearest − ε, and 2ε more separation.
//!
//! [`search`] finds one by coordinate ascent over circle centres on a grid around the nodes,
//! at several altitudes, from several seeded starts, then refines each circle on finer grids.
//! A trial moves one UAV and is judged in O(M + N) from the other UAVs' terms, kept from move
//! to move, with the pairs that cannot matter left out; a grid's trials are judged in parallel
//! and the first best is taken in grid order, so the result does not depend on the threads. It returns the
//! best formation found, certified or not, with its worst-case margins: not finding one is not
//! a proof that none exists.

use crate::model::channel::linear_to_db;
use crate::model::dynamics::{Choice, Kinematics, UavState};
use crate::model::loiter::Loiter;
use crate::model::obstacle::Obstacle;
use crate::model::{Model, Point};
use crate::rng::{Purpose, Streams};
use crate::scenario::Airspace;
use crate::scenario::Scenario;
use rand::RngExt;
use rayon::prelude::*;

/// A loiter circle per UAV, and how well it holds up.
#[derive(Clone, Debug, PartialEq)]
pub struct Formation {
    /// UAV i's circle, in team order.
    pub circles: Vec<Loiter>,
    /// The threshold C it is certified against, dB.
    pub threshold_db: f64,
    /// ε, the displacement of every circle the certificate covers, m.
    pub slack_m: f64,
    /// Worst-case (10) margin over every point of every circle (each ε farther), dB.
    pub snr_margin_db: f64,
    /// Worst-case (12) margin: min over UAVs and nodes of (closest approach − ε − D_i), m.
    pub distance_margin_m: f64,
    /// Worst-case (11) margin: min over pairs of (closest approach − sagittas − 2ε − d_safe),
    /// m; `None` for one UAV.
    pub separation_margin_m: Option<f64>,
    /// Sum of every shortfall (dB of (10) per node, hundreds of m of (11) per pair and (12)
    /// per UAV and node, 1 per circle that meets an obstacle): 0 when certified.
    pub shortfall: f64,
    /// Every circle's chords keep ε from every obstacle (O3).
    pub obstacles_clear: bool,
}

impl Formation {
    /// Every worst-case margin is non-negative, and no circle meets an obstacle.
    pub fn is_certified(&self) -> bool {
        self.snr_margin_db >= 0.0
            && self.distance_margin_m >= 0.0
            && self.separation_margin_m.is_none_or(|m| m >= 0.0)
            && self.obstacles_clear
    }

    /// The smallest margin, with metres counted at 50 m per dB: how far the formation is from
    /// losing its certificate.
    pub fn robustness(&self) -> f64 {
        self.snr_margin_db
            .min(self.distance_margin_m / 50.0)
            .min(self.separation_margin_m.map_or(f64::INFINITY, |m| m / 50.0))
    }
}

/// The search's preference: a smaller shortfall; then a larger robustness up to
/// [`ENOUGH_ROBUSTNESS`]; then a more compact formation (a smaller sum of the circles' distances
/// to the nodes' centroid, so that a team coming from anywhere has less far to fly).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rank {
    shortfall: f64,
    robustness: f64,
    spread_m: f64,
}

/// Robustness beyond this (1 dB, or 50 m) is not worth a less compact formation.
pub(crate) const ENOUGH_ROBUSTNESS: f64 = 1.0;

impl Rank {
    fn of(f: &Formation, circles: &[Loiter], centroid: [f64; 2]) -> Self {
        let spread_m = circles.iter().map(|c| (c.centre[0] - centroid[0]).hypot(c.centre[1] - centroid[1])).sum();
        Self { shortfall: f.shortfall, robustness: f.robustness().min(ENOUGH_ROBUSTNESS), spread_m }
    }

    fn better_than(&self, o: &Rank) -> bool {
        if (self.shortfall - o.shortfall).abs() > 1e-12 {
            return self.shortfall < o.shortfall;
        }
        if (self.robustness - o.robustness).abs() > 1e-9 {
            return self.robustness > o.robustness;
        }
        self.spread_m < o.spread_m - 1e-6
    }
}

/// How [`search`] looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FormationSearch {
    /// ε, m (default 0).
    pub slack_m: f64,
    /// Starts beyond the first, deterministic one, each from circles drawn at random on the
    /// grid (default 4); fewer for large teams, so that the search does about 1.5·10⁸
    /// term evaluations at most.
    pub restarts: usize,
    /// The seed of the random starts (default 1).
    pub seed: u64,
}

impl Default for FormationSearch {
    fn default() -> Self {
        Self { slack_m: 0.0, restarts: 4, seed: 1 }
    }
}

/// The slack ε of the target formation a transit flies to: a UAV arrives within half a step
/// of its circle and then flies within the certificate's deviation of it
/// ([`Model::cert_deviation_m`]), so ε = that deviation + max V_i·τ/2.
pub fn arrival_slack_m(model: &Model) -> f64 {
    let half_step = model.kinematics.iter().map(|k| 0.5 * k.step_m).fold(0.0, f64::max);
    model.cert_deviation_m + half_step
}

/// The threshold increase under which a formation certified for the mean criterion meets the
/// outage criterion the model plans for: 10·log10 of the single-link factor (O7), dB; 0 under
/// the mean criterion.
pub(crate) fn outage_margin_db(model: &Model) -> f64 {
    model.outage.map_or(0.0, |o| {
        crate::model::channel::linear_to_db(crate::model::outage::single_link_factor(o.rician_k, o.max))
    })
}

/// One circle's SNR term at node j at its farthest point from the node's positions, ε farther.
fn circle_snr(model: &Model, c: &Loiter, j: usize, slack_m: f64) -> f64 {
    model.budget.snr_at_sq((c.max_distance_to(model.cert_nodes(j)) + slack_m).powi(2))
}

/// Whether circle `c` of a UAV with kinematics `kin` keeps ε from every obstacle over the
/// certificate's window ([`Model::cert_obstacle_window_s`]).
fn circle_clear(model: &Model, c: &Loiter, kin: &Kinematics, slack_m: f64) -> bool {
    let (t0, t1) = model.cert_obstacle_window_s();
    c.clear_of(&model.world, c.sagitta_m(kin), t0, t1, slack_m + model.obstacle_margin_m)
}

/// The worst-case margins of `circles` for a team with kinematics `kin` (for the chords'
/// sagittas), at threshold `c_db`, with slack `slack_m`; every term from scratch. Moving nodes are
/// taken over the next interval of the one `model` is set to.
pub fn certify(model: &Model, circles: &[Loiter], c_db: f64, slack_m: f64) -> Formation {
    let terms: Vec<CircleTerms> =
        circles.iter().zip(&model.kinematics).map(|(c, k)| CircleTerms::of(model, c, k, slack_m)).collect();
    let sag = sagittas(model, circles);
    let pairs = AllPairs(
        (0..circles.len())
            .flat_map(|a| (0..a).map(move |b| (a, b)))
            .map(|(a, b)| pair_margin(model, &circles[a], &circles[b], sag[a] + sag[b], slack_m)) // (11)
            .collect(),
    );
    Formation { circles: circles.to_vec(), ..tally(model, c_db, slack_m, &terms, &pairs) }
}

/// Each circle's chord sagitta, in team order.
fn sagittas(model: &Model, circles: &[Loiter]) -> Vec<f64> {
    circles.iter().zip(&model.kinematics).map(|(c, k)| c.sagitta_m(k)).collect()
}

/// The terms of [`certify`] that involve one circle alone.
#[derive(Clone, Debug)]
pub(crate) struct CircleTerms {
    /// Per node, its SNR term at the circle's farthest point, ε farther (10).
    snr: Vec<f64>,
    /// Per node, the circle's closest approach (12), before ε and D_i.
    nearest: Vec<f64>,
    /// Its chords keep ε from every obstacle.
    clear: bool,
}

impl CircleTerms {
    /// Circle `c` of a UAV with kinematics `kin`.
    pub(crate) fn of(model: &Model, c: &Loiter, kin: &Kinematics, slack_m: f64) -> Self {
        let m = model.nodes.len();
        Self {
            snr: (0..m).map(|j| circle_snr(model, c, j, slack_m)).collect(),
            nearest: (0..m).map(|j| c.min_distance_to(model.cert_nodes(j))).collect(),
            clear: circle_clear(model, c, kin, slack_m),
        }
    }
}

/// The (11) margins of a team's pairs as [`tally`] reads them: a pair of margin ≥ 0 adds nothing
/// to the shortfall, so only the worst margin and the negative ones are needed.
pub(crate) trait PairMargins {
    /// The smallest margin; `None` for fewer than two circles.
    fn worst(&self) -> Option<f64>;
    /// Calls `f` with each negative margin, in pair order: (1, 0), (2, 0), (2, 1), (3, 0), …
    fn each_negative(&self, f: impl FnMut(f64));
}

/// Every pair's margin, in pair order.
struct AllPairs(Vec<f64>);

impl PairMargins for AllPairs {
    fn worst(&self) -> Option<f64> {
        self.0.iter().copied().reduce(f64::min)
    }

    fn each_negative(&self, f: impl FnMut(f64)) {
        self.0.iter().copied().filter(|m| *m < 0.0).for_each(f);
    }
}

/// [`certify`]'s figures (without the circles) from each circle's `terms` and the team's pair
/// margins, summed in one fixed order so that cached terms give the same bits as fresh ones.
pub(crate) fn tally<T: std::borrow::Borrow<CircleTerms>>(
    model: &Model,
    c_db: f64,
    slack_m: f64,
    terms: &[T],
    pairs: &impl PairMargins,
) -> Formation {
    let mut shortfall = 0.0;
    let mut snr_margin_db = f64::INFINITY;
    for j in 0..model.nodes.len() {
        let f: f64 = terms.iter().map(|t| t.borrow().snr[j]).sum();
        let m = linear_to_db(f) - c_db; // (10) at the circles' farthest points
        snr_margin_db = snr_margin_db.min(m);
        shortfall += (-m).max(0.0);
    }
    let mut distance_margin_m = f64::INFINITY;
    let mut obstacles_clear = true;
    for (t, d) in terms.iter().zip(&model.mean_distance_min_m) {
        let t = t.borrow();
        for nearest in &t.nearest {
            let m = nearest - slack_m - d; // (12) at the circle's nearest point
            distance_margin_m = distance_margin_m.min(m);
            shortfall += (-m).max(0.0) / 100.0;
        }
        if !t.clear {
            obstacles_clear = false;
            shortfall += 1.0;
        }
    }
    // (11): a margin ≥ 0 would add exactly 0.
    pairs.each_negative(|m| shortfall += -m / 100.0);
    Formation {
        circles: Vec::new(),
        threshold_db: c_db,
        slack_m,
        snr_margin_db,
        distance_margin_m,
        separation_margin_m: pairs.worst(),
        shortfall,
        obstacles_clear,
    }
}

/// (11) between two circles flown as chords: closest approach − both sagittas − 2ε − d_safe.
pub(crate) fn pair_margin(model: &Model, a: &Loiter, b: &Loiter, sagittas: f64, slack_m: f64) -> f64 {
    a.min_separation_m(b) - sagittas - 2.0 * slack_m - model.d_safe_m
}

/// A UAV's circle, turning `turn`, centred at (x, y) at altitude z.
fn shape(kin: &Kinematics, turn: Choice) -> Option<Loiter> {
    Loiter::from_state(kin, &UavState { position_m: [0.0; 3], heading_rad: 0.0 }, turn)
}

/// The candidate centres: a grid around the nodes (50 m, coarser for wide layouts, about
/// 3000 per altitude) at the floor, the middle and the ceiling of the band; and the grid step.
fn grid(s: &Scenario, model: &Model, c_db: f64) -> (Vec<Point>, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in (0..model.nodes.len()).flat_map(|j| model.cert_nodes(j)) {
        for a in 0..2 {
            lo[a] = lo[a].min(q[a]);
            hi[a] = hi[a].max(q[a]);
        }
    }
    let reach = model.budget.range_m(c_db).clamp(100.0, 5000.0);
    let (wx, wy) = (hi[0] - lo[0] + 2.0 * reach, hi[1] - lo[1] + 2.0 * reach);
    let step = (wx * wy / 3000.0).sqrt().max(50.0);
    let a = &s.airspace;
    let zs = [a.z_min_m, 0.5 * (a.z_min_m + a.z_max_m), a.z_max_m];
    let (nx, ny) = ((wx / step) as usize + 1, (wy / step) as usize + 1);
    let mut points = Vec::with_capacity(nx * ny * zs.len());
    for ix in 0..nx {
        for iy in 0..ny {
            for &z in &zs {
                points.push([lo[0] - reach + ix as f64 * step, lo[1] - reach + iy as f64 * step, z]);
            }
        }
    }
    (points, step)
}

/// The current circles' terms, kept up to date as one circle moves at a time, so that a
/// move costs O(M + N) terms rather than [`certify`]'s O(N·M + N²).
struct Team {
    terms: Vec<CircleTerms>,
    /// `pair[a][b]`, b < a: the (11) margin of circles a and b.
    pair: Vec<Vec<f64>>,
    /// The pairs of negative margin, in pair order.
    negative: std::collections::BTreeSet<(usize, usize)>,
    /// Per row a, its two smallest margins and their b (∞ and `usize::MAX` when missing).
    row_best: Vec<[(f64, usize); 2]>,
}

/// No margin.
const NONE: (f64, usize) = (f64::INFINITY, usize::MAX);

impl Team {
    fn new(model: &Model, circles: &[Loiter], sag: &[f64], slack_m: f64) -> Self {
        let terms = circles.iter().zip(&model.kinematics).map(|(c, k)| CircleTerms::of(model, c, k, slack_m)).collect();
        let pair: Vec<Vec<f64>> = (0..circles.len())
            .map(|a| (0..a).map(|b| pair_margin(model, &circles[a], &circles[b], sag[a] + sag[b], slack_m)).collect())
            .collect();
        let negative = pair
            .iter()
            .enumerate()
            .flat_map(|(a, row)| (0..a).filter(|&b| row[b] < 0.0).map(move |b| (a, b)))
            .collect();
        let row_best = pair.iter().map(|row| Self::best_two(row)).collect();
        Self { terms, pair, negative, row_best }
    }

    fn best_two(row: &[f64]) -> [(f64, usize); 2] {
        let mut best = [NONE; 2];
        for (b, &m) in row.iter().enumerate() {
            Self::offer(&mut best, (m, b));
        }
        best
    }

    fn offer(best: &mut [(f64, usize); 2], e: (f64, usize)) {
        if e.0 < best[0].0 {
            best[1] = best[0];
            best[0] = e;
        } else if e.0 < best[1].0 {
            best[1] = e;
        }
    }

    fn set_pair(&mut self, a: usize, b: usize, m: f64) {
        self.pair[a][b] = m;
        if m < 0.0 {
            self.negative.insert((a, b));
        } else {
            self.negative.remove(&(a, b));
        }
    }

    /// Circle i has become `circles[i]`.
    fn moved(&mut self, model: &Model, circles: &[Loiter], sag: &[f64], i: usize, slack_m: f64) {
        self.terms[i] = CircleTerms::of(model, &circles[i], &model.kinematics[i], slack_m);
        let margin = |a: usize, b: usize| pair_margin(model, &circles[a], &circles[b], sag[a] + sag[b], slack_m);
        for b in 0..i {
            self.set_pair(i, b, margin(i, b));
        }
        self.row_best[i] = Self::best_two(&self.pair[i]);
        for a in i + 1..circles.len() {
            let m = margin(a, i);
            self.set_pair(a, i, m);
            let best = &mut self.row_best[a];
            if best.iter().any(|e| e.1 == i) {
                *best = Self::best_two(&self.pair[a]);
            } else {
                Self::offer(best, (m, i));
            }
        }
    }

    /// The smallest margin of the pairs that do not involve circle `skip`.
    fn worst_without(&self, skip: usize) -> Option<f64> {
        (1..self.pair.len())
            .filter(|&a| a != skip)
            .filter_map(|a| self.row_best[a].iter().find(|e| e.1 != skip && e.1 != usize::MAX).map(|e| e.0))
            .reduce(f64::min)
    }

    /// [`certify`] of `circles`, bit for bit, from the kept terms.
    fn formation(&self, model: &Model, circles: &[Loiter], c_db: f64, slack_m: f64) -> Formation {
        Formation { circles: circles.to_vec(), ..tally(model, c_db, slack_m, &self.terms, self) }
    }
}

impl PairMargins for Team {
    fn worst(&self) -> Option<f64> {
        self.worst_without(usize::MAX)
    }

    fn each_negative(&self, mut f: impl FnMut(f64)) {
        for &(a, b) in &self.negative {
            f(self.pair[a][b]);
        }
    }
}

/// The terms of [`certify`] that do not involve UAV `i`, so that a trial circle for UAV i is
/// judged in O(M + N).
struct Others {
    /// Per node, Σ over the other UAVs of their SNR terms.
    snr: Vec<f64>,
    /// The other UAVs' (12) shortfall and worst margin.
    distance: (f64, f64),
    /// The other pairs' (11) shortfall and worst margin.
    separation: (f64, f64),
    /// The other circles' obstacle shortfall, and whether they are all clear.
    obstacles: (f64, bool),
    /// The other circles by centre x, for the pairs a trial circle can come close to.
    by_x: Vec<(f64, usize)>,
    /// The largest radius plus sagitta among the other circles, m.
    widest_m: f64,
    /// (10) holds with room to spare above this combined SNR, so such nodes add no shortfall
    /// and only the weakest node's margin needs a logarithm.
    safe_snr: f64,
}

/// What a trial circle of UAV i brings on its own: per node, its SNR term and closest approach
/// ([`CircleTerms`]), and whether it keeps clear of obstacles.
#[derive(Clone, Copy)]
struct Own<'a> {
    snr: &'a [f64],
    nearest: &'a [f64],
    clear: bool,
}

impl Others {
    #[allow(clippy::too_many_arguments)]
    fn new(model: &Model, team: &Team, circles: &[Loiter], sag: &[f64], i: usize, c_db: f64, slack_m: f64) -> Self {
        let n = team.terms.len();
        let mut snr = vec![0.0; model.nodes.len()];
        let mut distance = (0.0, f64::INFINITY);
        let mut obstacles = (0.0, true);
        for (h, t) in team.terms.iter().enumerate().filter(|(h, _)| *h != i) {
            for (j, f) in snr.iter_mut().enumerate() {
                *f += t.snr[j];
                let m = t.nearest[j] - slack_m - model.mean_distance_min_m[h];
                distance = (distance.0 + (-m).max(0.0) / 100.0, distance.1.min(m));
            }
            if !t.clear {
                obstacles = (obstacles.0 + 1.0, false);
            }
        }
        // The other pairs' (11): a margin ≥ 0 would add exactly 0 to the shortfall.
        let mut separation = (0.0, team.worst_without(i).unwrap_or(f64::INFINITY));
        for &(a, b) in team.negative.iter().filter(|&&(a, b)| a != i && b != i) {
            separation.0 += -team.pair[a][b] / 100.0;
        }
        let mut by_x: Vec<(f64, usize)> = (0..n).filter(|&h| h != i).map(|h| (circles[h].centre[0], h)).collect();
        by_x.sort_by(|a, b| a.0.total_cmp(&b.0));
        let widest_m = (0..n).filter(|&h| h != i).map(|h| circles[h].radius_m + sag[h]).fold(0.0, f64::max);
        let safe_snr = crate::model::channel::db_to_linear(c_db) * (1.0 + 1e-9);
        Self { snr, distance, separation, obstacles, by_x, widest_m, safe_snr }
    }

    /// The team's figures with UAV i on `c` (its sagitta `sag_i`, its own terms `own`): a
    /// [`Formation`] without its circles, whose shortfall and margins equal [`certify`]'s up to
    /// rounding.
    #[allow(clippy::too_many_arguments)]
    fn trial(
        &self,
        model: &Model,
        circles: &[Loiter],
        sag: &[f64],
        i: usize,
        c: &Loiter,
        own: Own<'_>,
        c_db: f64,
        slack_m: f64,
        close: &mut Vec<(usize, f64)>,
    ) -> Formation {
        let mut shortfall = self.distance.0 + self.separation.0 + self.obstacles.0;
        let mut distance_margin_m = self.distance.1;
        let mut obstacles_clear = self.obstacles.1;
        if !own.clear {
            obstacles_clear = false;
            shortfall += 1.0;
        }
        let mut weakest = f64::INFINITY;
        for j in 0..model.nodes.len() {
            let f = self.snr[j] + own.snr[j];
            weakest = weakest.min(f);
            if f <= self.safe_snr {
                let m = linear_to_db(f) - c_db; // (10)
                shortfall += (-m).max(0.0);
            }
            let d = own.nearest[j] - slack_m - model.mean_distance_min_m[i]; // (12)
            distance_margin_m = distance_margin_m.min(d);
            shortfall += (-d).max(0.0) / 100.0;
        }
        let snr_margin_db = if model.nodes.is_empty() { f64::INFINITY } else { linear_to_db(weakest) - c_db };
        let mut sep = (circles.len() > 1).then_some(self.separation.1);
        self.close_pairs(model, circles, sag, i, c, slack_m, close);
        for &(_, m) in close.iter() {
            sep = Some(sep.map_or(m, |s| s.min(m)));
            shortfall += (-m).max(0.0) / 100.0; // (11)
        }
        Formation {
            circles: Vec::new(),
            threshold_db: c_db,
            slack_m,
            snr_margin_db,
            distance_margin_m,
            separation_margin_m: sep,
            shortfall,
            obstacles_clear,
        }
    }

    /// The (11) margins between `c` (UAV i's trial circle) and the other circles, in team order,
    /// leaving out those at least 1 m above both 0 and the other pairs' worst margin: they change
    /// neither the shortfall nor the worst margin; into `close`.
    #[allow(clippy::too_many_arguments)]
    fn close_pairs(
        &self,
        model: &Model,
        circles: &[Loiter],
        sag: &[f64],
        i: usize,
        c: &Loiter,
        slack_m: f64,
        close: &mut Vec<(usize, f64)>,
    ) {
        close.clear();
        let margin = |h: usize| (h, pair_margin(model, c, &circles[h], sag[i] + sag[h], slack_m));
        let bound = self.separation.1.max(0.0) + 1.0;
        if !bound.is_finite() {
            close.extend((0..circles.len()).filter(|&h| h != i).map(margin));
            return;
        }
        // A pair's margin is at least max(centre gap − both radii, altitude gap) − both
        // sagittas − 2ε − d_safe.
        let fixed = sag[i] + 2.0 * slack_m + model.d_safe_m;
        let reach = bound + fixed + self.widest_m + c.radius_m;
        let lo = self.by_x.partition_point(|&(x, _)| x < c.centre[0] - reach);
        close.extend(
            self.by_x[lo..]
                .iter()
                .take_while(|&&(x, _)| x <= c.centre[0] + reach)
                .filter(|&&(_, h)| {
                    let o = &circles[h];
                    let need = bound + fixed + sag[h];
                    let (dx, dy) = (c.centre[0] - o.centre[0], c.centre[1] - o.centre[1]);
                    let far = need + c.radius_m + o.radius_m;
                    (c.z_m - o.z_m).abs() < need && dx * dx + dy * dy < far * far
                })
                .map(|&(_, h)| margin(h)),
        );
        close.sort_unstable_by_key(|&(h, _)| h);
    }
}

/// The [`CircleTerms`] of one class of circle (radius, turn and turn per slot) at each grid
/// point, flat: point k's node j at `k·M + j`.
#[derive(Default)]
struct OnGrid {
    /// [`class_of`] of the circles, `None` before the first fill.
    class: Option<(u64, Choice, u64)>,
    snr: Vec<f64>,
    nearest: Vec<f64>,
    clear: Vec<bool>,
}

impl OnGrid {
    fn fill(&mut self, model: &Model, points: &[Point], shape: &Loiter, kin: &Kinematics, slack_m: f64) {
        let m = model.nodes.len();
        self.class = Some(class_of(shape, kin));
        self.snr.clear();
        self.nearest.clear();
        self.clear.clear();
        for p in points {
            let c = Loiter { centre: [p[0], p[1]], z_m: p[2], ..*shape };
            self.snr.extend((0..m).map(|j| circle_snr(model, &c, j, slack_m)));
            self.nearest.extend((0..m).map(|j| c.min_distance_to(model.cert_nodes(j))));
            self.clear.push(circle_clear(model, &c, kin, slack_m));
        }
    }
}

/// What a circle's [`CircleTerms`] depend on besides its centre and altitude.
fn class_of(shape: &Loiter, kin: &Kinematics) -> (u64, Choice, u64) {
    (shape.radius_m.to_bits(), shape.turn, kin.turn_rad.to_bits())
}

/// Per class of UAV circle, its terms on the grid, computed once for the whole search.
struct GridTerms {
    classes: Vec<OnGrid>,
    /// Grid points × nodes still free: a class's terms are kept only while they fit.
    room: usize,
    /// The terms of a class that did not fit, of the UAV being moved.
    scratch: OnGrid,
}

impl GridTerms {
    /// At most `room` grid terms kept.
    fn new(room: usize) -> Self {
        Self { classes: Vec::new(), room, scratch: OnGrid::default() }
    }

    /// The terms of `shape` (of a UAV with `kin`) at every grid point.
    fn of(&mut self, model: &Model, points: &[Point], shape: &Loiter, kin: &Kinematics, slack_m: f64) -> &OnGrid {
        let class = Some(class_of(shape, kin));
        if let Some(k) = self.classes.iter().position(|c| c.class == class) {
            return &self.classes[k];
        }
        let size = points.len() * model.nodes.len().max(1);
        if size <= self.room {
            self.room -= size;
            let mut on = OnGrid::default();
            on.fill(model, points, shape, kin, slack_m);
            self.classes.push(on);
            return self.classes.last().expect("just pushed");
        }
        self.scratch.fill(model, points, shape, kin, slack_m);
        &self.scratch
    }
}

/// The best formation [`search`] finds for `s` at threshold `c_db`, certified or not; `None`
/// only when some UAV has no loiter circle (U_i·τ a whole number of turns).
pub fn search(s: &Scenario, c_db: f64, opts: &FormationSearch) -> Option<Formation> {
    search_with(s, &Model::new(s), c_db, opts)
}

/// [`search`] against `model` (e.g. a planner's, whose d_safe includes its margins).
pub(crate) fn search_with(s: &Scenario, model: &Model, c_db: f64, opts: &FormationSearch) -> Option<Formation> {
    search_observed(s, model, c_db, opts, &|_, _| {})
}

/// [`search_with`], calling `progress(done, total)` with the trials judged so far and the most
/// it will judge (fewer when a level stops improving early).
pub(crate) fn search_observed(
    s: &Scenario,
    model: &Model,
    c_db: f64,
    opts: &FormationSearch,
    progress: &dyn Fn(u64, u64),
) -> Option<Formation> {
    let n = s.uavs.len();
    let shapes: Vec<Loiter> = model.kinematics.iter().map(|k| shape(k, Choice::Plus)).collect::<Option<Vec<_>>>()?;
    let sag: Vec<f64> = shapes.iter().zip(&model.kinematics).map(|(c, k)| c.sagitta_m(k)).collect();
    let (points, step) = grid(s, model, c_db);
    let at = |i: usize, p: &Point| Loiter { centre: [p[0], p[1]], z_m: p[2], ..shapes[i] };
    let m_nodes = model.nodes.len();
    let own_ok = |i: usize, c: &Loiter| {
        (0..m_nodes).all(|j| c.min_distance_to(model.cert_nodes(j)) - opts.slack_m >= model.mean_distance_min_m[i])
    };
    let streams = Streams::new(opts.seed);
    let centroid = {
        let m = m_nodes as f64;
        let first = |j: usize| model.cert_nodes(j)[0];
        [(0..m_nodes).map(|j| first(j)[0]).sum::<f64>() / m, (0..m_nodes).map(|j| first(j)[1]).sum::<f64>() / m]
    };
    let per_restart = 4.0 * n as f64 * points.len() as f64 * (model.nodes.len() + n) as f64;
    let restarts = opts.restarts.min((1.5e8 / per_restart) as usize);
    let mut best: Option<(Rank, Formation)> = None;
    // At most 2²² grid terms (64 MiB) kept across the search.
    let mut grid_terms = GridTerms::new(1 << 22);
    const SWEEPS: [u64; 4] = [4, 8, 8, 8];
    let trials = |level: usize| if level == 0 { points.len() as u64 } else { 26 };
    let per_level = |level: usize| SWEEPS[level] * n as u64 * trials(level);
    let total = (restarts as u64 + 1) * (0..SWEEPS.len()).map(per_level).sum::<u64>();
    let mut done = 0;
    for restart in 0..=restarts {
        let mut circles: Vec<Loiter> = Vec::with_capacity(n);
        if restart == 0 {
            // Each UAV where its own worst SNR is largest among the centres meeting (12).
            for i in 0..n {
                let own = |c: &Loiter| (0..m_nodes).map(|j| c.max_distance_to(model.cert_nodes(j))).fold(0.0, f64::max);
                let c = points
                    .iter()
                    .map(|p| at(i, p))
                    .filter(|c| own_ok(i, c))
                    .min_by(|a, b| own(a).total_cmp(&own(b)))
                    .unwrap_or_else(|| at(i, &points[0]));
                circles.push(c);
            }
        } else {
            let mut rng = streams.rng(Purpose::Other, restart, 0);
            for i in 0..n {
                circles.push(at(i, &points[rng.random_range(0..points.len())]));
            }
        }
        let mut team = Team::new(model, &circles, &sag, opts.slack_m);
        let mut current = team.formation(model, &circles, c_db, opts.slack_m);
        let mut rank = Rank::of(&current, &circles, centroid);
        // Coordinate ascent on the grid, then on finer grids around each centre.
        let mut moves: Vec<Point> = Vec::new();
        for (level, &sweeps) in SWEEPS.iter().enumerate() {
            if level > 0 {
                let d = step / f64::powi(2.0, level as i32);
                let dz = (s.airspace.z_max_m - s.airspace.z_min_m) / f64::powi(2.0, level as i32 + 2);
                moves = [-1.0, 0.0, 1.0]
                    .iter()
                    .flat_map(|&a| {
                        [-1.0, 0.0, 1.0]
                            .iter()
                            .flat_map(move |&b| [-1.0, 0.0, 1.0].map(move |c| [a * d, b * d, c * dz]))
                    })
                    .filter(|m| *m != [0.0; 3])
                    .collect();
            }
            let level_done = done + per_level(level);
            for _sweep in 0..sweeps {
                let mut improved = false;
                for i in 0..n {
                    done += trials(level);
                    progress(done, total);
                    let others = Others::new(model, &team, &circles, &sag, i, c_db, opts.slack_m);
                    let base = circles[i];
                    let spread_without =
                        rank.spread_m - (base.centre[0] - centroid[0]).hypot(base.centre[1] - centroid[1]);
                    let judge = |c: &Loiter, own: Own<'_>, close: &mut Vec<(usize, f64)>| {
                        let t = others.trial(model, &circles, &sag, i, c, own, c_db, opts.slack_m, close);
                        Rank {
                            shortfall: t.shortfall,
                            robustness: t.robustness().min(ENOUGH_ROBUSTNESS),
                            spread_m: spread_without + (c.centre[0] - centroid[0]).hypot(c.centre[1] - centroid[1]),
                        }
                    };
                    // Every trial judged (in parallel), then the first best in trial order.
                    let judged: Vec<(Rank, Loiter)> = if level == 0 {
                        let on = grid_terms.of(model, &points, &shapes[i], &model.kinematics[i], opts.slack_m);
                        points
                            .par_iter()
                            .enumerate()
                            .map_init(Vec::new, |close, (k, p)| {
                                let own = Own {
                                    snr: &on.snr[k * m_nodes..(k + 1) * m_nodes],
                                    nearest: &on.nearest[k * m_nodes..(k + 1) * m_nodes],
                                    clear: on.clear[k],
                                };
                                let c = at(i, p);
                                (judge(&c, own, close), c)
                            })
                            .collect()
                    } else {
                        let mut close = Vec::new();
                        moves
                            .iter()
                            .map(|m| [base.centre[0] + m[0], base.centre[1] + m[1], base.z_m + m[2]])
                            .filter(|p| s.airspace.contains(p[2]))
                            .map(|p| {
                                let c = at(i, &p);
                                let t = CircleTerms::of(model, &c, &model.kinematics[i], opts.slack_m);
                                (judge(&c, Own { snr: &t.snr, nearest: &t.nearest, clear: t.clear }, &mut close), c)
                            })
                            .collect()
                    };
                    let mut best_trial: Option<(Rank, Loiter)> = None;
                    for (r, c) in judged {
                        if r.better_than(best_trial.as_ref().map_or(&rank, |b| &b.0)) {
                            best_trial = Some((r, c));
                        }
                    }
                    if let Some((_, c)) = best_trial {
                        circles[i] = c;
                        team.moved(model, &circles, &sag, i, opts.slack_m);
                        let exact = team.formation(model, &circles, c_db, opts.slack_m);
                        let exact_rank = Rank::of(&exact, &circles, centroid);
                        if exact_rank.better_than(&rank) {
                            current = exact;
                            rank = exact_rank;
                            improved = true;
                        } else {
                            circles[i] = base;
                            team.moved(model, &circles, &sag, i, opts.slack_m);
                        }
                    }
                }
                if !improved {
                    break;
                }
            }
            if done != level_done {
                done = level_done;
                progress(done, total);
            }
        }
        if best.as_ref().is_none_or(|b| rank.better_than(&b.0)) {
            best = Some((rank, current));
        }
    }
    best.map(|b| b.1)
}

/// A lower bound on the time UAV `kin` needs from `start` to reach circle `c`: the horizontal
/// distance to the circle (centre distance less radius) at speed V_i, or the climb at W_i,
/// whichever is longer, s.
pub fn uav_arrival_lower_bound_s(kin: &Kinematics, slot_s: f64, start: &UavState, c: &Loiter) -> f64 {
    let [x, y, z] = start.position_m;
    let horizontal = ((x - c.centre[0]).hypot(y - c.centre[1]) - c.radius_m).max(0.0);
    let v = kin.step_m / slot_s;
    let w = kin.climb_m / slot_s;
    (horizontal / v).max((z - c.z_m).abs() / w)
}

/// The stationary obstacles no UAV of the band `band` can fly over or under (their solid spans
/// every altitude of the band strictly, so that not even its top or bottom surface is free) and
/// that keep out of the disc of `circle`: the ones a lower bound on the way to the circle must
/// go around. (A kept obstacle misses the disc, so the last leg from the circle to its centre
/// meets none of them, and a path to the circle is at least the route to the centre less the
/// radius.)
fn walls_around(obstacles: &[Obstacle], band: Airspace, circle: &Loiter) -> Vec<Vec<[f64; 2]>> {
    obstacles
        .iter()
        .filter(|o| !o.is_moving() && o.z_min_m < band.z_min_m && o.z_max_m > band.z_max_m)
        .filter(|o| o.horizontal_distance_m(circle.centre) > circle.radius_m)
        .map(crate::model::routes::inner_footprint)
        .collect()
}

/// A lower bound on the time UAV `kin` needs from `start` to reach circle `c` when stationary
/// obstacles that span the altitude band stand in the way: the shortest route around their
/// footprints ([`crate::model::routes`]) to the circle's centre, less the radius, at V_i, or the
/// climb at W_i, whichever is longer, s; [`uav_arrival_lower_bound_s`] without such obstacles, and ∞
/// when every way is closed.
pub fn uav_arrival_lower_bound_around_s(
    obstacles: &[Obstacle],
    kin: &Kinematics,
    slot_s: f64,
    start: &UavState,
    c: &Loiter,
) -> f64 {
    let straight = uav_arrival_lower_bound_s(kin, slot_s, start, c);
    let walls = walls_around(obstacles, kin.airspace, c);
    if walls.is_empty() {
        return straight;
    }
    let (route_m, _) =
        crate::model::routes::Routes::exact(walls, c.centre).distance([start.position_m[0], start.position_m[1]]);
    let v = kin.step_m / slot_s;
    straight.max((route_m - c.radius_m).max(0.0) / v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_cases_have_certified_formations_that_certify_from_scratch() {
        for (stem, text) in crate::scenarios::PAPER_CASES {
            let s = Scenario::from_toml_str(text).unwrap();
            let c = s.eavesdropping.max_threshold_db();
            let f = search(&s, c, &FormationSearch::default()).unwrap();
            assert!(f.is_certified(), "{stem}: {f:?}");
            let again = certify(&Model::new(&s), &f.circles, c, 0.0);
            assert_eq!(again, f, "{stem}: the reported figures are certify's");
        }
    }

    /// Circles of every UAV at random within 400 m of the first node, so that pairs come close.
    fn crowded(s: &Scenario, model: &Model, seed: u64) -> Vec<Loiter> {
        let mut rng = Streams::new(seed).rng(Purpose::Other, 0, 0);
        let q = model.nodes[0];
        let a = &s.airspace;
        model
            .kinematics
            .iter()
            .map(|k| Loiter {
                centre: [q[0] + rng.random_range(-400.0..400.0), q[1] + rng.random_range(-400.0..400.0)],
                z_m: rng.random_range(a.z_min_m..=a.z_max_m),
                ..shape(k, Choice::Plus).unwrap()
            })
            .collect()
    }

    #[test]
    fn kept_terms_and_trials_agree_with_certify_from_scratch() {
        for (stem, text) in crate::scenarios::PAPER_CASES {
            let s = Scenario::from_toml_str(text).unwrap();
            let model = Model::new(&s);
            let c_db = s.eavesdropping.max_threshold_db();
            for (seed, slack_m) in [(1, 0.0), (2, 15.0), (3, 40.0)] {
                let mut circles = crowded(&s, &model, seed);
                let sag = sagittas(&model, &circles);
                let mut team = Team::new(&model, &circles, &sag, slack_m);
                assert_eq!(team.formation(&model, &circles, c_db, slack_m), certify(&model, &circles, c_db, slack_m));
                let elsewhere = crowded(&s, &model, seed + 100);
                for i in 0..circles.len() {
                    let others = Others::new(&model, &team, &circles, &sag, i, c_db, slack_m);
                    let c = elsewhere[i];
                    let own = CircleTerms::of(&model, &c, &model.kinematics[i], slack_m);
                    let own = Own { snr: &own.snr, nearest: &own.nearest, clear: own.clear };
                    let t = others.trial(&model, &circles, &sag, i, &c, own, c_db, slack_m, &mut Vec::new());
                    circles[i] = c;
                    let exact = certify(&model, &circles, c_db, slack_m);
                    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + b.abs());
                    assert!(close(t.shortfall, exact.shortfall), "{stem} uav {i}: {t:?} vs {exact:?}");
                    assert!(close(t.snr_margin_db, exact.snr_margin_db), "{stem} uav {i}");
                    assert!(close(t.distance_margin_m, exact.distance_margin_m), "{stem} uav {i}");
                    match (t.separation_margin_m, exact.separation_margin_m) {
                        (Some(a), Some(b)) => assert!(close(a, b), "{stem} uav {i}: {a} vs {b}"),
                        (a, b) => assert_eq!(a, b, "{stem} uav {i}"),
                    }
                    assert_eq!(t.obstacles_clear, exact.obstacles_clear, "{stem} uav {i}");
                    team.moved(&model, &circles, &sag, i, slack_m);
                    assert_eq!(team.formation(&model, &circles, c_db, slack_m), exact, "{stem} uav {i}");
                }
            }
        }
    }

    #[test]
    fn slack_and_restarts_only_make_the_certificate_stricter_or_the_search_better() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let m = Model::new(&s);
        let one = search(&s, 3.0, &FormationSearch { restarts: 0, ..Default::default() }).unwrap();
        let more = search(&s, 3.0, &FormationSearch::default()).unwrap();
        let centroid = [0.0, 650.0 / 3.0];
        let (r1, r2) = (Rank::of(&one, &one.circles, centroid), Rank::of(&more, &more.circles, centroid));
        assert!(!r1.better_than(&r2), "restarts keep the best: {one:?} vs {more:?}");
        // The same circles with slack ε: every margin shrinks (SNR by the distance, (12) by ε,
        // (11) by 2ε).
        let tight = certify(&m, &more.circles, 3.0, 25.0);
        assert!(tight.snr_margin_db < more.snr_margin_db);
        assert!((tight.distance_margin_m - (more.distance_margin_m - 25.0)).abs() < 1e-9);
        assert!((tight.separation_margin_m.unwrap() - (more.separation_margin_m.unwrap() - 50.0)).abs() < 1e-9);
        // Determinism.
        assert_eq!(search(&s, 3.0, &FormationSearch::default()).unwrap(), more);
    }

    #[test]
    fn an_impossible_threshold_gives_the_best_uncertified_formation() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE6).unwrap();
        let f = search(&s, 14.0, &FormationSearch { restarts: 1, ..Default::default() }).unwrap();
        assert!(!f.is_certified() && f.shortfall > 0.0, "{f:?}");
        assert!(f.snr_margin_db < 0.0 || f.distance_margin_m < 0.0 || f.separation_margin_m.unwrap() < 0.0);
    }

    #[test]
    fn arrival_bound_by_hand() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        let m = Model::new(&s);
        let c = Loiter { centre: [0.0, 1000.0], radius_m: 15.0, z_m: 300.0, turn: Choice::Plus };
        let start = UavState { position_m: [0.0, -300.0, 400.0], heading_rad: 0.0 };
        // 1300 − 15 = 1285 m at 30 m/s = 42.83 s; 100 m of climb at 10 m/s = 10 s.
        let lb = uav_arrival_lower_bound_s(&m.kinematics[0], 1.0, &start, &c);
        assert!((lb - 1285.0 / 30.0).abs() < 1e-9, "{lb}");
        let low = UavState { position_m: [0.0, 985.0, 201.0], heading_rad: 0.0 };
        assert!((uav_arrival_lower_bound_s(&m.kinematics[0], 1.0, &low, &c) - 9.9).abs() < 1e-9);
    }

    #[test]
    fn arrival_bound_around_a_wall_by_hand() {
        use crate::model::obstacle::Shape;
        let s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        let m = Model::new(&s);
        let kin = &m.kinematics[0];
        let c = Loiter { centre: [0.0, 1000.0], radius_m: 15.0, z_m: 400.0, turn: Choice::Plus };
        let start = UavState { position_m: [0.0, -300.0, 400.0], heading_rad: 0.0 };
        let wall = |z_max_m: f64| Obstacle {
            name: "wall".into(),
            shape: Shape::Prism { footprint_m: vec![[-400.0, 0.0], [400.0, 0.0], [400.0, 20.0], [-400.0, 20.0]] },
            z_min_m: 0.0,
            z_max_m,
            track: None,
        };
        // Above the ceiling (600 m): round a corner, (±400, 0) then (±400, 20).
        let route = 400.0f64.hypot(300.0) + 20.0 + 400.0f64.hypot(980.0) - 15.0;
        let lb = uav_arrival_lower_bound_around_s(&[wall(1000.0)], kin, 1.0, &start, &c);
        assert!((lb - route / 30.0).abs() < 1e-9, "{lb} vs {}", route / 30.0);
        // Up to the ceiling exactly: its top surface is free to fly on, so the straight bound.
        let straight = uav_arrival_lower_bound_s(kin, 1.0, &start, &c);
        assert_eq!(uav_arrival_lower_bound_around_s(&[wall(600.0)], kin, 1.0, &start, &c), straight);
        // A wall that reaches into the circle's disc is left out (the bound stays valid).
        let mut near = wall(1000.0);
        near.shape =
            Shape::Prism { footprint_m: vec![[-400.0, 990.0], [400.0, 990.0], [400.0, 995.0], [-400.0, 995.0]] };
        assert_eq!(uav_arrival_lower_bound_around_s(&[near], kin, 1.0, &start, &c), straight);
    }
}
