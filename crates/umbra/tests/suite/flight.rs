//! Flying plans with the continuous model (1), and checking between slots.

use crate::fixtures::{Random, case, fly_seeded};
use proptest::prelude::*;
use std::f64::consts::PI;
use umbra::evaluate::continuous::{TrackSource, evaluate_record, evaluate_segments, evaluate_track, segments};
use umbra::execution::controller::{Command, Limits, step};
use umbra::execution::{Execution, Flight};
use umbra::mission::{Trajectory, fly_with};
use umbra::model::dynamics::{UavState, wrap_angle};
use umbra::plan::{IntervalPlan, IntervalProblem, PlanError, Planner};
use umbra::rng::Streams;
use umbra::scenario::{ExecutionKind, Node, Uav};
use umbra::{Scenario, evaluate, plan};

/// A scenario flown with `flight` under the given disturbances.
fn flying(mut s: Scenario, wind_mps: f64, wind_dir_deg: f64, gust_mps: f64, noise_m: f64) -> Scenario {
    s.execution.kind = ExecutionKind::Flight;
    s.execution.wind_mps = wind_mps;
    s.execution.wind_dir_deg = wind_dir_deg;
    s.execution.gust_mps = gust_mps;
    s.execution.noise_m = noise_m;
    s.validate().expect("valid flight scenario");
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// (1) integrated exactly: whatever the command (saturated into the bounds) and the wind,
    /// a fine step turns by u·h with |u| ≤ U, climbs |Δz| ≤ W·h, stays in [Z_min, Z_max],
    /// and moves v·h·sinc(u·h/2) through the air plus wind·h over the ground.
    #[test]
    fn one_fine_step_respects_the_bounds_of_model_1(
        x in -1e4..1e4f64, y in -1e4..1e4f64, z in 200.0..600.0f64, th in -PI..PI,
        v in -50.0..80.0f64, u in -4.0..4.0f64, w in -40.0..40.0f64,
        wx in -10.0..10.0f64, wy in -10.0..10.0f64, h in 0.001..1.0f64,
        vmax in 1.0..40.0f64, umax in 0.1..2.0f64, wmax in 0.5..15.0f64,
    ) {
        let lim = Limits { speed_mps: vmax, turn_rate_rps: umax, climb_rate_mps: wmax, z_min_m: 200.0, z_max_m: 600.0 };
        let c = Command { speed_mps: v, turn_rate_rps: u, climb_rate_mps: w }.saturated(&lim);
        prop_assert!(c.speed_mps >= 0.0 && c.speed_mps <= vmax);
        prop_assert!(c.turn_rate_rps.abs() <= umax && c.climb_rate_mps.abs() <= wmax);
        let s = UavState { position_m: [x, y, z], heading_rad: th };
        let n = step(&s, &c, [wx, wy], &lim, h);
        prop_assert!((200.0..=600.0).contains(&n.position_m[2]));
        prop_assert!((n.position_m[2] - z).abs() <= wmax * h * (1.0 + 1e-12) + 1e-9);
        prop_assert!(n.heading_rad > -PI && n.heading_rad <= PI);
        prop_assert!(wrap_angle(n.heading_rad - th).abs() <= umax * h * (1.0 + 1e-12) + 1e-12);
        // Air-relative displacement: a chord of the arc flown at v, never longer than v·h.
        let air = (n.position_m[0] - x - wx * h).hypot(n.position_m[1] - y - wy * h);
        prop_assert!(air <= c.speed_mps * h * (1.0 + 1e-12) + 1e-9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Whole flights on random scenarios under random wind, gusts and noise: every fine step
    /// of the track respects (1)'s speed, turn-rate, climb-rate and altitude bounds, and the
    /// slot states of the trajectory are the track's samples at slot instants.
    #[test]
    fn flown_tracks_respect_the_bounds_of_model_1(
        uavs in 1usize..4, nodes in 1usize..3, slots in 1usize..6,
        layout in proptest::collection::vec(0.0..1.0f64, 12),
        wind in 0.0..8.0f64, dir in -180.0..180.0f64, gust in 0.0..3.0f64, noise in 0.0..3.0f64,
        step in 0.02..0.4f64, seed in any::<u64>(),
    ) {
        let mut s = Random { uavs, nodes, slots, intervals: 2, samples: 150, paths: 4, combinations: 10, layout }.build();
        s.execution.fine_step_s = step;
        let s = flying(s, wind, dir, gust, noise);
        let r = fly_seeded(&s, seed);
        let track = r.track.as_ref().expect("flight records a track");
        let c = evaluate_track(&s, track).unwrap();
        let b = c.bounds.unwrap();
        prop_assert_eq!(b.violations, 0, "{:?}", b);
        prop_assert!(b.max_speed_ratio <= 1.0 && b.max_turn_ratio <= 1.0 + 1e-9 && b.max_climb_ratio <= 1.0 + 1e-9);
        prop_assert!(b.min_z_m >= s.airspace.z_min_m && b.max_z_m <= s.airspace.z_max_m);
        let n = track.per_slot;
        for (states, samples) in r.trajectory.states.iter().zip(&track.samples) {
            for (step, st) in states.iter().enumerate() {
                prop_assert_eq!(st.position_m, samples[step * n].position_m);
                prop_assert_eq!(st.heading_rad, samples[step * n].heading_rad);
            }
        }
    }
}

/// The same seed flies the same track, whatever rayon's thread count (the planners use
/// threads; the disturbances draw from per-(interval, UAV) streams); another seed does not.
#[test]
fn flight_is_deterministic_across_thread_counts() {
    let s = flying(case(umbra::scenarios::CASE5, 3, 1000), 3.0, 30.0, 1.0, 0.5);
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| fly_seeded(&s, seed))
    };
    let one = run(1, 4);
    let two = run(2, 4);
    assert!(one.track.is_some());
    assert_eq!(one.track, two.track);
    assert_eq!(one.trajectory, two.trajectory);
    assert_ne!(one.track, run(1, 5).track, "another seed, another flight");
}

