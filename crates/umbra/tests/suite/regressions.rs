//! Regression tests of the library's conventions, each named after what it guards.

use crate::fixtures::case;
use umbra::experiment::{self, PlannerFactory, PlannerSummary};
use umbra::mission::{self, MissionError, MissionObserver, Progress};
use umbra::model::Model;
use umbra::model::dynamics::{Control, UavState};
use umbra::plan::{self, IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner};
use umbra::rng::Streams;
use umbra::scenario::{ExecutionKind, PlannerKind};
use umbra::{Scenario, ScenarioError, evaluate};

/// `plan::build` validates, as OMPL's `Planner::setup` does: an invalid scenario is an error,
/// never a panic inside a planner (β = 0 used to panic in rrt-paper's selection).
#[test]
fn build_refuses_an_invalid_scenario_instead_of_panicking() {
    let mut s = case(umbra::scenarios::CASE5, 2, 200);
    s.planner.tree.paths = 0;
    for &kind in PlannerKind::ALL {
        let e = plan::build_as(kind, &s).err().expect("refused");
        assert_eq!(e.key, "planner.paths", "{kind}: {e}");
    }
    s.planner.tree.paths = 20;
    s.planner.kind = PlannerKind::Random;
    assert_eq!(plan::build(&s).unwrap().name(), "random", "build uses the scenario's own kind");
    for &kind in PlannerKind::ALL {
        assert_eq!(plan::build_as(kind, &s).unwrap().name(), kind.name());
    }
}

/// A planner built for Case 1 (one UAV) flown on Case 5 (three) used to be silently truncated
/// to one UAV; built-in planners now refuse a problem of another scenario, and a plan of the
/// wrong shape from any planner is a mission error.
#[test]
fn a_plan_of_the_wrong_shape_is_a_mission_error() {
    let c1 = case(umbra::scenarios::CASE1, 2, 200);
    let c5 = case(umbra::scenarios::CASE5, 2, 200);
    let mut p = plan::build(&c1).unwrap();
    match mission::fly(&c5, p.as_mut()) {
        Err(MissionError::Plan { interval: 0, error: PlanError::ScenarioMismatch { expected, found, .. }, .. }) => {
            assert_eq!((expected, found), (c1.fingerprint(), c5.fingerprint()));
        }
        other => panic!("{other:?}"),
    }
    // A planner that checks nothing, built for Case 1, plans one UAV: the mission refuses the
    // plan's shape.
    let mut careless = StraightAndLevel { model: Model::new(&c1), check: false };
    match mission::fly(&c5, &mut careless) {
        Err(MissionError::PlanShape { interval: 0, detail, .. }) => {
            assert!(detail.contains("1 UAVs, the scenario has 3"), "{detail}")
        }
        other => panic!("{other:?}"),
    }
    // L differs: Case 5 with L = 8 against planners for L = 15.
    let mut short = c5.clone();
    short.mission.slots = 8;
    let mut careless = StraightAndLevel { model: Model::new(&c5), check: false };
    assert!(matches!(mission::fly(&short, &mut careless), Err(MissionError::PlanShape { .. })));
    let mut p = plan::build(&c5).unwrap();
    assert!(matches!(mission::fly(&short, p.as_mut()), Err(MissionError::Plan { .. })));
    // An invalid scenario is refused before anything flies.
    let mut bad = c5.clone();
    bad.mission.slot_s = -1.0;
    assert!(matches!(mission::fly(&bad, p.as_mut()), Err(MissionError::Scenario(_))));
}

/// `mission::fly`, the README's entry point, flies the scenario's `[execution]` (it used to
/// fly ideal whatever the scenario said) and its own seed.
#[test]
fn fly_honours_the_scenarios_execution_and_seed() {
    let mut s = case(umbra::scenarios::CASE5, 2, 500);
    s.execution.kind = ExecutionKind::Flight;
    s.execution.wind_mps = 5.0;
    // Tree paths only: on Case 5 the fixed paths (`planner.primitives`) win every interval,
    // whatever the seed.
    s.planner.rrt.primitives = 0;
    let mut p = plan::build(&s).unwrap();
    let r = mission::fly(&s, p.as_mut()).unwrap();
    assert_eq!(r.execution, ExecutionKind::Flight);
    assert!(r.track.is_some());
    assert!(evaluate(&s, &r.trajectory).unwrap().dynamics.violations > 0, "wind moves the UAVs off (13)");
    assert_eq!(r.seed, s.mission.seed);
    let mut other = s.clone();
    other.mission.seed += 1;
    let again = mission::fly(&other, p.as_mut()).unwrap();
    assert_eq!(again.seed, other.mission.seed);
    assert_ne!(again.trajectory, r.trajectory, "another seed, another flight");
}

