//! A panel's parameters in the units the paper writes them ([`crate::shown::shown_param`]): the
//! form shows 120 km/h where the model stores 33.333… m/s, and a refusal names the shown unit.

use super::{param_error, spec_from_js, to_js};
use crate::calib::FreeParam;
use crate::models::ParamError;
use crate::shown::{self, round_shown, shown_param};
use serde::Serialize;
use wasm_bindgen::prelude::*;

#[derive(Serialize)]
struct ShownParam {
    name: &'static str,
    /// The shown unit ("km/h", "m/s", "" for a dimensionless one).
    unit: &'static str,
    /// Shown value per stored value.
    factor: f64,
    /// The spec's value in the shown unit, to 12 significant digits.
    value: f64,
    min: f64,
    max: f64,
    integer: bool,
    doc: &'static str,
}

/// The parameters of `spec` as the form shows them: `[{name, unit, factor, value, min, max,
/// integer, doc}]`, values and ranges in the shown unit.
#[wasm_bindgen(js_name = shownParams)]
pub fn shown_params(spec: JsValue) -> Result<JsValue, JsValue> {
    let spec = spec_from_js(spec)?;
    let list: Vec<ShownParam> = spec
        .param_info()
        .iter()
        .map(|info| {
            let (shown, factor) = shown_param(info);
            ShownParam {
                name: info.name,
                unit: shown.unit,
                factor,
                value: round_shown(spec.get(info.name).unwrap_or(f64::NAN) * factor),
                min: shown.min,
                max: shown.max,
                integer: shown.integer,
                doc: info.doc,
            }
        })
        .collect();
    to_js(&list)
}

/// Sets parameter `name` of `spec` from its shown value (km/h for the IDM's v_max): checked in
/// the shown unit, so a refusal reads "400 km/h is outside the allowed range 1.8 to 360 km/h",
/// then stored in the model's unit.
#[wasm_bindgen(js_name = setShownParam)]
pub fn set_shown_param(spec: JsValue, name: &str, value: f64) -> Result<JsValue, JsValue> {
    let mut spec = spec_from_js(spec)?;
    let info = spec
        .param_info()
        .iter()
        .find(|p| p.name == name)
        .copied()
        .ok_or_else(|| {
            param_error(&ParamError::new(
                name,
                format!("model `{}` has no parameter `{name}`", spec.id()),
            ))
        })?;
    let (shown, factor) = shown_param(&info);
    shown.check(value).map_err(|e| param_error(&e))?;
    // The shown range is the stored one rounded: keep the stored value inside its own range.
    let stored = shown::to_model(value, factor).clamp(info.min, info.max);
    spec.set(name, stored).map_err(|e| param_error(&e))?;
    to_js(&spec)
}

/// Parameter `name` of `model` from its stored value to the one shown ([`shown::to_shown`]):
/// the map's axes, hover read-out and the calibration's result show v_max in km/h.
#[wasm_bindgen(js_name = toShown)]
pub fn to_shown(model: &str, name: &str, stored: f64) -> f64 {
    shown::to_shown(stored, shown::shown_factor(model, name))
}

/// Parameter `name` of `model` from a value typed in its shown unit to the model's unit
/// ([`shown::to_model`], the one conversion): 36 km/h is 10 m/s exactly.
#[wasm_bindgen(js_name = toModel)]
pub fn to_model(model: &str, name: &str, shown: f64) -> f64 {
    shown::to_model(shown, shown::shown_factor(model, name))
}

/// The unit parameter `name` of `model` is shown in ("km/h", "m/s", "" dimensionless).
#[wasm_bindgen(js_name = shownUnit)]
pub fn shown_unit(model: &str, name: &str) -> String {
    shown::shown_param_of(model, name)
        .map(|(info, _)| info.unit.to_string())
        .unwrap_or_default()
}

/// A calibration's free parameters `[{name, lo, hi}]` as typed in the bounds table (shown
/// units) in the model's units, as the core and the CLI's `--free` read them
/// ([`shown::free_to_model`]).
#[wasm_bindgen(js_name = freeToModel)]
pub fn free_to_model(model: &str, free: JsValue) -> Result<JsValue, JsValue> {
    let mut free: Vec<FreeParam> =
        serde_wasm_bindgen::from_value(free).map_err(|e| super::input_error("free", e))?;
    shown::free_to_model(model, &mut free);
    to_js(&free)
}

/// The inverse of [`free_to_model`]: a saved request's bounds as the bounds table shows them.
#[wasm_bindgen(js_name = freeToShown)]
pub fn free_to_shown(model: &str, free: JsValue) -> Result<JsValue, JsValue> {
    let mut free: Vec<FreeParam> =
        serde_wasm_bindgen::from_value(free).map_err(|e| super::input_error("free", e))?;
    shown::free_to_shown(model, &mut free);
    to_js(&free)
}