/// The largest distance between (13)'s polyline and the smoothed path the controller flies:
/// the arc tangent to both segments of a corner Δ ≤ U_i·τ at their midpoints passes
/// (V_i·τ/2)·tan(Δ/4) inside the corner (docs/flight.md). With no wind, gusts or noise the
/// controller reproduces that path exactly (its feedforward is the path's own speed and
/// turn rate, and the integrator is exact), so this is the whole tracking error.
fn corner_bound_m(s: &Scenario) -> f64 {
    let tau = s.mission.slot_s;
    s.uavs.iter().map(|u| 0.5 * u.speed_mps * tau * (0.25 * (u.turn_rate_rps * tau).min(PI)).tan()).fold(0.0, f64::max)
}

/// No wind, gusts or noise: the flown track stays within the corner bound of the plan at
/// every fine instant (3.83 m for Case 5's 30 m/s UAV), and reaches it (rrt's plans turn).
#[test]
fn without_disturbances_flight_tracks_the_plan_within_the_corner_bound() {
    for text in [umbra::scenarios::CASE5, umbra::scenarios::CASE1] {
        let s = flying(case(text, 4, 1500), 0.0, 0.0, 0.0, 0.0);
        let bound = corner_bound_m(&s);
        let r = fly_seeded(&s, 2);
        let c = evaluate_record(&s, &r).unwrap();
        assert_eq!(c.source, TrackSource::Flight);
        assert!(c.max_tracking_error_m <= bound + 1e-6, "{} > {bound}", c.max_tracking_error_m);
        assert!(c.max_tracking_error_m >= 0.5 * bound, "plans turn, so the corners show: {}", c.max_tracking_error_m);
        // Slot instants are fine instants, so the flown slot states are within the bound of the
        // planned ones too; they are not moves of (13) from each other (the heading at a slot
        // instant is half-way round the corner), which the dynamics check reports.
        let e = evaluate(&s, &r.trajectory).unwrap();
        assert!(e.dynamics.violations > 0);
    }
    let s = flying(case(umbra::scenarios::CASE5, 1, 100), 0.0, 0.0, 0.0, 0.0);
    assert!((corner_bound_m(&s) - 15.0 * 0.25f64.tan()).abs() < 1e-12); // 3.830 m
}

/// A planner that records the starts it is given, and flies rrt's plans.
struct Recording {
    inner: Box<dyn Planner>,
    starts: Vec<Vec<UavState>>,
    ends: Vec<Vec<UavState>>,
}

impl Planner for Recording {
    fn name(&self) -> &'static str {
        "recording"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        self.starts.push(problem.start().to_vec());
        let plan = self.inner.plan(problem, streams)?;
        self.ends.push(plan.states.iter().filter_map(|row| row.last().copied()).collect());
        Ok(plan)
    }
}

