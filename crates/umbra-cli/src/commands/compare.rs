//! `umbra compare` (several planners, many runs, one scenario) and `umbra sweep` (the same
//! for each value of one parameter).

use super::{ScenarioArgs, out_dir, planner_list, with_threads};
use crate::input::{bad, set_keys};
use crate::output::Staged;
use crate::progress::Progress;
use anyhow::Result;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use umbra::Scenario;
use umbra::experiment::{self, RunResult, Summary, percentile, summarize};
use umbra::plan::PlanStatus;
use umbra::scenario::PlannerKind;

/// Options of `compare` and `sweep`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    /// Planners, comma-separated: rrt, rrt-paper, random, complete.
    #[arg(long, default_value = "rrt,rrt-paper,random")]
    pub planners: String,
    /// Runs per planner; run r uses seed (scenario seed + r).
    #[arg(long, default_value_t = 100)]
    pub runs: usize,
    /// Parallel workers (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory [default: out/compare-<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Also write figures (figures/*.svg and *.png) and a self-contained report.html.
    #[arg(long)]
    pub report: bool,
}

/// Runs the experiment of `args` on `scenario` with a progress report.
pub fn run_experiment(
    scenario: &Scenario,
    planners: &[PlannerKind],
    args: &CompareArgs,
    label: &str,
) -> Result<Vec<RunResult>> {
    if args.runs == 0 {
        return Err(bad("--runs: must be at least 1"));
    }
    let progress = Progress::new(label, planners.len() * args.runs);
    let results = with_threads(args.jobs, "--jobs", || {
        experiment::compare(scenario, planners, args.runs, &|done| progress.tick(done))
    })?;
    progress.finish();
    Ok(results)
}

