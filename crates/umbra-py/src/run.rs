//! `umbra.run`, `umbra.Run`, `umbra.evaluate` and `umbra.read_trajectory`.

use crate::convert::{err, json, records, track_array, trajectory_array, trajectory_from};
use crate::planner::{ErrorSlot, PyPlanner};
use crate::scenario::{PyScenario, key_error, scenario_error};
use numpy::PyArray3;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::PathBuf;
use umbra::evaluate::continuous::{ContinuousEvaluation, evaluate_record, evaluate_segments, segment_samples_per_slot};
use umbra::format::run as files;
use umbra::mission::{self, MissionRecord};
use umbra::plan::{self, Planner};
use umbra::scenario::disturbances::{self, Disturbance};
use umbra::scenario::{PlannerKind, Scenario};
use umbra::{Evaluation, evaluate as evaluate_trajectory};

/// `[execution]` keys `umbra.run` takes as keyword arguments; all but `fine_step_s` are
/// disturbances ([`disturbances::Disturbance`]), which only a `flight` run flies.
const EXECUTION_OPTIONS: [&str; 6] = ["fine_step_s", "wind_mps", "wind_dir_deg", "gust_mps", "gust_tau_s", "noise_m"];
/// `[planner]` keys `umbra.run` takes as keyword arguments.
const PLANNER_OPTIONS: [&str; 8] =
    ["samples", "paths", "combinations", "budget_nodes", "budget_s", "search_nodes", "margin_db", "margin_m"];

/// One flown mission: what was flown, the evaluator's figures, and every file `umbra run`
/// writes for it.
#[pyclass(name = "Run", module = "umbra", frozen)]
pub struct PyRun {
    scenario: Scenario,
    record: MissionRecord,
    eval: Evaluation,
    continuous: ContinuousEvaluation,
    threads: usize,
}

/// A planner argument as a library planner, with the slot its Python errors go to.
pub fn planner_of(
    scenario: &Scenario,
    planner: Option<&Bound<'_, PyAny>>,
    errors: &ErrorSlot,
) -> PyResult<Box<dyn Planner>> {
    match planner {
        None => plan::build(scenario).map_err(|e| scenario_error(&e, None)),
        Some(p) if p.is_instance_of::<PyString>() => {
            let name: String = p.extract()?;
            let kind = kind_of(&name)?;
            plan::build_as(kind, scenario).map_err(|e| scenario_error(&e, None))
        }
        Some(p) => Ok(Box::new(PyPlanner::new(p, errors.clone())?)),
    }
}

