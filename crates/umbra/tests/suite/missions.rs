//! Whole missions on the shipped cases, checked through the evaluator.

use crate::fixtures::{case, fly_seeded};
use umbra::evaluate;

/// Case 1 and Case 5 from their files: the trajectory follows (13), the evaluator's interval
/// figures match what the planner claimed, and infeasible intervals are the ones the planner
/// flagged.
#[test]
fn cases_1_and_5_fly_and_evaluate_consistently() {
    for text in [umbra::scenarios::CASE1, umbra::scenarios::CASE5] {
        let s = case(text, 4, 2000);
        let r = fly_seeded(&s, 3);
        assert_eq!(r.trajectory.steps(), 60);
        let e = evaluate(&s, &r.trajectory).unwrap();
        assert_eq!(e.dynamics.violations, 0);
        assert!(e.dynamics.max_position_error_m < 1e-9);
        for (iv, rec) in e.intervals.iter().zip(&r.intervals) {
            let c = rec.claim;
            assert!((iv.objective - c.objective).abs() < 1e-9 * (1.0 + c.objective.abs()));
            assert!((iv.min_snr_margin_db - c.min_snr_margin_db).abs() < 1e-9);
            assert!((iv.min_mean_distance_margin_m - c.min_mean_distance_margin_m).abs() < 1e-9);
            match (iv.min_separation_m, c.min_separation_m) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9),
                (a, b) => assert_eq!(a, b),
            }
            assert_eq!(iv.feasible, !rec.status.is_infeasible(), "{:?}", rec.status);
        }
        // The whole-run figures are the interval figures aggregated.
        let obj: f64 = e.intervals.iter().map(|iv| iv.objective).sum();
        assert!((e.objective - obj).abs() < 1e-12 * (1.0 + obj));
        // E is the share of steps at which every node hears C: the intervals' counts over K·L,
        // and no node's own share can be lower.
        let ok: usize = e.intervals.iter().map(|iv| iv.eavesdropping_steps).sum();
        assert_eq!(e.eavesdropping_ratio, ok as f64 / e.steps as f64);
        assert!(e.nodes.iter().all(|n| n.eavesdropping_ratio >= e.eavesdropping_ratio));
        // D is the mean over UAVs of each UAV's mean over nodes and steps (equal weights).
        let per_uav = e.uavs.iter().map(|u| u.mean_disguise).sum::<f64>() / e.uavs.len() as f64;
        assert!((e.mean_disguise - per_uav).abs() < 1e-12 * e.mean_disguise, "{} vs {per_uav}", e.mean_disguise);
    }
}

/// The same seed gives the same trajectory, whatever rayon's thread count.
#[test]
fn missions_are_deterministic_across_thread_counts() {
    let mut s = case(umbra::scenarios::CASE5, 2, 1500);
    // Tree paths only: on Case 5 the fixed paths (`planner.primitives`) win every interval,
    // whatever the seed.
    s.planner.rrt.primitives = 0;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| fly_seeded(&s, 11).trajectory)
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
    assert_ne!(one, fly_seeded(&s, 12).trajectory, "another seed, another flight");
}

/// Every shipped case parses, validates, and writes back to TOML that parses to itself.
#[test]
fn shipped_cases_round_trip_through_toml() {
    for (stem, text) in umbra::scenarios::PAPER_CASES {
        let s = umbra::Scenario::from_toml_str(text).unwrap_or_else(|e| panic!("{stem}: {e}"));
        let again = umbra::Scenario::from_toml_str(&s.to_toml_string()).unwrap();
        assert_eq!(s, again, "{stem}");
    }
}

/// A team launched 2.2–2.5 km south of Case 5's nodes: rrt flies a transit to its target
/// formation (status `ingress`), then plans normally; (10) holds at every step from the first
/// at which it does, no later than 1.3 × the arrival lower bound + one interval, and (11) holds
/// at every step and between steps.
#[test]
fn a_team_launched_far_away_flies_in_and_then_eavesdrops() {
    let text = include_str!("../../../../scenarios/ingress/case5-south.toml");
    let s = case(text, 14, 2000);
    let r = fly_seeded(&s, 3);
    let statuses: Vec<_> = r.intervals.iter().map(|i| i.status.word()).collect();
    let transit = statuses.iter().take_while(|w| **w == "ingress").count();
    assert!(transit >= 3, "{statuses:?}");
    assert!(statuses[transit..].iter().all(|w| *w == "feasible"), "{statuses:?}");
    let e = evaluate(&s, &r.trajectory).unwrap();
    let lb = r.arrival_lower_bound_s().unwrap();
    let acq = e.acquisition.acquisition_step.expect("acquired");
    let t = s.mission.slots as f64 * s.mission.slot_s;
    assert!(acq as f64 * s.mission.slot_s <= 1.3 * lb + t, "acquired at step {acq}, bound {lb} s");
    assert_eq!(e.acquisition.eavesdropping_ratio_after_first, Some(1.0));
    assert_eq!(e.violation_counts.safety, 0);
    let c = umbra::evaluate::continuous::evaluate_record(&s, &r).unwrap();
    assert_eq!(c.violations.safety, 0, "{c:?}");
    assert!(r.lapses().is_empty());
}

