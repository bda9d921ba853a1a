//! The public API refuses mismatched and malformed inputs with a typed error, never a panic
//! and never a silently wrong answer: problems of another scenario, too few or too many start
//! states, intervals past the mission, shards outside 1 ≤ K ≤ N, scenarios with no slots, UAV
//! indices past the team's, and team memories or candidates of another problem.

use proptest::prelude::*;
use std::sync::OnceLock;
use umbra::evaluate::EvaluateError;
use umbra::execution::{Execution, ExecutionError, Flight, Ideal};
use umbra::experiment::Shard;
use umbra::experiment::shard::ShardError;
use umbra::mission::Trajectory;
use umbra::model::Model;
use umbra::model::dynamics::{Choice, Control, UavState};
use umbra::plan::rrt::TeamMemory;
use umbra::plan::{IntervalPlan, IntervalProblem, PlanError, ProblemError, Rrt, RrtPaper};
use umbra::rng::Streams;
use umbra::scenario::PlannerKind;
use umbra::team::{FallbackError, fallback_path};
use umbra::{Scenario, evaluate};

/// The paper's six cases, shortened to two intervals of few samples (planners are built for
/// them, never run on them here), and a twin of Case 1 that differs in one UAV's speed by one
/// part in 10⁹.
fn scenarios() -> &'static [Scenario] {
    static ALL: OnceLock<Vec<Scenario>> = OnceLock::new();
    ALL.get_or_init(|| {
        let cases = [
            umbra::scenarios::CASE1,
            umbra::scenarios::CASE2,
            umbra::scenarios::CASE3,
            umbra::scenarios::CASE4,
            umbra::scenarios::CASE5,
            umbra::scenarios::CASE6,
        ];
        let mut all: Vec<Scenario> = cases.iter().map(|t| crate::fixtures::case(t, 2, 50)).collect();
        let mut twin = all[0].clone();
        twin.uavs[0].speed_mps *= 1.0 + 1e-9;
        twin.validate().expect("the twin is a valid scenario");
        all.push(twin);
        all
    })
}

/// A start state with one coordinate (or the heading) replaced by `bad`.
fn spoiled(mut s: UavState, at: usize, bad: f64) -> UavState {
    match at {
        0..=2 => s.position_m[at] = bad,
        _ => s.heading_rad = bad,
    }
    s
}

