//! Models, single runs and seed ensembles.

use crate::convert::{core_error, matrix, model_spec, scenario, to_py, value_error, vector};
use crate::interrupt::{finish_ensemble, finish_run};
use platoon_lab::analysis;
use platoon_lab::budget::{Limit, Limits};
use platoon_lab::sim::{paper, EnsembleRequest, EnsembleRun, Scenario, Simulation};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The model registry: for every model its id, name, source, whether it is stochastic, its
/// time step (s) and each parameter with unit, allowed range, whether it is whole, the
/// preset's value and what it is (`platoon-lab models --json`).
#[pyfunction]
pub fn models(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py(py, &platoon_lab::models::registry())
}

/// One platoon run (the CLI's `simulate`). Returns the run summary (steps, minimum spacing and
/// gap, collisions, `std_speed`, `mean_speed`, ...) with the trajectories sampled every
/// `interval` s as numpy arrays: `t` [time], `x`, `v`, `spacing` [time, car] (car 0 is the
/// leader, whose spacing is NaN), and `traces` for `scenario["trace_cars"]` (each car's every
/// step: `t`, `v`, `v_ahead`, `spacing`, and `window_start`, the first sample in the window).
/// `interval` (or the scenario's `trajectory_interval`) must be a whole number of the model's
/// steps, or 0 for no trajectories; without either, 1 s, taken as the nearest whole number of
/// steps (SDAM's τ = 1.2 s: every 1.2 s), the result's `interval` says which. Runs in slices
/// with the GIL released; Ctrl-C raises `KeyboardInterrupt` within one.
#[pyfunction]
#[pyo3(signature = (model, params=None, scenario=None, seed=1, interval=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    model: &str,
    params: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    seed: u64,
    interval: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = model_spec(model, params)?;
    let given = scenario
        .and_then(|s| s.cast::<PyDict>().ok())
        .is_some_and(|d| d.contains("trajectory_interval").unwrap_or(false));
    let mut scenario = self::scenario(scenario)?;
    // The summary reports each car's peak-to-peak speed (one run: its cost is small).
    scenario.speed_amplitude = true;
    let interval = interval.filter(|i| !i.is_none());
    if let Some(i) = interval {
        scenario.trajectory_interval = crate::convert::number(i, "interval")?;
    }
    if interval.is_some() || given {
        scenario
            .check_trajectory_interval(spec.dt())
            .map_err(value_error)?;
    }
    let run = py
        .detach(|| Simulation::new(&spec, &scenario, seed))
        .map_err(core_error)?;
    let mut r = finish_run(py, run)?;
    let tr = std::mem::take(&mut r.trajectories);
    let traces = std::mem::take(&mut r.traces);
    let out = to_py(py, &r)?.cast_into::<PyDict>()?;
    out.del_item("trajectories")?;
    out.set_item("vehicle_updates", r.vehicle_updates())?;
    out.set_item("interval", tr.interval)?;
    let samples = tr.samples();
    out.set_item("t", vector(py, tr.t))?;
    out.set_item("x", matrix(py, tr.x, samples, tr.cars)?)?;
    out.set_item("v", matrix(py, tr.v, samples, tr.cars)?)?;
    out.set_item("spacing", matrix(py, tr.spacing, samples, tr.cars)?)?;
    let list = PyList::empty(py);
    for tc in traces {
        let d = PyDict::new(py);
        d.set_item("car", tc.car)?;
        d.set_item("t", vector(py, tc.t))?;
        d.set_item("v", vector(py, tc.v))?;
        d.set_item("v_ahead", vector(py, tc.v_ahead))?;
        d.set_item("spacing", vector(py, tc.spacing))?;
        d.set_item("window_start", tc.window_start)?;
        list.append(d)?;
    }
    out.set_item("traces", list)?;
    Ok(out)
}