/// `umbra compare`.
pub fn compare(path: &Path, args: &CompareArgs) -> Result<()> {
    let scenario = args.scenario.load(Some(path))?;
    let planners = planner_list(&args.planners, "--planners")?;
    let out = out_dir(&args.out, &format!("compare-{}", scenario.name));
    let results = run_experiment(&scenario, &planners, args, &format!("compare {}", scenario.name))?;
    let summaries: Vec<PlannerSummary> = planners.iter().map(|&p| PlannerSummary::of(p, &results)).collect();

    let staged = Staged::new(&out)?;
    let groups = [(vec![], results.as_slice())];
    staged.write("compare.csv", runs_csv(&[], &groups)?)?;
    staged.write("continuous.csv", continuous_csv(&[], &groups)?)?;
    staged.write("timing.csv", timing_csv(&[], &groups)?)?;
    let json = serde_json::json!({
        "scenario": scenario.name,
        "seed": scenario.mission.seed,
        "runs": args.runs,
        "run_seeds": "scenario seed + run index",
        "execution": scenario.execution.kind.name(),
        "planners": summaries,
    });
    staged.write("compare.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let table = markdown_table(&summaries);
    let between = continuous_table(&scenario, &summaries);
    let md = format!(
        "# {} — {} runs per planner\n\nSeeds {}..{} (scenario seed + run). E and D are means with 95% confidence intervals (Student's t) across runs; infeasible intervals are counted by the evaluator over all runs.\n\n{table}\n{between}",
        scenario.name,
        args.runs,
        scenario.mission.seed,
        experiment::run_seed(scenario.mission.seed, args.runs - 1)
    );
    staged.write("compare.md", &md)?;
    staged.write("scenario.toml", scenario.to_toml_string())?;
    if args.report {
        let figures = crate::report::stats::compare_figures(&scenario, &summaries, &results)?;
        crate::report::write_stats_page(&staged, &format!("Umbra compare: {}", scenario.name), &md, &figures)?;
    }
    let out = staged.commit()?;
    println!("{table}");
    println!("{between}");
    println!(
        "wrote {}/{{compare.csv, continuous.csv, timing.csv, compare.json, compare.md, scenario.toml}}",
        out.display()
    );
    if args.report {
        println!(
            "wrote {}/report.html and figures/{{compare_metrics, plan_times, disguise_cdf}}.{{svg, png}}",
            out.display()
        );
    }
    Ok(())
}

/// Options of `sweep`.
#[derive(Args, Clone, Debug)]
pub struct SweepArgs {
    /// The parameter to vary: a scenario key such as `eavesdropping.threshold_db` or
    /// `planner.samples`, or `uavs` (the first N UAVs of Case 6's roster, then a spiral) or
    /// `nodes` (the first M of Case 5's nodes, extended; see `umbra::experiment::generate`).
    #[arg(long)]
    pub param: String,
    /// Its values, comma-separated, e.g. `1,2,3,4,5,6`.
    #[arg(long)]
    pub values: String,
    #[command(flatten)]
    pub compare: CompareArgs,
}

/// The scenario for one value of a sweep parameter.
pub fn sweep_point(base: &Scenario, param: &str, value: &str) -> Result<Scenario> {
    let count = || -> Result<usize> {
        value
            .parse::<usize>()
            .ok()
            .filter(|&v| v >= 1)
            .ok_or_else(|| bad(format!("--values: `{value}` is not a count ≥ 1 for `{param}`")))
    };
    match param {
        "uavs" => {
            experiment::generate::variant(base, Some(count()?), None).map_err(|e| bad(format!("uavs = {value}: {e}")))
        }
        "nodes" => experiment::generate::variant(base, None, Some(experiment::generate::case_nodes(count()?)))
            .map_err(|e| bad(format!("nodes = {value}: {e}"))),
        key => set_keys(base, &[format!("{key}={value}")]),
    }
}

/// `umbra sweep`.
pub fn sweep(path: &Path, args: &SweepArgs) -> Result<()> {
    let base = args.compare.scenario.load(Some(path))?;
    let planners = planner_list(&args.compare.planners, "--planners")?;
    let values: Vec<&str> = args.values.split(',').map(str::trim).filter(|v| !v.is_empty()).collect();
    if values.is_empty() {
        return Err(bad("--values: give at least one value"));
    }
    let points = values.iter().map(|v| sweep_point(&base, &args.param, v)).collect::<Result<Vec<_>>>()?;
    let out = out_dir(&args.compare.out, &format!("sweep-{}-{}", base.name, args.param.replace(['.', '[', ']'], "_")));

    let mut rows = Vec::new();
    let mut all_results = Vec::new();
    let mut json_points = Vec::new();
    for (value, scenario) in values.iter().zip(&points) {
        let results = run_experiment(scenario, &planners, &args.compare, &format!("sweep {} = {value}", args.param))?;
        let summaries: Vec<PlannerSummary> = planners.iter().map(|&p| PlannerSummary::of(p, &results)).collect();
        for s in &summaries {
            rows.push((value.to_string(), s.clone()));
        }
        json_points.push(serde_json::json!({ "value": value, "planners": summaries }));
        all_results.push((value.to_string(), results));
    }

    let staged = Staged::new(&out)?;
    let groups: Vec<(Vec<String>, &[RunResult])> =
        all_results.iter().map(|(v, r)| (vec![args.param.clone(), v.clone()], r.as_slice())).collect();
    staged.write("sweep.csv", runs_csv(&["param", "value"], &groups)?)?;
    staged.write("continuous.csv", continuous_csv(&["param", "value"], &groups)?)?;
    staged.write("timing.csv", timing_csv(&["param", "value"], &groups)?)?;
    let json = serde_json::json!({
        "scenario": base.name,
        "param": args.param,
        "seed": base.mission.seed,
        "runs": args.compare.runs,
        "points": json_points,
    });
    staged.write("sweep.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let table = sweep_table(&args.param, &rows);
    let md = format!("# Sweep of `{}` on {} — {} runs per point\n\n{table}", args.param, base.name, args.compare.runs);
    staged.write("sweep.md", &md)?;
    staged.write("scenario.toml", base.to_toml_string())?;
    if args.compare.report {
        let figures = crate::report::stats::sweep_figures(&args.param, &base.name, &rows)?;
        crate::report::write_stats_page(
            &staged,
            &format!("Umbra sweep: {} on {}", args.param, base.name),
            &md,
            &figures,
        )?;
    }
    let out = staged.commit()?;
    println!("{table}");
    println!("wrote {}/{{sweep.csv, continuous.csv, timing.csv, sweep.json, sweep.md, scenario.toml}}", out.display());
    if args.compare.report {
        println!("wrote {}/report.html and figures/sweep.{{svg, png}}", out.display());
    }
    Ok(())
}

/// The header of compare.csv after any leading columns, exactly.
pub const RUNS_HEADER: [&str; 14] = [
    "planner",
    "run",
    "seed",
    "eavesdropping_ratio",
    "mean_disguise",
    "objective",
    "min_snr_margin_db",
    "min_separation_m",
    "min_mean_distance_margin_m",
    "infeasible_intervals",
    "planner_infeasible_intervals",
    "optimal_intervals",
    "max_gap",
    "dynamics_violations",
];

fn num(x: f64) -> String {
    format!("{x}")
}

/// Runs grouped under leading columns: (values of the lead columns, runs).
pub type Groups<'a> = [(Vec<String>, &'a [RunResult])];

