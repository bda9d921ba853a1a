//! `umbra bench`: plan time per interval for each case and planner beside the paper's Table
//! III, the nearest-neighbour floor, and the machine ([`umbra::bench::suite`]).
//! Wall-clock figures, so they vary from run to run; the divan benches
//! (`cargo bench -p umbra --features bench`) are the reference.

use super::with_threads;
use crate::input::bad;
use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use umbra::bench::suite::{BenchReport, BenchSettings, FRONTIER_SCENARIO, bench as measure, tree_timing};
use umbra::experiment::frontier::FRONTIER_SAMPLES;
use umbra::format::experiment::markdown::pm;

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
    /// The frontier's R values for rrt, comma-separated (default 25,50,250,1000,5000).
    #[arg(long, value_name = "R,R,…")]
    pub frontier_samples: Option<String>,
    /// Only time tree growth to this many vertices (root included) for the OMPL peer
    /// benchmark's problem (benches/peers/), and print it in a line-oriented form.
    #[arg(long, value_name = "VERTICES", conflicts_with_all = ["quick", "json", "runs", "frontier_samples"])]
    pub tree: Option<usize>,
    /// Repetitions of `--tree` (median reported).
    #[arg(long, default_value_t = 31)]
    pub reps: usize,
    /// The scale table instead: `rrt` on wide areas and the dense ring at growing N, each row
    /// one `umbra run` in its own process (docs/performance.md).
    #[arg(long, conflicts_with_all = ["quick", "runs", "frontier_samples", "tree"])]
    pub scale: bool,
    /// With `--scale`: the team sizes N (UAVs = nodes), comma-separated [default: 100,200,500,1000].
    #[arg(long, value_name = "N,N,…", requires = "scale")]
    pub sizes: Option<String>,
    /// With `--scale`: the families, comma-separated (wide-uniform, wide-city, dense-ring) [default: all].
    #[arg(long, value_name = "FAMILY,…", requires = "scale")]
    pub families: Option<String>,
    /// With `--scale`: intervals flown per row.
    #[arg(long, default_value_t = 3)]
    pub intervals: usize,
    /// With `--scale`: also plan the wide areas as one team (`planner.local = false`) up to
    /// this N, for the comparison of D.
    #[arg(long, default_value_t = 100)]
    pub whole_up_to: usize,
    /// With `--scale`: the dense ring's largest N (its whole-team memory grows as N²).
    #[arg(long, default_value_t = 200)]
    pub ring_up_to: usize,
    /// With `--scale`: also draw the table as a figure, to this SVG file and a PNG beside it.
    #[arg(long, requires = "scale")]
    pub figure: Option<PathBuf>,
}

/// The JSON file: the machine, then the library's report.
#[derive(Serialize)]
struct Report<'a> {
    machine: String,
    #[serde(flatten)]
    report: &'a BenchReport,
}

/// Parses `--frontier-samples`.
fn frontier_samples(list: Option<&str>) -> Result<Vec<usize>> {
    let Some(list) = list else { return Ok(FRONTIER_SAMPLES.to_vec()) };
    let max = umbra::scenario::limits::MAX_SAMPLES;
    list.split(',')
        .map(|v| {
            let v = v.trim();
            v.parse::<usize>()
                .ok()
                .filter(|&r| (1..=max).contains(&r))
                .ok_or_else(|| bad(format!("--frontier-samples: `{v}` is not a number of samples (1 to {max})")))
        })
        .collect()
}

/// `umbra bench`.
pub fn bench(args: &BenchArgs) -> Result<()> {
    if args.threads == 0 {
        return Err(bad("--threads: must be at least 1"));
    }
    if args.scale {
        return super::scale::scale(args);
    }
    if let Some(vertices) = args.tree {
        return tree(vertices, args.reps, args.threads);
    }
    let samples = frontier_samples(args.frontier_samples.as_deref())?;
    let frontier_runs = args.runs.unwrap_or(if args.quick { 30 } else { 100 });
    if frontier_runs == 0 || frontier_runs > umbra::experiment::MAX_RUNS {
        return Err(bad(format!("--runs: must be between 1 and {}", umbra::experiment::MAX_RUNS)));
    }
    let scale = umbra::Scenario::from_toml_str(include_str!("../../../../scenarios/scale/n20-m20.toml"))
        .map_err(|e| anyhow::anyhow!("shipped n20-m20: {e}"))?;
    let settings = BenchSettings {
        threads: args.threads,
        frontier_samples: samples,
        scale: Some(scale),
        ..BenchSettings::new(args.quick, frontier_runs)
    };
    let report = measure(&settings).map_err(anyhow::Error::new)?;
    let machine = super::machine();
    let (runs, intervals, budget, reps) = (report.runs, report.intervals, report.budget_nodes, report.reps);
    outln!(
        "umbra bench — {} thread(s), {machine}{}; frontier: {} run(s) per row, seeds {}..={}",
        report.threads,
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
        let text = serde_json::to_string_pretty(&Report { machine, report: &report })? + "\n";
        super::write_atomically(path, text.as_bytes())?;
        outln!("wrote {}", path.display());
    }
    Ok(())
}

/// Prints the frontier table of `report`.
fn print_frontier(report: &BenchReport) {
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
        outln!(
            "| {} | {} | {} | {} | {:.2} | {} of {} | {} |",
            r.planner,
            r.samples,
            pm(&r.mean_disguise, 3),
            pm(&r.eavesdropping_ratio, 3),
            r.plan_ms_median,
            r.infeasible_intervals,
            r.intervals,
            r.note()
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
    let t = with_threads(Some(threads), "--threads", || tree_timing(vertices, reps))?
        .context("Case 5 has the peer benchmark's UAV")?;
    let (p, k, ms) = (&t.problem, &t.problem.kinematics, t.median_ms);
    outln!("umbra tree growth (Algorithm 1, Case 5 {}), {}", t.uav, super::machine());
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
        "result peer=umbra vertices={} samples={} reps={reps} median_ms={ms:.4} vertices_per_s={:.0}",
        t.vertices,
        vertices - 1,
        t.vertices as f64 / (ms / 1e3)
    );
    Ok(())
}
