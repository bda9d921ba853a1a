//! Moving nodes, obstacles and the outage criterion, end to end: the evaluator by hand, each
//! planner's promise, and the shipped scenarios of `scenarios/extensions/`.

use crate::fixtures::{case, fly_kind};
use umbra::evaluate::continuous::evaluate_record;
use umbra::mission::Trajectory;
use umbra::model::dynamics::UavState;
use umbra::plan::{IntervalProblem, PlanStatus};
use umbra::scenario::{Criterion, NodeTracks, Obstacle, PlannerKind, Shape, Track};
use umbra::{Scenario, evaluate};

/// The shipped extension scenarios, by name.
const EXTENSIONS: [(&str, &str); 5] = [
    ("convoy", include_str!("../../../../scenarios/extensions/convoy.toml")),
    ("nofly", include_str!("../../../../scenarios/extensions/nofly.toml")),
    ("moving-obstacle", include_str!("../../../../scenarios/extensions/moving-obstacle.toml")),
    ("mix", include_str!("../../../../scenarios/extensions/mix.toml")),
    ("case5-outage", include_str!("../../../../scenarios/extensions/case5-outage.toml")),
];

fn st(x: f64, y: f64, z: f64) -> UavState {
    UavState { position_m: [x, y, z], heading_rad: 0.0 }
}

fn cylinder(name: &str, x: f64, r: f64) -> Obstacle {
    Obstacle {
        name: name.into(),
        shape: Shape::Cylinder { centre_m: [x, 0.0], radius_m: r },
        z_min_m: 0.0,
        z_max_m: 500.0,
        track: None,
    }
}

#[test]
fn extension_scenarios_validate_and_round_trip() {
    for (name, text) in EXTENSIONS {
        let s = Scenario::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let again = Scenario::from_toml_str(&s.to_toml_string()).unwrap_or_else(|e| panic!("{name} written back: {e}"));
        assert_eq!(s, again, "{name}");
    }
}

/// One UAV at 300 m/s over a node that drives at 100 m/s, past two towers: every figure by hand.
#[test]
fn the_evaluator_moves_nodes_and_measures_obstacles_by_hand() {
    let mut s = case(umbra::scenarios::CASE1, 1, 10);
    s.mission.slots = 2;
    s.uavs[0].speed_mps = 300.0;
    s.uavs[0].start = st(-300.0, 0.0, 400.0);
    s.nodes[0].track = Some(Track::Velocity { start_m: [0.0; 3], velocity_mps: [100.0, 0.0, 0.0] });
    // A tower the second segment crosses at x = 150 (fine samples at 135, 150, 165 are inside),
    // and a thin one the first crosses at x = −22.5, between the fine samples at −30 and −15.
    s.obstacles = vec![cylinder("wide", 150.0, 20.0), cylinder("thin", -22.5, 5.0)];
    s.validate().unwrap();
    let t = Trajectory { states: vec![vec![s.uavs[0].start, st(0.0, 0.0, 400.0), st(300.0, 0.0, 400.0)]] };
    let e = evaluate(&s, &t).unwrap();
    // The node is at (100, 0, 0) at step 1 and (200, 0, 0) at step 2: d = √(100² + 400²) both times.
    let d = (100.0f64 * 100.0 + 400.0 * 400.0).sqrt();
    assert!((e.min_mean_distance_margin_m - (d - 400.0)).abs() < 1e-9, "{}", e.min_mean_distance_margin_m);
    assert!((e.min_snr_margin_db - (10.0 * (1e6 / (d * d)).log10() - 3.0)).abs() < 1e-9);
    // (7): the node→UAV vector is (−300, 0, 400), then (−100, 0, 400), then (100, 0, 400):
    // |Δd| = 500 − 412.3 at slot 1 and 0 at slot 2; α = acos(x/d) at each.
    let a0 = (-0.6f64).acos();
    let a1 = (-100.0 / d).acos();
    let a2 = (100.0 / d).acos();
    let g = (10.0 * (a1 - a0).abs() + (d - 500.0).abs() + 10.0 * (a2 - a1).abs()) / 2.0;
    assert!((e.mean_disguise - g).abs() < 1e-9, "{} vs {g}", e.mean_disguise);
    // Clearance at slots: 22.5 − 5 = 17.5 m from the thin tower at step 1 (130 m from the wide).
    assert!((e.min_obstacle_clearance_m.unwrap() - 17.5).abs() < 1e-9);
    assert_eq!((e.violation_counts.obstacle, e.infeasible_intervals), (0, 0));
    // Between slots: three fine instants inside the wide tower, 20 m deep at x = 150; both
    // segments enter a tower, which the exact check finds and sampling finds once.
    let c = umbra::evaluate::continuous::evaluate_segments(&s, &t, 20).unwrap();
    assert_eq!(c.violations.obstacle, 3);
    assert!((c.min_obstacle_clearance_m.unwrap() + 20.0).abs() < 1e-9);
    assert_eq!(c.obstacle_segments, Some(2));
    // Without obstacles and with a stationary node, the new figures are absent.
    let plain = case(umbra::scenarios::CASE1, 1, 10);
    let mut p = plain.clone();
    p.mission.slots = 2;
    p.uavs[0].speed_mps = 300.0;
    p.uavs[0].start = st(-300.0, 0.0, 400.0);
    let e = evaluate(&p, &t).unwrap();
    assert_eq!((e.min_obstacle_clearance_m, e.outage.is_none()), (None, true));
}

