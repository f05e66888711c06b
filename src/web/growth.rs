//! A panel's growth along the platoon on the page: the per-link amplification Γᵢ of
//! its std curves over its seeds (`analysis::growth`), the transfer from car K − 1 to car K of
//! its first seed (`growth::simulated_transfer`, run on an engine worker), the occupancy of a
//! follower's speed–spacing plane against another panel's (`growth::occupancies`,
//! `analysis::occupancy::overlap_distance`), and their charts and CSVs. Conversions only: the
//! numbers, labels, defaults and refusals are the core's.

use super::chart::{Chart, Drawn};
use super::draw::ChartOpts;
use super::read::{floats, number, string};
use super::run::PanelConfig;
use super::target::{draw_on, Figure};
use super::{input_error, param_error, to_js};
use crate::analysis::occupancy::{self, Occupancy};
use crate::analysis::{self, spectral};
use crate::calib::PlatoonRecord;
use crate::growth::{self, Binning, FollowerStates, Transfer};
use crate::models::{ParamError, MODELS};
use crate::plot::growth::{draw_amplification, draw_transfer, AmplificationPlot, TransferPlot};
use crate::plot::{GridAxis, HeatmapPlot, PlotError, PlotStyle};
use js_sys::Reflect;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;
use serde_json::json;
use wasm_bindgen::prelude::*;

/// The car a transfer or an occupancy is of when none is asked for (the CLI's `--car`).
pub const DEFAULT_CAR: usize = 2;

/// The overlap distance as the page states it (`analysis::occupancy::overlap_distance`).
pub const OVERLAP_DEFINITION: &str =
    "overlap distance 1 − Σ min(p, q) over the cells, p and q each histogram's share of its samples (0: the same region in the same shares, 1: disjoint regions)";

fn model_label(id: &str) -> &'static str {
    MODELS
        .iter()
        .find(|m| m.id == id)
        .map_or("the model", |m| m.label)
}

/// Reads and checks a panel's configuration (the worker's `run` message's), within the limits.
fn panel_config(config: JsValue) -> Result<(PanelConfig, Vec<u64>), JsValue> {
    let c: PanelConfig =
        serde_wasm_bindgen::from_value(config).map_err(|e| input_error("panel", e))?;
    let seeds = c.validate().map_err(|e| param_error(&e))?;
    Ok((c, seeds))
}

/// A car number from the page's field (a whole number, else refused naming `car`).
fn car_of(car: f64) -> Result<usize, JsValue> {
    if car.is_finite() && car.fract() == 0.0 && (0.0..=1e6).contains(&car) {
        Ok(car as usize)
    } else {
        Err(param_error(&ParamError::new(
            "car",
            format!(
                "{}: a car is a whole number (2 = the first follower)",
                crate::budget::readable_number(car)
            ),
        )))
    }
}

/// The growth section's fields for panel `config`: `{car: {label, default, min, max}, segment:
/// {label, unit, default_s, min_s, hint}}` — the segment's default is the core's (a quarter
/// of the window's samples as a power of two), its least [`spectral::MIN_SEGMENT_SAMPLES`]
/// steps.
#[wasm_bindgen(js_name = growthFields)]
pub fn growth_fields(config: JsValue) -> Result<JsValue, JsValue> {
    let (c, _) = panel_config(config)?;
    let dt = c.spec.dt();
    let (a, b) = c.scenario.window;
    let samples = ((b - a) / dt + 1e-9).floor() as usize + 1;
    let default_s = spectral::default_segment_samples(samples) as f64 * dt;
    let min_s = spectral::MIN_SEGMENT_SAMPLES as f64 * dt;
    to_js(&json!({
        "car": {
            "label": "car K (transfer from K − 1)",
            "default": DEFAULT_CAR,
            "min": 2,
            "max": c.scenario.n_vehicles,
        },
        "segment": {
            "label": "segment",
            "unit": "s",
            "default_s": default_s,
            "min_s": min_s,
            "hint": format!(
                "empty: {} s, a quarter of the window {}–{} s as a power of two of {} s steps; at least {} s, at most half the window",
                crate::budget::readable_number(default_s),
                crate::budget::readable_number(a),
                crate::budget::readable_number(b),
                crate::budget::readable_number(dt),
                crate::budget::readable_number(min_s),
            ),
        },
        "occupancy_car": {
            "label": "follower",
            "default": DEFAULT_CAR,
            "min": 2,
            "max": c.scenario.n_vehicles,
        },
        "overlap_definition": OVERLAP_DEFINITION,
        "measured": {
            "label": "measured platoon",
            "hint": format!(
                "an experiment CSV (time, a speed column per car, leader first, and a gap or position column per follower), over its whole record: its transfer beside the panel's, its follower's occupancy against the panel's (spacing = gap + {} m)",
                crate::budget::readable_number(growth::DEFAULT_VEHICLE_LENGTH)
            ),
        },
        "measures": growth::AMPLIFICATION_MEASURES.iter().map(|(id, label)| json!({"id": id, "label": label})).collect::<Vec<_>>(),
    }))
}

