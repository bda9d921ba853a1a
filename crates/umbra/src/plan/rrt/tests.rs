//! Tests of `rrt`: its promises, its memory and its search.
use super::*;
use crate::evaluate::evaluate;
use crate::mission::fly;
use crate::plan::tree::{Env, Tree, grow_paper};
use sets::grow;

fn case(text: &str) -> Scenario {
    Scenario::from_toml_str(text).unwrap()
}

/// `rrt`'s D over whole missions of `base` at seeds 1 and 2, each with `set` applied; the
/// evaluator, which recomputes (10)–(12) along the flown trajectory, finds no violation.
pub(super) fn mission_d(base: &Scenario, set: impl Fn(&mut Scenario)) -> f64 {
    (1..=2)
        .map(|seed| {
            let mut s = base.clone();
            s.mission.seed = seed;
            set(&mut s);
            let r = fly(&s, &mut Rrt::new(&s).unwrap()).unwrap();
            let e = evaluate(&s, &r.trajectory).unwrap();
            assert_eq!(e.violation_counts.total(), 0, "{} seed {seed}", s.name);
            assert_eq!(e.eavesdropping_ratio, 1.0, "{} seed {seed}", s.name);
            e.mean_disguise
        })
        .sum::<f64>()
        / 2.0
}

#[test]
fn a_one_node_search_budget_still_never_dead_ends() {
    // Case 5 starts certified, so the all-loiter incumbent alone carries every interval.
    let mut s = case(crate::scenarios::CASE5);
    s.mission.intervals = 5;
    s.planner.rrt.search_nodes = 1;
    s.planner.rrt.samples = 300;
    s.mission.seed = 4;
    let r = fly(&s, &mut Rrt::new(&s).unwrap()).unwrap();
    assert!(
        r.intervals.iter().all(|i| i.status == PlanStatus::Feasible),
        "{:?}",
        r.intervals.iter().map(|i| i.status).collect::<Vec<_>>()
    );
    assert_eq!(evaluate(&s, &r.trajectory).unwrap().infeasible_intervals, 0);
}

#[test]
fn planning_margins_show_in_the_flown_margins() {
    let mut s = case(crate::scenarios::CASE5);
    s.mission.intervals = 4;
    s.planner.margin_db = 1.0;
    s.planner.margin_m = 30.0;
    s.mission.seed = 2;
    let r = fly(&s, &mut Rrt::new(&s).unwrap()).unwrap();
    assert!(r.intervals.iter().all(|i| i.status == PlanStatus::Feasible));
    let e = evaluate(&s, &r.trajectory).unwrap();
    assert!(e.min_snr_margin_db >= 1.0 - 1e-9, "{}", e.min_snr_margin_db);
    assert!(e.min_separation_m.unwrap() >= 50.0 - 1e-9);
}

#[test]
fn an_uncertified_start_is_reported_and_then_certified() {
    let s = case(include_str!("../../../../../scenarios/variants/low-ceiling.toml"));
    assert!(crate::analysis::diagnose(&s).start_certified().is_none());
    let r = fly(&s, &mut Rrt::new(&s).unwrap()).unwrap();
    let statuses: Vec<PlanStatus> = r.intervals.iter().map(|i| i.status).collect();
    assert!(!statuses.iter().any(PlanStatus::is_infeasible), "{statuses:?}");
    let first_certified = statuses.iter().position(|s| *s == PlanStatus::Feasible).expect("reaches a certified state");
    assert!(statuses[first_certified..].iter().all(|s| *s == PlanStatus::Feasible));
    assert_eq!(evaluate(&s, &r.trajectory).unwrap().infeasible_intervals, 0);
}

/// The candidate sets of interval 0 of Case 6's layout with `n` UAVs, and its thresholds.
fn large_team(n: usize) -> (Rrt, RrtCandidates, Vec<f64>, f64) {
    let case6 = case(crate::scenarios::CASE6);
    let mut s = crate::experiment::generate::variant(&case6, Some(n), None).unwrap();
    s.planner.rrt.samples = 200;
    let rrt = Rrt::new(&s).unwrap();
    let start = s.start_states();
    let problem = IntervalProblem::new(&s, &start, 0).unwrap();
    let sets = rrt.candidate_sets(&problem, &Streams::new(1)).unwrap();
    (rrt, sets, problem.thresholds_db(), problem.max_future_threshold_db())
}

