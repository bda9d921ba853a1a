//! The files of `umbra reproduce`: table2.csv, table3.csv, table4.csv, fig3.csv and fig12.csv
//! (one per experiment, its rows as [`Cell`]s by [`section_table`]), and reproduce.md
//! ([`header`], each experiment's [`section_markdown`], then [`DIFFERENCES`]).

use crate::experiment::paper::{
    Fig3, Fig12, PaperMethod, Section, Settings, Table2, Table2Row, Table3, Table4, published,
};
use crate::experiment::{PlannerSummary, Summary};
use crate::format::experiment::markdown::pm;
use crate::format::schema::{Column, names};
use crate::format::{Cell, Result, cells_csv};
use std::fmt::Write as _;

/// The words of table3.csv's and fig12.csv's `axis` ([`crate::experiment::paper::Axis::name`]).
const AXES: &[&str] = &["L", "N", "M", "C"];

/// table2.csv's columns: the CIs are empty below 2 runs, `max_gap` without an exhaustive
/// search, `paper_e` and `paper_d` where the paper gives no figure (and for Umbra's own
/// planners).
pub const TABLE2_COLUMNS: [Column; 14] = [
    Column::integer("case"),
    Column::text("planner"),
    Column::integer("runs"),
    Column::number("e_mean"),
    Column::number("e_ci95").or_empty(),
    Column::number("d_mean"),
    Column::number("d_ci95").or_empty(),
    Column::integer("infeasible_intervals"),
    Column::integer("intervals"),
    Column::integer("optimal_intervals"),
    Column::number("max_gap").or_empty(),
    Column::number("paper_e").or_empty(),
    Column::number("paper_d").or_empty(),
    Column::number("rrt_d_ratio"),
];

/// table2.csv's header, exactly.
pub const TABLE2_HEADER: [&str; 14] = names(&TABLE2_COLUMNS);

/// table3.csv's columns (`paper_s`: empty where the paper gives no time).
pub const TABLE3_COLUMNS: [Column; 9] = [
    Column::words("axis", AXES),
    Column::number("value"),
    Column::text("planner"),
    Column::integer("runs"),
    Column::number("plan_ms_median"),
    Column::number("plan_ms_p95"),
    Column::integer("optimal_intervals"),
    Column::integer("intervals"),
    Column::number("paper_s").or_empty(),
];

/// table3.csv's header, exactly.
pub const TABLE3_HEADER: [&str; 9] = names(&TABLE3_COLUMNS);

/// table4.csv's columns: a `combination` row has no `r` or `distance_evals`, a `tree` row no
/// `n`, `m`, `paths_fpo` or `paths_calls`.
pub const TABLE4_COLUMNS: [Column; 10] = [
    Column::words("what", &["combination", "tree"]),
    Column::integer("n").or_empty(),
    Column::integer("m").or_empty(),
    Column::integer("r").or_empty(),
    Column::integer("fpo"),
    Column::integer("calls"),
    Column::integer("distance_evals").or_empty(),
    Column::integer("paths_fpo").or_empty(),
    Column::integer("paths_calls").or_empty(),
    Column::number("paper_fpo"),
];

/// table4.csv's header, exactly.
pub const TABLE4_HEADER: [&str; 10] = names(&TABLE4_COLUMNS);

/// fig3.csv's columns (`ci95`: empty below 2 runs).
pub const FIG3_COLUMNS: [Column; 5] = [
    Column::words("pattern", &["straight line", "orbit", "random"]),
    Column::number("mean_disguise"),
    Column::number("ci95").or_empty(),
    Column::integer("runs"),
    Column::number("paper"),
];

/// fig3.csv's header, exactly.
pub const FIG3_HEADER: [&str; 5] = names(&FIG3_COLUMNS);

