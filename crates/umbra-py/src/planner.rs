//! Planners written in Python: any object with `plan(problem) -> controls`, flown through the
//! library's mission loop as a [`Planner`] like the built-in ones.
//!
//! Each interval the mission calls [`PyPlanner::plan`], which takes the GIL, hands the object a
//! [`PyProblem`], and turns the (L, N, 2) array of turn and climb choices it returns into a plan
//! with `umbra::plan::plan_from_controls` ((13) from the interval's start). A Python exception
//! or illegal controls end the mission (the plan is a [`PlanError::External`]); the caller
//! raises that error, not the mission's.

use crate::convert::{float_array, shape_error, states_array};
use crate::scenario::PyScenario;
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyArray3, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};
use umbra::model::Model;
use umbra::model::dynamics::{Choice, Control, UavState};
use umbra::plan::{IntervalPlan, IntervalProblem, PlanError, Planner, plan_from_controls};
use umbra::rng::{Purpose, Streams};
use umbra::scenario::Scenario;

/// The first error a Python planner raised, shared with whoever flies it.
pub type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

/// A Python object with `plan(problem)` (and optionally `reset()` and `name`) as a [`Planner`].
pub struct PyPlanner {
    obj: Py<PyAny>,
    name: String,
    error: ErrorSlot,
}

/// The name a Python planner's results carry: its `name` attribute, else its class's name.
pub fn planner_name(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if !obj.hasattr("plan")? || !obj.getattr("plan")?.is_callable() {
        return Err(PyTypeError::new_err(format!(
            "a planner is a built-in planner's name or an object with a method plan(problem) -> controls; got {}",
            obj.repr()?
        )));
    }
    match obj.getattr("name") {
        Ok(n) if n.extract::<String>().is_ok() => n.extract(),
        _ => Ok(obj.get_type().name()?.to_string()),
    }
}

impl PyPlanner {
    /// The planner that calls `obj`, recording its first error in `error`.
    pub fn new(obj: &Bound<'_, PyAny>, error: ErrorSlot) -> PyResult<Self> {
        Ok(Self { name: planner_name(obj)?, obj: obj.clone().unbind(), error })
    }

    fn fail(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    }

    fn failed(&self) -> bool {
        self.error.lock().map_or(true, |s| s.is_some())
    }

    fn call(&self, py: Python<'_>, problem: &IntervalProblem<'_>, streams: &Streams) -> PyResult<IntervalPlan> {
        let k = problem.interval();
        let p = PyProblem {
            scenario: PyScenario { inner: problem.scenario().clone() },
            start: problem.start().to_vec(),
            interval: k,
            first_step: problem.first_step(),
            thresholds_db: problem.thresholds_db(),
            seed: rand_seed(streams, k),
        };
        let controls = self.obj.bind(py).call_method1("plan", (p,))?;
        let controls = controls_from(problem.scenario(), &controls)?;
        let model = Model::new(problem.scenario());
        plan_from_controls(problem, &model, controls)
            .map_err(|e| PyValueError::new_err(format!("planner `{}`, interval {k}: {e}", self.name)))
    }
}

/// The seed a Python planner is given for interval `k`'s randomness: a draw from the run's
/// own stream for planners outside the library.
fn rand_seed(streams: &Streams, k: usize) -> u64 {
    use rand::Rng;
    streams.rng(Purpose::Other, k, 0).next_u64()
}

impl Planner for PyPlanner {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        // The mission stops with this error, and the caller raises the stored Python one.
        let external = |detail: String| PlanError::External { planner: self.name.clone(), detail };
        if self.failed() {
            return Err(external("a Python planner raised an error earlier".into()));
        }
        Python::attach(|py| self.call(py, problem, streams)).map_err(|e| {
            let detail = e.to_string();
            self.fail(e);
            external(detail)
        })
    }

    fn reset(&mut self) {
        let result = Python::attach(|py| -> PyResult<()> {
            let obj = self.obj.bind(py);
            if obj.hasattr("reset")? {
                obj.call_method0("reset")?;
            }
            Ok(())
        });
        if let Err(e) = result {
            self.fail(e);
        }
    }
}