/// P(y' < q) of one Rician link (unit mean) by the Poisson–gamma series of 1 − Q1(√(2K), √(2(K+1)q)).
fn one_link(k: f64, q: f64) -> f64 {
    let mut total = 0.0;
    let mut log_w = -k;
    for n in 0..400 {
        if n > 0 {
            log_w += k.ln() - (n as f64).ln();
        }
        total += log_w.exp() * statrs::function::gamma::gamma_lr((n + 1) as f64, (k + 1.0) * q);
    }
    total
}

#[test]
fn the_evaluator_judges_the_outage_criterion_by_the_exact_probability() {
    let mut s = case(umbra::scenarios::CASE1, 1, 10);
    s.mission.slots = 2;
    s.uavs[0].speed_mps = 300.0;
    s.uavs[0].start = st(-300.0, 0.0, 400.0);
    s.eavesdropping.criterion = Criterion::Outage { max: 0.05 };
    s.validate().unwrap();
    // Steps 1 and 2 at 400 m and 500 m: mean SNRs 6.25 and 4 over C = 10^0.3.
    let t = Trajectory { states: vec![vec![s.uavs[0].start, st(0.0, 0.0, 400.0), st(300.0, 0.0, 400.0)]] };
    let e = evaluate(&s, &t).unwrap();
    let c = 10f64.powf(0.3);
    let (p1, p2) = (one_link(10.0, c / 6.25), one_link(10.0, c / 4.0));
    let o = e.outage.as_ref().unwrap();
    assert!((o.per_step[0] - p1).abs() < 1e-9 && (o.per_step[1] - p2).abs() < 1e-9, "{:?} vs {p1}, {p2}", o.per_step);
    assert!(p1 < 0.05 && p2 > 0.05, "{p1} {p2}");
    // Step 1 meets the criterion, step 2 does not, though both meet the mean (10).
    assert_eq!((e.eavesdropping_ratio, e.violation_counts.eavesdropping), (0.5, 1));
    assert!(e.min_snr_margin_db > 0.0);
    // The decoded fraction: 1000 draws per step, mean of 1 − p1 and 1 − p2, within 4 binomial sd.
    let want = 1.0 - (p1 + p2) / 2.0;
    let sd = ((p1 * (1.0 - p1) + p2 * (1.0 - p2)) / 2.0 / 2000.0).sqrt();
    assert!((o.decoded_fraction - want).abs() < 4.0 * sd, "{} vs {want} ± {sd}", o.decoded_fraction);
    // Seeded: the same again.
    assert_eq!(evaluate(&s, &t).unwrap().outage, e.outage);
}

