//! The calibration and parameter-map bindings, conversions only:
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
    self, choices, Calibration, CalibrationRequest, FollowerStage, FreeParam, Objective,
    PlatoonFileForm, PlatoonFileOptions, Problem, Sweep, SweepRequest,
};
use crate::models::ModelSpec;
use crate::shown::round_digits;
use crate::sim::Threads;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};
use wasm_bindgen::prelude::*;

fn read<T: for<'de> Deserialize<'de>>(what: &str, v: JsValue) -> Result<T, JsValue> {
    serde_wasm_bindgen::from_value(v).map_err(|e| input_error(what, e))
}

/// What a worker needs to score candidates: the request without the search's settings; per
/// follower, the follower searched now (`stage`). `key` names the problem: a worker keeps the
/// last problem it built and reuses it for the same key (a trajectory record is read once).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemRequest {
    spec: ModelSpec,
    free: Vec<FreeParam>,
    objective: Objective,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stage: Option<FollowerStage>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    key: Option<String>,
}

impl ProblemRequest {
    fn build(&self) -> Result<Problem, JsValue> {
        let p =
            Problem::new(&self.spec, &self.free, &self.objective).map_err(|e| param_error(&e))?;
        match &self.stage {
            Some(s) => p.at_stage(s).map_err(|e| param_error(&e)),
            None => Ok(p),
        }
    }
}

/// Distinct keys for the problems of this page's calibrations: a count, and a random salt per
/// run, so a main-thread instance restarted after a crash (its count back at 1) never names a
/// new problem like one a worker still holds.
static NEXT_RUN: AtomicU64 = AtomicU64::new(1);

thread_local! {
    /// A worker's last problem and its key.
    static PROBLEM: RefCell<Option<(String, Problem)>> = const { RefCell::new(None) };
}

/// A calibration in progress on the page's main thread: `new CalibrationRun(request)` (a
/// [`CalibrationRequest`], refused with the field named), then `ask()` / `tell(values)` until
/// `ask()` is empty.
#[wasm_bindgen]
pub struct CalibrationRun {
    inner: Calibration,
    id: String,
    /// The current search's problem for the workers, with the follower it was made for.
    problem: Option<(usize, JsValue)>,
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
        Ok(CalibrationRun {
            inner,
            id: format!(
                "{}-{:x}",
                NEXT_RUN.fetch_add(1, Ordering::Relaxed),
                (js_sys::Math::random() * 9.007_199_254_740_992e15) as u64
            ),
            problem: None,
        })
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

    /// Evaluations in all: the request's budget, per follower for one set per follower.
    pub fn budget(&self) -> f64 {
        (self.inner.request.budget * self.inner.follower().map_or(1, |f| f.1)) as f64
    }

    /// Per-follower: `[follower searched now (1 = car 2), followers]`; `undefined` otherwise.
    pub fn follower(&self) -> Option<Vec<f64>> {
        self.inner.follower().map(|(k, n)| vec![k as f64, n as f64])
    }

