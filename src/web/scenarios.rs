//! What a panel can run, from the core: the paper's experiments as the page's buttons run them
//! ([`crate::sim::paper`]), a panel's leader perturbations, and a scenario whose leader replays
//! a measured speed series. The page keeps no copy of any of them.

use super::{input_error, param_error, to_js};
use crate::budget::Limits;
use crate::sim::{self, paper, Scenario};
use serde::Serialize;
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
