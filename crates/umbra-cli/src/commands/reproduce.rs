//! `umbra reproduce`: the paper's experiments on the shipped scenarios, set beside the
//! paper's published figures (data/paper/huang-savkin-ni-2021.toml).

use super::compare::{experiment_error, pm};
use super::{out_dir, with_threads};
use crate::input::bad;
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::{self, stats};
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::fmt::Write as _;
use std::path::PathBuf;
use umbra::Scenario;
use umbra::experiment::paper::{PaperMethod, Published as PaperData};
use umbra::experiment::{self, PlannerFactory, PlannerSummary, Summary, fig3, paper, percentile, summarize};
use umbra::plan::PlanStatus;
use umbra::rng::{Purpose, Streams};
use umbra::scenario::PlannerKind;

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

/// A section of reproduce.md and the CSV file that holds its numbers.
struct Section {
    markdown: String,
    csv_name: &'static str,
    csv: Vec<u8>,
    /// Figures of the section (report::stats), written under figures/.
    figures: Vec<report::plot::Rendered>,
}

/// "1.23" or "–" for NaN (a figure the paper leaves blank).
fn paper_num(x: f64, digits: usize) -> String {
    if x.is_nan() { "–".into() } else { format!("{x:.digits$}") }
}

fn case_scenarios() -> Result<Vec<Scenario>> {
    umbra::scenarios::PAPER_CASES
        .iter()
        .map(|(stem, text)| Scenario::from_toml_str(text).map_err(|e| anyhow::anyhow!("shipped {stem}: {e}")))
        .collect()
}