/// The per-link amplification of a panel's result (`result.std.curves`, every seed's std
/// curve, `curves[k * cars + i]`; `result.summary.{cars, seeds, model}`): `{cars: [2..N],
/// gamma, sd, per_seed: [[...]], seeds, summary: {links, mean, share_above_one}, text, label}`
/// — Γ's mean and s.d. over the seeds where it exists, as `std --json`'s `amplification`.
#[wasm_bindgen(js_name = growthAmplification)]
pub fn growth_amplification(result: JsValue) -> Result<JsValue, JsValue> {
    let summary = Reflect::get(&result, &"summary".into())?;
    let std = Reflect::get(&result, &"std".into())?;
    let cars = number(&summary, "cars").unwrap_or(0.0);
    let curves = floats(&std, "curves")?.ok_or_else(|| input_error("std", "no curves"))?;
    if !(cars.fract() == 0.0 && cars >= 1.0) || curves.len() % cars as usize != 0 {
        return Err(input_error(
            "std",
            format!("{} values are not curves of {cars} cars", curves.len()),
        ));
    }
    let n = cars as usize;
    let per_seed: Vec<Vec<f64>> = curves.chunks(n).map(|c| c.to_vec()).collect();
    let model = string(&summary, "model").unwrap_or_default();
    amplification_js(&per_seed, model_label(&model), "std")
}

/// [`growth_amplification`]'s shape for one quantity per car and seed (`per_seed[k][i]`):
/// Γᵢ = qᵢ/qᵢ₋₁ per seed, their mean and s.d. over the seeds, the summary and its text;
/// `measure` is one of [`growth::AMPLIFICATION_MEASURES`] (`std`: Γ of the std of speed; `amplitude`: the ratio of
/// the peak-to-peak speeds).
fn amplification_js(per_seed: &[Vec<f64>], model: &str, measure: &str) -> Result<JsValue, JsValue> {
    let symbol = if measure == "amplitude" { "A" } else { "Γ" };
    let n = per_seed.first().map_or(0, Vec::len);
    let (gamma, sd) = analysis::amplification_over_seeds(per_seed);
    let s = analysis::growth::summarize(&gamma);
    let seeds = per_seed.len();
    let text = summary_text(&s);
    to_js(&json!({
        "cars": (2..=n).collect::<Vec<_>>(),
        "gamma": gamma,
        "sd": sd,
        "per_seed": per_seed.iter().map(|c| analysis::amplification(c)).collect::<Vec<_>>(),
        "seeds": seeds,
        "summary": s,
        "text": text,
        "measure": measure,
        "label": format!("{model}: {symbol}, mean over {seeds} seed{}", if seeds == 1 { "" } else { "s" }),
    }))
    .and_then(|v| keep_nan(v, &gamma, &sd))
}

