//! Tests of locality-aware planning: the far-field estimate, the layout's bounds, and plans by
//! parts flown and checked by the evaluators.
use super::*;
use crate::evaluate::{continuous, evaluate};
use crate::experiment::wide_area::{Layout as Spread, Start, WideArea, wide_area};
use crate::mission::{MissionRecord, fly};
use crate::model::area::OperatingArea;
use crate::model::disguise::bearing;
use crate::model::dynamics::Control;
use crate::plan::PlanStatus;
use crate::plan::certificate;
use crate::{Scenario, scenarios};
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

/// A generated wide area of `uavs` UAVs and as many nodes over 4 × 4 km.
fn wide(spread: Spread, uavs: usize, seed: u64) -> Scenario {
    let base = Scenario::from_toml_str(scenarios::CASE5).unwrap();
    let w =
        WideArea { width_m: 4000.0, height_m: 4000.0, layout: spread, uavs, nodes: uavs, seed, start: Start::InPlace };
    let mut s = wide_area(&base, &w).unwrap();
    s.mission.intervals = 3;
    s
}

/// (10), (11) and the obstacles hold between slots too ((12) is kept at slots, as the paper
/// states it: its continuous form may fall short, docs/planners.md).
fn between_slots_ok(s: &Scenario, r: &MissionRecord) {
    let v = continuous::evaluate_record(s, r).unwrap().violations;
    assert_eq!((v.eavesdropping, v.safety, v.obstacle), (0, 0, 0), "{v:?}");
}

fn flown(s: &Scenario) -> MissionRecord {
    fly(s, &mut Rrt::new(s).unwrap()).unwrap()
}

#[test]
fn the_far_field_is_the_linearised_sum_by_hand() {
    let node = [0.0, 0.0, 0.0];
    // 2 km east of the node and 100 m above it: v = (2000, 0, 100), ρ = 100, so
    // n = v/d and ∇α = (−100/d², 0, 2000·100/(100·d²)).
    let uav = [2000.0, 0.0, 100.0];
    let far = FarField::of(&uav, [&node], 10.0, 30.0, 10.0);
    let d = 2000f64.hypot(100.0);
    let d2 = d * d;
    let by_hand = |step: [f64; 3]| {
        let dd = (2000.0 * step[0] + 100.0 * step[2]) / d;
        let da = -100.0 / d2 * step[0] + 2000.0 / d2 * step[2];
        dd.abs() + 10.0 * da.abs()
    };
    // Steps along table headings (east: 0 of 64, north: 16, south: 48), level, climbing,
    // descending, at the start: the table's own entries.
    // Each step is centred on the start, where the table is exact (its position gradient adds 0).
    let centred = |step: [f64; 3], f: f64| {
        let a = [0, 1, 2].map(|x| uav[x] - 0.5 * f * step[x]);
        let b = [0, 1, 2].map(|x| uav[x] + 0.5 * f * step[x]);
        far.change(&a, &b)
    };
    for step in [[30.0, 0.0, 0.0], [0.0, 30.0, 0.0], [30.0, 0.0, 10.0], [0.0, -30.0, -10.0], [0.0, 0.0, 10.0]] {
        let e = centred(step, 1.0);
        assert!((e - by_hand(step)).abs() < 1e-9, "{step:?}: {e} vs {}", by_hand(step));
    }
    // Half a climb is halfway between the level and the climbing entries.
    let e = centred([30.0, 0.0, 5.0], 1.0);
    let half = 0.5 * (by_hand([30.0, 0.0, 0.0]) + by_hand([30.0, 0.0, 10.0]));
    assert!((e - half).abs() < 1e-9, "{e} vs {half}");
}

#[test]
fn the_far_field_follows_the_exact_changes_of_far_nodes() {
    // Nodes 2 to 8 km away in a 90° sector, so the sum depends strongly on the heading and on
    // the climb (most nodes lie ahead or behind).
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
    let uav = [0.0, 0.0, 400.0];
    let nodes: Vec<[f64; 3]> = (0..200)
        .map(|_| {
            let (r, a) = (rng.random_range(2000.0..8000.0), rng.random_range(0.0..PI / 2.0));
            [r * f64::cos(a), r * f64::sin(a), 0.0]
        })
        .collect();
    let eta = 10.0;
    let far = FarField::of(&uav, &nodes, eta, 30.0, 10.0);
    let mut spread = (f64::INFINITY, 0.0f64);
    // Steps from the start and from points up to 450 m from it (an interval's flight), where the
    // position gradient carries the table.
    let froms = [[0.0, 0.0, 400.0], [450.0, 0.0, 400.0], [0.0, -450.0, 500.0], [-300.0, 300.0, 300.0]];
    let mut drift = 0.0f64;
    for from in froms {
        for k in 0..40 {
            let th = 2.0 * PI * k as f64 / 40.0 + 0.01;
            for climb in [-10.0, 0.0, 10.0] {
                let next = [from[0] + 30.0 * th.cos(), from[1] + 30.0 * th.sin(), from[2] + climb];
                let exact: f64 = nodes
                    .iter()
                    .map(|q| crate::model::disguise::slot_change(eta, bearing(&from, q), bearing(&next, q)))
                    .sum();
                let estimate = far.change(&from, &next);
                // Interpolation over 64 headings and the linearisation: within 1 % of the sum at
                // the start (0.33 % measured), 3 % up to 450 m away (2.4 %: the nearest nodes,
                // 2 km off, bend by 0.2 rad).
                let bound = if from == uav { 0.01 } else { 0.03 };
                assert!((estimate - exact).abs() <= bound * exact, "{from:?} {th} {climb}: {estimate} vs {exact}");
                spread = (spread.0.min(exact), spread.1.max(exact));
                // What the table at the start alone would give: the same step moved to the start.
                let moved = [0, 1, 2].map(|x| uav[x] + next[x] - from[x]);
                drift = drift.max((far.change(&uav, &moved) - exact).abs() / exact);
            }
        }
    }
    // The gradient matters: without it the error reaches 11 % here.
    assert!(drift > 0.05, "{drift}");
    // The test means something: the exact sum varies with the step by far more than 1 %.
    assert!(spread.1 - spread.0 > 0.3 * spread.1, "{spread:?}");
}

