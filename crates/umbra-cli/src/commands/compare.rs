//! `umbra compare` (several planners, many runs, one scenario) and `umbra sweep` (the same
//! for each value of one parameter): [`umbra::experiment::comparison`] and
//! [`umbra::experiment::Sweep`], their files written by [`umbra::format::experiment`].

use super::{ScenarioArgs, machine, out_dir, planner_list};
use crate::input::bad;
use crate::output::Staged;
use crate::progress::Stages;
use crate::report::{self, command_line};
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use umbra::experiment::{
    self, Comparison, ExperimentError, Param, PlannerFactory, RunResult, Shard, Sweep, SweepError,
};
use umbra::format::experiment::markdown::{
    compare_markdown, continuous_table, paired_table, point_file, summary_table, sweep_markdown, sweep_table,
};
use umbra::format::experiment::{SWEEP_LEAD, continuous_csv, runs_csv, timing_csv};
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

/// Maps an experiment's error to the CLI's kinds: bad input (exit 2) for planners, runs and
/// workers.
pub fn experiment_error(e: ExperimentError) -> anyhow::Error {
    match e {
        ExperimentError::NoPlanners
        | ExperimentError::DuplicatePlanner { .. }
        | ExperimentError::UnknownPlanner { .. }
        | ExperimentError::RepeatedPlanner { .. } => bad(format!("--planners: {e}")),
        ExperimentError::Runs { .. } => bad(format!("--runs: {e}")),
        ExperimentError::Jobs => bad(format!("--jobs: {e}")),
        ExperimentError::Scenario(_) => bad(e.to_string()),
        other => anyhow::Error::new(other),
    }
}

/// Checks the runs and `--shard`, then runs `f` (the experiment, with the shard) on `--jobs`
/// workers; returns its result and where it ran.
fn run_sharded<T: Send>(
    factories: &[PlannerFactory],
    args: &CompareArgs,
    f: impl FnOnce(Shard) -> Result<T, ExperimentError> + Send,
) -> Result<(T, Setting, Shard)> {
    experiment::check_experiment(factories, args.runs).map_err(experiment_error)?;
    let shard = super::shard::resolve(args.shard.as_deref(), args.runs)?;
    let (r, threads) =
        experiment::on_threads(args.jobs, || (f(shard), rayon::current_num_threads())).map_err(experiment_error)?;
    Ok((r.map_err(experiment_error)?, Setting { jobs: args.jobs, threads, machine: machine() }, shard))
}

fn factories(planners: &[PlannerKind]) -> Vec<PlannerFactory> {
    planners.iter().map(|&k| k.into()).collect()
}

