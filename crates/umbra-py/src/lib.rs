//! `umbra._umbra`, the native module of the `umbra` Python package: a thin layer over the
//! `umbra` library. Scenarios, runs, the evaluator, Python planners flown through the
//! library's mission loop, the per-run tasks of experiments and the paper's experiments; planning and evaluation
//! release the GIL. The package's public names are re-exported by `python/umbra/__init__.py`
//! and typed in `python/umbra/_umbra.pyi`.

mod convert;
mod experiment;
mod params;
mod planner;
mod reproduce;
mod run;
mod save;
mod scenario;

use pyo3::prelude::*;

pyo3::create_exception!(
    umbra,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario (or an override of one of its keys) that is not valid. `key` is the dotted key \
     it concerns (`uav[1].speed_mps`, empty for the whole document), `line` the 1-based line in \
     the file or text where known (else None), `path` the file where one was read (else None)."
);

/// The native part of the `umbra` package (Huang, Savkin & Ni, IEEE TVT 2021).
#[pymodule]
fn _umbra(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<run::PyRun>()?;
    m.add_class::<planner::PyProblem>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(run::read_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::compare_rows, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::fly_row, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::columns, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::check_compare, m)?)?;
    m.add_function(wrap_pyfunction!(params::params, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::reproduce, m)?)?;
    Ok(())
}
