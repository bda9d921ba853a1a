//! `complete` against brute force, its budgets and causes, and property tests of its bounds.

use super::bounds::{later_step, reachable_cos, step_bounds};
use super::*;
use crate::model::Point;
use crate::model::channel::linear_to_db;
use crate::model::disguise::{bearing, slot_change};
use crate::model::dynamics::{Choice, Kinematics};
use crate::plan::Infeasibility;
use crate::scenarios;
use std::f64::consts::PI;

pub(super) fn shortened(text: &str, slots: usize, uavs: usize) -> Scenario {
    let mut s = Scenario::from_toml_str(text).unwrap();
    s.mission.slots = slots;
    s.mission.intervals = 1;
    s.uavs.truncate(uavs);
    s.planner.tree.samples = 300;
    s
}

fn run(s: &Scenario) -> IntervalPlan {
    let start = s.start_states();
    Complete::new(s).unwrap().plan(&IntervalProblem::new(s, &start, 0).unwrap(), &Streams::new(s.mission.seed)).unwrap()
}

/// Every control sequence of UAV i: 9^L paths (fewer at the band's edges), no pruning.
pub(super) fn all_paths(model: &Model, i: usize, start: &UavState) -> Vec<Candidate> {
    let kin = &model.kinematics[i];
    let mut paths: Vec<(Vec<UavState>, Vec<Control>)> = vec![(Vec::new(), Vec::new())];
    for _ in 0..model.slots {
        let mut next = Vec::new();
        for (states, controls) in &paths {
            let at = *states.last().unwrap_or(start);
            for c in kin.allowed(&at) {
                let (mut s2, mut c2) = (states.clone(), controls.clone());
                s2.push(kin.step(&at, c).unwrap());
                c2.push(c);
                next.push((s2, c2));
            }
        }
        paths = next;
    }
    paths.into_iter().map(|(s, c)| Candidate::new(model, i, start, s, c)).collect()
}

/// Brute force: the largest (9) over every feasible joint control sequence, if any, and
/// how many sequences are feasible out of how many.
fn brute_force(s: &Scenario) -> (Option<f64>, usize, usize) {
    let model = Model::new(s);
    let start = s.start_states();
    let thresholds = IntervalProblem::new(s, &start, 0).unwrap().thresholds_db();
    let sets: Vec<Vec<Candidate>> = (0..start.len()).map(|i| all_paths(&model, i, &start[i])).collect();
    let mut best: Option<f64> = None;
    let (mut feasible, mut total) = (0, 0);
    let mut pick = vec![0usize; sets.len()];
    'all: loop {
        let picks: Vec<&Candidate> = pick.iter().zip(&sets).map(|(&p, set)| &set[p]).collect();
        let sc = score_checked(&model, &thresholds, &picks, CHECKS);
        total += 1;
        if sc.is_feasible() {
            feasible += 1;
            if best.is_none_or(|b| sc.objective > b) {
                best = Some(sc.objective);
            }
        }
        for (p, set) in pick.iter_mut().zip(&sets) {
            *p += 1;
            if *p < set.len() {
                continue 'all;
            }
            *p = 0;
        }
        break;
    }
    (best, feasible, total)
}

/// `complete` agrees with brute force on `s`: same optimum, or both find none. Returns
/// brute force's (feasible, total) counts.
fn agrees(s: &Scenario, label: &str) -> (usize, usize) {
    let (want, feasible, total) = brute_force(s);
    let plan = run(s);
    let r = plan.search.expect("complete reports its search");
    match want {
        Some(v) => {
            assert_eq!(plan.status, PlanStatus::Optimal, "{label}: brute force finds {v}");
            assert!((plan.claim.objective - v).abs() < 1e-9, "{label}: {} vs {v}", plan.claim.objective);
            assert_eq!(r.gap, 0.0, "{label}");
            assert_eq!(r.bound, plan.claim.objective, "{label}");
        }
        None => {
            assert!(plan.status.is_infeasible(), "{label}: brute force finds none, got {}", plan.status);
            assert_eq!(r.bound, f64::NEG_INFINITY, "{label}: infeasibility is proven");
        }
    }
    assert_eq!(plan.states.len(), s.uavs.len(), "{label}");
    assert_eq!(plan.controls.len(), s.uavs.len(), "{label}");
    assert!(plan.states.iter().all(|p| p.len() == s.mission.slots), "{label}");
    assert!(plan.controls.iter().all(|p| p.len() == s.mission.slots), "{label}");
    (feasible, total)
}