/// Two different indices into [`scenarios`].
fn pair() -> impl Strategy<Value = (usize, usize)> {
    let n = 7usize;
    (0..n, 1..n).prop_map(move |(a, d)| (a, (a + d) % n))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Every planner, built for one scenario, refuses the problem of another (even one that
    /// differs in a single number) and names both fingerprints.
    #[test]
    fn planners_refuse_problems_of_another_scenario((a, b) in pair(), kind in 0..PlannerKind::ALL.len(), k in 0..2usize) {
        let all = scenarios();
        let (built, given) = (&all[a], &all[b]);
        let kind = PlannerKind::ALL[kind];
        let mut planner = umbra::plan::build_as(kind, built).unwrap();
        let start = given.start_states();
        let problem = IntervalProblem::new(given, &start, k).unwrap();
        let e = planner.plan(&problem, &Streams::new(1)).unwrap_err();
        prop_assert_eq!(
            e,
            PlanError::ScenarioMismatch {
                planner: kind.name().to_string(),
                scenario: given.name.clone(),
                expected: built.fingerprint(),
                found: given.fingerprint(),
            }
        );
        prop_assert_ne!(built.fingerprint(), given.fingerprint());
    }

    /// A flight execution and the plan builder refuse a problem of another scenario than their
    /// own; the ideal execution, which keeps nothing of a scenario, refuses a plan of the wrong
    /// shape.
    #[test]
    fn executions_and_plan_builders_refuse_another_scenario((a, b) in pair(), k in 0..2usize) {
        let all = scenarios();
        let (built, given) = (&all[a], &all[b]);
        let start = given.start_states();
        let problem = IntervalProblem::new(given, &start, k).unwrap();
        let l = given.mission.slots;
        let plan = straight(given, &problem);
        let e = Flight::new(built).fly(&problem, &plan, &Streams::new(1)).unwrap_err();
        prop_assert!(matches!(e, ExecutionError::ScenarioMismatch { .. }), "{e:?}");
        let controls = vec![vec![Control::STRAIGHT; l]; start.len()];
        let e = umbra::plan::plan_from_controls(&problem, &Model::new(built), controls).unwrap_err();
        prop_assert!(matches!(e, PlanError::ScenarioMismatch { .. }), "{e:?}");
        // Its own scenario's flight flies the plan; a plan with a row short is refused by both.
        prop_assert_eq!(Flight::new(given).fly(&problem, &plan, &Streams::new(1)).unwrap().len(), start.len());
        let mut short = plan.clone();
        short.states[0].pop();
        let want = ExecutionError::PlanSlots { uav: 0, name: given.uavs[0].name.clone(), slots: l - 1, expected: l };
        prop_assert_eq!(Flight::new(given).fly(&problem, &short, &Streams::new(1)).unwrap_err(), want.clone());
        prop_assert_eq!(Ideal.fly(&problem, &short, &Streams::new(1)).unwrap_err(), want);
    }

    /// A problem needs one finite start state per UAV, within the extent the model handles, and
    /// an interval of the mission.
    #[test]
    fn malformed_problems_are_refused(
        c in 0..7usize,
        extra in 1..4usize,
        fewer in any::<bool>(),
        uav in 0..8usize,
        at in 0..4usize,
        bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        far in 2e9..1e300f64,
        past in 0..5usize,
    ) {
        let s = &scenarios()[c];
        let start = s.start_states();
        let n = start.len();
        // Too few or too many.
        let count = if fewer { n.saturating_sub(extra) } else { n + extra };
        let wrong: Vec<UavState> = start.iter().copied().cycle().take(count).collect();
        prop_assert_eq!(
            IntervalProblem::new(s, &wrong, 0).unwrap_err(),
            ProblemError::StartCount { scenario: s.name.clone(), given: count, uavs: n }
        );
        // A NaN or an infinity, then a number past the extent.
        let i = uav % n;
        let mut nonfinite = start.clone();
        nonfinite[i] = spoiled(start[i], at, bad);
        prop_assert_eq!(
            IntervalProblem::new(s, &nonfinite, 0).unwrap_err(),
            ProblemError::NonFiniteStart { uav: i, name: s.uavs[i].name.clone() }
        );
        let mut distant = start.clone();
        distant[i] = spoiled(start[i], at, if uav % 2 == 0 { far } else { -far });
        prop_assert_eq!(
            IntervalProblem::new(s, &distant, 0).unwrap_err(),
            ProblemError::StartOutOfRange { uav: i, name: s.uavs[i].name.clone() }
        );
        // Interval K and beyond, up to usize::MAX.
        let k = s.mission.intervals;
        for interval in [k + past, usize::MAX - past] {
            prop_assert_eq!(
                IntervalProblem::new(s, &start, interval).unwrap_err(),
                ProblemError::Interval { interval, intervals: k }
            );
        }
        let ok = IntervalProblem::new(s, &start, k - 1).unwrap();
        prop_assert_eq!(ok.first_step(), (k - 1) * s.mission.slots + 1);
    }

    /// A shard exists only for 1 ≤ K ≤ N, whether made or parsed, and then holds runs within
    /// 0..R that, over K = 1..=N, tile 0..R once each.
    #[test]
    fn shards_exist_only_inside_their_count(index in 0..12usize, count in 0..12usize, runs in 0..40usize) {
        let text = format!("{index}/{count}");
        if index == 0 || count == 0 || index > count {
            let want = ShardError::OutOfRange { index, count };
            prop_assert_eq!(Shard::new(index, count).unwrap_err(), want.clone());
            prop_assert_eq!(text.parse::<Shard>().unwrap_err(), want);
        } else {
            let shard = Shard::new(index, count).unwrap();
            prop_assert_eq!(text.parse::<Shard>().unwrap(), shard);
            prop_assert_eq!((shard.index(), shard.count()), (index, count));
            let r = shard.runs(runs);
            prop_assert!(r.start <= r.end && r.end <= runs, "{r:?} of {runs}");
            let tiles: Vec<usize> =
                (1..=count).flat_map(|k| Shard::new(k, count).unwrap().runs(runs)).collect();
            prop_assert_eq!(tiles, (0..runs).collect::<Vec<_>>());
            prop_assert_eq!(shard.fits(runs).is_ok(), count <= runs);
        }
    }

    /// The evaluator refuses a scenario with no slots (its ratios would divide by zero) and a
    /// trajectory of another team size; the fallback loiter refuses a UAV the team does not have
    /// and a non-finite start; a team memory must have one turn per UAV; the candidates of one
    /// interval cannot be chosen among for another.
    #[test]
    fn other_malformed_inputs_are_refused(c in 0..7usize, past in 0..5usize, turns in 0..9usize, bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY)]) {
        let s = &scenarios()[c];
        let start = s.start_states();
        let n = start.len();
        let mut empty = s.clone();
        empty.mission.slots = 0;
        let e = evaluate(&empty, &Trajectory::starting_at(&start)).unwrap_err();
        prop_assert!(matches!(e, EvaluateError::Scenario(_)), "{e:?}");
        let mut others = Trajectory::starting_at(&start);
        others.states.push(vec![start[0]]);
        prop_assert_eq!(
            evaluate(s, &others).unwrap_err(),
            EvaluateError::Uavs { recorded: n + 1, expected: n }
        );

        let e = fallback_path(s, n + past, &start[0], Choice::Minus).unwrap_err();
        prop_assert_eq!(e, FallbackError::UavIndex { uav: n + past, uavs: n, scenario: s.name.clone() });
        let e = fallback_path(s, 0, &spoiled(start[0], past % 4, bad), Choice::Plus).unwrap_err();
        prop_assert_eq!(e, FallbackError::NonFiniteStart { uav: 0, name: s.uavs[0].name.clone() });
        prop_assert_eq!(fallback_path(s, n - 1, &start[n - 1], Choice::Plus).unwrap().0.len(), s.mission.slots);

        let mut rrt = Rrt::new(s).unwrap();
        let memory = TeamMemory { turns: vec![Choice::Minus; turns], certified: true };
        if turns == n {
            prop_assert!(rrt.set_team_memory(memory).is_ok());
        } else {
            prop_assert_eq!(
                rrt.set_team_memory(memory).unwrap_err(),
                PlanError::MemoryLength { planner: "rrt".into(), turns, uavs: n }
            );
        }

        let first = IntervalProblem::new(s, &start, 0).unwrap();
        let second = IntervalProblem::new(s, &start, 1).unwrap();
        let paper = RrtPaper::new(s).unwrap();
        let sets = paper.candidate_sets(&first, &Streams::new(1)).unwrap();
        let e = paper.choose(&sets, &second, &Streams::new(1)).unwrap_err();
        prop_assert!(matches!(e, PlanError::CandidatesMismatch { candidates_step: 1, .. }), "{e:?}");
    }
}

/// Every UAV straight and level for the interval, by (13) (always legal: no climb).
fn straight(s: &Scenario, problem: &IntervalProblem<'_>) -> IntervalPlan {
    let controls = vec![vec![Control::STRAIGHT; s.mission.slots]; problem.start().len()];
    umbra::plan::plan_from_controls(problem, &Model::new(s), controls).unwrap()
}
