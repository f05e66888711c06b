//! Drawing on the page's canvases with the core's charts (`crate::plot`) through
//! plotters-canvas.
//!
//! Where drawing happens: a canvas can only be drawn from the thread that owns it, and
//! plotters-canvas takes an `HtmlCanvasElement` (no `OffscreenCanvas`), so the page's main
//! thread loads its own instance of this module and draws there from the data the worker sent
//! back; the worker only simulates. Drawing a panel is a few milliseconds of work next to the
//! runs, so the page stays responsive.
//!
//! Every function takes the canvas, the data (typed arrays, or plain arrays from a saved state)
//! and an options object, draws the whole chart and returns a [`Chart`] that maps a pixel under
//! the mouse to data values (the hover read-out). Canvas pixels are backend pixels: the page
//! sizes the canvas by `devicePixelRatio` and passes `scale` so text and lines keep their size.

use super::input_error;
use crate::analysis::{ExpCurve, PAPER_FIT};
use crate::plot::{
    self, ChartMapping, GainPlot, GainSeries, PlotError, PlotStyle, PositionUnit, StdPlot,
    StdReference, StdSeries, TrajectoryPlot, XyPlot, XySeries,
};
use js_sys::{Array, Float64Array, Reflect};
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};
use plotters_canvas::CanvasBackend;
use serde::Deserialize;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

/// A drawn chart: maps canvas pixels to data values for hover read-outs.
#[wasm_bindgen]
pub struct Chart {
    mapping: ChartMapping,
    /// The trajectory chart keeps its data for [`Chart::nearest_vehicle`].
    traj: Option<OwnedTrajectories>,
    /// Maps and sweeps keep their cells for [`Chart::cell_at`].
    grid: Option<plot::MapGrid>,
}

impl Chart {
    pub(crate) fn set_grid(&mut self, grid: Option<plot::MapGrid>) {
        self.grid = grid;
    }
}

struct OwnedTrajectories {
    t: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
    cars: usize,
    car_stride: usize,
}

#[wasm_bindgen]
impl Chart {
    /// `[x, y]` in data units under canvas pixel (px, py), or `undefined` outside the
    /// plotting area.
    pub fn at(&self, px: f64, py: f64) -> Option<Vec<f64>> {
        let (x, y) = self
            .mapping
            .to_data((px.round() as i32, py.round() as i32))?;
        Some(vec![x, y])
    }

