//! Drawing the core's charts (`crate::plot`) for the page: on its canvases through
//! plotters-canvas, or into an SVG document for the SVG export ([`super::target`]).
//!
//! Where drawing happens: a canvas can only be drawn from the thread that owns it, and
//! plotters-canvas takes an `HtmlCanvasElement` (no `OffscreenCanvas`), so the page's main
//! thread loads its own instance of this module and draws there from the data the worker sent
//! back; the worker only simulates. Drawing a panel is a few milliseconds of work next to the
//! runs, so the page stays responsive.
//!
//! Every function takes the target (the canvas, or `{width, height}` of an SVG: see
//! [`super::target`]), the data (typed arrays, or plain arrays from a saved state) and an
//! options object, draws the whole chart and returns a [`Chart`] that maps a pixel under the
//! mouse to data values (the hover read-out). Canvas pixels are backend pixels: the page sizes
//! the canvas by `devicePixelRatio` and passes `scale` so text and lines keep their size.

use super::chart::{Chart, Drawn, OwnedTrajectories};
use super::input_error;
use super::plot_error;
use super::read::{floats, list, need, number, string};
use super::target::{draw_batched_on, draw_on, XyChart, XyFigure};
use crate::analysis::{ExpCurve, PAPER_FIT};
use crate::plot::{
    self, GainPlot, GainSeries, PlotError, PlotStyle, PositionUnit, StdPlot, StdReference,
    StdSeries, TrajectoryPlot, XyPlot, XySeries,
};
use js_sys::{Float64Array, Reflect};
use plotters::prelude::*;
use serde::Deserialize;
use wasm_bindgen::prelude::*;

/// Options of every chart, the lab's and the NGSIM section's. Ranges are `[min, max]` in the
/// axis' units; absent means "from the data".
#[derive(Debug, Default, Deserialize)]
#[serde(default, rename_all = "camelCase")]
pub(crate) struct ChartOpts {
    pub title: Option<String>,
    /// Device pixels per CSS pixel (text and line sizes follow it).
    pub scale: Option<f64>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Trajectories and lane diagrams: colour scale in km/h.
    pub speed_range_kmh: Option<(f64, f64)>,
    /// Trajectories: draw every k-th car.
    pub car_stride: Option<usize>,
    /// Std plots: markers at each car.
    pub markers: Option<bool>,
    /// Std plots: the field reference; the paper's fit when absent.
    pub reference: Option<RefOpt>,
    /// Lane diagrams: the legend entry of the flagged (blue) vehicles.
    pub flagged_label: Option<String>,
    /// Lane diagrams: vehicles drawn thick in a palette colour with a legend entry each.
    pub highlight: Vec<HighlightOpt>,
}

/// One highlighted vehicle of a lane diagram: its index among the lane's vehicles, a palette
/// colour index and a legend label.
#[derive(Debug, Deserialize)]
pub(crate) struct HighlightOpt {
    pub vehicle: usize,
    pub colour: usize,
    pub label: String,
}

/// A std chart's field reference: `"paper"`, `"none"`, a curve `{label, a, x0, y0}` or
/// measured points `{label, cars?, std}` (std per car in m/s, from car 1 unless `cars` says).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum RefOpt {
    Named(String),
    Curve {
        label: String,
        a: f64,
        x0: f64,
        y0: f64,
    },
    Points {
        label: String,
        #[serde(default)]
        cars: Option<Vec<f64>>,
        std: Vec<f64>,
    },
}

impl ChartOpts {
    pub fn from_js(v: JsValue) -> Result<ChartOpts, JsValue> {
        if v.is_undefined() || v.is_null() {
            return Ok(ChartOpts::default());
        }
        serde_wasm_bindgen::from_value(v).map_err(|e| input_error("plot options", e))
    }