/// Each interval is planned from the state flight actually reached, not the planned one;
/// under wind those differ, and the dynamics check counts the deviations (expected, not an
/// error).
#[test]
fn flight_plans_each_interval_from_the_actual_state() {
    let s = flying(case(umbra::scenarios::CASE5, 3, 1000), 3.0, 0.0, 0.0, 0.0);
    let mut s = s;
    s.mission.seed = 7;
    let mut p = Recording { inner: plan::build(&s).unwrap(), starts: Vec::new(), ends: Vec::new() };
    let mut x = Flight::new(&s);
    assert_eq!(x.kind(), ExecutionKind::Flight);
    let r = fly_with(&s, &mut p, &mut x, &mut ()).unwrap();
    let l = s.mission.slots;
    for (k, start) in p.starts.iter().enumerate() {
        for (i, st) in start.iter().enumerate() {
            assert_eq!(*st, r.trajectory.states[i][k * l], "interval {k}, uav {i}");
        }
    }
    assert_eq!(p.starts[0], s.start_states());
    let e = evaluate(&s, &r.trajectory).unwrap();
    assert!(e.dynamics.violations > 0, "wind moves the UAVs off (13)");
    assert!(e.dynamics.max_position_error_m > 1.0);
}

/// `execution.replan_from = "plan"`: each interval is planned from the previous plan's end,
/// while the UAVs fly on from where they are. Under wind and gusts the flown and planned states
/// differ, yet the track is one continuous flight (no fine step longer than air speed plus
/// wind allows, the boundaries included), trajectory.csv records the flown states, and with
/// ρ covering the tracking error every interval is planned certified and continuous E = 1.
#[test]
fn replanning_from_the_plan_flies_one_reference_and_keeps_every_start_certified() {
    let mut s = flying(case(umbra::scenarios::CASE5, 4, 1000), 5.0, 0.0, 1.0, 0.0);
    s.execution.replan_from = umbra::scenario::ReplanFrom::Plan;
    s.planner.rrt.deviation_m = 150.0;
    s.mission.seed = 3;
    s.validate().unwrap();
    let mut p = Recording { inner: plan::build(&s).unwrap(), starts: Vec::new(), ends: Vec::new() };
    let r = fly_with(&s, &mut p, &mut Flight::new(&s), &mut ()).unwrap();
    let l = s.mission.slots;
    assert_eq!(p.starts[0], s.start_states());
    let mut apart = 0.0f64;
    for k in 1..s.mission.intervals {
        assert_eq!(p.starts[k], p.ends[k - 1], "interval {k} starts at the previous plan's end");
        for (i, st) in p.starts[k].iter().enumerate() {
            apart = apart.max(umbra::model::distance(&st.position_m, &r.trajectory.states[i][k * l].position_m));
        }
    }
    assert!(apart > 1.0, "wind moves the flown states off the plan ({apart} m)");

    let track = r.track.as_ref().unwrap();
    let reach = |i: usize| (s.uavs[i].speed_mps + s.execution.wind_mps + 6.0 * s.execution.gust_mps) * track.step_s;
    for (i, samples) in track.samples.iter().enumerate() {
        for w in samples.windows(2) {
            let d = umbra::model::distance(&w[0].position_m, &w[1].position_m);
            assert!(d <= reach(i), "uav {i}: a fine step of {d} m");
        }
        for (step, st) in r.trajectory.states[i].iter().enumerate() {
            assert_eq!(st.position_m, samples[step * track.per_slot].position_m, "uav {i}, step {step}");
        }
    }
    assert!(r.intervals.iter().all(|iv| iv.certification.is_certified()), "{:?}", r.intervals);
    let c = evaluate_record(&s, &r).unwrap();
    assert!(c.max_tracking_error_m <= s.planner.rrt.deviation_m, "the premise: {} m", c.max_tracking_error_m);
    assert_eq!(c.eavesdropping_time_ratio, 1.0, "{c:?}");
    assert!(c.min_separation_m.is_some_and(|d| d >= s.safety.d_safe_m), "{c:?}");
    // The paper's loop on the same flight plans from the flown states instead.
    s.execution.replan_from = umbra::scenario::ReplanFrom::Flown;
    let mut q = Recording { inner: plan::build(&s).unwrap(), starts: Vec::new(), ends: Vec::new() };
    let flown = fly_with(&s, &mut q, &mut Flight::new(&s), &mut ()).unwrap();
    for k in 1..s.mission.intervals {
        for (i, st) in q.starts[k].iter().enumerate() {
            assert_eq!(*st, flown.trajectory.states[i][k * l]);
        }
    }
}

