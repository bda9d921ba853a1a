//! Every planner on one shared fixture of scenarios, each with a minimum success rate, in
//! the manner of OMPL's planner tests. A run succeeds when the evaluator finds no
//! infeasible interval. Adding a planner costs one line in `EXPECTATIONS`.

use crate::fixtures::case;
use umbra::Scenario;
use umbra::experiment::fly_one;
use umbra::scenario::PlannerKind;

/// (planner, minimum share of successful runs, runs per scenario). Seeds are fixed, so the
/// shares are exact; measured: rrt 52/52, rrt-paper 48/52, random 39/52, complete 8/10.
const EXPECTATIONS: [(PlannerKind, f64, usize); 4] = [
    (PlannerKind::Rrt, 1.0, 4),
    // Algorithm 1 as published dead-ends, more often over longer missions (docs/planners.md).
    (PlannerKind::RrtPaper, 0.85, 4),
    // Random flight enforces nothing.
    (PlannerKind::Random, 0.6, 4),
    // Exact search within a small budget (20 000 nodes), warm-started from rrt-paper.
    (PlannerKind::Complete, 0.7, 1),
];

const VARIANTS: [(&str, &str); 7] = [
    ("n4-m4", include_str!("../../../../scenarios/variants/n4-m4.toml")),
    ("n6-m6", include_str!("../../../../scenarios/variants/n6-m6.toml")),
    ("case5-tau0.5", include_str!("../../../../scenarios/variants/case5-tau0.5.toml")),
    ("case5-l8", include_str!("../../../../scenarios/variants/case5-l8.toml")),
    ("wide-pair", include_str!("../../../../scenarios/variants/wide-pair.toml")),
    ("low-ceiling", include_str!("../../../../scenarios/variants/low-ceiling.toml")),
    ("fast-team", include_str!("../../../../scenarios/variants/fast-team.toml")),
];

/// The paper's six cases and Umbra's variants, shortened to 4 intervals.
fn fixture() -> Vec<(&'static str, Scenario)> {
    let mut out: Vec<(&str, Scenario)> =
        umbra::scenarios::PAPER_CASES.iter().map(|(n, t)| (*n, case(t, 4, 5000))).collect();
    out.extend(VARIANTS.iter().map(|(n, t)| (*n, case(t, 4, 5000))));
    for (_, s) in &mut out {
        s.planner.search.budget_nodes = 20_000;
    }
    out
}

#[test]
fn every_planner_meets_its_success_rate_on_the_shared_fixture() {
    let fixture = fixture();
    let mut report = String::new();
    for (kind, min_rate, runs) in EXPECTATIONS {
        let mut ok = 0;
        let mut total = 0;
        for (name, s) in &fixture {
            if kind == PlannerKind::Complete && s.uavs.len() > 3 {
                continue; // 9^N children per slot: the budget would only ever return the warm start
            }
            for run in 0..runs {
                let r = fly_one(s, &kind.into(), run).expect("the run flies");
                assert_eq!(r.evaluation.dynamics.violations, 0, "{kind} on {name}: not a move of (13)");
                total += 1;
                if r.evaluation.infeasible_intervals == 0 {
                    ok += 1;
                } else if min_rate == 1.0 {
                    panic!("{kind} on {name}, run {run}: {} infeasible intervals", r.evaluation.infeasible_intervals);
                }
            }
        }
        let rate = ok as f64 / total as f64;
        report += &format!("{kind}: {ok}/{total} runs without an infeasible interval\n");
        assert!(rate >= min_rate, "{kind}: success {rate:.2} < {min_rate}\n{report}");
    }
    eprintln!("{report}");
}
