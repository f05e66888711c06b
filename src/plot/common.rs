//! What every chart shares: errors, style and palette, the pixel↔data mapping, axis ranges,
//! input checks, clipping, and the chart frame (title, axes, grid, legend).

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;
use serde::Serialize;

/// Why a chart was not drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// The data can't be plotted: `plot` names the chart, `reason` says what and where.
    Input {
        /// The chart, e.g. "std plot".
        plot: &'static str,
        /// What is wrong and where.
        reason: String,
    },
    /// The backend failed (canvas, bitmap, font).
    Drawing(String),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Input { plot, reason } => write!(f, "{plot}: {reason}"),
            PlotError::Drawing(msg) => write!(f, "drawing failed: {msg}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Drawing(e.to_string())
    }
}

pub(crate) fn input_err(plot: &'static str, reason: impl Into<String>) -> PlotError {
    PlotError::Input {
        plot,
        reason: reason.into(),
    }
}

/// Series colours (Tableau 10, matplotlib's default cycle): distinct on white and in the overlay
/// of several panels. The field reference is always black, flagged trajectories blue.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of a speed on the trajectory colour scale: `frac` = 0 (slowest, dark red) through
/// orange and gold to 1 (fastest, dark green); clamped to [0, 1]. Blue is kept free for flagged
/// trajectories.
pub fn speed_colour(frac: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (170.0, 0.0, 0.0)),
        (0.25, (235.0, 75.0, 0.0)),
        (0.5, (225.0, 175.0, 0.0)),
        (0.75, (100.0, 175.0, 30.0)),
        (1.0, (0.0, 110.0, 50.0)),
    ];
    let f = if frac.is_nan() {
        0.0
    } else {
        frac.clamp(0.0, 1.0)
    };
    let mut i = 0;
    while i + 2 < STOPS.len() && f > STOPS[i + 1].0 {
        i += 1;
    }
    let (f0, c0) = STOPS[i];
    let (f1, c1) = STOPS[i + 1];
    let w = (f - f0) / (f1 - f0);
    let mix = |a: f64, b: f64| (a + (b - a) * w).round() as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

/// Look of a chart. `Default` scales text and lines with the drawing area, so one style reads
/// well on a 500×350 panel and on a 1000×700 export.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotStyle {
    /// Font family name (the canvas' CSS family; natively the name registered with plotters).
    pub font_family: String,
    /// Text height in px; `None` scales with the area (13 px at 500×350, 20 px at 1000×700).
    pub font_px: Option<f64>,
    /// Series line width in px; `None` scales with the area (1 px small, 2 px from 800 px wide).
    pub line_px: Option<u32>,
    /// Background fill.
    pub background: RGBColor,
    /// Series colours, used in order (cycled).
    pub palette: Vec<RGBColor>,
    /// Where the legend goes; `None` picks each chart's default corner.
    pub legend: Option<LegendCorner>,
}

/// Corner for the legend box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LegendCorner {
    /// Top left.
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

impl Default for PlotStyle {
    fn default() -> Self {
        PlotStyle {
            font_family: "sans-serif".into(),
            font_px: None,
            line_px: None,
            background: WHITE,
            palette: PALETTE.to_vec(),
            legend: None,
        }
    }
}

impl PlotStyle {
    /// The colour of series `i` (palette cycled; black if the palette is empty).
    pub fn series_colour(&self, i: usize) -> RGBColor {
        if self.palette.is_empty() {
            BLACK
        } else {
            self.palette[i % self.palette.len()]
        }
    }

    pub(crate) fn metrics(&self, (w, h): (u32, u32)) -> Metrics {
        let auto = (w as f64 / 50.0).min(h as f64 / 35.0).clamp(13.0, 20.0);
        let font = self.font_px.unwrap_or(auto).max(6.0);
        let line = self.line_px.unwrap_or(if w >= 800 { 2 } else { 1 }).max(1);
        Metrics {
            font,
            line,
            marker: ((font / 5.0).round() as u32).max(2),
            w,
            h,
        }
    }

    pub(crate) fn text(&self, px: f64) -> TextStyle<'_> {
        (self.font_family.as_str(), px).into_font().color(&BLACK)
    }

    pub(crate) fn legend_position(&self, default: LegendCorner) -> SeriesLabelPosition {
        match self.legend.unwrap_or(default) {
            LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
            LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
        }
    }
}