    pub fn style(&self) -> PlotStyle {
        let s = self
            .scale
            .filter(|s| s.is_finite() && *s > 0.0)
            .unwrap_or(1.0);
        PlotStyle {
            font_px: Some(12.5 * s),
            line_px: Some((s.round() as u32).max(1)),
            ..PlotStyle::default()
        }
    }

    /// The std chart's reference (the paper's fit unless the options name another or none).
    pub fn std_reference(&self) -> StdReference<'_> {
        const PAPER: &str = "field (paper fit)";
        match &self.reference {
            Some(RefOpt::Named(n)) if n == "none" => StdReference::None,
            None | Some(RefOpt::Named(_)) => StdReference::Curve {
                label: PAPER,
                curve: PAPER_FIT,
            },
            Some(RefOpt::Curve { label, a, x0, y0 }) => StdReference::Curve {
                label,
                curve: ExpCurve {
                    a: *a,
                    x0: *x0,
                    y0: *y0,
                },
            },
            Some(RefOpt::Points { label, cars, std }) => StdReference::Points {
                label,
                cars: cars.as_deref(),
                std,
            },
        }
    }
}

/// The colour of series `i` of the palette (the page gives each panel one).
fn colour(obj: &JsValue, style: &PlotStyle) -> Option<RGBColor> {
    number(obj, "colour").map(|i| style.series_colour(i.max(0.0) as usize))
}

/// Time–space diagram coloured by speed (Figures 9a–12a). `data`: `{t, x, v, cars}` as the
/// worker's `trajectories` (row-major `[sample * cars + car]`, metres, m/s). Options: `xRange`
/// (s), `yRange` (km), `speedRangeKmh`, `carStride`, `highlight` (`[{vehicle, colour, label}]`:
/// cars (0 = the leader) drawn thick in palette colours with a legend entry each: the followed
/// car and its leader).
#[wasm_bindgen(js_name = drawTrajectories)]
pub fn draw_trajectories(
    target: JsValue,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let (t, x, v) = (need(&data, "t")?, need(&data, "x")?, need(&data, "v")?);
    let cars = number(&data, "cars").unwrap_or(0.0) as usize;
    let car_stride = o.car_stride.unwrap_or(1).max(1);
    let st = o.style();
    let mut p = TrajectoryPlot::new(plot::TrajectoryData::Platoon {
        t: &t,
        x: &x,
        v: &v,
        cars,
    });
    let highlighted: Vec<plot::Highlight> = o
        .highlight
        .iter()
        .map(|h| plot::Highlight {
            vehicle: h.vehicle,
            colour: st.series_colour(h.colour),
            label: &h.label,
        })
        .collect();
    p.title = o.title.as_deref();
    p.car_stride = car_stride;
    p.highlighted = &highlighted;
    p.time_range = o.x_range;
    p.position_range = o.y_range;
    p.speed_range_kmh = o.speed_range_kmh;
    p.position_unit = PositionUnit::Kilometre;
    let mut chart = draw_batched_on(target, &p, &st)?;
    chart.traj = Some(OwnedTrajectories {
        t,
        x,
        v,
        cars,
        car_stride,
    });
    Ok(chart)
}

