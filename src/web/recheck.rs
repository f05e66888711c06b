//! The calibration's re-check on fresh seeds from the shares the workers ran
//! ([`crate::calib::Problem::recheck_parts`]): conversions only.

use super::calib::problem_of;
use super::{input_error, param_error, to_js};
use crate::sim::SeedCurves;
use wasm_bindgen::prelude::*;

/// The re-check of the best set from `parts` (its `SeedCurves` on the re-check problem's
/// seeds, in order; `problem` a `recheckProblem()` job's problem): `{seeds, first_seed, rmse,
/// rmse_ci95, rmspe, rmse_per_seed: {mean, sd}, interval, collisions}`, or `undefined` when a
/// run stopped early. Throws when the parts are not those seeds.
#[wasm_bindgen(js_name = recheckSeedParts)]
pub fn recheck_seed_parts(problem: JsValue, parts: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let parts: Vec<SeedCurves> =
        serde_wasm_bindgen::from_value(parts).map_err(|e| input_error("parts", e))?;
    let problem = problem_of(problem)?;
    match problem.recheck_parts(&parts).map_err(|e| param_error(&e))? {
        Some(r) => to_js(&r),
        None => Ok(JsValue::UNDEFINED),
    }
}