/// One row per planner and run, after the `lead` columns of its group. No wall-clock
/// columns, so the bytes do not depend on `--jobs`.
pub fn runs_csv(lead: &[&str], groups: &Groups<'_>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(lead.iter().copied().chain(RUNS_HEADER))?;
    for (values, results) in groups {
        for r in *results {
            let e = &r.evaluation;
            let optimal = r.intervals.iter().filter(|i| i.status == PlanStatus::Optimal).count();
            let max_gap = r.intervals.iter().filter_map(|i| i.search.map(|s| s.gap)).reduce(f64::max);
            let mut row = values.clone();
            row.extend([
                r.planner.name().to_string(),
                r.run.to_string(),
                r.seed.to_string(),
                num(e.eavesdropping_ratio),
                num(e.mean_disguise),
                num(e.objective),
                num(e.min_snr_margin_db),
                e.min_separation_m.map_or(String::new(), num),
                num(e.min_mean_distance_margin_m),
                e.infeasible_intervals.to_string(),
                r.planner_infeasible().to_string(),
                optimal.to_string(),
                max_gap.map_or(String::new(), num),
                e.dynamics.violations.to_string(),
            ]);
            w.write_record(&row)?;
        }
    }
    Ok(w.into_inner()?)
}

/// The header of continuous.csv after any leading columns, exactly: the between-slot figures
/// of each run (umbra::continuous), keyed like compare.csv.
pub const CONTINUOUS_HEADER: [&str; 12] = [
    "planner",
    "run",
    "seed",
    "source",
    "step_s",
    "eavesdropping_time_ratio",
    "min_snr_margin_db",
    "min_separation_m",
    "max_tracking_error_m",
    "min_mean_distance_margin_m",
    "mean_disguise",
    "bounds_violations",
];

/// One row per planner and run with its between-slot figures, after the `lead` columns.
pub fn continuous_csv(lead: &[&str], groups: &Groups<'_>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(lead.iter().copied().chain(CONTINUOUS_HEADER))?;
    for (values, results) in groups {
        for r in *results {
            let c = &r.continuous;
            let mut row = values.clone();
            row.extend([
                r.planner.name().to_string(),
                r.run.to_string(),
                r.seed.to_string(),
                c.source.word().to_string(),
                num(c.step_s),
                num(c.eavesdropping_time_ratio),
                num(c.min_snr_margin_db),
                c.min_separation_m.map_or(String::new(), num),
                num(c.max_tracking_error_m),
                num(c.min_mean_distance_margin_m),
                num(c.mean_disguise),
                c.bounds.map_or(String::new(), |b| b.violations.to_string()),
            ]);
            w.write_record(&row)?;
        }
    }
    Ok(w.into_inner()?)
}

/// One row per planner, run and interval with its plan time, after the `lead` columns.
pub fn timing_csv(lead: &[&str], groups: &Groups<'_>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(lead.iter().copied().chain(["planner", "run", "interval", "plan_ms"]))?;
    for (values, results) in groups {
        for r in *results {
            for (k, iv) in r.intervals.iter().enumerate() {
                let mut row = values.clone();
                row.extend([
                    r.planner.name().to_string(),
                    r.run.to_string(),
                    k.to_string(),
                    num(iv.plan_time.as_secs_f64() * 1e3),
                ]);
                w.write_record(&row)?;
            }
        }
    }
    Ok(w.into_inner()?)
}

