//! The evaluator against figures computed by hand.

use crate::fixtures::case;
use std::f64::consts::FRAC_PI_2;
use umbra::evaluate;
use umbra::mission::Trajectory;
use umbra::model::dynamics::UavState;

fn st(x: f64, y: f64, z: f64, h: f64) -> UavState {
    UavState { position_m: [x, y, z], heading_rad: h }
}

/// One UAV at 300 m/s flies over a node at the origin: (−300,0,400) → (0,0,400) → (300,0,400).
#[test]
fn one_uav_flyover_by_hand() {
    let mut s = case(umbra::scenarios::CASE1, 1, 10);
    s.mission.slots = 2;
    s.uavs[0].speed_mps = 300.0;
    s.uavs[0].start = st(-300.0, 0.0, 400.0, 0.0);
    let traj = Trajectory { states: vec![vec![s.uavs[0].start, st(0.0, 0.0, 400.0, 0.0), st(300.0, 0.0, 400.0, 0.0)]] };
    let e = evaluate(&s, &traj).unwrap();
    // d = 500, 400, 500; α = acos(−0.6), π/2, acos(0.6): |Δα| = asin(0.6) each slot.
    let change = 10.0 * 0.6f64.asin() + 100.0; // η|Δα| + |Δd| = 106.435
    assert!((e.mean_disguise - change).abs() < 1e-9, "D = mean g = {}", e.mean_disguise);
    assert!((e.objective - 2.0 * change / 400.0).abs() < 1e-12, "(9) = {}", e.objective);
    // (12): mean of 400 and 500 = 450 vs D_1 = 400.
    assert!((e.min_mean_distance_margin_m - 50.0).abs() < 1e-9);
    // (10): SNR 1e6/500² = 4 → 6.0206 dB at the worst slot; C = 3 dB.
    assert!((e.min_snr_margin_db - (10.0 * 4f64.log10() - 3.0)).abs() < 1e-12);
    assert_eq!(e.eavesdropping_ratio, 1.0);
    assert_eq!(e.infeasible_intervals, 0);
    assert_eq!(e.min_separation_m, None);
    assert_eq!(e.dynamics.violations, 0);
    assert!(e.dynamics.max_position_error_m < 1e-9);
}