/// Std of speed versus car number: the panels' (Figures 7, 9b–12b) and the NGSIM section's
/// measured platoons (Figures 3 and 4). `series`: `[{label, mean, sd?, cars?, fit?: {a, x0,
/// y0}, colour?}]` (m/s; `cars` the car numbers, e.g. after a shift; absent: 1, 2, …).
/// Options: `title`, `scale`, `xRange` (car), `yRange` (m/s), `markers`, and `reference`
/// ([`RefOpt`]: the paper's fit by default, `"none"`, a curve `{label, a, x0, y0}` or measured
/// points `{label, cars?, std}`).
#[wasm_bindgen(js_name = drawStd)]
pub fn draw_std(target: JsValue, series: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    struct Owned {
        label: String,
        cars: Option<Vec<f64>>,
        mean: Vec<f64>,
        sd: Option<Vec<f64>>,
        fit: Option<ExpCurve>,
        colour: Option<RGBColor>,
    }
    let mut owned = Vec::new();
    for s in list(&series, "series")? {
        let fit = Reflect::get(&s, &"fit".into())?;
        let fit = match (number(&fit, "a"), number(&fit, "x0"), number(&fit, "y0")) {
            (Some(a), Some(x0), Some(y0)) if !fit.is_undefined() => Some(ExpCurve { a, x0, y0 }),
            _ => None,
        };
        owned.push(Owned {
            label: string(&s, "label").unwrap_or_default(),
            cars: floats(&s, "cars")?,
            mean: need(&s, "mean")?,
            sd: floats(&s, "sd")?,
            fit,
            colour: colour(&s, &st),
        });
    }
    let series: Vec<StdSeries> = owned
        .iter()
        .map(|s| StdSeries {
            label: &s.label,
            cars: s.cars.as_deref(),
            mean: &s.mean,
            sd: s.sd.as_deref(),
            fit: s.fit,
            colour: s.colour,
        })
        .collect();
    let mut p = StdPlot::new(&series);
    p.title = o.title.as_deref();
    p.x_range = o.x_range;
    p.y_range = o.y_range;
    p.markers = o.markers.unwrap_or(true);
    p.reference = o.std_reference();
    draw_on(target, &p, &st)
}

struct OwnedXy {
    label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    colour: Option<RGBColor>,
}

fn xy_series(series: &JsValue, x_key: &str, st: &PlotStyle) -> Result<Vec<OwnedXy>, JsValue> {
    list(series, "series")?
        .iter()
        .map(|s| {
            Ok(OwnedXy {
                label: string(s, "label").unwrap_or_default(),
                x: need(s, x_key)?,
                y: need(s, "v")?,
                colour: colour(s, st),
            })
        })
        .collect()
}

fn draw_xy(
    target: JsValue,
    series: JsValue,
    options: JsValue,
    x_key: &str,
    chart: XyChart,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let owned = xy_series(&series, x_key, &st)?;
    draw_owned_xy(target, &o, &st, &owned, chart)
}

/// Draws read series as `chart` on `target` (the XY charts' shared half).
fn draw_owned_xy(
    target: JsValue,
    o: &ChartOpts,
    st: &PlotStyle,
    owned: &[OwnedXy],
    chart: XyChart,
) -> Result<Chart, JsValue> {
    let series: Vec<XySeries> = owned
        .iter()
        .map(|s| XySeries {
            label: &s.label,
            x: &s.x,
            y: &s.y,
            colour: s.colour,
        })
        .collect();
    let mut plot = XyPlot::new(&series);
    plot.title = o.title.as_deref();
    plot.x_range = o.x_range;
    plot.y_range = o.y_range;
    draw_on(target, &XyFigure { plot, chart }, st)
}

/// Speed–spacing plane of followers (Figure 8 c/d). `series`: `[{label, spacing, v, colour?}]`
/// (m, m/s). Options: `xRange` (m), `yRange` (km/h).
#[wasm_bindgen(js_name = drawSpeedSpacing)]
pub fn draw_speed_spacing(
    target: JsValue,
    series: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    draw_xy(target, series, options, "spacing", XyChart::SpeedSpacing)
}

/// Speed against time (Figure 8 a/b). `series`: `[{label, t, v, colour?}]` (s, m/s).
/// Options: `xRange` (s), `yRange` (km/h).
#[wasm_bindgen(js_name = drawSpeedTime)]
pub fn draw_speed_time(
    target: JsValue,
    series: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    draw_xy(target, series, options, "t", XyChart::SpeedTime)
}