/// rrt on every extension scenario (shortened): no violation of (10)–(12) or of the obstacles
/// at slots, between them, or on any segment; every interval certified where the nodes stand
/// still (a moving node limits a certificate to the next interval, so a later interval may be
/// only feasible).
#[test]
fn rrt_flies_every_extension_scenario_certified_and_clear() {
    for (name, text) in EXTENSIONS {
        let s = case(text, 4, 1500);
        let moving = s.nodes.iter().any(|n| n.track.is_some());
        for seed in 1..=2 {
            let r = fly_kind(&s, PlannerKind::Rrt, seed);
            let statuses: Vec<PlanStatus> = r.intervals.iter().map(|i| i.status).collect();
            let ok =
                |st: &PlanStatus| *st == PlanStatus::Feasible || (moving && *st == PlanStatus::FeasibleUncertified);
            assert!(statuses.iter().all(ok), "{name} seed {seed}: {statuses:?}");
            let e = evaluate(&s, &r.trajectory).unwrap();
            assert_eq!(e.violation_counts.total(), 0, "{name} seed {seed}: {:?}", e.violation_counts);
            let c = evaluate_record(&s, &r).unwrap();
            assert_eq!(c.violations.total(), 0, "{name} seed {seed}: between slots {:?}", c.violations);
            assert!(c.obstacle_segments.is_none_or(|k| k == 0), "{name} seed {seed}: {:?}", c.obstacle_segments);
            if let Some(o) = &e.outage {
                assert!(o.max_outage_probability <= o.outage_max, "{name}: {}", o.max_outage_probability);
            }
        }
    }
}

#[test]
fn unknown_tracks_are_planned_by_prediction_and_never_certified() {
    let mut s = case(EXTENSIONS[0].1, 4, 1500);
    s.planner.node_tracks = NodeTracks::Unknown;
    let r = fly_kind(&s, PlannerKind::Rrt, 1);
    assert!(r.intervals.iter().all(|i| i.status != PlanStatus::Feasible), "{:?}", r.intervals);
    assert!(r.intervals.iter().any(|i| i.status == PlanStatus::FeasibleUncertified));
    // Known, the same scenario certifies every interval (above).
    s.planner.node_tracks = NodeTracks::Known;
    let r = fly_kind(&s, PlannerKind::Rrt, 1);
    assert!(r.intervals.iter().all(|i| i.status == PlanStatus::Feasible));
}

/// rrt-paper gets the paper's extension and nothing else: no vertex of its trees lies inside an
/// obstacle at its time, while segments between vertices are not checked (a wall 4 m thick, thinner
/// than a step, is crossed by edges whose ends both lie outside it).
#[test]
fn rrt_paper_removes_samples_and_vertices_inside_obstacles_and_nothing_else() {
    use umbra::plan::ops::NoOps;
    use umbra::plan::tree::{Env, grow_paper, grow_paper_in};
    use umbra::rng::{Purpose, Streams};
    let mut wall = case(umbra::scenarios::CASE1, 1, 100);
    wall.obstacles = vec![Obstacle {
        name: "wall".into(),
        shape: Shape::Prism { footprint_m: vec![[100.0, -1000.0], [104.0, -1000.0], [104.0, 1000.0], [100.0, 1000.0]] },
        z_min_m: 0.0,
        z_max_m: 1000.0,
        track: None,
    }];
    wall.validate().unwrap();
    let mut crossing = 0;
    let scenarios =
        [Scenario::from_toml_str(EXTENSIONS[1].1).unwrap(), Scenario::from_toml_str(EXTENSIONS[2].1).unwrap(), wall];
    for s in &scenarios {
        let mut model = umbra::model::Model::planning(s);
        for interval in 0..3 {
            model.set_interval(interval * s.mission.slots + 1);
            for (i, u) in s.uavs.iter().enumerate() {
                let rng = || Streams::new(7).rng(Purpose::Tree, interval, i);
                let kin = &model.kinematics[i];
                let tree = grow_paper_in(kin, u.start, Env::of(&model), 3000, s.mission.slots, &mut rng(), &mut NoOps);
                for v in 1..tree.len() as u32 {
                    let t = model.slot_time_s(tree.depth(v) as usize);
                    let p = tree.state(v).position_m;
                    assert!(s.obstacles.iter().all(|o| !o.contains(&p, t)), "{}: vertex {v} inside at {t} s", s.name);
                    let q = tree.state(tree.parent(v).unwrap()).position_m;
                    crossing += usize::from(!model.world.segment_clear(&q, &p, t - s.mission.slot_s, t, 0.0));
                }
            }
        }
        // With the obstacles removed, the tree is Algorithm 1's own.
        let mut bare = s.clone();
        bare.obstacles.clear();
        let bm = umbra::model::Model::planning(&bare);
        let rng = || Streams::new(7).rng(Purpose::Tree, 0, 0);
        let fixed = grow_paper(&bm.kinematics[0], s.uavs[0].start, &bm.nodes, 3000, s.mission.slots, &mut rng());
        let free = grow_paper_in(
            &bm.kinematics[0],
            s.uavs[0].start,
            Env::of(&bm),
            3000,
            s.mission.slots,
            &mut rng(),
            &mut NoOps,
        );
        assert_eq!(fixed.len(), free.len());
        assert!((0..fixed.len() as u32).all(|v| fixed.state(v) == free.state(v)));
    }
    assert!(crossing > 0, "no edge of the paper's trees cuts an obstacle: are segments checked?");
}

