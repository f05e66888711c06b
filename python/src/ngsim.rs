//! NGSIM files, their oscillation platoons, and experiment platoon CSVs.

use crate::convert::{matrix, to_py, type_name, value_error, vector};
use platoon_lab::budget::Limits;
use platoon_lab::calib::{self, PlatoonFileOptions};
use platoon_lab::experiment;
use platoon_lab::ngsim::{self, Dataset, FileError, Filter, ParseOptions, Parser};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::io::Read;
use std::path::PathBuf;

/// Bytes read and fed between two looks for signals: a few tens of milliseconds of parsing
/// (the parser streams, so any chunking gives the same dataset).
const SLICE_BYTES: usize = 1 << 20;

/// `ngsim::parse_file` with a look for signals between its chunks ([`SLICE_BYTES`]), each
/// read and fed with the GIL released: Ctrl-C raises `KeyboardInterrupt` while a large file
/// streams in. The same errors as `parse_file`.
pub(crate) fn parse(
    py: Python<'_>,
    path: PathBuf,
    location: Option<String>,
    lane: Option<u8>,
    summary_only: bool,
) -> PyResult<Dataset> {
    let opts = ParseOptions {
        filter: Filter {
            location,
            lanes: lane.into_iter().collect(),
            summary_only,
            ..Filter::default()
        },
        ..ParseOptions::default()
    };
    let io = |e: std::io::Error| value_error(FileError::Io(format!("{}: {e}", path.display())));
    let mut file = std::fs::File::open(&path).map_err(io)?;
    let mut parser = Parser::new(ParseOptions {
        file_name: ngsim::file_name(&path),
        ..opts
    });
    let mut chunk = vec![0u8; SLICE_BYTES];
    loop {
        py.check_signals()?;
        let fed = py.detach(|| match file.read(&mut chunk) {
            Ok(0) => Ok(false),
            Ok(k) => parser
                .feed(&chunk[..k])
                .map(|()| true)
                .map_err(|e| value_error(FileError::Load(e))),
            Err(e) => Err(io(e)),
        })?;
        if !fed {
            break;
        }
    }
    py.detach(|| parser.finish())
        .map_err(|e| value_error(FileError::Load(e)))
}

/// Loads an NGSIM file (original text or data-portal CSV, streamed; the CLI's `ngsim`),
/// keeping `location` and `lane` when given. Returns `{"rows", "vehicles", "summary",
/// "problems"}`: `rows` and `vehicles` as dicts of numpy columns in SI units (the Python
/// wrapper makes pandas DataFrames of them when pandas is installed), `summary` the load
/// summary and `problems` every problem kind with its count, first lines and first message.
#[pyfunction]
#[pyo3(signature = (path, location=None, lane=None))]
pub fn load_ngsim<'py>(
    py: Python<'py>,
    path: PathBuf,
    location: Option<String>,
    lane: Option<u8>,
) -> PyResult<Bound<'py, PyDict>> {
    let ds = parse(py, path, location, lane, false)?;
    let out = PyDict::new(py);
    out.set_item("rows", rows(py, &ds)?)?;
    out.set_item("vehicles", vehicles(py, &ds)?)?;
    out.set_item("problems", to_py(py, &ds.summary.problems)?)?;
    out.set_item("summary", to_py(py, &ds.summary)?)?;
    Ok(out)
}