/// Sizes derived from the area and the style.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Metrics {
    pub font: f64,
    pub line: u32,
    pub marker: u32,
    pub w: u32,
    pub h: u32,
}

/// One axis of a [`ChartMapping`]: data range `min..max` (linear, or logarithmic when `log`)
/// onto pixels `pixel_start..=pixel_end` in the backend's coordinates (for y, `pixel_start` is
/// the bottom row). The same rounding as plotters' own coordinate spec.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisMap {
    /// Data value at `pixel_start`.
    pub min: f64,
    /// Data value at `pixel_end`.
    pub max: f64,
    /// Logarithmic axis.
    pub log: bool,
    /// First pixel (for y, the bottom row).
    pub pixel_start: i32,
    /// Last pixel.
    pub pixel_end: i32,
}

impl AxisMap {
    fn f(&self, v: f64) -> f64 {
        if self.log {
            v.ln()
        } else {
            v
        }
    }

    /// Pixel of data value `v` (plotters' rounding: floor towards the start).
    pub fn to_pixel(&self, v: f64) -> i32 {
        let (a, b) = (self.f(self.min), self.f(self.max));
        let actual = self.pixel_end - self.pixel_start;
        if a == b || actual == 0 {
            return self.pixel_start;
        }
        let logic = (self.f(v) - a) / (b - a);
        if !logic.is_finite() {
            return if logic > 0.0 {
                self.pixel_end
            } else {
                self.pixel_start
            };
        }
        if actual > 0 {
            self.pixel_start + (actual as f64 * logic + 1e-3).floor() as i32
        } else {
            self.pixel_start + (actual as f64 * logic - 1e-3).ceil() as i32
        }
    }

    /// Data value at the centre of pixel `p`, or `None` outside the plotting area.
    pub fn to_value(&self, p: i32) -> Option<f64> {
        let (lo, hi) = (
            self.pixel_start.min(self.pixel_end),
            self.pixel_start.max(self.pixel_end),
        );
        if p < lo || p > hi || lo == hi {
            return None;
        }
        let actual = (self.pixel_end - self.pixel_start) as f64;
        let offset = (p - self.pixel_start) as f64 + 0.5 * actual.signum();
        let logic = (offset / actual).clamp(0.0, 1.0);
        let (a, b) = (self.f(self.min), self.f(self.max));
        let u = a + logic * (b - a);
        Some(if self.log { u.exp() } else { u })
    }
}

/// Pixel ↔ data mapping of a drawn chart, for hover read-outs. Data values are in the axes'
/// units, named by `x_unit` / `y_unit` (e.g. "s", "km", "m/s").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChartMapping {
    /// The x axis.
    pub x: AxisMap,
    /// The y axis.
    pub y: AxisMap,
    /// Unit of x values.
    pub x_unit: &'static str,
    /// Unit of y values.
    pub y_unit: &'static str,
}

impl ChartMapping {
    /// Data value (x, y) under backend pixel `(px, py)`, `None` outside the plotting area.
    pub fn to_data(&self, (px, py): (i32, i32)) -> Option<(f64, f64)> {
        Some((self.x.to_value(px)?, self.y.to_value(py)?))
    }

    /// Backend pixel of data point (x, y).
    pub fn to_pixel(&self, (x, y): (f64, f64)) -> (i32, i32) {
        (self.x.to_pixel(x), self.y.to_pixel(y))
    }

    /// Plotting rectangle in backend pixels: (left, top, right, bottom), all inclusive.
    pub fn plot_rect(&self) -> (i32, i32, i32, i32) {
        (
            self.x.pixel_start.min(self.x.pixel_end),
            self.y.pixel_start.min(self.y.pixel_end),
            self.x.pixel_start.max(self.x.pixel_end),
            self.y.pixel_start.max(self.y.pixel_end),
        )
    }

    pub(crate) fn of<DB: DrawingBackend, X: Ranged, Y: Ranged>(
        chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
        x: (f64, f64, bool),
        y: (f64, f64, bool),
        units: (&'static str, &'static str),
    ) -> Self {
        // Same pixel limits as ChartBuilder::build_cartesian_2d gives its Cartesian2d.
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        ChartMapping {
            x: AxisMap {
                min: x.0,
                max: x.1,
                log: x.2,
                pixel_start: xs.start,
                pixel_end: xs.end - 1,
            },
            y: AxisMap {
                min: y.0,
                max: y.1,
                log: y.2,
                pixel_start: ys.end - 1,
                pixel_end: ys.start,
            },
            x_unit: units.0,
            y_unit: units.1,
        }
    }

