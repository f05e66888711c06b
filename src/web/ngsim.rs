//! The NGSIM part of the page (`www/ngsim.js`, `www/ngsim-worker.js`): conversions over
//! [`crate::ngsim`] and [`crate::analysis`], no logic of their own.
//!
//! In the worker: [`NgsimLoad`] is fed a file chunk by chunk (`File.slice()` reads) and
//! finishes into an [`NgsimDataset`] (what the filter kept) whose summary comes out as a plain
//! object; [`NgsimDataset::lane`] builds one lane's time–space diagram ([`NgsimLane`]) whose
//! samples come out as `Float32Array`s, and whose platoons and ranked candidates come out as
//! plain objects. [`collapse_curves`] runs the horizontal shift collapse (Figure 4, Appendix B),
//! [`ngsim_sample`] writes the sample file (experiment files: [`super::experiment`]);
//! [`ngsim_labels`] gives the reader's labels (problems, actions, formats, thresholds).
//! On the main thread: [`draw_lane_diagram`] draws on the page's canvas (the std curves go
//! through [`super::draw::draw_std`]).
//!
//! Errors are JS `Error`s; a refused file's error carries `problem` (`{kind, action, line,
//! column, message}`, the message reading `file:line:column: text`).

use super::chart::Chart;
use super::draw::ChartOpts;
use super::target::draw_on;
use super::{init, input_error, page_message, to_js};
use crate::analysis::{self, AnalysisError, Collapse};
use crate::experiment;
use crate::models::ModelSpec;
use crate::ngsim::{
    self, throughput, Action, Dataset, Format, LaneDiagram, LoadError, ParseOptions, Parser,
    PlatoonOptions, Problem, ProblemKind, ThresholdInfo,
};
use crate::plot::{self, Highlight, PositionUnit, Track, TrajectoryPlot};
use js_sys::{Float32Array, Float64Array, Object, Reflect, Uint32Array, Uint8Array};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use wasm_bindgen::prelude::*;

fn set(obj: &Object, key: &str, value: impl Into<JsValue>) -> Result<(), JsValue> {
    Reflect::set(obj, &key.into(), &value.into()).map(|_| ())
}

/// A JS `Error` for a problem in a file, with the problem attached as `problem`.
pub(crate) fn problem_error(p: &Problem) -> JsValue {
    let err = js_sys::Error::new(&page_message(&p.message));
    let mut p = p.clone();
    p.message = page_message(&p.message);
    if let Ok(v) = to_js(&p) {
        let _ = Reflect::set(&err, &"problem".into(), &v);
    }
    err.into()
}

fn load_error(e: &LoadError) -> JsValue {
    problem_error(&e.problem)
}

fn analysis_error(e: &AnalysisError) -> JsValue {
    js_sys::Error::new(&page_message(e.message())).into()
}

fn platoon_options(v: JsValue) -> Result<PlatoonOptions, JsValue> {
    if v.is_undefined() || v.is_null() {
        return Ok(PlatoonOptions::default());
    }
    serde_wasm_bindgen::from_value(v).map_err(|e| input_error("platoon options", e))
}

/// The default selection thresholds ([`PlatoonOptions`]: `{min_time_on_lane_s,
/// min_section_fraction, max_cars, min_cars, oscillation_std_mps, jam_speed_ratio,
/// max_candidates}`), for the page's form.
#[wasm_bindgen(js_name = platoonDefaults)]
pub fn platoon_defaults() -> Result<JsValue, JsValue> {
    to_js(&PlatoonOptions::default())
}

/// A streaming load: `new NgsimLoad(options)`, `feed(chunk)` for every chunk in file order,
/// then `finish()`. `options` is a [`ParseOptions`] (`{file_name, location, filter: {location,
/// lanes, time_ms, summary_only}, split_gap_s, period_gap_s}`, every field optional).
#[wasm_bindgen]
pub struct NgsimLoad {
    parser: Parser,
}

#[wasm_bindgen]
impl NgsimLoad {
    /// A load with these `ParseOptions` (JSON; the defaults when absent).
    #[wasm_bindgen(constructor)]
    pub fn new(options: JsValue) -> Result<NgsimLoad, JsValue> {
        init();
        let opts: ParseOptions = if options.is_undefined() || options.is_null() {
            ParseOptions::default()
        } else {
            serde_wasm_bindgen::from_value(options).map_err(|e| input_error("load options", e))?
        };
        Ok(NgsimLoad {
            parser: Parser::new(opts),
        })
    }

