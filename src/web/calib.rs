//! The calibration and parameter-map bindings (issue 8), conversions only:
//!
//! - main thread: [`CalibrationRun`] holds the core's search ([`calib::Calibration`]): `ask()` a
//!   generation of candidates, the page spreads them over its workers, `tell(values)`;
//!   [`SweepPlan`] checks a map request and gives its grid;
//! - workers: [`evaluate_candidates`] scores candidates with the core's pure
//!   [`calib::evaluate`], [`sweep_cell`] computes one cell of a map;
//! - [`calib_defaults`]: the core's defaults, choices, labels and limits for a model, which the
//!   page's forms show.

use super::{input_error, param_error, to_js};
use crate::calib::{
    self, choices, Calibration, CalibrationRequest, FreeParam, Objective, Problem, Sweep,
    SweepRequest,
};
use crate::models::ModelSpec;
use crate::sim::Threads;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

fn read<T: for<'de> Deserialize<'de>>(what: &str, v: JsValue) -> Result<T, JsValue> {
    serde_wasm_bindgen::from_value(v).map_err(|e| input_error(what, e))
}

/// What a worker needs to score candidates: the request without the search's settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemRequest {
    spec: ModelSpec,
    free: Vec<FreeParam>,
    objective: Objective,
}

/// A calibration in progress on the page's main thread: `new CalibrationRun(request)` (a
/// [`CalibrationRequest`], refused with the field named), then `ask()` / `tell(values)` until
/// `ask()` is empty.
#[wasm_bindgen]
pub struct CalibrationRun {
    inner: Calibration,
}

#[derive(Serialize)]
struct SpaceParam {
    name: &'static str,
    unit: &'static str,
    lo: f64,
    hi: f64,
}

#[derive(Serialize)]
struct BestOut {
    params: Vec<(&'static str, f64)>,
    value: f64,
}

#[derive(Serialize)]
struct RecheckJob {
    problem: ProblemRequest,
    candidate: Vec<f64>,
    seeds: usize,
    first_seed: u64,
}

#[wasm_bindgen]
impl CalibrationRun {
    /// A calibration of `request` (the core's `CalibrationRequest` JSON), checked; throws its first refusal.
    #[wasm_bindgen(constructor)]
    pub fn new(request: JsValue) -> Result<CalibrationRun, JsValue> {
        super::init();
        let request: CalibrationRequest = read("calibration", request)?;
        let inner = Calibration::new(request).map_err(|e| param_error(&e))?;
        Ok(CalibrationRun { inner })
    }

    /// The next generation: an array of candidates, each the free parameters' values in order;
    /// empty when the search is done.
    pub fn ask(&mut self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.ask())
    }

    /// The objective values of the candidates last asked, in order.
    pub fn tell(&mut self, values: Vec<f64>) {
        self.inner.tell(&values);
    }

    /// `{params: [[name, value], …], value}` of the best set so far, or `undefined`.
    pub fn best(&self) -> Result<JsValue, JsValue> {
        match self.inner.best() {
            Some(b) => to_js(&BestOut {
                params: b.params,
                value: b.value,
            }),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// `[{evaluations, best, generation_min, generation_max, phase}, …]`, one per generation.
    pub fn history(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.history())
    }

    /// Objective evaluations told so far.
    pub fn evaluations(&self) -> f64 {
        self.inner.evaluations() as f64
    }

    /// The evaluation budget.
    pub fn budget(&self) -> f64 {
        self.inner.request.budget as f64
    }

    /// True once the budget is spent or the search converged.
    #[wasm_bindgen(js_name = isDone)]
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }

    /// `{spec, free, objective}`: what the workers' `evaluateCandidates` takes.
    pub fn problem(&self) -> Result<JsValue, JsValue> {
        let r = &self.inner.request;
        to_js(&ProblemRequest {
            spec: r.spec.clone(),
            free: r.free.clone(),
            objective: r.objective.clone(),
        })
    }

    /// The free parameters with their checked bounds: `[{name, unit, lo, hi}, …]`.
    pub fn space(&self) -> Result<JsValue, JsValue> {
        let s = &self.inner.problem.space;
        let out: Vec<SpaceParam> = s
            .params
            .iter()
            .enumerate()
            .map(|(i, p)| SpaceParam {
                name: p.name,
                unit: choices::shown_unit(p.unit),
                lo: s.lo[i],
                hi: s.hi[i],
            })
            .collect();
        to_js(&out)
    }