    fn contains(&self, (x, y): (f64, f64)) -> bool {
        let inside = |a: &AxisMap, v: f64| v >= a.min.min(a.max) && v <= a.min.max(a.max);
        inside(&self.x, x) && inside(&self.y, y)
    }
}

/// Axis ranges of a chart: `x` and `y` as (min, max) in the axes' units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ranges {
    /// x range (min, max).
    pub x: (f64, f64),
    /// y range (min, max).
    pub y: (f64, f64),
}

impl Ranges {
    /// The smallest ranges that hold both.
    pub fn union(self, o: Ranges) -> Ranges {
        Ranges {
            x: (self.x.0.min(o.x.0), self.x.1.max(o.x.1)),
            y: (self.y.0.min(o.y.0), self.y.1.max(o.y.1)),
        }
    }
}

/// Shared axis ranges of several charts (each chart's `auto_ranges()`), so panels drawn with
/// them as fixed ranges can be compared by eye. `None` for no charts.
pub fn union_ranges<I: IntoIterator<Item = Ranges>>(all: I) -> Option<Ranges> {
    all.into_iter().reduce(Ranges::union)
}

/// A 1-2-5 tick step near `span / 5`.
fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r < 1.5 {
        1.0
    } else if r < 3.5 {
        2.0
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// (min, max) widened to whole 1-2-5 tick steps; a zero-width range is widened around its value.
pub fn nice_range((min, max): (f64, f64)) -> (f64, f64) {
    let (mut lo, mut hi) = (min.min(max), min.max(max));
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        lo -= pad;
        hi += pad;
    }
    let step = nice_step(hi - lo);
    let nlo = (lo / step + 1e-9).floor() * step;
    let nhi = (hi / step - 1e-9).ceil() * step;
    (nlo, nhi)
}

/// (min, max) widened to whole decades, for a log axis (both must be > 0).
pub(crate) fn decade_range((min, max): (f64, f64)) -> (f64, f64) {
    let lo = 10f64.powf((min.log10() + 1e-9).floor());
    let mut hi = 10f64.powf((max.log10() - 1e-9).ceil());
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo, hi)
}

/// Extent of finite values.
pub(crate) fn extent<'a, I: IntoIterator<Item = &'a f64>>(v: I) -> Option<(f64, f64)> {
    v.into_iter().fold(None, |acc, &x| {
        if !x.is_finite() {
            return acc;
        }
        Some(match acc {
            None => (x, x),
            Some((a, b)) => (a.min(x), b.max(x)),
        })
    })
}