/// Gap against time of the traced followers (Figure 8 a/b). `series`: `[{label, t, spacing,
/// colour?}]` (s, m front to front); `vehicleLength` (m, the panel summary's
/// `vehicle_length`) turns spacing into the gap, bumper to bumper. Options: `xRange` (s),
/// `yRange` (m).
#[wasm_bindgen(js_name = drawGapTime)]
pub fn draw_gap_time(
    target: JsValue,
    series: JsValue,
    vehicle_length: f64,
    options: JsValue,
) -> Result<Chart, JsValue> {
    if !(vehicle_length.is_finite() && vehicle_length >= 0.0) {
        return Err(input_error(
            "vehicleLength",
            format!("{vehicle_length} m is not a vehicle length"),
        ));
    }
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let owned: Vec<OwnedXy> = list(&series, "series")?
        .iter()
        .map(|s| {
            Ok(OwnedXy {
                label: string(s, "label").unwrap_or_default(),
                x: need(s, "t")?,
                y: need(s, "spacing")?
                    .into_iter()
                    .map(|d| d - vehicle_length)
                    .collect(),
                colour: colour(s, &st),
            })
        })
        .collect::<Result<_, JsValue>>()?;
    draw_owned_xy(target, &o, &st, &owned, XyChart::GapTime)
}

/// |H(jω)| with ‖H‖∞ (Section 3). `series`: `[{label, omega, gain, hinf?, peakOmega?,
/// colour?}]`. Options: `xRange` (rad/s), `yRange`.
#[wasm_bindgen(js_name = drawGain)]
pub fn draw_gain(target: JsValue, series: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    struct Owned {
        label: String,
        points: Vec<(f64, f64)>,
        peak: Option<(f64, f64)>,
        colour: Option<RGBColor>,
    }
    let mut owned = Vec::new();
    for s in list(&series, "series")? {
        let omega = need(&s, "omega")?;
        let gain = need(&s, "gain")?;
        if omega.len() != gain.len() {
            return Err(input_error(
                "gain",
                format!("{} ω values but {} gains", omega.len(), gain.len()),
            ));
        }
        let peak = match (number(&s, "peakOmega"), number(&s, "hinf")) {
            (Some(w), Some(h)) => Some((w, h)),
            _ => None,
        };
        owned.push(Owned {
            label: string(&s, "label").unwrap_or_default(),
            points: omega.into_iter().zip(gain).collect(),
            peak,
            colour: colour(&s, &st),
        });
    }
    let series: Vec<GainSeries> = owned
        .iter()
        .map(|s| GainSeries {
            label: &s.label,
            points: &s.points,
            peak: s.peak,
            colour: s.colour,
        })
        .collect();
    let mut p = GainPlot::new(&series);
    p.title = o.title.as_deref();
    p.omega_range = o.x_range;
    p.gain_range = o.y_range;
    draw_on(target, &p, &st)
}

/// (min, max) widened to whole 1-2-5 tick steps: the page's shared axis ranges.
#[wasm_bindgen(js_name = niceRange)]
pub fn nice_range(min: f64, max: f64) -> Vec<f64> {
    let (a, b) = plot::nice_range((min, max));
    vec![a, b]
}

