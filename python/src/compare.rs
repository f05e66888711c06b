//! `compare`: runs scored on common seeds against one reference, every pair with its paired
//! per-seed RMSE difference, bootstrap interval and verdict (the core's `calib::compare`, the
//! CLI's `compare --json`).

use crate::convert::{core_error, model_spec, overrides, scenario, to_py, value_error};
use crate::interrupt::interruptible;
use platoon_lab::budget::Limits;
use platoon_lab::calib::compare::{CompareRequest, CompareRun, Comparison};
use platoon_lab::calib::{self, Reference};
use platoon_lab::sim::Threads;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One run of `runs`: a dict `{"model": ..., "params": {...}, "label": ...}` (label optional).
fn run_of(i: usize, item: &Bound<'_, PyAny>) -> PyResult<CompareRun> {
    let at = |m: String| value_error(format!("runs[{i}]: {m}"));
    // A message of the conversions' own, said of this run.
    let of = |e: PyErr| at(e.value(item.py()).to_string());
    let d = item.cast::<PyDict>().map_err(|_| {
        at("expected a dict with \"model\", and \"params\" and \"label\" if wanted".into())
    })?;
    let model: String = d
        .get_item("model")?
        .ok_or_else(|| at("\"model\" is missing".into()))?
        .extract()
        .map_err(|_| at("model: expected a model id such as \"2d-idm\"".into()))?;
    for key in d.keys() {
        let k: String = key.extract()?;
        if !matches!(k.as_str(), "model" | "params" | "label") {
            return Err(at(format!("unknown field {k:?} (model, params, label)")));
        }
    }
    let params = d.get_item("params")?;
    let spec = model_spec(&model, params.as_ref()).map_err(of)?;
    let label = match d.get_item("label")? {
        Some(l) if !l.is_none() => l
            .extract()
            .map_err(|_| at("label: expected a string".into()))?,
        _ => label_of(&model, params.as_ref()).map_err(of)?,
    };
    Ok(CompareRun { label, spec })
}

/// The CLI's spelling of a run, `MODEL:NAME=VALUE,...`, the values in the order given.
fn label_of(model: &str, params: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let sets = match params.filter(|p| !p.is_none()) {
        None => Vec::new(),
        Some(p) => overrides(p, "params")?,
    };
    if sets.is_empty() {
        return Ok(model.to_string());
    }
    let list: Vec<String> = sets.iter().map(|(n, v)| format!("{n}={v}")).collect();
    Ok(format!("{model}:{}", list.join(",")))
}

/// The reference: `None` or `"paper"`, the path of a `car,std` CSV, or a curve (m/s per car).
fn reference(r: Option<&Bound<'_, PyAny>>) -> PyResult<Reference> {
    let Some(r) = r.filter(|r| !r.is_none()) else {
        return Ok(Reference::Paper);
    };
    if let Ok(path) = r.extract::<std::path::PathBuf>() {
        let path = path.to_string_lossy().into_owned();
        return calib::reference_file(&path, &Limits::current())
            .map_err(|e| value_error(format!("reference: {}", e.message)));
    }
    let curve: Vec<f64> = r.extract().map_err(|_| {
        value_error("reference: expected \"paper\", the path of a car,std CSV or a list of m/s")
    })?;
    Ok(Reference::Curve(curve))
}

/// Runs compared on common seeds: `runs` a list of dicts `{"model", "params", "label"}`; each
/// runs on seeds `first_seed ..` (`seeds` of them) and is scored against `reference`; every
/// pair gets the mean per-seed RMSE difference with a seeded paired bootstrap 95 % interval
/// and a verdict, and the same on Table 1's seed-mean measure. GIL released; Ctrl-C raises
/// `KeyboardInterrupt` within a slice of the runs.
#[pyfunction]
#[pyo3(signature = (runs, reference=None, *, seeds=None, first_seed=None, scenario=None,
    from_car=None, resamples=None, bootstrap_seed=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn compare<'py>(
    py: Python<'py>,
    runs: Vec<Bound<'py, PyAny>>,
    reference: Option<Bound<'py, PyAny>>,
    seeds: Option<usize>,
    first_seed: Option<u64>,
    scenario: Option<Bound<'py, PyAny>>,
    from_car: Option<usize>,
    resamples: Option<usize>,
    bootstrap_seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let d = CompareRequest::default();
    let runs = runs
        .iter()
        .enumerate()
        .map(|(i, r)| run_of(i, r))
        .collect::<PyResult<Vec<_>>>()?;
    let scenario = match scenario.as_ref() {
        None => d.scenario.clone(),
        Some(s) => {
            let mut s = self::scenario(Some(s))?;
            // Only the std curves are used: no trajectories recorded.
            s.trajectory_interval = 0.0;
            s
        }
    };
    let request = CompareRequest {
        runs,
        reference: self::reference(reference.as_ref())?,
        from_car: from_car.unwrap_or(d.from_car),
        seeds: seeds.unwrap_or(d.seeds),
        seed: first_seed.unwrap_or(d.seed),
        scenario,
        resamples: resamples.unwrap_or(d.resamples),
        bootstrap_seed: bootstrap_seed.unwrap_or(d.bootstrap_seed),
    };
    // Comparison::new checks runs, seeds, resamples and the work against the limits.
    let cmp = Comparison::new(request).map_err(value_error)?;
    let threads = Threads::new(threads.unwrap_or(0)).map_err(value_error)?;
    let report = interruptible(py, || cmp.run(threads))?.map_err(core_error)?;
    to_py(py, &report)
}
