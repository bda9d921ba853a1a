//! Invariants over random inputs.

use crate::fixtures::{Random, fly_kind};
use proptest::prelude::*;
use std::f64::consts::PI;
use umbra::evaluate;
use umbra::evaluate::continuous::evaluate_segments;
use umbra::model::dynamics::{Choice, Control, Kinematics, UavState};
use umbra::plan::PlanStatus;
use umbra::scenario::Airspace;
use umbra::scenario::PlannerKind;

fn choice() -> impl Strategy<Value = Choice> {
    prop_oneof![Just(Choice::Minus), Just(Choice::Zero), Just(Choice::Plus)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// (13): every allowed step moves exactly V·τ horizontally along the old heading,
    /// changes z by −W·τ, 0 or W·τ within the band, and turns by −U·τ, 0 or U·τ.
    #[test]
    fn flight_model_invariants(
        x in -1e4..1e4f64, y in -1e4..1e4f64, z in 200.0..600.0f64, h in -PI..PI,
        v in 0.1..60.0f64, w in 0.1..30.0f64, u in 0.01..3.0f64, tau in 0.05..3.0f64,
        seq in proptest::collection::vec((choice(), choice()), 1..40),
    ) {
        let kin = Kinematics { step_m: v * tau, climb_m: w * tau, turn_rad: u * tau,
            airspace: Airspace { z_min_m: 200.0, z_max_m: 600.0 } };
        let mut s = UavState { position_m: [x, y, z], heading_rad: h };
        for (turn, climb) in seq {
            let c = Control { turn, climb };
            let allowed = kin.allowed(&s).any(|a| a == c);
            match kin.step(&s, c) {
                None => prop_assert!(!allowed && climb != Choice::Zero),
                Some(n) => {
                    prop_assert!(allowed);
                    let dx = n.position_m[0] - s.position_m[0];
                    let dy = n.position_m[1] - s.position_m[1];
                    prop_assert!((dx.hypot(dy) - v * tau).abs() < 1e-9 * (1.0 + v * tau));
                    prop_assert!((dy.atan2(dx) - s.heading_rad).sin().abs() < 1e-9);
                    let dz = n.position_m[2] - s.position_m[2];
                    prop_assert!((dz - climb.sign() * w * tau).abs() < 1e-9);
                    prop_assert!((200.0..=600.0).contains(&n.position_m[2]));
                    prop_assert!(n.heading_rad > -PI && n.heading_rad <= PI);
                    let turned = n.heading_rad - s.heading_rad - turn.sign() * u * tau;
                    prop_assert!(turned.sin().abs() < 1e-9 && turned.cos() > 0.0);
                    s = n;
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    /// On random scenarios, rrt and rrt-paper never panic, fly only moves of (13), and the
    /// evaluator's per-interval figures equal the planners' own claims; over missions of at
    /// least 5 intervals, rrt never leaves its certified set once it is in it.
    #[test]
    fn evaluator_agrees_with_planner_claims(
        uavs in 1usize..4, nodes in 1usize..4, slots in 1usize..8, intervals in 5usize..8,
        samples in 1usize..300, paths in 1usize..8, combinations in 1usize..30,
        layout in proptest::collection::vec(0.0..1.0f64, 12),
        seed in any::<u64>(),
    ) {
        let s = Random { uavs, nodes, slots, intervals, samples, paths, combinations, layout }.build();
        for kind in [PlannerKind::Rrt, PlannerKind::RrtPaper] {
        let r = fly_kind(&s, kind, seed);
        let e = evaluate(&s, &r.trajectory).unwrap();
        prop_assert_eq!(e.dynamics.violations, 0);
        for (iv, rec) in e.intervals.iter().zip(&r.intervals) {
            let c = rec.claim;
            prop_assert!((iv.objective - c.objective).abs() <= 1e-9 * (1.0 + c.objective.abs()));
            prop_assert!((iv.min_snr_margin_db - c.min_snr_margin_db).abs() <= 1e-9);
            prop_assert!((iv.min_mean_distance_margin_m - c.min_mean_distance_margin_m).abs() <= 1e-9);
            prop_assert_eq!(iv.min_separation_m.is_some(), c.min_separation_m.is_some());
            if let (Some(a), Some(b)) = (iv.min_separation_m, c.min_separation_m) {
                prop_assert!((a - b).abs() <= 1e-9);
            }
            if kind == PlannerKind::RrtPaper {
                // Slot instants only, as published: its verdict is the evaluator's.
                prop_assert_eq!(iv.feasible, !rec.status.is_infeasible());
            } else if !rec.status.is_infeasible() && !matches!(rec.status, PlanStatus::Ingress { .. }) {
                // rrt checks between slots too, so it may refuse what the slots alone allow.
                prop_assert!(iv.feasible);
            }
        }
        if kind == PlannerKind::Rrt {
            // Recursive feasibility: after a certified interval, every interval is certified.
            for w in r.intervals.windows(2) {
                if w[0].status == PlanStatus::Feasible {
                    prop_assert_eq!(w[1].status, PlanStatus::Feasible);
                }
            }
            // A mission without a fallback or a transit keeps (4) and (5) at every instant.
            if r.intervals.iter().all(|i| matches!(i.status, PlanStatus::Feasible | PlanStatus::FeasibleUncertified)) {
                let c = evaluate_segments(&s, &r.trajectory, 20).unwrap();
                prop_assert_eq!(c.eavesdropping_time_ratio, 1.0, "{:?}", c);
                prop_assert!(c.min_separation_m.is_none_or(|d| d >= s.safety.d_safe_m - 1e-9), "{:?}", c);
            }
        }
        }
        let again = umbra::Scenario::from_toml_str(&s.to_toml_string()).unwrap();
        prop_assert_eq!(&s, &again);
    }
}