/// One step of a time–space diagram's zoom ([`crate::lab_state::view`]): `op` is `{zoom: f,
/// at: [t s, x m]}` (f < 1 zooms in about the point), `{pan: [Δt s, Δx m]}` or `{to: {t, x}}`
/// (a box, or a saved view, kept inside the run); `full` the whole run's `{t, x}` (s, m),
/// `view` the shown one (absent: `full`), `dt` the model's step (s). Returns `{view, note}`:
/// the new view, and why a zoom stopped (`null` when it went as asked).
#[wasm_bindgen(js_name = trajectoryView)]
pub fn trajectory_view(
    full: JsValue,
    view: JsValue,
    op: JsValue,
    dt: f64,
) -> Result<JsValue, JsValue> {
    use crate::lab_state::view::PanelView;
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Op {
        Zoom { zoom: f64, at: (f64, f64) },
        Pan { pan: (f64, f64) },
        To { to: PanelView },
    }
    #[derive(serde::Serialize)]
    struct Out {
        view: PanelView,
        note: Option<String>,
        whole: bool,
    }
    let read = |v: JsValue, what: &str| -> Result<PanelView, JsValue> {
        serde_wasm_bindgen::from_value(v).map_err(|e| input_error(what, e))
    };
    let full = read(full, "full")?;
    let view = if view.is_undefined() || view.is_null() {
        full
    } else {
        read(view, "view")?
    };
    let op: Op = serde_wasm_bindgen::from_value(op).map_err(|e| input_error("op", e))?;
    let (view, note) = match op {
        Op::Zoom { zoom, at } => view.zoomed(zoom, at, full, dt),
        Op::Pan { pan } => (view.panned(pan, full, dt), None),
        Op::To { to } => to.clamped(full, dt),
    };
    super::to_js(&Out {
        whole: view.covers(&full),
        view,
        note,
    })
}

/// The trajectories of a panel's first seed recorded again inside `window` = `[a, b]` s every
/// `interval` s (0: the model's step), for a zoom finer than the panel's record
/// ([`crate::sim::record_window`]: the same bits where the times coincide). `config`: the
/// panel's `{spec, scenario, seed, seeds}`. Returns `{interval, cars, t, x, v, spacing}` as the
/// run's `trajectories` (Float64Arrays, metres, m/s) and `dt`, the model's step; refusals name
/// `window`, `interval` or the panel's setting.
#[wasm_bindgen(js_name = trajectoryWindow)]
pub fn trajectory_window(
    config: JsValue,
    window: Vec<f64>,
    interval: f64,
) -> Result<JsValue, JsValue> {
    super::init();
    let c: super::PanelConfig =
        serde_wasm_bindgen::from_value(config).map_err(|e| input_error("panel", e))?;
    let seeds = c.validate().map_err(|e| super::param_error(&e))?;
    let &[a, b] = window.as_slice() else {
        return Err(input_error("window", "expected [start, end] in s"));
    };
    let tr = crate::sim::record_window(
        &c.spec,
        &c.scenario,
        seeds[0],
        (a, b),
        interval,
        &crate::budget::Limits::current(),
    )
    .map_err(|e| super::param_error(&e))?;
    let out = js_sys::Object::new();
    let put = |k: &str, v: JsValue| Reflect::set(&out, &k.into(), &v).map(|_| ());
    let arr = |v: &[f64]| -> JsValue { Float64Array::from(v).into() };
    put("interval", tr.interval.into())?;
    put("cars", (tr.cars as f64).into())?;
    put("dt", c.spec.dt().into())?;
    put("t", arr(&tr.t))?;
    put("x", arr(&tr.x))?;
    put("v", arr(&tr.v))?;
    put("spacing", arr(&tr.spacing))?;
    Ok(out.into())
}

impl super::target::Figure for plot::FollowPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        plot::draw_follow(area, self, style).map(Drawn::from)
    }
}

/// The followed car of a time–space diagram: its speed and its leader's, its gap and its
/// acceleration against time ([`plot::follow_series`], [`plot::draw_follow`]). `data`: the
/// trajectories drawn (`{t, x, v, cars}`, metres, m/s), `car` 0 = the leader, `length` the
/// vehicle length (m). Options: `title`, `scale`, `xRange` (s: the diagram's view).
#[wasm_bindgen(js_name = drawFollow)]
pub fn draw_follow(
    target: JsValue,
    data: JsValue,
    car: usize,
    length: f64,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let (t, x, v) = (need(&data, "t")?, need(&data, "x")?, need(&data, "v")?);
    let cars = number(&data, "cars").unwrap_or(0.0) as usize;
    let s = plot::follow_series((&t, &x, &v, cars), car, length, o.x_range).map_err(plot_error)?;
    let label = format!("car {}", car + 1);
    let leader = format!("car {}, its leader", car);
    let p = plot::FollowPlot {
        title: o.title.as_deref(),
        label: &label,
        leader_label: &leader,
        series: &s,
        time_range: o.x_range,
    };
    draw_on(target, &p, &o.style())
}

