//! Ingress: flying the team to its target formation when no certified plan is within reach.
//!
//! A team launched kilometres from the nodes, or pushed off its circles, may have no path of
//! one interval that ends certified. Planner `rrt` then flies a **transit** towards a target
//! [`Formation`] (one certified loiter circle per UAV, [`crate::plan::formation`]) instead of a
//! least-violation hover, and plans normally again as soon as a certified plan is reachable.
//!
//! - **Targets.** Each UAV is assigned a circle of the formation so that the last arrival is as
//!   early as possible: every assignment is tried for up to 8 UAVs (each one certified again,
//!   since a circle's radius and (12) depend on the UAV), the formation's own order beyond.
//!   Each UAV loiters its circle the way that reaches it sooner.
//! - **Lower bound.** [`team_arrival_lower_bound_s`] is the least time any path needs to each circle,
//!   around the stationary obstacles that span the whole altitude band
//!   ([`formation::uav_arrival_lower_bound_around_s`]).
//! - **Time to arrival.** Turning the way a UAV will loiter leaves the centre of its current
//!   loiter circle in place while the heading turns at U_i; flying straight moves that centre
//!   along the heading at V_i. So the time of a turn-then-straight path that brings the centre
//!   onto the target's, [`eta_s`], is Δ/U_i + δ/V_i (Δ the turn, δ the distance between the
//!   centres), or the climb time |Δz|/W_i if that is longer: the time of a Dubins-like path
//!   (a turn, then a straight line) under (13)'s limits, an upper bound on the least time.
//! - **Transit.** Slot by slot, each UAV takes the control of (13) whose best two-slot
//!   continuation most shortens its time to arrival. UAVs plan in order of their time to
//!   arrival, latest first; each keeps (11) over every segment ((5) between slots) against the
//!   UAVs already planned, taking the best control that does, or the one that keeps them
//!   farthest apart if none does. A control that would bring a UAV within D_i of a node costs
//!   extra, so (12) is kept where it binds.
//! - **Obstacles.** A transit never flies a segment into an obstacle (O2, exact, with the
//!   planner's margin), and never ends a slot where the UAV could not loiter clear of every
//!   obstacle until the end of the mission (O3): from every state of a transit some way of flying
//!   on stays safe, so a UAV cannot be cornered, by a wall or by an obstacle moving towards it.
//!   Where stationary obstacles block the straight way, the time to arrival is taken along the
//!   shortest route around them ([`Guidance`], a visibility graph over their footprints kept a
//!   turning circle away), at each altitude layer of the band that the obstacles' tops and
//!   bottoms cut it into: climbing over a wall, diving under an overhang or going round are all
//!   priced, and the UAV is nudged towards the layer of the cheapest. Moving obstacles are
//!   avoided slot by slot.
//! - **Closed ways.** When no route leads a UAV to its circle at any layer, the transit still
//!   flies as safely as it can and reports [`Infeasibility::Unreachable`]; when every move of a
//!   UAV enters an obstacle, [`Infeasibility::Obstacle`].
//! - **Disguise.** Far from the nodes a UAV is not yet observed, so (9) means little during a
//!   transit: the transit ignores it, and the evaluator still reports it.

use super::Infeasibility;
use super::candidates::Candidate;
use crate::model::constraints::segment_min_distance_sq;
use crate::model::dynamics::{Choice, Control, Kinematics, UavState, wrap_angle};
use crate::model::loiter::Loiter;
use crate::model::routes::{Routes, blocking_footprints};
use crate::model::{Model, distance};
use crate::plan::formation::{self, Formation};
use std::f64::consts::TAU;

/// A transit's targets: one circle per UAV, with the turn it will loiter.
#[derive(Clone, Debug, PartialEq)]
pub struct Targets {
    /// UAV i's target circle (its own radius, the formation's centre and altitude), in team
    /// order.
    pub circles: Vec<Loiter>,
    /// The formation they come from (its certificate).
    pub formation: Formation,
    /// Per UAV, the routes around stationary obstacles to its circle; `None` without any.
    pub guidance: Vec<Option<Guidance>>,
}

/// One altitude layer of the band: the stationary obstacles that span it are the ones to go
/// around there.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Bottom and top of the layer, m (the obstacles' tops and bottoms, grown by the planner's
    /// margin, cut the band into layers).
    pub z_range_m: [f64; 2],
    /// The altitude a UAV aims for to fly in this layer: the nearest to its target's, 1 m
    /// inside.
    pub z_aim_m: f64,
    /// Routes to the target circle's centre around the layer's obstacles.
    pub routes: Routes,
}