/// fig12.csv's columns (the CIs: empty below 2 runs).
pub const FIG12_COLUMNS: [Column; 10] = [
    Column::words("axis", AXES),
    Column::number("value"),
    Column::text("planner"),
    Column::integer("runs"),
    Column::number("d_mean"),
    Column::number("d_ci95").or_empty(),
    Column::number("e_mean"),
    Column::number("e_ci95").or_empty(),
    Column::integer("infeasible_intervals"),
    Column::integer("intervals"),
];

/// fig12.csv's header, exactly.
pub const FIG12_HEADER: [&str; 10] = names(&FIG12_COLUMNS);

/// A finite number, or an empty cell (a figure the paper leaves blank).
fn finite(x: f64) -> Cell {
    Cell::opt(Some(x).filter(|v| v.is_finite()))
}

/// A count as a cell.
fn int(n: impl TryInto<u64>) -> Cell {
    Cell::Int(n.try_into().unwrap_or(u64::MAX))
}

fn table2_cells(r: &Table2Row) -> Vec<Cell> {
    let s = &r.summary;
    vec![
        int(r.case),
        Cell::Text(s.planner.clone()),
        int(s.runs),
        Cell::Num(s.eavesdropping_ratio.mean),
        Cell::opt(s.eavesdropping_ratio.ci95),
        Cell::Num(s.mean_disguise.mean),
        Cell::opt(s.mean_disguise.ci95),
        int(s.infeasible_intervals),
        int(s.intervals),
        int(s.optimal_intervals),
        Cell::opt(s.max_gap),
        // Empty where the paper gives no figure (and for Umbra's own planners).
        finite(r.paper.0),
        finite(r.paper.1),
        Cell::Num(r.rrt_d_over.unwrap_or(f64::NAN)),
    ]
}

