//! Before flying: can a scenario be flown with E = 1?
//!
//! [`diagnose`] gives three kinds of answer:
//!
//! - **Proofs of infeasibility** ([`InfeasibilityProof`]), each a bound that no plan can beat:
//!   a node that even the whole team hovering at the altitude floor directly above it
//!   cannot hear at C; a first slot that (10) cannot meet from the start states (every UAV
//!   closes at most one step); a lone UAV whose D_i exceeds its hearing range; a node under a
//!   no-fly zone that no UAV can come close enough to; a node too far from the operating area
//!   for the whole team at its nearest point to hear it; a UAV whose every first move enters an
//!   obstacle or leaves the operating area. Under the outage criterion the (10) proofs use the necessary condition
//!   Σ_i w_ij ≥ (1 − ε)·C (Markov's inequality: P(F ≥ C) ≤ E\[F\]/C).
//! - **Whether the start is certified**: whether the team could loiter from its start states
//!   forever with (10)–(12) holding (the terminal set of planner `rrt`).
//! - **A target formation** ([`crate::plan::formation`]), found by a deterministic search: circles,
//!   one per UAV, on which the team can loiter forever, with the time each UAV needs at least
//!   to reach its circle. Finding a certified one shows the scenario admits E = 1 once the
//!   team gets there; not finding one is not a proof.

use crate::model::channel::linear_to_db;
use crate::model::dynamics::{Choice, Control, UavState};
use crate::model::loiter::Loiter;
use crate::model::{Model, Point, distance};
use crate::plan::formation::{self, Formation, FormationSearch};
use crate::scenario::Scenario;
use rayon::prelude::*;

/// A proof that no plan meets (10)–(12) throughout.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum InfeasibilityProof {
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
    /// Node `node` lies under stationary no-fly zones that span the whole altitude band: no UAV
    /// comes within `closest_m` of it, where the team gives at best `best_db`.
    Shadowed {
        /// Node index.
        node: usize,
        /// The threshold, dB.
        threshold_db: f64,
        /// The closest any UAV can be, m.
        closest_m: f64,
        /// The best F_j, dB.
        best_db: f64,
    },
    /// Node `node` is at least `closest_m` from every point of the operating area within the
    /// altitude band, where even the whole team gives at best `best_db`.
    OutOfArea {
        /// Node index.
        node: usize,
        /// The threshold, dB.
        threshold_db: f64,
        /// The closest any UAV can be, m.
        closest_m: f64,
        /// The best F_j, dB.
        best_db: f64,
    },
    /// Every move (13) allows UAV `uav` in its first slot enters obstacle `obstacle` (or
    /// another), or leaves the operating area (`obstacle` is then the number of obstacles): a
    /// violation cannot be avoided.
    Blocked {
        /// UAV index.
        uav: usize,
        /// The obstacle its straight-and-level move enters.
        obstacle: usize,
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

impl InfeasibilityProof {
    /// A sentence for `umbra check`, naming nodes by name.
    pub fn describe(&self, s: &Scenario) -> String {
        let name = |j: usize| s.nodes.get(j).map_or("?", |n| n.name.as_str());
        match self {
            InfeasibilityProof::Unreachable { node, threshold_db, best_db } => format!(
                "`{}` cannot be heard at C = {threshold_db} dB even with every UAV at the altitude floor directly above it (best F = {best_db:.2} dB): (10) is infeasible",
                name(*node)
            ),
            InfeasibilityProof::FirstSlot { node, threshold_db, best_db } => format!(
                "from the start states, `{}` cannot reach C = {threshold_db} dB at step 1 (best F = {best_db:.2} dB with every UAV closing a full step): (10) fails at once",
                name(*node)
            ),
            InfeasibilityProof::Shadowed { node, threshold_db, closest_m, best_db } => format!(
                "`{}` lies under no-fly zones spanning the whole altitude band: no UAV comes within {closest_m:.1} m of it, where even the whole team gives F = {best_db:.2} dB < C = {threshold_db} dB: (10) is infeasible",
                name(*node)
            ),
            InfeasibilityProof::OutOfArea { node, threshold_db, closest_m, best_db } => format!(
                "`{}` is at least {closest_m:.1} m from every point of the operating area `{}` in the altitude band, where even the whole team gives F = {best_db:.2} dB < C = {threshold_db} dB: (10) is infeasible",
                name(*node),
                s.solid_name(s.obstacles.len())
            ),
            InfeasibilityProof::Blocked { uav, obstacle } if *obstacle == s.obstacles.len() => format!(
                "every move of `{}` in its first slot leaves the operating area `{}`: a violation cannot be avoided",
                s.uavs.get(*uav).map_or("?", |u| u.name.as_str()),
                s.solid_name(*obstacle)
            ),
            InfeasibilityProof::Blocked { uav, obstacle } => format!(
                "every move of `{}` in its first slot enters an obstacle (straight and level enters `{}`): a collision cannot be avoided",
                s.uavs.get(*uav).map_or("?", |u| u.name.as_str()),
                s.solid_name(*obstacle)
            ),
            InfeasibilityProof::LoneRange { node, mean_distance_min_m, range_m } => format!(
                "the lone UAV must average at least D = {mean_distance_min_m} m from `{}` but hears it only within {range_m:.1} m: (10) and (12) cannot both hold",
                name(*node)
            ),
        }
    }
}

/// What [`diagnose`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// Proofs that E = 1 is impossible (empty when none was found).
    pub proofs: Vec<InfeasibilityProof>,
    /// The largest threshold of the mission, dB.
    pub max_threshold_db: f64,
    /// The best of the start's loiter circles over the turn assignments, certified or not
    /// (`None` only when a UAV has no loiter circle): where a start is not certified, its
    /// margins say which constraint fails and by how much.
    pub start: Option<Formation>,
    /// The best target formation the search found, certified or not (`None` only when a UAV
    /// has no loiter circle).
    pub formation: Option<Formation>,
    /// Per UAV, a lower bound on the time to reach its circle of `formation` around the
    /// stationary obstacles that span its altitude band, s (∞: no route leads there).
    pub arrival_lower_bound_s: Option<Vec<f64>>,
}

