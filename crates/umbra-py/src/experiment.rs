//! The per-run tasks of `umbra.compare`: every run keyed by (planner, run, seed), flown by
//! `umbra::experiment::fly_one` wherever it is sent, with the library's rows of compare.csv and
//! continuous.csv as its result.

use crate::convert::cells;
use crate::planner::{ErrorSlot, PyPlanner, planner_name};
use crate::run::{kind_of, with_threads};
use crate::scenario::{PyScenario, scenario_error};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};
use umbra::Scenario;
use umbra::experiment::{self, ExperimentError, PlannerFactory, RunResult};
use umbra::format::experiment::{CONTINUOUS_HEADER, RUNS_HEADER, continuous_cells, run_cells};

/// A planner argument (a built-in planner's name, or a Python planner) as a factory. Each run
/// gets its own deep copy of a Python planner, so runs share no state.
fn factory(spec: &Bound<'_, PyAny>, errors: &ErrorSlot) -> PyResult<PlannerFactory> {
    if spec.is_instance_of::<PyString>() {
        return Ok(kind_of(&spec.extract::<String>()?)?.into());
    }
    let name = planner_name(spec)?;
    let obj = spec.clone().unbind();
    let errors = errors.clone();
    Ok(PlannerFactory::new(name, move |_| {
        Python::attach(|py| {
            let copy = py.import("copy")?.call_method1("deepcopy", (obj.bind(py),))?;
            PyPlanner::new(&copy, errors.clone())
        })
        .map(|p| Box::new(p) as Box<dyn umbra::Planner>)
        .map_err(|e| {
            let message = format!("cannot copy the planner for a run: {e}");
            let mut slot = errors.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert(e);
            umbra::ScenarioError::new("planner", message)
        })
    }))
}

/// The scenario of an experiment (with `seed` as its base seed) and its planners' factories.
fn setup(
    scenario: &PyScenario,
    planners: &Bound<'_, PyAny>,
    seed: Option<u64>,
    errors: &ErrorSlot,
) -> PyResult<(Scenario, Vec<PlannerFactory>)> {
    let mut s = scenario.inner.clone();
    if let Some(seed) = seed {
        s.mission.seed = seed;
    }
    let factories = planners.try_iter()?.map(|p| factory(&p?, errors)).collect::<PyResult<Vec<_>>>()?;
    Ok((s, factories))
}

/// An experiment's error as a Python exception: the planner's own when it raised one.
/// A Python int as a count of runs: a negative one is a `ValueError` (not the `OverflowError` of
/// a conversion to an unsigned integer); the library checks the range.
fn run_count(runs: i64) -> PyResult<usize> {
    usize::try_from(runs).map_err(|_| PyValueError::new_err(format!("runs must be at least 1, got {runs}")))
}

fn raise(e: ExperimentError, errors: &ErrorSlot) -> PyErr {
    if let Some(py_err) = errors.lock().ok().and_then(|mut s| s.take()) {
        return py_err;
    }
    match e {
        ExperimentError::Scenario(e) => scenario_error(&e, None),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// A run's result: (its compare.csv row, its continuous.csv row, its plan time per interval
/// in ms).
fn row<'py>(py: Python<'py>, r: &RunResult) -> PyResult<Bound<'py, PyTuple>> {
    let ms: Vec<f64> = r.plan_ms().collect();
    PyTuple::new(
        py,
        [
            cells(py, &run_cells(r))?.into_any(),
            cells(py, &continuous_cells(r))?.into_any(),
            PyList::new(py, ms)?.into_any(),
        ],
    )
}

/// The names of compare.csv's and continuous.csv's columns.
#[pyfunction]
pub fn columns() -> (Vec<&'static str>, Vec<&'static str>) {
    (RUNS_HEADER.to_vec(), CONTINUOUS_HEADER.to_vec())
}

/// Checks an experiment (planners named once, 1 ≤ runs ≤ 10⁶, a valid scenario) and returns
/// its planners' names; raises as `umbra.compare` would.
#[pyfunction]
#[pyo3(signature = (scenario, planners, runs, seed=None))]
pub fn check_compare(
    scenario: &PyScenario,
    planners: &Bound<'_, PyAny>,
    runs: i64,
    seed: Option<u64>,
) -> PyResult<Vec<String>> {
    let runs = run_count(runs)?;
    let errors = ErrorSlot::default();
    let (s, factories) = setup(scenario, planners, seed, &errors)?;
    experiment::check_experiment(&factories, runs).map_err(|e| raise(e, &errors))?;
    s.validate().map_err(|e| scenario_error(&e, None))?;
    Ok(factories.iter().map(|f| f.name().to_string()).collect())
}

/// Every run of `umbra compare` on this machine (rayon, `threads` workers; the GIL released
/// while the built-in planners fly), in (planner, run) order.
#[pyfunction]
#[pyo3(signature = (scenario, planners, runs, seed=None, threads=None))]
pub fn compare_rows<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    planners: &Bound<'py, PyAny>,
    runs: i64,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let runs = run_count(runs)?;
    let errors = ErrorSlot::default();
    let (s, factories) = setup(scenario, planners, seed, &errors)?;
    let (results, _) = py.detach(|| with_threads(threads, || experiment::compare(&s, &factories, runs, &())))?;
    let results = results.map_err(|e| raise(e, &errors))?;
    let list = PyList::empty(py);
    for r in &results {
        list.append(row(py, r)?)?;
    }
    Ok(list)
}

/// Run `run` (seed: the scenario's seed, or `seed`, plus `run`) of one planner: the task an
/// executor runs. The GIL is released while a built-in planner flies.
#[pyfunction]
#[pyo3(signature = (scenario, planner, run, seed=None, threads=None))]
pub fn fly_row<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    planner: &Bound<'py, PyAny>,
    run: usize,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyTuple>> {
    let errors = ErrorSlot::default();
    let list = PyList::new(py, [planner])?;
    let (s, factories) = setup(scenario, list.as_any(), seed, &errors)?;
    let (result, _) = py.detach(|| with_threads(threads, || experiment::fly_one(&s, &factories[0], run)))?;
    row(py, &result.map_err(|e| raise(e, &errors))?)
}