/// A planner's figures across runs.
#[derive(Clone, Debug, Serialize)]
pub struct PlannerSummary {
    /// Planner name.
    pub planner: String,
    /// Runs.
    pub runs: usize,
    /// E across runs.
    pub eavesdropping_ratio: Stat,
    /// D across runs.
    pub mean_disguise: Stat,
    /// (9) across runs.
    pub objective: Stat,
    /// Intervals failing (10)–(12), over all runs (evaluator).
    pub infeasible_intervals: usize,
    /// Intervals flown, over all runs.
    pub intervals: usize,
    /// Runs with at least one infeasible interval.
    pub runs_with_infeasible: usize,
    /// Intervals the planner reported infeasible.
    pub planner_infeasible_intervals: usize,
    /// Intervals proven optimal (complete search).
    pub optimal_intervals: usize,
    /// Largest optimality gap reported (complete search).
    pub max_gap: Option<f64>,
    /// Plan time per interval over all runs, ms.
    pub plan_ms: PlanMs,
    /// The between-slot figures across runs (umbra::continuous).
    pub continuous: ContinuousSummary,
}

/// Between-slot figures across runs.
#[derive(Clone, Debug, Serialize)]
pub struct ContinuousSummary {
    /// `flight` (the flown track) or `segments` ((13)'s segments), for the first run.
    pub source: String,
    /// The fine step, s.
    pub step_s: f64,
    /// The continuous eavesdropping ratio across runs.
    pub eavesdropping_time_ratio: Stat,
    /// The smallest between-slot SNR margin of any run, dB.
    pub min_snr_margin_db: f64,
    /// The smallest between-slot separation of any run, m (`None` for a lone UAV).
    pub min_separation_m: Option<f64>,
    /// Each run's largest tracking error, across runs, m.
    pub max_tracking_error_m: Stat,
    /// Fine samples breaking a bound of (1), over all runs (`None` for segments).
    pub bounds_violations: Option<usize>,
}

/// A [`Summary`] in serialisable form.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Half-width of the 95% CI.
    pub ci95: f64,
    /// Standard deviation.
    pub sd: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl From<Summary> for Stat {
    fn from(s: Summary) -> Self {
        Self { mean: s.mean, ci95: s.ci95, sd: s.sd, min: s.min, max: s.max }
    }
}

/// Plan-time percentiles, ms.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PlanMs {
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
}

impl PlannerSummary {
    /// Summarises the runs of `planner` among `results`.
    pub fn of(planner: PlannerKind, results: &[RunResult]) -> Self {
        let rs: Vec<&RunResult> = results.iter().filter(|r| r.planner == planner).collect();
        let stat = |f: &dyn Fn(&RunResult) -> f64| Stat::from(summarize(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()));
        let ms: Vec<f64> =
            rs.iter().flat_map(|r| r.intervals.iter().map(|i| i.plan_time.as_secs_f64() * 1e3)).collect();
        Self {
            planner: planner.name().to_string(),
            runs: rs.len(),
            eavesdropping_ratio: stat(&|r| r.evaluation.eavesdropping_ratio),
            mean_disguise: stat(&|r| r.evaluation.mean_disguise),
            objective: stat(&|r| r.evaluation.objective),
            infeasible_intervals: rs.iter().map(|r| r.evaluation.infeasible_intervals).sum(),
            intervals: rs.iter().map(|r| r.intervals.len()).sum(),
            runs_with_infeasible: rs.iter().filter(|r| r.evaluation.infeasible_intervals > 0).count(),
            planner_infeasible_intervals: rs.iter().map(|r| r.planner_infeasible()).sum(),
            optimal_intervals: rs
                .iter()
                .map(|r| r.intervals.iter().filter(|i| i.status == PlanStatus::Optimal).count())
                .sum(),
            max_gap: rs
                .iter()
                .flat_map(|r| r.intervals.iter().filter_map(|i| i.search.map(|s| s.gap)))
                .reduce(f64::max),
            plan_ms: PlanMs { median: percentile(&ms, 0.5), p95: percentile(&ms, 0.95), max: percentile(&ms, 1.0) },
            continuous: ContinuousSummary {
                source: rs.first().map_or("", |r| r.continuous.source.word()).to_string(),
                step_s: rs.first().map_or(f64::NAN, |r| r.continuous.step_s),
                eavesdropping_time_ratio: stat(&|r| r.continuous.eavesdropping_time_ratio),
                min_snr_margin_db: rs.iter().map(|r| r.continuous.min_snr_margin_db).fold(f64::INFINITY, f64::min),
                min_separation_m: rs.iter().filter_map(|r| r.continuous.min_separation_m).reduce(f64::min),
                max_tracking_error_m: stat(&|r| r.continuous.max_tracking_error_m),
                bounds_violations: rs
                    .iter()
                    .map(|r| r.continuous.bounds.map(|b| b.violations))
                    .try_fold(0, |acc, v| v.map(|v| acc + v)),
            },
        }
    }
}

