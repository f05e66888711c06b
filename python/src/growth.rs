//! Growth along the platoon: the empirical transfer function from car K − 1 to car K
//! (`platoon_lab::growth`, the CLI's `transfer`), of a simulated run, a platoon CSV or
//! arrays.

use crate::convert::{matrix, model_spec, number, scenario, to_py, value_error, vector};
use crate::interrupt::detached;
use platoon_lab::budget::Limits;
use platoon_lab::experiment::{self, SpeedUnit};
use platoon_lab::growth::{self, Transfer};
use platoon_lab::ngsim;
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
        let bytes = experiment::read_capped_file(&path, &limits).map_err(|e| e.to_string())?;
        let name = ngsim::file_name(&path);
        let table = experiment::read_columns(&bytes, &name, &time_col, &[("speed", &cols)])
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

/// One axis of an occupancy as the CLI's `occupancy --json` has it (`spacing_axis`,
/// `speed_axis`).
#[derive(serde::Serialize)]
struct AxisOut {
    cell: f64,
    range: platoon_lab::analysis::occupancy::RangeSource,
    min_cell: Option<f64>,
    data_range: Option<[f64; 2]>,
}

impl From<&platoon_lab::analysis::occupancy::Axis> for AxisOut {
    fn from(a: &platoon_lab::analysis::occupancy::Axis) -> Self {
        AxisOut {
            cell: a.cell,
            range: a.range,
            min_cell: a.min_cell,
            data_range: a.data_range.map(|(lo, hi)| [lo, hi]),
        }
    }
}

/// Where an occupancy's states come from: a simulated run or a platoon file.
struct Source {
    model: Option<String>,
    params: Option<Py<PyAny>>,
    seed: u64,
    platoon: Option<PathBuf>,
}

/// The platoon file's columns, shared by the input and `against` (as the CLI's flags are).
struct Columns {
    time_col: Option<String>,
    speed_cols: Option<Py<PyAny>>,
    gap_cols: Option<Py<PyAny>>,
    position_cols: Option<Py<PyAny>>,
    unit: String,
    vehicle_length: f64,
}

/// The follower's states of `src`, as the CLI's `occupancy` reads them.
fn states(
    py: Python<'_>,
    src: &Source,
    cols: &Columns,
    scenario: &platoon_lab::sim::Scenario,
    car: usize,
    window: Option<(f64, f64)>,
) -> PyResult<growth::FollowerStates> {
    if let Some(model) = &src.model {
        let spec = model_spec(model, src.params.as_ref().map(|p| p.bind(py)))?;
        let (s, seed) = (scenario.clone(), src.seed);
        return detached(py, move || growth::simulated_states(&spec, &s, seed, car))?
            .map_err(value_error);
    }
    let path = src
        .platoon
        .clone()
        .expect("a source is a model or a platoon");
    let need = |what: &str| value_error(format!("platoon: a platoon file needs {what}"));
    if cols.gap_cols.is_none() && cols.position_cols.is_none() {
        return Err(need("gap_cols= or position_cols= (the spacing)"));
    }
    let opt_cols = |c: &Option<Py<PyAny>>, what: &str| {
        c.as_ref()
            .map(|c| crate::ngsim::columns(c.bind(py), what))
            .transpose()
    };
    let opts = platoon_lab::calib::PlatoonFileOptions {
        file_name: String::new(),
        time_column: cols.time_col.clone().ok_or_else(|| need("time_col="))?,
        speed_columns: crate::ngsim::columns(
            cols.speed_cols
                .as_ref()
                .ok_or_else(|| need("speed_cols="))?
                .bind(py),
            "speed_cols",
        )?,
        gap_columns: opt_cols(&cols.gap_cols, "gap_cols")?,
        position_columns: opt_cols(&cols.position_cols, "position_cols")?,
        unit: SpeedUnit::parse_or_explain(&cols.unit)
            .map_err(|e| value_error(format!("unit: {e}")))?,
    };
    let limits = Limits::current();
    let length = cols.vehicle_length;
    py.detach(move || -> Result<_, String> {
        let r =
            platoon_lab::calib::platoon_file(&path, opts, &limits).map_err(|e| e.to_string())?;
        growth::measured_states(&r.time, &r.speeds, &r.gaps, length, car, window)
            .map_err(|e| e.to_string())
    })
    .map_err(value_error)
}

/// An `(a, b)` pair of numbers, refused naming `what`.
fn pair(v: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<(f64, f64)>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let items: Vec<Bound<'_, PyAny>> = v
        .try_iter()
        .map_err(|_| value_error(format!("{what}: expected two numbers")))?
        .collect::<PyResult<_>>()?;
    match items.as_slice() {
        [a, b] => Ok(Some((number(a, what)?, number(b, what)?))),
        _ => Err(value_error(format!(
            "{what}: expected two numbers, got {}",
            items.len()
        ))),
    }
}