impl Diagnosis {
    /// The start's best circles if they are certified: the team can loiter from its start
    /// states for ever, with the margins of `rrt`'s certificate (`planner.deviation_m` and
    /// `execution.replan_from` included).
    pub fn start_certified(&self) -> Option<&Formation> {
        self.start.as_ref().filter(|f| f.is_certified())
    }

    /// The certified formation, if the search found one.
    pub fn certified_formation(&self) -> Option<&Formation> {
        self.formation.as_ref().filter(|f| f.is_certified())
    }
}

/// The altitude gap between node `q` and the band: the least distance any UAV can have.
fn floor_gap(s: &Scenario, q: &Point) -> f64 {
    (s.airspace.z_min_m - q[2]).max(0.0).max(q[2] - s.airspace.z_max_m)
}

/// The closest a UAV can come to node `q` when it lies under stationary obstacles that span the
/// whole altitude band: √(depth² + gap²), depth the largest horizontal distance from the node to
/// the edge of such an obstacle around it; `None` when none covers it.
fn shadow(s: &Scenario, q: &Point) -> Option<f64> {
    let a = &s.airspace;
    let depth = s
        .obstacles
        .iter()
        .filter(|o| o.track.is_none() && o.z_min_m <= a.z_min_m && o.z_max_m >= a.z_max_m)
        .map(|o| o.depth_below_m([q[0], q[1]]))
        .fold(0.0, f64::max);
    (depth > 0.0).then(|| depth.hypot(floor_gap(s, q)))
}

/// Diagnoses a (valid) scenario. Deterministic.
pub fn diagnose(s: &Scenario) -> Diagnosis {
    diagnose_observed(s, &|_, _| {})
}

