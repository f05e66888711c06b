//! The CSV files a panel exports, written by the core ([`crate::sim::csv`]): its trajectories
//! as the CLI's `simulate --out` writes them and its std curves. The page keeps no copy of the
//! format.

use super::input_error;
use crate::sim::{csv, Trajectories};
use js_sys::{Float64Array, Reflect};
use wasm_bindgen::prelude::*;

/// The numbers under `key` of `obj` (a Float64Array or an array of numbers).
fn numbers(obj: &JsValue, key: &str) -> Result<Vec<f64>, JsValue> {
    let v = Reflect::get(obj, &key.into())?;
    if v.is_undefined() || v.is_null() {
        return Err(input_error(key, "it is missing"));
    }
    Ok(Float64Array::new(&v).to_vec())
}

/// A panel result's trajectories (`result.trajectories`: `{cars, interval, t, x, v,
/// spacing}`) as the CLI's `simulate --out` writes them ([`csv::write_trajectories_csv`]).
#[wasm_bindgen(js_name = trajectoriesCsv)]
pub fn trajectories_csv(trajectories: JsValue) -> Result<String, JsValue> {
    let cars = Reflect::get(&trajectories, &"cars".into())?
        .as_f64()
        .unwrap_or(0.0);
    let tr = Trajectories {
        interval: Reflect::get(&trajectories, &"interval".into())?
            .as_f64()
            .unwrap_or(0.0),
        cars: cars.max(0.0) as usize,
        t: numbers(&trajectories, "t")?,
        x: numbers(&trajectories, "x")?,
        v: numbers(&trajectories, "v")?,
        spacing: numbers(&trajectories, "spacing")?,
    };
    let n = tr.t.len() * tr.cars;
    if tr.x.len() != n || tr.v.len() != n || tr.spacing.len() != n {
        return Err(input_error(
            "trajectories",
            format!("x, v and spacing need {n} values (samples × cars)"),
        ));
    }
    Ok(csv::trajectories_csv(&tr))
}

/// A panel result's std curves (`result`: `{summary: {seeds}, std: {mean, sd, reference,
/// meanSpeed, curves}}`) as the page exports them ([`csv::write_std_curves_csv`]).
#[wasm_bindgen(js_name = stdCurvesCsv)]
pub fn std_curves_csv(result: JsValue) -> Result<String, JsValue> {
    let summary = Reflect::get(&result, &"summary".into())?;
    let seeds: Vec<u64> = numbers(&summary, "seeds")?
        .into_iter()
        .map(|s| s as u64)
        .collect();
    let std = Reflect::get(&result, &"std".into())?;
    let (mean, sd) = (numbers(&std, "mean")?, numbers(&std, "sd")?);
    let (reference, mean_speed) = (numbers(&std, "reference")?, numbers(&std, "meanSpeed")?);
    let curves = numbers(&std, "curves")?;
    Ok(csv::std_curves_csv(&csv::StdCurves {
        seeds: &seeds,
        mean: &mean,
        sd: &sd,
        reference: &reference,
        mean_speed: &mean_speed,
        curves: &curves,
    }))
}