    /// The core's report so far (the CLI's `--json` without `seconds`): per follower for one
    /// set per follower, fit and check errors for trajectories.
    pub fn report(&self) -> Result<JsValue, JsValue> {
        match self.inner.report(Threads::ONE) {
            Some(r) => to_js(&r),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// Trajectories: the best set's simulated and measured gaps on the fit and check windows
    /// (`{cars, fit: {start, dt, measured, simulated}, check}`), for `drawGapFit`.
    #[wasm_bindgen(js_name = gapSeries)]
    pub fn gap_series(&self) -> Result<JsValue, JsValue> {
        match self.inner.gap_series() {
            Some(g) => to_js(&g),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// True once the budget is spent or the search converged.
    #[wasm_bindgen(js_name = isDone)]
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }

    /// `{spec, free, objective, stage?, key}`: what the workers' `evaluateCandidates` takes for
    /// the current search (made once per search).
    pub fn problem(&mut self) -> Result<JsValue, JsValue> {
        let follower = self.inner.follower().map_or(0, |f| f.0);
        if let Some((f, js)) = &self.problem {
            if *f == follower {
                return Ok(js.clone());
            }
        }
        let r = &self.inner.request;
        let js = to_js(&ProblemRequest {
            spec: r.spec.clone(),
            free: r.free.clone(),
            objective: r.objective.clone(),
            stage: self.inner.stage(),
            key: Some(format!("run {} follower {follower}", self.id)),
        })?;
        self.problem = Some((follower, js.clone()));
        Ok(js)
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
                stage: None,
                key: None,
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
    let candidates: Vec<Vec<f64>> = read("candidates", candidates)?;
    let problem = problem_of(problem)?;
    let evals: Vec<calib::Evaluation> = candidates
        .iter()
        .map(|c| calib::evaluate(&problem, c))
        .collect();
    to_js(&evals)
}

/// One worker's share of a std-curve candidate: its runs, or the evaluation of a candidate
/// that cannot run.
#[derive(Serialize)]
#[serde(rename_all = "snake_case")]
enum Share {
    Part(crate::sim::SeedCurves),
    Evaluation(calib::Evaluation),
}

/// Worker: the runs of the fit seeds `from..to` (indices into them) of one std-curve candidate
/// ([`Problem::run_part`]): `{part}`, which [`score_seed_parts`] scores with the other shares,
/// or `{evaluation}` of a candidate refused before it runs. A generation of one candidate (the
/// polish) so keeps every worker busy.
#[wasm_bindgen(js_name = runCandidateSeeds)]
pub fn run_candidate_seeds(
    problem: JsValue,
    candidate: JsValue,
    from: usize,
    to: usize,
) -> Result<JsValue, JsValue> {
    super::init();
    let candidate: Vec<f64> = read("candidate", candidate)?;
    let problem = problem_of(problem)?;
    to_js(&match problem.run_part(&candidate, from..to) {
        Ok(part) => Share::Part(part),
        Err(e) => Share::Evaluation(*e),
    })
}

/// Main thread: a std-curve candidate's evaluation from its shares `parts` (the `part`s of
/// [`run_candidate_seeds`], in seed order), bit for bit what [`evaluate_candidates`] gives.
#[wasm_bindgen(js_name = scoreSeedParts)]
pub fn score_seed_parts(problem: JsValue, parts: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let parts: Vec<crate::sim::SeedCurves> = read("parts", parts)?;
    let problem = problem_of(problem)?;
    let e = problem.score_parts(&parts).map_err(|e| param_error(&e))?;
    to_js(&e)
}

/// The problem `problem` (a [`ProblemRequest`]) names: this thread's last one when the key is
/// the same, else built now (and kept, when it has a key).
pub(super) fn problem_of(problem: JsValue) -> Result<Problem, JsValue> {
    let key = js_sys::Reflect::get(&problem, &"key".into())?.as_string();
    let cached = PROBLEM.with_borrow(|c| match (c, &key) {
        (Some((k, p)), Some(key)) if k == key => Some(p.clone()),
        _ => None,
    });
    let problem = match cached {
        Some(p) => p,
        None => {
            let p: ProblemRequest = read("problem", problem)?;
            let built = p.build()?;
            if let Some(key) = key {
                PROBLEM.with_borrow_mut(|c| *c = Some((key, built.clone())));
            }
            built
        }
    };
    Ok(problem)
}

/// Worker: a platoon file for the trajectory objective, read by the core's column reader
/// ([`calib::parse_platoon_record`]); `form` is a [`PlatoonFileForm`] (`{time_column,
/// speed_columns: "a,b" | "v*", gap_columns, position_columns, unit}`). Returns the record
/// (`{time, speeds, gaps, columns}`); refusals name `file:line:column` or the form's field.
#[wasm_bindgen(js_name = readPlatoonRecord)]
pub fn read_platoon_record(
    bytes: &[u8],
    file_name: &str,
    form: JsValue,
) -> Result<JsValue, JsValue> {
    super::init();
    let form: PlatoonFileForm = read("platoon file settings", form)?;
    let opts = PlatoonFileOptions::from_form(file_name, &form).map_err(|e| param_error(&e))?;
    let rec = calib::parse_platoon_record(bytes, &opts).map_err(|e| param_error(&e))?;
    to_js(&rec)
}

/// A window typed `A:B` (s) as `[A, B]`, `undefined` for an empty text; a malformed one is
/// refused naming `field`.
#[wasm_bindgen(js_name = parseWindow)]
pub fn parse_window(field: &str, text: &str) -> Result<Option<Vec<f64>>, JsValue> {
    calib::parse_window(field, text)
        .map(|w| w.map(|(a, b)| vec![a, b]))
        .map_err(|e| param_error(&e))
}

/// The time column a platoon file most likely has (of `columns`), or `undefined`.
#[wasm_bindgen(js_name = platoonTimeColumn)]
pub fn platoon_time_column(columns: Vec<String>) -> Option<String> {
    calib::guess_time_column(&columns).map(String::from)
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
    let mut d = serde_json::to_value(choices::page_defaults(&spec))
        .map_err(|e| input_error("defaults", e))?;
    // Every bound and map range in the unit the paper writes (km/h for v_max): the allowed
    // range to 12 digits, the map's default range to 4 (60–240 km/h, not 16.666666666666668).
    if let Some(free) = d.get_mut("free").and_then(|f| f.as_array_mut()) {
        for f in free {
            let Some(info) = f
                .get("name")
                .and_then(|n| n.as_str())
                .and_then(|n| spec.param_info().iter().find(|p| p.name == n))
            else {
                continue;
            };
            let (shown, k) = crate::shown::shown_param(info);
            let range = |key: &str| f.get(key).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            let lo = round_digits(crate::shown::to_shown(range("default_lo"), k), 4);
            let hi = round_digits(crate::shown::to_shown(range("default_hi"), k), 4);
            f["unit"] = shown.unit.into();
            f["factor"] = k.into();
            f["min"] = shown.min.into();
            f["max"] = shown.max.into();
            f["default_lo"] = lo.clamp(shown.min, shown.max).into();
            f["default_hi"] = hi.clamp(shown.min, shown.max).into();
        }
    }
    d["trajectory_free"] = trajectory_free(&spec).into();
    to_js(&d)
}

/// The parameters a trajectory fit frees by default: the model's behavioural ones, every
/// parameter but the time step `dt`, the vehicle and cell lengths (`l_veh`, `l_c`, `l_cell`:
/// measured, not fitted) and the cellular automaton's integer ones (the IDM's v_max, a_max,
/// b, d0 and T, as `calibrate --objective trajectory` is run on the OpenACC pair).
fn trajectory_free(spec: &ModelSpec) -> Vec<&'static str> {
    spec.param_info()
        .iter()
        .filter(|p| !p.integer && !matches!(p.name, "dt" | "l_veh" | "l_c" | "l_cell"))
        .map(|p| p.name)
        .collect()
}

/// The roles of a platoon file's columns from its beginning `head`, by the experiment import's
/// own detector ([`crate::experiment::detect_columns`], one detector for both): `{columns, time,
/// speeds, gaps, positions}`, the speeds, gaps and positions in car order (leader first), the
/// positions only when there are no gaps. A beginning that is not text is refused naming the
/// file and line.
#[wasm_bindgen(js_name = platoonRoles)]
pub fn platoon_roles(head: &[u8], file_name: &str) -> Result<JsValue, JsValue> {
    use crate::experiment::{self, ColumnRole};
    super::init();
    experiment::check_text_start(head, file_name).map_err(|p| super::ngsim::problem_error(&p))?;
    let g = experiment::detect_columns(&String::from_utf8_lossy(head), file_name);
    let by_car = |role: ColumnRole| {
        let mut cols: Vec<(u32, usize, &str)> = g
            .columns
            .iter()
            .enumerate()
            .filter(|(_, c)| c.role == role)
            .map(|(i, c)| (c.car.unwrap_or(u32::MAX), i, c.name.as_str()))
            .collect();
        cols.sort();
        cols.into_iter()
            .map(|c| c.2.to_string())
            .collect::<Vec<_>>()
    };
    let gaps = by_car(ColumnRole::Gap);
    let positions = if gaps.is_empty() {
        by_car(ColumnRole::Position)
    } else {
        Vec::new()
    };
    #[derive(Serialize)]
    struct Roles {
        columns: Vec<String>,
        time: Option<String>,
        speeds: Vec<String>,
        gaps: Vec<String>,
        positions: Vec<String>,
    }
    to_js(&Roles {
        columns: g.columns.iter().map(|c| c.name.clone()).collect(),
        time: g.time_column.clone(),
        speeds: g.speed_columns.clone(),
        gaps,
        positions,
    })
}