/// A lane diagram's data as [`super::ngsim`] gives it (`{t, y, v, start, end}`): every track's
/// samples `start[k]..end[k]`, checked.
struct LaneTracks {
    t: Vec<f64>,
    y: Vec<f64>,
    v: Vec<f64>,
    spans: Vec<(usize, usize)>,
}

impl LaneTracks {
    fn from_js(data: &JsValue) -> Result<LaneTracks, JsValue> {
        let index = |key: &str| -> Result<Vec<usize>, JsValue> {
            let v = Reflect::get(data, &key.into())?;
            if let Some(a) = v.dyn_ref::<js_sys::Uint32Array>() {
                return Ok(a.to_vec().into_iter().map(|i| i as usize).collect());
            }
            Ok(need(data, key)?
                .into_iter()
                .map(|i| i.max(0.0) as usize)
                .collect())
        };
        // (the lane's samples come as Float32Arrays from the NGSIM worker)
        let values = |key: &str| -> Result<Vec<f64>, JsValue> {
            let v = Reflect::get(data, &key.into())?;
            if let Some(a) = v.dyn_ref::<js_sys::Float32Array>() {
                return Ok(a.to_vec().into_iter().map(f64::from).collect());
            }
            need(data, key)
        };
        let (t, y, v) = (values("t")?, values("y")?, values("v")?);
        let n = t.len().min(y.len()).min(v.len());
        let spans: Vec<(usize, usize)> = index("start")?.into_iter().zip(index("end")?).collect();
        if let Some((i, &(a, b))) = spans
            .iter()
            .enumerate()
            .find(|(_, &(a, b))| a >= b || b > n)
        {
            return Err(input_error(
                "lane diagram",
                format!("trajectory {i} spans samples {a}..{b} of {n}"),
            ));
        }
        Ok(LaneTracks { t, y, v, spans })
    }

    fn tracks(&self) -> Vec<plot::Track<'_>> {
        self.spans
            .iter()
            .map(|&(a, b)| plot::Track {
                t: &self.t[a..b],
                x: &self.y[a..b],
                v: &self.v[a..b],
            })
            .collect()
    }
}

/// The vehicle ahead of lane vehicle `vehicle` (its index on the lane) at the middle of its
/// stay ([`plot::follow_track`]), or `undefined`.
#[wasm_bindgen(js_name = laneLeader)]
pub fn lane_leader(data: JsValue, vehicle: usize) -> Result<Option<usize>, JsValue> {
    let lane = LaneTracks::from_js(&data)?;
    let (_, leader) = plot::follow_track(&lane.tracks(), vehicle, None).map_err(plot_error)?;
    Ok(leader)
}

/// A followed NGSIM vehicle: its speed and its leader's, the spacing to it (front to front) and
/// its acceleration against time ([`plot::follow_track`]). `data`: the lane diagram's data;
/// `vehicle` its index on the lane; `label`/`leaderLabel` name them (their Vehicle_IDs).
/// Options: `title`, `scale`, `xRange` (s).
#[wasm_bindgen(js_name = drawLaneFollow)]
pub fn draw_lane_follow(
    target: JsValue,
    data: JsValue,
    vehicle: usize,
    label: String,
    leader_label: String,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let lane = LaneTracks::from_js(&data)?;
    let (s, _) = plot::follow_track(&lane.tracks(), vehicle, o.x_range).map_err(plot_error)?;
    let p = plot::FollowPlot {
        title: o.title.as_deref(),
        label: &label,
        leader_label: &leader_label,
        series: &s,
        time_range: o.x_range,
    };
    draw_on(target, &p, &o.style())
}
