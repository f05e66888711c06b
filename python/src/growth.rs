//! Growth along the platoon: the empirical transfer function from car K − 1 to car K
//! (`platoon_lab::growth`, the CLI's `transfer`), of a simulated run, a platoon CSV or
//! arrays.

use crate::convert::{model_spec, number, scenario, to_py, value_error, vector};
use crate::interrupt::detached;
use platoon_lab::budget::Limits;
use platoon_lab::growth::{self, Transfer};
use platoon_lab::ngsim::{self, SpeedUnit};
use platoon_lab::sim::paper;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The one source a transfer is asked of, or a message saying which to give.
const SOURCES: &str = "transfer: give model= (a simulated platoon), platoon= (a CSV file with \
time_col= and speed_cols=) or time= and speeds= (a measured platoon as arrays), exactly one";

/// The transfer from car `car − 1` to car `car` (2 = the first follower): Welch's gain,
/// phase and coherence of their speeds over a window, beside the model's linear |H(jω)|
/// where it has one (the CLI's `transfer --json`). See the Python wrapper for the arguments.
#[pyfunction]
#[pyo3(signature = (
    model=None, params=None, scenario=None, seed=1, *, car=2, window=None, segment=None,
    platoon=None, time_col=None, speed_cols=None, unit="m/s", time=None, speeds=None
))]
#[allow(clippy::too_many_arguments)]
pub fn transfer<'py>(
    py: Python<'py>,
    model: Option<&str>,
    params: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    seed: u64,
    car: i64,
    window: Option<(f64, f64)>,
    segment: Option<&Bound<'py, PyAny>>,
    platoon: Option<PathBuf>,
    time_col: Option<String>,
    speed_cols: Option<&Bound<'py, PyAny>>,
    unit: &str,
    time: Option<Vec<f64>>,
    speeds: Option<Vec<Vec<f64>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let car = usize::try_from(car).map_err(|_| {
        value_error(format!(
            "car: {car} is not a car number (the follower K, from 2)"
        ))
    })?;
    let segment = segment
        .filter(|s| !s.is_none())
        .map(|s| number(s, "segment"))
        .transpose()?;
    let arrays = time.is_some() || speeds.is_some();
    let given = [model.is_some(), platoon.is_some(), arrays];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(value_error(SOURCES));
    }
    let t = if let Some(model) = model {
        let spec = model_spec(model, params)?;
        let has_perturbation = scenario
            .and_then(|s| s.cast::<PyDict>().ok())
            .is_some_and(|d| d.contains("perturbation").unwrap_or(false));
        let mut s = self::scenario(scenario)?;
        // As the CLI's: Figure 7's leader noise unless the scenario says otherwise, so that
        // there is something to transfer.
        if !has_perturbation {
            s.perturbation = paper::figure7_noise();
        }
        if let Some(w) = window {
            s.window = w;
        }
        s.trajectory_interval = 0.0;
        s.trace_cars = Vec::new();
        // The run is checked against the limits by the core before it allocates.
        detached(py, move || {
            growth::simulated_transfer(&spec, &s, seed, car, segment)
        })?
    } else {
        let (time, speeds) = match platoon {
            Some(path) => read_platoon(py, path, time_col, speed_cols, unit)?,
            None => arrays_platoon(time, speeds)?,
        };
        detached(py, move || {
            growth::measured_transfer(&time, &speeds, car, window, segment)
        })?
    };
    // The core's refusal, its parameter named as the CLI names it (`parameter `car`: ...`).
    result(py, t.map_err(value_error)?)
}

/// A platoon CSV's time column and speed columns (m/s, leader first), read as the CLI's
/// `transfer --platoon` reads them.
fn read_platoon(
    py: Python<'_>,
    path: PathBuf,
    time_col: Option<String>,
    speed_cols: Option<&Bound<'_, PyAny>>,
    unit: &str,
) -> PyResult<(Vec<f64>, Vec<Vec<f64>>)> {
    let need = |what: &str| value_error(format!("platoon: a platoon file needs {what}"));
    let time_col = time_col.ok_or_else(|| need("time_col="))?;
    let cols = crate::ngsim::columns(speed_cols.ok_or_else(|| need("speed_cols="))?, "speed_cols")?;
    let unit = SpeedUnit::parse_or_explain(unit).map_err(|e| value_error(format!("unit: {e}")))?;
    let limits = Limits::current();
    py.detach(|| -> Result<_, String> {
        let bytes = ngsim::read_capped_file(&path, &limits).map_err(|e| e.to_string())?;
        let name = ngsim::file_name(&path);
        let table = ngsim::read_columns(&bytes, &name, &time_col, &[("speed", &cols)])
            .map_err(|e| e.message)?;
        let k = unit.to_mps();
        let speeds = table.groups[0]
            .iter()
            .map(|c| c.values.iter().map(|v| v * k).collect())
            .collect();
        Ok((table.time, speeds))
    })
    .map_err(value_error)
}

/// A measured platoon given as arrays: both, of the same length.
fn arrays_platoon(
    time: Option<Vec<f64>>,
    speeds: Option<Vec<Vec<f64>>>,
) -> PyResult<(Vec<f64>, Vec<Vec<f64>>)> {
    let (Some(time), Some(speeds)) = (time, speeds) else {
        return Err(value_error(
            "transfer: a measured platoon as arrays needs both time= and speeds=",
        ));
    };
    if let Some(k) = speeds.iter().position(|s| s.len() != time.len()) {
        return Err(value_error(format!(
            "speeds[{k}]: {} samples where time has {}",
            speeds[k].len(),
            time.len()
        )));
    }
    Ok((time, speeds))
}

/// The transfer as the CLI's JSON has it, its series as numpy arrays.
fn result(py: Python<'_>, t: Transfer) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("car", t.car)?;
    out.set_item("window", to_py(py, &t.window)?)?;
    out.set_item("dt", t.dt)?;
    let e = t.estimate;
    out.set_item("omega", vector(py, e.omega))?;
    out.set_item("gain", vector(py, e.gain))?;
    out.set_item("phase", vector(py, e.phase))?;
    out.set_item("coherence", vector(py, e.coherence))?;
    if let Some(th) = t.theory_gain {
        out.set_item("theory_gain", vector(py, th))?;
    }
    out.set_item("segment_s", e.segment_s)?;
    out.set_item("segment_samples", e.segment_samples)?;
    out.set_item("segments", e.segments)?;
    Ok(out)
}