fn rows<'py>(py: Python<'py>, ds: &Dataset) -> PyResult<Bound<'py, PyDict>> {
    let r = &ds.rows;
    let d = PyDict::new(py);
    let id: Vec<u32> = r
        .vehicle
        .iter()
        .map(|&k| ds.vehicles[k as usize].vehicle_id)
        .collect();
    d.set_item("vehicle", vector(py, r.vehicle.clone()))?;
    d.set_item("vehicle_id", vector(py, id))?;
    d.set_item("line", vector(py, r.line.clone()))?;
    d.set_item("t", vector(py, r.t.clone()))?;
    d.set_item("x", vector(py, r.x.clone()))?;
    d.set_item("y", vector(py, r.y.clone()))?;
    d.set_item("v", vector(py, r.v.clone()))?;
    d.set_item("a", vector(py, r.a.clone()))?;
    d.set_item("lane", vector(py, r.lane.clone()))?;
    d.set_item("preceding", vector(py, r.preceding.clone()))?;
    d.set_item("following", vector(py, r.following.clone()))?;
    d.set_item("space_headway", vector(py, r.space_headway.clone()))?;
    d.set_item("time_headway", vector(py, r.time_headway.clone()))?;
    Ok(d)
}

fn vehicles<'py>(py: Python<'py>, ds: &Dataset) -> PyResult<Bound<'py, PyDict>> {
    let vs = &ds.vehicles;
    let d = PyDict::new(py);
    macro_rules! column {
        ($name:literal, $f:expr) => {
            d.set_item($name, vector(py, vs.iter().map($f).collect::<Vec<_>>()))?;
        };
    }
    let names: Vec<&str> = vs
        .iter()
        .map(|v| ds.locations[v.location].as_str())
        .collect();
    d.set_item("location", names)?;
    column!("period", |v| v.period as u64);
    column!("vehicle_id", |v| v.vehicle_id);
    column!("part", |v| v.part);
    column!("total_frames", |v| v.total_frames);
    column!("changes_lane", |v| v.changes_lane());
    column!("t_start", |v| v.t_start);
    column!("t_end", |v| v.t_end);
    column!("y_min", |v| v.y_min);
    column!("y_max", |v| v.y_max);
    column!("length", |v| v.length);
    column!("width", |v| v.width);
    column!("class", |v| v.class);
    column!("first_line", |v| v.first_line);
    column!("rows_in_file", |v| v.rows_in_file);
    column!("row_start", |v| v.rows.start as u64);
    column!("row_end", |v| v.rows.end as u64);
    d.set_item(
        "lanes",
        vs.iter().map(|v| v.lanes.clone()).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// The paper's oscillation platoons (Section 2.1) of every period of an NGSIM file, on `lane`
/// or else each period's leftmost lane (the CLI's `ngsim FILE --platoons`): a list of
/// `{"period", "location_name", "lane", "candidates": [...]}`, each candidate with its
/// vehicle chain, leader std, growth and per-vehicle std curve `std` (m/s).
#[pyfunction]
#[pyo3(signature = (path, location=None, lane=None))]
pub fn platoons<'py>(
    py: Python<'py>,
    path: PathBuf,
    location: Option<String>,
    lane: Option<u8>,
) -> PyResult<Bound<'py, PyAny>> {
    let ds = parse(py, path, location, lane, false)?;
    let found =
        py.detach(|| ngsim::candidates_by_period(&ds, lane, &ngsim::PlatoonOptions::default()));
    to_py(py, &found)
}