/// The per-car std-of-speed curve over `seeds` seeds `seed, seed+1, ...` (the CLI's `std`):
/// numpy `mean`, `sd` [car] and `per_seed` [seed, car] (m/s), collisions per seed, and the
/// Table 1 scores (`table1`: RMSE, RMSPE, per-seed RMSE, concavity verdict) against
/// `reference` (m/s per car; default the paper's merged fit at cars 1..N), and the per-link
/// amplification Γᵢ = σᵢ/σᵢ₋₁ of cars 2..N over the seeds (`amplification`, its s.d.
/// `amplification_sd`, `amplification_summary`) and the same ratio of the peak-to-peak
/// speeds (`amplitude_ratio`, ...), as the CLI's `std --json`.
#[pyfunction]
#[pyo3(signature = (model, params=None, scenario=None, seeds=5, seed=1, reference=None))]
pub fn std_curve<'py>(
    py: Python<'py>,
    model: &str,
    params: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    seeds: usize,
    seed: u64,
    reference: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = model_spec(model, params)?;
    // Each run's peak-to-peak speeds too, for the amplitude ratio per link (as `std`).
    let scenario = Scenario {
        trajectory_interval: 0.0,
        trace_cars: Vec::new(),
        speed_amplitude: true,
        ..self::scenario(scenario)?
    };
    // The core's one check of an ensemble (seed count, seeds past 2^64 − 1, the work): the
    // seed settings and the budget's refusal of the whole call as `field: message`, anything
    // else as the CLI prints it (`parameter \`scenario.window\`: …`).
    let seed_list = EnsembleRequest {
        spec: &spec,
        scenario: &scenario,
        first_seed: seed,
        seeds: seeds as u64,
    }
    .check(&Limits::current(), "std_curve")
    .map_err(|e| match e.parameter.as_str() {
        "seeds" | "seed" | "std_curve" => value_error(format!("{}: {}", e.parameter, e.message)),
        _ => value_error(e),
    })?;
    let run = py
        .detach(|| EnsembleRun::new(&spec, &scenario, &seed_list))
        .map_err(core_error)?;
    let e = finish_ensemble(py, run)?;
    // Made once the runs have their memory: a curve of N cars is no larger than a run's.
    let reference = reference.unwrap_or_else(|| analysis::paper_reference(scenario.n_vehicles));
    let row = py
        .detach(|| paper::score(&e, &reference))
        .map_err(|err| value_error(format!("reference: {err}")))?;
    let out = PyDict::new(py);
    out.set_item("model", e.model)?;
    out.set_item("seeds", e.runs.seeds.clone())?;
    out.set_item("window", scenario.window)?;
    let cars = e.mean.len();
    out.set_item("mean", vector(py, e.mean))?;
    out.set_item("sd", vector(py, e.sd))?;
    let min_spacing = e.runs.smallest_spacing();
    let (gamma, gamma_sd) = analysis::amplification_over_seeds(&e.runs.curves);
    // The same ratio of the cars' peak-to-peak speeds in the window, Aᵢ/Aᵢ₋₁.
    let (ratio, ratio_sd) = analysis::amplification_over_seeds(&e.runs.peak_to_peak);
    let k = e.runs.curves.len();
    out.set_item(
        "per_seed",
        matrix(py, e.runs.curves.into_iter().flatten().collect(), k, cars)?,
    )?;
    out.set_item("collisions", e.runs.collisions)?;
    out.set_item("min_spacing", min_spacing)?;
    // Γ for cars 2..N (eq. of the per-link amplification): each seed's, their mean and s.d.
    out.set_item("amplification", vector(py, gamma.clone()))?;
    out.set_item("amplification_sd", vector(py, gamma_sd))?;
    out.set_item(
        "amplification_summary",
        to_py(py, &analysis::growth::summarize(&gamma))?,
    )?;
    out.set_item(
        "amplitude_ratio_summary",
        to_py(py, &analysis::growth::summarize(&ratio))?,
    )?;
    out.set_item("amplitude_ratio", vector(py, ratio))?;
    out.set_item("amplitude_ratio_sd", vector(py, ratio_sd))?;
    out.set_item("reference", vector(py, reference))?;
    let table1 = to_py(py, &row)?.cast_into::<PyDict>()?;
    table1.del_item("mean")?;
    table1.del_item("sd")?;
    out.set_item("table1", table1)?;
    Ok(out)
}

/// The paper's experiments as `(model, scenario)` pairs: Section 5's four 2D models on the
/// default scenario, then Figure 7's OVM, FVDM and IDM with leader noise (what the CLI's
/// `reproduce` runs). The scenarios are dicts that `simulate`, `std_curve` and `run_batch` take.
#[pyfunction]
pub fn paper_experiments(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py(py, &paper::experiments())
}

/// Table 1's errors of per-seed std curves `per_seed` [seed, car] (m/s) against `reference`
/// (default the paper's fit at cars 1..N): RMSE (eq. 23) and RMSPE (eq. 24) per seed and of
/// the seed-mean curve, and the concavity verdict of the seed-mean curve's front. The seeds
/// and cars are checked against the limits (`limits()["seeds"]`, `["cars"]`) first.
#[pyfunction]
#[pyo3(signature = (per_seed, reference=None))]
pub fn score<'py>(
    py: Python<'py>,
    per_seed: &Bound<'py, PyAny>,
    reference: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    // Counted before the curves are copied out of Python: a sequence of rows, each of cars.
    let limits = Limits::current();
    if let Ok(rows) = per_seed.len() {
        limits
            .check_count(Limit::Seeds, "per_seed", rows as u128)
            .map_err(value_error)?;
        for row in per_seed.try_iter()? {
            if let Ok(cars) = row?.len() {
                limits
                    .check_count(Limit::Cars, "per_seed", cars as u128)
                    .map_err(value_error)?;
            }
        }
    }
    let per_seed: Vec<Vec<f64>> = per_seed.extract()?;
    let cars = per_seed.first().map_or(0, |c| c.len());
    let reference = reference.unwrap_or_else(|| analysis::paper_reference(cars));
    let s = analysis::score_seeds(&per_seed, &reference).map_err(value_error)?;
    let c = analysis::concavity(&s.mean_curve, analysis::DEFAULT_FRONT).map_err(value_error)?;
    let out = to_py(py, &s)?.cast_into::<PyDict>()?;
    out.set_item("concavity", to_py(py, &c)?)?;
    Ok(out)
}
