//! The page's saved states, field references and request budget, read and checked by the core
//! ([`crate::lab_state`], [`crate::budget`]); errors are JS `Error`s whose `parameter` names
//! the refused field (`panels[2].spec.params.t`) or file.

use super::run::PanelConfig;
use super::{input_error, param_error, to_js};
use crate::budget::{Cost, Limit, Limits};
use crate::calib::reference::{self, FieldReference};
use crate::lab_state::{self, StateError};
use crate::models::ParamError;
use js_sys::JsString;
use serde::Serialize;
use wasm_bindgen::prelude::*;

fn state_error(e: StateError) -> JsValue {
    param_error(&ParamError::new(e.field.clone(), e.to_string()))
}

/// A budget refusal for the page: the parameter is what was counted; the message has the size
/// and the limit ([`param_error`] leaves out the CLI's `--limit`).
pub(crate) fn budget_error(e: crate::budget::BudgetError) -> JsValue {
    param_error(&e.into())
}

/// Refuses text longer than the byte cap before it is copied into wasm memory: a JS string of
/// `n` UTF-16 units is at least `n` bytes of UTF-8.
fn text_within_cap(text: &JsString, what: &str) -> Result<String, JsValue> {
    let limits = Limits::current();
    limits
        .check_bytes(what, text.length() as u128)
        .map_err(budget_error)?;
    Ok(String::from(text))
}

/// The budget's limits for the page: `{updates, samples, bytes, seeds, cars, trace_cars,
/// panels, ...}`.
#[wasm_bindgen]
pub fn limits() -> Result<JsValue, JsValue> {
    to_js(&Limits::current())
}

/// Refuses a file (or link) of `size` bytes above the byte cap, before it is read: throws an
/// Error naming `what` with its size and the limit.
#[wasm_bindgen(js_name = checkBytes)]
pub fn check_bytes(what: &str, size: f64) -> Result<(), JsValue> {
    let size = if size.is_finite() && size > 0.0 {
        size as u128
    } else {
        0
    };
    Limits::current()
        .check_bytes(what, size)
        .map_err(budget_error)
}

/// Reads a saved lab state (Save JSON's text, a `#lab=` link decoded): `{version, sharedAxes,
/// reference, panels: [{spec, scenario, seed, seeds}]}`, complete and checked, or an Error
/// whose `parameter` is the refused field's path.
#[wasm_bindgen(js_name = parseLabState)]
pub fn parse_lab_state(text: JsString) -> Result<JsValue, JsValue> {
    let text = text_within_cap(&text, "the lab state")?;
    let state = lab_state::parse(&text, &Limits::current()).map_err(state_error)?;
    to_js(&state)
}

/// Reads one panel `{spec?, scenario?, seed?, seeds?}` (JSON text) as a saved panel is read:
/// how the page makes every new panel.
#[wasm_bindgen(js_name = parsePanelState)]
pub fn parse_panel_state(text: JsString) -> Result<JsValue, JsValue> {
    let text = text_within_cap(&text, "the panel")?;
    let panel = lab_state::parse_panel(&text, &Limits::current()).map_err(state_error)?;
    to_js(&panel)
}

/// Checks a field reference `{label?, std, curve?}` by the core's one rule
/// ([`reference::check_field_reference`]: 3 to `cars` values, each finite, 0 to 100 m/s; a fit
/// with finite a, y0 and x0 ≠ 0) and returns it; the error's parameter is
/// `reference.<field>`.
#[wasm_bindgen(js_name = checkReference)]
pub fn check_reference(reference: JsValue) -> Result<JsValue, JsValue> {
    let r: FieldReference =
        serde_wasm_bindgen::from_value(reference).map_err(|e| input_error("reference", e))?;
    let r = reference::check_field_reference(r, &Limits::current()).map_err(|e| {
        state_error(StateError {
            field: format!("reference.{}", e.parameter),
            message: e.message,
        })
    })?;
    to_js(&r)
}

/// Reads a field reference from a `car,std` CSV file's bytes ([`reference::csv`]); the error's
/// message is `file:line:column: …`.
#[wasm_bindgen(js_name = readReferenceCsv)]
pub fn read_reference_csv(bytes: &[u8], file_name: &str) -> Result<JsValue, JsValue> {
    let limits = Limits::current();
    limits
        .check_bytes(file_name, bytes.len() as u128)
        .map_err(budget_error)?;
    let r = reference::csv::read_field_reference(bytes, file_name, &limits)
        .map_err(|m| param_error(&ParamError::new(file_name, m)))?;
    to_js(&r)
}

