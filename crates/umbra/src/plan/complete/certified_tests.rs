//! `complete-certified`: its plans end certified (checked by flying the loiter continuation),
//! it never dead-ends where `complete` does, and it equals a brute-force maximum over every
//! control sequence that the certificate admits.

use super::*;
use crate::evaluate::evaluate;
use crate::mission::{Trajectory, fly};
use crate::model::dynamics::Control;
use crate::plan::candidates::score_checked;
use crate::scenario::PlannerKind;

fn scenario(text: &str, slots: usize, uavs: usize, intervals: usize) -> Scenario {
    let mut s = Scenario::from_toml_str(text).unwrap();
    s.mission.slots = slots;
    s.mission.intervals = intervals;
    s.uavs.truncate(uavs);
    s.planner.tree.samples = 300;
    s
}

fn first_plan(s: &Scenario) -> IntervalPlan {
    let start = s.start_states();
    CompleteCertified::new(s)
        .unwrap()
        .plan(&IntervalProblem::new(s, &start, 0).unwrap(), &Streams::new(s.mission.seed))
        .unwrap()
}

/// The plan's end states, loitered for `more` intervals with `turns`, judged by the evaluator.
fn loiter_on(s: &Scenario, plan: &IntervalPlan, turns: &[Choice], more: usize) -> crate::evaluate::Evaluation {
    let model = Model::new(s);
    let mut t = Trajectory::starting_at(&s.start_states());
    for (i, (row, turn)) in plan.states.iter().zip(turns).enumerate() {
        let end = *row.last().unwrap();
        let kin = &model.kinematics[i];
        let (tail, _) = Loiter::from_state(kin, &end, *turn).unwrap().fly(kin, &end, more * s.mission.slots);
        t.states[i].extend(row.iter().copied().chain(tail));
    }
    let mut judged = s.clone();
    judged.mission.intervals = 1 + more;
    evaluate(&judged, &t).unwrap()
}

#[test]
fn its_plan_ends_on_circles_the_team_can_loiter_without_a_violation() {
    // Two small intervals where `complete`'s optimum ends uncertified (D_i and C raised so that
    // the certificate binds): `complete-certified`'s plan ends where the team can loiter for
    // three more intervals with no violation at all.
    let cases = [(crate::scenarios::CASE5, 2, 2, 80.0, 0.0), (crate::scenarios::CASE1, 3, 1, 60.0, 3.0)];
    for (text, slots, uavs, d_extra, thr) in cases {
        let mut s = scenario(text, slots, uavs, 1);
        for u in &mut s.uavs {
            u.mean_distance_min_m += d_extra;
        }
        s.eavesdropping.threshold_db += thr;
        s.planner.search.budget_nodes = 200_000;
        let plan = first_plan(&s);
        assert_eq!(plan.status, PlanStatus::Optimal, "{}", s.name);
        let model = Model::planning(&s);
        let ends: Vec<UavState> = plan.states.iter().map(|r| *r.last().unwrap()).collect();
        let cert_db = s.eavesdropping.max_threshold_db_from(s.mission.slots + 1);
        let turns = certificate::certifying_turns(&model, &ends, None, cert_db, 0.0).expect("certified ends");
        let e = loiter_on(&s, &plan, &turns, 3);
        assert_eq!(e.violations.len(), 0, "{}: {:?}", s.name, e.violations);
        assert!(e.min_snr_margin_db >= 0.0 && e.infeasible_intervals == 0);

        let start = s.start_states();
        let plain =
            Complete::new(&s).unwrap().plan(&IntervalProblem::new(&s, &start, 0).unwrap(), &Streams::new(1)).unwrap();
        assert_eq!(plain.status, PlanStatus::Optimal);
        let plain_ends: Vec<UavState> = plain.states.iter().map(|r| *r.last().unwrap()).collect();
        assert!(certificate::certifying_turns(&model, &plain_ends, None, cert_db, 0.0).is_none(), "{}", s.name);
        assert!(plain.claim.objective > plan.claim.objective + 1e-6);
    }
}

#[test]
fn never_dead_ends_where_complete_does() {
    // Case 1, 6 intervals, 20 000 nodes; Case 4, 8 intervals, 5 000 nodes.
    for (text, intervals, budget) in [(crate::scenarios::CASE1, 6, 20_000), (crate::scenarios::CASE4, 8, 5_000)] {
        let mut s = Scenario::from_toml_str(text).unwrap();
        s.mission.intervals = intervals;
        s.planner.search.budget_nodes = budget;
        let run = |kind: PlannerKind| {
            let r = fly(&s, crate::plan::build_as(kind, &s).unwrap().as_mut()).unwrap();
            (evaluate(&s, &r.trajectory).unwrap(), r)
        };
        let (plain, _) = run(PlannerKind::Complete);
        assert!(plain.infeasible_intervals > 0 && plain.eavesdropping_ratio < 1.0, "{}: complete", s.name);
        let (certified, r) = run(PlannerKind::CompleteCertified);
        assert_eq!(certified.eavesdropping_ratio, 1.0, "{}", s.name);
        assert_eq!(certified.infeasible_intervals, 0, "{}", s.name);
        assert!(r.intervals.iter().all(|i| matches!(i.status, PlanStatus::Optimal | PlanStatus::BestFound)));
    }
}

