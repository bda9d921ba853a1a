//! The files of many runs: compare.csv (and sweep.csv), continuous.csv, timing.csv; the
//! Markdown of `compare` and `sweep` ([`markdown`]); the files of `reproduce` ([`paper`]).

pub mod markdown;
pub mod paper;

use super::schema::{Column, names};
use super::{Cell, Result, cells_csv, num};
use crate::experiment::RunResult;
use crate::plan::PlanStatus;

/// The columns of compare.csv (and of sweep.csv after [`SWEEP_LEAD`]): one row per planner
/// and run; `min_separation_m` is empty for a lone UAV, `max_gap` without an exhaustive search.
pub const RUNS_COLUMNS: [Column; 15] = [
    Column::text("planner"),
    Column::integer("run"),
    Column::integer("seed"),
    Column::number("eavesdropping_ratio"),
    Column::number("mean_disguise"),
    Column::number("objective"),
    Column::number("min_snr_margin_db"),
    Column::number("min_separation_m").or_empty(),
    Column::number("min_mean_distance_margin_m"),
    Column::integer("infeasible_intervals"),
    Column::integer("planner_infeasible_intervals"),
    Column::integer("optimal_intervals"),
    Column::number("max_gap").or_empty(),
    Column::integer("dynamics_violations"),
    Column::integer("uncertified_intervals"),
];

/// The header of compare.csv after any leading columns, exactly.
pub const RUNS_HEADER: [&str; 15] = names(&RUNS_COLUMNS);

/// The leading columns of a sweep's tables (sweep.csv, its continuous.csv and timing.csv):
/// the parameter swept and its value, as given.
pub const SWEEP_LEAD: [Column; 2] = [Column::text("param"), Column::text("value")];

/// Runs grouped under leading columns: (values of the lead columns, runs).
pub type Groups<'a> = [(Vec<String>, &'a [RunResult])];

/// One row per planner and run, after the `lead` columns of its group (none, or
/// [`SWEEP_LEAD`]). No wall-clock columns, so the bytes do not depend on `--jobs`.
pub fn runs_csv(lead: &[Column], groups: &Groups<'_>) -> Result<Vec<u8>> {
    grouped_csv(lead, &RUNS_HEADER, groups, run_cells)
}

/// A run's row of compare.csv, in [`RUNS_HEADER`] order.
pub fn run_cells(r: &RunResult) -> Vec<Cell> {
    let e = &r.evaluation;
    let optimal = r.intervals.iter().filter(|i| i.status == PlanStatus::Optimal).count();
    let max_gap = r.intervals.iter().filter_map(|i| i.search.map(|s| s.gap)).filter(|g| g.is_finite()).reduce(f64::max);
    vec![
        Cell::Text(r.planner.clone()),
        Cell::Int(r.run as u64),
        Cell::Int(r.seed),
        Cell::Num(e.eavesdropping_ratio),
        Cell::Num(e.mean_disguise),
        Cell::Num(e.objective),
        Cell::Num(e.min_snr_margin_db),
        Cell::opt(e.min_separation_m),
        Cell::Num(e.min_mean_distance_margin_m),
        Cell::Int(e.infeasible_intervals as u64),
        Cell::Int(r.planner_infeasible() as u64),
        Cell::Int(optimal as u64),
        Cell::opt(max_gap),
        Cell::Int(e.dynamics.violations as u64),
        Cell::Int(r.uncertified() as u64),
    ]
}

/// The rows of `groups`, each after its group's lead values, under `lead` + `header`.
fn grouped_csv(
    lead: &[Column],
    header: &[&str],
    groups: &Groups<'_>,
    cells: impl Fn(&RunResult) -> Vec<Cell>,
) -> Result<Vec<u8>> {
    let mut rows = Vec::new();
    for (values, results) in groups {
        for r in *results {
            let mut row: Vec<Cell> = values.iter().cloned().map(Cell::Text).collect();
            row.extend(cells(r));
            rows.push(row);
        }
    }
    cells_csv(lead.iter().map(|c| c.name).chain(header.iter().copied()), &rows)
}

/// The columns of continuous.csv after any leading columns: the between-slot figures of each
/// run (umbra::evaluate::continuous), keyed like compare.csv; `min_separation_m` is empty for a
/// lone UAV, `bounds_violations` for (13)'s segments, where (1) is not flown.
pub const CONTINUOUS_COLUMNS: [Column; 12] = [
    Column::text("planner"),
    Column::integer("run"),
    Column::integer("seed"),
    Column::words("source", &["flight", "segments"]),
    Column::number("step_s"),
    Column::number("eavesdropping_time_ratio"),
    Column::number("min_snr_margin_db"),
    Column::number("min_separation_m").or_empty(),
    Column::number("max_tracking_error_m"),
    Column::number("min_mean_distance_margin_m"),
    Column::number("mean_disguise"),
    Column::integer("bounds_violations").or_empty(),
];

/// The header of continuous.csv after any leading columns, exactly.
pub const CONTINUOUS_HEADER: [&str; 12] = names(&CONTINUOUS_COLUMNS);

/// One row per planner and run with its between-slot figures, after the `lead` columns.
pub fn continuous_csv(lead: &[Column], groups: &Groups<'_>) -> Result<Vec<u8>> {
    grouped_csv(lead, &CONTINUOUS_HEADER, groups, continuous_cells)
}

/// A run's row of continuous.csv, in [`CONTINUOUS_HEADER`] order.
pub fn continuous_cells(r: &RunResult) -> Vec<Cell> {
    let c = &r.continuous;
    vec![
        Cell::Text(r.planner.clone()),
        Cell::Int(r.run as u64),
        Cell::Int(r.seed),
        Cell::Text(c.source.word().to_string()),
        Cell::Num(c.step_s),
        Cell::Num(c.eavesdropping_time_ratio),
        Cell::Num(c.min_snr_margin_db),
        Cell::opt(c.min_separation_m),
        Cell::Num(c.max_tracking_error_m),
        Cell::Num(c.min_mean_distance_margin_m),
        Cell::Num(c.mean_disguise),
        c.bounds.map_or(Cell::Empty, |b| Cell::Int(b.violations as u64)),
    ]
}

/// The columns of timing.csv after any leading columns: one row per planner, run and interval.
pub const TIMING_COLUMNS: [Column; 4] =
    [Column::text("planner"), Column::integer("run"), Column::integer("interval"), Column::number("plan_ms")];

/// One row per planner, run and interval with its plan time, after the `lead` columns.
pub fn timing_csv(lead: &[Column], groups: &Groups<'_>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(lead.iter().chain(&TIMING_COLUMNS).map(|c| c.name))?;
    for (values, results) in groups {
        for r in *results {
            for (k, iv) in r.intervals.iter().enumerate() {
                let mut row = values.clone();
                row.extend([
                    r.planner.clone(),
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
