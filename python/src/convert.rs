//! Python values to the core's request types and back.

use numpy::{PyArray1, PyArrayMethods};
use platoon_lab::budget;
use platoon_lab::models::{ModelSpec, ParamError};
use platoon_lab::sim::Scenario;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyTuple};
use serde::Serialize;
use std::fmt::Display;

/// `ValueError` carrying the core's message, a limit's way out spelled for Python
/// (`platoon_lab.set_limits(seeds=N)`, not the CLI's `--limit seeds=N`).
pub fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(budget::python_raise_hint(&e.to_string()))
}

/// A core error as Python's: `MemoryError` for memory that could not be allocated,
/// `KeyboardInterrupt` for work stopped before its end, else [`value_error`].
pub fn core_error(e: ParamError) -> PyErr {
    if e.is_out_of_memory() {
        PyMemoryError::new_err(budget::python_raise_hint(&e.message))
    } else if e.is_stopped() {
        PyKeyboardInterrupt::new_err(e.message)
    } else {
        value_error(e)
    }
}

/// A Python number as a float, refused (naming it `what`) when it is a bool (`True` is an
/// int to Python, never a parameter value), an int too large for a float, or not a number.
pub fn number(v: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if v.is_instance_of::<PyBool>() {
        return Err(value_error(format!(
            "{what}: expected a number, got bool ({})",
            if v.is_truthy()? { "True" } else { "False" }
        )));
    }
    v.extract::<f64>().map_err(|_| {
        if v.is_instance_of::<PyInt>() {
            // Digits from the bit length: str() of a huge int may itself be refused.
            let bits: u64 = v
                .call_method0("bit_length")
                .and_then(|b| b.extract())
                .unwrap_or(0);
            value_error(format!(
                "{what}: the int of about 10^{} is too large for a float (at most about 1.8e308)",
                (bits as f64 * std::f64::consts::LOG10_2).floor()
            ))
        } else {
            value_error(format!("{what}: expected a number, got {}", type_name(v)))
        }
    })
}

/// The preset of `model` with `params` (a mapping NAME -> number) applied in order; the core
/// refuses unknown names and values outside their range.
pub fn model_spec(model: &str, params: Option<&Bound<'_, PyAny>>) -> PyResult<ModelSpec> {
    let mut spec = ModelSpec::preset(model).map_err(value_error)?;
    if let Some(params) = params.filter(|p| !p.is_none()) {
        for (name, value) in overrides(params, "params")? {
            spec.set(&name, value).map_err(value_error)?;
        }
    }
    Ok(spec)
}

/// The (name, value) pairs of a mapping of parameter overrides; `what` names it in errors.
pub fn overrides(params: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<(String, f64)>> {
    let dict = params.cast::<PyDict>().map_err(|_| {
        value_error(format!(
            "{what}: expected a dict of parameter name -> number, got {}",
            type_name(params)
        ))
    })?;
    dict.iter()
        .map(|(k, v)| {
            let name: String = k
                .extract()
                .map_err(|_| value_error(format!("{what}: parameter names must be strings")))?;
            let value = number(&v, &format!("{what}[{name:?}]"))?;
            Ok((name, value))
        })
        .collect()
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A scenario from a dict in the core's serde form (`{"n_vehicles": 95, "leader_speed": 10.5,
/// "window": [300, 1500], "perturbation": {"kind": "pulse", ...}}`); `None` is the paper's.
pub fn scenario(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Scenario> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(Scenario::default()),
        Some(o) => {
            let mut s = pythonize::depythonize::<Scenario>(o)
                .map_err(|e| value_error(format!("scenario: {e}")))?;
            // Without a window, the std window follows the duration, as the CLI's does.
            let has = |key: &str| o.get_item(key).is_ok_and(|v| !v.is_none());
            if has("duration") && !has("window") {
                s.window = platoon_lab::sim::paper::default_window(s.duration);
            }
            Ok(s)
        }
    }
}

/// A core value as Python values (dicts, lists, floats) through its serde form.
pub fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    lists(pythonize::pythonize(py, value).map_err(value_error)?)
}

/// `value` with every tuple (pythonize's form of a fixed-size array such as a fit's
/// coefficients) made a list, inside dicts and lists too: the same shape as the CLI's JSON.
fn lists(value: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    if let Ok(t) = value.cast::<PyTuple>() {
        let items = t.iter().map(lists).collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(value.py(), items)?.into_any());
    }
    if let Ok(l) = value.cast::<PyList>() {
        for i in 0..l.len() {
            l.set_item(i, lists(l.get_item(i)?)?)?;
        }
    } else if let Ok(d) = value.cast::<PyDict>() {
        for (k, v) in d.iter() {
            d.set_item(k, lists(v)?)?;
        }
    }
    Ok(value)
}

/// A row-major `rows × cols` float64 array.
pub fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data)
        .reshape([rows, cols])?
        .into_any())
}

/// A 1-D array.
pub fn vector<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, data).into_any()
}