#[test]
fn complete_prunes_on_obstacles_and_refuses_moving_nodes() {
    let mut s = case(umbra::scenarios::CASE1, 1, 100);
    s.mission.slots = 4;
    s.planner.search.budget_nodes = 200_000;
    s.planner.search.warm_start = umbra::scenario::WarmStart::Cold;
    // A post 45 m ahead of the UAV (which starts at (0, −300) heading east at 30 m/s): the
    // straight path's second segment runs through it; turning at slot 1 avoids it.
    s.obstacles = vec![Obstacle {
        name: "post".into(),
        shape: Shape::Cylinder { centre_m: [45.0, -300.0], radius_m: 10.0 },
        z_min_m: 0.0,
        z_max_m: 1000.0,
        track: None,
    }];
    s.validate().unwrap();
    let r = fly_kind(&s, PlannerKind::Complete, 1);
    let c = evaluate_record(&s, &r).unwrap();
    assert_eq!(c.obstacle_segments, Some(0), "{:?}", r.intervals[0].status);
    assert!(
        matches!(r.intervals[0].status, PlanStatus::Optimal | PlanStatus::BestFound),
        "{:?}",
        r.intervals[0].status
    );
    // Moving nodes: its bounds do not hold, so it says so.
    s.nodes[0].track = Some(Track::Velocity { start_m: [0.0; 3], velocity_mps: [1.0, 0.0, 0.0] });
    let err = umbra::plan::build_as(PlannerKind::Complete, &s).err().expect("refused");
    assert_eq!(err.key, "node[0].velocity_mps");
}

#[test]
fn the_outage_criterion_keeps_its_promise_under_simulated_fading() {
    let s = case(EXTENSIONS[4].1, 3, 1500);
    let r = fly_kind(&s, PlannerKind::Rrt, 3);
    assert!(r.intervals.iter().all(|i| i.status == PlanStatus::Feasible));
    let e = evaluate(&s, &r.trajectory).unwrap();
    let o = e.outage.as_ref().unwrap();
    assert_eq!(e.eavesdropping_ratio, 1.0);
    assert!(o.max_outage_probability <= 0.05, "{}", o.max_outage_probability);
    assert!(o.node_decoded_fraction.iter().all(|&d| d >= 0.95), "{:?}", o.node_decoded_fraction);
    // The mean criterion's plan of the same scenario is judged by the same exact figures.
    let mut mean = s.clone();
    mean.eavesdropping.criterion = Criterion::Mean;
    let r = fly_kind(&mean, PlannerKind::Rrt, 3);
    let judged = evaluate(&s, &r.trajectory).unwrap();
    assert!(judged.outage.as_ref().unwrap().max_outage_probability > 0.05);
}

#[test]
fn interval_problems_see_the_nodes_where_their_tracks_put_them() {
    let s = Scenario::from_toml_str(EXTENSIONS[0].1).unwrap();
    let mut m = umbra::model::Model::planning(&s);
    let start = s.start_states();
    let p = IntervalProblem::new(&s, &start, 1).unwrap();
    m.set_interval(p.first_step());
    // Interval 1 starts at t = 15 s: the lead is 150 m along its first leg, at (−250, 0).
    assert!((m.nodes_at(0)[0][0] + 250.0).abs() < 1e-9 && m.nodes_at(0)[0][1].abs() < 1e-9);
    // At its end (30 s), at (−100, 0).
    assert!((m.nodes_at(15)[0][0] + 100.0).abs() < 1e-9);
    // Its certificate window is the next interval, 30–45 s, across the turn at 40 s.
    assert_eq!(m.cert_nodes(0).len(), 3);
    assert!((m.cert_nodes(0)[1][0]).abs() < 1e-9 && m.cert_nodes(0)[1][1].abs() < 1e-9);
}