/// A random valid layout: `uavs` UAVs and `nodes` nodes around the origin.
pub(super) fn random_layout(seed: u64, uavs: usize, nodes: usize, slots: usize) -> Scenario {
    use rand::{RngExt, SeedableRng};
    let mut rng = crate::rng::UmbraRng::seed_from_u64(seed);
    let mut s = shortened(scenarios::CASE1, slots, 1);
    let template = s.uavs[0].clone();
    s.uavs = (0..uavs)
        .map(|i| {
            let mut u = template.clone();
            u.name = format!("uav{}", i + 1);
            // 80 m apart in x, so the starts respect d_safe = 20 m.
            u.start.position_m =
                [i as f64 * 80.0 - 300.0, rng.random_range(-400.0..400.0), rng.random_range(200.0..600.0)];
            u.start.heading_rad = rng.random_range(-3.1..3.1);
            u.speed_mps = rng.random_range(10.0..40.0);
            u.turn_rate_rps = rng.random_range(0.2..1.5);
            u.climb_rate_mps = rng.random_range(2.0..20.0);
            u.mean_distance_min_m = rng.random_range(100.0..500.0);
            u
        })
        .collect();
    let node = s.nodes[0].clone();
    s.nodes = (0..nodes)
        .map(|j| {
            let mut q = node.clone();
            q.name = format!("node{}", j + 1);
            q.position_m = [rng.random_range(-600.0..600.0), rng.random_range(-600.0..600.0), 0.0];
            q
        })
        .collect();
    s.eavesdropping.threshold_db = rng.random_range(-3.0..6.0);
    s.disguise.eta = rng.random_range(0.5..20.0);
    s.validate().unwrap();
    s
}

#[test]
fn matches_brute_force_one_uav_on_the_paper_cases() {
    for (name, text) in scenarios::PAPER_CASES {
        for slots in 1..=5 {
            for warm in [true, false] {
                let mut s = shortened(text, slots, 1);
                s.planner.search.warm_start = crate::scenario::WarmStart::heuristic_if(warm);
                agrees(&s, &format!("{name} L={slots} warm={warm}"));
            }
        }
    }
}

#[test]
fn matches_brute_force_two_uavs_on_the_paper_cases() {
    for (name, text) in &scenarios::PAPER_CASES[1..] {
        for slots in 1..=3 {
            agrees(&shortened(text, slots, 2), &format!("{name} L={slots}"));
        }
    }
}

#[test]
fn matches_brute_force_on_random_layouts() {
    let mut feasible = 0;
    for seed in 0..12u64 {
        let (uavs, slots) = if seed % 2 == 0 { (1, 4) } else { (2, 2 + (seed % 4 == 1) as usize) };
        let s = random_layout(seed, uavs, 1 + (seed % 3) as usize, slots);
        feasible += (agrees(&s, &format!("seed {seed}")).0 > 0) as usize;
    }
    assert!(feasible >= 3, "only {feasible} random layouts were feasible");
}