/// (L, N, 2) turn and climb choices in {−1, 0, 1} as controls of (13), per UAV.
pub fn controls_from(scenario: &Scenario, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<Control>>> {
    let (l, n) = (scenario.mission.slots, scenario.uavs.len());
    let arr = float_array(obj, "controls")?;
    let view: PyReadonlyArray3<'_, f64> = arr.extract().map_err(|_| shape_error("controls", (l, n, 2), &arr))?;
    if view.shape() != [l, n, 2] {
        return Err(shape_error("controls", (l, n, 2), &arr));
    }
    let a = view.as_array();
    let choice = |k: usize, i: usize, c: usize| -> PyResult<Choice> {
        let v = a[[k, i, c]];
        Choice::from_sign(v as i64).filter(|_| v.fract() == 0.0).ok_or_else(|| {
            PyValueError::new_err(format!(
                "controls[{k}, {i}, {c}] (slot {}, `{}`, {}) = {v}: must be -1, 0 or 1",
                k + 1,
                scenario.uavs[i].name,
                if c == 0 { "turn u" } else { "climb w" }
            ))
        })
    };
    (0..n).map(|i| (0..l).map(|k| Ok(Control { turn: choice(k, i, 0)?, climb: choice(k, i, 1)? })).collect()).collect()
}

/// One interval for a Python planner to plan: its scenario, the team's start states, the
/// thresholds to meet, and a seed for the planner's own randomness.
#[pyclass(name = "Problem", module = "umbra", frozen)]
pub struct PyProblem {
    scenario: PyScenario,
    start: Vec<UavState>,
    interval: usize,
    first_step: usize,
    thresholds_db: Vec<f64>,
    seed: u64,
}

#[pymethods]
impl PyProblem {
    /// The scenario being flown.
    #[getter]
    fn scenario(&self) -> PyScenario {
        self.scenario.clone()
    }

    /// k, the interval's 0-based index.
    #[getter]
    fn interval(&self) -> usize {
        self.interval
    }

    /// The mission step of the interval's first slot, k·L + 1.
    #[getter]
    fn first_step(&self) -> usize {
        self.first_step
    }

    /// L, the slots to plan.
    #[getter]
    fn slots(&self) -> usize {
        self.scenario.inner.mission.slots
    }

    /// The team's states at the start of the interval, shape (N, 4): x, y, z (m), heading (rad).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let a = Array2::from_shape_fn((self.start.len(), 4), |(i, c)| {
            let s = &self.start[i];
            if c < 3 { s.position_m[c] } else { s.heading_rad }
        });
        PyArray2::from_owned_array(py, a)
    }

    /// C + `[planner] margin_db` at each slot l = 1..L, dB: the thresholds of (10) to plan for.
    #[getter]
    fn thresholds_db(&self) -> Vec<f64> {
        self.thresholds_db.clone()
    }

    /// A seed for the planner's own random draws in this interval (e.g.
    /// `numpy.random.default_rng(problem.seed)`): it depends on the run's seed and the
    /// interval only, so runs repeat wherever they run.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The states that `controls` ((L, N, 2) choices in {-1, 0, 1}) reach by (13) from the
    /// start, shape (L, N, 4). Raises `ValueError` for illegal controls (a climb that leaves
    /// the altitude band names the UAV and slot).
    fn fly<'py>(&self, py: Python<'py>, controls: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let s = &self.scenario.inner;
        let controls = controls_from(s, controls)?;
        let problem =
            IntervalProblem::new(s, &self.start, self.interval).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let plan =
            plan_from_controls(&problem, &Model::new(s), controls).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(states_array(py, &plan.states))
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem(interval {} of {}, steps {}..={}, {} UAVs)",
            self.interval,
            self.scenario.inner.mission.intervals,
            self.first_step,
            self.first_step + self.scenario.inner.mission.slots - 1,
            self.start.len()
        )
    }
}