/// The name of an experiment's CSV file, its header and its rows.
pub fn section_table(section: &Section) -> (&'static str, &'static [&'static str], Vec<Vec<Cell>>) {
    match section {
        Section::Table2(t) => ("table2.csv", &TABLE2_HEADER, t.rows.iter().map(table2_cells).collect()),
        Section::Table3(t) => {
            let rows = t
                .rows
                .iter()
                .map(|r| {
                    vec![
                        Cell::Text(r.axis.name().into()),
                        Cell::Num(r.value),
                        Cell::Text(r.planner.name().into()),
                        int(r.runs),
                        Cell::Num(r.plan_ms_median),
                        Cell::Num(r.plan_ms_p95),
                        int(r.optimal_intervals),
                        int(r.intervals),
                        Cell::Num(r.paper_s),
                    ]
                })
                .collect();
            ("table3.csv", &TABLE3_HEADER, rows)
        }
        Section::Table4(t) => {
            let combinations = t.combinations.iter().map(|c| {
                vec![
                    Cell::Text("combination".into()),
                    int(c.n),
                    int(c.m),
                    Cell::Empty,
                    Cell::Int(c.ops.fpo),
                    Cell::Int(c.ops.calls),
                    Cell::Empty,
                    Cell::Int(c.paths.fpo),
                    Cell::Int(c.paths.calls),
                    Cell::Num(c.paper_fpo),
                ]
            });
            let trees = t.trees.iter().map(|r| {
                vec![
                    Cell::Text("tree".into()),
                    Cell::Empty,
                    Cell::Empty,
                    int(r.samples),
                    Cell::Int(r.ops.fpo),
                    Cell::Int(r.ops.calls),
                    Cell::Int(r.ops.distance_evals),
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Num(r.paper_gfpo * 1e9),
                ]
            });
            ("table4.csv", &TABLE4_HEADER, combinations.chain(trees).collect())
        }
        Section::Fig3(f) => {
            let rows = f
                .rows
                .iter()
                .map(|r| {
                    vec![
                        Cell::Text(r.pattern.name().into()),
                        Cell::Num(r.mean_disguise),
                        Cell::opt(r.ci95),
                        int(r.runs),
                        Cell::Num(r.paper),
                    ]
                })
                .collect();
            ("fig3.csv", &FIG3_HEADER, rows)
        }
        Section::Fig12(f) => {
            let rows = f
                .rows
                .iter()
                .map(|r| {
                    let s = &r.summary;
                    vec![
                        Cell::Text(r.axis.name().into()),
                        Cell::Num(r.value),
                        Cell::Text(s.planner.clone()),
                        int(s.runs),
                        Cell::Num(s.mean_disguise.mean),
                        Cell::opt(s.mean_disguise.ci95),
                        Cell::Num(s.eavesdropping_ratio.mean),
                        Cell::opt(s.eavesdropping_ratio.ci95),
                        int(s.infeasible_intervals),
                        int(s.intervals),
                    ]
                })
                .collect();
            ("fig12.csv", &FIG12_HEADER, rows)
        }
    }
}

/// An experiment's CSV file: its name and bytes.
pub fn section_csv(section: &Section) -> Result<(&'static str, Vec<u8>)> {
    let (name, header, rows) = section_table(section);
    Ok((name, cells_csv(header.iter().copied(), &rows)?))
}

/// reproduce.md's opening: the sources, the machine, the command that regenerates it with
/// `settings` (`what` is the experiment's name, or `all`).
pub fn header(what: &str, settings: &Settings, machine: &str) -> String {
    format!(
        "# Umbra beside Huang, Savkin & Ni (2021)\n\nPaper figures: {}, transcribed in `data/paper/huang-savkin-ni-2021.toml`. \
         Umbra's: this run, on {}.\n\nRegenerate with `umbra reproduce {} --runs {} --complete-runs {} --timing-runs {} --budget-nodes {} --certified-budget-nodes {}`. \
         Run r of a planner uses seed (scenario seed + r). Numbers are also in the CSV files beside this report.\n\n",
        published().source,
        machine,
        what,
        settings.runs,
        settings.complete_runs,
        settings.timing_runs,
        settings.budget_nodes,
        settings.certified_budget_nodes
    )
}

/// reproduce.md's closing section.
pub const DIFFERENCES: &str = "## Differences from the paper's setting

- **Layouts and start states.** The paper gives speeds and D_i but no positions; Umbra's layouts are in the README. Case 6's UAVs 4 and 5 are Umbra's.
- **Channel.** The paper gives no path-loss exponent, reference gain or Ω; Umbra uses a = 2, G0 = −40 dB, Ω = 1 (README: with a = 2.4 Case 1 is infeasible).
- **Normalisation of D.** The paper's D (1.45–2.6) is on a scale it does not define; Umbra reports the plain mean of (7) with η = 10, which is about 15–18 for these speeds. Compare ratios between methods, not absolute values.
- **Simulation.** The paper flies its plans in CoppeliaSim with embedded controllers; Umbra flies (13) exactly (ideal execution).
- **Complete search.** The paper's complete search is exhaustive; Umbra's is an exact branch-and-bound with a node budget per interval, which proves the optimum where it can and otherwise reports the best plan found and its gap.
- **Timing.** The paper's times are MATLAB on an i7-7500U; Umbra's are Rust on the machine named above.
- **Sweeps over N and M** use Umbra's deterministic generator (`umbra::experiment::generate`): N takes the first N UAVs of Case 6's roster (then a spiral), M the first M of Case 5's nodes extended by (0, −650), (−500, 650), (500, −650).
";

/// "1.23" or "–" for NaN (a figure the paper leaves blank).
fn paper_num(x: f64, digits: usize) -> String {
    if x.is_nan() { "–".into() } else { format!("{x:.digits$}") }
}

/// An experiment's section of reproduce.md (without its figures).
pub fn section_markdown(section: &Section, settings: &Settings) -> String {
    match section {
        Section::Table2(t) => table2_markdown(t, settings),
        Section::Table3(t) => table3_markdown(t, settings),
        Section::Table4(t) => table4_markdown(t),
        Section::Fig3(f) => fig3_markdown(f, settings),
        Section::Fig12(f) => fig12_markdown(f),
    }
}

fn table2_markdown(t: &Table2, settings: &Settings) -> String {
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
    let mut cases: Vec<usize> = t.rows.iter().map(|r| r.case).collect();
    cases.dedup();
    for number in cases {
        let rows = t.case(number);
        if rows.len() != 6 {
            continue;
        }
        let sums: Vec<&PlannerSummary> = rows.iter().map(|r| &r.summary).collect();
        let cell = |s: &Summary| pm(s, 3);
        let gap = |s: &PlannerSummary| match (s.max_gap, s.max_relative_gap) {
            (Some(g), Some(r)) => format!("{g:.3}, ≤ {:.1} % of its interval's (9)", 100.0 * r),
            (Some(g), None) => format!("{g:.3}"),
            _ => "–".into(),
        };
        let complete_note = format!(
            " ({} runs; proven {}/{}; gap ≤ {})",
            sums[2].runs,
            sums[2].optimal_intervals,
            sums[2].intervals,
            gap(sums[2])
        );
        let certified_note = format!(
            " ({} runs, {} nodes; proven {}/{}; gap ≤ {})",
            sums[5].runs,
            settings.certified_budget_nodes,
            sums[5].optimal_intervals,
            sums[5].intervals,
            gap(sums[5])
        );
        let (pp, pr, pc) = (rows[0].paper, rows[1].paper, rows[2].paper);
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
        let ratio = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3}"));
        let _ = writeln!(
            md,
            "| | D ÷ D(proposed) | 1 | {} | {} | {} | {} | {} | {} | {} | {} |",
            ratio(rows[1].d_over_proposed),
            ratio(rows[2].d_over_proposed),
            ratio(rows[0].paper_d_over_proposed),
            ratio(rows[1].paper_d_over_proposed),
            ratio(rows[2].paper_d_over_proposed),
            ratio(rows[3].d_over_proposed),
            ratio(rows[4].d_over_proposed),
            ratio(rows[5].d_over_proposed)
        );
        let _ = writeln!(
            md,
            "| | D(rrt) ÷ D | {} | {} | {} | – | – | – | 1 | {} | {} |",
            ratio(rows[0].rrt_d_over),
            ratio(rows[1].rrt_d_over),
            ratio(rows[2].rrt_d_over),
            ratio(rows[4].rrt_d_over),
            ratio(rows[5].rrt_d_over)
        );
        let count = |s: &PlannerSummary| format!("{} of {}", s.infeasible_intervals, s.intervals);
        let implied =
            |m: PaperMethod| rows.iter().find(|r| r.method == Some(m)).and_then(|r| r.paper_infeasible).unwrap_or("–");
        let _ = writeln!(
            md,
            "| | infeasible intervals | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            count(sums[0]),
            count(sums[1]),
            count(sums[2]),
            implied(PaperMethod::Proposed),
            implied(PaperMethod::Random),
            implied(PaperMethod::Complete),
            count(sums[3]),
            count(sums[4]),
            count(sums[5])
        );
    }
    md
}