/// How UAV i gets to its circle round stationary obstacles ([module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct Guidance {
    /// The layers, bottom to top.
    pub layers: Vec<Layer>,
}

impl Guidance {
    /// The guidance of a UAV with kinematics `kin` to `target`, around the stationary obstacles
    /// of `model` (kept the model's obstacle margin plus a turning circle away); `None` when
    /// there are none.
    pub fn new(model: &Model, kin: &Kinematics, target: &Loiter) -> Option<Self> {
        let obstacles = &model.world.obstacles;
        if obstacles.iter().all(|o| o.is_moving()) {
            return None;
        }
        let margin = model.deviation_m + model.obstacle_margin_m;
        let band = kin.airspace;
        let mut cuts = vec![band.z_min_m, band.z_max_m];
        for o in obstacles.iter().filter(|o| !o.is_moving()) {
            for z in [o.z_min_m - margin, o.z_max_m + margin] {
                if z > band.z_min_m && z < band.z_max_m {
                    cuts.push(z);
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let turning = Loiter::from_state(kin, &UavState { position_m: [0.0; 3], heading_rad: 0.0 }, Choice::Plus)
            .map_or(0.0, |l| l.radius_m);
        let layers = cuts
            .windows(2)
            .filter(|w| w[1] > w[0])
            .map(|w| {
                let inside = (0.5 * (w[1] - w[0])).min(1.0);
                Layer {
                    z_range_m: [w[0], w[1]],
                    z_aim_m: target.z_m.clamp(w[0] + inside, w[1] - inside),
                    routes: Routes::guiding(
                        blocking_footprints(obstacles, w[0], w[1], margin, true),
                        target.centre,
                        margin + turning,
                    ),
                }
            })
            .collect();
        Some(Self { layers })
    }

    /// The layer that altitude `z_m` lies in (the top one at the ceiling).
    fn layer_of(&self, z_m: f64) -> usize {
        self.layers.iter().position(|l| z_m < l.z_range_m[1]).unwrap_or(self.layers.len().saturating_sub(1))
    }
}

/// The two parts of [`eta_s`]: the turn-then-straight time and the climb time, s.
fn eta_parts(kin: &Kinematics, slot_s: f64, state: &UavState, target: &Loiter) -> (f64, f64) {
    let (u, v, w) = (kin.turn_rad / slot_s, kin.step_m / slot_s, kin.climb_m / slot_s);
    let climb = (state.position_m[2] - target.z_m).abs() / w;
    let Some(own) = Loiter::from_state(kin, state, target.turn) else { return (f64::INFINITY, climb) };
    let (dx, dy) = (target.centre[0] - own.centre[0], target.centre[1] - own.centre[1]);
    let delta = dx.hypot(dy);
    if delta < 1e-9 {
        return (0.0, climb);
    }
    // The heading must point from the own centre to the target's; turning the loiter way.
    let s = target.turn.sign();
    let turn = (s * wrap_angle(dy.atan2(dx) - state.heading_rad)).rem_euclid(TAU);
    (turn / u + delta / v, climb)
}

/// The time UAV `kin` needs from `state` to loiter on `target`, by a turn-then-straight path
/// (see the [module docs](self)), s. 0 when its loiter circle (turning `target.turn`) is
/// already the target's.
pub fn eta_s(kin: &Kinematics, slot_s: f64, state: &UavState, target: &Loiter) -> f64 {
    let (horizontal, climb) = eta_parts(kin, slot_s, state, target);
    horizontal.max(climb)
}

/// The time to arrival from `state` with `guidance` ([`eta_s`] without it), and the altitude
/// the UAV should head for: over each layer, the turn-then-straight time where the circle is in
/// sight, else the route around the layer's obstacles (plus the turn towards its first leg), or
/// the climb into the layer and on to the circle's altitude, whichever is longer; the least over
/// the layers.
fn time_to_go(
    kin: &Kinematics,
    slot_s: f64,
    state: &UavState,
    target: &Loiter,
    guidance: Option<&Guidance>,
) -> (f64, f64) {
    let Some(g) = guidance else { return (eta_s(kin, slot_s, state, target), target.z_m) };
    let (u, v, w) = (kin.turn_rad / slot_s, kin.step_m / slot_s, kin.climb_m / slot_s);
    let [x, y, z] = state.position_m;
    let here = g.layer_of(z);
    let mut best = (f64::INFINITY, target.z_m);
    for (a, layer) in g.layers.iter().enumerate() {
        let climb = if a == here {
            (z - target.z_m).abs() / w
        } else {
            ((z - layer.z_aim_m).abs() + (layer.z_aim_m - target.z_m).abs()) / w
        };
        let horizontal = if layer.routes.sees_goal([x, y]) {
            eta_parts(kin, slot_s, state, target).0
        } else {
            match layer.routes.distance([x, y]) {
                (d, Some(via)) => {
                    let turn = wrap_angle((via[1] - y).atan2(via[0] - x) - state.heading_rad).abs();
                    turn / u + (d - target.radius_m).max(0.0) / v
                }
                _ => f64::INFINITY,
            }
        };
        let t = horizontal.max(climb);
        if t < best.0 {
            best = (t, if a == here { target.z_m } else { layer.z_aim_m });
        }
    }
    best
}

/// Assigns the formation's circles to the UAVs at `start` so that the latest arrival (by
/// [`eta_s`], or by the arrival bound around stationary obstacles that span the band where that
/// is later) is as early as possible, among the assignments that stay certified; each UAV
/// loiters the way it reaches sooner.
pub fn assign(model: &Model, start: &[UavState], formation: &Formation) -> Targets {
    let n = start.len();
    let obstacles = &model.world.obstacles;
    let time = |i: usize, c: &Loiter| {
        let eta = eta_s(&model.kinematics[i], model.slot_s, &start[i], c);
        if obstacles.is_empty() {
            eta
        } else {
            eta.max(formation::uav_arrival_lower_bound_around_s(
                obstacles,
                &model.kinematics[i],
                model.slot_s,
                &start[i],
                c,
            ))
        }
    };
    let circle_for = |i: usize, k: usize| -> Loiter {
        let f = &formation.circles[k];
        // UAV i's own radius at the formation's centre and altitude.
        let shape = Loiter::from_state(&model.kinematics[i], &start[i], Choice::Plus).unwrap_or(*f);
        let best_turn = [Choice::Minus, Choice::Plus]
            .into_iter()
            .map(|t| Loiter { centre: f.centre, z_m: f.z_m, radius_m: shape.radius_m, turn: t })
            .min_by(|a, b| time(i, a).total_cmp(&time(i, b)));
        best_turn.unwrap_or(*f)
    };
    let targets = |circles: Vec<Loiter>| {
        let guidance = circles.iter().zip(&model.kinematics).map(|(c, k)| Guidance::new(model, k, c)).collect();
        Targets { circles, formation: formation.clone(), guidance }
    };
    let identity: Vec<Loiter> = (0..n).map(|i| circle_for(i, i)).collect();
    if n > 8 {
        return targets(identity);
    }
    let latest = |cs: &[Loiter]| cs.iter().enumerate().map(|(i, c)| time(i, c)).fold(0.0, f64::max);
    let mut best = (latest(&identity), identity);
    let mut perm: Vec<usize> = (0..n).collect();
    // Heap's algorithm over every permutation (8! = 40 320 at most).
    let mut c = vec![0usize; n];
    let mut i = 0;
    while i < n {
        if c[i] < i {
            if i % 2 == 0 {
                perm.swap(0, i);
            } else {
                perm.swap(c[i], i);
            }
            let circles: Vec<Loiter> = (0..n).map(|u| circle_for(u, perm[u])).collect();
            let t = latest(&circles);
            if t < best.0 - 1e-9
                && formation::certify(model, &circles, formation.threshold_db, formation.slack_m).is_certified()
            {
                best = (t, circles);
            }
            c[i] += 1;
            i = 0;
        } else {
            c[i] = 0;
            i += 1;
        }
    }
    targets(best.1)
}

/// One interval of a transit ([`transit`]).
#[derive(Clone, Debug)]
pub struct Transit {
    /// Per UAV, a candidate path of L slots.
    pub paths: Vec<Candidate>,
    /// The latest time to arrival after it, s.
    pub eta_s: f64,
    /// Why the transit cannot keep its promises, if it cannot: a UAV with no route to its
    /// circle, or one whose every move enters an obstacle.
    pub trouble: Option<Infeasibility>,
}

/// One interval of transit for the team from `start` towards `targets`: per UAV a candidate
/// path of L slots, and the latest time to arrival after it, s. With `loiter_turns` (robust
/// acceptance: the turn each UAV loiters when it misses a plan), every slot ends where the UAV
/// can loiter that way clear of the obstacles, so that a UAV which misses the next plan and
/// loiters from its end never enters one; without, either way.
pub fn transit(model: &Model, start: &[UavState], targets: &Targets, loiter_turns: Option<&[Choice]>) -> Transit {
    let n = start.len();
    let slots = model.slots;
    let guidance = |i: usize| targets.guidance.get(i).and_then(Option::as_ref);
    let time =
        |i: usize, s: &UavState| time_to_go(&model.kinematics[i], model.slot_s, s, &targets.circles[i], guidance(i));
    let eta = |i: usize, s: &UavState| time(i, s).0;
    let mut trouble = (0..n).find(|&i| eta(i, &start[i]).is_infinite()).map(|uav| Infeasibility::Unreachable { uav });
    // Latest arrival first: it has the least time to spare.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eta(b, &start[b]).total_cmp(&eta(a, &start[a])).then(a.cmp(&b)));
    let mut paths: Vec<Option<Vec<UavState>>> = vec![None; n];
    let mut controls: Vec<Vec<Control>> = vec![Vec::new(); n];
    let d2 = model.d_safe_m * model.d_safe_m;
    let obstacles = model.check_obstacles && model.world.has_obstacles();
    let margin = model.deviation_m + model.obstacle_margin_m;
    for &i in &order {
        let kin = &model.kinematics[i];
        let mut state = start[i];
        let mut states = Vec::with_capacity(slots);
        for l in 0..slots {
            // Never into an obstacle (O2).
            let clear = |a: &UavState, b: &UavState, slot: usize| {
                model.slot_clear(slot, &a.position_m, &b.position_m, model.deviation_m)
            };
            // The altitude this UAV heads for: the cheapest layer's, seen from where it is.
            let z_aim = time(i, &state).1;
            // Cost of a control: the best two-slot continuation's time to arrival, plus the
            // (12) penalty and a nudge towards the altitude aimed for.
            let cost = |s1: &UavState| {
                let next = kin
                    .allowed(s1)
                    .filter_map(|c2| kin.step(s1, c2))
                    .filter(|s2| !obstacles || l + 2 > slots || clear(s1, s2, l + 2))
                    .map(|s2| eta(i, &s2))
                    .fold(f64::INFINITY, f64::min);
                let near = model
                    .nodes_at(l + 1)
                    .iter()
                    .map(|q| (model.mean_distance_min_m[i] + model.deviation_m - distance(&s1.position_m, q)).max(0.0))
                    .fold(0.0, f64::max);
                next.min(eta(i, s1))
                    + 10.0 * near / (kin.step_m / model.slot_s)
                    + 1e-3 * (s1.position_m[2] - z_aim).abs()
            };
            let mut options: Vec<(f64, Control, UavState)> =
                kin.allowed(&state).filter_map(|c| kin.step(&state, c).map(|s1| (cost(&s1), c, s1))).collect();
            options.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            // (11) over the slot's segment against every UAV already planned.
            let clearance = |s1: &UavState| -> f64 {
                paths
                    .iter()
                    .enumerate()
                    .filter_map(|(h, p)| p.as_ref().map(|p| (h, p)))
                    .map(|(h, p)| {
                        let h0 = if l == 0 { start[h].position_m } else { p[l - 1].position_m };
                        segment_min_distance_sq(&state.position_m, &s1.position_m, &h0, &p[l].position_m)
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            if obstacles {
                // Keep out of every obstacle, and end the slot where a loiter circle stays clear of
                // them all to the end of the mission (O3): a way on that is always safe.
                let t0 = model.slot_time_s(l + 1);
                let t1 = model.mission_end_s.max(t0);
                let both = [Choice::Minus, Choice::Plus];
                let turns = loiter_turns.and_then(|t| t.get(i)).map_or(&both[..], std::slice::from_ref);
                let safe = |s1: &UavState| Loiter::can_loiter_clear(kin, s1, turns, &model.world, t0, t1, margin);
                let clear_now: Vec<_> = options.iter().copied().filter(|o| clear(&state, &o.2, l + 1)).collect();
                if clear_now.is_empty() {
                    trouble.get_or_insert(Infeasibility::Obstacle { uav: i });
                } else {
                    let safe_now: Vec<_> = clear_now.iter().copied().filter(|o| safe(&o.2)).collect();
                    options = if safe_now.is_empty() { clear_now } else { safe_now };
                }
            }
            let chosen = options
                .iter()
                .find(|(_, _, s1)| clearance(s1) >= d2)
                .or_else(|| options.iter().max_by(|a, b| clearance(&a.2).total_cmp(&clearance(&b.2))))
                .copied();
            let Some((_, c, s1)) = chosen else { break };
            controls[i].push(c);
            states.push(s1);
            state = s1;
        }
        paths[i] = Some(states);
    }
    let latest = (0..n)
        .map(|i| paths[i].as_ref().and_then(|p| p.last()).map_or(f64::INFINITY, |s| eta(i, s)))
        .fold(0.0, f64::max);
    let candidates = (0..n)
        .map(|i| {
            let states = paths[i].take().unwrap_or_default();
            Candidate::new(model, i, &start[i], states, std::mem::take(&mut controls[i]))
        })
        .collect();
    Transit { paths: candidates, eta_s: latest, trouble }
}

/// The least time any UAV needs from `start` to reach its target circle, around the stationary
/// obstacles that span the altitude band ([`formation::uav_arrival_lower_bound_around_s`]): the
/// latest over the team, s (∞ when every way is closed for some UAV).
pub fn team_arrival_lower_bound_s(model: &Model, start: &[UavState], targets: &Targets) -> f64 {
    start
        .iter()
        .zip(&targets.circles)
        .zip(&model.kinematics)
        .map(|((s, c), k)| formation::uav_arrival_lower_bound_around_s(&model.world.obstacles, k, model.slot_s, s, c))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn eta_by_hand() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        let m = Model::new(&s);
        let k = &m.kinematics[0];
        let here = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        let own = Loiter::from_state(k, &here, Choice::Plus).unwrap();
        // The target 600 m east of the own centre: no turn, 600 m at 30 m/s = 20 s.
        let east = Loiter { centre: [own.centre[0] + 600.0, own.centre[1]], ..own };
        assert!((eta_s(k, 1.0, &here, &east) - 20.0).abs() < 1e-9);
        // Due north of it: a quarter turn anticlockwise first, π/2 at 1 rad/s.
        let north = Loiter { centre: [own.centre[0], own.centre[1] + 600.0], ..own };
        assert!((eta_s(k, 1.0, &here, &north) - (std::f64::consts::FRAC_PI_2 + 20.0)).abs() < 1e-9);
        // Due south, loitering anticlockwise: three quarters of a turn.
        let south = Loiter { centre: [own.centre[0], own.centre[1] - 600.0], ..own };
        assert!((eta_s(k, 1.0, &here, &south) - (1.5 * std::f64::consts::PI + 20.0)).abs() < 1e-9);
        // Already on it: 0; 150 m below it: the climb, 15 s.
        assert_eq!(eta_s(k, 1.0, &here, &own), 0.0);
        assert!((eta_s(k, 1.0, &here, &Loiter { z_m: 550.0, ..own }) - 15.0).abs() < 1e-9);
    }

    #[test]
    fn a_transit_shortens_the_time_to_arrival_and_keeps_its_uavs_apart() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        for (u, x) in s.uavs.iter_mut().zip([-60.0, 0.0, 60.0]) {
            u.start.position_m = [x, -2500.0, 400.0];
            u.start.heading_rad = std::f64::consts::FRAC_PI_2;
        }
        let m = Model::new(&s);
        let f = formation::search(&s, 3.0, &Default::default()).unwrap();
        assert!(f.is_certified());
        let targets = assign(&m, &s.start_states(), &f);
        let mut start = s.start_states();
        let before = (0..3).map(|i| eta_s(&m.kinematics[i], 1.0, &start[i], &targets.circles[i])).fold(0.0, f64::max);
        let lb = team_arrival_lower_bound_s(&m, &start, &targets);
        assert!(lb <= before + 1e-9, "the bound is a lower bound: {lb} vs {before}");
        let mut latest = before;
        for _ in 0..6 {
            let Transit { paths, eta_s: after, .. } = transit(&m, &start, &targets, None);
            assert!(after < latest, "{after} ≥ {latest}");
            latest = after;
            for i in 0..3 {
                assert_eq!(paths[i].states.len(), s.mission.slots);
                for h in 0..i {
                    let d2 = crate::plan::candidates::segment_separation_sq(&paths[i], &paths[h]);
                    assert!(d2 >= m.d_safe_m * m.d_safe_m, "uav{} and uav{} at {} m", i + 1, h + 1, d2.sqrt());
                }
            }
            start = paths.iter().map(|p| *p.states.last().unwrap()).collect();
        }
        // Six intervals of 15 s: the latest arrival comes at least 75 s nearer (at most one
        // interval lost to turns and detours).
        assert!(latest <= before - 75.0, "{before} → {latest}");
    }
}
