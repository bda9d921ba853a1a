//! The relaxations against brute force: their shares of (10) cover every path, each UAV's bound
//! covers every plan the team can fly and equals the relaxed optimum, and the priced dual stays
//! above the team's optimum while it lowers the bound.

use super::super::tests::{all_paths, random_layout, shortened};
use super::*;
use crate::model::channel::linear_to_db;
use crate::plan::candidates::score_checked;
use crate::plan::complete::{CHECKS, CompleteCertified, build};
use crate::plan::{IntervalProblem, PlanStatus, Planner};
use crate::rng::Streams;
use crate::scenario::Scenario;
use crate::scenarios;

/// The model, start and thresholds `complete` plans the first interval of `s` with.
fn problem(s: &Scenario) -> (Model, Vec<UavState>, Vec<f64>) {
    let mut model = Model::planning(s);
    model.check_obstacles = true;
    let start = s.start_states();
    let thresholds = IntervalProblem::new(s, &start, 0).unwrap().thresholds_db();
    (model, start, thresholds)
}

#[test]
fn reachable_snr_covers_every_path_and_is_reached_flying_at_the_node() {
    for (label, text) in [("case3", scenarios::CASE3), ("case5", scenarios::CASE5)] {
        let s = shortened(text, 4, 3);
        let (model, start, _) = problem(&s);
        for (h, st) in start.iter().enumerate() {
            let paths = all_paths(&model, h, st);
            for l in 0..4 {
                for (j, q) in model.nodes.iter().enumerate() {
                    let most = paths.iter().map(|p| model.budget.snr(&p.states[l].position_m, q)).fold(0.0, f64::max);
                    let bound = reachable_snr(&model, h, st, q, l + 1);
                    assert!(bound >= most, "{label}: uav {h} node {j} slot {l}: {bound} < {most}");
                }
            }
        }
    }
    // Heading straight at the node and descending: one move ends exactly at the bound's distance.
    let mut s = shortened(scenarios::CASE1, 1, 1);
    s.uavs[0].start.position_m = [0.0, -600.0, 400.0];
    s.uavs[0].start.heading_rad = std::f64::consts::FRAC_PI_2;
    let (model, start, _) = problem(&s);
    let q = model.nodes[0];
    // 30 m closer horizontally, 10 m lower: √(570² + 390²).
    let want = model.budget.snr_at_sq(570.0 * 570.0 + 390.0 * 390.0);
    let got = reachable_snr(&model, 0, &start[0], &q, 1);
    assert!(got >= want && got <= want * (1.0 + 1e-8), "{got} vs {want}");
}

/// Brute force over every joint plan of `s` (two UAVs): the largest own (9) of each UAV and the
/// largest team (9) among the plans that meet (10)–(12), and a plan that has the latter.
fn team_brute_force(s: &Scenario) -> (Vec<f64>, f64, Option<Vec<Candidate>>) {
    let (model, start, thresholds) = problem(s);
    let sets: Vec<Vec<Candidate>> = (0..2).map(|i| all_paths(&model, i, &start[i])).collect();
    let mut own = vec![f64::NEG_INFINITY; 2];
    let (mut team, mut best) = (f64::NEG_INFINITY, None);
    for a in &sets[0] {
        for b in &sets[1] {
            let sc = score_checked(&model, &thresholds, &[a, b], CHECKS);
            if !sc.is_feasible() {
                continue;
            }
            own[0] = own[0].max(a.objective);
            own[1] = own[1].max(b.objective);
            if sc.objective > team {
                team = sc.objective;
                best = Some(vec![a.clone(), b.clone()]);
            }
        }
    }
    (own, team, best)
}

/// UAV i's relaxed optimum by enumeration: the largest own (9) of a path that keeps (12) and,
/// at every slot and node, the share of (10) that the others' reachable SNR leaves to it.
fn relaxed_brute_force(s: &Scenario, i: usize) -> f64 {
    let (model, start, thresholds) = problem(s);
    let n = start.len();
    let mut best = f64::NEG_INFINITY;
    for p in all_paths(&model, i, &start[i]) {
        if p.mean_distance_margin_m < 0.0 {
            continue;
        }
        let ok = p.states.iter().enumerate().all(|(l, st)| {
            model.nodes.iter().all(|q| {
                let others: f64 =
                    (0..n).filter(|&h| h != i).map(|h| reachable_snr(&model, h, &start[h], q, l + 1)).sum();
                let share = own_share_db(db_to_linear(thresholds[l]), others);
                linear_to_db(model.budget.snr(&st.position_m, q)) >= share
            })
        });
        if ok {
            best = best.max(p.objective);
        }
    }
    best
}

/// Two-UAV problems, three slots: Case 2 and Case 3 with thresholds up to where (10) couples the
/// UAVs (Case 2 from C = 8.5 dB: the team's optimum is then below the relaxations' sum), with
/// and without a raised D_2, and random layouts of two slots.
fn coupled_problems() -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    for (name, text, thresholds) in
        [("case2", scenarios::CASE2, &[3.0, 8.0, 8.5, 9.0][..]), ("case3", scenarios::CASE3, &[3.0, 6.7][..])]
    {
        for &c in thresholds {
            for d in [None, Some(480.0)] {
                let mut s = shortened(text, 3, 2);
                s.eavesdropping.threshold_db = c;
                if let Some(d) = d {
                    s.uavs[1].mean_distance_min_m = d;
                }
                out.push((format!("{name} C = {c} D_2 = {d:?}"), s));
            }
        }
    }
    for seed in 0..4 {
        let mut s = random_layout(seed, 2, 1 + (seed as usize % 2), 2);
        s.eavesdropping.threshold_db = 1.0;
        out.push((format!("random {seed}"), s));
    }
    out
}