    /// Parses the next chunk (the result never depends on where chunks are cut). A refused
    /// file throws its problem; the load then stays failed.
    pub fn feed(&mut self, chunk: &[u8]) -> Result<(), JsValue> {
        self.parser.feed(chunk).map_err(|e| load_error(&e))
    }

    /// Bytes fed so far.
    #[wasm_bindgen(getter, js_name = bytesRead)]
    pub fn bytes_read(&self) -> f64 {
        self.parser.bytes_read() as f64
    }

    /// Rows kept so far (what stays in memory).
    #[wasm_bindgen(getter, js_name = rowsKept)]
    pub fn rows_kept(&self) -> f64 {
        self.parser.rows_kept() as f64
    }

    /// The end of the file: groups, sorts and summarises.
    pub fn finish(self) -> Result<NgsimDataset, JsValue> {
        let ds = self.parser.finish().map_err(|e| load_error(&e))?;
        Ok(NgsimDataset { ds })
    }
}

/// A loaded file (the rows its filter kept).
#[wasm_bindgen]
pub struct NgsimDataset {
    pub(crate) ds: Dataset,
}

#[wasm_bindgen]
impl NgsimDataset {
    /// The [`ngsim::Summary`] as a plain object (the CLI's `--json` shape).
    pub fn summary(&self) -> Result<JsValue, JsValue> {
        to_js(&self.ds.summary)
    }

    /// Why the filter kept nothing, naming what the file has (its locations, rows and lanes),
    /// as the CLI says it ([`ngsim::Summary::empty_filter`]); `undefined` when it kept rows
    /// (or was a summary pass).
    #[wasm_bindgen(js_name = emptyFilter)]
    pub fn empty_filter(&self) -> Option<String> {
        self.ds.summary.empty_filter()
    }

    /// The Lane_IDs with kept rows in period `period` (index into the summary's periods), in
    /// increasing order.
    #[wasm_bindgen(js_name = keptLanes)]
    pub fn kept_lanes(&self, period: usize) -> Vec<u8> {
        let mut lanes = ngsim::LaneSet::default();
        for v in self.ds.vehicles.iter().filter(|v| v.period == period) {
            for r in v.rows.clone() {
                lanes.insert(self.ds.rows.lane[r]);
            }
        }
        lanes.to_vec()
    }

    /// The leftmost lane with kept rows in the period (the paper's choice), if any.
    #[wasm_bindgen(js_name = leftmostLane)]
    pub fn leftmost_lane(&self, period: usize) -> Option<u8> {
        ngsim::leftmost_lane(&self.ds, period)
    }

    /// The time–space diagram of `lane` in `period`, with `options` a [`PlatoonOptions`]
    /// (absent: the defaults).
    pub fn lane(&self, period: usize, lane: u8, options: JsValue) -> Result<NgsimLane, JsValue> {
        let opts = platoon_options(options)?;
        let diagram = LaneDiagram::new(&self.ds, period, lane, &opts)
            .map_err(|e| JsValue::from(js_sys::Error::new(&e.0)))?;
        Ok(NgsimLane { diagram, opts })
    }
}

/// One lane of one period: its diagram, vehicles, platoons and candidates.
#[wasm_bindgen]
pub struct NgsimLane {
    diagram: LaneDiagram,
    opts: PlatoonOptions,
}