    /// Trajectory chart: the drawn car nearest to position `position` (km) at time `t` (s),
    /// `{vehicle, t, x, v}` (vehicle 0 = car 1, the leader; x in m, v in m/s) with its sample
    /// nearest in time; `undefined` for other charts.
    #[wasm_bindgen(js_name = nearestVehicle)]
    pub fn nearest_vehicle(&self, t: f64, position: f64) -> Result<JsValue, JsValue> {
        let Some(d) = &self.traj else {
            return Ok(JsValue::UNDEFINED);
        };
        let mut p = TrajectoryPlot::new(plot::TrajectoryData::Platoon {
            t: &d.t,
            x: &d.x,
            v: &d.v,
            cars: d.cars,
        });
        p.car_stride = d.car_stride;
        p.position_unit = PositionUnit::Kilometre;
        match p.nearest_vehicle(t, position) {
            Some(hit) => super::to_js(&hit),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// Map or sweep: `[ix, iy]` of the cell under canvas pixel (px, py) (iy 0 for a sweep), or
    /// `undefined` outside the cells and for other charts.
    #[wasm_bindgen(js_name = cellAt)]
    pub fn cell_at(&self, px: f64, py: f64) -> Option<Vec<u32>> {
        let at = self
            .mapping
            .to_data((px.round() as i32, py.round() as i32))?;
        let (ix, iy) = self.grid.as_ref()?.cell(at)?;
        Some(vec![ix as u32, iy as u32])
    }

    /// Canvas pixel `[px, py]` of data point (x, y).
    #[wasm_bindgen(js_name = toPixel)]
    pub fn to_pixel(&self, x: f64, y: f64) -> Vec<f64> {
        let (px, py) = self.mapping.to_pixel((x, y));
        vec![px as f64, py as f64]
    }

    /// Unit of the x axis ("s", "m", "rad/s", "car").
    #[wasm_bindgen(getter, js_name = xUnit)]
    pub fn x_unit(&self) -> String {
        self.mapping.x_unit.to_string()
    }

    /// Unit of the y axis ("m/s", "km", "1").
    #[wasm_bindgen(getter, js_name = yUnit)]
    pub fn y_unit(&self) -> String {
        self.mapping.y_unit.to_string()
    }

    /// The plotting rectangle `[left, top, right, bottom]` in canvas pixels.
    #[wasm_bindgen(getter, js_name = plotRect)]
    pub fn plot_rect(&self) -> Vec<f64> {
        let (l, t, r, b) = self.mapping.plot_rect();
        vec![l as f64, t as f64, r as f64, b as f64]
    }
}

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

pub(crate) fn floats(obj: &JsValue, key: &str) -> Result<Option<Vec<f64>>, JsValue> {
    let v = Reflect::get(obj, &key.into())?;
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    if let Some(a) = v.dyn_ref::<Float64Array>() {
        return Ok(Some(a.to_vec()));
    }
    if Array::is_array(&v) {
        return Array::from(&v)
            .iter()
            .enumerate()
            .map(|(i, x)| {
                x.as_f64()
                    .ok_or_else(|| input_error(key, format!("element {i} is not a number")))
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some);
    }
    Err(input_error(
        key,
        "expected a Float64Array or an array of numbers",
    ))
}

pub(crate) fn need(obj: &JsValue, key: &str) -> Result<Vec<f64>, JsValue> {
    floats(obj, key)?.ok_or_else(|| input_error(key, "missing"))
}

pub(crate) fn string(obj: &JsValue, key: &str) -> Option<String> {
    Reflect::get(obj, &key.into()).ok()?.as_string()
}

pub(crate) fn number(obj: &JsValue, key: &str) -> Option<f64> {
    Reflect::get(obj, &key.into()).ok()?.as_f64()
}

pub(crate) fn list(v: &JsValue, what: &str) -> Result<Vec<JsValue>, JsValue> {
    if !Array::is_array(v) {
        return Err(input_error(what, "expected an array"));
    }
    Ok(Array::from(v).iter().collect())
}

/// The colour of series `i` of the palette (the page gives each panel one).
fn colour(obj: &JsValue, style: &PlotStyle) -> Option<RGBColor> {
    number(obj, "colour").map(|i| style.series_colour(i.max(0.0) as usize))
}

pub(crate) fn plot_error(e: PlotError) -> JsValue {
    let err = js_sys::Error::new(&e.to_string());
    let _ = Reflect::set(&err, &"parameter".into(), &"plot".into());
    err.into()
}

/// Runs a chart function on the canvas and wraps its mapping (also used by `web::ngsim`).
pub(crate) fn on_canvas(
    canvas: HtmlCanvasElement,
    draw: impl FnOnce(&Area) -> Result<ChartMapping, PlotError>,
) -> Result<Chart, JsValue> {
    super::init();
    let backend = CanvasBackend::with_canvas_object(canvas)
        .ok_or_else(|| input_error("canvas", "no 2D context"))?;
    let area = backend.into_drawing_area();
    let mapping = draw(&area).map_err(plot_error)?;
    area.present().map_err(|e| plot_error(e.into()))?;
    Ok(Chart {
        mapping,
        traj: None,
        grid: None,
    })
}

/// The trajectory chart's backend: a [`CanvasBackend`] that collects stroked paths per
/// (colour, width) and strokes each collection as one canvas path, when anything else is drawn
/// and at the end. A 95-car run is some 10⁴ short pieces of one speed colour; stroked one by one
/// (a colour string parsed and a path rasterised each) they took ~130 ms on a 680-px canvas,
/// batched a few ms. Only the z-order between crossing lines of different colours changes, which
/// the time–space diagram does not show; everything else keeps its order.
struct BatchedCanvas {
    inner: CanvasBackend,
    ctx: web_sys::CanvasRenderingContext2d,
    batches: Vec<Batch>,
}

struct Batch {
    colour: BackendColor,
    width: u32,
    /// Subpaths, each a list of backend points.
    paths: Vec<Vec<BackendCoord>>,
}

type CanvasResult = Result<(), DrawingErrorKind<<CanvasBackend as DrawingBackend>::ErrorType>>;

impl BatchedCanvas {
    fn new(canvas: HtmlCanvasElement) -> Option<Self> {
        let ctx = canvas.get_context("2d").ok()??.dyn_into().ok()?;
        Some(BatchedCanvas {
            inner: CanvasBackend::with_canvas_object(canvas)?,
            ctx,
            batches: Vec::new(),
        })
    }

    fn flush(&mut self) {
        for b in self.batches.drain(..) {
            let (r, g, bl) = b.colour.rgb;
            self.ctx
                .set_stroke_style_str(&format!("rgba({r},{g},{bl},{})", b.colour.alpha));
            self.ctx.set_line_width(b.width as f64);
            self.ctx.begin_path();
            for path in &b.paths {
                let mut pts = path.iter();
                if let Some(&(x, y)) = pts.next() {
                    self.ctx.move_to(x as f64, y as f64);
                    for &(x, y) in pts {
                        self.ctx.line_to(x as f64, y as f64);
                    }
                }
            }
            self.ctx.stroke();
        }
    }
}

impl DrawingBackend for BatchedCanvas {
    type ErrorType = <CanvasBackend as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> CanvasResult {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> CanvasResult {
        self.flush();
        self.inner.present()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> CanvasResult {
        self.flush();
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> CanvasResult {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let width = style.stroke_width();
        let path: Vec<BackendCoord> = path.into_iter().collect();
        match self.batches.iter_mut().find(|b| {
            b.width == width && b.colour.rgb == colour.rgb && b.colour.alpha == colour.alpha
        }) {
            Some(b) => b.paths.push(path),
            None => self.batches.push(Batch {
                colour,
                width,
                paths: vec![path],
            }),
        }
        Ok(())
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> CanvasResult {
        self.flush();
        self.inner.fill_polygon(vert, style)
    }
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_text(text, style, pos)
    }
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> CanvasResult {
        self.flush();
        self.inner.blit_bitmap(pos, size, src)
    }
}

/// Time–space diagram coloured by speed (Figures 9a–12a). `data`: `{t, x, v, cars}` as the
/// worker's `trajectories` (row-major `[sample * cars + car]`, metres, m/s). Options: `xRange`
/// (s), `yRange` (km), `speedRangeKmh`, `carStride`.
#[wasm_bindgen(js_name = drawTrajectories)]
pub fn draw_trajectories(
    canvas: HtmlCanvasElement,
    data: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let (t, x, v) = (need(&data, "t")?, need(&data, "x")?, need(&data, "v")?);
    let cars = number(&data, "cars").unwrap_or(0.0) as usize;
    let car_stride = o.car_stride.unwrap_or(1).max(1);
    let st = o.style();
    super::init();
    let backend =
        BatchedCanvas::new(canvas).ok_or_else(|| input_error("canvas", "no 2D context"))?;
    let area = backend.into_drawing_area();
    let mapping = {
        let mut p = TrajectoryPlot::new(plot::TrajectoryData::Platoon {
            t: &t,
            x: &x,
            v: &v,
            cars,
        });
        p.title = o.title.as_deref();
        p.car_stride = car_stride;
        p.time_range = o.x_range;
        p.position_range = o.y_range;
        p.speed_range_kmh = o.speed_range_kmh;
        p.position_unit = PositionUnit::Kilometre;
        plot::draw_trajectories(&area, &p, &st).map_err(plot_error)?
    };
    area.present().map_err(|e| plot_error(e.into()))?;
    Ok(Chart {
        mapping,
        traj: Some(OwnedTrajectories {
            t,
            x,
            v,
            cars,
            car_stride,
        }),
        grid: None,
    })
}

/// Std of speed versus car number: the panels' (Figures 7, 9b–12b) and the NGSIM section's
/// measured platoons (Figures 3 and 4). `series`: `[{label, mean, sd?, cars?, fit?: {a, x0,
/// y0}, colour?}]` (m/s; `cars` the car numbers, e.g. after a shift; absent: 1, 2, …).
/// Options: `title`, `scale`, `xRange` (car), `yRange` (m/s), `markers`, and `reference`
/// ([`RefOpt`]: the paper's fit by default, `"none"`, a curve `{label, a, x0, y0}` or measured
/// points `{label, cars?, std}`).
#[wasm_bindgen(js_name = drawStd)]
pub fn draw_std(
    canvas: HtmlCanvasElement,
    series: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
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
    on_canvas(canvas, |area| {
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
        plot::draw_std_curves(area, &p, &st)
    })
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

/// The canvas area every chart draws on.
type Area = DrawingArea<CanvasBackend, plotters::coord::Shift>;
/// `plot::draw_speed_spacing`, `plot::draw_speed_time` or `plot::draw_gap_time`.
type XyDraw = fn(&Area, &XyPlot<'_>, &PlotStyle) -> Result<ChartMapping, PlotError>;

fn draw_xy(
    canvas: HtmlCanvasElement,
    series: JsValue,
    options: JsValue,
    x_key: &str,
    draw: XyDraw,
) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options)?;
    let st = o.style();
    let owned = xy_series(&series, x_key, &st)?;
    draw_owned_xy(canvas, &o, &st, &owned, draw)
}

/// Draws read series with `draw` on `canvas` (the XY charts' shared half).
fn draw_owned_xy(
    canvas: HtmlCanvasElement,
    o: &ChartOpts,
    st: &PlotStyle,
    owned: &[OwnedXy],
    draw: XyDraw,
) -> Result<Chart, JsValue> {
    on_canvas(canvas, |area| {
        let series: Vec<XySeries> = owned
            .iter()
            .map(|s| XySeries {
                label: &s.label,
                x: &s.x,
                y: &s.y,
                colour: s.colour,
            })
            .collect();
        let mut p = XyPlot::new(&series);
        p.title = o.title.as_deref();
        p.x_range = o.x_range;
        p.y_range = o.y_range;
        draw(area, &p, st)
    })
}

/// Speed–spacing plane of followers (Figure 8 c/d). `series`: `[{label, spacing, v, colour?}]`
/// (m, m/s). Options: `xRange` (m), `yRange` (km/h).
#[wasm_bindgen(js_name = drawSpeedSpacing)]
pub fn draw_speed_spacing(
    canvas: HtmlCanvasElement,
    series: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    draw_xy(canvas, series, options, "spacing", plot::draw_speed_spacing)
}

/// Speed against time (Figure 8 a/b). `series`: `[{label, t, v, colour?}]` (s, m/s).
/// Options: `xRange` (s), `yRange` (km/h).
#[wasm_bindgen(js_name = drawSpeedTime)]
pub fn draw_speed_time(
    canvas: HtmlCanvasElement,
    series: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
    draw_xy(canvas, series, options, "t", plot::draw_speed_time)
}

/// Gap against time of the traced followers (Figure 8 a/b). `series`: `[{label, t, spacing,
/// colour?}]` (s, m front to front); `vehicleLength` (m, the panel summary's
/// `vehicle_length`) turns spacing into the gap, bumper to bumper. Options: `xRange` (s),
/// `yRange` (m).
#[wasm_bindgen(js_name = drawGapTime)]
pub fn draw_gap_time(
    canvas: HtmlCanvasElement,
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
    draw_owned_xy(canvas, &o, &st, &owned, plot::draw_gap_time)
}

/// |H(jω)| with ‖H‖∞ (Section 3). `series`: `[{label, omega, gain, hinf?, peakOmega?,
/// colour?}]`. Options: `xRange` (rad/s), `yRange`.
#[wasm_bindgen(js_name = drawGain)]
pub fn draw_gain(
    canvas: HtmlCanvasElement,
    series: JsValue,
    options: JsValue,
) -> Result<Chart, JsValue> {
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
    on_canvas(canvas, |area| {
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
        plot::draw_gain(area, &p, &st)
    })
}

/// (min, max) widened to whole 1-2-5 tick steps: the page's shared axis ranges.
#[wasm_bindgen(js_name = niceRange)]
pub fn nice_range(min: f64, max: f64) -> Vec<f64> {
    let (a, b) = plot::nice_range((min, max));
    vec![a, b]
}
