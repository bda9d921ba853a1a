//! What `umbra bench` measures (feature `bench`): plan time per interval for each shipped
//! case and planner beside the paper's Table III, tree growth against the nearest-neighbour
//! floor ([`super`]), a large team, and the quality–time [`frontier()`]. Wall-clock
//! figures vary from run to run; every other figure is deterministic.

use super::{PEER_UAV, Replay, TreeProblem, case, paper_tree, tree_of_size};
use crate::experiment::frontier::{FRONTIER_SAMPLES, PAPER_SAMPLES};
use crate::experiment::{
    ExperimentError, FrontierPoint, PlannerFactory, Summary, fly_one, frontier, on_threads, percentile,
};
use crate::scenario::{PlannerKind, Scenario};
use std::time::Instant;

/// The frontier's scenario, as `umbra compare` would be given it.
pub const FRONTIER_SCENARIO: &str = "scenarios/paper/case5.toml";

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchSettings {
    /// A short run: 1 run of 3 intervals per case and planner, `complete` within 20 000 nodes,
    /// 5 repetitions of the tree timings, no large team; else 3 runs of 10 intervals, 200 000
    /// nodes, 30 repetitions.
    pub quick: bool,
    /// Worker threads.
    pub threads: usize,
    /// Runs per frontier row; run r uses seed (Case 5's seed + r).
    pub frontier_runs: usize,
    /// The frontier's R values for `rrt` ([`FRONTIER_SAMPLES`] by default).
    pub frontier_samples: Vec<usize>,
    /// The large team flown by `rrt` over 3 intervals (`scenarios/scale/n20-m20.toml`), unless
    /// `quick`.
    pub scale: Option<Scenario>,
}

impl BenchSettings {
    /// The default measurement (`quick` or not) with `frontier_runs` runs per frontier row.
    pub fn new(quick: bool, frontier_runs: usize) -> Self {
        Self { quick, threads: 1, frontier_runs, frontier_samples: FRONTIER_SAMPLES.to_vec(), scale: None }
    }

    /// (runs, intervals, `complete`'s node budget, repetitions) of the plan-time rows and
    /// tree timings.
    pub fn effort(&self) -> (usize, usize, u64, usize) {
        if self.quick { (1, 3, 20_000, 5) } else { (3, 10, 200_000, 30) }
    }
}

/// Plan time per interval of one planner on one case.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanTimeRow {
    /// Shipped case, 1–6.
    pub case: usize,
    /// The planner.
    pub planner: &'static str,
    /// Intervals timed.
    pub intervals: usize,
    /// Median plan time per interval, ms.
    pub plan_ms_median: f64,
    /// 95th percentile, ms.
    pub plan_ms_p95: f64,
    /// The paper's Table III figure for the case and planner, s, where it has one.
    pub paper_s: Option<f64>,
}

/// A frontier row: what `umbra compare --planners PLANNER --set KEY=R` reports.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FrontierRow {
    /// The planner.
    pub planner: String,
    /// R.
    pub samples: usize,
    /// R is the planner's default in the shipped Case 5 (`planner.rrt_samples` for rrt).
    pub default_samples: bool,
    /// Runs.
    pub runs: usize,
    /// D across runs.
    pub mean_disguise: Summary,
    /// E across runs.
    pub eavesdropping_ratio: Summary,
    /// Median plan time per interval, ms.
    pub plan_ms_median: f64,
    /// Intervals failing (10)–(12), over all runs.
    pub infeasible_intervals: usize,
    /// Intervals flown.
    pub intervals: usize,
}

impl FrontierRow {
    fn of(p: &FrontierPoint) -> Self {
        let s = &p.summary;
        Self {
            planner: p.planner.clone(),
            samples: p.samples,
            default_samples: p.scenario_default,
            runs: s.runs,
            mean_disguise: s.mean_disguise,
            eavesdropping_ratio: s.eavesdropping_ratio,
            plan_ms_median: s.plan_ms.median,
            infeasible_intervals: s.infeasible_intervals,
            intervals: s.intervals,
        }
    }

    /// What the row's R is: `rrt's default R`, `the paper's R` (rrt-paper) or nothing.
    pub fn note(&self) -> &'static str {
        match (self.planner.as_str(), self.default_samples) {
            ("rrt", true) => "rrt's default R",
            ("rrt-paper", _) => "the paper's R",
            _ => "",
        }
    }
}

/// Everything `umbra bench` measures, in the order of its JSON file.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BenchReport {
    /// Worker threads.
    pub threads: usize,
    /// A short run.
    pub quick: bool,
    /// Plan time per interval, per case and planner.
    pub rows: Vec<PlanTimeRow>,
    /// R = 5000 queries and inserts of Algorithm 1's tree growth in kiddo's k-d tree, ms.
    pub floor_ms: f64,
    /// Algorithm 1's tree growth for Case 5's uav1, R = 5000, ms (median of the repetitions).
    pub tree_growth_ms: f64,
    /// The two's ratio.
    pub tree_to_floor: f64,
    /// `rrt`'s median plan time per interval on the large team, ms (not in a quick run).
    pub scale_n20_m20_rrt_ms: Option<f64>,
    /// [`FRONTIER_SCENARIO`].
    pub frontier_scenario: &'static str,
    /// Runs per frontier row.
    pub frontier_runs: usize,
    /// The seed of run 0 of every frontier row.
    pub frontier_first_seed: u64,
    /// `rrt` at each R, then `rrt-paper` at the paper's R.
    pub frontier: Vec<FrontierRow>,
    /// Intervals per run of the plan-time rows.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub intervals: usize,
    /// Runs per case and planner of the plan-time rows.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub runs: usize,
    /// `complete`'s node budget in the plan-time rows.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub budget_nodes: u64,
    /// Repetitions of the tree timings.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub reps: usize,
}