#[wasm_bindgen]
impl NgsimLane {
    /// `{period, location, lane, section: [y0, y1], t, y, v, start, end, flags, vehicleId,
    /// laneVehicle}`: samples as `Float32Array`s (s since the period start, Local_Y m, m/s),
    /// trajectory pieces as `Uint32Array`s of sample ranges, `flags` bit 1 = lane changer,
    /// bit 2 = short stay (drawn in blue).
    pub fn data(&self) -> Result<JsValue, JsValue> {
        let d = &self.diagram;
        let out = Object::new();
        set(&out, "period", d.period as f64)?;
        set(&out, "location", d.location as f64)?;
        set(&out, "lane", f64::from(d.lane))?;
        set(&out, "section", to_js(&d.section)?)?;
        set(&out, "t", Float32Array::from(&d.t[..]))?;
        set(&out, "y", Float32Array::from(&d.y[..]))?;
        set(&out, "v", Float32Array::from(&d.v[..]))?;
        let tr = &d.trajectories;
        let u32s = |f: &dyn Fn(&ngsim::Trajectory) -> u32| {
            Uint32Array::from(&tr.iter().map(f).collect::<Vec<u32>>()[..])
        };
        set(&out, "start", u32s(&|t| t.start as u32))?;
        set(&out, "end", u32s(&|t| t.end as u32))?;
        set(&out, "vehicleId", u32s(&|t| t.vehicle_id))?;
        set(&out, "laneVehicle", u32s(&|t| t.lane_vehicle as u32))?;
        let flags: Vec<u8> = tr
            .iter()
            .map(|t| u8::from(t.changes_lane) | (u8::from(t.short) << 1))
            .collect();
        set(&out, "flags", Uint8Array::from(&flags[..]))?;
        Ok(out.into())
    }

    /// The lane's vehicles ([`ngsim::LaneVehicle`] objects; index = lane vehicle).
    pub fn vehicles(&self) -> Result<JsValue, JsValue> {
        to_js(&self.diagram.vehicles)
    }

    /// The lane vehicle whose trajectory passes nearest to (t s, Local_Y m), if any is on the
    /// lane within 0.5 s of `t`.
    #[wasm_bindgen(js_name = vehicleNear)]
    pub fn vehicle_near(&self, t: f64, y: f64) -> Option<usize> {
        self.diagram.vehicle_near(t, y)
    }

    /// The platoon led by lane vehicle `leader` ([`ngsim::Platoon`]), with the leader's
    /// measured speed as `leaderTrace: {t, v}` (`Float64Array`s, s and m/s).
    pub fn platoon(&self, leader: usize) -> Result<JsValue, JsValue> {
        let p = ngsim::platoon_from(&self.diagram, leader, &self.opts)
            .map_err(|e| JsValue::from(js_sys::Error::new(&e.0)))?;
        let out = to_js(&p)?;
        let (t, v) = self.diagram.speed_trace(leader);
        let trace = Object::new();
        let wide = |a: &[f32]| a.iter().map(|&x| f64::from(x)).collect::<Vec<f64>>();
        set(&trace, "t", Float64Array::from(&wide(&t)[..]))?;
        set(&trace, "v", Float64Array::from(&wide(&v)[..]))?;
        Reflect::set(&out, &"leaderTrace".into(), &trace)?;
        Ok(out)
    }

    /// The ranked, non-overlapping candidate platoons ([`ngsim::propose_platoons`]).
    pub fn candidates(&self) -> Result<JsValue, JsValue> {
        to_js(&ngsim::propose_platoons(&self.diagram, &self.opts))
    }

    /// Why no candidate qualifies, with counts ([`ngsim::candidate_shortfall`]).
    #[wasm_bindgen(js_name = noCandidates)]
    pub fn no_candidates(&self) -> Result<JsValue, JsValue> {
        to_js(&ngsim::candidate_shortfall(&self.diagram, &self.opts))
    }
}

/// One std curve to collapse: car numbers (absent: 1, 2, …) and std of speed, m/s.
#[derive(Debug, Deserialize)]
struct Curve {
    #[serde(default)]
    cars: Option<Vec<f64>>,
    std: Vec<f64>,
}

/// A collapse and the merged curve as a per-car field reference.
#[derive(Serialize)]
struct Collapsed {
    #[serde(flatten)]
    collapse: Collapse,
    /// The common fit at cars 1..=n, n the last shifted car the data reach (a std curve for
    /// the model panels' Table 1), m/s.
    reference: Vec<f64>,
}

