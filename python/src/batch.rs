//! Batches of runs on every core: `run_batch`, and the calibration and sweep requests.

use crate::convert::{
    core_error, matrix, model_spec, overrides, scenario, to_py, type_name, value_error,
};
use crate::interrupt::interruptible;
use numpy::{PyArray1, PyArrayMethods};
use platoon_lab::budget::{Cost, Limit, Limits};
use platoon_lab::calib::profile::{ProfileMode, ProfileOptions, ProfiledReport, Profiler};
use platoon_lab::calib::{
    self, Axis, Calibration, CalibrationRequest, FreeParam, Sweep, SweepRequest,
};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, Scenario, Threads};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};

/// `threads=None` (or 0) is every core, `n` a pool of `n` threads (the core refuses more
/// than the machine runs at once, or a pool it cannot build).
fn threads(n: Option<usize>) -> PyResult<Threads> {
    Threads::new(n.unwrap_or(0)).map_err(value_error)
}

/// The parameter sets of `params`: a list of dicts NAME -> number, or a numpy structured array
/// whose field names are parameter names (one set per element). Each overrides the preset.
fn param_sets(model: &str, params: &Bound<'_, PyAny>) -> PyResult<Vec<ModelSpec>> {
    let at = |i: usize, e: PyErr| value_error(format!("params[{i}]: {e}"));
    if let Ok(names) = params.getattr("dtype").and_then(|d| d.getattr("names")) {
        if !names.is_none() {
            let names: Vec<String> = names.extract()?;
            // A bool field's values would pass as 0 and 1 (`True` is an int to Python).
            for n in &names {
                let kind: String = params
                    .get_item(n)?
                    .getattr("dtype")?
                    .getattr("kind")?
                    .extract()?;
                if kind == "b" {
                    return Err(value_error(format!(
                        "params: structured array field {n:?} is bool; parameter values are numbers"
                    )));
                }
            }
            let columns = names
                .iter()
                .map(|n| {
                    params
                        .get_item(n)?
                        .call_method0("tolist")?
                        .extract::<Vec<f64>>()
                })
                .collect::<PyResult<Vec<_>>>()
                .map_err(|e| {
                    value_error(format!(
                        "params: structured array fields must be numbers: {e}"
                    ))
                })?;
            let n = columns.first().map_or(0, |c| c.len());
            return (0..n)
                .map(|i| {
                    let mut spec = ModelSpec::preset(model).map_err(value_error)?;
                    for (name, col) in names.iter().zip(&columns) {
                        spec.set(name, col[i]).map_err(|e| at(i, value_error(e)))?;
                    }
                    Ok(spec)
                })
                .collect();
        }
    }
    let list: Vec<Bound<'_, PyAny>> = params.extract().map_err(|_| {
        value_error(format!(
            "params: expected a list of dicts or a numpy structured array, got {}",
            type_name(params)
        ))
    })?;
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let what = format!("params[{i}]");
            let mut spec = ModelSpec::preset(model).map_err(value_error)?;
            for (name, value) in overrides(p, &what)? {
                spec.set(&name, value)
                    .map_err(|e| value_error(format!("{what}: {e}")))?;
            }
            Ok(spec)
        })
        .collect()
}

/// The std curves of many parameter sets of one model over the same seeds (common random
/// numbers), on every core (`threads=` to limit) with the GIL released: a float64 array
/// [n_params, n_seeds, n_cars] (m/s), each curve bit-identical to `std_curve`'s and the CLI's.
/// `params` is a list of dicts (each overrides the preset) or a numpy structured array. With
/// `full=True`, a dict with the `curves` and per-run `collisions`, `non_finite`, `min_spacing`
/// [n_params, n_seeds]. The request is checked against the core's limits before it runs;
/// Ctrl-C stops it within a slice of every run and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (model, params, seeds, scenario=None, threads=None, full=false))]
pub fn run_batch<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyAny>,
    seeds: Vec<u64>,
    scenario: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    full: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let specs = param_sets(model, params)?;
    let scenario = Scenario {
        trajectory_interval: 0.0,
        trace_cars: Vec::new(),
        ..self::scenario(scenario)?
    };
    let limits = Limits::current();
    limits
        .check_count(Limit::Seeds, "seeds", seeds.len() as u128)
        .map_err(value_error)?;
    let cost: Cost = specs
        .iter()
        .map(|s| scenario.cost(s, seeds.len() as u64))
        .sum();
    limits.check("run_batch", &cost).map_err(value_error)?;
    let threads = self::threads(threads)?;
    let b = interruptible(py, || sim::std_curves(&specs, &scenario, &seeds, threads))?
        .map_err(core_error)?;
    let (p, k, cars) = (b.runs.len(), b.seeds.len(), b.cars);
    let curves: Vec<f64> = b
        .runs
        .iter()
        .flat_map(|r| r.curves.iter().flatten())
        .copied()
        .collect();
    let curves = PyArray1::from_vec(py, curves)
        .reshape([p, k, cars])?
        .into_any();
    if !full {
        return Ok(curves);
    }
    let out = PyDict::new(py);
    out.set_item("curves", curves)?;
    out.set_item("seeds", &b.seeds)?;
    let collisions = b.runs.iter().flat_map(|r| r.collisions.iter().copied());
    let non_finite = b.runs.iter().flat_map(|r| r.non_finite.iter().copied());
    let min_spacing = b.runs.iter().flat_map(|r| r.min_spacing.iter().copied());
    out.set_item("collisions", matrix(py, collisions.collect(), p, k)?)?;
    out.set_item("non_finite", matrix(py, non_finite.collect(), p, k)?)?;
    out.set_item("min_spacing", matrix(py, min_spacing.collect(), p, k)?)?;
    Ok(out.into_any())
}