#[test]
fn each_uav_bound_covers_every_team_plan_and_equals_its_relaxed_optimum() {
    let mut checked = 0;
    for (label, s) in coupled_problems() {
        let (own, team, _) = team_brute_force(&s);
        if !team.is_finite() {
            continue;
        }
        checked += 1;
        let (model, start, thresholds) = problem(&s);
        let mut none = |_: &[Control], _: &[Choice]| None;
        let r = Relaxation::new(&model, &start, &thresholds, None, None).bounds(None, 1 << 40, &mut none);
        for (i, &own) in own.iter().enumerate() {
            assert!(r.bounds[i] >= own, "{label}: uav {i} bound {} below a team plan's {own}", r.bounds[i]);
            let relaxed = relaxed_brute_force(&s, i);
            assert!(
                (r.bounds[i] - relaxed).abs() <= 1e-9 * (1.0 + relaxed.abs()),
                "{label}: uav {i} {} vs {relaxed}",
                r.bounds[i]
            );
        }
        assert!(r.team_bound >= team, "{label}: team bound {} below the optimum {team}", r.team_bound);
    }
    assert!(checked >= 12, "only {checked} problems were feasible");
}

#[test]
fn pricing_keeps_the_bound_above_the_optimum_and_lowers_it() {
    let (mut checked, mut lowered) = (0, 0);
    for (label, s) in coupled_problems() {
        let (_, team, Some(best)) = team_brute_force(&s) else { continue };
        let (model, start, thresholds) = problem(&s);
        let mut none = |_: &[Control], _: &[Choice]| None;
        let unpriced = Relaxation::new(&model, &start, &thresholds, None, None).bounds(None, 1 << 40, &mut none);
        // From the team's optimum, with every offered plan judged by the team's own checks.
        let controls: Vec<Vec<Control>> = best.iter().map(|c| c.controls.clone()).collect();
        let own: Vec<f64> = best.iter().map(|c| c.objective).collect();
        let inc = Incumbent { controls: &controls, own: &own, turns: None };
        let mut offer = |c: &[Control], _: &[Choice]| {
            let (_, sc) = build(&model, &start, &thresholds, c);
            sc.is_feasible().then_some(sc.objective)
        };
        let priced = Relaxation::new(&model, &start, &thresholds, None, None).bounds(Some(inc), 1 << 40, &mut offer);
        checked += 1;
        assert!(priced.team_bound >= team, "{label}: priced bound {} below the optimum {team}", priced.team_bound);
        assert!(priced.team_bound <= unpriced.team_bound + 1e-12, "{label}: pricing raised the bound");
        if priced.team_bound < unpriced.team_bound - 1e-6 {
            lowered += 1;
        }
    }
    assert!(checked >= 12, "only {checked} problems were feasible");
    // Case 2 at C = 8.5 and 9 dB, both D_2: measured 0.29947 → 0.29676 (team 0.29352) at 8.5 dB.
    assert!(lowered >= 4, "pricing lowered the bound on {lowered} of {checked} problems");
}

#[test]
fn case2_first_interval_is_proven_optimal_as_the_sum_of_lone_optima() {
    // Each UAV of Case 2 alone, with (10) dropped: its certified optimum bounds its share of any
    // team plan, so a team plan worth their sum is optimal.
    let s = Scenario::from_toml_str(scenarios::CASE2).unwrap();
    let mut lone_sum = 0.0;
    for i in 0..2 {
        let mut alone = s.clone();
        alone.uavs = vec![s.uavs[i].clone()];
        alone.eavesdropping.threshold_db = -200.0;
        alone.planner.search.budget_nodes = 1 << 30;
        let start = alone.start_states();
        let plan = CompleteCertified::new(&alone)
            .unwrap()
            .plan(&IntervalProblem::new(&alone, &start, 0).unwrap(), &Streams::new(1))
            .unwrap();
        assert_eq!(plan.status, PlanStatus::Optimal, "uav {i} alone");
        lone_sum += plan.claim.objective;
    }
    let mut team = s.clone();
    team.planner.search.budget_nodes = 200_000;
    let start = team.start_states();
    let plan = CompleteCertified::new(&team)
        .unwrap()
        .plan(&IntervalProblem::new(&team, &start, 0).unwrap(), &Streams::new(1))
        .unwrap();
    let report = plan.search.unwrap();
    assert_eq!(plan.status, PlanStatus::Optimal, "gap {}", report.gap);
    assert!((plan.claim.objective - lone_sum).abs() < 1e-6, "{} vs {lone_sum}", plan.claim.objective);
    assert!(report.nodes < 20_000, "{} nodes", report.nodes);
    // Without the relaxations (`relaxation_share = 0`) the same budget proves nothing, and
    // with the unpriced bound alone (`dual_rounds = 0`) the proof still holds: the lone optima
    // flown together are offered by the unpriced round.
    let plan_with = |set: &dyn Fn(&mut Scenario)| {
        let mut t = team.clone();
        set(&mut t);
        CompleteCertified::new(&t)
            .unwrap()
            .plan(&IntervalProblem::new(&t, &start, 0).unwrap(), &Streams::new(1))
            .unwrap()
    };
    let bare = plan_with(&|t| t.planner.search.relaxation_share = 0.0);
    assert_eq!(bare.status, PlanStatus::BestFound);
    assert!(bare.claim.objective <= lone_sum + 1e-9);
    assert!(bare.search.unwrap().gap > 0.01 * lone_sum, "the team search alone leaves a gap");
    let unpriced = plan_with(&|t| t.planner.search.dual_rounds = 0);
    assert_eq!(unpriced.status, PlanStatus::Optimal);
    assert!((unpriced.claim.objective - lone_sum).abs() < 1e-6);
}