/// `umbra reproduce`.
pub fn reproduce(args: &ReproduceArgs) -> Result<()> {
    if args.runs == 0 || args.timing_runs == 0 || args.complete_runs == 0 {
        return Err(bad("--runs, --complete-runs and --timing-runs must be at least 1"));
    }
    if args.runs > experiment::MAX_RUNS
        || args.timing_runs > experiment::MAX_RUNS
        || args.complete_runs > experiment::MAX_RUNS
    {
        return Err(bad(format!("--runs, --complete-runs and --timing-runs must be at most {}", experiment::MAX_RUNS)));
    }
    let paper = paper::published();
    let out = out_dir(&args.out, "reproduce");
    let which: Vec<Experiment> = if args.what == Experiment::All {
        vec![Experiment::Table2, Experiment::Table3, Experiment::Table4, Experiment::Fig3, Experiment::Fig12]
    } else {
        vec![args.what]
    };
    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let mut sections = Vec::new();
    for w in which {
        sections.push(match w {
            Experiment::Table2 => table2(args, &paper)?,
            Experiment::Table3 => table3(args, &paper)?,
            Experiment::Table4 => table4(&paper)?,
            Experiment::Fig3 => fig3_section(args, &paper)?,
            Experiment::Fig12 => fig12(args, &paper)?,
            Experiment::All => unreachable!("expanded above"),
        });
    }
    let mut md = format!(
        "# Umbra beside Huang, Savkin & Ni (2021)\n\nPaper figures: {}, transcribed in `data/paper/huang-savkin-ni-2021.toml`. \
         Umbra's: this run, on {}.\n\nRegenerate with `umbra reproduce {} --runs {} --complete-runs {} --timing-runs {} --budget-nodes {} --certified-budget-nodes {}`. \
         Run r of a planner uses seed (scenario seed + r). Numbers are also in the CSV files beside this report.\n\n",
        paper.source,
        super::machine(),
        format!("{:?}", args.what).to_lowercase(),
        args.runs,
        args.complete_runs,
        args.timing_runs,
        args.budget_nodes,
        args.certified_budget_nodes
    );
    for s in &sections {
        md += &s.markdown;
        for f in &s.figures {
            md += &format!("\n![{}](figures/{}.svg)\n", f.name, f.name);
        }
        md += "\n";
    }
    md += DIFFERENCES;
    for s in &sections {
        staged.write(s.csv_name, &s.csv)?;
    }
    staged.write("reproduce.md", &md)?;
    let figures: Vec<report::plot::Rendered> = sections.iter().flat_map(|s| s.figures.iter().cloned()).collect();
    report::write_stats_page(&staged, "Umbra beside Huang, Savkin & Ni (2021)", &md, &figures, None, &[])?;
    let out = staged.commit()?;
    outln!("{md}");
    outln!(
        "wrote {}/reproduce.md, report.html, {} and figures/{{{}}}.{{svg, png}}",
        out.display(),
        sections.iter().map(|s| s.csv_name).collect::<Vec<_>>().join(", "),
        figures.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

const DIFFERENCES: &str = "## Differences from the paper's setting

- **Layouts and start states.** The paper gives speeds and D_i but no positions; Umbra's layouts are in the README. Case 6's UAVs 4 and 5 are Umbra's.
- **Channel.** The paper gives no path-loss exponent, reference gain or Ω; Umbra uses a = 2, G0 = −40 dB, Ω = 1 (README: with a = 2.4 Case 1 is infeasible).
- **Normalisation of D.** The paper's D (1.45–2.6) is on a scale it does not define; Umbra reports the plain mean of (7) with η = 10, which is about 15–18 for these speeds. Compare ratios between methods, not absolute values.
- **Simulation.** The paper flies its plans in CoppeliaSim with embedded controllers; Umbra flies (13) exactly (ideal execution).
- **Complete search.** The paper's complete search is exhaustive; Umbra's is an exact branch-and-bound with a node budget per interval, which proves the optimum where it can and otherwise reports the best plan found and its gap.
- **Timing.** The paper's times are MATLAB on an i7-7500U; Umbra's are Rust on the machine named above.
- **Sweeps over N and M** use Umbra's deterministic generator (`umbra::experiment::generate`): N takes the first N UAVs of Case 6's roster (then a spiral), M the first M of Case 5's nodes extended by (0, −650), (−500, 650), (500, −650).
";

/// Runs `compare` on one scenario with a progress line.
fn runs(
    scenario: &Scenario,
    planners: &[PlannerKind],
    n: usize,
    jobs: Option<usize>,
    label: &str,
) -> Result<Vec<experiment::RunResult>> {
    let factories: Vec<PlannerFactory> = planners.iter().map(|&k| k.into()).collect();
    let progress = Progress::new(label, planners.len() * n);
    let r = with_threads(jobs, "--jobs", || experiment::compare(scenario, &factories, n, &progress))?;
    progress.finish();
    r.map_err(experiment_error)
}

fn with_budget(mut s: Scenario, args: &ReproduceArgs) -> Scenario {
    s.planner.budget_nodes = args.budget_nodes;
    s
}

fn table2(args: &ReproduceArgs, paper: &PaperData) -> Result<Section> {
    let p = &paper.table2;
    let mut md = String::from(
        "## Table II — eavesdropping E and disguise D\n\nE and D are means ± 95% CI across runs (– where fewer than 2 runs leave the interval undefined). \
         `complete` is exact branch-and-bound within its node budget: *proven* counts the intervals whose optimum it proved, *gap* is the largest bound − objective.\n\n\
         The last Umbra columns are not in the paper: `rrt`, Umbra's recursively feasible planner; `random-walk`, random flight as the paper's reference [17] states it \
         (a uniformly random heading each slot, not bound by the turn rate, so the evaluator counts its turns as dynamics violations); and `complete-certified`, \
         `complete`'s exact search constrained to end on `rrt`'s certified loiter circles, warm-started from `rrt`, within its own node budget (same on every case), \
         flown as many runs as the fast planners. *D(rrt) ÷ D* divides `rrt`'s D by each Umbra planner's. The paper reports no interval counts: its infeasible-interval cells \
         are what its E implies (E = 1: no interval broke (10); E < 1: at least one did; – where it gives no E).\n\n\
         | case | metric | rrt-paper | random | complete | paper: proposed | paper: random | paper: complete | Umbra rrt | Umbra random-walk | Umbra complete-certified |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "case",
        "planner",
        "runs",
        "e_mean",
        "e_ci95",
        "d_mean",
        "d_ci95",
        "infeasible_intervals",
        "intervals",
        "optimal_intervals",
        "max_gap",
        "paper_e",
        "paper_d",
        "rrt_d_ratio",
    ])?;
    let mut t2_points = Vec::new();
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    for (k, case) in case_scenarios()?.into_iter().enumerate() {
        let number = k + 1;
        let case = with_budget(case, args);
        let fast = runs(
            &case,
            &[PlannerKind::RrtPaper, PlannerKind::Random, PlannerKind::Rrt, PlannerKind::RandomWalk],
            args.runs,
            args.jobs,
            &format!("table2 {}", case.name),
        )?;
        let slow = runs(
            &case,
            &[PlannerKind::Complete],
            args.complete_runs,
            args.jobs,
            &format!("table2 {} complete", case.name),
        )?;
        let mut certified_case = case.clone();
        certified_case.planner.budget_nodes = args.certified_budget_nodes;
        let certified = runs(
            &certified_case,
            &[PlannerKind::CompleteCertified],
            args.runs,
            args.jobs,
            &format!("table2 {} complete-certified", case.name),
        )?;
        // Columns: the paper's three methods in its order, then rrt, random-walk and
        // complete-certified.
        let sums: Vec<PlannerSummary> = PaperMethod::ALL
            .iter()
            .map(|m| m.planner())
            .chain([PlannerKind::Rrt, PlannerKind::RandomWalk, PlannerKind::CompleteCertified])
            .map(|kind| {
                let results = match kind {
                    PlannerKind::Complete => &slow,
                    PlannerKind::CompleteCertified => &certified,
                    _ => &fast,
                };
                PlannerSummary::of(kind.name(), results)
            })
            .collect();
        let rrt_d = sums[3].mean_disguise.mean;
        let published: Vec<(f64, f64)> = PaperMethod::ALL.iter().map(|m| p.of(*m, number)).collect();
        for (s, paper) in sums.iter().zip(published.iter().copied().chain(std::iter::repeat((f64::NAN, f64::NAN)))) {
            t2_points.push(stats::Table2Point {
                case: number,
                planner: s.planner.clone(),
                e: stats::mean_ci(&s.eavesdropping_ratio),
                d: stats::mean_ci(&s.mean_disguise),
                paper,
            });
            w.write_record([
                number.to_string(),
                s.planner.clone(),
                s.runs.to_string(),
                s.eavesdropping_ratio.mean.to_string(),
                opt(s.eavesdropping_ratio.ci95),
                s.mean_disguise.mean.to_string(),
                opt(s.mean_disguise.ci95),
                s.infeasible_intervals.to_string(),
                s.intervals.to_string(),
                s.optimal_intervals.to_string(),
                opt(s.max_gap),
                // Empty where the paper gives no figure (and for Umbra's own planners).
                opt(Some(paper.0).filter(|v| v.is_finite())),
                opt(Some(paper.1).filter(|v| v.is_finite())),
                (rrt_d / s.mean_disguise.mean).to_string(),
            ])?;
        }
        let cell = |s: &Summary| pm(s, 3);
        let complete_note = format!(
            " ({} runs; proven {}/{}; gap ≤ {})",
            sums[2].runs,
            sums[2].optimal_intervals,
            sums[2].intervals,
            sums[2].max_gap.map_or("–".into(), |g| format!("{g:.3}"))
        );
        let certified_note = format!(
            " ({} runs, {} nodes; proven {}/{}; gap ≤ {})",
            sums[5].runs,
            args.certified_budget_nodes,
            sums[5].optimal_intervals,
            sums[5].intervals,
            sums[5].max_gap.map_or("–".into(), |g| format!("{g:.3}"))
        );
        let [pp, pr, pc] = [published[0], published[1], published[2]];
        let _ = writeln!(
            md,
            "| {number} | E | {} | {} | {}{} | {} | {} | {} | {} | {} | {}{} |",
            cell(&sums[0].eavesdropping_ratio),
            cell(&sums[1].eavesdropping_ratio),
            cell(&sums[2].eavesdropping_ratio),
            complete_note,
            paper_num(pp.0, 2),
            paper_num(pr.0, 2),
            paper_num(pc.0, 2),
            cell(&sums[3].eavesdropping_ratio),
            cell(&sums[4].eavesdropping_ratio),
            cell(&sums[5].eavesdropping_ratio),
            certified_note
        );
        let _ = writeln!(
            md,
            "| | D | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            cell(&sums[0].mean_disguise),
            cell(&sums[1].mean_disguise),
            cell(&sums[2].mean_disguise),
            paper_num(pp.1, 2),
            paper_num(pr.1, 2),
            paper_num(pc.1, 2),
            cell(&sums[3].mean_disguise),
            cell(&sums[4].mean_disguise),
            cell(&sums[5].mean_disguise)
        );
        let ratio = |a: f64, b: f64| if a.is_nan() || b.is_nan() { "–".to_string() } else { format!("{:.3}", a / b) };
        let base = sums[0].mean_disguise.mean;
        let _ = writeln!(
            md,
            "| | D ÷ D(proposed) | 1 | {} | {} | {} | {} | {} | {} | {} | {} |",
            ratio(sums[1].mean_disguise.mean, base),
            ratio(sums[2].mean_disguise.mean, base),
            ratio(pp.1, pp.1),
            ratio(pr.1, pp.1),
            ratio(pc.1, pp.1),
            ratio(sums[3].mean_disguise.mean, base),
            ratio(sums[4].mean_disguise.mean, base),
            ratio(sums[5].mean_disguise.mean, base)
        );
        let of_rrt = |s: &PlannerSummary| ratio(rrt_d, s.mean_disguise.mean);
        let _ = writeln!(
            md,
            "| | D(rrt) ÷ D | {} | {} | {} | – | – | – | 1 | {} | {} |",
            of_rrt(&sums[0]),
            of_rrt(&sums[1]),
            of_rrt(&sums[2]),
            of_rrt(&sums[4]),
            of_rrt(&sums[5])
        );
        let count = |s: &PlannerSummary| format!("{} of {}", s.infeasible_intervals, s.intervals);
        let implied = |m: PaperMethod| p.infeasible_intervals(m, number).unwrap_or("–");
        let _ = writeln!(
            md,
            "| | infeasible intervals | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            count(&sums[0]),
            count(&sums[1]),
            count(&sums[2]),
            implied(PaperMethod::Proposed),
            implied(PaperMethod::Random),
            implied(PaperMethod::Complete),
            count(&sums[3]),
            count(&sums[4]),
            count(&sums[5])
        );
    }
    Ok(Section {
        markdown: md,
        csv_name: "table2.csv",
        csv: w.into_inner()?,
        figures: vec![stats::table2_figure(&t2_points)?],
    })
}

fn table3(args: &ReproduceArgs, paper: &PaperData) -> Result<Section> {
    let c5 = with_budget(Scenario::from_toml_str(umbra::scenarios::CASE5).map_err(|e| anyhow::anyhow!("{e}"))?, args);
    let points = paper::table3(&c5).map_err(|e| anyhow::anyhow!("{e}"))?;
    let p = &paper.table3;
    let mut md = format!(
        "## Table III — plan time per interval\n\nMedian plan time per interval over {} runs (one after another; each planner's trees use all workers). \
         The paper: {}, seconds. `complete` runs {} time(s) per point over the first two intervals, within its node budget ({} nodes); *proven* counts intervals whose optimum it proved.\n\n\
         | axis | value | rrt-paper (ms) | complete (ms) | complete proven | paper: proposed (s) | paper: complete (s) |\n|---|---|---|---|---|---|---|\n",
        args.timing_runs, p.machine, args.complete_runs, args.budget_nodes
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "axis",
        "value",
        "planner",
        "runs",
        "plan_ms_median",
        "plan_ms_p95",
        "optimal_intervals",
        "intervals",
        "paper_s",
    ])?;
    let progress = Progress::new("table3", points.len());
    let mut t3_points = Vec::new();
    for (k, pt) in points.iter().enumerate() {
        let (pp, pc) = p.at(pt.axis, pt.value as usize);
        let mut cells = Vec::new();
        // complete is timed over the first two intervals: its plans run to the node budget.
        let mut short = pt.scenario.clone();
        short.mission.intervals = short.mission.intervals.min(2);
        for (kind, n, paper_s, scenario) in [
            (PlannerKind::RrtPaper, args.timing_runs, pp, &pt.scenario),
            (PlannerKind::Complete, args.complete_runs, pc, &short),
        ] {
            let factory = PlannerFactory::from(kind);
            let results = with_threads(args.jobs, "--jobs", || {
                (0..n).map(|r| experiment::fly_one(scenario, &factory, r)).collect::<Result<Vec<_>, _>>()
            })?
            .map_err(experiment_error)?;
            let ms: Vec<f64> = results.iter().flat_map(|r| r.plan_ms()).collect();
            let optimal: usize =
                results.iter().map(|r| r.intervals.iter().filter(|i| i.status == PlanStatus::Optimal).count()).sum();
            let intervals: usize = results.iter().map(|r| r.intervals.len()).sum();
            w.write_record([
                pt.axis.to_string(),
                pt.value.to_string(),
                kind.name().to_string(),
                n.to_string(),
                percentile(&ms, 0.5).to_string(),
                percentile(&ms, 0.95).to_string(),
                optimal.to_string(),
                intervals.to_string(),
                paper_s.to_string(),
            ])?;
            cells.push((percentile(&ms, 0.5), optimal, intervals));
            t3_points.push(stats::Table3Point {
                axis: pt.axis.to_string(),
                value: pt.value,
                planner: kind.name().to_string(),
                ms: percentile(&ms, 0.5),
                paper_s,
            });
        }
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.1} | {}/{} | {} | {} |",
            pt.axis,
            pt.value,
            cells[0].0,
            cells[1].0,
            cells[1].1,
            cells[1].2,
            paper_num(pp, 2),
            paper_num(pc, 2)
        );
        progress.tick(k + 1);
    }
    progress.finish();
    Ok(Section {
        markdown: md,
        csv_name: "table3.csv",
        csv: w.into_inner()?,
        figures: vec![stats::table3_figure(&t3_points)?],
    })
}

