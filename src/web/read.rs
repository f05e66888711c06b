//! Reading the fields of the page's plain JS objects: numbers, strings, arrays, and float
//! arrays given as a `Float64Array` or a plain array (a saved state's); a wrong type is an
//! input error naming the field.

use super::input_error;
use js_sys::{Array, Float64Array, Reflect};
use wasm_bindgen::prelude::*;

pub(crate) fn floats(obj: &JsValue, key: &str) -> Result<Option<Vec<f64>>, JsValue> {
    let v = Reflect::get(obj, &key.into())?;
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    if let Some(a) = v.dyn_ref::<Float64Array>() {
        return Ok(Some(a.to_vec()));
    }
    if Array::is_array(&v) {
        return Array::from(&v)
            .iter()
            .enumerate()
            .map(|(i, x)| {
                x.as_f64()
                    .ok_or_else(|| input_error(key, format!("element {i} is not a number")))
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some);
    }
    Err(input_error(
        key,
        "expected a Float64Array or an array of numbers",
    ))
}

pub(crate) fn need(obj: &JsValue, key: &str) -> Result<Vec<f64>, JsValue> {
    floats(obj, key)?.ok_or_else(|| input_error(key, "missing"))
}

pub(crate) fn string(obj: &JsValue, key: &str) -> Option<String> {
    Reflect::get(obj, &key.into()).ok()?.as_string()
}

pub(crate) fn number(obj: &JsValue, key: &str) -> Option<f64> {
    Reflect::get(obj, &key.into()).ok()?.as_f64()
}

pub(crate) fn list(v: &JsValue, what: &str) -> Result<Vec<JsValue>, JsValue> {
    if !Array::is_array(v) {
        return Err(input_error(what, "expected an array"));
    }
    Ok(Array::from(v).iter().collect())
}
