//! `umbra.reproduce`: the paper's experiments (Tables II–IV, Figs. 3 and 12) from
//! `umbra::experiment::paper`, as `umbra reproduce` runs them, each row as the CSV file
//! `umbra reproduce` writes has it (`umbra::format::experiment::paper`).

use crate::convert::records;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use umbra::experiment::ExperimentError;
use umbra::experiment::paper::{self, Experiment, Settings};
use umbra::format::experiment::paper::section_table;

/// Runs one of the paper's experiments and returns its rows, as dicts keyed by the columns of
/// the CSV file `umbra reproduce WHAT` writes (`table2.csv`, …; empty cells are None):
///
/// - `table2`: E (the eavesdropping ratio of (10)) and D (the mean disguise of (7)) of each
///   planner on Cases 1–6 beside the paper's, with `rrt_d_ratio` = D(rrt) ÷ D;
/// - `table3`: plan time per interval of rrt-paper and complete as L, N and M vary;
/// - `table4`: operation counts of evaluating one combination and growing one tree;
/// - `fig3`: the mean of (7) for three movement patterns;
/// - `fig12`: rrt-paper's D and E against C, N and M.
///
/// Every option left None is `umbra reproduce`'s default: `runs` 100 (per planner and point),
/// `complete_runs` 2, `timing_runs` 3 (Table III), `budget_nodes` 1 000 000 (complete's search
/// nodes per interval), `certified_budget_nodes` 200 000 (complete-certified), `seed` 1 (run r
/// uses seed + r). `threads` is the worker count (default: all cores); no figure but plan
/// times depends on it. The GIL is released while the experiment runs.
#[pyfunction]
#[pyo3(signature = (what, *, runs=None, complete_runs=None, timing_runs=None, budget_nodes=None, certified_budget_nodes=None, seed=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn reproduce<'py>(
    py: Python<'py>,
    what: &str,
    runs: Option<usize>,
    complete_runs: Option<usize>,
    timing_runs: Option<usize>,
    budget_nodes: Option<u64>,
    certified_budget_nodes: Option<u64>,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let experiment = Experiment::from_name(what.trim()).ok_or_else(|| {
        let names: Vec<&str> = Experiment::ALL.iter().map(|e| e.name()).collect();
        PyValueError::new_err(format!("unknown experiment `{what}`; expected one of: {}", names.join(", ")))
    })?;
    let d = Settings::default();
    let settings = Settings {
        runs: runs.unwrap_or(d.runs),
        complete_runs: complete_runs.unwrap_or(d.complete_runs),
        timing_runs: timing_runs.unwrap_or(d.timing_runs),
        budget_nodes: budget_nodes.unwrap_or(d.budget_nodes),
        certified_budget_nodes: certified_budget_nodes.unwrap_or(d.certified_budget_nodes),
        seed: seed.unwrap_or(d.seed),
        jobs: threads,
    };
    let error = |e: ExperimentError| match e {
        ExperimentError::Jobs => PyValueError::new_err("threads must be at least 1"),
        other => PyValueError::new_err(other.to_string()),
    };
    settings.check().map_err(error)?;
    if threads == Some(0) {
        return Err(error(ExperimentError::Jobs));
    }
    let section = py.detach(|| paper::reproduce(experiment, &settings, &())).map_err(error)?;
    let (_, header, rows) = section_table(&section);
    records(py, header, &rows)
}
