//! `umbra.Scenario`: the library's validated scenario, read from TOML, written back, overridden.

use crate::ScenarioError as PyScenarioError;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple, PyType};
use umbra::{Scenario, ScenarioError};

/// A validated scenario: the team, the nodes, the channel (3), the constraints (10)–(12), the
/// mission's K intervals of L slots, the planner's settings and `[execution]`. Immutable:
/// `with_overrides` returns a new one.
#[pyclass(name = "Scenario", module = "umbra", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyScenario {
    pub inner: Scenario,
}

/// `ScenarioError` with the key and line of `e`, its message prefixed by `path` when given.
pub fn scenario_error(e: &ScenarioError, path: Option<&str>) -> PyErr {
    let message = match path {
        Some(p) => format!("{p}: {e}"),
        None => e.to_string(),
    };
    let err = PyScenarioError::new_err(message);
    Python::attach(|py| {
        let v = err.value(py);
        // Setting attributes on a fresh exception instance cannot fail.
        let _ = v.setattr("key", e.key.as_str());
        let _ = v.setattr("line", e.line);
        let _ = v.setattr("path", path);
    });
    err
}

/// A `ScenarioError` about `key` with no line.
pub fn key_error(key: &str, message: impl Into<String>) -> PyErr {
    scenario_error(&ScenarioError::new(key, message), None)
}

/// The TOML text of a Python value for an override: numbers, booleans, strings (quoted), and
/// lists and dicts of them.
pub fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    use toml::Value;
    Ok(if v.is_instance_of::<PyBool>() {
        Value::Boolean(v.extract()?)
    } else if v.is_instance_of::<PyInt>() {
        Value::Integer(v.extract().map_err(|_| key_error(key, "integer out of range"))?)
    } else if v.is_instance_of::<PyFloat>() {
        Value::Float(v.extract()?)
    } else if v.is_instance_of::<PyString>() {
        Value::String(v.extract()?)
    } else if let Ok(list) = v.cast::<PyList>() {
        Value::Array(list.iter().map(|x| toml_value(key, &x)).collect::<PyResult<_>>()?)
    } else if let Ok(t) = v.cast::<PyTuple>() {
        Value::Array(t.iter().map(|x| toml_value(key, &x)).collect::<PyResult<_>>()?)
    } else if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, toml_value(key, &x)?);
        }
        Value::Table(t)
    } else if let Ok(i) = v.call_method0("__index__").and_then(|i| i.extract::<i64>()) {
        // NumPy integers and other integer types.
        Value::Integer(i)
    } else if let Ok(f) = v.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
        // Other numbers.
        Value::Float(f)
    } else {
        return Err(key_error(
            key,
            format!(
                "cannot use a value of type {} (give a number, bool, str, or a list of them)",
                v.get_type().name()?
            ),
        ));
    })
}

impl PyScenario {
    /// This scenario with `(key, value)` overrides applied, each value a Python object.
    pub fn overridden<'py>(&self, pairs: impl IntoIterator<Item = (String, Bound<'py, PyAny>)>) -> PyResult<Scenario> {
        let mut texts = Vec::new();
        for (k, v) in pairs {
            let text = toml_value(&k, &v)?.to_string();
            texts.push((k, text));
        }
        self.inner
            .with_overrides(texts.iter().map(|(k, v)| (k.as_str(), v.as_str())))
            .map_err(|e| scenario_error(&e, None))
    }
}

#[pymethods]
impl PyScenario {
    /// Reads and validates a scenario file (TOML, the schema in the README). Raises
    /// `ScenarioError` naming the key and line, `FileNotFoundError` for a missing file. The
    /// scenario's warnings (e.g. a heading beyond ±2π) are issued as `UserWarning`s.
    #[classmethod]
    fn load(_cls: &Bound<'_, PyType>, py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(format!("{shown}: {e}")),
            _ => PyOSError::new_err(format!("{shown}: {e}")),
        })?;
        let (inner, warnings) =
            Scenario::from_toml_str_with_warnings(&text).map_err(|e| scenario_error(&e, Some(&shown)))?;
        for w in warnings {
            let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
            PyErr::warn(py, &category, &std::ffi::CString::new(format!("{shown}: {w}")).unwrap_or_default(), 1)?;
        }
        Ok(Self { inner })
    }

    /// Parses and validates a scenario from TOML text. Raises `ScenarioError` naming the key
    /// and line.
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, PyType>, text: &str) -> PyResult<Self> {
        Scenario::from_toml_str(text).map(|inner| Self { inner }).map_err(|e| scenario_error(&e, None))
    }

    /// The scenario as TOML text; `Scenario.from_toml(s.to_toml()) == s`.
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// A new scenario with keys overridden, e.g. `{"planner.samples": 1000,
    /// "uav[1].speed_mps": 20}` (dotted paths, arrays indexed from 0, as `--set`), validated
    /// as a file is. Raises `ScenarioError` naming the key.
    fn with_overrides(&self, overrides: &Bound<'_, PyAny>) -> PyResult<Self> {
        let pairs = overrides
            .call_method0("items")?
            .try_iter()?
            .map(|kv| kv?.extract::<(String, Bound<'_, PyAny>)>())
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Self { inner: self.overridden(pairs)? })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The UAVs' names, in team order (index i).
    #[getter]
    fn uavs(&self) -> Vec<String> {
        self.inner.uavs.iter().map(|u| u.name.clone()).collect()
    }

    /// The nodes' names, in scenario order (index j).
    #[getter]
    fn nodes(&self) -> Vec<String> {
        self.inner.nodes.iter().map(|n| n.name.clone()).collect()
    }

    /// K, the planning intervals.
    #[getter]
    fn intervals(&self) -> usize {
        self.inner.mission.intervals
    }

    /// L, the slots per interval.
    #[getter]
    fn slots(&self) -> usize {
        self.inner.mission.slots
    }

    /// τ, the slot length, s.
    #[getter]
    fn slot_s(&self) -> f64 {
        self.inner.mission.slot_s
    }

    /// The seed every random stream of a run derives from.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.mission.seed
    }

    /// `[planner] kind`: the planner a run flies when none is named.
    #[getter]
    fn planner(&self) -> &'static str {
        self.inner.planner.kind.name()
    }

    /// `[execution] kind`: `ideal` or `flight`.
    #[getter]
    fn execution(&self) -> &'static str {
        self.inner.execution.kind.name()
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Scenario({:?}: {} UAVs, {} nodes, K = {}, L = {}, planner {}, seed {})",
            s.name,
            s.uavs.len(),
            s.nodes.len(),
            s.mission.intervals,
            s.mission.slots,
            s.planner.kind,
            s.mission.seed
        )
    }

    /// Pickles as its TOML text, so scenarios travel to worker processes.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((slf.get_type().getattr("from_toml")?, (slf.get().inner.to_toml_string(),)))
    }
}
