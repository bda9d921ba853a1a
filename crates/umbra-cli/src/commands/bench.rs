//! `umbra bench`: plan time per interval for each case and planner beside the paper's Table
//! III, the nearest-neighbour floor, and the machine. Wall-clock figures, so they vary from
//! run to run; the divan benches (`cargo bench -p umbra --features bench`) are the reference.

use super::compare::pm;
use super::with_threads;
use crate::input::bad;
use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use umbra::bench::{PEER_UAV, Replay, TreeProblem, case, paper_tree, tree_of_size};
use umbra::experiment::frontier::{FRONTIER_SAMPLES, PAPER_SAMPLES};
use umbra::experiment::paper::published;
use umbra::experiment::{FrontierPoint, PlannerFactory, Summary, fly_one, frontier, percentile};
use umbra::scenario::PlannerKind;

/// Options of `bench`.
#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    /// A short run (6–10 s on a 2-core VM): fewer repetitions and frontier runs, complete with
    /// a small budget.
    #[arg(long)]
    pub quick: bool,
    /// Also write every figure as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Worker threads (default 1: the performance targets are single-threaded).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Runs per frontier row (default 30 with --quick, else 100); run r uses seed (Case 5's
    /// seed + r), as `umbra compare` does.
    #[arg(long)]
    pub runs: Option<usize>,
    /// The frontier's R values for rrt, comma-separated (default 250,500,1000,2000,5000).
    #[arg(long, value_name = "R,R,…")]
    pub frontier_samples: Option<String>,
    /// Only time tree growth to this many vertices (root included) for the OMPL peer
    /// benchmark's problem (benches/peers/), and print it in a line-oriented form.
    #[arg(long, value_name = "VERTICES", conflicts_with_all = ["quick", "json", "runs", "frontier_samples"])]
    pub tree: Option<usize>,
    /// Repetitions of `--tree` (median reported).
    #[arg(long, default_value_t = 31)]
    pub reps: usize,
}

#[derive(Serialize)]
struct Row {
    case: usize,
    planner: &'static str,
    intervals: usize,
    plan_ms_median: f64,
    plan_ms_p95: f64,
    paper_s: Option<f64>,
}

#[derive(Serialize)]
struct Report {
    machine: String,
    threads: usize,
    quick: bool,
    rows: Vec<Row>,
    floor_ms: f64,
    tree_growth_ms: f64,
    tree_to_floor: f64,
    scale_n20_m20_rrt_ms: Option<f64>,
    frontier_scenario: &'static str,
    frontier_runs: usize,
    frontier_first_seed: u64,
    frontier: Vec<FrontierRow>,
}

/// A frontier row of the JSON output.
#[derive(Serialize)]
struct FrontierRow {
    planner: String,
    samples: usize,
    /// R is the planner's default in the shipped Case 5 (`planner.rrt_samples` for rrt).
    default_samples: bool,
    runs: usize,
    mean_disguise: Summary,
    eavesdropping_ratio: Summary,
    plan_ms_median: f64,
    infeasible_intervals: usize,
    intervals: usize,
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
}

/// The frontier's scenario, as `umbra compare` would be given it.
const FRONTIER_SCENARIO: &str = "scenarios/paper/case5.toml";

/// Parses `--frontier-samples`.
fn frontier_samples(list: Option<&str>) -> Result<Vec<usize>> {
    let Some(list) = list else { return Ok(FRONTIER_SAMPLES.to_vec()) };
    let values: Vec<usize> = list
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<usize>()
                .ok()
                .filter(|&r| (1..=umbra::scenario::limits::MAX_SAMPLES).contains(&r))
                .ok_or_else(|| {
                    bad(format!(
                        "--frontier-samples: `{}` is not a number of samples (1 to {})",
                        v.trim(),
                        umbra::scenario::limits::MAX_SAMPLES
                    ))
                })
        })
        .collect::<Result<_>>()?;
    Ok(values)
}

/// The paper's Table III figure for a case's (N, M) at L = 15, when the table has it: its
/// N rows hold M = 3, i.e. Cases 4 (N = 2) and 5 (N = 3).
fn paper_seconds(case: usize, planner: PlannerKind) -> Option<f64> {
    let n = match case {
        4 => 2,
        5 => 3,
        _ => return None,
    };
    let (proposed, complete) = published().table3.at("N", n);
    let s = match planner {
        PlannerKind::RrtPaper => proposed,
        PlannerKind::Complete => complete,
        _ => return None,
    };
    s.is_finite().then_some(s)
}

