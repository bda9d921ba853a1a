//! `random-walk`: one slot by hand, uniform headings, determinism, and what the evaluator sees.

use super::*;
use crate::evaluate::evaluate;
use crate::mission::fly;
use crate::plan::PlanStatus;

fn case1() -> Scenario {
    Scenario::from_toml_str(crate::scenarios::CASE1).unwrap()
}

#[test]
fn one_slot_moves_v_tau_along_the_heading_and_then_draws_a_new_one() {
    // Case 1's uav1: V = 30 m/s, τ = 1 s, W = 10 m/s, band [200, 600] m. From (0, 0, 400)
    // heading 0, slot 1 moves 30 m along +x, climbs by −10, 0 or +10 m, and ends on the heading
    // drawn first from the UAV's stream.
    let mut s = case1();
    s.uavs[0].start.position_m = [0.0, 0.0, 400.0];
    s.uavs[0].start.heading_rad = 0.0;
    let start = s.start_states();
    let streams = Streams::new(7);
    let plan = RandomWalk::new(&s).unwrap().plan(&IntervalProblem::new(&s, &start, 0).unwrap(), &streams).unwrap();
    let first = plan.states[0][0];
    assert_eq!([first.position_m[0], first.position_m[1]], [30.0, 0.0]);
    assert!([390.0, 400.0, 410.0].contains(&first.position_m[2]), "{:?}", first.position_m);
    let mut rng = streams.rng(Purpose::RandomWalk, 0, 0);
    let drawn: f64 = rng.random_range(0.0..TAU);
    assert_eq!(first.heading_rad, wrap_angle(drawn));
    // Every later slot: exactly V·τ = 30 m horizontally along the previous state's heading.
    for w in plan.states[0].windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.position_m[0] - a.position_m[0], b.position_m[1] - a.position_m[1]);
        assert!((dx - 30.0 * a.heading_rad.cos()).abs() < 1e-9 && (dy - 30.0 * a.heading_rad.sin()).abs() < 1e-9);
        let dz = b.position_m[2] - a.position_m[2];
        assert!([-10.0, 0.0, 10.0].iter().any(|c| (dz - c).abs() < 1e-9), "climb {dz}");
    }
}

/// The chi-square statistic of `values` in [0, 2π) over `bins` equal bins.
fn chi_square(values: &[f64], bins: usize) -> f64 {
    let mut counts = vec![0usize; bins];
    for v in values {
        counts[((v / TAU * bins as f64) as usize).min(bins - 1)] += 1;
    }
    let expected = values.len() as f64 / bins as f64;
    counts.iter().map(|&c| (c as f64 - expected).powi(2) / expected).sum()
}

/// The chi-square quantile with `k` degrees of freedom at normal quantile `z` (Wilson–Hilferty).
fn chi_square_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn headings_are_uniform_and_climbs_are_drawn_among_the_allowed() {
    let mut s = case1();
    s.mission.slots = 9000;
    let start = s.start_states();
    let plan =
        RandomWalk::new(&s).unwrap().plan(&IntervalProblem::new(&s, &start, 0).unwrap(), &Streams::new(3)).unwrap();
    let headings: Vec<f64> = plan.states[0].iter().map(|st| st.heading_rad.rem_euclid(TAU)).collect();
    // 9000 draws in 36 bins, 250 expected per bin: under uniformity the statistic exceeds the
    // z = 5 quantile of χ²(35) (≈ 94.6) with probability about 3·10⁻⁷.
    let bins = 36;
    let limit = chi_square_quantile((bins - 1) as f64, 5.0);
    let stat = chi_square(&headings, bins);
    assert!(stat < limit, "χ² = {stat:.1}, limit {limit:.1}");
    // The test can fail: the same draws folded into [0, π) leave half the bins empty.
    let folded: Vec<f64> = headings.iter().map(|h| h % std::f64::consts::PI).collect();
    assert!(chi_square(&folded, bins) > 10.0 * limit);
    // Turns are not bound by U·τ = 1 rad: about (π − 1)/π of them exceed it.
    let big = plan.states[0].windows(2).filter(|w| wrap_angle(w[1].heading_rad - w[0].heading_rad).abs() > 1.0).count();
    let share = big as f64 / 8999.0;
    assert!((share - (1.0 - 1.0 / std::f64::consts::PI)).abs() < 0.03, "{share}");
    // Climbs: mid-band the three are equally likely; the band is kept.
    let mut climbs = [0usize; 3];
    for c in &plan.controls[0] {
        climbs[c.climb as usize] += 1;
    }
    assert!(climbs.iter().all(|&n| (n as i64 - 3000).abs() < 300), "{climbs:?}");
    assert!(plan.states[0].iter().all(|st| (200.0..=600.0).contains(&st.position_m[2])));
    assert_eq!(plan.status, PlanStatus::Unchecked);
}

#[test]
fn same_seed_same_bytes_and_the_evaluator_counts_only_the_turns() {
    let mut s = crate::experiment::generate::variant(&case1(), Some(3), None).unwrap();
    s.mission.intervals = 3;
    s.mission.seed = 11;
    let a = fly(&s, &mut RandomWalk::new(&s).unwrap()).unwrap();
    let b = fly(&s, &mut RandomWalk::new(&s).unwrap()).unwrap();
    let bits = |t: &crate::mission::Trajectory| {
        t.states
            .iter()
            .flatten()
            .flat_map(|st| st.position_m.into_iter().chain([st.heading_rad]))
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a.trajectory), bits(&b.trajectory));
    // Another seed, another walk.
    s.mission.seed = 12;
    let c = fly(&s, &mut RandomWalk::new(&s).unwrap()).unwrap();
    assert_ne!(bits(&a.trajectory), bits(&c.trajectory));
    // Positions and climbs are (13)'s; only turns beyond U·τ are violations.
    let e = evaluate(&s, &a.trajectory).unwrap();
    assert!(e.dynamics.max_position_error_m < 1e-6, "{}", e.dynamics.max_position_error_m);
    assert!(e.dynamics.violations > 0 && e.dynamics.max_turn_error_rad > 0.5);
    assert!(e.start_matches);
}
