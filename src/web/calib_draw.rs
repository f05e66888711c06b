//! Drawing a calibration's charts on the page's canvases or into an SVG (the core's `plot::draw_heatmap`,
//! `draw_sweep`, `draw_convergence`, `draw_traces`): conversions only. Parameter units come
//! from the model's own parameter descriptions, the measures' labels and units from the core.

use super::chart::Chart;
use super::draw::ChartOpts;
use super::read::{floats, list, number, string};
use super::target::draw_on;
use super::{input_error, param_error};
use crate::calib::choices::{self, measure};
use crate::models::ModelSpec;
use crate::plot::{
    ConvergencePlot, GapFitPlot, GapFitWindow, GapTrace, GenerationSpread, GridAxis, HeatmapPlot,
    ParamTrace, SweepPlot, TracesPlot,
};
use crate::shown::{shown_param, to_shown};
use js_sys::Reflect;
use wasm_bindgen::prelude::*;

/// The shown unit of parameter `name` of `model` and its factor (shown per stored value, 3.6
/// for a v_max in km/h: [`crate::shown::shown_param`]); an error naming it when the model has
/// none. Axes, bounds and traces are given in the model's units and drawn in the shown ones.
fn param_unit(model: &str, name: &str) -> Result<(&'static str, f64), JsValue> {
    let spec = ModelSpec::preset(model).map_err(|e| param_error(&e))?;
    spec.param_info()
        .iter()
        .find(|p| p.name == name)
        .map(|p| {
            let (shown, k) = shown_param(p);
            (choices::shown_unit(shown.unit), k)
        })
        .ok_or_else(|| input_error(name, format!("{model} has no parameter '{name}'")))
}

/// A grid axis `{name, values}` of `data[key]`, owned.
struct OwnedAxis {
    name: String,
    unit: &'static str,
    /// Shown per stored value.
    factor: f64,
    values: Vec<f64>,
}

impl OwnedAxis {
    fn read(data: &JsValue, key: &str, model: &str) -> Result<Option<OwnedAxis>, JsValue> {
        let a = Reflect::get(data, &key.into())?;
        if a.is_undefined() || a.is_null() {
            return Ok(None);
        }
        let name = string(&a, "name").ok_or_else(|| input_error(key, "the axis has no name"))?;
        let (unit, factor) = param_unit(model, &name)?;
        let values = floats(&a, "values")?.ok_or_else(|| input_error(key, "no values"))?;
        let values = values.into_iter().map(|v| to_shown(v, factor)).collect();
        Ok(Some(OwnedAxis {
            name,
            unit,
            factor,
            values,
        }))
    }

    fn axis(&self) -> GridAxis<'_> {
        GridAxis {
            name: &self.name,
            unit: self.unit,
            values: &self.values,
        }
    }
}

/// `[x, y]` of `data[key]`, if present.
fn point(data: &JsValue, key: &str) -> Result<Option<Vec<f64>>, JsValue> {
    floats(data, key)
}

/// A per-cell flag list (`[true, false, …]` or a typed array of 0/1) of `data[key]`.
fn flags(data: &JsValue, key: &str) -> Result<Option<Vec<bool>>, JsValue> {
    let v = Reflect::get(data, &key.into())?;
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    Ok(Some(
        list_or_typed(&v, key)?
            .into_iter()
            .map(|x| x != 0.0)
            .collect(),
    ))
}

fn list_or_typed(v: &JsValue, key: &str) -> Result<Vec<f64>, JsValue> {
    if let Some(a) = v.dyn_ref::<js_sys::Uint8Array>() {
        return Ok(a.to_vec().into_iter().map(f64::from).collect());
    }
    list(v, key)?
        .iter()
        .map(|x| {
            x.as_bool()
                .map(|b| if b { 1.0 } else { 0.0 })
                .or_else(|| x.as_f64())
                .ok_or_else(|| input_error(key, "expected booleans"))
        })
        .collect()
}

/// The measure `data.measure` (a map measure "rmse", "rmspe", "rmse_sd", "q", or an objective
/// such as "gap-rmse"): label and unit from the core.
fn measure_of(data: &JsValue) -> Result<(&'static str, &'static str), JsValue> {
    let key = string(data, "measure").unwrap_or_else(|| "rmse".into());
    let m = measure(&key)
        .or_else(|_| choices::objective_metric(&key))
        .map_err(|e| param_error(&e))?;
    Ok((m.label, m.unit))
}

