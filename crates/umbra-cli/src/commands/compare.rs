//! `umbra compare` (several planners, many runs, one scenario) and `umbra sweep` (the same
//! for each value of one parameter).

use super::{ScenarioArgs, machine, out_dir, planner_list, with_threads};
use crate::input::{bad, set_keys};
use crate::output::Staged;
use crate::progress::Progress;
use anyhow::Result;
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use umbra::Scenario;
use umbra::experiment::{
    self, ExperimentError, PairedDifference, PlannerFactory, PlannerSummary, RunResult, Summary, paired_difference,
};
use umbra::format::experiment::{continuous_csv, runs_csv, timing_csv};
use umbra::format::shard::ShardManifest;
use umbra::scenario::PlannerKind;

/// Options of `compare` and `sweep`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    /// Planners, comma-separated, each at most once.
    #[arg(long, default_value = "rrt,rrt-paper,random", help = super::planners_help())]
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
    /// Run only the K-th of N disjoint slices of the runs (`K/N`, from 1), or `auto` from
    /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT; `umbra merge` combines the shards.
    #[arg(long, value_name = "K/N|auto")]
    pub shard: Option<String>,
}

/// Where an experiment ran: workers asked for, threads used, the machine.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Setting {
    /// `--jobs` as given (`None`: all cores).
    pub jobs: Option<usize>,
    /// Worker threads actually used.
    pub threads: usize,
    /// CPU, cores, OS.
    pub machine: String,
}

impl Setting {
    /// One Markdown line.
    pub fn line(&self) -> String {
        format!(
            "Ran on {} with {} worker thread(s) (`--jobs {}`); figures other than plan times do not depend on either.",
            self.machine,
            self.threads,
            self.jobs.map_or("all cores".to_string(), |j| j.to_string())
        )
    }
}

/// Maps an experiment's error to the CLI's kinds: bad input (exit 2) for planners and runs.
pub fn experiment_error(e: ExperimentError) -> anyhow::Error {
    match e {
        ExperimentError::NoPlanners | ExperimentError::DuplicatePlanner { .. } => bad(format!("--planners: {e}")),
        ExperimentError::Runs { .. } => bad(format!("--runs: {e}")),
        ExperimentError::Scenario(_) => bad(e.to_string()),
        other => anyhow::Error::new(other),
    }
}

/// Runs the experiment of `args` on `scenario` with a progress report.
pub fn run_experiment(
    scenario: &Scenario,
    planners: &[PlannerKind],
    args: &CompareArgs,
    label: &str,
) -> Result<(Vec<RunResult>, Setting)> {
    let factories: Vec<PlannerFactory> = planners.iter().map(|&k| k.into()).collect();
    experiment::check_experiment(&factories, args.runs).map_err(experiment_error)?;
    let shard = super::shard::resolve(args.shard.as_deref(), args.runs)?;
    let progress = Progress::new(label, planners.len() * shard.runs(args.runs).len());
    let (results, threads) = with_threads(args.jobs, "--jobs", || {
        (experiment::compare_runs(scenario, &factories, args.runs, shard, &progress), rayon::current_num_threads())
    })?;
    progress.finish();
    Ok((results.map_err(experiment_error)?, Setting { jobs: args.jobs, threads, machine: machine() }))
}

/// Paired differences of E and D between the first planner and each other one (runs of the
/// same index share their seed).
pub fn paired(planners: &[PlannerKind], results: &[RunResult]) -> Vec<PairedDifference> {
    let Some((base, rest)) = planners.split_first() else { return Vec::new() };
    let mut out = Vec::new();
    for other in rest {
        out.extend(paired_difference(results, base.name(), other.name(), "E", |r| r.evaluation.eavesdropping_ratio));
        out.extend(paired_difference(results, base.name(), other.name(), "D", |r| r.evaluation.mean_disguise));
    }
    out
}

/// The paired-difference table.
pub fn paired_table(diffs: &[PairedDifference]) -> String {
    if diffs.is_empty() {
        return String::new();
    }
    let mut t = String::from(
        "Paired by run (run r of every planner uses seed scenario seed + r): the mean of b − a over runs with its 95% CI; an interval that excludes 0 means the planners differ at the 5% level.\n\n| metric | a | b | runs | mean b − a (95% CI) | differs |\n|---|---|---|---|---|---|\n",
    );
    for d in diffs {
        let differs = match d.difference.ci95 {
            Some(c) if d.difference.mean - c > 0.0 => "b > a",
            Some(c) if d.difference.mean + c < 0.0 => "b < a",
            Some(_) => "no",
            None => "–",
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {differs} |",
            d.metric,
            d.a,
            d.b,
            d.difference.n,
            pm(&d.difference, 4)
        );
    }
    t
}