/// The occupancy of follower `car`'s speed–spacing plane over the window (the CLI's
/// `occupancy --json`), and with `against` the same of another input on the same edges with
/// their overlap distance. See the Python wrapper for the arguments.
#[pyfunction]
#[pyo3(signature = (
    model=None, params=None, scenario=None, seed=1, *, car=2, window=None, bins=None,
    spacing_range=None, speed_range=None, min_cell=None, platoon=None, time_col=None,
    speed_cols=None, gap_cols=None, position_cols=None, unit="m/s", vehicle_length=5.0,
    against=None, against_params=None, against_seed=None
))]
#[allow(clippy::too_many_arguments)]
pub fn occupancy<'py>(
    py: Python<'py>,
    model: Option<String>,
    params: Option<Py<PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    seed: u64,
    car: i64,
    window: Option<(f64, f64)>,
    bins: Option<&Bound<'py, PyAny>>,
    spacing_range: Option<&Bound<'py, PyAny>>,
    speed_range: Option<&Bound<'py, PyAny>>,
    min_cell: Option<&Bound<'py, PyAny>>,
    platoon: Option<PathBuf>,
    time_col: Option<String>,
    speed_cols: Option<Py<PyAny>>,
    gap_cols: Option<Py<PyAny>>,
    position_cols: Option<Py<PyAny>>,
    unit: &str,
    vehicle_length: f64,
    against: Option<String>,
    against_params: Option<Py<PyAny>>,
    against_seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    use platoon_lab::analysis::occupancy as occ;
    let car = usize::try_from(car).map_err(|_| {
        value_error(format!(
            "car: {car} is not a car number (the follower, from 2)"
        ))
    })?;
    let defaults = growth::Binning::default();
    let bins = match bins.filter(|b| !b.is_none()) {
        None => defaults.bins,
        Some(b) => {
            let v: (i64, i64) = b.extract().map_err(|_| {
                value_error("bins: expected two whole numbers (spacing bins, speed bins)")
            })?;
            let whole = |n: i64| usize::try_from(n).unwrap_or(usize::MAX);
            (whole(v.0), whole(v.1))
        }
    };
    occ::check_bins(bins.0, bins.1).map_err(|e| value_error(format!("bins: {}", e.message())))?;
    let binning = growth::Binning {
        bins,
        spacing_range: pair(spacing_range, "spacing_range")?,
        speed_range: pair(speed_range, "speed_range")?,
        min_cell: pair(min_cell, "min_cell")?.unwrap_or(defaults.min_cell),
    };
    if model.is_some() == platoon.is_some() {
        return Err(value_error(
            "occupancy: give model= (a simulated platoon) or platoon= (a CSV file), exactly one",
        ));
    }
    let mut s = self::scenario(scenario)?;
    if let Some(w) = window {
        s.window = w;
    }
    s.trajectory_interval = 0.0;
    s.trace_cars = Vec::new();
    let cols = Columns {
        time_col,
        speed_cols,
        gap_cols,
        position_cols,
        unit: unit.to_string(),
        vehicle_length,
    };
    let first = states(
        py,
        &Source {
            model,
            params,
            seed,
            platoon,
        },
        &cols,
        &s,
        car,
        window,
    )?;
    let other = match against {
        None => None,
        Some(x) if platoon_lab::models::MODELS.iter().any(|m| m.id == x) => Some(states(
            py,
            &Source {
                model: Some(x),
                params: against_params,
                seed: against_seed.unwrap_or(seed),
                platoon: None,
            },
            &cols,
            &s,
            car,
            window,
        )?),
        Some(path) => Some(
            states(
                py,
                &Source {
                    model: None,
                    params: None,
                    seed,
                    platoon: Some(PathBuf::from(path)),
                },
                &cols,
                &s,
                car,
                window,
            )
            .map_err(|e| value_error(format!("against: {e}")))?,
        ),
    };
    let inputs: Vec<&growth::FollowerStates> =
        std::iter::once(&first).chain(other.as_ref()).collect();
    let binned = growth::occupancies(&inputs, &binning).map_err(value_error)?;
    let o = &binned.occupancies;
    let counts = |c: &occ::Occupancy| -> PyResult<Bound<'py, PyAny>> {
        let (ns, nv) = (c.counts.len(), c.counts.first().map_or(0, Vec::len));
        matrix(py, c.counts.concat(), ns, nv)
    };
    let out = PyDict::new(py);
    out.set_item("car", car)?;
    out.set_item("window", to_py(py, &first.window)?)?;
    out.set_item("dt", first.dt)?;
    out.set_item("spacing_edges", vector(py, o[0].spacing_edges.clone()))?;
    out.set_item("speed_edges", vector(py, o[0].speed_edges.clone()))?;
    out.set_item("spacing_axis", to_py(py, &AxisOut::from(&binned.spacing))?)?;
    out.set_item("speed_axis", to_py(py, &AxisOut::from(&binned.speed))?)?;
    out.set_item("counts", counts(&o[0])?)?;
    out.set_item("samples", o[0].samples)?;
    out.set_item("outside", o[0].outside)?;
    if let (Some(st), Some(q)) = (&other, o.get(1)) {
        let d = occ::overlap_distance(&o[0], q).map_err(|e| value_error(e.message()))?;
        let a = PyDict::new(py);
        a.set_item("window", to_py(py, &st.window)?)?;
        a.set_item("dt", st.dt)?;
        a.set_item("counts", counts(q)?)?;
        a.set_item("samples", q.samples)?;
        a.set_item("outside", q.outside)?;
        out.set_item("against", a)?;
        out.set_item("distance", to_py(py, &d)?)?;
    }
    Ok(out)
}
