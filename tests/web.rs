//! The wasm bindings, run in headless Chromium by wasm-bindgen-test
//! (`./lab test`, or `CHROMEDRIVER=/usr/bin/chromedriver cargo test --target
//! wasm32-unknown-unknown --test web`). Natively this file compiles to nothing.
#![cfg(target_arch = "wasm32")]

use platoon_lab::web;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn get(obj: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(obj, &key.into()).expect("object")
}

#[wasm_bindgen_test]
fn catalogue_lists_the_eight_models_in_paper_order() {
    let models: js_sys::Array = web::models().unwrap().dyn_into().unwrap();
    let ids: Vec<String> = models
        .iter()
        .map(|m| get(&m, "id").as_string().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "ovm",
            "fvdm",
            "idm",
            "newell",
            "2d-idm",
            "sdam",
            "kkw",
            "insensitive"
        ]
    );
    assert_eq!(get(&models.get(4), "stochastic").as_bool(), Some(true));
    assert_eq!(get(&models.get(0), "stochastic").as_bool(), Some(false));
}

#[wasm_bindgen_test]
fn preset_and_param_info_cross_as_plain_objects() {
    let spec = web::preset("2d-idm").unwrap();
    assert_eq!(get(&spec, "model").as_string().as_deref(), Some("2d-idm"));
    let params = get(&spec, "params");
    assert!(params.is_object() && !params.is_instance_of::<js_sys::Map>());
    assert_eq!(get(&params, "t1").as_f64(), Some(0.5));
    assert_eq!(get(&params, "p").as_f64(), Some(0.015));

    let info: js_sys::Array = web::param_info("kkw").unwrap().dyn_into().unwrap();
    let a = info
        .iter()
        .find(|p| get(p, "name").as_string().as_deref() == Some("a"))
        .expect("KKW has a parameter a");
    assert_eq!(get(&a, "integer").as_bool(), Some(true));
    assert!(get(&a, "max").as_f64().unwrap() > get(&a, "min").as_f64().unwrap());
    assert!(!get(&a, "unit").as_string().unwrap().is_empty());
}

#[wasm_bindgen_test]
fn refused_parameters_name_themselves() {
    let spec = web::preset("idm").unwrap();
    let err = web::set_param(spec.clone(), "b", -1.0).unwrap_err();
    assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("b"));
    let msg = err.dyn_into::<js_sys::Error>().unwrap().message();
    assert!(
        String::from(msg).contains("outside the allowed range"),
        "message"
    );
    let ok = web::set_param(spec, "b", 3.0).unwrap();
    assert_eq!(get(&get(&ok, "params"), "b").as_f64(), Some(3.0));

    let err = web::preset("gipps").unwrap_err();
    assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("model"));

    // A value of the wrong type is an input error, not a panic.
    let bad = js_sys::JSON::parse(r#"{"model":"idm","params":{"b":"fast"}}"#).unwrap();
    let err = web::check_spec(bad).unwrap_err();
    assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("model"));
}