#[test]
fn the_loiter_incumbent_carries_a_one_node_budget() {
    let mut s = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
    s.mission.intervals = 4;
    s.planner.search.budget_nodes = 1;
    s.planner.search.warm_start = crate::scenario::WarmStart::Cold;
    let r = fly(&s, &mut CompleteCertified::new(&s).unwrap()).unwrap();
    let e = evaluate(&s, &r.trajectory).unwrap();
    assert_eq!((e.eavesdropping_ratio, e.infeasible_intervals), (1.0, 0));
    // Nothing but loitering: each UAV turns the same way by U·τ every step, level.
    for (uav, states) in r.trajectory.states.iter().enumerate() {
        let u = s.uavs[uav].turn_rate_rps * s.mission.slot_s;
        let turns: Vec<f64> = states
            .windows(2)
            .map(|w| crate::model::dynamics::wrap_angle(w[1].heading_rad - w[0].heading_rad))
            .collect();
        assert!(turns.iter().all(|t| (t.abs() - u).abs() < 1e-9 && t.signum() == turns[0].signum()), "uav {uav}");
        assert!(states.iter().all(|st| st.position_m[2] == states[0].position_m[2]));
    }
    assert!(r.intervals.iter().all(|i| i.status == PlanStatus::BestFound));
}

/// Every control sequence of UAV i from `start` over the model's slots (9^L, fewer at the band's edges).
fn sequences(model: &Model, i: usize, start: &UavState) -> Vec<Candidate> {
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

/// Brute force over every joint sequence: the largest (9) among those meeting (10)–(12), and
/// among those that also end certified (some turn per UAV), and how many are certified.
fn brute_force(s: &Scenario) -> (Option<f64>, Option<f64>, usize) {
    let model = Model::planning(s);
    let start = s.start_states();
    let problem = IntervalProblem::new(s, &start, 0).unwrap();
    let (thresholds, cert_db) = (problem.thresholds_db(), problem.max_future_threshold_db());
    let sets: Vec<Vec<Candidate>> = (0..start.len()).map(|i| sequences(&model, i, &start[i])).collect();
    let (mut feasible, mut certified, mut count) = (None::<f64>, None::<f64>, 0);
    let mut pick = vec![0usize; sets.len()];
    'all: loop {
        let picks: Vec<&Candidate> = pick.iter().zip(&sets).map(|(&p, set)| &set[p]).collect();
        let sc = score_checked(&model, &thresholds, &picks, CHECKS);
        if sc.is_feasible() {
            feasible = Some(feasible.map_or(sc.objective, |b| b.max(sc.objective)));
            let ends: Vec<UavState> = picks.iter().map(|c| *c.states.last().unwrap()).collect();
            if certificate::certifying_turns(&model, &ends, None, cert_db, 0.0).is_some() {
                count += 1;
                certified = Some(certified.map_or(sc.objective, |b| b.max(sc.objective)));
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
    (feasible, certified, count)
}

#[test]
fn with_no_budget_limit_it_equals_brute_force_over_certified_sequences() {
    let mut binding = 0;
    // (case, L, N, D_i raised by, C raised by): the last four make the certificate bind.
    let cases = [
        (crate::scenarios::CASE1, 3, 1, 0.0, 0.0),
        (crate::scenarios::CASE6, 3, 1, 0.0, 0.0),
        (crate::scenarios::CASE2, 2, 2, 0.0, 0.0),
        (crate::scenarios::CASE1, 3, 1, 0.0, 2.0),
        (crate::scenarios::CASE1, 3, 1, 60.0, 3.0),
        (crate::scenarios::CASE1, 3, 1, 80.0, 3.0),
        (crate::scenarios::CASE5, 2, 2, 80.0, 0.0),
    ];
    for (text, slots, uavs, d_extra, thr) in cases {
        {
            let mut s = scenario(text, slots, uavs, 1);
            s.planner.search.budget_nodes = u64::MAX;
            s.planner.search.warm_start = crate::scenario::WarmStart::Cold;
            for u in &mut s.uavs {
                u.mean_distance_min_m += d_extra;
            }
            s.eavesdropping.threshold_db += thr;
            let (feasible, certified, count) = brute_force(&s);
            let plan = first_plan(&s);
            let label = format!("{} L={slots} N={uavs} D+{d_extra} C+{thr}: {count} certified", s.name);
            match certified {
                Some(best) => {
                    assert_eq!(plan.status, PlanStatus::Optimal, "{label}");
                    assert!(
                        (plan.claim.objective - best).abs() <= 1e-9 * (1.0 + best),
                        "{label}: {} vs {best}",
                        plan.claim.objective
                    );
                }
                None => assert!(!matches!(plan.status, PlanStatus::Optimal | PlanStatus::BestFound), "{label}"),
            }
            if feasible.zip(certified).is_some_and(|(f, c)| f > c + 1e-9) {
                binding += 1;
            }
        }
    }
    // The certificate changes the answer somewhere, so the comparison tests it.
    assert!(binding > 0);
}