/// With one sample per slot, the between-slot evaluation of an ideal run is the slot
/// evaluator's; with more samples it only adds instants, so it can only find less margin.
#[test]
fn segment_sampling_agrees_with_the_slot_evaluator_at_slot_instants() {
    let s = case(umbra::scenarios::CASE5, 3, 1500);
    let r = fly_seeded(&s, 3);
    assert!(r.track.is_none(), "ideal records no track");
    let e = evaluate(&s, &r.trajectory).unwrap();
    let one = evaluate_segments(&s, &r.trajectory, 1).unwrap();
    assert_eq!(one.source, TrackSource::Segments);
    assert_eq!(one.samples, e.steps);
    assert_eq!(one.eavesdropping_time_ratio, e.eavesdropping_ratio);
    assert_eq!(one.min_snr_margin_db, e.min_snr_margin_db);
    assert_eq!(one.min_separation_m, e.min_separation_m);
    assert!((one.min_mean_distance_margin_m - e.min_mean_distance_margin_m).abs() < 1e-9);
    assert!((one.mean_disguise - e.mean_disguise).abs() < 1e-12 * e.mean_disguise);
    assert_eq!(one.max_tracking_error_m, 0.0);
    let acquired = e.acquisition.acquisition_step.map(|k| k as f64 * s.mission.slot_s);
    assert_eq!(one.acquisition_s, acquired);
    let fine = evaluate_record(&s, &r).unwrap(); // the scenario's default step, 0.05 s
    assert_eq!(fine.samples, 20 * e.steps);
    assert!(fine.min_snr_margin_db <= e.min_snr_margin_db);
    assert!(fine.min_separation_m.unwrap() <= e.min_separation_m.unwrap());
    // The segments as a track evaluate the same way (and the ideal track is not (1)-flyable,
    // so only flight tracks carry a bounds check).
    let track = segments(&s, &r.trajectory, 20);
    let as_track = evaluate_track(&s, &track).unwrap();
    assert_eq!(as_track.eavesdropping_time_ratio, fine.eavesdropping_time_ratio);
    assert_eq!(as_track.min_snr_margin_db, fine.min_snr_margin_db);
    assert!(fine.bounds.is_none());
}

/// Two UAVs, one node at the origin, one slot of 1 s, C = 6 dB, F_j = 10⁶·Σ 1/d² (a = 2):
///
/// - A flies (300, 0, 400) → (900, 0, 400), B flies (−900, 0, 400) → (−300, 0, 400).
/// - At both slot instants one UAV is at d² = 250 000 and the other at d² = 970 000:
///   F = 4 + 1.0309 = 5.0309, 7.017 dB ≥ C. The slot check passes.
/// - Half-way both are at (±600, 0, 400), d² = 520 000: F = 2·1.9231 = 3.8462, 5.850 dB < C.
/// - A quarter of the way: d² = 362 500 and 722 500: F = 2.7586 + 1.3841 = 4.1427, 6.173 dB.
///
/// So with 4 samples per slot the continuous E is 3/4 and the margin −0.1497 dB. A second
/// pair crossing paths (A (0, −100) → (0, 100), B (−100, 0) → (100, 0), both at 400 m) is
/// 141.4 m apart at both slot instants and meets half-way: separation 0.
#[test]
fn segment_sampling_catches_what_slot_instants_miss() {
    let mut s = case(umbra::scenarios::CASE1, 1, 10);
    s.mission.slots = 1;
    s.eavesdropping.threshold_db = 6.0;
    let uav = |name: &str, x: f64, y: f64| Uav {
        name: name.into(),
        start: UavState { position_m: [x, y, 400.0], heading_rad: 0.0 },
        speed_mps: 600.0,
        turn_rate_rps: 1.0,
        climb_rate_mps: 10.0,
        mean_distance_min_m: 100.0,
    };
    s.uavs = vec![uav("a", 300.0, 0.0), uav("b", -900.0, 0.0)];
    s.nodes = vec![Node { name: "q".into(), position_m: [0.0, 0.0, 0.0], track: None }];
    s.validate().unwrap();
    let at = |x: f64, y: f64| UavState { position_m: [x, y, 400.0], heading_rad: 0.0 };
    let t = Trajectory { states: vec![vec![at(300.0, 0.0), at(900.0, 0.0)], vec![at(-900.0, 0.0), at(-300.0, 0.0)]] };
    let e = evaluate(&s, &t).unwrap();
    assert_eq!(e.eavesdropping_ratio, 1.0);
    assert!((e.min_snr_margin_db - (10.0 * (4.0 + 1e6 / 970_000.0f64).log10() - 6.0)).abs() < 1e-12);
    let c = evaluate_segments(&s, &t, 4).unwrap();
    assert_eq!(c.samples, 4);
    assert_eq!(c.eavesdropping_time_ratio, 0.75);
    let mid = 10.0 * (2.0 * 1e6 / 520_000.0f64).log10() - 6.0;
    assert!((c.min_snr_margin_db - mid).abs() < 1e-12 && (mid + 0.1497).abs() < 1e-4, "{}", c.min_snr_margin_db);
    assert_eq!(evaluate_segments(&s, &t, 1).unwrap().eavesdropping_time_ratio, 1.0);

    let t = Trajectory { states: vec![vec![at(0.0, -100.0), at(0.0, 100.0)], vec![at(-100.0, 0.0), at(100.0, 0.0)]] };
    let e = evaluate(&s, &t).unwrap();
    assert!((e.min_separation_m.unwrap() - 100.0 * 2f64.sqrt()).abs() < 1e-9);
    let c = evaluate_segments(&s, &t, 2).unwrap();
    assert!(c.min_separation_m.unwrap().abs() < 1e-9, "{:?}", c.min_separation_m);
}