#[test]
fn matches_brute_force_when_constraints_bind() {
    // Each variant makes some sequences infeasible but not all (checked below).
    let binding = |s: &mut Scenario, which: usize| match which {
        0 => s.eavesdropping.threshold_db = 5.8, // (10): the lone UAV must stay within 513 m
        1 => s.uavs[0].mean_distance_min_m = 520.0, // (12): it must fly away from the node
        2 => {
            s.eavesdropping.threshold_db = 5.8; // (10) and (12) together: 228 of 9^5 remain
            s.uavs[0].mean_distance_min_m = 505.0;
        }
        _ => {
            // (11) between slots: two UAVs 40 m apart along x and 15 m apart in y fly head-on and
            // pass each other within slot 1. Their closest approach is 20.3 m when both climb
            // apart (vertical gap 20 m·t), 16.6 m when only one does: with d_safe = 20 m they
            // must both climb apart, although every slot instant alone would allow more.
            s.uavs[1].start.position_m = [40.0, -285.0, 400.0];
            s.uavs[1].start.heading_rad = PI;
            s.safety.d_safe_m = 20.0;
        }
    };
    for which in 0..4 {
        let (uavs, slots) = if which == 3 { (2, 2) } else { (1, 5) };
        let mut s = shortened(scenarios::CASE2, slots, uavs);
        binding(&mut s, which);
        s.validate().unwrap();
        let (feasible, total) = agrees(&s, &format!("variant {which}"));
        assert!(feasible > 0 && feasible < total, "variant {which}: {feasible} of {total} feasible");
    }
    // Two UAVs, two nodes: (10) needs both UAVs' SNRs at each node, (12) keeps them away.
    let mut s = shortened(scenarios::CASE3, 3, 2);
    s.eavesdropping.threshold_db = 6.7;
    s.uavs[1].mean_distance_min_m = 480.0;
    let (feasible, total) = agrees(&s, "case3 binding");
    assert!(feasible > 0 && feasible < total, "case3: {feasible} of {total}");
}

#[test]
fn proves_infeasibility_and_names_the_cause() {
    // (12) out of reach: the UAV cannot average 5 km from the node in 3 slots.
    let mut s = shortened(scenarios::CASE1, 3, 1);
    s.uavs[0].mean_distance_min_m = 5000.0;
    assert_eq!(agrees(&s, "far").0, 0);
    assert_eq!(run(&s).status, PlanStatus::Infeasible(Infeasibility::MeanDistance { uav: 0 }));
    // (10) out of reach: 40 dB needs the UAV within 10 m of the node.
    let mut s = shortened(scenarios::CASE2, 2, 2);
    s.eavesdropping.threshold_db = 40.0;
    assert_eq!(agrees(&s, "loud").0, 0);
    assert_eq!(run(&s).status, PlanStatus::Infeasible(Infeasibility::Eavesdropping));
    // (11) out of reach: uav2 flies into uav1's next position and neither can climb away.
    let mut s = shortened(scenarios::CASE2, 2, 2);
    for u in &mut s.uavs {
        u.climb_rate_mps = 5.0;
        u.mean_distance_min_m = 100.0;
    }
    s.uavs[1].start.position_m = [0.0, -279.0, 400.0];
    s.uavs[1].start.heading_rad = (-21.0f64).atan2(30.0);
    s.uavs[1].speed_mps = 21.0f64.hypot(30.0);
    s.validate().unwrap();
    assert_eq!(agrees(&s, "crash").0, 0);
    let plan = run(&s);
    assert_eq!(plan.status, PlanStatus::Infeasible(Infeasibility::Safety));
    assert!(plan.claim.min_snr_margin_db >= 0.0, "the fallback still eavesdrops");
}

