//! The page worker's job: one panel's runs over its seeds, advanced in slices so the worker can
//! report progress, then analysed (fit, Table 1 errors, stability) and handed to JS as one
//! object whose bulk data are `Float64Array`s (transferable to the main thread).
//!
//! The seeds are run by the core's [`EnsembleRun`], as [`crate::sim::run_ensemble`] runs
//! them (the first seed with the scenario's trajectories and traces, the others with
//! neither), so a panel's curves are the native ensemble's of the same (spec, scenario, seeds).

use super::{input_error, param_error, to_js};
use crate::analysis::{self, SeedScore};
use crate::budget::Limits;
use crate::models::{ModelSpec, ParamError};
use crate::sim::{self, Ensemble, EnsembleRequest, EnsembleRun, RunResult, Scenario};
use js_sys::{Array, Float64Array, Object, Reflect};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

/// What a panel asks the worker to run. Seeds are `seed, seed+1, ..., seed+seeds−1`
/// ([`crate::sim::seeds`]); `reference` is the field std curve (m/s, car 1 first) the Table 1
/// errors are computed against, the paper's fit at cars 1..N when absent.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PanelConfig {
    /// The model and its parameters.
    pub spec: ModelSpec,
    /// The scenario (the paper's by default).
    #[serde(default)]
    pub scenario: Scenario,
    /// The first seed.
    #[serde(default = "default_seed")]
    pub seed: f64,
    /// Number of seeds.
    #[serde(default = "default_seeds")]
    pub seeds: f64,
    /// The field std curve, m/s, car 1 first; `None`: the paper's fit.
    #[serde(default)]
    pub reference: Option<Vec<f64>>,
}

fn default_seed() -> f64 {
    1.0
}
fn default_seeds() -> f64 {
    1.0
}

impl PanelConfig {
    /// Checks everything a run needs, within the budget ([`Limits::current`]); the error
    /// names the setting.
    pub fn validate(&self) -> Result<Vec<u64>, ParamError> {
        let limits = Limits::current();
        let seeds = EnsembleRequest {
            spec: &self.spec,
            scenario: &self.scenario,
            first_seed: sim::json_seed(self.seed)?,
            seeds: sim::seed_count(self.seeds, &limits)?,
        }
        .check(&limits, "the panel")?;
        // The one rule of a field curve (3 cars to the cars limit, each std 0 to 100 m/s).
        if let Some(r) = &self.reference {
            crate::calib::reference::check_reference(r)?;
        }
        Ok(seeds)
    }
}

/// Reads and validates a [`PanelConfig`] from JS.
fn config_from_js(config: JsValue) -> Result<(PanelConfig, Vec<u64>), JsValue> {
    let config: PanelConfig =
        serde_wasm_bindgen::from_value(config).map_err(|e| input_error("panel", e))?;
    let seeds = config.validate().map_err(|e| param_error(&e))?;
    Ok((config, seeds))
}

/// Checks a panel configuration without running it: `undefined`, or throws an `Error` whose
/// `parameter` names the refused setting.
#[wasm_bindgen(js_name = checkPanel)]
pub fn check_panel(config: JsValue) -> Result<(), JsValue> {
    config_from_js(config).map(|_| ())
}

/// One panel's runs in progress: `new PanelRun(config)`, `advance(updates)` until it returns
/// 1, then `finish()`. A thin wrapper of the core's [`EnsembleRun`].
#[wasm_bindgen]
pub struct PanelRun {
    config: PanelConfig,
    run: EnsembleRun,
}