/// Reusing a planner for a second mission gives exactly what a fresh one gives: missions reset
/// it first (rrt used to keep the last mission's certified turns). A planner flies missions of
/// the scenario it was built for, under any seed, and refuses those of another.
#[test]
fn a_reused_planner_flies_like_a_fresh_one() {
    // Case 2 with a one-candidate search, so the incumbent (the certified turns) is the plan.
    let mut b = case(umbra::scenarios::CASE2, 2, 300);
    b.planner.rrt.search_nodes = 1;
    b.planner.search.budget_nodes = 2000;
    let mut reseeded = b.clone();
    reseeded.mission.seed += 1;
    for &kind in PlannerKind::ALL {
        let mut reused = plan::build_as(kind, &b).unwrap();
        assert_eq!(mission::fly(&reseeded, reused.as_mut()).unwrap().seed, reseeded.mission.seed);
        let second = mission::fly(&b, reused.as_mut()).unwrap();
        let fresh = mission::fly(&b, plan::build_as(kind, &b).unwrap().as_mut()).unwrap();
        assert_eq!(second.trajectory, fresh.trajectory, "{kind}");
        assert_eq!(
            second.intervals.iter().map(|i| i.status).collect::<Vec<_>>(),
            fresh.intervals.iter().map(|i| i.status).collect::<Vec<_>>(),
            "{kind}"
        );
    }

    // Every mission resets its planner before the first of its K = 2 intervals.
    struct Logged {
        inner: Box<dyn Planner>,
        log: Vec<&'static str>,
    }
    impl Planner for Logged {
        fn name(&self) -> &str {
            "logged"
        }
        fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
            self.log.push("plan");
            self.inner.plan(problem, streams)
        }
        fn reset(&mut self) {
            self.log.push("reset");
            self.inner.reset();
        }
    }
    let mut logged = Logged { inner: plan::build(&b).unwrap(), log: Vec::new() };
    mission::fly(&reseeded, &mut logged).unwrap();
    mission::fly(&b, &mut logged).unwrap();
    assert_eq!(logged.log, ["reset", "plan", "plan", "reset", "plan", "plan"]);

    // Another mission of the same team, uav2 80 m to uav1's right on the same heading: a
    // planner built for it refuses Case 2.
    let mut a = b.clone();
    a.uavs[1].start.position_m = [0.0, -380.0, 400.0];
    a.uavs[1].start.heading_rad = 0.0;
    let mut p = plan::build(&a).unwrap();
    match mission::fly(&b, p.as_mut()) {
        Err(MissionError::Plan { interval: 0, error: PlanError::ScenarioMismatch { scenario, .. }, .. }) => {
            assert_eq!(scenario, b.name)
        }
        other => panic!("{other:?}"),
    }
}

/// Observers are optional (`&mut ()`) and see every interval.
#[test]
fn observers_see_every_interval() {
    let s = case(umbra::scenarios::CASE1, 3, 300);
    let mut seen = Vec::new();
    let mut p = plan::build(&s).unwrap();
    let mut x = umbra::execution::Ideal;
    let r = mission::fly_with(&s, p.as_mut(), &mut x, &mut Progress(|done, total| seen.push((done, total)))).unwrap();
    assert_eq!(seen, [(1, 3), (2, 3), (3, 3)]);
    struct Statuses(Vec<PlanStatus>);
    impl MissionObserver for Statuses {
        fn interval_done(&mut self, _: usize, _: usize, record: &mission::IntervalRecord) {
            self.0.push(record.status);
        }
    }
    let mut statuses = Statuses(Vec::new());
    let again = mission::fly_with(&s, p.as_mut(), &mut x, &mut statuses).unwrap();
    assert_eq!(statuses.0, r.intervals.iter().map(|i| i.status).collect::<Vec<_>>());
    assert_eq!(again.trajectory, r.trajectory);
    assert_eq!(mission::fly_with(&s, p.as_mut(), &mut x, &mut ()).unwrap().trajectory, r.trajectory);
}

/// A planner written outside the library: every UAV flies straight and level. With `check`,
/// it refuses problems of another scenario than its model's, as the built-in planners do.
struct StraightAndLevel {
    model: Model,
    check: bool,
}