/// The amplitude ratio Aᵢ/Aᵢ₋₁ of panel `config`'s runs: every seed run again with the
/// peak-to-peak speed of each car over the window recorded ([`Scenario::speed_amplitude`],
/// off in a panel's own run: it costs a fast model a fifth of its step), the ratio per link
/// per seed with their mean and s.d. — [`growth_amplification`]'s shape, as `std --json`'s
/// `amplitude_ratio` and `amplitude_ratio_sd`. An engine worker's job.
///
/// [`Scenario::speed_amplitude`]: crate::sim::Scenario::speed_amplitude
#[wasm_bindgen(js_name = growthAmplitude)]
pub fn growth_amplitude(config: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let (c, seeds) = panel_config(config)?;
    let scenario = crate::sim::Scenario {
        speed_amplitude: true,
        trajectory_interval: 0.0,
        trace_cars: Vec::new(),
        ..c.scenario
    };
    let e = crate::sim::run_ensemble(&c.spec, &scenario, &seeds).map_err(|e| param_error(&e))?;
    amplification_js(&e.runs.peak_to_peak, model_label(c.spec.id()), "amplitude")
}

/// The per-link amplification of one measured std curve (`std`, m/s, car 1 first: an NGSIM
/// platoon or an imported experiment, as `platoon --json`'s `amplification`), labelled
/// `label`: [`growth_amplification`]'s shape with no s.d. and one curve.
#[wasm_bindgen(js_name = curveAmplification)]
pub fn curve_amplification(std: Vec<f64>, label: &str) -> Result<JsValue, JsValue> {
    if std.is_empty() {
        return Err(input_error("std", "an empty std curve"));
    }
    let gamma = analysis::amplification(&std);
    let s = analysis::growth::summarize(&gamma);
    let v = to_js(&json!({
        "cars": (2..=std.len()).collect::<Vec<_>>(),
        "per_seed": [gamma.clone()],
        "seeds": 1,
        "summary": s,
        "text": summary_text(&s),
        "label": format!("{label}: Γ"),
    }))?;
    Reflect::set(
        &v,
        &"gamma".into(),
        &js_sys::Float64Array::from(&gamma[..]).into(),
    )?;
    Ok(v)
}

/// The summary in words: mean Γ and the share of links above 1.
fn summary_text(s: &analysis::AmplificationSummary) -> String {
    if s.links == 0 {
        "no link has a Γ: the car ahead's std of speed is 0 everywhere".to_string()
    } else {
        format!(
            "mean Γ over {} links {:.4}; {:.0} % of the links above 1 (the disturbance grew)",
            s.links,
            s.mean,
            100.0 * s.share_above_one
        )
    }
}

/// serde_json has no NaN (a link without Γ becomes null): put the numbers back as JS numbers.
fn keep_nan(v: JsValue, gamma: &[f64], sd: &[f64]) -> Result<JsValue, JsValue> {
    let arr = |x: &[f64]| js_sys::Float64Array::from(x).into();
    Reflect::set(&v, &"gamma".into(), &arr(gamma))?;
    Reflect::set(&v, &"sd".into(), &arr(sd))?;
    Ok(v)
}

/// The transfer as the page gets it: the core's [`Transfer`] and its legends.
#[derive(Serialize)]
struct PageTransfer {
    #[serde(flatten)]
    transfer: Transfer,
    seed: u64,
    model: String,
    label: String,
    theory_label: Option<String>,
    text: String,
}

/// The transfer from car `car − 1` to car `car` in the first seed's run of panel `config`,
/// with segments of `segment` s (`null`: the core's default). An engine worker's job (it runs
/// the model again). Refusals name `car`, `segment` or `window` (no default segment fits).
#[wasm_bindgen(js_name = growthTransfer)]
pub fn growth_transfer(
    config: JsValue,
    car: f64,
    segment: Option<f64>,
) -> Result<JsValue, JsValue> {
    super::init();
    let (c, seeds) = panel_config(config)?;
    let car = car_of(car)?;
    let seed = seeds[0];
    let t = growth::simulated_transfer(&c.spec, &c.scenario, seed, car, segment)
        .map_err(|e| param_error(&e))?;
    let label = model_label(c.spec.id());
    let text = transfer_text(&format!("seed {seed}, window"), &t);
    let out = PageTransfer {
        label: format!(
            "Welch estimate, car {} → {car} ({label}, seed {seed})",
            car - 1
        ),
        theory_label: t
            .theory_gain
            .as_ref()
            .map(|_| format!("{label} linear |H(jω)| (eq. 10)")),
        model: c.spec.id().to_string(),
        seed,
        text,
        transfer: t,
    };
    to_js(&out)
}