/// A built-in planner's kind by name ([`umbra::experiment::planner_kind`]).
pub fn kind_of(name: &str) -> PyResult<PlannerKind> {
    umbra::experiment::planner_kind(name).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The scenario a run flies: `seed`, `execution` and the keyword options applied.
fn scenario_for(
    py: Python<'_>,
    scenario: &PyScenario,
    seed: Option<u64>,
    execution: Option<&str>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let mut pairs = Vec::new();
    let mut given = Vec::new();
    if let Some(kind) = execution {
        pairs.push(("execution.kind".to_string(), PyString::new(py, kind).into_any()));
    }
    for (k, v) in options.into_iter().flat_map(|d| d.iter()) {
        let k: String = k.extract()?;
        let key = if EXECUTION_OPTIONS.contains(&k.as_str()) {
            given.extend(Disturbance::from_key(&k));
            format!("execution.{k}")
        } else if PLANNER_OPTIONS.contains(&k.as_str()) {
            format!("planner.{k}")
        } else {
            return Err(PyTypeError::new_err(format!(
                "run() got an unexpected keyword argument `{k}`; options are {} (execution) and {} (planner)",
                EXECUTION_OPTIONS.join(", "),
                PLANNER_OPTIONS.join(", ")
            )));
        };
        pairs.push((key, v));
    }
    let mut s = if pairs.is_empty() { scenario.inner.clone() } else { scenario.overridden(pairs)? };
    if let disturbances::Check::Error(u) = disturbances::check(&s.execution, &given) {
        let k = u.disturbance.key();
        return Err(key_error(
            &format!("execution.{k}"),
            format!("`{k}` has no effect with execution `{}`; pass execution=\"flight\"", u.kind),
        ));
    }
    if let Some(seed) = seed {
        s.mission.seed = seed;
    }
    Ok(s)
}

/// Runs `f` on a rayon pool of `threads` workers (all cores when `None`); returns its result
/// and the worker count.
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<(T, usize)> {
    match threads {
        None => Ok((f(), rayon::current_num_threads())),
        Some(0) => Err(PyValueError::new_err("threads must be at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(err)?;
            Ok(pool.install(|| (f(), rayon::current_num_threads())))
        }
    }
}

/// Plans and flies `scenario` as `umbra run` does, and evaluates what was flown.
///
/// `planner` is a built-in planner's name (`rrt`, `rrt-paper`, `random`, `complete`), an
/// object with `plan(problem) -> controls` (an (L, N, 2) array of turn and climb choices in
/// {-1, 0, 1} for (13)), or None for the scenario's `[planner] kind`. `seed` (default: the
/// scenario's) seeds every random stream. `execution` is `ideal` (fly (13) exactly) or
/// `flight` (model (1) with a tracking controller); its keyword options are `fine_step_s`,
/// `wind_mps`, `wind_dir_deg`, `gust_mps`, `gust_tau_s`, `noise_m`, and the planner's are
/// `samples`, `paths`, `combinations`, `budget_nodes`, `budget_s`, `search_nodes`,
/// `margin_db`, `margin_m` (the scenario keys of the same names). `threads` is the planner's
/// worker count (default: all cores); results do not depend on it. The GIL is released while
/// the built-in planners plan and the evaluator runs.
#[pyfunction]
#[pyo3(signature = (scenario, planner=None, *, seed=None, execution=None, threads=None, **options))]
pub fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: Option<&Bound<'_, PyAny>>,
    seed: Option<u64>,
    execution: Option<&str>,
    threads: Option<usize>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let mut s = scenario_for(py, scenario, seed, execution, options)?;
    if let Some(p) = planner.filter(|p| p.is_instance_of::<PyString>()) {
        s.planner.kind = kind_of(&p.extract::<String>()?)?;
    }
    let errors = ErrorSlot::default();
    let mut planner = planner_of(&s, planner, &errors)?;
    let (flown, threads) = py.detach(|| {
        with_threads(threads, || -> Result<_, String> {
            let record = mission::fly(&s, planner.as_mut()).map_err(|e| e.to_string())?;
            let eval = evaluate_trajectory(&s, &record.trajectory).map_err(|e| e.to_string())?;
            let continuous = evaluate_record(&s, &record).map_err(|e| e.to_string())?;
            Ok((record, eval, continuous))
        })
    })?;
    if let Some(e) = errors.lock().ok().and_then(|mut e| e.take()) {
        return Err(e);
    }
    let (record, eval, continuous) = flown.map_err(PyValueError::new_err)?;
    Ok(PyRun { scenario: s, record, eval, continuous, threads })
}

#[pymethods]
impl PyRun {
    /// What was flown, shape (K·L + 1, N, 4): x, y, z (m) and heading (rad) of each UAV at
    /// steps 0..K·L (step 0 is the start); trajectory.csv as an array.
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        trajectory_array(py, &self.record.trajectory)
    }

    /// `flight` runs: the fine-step track, shape (instants, N, 5): x, y, z (m), heading (rad)
    /// and airspeed v of (1) (m/s) at t = 0, h, 2h, …, K·L·τ (track.csv as an array); None
    /// for `ideal` runs.
    #[getter]
    fn track<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray3<f64>>> {
        self.record.track.as_ref().map(|t| track_array(py, t))
    }

    /// The fine step h of `track`, s; None for `ideal` runs.
    #[getter]
    fn track_step_s(&self) -> Option<f64> {
        self.record.track.as_ref().map(|t| t.step_s)
    }

    /// metrics.json as a dict: E (`eavesdropping_ratio`, the share of steps meeting (10)), D
    /// (`mean_disguise`, the mean of (7)), the objective (9), the margins of (10)–(12), the
    /// violations, `per_uav`, `per_node` and the between-slot `continuous` figures.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text =
            files::metrics_json(&self.scenario, &self.eval, Some(&self.record), Some(&self.continuous)).map_err(err)?;
        json(py, &text)
    }

    /// intervals.csv as a list of dicts, one per interval: `status` and `cause` (the planner's),
    /// the evaluator's `objective` (9), margins of (10)–(12) and `feasible`, and `bound`, `gap`,
    /// `nodes` for exhaustive search (None otherwise).
    #[getter]
    fn intervals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        records(py, &files::INTERVALS_HEADER, &files::interval_cells(&self.scenario, &self.eval, &self.record))
    }

    /// Wall-clock planning time of each interval, ms (timing.json's `per_interval_ms`).
    #[getter]
    fn plan_ms(&self) -> Vec<f64> {
        self.record.intervals.iter().map(|i| i.plan_time.as_secs_f64() * 1e3).collect()
    }

    /// The planner's name.
    #[getter]
    fn planner(&self) -> &str {
        &self.record.planner
    }

    /// The run's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.record.seed
    }

    /// The scenario as run (with the planner, seed and options applied).
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario { inner: self.scenario.clone() }
    }

    /// Writes exactly the files `umbra run` writes (trajectory.csv, track.csv for `flight`,
    /// metrics.json, intervals.csv, timing.json, scenario.toml) into `dir`, replacing a
    /// directory Umbra wrote whole; returns their names. Raises `FileExistsError` for a
    /// non-empty directory Umbra did not write.
    fn save(&self, dir: PathBuf) -> PyResult<Vec<&'static str>> {
        let files =
            files::run_files(&self.scenario, &self.record, &self.eval, &self.continuous, self.threads).map_err(err)?;
        crate::save::save(&dir, &files)?;
        Ok(files.iter().map(|(n, _)| *n).collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "Run({} · {} · seed {}: E = {:.3}, D = {:.4})",
            self.scenario.name,
            self.record.planner,
            self.record.seed,
            self.eval.eavesdropping_ratio,
            self.eval.mean_disguise
        )
    }
}