/// A parameter map (2D) or sweep (1D) of model `data.model`:
/// `{model, x: {name, values}, y?: {name, values}, values, sd?, pending?, collided?, measure?,
/// preset?: [x, y?], calibrated?: [x, y?]}` (values row by row, `values[iy * nx + ix]`; NaN: no
/// value; axes and points in the model's units, drawn in the shown ones: v_max in km/h). Options: `title`, `scale`, `yRange` (sweep), `colourRange` as `xRange` (map).
/// The returned chart's `cellAt(px, py)` gives `[ix, iy]` under the mouse.
#[wasm_bindgen(js_name = drawMap)]
pub fn draw_map(target: JsValue, data: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let model = string(&data, "model").ok_or_else(|| input_error("model", "missing"))?;
    let x = OwnedAxis::read(&data, "x", &model)?.ok_or_else(|| input_error("x", "missing"))?;
    let y = OwnedAxis::read(&data, "y", &model)?;
    let values = floats(&data, "values")?.ok_or_else(|| input_error("values", "missing"))?;
    let sd = floats(&data, "sd")?;
    let pending = flags(&data, "pending")?;
    let collided = flags(&data, "collided")?;
    let (quantity, unit) = measure_of(&data)?;
    // the marked points in the axes' shown units
    let shown = |v: Option<Vec<f64>>| {
        v.map(|v| {
            v.iter()
                .enumerate()
                .map(|(i, &a)| {
                    let k = if i == 0 {
                        x.factor
                    } else {
                        y.as_ref().map_or(1.0, |y| y.factor)
                    };
                    to_shown(a, k)
                })
                .collect::<Vec<f64>>()
        })
    };
    let preset = shown(point(&data, "preset")?);
    let calibrated = shown(point(&data, "calibrated")?);
    match &y {
        Some(y) => {
            let mut p = HeatmapPlot::new(x.axis(), y.axis(), &values);
            p.title = o.title.as_deref();
            p.pending = pending.as_deref();
            p.collided = collided.as_deref();
            p.quantity = quantity;
            p.unit = unit;
            p.colour_range = o.x_range;
            let xy = |v: &Option<Vec<f64>>| match v.as_deref() {
                Some([a, b]) => Some((*a, *b)),
                _ => None,
            };
            p.preset = xy(&preset);
            p.calibrated = xy(&calibrated);
            draw_on(target, &p, &st)
        }
        None => {
            let mut p = SweepPlot::new(x.axis(), &values);
            p.title = o.title.as_deref();
            p.sd = sd.as_deref();
            p.pending = pending.as_deref();
            p.collided = collided.as_deref();
            p.quantity = quantity;
            p.unit = unit;
            p.y_range = o.y_range;
            p.preset = preset.as_ref().and_then(|v| v.first().copied());
            p.calibrated = calibrated.as_ref().and_then(|v| v.first().copied());
            draw_on(target, &p, &st)
        }
    }
}

/// A calibration's convergence: `{measure?, scale?: "log" | "linear", best: [[evaluations,
/// value], …], generations: [{evaluations, min, max}, …]}` (without `scale`, log when the
/// values span more than a decade). Options: `title`, `scale`, `xRange` (evaluations, e.g.
/// `[0, budget]`).
#[wasm_bindgen(js_name = drawConvergence)]
pub fn draw_convergence(
    target: JsValue,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let (quantity, unit) = measure_of(&data)?;
    let pairs = |key: &str| -> Result<Vec<Vec<f64>>, JsValue> {
        list(&Reflect::get(&data, &key.into())?, key)?
            .iter()
            .map(|p| list_or_typed(p, key))
            .collect()
    };
    let best: Vec<(f64, f64)> = pairs("best")?
        .into_iter()
        .map(|p| match p.as_slice() {
            [e, v] => Ok((*e, *v)),
            _ => Err(input_error("best", "each entry is [evaluations, value]")),
        })
        .collect::<Result<_, _>>()?;
    let gens: Vec<GenerationSpread> =
        list(&Reflect::get(&data, &"generations".into())?, "generations")?
            .iter()
            .map(|g| {
                let n = |k: &str| {
                    number(g, k).ok_or_else(|| input_error("generations", format!("no '{k}'")))
                };
                Ok(GenerationSpread {
                    evaluations: n("evaluations")?,
                    min: n("min")?,
                    max: n("max")?,
                })
            })
            .collect::<Result<_, JsValue>>()?;
    let mut p = ConvergencePlot::new(&best, &gens);
    p.title = o.title.as_deref();
    p.quantity = quantity;
    p.unit = unit;
    p.x_range = o.x_range;
    // the objective axis: "log", "linear" or automatic (log when the values span a decade)
    p.log_y = match string(&data, "scale").as_deref() {
        Some("log") => Some(true),
        Some("linear") => Some(false),
        _ => None,
    };
    draw_on(target, &p, &st)
}