fn table3_markdown(t: &Table3, settings: &Settings) -> String {
    let mut md = format!(
        "## Table III — plan time per interval\n\nMedian plan time per interval over {} runs (one after another; each planner's trees use all workers). \
         The paper: {}, seconds. `complete` runs {} time(s) per point over the first two intervals, within its node budget ({} nodes); *proven* counts intervals whose optimum it proved.\n\n\
         | axis | value | rrt-paper (ms) | complete (ms) | complete proven | paper: proposed (s) | paper: complete (s) |\n|---|---|---|---|---|---|---|\n",
        settings.timing_runs, t.paper_machine, settings.complete_runs, settings.budget_nodes
    );
    for pair in t.rows.chunks(2) {
        let [p, c] = pair else { continue };
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.1} | {}/{} | {} | {} |",
            p.axis,
            p.value,
            p.plan_ms_median,
            c.plan_ms_median,
            c.optimal_intervals,
            c.intervals,
            paper_num(p.paper_s, 2),
            paper_num(c.paper_s, 2)
        );
    }
    md
}

fn table4_markdown(t: &Table4) -> String {
    let mut md = String::from(
        "## Table IV — operation counts\n\nCounted in the code that performs them (`umbra::plan::ops`): FPO counts each floating-point add, subtract, multiply, divide, \
         comparison and abs as one; *calls* counts square roots, logarithms, sine–cosine pairs and arctangents. Umbra precomputes each candidate path's (9) and SNR \
         terms once, so a combination costs only the sums and checks; the *with paths* column adds the N paths' precomputation, which is what evaluating a combination \
         from positions costs.\n\n### Evaluating one combination (line 8), L = 15\n\n| N | M | FPO | calls | FPO with paths | calls with paths | paper FPO |\n|---|---|---|---|---|---|---|\n",
    );
    for r in &t.combinations {
        let (c, p) = (&r.ops, &r.paths);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.n,
            r.m,
            c.fpo,
            c.calls,
            c.fpo + p.fpo,
            c.calls + p.calls,
            r.paper_fpo
        );
    }
    md += "\n### Growing one tree (line 2), Case 5's uav1\n\n| R | FPO | calls | NN distance evaluations | per sample | paper (GFPO) |\n|---|---|---|---|---|---|\n";
    for r in &t.trees {
        let ops = &r.ops;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.1} | {} |",
            r.samples,
            ops.fpo,
            ops.calls,
            ops.distance_evals,
            ops.distance_evals as f64 / r.samples as f64,
            r.paper_gfpo
        );
    }
    if let Some(g) = &t.growth {
        let _ = writeln!(
            md,
            "\nFrom R = {} to {} the FPO count grows {:.1}-fold (R grows {:.0}-fold): an empirical exponent of {:.2}, against the paper's stated O(R²).",
            g.r_first,
            g.r_last,
            g.fpo_ratio(),
            g.r_ratio(),
            g.exponent()
        );
    }
    md
}