/// `0.987 ± 0.004`.
pub fn pm(s: &Stat, digits: usize) -> String {
    format!("{:.*} ± {:.*}", digits, s.mean, digits, s.ci95)
}

/// The Table II-like Markdown table.
pub fn markdown_table(summaries: &[PlannerSummary]) -> String {
    let mut t = String::from(
        "| planner | runs | E (mean ± 95% CI) | D (mean ± 95% CI) | infeasible intervals | plan time per interval, median / p95 |\n|---|---|---|---|---|---|\n",
    );
    for s in summaries {
        t += &format!(
            "| {} | {} | {} | {} | {} of {} (in {} runs) | {:.2} / {:.2} ms |\n",
            s.planner,
            s.runs,
            pm(&s.eavesdropping_ratio, 3),
            pm(&s.mean_disguise, 3),
            s.infeasible_intervals,
            s.intervals,
            s.runs_with_infeasible,
            s.plan_ms.median,
            s.plan_ms.p95
        );
    }
    t
}

/// The between-slot table: continuous E, the slot D beside it, separation and tracking error.
pub fn continuous_table(scenario: &Scenario, summaries: &[PlannerSummary]) -> String {
    let source = summaries.first().map_or("", |s| s.continuous.source.as_str());
    let what = if source == "flight" { "the flown track" } else { "(13)'s straight segments" };
    let mut t = format!(
        "Between slots ({what}, every {} s; d_safe = {} m): continuous E is the share of fine instants at which every node has F_j ≥ C; tracking error is the distance from the planned (13) position at the same instant (mean of each run's maximum ± 95% CI, and the worst).\n\n| planner | continuous E (mean ± 95% CI) | worst continuous E | D (mean ± 95% CI) | min SNR margin | min separation | max tracking error | bound violations |\n|---|---|---|---|---|---|---|---|\n",
        summaries.first().map_or(f64::NAN, |s| s.continuous.step_s),
        scenario.safety.d_safe_m
    );
    for s in summaries {
        let c = &s.continuous;
        t += &format!(
            "| {} | {} | {:.4} | {} | {:.3} dB | {} | {:.2} ± {:.2} m (worst {:.2} m) | {} |\n",
            s.planner,
            pm(&c.eavesdropping_time_ratio, 4),
            c.eavesdropping_time_ratio.min,
            pm(&s.mean_disguise, 3),
            c.min_snr_margin_db,
            c.min_separation_m.map_or("-".to_string(), |d| format!("{d:.1} m")),
            c.max_tracking_error_m.mean,
            c.max_tracking_error_m.ci95,
            c.max_tracking_error_m.max,
            c.bounds_violations.map_or("-".to_string(), |v| v.to_string()),
        );
    }
    t
}

fn sweep_table(param: &str, rows: &[(String, PlannerSummary)]) -> String {
    let mut t = format!(
        "| {param} | planner | E (mean ± 95% CI) | D (mean ± 95% CI) | infeasible intervals | plan time median |\n|---|---|---|---|---|---|\n"
    );
    for (v, s) in rows {
        t += &format!(
            "| {v} | {} | {} | {} | {} of {} | {:.2} ms |\n",
            s.planner,
            pm(&s.eavesdropping_ratio, 3),
            pm(&s.mean_disguise, 3),
            s.infeasible_intervals,
            s.intervals,
            s.plan_ms.median
        );
    }
    t
}