#[test]
fn budgets_give_proven_bounds_and_never_a_worse_plan() {
    let mut s = shortened(scenarios::CASE1, 12, 1);
    s.planner.search.budget_nodes = 1 << 40;
    let optimum = run(&s);
    assert_eq!(optimum.status, PlanStatus::Optimal);
    let best = optimum.claim.objective;
    for warm in [true, false] {
        let mut last = f64::NEG_INFINITY;
        for budget in [1, 3, 10, 100, 1000, 10_000] {
            s.planner.search.budget_nodes = budget;
            s.planner.search.warm_start = crate::scenario::WarmStart::heuristic_if(warm);
            let plan = run(&s);
            let r = plan.search.unwrap();
            let label = format!("warm={warm} budget={budget}");
            // The search and any diagnosis after it share the budget.
            assert!(r.nodes <= budget, "{label}: {} nodes", r.nodes);
            assert!(plan.states[0].len() == 12 && plan.controls[0].len() == 12, "{label}");
            // The bound is proven: it is at least the true optimum.
            assert!(r.bound >= best - 1e-12, "{label}: bound {} below the optimum {best}", r.bound);
            match plan.status {
                PlanStatus::BestFound => {
                    assert!(r.bound >= plan.claim.objective && r.gap >= 0.0, "{label}");
                    assert!((r.gap - (r.bound - plan.claim.objective)).abs() < 1e-15, "{label}");
                    assert!(plan.claim.objective >= last, "{label}: worse than a smaller budget");
                    last = plan.claim.objective;
                }
                PlanStatus::Infeasible(_) => {
                    assert!(last == f64::NEG_INFINITY, "{label}: lost the incumbent");
                    assert!(r.gap == f64::INFINITY && r.bound.is_finite(), "{label}: not proven");
                }
                other => panic!("{label}: {other}"),
            }
        }
    }
    // A time budget that has already run out still returns a full plan.
    s.planner.search.budget_nodes = 1 << 40;
    s.planner.search.budget_s = Some(1e-9);
    let plan = run(&s);
    assert!(matches!(plan.status, PlanStatus::BestFound | PlanStatus::Infeasible(_)), "{}", plan.status);
    assert_eq!(plan.states[0].len(), 12);
}

/// One node budget per interval: the diagnosis gets only what the search left of it, whether
/// the search proved infeasibility or ran out, and still names a cause and returns a plan.
#[test]
fn complete_diagnosis_shares_the_interval_budget() {
    let hard = |case: &str, slots: usize, threshold_db: f64, scale: f64, budget: u64| {
        let mut s = shortened(case, slots, 5);
        s.eavesdropping.threshold_db = threshold_db;
        s.uavs.iter_mut().for_each(|u| u.mean_distance_min_m *= scale);
        s.planner.search.warm_start = crate::scenario::WarmStart::Cold;
        s.planner.search.budget_nodes = budget;
        s.validate().unwrap();
        s
    };
    // Proven infeasible within the budget; a separate diagnosis budget made it 201 nodes.
    let proven = hard(scenarios::CASE3, 15, 7.0, 1.6, 200);
    let plan = run(&proven);
    let r = plan.search.unwrap();
    assert_eq!((r.bound, r.gap), (f64::NEG_INFINITY, 0.0), "infeasibility is proven");
    assert!(r.nodes <= 200, "{} nodes", r.nodes);
    // With ten times the budget the diagnosis decides every relaxation: the same cause.
    let ample = run(&hard(scenarios::CASE3, 15, 7.0, 1.6, 2000));
    assert!(ample.search.unwrap().nodes < 2000);
    assert_eq!(ample.status, PlanStatus::Infeasible(Infeasibility::Eavesdropping));
    assert_eq!(plan.status, ample.status);
    // The search spends the whole budget without a plan: nothing is left, and the cause is
    // the documented unproven one. A separate diagnosis budget made it 4000 nodes.
    let spent = hard(scenarios::CASE3, 8, 6.5, 1.3, 2000);
    let plan = run(&spent);
    let r = plan.search.unwrap();
    assert_eq!(r.nodes, 2000);
    assert_eq!(r.gap, f64::INFINITY, "not proven");
    assert_eq!(plan.status, PlanStatus::Infeasible(Infeasibility::Eavesdropping));
    // No relaxation was searched and warm start is off: straight and level flight, all 8 slots.
    assert_eq!((plan.states.len(), plan.controls.len()), (2, 2));
    assert!(plan.states.iter().all(|p| p.len() == 8));
    assert!(plan.controls.iter().flatten().all(|c| *c == Control::STRAIGHT));
}

#[test]
fn large_teams_return_within_budget() {
    let mut s = shortened(scenarios::CASE6, 15, 5);
    s.planner.search.budget_nodes = 5000;
    let plan = run(&s);
    let r = plan.search.unwrap();
    assert!(r.nodes <= 5000, "search and diagnosis together stay within the budget: {}", r.nodes);
    assert!(plan.states.iter().all(|p| p.len() == 15) && plan.states.len() == 5);
    if plan.status == PlanStatus::BestFound {
        assert!(r.bound >= plan.claim.objective);
    }
}

