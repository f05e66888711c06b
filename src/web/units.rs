//! A panel's parameters in the units the paper writes them ([`crate::text::shown_param`]): the
//! form shows 120 km/h where the model stores 33.333… m/s, and a refusal names the shown unit.

use super::{param_error, spec_from_js, to_js};
use crate::models::ParamError;
use crate::text::{round_shown, shown_param};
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
            let (shown, factor) = shown_param(spec.id(), info);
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
    let (shown, factor) = shown_param(spec.id(), &info);
    shown.check(value).map_err(|e| param_error(&e))?;
    // The shown range is the stored one rounded: keep the stored value inside its own range.
    let stored = (value / factor).clamp(info.min, info.max);
    spec.set(name, stored).map_err(|e| param_error(&e))?;
    to_js(&spec)
}