pub(crate) fn merge(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Fails on an empty slice or the first non-finite value, naming it.
pub(crate) fn check_finite(plot: &'static str, what: &str, v: &[f64]) -> Result<(), PlotError> {
    if v.is_empty() {
        return Err(input_err(plot, format!("{what} is empty")));
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(input_err(
            plot,
            format!("{what}[{i}] is {} (not finite)", v[i]),
        )),
        None => Ok(()),
    }
}

pub(crate) fn check_len(
    plot: &'static str,
    what: &str,
    len: usize,
    of: &str,
    expected: usize,
) -> Result<(), PlotError> {
    if len == expected {
        Ok(())
    } else {
        Err(input_err(
            plot,
            format!("{what} has {len} values but {of} has {expected}"),
        ))
    }
}

/// Checks a user-given axis range.
pub(crate) fn check_range(
    plot: &'static str,
    what: &str,
    r: Option<(f64, f64)>,
    positive: bool,
) -> Result<(), PlotError> {
    if let Some((a, b)) = r {
        if !(a.is_finite() && b.is_finite() && a < b) || (positive && a <= 0.0) {
            return Err(input_err(
                plot,
                format!(
                    "{what} ({a}, {b}) must be finite with min < max{}",
                    if positive { " and min > 0" } else { "" }
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn check_area<DB: DrawingBackend>(
    plot: &'static str,
    area: &DrawingArea<DB, Shift>,
) -> Result<(u32, u32), PlotError> {
    let (w, h) = area.dim_in_pixel();
    if w < 160 || h < 120 {
        return Err(input_err(
            plot,
            format!("the drawing area is {w}×{h} px; at least 160×120 px is needed"),
        ));
    }
    Ok((w, h))
}

/// Clips a polyline to an axis-aligned data window (Liang–Barsky per segment). Returns the
/// visible pieces; plotters would otherwise clamp outside points onto the frame.
pub(crate) fn clip_polyline(
    pts: impl IntoIterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    for p in pts {
        match prev {
            None => {
                if inside(p) {
                    cur.push(p);
                }
            }
            Some(q) => match clip_segment(q, p, (x0, x1), (y0, y1)) {
                Some((a, b)) => {
                    if cur.last() != Some(&a) {
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                        cur.push(a);
                    }
                    cur.push(b);
                    if !inside(p) || b != p {
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                    }
                }
                None => {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            },
        }
        prev = Some(p);
    }
    if cur.len() > 1 {
        out.push(cur);
    } else if cur.len() == 1 && out.is_empty() {
        // A lone visible point (e.g. a one-sample series) is still shown as a dot.
        out.push(cur);
    }
    out
}

/// The part of segment p–q inside the window, if any (Liang–Barsky).
pub(crate) fn clip_segment(
    p: (f64, f64),
    q: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [
        (-dx, p.0 - x0),
        (dx, x1 - p.0),
        (-dy, p.1 - y0),
        (dy, y1 - p.1),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Drops consecutive points that land on the same pixel (keeps the first and the last of each
/// run of the polyline): a 15 000-sample series costs at most a few points per pixel column.
pub(crate) fn thin_to_pixels(pts: Vec<(f64, f64)>, map: &ChartMapping) -> Vec<(f64, f64)> {
    if pts.len() <= 2 {
        return pts;
    }
    let mut out = Vec::with_capacity(pts.len().min(4 * map.x.pixel_end.unsigned_abs() as usize));
    let mut last_px = None;
    let n = pts.len();
    for (i, p) in pts.into_iter().enumerate() {
        let px = map.to_pixel(p);
        if Some(px) != last_px || i + 1 == n {
            out.push(p);
            last_px = Some(px);
        }
    }
    out
}

/// Points inside the chart, at most one per pixel.
pub(crate) fn visible_points(
    pts: impl IntoIterator<Item = (f64, f64)>,
    map: &ChartMapping,
) -> Vec<(f64, f64)> {
    let mut seen = std::collections::HashSet::new();
    pts.into_iter()
        .filter(|&p| map.contains(p) && seen.insert(map.to_pixel(p)))
        .collect()
}

/// Tick label formatter with as many decimals as a 1-2-5 step over `span` needs.
pub(crate) fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let step = nice_step(span.abs().max(1e-300)) / 2.0;
    let decimals = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
    move |v: &f64| {
        let s = format!("{:.*}", decimals, v);
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            format!("{:.*}", decimals, 0.0)
        } else {
            s
        }
    }
}

/// Tick labels of a log axis: 0.01, 0.1, 1, 10.
pub(crate) fn log_tick_format(v: &f64) -> String {
    if *v >= 1.0 {
        format!("{v:.0}")
    } else {
        let d = (-v.log10()).ceil().clamp(0.0, 12.0) as usize;
        format!("{:.*}", d, v)
    }
}

/// The frame every chart uses: background, optional title, margins and label areas sized for the
/// font. Returns the area for `ChartBuilder` and the metrics.
pub(crate) fn frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: Option<&str>,
    style: &PlotStyle,
    dim: (u32, u32),
) -> Result<(DrawingArea<DB, Shift>, Metrics), PlotError> {
    let m = style.metrics(dim);
    area.fill(&style.background)?;
    let inner = match title {
        Some(t) if !t.is_empty() => area.titled(t, style.text(m.font * 1.15))?,
        _ => area.clone(),
    };
    Ok((inner, m))
}

pub(crate) fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin_top((m.font * 0.8) as u32)
        .margin_right((m.font * 1.2) as u32)
        .margin_left((m.font * 0.4) as u32)
        .margin_bottom((m.font * 0.4) as u32)
        .x_label_area_size((m.font * 2.9) as u32)
        .y_label_area_size((m.font * 4.3) as u32);
    b
}

pub(crate) type LinearChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub(crate) fn linear_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<LinearChart<'a, DB>, PlotError> {
    Ok(builder(area, m).build_cartesian_2d(x.0..x.1, y.0..y.1)?)
}

/// The axes of a linear chart on `inner` (from [`frame`]): [`linear_chart`] over `x` × `y`,
/// `under` drawn below the grid (window fills), [`draw_mesh`] with the descriptions `desc`
/// (x, y) and ticks to each range's precision, and the chart's mapping in `units` (x, y).
pub(crate) fn linear_axes<'a, DB: DrawingBackend>(
    inner: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
    style: &PlotStyle,
    (x, y): ((f64, f64), (f64, f64)),
    desc: (&str, &str),
    units: (&'static str, &'static str),
    under: impl FnOnce(&mut LinearChart<'a, DB>) -> Result<(), PlotError>,
) -> Result<(LinearChart<'a, DB>, ChartMapping), PlotError> {
    let mut chart = linear_chart(inner, m, x, y)?;
    under(&mut chart)?;
    let (x_fmt, y_fmt) = (tick_format(x.1 - x.0), tick_format(y.1 - y.0));
    draw_mesh(&mut chart, m, style, desc.0, desc.1, &x_fmt, &y_fmt)?;
    let map = ChartMapping::of(&chart, (x.0, x.1, false), (y.0, y.1, false), units);
    Ok((chart, map))
}

/// Axes, tick labels, light grid and axis descriptions.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_mesh<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    m: &Metrics,
    style: &PlotStyle,
    x_desc: &str,
    y_desc: &str,
    x_fmt: &dyn Fn(&f64) -> String,
    y_fmt: &dyn Fn(&f64) -> String,
) -> Result<(), PlotError>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let x_labels = ((m.w as f64 / (m.font * 6.0)) as usize).clamp(3, 12);
    let y_labels = ((m.h as f64 / (m.font * 3.0)) as usize).clamp(3, 12);
    chart
        .configure_mesh()
        .x_labels(x_labels)
        .y_labels(y_labels)
        .x_label_formatter(x_fmt)
        .y_label_formatter(y_fmt)
        .label_style(style.text(m.font * 0.9))
        .axis_desc_style(style.text(m.font))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(244, 244, 244))
        .max_light_lines(1)
        .axis_style(RGBColor(60, 60, 60))
        .draw()?;
    Ok(())
}

/// The legend box in `corner`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    m: &Metrics,
    style: &PlotStyle,
    corner: LegendCorner,
) -> Result<(), PlotError>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_series_labels()
        .position(style.legend_position(corner))
        .margin((m.font * 0.5) as u32)
        .legend_area_size((m.font * 1.8) as u32)
        .label_font(style.text(m.font * 0.85))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .draw()?;
    Ok(())
}

/// The legend corner: the style's if set, else of the four corners (tried in `order`) the one
/// whose estimated legend box covers the least of the drawn `lines` (polylines walked in 3 px
/// steps, each pixel counted `weight` times). `entries` legend rows, `longest` the longest
/// label in characters.
pub(crate) fn pick_corner(
    style: &PlotStyle,
    m: &Metrics,
    map: &ChartMapping,
    entries: usize,
    longest: usize,
    lines: &[(Vec<(f64, f64)>, usize)],
    order: [LegendCorner; 4],
) -> LegendCorner {
    if let Some(c) = style.legend {
        return c;
    }
    let (l, t, r, b) = map.plot_rect();
    let margin = (m.font * 0.5) as i32;
    let w = (m.font * (1.8 + 0.85 * 0.62 * longest as f64) + 2.0 * margin as f64) as i32;
    let h = (m.font * (1.35 * entries as f64 + 0.8)) as i32;
    let boxes = order.map(|c| {
        let (x0, y0) = match c {
            LegendCorner::UpperLeft => (l + margin, t + margin),
            LegendCorner::UpperRight => (r - margin - w, t + margin),
            LegendCorner::LowerLeft => (l + margin, b - margin - h),
            LegendCorner::LowerRight => (r - margin - w, b - margin - h),
        };
        (x0, y0, x0 + w, y0 + h)
    });
    let mut hits = [0usize; 4];
    let mut hit = |(px, py): (f64, f64), weight: usize| {
        for (k, bx) in boxes.iter().enumerate() {
            if px >= bx.0 as f64 && px <= bx.2 as f64 && py >= bx.1 as f64 && py <= bx.3 as f64 {
                hits[k] += weight;
            }
        }
    };
    let px = |p: (f64, f64)| {
        let q = map.to_pixel(p);
        (q.0 as f64, q.1 as f64)
    };
    for (line, weight) in lines {
        let mut prev: Option<(f64, f64)> = None;
        for &p in line {
            if !map.contains(p) {
                prev = None;
                continue;
            }
            let b = px(p);
            match prev {
                Some(a) => {
                    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 3.0).ceil();
                    let steps = steps.clamp(1.0, 200.0) as usize;
                    for i in 1..=steps {
                        let f = i as f64 / steps as f64;
                        hit((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)), *weight);
                    }
                }
                None => hit(b, *weight),
            }
            prev = Some(b);
        }
    }
    let best = (0..4).min_by_key(|&k| (hits[k], k)).unwrap_or(0);
    order[best]
}