/// The best set's parameters against evaluations: `{model, evaluations: [...], params:
/// [{name, bounds: [lo, hi], values: [...]}, …]}` (the model's units, drawn in the shown ones). Options: `title`, `scale`, `xRange`.
#[wasm_bindgen(js_name = drawTraces)]
pub fn draw_traces(target: JsValue, data: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let model = string(&data, "model").ok_or_else(|| input_error("model", "missing"))?;
    let evaluations =
        floats(&data, "evaluations")?.ok_or_else(|| input_error("evaluations", "missing"))?;
    struct Owned {
        name: String,
        unit: &'static str,
        bounds: (f64, f64),
        values: Vec<f64>,
    }
    let mut owned = Vec::new();
    for p in list(&Reflect::get(&data, &"params".into())?, "params")? {
        let name =
            string(&p, "name").ok_or_else(|| input_error("params", "a parameter has no name"))?;
        let bounds = match floats(&p, "bounds")?.as_deref() {
            Some([lo, hi]) => (*lo, *hi),
            _ => return Err(input_error(&name, "bounds are [lo, hi]")),
        };
        let (unit, k) = param_unit(&model, &name)?;
        let values = floats(&p, "values")?.ok_or_else(|| input_error(&name, "no values"))?;
        owned.push(Owned {
            unit,
            values: values.into_iter().map(|v| to_shown(v, k)).collect(),
            name,
            bounds: (to_shown(bounds.0, k), to_shown(bounds.1, k)),
        });
    }
    let params: Vec<ParamTrace> = owned
        .iter()
        .map(|p| ParamTrace {
            name: &p.name,
            unit: p.unit,
            bounds: p.bounds,
            values: &p.values,
        })
        .collect();
    let plot = TracesPlot {
        title: o.title.as_deref(),
        evaluations: &evaluations,
        params: &params,
        x_range: o.x_range,
    };
    draw_on(target, &plot, &st)
}

/// A gap series as `CalibrationRun.gapSeries()` gives it.
#[derive(serde::Deserialize)]
struct GapWindowIn {
    start: f64,
    dt: f64,
    measured: Vec<Vec<f64>>,
    simulated: Vec<Vec<f64>>,
}

#[derive(serde::Deserialize)]
struct GapSeriesIn {
    cars: Vec<usize>,
    fit: GapWindowIn,
    check: Option<GapWindowIn>,
}

fn gap_window(w: &GapWindowIn) -> GapFitWindow<'_> {
    GapFitWindow {
        start: w.start,
        dt: w.dt,
        traces: w
            .measured
            .iter()
            .zip(&w.simulated)
            .map(|(m, s)| GapTrace {
                measured: m,
                simulated: s,
            })
            .collect(),
    }
}

/// A trajectory calibration's gaps, measured and simulated, over the fit and check windows:
/// `data` is `CalibrationRun.gapSeries()`'s `{cars, fit: {start, dt, measured: [[..]],
/// simulated: [[..]]}, check?}`. Options: `title`, `scale`.
#[wasm_bindgen(js_name = drawGapFit)]
pub fn draw_gap_fit(target: JsValue, data: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let g: GapSeriesIn =
        serde_wasm_bindgen::from_value(data).map_err(|e| input_error("gaps", e))?;
    let check = g.check.as_ref().map(gap_window);
    let plot = GapFitPlot {
        title: o.title.as_deref(),
        labels: g.cars.iter().map(|c| format!("car {c}")).collect(),
        fit: gap_window(&g.fit),
        check,
    };
    draw_on(target, &plot, &st)
}