fn collapse_inputs(curves: JsValue) -> Result<Vec<Vec<(f64, f64)>>, JsValue> {
    let curves: Vec<Curve> =
        serde_wasm_bindgen::from_value(curves).map_err(|e| input_error("curves", e))?;
    curves
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let cars: Vec<f64> = match c.cars {
                Some(cars) if cars.len() != c.std.len() => {
                    return Err(input_error(
                        "curves",
                        format!(
                            "curve {}: {} car numbers for {} values",
                            i + 1,
                            cars.len(),
                            c.std.len()
                        ),
                    ))
                }
                Some(cars) => cars,
                None => (1..=c.std.len()).map(|k| k as f64).collect(),
            };
            Ok(cars.into_iter().zip(c.std).collect())
        })
        .collect()
}

/// The horizontal shift collapse (Figure 4a, Appendix B) of `curves` (`[{cars?, std}]`) and
/// the exponential fit of the merged data (Figure 4b). With `shifts` an array of numbers, those
/// shifts are used as they are (edited by the user); otherwise `fixed` (`[Δ | null]`, empty:
/// curve 1 at 0) says which shifts are fixed and the others are fitted. Returns
/// `{shifts, fixed, fit: {a, x0, y0, rmse, r_squared, n}, dataset_rmse, rounds, reference}`.
#[wasm_bindgen(js_name = collapseCurves)]
pub fn collapse_curves(
    curves: JsValue,
    fixed: JsValue,
    shifts: JsValue,
) -> Result<JsValue, JsValue> {
    init();
    let data = collapse_inputs(curves)?;
    let c = if shifts.is_undefined() || shifts.is_null() {
        let fixed: Vec<Option<f64>> = if fixed.is_undefined() || fixed.is_null() {
            Vec::new()
        } else {
            serde_wasm_bindgen::from_value(fixed).map_err(|e| input_error("fixed shifts", e))?
        };
        analysis::collapse(&data, &fixed)
    } else {
        let shifts: Vec<f64> =
            serde_wasm_bindgen::from_value(shifts).map_err(|e| input_error("shifts", e))?;
        analysis::collapse_with_shifts(&data, &shifts)
    }
    .map_err(|e| analysis_error(&e))?;
    let last = data
        .iter()
        .zip(&c.shifts)
        .flat_map(|(d, s)| d.iter().map(move |(x, _)| x + s))
        .fold(f64::NEG_INFINITY, f64::max);
    let n = if last.is_finite() {
        last.floor().clamp(2.0, 1000.0) as usize
    } else {
        2
    };
    let reference = (1..=n).map(|k| c.fit.eval(k as f64)).collect();
    to_js(&Collapsed {
        collapse: c,
        reference,
    })
}

/// The column names of an experiment CSV from its beginning (`head`, its first bytes), as
/// the column reader reads them ([`experiment::platoon_csv_columns`]), for the column
/// pickers; a beginning that is not text is refused first ([`experiment::check_text_start`]: an
/// Error whose `problem` names the file and line), so no binary is shown as a name.
#[wasm_bindgen(js_name = experimentColumns)]
pub fn experiment_columns(head: &[u8], file_name: &str) -> Result<Vec<String>, JsValue> {
    experiment::check_text_start(head, file_name).map_err(|p| problem_error(&p))?;
    Ok(experiment::platoon_csv_columns(&String::from_utf8_lossy(
        head,
    )))
}

/// The sample file that ships with the page ([`crate::sim::ngsim_sample`]): model `model`
/// (an id, e.g. `"2d-idm"`) with the paper's parameters and `seed`, written as NGSIM text.
/// Returns `{text: Uint8Array, model, seed, section, lane_changers, stats}`.
#[wasm_bindgen(js_name = ngsimSample)]
pub fn ngsim_sample(model: &str, seed: f64) -> Result<JsValue, JsValue> {
    init();
    let seed = crate::sim::json_seed(seed).map_err(|e| super::param_error(&e))?;
    let spec = ModelSpec::preset(model).map_err(|e| super::param_error(&e))?;
    let s = crate::sim::ngsim_sample(&spec, seed).map_err(|e| super::param_error(&e))?;
    let out = to_js(&s)?;
    Reflect::set(&out, &"text".into(), &Uint8Array::from(&s.text[..]))?;
    Ok(out)
}

/// The parser benchmark's text file ([`throughput::generate_text`]) of about `bytes` bytes.
#[wasm_bindgen(js_name = ngsimBenchText)]
pub fn ngsim_bench_text(bytes: f64) -> Vec<u8> {
    throughput::generate_text(bytes.clamp(0.0, 2e9) as usize)
}