/// The NGSIM section's measured std curves as CSV (`ngsim`: the section as a saved lab holds
/// it, JSON text; checked as in a state), one row per curve and car
/// ([`lab_state::curves_csv::MEASURED_HEADER`]).
#[wasm_bindgen(js_name = measuredCurvesCsv)]
pub fn measured_curves_csv(ngsim: JsString) -> Result<String, JsValue> {
    let text = text_within_cap(&ngsim, "the NGSIM curves")?;
    let s = lab_state::parse_ngsim(&text, &Limits::current()).map_err(state_error)?;
    Ok(lab_state::curves_csv::measured_curves_csv(&s))
}

/// The collapse of the NGSIM section as CSV (each included curve's cars at k + Δ with the
/// merged fit there, [`lab_state::curves_csv::COLLAPSE_HEADER`]); throws when there is none.
#[wasm_bindgen(js_name = collapseCsv)]
pub fn collapse_csv(ngsim: JsString) -> Result<String, JsValue> {
    let text = text_within_cap(&ngsim, "the NGSIM curves")?;
    let s = lab_state::parse_ngsim(&text, &Limits::current()).map_err(state_error)?;
    lab_state::curves_csv::collapse_csv(&s).ok_or_else(|| {
        state_error(StateError {
            field: "ngsim.collapse".into(),
            message: "no collapse yet: include at least one curve".into(),
        })
    })
}

fn car_count(n: f64) -> usize {
    if n.is_finite() && n >= 1.0 {
        n.min(1e9) as usize
    } else {
        1
    }
}

/// The traced cars after the platoon goes from `old_n` to `new_n` cars
/// ([`lab_state::trace_cars_for`]: the default follows N, a chosen list keeps what fits).
#[wasm_bindgen(js_name = traceCarsFor)]
pub fn trace_cars_for(old_n: f64, new_n: f64, cars: Vec<u32>) -> Vec<u32> {
    let cars: Vec<usize> = cars.into_iter().map(|k| k as usize).collect();
    lab_state::trace_cars_for(car_count(old_n), car_count(new_n), &cars)
        .into_iter()
        .map(|k| k as u32)
        .collect()
}

/// The traced cars of a new panel of `n` cars.
#[wasm_bindgen(js_name = defaultTraceCars)]
pub fn default_trace_cars(n: f64) -> Vec<u32> {
    lab_state::default_trace_cars(car_count(n))
        .into_iter()
        .map(|k| k as u32)
        .collect()
}

#[derive(Serialize)]
struct RequestCost {
    runs: f64,
    vehicle_updates: f64,
    samples: f64,
}

/// Checks a request against the budget before it starts: `run`, the panel configs that would
/// run, and `kept`, those of the panels whose results stay. The runs' vehicle-updates, the
/// samples of every panel held (run and kept) and the number of panels are checked; returns
/// `{runs, vehicle_updates, samples}` of the runs, or throws the refusal (size and limit)
/// naming `what`.
#[wasm_bindgen(js_name = checkRequest)]
pub fn check_request(what: &str, run: JsValue, kept: JsValue) -> Result<JsValue, JsValue> {
    let read = |v: JsValue| -> Result<Vec<PanelConfig>, JsValue> {
        serde_wasm_bindgen::from_value(v).map_err(|e| input_error("panels", e))
    };
    let (run, kept) = (read(run)?, read(kept)?);
    let limits = Limits::current();
    let err = budget_error;
    limits
        .check_count(Limit::Panels, what, (run.len() + kept.len()) as u128)
        .map_err(err)?;
    let cost = |c: &PanelConfig| c.scenario.cost(&c.spec, c.seeds.max(0.0) as u64);
    let running: Cost = run.iter().map(cost).sum();
    let held: Cost = running + kept.iter().map(cost).sum();
    limits.check(what, &running).map_err(err)?;
    limits
        .check_count(Limit::Samples, what, held.samples)
        .map_err(|e| err(e.with_detail(" (every panel's results together)".into())))?;
    to_js(&RequestCost {
        runs: running.runs as f64,
        vehicle_updates: running.vehicle_updates as f64,
        samples: held.samples as f64,
    })
}
