//! The files of many runs: compare.csv (and sweep.csv), continuous.csv, timing.csv.

use super::{Result, num};
use crate::experiment::RunResult;
use crate::plan::PlanStatus;

/// The header of compare.csv after any leading columns, exactly.
pub const RUNS_HEADER: [&str; 15] = [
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
    "uncertified_intervals",
];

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
            let max_gap =
                r.intervals.iter().filter_map(|i| i.search.map(|s| s.gap)).filter(|g| g.is_finite()).reduce(f64::max);
            let mut row = values.clone();
            row.extend([
                r.planner.clone(),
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
                r.uncertified().to_string(),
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
                r.planner.clone(),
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