/// `umbra compare`.
pub fn compare(path: &Path, args: &CompareArgs) -> Result<()> {
    let scenario = args.scenario.load_in_process(Some(path))?;
    let planners = planner_list(&args.planners, "--planners")?;
    let out = out_dir(&args.out, &format!("compare-{}", scenario.name));
    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let (results, setting) = run_experiment(&scenario, &planners, args, &format!("compare {}", scenario.name))?;
    let names: Vec<&str> = planners.iter().map(|p| p.name()).collect();
    let summaries = PlannerSummary::all(&names, &results);
    let diffs = paired(&planners, &results);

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
        "setting": setting,
        "planners": summaries,
        "paired": diffs,
    });
    staged.write("compare.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let table = markdown_table(&summaries);
    let between = continuous_table(&scenario, &summaries);
    let md = format!(
        "# {} — {} runs per planner\n\nSeeds {}..{} (scenario seed + run). E and D are means with 95% confidence intervals (Student's t) across runs (– where fewer than 2 runs leave it undefined); infeasible intervals are counted by the evaluator over all runs. {}\n\nRegenerate with `{}`.\n\n{table}\n{}\n{between}",
        scenario.name,
        args.runs,
        scenario.mission.seed,
        experiment::run_seed(scenario.mission.seed, args.runs - 1),
        setting.line(),
        crate::report::command_line(),
        paired_table(&diffs),
    );
    staged.write("compare.md", &md)?;
    staged.write("scenario.toml", scenario.to_toml_string())?;
    if args.shard.is_some() {
        let shard = super::shard::resolve(args.shard.as_deref(), args.runs)?;
        let manifest = ShardManifest::new("compare", &scenario.name, &names, args.runs, shard);
        staged.write("shard.json", manifest.to_json()?)?;
    }
    if args.report {
        let figures = crate::report::stats::compare_figures(&scenario, &summaries, &results)?;
        let extra = crate::report::example_track(&scenario, &results)?;
        crate::report::write_stats_page(
            &staged,
            &format!("Umbra compare: {}", scenario.name),
            &md,
            &figures,
            Some(&scenario),
            &extra,
        )?;
    }
    let out = staged.commit()?;
    outln!("{table}");
    outln!("{}", paired_table(&diffs));
    outln!("{between}");
    outln!(
        "wrote {}/{{compare.csv, continuous.csv, timing.csv, compare.json, compare.md, scenario.toml}}",
        out.display()
    );
    if args.report {
        outln!(
            "wrote {}/report.html and figures/{{compare_metrics, plan_times, disguise_cdf, example_tracks}}.{{svg, png}}",
            out.display()
        );
    }
    Ok(())
}

/// Options of `sweep`.
#[derive(Args, Clone, Debug)]
pub struct SweepArgs {
    /// The parameter to vary: a scenario key such as `eavesdropping.threshold_db` or
    /// `planner.samples`, or `uavs` (the scenario's own UAVs first, then the generator's
    /// roster) or `nodes` (the scenario's own nodes first, then Case 5's layout, extended; see
    /// `umbra::experiment::generate`).
    #[arg(long)]
    pub param: String,
    /// Its values, comma-separated, e.g. `1,2,3,4,5,6` (numbers are sorted; each at most once).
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
            .filter(|&v| (1..=umbra::scenario::limits::MAX_UAVS).contains(&v))
            .ok_or_else(|| bad(format!("--values: `{value}` is not a count from 1 to 10000 for `{param}`")))
    };
    match param {
        "uavs" => {
            experiment::generate::variant(base, Some(count()?), None).map_err(|e| bad(format!("uavs = {value}: {e}")))
        }
        "nodes" => {
            experiment::generate::variant(base, None, Some(count()?)).map_err(|e| bad(format!("nodes = {value}: {e}")))
        }
        key => set_keys(base, &[format!("{key}={value}")]),
    }
}

/// The values of `--values`, in increasing order when they are all numbers (as typed
/// otherwise); a value given twice is an error.
pub fn sweep_values(values: &str) -> Result<Vec<String>> {
    let mut v: Vec<String> = values.split(',').map(str::trim).filter(|v| !v.is_empty()).map(String::from).collect();
    if v.is_empty() {
        return Err(bad("--values: give at least one value"));
    }
    if let Some(nums) = v.iter().map(|x| x.parse::<f64>().ok().filter(|f| f.is_finite())).collect::<Option<Vec<f64>>>()
    {
        let mut paired: Vec<(f64, String)> = nums.into_iter().zip(v).collect();
        paired.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = paired.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(bad(format!("--values: `{}` and `{}` are the same value", w[0].1, w[1].1)));
        }
        v = paired.into_iter().map(|p| p.1).collect();
    } else if let Some((k, x)) = v.iter().enumerate().find(|(k, x)| v[..*k].contains(x)) {
        let _ = k;
        return Err(bad(format!("--values: `{x}` is given twice")));
    }
    Ok(v)
}