/// The occupancy of follower `car` in the first seed's run of panel `config` over its window,
/// and, with `against` (another panel's config), the same follower's of its first seed on the
/// same edges with their overlap distance: the CLI's `occupancy --json` (`{car, window, dt,
/// spacing_edges, speed_edges, counts, samples, outside, against?, distance?}`) and
/// `definition`. An engine worker's job.
#[wasm_bindgen(js_name = growthOccupancy)]
pub fn growth_occupancy(config: JsValue, car: f64, against: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let car = car_of(car)?;
    let states = |config: JsValue| -> Result<FollowerStates, JsValue> {
        let (c, seeds) = panel_config(config)?;
        growth::simulated_states(&c.spec, &c.scenario, seeds[0], car).map_err(|e| param_error(&e))
    };
    let first = states(config)?;
    let other = if against.is_undefined() || against.is_null() {
        None
    } else {
        Some(states(against).map_err(|e| against_error("the other panel", &e))?)
    };
    occupancy_value(car, &first, other.as_ref())
}

/// [`growth_occupancy`] against the same follower of a measured platoon (`record`, the page's
/// platoon file read by `readPlatoonRecord`: its whole record, the spacing its gap plus
/// [`growth::DEFAULT_VEHICLE_LENGTH`]), binned on the same cells: the simulated and the
/// measured region of the speed–spacing plane side by side, with their overlap distance.
#[wasm_bindgen(js_name = growthOccupancyMeasured)]
pub fn growth_occupancy_measured(
    config: JsValue,
    car: f64,
    record: JsValue,
) -> Result<JsValue, JsValue> {
    super::init();
    let car = car_of(car)?;
    let (c, seeds) = panel_config(config)?;
    let first = growth::simulated_states(&c.spec, &c.scenario, seeds[0], car)
        .map_err(|e| param_error(&e))?;
    let rec: PlatoonRecord =
        serde_wasm_bindgen::from_value(record).map_err(|e| input_error("platoon", e))?;
    let measured = growth::measured_states(
        &rec.time,
        &rec.speeds,
        &rec.gaps,
        growth::DEFAULT_VEHICLE_LENGTH,
        car,
        None,
    )
    .map_err(|e| param_error(&e))?;
    occupancy_value(car, &first, Some(&measured))
}

/// A refusal of the other input, named `against`, in its own words after `what`.
fn against_error(what: &str, e: &JsValue) -> JsValue {
    let m = Reflect::get(e, &"message".into())
        .ok()
        .and_then(|m| m.as_string())
        .unwrap_or_default();
    param_error(&ParamError::new("against", format!("{what}: {m}")))
}

/// The occupancy JSON of `first` (and `other` on the same cells, with their distance).
fn occupancy_value(
    car: usize,
    first: &FollowerStates,
    other: Option<&FollowerStates>,
) -> Result<JsValue, JsValue> {
    let inputs: Vec<&FollowerStates> = std::iter::once(first).chain(other).collect();
    let binned = growth::occupancies(&inputs, &Binning::default()).map_err(|e| param_error(&e))?;
    let occ = &binned.occupancies;
    let mut value = json!({
        "car": car,
        "window": [first.window.0, first.window.1],
        "dt": first.dt,
        "spacing_edges": occ[0].spacing_edges,
        "speed_edges": occ[0].speed_edges,
        "counts": occ[0].counts,
        "samples": occ[0].samples,
        "outside": occ[0].outside,
        "definition": OVERLAP_DEFINITION,
    });
    if let (Some(s), Some(q)) = (other, occ.get(1)) {
        let d = occupancy::overlap_distance(&occ[0], q)
            .map_err(|e| param_error(&ParamError::new("against", e.message())))?;
        value["against"] = json!({
            "window": [s.window.0, s.window.1],
            "dt": s.dt,
            "counts": q.counts,
            "samples": q.samples,
            "outside": q.outside,
        });
        value["distance"] = json!(d);
    }
    to_js(&value)
}

