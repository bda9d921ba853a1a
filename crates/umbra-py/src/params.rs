//! `umbra.params()`: the library's declaration of every model, `[planner]` and `[execution]` key.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use umbra::scenario::params::{Default, PARAMS, Range};

/// Every declared key (the model's, `[planner]`'s and `[execution]`'s) as a dict: `key`,
/// `symbol`, `unit`, `label` (an axis label), `range` (text,
/// as in the README), `min`/`max` (numbers, or None for words and flags), `choices` (words, or
/// None), `default` (the value, or None when required or absent), `required`, `applies_to`
/// and `doc`.
#[pyfunction]
pub fn params(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for p in PARAMS {
        let d = PyDict::new(py);
        d.set_item("key", p.key)?;
        d.set_item("symbol", p.symbol)?;
        d.set_item("unit", p.unit)?;
        d.set_item("label", p.axis_label())?;
        d.set_item("range", p.range_text().replace("\\|", "|"))?;
        let (min, max, choices): (Option<f64>, Option<f64>, Option<Vec<&str>>) = match p.range {
            Range::Count { min, max } => (Some(min as f64), Some(max as f64), None),
            Range::Real { min, max, .. } => (Some(min), Some(max), None),
            Range::Word(words) => (None, None, Some(words.to_vec())),
            Range::Flag => (None, None, None),
        };
        d.set_item("min", min)?;
        d.set_item("max", max)?;
        d.set_item("choices", choices)?;
        match p.default {
            Default::Required | Default::Absent => d.set_item("default", py.None())?,
            Default::Count(v) => d.set_item("default", v)?,
            Default::Real(v) => d.set_item("default", v)?,
            Default::Word(w) => d.set_item("default", w)?,
            Default::Flag(b) => d.set_item("default", b)?,
        }
        d.set_item("required", matches!(p.default, Default::Required))?;
        d.set_item("applies_to", p.applies_to)?;
        d.set_item("doc", p.doc)?;
        out.append(d)?;
    }
    Ok(out)
}
