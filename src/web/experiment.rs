//! The experiment import of the page (`www/ngsim-experiment.js`): conversions over
//! [`crate::experiment`], no logic of their own. On the main thread the page asks for the
//! roles ([`experiment_roles`]), a file's detected columns from its beginning
//! ([`detect_experiment_columns`]), the car order after an edit ([`experiment_car_order`],
//! [`experiment_file_order`]), checks the picked files ([`check_experiment_files`]) and draws
//! Figure 5b ([`draw_leader_speed`]); in the NGSIM worker [`import_experiment`] reads the files.

use super::chart::Chart;
use super::draw::ChartOpts;
use super::ngsim::problem_error;
use super::read::need;
use super::state::budget_error;
use super::target::draw_on;
use super::{input_error, page_message, to_js};
use crate::budget::Limits;
use crate::experiment::{self, ColumnRole, DetectedColumn, ExperimentOptions, ImportError};
use crate::plot::LeaderSpeedPlot;
use js_sys::{Array, Float64Array, Reflect, Uint8Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

fn import_error(e: ImportError) -> JsValue {
    match e {
        ImportError::File(p) => problem_error(&p),
        ImportError::Budget(what, b) => {
            let err = budget_error(b.clone());
            let _ = Reflect::set(
                &err,
                &"message".into(),
                &page_message(&format!("{what}: {}", b.sentence())).into(),
            );
            err
        }
        ImportError::Invalid(field, m) => {
            let message = format!("{field}: {m}");
            super::param_error(&crate::models::ParamError::new(field, message))
        }
    }
}

/// The column roles for the page's pickers: `[{id, label}]` ([`ColumnRole::ALL`]).
#[wasm_bindgen(js_name = experimentRoles)]
pub fn experiment_roles() -> Result<JsValue, JsValue> {
    #[derive(Serialize)]
    struct Role {
        id: &'static str,
        label: &'static str,
    }
    to_js(
        &ColumnRole::ALL
            .iter()
            .map(|r| Role {
                id: r.id(),
                label: r.label(),
            })
            .collect::<Vec<_>>(),
    )
}

/// The detected columns of a file from its beginning (`head`, e.g. its first 64 KiB):
/// [`experiment::ColumnGuess`] `{file_name, headerless, columns: [{name, role, car, why}],
/// time_column, speed_columns, rows_seen}`. A beginning that is not text is refused first
/// (an Error whose `problem` names the file and line).
#[wasm_bindgen(js_name = detectExperimentColumns)]
pub fn detect_experiment_columns(head: &[u8], file_name: &str) -> Result<JsValue, JsValue> {
    super::init();
    experiment::check_text_start(head, file_name).map_err(|p| problem_error(&p))?;
    to_js(&experiment::detect_columns(
        &String::from_utf8_lossy(head),
        file_name,
    ))
}

/// The speed columns' names in car order ([`experiment::car_order`]) of `columns`
/// (`[{name, role, car, why}]`, as detected and edited).
#[wasm_bindgen(js_name = experimentCarOrder)]
pub fn experiment_car_order(columns: JsValue) -> Result<Vec<String>, JsValue> {
    let cols: Vec<DetectedColumn> =
        serde_wasm_bindgen::from_value(columns).map_err(|e| input_error("columns", e))?;
    Ok(experiment::car_order(&cols)
        .into_iter()
        .map(|i| cols[i].name.clone())
        .collect())
}

/// The order of per-vehicle files (indices into `names`), car 1 first ([`experiment::file_order`]).
#[wasm_bindgen(js_name = experimentFileOrder)]
pub fn experiment_file_order(names: Vec<String>) -> Vec<u32> {
    experiment::file_order(&names)
        .into_iter()
        .map(|i| i as u32)
        .collect()
}

/// Refuses picked files above the limits before any is read: more files than the files limit,
/// more bytes together than the bytes limit ([`experiment::check_files`]).
#[wasm_bindgen(js_name = checkExperimentFiles)]
pub fn check_experiment_files(names: Vec<String>, sizes: Vec<f64>) -> Result<(), JsValue> {
    let sizes: Vec<u64> = sizes
        .iter()
        .map(|&s| {
            if s.is_finite() && s > 0.0 {
                s as u64
            } else {
                0
            }
        })
        .collect();
    experiment::check_files(&names, &sizes, &Limits::current()).map_err(import_error)
}

/// Imports an experiment ([`experiment::import_experiment`]): `files` an array of `Uint8Array`s
/// (in `options.files`' order), `options` an [`ExperimentOptions`] `{files: [{file_name,
/// time_column}], cars: [{file, column}] (car 1 first), unit, window: [A, B] | null}`. Returns
/// `{time: Float64Array, leader: Float64Array (m/s), step, resampled, notes, steady, window,
/// window_source, curve: {cars, std, samples, columns, unit, window}}`.
#[wasm_bindgen(js_name = importExperiment)]
pub fn import_experiment(files: Array, options: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let opts: ExperimentOptions =
        serde_wasm_bindgen::from_value(options).map_err(|e| input_error("import options", e))?;
    let names: Vec<String> = opts.files.iter().map(|f| f.file_name.clone()).collect();
    let sizes: Vec<u64> = files
        .iter()
        .map(|f| f.dyn_ref::<Uint8Array>().map_or(0, |a| a.length() as u64))
        .collect();
    // Bounded before the bytes are copied into wasm memory.
    experiment::check_files(&names, &sizes, &Limits::current()).map_err(import_error)?;
    let bytes: Vec<Vec<u8>> = files
        .iter()
        .enumerate()
        .map(|(i, f)| {
            f.dyn_ref::<Uint8Array>()
                .map(Uint8Array::to_vec)
                .ok_or_else(|| input_error("files", format!("file {} is not bytes", i + 1)))
        })
        .collect::<Result<_, _>>()?;
    let slices: Vec<&[u8]> = bytes.iter().map(Vec::as_slice).collect();
    let imp =
        experiment::import_experiment(&slices, &opts, &Limits::current()).map_err(import_error)?;
    #[derive(Serialize)]
    struct Out<'a> {
        step: f64,
        resampled: bool,
        notes: &'a [String],
        steady: Option<(f64, f64)>,
        window: (f64, f64),
        window_source: experiment::WindowSource,
        curve: &'a experiment::StdCurve,
    }
    let out = to_js(&Out {
        step: imp.step,
        resampled: imp.resampled,
        notes: &imp.notes,
        steady: imp.steady,
        window: imp.window,
        window_source: imp.window_source,
        curve: &imp.curve,
    })?;
    Reflect::set(&out, &"time".into(), &Float64Array::from(&imp.time[..]))?;
    Reflect::set(
        &out,
        &"leader".into(),
        &Float64Array::from(&imp.speeds[0][..]),
    )?;
    Ok(out)
}

/// Figure 5b: the leader's speed against time ([`crate::plot::draw_leader_speed`]). `data`: `{t, v}`
/// (s, m/s; `Float64Array`s or arrays); options: `title`, `scale`, `window: [A, B]`,
/// `steady: [A, B]`. The chart's `at` reads (s, km/h).
#[wasm_bindgen(js_name = drawLeaderSpeed)]
pub fn draw_leader_speed(
    target: JsValue,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    #[derive(Deserialize, Default)]
    #[serde(default)]
    struct Extra {
        window: Option<(f64, f64)>,
        steady: Option<(f64, f64)>,
    }
    let extra: Extra = if options.is_undefined() || options.is_null() {
        Extra::default()
    } else {
        serde_wasm_bindgen::from_value(options.clone())
            .map_err(|e| input_error("plot options", e))?
    };
    let o = ChartOpts::from_js(options)?;
    let (t, v) = (need(&data, "t")?, need(&data, "v")?);
    let st = o.style();
    let plot = LeaderSpeedPlot {
        title: o.title.as_deref(),
        t: &t,
        v: &v,
        window: extra.window,
        steady: extra.steady,
    };
    draw_on(target, &plot, &st)
}