/// `umbra compare`.
pub fn compare(path: &Path, args: &CompareArgs) -> Result<()> {
    let scenario = args.scenario.load_in_process(Some(path))?;
    let planners = planner_list(&args.planners, "--planners")?;
    let out = out_dir(&args.out, &format!("compare-{}", scenario.name));
    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let factories = factories(&planners);
    let (c, setting, shard): (Comparison, _, _) = run_sharded(&factories, args, |shard| {
        experiment::comparison(&scenario, &factories, args.runs, shard, &Stages::default())
    })?;
    let names: Vec<&str> = planners.iter().map(|p| p.name()).collect();

    let groups = [(vec![], c.results.as_slice())];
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
        "planners": c.summaries,
        "paired": c.paired,
    });
    staged.write("compare.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let md = compare_markdown(&scenario, args.runs, &c, &setting.line(), &command_line());
    staged.write("compare.md", &md)?;
    staged.write("scenario.toml", scenario.to_toml_string())?;
    if args.shard.is_some() {
        let manifest = ShardManifest::new("compare", &scenario.name, &names, args.runs, shard);
        staged.write("shard.json", manifest.to_json()?)?;
    }
    let mut page = None;
    if args.report {
        let figures = report::stats::compare_figures(&scenario, &c.summaries, &c.results)?;
        let extra = report::example_track(&scenario, &c.results)?;
        let title = format!("Umbra compare: {}", scenario.name);
        page = Some(report::write_stats_page(&staged, &title, &md, &figures, Some(&scenario), &extra)?);
    }
    let out = staged.commit()?;
    outln!("{}", summary_table(&c.summaries));
    outln!("{}", paired_table(&c.paired));
    outln!("{}", continuous_table(&scenario, &c.summaries));
    outln!(
        "wrote {}/{{compare.csv, continuous.csv, timing.csv, compare.json, compare.md, scenario.toml}}",
        out.display()
    );
    if let Some(page) = page {
        outln!("wrote {}/{page}", out.display());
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

/// A sweep's error as the CLI reports it: the values and `--set`-like keys are bad input.
fn sweep_error(e: SweepError) -> anyhow::Error {
    match e {
        SweepError::Values(m) => bad(format!("--values: {m}")),
        SweepError::Key { kv, key, error } if error.key == key => bad(format!("--set {kv}: {}", error.message)),
        SweepError::Key { error, .. } => bad(format!("after --set: key `{}`: {}", error.key, error.message)),
        SweepError::Experiment(e) => experiment_error(e),
        other => bad(other.to_string()),
    }
}

/// `umbra sweep`.
pub fn sweep(path: &Path, args: &SweepArgs) -> Result<()> {
    let base = args.compare.scenario.load_in_process(Some(path))?;
    let planners = planner_list(&args.compare.planners, "--planners")?;
    let values = experiment::sweep_values(&args.values).map_err(sweep_error)?;
    let sweep = Sweep::new(&base, Param::parse(&args.param), &values).map_err(sweep_error)?;
    let out = out_dir(&args.compare.out, &format!("sweep-{}-{}", base.name, args.param.replace(['.', '[', ']'], "_")));
    let names: Vec<&str> = planners.iter().map(|p| p.name()).collect();

    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let factories = factories(&planners);
    let runs = args.compare.runs;
    let (points, setting, shard) =
        run_sharded(&factories, &args.compare, |shard| sweep.run(&factories, runs, shard, &Stages::default()))?;
    let json_points: Vec<serde_json::Value> = points
        .iter()
        .map(|p| {
            serde_json::json!({
                "value": p.value,
                "scenario": format!("points/{}.toml", point_file(&p.value)),
                "planners": p.comparison.summaries,
                "paired": p.comparison.paired,
            })
        })
        .collect();

    let groups: Vec<(Vec<String>, &[RunResult])> =
        points.iter().map(|p| (vec![args.param.clone(), p.value.clone()], p.comparison.results.as_slice())).collect();
    staged.write("sweep.csv", runs_csv(&SWEEP_LEAD, &groups)?)?;
    staged.write("continuous.csv", continuous_csv(&SWEEP_LEAD, &groups)?)?;
    staged.write("timing.csv", timing_csv(&SWEEP_LEAD, &groups)?)?;
    let json = serde_json::json!({
        "scenario": base.name,
        "param": args.param,
        "seed": base.mission.seed,
        "runs": runs,
        "setting": setting,
        "points": json_points,
    });
    staged.write("sweep.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let md = sweep_markdown(&args.param, &base, runs, &points, &setting.line(), &command_line());
    staged.write("sweep.md", &md)?;
    staged.write("scenario.toml", base.to_toml_string())?;
    for p in &points {
        staged.write(&format!("points/{}.toml", point_file(&p.value)), p.scenario.to_toml_string())?;
    }
    if args.compare.shard.is_some() {
        let mut manifest = ShardManifest::new("sweep", &base.name, &names, runs, shard);
        manifest.param = Some(args.param.clone());
        manifest.values = values.clone();
        manifest.files = values.iter().map(|v| format!("points/{}.toml", point_file(v))).collect();
        staged.write("shard.json", manifest.to_json()?)?;
    }
    let mut page = None;
    if args.compare.report {
        let figures = report::stats::sweep_figures(&sweep.param, &base.name, &points)?;
        let title = format!("Umbra sweep: {} on {}", args.param, base.name);
        page = Some(report::write_stats_page(&staged, &title, &md, &figures, Some(&base), &[])?);
    }
    let out = staged.commit()?;
    outln!("{}", sweep_table(&args.param, &points));
    outln!(
        "wrote {}/{{sweep.csv, continuous.csv, timing.csv, sweep.json, sweep.md, scenario.toml, points/}}",
        out.display()
    );
    if let Some(page) = page {
        outln!("wrote {}/{page}", out.display());
    }
    Ok(())
}