#[test]
fn evaluator_agrees_with_the_claims_and_results_repeat() {
    use crate::{evaluate, mission};
    let mut s = shortened(scenarios::CASE3, 4, 2);
    s.mission.intervals = 3;
    let fly = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| mission::fly(&s, &mut Complete::new(&s).unwrap()).unwrap())
    };
    let record = fly(1);
    let again = fly(2);
    assert_eq!(record.trajectory, again.trajectory);
    for (a, b) in record.intervals.iter().zip(&again.intervals) {
        assert_eq!((a.status, a.claim, a.search), (b.status, b.claim, b.search));
    }
    let eval = evaluate(&s, &record.trajectory).unwrap();
    assert_eq!(eval.dynamics.violations, 0);
    for (k, (iv, rec)) in eval.intervals.iter().zip(&record.intervals).enumerate() {
        assert_eq!(rec.status, PlanStatus::Optimal, "interval {k}");
        assert!(iv.feasible, "interval {k}");
        assert!((rec.claim.objective - iv.objective).abs() < 1e-9, "interval {k}");
        assert!((rec.claim.min_snr_margin_db - iv.min_snr_margin_db).abs() < 1e-9, "interval {k}");
        let sep = (rec.claim.min_separation_m.unwrap() - iv.min_separation_m.unwrap()).abs();
        assert!(sep < 1e-9, "interval {k}");
        assert!((rec.claim.min_mean_distance_margin_m - iv.min_mean_distance_margin_m).abs() < 1e-9);
    }
}

/// A one-UAV, one-node model with the given kinematics and node, for the bound tests.
fn tiny_model(v: f64, w: f64, u: f64, node: Point, eta: f64) -> Scenario {
    let mut s = shortened(scenarios::CASE1, 8, 1);
    s.uavs[0].speed_mps = v;
    s.uavs[0].climb_rate_mps = w;
    s.uavs[0].turn_rate_rps = u;
    s.nodes[0].position_m = node;
    s.disguise.eta = eta;
    s
}