/// The size of this instance's wasm memory, bytes (it grows and never shrinks: the peak).
#[wasm_bindgen(js_name = wasmMemoryBytes)]
pub fn wasm_memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) as f64) * 65536.0
}

// ------------------------------------------------------------------------------------------
// Drawing (main thread)

fn typed_f64(obj: &JsValue, key: &str) -> Result<Option<Vec<f64>>, JsValue> {
    let v = Reflect::get(obj, &key.into())?;
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    if let Some(a) = v.dyn_ref::<Float32Array>() {
        return Ok(Some(a.to_vec().into_iter().map(f64::from).collect()));
    }
    if let Some(a) = v.dyn_ref::<Float64Array>() {
        return Ok(Some(a.to_vec()));
    }
    serde_wasm_bindgen::from_value(v)
        .map(Some)
        .map_err(|e| input_error(key, e))
}

fn need_f64(obj: &JsValue, key: &str) -> Result<Vec<f64>, JsValue> {
    typed_f64(obj, key)?.ok_or_else(|| input_error(key, "missing"))
}

/// A `Uint32Array`, `Uint8Array` or array of whole numbers under `key`.
fn need_u32(obj: &JsValue, key: &str) -> Result<Vec<u32>, JsValue> {
    let v = Reflect::get(obj, &key.into())?;
    if let Some(a) = v.dyn_ref::<Uint32Array>() {
        return Ok(a.to_vec());
    }
    if let Some(a) = v.dyn_ref::<Uint8Array>() {
        return Ok(a.to_vec().into_iter().map(u32::from).collect());
    }
    serde_wasm_bindgen::from_value(v).map_err(|e| input_error(key, e))
}

/// A lane's time–space diagram coloured by speed (Figure 2 / A1), lane changers and short
/// stays in blue. `data`: [`NgsimLane::data`]'s object. Options: `title`, `scale`, `xRange`
/// (s), `yRange` (m), `speedRangeKmh`, `flaggedLabel`, `highlight` (`[{vehicle, colour,
/// label}]`: lane vehicle indices drawn thick in palette colours, e.g. chosen leaders).
#[wasm_bindgen(js_name = drawLaneDiagram)]
pub fn draw_lane_diagram(
    target: JsValue,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let (t, y, v) = (
        need_f64(&data, "t")?,
        need_f64(&data, "y")?,
        need_f64(&data, "v")?,
    );
    let (start, end, flags) = (
        need_u32(&data, "start")?,
        need_u32(&data, "end")?,
        need_u32(&data, "flags")?,
    );
    let n = t.len().min(y.len()).min(v.len());
    let mut tracks = Vec::with_capacity(start.len());
    let mut flagged = Vec::new();
    for (i, (&a, &b)) in start.iter().zip(&end).enumerate() {
        let (a, b) = (a as usize, b as usize);
        if a >= b || b > n {
            return Err(input_error(
                "lane diagram",
                format!("trajectory {i} spans samples {a}..{b} of {n}"),
            ));
        }
        if flags.get(i).is_some_and(|&f| f != 0) {
            flagged.push(tracks.len());
        }
        tracks.push(Track {
            t: &t[a..b],
            x: &y[a..b],
            v: &v[a..b],
        });
    }
    if tracks.is_empty() {
        return Err(input_error("lane diagram", "the lane has no trajectory"));
    }
    let st = o.style();
    let label = o
        .flagged_label
        .clone()
        .unwrap_or_else(|| "lane changers, short stays".into());
    let highlighted: Vec<Highlight> = o
        .highlight
        .iter()
        .map(|h| Highlight {
            vehicle: h.vehicle,
            colour: st.series_colour(h.colour),
            label: &h.label,
        })
        .collect();
    let mut p = TrajectoryPlot::new(plot::TrajectoryData::Tracks(&tracks));
    p.title = o.title.as_deref();
    p.flagged = &flagged;
    p.flagged_label = &label;
    p.highlighted = &highlighted;
    p.time_range = o.x_range;
    p.position_range = o.y_range;
    p.speed_range_kmh = o.speed_range_kmh;
    p.position_unit = PositionUnit::Metre;
    draw_on(target, &p, &st)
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