#[test]
fn the_layout_bounds_every_path_and_keeps_same_colour_cells_apart() {
    let s = wide(Spread::Uniform, 40, 3);
    let rrt = Rrt::new(&s).unwrap();
    let m = &rrt.model;
    let start = s.start_states();
    let c = db_to_linear(s.eavesdropping.threshold_db);
    let layout = Layout::of(m, &start, c).unwrap();
    let nodes = m.nodes.len();
    // w_ij by hand for UAV 0 and node 0: the SNR at d + e + 2ρ, e = L·√(s² + c²) + 2r.
    let k = &m.kinematics[0];
    let e = m.slots as f64 * k.step_m.hypot(k.climb_m) + 2.0 * k.step_m / (2.0 * (0.5 * k.turn_rad).sin());
    let d = distance(&start[0].position_m, &m.nodes[0]) + e;
    assert!((layout.lower[0] - m.budget.snr_at_sq(d * d)).abs() <= 1e-12 * layout.lower[0]);
    // Random paths of (13) and their circles never fall below w_ij, and never reach
    // RELEVANT·C at a node their UAV is not relevant to.
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(11);
    let mut tried = 0;
    for (i, kin) in m.kinematics.iter().enumerate() {
        for _ in 0..20 {
            let controls: Vec<Control> =
                (0..m.slots).map(|_| Control::ALL[rng.random_range(0..Control::ALL.len())]).collect();
            let Some(states) = controls.iter().try_fold(vec![], |mut v: Vec<UavState>, c| {
                v.push(kin.step(v.last().unwrap_or(&start[i]), *c)?);
                Some(v)
            }) else {
                continue;
            };
            let end = *states.last().unwrap();
            let path = Candidate::new(m, i, &start[i], states, controls);
            let circle = certificate::circle(m, i, &end, Choice::Plus, 0.0);
            for j in 0..nodes {
                let w = layout.lower[i * nodes + j];
                let lowest = (0..m.slots).map(|l| path.snr_low[l * nodes + j]).fold(f64::INFINITY, f64::min);
                assert!(lowest >= w && circle.snr[j] >= w, "uav {i} node {j}: {lowest} {} < {w}", circle.snr[j]);
                if !layout.relevant[i].contains(&j) {
                    let highest = (0..m.slots).map(|l| path.snr[l * nodes + j]).fold(0.0, f64::max);
                    assert!(highest < RELEVANT * c, "uav {i} node {j}: {highest}");
                }
            }
            tried += 1;
        }
    }
    assert!(tried > 500, "{tried}");
    // Two UAVs in different cells of one colour can never meet.
    let cells: Vec<(&(i64, i64), &Vec<usize>)> = layout.cells.iter().collect();
    assert!(cells.len() >= 4, "{}", cells.len());
    for (a, (ca, ua)) in cells.iter().enumerate() {
        for (cb, ub) in &cells[..a] {
            if Layout::colour_of(**ca) == Layout::colour_of(**cb) {
                for (&i, &h) in ua.iter().flat_map(|i| ub.iter().map(move |h| (i, h))) {
                    let gap = distance(&start[i].position_m, &start[h].position_m);
                    assert!(gap > layout.apart_m(m, i, h), "{i} {h}: {gap}");
                }
            }
        }
    }
}