/// What a transfer estimate was taken over, after `what`: its window, segments and step, each
/// to 6 significant digits (a measured record's step is its mean one, 0.09999999999999999 s
/// to the last bit).
fn transfer_text(what: &str, t: &Transfer) -> String {
    let e = &t.estimate;
    let n = |v: f64| crate::format::number(v, 6);
    format!(
        "{what} {}–{} s: {} half-overlapping segments of {} s ({} samples of {} s), Hann window",
        n(t.window.0),
        n(t.window.1),
        e.segments,
        n(e.segment_s),
        e.segment_samples,
        n(t.dt),
    )
}

/// The transfer from car `car − 1` to car `car` of a measured platoon (`record`, as
/// [`growth_occupancy_measured`]'s; `name` its file, for the label) over its whole record, with
/// segments of `segment` s (`null`: the core's default): [`growth_transfer`]'s shape without a
/// linear theory (a measured platoon has no model). Refusals name `car`, `segment` or
/// `platoon` (samples not equally spaced).
#[wasm_bindgen(js_name = measuredTransfer)]
pub fn measured_transfer(
    record: JsValue,
    name: &str,
    car: f64,
    segment: Option<f64>,
) -> Result<JsValue, JsValue> {
    let car = car_of(car)?;
    let rec: PlatoonRecord =
        serde_wasm_bindgen::from_value(record).map_err(|e| input_error("platoon", e))?;
    let t = growth::measured_transfer(&rec.time, &rec.speeds, car, None, segment)
        .map_err(|e| param_error(&e))?;
    let text = transfer_text(name, &t);
    let out = PageTransfer {
        label: format!("Welch estimate, car {} → {car} (measured)", car - 1),
        theory_label: None,
        model: String::new(),
        seed: 0,
        text,
        transfer: t,
    };
    to_js(&out)
}

/// Reads `{spacing_edges, speed_edges, counts}` (or `against.counts` with `which` "against").
fn occupancy_of(data: &JsValue, which: &str) -> Result<Occupancy, JsValue> {
    let spacing_edges = floats(data, "spacing_edges")?
        .ok_or_else(|| input_error("occupancy", "no spacing_edges"))?;
    let speed_edges =
        floats(data, "speed_edges")?.ok_or_else(|| input_error("occupancy", "no speed_edges"))?;
    let src = if which == "against" {
        Reflect::get(data, &"against".into())?
    } else {
        data.clone()
    };
    let counts: Vec<Vec<u64>> =
        serde_wasm_bindgen::from_value(Reflect::get(&src, &"counts".into())?)
            .map_err(|e| input_error("occupancy", e))?;
    let (ns, nv) = (
        spacing_edges.len().saturating_sub(1),
        speed_edges.len().saturating_sub(1),
    );
    occupancy::check_bins(ns, nv).map_err(|e| input_error("occupancy", e.message()))?;
    if counts.len() != ns || counts.iter().any(|r| r.len() != nv) {
        return Err(input_error(
            "occupancy",
            format!("the counts are not {ns} × {nv} cells"),
        ));
    }
    let samples = counts.iter().flatten().sum();
    Ok(Occupancy {
        spacing_edges,
        speed_edges,
        counts,
        samples,
        outside: 0,
    })
}

/// The centres of uniform `edges` (the heatmap's cells).
fn centres(edges: &[f64]) -> Vec<f64> {
    edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// The occupancy heatmap as its share of samples per cell (%), NaN where no sample fell.
fn shares(o: &Occupancy) -> Vec<f64> {
    let (ns, nv) = (o.counts.len(), o.counts.first().map_or(0, Vec::len));
    let n = o.samples.max(1) as f64;
    let mut v = vec![f64::NAN; ns * nv];
    for (is, row) in o.counts.iter().enumerate() {
        for (iv, &c) in row.iter().enumerate() {
            if c > 0 {
                v[iv * ns + is] = 100.0 * c as f64 / n;
            }
        }
    }
    v
}

struct AmplificationFigure<'a>(AmplificationPlot<'a>);
struct TransferFigure<'a>(TransferPlot<'a>);