fn fig3_markdown(f: &Fig3, settings: &Settings) -> String {
    let g = &f.geometry;
    let mut md = format!(
        "## Fig. 3 — disguise (7) of three movement patterns, η = 1\n\nGeometry (the paper gives none): one node at the origin; V = {} m/s, altitude {} m, {} slots of {} s; \
         straight line at {} m horizontal offset passing the node half-way; orbit of radius {} m centred above the node; random: (13) at constant altitude with a uniformly \
         random turn of −U·τ, 0 or +U·τ each slot (U = {} rad/s), {} runs.\n\n| pattern | Umbra | paper |\n|---|---|---|\n",
        g.speed_mps, g.altitude_m, g.slots, g.slot_s, g.offset_m, g.offset_m, g.turn_rate_rps, settings.runs
    );
    for r in &f.rows {
        let _ = writeln!(
            md,
            "| {} | {:.4}{} | {} |",
            r.pattern.name(),
            r.mean_disguise,
            r.ci95.map_or(String::new(), |c| format!(" ± {c:.4}")),
            r.paper
        );
    }
    md += "\nWith these speeds the distance term dominates (7), so patterns rank by how fast the range changes; the paper's numbers imply a geometry or normalisation it does not state.\n";
    md
}

fn fig12_markdown(f: &Fig12) -> String {
    let t = &f.trends;
    let mut md = format!(
        "## Fig. 12 — mean disguise against C, N and M (rrt-paper)\n\n{} runs per point; means ± 95% CI. The paper gives curves only; its stated trends: C — {}; N — {}; M — {}.\n\n\
         | axis | value | D | E | infeasible intervals |\n|---|---|---|---|---|\n",
        f.runs, t.c_trend, t.n_trend, t.m_trend
    );
    for r in &f.rows {
        let s = &r.summary;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} of {} |",
            r.axis,
            r.value,
            pm(&s.mean_disguise, 3),
            pm(&s.eavesdropping_ratio, 3),
            s.infeasible_intervals,
            s.intervals
        );
    }
    md
}
