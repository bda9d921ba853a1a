//! Between the library's values and Python's: trajectories and tracks as NumPy arrays, table
//! cells as Python scalars, JSON as dicts.

use numpy::ndarray::Array3;
use numpy::{PyArray3, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use umbra::Scenario;
use umbra::execution::FineTrack;
use umbra::format::Cell;
use umbra::mission::Trajectory;
use umbra::model::dynamics::UavState;

/// A trajectory as an array of shape (K·L + 1, N, 4): x, y, z (m) and heading (rad) of each UAV
/// at each step.
pub fn trajectory_array<'py>(py: Python<'py>, t: &Trajectory) -> Bound<'py, PyArray3<f64>> {
    states_array(py, &t.states)
}

/// Per-UAV rows of states (`rows[i][k]`) as an array of shape (k, i, 4): x, y, z, heading.
pub fn states_array<'py>(py: Python<'py>, rows: &[Vec<UavState>]) -> Bound<'py, PyArray3<f64>> {
    let steps = rows.first().map_or(0, Vec::len);
    let a = Array3::from_shape_fn((steps, rows.len(), 4), |(k, i, c)| {
        let s = &rows[i][k];
        if c < 3 { s.position_m[c] } else { s.heading_rad }
    });
    PyArray3::from_owned_array(py, a)
}

/// A fine track as an array of shape (instants, N, 5): x, y, z (m), heading (rad) and airspeed
/// (m/s) of each UAV at each fine instant (track.csv's columns).
pub fn track_array<'py>(py: Python<'py>, t: &FineTrack) -> Bound<'py, PyArray3<f64>> {
    let a = Array3::from_shape_fn((t.instants(), t.samples.len(), 5), |(k, i, c)| {
        let s = &t.samples[i][k];
        match c {
            0..=2 => s.position_m[c],
            3 => s.heading_rad,
            _ => s.speed_mps,
        }
    });
    PyArray3::from_owned_array(py, a)
}

/// Any array-like of shape (K·L + 1, N, 4) for `scenario` as a trajectory (converted to
/// float64; any other shape is a `ValueError` that names the expected one).
pub fn trajectory_from(scenario: &Scenario, obj: &Bound<'_, PyAny>) -> PyResult<Trajectory> {
    let expected = (scenario.mission.total_steps() + 1, scenario.uavs.len(), 4);
    let arr = float_array(obj, "trajectory")?;
    let view: PyReadonlyArray3<'_, f64> = arr.extract().map_err(|_| shape_error("trajectory", expected, &arr))?;
    if view.shape() != [expected.0, expected.1, expected.2] {
        return Err(shape_error("trajectory", expected, &arr));
    }
    let a = view.as_array();
    let states = (0..expected.1)
        .map(|i| {
            (0..expected.0)
                .map(|k| UavState { position_m: [a[[k, i, 0]], a[[k, i, 1]], a[[k, i, 2]]], heading_rad: a[[k, i, 3]] })
                .collect()
        })
        .collect();
    Ok(Trajectory { states })
}

/// `numpy.asarray(obj, dtype=float64)`, or a `ValueError` naming `what`.
pub fn float_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    np.call_method("asarray", (obj,), Some(&kwargs))
        .map_err(|e| PyValueError::new_err(format!("{what}: cannot be read as an array of numbers: {e}")))
}

/// "`what` must have shape (a, b, c) = (…), got (…)".
pub fn shape_error(what: &str, expected: (usize, usize, usize), got: &Bound<'_, PyAny>) -> PyErr {
    let shape = got.getattr("shape").map_or("unknown".to_string(), |s| s.to_string());
    let names = if what == "controls" { "(L, N, 2)" } else { "(K·L + 1, N, 4)" };
    PyValueError::new_err(format!(
        "{what} must have shape {names} = ({}, {}, {}) for this scenario, got {shape}",
        expected.0, expected.1, expected.2
    ))
}

/// A table row as Python scalars: str, int, float, bool, or None for an empty cell.
pub fn cells<'py>(py: Python<'py>, row: &[Cell]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for c in row {
        match c {
            Cell::Text(t) => list.append(t)?,
            Cell::Int(i) => list.append(i)?,
            Cell::Num(x) => list.append(x)?,
            Cell::Bool(b) => list.append(b)?,
            Cell::Empty => list.append(py.None())?,
        }
    }
    Ok(list)
}

/// Rows of cells under `header` as a list of dicts.
pub fn records<'py>(py: Python<'py>, header: &[&str], rows: &[Vec<Cell>]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for row in rows {
        let d = PyDict::new(py);
        for (k, v) in header.iter().zip(cells(py, row)?.iter()) {
            d.set_item(k, v)?;
        }
        list.append(d)?;
    }
    Ok(list)
}

/// JSON text as Python objects (`json.loads`).
pub fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A library error as a Python exception of `kind`.
pub fn err<E: std::fmt::Display>(e: E) -> PyErr {
    PyValueError::new_err(e.to_string())
}