#[test]
fn plans_by_parts_are_certified_feasible_and_claimed_exactly() {
    let s = wide(Spread::Uniform, 40, 3);
    // The parts are in use: the first interval is planned by them.
    let mut rrt = Rrt::new(&s).unwrap();
    let start = s.start_states();
    let problem = crate::plan::IntervalProblem::new(&s, &start, 0).unwrap();
    assert!(rrt.plan_local(&problem, &Streams::new(s.mission.seed)).is_some());
    let r = flown(&s);
    assert!(r.intervals.iter().all(|i| i.status == PlanStatus::Feasible), "{:?}", r.intervals);
    let e = evaluate(&s, &r.trajectory).unwrap();
    assert_eq!(e.eavesdropping_ratio, 1.0);
    assert_eq!(e.violation_counts.total(), 0, "{:?}", e.violation_counts);
    between_slots_ok(&s, &r);
    // The planner's claims are the evaluator's figures, (9) over every node included.
    for (iv, rec) in e.intervals.iter().zip(&r.intervals) {
        let claim = rec.claim;
        assert!((iv.objective - claim.objective).abs() < 1e-9 * (1.0 + claim.objective.abs()));
        assert!((iv.min_snr_margin_db - claim.min_snr_margin_db).abs() < 1e-9);
        assert!((iv.min_mean_distance_margin_m - claim.min_mean_distance_margin_m).abs() < 1e-9);
    }
    // Against the whole team on the same seed: a different plan, of nearly the same D.
    let mut whole = s.clone();
    whole.planner.rrt.local = false;
    let rw = flown(&whole);
    let ew = evaluate(&whole, &rw.trajectory).unwrap();
    assert_ne!(rw.trajectory, r.trajectory);
    assert!(e.mean_disguise > 0.97 * ew.mean_disguise, "{} vs {}", e.mean_disguise, ew.mean_disguise);
}

#[test]
fn plans_by_parts_do_not_depend_on_the_thread_count() {
    let s = wide(Spread::Clusters, 32, 5);
    let with = |threads: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| flown(&s).trajectory)
    };
    assert_eq!(with(1), with(2));
}

#[test]
fn plans_by_parts_keep_the_operating_area() {
    // The generated area with a keep-in box 300 m inside its circles' reach on the east: the
    // UAVs start inside it, and the parts' plans must keep it.
    let mut s = wide(Spread::Uniform, 40, 3);
    let xs: Vec<f64> = s.uavs.iter().map(|u| u.start.position_m[0]).collect();
    let ys: Vec<f64> = s.uavs.iter().map(|u| u.start.position_m[1]).collect();
    let (x0, x1) =
        (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let (y0, y1) =
        (ys.iter().copied().fold(f64::INFINITY, f64::min), ys.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let (lo, hi) = (x0 - 600.0, x1 + 150.0);
    s.operating_area = Some(OperatingArea {
        name: "box".into(),
        footprint_m: vec![[lo, y0 - 600.0], [hi, y0 - 600.0], [hi, y1 + 600.0], [lo, y1 + 600.0]],
        z_min_m: s.airspace.z_min_m,
        z_max_m: s.airspace.z_max_m,
    });
    s.validate().unwrap();
    let mut rrt = Rrt::new(&s).unwrap();
    let start = s.start_states();
    let problem = crate::plan::IntervalProblem::new(&s, &start, 0).unwrap();
    assert!(rrt.plan_local(&problem, &Streams::new(s.mission.seed)).is_some());
    let r = flown(&s);
    let e = evaluate(&s, &r.trajectory).unwrap();
    assert_eq!(e.violation_counts.total(), 0, "{:?}", e.violation_counts);
    between_slots_ok(&s, &r);
    // The box binds: some UAV comes within 200 m of its east wall.
    let east = r.trajectory.states.iter().flatten().map(|st| st.position_m[0]).fold(f64::NEG_INFINITY, f64::max);
    assert!(east > hi - 200.0 && east <= hi, "{east} vs {hi}");
}

#[test]
fn the_whole_team_check_of_a_join_is_not_vacuous() {
    let s = wide(Spread::Uniform, 40, 3);
    let rrt = Rrt::new(&s).unwrap();
    let m = &rrt.model;
    let start = s.start_states();
    let problem = crate::plan::IntervalProblem::new(&s, &start, 0).unwrap();
    let thresholds = problem.thresholds_db();
    let cert_db = problem.max_future_threshold_db();
    let layout = Layout::of(m, &start, db_to_linear(cert_db)).unwrap();
    let pairs = layout.pairs(m, &start);
    // The team loitering from its certified start passes; 20 dB more threshold does not; nor
    // does a pair list with a UAV flying another's path.
    let loiter: Vec<Flight> = (0..m.uav_count())
        .map(|i| {
            let l = Loiter::from_state(&m.kinematics[i], &start[i], Choice::Minus).unwrap();
            let (states, controls) = l.fly(&m.kinematics[i], &start[i], m.slots);
            Flight { states, controls, turn: Choice::Minus }
        })
        .collect();
    let team = rrt.team_of(&loiter, &start);
    assert!(rrt.joined_ok(&team, &pairs, &thresholds, cert_db));
    let louder: Vec<f64> = thresholds.iter().map(|c| c + 20.0).collect();
    assert!(!rrt.joined_ok(&team, &pairs, &louder, cert_db + 20.0));
    let (i, h) = pairs[0];
    let mut clash = team.clone();
    clash[i] = team[h].clone();
    assert!(!rrt.joined_ok(&clash, &pairs, &thresholds, cert_db));
}