/// [`diagnose`], calling `progress(done, total)` as the formation search goes: the trials it has
/// judged, and the most it will judge.
pub fn diagnose_observed(s: &Scenario, progress: &(dyn Fn(u64, u64) + Sync)) -> Diagnosis {
    let mut model = Model::new(s);
    // Moving nodes: certificates over the second interval, as the first plan's.
    model.set_interval(1);
    model.outage = s
        .eavesdropping
        .criterion
        .outage_max()
        .map(|max| crate::model::outage::OutageLimit { rician_k: s.channel.rician_k, max });
    let e = &s.eavesdropping;
    let max_threshold_db = e.max_threshold_db();
    // (10) needs at least this much of C from the mean: all of it, or (1 − ε) under the outage
    // criterion (Markov).
    let necessary_db = e.criterion.outage_max().map_or(0.0, |eps| linear_to_db(1.0 - eps));
    let mut proofs = Vec::new();
    let n = s.uavs.len() as f64;
    for (j, q) in model.nodes.iter().enumerate() {
        let h = floor_gap(s, q);
        if h > 0.0 {
            let best_db = linear_to_db(n * model.budget.snr_at_sq(h * h));
            if best_db < max_threshold_db + necessary_db {
                proofs.push(InfeasibilityProof::Unreachable { node: j, threshold_db: max_threshold_db, best_db });
            }
        }
        if s.nodes[j].track.is_none()
            && let Some(closest_m) = shadow(s, q)
        {
            let best_db = linear_to_db(n * model.budget.snr_at_sq(closest_m * closest_m));
            if h > 0.0 && best_db < max_threshold_db + necessary_db {
                proofs.push(InfeasibilityProof::Shadowed {
                    node: j,
                    threshold_db: max_threshold_db,
                    closest_m,
                    best_db,
                });
            }
        }
        if let Some(closest_m) =
            s.operating_area.as_ref().and_then(|a| a.distance_within_band_m(q, s.airspace.z_min_m, s.airspace.z_max_m))
        {
            let best_db = linear_to_db(n * model.budget.snr_at_sq(closest_m * closest_m));
            let unreachable = matches!(proofs.last(), Some(InfeasibilityProof::Unreachable { node, .. }) if *node == j);
            if closest_m > 0.0 && best_db < max_threshold_db + necessary_db && !unreachable {
                proofs.push(InfeasibilityProof::OutOfArea {
                    node: j,
                    threshold_db: max_threshold_db,
                    closest_m,
                    best_db,
                });
            }
        }
        let c1 = e.threshold_db_at(1) + necessary_db;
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
            proofs.push(InfeasibilityProof::FirstSlot {
                node: j,
                threshold_db: e.threshold_db_at(1),
                best_db: linear_to_db(f1),
            });
        }
        if s.uavs.len() == 1 {
            let range_m = model.budget.range_m(max_threshold_db);
            if s.uavs[0].mean_distance_min_m > range_m {
                proofs.push(InfeasibilityProof::LoneRange {
                    node: j,
                    mean_distance_min_m: s.uavs[0].mean_distance_min_m,
                    range_m,
                });
            }
        }
    }
    for (i, (u, kin)) in s.uavs.iter().zip(&model.kinematics).enumerate() {
        let hit = |c: Control| {
            kin.step(&u.start, c)
                .map(|next| model.world.segment_hit(&u.start.position_m, &next.position_m, 0.0, s.mission.slot_s))
        };
        if kin.allowed(&u.start).all(|c| hit(c).flatten().is_some())
            && let Some(Some(obstacle)) = hit(Control::STRAIGHT)
        {
            proofs.push(InfeasibilityProof::Blocked { uav: i, obstacle });
        }
    }
    // Under the outage criterion, certificates at the threshold of its sufficient condition (O7).
    let cert_db = max_threshold_db + formation::outage_margin_db(&model);
    // The certificates of `rrt`: the start's circles cover the deviation the certificate covers
    // (`planner.deviation_m`, twice it when planning from flown states), and the target
    // formation the slack of an arrival, with paths kept 2ρ further apart.
    model.set_deviation(s);
    let start_slack_m = model.cert_deviation_m;
    let mut apart = model.clone();
    apart.d_safe_m += 2.0 * model.deviation_m;
    let search = FormationSearch { slack_m: formation::arrival_slack_m(&model), ..FormationSearch::default() };
    let (start, formation) = rayon::join(
        || best_start(&model, &s.start_states(), cert_db, start_slack_m),
        || formation::search_observed(s, &apart, cert_db, &search, progress),
    );
    let arrival_lower_bound_s = formation.as_ref().map(|f| {
        s.uavs
            .iter()
            .zip(&model.kinematics)
            .zip(&f.circles)
            .map(|((u, k), c)| {
                formation::uav_arrival_lower_bound_around_s(&model.world.obstacles, k, s.mission.slot_s, &u.start, c)
            })
            .collect()
    });
    Diagnosis { proofs, max_threshold_db, start, formation, arrival_lower_bound_s }
}