fn table4(paper: &PaperData) -> Result<Section> {
    let c5 = Scenario::from_toml_str(umbra::scenarios::CASE5).map_err(|e| anyhow::anyhow!("{e}"))?;
    let t = &paper.table4;
    let mut md = String::from(
        "## Table IV — operation counts\n\nCounted in the code that performs them (`umbra::plan::ops`): FPO counts each floating-point add, subtract, multiply, divide, \
         comparison and abs as one; *calls* counts square roots, logarithms, sine–cosine pairs and arctangents. Umbra precomputes each candidate path's (9) and SNR \
         terms once, so a combination costs only the sums and checks; the *with paths* column adds the N paths' precomputation, which is what evaluating a combination \
         from positions costs.\n\n### Evaluating one combination (line 8), L = 15\n\n| N | M | FPO | calls | FPO with paths | calls with paths | paper FPO |\n|---|---|---|---|---|---|---|\n",
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["what", "n", "m", "r", "fpo", "calls", "distance_evals", "paths_fpo", "paths_calls", "paper_fpo"])?;
    let rows: Vec<(usize, usize, f64)> = t
        .combination_n
        .iter()
        .zip(&t.combination_n_fpo)
        .map(|(&n, &f)| (n, 4, f))
        .chain(t.combination_m.iter().zip(&t.combination_m_fpo).map(|(&m, &f)| (3, m, f)))
        .collect();
    for (n, m, paper_fpo) in rows {
        let (c, p) = paper::combination_ops(&c5, n, m).map_err(|e| anyhow::anyhow!("{e}"))?;
        let _ = writeln!(
            md,
            "| {n} | {m} | {} | {} | {} | {} | {} |",
            c.fpo,
            c.calls,
            c.fpo + p.fpo,
            c.calls + p.calls,
            paper_fpo
        );
        w.write_record([
            "combination".into(),
            n.to_string(),
            m.to_string(),
            String::new(),
            c.fpo.to_string(),
            c.calls.to_string(),
            String::new(),
            p.fpo.to_string(),
            p.calls.to_string(),
            paper_fpo.to_string(),
        ])?;
    }
    md += "\n### Growing one tree (line 2), Case 5's uav1\n\n| R | FPO | calls | NN distance evaluations | per sample | paper (GFPO) |\n|---|---|---|---|---|---|\n";
    let mut first_last = Vec::new();
    for (&r, &g) in t.tree_r.iter().zip(&t.tree_gfpo) {
        let ops = paper::tree_ops(&c5, r);
        first_last.push((r as f64, ops.fpo as f64));
        let _ = writeln!(
            md,
            "| {r} | {} | {} | {} | {:.1} | {g} |",
            ops.fpo,
            ops.calls,
            ops.distance_evals,
            ops.distance_evals as f64 / r as f64
        );
        w.write_record([
            "tree".into(),
            String::new(),
            String::new(),
            r.to_string(),
            ops.fpo.to_string(),
            ops.calls.to_string(),
            ops.distance_evals.to_string(),
            String::new(),
            String::new(),
            (g * 1e9).to_string(),
        ])?;
    }
    if let (Some(a), Some(b)) = (first_last.first(), first_last.last()) {
        let _ = writeln!(
            md,
            "\nFrom R = {} to {} the FPO count grows {:.1}-fold (R grows {:.0}-fold): an empirical exponent of {:.2}, against the paper's stated O(R²).",
            a.0,
            b.0,
            b.1 / a.1,
            b.0 / a.0,
            (b.1 / a.1).ln() / (b.0 / a.0).ln()
        );
    }
    Ok(Section { markdown: md, csv_name: "table4.csv", csv: w.into_inner()?, figures: vec![] })
}