#[test]
fn the_compatibility_cache_grows_with_the_candidates_tried() {
    let (rrt, sets, thresholds, cert_db) = large_team(200);
    let sizes = sets.sizes();
    // What a cache over every pair holds: Σ_i |cands_i|·Σ_{h<i} |cands_h|.
    let full: usize = (0..sizes.len()).map(|i| sizes[i] * sizes[..i].iter().sum::<usize>()).sum();
    for certify in [true, false] {
        let mut search = CombinationSearch::new(&rrt.model, &sets.sets, &thresholds, cert_db, certify, 20_000);
        search.run();
        let rows: Vec<usize> = (0..search.compat.len()).filter(|&r| !search.compat[r].is_empty()).collect();
        let cells: usize = rows.iter().map(|&r| search.compat[r].len()).sum();
        // One row per candidate the search tried, at most one per node.
        assert!(!rows.is_empty() && rows.len() as u64 <= search.nodes_used, "{} rows", rows.len());
        assert!(cells * 10 < full, "certify={certify}: {cells} of {full} cells allocated");
    }
}

#[test]
fn the_lazy_compatibility_cache_leaves_the_search_unchanged() {
    // Against a cache filled for every pair before the search starts.
    let (rrt, sets, thresholds, cert_db) = large_team(40);
    for certify in [true, false] {
        for budget in [300, 20_000] {
            let run = |prefill: bool| {
                let mut search = CombinationSearch::new(&rrt.model, &sets.sets, &thresholds, cert_db, certify, budget);
                if prefill {
                    for i in 0..sets.sets.len() {
                        for a in 0..sets.sets[i].len() {
                            let row: Vec<u8> = (0..i)
                                .flat_map(|h| (0..sets.sets[h].len()).map(move |b| (h, b)))
                                .map(|(h, b)| if search.pair_ok(i, a, h, b) { 1 } else { 2 })
                                .collect();
                            search.compat[search.offsets[i] + a] = row;
                        }
                    }
                }
                search.run();
                (search.best, search.nodes_used)
            };
            let (lazy, eager) = (run(false), run(true));
            assert!(lazy.0.is_some(), "certify={certify} budget={budget}: the search finds a combination");
            assert_eq!(lazy, eager, "certify={certify} budget={budget}");
        }
    }
}

#[test]
fn small_trees_grow_on_to_planner_samples_when_they_hold_no_certified_plan() {
    // Case 5 with uav1 starting 320 m from node1, under its D of 400 m: no loiter circle from
    // the start is certified, and 20 samples per tree hold no certified path; the trees
    // grown on to 5000 samples do. Without the family of fixed paths, which holds one.
    let mut s = case(crate::scenarios::CASE5);
    s.uavs[0].start.position_m = [-500.0, -150.0, 250.0];
    s.planner.rrt.samples = 20;
    s.planner.rrt.primitives = 0;
    let start = s.start_states();
    let status = |samples: usize| {
        let mut s = s.clone();
        s.planner.tree.samples = samples;
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        Rrt::new(&s).unwrap().plan(&problem, &Streams::new(1)).unwrap().status
    };
    assert!(matches!(status(5), PlanStatus::Ingress { .. }), "{:?}", status(5));
    assert_eq!(status(5000), PlanStatus::Feasible);
}

#[test]
fn rrt_reset_forgets_the_last_missions_certified_turns() {
    // Case 2 with a one-candidate search budget and no local improvement: every plan is the
    // all-loiter incumbent.
    let mut b = case(crate::scenarios::CASE2);
    b.planner.rrt.search_nodes = 1;
    b.planner.rrt.polish = 0;
    b.planner.rrt.samples = 300;
    // Another mission of the same team: uav2 80 m to uav1's right on the same heading. Both
    // turning clockwise (circles of radius 31.3 and 26.1 m), the circles come within
    // 80 − 2·31.3 = 17.4 m, below d_safe = 20 m; anticlockwise they keep 80 − 2·26.1 = 27.9 m.
    let mut a = b.clone();
    a.uavs[1].start.position_m = [0.0, -380.0, 400.0];
    a.uavs[1].start.heading_rad = 0.0;
    a.mission.intervals = 2;
    a.validate().unwrap();
    let mut planner = Rrt::new(&a).unwrap();
    a.mission.seed = 1;
    let flown = fly(&a, &mut planner).unwrap();
    assert!(flown.intervals.iter().all(|i| i.status == PlanStatus::Feasible));
    assert_eq!(planner.certified_turns, Some(vec![Choice::Plus; 2]));

    // Mission `a` again, from Case 2's start (a planner refuses problems of other scenarios).
    let start = b.start_states();
    let problem = IntervalProblem::new(&a, &start, 0).unwrap();
    let streams = Streams::new(b.mission.seed);
    let fresh = Rrt::new(&a).unwrap().plan(&problem, &streams).unwrap();
    // Both ways are certified at Case 2's start: a fresh planner tries clockwise first, a
    // used one the turns it certified last.
    let turns = |p: &IntervalPlan| p.controls.iter().flatten().map(|c| (c.turn, c.climb)).collect::<Vec<_>>();
    assert_eq!(fresh.status, PlanStatus::Feasible);
    assert_eq!(turns(&fresh), vec![(Choice::Minus, Choice::Zero); 30]);
    let stale = planner.clone().plan(&problem, &streams).unwrap();
    assert_eq!(turns(&stale), vec![(Choice::Plus, Choice::Zero); 30]);
    planner.reset();
    assert_eq!(planner.plan(&problem, &streams).unwrap(), fresh);
}

