//! The speed field (`platoon_lab::field`, the CLI's `field`): Edie's speed, flow and density
//! per time × space cell of a simulated run or an NGSIM lane, as numpy arrays.

use crate::convert::{core_error, matrix, model_spec, scenario, to_py, value_error, vector};
use crate::interrupt::detached;
use platoon_lab::analysis::field::FieldRequest;
use platoon_lab::field::{self as lab, FieldResult};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// One source of a field, or a message saying which to give.
const SOURCES: &str =
    "field: give model= (a simulated run) or ngsim= (an NGSIM file, with lane= and location=)";

/// The CLI's `field --json` document with `t_edges`, `x_edges` as numpy arrays and `speed`,
/// `flow`, `density` as numpy arrays [time cell, space cell], NaN where the document has
/// null (no vehicle). See the Python wrapper for the arguments.
#[pyfunction]
#[pyo3(signature = (
    model=None, params=None, scenario=None, seed=1, *, interval=None, cell=None, window=None,
    space=None, ngsim=None, location=None, lane=None, period=1
))]
#[allow(clippy::too_many_arguments)]
pub fn field<'py>(
    py: Python<'py>,
    model: Option<&str>,
    params: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    seed: u64,
    interval: Option<f64>,
    cell: Option<(f64, f64)>,
    window: Option<(f64, f64)>,
    space: Option<(f64, f64)>,
    ngsim: Option<PathBuf>,
    location: Option<String>,
    lane: Option<u8>,
    period: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let request = FieldRequest {
        cell,
        window,
        space,
    };
    request.check().map_err(value_error)?;
    let r: FieldResult = match (model, ngsim) {
        (Some(model), None) => {
            let spec = model_spec(model, params)?;
            let mut s = self::scenario(scenario)?;
            // As the CLI's --window: the field's window is the scenario's std window too.
            if let Some(w) = window {
                s.window = w;
            }
            detached(py, move || {
                lab::simulated_field(&spec, &s, seed, interval, &request)
            })?
            .map_err(core_error)?
        }
        (None, Some(path)) => {
            let ds = crate::ngsim::parse(py, path, location.clone(), lane, false)?;
            detached(py, move || {
                lab::chosen_lane_field(&ds, location.as_deref(), period, lane, &request)
            })?
            .map_err(core_error)?
        }
        _ => return Err(value_error(SOURCES)),
    };
    let out = to_py(py, &r)?.cast_into::<PyDict>()?;
    let f = &r.field;
    out.set_item("t_edges", vector(py, f.t_edges.clone()))?;
    out.set_item("x_edges", vector(py, f.x_edges.clone()))?;
    let (nt, nx) = (f.t_edges.len() - 1, f.x_edges.len() - 1);
    for (key, q) in [
        ("speed", &f.speed),
        ("flow", &f.flow),
        ("density", &f.density),
    ] {
        let flat: Vec<f64> = q.iter().flatten().map(|v| v.unwrap_or(f64::NAN)).collect();
        out.set_item(key, matrix(py, flat, nt, nx)?)?;
    }
    Ok(out)
}