/// Two UAVs, one far away: E counts only steps where every node hears the threshold.
#[test]
fn eavesdropping_ratio_and_separation_by_hand() {
    let mut s = case(umbra::scenarios::CASE2, 1, 10);
    s.mission.slots = 2;
    s.safety.d_safe_m = 50.0;
    s.eavesdropping.threshold_db = 3.0;
    // Level, straight flight east at V = 30 and 25 m/s; uav2 is 40 m behind uav1 in y.
    s.uavs[0].start = st(0.0, 0.0, 500.0, 0.0);
    s.uavs[1].start = st(0.0, 60.0, 500.0, 0.0);
    let a = [st(0.0, 0.0, 500.0, 0.0), st(30.0, 0.0, 500.0, 0.0), st(60.0, 0.0, 500.0, 0.0)];
    let b = [st(0.0, 60.0, 500.0, 0.0), st(25.0, 60.0, 490.0, 0.0), st(50.0, 40.0, 480.0, 0.0)];
    let traj = Trajectory { states: vec![a.to_vec(), b.to_vec()] };
    let e = evaluate(&s, &traj).unwrap();
    // Step 2 of uav2 is not a move of (13): y changed by −20 while heading east.
    assert_eq!(e.dynamics.violations, 1);
    assert!((e.dynamics.max_position_error_m - 20.0).abs() < 1e-9);
    // Separations: step 1 √(5² + 60² + 10²) = 61.03, step 2 √(10² + 40² + 20²) = 45.83 < 50.
    let sep2 = (100.0f64 + 1600.0 + 400.0).sqrt();
    assert!((e.min_separation_m.unwrap() - sep2).abs() < 1e-12);
    assert_eq!(e.infeasible_intervals, 1, "(11) fails at step 2");
    // Both UAVs about 500 m up: F ≈ 2·1e6/500² ≈ 8 ≫ 2, so E = 1.
    assert_eq!(e.eavesdropping_ratio, 1.0);
    // A threshold between the two steps' combined SNRs halves E.
    let f = |p: [f64; 3]| 1e6 / (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    let f1 = 10.0 * (f(a[1].position_m) + f(b[1].position_m)).log10();
    let f2 = 10.0 * (f(a[2].position_m) + f(b[2].position_m)).log10();
    assert!((f1 - f2).abs() > 0.01);
    s.eavesdropping.threshold_db = 0.5 * (f1 + f2);
    let e = evaluate(&s, &traj).unwrap();
    assert_eq!(e.eavesdropping_ratio, 0.5);
    assert!((e.min_snr_margin_db - (f1.min(f2) - s.eavesdropping.threshold_db)).abs() < 1e-12);
    assert_eq!(e.nodes[0].eavesdropping_ratio, 0.5);
}

/// The threshold schedule applies from its `from_step` on, inclusive.
#[test]
fn threshold_schedule_by_hand() {
    let mut s = case(umbra::scenarios::CASE1, 2, 10);
    s.mission.slots = 2;
    s.uavs[0].start = st(0.0, -300.0, 400.0, FRAC_PI_2);
    // Hovering is impossible under (13), but the evaluator measures whatever it is given:
    // the UAV stays 500 m from the node (SNR 6.02 dB).
    let traj = Trajectory { states: vec![vec![s.uavs[0].start; 5]] };
    s.eavesdropping.schedule = vec![umbra::scenario::ThresholdChange { from_step: 4, threshold_db: 7.0 }];
    let e = evaluate(&s, &traj).unwrap();
    assert_eq!(e.eavesdropping_ratio, 0.75, "steps 1–3 at 3 dB pass, step 4 at 7 dB fails");
    assert_eq!(e.infeasible_intervals, 1);
    assert!(e.intervals[0].feasible && !e.intervals[1].feasible);
    assert_eq!(e.mean_disguise, 0.0);
    assert_eq!(e.dynamics.violations, 4, "standing still is not a move of (13)");
}

#[test]
fn wrong_shapes_are_errors_not_panics() {
    let s = case(umbra::scenarios::CASE2, 1, 10);
    let one = Trajectory { states: vec![vec![s.uavs[0].start; 16]] };
    assert!(evaluate(&s, &one).is_err());
    let short = Trajectory { states: vec![vec![s.uavs[0].start; 3], vec![s.uavs[1].start; 16]] };
    let err = evaluate(&s, &short).unwrap_err();
    assert!(err.to_string().contains("uav1"), "{err}");
}

/// The position tolerance X: step 0 is the start within X, a step a move of (13) within 2·X
/// (both of its ends may be off by X). On the flyover of [`one_uav_flyover_by_hand`]:
#[test]
fn position_tolerance_by_hand() {
    use umbra::evaluate::evaluate_with_tolerance;
    let mut s = case(umbra::scenarios::CASE1, 1, 10);
    s.mission.slots = 2;
    s.uavs[0].speed_mps = 300.0;
    s.uavs[0].start = st(-300.0, 0.0, 400.0, 0.0);
    let flown = |dx: [f64; 3], middle_dx: f64| Trajectory {
        states: vec![vec![
            st(-300.0 + dx[0], dx[1], 400.0 + dx[2], 0.0),
            st(dx[0] + middle_dx, dx[1], 400.0 + dx[2], 0.0),
            st(300.0 + dx[0], dx[1], 400.0 + dx[2], 0.0),
        ]],
    };
    // Every state 5 mm off (3-4-5): the start is 0.005 m away, every step exact.
    let shifted = flown([0.003, 0.004, 0.0], 0.0);
    for (x, start_ok) in [(0.0051, true), (0.0049, false), (evaluate::DEFAULT_POSITION_TOLERANCE_M, false)] {
        let e = evaluate_with_tolerance(&s, &shifted, x).unwrap();
        assert_eq!((e.start_matches, e.violation_counts.start), (start_ok, usize::from(!start_ok)), "X = {x}");
        assert_eq!(e.dynamics.violations, 0, "X = {x}");
    }
    // The middle state 15 mm off along x: both steps are 0.015 m from (13)'s move, within
    // 2 · 0.008 = 0.016 but not 2 · 0.007 = 0.014; a negative X counts as 0.
    let bumped = flown([0.0; 3], 0.015);
    for (x, violations) in [(0.008, 0), (0.007, 2), (-1.0, 2)] {
        let e = evaluate_with_tolerance(&s, &bumped, x).unwrap();
        assert_eq!(e.dynamics.violations, violations, "X = {x}");
        assert!((e.dynamics.max_position_error_m - 0.015).abs() < 1e-9, "{}", e.dynamics.max_position_error_m);
        assert!(e.start_matches);
    }
    // evaluate() is evaluate_with_tolerance at 10⁻⁶ m.
    assert_eq!(evaluate(&s, &bumped).unwrap(), evaluate_with_tolerance(&s, &bumped, 1e-6).unwrap());
}