#[test]
fn every_planner_after_reset_plans_as_a_fresh_one() {
    use crate::scenario::PlannerKind;
    let mut b = case(crate::scenarios::CASE2);
    b.planner.rrt.samples = 300;
    b.planner.rrt.search_nodes = 1; // rrt: the incumbent is the plan, as above
    b.planner.search.budget_nodes = 2000;
    let mut a = b.clone();
    a.uavs[1].start.position_m = [0.0, -380.0, 400.0];
    a.uavs[1].start.heading_rad = 0.0;
    a.mission.intervals = 2;
    // Mission `a` again, from Case 2's start (a planner refuses problems of other scenarios).
    a.mission.seed = 1;
    let start = b.start_states();
    let problem = IntervalProblem::new(&a, &start, 0).unwrap();
    let streams = Streams::new(b.mission.seed);
    for &kind in PlannerKind::ALL {
        let mut planner = crate::plan::build_as(kind, &a).unwrap();
        fly(&a, planner.as_mut()).unwrap();
        planner.reset();
        let fresh = crate::plan::build_as(kind, &a).unwrap().plan(&problem, &streams).unwrap();
        assert_eq!(planner.plan(&problem, &streams).unwrap(), fresh, "{kind:?}");
    }
}

#[test]
fn heading_keyed_trees_keep_more_distinct_paths_than_algorithm_1() {
    let s = case(crate::scenarios::CASE1);
    let m = Model::new(&s);
    let distinct = |t: &Tree| {
        let mut ends: Vec<[u64; 3]> = t.at_depth(15).map(|v| t.state(v).position_m.map(f64::to_bits)).collect();
        ends.sort_unstable();
        ends.dedup();
        ends.len()
    };
    let streams = Streams::new(1);
    let paper =
        grow_paper(&m.kinematics[0], s.uavs[0].start, &m.nodes, 5000, 15, &mut streams.rng(Purpose::Tree, 0, 0));
    let ours = grow(
        &m.kinematics[0],
        s.uavs[0].start,
        Env::of(&m),
        m.eta,
        5000,
        15,
        &mut streams.rng(Purpose::Tree, 0, 0),
        0.0,
        None,
    );
    let (p, o) = (distinct(&paper), distinct(&ours));
    assert!(o > 2 * p, "distinct leaf positions: Algorithm 1 {p}, rrt {o}");
    // The tracked (9) sums equal the candidates' own, on every leaf, with many nodes too.
    let big = crate::experiment::generate::variant(&s, None, Some(20)).unwrap();
    for sc in [&s, &big] {
        let m = Model::new(sc);
        let t = grow(
            &m.kinematics[0],
            sc.uavs[0].start,
            Env::of(&m),
            m.eta,
            2000,
            15,
            &mut streams.rng(Purpose::Tree, 0, 0),
            0.0,
            None,
        );
        for v in t.at_depth(15) {
            let (states, controls) = t.path(v);
            let c = Candidate::new(&m, 0, &sc.uavs[0].start, states, controls);
            let tracked = t.disguise_sum(v).unwrap() / m.mean_distance_min_m[0];
            assert!((tracked - c.objective).abs() < 1e-9 * (1.0 + c.objective), "{tracked} vs {}", c.objective);
            assert!((t.mean_distance_margin_m(v, m.mean_distance_min_m[0]) - c.mean_distance_margin_m).abs() < 1e-9);
        }
    }
}