/// Scenario files: `[execution]` is optional, round-trips, names unknown keys and bad values.
#[test]
fn execution_table_parses_validates_and_round_trips() {
    let base = umbra::scenarios::CASE5;
    let s = Scenario::from_toml_str(base).unwrap();
    assert_eq!(s.execution, umbra::scenario::ExecutionParams::default());
    assert!(!s.to_toml_string().contains("[execution]"), "defaults are not written");
    let text = format!("{base}\n[execution]\nkind = \"flight\"\nwind_mps = 3.0\nwind_dir_deg = -90.0\n");
    let f = Scenario::from_toml_str(&text).unwrap();
    assert_eq!(f.execution.kind, ExecutionKind::Flight);
    assert_eq!(f.execution.fine_step_s, 0.05);
    assert_eq!(f.execution.gust_tau_s, 5.0);
    let [wx, wy] = f.execution.wind_vector_mps();
    assert!(wx.abs() < 1e-12 && (wy + 3.0).abs() < 1e-12);
    assert_eq!(Scenario::from_toml_str(&f.to_toml_string()).unwrap(), f);
    assert!(!f.to_toml_string().contains("replan_from"), "the default is not written");
    let p = Scenario::from_toml_str(&format!("{text}replan_from = \"plan\"\n")).unwrap();
    assert_eq!(p.execution.replan_from, umbra::scenario::ReplanFrom::Plan);
    assert!(p.to_toml_string().contains("replan_from = \"plan\""));
    assert_eq!(Scenario::from_toml_str(&p.to_toml_string()).unwrap(), p);
    for (extra, key) in [
        ("kind = \"warp\"", "execution.kind"),
        ("wind_mps = -1.0", "execution.wind_mps"),
        ("fine_step_s = 0.0", "execution.fine_step_s"),
        ("gust_tau_s = 0.0", "execution.gust_tau_s"),
        ("noise_m = nan", "execution.noise_m"),
        ("gusts = 1.0", "execution.gusts"),
        ("replan_from = \"later\"", "execution.replan_from"),
    ] {
        let err = Scenario::from_toml_str(&format!("{base}\n[execution]\n{extra}\n")).unwrap_err();
        assert_eq!(err.key, key, "{extra}: {err}");
        assert!(err.line.is_some(), "{extra}: {err}");
    }
    // The fine step divides τ: τ/⌈τ/h⌉.
    let mut p = f.execution;
    p.fine_step_s = 0.3;
    assert_eq!(p.samples_per_slot(1.0), 4);
    p.fine_step_s = 0.05;
    assert_eq!(p.samples_per_slot(1.0), 20);
    assert_eq!(p.samples_per_slot(0.5), 10);
    p.fine_step_s = 5.0;
    assert_eq!(p.samples_per_slot(1.0), 1);
}