fn choice() -> impl proptest::strategy::Strategy<Value = Choice> {
    use proptest::prelude::*;
    prop_oneof![Just(Choice::Minus), Just(Choice::Zero), Just(Choice::Plus)]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 2000, ..Default::default() })]

    /// One step of (13) never scores more than [`step_bounds`] allows, given the step
    /// length, any lower bound on both ends' distance and any bound on the radial part.
    #[test]
    fn single_steps_never_exceed_the_step_bound(
        x in -800.0..800.0f64, y in -800.0..800.0f64, z in 200.0..600.0f64, h in -PI..PI,
        qz in -100.0..500.0f64, v in 0.5..60.0f64, w in 0.0..30.0f64, eta in 0.1..30.0f64,
        climb in choice(), shrink in 0.0..1.0f64, loosen in 0.0..1.0f64,
    ) {
        let kin = Kinematics { step_m: v, climb_m: w, turn_rad: 1.0,
            airspace: crate::scenario::Airspace { z_min_m: 0.0, z_max_m: 1000.0 } };
        let a = UavState { position_m: [x, y, z], heading_rad: h };
        let b = kin.step(&a, Control { turn: Choice::Zero, climb }).unwrap();
        let q = [0.0, 0.0, qz];
        let (ba, bb) = (bearing(&a.position_m, &q), bearing(&b.position_m, &q));
        let gain = slot_change(eta, ba, bb);
        let s = v.hypot(w);
        let step: Vec<f64> = (0..3).map(|k| b.position_m[k] - a.position_m[k]).collect();
        let radial = (0..3).map(|k| step[k] * (a.position_m[k] - q[k])).sum::<f64>().abs() / ba.1;
        let r = ba.1.min(bb.1) * shrink;
        let rho = radial + (s - radial).max(0.0) * loosen;
        let (g, hd) = step_bounds(eta, s, r, rho);
        proptest::prop_assert!(gain <= g * (1.0 + 1e-9) + 1e-9, "gain {} > bound {}", gain, g);
        proptest::prop_assert!((bb.1 - ba.1).abs() <= hd * (1.0 + 1e-9) + 1e-9);
        // The generic per-slot bound s + 2η·asin(min(1, s/2r)) (each term at its maximum) is looser.
        let generic = s + 2.0 * eta * (s / (2.0 * r)).min(1.0).asin();
        proptest::prop_assert!(g <= generic * (1.0 + 1e-12) + 1e-12);
    }

    /// Each later slot's own term: the move of slot done + t (t ≥ 2) scores at most what
    /// [`later_step`] allows with the reachable headings and bearing spread.
    #[test]
    fn each_later_slot_stays_within_its_bound(
        x in -600.0..600.0f64, y in -600.0..600.0f64, z in 200.0..600.0f64, h in -PI..PI,
        qx in -300.0..300.0f64, qz in -50.0..450.0f64, v in 1.0..60.0f64, w in 0.5..25.0f64,
        u in 0.02..3.5f64, eta in 0.1..30.0f64,
        seq in proptest::collection::vec((choice(), choice()), 8), straight in proptest::bool::ANY,
    ) {
        let sc = tiny_model(v, w, u, [qx, 0.0, qz], eta);
        let model = Model::new(&sc);
        let kin = model.kinematics[0];
        let q = model.nodes[0];
        let st = UavState { position_m: [x, y, z], heading_rad: h };
        let mut path = vec![st];
        for &(turn, climb) in &seq {
            let turn = if straight { Choice::Zero } else { turn };
            let at = *path.last().unwrap();
            let c = Control { turn, climb };
            let c = if kin.allows(&at, c) { c } else { Control { turn, climb: Choice::Zero } };
            path.push(kin.step(&at, c).unwrap());
        }
        let search = ControlSearch::new(&model, &[0], &[st], &[0.0; 8], Rules::ALL);
        let uc = search.uav[0];
        let centre = [x + uc.v * h.cos(), y + uc.v * h.sin()];
        let rho_c = (centre[0] - q[0]).hypot(centre[1] - q[1]);
        let psi = (centre[1] - q[1]).atan2(centre[0] - q[0]);
        for t in 2..=8usize {
            let best = (-(t as i64 - 1)..t as i64)
                .map(|m| (h + m as f64 * kin.turn_rad - psi).cos().abs())
                .fold(0.0, f64::max);
            let c = reachable_cos(best, (t - 2) as f64 * uc.v, rho_c);
            let (g, hd) = later_step(&uc, &st, rho_c, &q, t, c, eta);
            let (a, b) = (bearing(&path[t - 1].position_m, &q), bearing(&path[t].position_m, &q));
            let gain = slot_change(eta, a, b);
            proptest::prop_assert!(gain <= g * (1.0 + 1e-9) + 1e-9, "t={}: gain {} > bound {}", t, gain, g);
            proptest::prop_assert!((b.1 - a.1).abs() <= hd * (1.0 + 1e-9) + 1e-9, "t={}", t);
        }
    }

    /// A UAV's remaining bound covers every continuation from any state; and when a
    /// continuation meets (12) (or, alone, (10)) exactly at its limit, the bound does not
    /// declare the state hopeless.
    #[test]
    fn remaining_bound_covers_every_continuation(
        x in -600.0..600.0f64, y in -600.0..600.0f64, z in 200.0..600.0f64, h in -PI..PI,
        qx in -300.0..300.0f64, qz in -50.0..450.0f64, v in 1.0..50.0f64, w in 0.5..25.0f64,
        u in 0.05..3.5f64, eta in 0.1..30.0f64, done in 0usize..8,
        seq in proptest::collection::vec((choice(), choice()), 8), straight in proptest::bool::ANY,
    ) {
        let mut sc = tiny_model(v, w, u, [qx, 0.0, qz], eta);
        let model = Model::new(&sc);
        let kin = model.kinematics[0];
        let st = UavState { position_m: [x, y, z], heading_rad: h };
        // A continuation of the remaining 8 − done slots, controls made allowed.
        let mut path = vec![st];
        for &(turn, climb) in &seq[done..] {
            // Straight flights sweep the bearing past the node: the case `spread` covers.
            let turn = if straight { Choice::Zero } else { turn };
            let at = *path.last().unwrap();
            let c = Control { turn, climb };
            let c = if kin.allows(&at, c) { c } else { Control { turn, climb: Choice::Zero } };
            path.push(kin.step(&at, c).unwrap());
        }
        let q = model.nodes[0];
        let raw: f64 = path.windows(2)
            .map(|p| slot_change(eta, bearing(&p[0].position_m, &q), bearing(&p[1].position_m, &q)))
            .sum();
        // Distances so far: pretend the first `done` slots sat 300 m away.
        let so_far = 300.0 * done as f64;
        let total: f64 = so_far + path[1..].iter().map(|p| crate::model::distance(&p.position_m, &q)).sum::<f64>();
        let snr_db = path[1..].iter().map(|p| linear_to_db(model.budget.snr(&p.position_m, &q)))
            .fold(f64::INFINITY, f64::min);
        // D_i at the continuation's own mean, and C at its weakest slot: it is feasible.
        sc.uavs[0].mean_distance_min_m = total / 8.0;
        sc.eavesdropping.threshold_db = snr_db;
        let model = Model::new(&sc);
        let start = [st];
        let th = vec![snr_db; 8];
        let bear = [bearing(&st.position_m, &q)];
        let dsum = [so_far];
        for rules in [Rules::ALL, Rules { eavesdropping: false, safety: false, mean_distance: false, maximise: true }] {
            let search = ControlSearch::new(&model, &[0], &start, &th, rules);
            let mut scratch = search.scratch.clone();
            let b = search.bound_uav(0, &st, &bear, &dsum, done, &mut scratch);
            proptest::prop_assert!(b.is_some(), "a feasible continuation was ruled out ({rules:?})");
            let gain = raw / model.mean_distance_min_m[0]; // (9)
            let b = b.unwrap();
            proptest::prop_assert!(gain <= b * (1.0 + 1e-9) + 1e-12, "gain {} > bound {}", gain, b);
        }
    }
}