fn fig3_section(args: &ReproduceArgs, paper: &PaperData) -> Result<Section> {
    let g = fig3::Geometry::default();
    let mut md = format!(
        "## Fig. 3 — disguise (7) of three movement patterns, η = 1\n\nGeometry (the paper gives none): one node at the origin; V = {} m/s, altitude {} m, {} slots of {} s; \
         straight line at {} m horizontal offset passing the node half-way; orbit of radius {} m centred above the node; random: (13) at constant altitude with a uniformly \
         random turn of −U·τ, 0 or +U·τ each slot (U = {} rad/s), {} runs.\n\n| pattern | Umbra | paper |\n|---|---|---|\n",
        g.speed_mps, g.altitude_m, g.slots, g.slot_s, g.offset_m, g.offset_m, g.turn_rate_rps, args.runs
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["pattern", "mean_disguise", "ci95", "runs", "paper"])?;
    let streams = Streams::new(1);
    for (pattern, paper_value) in
        fig3::Pattern::ALL.into_iter().zip([paper.fig3.straight, paper.fig3.orbit, paper.fig3.random])
    {
        let n = if pattern == fig3::Pattern::Random { args.runs } else { 1 };
        let values: Vec<f64> =
            (0..n).map(|r| fig3::mean_disguise(pattern, &g, &mut streams.rng(Purpose::Other, r, 0))).collect();
        let s = summarize(&values);
        let _ = writeln!(
            md,
            "| {} | {:.4}{} | {} |",
            pattern.name(),
            s.mean,
            s.ci95.map_or(String::new(), |c| format!(" ± {c:.4}")),
            paper_value
        );
        w.write_record([
            pattern.name().to_string(),
            s.mean.to_string(),
            s.ci95.map_or(String::new(), |c| c.to_string()),
            n.to_string(),
            paper_value.to_string(),
        ])?;
    }
    md += "\nWith these speeds the distance term dominates (7), so patterns rank by how fast the range changes; the paper's numbers imply a geometry or normalisation it does not state.\n";
    Ok(Section { markdown: md, csv_name: "fig3.csv", csv: w.into_inner()?, figures: vec![] })
}