/// Recomputes every metric of any trajectory of shape (K·L + 1, N, 4) (x, y, z, heading per
/// step and UAV, e.g. from your own planner) against `scenario`, as `umbra evaluate --json`
/// does: metrics.json's keys (E, D, (9), the margins of (10)–(12), violations) plus
/// `violation_list`, every broken constraint by step, pair or node. Releases the GIL.
#[pyfunction]
pub fn evaluate<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    trajectory: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let s = &scenario.inner;
    let t = trajectory_from(s, trajectory)?;
    let text = py
        .detach(|| -> Result<String, String> {
            let eval = evaluate_trajectory(s, &t).map_err(|e| e.to_string())?;
            let between = evaluate_segments(s, &t, segment_samples_per_slot(s)).map_err(|e| e.to_string())?;
            files::metrics_json(s, &eval, None, Some(&between)).map_err(|e| e.to_string())
        })
        .map_err(|e| PyValueError::new_err(format!("trajectory: {e}")))?;
    json(py, &text)
}

/// Reads a trajectory.csv (as `umbra run` writes it) for `scenario` as an array of shape
/// (K·L + 1, N, 4). Raises `ValueError` naming the line and column of a bad row.
#[pyfunction]
pub fn read_trajectory<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    path: PathBuf,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(&path).map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{shown}: {e}")))?;
    let t = files::read_trajectory_csv(&bytes, &scenario.inner)
        .map_err(|e| PyValueError::new_err(format!("{shown}: {e}")))?;
    Ok(trajectory_array(py, &t))
}
