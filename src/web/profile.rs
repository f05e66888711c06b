//! The identifiability bindings, conversions only: a finished calibration's
//! profiles ([`Profiler`]) on the page's main thread, their candidates scored on the workers
//! like a calibration's generations, and one parameter's profile drawn ([`plot::draw_profile`]).
//!
//! - [`profile_new`]`(request, sets, options)`: the profiles of the calibration of `request`
//!   from its best set(s) ([`Profiler::from_best`]; `undefined` when `options.points` is 0);
//! - [`ProfileRun`]: `ask()` a batch per search, each with the problem a worker scores it by
//!   (`evaluateCandidates`, `runCandidateSeeds` / `scoreSeedParts` of [`super::calib`]),
//!   `tell(values)`, `report()` (the CLI's `calibrate --json` profile keys, with the advice of
//!   [`profile::advice`]);
//! - [`profile_defaults`]: the core's points, mode and tolerance for the page's form.

use super::chart::{Chart, Drawn};
use super::draw::ChartOpts;
use super::read::{floats, number, string};
use super::target::{draw_on, Figure};
use super::{input_error, param_error, to_js};
use crate::calib::choices::{self, measure};
use crate::calib::profile::{
    self, BestSet, Identifiability, ProfileMode, ProfileOptions, ProfileReport, Profiler,
    DEFAULT_POINTS, DEFAULT_TOLERANCE,
};
use crate::calib::{CalibrationRequest, FollowerStage, FreeParam, Objective};
use crate::models::ModelSpec;
use crate::plot::{self, PlotError, PlotStyle, ProfilePlot};
use crate::sim::Threads;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use wasm_bindgen::prelude::*;

fn read<T: for<'de> Deserialize<'de>>(what: &str, v: JsValue) -> Result<T, JsValue> {
    serde_wasm_bindgen::from_value(v).map_err(|e| input_error(what, e))
}

/// What a worker's `evaluateCandidates` / `runCandidateSeeds` read (`ProblemRequest` of
/// [`super::calib`]): the request without the search's settings, the follower stage, a key.
#[derive(Serialize)]
struct ProblemOut<'a> {
    spec: &'a ModelSpec,
    free: &'a [FreeParam],
    objective: &'a Objective,
    #[serde(skip_serializing_if = "Option::is_none")]
    stage: Option<&'a FollowerStage>,
    key: String,
}

/// The report with what to do about each parameter (one list per search, the request's order).
#[derive(Serialize)]
struct ReportOut<'a> {
    #[serde(flatten)]
    report: &'a ProfileReport,
    advice: Vec<Vec<Option<String>>>,
    evaluations_total: usize,
}

static NEXT: AtomicU64 = AtomicU64::new(1);

/// A finished calibration's profiles in progress on the main thread.
#[wasm_bindgen]
pub struct ProfileRun {
    inner: Profiler,
    request: CalibrationRequest,
    id: String,
    /// Each search's problem for the workers, made once.
    problems: Vec<Option<JsValue>>,
}

/// The profiles of the calibration of `request` (the core's `CalibrationRequest`, as sent to
/// `CalibrationRun`) from `sets` (`[{values, value, rmse_sd?, rmse_per_seed_mean?}, …]`, one
/// per search) with `options` (`{points, mode, tolerance, budget}`, each optional);
/// `undefined` when `points` is 0; refusals name the field (`profile`, `profile_budget`,
/// `tolerance`, `sets[i].values`).
#[wasm_bindgen(js_name = profileNew)]
pub fn profile_new(
    request: JsValue,
    sets: JsValue,
    options: JsValue,
) -> Result<Option<ProfileRun>, JsValue> {
    super::init();
    let request: CalibrationRequest = read("calibration", request)?;
    let sets: Vec<BestSet> = read("sets", sets)?;
    let options: ProfileOptions = read("profile options", options)?;
    let Some(inner) = Profiler::from_best(&request, &sets, &options, Threads::ONE)
        .map_err(|e| param_error(&e))?
    else {
        return Ok(None);
    };
    let searches = sets.len();
    Ok(Some(ProfileRun {
        inner,
        request,
        id: format!(
            "profile {}-{:x}",
            NEXT.fetch_add(1, Ordering::Relaxed),
            (js_sys::Math::random() * 9.007_199_254_740_992e15) as u64
        ),
        problems: vec![None; searches],
    }))
}

#[wasm_bindgen]
impl ProfileRun {
    /// The next candidates of the first `most` unfinished points: `[{stage, problem,
    /// candidates}, …]`, one batch per search with points left; empty when every point is
    /// scored ([`Profiler::ask_points`]).
    #[wasm_bindgen(js_name = askPoints)]
    pub fn ask_points(&mut self, most: usize) -> Result<JsValue, JsValue> {
        let batches = self.inner.ask_points(most);
        let out = js_sys::Array::new();
        for b in batches {
            let problem = match self.problems.get(b.stage).cloned().flatten() {
                Some(p) => p,
                None => {
                    let r = &self.request;
                    let p = to_js(&ProblemOut {
                        spec: &r.spec,
                        free: &r.free,
                        objective: &r.objective,
                        stage: self.inner.stage(b.stage),
                        key: format!("{} search {}", self.id, b.stage),
                    })?;
                    if let Some(slot) = self.problems.get_mut(b.stage) {
                        *slot = Some(p.clone());
                    }
                    p
                }
            };
            let o = js_sys::Object::new();
            js_sys::Reflect::set(&o, &"stage".into(), &(b.stage as f64).into())?;
            js_sys::Reflect::set(&o, &"problem".into(), &problem)?;
            js_sys::Reflect::set(&o, &"candidates".into(), &to_js(&b.candidates)?)?;
            out.push(&o);
        }
        Ok(out.into())
    }