/// The best of the team's start circles over the turn assignments (every one for up to 12
/// UAVs; beyond, the first 12 UAVs' turns vary and the others turn −), each certified.
fn best_start(model: &Model, start: &[UavState], c_db: f64, slack_m: f64) -> Option<Formation> {
    let circles: Vec<[Option<Loiter>; 2]> = model
        .kinematics
        .iter()
        .zip(start)
        .map(|(k, st)| [Loiter::from_state(k, st, Choice::Minus), Loiter::from_state(k, st, Choice::Plus)])
        .collect();
    if circles.iter().any(|c| c[0].is_none() && c[1].is_none()) {
        return None;
    }
    let n = start.len();
    // Each UAV's two circles' terms, and every pair's (11) margins, once: a turn assignment is
    // then certified from them (bit for bit as [`formation::certify`]) in O(N·M + N²) additions.
    let turn = |i: usize, mask: u64| {
        let t = usize::from(i < 12 && mask >> i & 1 == 1);
        if circles[i][t].is_some() { t } else { 1 - t }
    };
    // The turns UAV i takes over the assignments: both for the first 12, else its one.
    let varied = |i: usize| if i < 12 { 0..2 } else { turn(i, 0)..turn(i, 0) + 1 };
    let terms: Vec<[Option<formation::CircleTerms>; 2]> = circles
        .iter()
        .zip(&model.kinematics)
        .map(|(c, k)| c.map(|c| c.map(|c| formation::CircleTerms::of(model, &c, k, slack_m))))
        .collect();
    let sag = |c: &Loiter, i: usize| c.sagitta_m(&model.kinematics[i]);
    let pair: Vec<Vec<[[f64; 2]; 2]>> = (0..n)
        .map(|a| {
            (0..a)
                .map(|b| {
                    let mut m = [[f64::NAN; 2]; 2];
                    for ta in varied(a) {
                        for tb in varied(b) {
                            if let (Some(ca), Some(cb)) = (&circles[a][ta], &circles[b][tb]) {
                                m[ta][tb] = formation::pair_margin(model, ca, cb, sag(ca, a) + sag(cb, b), slack_m);
                            }
                        }
                    }
                    m
                })
                .collect()
        })
        .collect();
    let pairs = || (0..n).flat_map(|a| (0..a).map(move |b| (a, b)));
    let varying: Vec<(usize, usize)> = pairs().filter(|&(_, b)| b < 12).collect();
    let fixed_worst =
        pairs().filter(|&(_, b)| b >= 12).map(|(a, b)| pair[a][b][turn(a, 0)][turn(b, 0)]).reduce(f64::min);
    let maybe_negative: Vec<(usize, usize)> =
        pairs().filter(|&(a, b)| pair[a][b].iter().flatten().any(|m| *m < 0.0)).collect();
    // Every assignment certified (in parallel), then the first best in mask order.
    let certified: Vec<Formation> = (0..(1u64 << n.min(12)))
        .into_par_iter()
        .map(|mask| {
            let chosen: Vec<&formation::CircleTerms> =
                (0..n).map(|i| terms[i][turn(i, mask)].as_ref().expect("one of the two exists")).collect();
            let margins = Assigned {
                margin: |a: usize, b: usize| pair[a][b][turn(a, mask)][turn(b, mask)],
                varying: &varying,
                fixed_worst,
                maybe_negative: &maybe_negative,
            };
            formation::tally(model, c_db, slack_m, &chosen, &margins)
        })
        .collect();
    let mut best: Option<(u64, Formation)> = None;
    for (mask, f) in (0u64..).zip(certified) {
        let better = best.as_ref().is_none_or(|(_, b)| {
            f.shortfall < b.shortfall - 1e-12
                || (f.shortfall <= b.shortfall + 1e-12 && f.snr_margin_db > b.snr_margin_db)
        });
        if better {
            best = Some((mask, f));
        }
    }
    best.map(|(mask, f)| {
        let circles = (0..n).map(|i| circles[i][turn(i, mask)].expect("one of the two exists")).collect();
        Formation { circles, ..f }
    })
}