/// Median of `reps` timings of `f`, in ms.
fn time_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    let ms: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    percentile(&ms, 0.5)
}

/// `umbra bench`.
pub fn bench(args: &BenchArgs) -> Result<()> {
    if args.threads == 0 {
        return Err(bad("--threads: must be at least 1"));
    }
    if let Some(vertices) = args.tree {
        return tree(vertices, args.reps, args.threads);
    }
    let samples = frontier_samples(args.frontier_samples.as_deref())?;
    let frontier_runs = args.runs.unwrap_or(if args.quick { 30 } else { 100 });
    if frontier_runs == 0 || frontier_runs > umbra::experiment::MAX_RUNS {
        return Err(bad(format!("--runs: must be between 1 and {}", umbra::experiment::MAX_RUNS)));
    }
    let (runs, intervals, budget, reps) = if args.quick { (1, 3, 20_000, 5) } else { (3, 10, 200_000, 30) };
    let report = with_threads(Some(args.threads), "--threads", || -> Result<Report> {
        let mut rows = Vec::new();
        for n in 1..=6 {
            let mut s = case(n);
            s.mission.intervals = intervals;
            s.planner.budget_nodes = budget;
            for &kind in PlannerKind::ALL {
                let factory = PlannerFactory::from(kind);
                let mut ms = Vec::new();
                for r in 0..runs {
                    ms.extend(fly_one(&s, &factory, r).map_err(anyhow::Error::new)?.plan_ms());
                }
                rows.push(Row {
                    case: n,
                    planner: kind.name(),
                    intervals: ms.len(),
                    plan_ms_median: percentile(&ms, 0.5),
                    plan_ms_p95: percentile(&ms, 0.95),
                    paper_s: paper_seconds(n, kind),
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
        let scale = umbra::Scenario::from_toml_str(include_str!("../../../../scenarios/scale/n20-m20.toml"))
            .map_err(|e| anyhow::anyhow!("shipped n20-m20: {e}"))?;
        let scale_ms = (!args.quick).then(|| {
            let mut s = scale.clone();
            s.mission.intervals = 3;
            fly_one(&s, &PlannerKind::Rrt.into(), 0).map(|r| percentile(&r.plan_ms().collect::<Vec<_>>(), 0.5))
        });
        let scale_ms = scale_ms.transpose().map_err(anyhow::Error::new)?;
        let mut frontier = frontier(&c5, PlannerKind::Rrt, &samples, frontier_runs, &()).map_err(anyhow::Error::new)?;
        frontier.extend(
            umbra::experiment::frontier(&c5, PlannerKind::RrtPaper, &[PAPER_SAMPLES], frontier_runs, &())
                .map_err(anyhow::Error::new)?,
        );
        Ok(Report {
            machine: super::machine(),
            threads: args.threads,
            quick: args.quick,
            rows,
            floor_ms,
            tree_growth_ms,
            tree_to_floor: tree_growth_ms / floor_ms,
            scale_n20_m20_rrt_ms: scale_ms,
            frontier_scenario: FRONTIER_SCENARIO,
            frontier_runs,
            frontier_first_seed: c5.mission.seed,
            frontier: frontier.iter().map(FrontierRow::of).collect(),
        })
    })??;

    outln!(
        "umbra bench — {} thread(s), {}{}; frontier: {} run(s) per row, seeds {}..={}",
        report.threads,
        report.machine,
        if report.quick { ", quick" } else { "" },
        report.frontier_runs,
        report.frontier_first_seed,
        umbra::experiment::run_seed(report.frontier_first_seed, report.frontier_runs - 1)
    );
    outln!("\nPlan time per interval (first {intervals} intervals × {runs} run(s); complete within {budget} nodes)\n");
    outln!("| case | planner | median ms | p95 ms | paper (Table III, MATLAB i7-7500U) |");
    outln!("|---|---|---|---|---|");
    for r in &report.rows {
        outln!(
            "| {} | {} | {:.2} | {:.2} | {} |",
            r.case,
            r.planner,
            r.plan_ms_median,
            r.plan_ms_p95,
            r.paper_s.map_or("–".into(), |s| format!("{s} s"))
        );
    }
    outln!("\nTree growth, Case 5 uav1, R = 5000: {:.3} ms (median of {reps})", report.tree_growth_ms);
    outln!("Floor: the same R queries and inserts in kiddo's k-d tree: {:.3} ms", report.floor_ms);
    outln!("Tree growth / floor: {:.2}", report.tree_to_floor);
    if let Some(ms) = report.scale_n20_m20_rrt_ms {
        outln!("scenarios/scale/n20-m20.toml, rrt: {ms:.1} ms median per interval (3 intervals)");
    }
    print_frontier(&report);
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report)? + "\n";
        let tmp = path.with_extension("json.umbra-tmp");
        std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
        outln!("wrote {}", path.display());
    }
    Ok(())
}

/// Prints the frontier table of `report`.
fn print_frontier(report: &Report) {
    let (runs, first) = (report.frontier_runs, report.frontier_first_seed);
    let last = umbra::experiment::run_seed(first, runs - 1);
    outln!(
        "\nFrontier, {FRONTIER_SCENARIO}: {runs} run(s) per row, seeds {first}..={last} (scenario seed + r); a row is \
         `umbra compare {FRONTIER_SCENARIO} --planners PLANNER --runs {runs} --set KEY=R`, KEY \
         planner.rrt_samples for rrt and planner.samples for rrt-paper\n"
    );
    outln!(
        "| planner | R | D (mean ± 95% CI) | E (mean ± 95% CI) | median plan ms per interval | infeasible intervals | |"
    );
    outln!("|---|---|---|---|---|---|---|");
    for r in &report.frontier {
        let note = match (r.planner.as_str(), r.default_samples) {
            ("rrt", true) => "rrt's default R",
            ("rrt-paper", _) => "the paper's R",
            _ => "",
        };
        outln!(
            "| {} | {} | {} | {} | {:.2} | {} of {} | {note} |",
            r.planner,
            r.samples,
            pm(&r.mean_disguise, 3),
            pm(&r.eavesdropping_ratio, 3),
            r.plan_ms_median,
            r.infeasible_intervals,
            r.intervals
        );
    }
}

/// `umbra bench --tree VERTICES`: Algorithm 1's tree for the peer benchmark's problem
/// ([`umbra::bench::PEER_UAV`] of Case 5), grown to `vertices` vertices `reps` times.
fn tree(vertices: usize, reps: usize, threads: usize) -> Result<()> {
    if !(1..=umbra::scenario::limits::MAX_SAMPLES).contains(&vertices) {
        return Err(bad(format!("--tree: must be between 1 and {}", umbra::scenario::limits::MAX_SAMPLES)));
    }
    if reps == 0 {
        return Err(bad("--reps: must be at least 1"));
    }
    let s = case(5);
    let p = TreeProblem::of(&s, PEER_UAV).context("Case 5 has the peer benchmark's UAV")?;
    let mut grown = 0;
    let ms = with_threads(Some(threads), "--threads", || {
        time_ms(reps, || {
            grown = tree_of_size(&s, PEER_UAV, vertices).map_or(0, |t| t.len());
            std::hint::black_box(grown);
        })
    })?;
    let k = &p.kinematics;
    outln!("umbra tree growth (Algorithm 1, Case 5 {}), {}", s.uavs[PEER_UAV].name, super::machine());
    outln!(
        "problem x0={} y0={} z0={} heading0={} step_m={} climb_m={} turn_rad={} tau_s={} depth={} zmin={} zmax={} cx={} cy={} radius={} zlo={} zhi={}",
        p.root.position_m[0],
        p.root.position_m[1],
        p.root.position_m[2],
        p.root.heading_rad,
        k.step_m,
        k.climb_m,
        k.turn_rad,
        p.slot_s,
        p.slots,
        k.airspace.z_min_m,
        k.airspace.z_max_m,
        p.region.centre[0],
        p.region.centre[1],
        p.region.radius_m,
        p.region.z_lo_m,
        p.region.z_hi_m
    );
    outln!(
        "result peer=umbra vertices={grown} samples={} reps={reps} median_ms={ms:.4} vertices_per_s={:.0}",
        vertices - 1,
        grown as f64 / (ms / 1e3)
    );
    Ok(())
}