/// A harsher random layout: nodes at any height (even inside the band), narrow bands,
/// fast turns, binding thresholds.
fn harsh_layout(seed: u64, uavs: usize, nodes: usize, slots: usize) -> Scenario {
    use rand::{RngExt, SeedableRng};
    let mut s = random_layout(seed, uavs, nodes, slots);
    let mut rng = crate::rng::UmbraRng::seed_from_u64(seed ^ 0x5eed);
    if rng.random_bool(0.3) {
        s.airspace.z_max_m = s.airspace.z_min_m + rng.random_range(1.0..30.0);
    }
    let (lo, hi) = (s.airspace.z_min_m, s.airspace.z_max_m);
    for u in &mut s.uavs {
        u.start.position_m[2] = if rng.random_bool(0.3) { hi } else { rng.random_range(lo..=hi) };
        u.turn_rate_rps = rng.random_range(0.05..4.0);
        u.mean_distance_min_m = rng.random_range(50.0..700.0);
    }
    for q in &mut s.nodes {
        q.position_m[2] = rng.random_range(-50.0..450.0);
        q.position_m[0] = rng.random_range(-400.0..400.0);
    }
    s.eavesdropping.threshold_db = rng.random_range(-5.0..12.0);
    if rng.random_bool(0.5) {
        s.eavesdropping.schedule =
            vec![crate::scenario::ThresholdChange { from_step: 2, threshold_db: rng.random_range(-5.0..12.0) }];
    }
    s.safety.d_safe_m = rng.random_range(0.0..60.0);
    s.planner.search.warm_start = crate::scenario::WarmStart::heuristic_if(rng.random_bool(0.5));
    s
}

