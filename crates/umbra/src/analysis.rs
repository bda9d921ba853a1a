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

/// The better of the team's start circles, each UAV turning the way whose circle is better alone.
fn best_start(model: &Model, start: &[UavState], c_db: f64) -> Option<Placement> {
    let mut circles = Vec::new();
    for (k, st) in model.kinematics.iter().zip(start) {
        let options: Vec<Loiter> =
            [Choice::Minus, Choice::Plus].iter().filter_map(|t| Loiter::from_state(k, st, *t)).collect();
        circles.push(*options.first()?);
    }
    // Try every direction assignment for small teams; otherwise keep the first.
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

/// Coordinate ascent over circle centres on a grid around the nodes (50 m, coarser for wide
/// layouts, at most about 3000 centres per altitude), at three altitudes: each UAV in turn
/// moves to the centre that most improves the team's worst margin.
fn search_placement(s: &Scenario, model: &Model, c_db: f64) -> Option<Placement> {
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
    let circle = |i: usize, p: &Point| -> Option<Loiter> {
        let k = &model.kinematics[i];
        let l = Loiter::from_state(k, &UavState { position_m: *p, heading_rad: 0.0 }, Choice::Plus)?;
        // Centre the circle on the grid point.
        Some(Loiter { centre: [p[0], p[1]], ..l })
    };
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
    for _sweep in 0..6 {
        let mut improved = false;
        for i in 0..circles.len() {
            for p in &grid {
                let Some(c) = circle(i, p) else { continue };
                let old = circles[i];
                circles[i] = c;
                let trial = certify(model, &circles, c_db);
                if trial.better_than(&current) {
                    current = trial;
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
    current.is_certified().then_some(current)
}

#[cfg(test)]
mod tests {
    use super::*;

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