/// The process's request limits (`{"updates": 2e10, "seeds": 1000, ...}`), and each one's
/// reason: what every call is checked against before it allocates.
#[pyfunction]
pub fn limits(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let out = PyDict::new(py);
    for (limit, value) in Limits::current().list() {
        out.set_item(limit.name(), value)?;
    }
    Ok(out.into_any())
}

/// Raises or lowers limits for this process, as the CLI's `--limit NAME=N` does:
/// `set_limits({"updates": 1e11})` or `set_limits(updates=1e11)`.
#[pyfunction]
#[pyo3(signature = (changes=None, **kwargs))]
pub fn set_limits(
    changes: Option<&Bound<'_, PyMapping>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let mut limits = Limits::current();
    let mut apply = |k: Bound<'_, PyAny>, v: Bound<'_, PyAny>| -> PyResult<()> {
        let text = format!("{}={}", k.str()?, v.str()?);
        limits
            .apply(&text)
            .map_err(|e| value_error(format!("set_limits({text}): {}", e.message)))
    };
    if let Some(c) = changes {
        for item in c.items()?.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            apply(k, v)?;
        }
    }
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            apply(k, v)?;
        }
    }
    limits.set_current();
    Ok(())
}

/// A request dict in the core's JSON form. `model=` and `params=` (a dict of overrides) may
/// stand for `spec`, as in `run_batch`; other keyword fields are the request's own.
fn request<'py>(
    py: Python<'py>,
    request: Option<&Bound<'py, PyDict>>,
    fields: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    if let Some(r) = request {
        out.update(r.as_mapping())?;
    }
    if let Some(f) = fields {
        out.update(f.as_mapping())?;
    }
    if let Some(model) = out.get_item("model")? {
        let model: String = model
            .extract()
            .map_err(|_| value_error("model: expected a model id such as \"2d-idm\""))?;
        let params = out.get_item("params")?;
        let spec = model_spec(&model, params.as_ref())?;
        out.del_item("model")?;
        if params.is_some() {
            out.del_item("params")?;
        }
        out.set_item("spec", to_py(py, &spec)?)?;
    }
    // A reference given as `"paper"` or the path of a `car,std` CSV, as the CLI's
    // `--reference` takes it (read and checked by the core): the sweep's, or the objective's.
    let limits = Limits::current();
    let objective = out
        .get_item("objective")?
        .and_then(|o| o.cast_into::<PyDict>().ok());
    for holder in [Some(out.clone()), objective].into_iter().flatten() {
        if let Some(r) = holder.get_item("reference")? {
            if let Ok(path) = r.extract::<std::path::PathBuf>() {
                let path = path.to_string_lossy().into_owned();
                let reference = calib::reference_file(&path, &limits).map_err(value_error)?;
                holder.set_item("reference", to_py(py, &reference)?)?;
            }
        }
    }
    // The CLI's spellings: `free="t1,p=0:0.05"`, `x="t1=0.3:1.2:10"` (parsed by the core).
    if let Some(free) = out.get_item("free")? {
        if let Ok(text) = free.extract::<String>() {
            let list = FreeParam::parse_list(&text).map_err(value_error)?;
            out.set_item("free", to_py(py, &list)?)?;
        }
    }
    for axis in ["x", "y"] {
        if let Some(a) = out.get_item(axis)? {
            if let Ok(text) = a.extract::<String>() {
                let parsed = Axis::parse(&text).map_err(value_error)?;
                out.set_item(axis, to_py(py, &parsed)?)?;
            }
        }
    }
    Ok(out)
}

