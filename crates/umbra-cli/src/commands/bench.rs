//! `umbra bench`: plan time per interval for each case and planner beside the paper's Table
//! III, the nearest-neighbour floor, and the machine. Wall-clock figures, so they vary from
//! run to run; the divan benches (`cargo bench -p umbra --features bench`) are the reference.

use super::with_threads;
use crate::input::bad;
use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use umbra::bench::{Replay, case, paper_tree};
use umbra::experiment::paper::published;
use umbra::experiment::{PlannerFactory, fly_one, percentile};
use umbra::scenario::PlannerKind;

/// Options of `bench`.
#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    /// A short run (about half a minute): fewer repetitions, complete with a small budget.
    #[arg(long)]
    pub quick: bool,
    /// Also write every figure as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Worker threads (default 1: the performance targets are single-threaded).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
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
        Ok(Report {
            machine: super::machine(),
            threads: args.threads,
            quick: args.quick,
            rows,
            floor_ms,
            tree_growth_ms,
            tree_to_floor: tree_growth_ms / floor_ms,
            scale_n20_m20_rrt_ms: scale_ms,
        })
    })??;

    outln!(
        "umbra bench — {} thread(s), {}{}",
        report.threads,
        report.machine,
        if report.quick { ", quick" } else { "" }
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
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report)? + "\n";
        let tmp = path.with_extension("json.umbra-tmp");
        std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
        outln!("wrote {}", path.display());
    }
    Ok(())
}