/// More brute-force comparisons than the regular tests afford (UMBRA_SWEEP seeds).
#[test]
#[ignore]
fn brute_force_sweep() {
    let count: u64 = std::env::var("UMBRA_SWEEP").ok().and_then(|v| v.parse().ok()).unwrap_or(100);
    let (mut feasible, mut valid) = (0, 0);
    for seed in 0..count {
        let (uavs, slots) = if seed % 2 == 0 { (1, 5) } else { (2, 3) };
        let s = harsh_layout(seed, uavs, 1 + (seed % 3) as usize, slots);
        if s.validate().is_err() {
            continue;
        }
        valid += 1;
        feasible += (agrees(&s, &format!("seed {seed}")).0 > 0) as usize;
    }
    println!("{valid} layouts, {feasible} feasible");
}

/// The measurements of docs/complete.md: `UMBRA_MEASURE=case1:8:10000000,...` lists
/// case:L:budget_nodes; one interval from the start state, default `[planner]` otherwise.
#[test]
#[ignore]
fn measure() {
    let spec = std::env::var("UMBRA_MEASURE").unwrap_or_else(|_| "case1:8:10000000".into());
    for item in spec.split(',') {
        let v: Vec<&str> = item.split(':').collect();
        let (case, slots, budget): (&str, usize, u64) = (v[0], v[1].parse().unwrap(), v[2].parse().unwrap());
        let text = scenarios::PAPER_CASES.iter().find(|c| c.0 == case).unwrap().1;
        let mut s = Scenario::from_toml_str(text).unwrap();
        s.mission.slots = slots;
        s.mission.intervals = 1;
        s.planner.search.budget_nodes = budget;
        let start = s.start_states();
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        let streams = Streams::new(s.mission.seed);
        let t0 = Instant::now();
        let rrt = RrtPaper::new(&s).unwrap().plan(&problem, &streams).unwrap();
        let rrt_s = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let plan = Complete::new(&s).unwrap().plan(&problem, &streams).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        let r = plan.search.unwrap();
        println!(
            "{case} L={slots} budget={budget}: {} objective={:.6} bound={:.6} gap={:.6} nodes={} \
             time={secs:.3}s (rrt-paper: {} {:.6} in {rrt_s:.3}s)",
            plan.status, plan.claim.objective, r.bound, r.gap, r.nodes, rrt.status, rrt.claim.objective,
        );
    }
}

/// `observe`: both complete planners report their expansions against the budget, increasing,
/// every 2^14 of them, and plan exactly what they plan unobserved.
#[test]
fn progress_reports_expansions_against_the_budget_and_changes_nothing() {
    use std::sync::{Arc, Mutex};
    let mut s = Scenario::from_toml_str(scenarios::PAPER_CASES[4].1).unwrap();
    s.mission.intervals = 1;
    s.planner.search.budget_nodes = 100_000;
    let start = s.start_states();
    let problem = IntervalProblem::new(&s, &start, 0).unwrap();
    let streams = Streams::new(s.mission.seed);
    type Build = fn(&Scenario) -> Box<dyn Planner>;
    let planners: [(&str, Build); 2] = [
        ("complete", |s| Box::new(Complete::new(s).unwrap())),
        ("complete-certified", |s| Box::new(CompleteCertified::new(s).unwrap())),
    ];
    for (name, build) in planners {
        let quiet = build(&s).plan(&problem, &streams).unwrap();
        let seen = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&seen);
        let mut observed = build(&s);
        observed.observe(crate::plan::PlanProgress::to(move |done, most| sink.lock().unwrap().push((done, most))));
        assert_eq!(observed.plan(&problem, &streams).unwrap(), quiet, "{name}: observing changed the plan");
        let seen = seen.lock().unwrap();
        // Case 5 is not solved in 10^5 expansions: the relaxations and the search spend the
        // budget, each reporting every 2^14 of its own expansions, counted from the interval's start.
        assert!((3..=6).contains(&seen.len()), "{name}: {seen:?}");
        assert!(seen.iter().all(|&(d, m)| m == 100_000 && d <= m), "{name}: {seen:?}");
        assert!(seen.windows(2).all(|w| w[0].0 < w[1].0), "{name}: {seen:?}");
    }
}