/// Legend glyph: a short line in `style`.
pub(crate) fn legend_line(
    (x, y): (i32, i32),
    len: i32,
    style: ShapeStyle,
) -> PathElement<(i32, i32)> {
    PathElement::new(vec![(x, y), (x + len, y)], style)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_map_matches_plotters_rounding_and_inverts_within_half_a_pixel() {
        let coord: RangedCoordf64 = (0.0..1500.0).into();
        let a = AxisMap {
            min: 0.0,
            max: 1500.0,
            log: false,
            pixel_start: 60,
            pixel_end: 479,
        };
        for v in [0.0, 1.0, 333.3, 749.99, 1499.0, 1500.0] {
            assert_eq!(a.to_pixel(v), coord.map(&v, (60, 479)));
            let back = a.to_value(a.to_pixel(v)).unwrap();
            assert!((back - v).abs() <= 1500.0 / 419.0, "{v} -> {back}");
        }
        let y = AxisMap {
            min: 0.0,
            max: 12.0,
            log: false,
            pixel_start: 300,
            pixel_end: 20,
        };
        let ycoord: RangedCoordf64 = (0.0..12.0).into();
        for v in [0.0, 0.5, 6.0, 11.99, 12.0] {
            assert_eq!(y.to_pixel(v), ycoord.map(&v, (300, 20)));
            assert!((y.to_value(y.to_pixel(v)).unwrap() - v).abs() <= 12.0 / 280.0);
        }
        assert_eq!(a.to_value(59), None);
        assert_eq!(y.to_value(301), None);
    }

    #[test]
    fn log_axis_matches_plotters() {
        use plotters::coord::combinators::{IntoLogRange, LogCoord};
        let coord: LogCoord<f64> = (0.01..10.0).log_scale().into();
        let a = AxisMap {
            min: 0.01,
            max: 10.0,
            log: true,
            pixel_start: 50,
            pixel_end: 450,
        };
        for v in [0.01, 0.0314, 0.1, 1.0, 3.3, 10.0] {
            assert_eq!(a.to_pixel(v), coord.map(&v, (50, 450)));
            let back = a.to_value(a.to_pixel(v)).unwrap();
            // one pixel is a factor 1000^(1/400) = 1.7 %
            assert!((back / v).ln().abs() < 0.0173, "{v} -> {back}");
        }
    }

    #[test]
    fn nice_ranges_are_tick_aligned() {
        assert_eq!(nice_range((0.0, 10.3)), (0.0, 12.0));
        assert_eq!(nice_range((1.0, 95.0)), (0.0, 100.0));
        assert_eq!(nice_range((0.0, 1500.0)), (0.0, 1600.0)); // step 200
        let (a, b) = nice_range((5.0, 5.0));
        assert!(a < 5.0 && b > 5.0);
        assert_eq!(decade_range((0.013, 4.0)), (0.01, 10.0));
        assert_eq!(decade_range((0.01, 10.0)), (0.01, 10.0));
    }

    #[test]
    fn clipping_cuts_segments_at_the_window() {
        let pieces = clip_polyline(
            [(0.0, 0.0), (2.0, 2.0), (4.0, 0.0), (6.0, 2.0)],
            (0.0, 10.0),
            (0.0, 1.0),
        );
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.0), (1.0, 1.0)]);
        assert_eq!(pieces[1], vec![(3.0, 1.0), (4.0, 0.0), (5.0, 1.0)]);
        assert!(clip_polyline([(0.0, 5.0), (1.0, 6.0)], (0.0, 1.0), (0.0, 1.0)).is_empty());
    }

    #[test]
    fn speed_colours_run_red_to_green() {
        let slow = speed_colour(0.0);
        let fast = speed_colour(1.0);
        assert!(slow.0 > 150 && slow.1 < 20);
        assert!(fast.1 > fast.0 && fast.1 > fast.2);
        assert_eq!(speed_colour(-1.0), slow);
        assert_eq!(speed_colour(2.0), fast);
    }
}