fn fig12(args: &ReproduceArgs, paper: &PaperData) -> Result<Section> {
    let c5 = Scenario::from_toml_str(umbra::scenarios::CASE5).map_err(|e| anyhow::anyhow!("{e}"))?;
    let points = paper::fig12(&c5).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut md = format!(
        "## Fig. 12 — mean disguise against C, N and M (rrt-paper)\n\n{} runs per point; means ± 95% CI. The paper gives curves only; its stated trends: C — {}; N — {}; M — {}.\n\n\
         | axis | value | D | E | infeasible intervals |\n|---|---|---|---|---|\n",
        args.runs, paper.fig12.c_trend, paper.fig12.n_trend, paper.fig12.m_trend
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "axis",
        "value",
        "planner",
        "runs",
        "d_mean",
        "d_ci95",
        "e_mean",
        "e_ci95",
        "infeasible_intervals",
        "intervals",
    ])?;
    let mut f12_points = Vec::new();
    for pt in &points {
        let results = runs(
            &pt.scenario,
            &[PlannerKind::RrtPaper],
            args.runs,
            args.jobs,
            &format!("fig12 {} = {}", pt.axis, pt.value),
        )?;
        let s = PlannerSummary::of(PlannerKind::RrtPaper.name(), &results);
        f12_points.push(stats::Fig12Point {
            axis: pt.axis.to_string(),
            value: pt.value,
            d: stats::mean_ci(&s.mean_disguise),
            e: stats::mean_ci(&s.eavesdropping_ratio),
        });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} of {} |",
            pt.axis,
            pt.value,
            pm(&s.mean_disguise, 3),
            pm(&s.eavesdropping_ratio, 3),
            s.infeasible_intervals,
            s.intervals
        );
        w.write_record([
            pt.axis.to_string(),
            pt.value.to_string(),
            s.planner.clone(),
            s.runs.to_string(),
            s.mean_disguise.mean.to_string(),
            s.mean_disguise.ci95.map_or(String::new(), |c| c.to_string()),
            s.eavesdropping_ratio.mean.to_string(),
            s.eavesdropping_ratio.ci95.map_or(String::new(), |c| c.to_string()),
            s.infeasible_intervals.to_string(),
            s.intervals.to_string(),
        ])?;
    }
    Ok(Section {
        markdown: md,
        csv_name: "fig12.csv",
        csv: w.into_inner()?,
        figures: stats::fig12_figures(&f12_points, args.runs)?,
    })
}
