//! `umbra reproduce`: the paper's experiments ([`umbra::experiment::paper`]) on the shipped
//! scenarios, set beside the paper's published figures (data/paper/huang-savkin-ni-2021.toml),
//! written by [`umbra::format::experiment::paper`] and drawn by [`crate::report::stats`].

use super::compare::experiment_error;
use super::out_dir;
use crate::input::bad;
use crate::output::Staged;
use crate::progress::Stages;
use crate::report::{self, stats};
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use umbra::experiment::paper::{self, Section, Settings};
use umbra::format::experiment::paper as files;
use umbra_plot::Rendered;

/// Which experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Experiment {
    /// Table II: E and D of the three methods on Cases 1–6.
    Table2,
    /// Table III: plan time per interval as L, N and M vary.
    Table3,
    /// Table IV: operation counts of combination evaluation and tree growth.
    Table4,
    /// Fig. 3: the disguise metric of three movement patterns.
    Fig3,
    /// Fig. 12: mean disguise against C, N and M.
    Fig12,
    /// Everything above.
    All,
}

/// Options of `reproduce`.
#[derive(Args, Clone, Debug)]
pub struct ReproduceArgs {
    /// The experiment.
    #[arg(value_enum)]
    pub what: Experiment,
    /// Runs per planner and point (the paper uses 100).
    #[arg(long, default_value_t = 100)]
    pub runs: usize,
    /// Runs of `complete` (expensive; its plan depends on the run only through its warm start).
    #[arg(long, default_value_t = 2)]
    pub complete_runs: usize,
    /// Search nodes per interval for `complete`.
    #[arg(long, default_value_t = 1_000_000)]
    pub budget_nodes: u64,
    /// Search nodes per interval for `complete-certified` in Table II (every case; it flies
    /// `--runs` runs, warm-started from `rrt`).
    #[arg(long, default_value_t = 200_000)]
    pub certified_budget_nodes: u64,
    /// Runs per point of Table III (timing; run one after another, so they do not compete).
    #[arg(long, default_value_t = 3)]
    pub timing_runs: usize,
    /// Parallel workers (default: all cores). Results other than timings do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory [default: out/reproduce].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl Experiment {
    /// The library's experiments this names.
    fn experiments(self) -> Vec<paper::Experiment> {
        match self {
            Experiment::Table2 => vec![paper::Experiment::Table2],
            Experiment::Table3 => vec![paper::Experiment::Table3],
            Experiment::Table4 => vec![paper::Experiment::Table4],
            Experiment::Fig3 => vec![paper::Experiment::Fig3],
            Experiment::Fig12 => vec![paper::Experiment::Fig12],
            Experiment::All => paper::Experiment::ALL.to_vec(),
        }
    }
}

/// An experiment's figures.
fn figures(section: &Section, settings: &Settings) -> Result<Vec<Rendered>> {
    Ok(match section {
        Section::Table2(t) => vec![stats::table2_figure(t)?],
        Section::Table3(t) => vec![stats::table3_figure(t)?],
        Section::Fig12(f) => stats::fig12_figures(f, settings.runs)?,
        Section::Table4(_) | Section::Fig3(_) => vec![],
    })
}

/// `umbra reproduce`.
pub fn reproduce(args: &ReproduceArgs) -> Result<()> {
    let settings = Settings {
        runs: args.runs,
        complete_runs: args.complete_runs,
        timing_runs: args.timing_runs,
        budget_nodes: args.budget_nodes,
        certified_budget_nodes: args.certified_budget_nodes,
        jobs: args.jobs,
        ..Settings::default()
    };
    if args.runs == 0 || args.timing_runs == 0 || args.complete_runs == 0 {
        return Err(bad("--runs, --complete-runs and --timing-runs must be at least 1"));
    }
    if settings.check().is_err() {
        let max = umbra::experiment::MAX_RUNS;
        return Err(bad(format!("--runs, --complete-runs and --timing-runs must be at most {max}")));
    }
    let out = out_dir(&args.out, "reproduce");
    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let what = format!("{:?}", args.what).to_lowercase();
    let mut md = files::header(&what, &settings, &super::machine());
    let (mut csv_names, mut all_figures) = (Vec::new(), Vec::new());
    for w in args.what.experiments() {
        let section = paper::reproduce(w, &settings, &Stages::default()).map_err(experiment_error)?;
        let (csv_name, csv) = files::section_csv(&section)?;
        staged.write(csv_name, &csv)?;
        csv_names.push(csv_name);
        md += &files::section_markdown(&section, &settings);
        for f in figures(&section, &settings)? {
            md += &format!("\n![{}](figures/{}.svg)\n", f.name, f.name);
            all_figures.push(f);
        }
        md += "\n";
    }
    md += files::DIFFERENCES;
    staged.write("reproduce.md", &md)?;
    let page =
        report::write_stats_page(&staged, "Umbra beside Huang, Savkin & Ni (2021)", &md, &all_figures, None, &[])?;
    let out = staged.commit()?;
    outln!("{md}");
    outln!("wrote {}/reproduce.md, {}, {page}", out.display(), csv_names.join(", "));
    Ok(())
}