/// The profile options among the request's fields (`profile=`, `profile_mode=`,
/// `tolerance=`, `profile_budget=`), taken out of `dict` (the rest is the core's request).
fn profile_options(dict: &Bound<'_, PyDict>) -> PyResult<ProfileOptions> {
    let mut o = ProfileOptions::default();
    let take = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        let v = dict.get_item(key)?;
        if v.is_some() {
            dict.del_item(key)?;
        }
        Ok(v.filter(|v| !v.is_none()))
    };
    if let Some(v) = take("profile")? {
        o.points = v
            .extract()
            .map_err(|_| value_error("profile: expected a number of points (0 = off)"))?;
    }
    if let Some(v) = take("profile_mode")? {
        let s: String = v
            .extract()
            .map_err(|_| value_error("profile_mode: expected \"profile\" or \"slice\""))?;
        o.mode = ProfileMode::parse(&s)
            .ok_or_else(|| value_error(format!("profile_mode: {s:?}: \"profile\" or \"slice\"")))?;
    }
    if let Some(v) = take("tolerance")? {
        o.tolerance = v
            .extract()
            .map_err(|_| value_error("tolerance: expected a fraction such as 0.05"))?;
    }
    if let Some(v) = take("profile_budget")? {
        o.budget = Some(
            v.extract()
                .map_err(|_| value_error("profile_budget: expected a number of evaluations"))?,
        );
    }
    Ok(o)
}

/// Fits free parameters to a std curve or to measured trajectories (the CLI's `calibrate`):
/// the request is the core's `CalibrationRequest` as a dict (or keyword fields), e.g.
/// `calibrate(model="2d-idm", free=[{"name": "t1"}, {"name": "p", "lo": 0, "hi": 0.05}],
/// objective={"kind": "std-curve", "seeds": 10}, budget=200)`. Runs generation by generation
/// with the GIL released; `progress(evaluations, best_value)` is called after each, and
/// returning False stops the search (the best so far is reported); Ctrl-C raises
/// `KeyboardInterrupt` within a slice of the runs, also in the final report, re-check and
/// profiles. Returns the report: best parameters and value, scores, the re-check on fresh
/// seeds, history, and (unless `profile=0`) the identifiability of each free parameter as
/// the CLI's `calibrate --json` gives it (`profile=N` points, `profile_mode="profile"|"slice"`,
/// `tolerance=`, `profile_budget=`).
#[pyfunction]
#[pyo3(signature = (request=None, *, threads=None, progress=None, **fields))]
pub fn calibrate<'py>(
    py: Python<'py>,
    request: Option<&Bound<'py, PyDict>>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    fields: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let dict = self::request(py, request, fields)?;
    let options = profile_options(&dict)?;
    let req: CalibrationRequest =
        pythonize::depythonize(dict.as_any()).map_err(|e| value_error(format!("request: {e}")))?;
    // Calibration::new checks the budget, seeds and work against the limits, and
    // Profiler::check the profiles', before anything runs.
    let threads = self::threads(threads)?;
    let mut cal = Calibration::new(req).map_err(value_error)?;
    Profiler::check(&cal, &options).map_err(value_error)?;
    let t0 = std::time::Instant::now();
    loop {
        py.check_signals()?;
        let done = interruptible(py, || cal.step(threads))?;
        if done == 0 {
            break;
        }
        if let Some(cb) = &progress {
            let best = cal.best().map(|b| b.value);
            let go = cb.call1((cal.evaluations(), best))?;
            if go.is_instance_of::<pyo3::types::PyBool>() && !go.is_truthy()? {
                break;
            }
        }
    }
    let mut report = interruptible(py, || cal.report(threads))?
        .ok_or_else(|| value_error("calibrate: no candidate was evaluated"))?;
    report.seconds = t0.elapsed().as_secs_f64();
    let profile =
        match interruptible(py, || Profiler::new(&cal, &options, threads))?.map_err(value_error)? {
            None => None,
            Some(mut p) => {
                loop {
                    py.check_signals()?;
                    if interruptible(py, || p.step(threads))? == 0 {
                        break;
                    }
                }
                Some(p.report())
            }
        };
    to_py(py, &ProfiledReport { report, profile })
}

/// A 1D or 2D map of std-curve scores over model parameters (the CLI's `sweep`): the core's
/// `SweepRequest` as a dict or keyword fields, e.g. `sweep(model="2d-idm", x={"name": "t1",
/// "lo": 0.3, "hi": 1.2, "n": 10}, seeds=10)`. Each cell has the same numbers as a standalone
/// `std` run with its values and seeds. GIL released, every core (`threads=`); Ctrl-C raises
/// `KeyboardInterrupt` within a slice of the runs.
#[pyfunction]
#[pyo3(signature = (request=None, *, threads=None, **fields))]
pub fn sweep<'py>(
    py: Python<'py>,
    request: Option<&Bound<'py, PyDict>>,
    threads: Option<usize>,
    fields: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let dict = self::request(py, request, fields)?;
    let req: SweepRequest =
        pythonize::depythonize(dict.as_any()).map_err(|e| value_error(format!("request: {e}")))?;
    // Sweep::new checks cells, seeds and work against the limits.
    let s = Sweep::new(req).map_err(value_error)?;
    let threads = self::threads(threads)?;
    let r = interruptible(py, || s.run(threads))?.map_err(core_error)?;
    to_py(py, &r)
}