/// Robust acceptance among obstacles and under the outage criterion: with each UAV adopting
/// each plan or loitering its fallback at random (as agents that miss plans do), every
/// interval holds (10)–(12) and keeps clear of every obstacle, at slots and between. (With
/// moving nodes the guarantee lasts only while the robust search finds a plan: a scenario
/// warning says so.)
#[test]
fn robust_acceptance_holds_for_any_adopters_among_obstacles_and_under_outage() {
    use rand::{RngExt, SeedableRng};
    for (name, text) in EXTENSIONS.into_iter().filter(|(n, _)| ["nofly", "moving-obstacle", "case5-outage"].contains(n))
    {
        let mut s = case(text, 12, 1000);
        s.planner.rrt.acceptance = umbra::scenario::Acceptance::Robust;
        assert!(s.warnings().is_empty(), "{name}");
        // On this pattern of misses plain `rrt` breaks (10) at 22 slots of moving-obstacle.
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
        let run = umbra::experiment::adoption::fly_adopting_with(&s, |_, _| rng.random_bool(0.6)).unwrap();
        let (traj, missed) = (run.trajectory, run.missed);
        assert!(missed > 0, "{name}");
        let e = evaluate(&s, &traj).unwrap();
        assert_eq!(e.violation_counts.total(), 0, "{name}: {:?}", e.violation_counts);
        let c = umbra::evaluate::continuous::evaluate_segments(&s, &traj, 20).unwrap();
        assert_eq!(c.violations.total(), 0, "{name}: between slots {:?}", c.violations);
        if let Some(o) = &e.outage {
            assert!(o.max_outage_probability <= o.outage_max, "{name}: {}", o.max_outage_probability);
        }
    }
    // The warning with moving nodes.
    let mut convoy = Scenario::from_toml_str(EXTENSIONS[0].1).unwrap();
    convoy.planner.rrt.acceptance = umbra::scenario::Acceptance::Robust;
    assert!(convoy.warnings().iter().any(|w| w.to_string().contains("planner.robust")));
}

/// Violations of a trajectory at slots and between them (obstacle segments by the exact test).
fn violations_of(s: &Scenario, traj: &Trajectory) -> (usize, usize) {
    let e = evaluate(s, traj).unwrap();
    let c = umbra::evaluate::continuous::evaluate_segments(s, traj, 20).unwrap();
    (e.violation_counts.total(), c.violations.total() + c.obstacle_segments.unwrap_or(0))
}

/// Robust acceptance with moving obstacles and moving nodes, over seeds 1–20 of
/// `moving-obstacle`, `convoy` and `mix`: flown by everyone (`umbra run --set
/// planner.robust=true`) and with each UAV adopting each plan with p = 0.6. Prints one row per
/// scenario and mode; every row must show 0 violations. Long: run with `--ignored`.
#[test]
#[ignore = "sweep of 120 missions; cargo test --release -p umbra --test suite robust_acceptance_sweep -- --ignored --nocapture"]
fn robust_acceptance_sweep_with_moving_obstacles_and_nodes() {
    let mut bad = Vec::new();
    for (name, text) in EXTENSIONS.into_iter().filter(|(n, _)| ["moving-obstacle", "convoy", "mix"].contains(n)) {
        for mode in ["robust run", "adoption p = 0.6"] {
            let (mut slots, mut between, mut certified, mut intervals, mut d_sum) = (0, 0, 0, 0, 0.0);
            for seed in 1..=20u64 {
                let mut s = Scenario::from_toml_str(text).unwrap();
                s.planner.rrt.acceptance = umbra::scenario::Acceptance::Robust;
                s.mission.seed = seed;
                let traj = if mode == "robust run" {
                    let r = fly_kind(&s, PlannerKind::Rrt, seed);
                    certified += r.intervals.iter().filter(|i| i.certification.is_certified()).count();
                    r.trajectory
                } else {
                    let run = umbra::experiment::adoption::fly_adopting(&s, 0.6).unwrap();
                    certified += run.certified_intervals;
                    run.trajectory
                };
                intervals += s.mission.intervals;
                let (a, b) = violations_of(&s, &traj);
                d_sum += evaluate(&s, &traj).unwrap().mean_disguise;
                if a + b > 0 {
                    bad.push(format!("{name} {mode} seed {seed}: {a} at slots, {b} between"));
                }
                slots += a;
                between += b;
            }
            println!(
                "| {name} | {mode} | 20 | {slots} | {between} | {certified} of {intervals} | {:.4} |",
                d_sum / 20.0
            );
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}