#[wasm_bindgen]
impl PanelRun {
    /// A run of the panel `config` (a [`PanelConfig`] as JSON), checked.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue) -> Result<PanelRun, JsValue> {
        super::init();
        let (config, seeds) = config_from_js(config)?;
        let run = EnsembleRun::new(&config.spec, &config.scenario, &seeds)
            .map_err(|e| param_error(&e))?;
        Ok(PanelRun { config, run })
    }

    /// Runs about `vehicle_updates` more vehicle-updates (at least one step); returns the
    /// fraction done, 0 to 1 (1: call `finish`).
    pub fn advance(&mut self, vehicle_updates: f64) -> Result<f64, JsValue> {
        let cars = self.config.scenario.n_vehicles.max(1) as f64;
        let steps = (vehicle_updates / cars).max(1.0).min(usize::MAX as f64) as usize;
        self.run.advance(steps).map_err(|e| param_error(&e))?;
        Ok(self.progress())
    }

    /// Fraction of the panel's work done, 0 to 1.
    pub fn progress(&self) -> f64 {
        self.run.progress()
    }

    /// Runs whatever is left, analyses the curves and returns the panel's result object
    /// (the JSDoc `PanelResult` of `www/worker.js` describes its shape).
    pub fn finish(self) -> Result<JsValue, JsValue> {
        let PanelRun { config, run } = self;
        let e = run.finish().map_err(|e| param_error(&e))?;
        let first = &e.first;
        // Section 3's analysis once: its frequency grid goes out as the typed arrays of `gain`,
        // the rest in the summary.
        let mut stability = stability(&config);
        let grid = match &mut stability {
            Some(Ok(s)) => Some(std::mem::take(&mut s.grid)),
            _ => None,
        };
        let analysed = analyse(&config, first, &e.runs.curves, &e.mean, stability);
        let out = Object::new();
        set(&out, "summary", to_js(&summary(&e, analysed))?)?;
        set(&out, "spec", to_js(&config.spec)?)?;
        set(&out, "scenario", to_js(&config.scenario)?)?;
        let std = Object::new();
        set(&std, "mean", f64s(&e.mean))?;
        set(&std, "sd", f64s(&e.sd))?;
        let flat: Vec<f64> = e.runs.curves.iter().flatten().copied().collect();
        set(&std, "curves", f64s(&flat))?;
        set(&std, "reference", f64s(&reference(&config)))?;
        set(&std, "meanSpeed", f64s(&first.mean_speed))?;
        set(&out, "std", std.into())?;
        let tr = &first.trajectories;
        let traj = Object::new();
        set(&traj, "interval", tr.interval.into())?;
        set(&traj, "cars", (tr.cars as f64).into())?;
        set(&traj, "t", f64s(&tr.t))?;
        set(&traj, "x", f64s(&tr.x))?;
        set(&traj, "v", f64s(&tr.v))?;
        set(&traj, "spacing", f64s(&tr.spacing))?;
        set(&out, "trajectories", traj.into())?;
        let traces = Array::new();
        for t in &first.traces {
            let o = Object::new();
            set(&o, "car", (t.car as f64).into())?;
            set(&o, "t", f64s(&t.t))?;
            set(&o, "v", f64s(&t.v))?;
            set(&o, "vAhead", f64s(&t.v_ahead))?;
            set(&o, "spacing", f64s(&t.spacing))?;
            set(&o, "windowStart", (t.window_start as f64).into())?;
            traces.push(&o);
        }
        set(&out, "traces", traces.into())?;
        if let Some(grid) = grid {
            let (omega, gain): (Vec<f64>, Vec<f64>) = grid.into_iter().unzip();
            let o = Object::new();
            set(&o, "omega", f64s(&omega))?;
            set(&o, "gain", f64s(&gain))?;
            set(&out, "gain", o.into())?;
        }
        Ok(out.into())
    }
}

fn set(obj: &Object, key: &str, value: JsValue) -> Result<(), JsValue> {
    Reflect::set(obj, &key.into(), &value).map(|_| ())
}

fn f64s(values: &[f64]) -> JsValue {
    Float64Array::from(values).into()
}

/// The field reference the errors are computed against.
fn reference(config: &PanelConfig) -> Vec<f64> {
    match &config.reference {
        Some(r) => r.clone(),
        None => analysis::paper_reference(config.scenario.n_vehicles),
    }
}

/// An analysis outcome or the sentence saying why it could not be done.
#[derive(Serialize)]
#[serde(untagged)]
enum Outcome<T> {
    Ok(T),
    Failed { error: String },
}

impl<T, E: std::fmt::Display> From<Result<T, E>> for Outcome<T> {
    fn from(r: Result<T, E>) -> Self {
        match r {
            Ok(v) => Outcome::Ok(v),
            Err(e) => Outcome::Failed {
                error: e.to_string(),
            },
        }
    }
}