impl Planner for StraightAndLevel {
    fn name(&self) -> &str {
        "straight"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, _: &Streams) -> Result<IntervalPlan, PlanError> {
        // A problem of another scenario would be flown with this model's increments: refused.
        if self.check {
            problem.expect_scenario(self.name(), self.model.fingerprint)?;
        }
        let m = &self.model;
        let states: Vec<Vec<UavState>> = (0..m.uav_count())
            .map(|i| {
                std::iter::successors(Some(problem.start()[i]), |s| m.kinematics[i].step(s, Control::STRAIGHT))
                    .skip(1)
                    .take(m.slots)
                    .collect()
            })
            .collect();
        Ok(IntervalPlan::new(vec![vec![Control::STRAIGHT; m.slots]; m.uav_count()], states, PlanStatus::Unchecked))
    }
}

/// An out-of-tree planner runs through the experiment harness beside a built-in one, without
/// editing the library, as OMPL's `Benchmark::addPlannerAllocator` allows.
#[test]
fn an_out_of_tree_planner_runs_through_the_experiment_harness() {
    let s = case(umbra::scenarios::CASE5, 2, 300);
    let straight = PlannerFactory::new("straight", |s: &Scenario| -> Result<Box<dyn Planner>, ScenarioError> {
        s.validate()?;
        Ok(Box::new(StraightAndLevel { model: Model::new(s), check: true }))
    });
    let planners = [straight, PlannerFactory::from(PlannerKind::Random)];
    let results = experiment::compare(&s, &planners, 3, &()).unwrap();
    assert_eq!(results.len(), 6);
    assert_eq!(
        results.iter().map(|r| r.planner.as_str()).collect::<Vec<_>>()[..4],
        ["straight"; 3][..].iter().copied().chain(["random"]).collect::<Vec<_>>()[..]
    );
    // Straight and level from Case 5's start: every run flies the same, and (13) holds.
    for r in results.iter().filter(|r| r.planner == "straight") {
        assert_eq!(r.trajectory, results[0].trajectory);
        assert_eq!(r.evaluation.dynamics.violations, 0);
        let z: Vec<f64> = r.trajectory.states.iter().map(|st| st.last().unwrap().position_m[2]).collect();
        assert_eq!(z, s.uavs.iter().map(|u| u.start.position_m[2]).collect::<Vec<_>>());
    }
    let summaries = PlannerSummary::all(&["straight", "random"], &results);
    assert_eq!(summaries[0].runs, 3);
    assert_eq!(summaries[0].eavesdropping_ratio.sd, Some(0.0), "identical runs");
    // The harness refuses a name given twice, and a factory that refuses the scenario.
    let twice = [PlannerFactory::from(PlannerKind::Random), PlannerFactory::from(PlannerKind::Random)];
    assert!(matches!(
        experiment::compare(&s, &twice, 1, &()),
        Err(experiment::ExperimentError::DuplicatePlanner { .. })
    ));
    let picky = PlannerFactory::new("picky", |_: &Scenario| -> Result<Box<dyn Planner>, ScenarioError> {
        Err(ScenarioError::new("planner.kind", "not for this scenario"))
    });
    assert!(matches!(experiment::compare(&s, &[picky], 1, &()), Err(experiment::ExperimentError::Scenario(_))));
}

/// The evaluator refuses non-finite states (a NaN used to be skipped by one metric and counted
/// by another) and reports a start that is not the scenario's.
#[test]
fn the_evaluator_refuses_non_finite_states_and_names_a_wrong_start() {
    let s = case(umbra::scenarios::CASE2, 1, 300);
    let mut p = plan::build_as(PlannerKind::Random, &s).unwrap();
    let r = mission::fly(&s, p.as_mut()).unwrap();
    let mut t = r.trajectory.clone();
    t.states[1][4].position_m[1] = f64::NAN;
    match evaluate(&s, &t) {
        Err(umbra::evaluate::EvaluateError::NonFinite { uav, step: 4 }) => assert_eq!(uav, "uav2"),
        other => panic!("{other:?}"),
    }
    let mut moved = r.trajectory.clone();
    moved.states[0][0].position_m[0] += 1.0;
    let e = evaluate(&s, &moved).unwrap();
    assert!(!e.start_matches);
    assert_eq!(e.violation_counts.start, 1);
    assert!(e.violations.iter().any(
        |v| matches!(v, umbra::evaluate::Violation::Start { uav: 0, position_error_m, .. } if (position_error_m - 1.0).abs() < 1e-12)
    ));
    assert!(evaluate(&s, &r.trajectory).unwrap().start_matches);
}