/// The median of `reps` timings of `f`, ms.
pub fn time_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    let ms: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    percentile(&ms, 0.5)
}

/// Measures everything of `settings` on [`BenchSettings::threads`] workers.
pub fn bench(settings: &BenchSettings) -> Result<BenchReport, ExperimentError> {
    on_threads(Some(settings.threads), || measure(settings))?
}

fn measure(settings: &BenchSettings) -> Result<BenchReport, ExperimentError> {
    let (runs, intervals, budget, reps) = settings.effort();
    let table3 = crate::experiment::paper::published().table3;
    let mut rows = Vec::new();
    for n in 1..=6 {
        let mut s = case(n);
        s.mission.intervals = intervals;
        s.planner.search.budget_nodes = budget;
        for &kind in PlannerKind::ALL {
            let factory = PlannerFactory::from(kind);
            let mut ms = Vec::new();
            for r in 0..runs {
                ms.extend(fly_one(&s, &factory, r)?.plan_ms());
            }
            rows.push(PlanTimeRow {
                case: n,
                planner: kind.name(),
                intervals: ms.len(),
                plan_ms_median: percentile(&ms, 0.5),
                plan_ms_p95: percentile(&ms, 0.95),
                paper_s: table3.case_seconds(n, kind),
            });
        }
    }
    let c5 = case(5);
    let replay = Replay::record(&c5, 5000);
    let floor_ms = time_ms(reps, || {
        std::hint::black_box(replay.run_kiddo());
    });
    let tree_growth_ms = time_ms(reps, || {
        std::hint::black_box(paper_tree(&c5, 5000).len());
    });
    let scale_n20_m20_rrt_ms = match (&settings.scale, settings.quick) {
        (Some(scale), false) => {
            let mut s = scale.clone();
            s.mission.intervals = 3;
            let r = fly_one(&s, &PlannerKind::Rrt.into(), 0)?;
            Some(percentile(&r.plan_ms().collect::<Vec<_>>(), 0.5))
        }
        _ => None,
    };
    let mut points = frontier(&c5, PlannerKind::Rrt, &settings.frontier_samples, settings.frontier_runs, &())?;
    points.extend(frontier(&c5, PlannerKind::RrtPaper, &[PAPER_SAMPLES], settings.frontier_runs, &())?);
    Ok(BenchReport {
        threads: settings.threads,
        quick: settings.quick,
        rows,
        floor_ms,
        tree_growth_ms,
        tree_to_floor: tree_growth_ms / floor_ms,
        scale_n20_m20_rrt_ms,
        frontier_scenario: FRONTIER_SCENARIO,
        frontier_runs: settings.frontier_runs,
        frontier_first_seed: c5.mission.seed,
        frontier: points.iter().map(FrontierRow::of).collect(),
        intervals,
        runs,
        budget_nodes: budget,
        reps,
    })
}

/// Algorithm 1's tree for the peer benchmark's problem ([`PEER_UAV`] of Case 5) grown to a
/// number of vertices, timed.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeTiming {
    /// The UAV's name.
    pub uav: String,
    /// The problem.
    pub problem: TreeProblem,
    /// Vertices of the tree grown (root included).
    pub vertices: usize,
    /// Median time to grow it, ms.
    pub median_ms: f64,
}

/// Grows the peer benchmark's tree to `vertices` vertices `reps` times on the current pool.
pub fn tree_timing(vertices: usize, reps: usize) -> Option<TreeTiming> {
    let s = case(5);
    let problem = TreeProblem::of(&s, PEER_UAV)?;
    let mut grown = 0;
    let median_ms = time_ms(reps, || {
        grown = tree_of_size(&s, PEER_UAV, vertices).map_or(0, |t| t.len());
        std::hint::black_box(grown);
    });
    Some(TreeTiming { uav: s.uavs[PEER_UAV].name.clone(), problem, vertices: grown, median_ms })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_seconds_are_those_of_cases_4_and_5() {
        let t = crate::experiment::paper::published().table3;
        let rows: Vec<(usize, PlannerKind, Option<f64>)> =
            [(4, PlannerKind::Complete), (5, PlannerKind::RrtPaper), (6, PlannerKind::RrtPaper)]
                .into_iter()
                .map(|(c, k)| (c, k, t.case_seconds(c, k)))
                .collect();
        assert_eq!(rows[0].2, Some(118.43));
        assert_eq!(rows[1].2, Some(0.63));
        assert_eq!(rows[2].2, None);
        let timing = tree_timing(50, 1).unwrap();
        assert_eq!((timing.uav.as_str(), timing.vertices), ("uav3", 50));
    }
}