/// The (11) margins of one turn assignment of [`best_start`]: `margin(a, b)` under it; the pairs
/// whose margin depends on it; the worst of the others; the pairs that are negative under some
/// assignment, in pair order.
struct Assigned<'a, F> {
    margin: F,
    varying: &'a [(usize, usize)],
    fixed_worst: Option<f64>,
    maybe_negative: &'a [(usize, usize)],
}

impl<F: Fn(usize, usize) -> f64> formation::PairMargins for Assigned<'_, F> {
    fn worst(&self) -> Option<f64> {
        self.varying.iter().map(|&(a, b)| (self.margin)(a, b)).chain(self.fixed_worst).reduce(f64::min)
    }

    fn each_negative(&self, mut f: impl FnMut(f64)) {
        for &(a, b) in self.maybe_negative {
            let m = (self.margin)(a, b);
            if m < 0.0 {
                f(m);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_cases_have_certified_formations_and_no_proofs() {
        for (stem, text) in crate::scenarios::PAPER_CASES {
            let s = Scenario::from_toml_str(text).unwrap();
            let d = diagnose(&s);
            assert!(d.proofs.is_empty(), "{stem}: {:?}", d.proofs);
            assert!(d.certified_formation().is_some(), "{stem}: {:?}", d.formation);
            let lb = d.arrival_lower_bound_s.unwrap();
            assert_eq!(lb.len(), s.uavs.len());
            assert!(lb.iter().all(|t| t.is_finite() && *t >= 0.0));
        }
    }

    #[test]
    fn the_best_start_is_the_best_of_every_turn_assignment_certified_from_scratch() {
        for ((stem, text), slack_m) in crate::scenarios::PAPER_CASES.iter().flat_map(|c| [(c, 0.0), (c, 30.0)]) {
            let s = Scenario::from_toml_str(text).unwrap();
            let model = Model::new(&s);
            let start = s.start_states();
            let c_db = s.eavesdropping.max_threshold_db();
            let mut brute: Option<Formation> = None;
            for mask in 0..1u64 << start.len() {
                let circles: Vec<Loiter> = start
                    .iter()
                    .zip(&model.kinematics)
                    .enumerate()
                    .map(|(i, (st, k))| {
                        let turn = if mask >> i & 1 == 1 { Choice::Plus } else { Choice::Minus };
                        Loiter::from_state(k, st, turn).unwrap()
                    })
                    .collect();
                let f = formation::certify(&model, &circles, c_db, slack_m);
                if brute.as_ref().is_none_or(|b| {
                    f.shortfall < b.shortfall - 1e-12
                        || (f.shortfall <= b.shortfall + 1e-12 && f.snr_margin_db > b.snr_margin_db)
                }) {
                    brute = Some(f);
                }
            }
            assert_eq!(best_start(&model, &start, c_db, slack_m), brute, "{stem} with ε = {slack_m} m");
        }
    }

    #[test]
    fn a_uav_walled_in_has_no_finite_arrival_bound() {
        // Four walls spanning the band (200–600 m) box Case 1's UAV in, launched 3 km south of
        // its node: no route leads out, so its bound is infinite.
        let wall = |name: &str, x0: f64, y0: f64, x1: f64, y1: f64| {
            format!(
                "\n[[obstacle]]\nname = \"{name}\"\nkind = \"prism\"\nfootprint_m = [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], [{x0}, {y1}]]\nz_min_m = 0.0\nz_max_m = 1000.0\n"
            )
        };
        let mut text = crate::scenarios::CASE1.replace("[0.0, -300.0, 400.0]", "[0.0, -3000.0, 400.0]");
        text += &wall("south", -520.0, -3520.0, 520.0, -3500.0);
        text += &wall("north", -520.0, -2500.0, 520.0, -2480.0);
        text += &wall("west", -520.0, -3520.0, -500.0, -2480.0);
        text += &wall("east", 500.0, -3520.0, 520.0, -2480.0);
        let s = Scenario::from_toml_str(&text).unwrap();
        let d = diagnose(&s);
        let lb = d.arrival_lower_bound_s.expect("a formation");
        let c = &d.formation.as_ref().unwrap().circles[0];
        let inside = c.centre[0].abs() < 500.0 && c.centre[1] > -3500.0 && c.centre[1] < -2500.0;
        assert_eq!(lb[0].is_infinite(), !inside, "circle at {:?}: bound {}", c.centre, lb[0]);
        assert!(lb[0].is_infinite(), "the formation hears the node from outside the box: {:?}", c.centre);
    }

    #[test]
    fn proofs_fire_when_they_should() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        // C = 30 dB: one UAV at 200 m gives 10·log10(1e6/4e4) = 13.98 dB at best.
        s.eavesdropping.threshold_db = 30.0;
        let d = diagnose(&s);
        assert!(
            matches!(d.proofs[0], InfeasibilityProof::Unreachable { node: 0, best_db, .. } if (best_db - 13.979).abs() < 1e-3)
        );
        assert!(d.certified_formation().is_none() && d.start_certified().is_none());
        // A lone UAV with D = 800 m cannot stay within 708 m.
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.uavs[0].mean_distance_min_m = 800.0;
        assert!(diagnose(&s).proofs.iter().any(|o| matches!(o, InfeasibilityProof::LoneRange { .. })));
        // Starting 2 km away: step 1 cannot reach 3 dB.
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.uavs[0].start.position_m = [2000.0, 0.0, 400.0];
        assert!(diagnose(&s).proofs.iter().any(|o| matches!(o, InfeasibilityProof::FirstSlot { .. })));
    }

    fn zone(shape: crate::model::obstacle::Shape) -> crate::model::obstacle::Obstacle {
        crate::model::obstacle::Obstacle { name: "zone".into(), shape, z_min_m: 0.0, z_max_m: 1000.0, track: None }
    }

    #[test]
    fn no_fly_zones_prove_what_they_can() {
        use crate::model::obstacle::Shape;
        // Case 1's node under a no-fly disc of 800 m: no UAV comes within √(800² + 200²) = 824.6 m,
        // where one UAV gives 10·log10(1e6/680 000) = 1.675 dB < 3 dB.
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.uavs[0].start.position_m = [0.0, -900.0, 400.0];
        s.obstacles.push(zone(Shape::Cylinder { centre_m: [0.0, 0.0], radius_m: 800.0 }));
        s.validate().unwrap();
        let d = diagnose(&s);
        let shadow = d.proofs.iter().find_map(|o| match o {
            InfeasibilityProof::Shadowed { closest_m, best_db, .. } => Some((*closest_m, *best_db)),
            _ => None,
        });
        let (closest, best) = shadow.expect("a proof");
        assert!(
            (closest - 800f64.hypot(200.0)).abs() < 1e-9 && (best - 10.0 * (1e6f64 / 680_000.0).log10()).abs() < 1e-9
        );
        // 500 m is close enough (539 m: 5.37 dB): no proof.
        s.obstacles[0].shape = Shape::Cylinder { centre_m: [0.0, 0.0], radius_m: 500.0 };
        s.uavs[0].start.position_m = [0.0, -600.0, 400.0];
        assert!(!diagnose(&s).proofs.iter().any(|o| matches!(o, InfeasibilityProof::Shadowed { .. })));
        // A wall 5 m ahead of Case 1's UAV (heading east at 30 m/s), across the whole band: every
        // first move enters it.
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.obstacles.push(zone(Shape::Prism {
            footprint_m: vec![[5.0, -400.0], [100.0, -400.0], [100.0, -200.0], [5.0, -200.0]],
        }));
        s.validate().unwrap();
        assert!(diagnose(&s).proofs.iter().any(|o| matches!(o, InfeasibilityProof::Blocked { uav: 0, obstacle: 0 })));
        // 40 m ahead, beyond the first step: nothing is proven.
        s.obstacles[0].shape =
            Shape::Prism { footprint_m: vec![[40.0, -400.0], [100.0, -400.0], [100.0, -200.0], [40.0, -200.0]] };
        assert!(diagnose(&s).proofs.is_empty());
    }
}