impl Figure for AmplificationFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        draw_amplification(area, &self.0, style).map(Drawn::from)
    }
}

impl Figure for TransferFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        draw_transfer(area, &self.0, style).map(Drawn::from)
    }
}

/// Whether amplification `data` is of the peak-to-peak amplitudes ([`growth_amplitude`]'s,
/// `measure: "amplitude"`) rather than of the std of speed.
fn is_amplitude(data: &JsValue) -> bool {
    string(data, "measure").as_deref() == Some("amplitude")
}

fn colour_of(data: &JsValue, st: &PlotStyle) -> Option<RGBColor> {
    number(data, "colour").map(|i| st.series_colour(i.max(0.0) as usize))
}

/// Γ against car number: `data` is [`growth_amplification`]'s (with `colour?`, a palette
/// index). Options: `title`, `scale`.
#[wasm_bindgen(js_name = drawAmplification)]
pub fn draw_amplification_chart(
    target: JsValue,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let cars = floats(&data, "cars")?.ok_or_else(|| input_error("cars", "missing"))?;
    let gamma = floats(&data, "gamma")?.ok_or_else(|| input_error("gamma", "missing"))?;
    let sd = floats(&data, "sd")?;
    let label = string(&data, "label").unwrap_or_default();
    let plot = AmplificationPlot {
        title: o.title.as_deref(),
        label: &label,
        cars: &cars,
        gamma: &gamma,
        sd: sd.as_deref(),
        colour: colour_of(&data, &st),
        y_axis: if is_amplitude(&data) {
            crate::plot::growth::AMPLITUDE_RATIO_Y
        } else {
            crate::plot::growth::AMPLIFICATION_Y
        },
    };
    draw_on(target, &AmplificationFigure(plot), &st)
}

/// The transfer estimate: `data` is [`growth_transfer`]'s (with `colour?`). Options: `title`,
/// `scale`, `xRange` (rad/s).
#[wasm_bindgen(js_name = drawTransfer)]
pub fn draw_transfer_chart(
    target: JsValue,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let need = |k: &str| floats(&data, k)?.ok_or_else(|| input_error(k, "missing"));
    let (omega, gain, coherence) = (need("omega")?, need("gain")?, need("coherence")?);
    let theory = floats(&data, "theory_gain")?;
    let label = string(&data, "label").unwrap_or_default();
    let theory_label = string(&data, "theory_label").unwrap_or_default();
    let plot = TransferPlot {
        title: o.title.as_deref(),
        label: &label,
        omega: &omega,
        gain: &gain,
        coherence: &coherence,
        theory: theory.as_deref().map(|t| (theory_label.as_str(), t)),
        omega_range: o.x_range,
        colour: colour_of(&data, &st),
    };
    draw_on(target, &TransferFigure(plot), &st)
}

/// The occupancy heatmap of [`growth_occupancy`]'s `data` (`which`: "first" or "against"): each
/// cell's share of the samples (%), empty where no sample fell. Options: `title`, `scale`.
#[wasm_bindgen(js_name = drawOccupancy)]
pub fn draw_occupancy(
    target: JsValue,
    data: JsValue,
    which: &str,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let occ = occupancy_of(&data, which)?;
    let (xs, ys) = (centres(&occ.spacing_edges), centres(&occ.speed_edges));
    let values = shares(&occ);
    let mut p = HeatmapPlot::new(
        GridAxis {
            name: "Spacing, front to front",
            unit: "m",
            values: &xs,
        },
        GridAxis {
            name: "Speed",
            unit: "m/s",
            values: &ys,
        },
        &values,
    );
    p.title = o.title.as_deref();
    p.quantity = "Share of the samples";
    p.unit = "%";
    p.empty_label = "no sample";
    p.log_colour = Some(false);
    draw_on(target, &p, &st)
}