struct Analysed {
    fit: Outcome<analysis::ExpFit>,
    concavity: Outcome<analysis::ConcavityReport>,
    score: Outcome<SeedScoreSummary>,
    stability: Option<Outcome<analysis::Stability>>,
}

/// Table 1's numbers for one panel (the per-seed list and mean curve stay out: the page has
/// the curves already).
#[derive(Serialize)]
struct SeedScoreSummary {
    cars: usize,
    rmse: analysis::MeanSd,
    rmspe: analysis::MeanSd,
    rmspe_from_car_2: analysis::MeanSd,
    mean_curve: analysis::CurveScores,
}

impl From<SeedScore> for SeedScoreSummary {
    fn from(s: SeedScore) -> Self {
        SeedScoreSummary {
            cars: s.cars,
            rmse: s.rmse,
            rmspe: s.rmspe,
            rmspe_from_car_2: s.rmspe_from_car_2,
            mean_curve: s.mean_curve_errors,
        }
    }
}

fn stability(config: &PanelConfig) -> Option<Result<analysis::Stability, analysis::AnalysisError>> {
    let model = config.spec.acceleration_model()?;
    Some(analysis::stability(
        model.as_ref(),
        config.scenario.leader_speed,
    ))
}

fn analyse(
    config: &PanelConfig,
    first: &RunResult,
    curves: &[Vec<f64>],
    mean: &[f64],
    stability: Option<Result<analysis::Stability, analysis::AnalysisError>>,
) -> Analysed {
    let cars: Vec<f64> = (1..=first.cars).map(|k| k as f64).collect();
    Analysed {
        fit: analysis::fit_exponential(&cars, mean).into(),
        concavity: analysis::concavity(mean, analysis::DEFAULT_FRONT).into(),
        score: analysis::score_seeds(curves, &reference(config))
            .map(SeedScoreSummary::from)
            .into(),
        stability: stability.map(Outcome::from),
    }
}

#[derive(Serialize)]
struct Summary<'a> {
    model: &'a str,
    seeds: Vec<f64>,
    dt: f64,
    steps: usize,
    cars: usize,
    window: (f64, f64),
    window_samples: usize,
    vehicle_updates: f64,
    collisions: &'a [usize],
    min_spacing: f64,
    min_gap: f64,
    /// Spacing − gap, m: what [`super::draw::draw_gap_time`] subtracts from a trace's spacing.
    vehicle_length: f64,
    first_collision: Option<sim::Collision>,
    non_finite: Option<sim::NonFinite>,
    fit: Outcome<analysis::ExpFit>,
    concavity: Outcome<analysis::ConcavityReport>,
    score: Outcome<SeedScoreSummary>,
    stability: Option<Outcome<analysis::Stability>>,
}

fn summary(e: &Ensemble, a: Analysed) -> Summary<'_> {
    let first = &e.first;
    let min_spacing = e.runs.smallest_spacing();
    Summary {
        model: first.model,
        seeds: e.runs.seeds.iter().map(|&s| s as f64).collect(),
        dt: first.dt,
        steps: first.steps,
        cars: first.cars,
        window: first.window,
        window_samples: first.window_samples,
        vehicle_updates: e.runs.vehicle_updates as f64,
        collisions: &e.runs.collisions,
        min_spacing,
        min_gap: min_spacing - (first.min_spacing - first.min_gap),
        vehicle_length: first.min_spacing - first.min_gap,
        first_collision: first.first_collision,
        non_finite: first.non_finite,
        fit: a.fit,
        concavity: a.concavity,
        score: a.score,
        stability: a.stability,
    }
}

/// The benchmark workload of `platoon-lab bench` (paper scenario, 95 cars, 1500 s, std
/// recorder on, no trajectories) for one model and seed; returns the vehicle-updates done.
/// The page's benchmark times calls of it, as the native command times `sim::run`.
#[wasm_bindgen(js_name = benchRun)]
pub fn bench_run(model: &str, seed: u32) -> Result<f64, JsValue> {
    let spec = ModelSpec::preset(model).map_err(|e| param_error(&e))?;
    let r = sim::run(&spec, &sim::bench_scenario(), seed as u64).map_err(|e| param_error(&e))?;
    Ok(r.vehicle_updates() as f64)
}