/// The std curve of an experiment platoon CSV (the CLI's `platoon`): a time column and one
/// speed column per car in platoon order, named by a glob (`"v*"`), a comma-separated string
/// or a list of names, in `unit` (m/s, km/h, mph or ft/s), over `window` (`(A, B)` s; by
/// default the longest steady part of the leader's speed, else the whole record — the CLI's
/// default too). Returns the curve (`cars`, `std`, `samples`, `columns`, `unit`, `window`),
/// `window_source` and `steady`, with numpy `time` [sample] and `speeds` [car, sample] in m/s.
#[pyfunction]
#[pyo3(signature = (path, time_col, speed_cols, unit="m/s", window=None))]
pub fn load_platoon_csv<'py>(
    py: Python<'py>,
    path: PathBuf,
    time_col: String,
    speed_cols: &Bound<'py, PyAny>,
    unit: &str,
    window: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let speed_columns = columns(speed_cols, "speed_cols")?;
    let unit = experiment::SpeedUnit::parse_or_explain(unit)
        .map_err(|e| value_error(format!("unit: {e}")))?;
    let limits = Limits::current();
    let imp = py
        .detach(|| {
            // Read in chunks and refused above the bytes limit, then imported as the CLI's
            // `platoon` imports (the same options, the same default window).
            let bytes = experiment::read_capped_file(&path, &limits).map_err(|e| e.to_string())?;
            let names = [ngsim::file_name(&path)];
            let slices = [bytes.as_slice()];
            let opts = experiment::experiment_options(
                &names,
                &slices,
                Some(&time_col),
                Some(&speed_columns),
                unit,
                window,
            )?;
            experiment::import_experiment(&slices, &opts, &limits).map_err(|e| e.to_string())
        })
        .map_err(value_error)?;
    let out = to_py(py, &imp.curve)?.cast_into::<PyDict>()?;
    let samples = imp.time.len();
    let cars = imp.speeds.len();
    // Γ for cars 2..N of the curve, as the CLI's `platoon --json`.
    let gamma = platoon_lab::analysis::amplification(&imp.curve.std);
    out.set_item(
        "amplification_summary",
        to_py(py, &platoon_lab::analysis::growth::summarize(&gamma))?,
    )?;
    out.set_item("amplification", to_py(py, &gamma)?)?;
    out.set_item("time_column", time_col)?;
    out.set_item("window_source", to_py(py, &imp.window_source)?)?;
    out.set_item("steady", imp.steady)?;
    out.set_item("time", vector(py, imp.time))?;
    out.set_item(
        "speeds",
        matrix(
            py,
            imp.speeds.into_iter().flatten().collect(),
            cars,
            samples,
        )?,
    )?;
    Ok(out)
}

/// Columns named by a glob (`"v*"`), a comma-separated string or a list of names; `what`
/// names the argument in errors.
pub fn columns(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<experiment::SpeedColumns> {
    if let Ok(text) = obj.extract::<String>() {
        Ok(experiment::SpeedColumns::parse(&text))
    } else if let Ok(names) = obj.extract::<Vec<String>>() {
        Ok(experiment::SpeedColumns::Names(names))
    } else {
        Err(value_error(format!(
            "{what}: expected a glob, a comma-separated string or a list of names, got {}",
            type_name(obj)
        )))
    }
}

/// A measured platoon for the trajectory objective (the CLI's `calibrate --platoon FILE`): a
/// time column, one speed column per car (leader first) in `unit`, and for each follower its
/// gap to the car ahead (`gap_cols`, m) or every car's position (`position_cols`, m). Returns
/// the record as the core's request form — `calibrate(objective={"kind": "trajectory",
/// "record": load_platoon_record(...), ...})` — with `time` [sample], `speeds` [car][sample]
/// and `gaps` [follower][sample] in SI units (NaN where a value is missing).
#[pyfunction]
#[pyo3(signature = (path, time_col, speed_cols, gap_cols=None, position_cols=None, unit="m/s"))]
pub fn load_platoon_record<'py>(
    py: Python<'py>,
    path: PathBuf,
    time_col: String,
    speed_cols: &Bound<'py, PyAny>,
    gap_cols: Option<&Bound<'py, PyAny>>,
    position_cols: Option<&Bound<'py, PyAny>>,
    unit: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let opts = PlatoonFileOptions {
        file_name: String::new(),
        time_column: time_col,
        speed_columns: columns(speed_cols, "speed_cols")?,
        gap_columns: gap_cols.map(|c| columns(c, "gap_cols")).transpose()?,
        position_columns: position_cols
            .map(|c| columns(c, "position_cols"))
            .transpose()?,
        unit: experiment::SpeedUnit::parse_or_explain(unit)
            .map_err(|e| value_error(format!("unit: {e}")))?,
    };
    let limits = Limits::current();
    let record = py
        .detach(|| calib::platoon_file(&path, opts, &limits))
        .map_err(value_error)?;
    to_py(py, &record)
}