    /// The objective values of the last `ask()`'s batches: one array per batch, in order.
    pub fn tell(&mut self, values: JsValue) -> Result<(), JsValue> {
        // JSON writes a refused candidate's NaN as null
        let values: Vec<Vec<Option<f64>>> = read("values", values)?;
        let values: Vec<Vec<f64>> = values
            .into_iter()
            .map(|v| v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
            .collect();
        self.inner.tell(&values);
        Ok(())
    }

    /// `[evaluations done, most the profiles can take]`.
    pub fn progress(&self) -> Vec<f64> {
        let (d, t) = self.inner.progress();
        vec![d as f64, t as f64]
    }

    /// True once every point is scored.
    #[wasm_bindgen(js_name = isDone)]
    pub fn is_done(&self) -> bool {
        self.inner.is_done()
    }

    /// The profiles so far: `{profile_budget, profile_evaluations, threshold, identifiability,
    /// profile}` (one set) or `{…, follower_profiles}` (per follower), the CLI's keys, with
    /// `advice` (per search, per parameter: what to do, or null) and `evaluations_total`.
    pub fn report(&self) -> Result<JsValue, JsValue> {
        let report = self.inner.report();
        let spec = &self.request.spec;
        let each = |s: &Identifiability| {
            s.identifiability
                .iter()
                .zip(&s.profile)
                .map(|(id, p)| profile::advice(spec, id, p))
                .collect::<Vec<_>>()
        };
        let advice = match (&report.shared, &report.follower_profiles) {
            (Some(s), _) => vec![each(s)],
            (None, Some(list)) => list.iter().map(|f| each(&f.identifiability)).collect(),
            (None, None) => Vec::new(),
        };
        to_js(&ReportOut {
            report: &report,
            advice,
            evaluations_total: self.inner.progress().1,
        })
    }
}

#[derive(Serialize)]
struct Defaults {
    points: usize,
    mode: &'static str,
    modes: Vec<(&'static str, &'static str)>,
    tolerance: f64,
    verdicts: Vec<(&'static str, &'static str)>,
}

/// The page's profile form: `{points, mode, modes: [[id, label]], tolerance, verdicts: [[name,
/// meaning]]}`, the core's defaults and words.
#[wasm_bindgen(js_name = profileDefaults)]
pub fn profile_defaults() -> Result<JsValue, JsValue> {
    to_js(&Defaults {
        points: DEFAULT_POINTS,
        mode: ProfileMode::Profile.name(),
        modes: vec![
            (
                ProfileMode::Profile.name(),
                "profile (the others re-optimised)",
            ),
            (ProfileMode::Slice.name(), "slice (the others at the best)"),
        ],
        tolerance: DEFAULT_TOLERANCE,
        verdicts: vec![
            (
                "determined",
                "the interval is at most half the range, clear of both bounds",
            ),
            ("weak", "the interval is wider than half the range"),
            (
                "unidentified",
                "the profile stays within the threshold over the whole range",
            ),
            (
                "at bound",
                "the best is within 1 % of the range from a bound, or the interval reaches one",
            ),
        ],
    })
}

impl Figure for ProfilePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        plot::draw_profile(area, self, style).map(Drawn::from)
    }
}

/// `[a, b]` of `data[key]`.
fn pair(data: &JsValue, key: &str) -> Result<(f64, f64), JsValue> {
    match floats(data, key)?.as_deref() {
        Some([a, b]) => Ok((*a, *b)),
        _ => Err(input_error(key, "expected [a, b]")),
    }
}

/// One parameter's profile of model `data.model`: `{model, name, measure, values, objective,
/// bounds: [lo, hi], best: [value, objective], interval: [lo, hi], level}` (a report's
/// `profile[i]` and `identifiability[i]` with its threshold's level). Options: `title`, `scale`.
#[wasm_bindgen(js_name = drawProfile)]
pub fn draw_profile(target: JsValue, data: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let model = string(&data, "model").ok_or_else(|| input_error("model", "missing"))?;
    let name = string(&data, "name").ok_or_else(|| input_error("name", "missing"))?;
    let spec = ModelSpec::preset(&model).map_err(|e| param_error(&e))?;
    let unit = spec
        .param_info()
        .iter()
        .find(|p| p.name == name)
        .map(|p| choices::shown_unit(p.unit))
        .ok_or_else(|| input_error(&name, format!("{model} has no parameter '{name}'")))?;
    let key = string(&data, "measure").unwrap_or_else(|| "rmse".into());
    let m = measure(&key)
        .or_else(|_| choices::objective_metric(&key))
        .map_err(|e| param_error(&e))?;
    let values = floats(&data, "values")?.ok_or_else(|| input_error("values", "missing"))?;
    // a point that could not be scored comes as null
    let objective: Vec<f64> = js_sys::Reflect::get(&data, &"objective".into())
        .ok()
        .map(|v| read::<Vec<Option<f64>>>("objective", v))
        .transpose()?
        .ok_or_else(|| input_error("objective", "missing"))?
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    let level = number(&data, "level").ok_or_else(|| input_error("level", "missing"))?;
    let plot = ProfilePlot {
        title: o.title.as_deref(),
        name: &name,
        unit,
        quantity: m.label,
        quantity_unit: m.unit,
        values: &values,
        objective: &objective,
        bounds: pair(&data, "bounds")?,
        best: pair(&data, "best")?,
        interval: pair(&data, "interval")?,
        level,
    };
    draw_on(target, &plot, &st)
}