/// Launched behind a wall to climb over, a no-fly zone to go round, and an obstacle moving
/// across the approach: the transit never enters an obstacle (at slots, or along any segment by
/// the exact test), keeps (11) at and between slots, and acquires the nodes within 1.3 × the
/// obstacle-aware arrival bound + one interval; from then on (10) holds at every step.
#[test]
fn transits_keep_clear_of_walls_no_fly_zones_and_moving_obstacles() {
    let cases = [
        ("wall", include_str!("../../../../scenarios/ingress/case5-wall.toml")),
        ("nfz", include_str!("../../../../scenarios/ingress/case5-nfz.toml")),
        ("crossing", include_str!("../../../../scenarios/ingress/case5-crossing.toml")),
    ];
    for (name, text) in cases {
        let s = case(text, 9, 2000);
        let r = fly_seeded(&s, 1);
        assert_eq!(r.intervals[0].status.word(), "ingress", "{name}");
        let e = evaluate(&s, &r.trajectory).unwrap();
        assert_eq!(e.violation_counts.obstacle, 0, "{name}");
        assert_eq!(e.violation_counts.safety, 0, "{name}");
        assert_eq!(e.violation_counts.mean_distance, 0, "{name}");
        let c = umbra::evaluate::continuous::evaluate_record(&s, &r).unwrap();
        assert_eq!(c.obstacle_segments, Some(0), "{name}");
        assert!(c.min_obstacle_clearance_m.unwrap() >= 0.0, "{name}: {:?}", c.min_obstacle_clearance_m);
        assert_eq!(c.violations.safety, 0, "{name}");
        let lb = r.arrival_lower_bound_s().unwrap();
        let acq = e.acquisition.acquisition_step.unwrap_or_else(|| panic!("{name}: never acquired"));
        let t = s.mission.slots as f64 * s.mission.slot_s;
        assert!(acq as f64 * s.mission.slot_s <= 1.3 * lb + t, "{name}: acquired at step {acq}, bound {lb} s");
        assert_eq!(e.acquisition.eavesdropping_ratio_after_first, Some(1.0), "{name}");
        // Between slots too, (10) holds from the acquisition step on.
        let between = c.acquisition_s.unwrap_or_else(|| panic!("{name}: never acquired between slots"));
        assert!(between <= acq as f64 * s.mission.slot_s + 1e-9, "{name}: {between} s vs step {acq}");
        // No interval is reported infeasible: every way is open.
        assert!(r.intervals.iter().all(|i| !i.status.is_infeasible()), "{name}");
    }
}

/// The no-fly zone spans the whole altitude band, so the arrival bound goes round it: longer
/// than the straight line, which it never undercuts.
#[test]
fn the_arrival_bound_goes_round_a_no_fly_zone() {
    let text = include_str!("../../../../scenarios/ingress/case5-nfz.toml");
    let s = case(text, 1, 2000);
    let m = umbra::model::Model::new(&s);
    let d = umbra::analysis::diagnose(&s);
    let f = d.formation.expect("a formation");
    let around = d.arrival_lower_bound_s.expect("bounds");
    for ((u, k), (c, lb)) in s.uavs.iter().zip(&m.kinematics).zip(f.circles.iter().zip(&around)) {
        let straight = umbra::plan::formation::uav_arrival_lower_bound_s(k, s.mission.slot_s, &u.start, c);
        assert!(*lb >= straight - 1e-9, "{}: {lb} < {straight}", u.name);
    }
    let straight_team = s
        .uavs
        .iter()
        .zip(&m.kinematics)
        .zip(&f.circles)
        .map(|((u, k), c)| umbra::plan::formation::uav_arrival_lower_bound_s(k, s.mission.slot_s, &u.start, c))
        .fold(0.0, f64::max);
    let team = around.iter().copied().fold(0.0, f64::max);
    assert!(team > straight_team + 1.0, "{team} vs straight {straight_team}");
}

/// Lapses come from the plans' certification: planners that never certify report none (even
/// where they plan `feasible` intervals), and `rrt`'s lapses are exactly its runs of
/// uncertified intervals after the first certified one.
#[test]
fn lapses_come_from_certification() {
    use umbra::scenario::PlannerKind;
    let mut s = case(umbra::scenarios::CASE1, 10, 40);
    s.planner.rrt.samples = 40;
    for kind in ["rrt-paper", "random"] {
        let r = crate::fixtures::fly_kind(&s, PlannerKind::from_name(kind).unwrap(), 0);
        assert!(r.intervals.iter().all(|i| !i.certification.is_certified()), "{kind}");
        assert!(r.lapses().is_empty(), "{kind}: {:?}", r.lapses());
    }
    let text = include_str!("../../../../scenarios/ingress/case5-south.toml");
    let r = fly_seeded(&case(text, 8, 2000), 1);
    let certified: Vec<bool> = r.intervals.iter().map(|i| i.certification.is_certified()).collect();
    // Certified exactly when rrt reports a certified plan; the transit before is not a lapse.
    for (i, c) in r.intervals.iter().zip(&certified) {
        assert_eq!(*c, i.status == umbra::plan::PlanStatus::Feasible, "{:?}", i.status);
    }
    let first = certified.iter().position(|c| *c).expect("certified after the transit");
    assert!(first >= 1);
    let expected: Vec<usize> =
        (first..certified.len()).filter(|&k| !certified[k] && (k == first || certified[k - 1])).collect();
    assert_eq!(r.lapses().iter().map(|l| l.interval).collect::<Vec<_>>(), expected);
}
