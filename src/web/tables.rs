//! The core's tables for the page: the paper's experiments ([`crate::sim::paper`]), a panel's
//! leader perturbations, the NGSIM reader's labels, and the CSV files a panel exports
//! ([`crate::sim::csv`]). The page keeps no copy of any of them.

use super::{input_error, param_error, to_js};
use crate::budget::Limits;
use crate::ngsim::{Action, Format, PlatoonOptions, ProblemKind, ThresholdInfo};
use crate::sim::{self, csv, paper, Scenario, Trajectories};
use js_sys::{Float64Array, Reflect};
use serde::Serialize;
use std::collections::BTreeMap;
use wasm_bindgen::prelude::*;

/// The NGSIM frame, s: a measured leader is resampled at it ([`sim::scenario::resample_speeds`]).
pub const FRAME_S: f64 = 0.1;

#[derive(Serialize)]
struct Experiments {
    seeds: usize,
    experiments: Vec<paper::Experiment>,
}

/// The paper's experiments as the page's buttons run them: `{seeds, experiments: [{id, title,
/// models, scenario}]}` ([`paper::paper_experiments`], [`paper::SEEDS`] seeds each).
#[wasm_bindgen(js_name = paperExperiments)]
pub fn paper_experiments() -> Result<JsValue, JsValue> {
    to_js(&Experiments {
        seeds: paper::SEEDS,
        experiments: paper::paper_experiments(),
    })
}

/// A panel's leader perturbations: `[{kind, label, preset}]` ([`paper::leader_choices`]).
#[wasm_bindgen(js_name = leaderChoices)]
pub fn leader_choices() -> Result<JsValue, JsValue> {
    to_js(&paper::leader_choices())
}

#[derive(Serialize)]
struct NgsimLabels {
    kinds: BTreeMap<String, &'static str>,
    actions: BTreeMap<String, &'static str>,
    formats: BTreeMap<String, &'static str>,
    thresholds: &'static [ThresholdInfo],
}

/// The JSON name serde gives a unit variant.
fn json_name<T: Serialize>(v: T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// The NGSIM reader's labels keyed by their JSON names: `{kinds: {bad_number: "not a number",
/// …}, actions: {…}, formats: {…}, thresholds: [{key, label, unit, title, whole}]}`
/// ([`ProblemKind::label`], [`Action::label`], [`Format::label`], [`PlatoonOptions::FIELDS`]).
#[wasm_bindgen(js_name = ngsimLabels)]
pub fn ngsim_labels() -> Result<JsValue, JsValue> {
    to_js(&NgsimLabels {
        kinds: ProblemKind::ALL
            .iter()
            .map(|k| (json_name(k), k.label()))
            .collect(),
        actions: Action::ALL
            .iter()
            .map(|a| (json_name(a), a.label()))
            .collect(),
        formats: Format::ALL
            .iter()
            .map(|f| (json_name(f), f.label()))
            .collect(),
        thresholds: &PlatoonOptions::FIELDS,
    })
}

/// `scenario` with its leader replaying a measured speed series (`t` in s, `v` in m/s),
/// resampled every [`FRAME_S`] ([`Scenario::replaying_leader`]); throws an Error naming
/// `scenario.perturbation.speeds` when the series cannot be replayed.
#[wasm_bindgen(js_name = replayScenario)]
pub fn replay_scenario(scenario: JsValue, t: &[f64], v: &[f64]) -> Result<JsValue, JsValue> {
    let scenario: Scenario =
        serde_wasm_bindgen::from_value(scenario).map_err(|e| input_error("scenario", e))?;
    let speeds = sim::scenario::resample_speeds(t, v, FRAME_S, Limits::current().samples)
        .map_err(|e| param_error(&e))?;
    to_js(&scenario.replaying_leader(FRAME_S, speeds))
}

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