/// CSV of the amplification: `car,gamma_mean,gamma_sd` (empty for one measured curve) and Γ of each seed (`gamma_seed_k`,
/// k from 1), empty where a link has no Γ.
#[wasm_bindgen(js_name = amplificationCsv)]
pub fn amplification_csv(data: JsValue) -> Result<String, JsValue> {
    let cars = floats(&data, "cars")?.ok_or_else(|| input_error("cars", "missing"))?;
    let gamma = floats(&data, "gamma")?.ok_or_else(|| input_error("gamma", "missing"))?;
    let sd = floats(&data, "sd")?.unwrap_or_else(|| vec![f64::NAN; gamma.len()]);
    let per_seed: Vec<Vec<Option<f64>>> =
        serde_wasm_bindgen::from_value(Reflect::get(&data, &"per_seed".into())?)
            .map_err(|e| input_error("per_seed", e))?;
    let cell = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    // the std's Γ as `gamma`, the peak-to-peak's as `amplitude_ratio` (`std --json`'s names)
    let name = if is_amplitude(&data) {
        "amplitude_ratio"
    } else {
        "gamma"
    };
    let mut s = format!("car,{name}_mean,{name}_sd");
    for k in 1..=per_seed.len() {
        s += &format!(",{name}_seed_{k}");
    }
    s += "\n";
    for (j, car) in cars.iter().enumerate() {
        s += &format!("{car},{},{}", cell(gamma[j]), cell(sd[j]));
        for g in &per_seed {
            s += &format!(",{}", cell(g.get(j).copied().flatten().unwrap_or(f64::NAN)));
        }
        s += "\n";
    }
    Ok(s)
}

/// CSV of a transfer estimate: `omega_rad_s,gain,phase_rad,coherence[,theory_gain]`.
#[wasm_bindgen(js_name = transferCsv)]
pub fn transfer_csv(data: JsValue) -> Result<String, JsValue> {
    let need = |k: &str| floats(&data, k)?.ok_or_else(|| input_error(k, "missing"));
    let (w, g, p, c) = (
        need("omega")?,
        need("gain")?,
        need("phase")?,
        need("coherence")?,
    );
    let th = floats(&data, "theory_gain")?;
    let mut s = String::from("omega_rad_s,gain,phase_rad,coherence");
    if th.is_some() {
        s += ",theory_gain";
    }
    s += "\n";
    for i in 0..w.len() {
        s += &format!("{},{},{},{}", w[i], g[i], p[i], c[i]);
        if let Some(t) = &th {
            s += &format!(",{}", t[i]);
        }
        s += "\n";
    }
    Ok(s)
}

/// CSV of an occupancy: one row per cell, `spacing_lo_m,spacing_hi_m,speed_lo_m_s,
/// speed_hi_m_s,count[,against_count]`.
#[wasm_bindgen(js_name = occupancyCsv)]
pub fn occupancy_csv(data: JsValue) -> Result<String, JsValue> {
    let a = occupancy_of(&data, "first")?;
    let has_b = !Reflect::get(&data, &"against".into())?.is_undefined();
    let b = if has_b {
        Some(occupancy_of(&data, "against")?)
    } else {
        None
    };
    let mut s = String::from("spacing_lo_m,spacing_hi_m,speed_lo_m_s,speed_hi_m_s,count");
    if b.is_some() {
        s += ",against_count";
    }
    s += "\n";
    for (is, row) in a.counts.iter().enumerate() {
        for (iv, c) in row.iter().enumerate() {
            s += &format!(
                "{},{},{},{},{c}",
                a.spacing_edges[is],
                a.spacing_edges[is + 1],
                a.speed_edges[iv],
                a.speed_edges[iv + 1]
            );
            if let Some(b) = &b {
                s += &format!(",{}", b.counts[is][iv]);
            }
            s += "\n";
        }
    }
    Ok(s)
}