/// `umbra sweep`.
pub fn sweep(path: &Path, args: &SweepArgs) -> Result<()> {
    let base = args.compare.scenario.load_in_process(Some(path))?;
    let planners = planner_list(&args.compare.planners, "--planners")?;
    let values = sweep_values(&args.values)?;
    let points = values.iter().map(|v| sweep_point(&base, &args.param, v)).collect::<Result<Vec<_>>>()?;
    let out = out_dir(&args.compare.out, &format!("sweep-{}-{}", base.name, args.param.replace(['.', '[', ']'], "_")));
    let names: Vec<&str> = planners.iter().map(|p| p.name()).collect();

    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let mut rows = Vec::new();
    let mut all_results = Vec::new();
    let mut json_points = Vec::new();
    let mut setting = None;
    for (value, scenario) in values.iter().zip(&points) {
        let (results, s) =
            run_experiment(scenario, &planners, &args.compare, &format!("sweep {} = {value}", args.param))?;
        setting.get_or_insert(s);
        let summaries = PlannerSummary::all(&names, &results);
        for s in &summaries {
            rows.push((value.to_string(), s.clone()));
        }
        json_points.push(serde_json::json!({
            "value": value,
            "scenario": format!("points/{}.toml", point_file(value)),
            "planners": summaries,
            "paired": paired(&planners, &results),
        }));
        all_results.push((value.to_string(), results));
    }
    let setting = setting.expect("at least one value");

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
        "setting": setting,
        "points": json_points,
    });
    staged.write("sweep.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let table = sweep_table(&args.param, &rows);
    let md = format!(
        "# Sweep of `{}` on {} — {} runs per point\n\n{} Each point's scenario, exactly as flown, is in `points/`.\n\nRegenerate with `{}`.\n\n{table}",
        args.param,
        base.name,
        args.compare.runs,
        setting.line(),
        crate::report::command_line()
    );
    staged.write("sweep.md", &md)?;
    staged.write("scenario.toml", base.to_toml_string())?;
    for (value, scenario) in values.iter().zip(&points) {
        staged.write(&format!("points/{}.toml", point_file(value)), scenario.to_toml_string())?;
    }
    if args.compare.shard.is_some() {
        let shard = super::shard::resolve(args.compare.shard.as_deref(), args.compare.runs)?;
        let mut manifest = ShardManifest::new("sweep", &base.name, &names, args.compare.runs, shard);
        manifest.param = Some(args.param.clone());
        manifest.values = values.clone();
        manifest.files = values.iter().map(|v| format!("points/{}.toml", point_file(v))).collect();
        staged.write("shard.json", manifest.to_json()?)?;
    }
    if args.compare.report {
        let figures = crate::report::stats::sweep_figures(&args.param, &base.name, &rows)?;
        crate::report::write_stats_page(
            &staged,
            &format!("Umbra sweep: {} on {}", args.param, base.name),
            &md,
            &figures,
            Some(&base),
            &[],
        )?;
    }
    let out = staged.commit()?;
    outln!("{table}");
    outln!(
        "wrote {}/{{sweep.csv, continuous.csv, timing.csv, sweep.json, sweep.md, scenario.toml, points/}}",
        out.display()
    );
    if args.compare.report {
        outln!("wrote {}/report.html and figures/sweep.{{svg, png}}", out.display());
    }
    Ok(())
}

/// A file stem for a sweep value (`3.5` → `3.5`, `[0.0, 1.0]` → `_0.0__1.0_`).
fn point_file(value: &str) -> String {
    value.chars().map(|c| if c.is_ascii_alphanumeric() || "-.".contains(c) { c } else { '_' }).collect()
}

/// `0.987 ± 0.004`, or `0.987 ± –` when the interval is undefined (fewer than 2 runs).
pub fn pm(s: &Summary, digits: usize) -> String {
    match s.ci95 {
        Some(c) => format!("{:.*} ± {:.*}", digits, s.mean, digits, c),
        None => format!("{:.*} ± –", digits, s.mean),
    }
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
            c.max_tracking_error_m.ci95.unwrap_or(f64::NAN),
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
