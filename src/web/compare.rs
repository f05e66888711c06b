//! The paired comparison's bindings ([`crate::calib::compare`]), conversions only: a worker
//! runs one run of a request on its common seeds ([`compare_run`]); the page gathers every
//! run's curves and asks for the report ([`compare_report`]). [`compare_defaults`] gives the
//! form its defaults and bounds.

use super::{input_error, param_error, to_js};
use crate::calib::{bootstrap, compare, CompareRequest, Comparison};
use crate::sim::SeedCurves;
use serde::Serialize;
use wasm_bindgen::prelude::*;

fn comparison(request: JsValue) -> Result<Comparison, JsValue> {
    let request: CompareRequest =
        serde_wasm_bindgen::from_value(request).map_err(|e| input_error("comparison", e))?;
    Comparison::new(request).map_err(|e| param_error(&e))
}

/// Checks `request` (a `CompareRequest`: `{runs: [{label, spec}], reference, seeds, seed,
/// scenario, ...}`); throws its first refusal with the field named (`runs[1].b`, `seeds`).
#[wasm_bindgen(js_name = checkComparison)]
pub fn check_comparison(request: JsValue) -> Result<(), JsValue> {
    super::init();
    comparison(request).map(|_| ())
}

/// Run `index` of `request` on the common seeds (one thread): its `SeedCurves`.
#[wasm_bindgen(js_name = compareRun)]
pub fn compare_run(request: JsValue, index: usize) -> Result<JsValue, JsValue> {
    super::init();
    let c = comparison(request)?;
    to_js(&c.run_curves(index).map_err(|e| param_error(&e))?)
}

/// The report of `request` from every run's curves (in the request's order).
#[wasm_bindgen(js_name = compareReport)]
pub fn compare_report(request: JsValue, curves: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let c = comparison(request)?;
    let curves: Vec<SeedCurves> =
        serde_wasm_bindgen::from_value(curves).map_err(|e| input_error("curves", e))?;
    to_js(&c.report(&curves).map_err(|e| param_error(&e))?)
}

#[derive(Serialize)]
struct Defaults {
    seeds: usize,
    min_seeds: usize,
    seed: u64,
    resamples: usize,
}

/// The comparison form's defaults: common seeds (and the fewest), first seed, resamples.
#[wasm_bindgen(js_name = compareDefaults)]
pub fn compare_defaults() -> Result<JsValue, JsValue> {
    let d = CompareRequest::default();
    to_js(&Defaults {
        seeds: compare::DEFAULT_SEEDS,
        min_seeds: compare::MIN_SEEDS,
        seed: d.seed,
        resamples: bootstrap::DEFAULT_RESAMPLES,
    })
}
