//! The wasm-bindgen skin over the pure core: conversions only, no model logic.
//!
//! Configurations come in as plain JS objects through `serde_wasm_bindgen::from_value`, checked
//! by the core's own validation; errors go out as JS `Error`s whose `parameter` property names
//! the refused setting (so the page can show the message next to the right input).

use crate::models::{ModelSpec, ParamError, MODELS};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// Installs the panic hook: a Rust panic is printed to the console with its message (the page
/// also catches the resulting `RuntimeError` and reports it). Idempotent; called by every entry
/// point that can run engine code.
#[wasm_bindgen]
pub fn init() {
    console_error_panic_hook::set_once();
}

/// A JS `Error` carrying the parameter the core refused. Every message for the page passes
/// through [`page_message`].
pub(crate) fn param_error(e: &ParamError) -> JsValue {
    let err = js_sys::Error::new(&page_message(&e.message));
    // Reflect::set on a fresh Error object cannot fail.
    let _ = js_sys::Reflect::set(&err, &"parameter".into(), &e.parameter.as_str().into());
    err.into()
}

/// A core message as the page shows it: without the CLI's `--limit` (the page cannot raise a
/// limit), [`crate::budget::without_raise_hint`].
pub(crate) fn page_message(message: &str) -> String {
    crate::budget::without_raise_hint(message)
}

/// A JS `Error` for input that could not even be read (wrong shape, wrong type).
pub(crate) fn input_error(what: &str, e: impl std::fmt::Display) -> JsValue {
    param_error(&ParamError::new(what, format!("cannot read {what}: {e}")))
}

/// A JS `Error` for a chart the core could not draw; its `parameter` is `plot`.
pub(crate) fn plot_error(e: crate::plot::PlotError) -> JsValue {
    let err = js_sys::Error::new(&e.to_string());
    let _ = js_sys::Reflect::set(&err, &"parameter".into(), &"plot".into());
    err.into()
}

/// Serializes plain data as plain JS objects and arrays (never `Map`s).
pub(crate) fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsValue::from(js_sys::Error::new(&e.to_string())))
}

/// Reads and validates a model spec `{model: "2d-idm", params: {...}}` (missing parameters
/// take the paper's values).
pub(crate) fn spec_from_js(spec: JsValue) -> Result<ModelSpec, JsValue> {
    let spec: ModelSpec =
        serde_wasm_bindgen::from_value(spec).map_err(|e| input_error("model", e))?;
    spec.validate().map_err(|e| param_error(&e))?;
    Ok(spec)
}

/// Every model: `[{id, name, source, stochastic}]`, in the paper's order.
#[wasm_bindgen]
pub fn models() -> Result<JsValue, JsValue> {
    to_js(MODELS)
}

/// The paper's parameters for a model id: `{model, params}`.
#[wasm_bindgen]
pub fn preset(id: &str) -> Result<JsValue, JsValue> {
    to_js(&ModelSpec::preset(id).map_err(|e| param_error(&e))?)
}

/// Descriptions of a model's parameters: `[{name, unit, min, max, integer, doc}]`.
#[wasm_bindgen(js_name = paramInfo)]
pub fn param_info(id: &str) -> Result<JsValue, JsValue> {
    to_js(
        ModelSpec::preset(id)
            .map_err(|e| param_error(&e))?
            .param_info(),
    )
}

/// Returns `spec` with one parameter changed, or an `Error` naming the parameter and its
/// allowed range.
#[wasm_bindgen(js_name = setParam)]
pub fn set_param(spec: JsValue, name: &str, value: f64) -> Result<JsValue, JsValue> {
    let mut spec = spec_from_js(spec)?;
    spec.set(name, value).map_err(|e| param_error(&e))?;
    to_js(&spec)
}

/// Reads and validates a spec, returning it complete (every parameter present).
#[wasm_bindgen(js_name = checkSpec)]
pub fn check_spec(spec: JsValue) -> Result<JsValue, JsValue> {
    to_js(&spec_from_js(spec)?)
}

mod backends;
pub mod calib;
pub mod calib_draw;
pub mod chart;
pub mod compare;
pub mod csv;
pub mod draw;
pub mod experiment;
pub mod field;
pub mod growth;
pub mod ngsim;
pub mod profile;
mod read;
pub mod recheck;
pub mod run;
pub mod scenarios;
pub mod state;
pub mod table1;
pub mod target;
pub mod units;
pub use chart::Chart;
pub use draw::{
    draw_gain, draw_gap_time, draw_speed_spacing, draw_speed_time, draw_std, draw_trajectories,
    nice_range,
};
pub use run::{bench_run, check_panel, PanelConfig, PanelRun};

/// Panics on purpose, with `message`: the page's self-test that a Rust panic inside the engine
/// is reported (panic hook + the worker's catch) and the engine restarted, never a dead page.
#[wasm_bindgen(js_name = crashTest)]
pub fn crash_test(message: &str) {
    init();
    panic!("crash test: {message}");
}

/// A random seed from the browser's cryptographic generator (through `getrandom`), for the
/// panels' "random" button. Runs themselves never draw from it: they are seeded.
#[wasm_bindgen(js_name = randomSeed)]
pub fn random_seed() -> Result<u32, JsValue> {
    getrandom::u32()
        .map_err(|e| JsValue::from(js_sys::Error::new(&format!("no random source: {e}"))))
}