    /// The re-check of the best set on the core's fresh seeds ([`Calibration::recheck_seeds`]),
    /// as one worker job: `{problem, candidate, seeds, first_seed}` (the problem is the
    /// request's with those seeds); `undefined` before the first tell or for an objective
    /// without re-check.
    #[wasm_bindgen(js_name = recheckProblem)]
    pub fn recheck_problem(&self) -> Result<JsValue, JsValue> {
        let (Some(best), Objective::StdCurve(o)) =
            (self.inner.best(), &self.inner.request.objective)
        else {
            return Ok(JsValue::UNDEFINED);
        };
        let seeds = self.inner.recheck_seeds();
        let Some(&first) = seeds.first() else {
            return Ok(JsValue::UNDEFINED);
        };
        let mut o = o.clone();
        o.seed = first;
        o.seeds = seeds.len();
        let r = &self.inner.request;
        to_js(&RecheckJob {
            problem: ProblemRequest {
                spec: r.spec.clone(),
                free: r.free.clone(),
                objective: Objective::StdCurve(o),
            },
            candidate: best.params.iter().map(|p| p.1).collect(),
            seeds: seeds.len(),
            first_seed: first,
        })
    }
}

/// Worker: scores `candidates` (arrays of the free parameters' values) with the core's
/// objective `problem` (`{spec, free, objective}`), one after another on this thread; returns
/// their evaluations (`{value, failed_runs, std?, fit?, refused?}`) in order.
#[wasm_bindgen(js_name = evaluateCandidates)]
pub fn evaluate_candidates(problem: JsValue, candidates: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let p: ProblemRequest = read("problem", problem)?;
    let candidates: Vec<Vec<f64>> = read("candidates", candidates)?;
    let problem = Problem::new(&p.spec, &p.free, &p.objective).map_err(|e| param_error(&e))?;
    let evals: Vec<calib::Evaluation> = candidates
        .iter()
        .map(|c| calib::evaluate(&problem, c))
        .collect();
    to_js(&evals)
}

/// A checked map on the main thread: its grid and cell count.
#[wasm_bindgen]
pub struct SweepPlan {
    inner: Sweep,
}

#[wasm_bindgen]
impl SweepPlan {
    /// Checks a [`SweepRequest`] (model, axes, seeds, reference, scenario); nothing runs.
    #[wasm_bindgen(constructor)]
    pub fn new(request: JsValue) -> Result<SweepPlan, JsValue> {
        super::init();
        let request: SweepRequest = read("map", request)?;
        let inner = Sweep::new(request).map_err(|e| param_error(&e))?;
        Ok(SweepPlan { inner })
    }

    /// Number of cells of the map.
    pub fn cells(&self) -> f64 {
        self.inner.cells() as f64
    }

    /// The x axis' values.
    pub fn xs(&self) -> Vec<f64> {
        self.inner.xs.clone()
    }

    /// The y values (empty for a 1D sweep).
    pub fn ys(&self) -> Vec<f64> {
        self.inner.ys.clone().unwrap_or_default()
    }
}

/// Worker: cell `index` of map `request` (`{x, y, rmse, rmspe, rmse_sd, q, verdict,
/// collisions, mean}`), bit for bit a standalone `std` run with the cell's values and seeds.
#[wasm_bindgen(js_name = sweepCell)]
pub fn sweep_cell(request: JsValue, index: usize) -> Result<JsValue, JsValue> {
    super::init();
    let request: SweepRequest = read("map", request)?;
    let sweep = Sweep::new(request).map_err(|e| param_error(&e))?;
    let cell = sweep
        .run_cell(index, Threads::ONE)
        .map_err(|e| param_error(&e))?;
    to_js(&cell)
}

/// The page's forms for model `id`: the core's defaults, choices, labels, units and limits
/// ([`choices::PageDefaults`]).
#[wasm_bindgen(js_name = calibDefaults)]
pub fn calib_defaults(id: &str) -> Result<JsValue, JsValue> {
    let spec = ModelSpec::preset(id).map_err(|e| param_error(&e))?;
    to_js(&choices::page_defaults(&spec))
}
