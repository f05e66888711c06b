//! Parameter maps: a 2D grid over two parameters of a model, each cell coloured by a
//! quantity (the RMSE of the std curve, …) on a viridis scale with its colour bar, the paper's
//! preset and the calibrated point marked, cells with collisions crossed and cells without a
//! value greyed. The 1D sweep is [`super::draw_sweep`].

use plotters::chart::ChartContext;
use plotters::coord::combinators::IntoLogRange;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::Serialize;

use super::common::{
    check_area, check_finite, check_len, check_range, input_err, Metrics, PlotError, PlotStyle,
};
use super::frame::{builder, draw_mesh, frame, log_tick_format, rows_builder, tick_format};
use super::mapping::ChartMapping;

const PLOT: &str = "map plot";

/// Most cells a map plot draws (a 200 × 200 grid).
pub const MAX_MAP_CELLS: usize = 40_000;

/// Red of a collision's cross (the palette's red; viridis has none).
pub const COLLISION_COLOUR: RGBColor = RGBColor(214, 39, 40);
/// Fill of a cell that has no value (every run of it failed).
pub const NO_VALUE_COLOUR: RGBColor = RGBColor(185, 185, 185);

/// One axis of a parameter grid: the parameter's name and unit, and its grid values
/// (strictly increasing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridAxis<'a> {
    /// Parameter name.
    pub name: &'a str,
    /// Its unit.
    pub unit: &'static str,
    /// Grid values, strictly increasing.
    pub values: &'a [f64],
}

impl GridAxis<'_> {
    /// "T1 (s)", or the bare name of a parameter without unit.
    pub fn description(&self) -> String {
        if self.unit.is_empty() {
            self.name.to_string()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }

    pub(crate) fn validate(&self, plot: &'static str, what: &str) -> Result<(), PlotError> {
        let v = self.values;
        if v.is_empty() {
            return Err(input_err(
                plot,
                format!("{what} axis '{}' has no values", self.name),
            ));
        }
        check_finite(plot, &format!("{what} axis '{}'", self.name), v)?;
        if let Some(i) = (1..v.len()).find(|&i| v[i] <= v[i - 1]) {
            return Err(input_err(
                plot,
                format!(
                    "{what} axis '{}': value {i} ({}) is not above value {} ({}); grid values \
                     must increase",
                    self.name,
                    v[i],
                    i - 1,
                    v[i - 1]
                ),
            ));
        }
        Ok(())
    }

    /// Cell boundaries (n + 1 of them): halfway between neighbouring values and half a step
    /// beyond the ends, so each value is the centre of its cell; a lone value gets ±5 % of
    /// itself (±0.5 at zero).
    pub fn edges(&self) -> Vec<f64> {
        let v = self.values;
        let n = v.len();
        if n == 1 {
            let pad = if v[0] == 0.0 { 0.5 } else { 0.05 * v[0].abs() };
            return vec![v[0] - pad, v[0] + pad];
        }
        let mut e = Vec::with_capacity(n + 1);
        e.push(v[0] - 0.5 * (v[1] - v[0]));
        e.extend((1..n).map(|i| 0.5 * (v[i - 1] + v[i])));
        e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
        e
    }
}

/// Index of the cell of `edges` that holds `v` (the upper boundary belongs to the last cell).
fn cell_index(edges: &[f64], v: f64) -> Option<usize> {
    let n = edges.len().checked_sub(1)?;
    if n == 0 || !(v >= edges[0] && v <= edges[n]) {
        return None;
    }
    Some((edges.partition_point(|&e| e <= v).max(1) - 1).min(n - 1))
}

/// The cells of a drawn map or sweep, for hover read-outs: which cell holds a data point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapGrid {
    /// Cell edges along x, in the x axis' unit.
    pub x_edges: Vec<f64>,
    /// `None` for a 1D sweep (every cell is in row 0).
    pub y_edges: Option<Vec<f64>>,
}

impl MapGrid {
    /// (column, row) of the cell holding data point (x, y); `None` outside the grid.
    pub fn cell(&self, (x, y): (f64, f64)) -> Option<(usize, usize)> {
        let ix = cell_index(&self.x_edges, x)?;
        let iy = match &self.y_edges {
            Some(e) => cell_index(e, y)?,
            None => 0,
        };
        Some((ix, iy))
    }
}

/// Tick positions of a grid axis: its values (the cells' centres), every k-th when there are
/// more than `max` of them.
fn grid_ticks(values: &[f64], max: usize) -> Vec<f64> {
    let k = values.len().div_ceil(max.max(2));
    values.iter().copied().step_by(k.max(1)).collect()
}

/// A linear axis whose ticks are given (the cells' centres). plotters' `WithKeyPoints` would
/// do, but loses the `ValueFormatter` the mesh needs for `f64`.
struct GridCoord {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl GridCoord {
    fn new((a, b): (f64, f64), ticks: Vec<f64>) -> Self {
        GridCoord {
            inner: (a..b).into(),
            ticks,
        }
    }
}

impl Ranged for GridCoord {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }
    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }
    fn axis_pixel_range(&self, limit: (i32, i32)) -> std::ops::Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

/// The least step between grid values (the tick labels' resolution); the range for one value.
fn min_step(values: &[f64], range: (f64, f64)) -> f64 {
    values
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(range.1 - range.0, f64::min)
}

/// The colour scale of a map: viridis (perceptually uniform, readable by colour-blind readers
/// and in grey) from `min` (dark violet) to `max` (yellow), linear or logarithmic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ColourScale {
    /// Value drawn dark violet.
    pub min: f64,
    /// Value drawn yellow.
    pub max: f64,
    /// Logarithmic scale.
    pub log: bool,
}

impl ColourScale {
    fn t(&self, v: f64) -> f64 {
        if self.log {
            v.ln()
        } else {
            v
        }
    }

    /// Position of `v` on the scale, 0 at `min` to 1 at `max` (clamped).
    pub fn fraction(&self, v: f64) -> f64 {
        let (a, b) = (self.t(self.min), self.t(self.max));
        let f = (self.t(v) - a) / (b - a);
        if f.is_nan() {
            0.0
        } else {
            f.clamp(0.0, 1.0)
        }
    }

    /// The colour of value `v`.
    pub fn colour(&self, v: f64) -> RGBColor {
        ViridisRGB.get_color(self.fraction(v))
    }

    /// The scale of `values` (NaN ignored): their extent, or `range` when given; logarithmic
    /// when `log` says so or, for `None`, when every value is > 0 and they span more than a
    /// factor 20 (a map of RMSE from 0.1 to 5 m/s keeps its detail near the best cells).
    pub fn of(
        values: impl IntoIterator<Item = f64>,
        range: Option<(f64, f64)>,
        log: Option<bool>,
    ) -> Self {
        let (mut lo, mut hi) = values
            .into_iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if let Some((a, b)) = range {
            (lo, hi) = (a, b);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (0.0, 1.0);
        }
        let log = log.unwrap_or(lo > 0.0 && hi / lo > 20.0) && lo > 0.0;
        if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
            let pad = if lo == 0.0 { 0.5 } else { 0.1 * lo.abs() };
            if log {
                (lo, hi) = (lo / 1.1, hi * 1.1);
            } else {
                (lo, hi) = (lo - pad, hi + pad);
            }
        }
        ColourScale {
            min: lo,
            max: hi,
            log,
        }
    }
}

/// Input of [`draw_heatmap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatmapPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The x parameter.
    pub x: GridAxis<'a>,
    /// The y parameter.
    pub y: GridAxis<'a>,
    /// Cell values row by row, `values[iy * nx + ix]`, in `unit`; NaN: the cell has no value.
    pub values: &'a [f64],
    /// Cells not computed yet (a map filling in), drawn empty; `None`: all are computed.
    pub pending: Option<&'a [bool]>,
    /// Cells where a run collided, crossed in red; `None`: none.
    pub collided: Option<&'a [bool]>,
    /// The quantity, e.g. "RMSE".
    pub quantity: &'a str,
    /// Its unit, e.g. "m/s".
    pub unit: &'static str,
    /// Fixed colour scale (min < max); `None`: the computed cells' extent.
    pub colour_range: Option<(f64, f64)>,
    /// Logarithmic colour scale; `None`: see [`ColourScale::of`].
    pub log_colour: Option<bool>,
    /// The paper's preset, marked with a circle.
    pub preset: Option<(f64, f64)>,
    /// The calibrated point, marked with a star.
    pub calibrated: Option<(f64, f64)>,
    /// What an empty (NaN) cell is called in the legend: "no value" (a map's cell whose runs
    /// all failed), "no sample" (a histogram's cell nothing fell in).
    pub empty_label: &'static str,
}

impl<'a> HeatmapPlot<'a> {
    /// A map of these values with every option at its default.
    pub fn new(x: GridAxis<'a>, y: GridAxis<'a>, values: &'a [f64]) -> Self {
        HeatmapPlot {
            title: None,
            x,
            y,
            values,
            pending: None,
            collided: None,
            quantity: "RMSE",
            unit: "m/s",
            colour_range: None,
            log_colour: None,
            preset: None,
            calibrated: None,
            empty_label: "no value",
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        self.x.validate(PLOT, "x")?;
        self.y.validate(PLOT, "y")?;
        let n = self.x.values.len().saturating_mul(self.y.values.len());
        if n > MAX_MAP_CELLS {
            return Err(input_err(
                PLOT,
                format!("{n} cells; a map plot draws at most {MAX_MAP_CELLS}"),
            ));
        }
        check_len(PLOT, "values", self.values.len(), "the grid", n)?;
        if let Some(p) = self.pending {
            check_len(PLOT, "pending", p.len(), "the grid", n)?;
        }
        if let Some(c) = self.collided {
            check_len(PLOT, "collided", c.len(), "the grid", n)?;
        }
        if let Some(i) = self.values.iter().position(|v| v.is_infinite()) {
            return Err(input_err(
                PLOT,
                format!("values[{i}] is {} (infinite)", self.values[i]),
            ));
        }
        check_range(
            PLOT,
            "colour_range",
            self.colour_range,
            self.log_colour == Some(true),
        )?;
        for (what, p) in [("preset", self.preset), ("calibrated", self.calibrated)] {
            if let Some((x, y)) = p {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(input_err(
                        PLOT,
                        format!("{what} point ({x}, {y}) is not finite"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn computed(&self, i: usize) -> bool {
        !self.pending.is_some_and(|p| p[i])
    }

    /// The colour scale the cells are drawn with.
    pub fn scale(&self) -> ColourScale {
        let vals = (0..self.values.len())
            .filter(|&i| self.computed(i))
            .map(|i| self.values[i]);
        ColourScale::of(vals, self.colour_range, self.log_colour)
    }

    /// The grid's cell boundaries.
    pub fn grid(&self) -> MapGrid {
        MapGrid {
            x_edges: self.x.edges(),
            y_edges: Some(self.y.edges()),
        }
    }
}

/// What [`draw_heatmap`] drew: the cells' pixel mapping (hover), the grid, the colour scale
/// and the colour bar's own mapping (its y axis is the scale).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeatmapChart {
    /// The cells' pixel mapping.
    pub mapping: ChartMapping,
    /// The grid drawn.
    pub grid: MapGrid,
    /// The colour scale used.
    pub scale: ColourScale,
    /// The colour bar's mapping (its y axis is the scale).
    pub bar: ChartMapping,
}

/// A "×" of half-size `r` px centred at `at` (any coordinate).
macro_rules! cross {
    ($at:expr, $r:expr, $st:expr) => {{
        let (r, st) = ($r, $st);
        EmptyElement::at($at)
            + PathElement::new(vec![(-r, -r), (r, r)], st)
            + PathElement::new(vec![(-r, r), (r, -r)], st)
    }};
}

/// The preset's marker: a white disc with a black ring, radius `r` px.
macro_rules! preset_marker {
    ($at:expr, $r:expr, $line:expr) => {{
        let r: i32 = $r;
        EmptyElement::at($at)
            + Circle::new((0, 0), r as u32, WHITE.filled())
            + Circle::new((0, 0), r as u32, BLACK.stroke_width($line + 1))
    }};
}

/// The calibrated point's marker: a white five-pointed star with a black outline, outer
/// radius `r` px.
macro_rules! star_marker {
    ($at:expr, $r:expr, $line:expr) => {{
        let pts = star_points($r);
        let mut ring = pts.clone();
        ring.push(pts[0]);
        EmptyElement::at($at)
            + Polygon::new(pts, WHITE.filled())
            + PathElement::new(ring, BLACK.stroke_width($line))
    }};
}
pub(crate) use cross;

/// Vertices of a five-pointed star of outer radius `r` px, pointing up (backend y grows down).
pub(crate) fn star_points(r: i32) -> Vec<(i32, i32)> {
    let (outer, inner) = (r as f64, 0.45 * r as f64);
    (0..10)
        .map(|k| {
            let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
            let rad = if k % 2 == 0 { outer } else { inner };
            (
                (rad * a.cos()).round() as i32,
                (rad * a.sin()).round() as i32,
            )
        })
        .collect()
}

/// The entries of a map's or sweep's legend row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LegendEntry {
    Preset,
    Calibrated,
    Collision,
    NoValue(&'static str),
}

impl LegendEntry {
    fn text(self) -> &'static str {
        match self {
            LegendEntry::Preset => "paper preset",
            LegendEntry::Calibrated => "calibrated",
            LegendEntry::Collision => "collision in a run",
            LegendEntry::NoValue(label) => label,
        }
    }
}

/// One row of legend glyphs and texts, centred in `area`.
pub(crate) fn legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: &Metrics,
    style: &PlotStyle,
    entries: &[LegendEntry],
    size: i32,
) -> Result<(), PlotError> {
    let font = style.text(m.font * 0.85);
    let (w, h) = area.dim_in_pixel();
    let glyph = 2 * size + 4;
    let gap = (m.font * 1.2) as i32;
    let mut widths = Vec::new();
    for e in entries {
        let (tw, _) = area.estimate_text_size(e.text(), &font)?;
        widths.push(glyph + 4 + tw as i32);
    }
    let total: i32 = widths.iter().sum::<i32>() + gap * (entries.len() as i32 - 1);
    let mut x = ((w as i32 - total) / 2).max(0);
    let y = h as i32 / 2;
    for (e, wd) in entries.iter().zip(&widths) {
        let c = (x + size + 2, y);
        match e {
            LegendEntry::Preset => area.draw(&preset_marker!(c, size, m.line))?,
            LegendEntry::Calibrated => area.draw(&star_marker!(c, size + 2, m.line))?,
            LegendEntry::Collision => {
                let st = ShapeStyle::from(&COLLISION_COLOUR).stroke_width(m.line + 1);
                area.draw(&cross!(c, size, st))?
            }
            LegendEntry::NoValue(_) => {
                area.draw(&Rectangle::new(
                    [(c.0 - size, c.1 - size), (c.0 + size, c.1 + size)],
                    NO_VALUE_COLOUR.filled(),
                ))?;
                area.draw(&PathElement::new(
                    vec![(c.0 - size, c.1 + size), (c.0 + size, c.1 - size)],
                    WHITE.stroke_width(m.line),
                ))?
            }
        }
        area.draw(&Text::new(
            e.text(),
            (x + glyph + 4, y),
            font.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        x += wd + gap;
    }
    Ok(())
}

/// The colour bar: the scale from `min` (bottom) to `max` (top), its axis at the right named
/// by the quantity and unit. Returns the bar's mapping (y: the scale's values).
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: &Metrics,
    style: &PlotStyle,
    scale: &ColourScale,
    plot: &HeatmapPlot<'_>,
) -> Result<ChartMapping, PlotError> {
    let desc = if plot.unit.is_empty() {
        plot.quantity.to_string()
    } else {
        format!("{} ({})", plot.quantity, plot.unit)
    };
    titled_colour_bar(area, m, style, scale, &desc)
}

/// The colour bar of `scale` titled `desc` (the speed field's too).
pub(crate) fn titled_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: &Metrics,
    style: &PlotStyle,
    scale: &ColourScale,
    desc: &str,
) -> Result<ChartMapping, PlotError> {
    let mut b = rows_builder(area, m);
    b.margin_left((m.font * 0.5) as u32)
        .margin_right((m.font * 0.2) as u32)
        .right_y_label_area_size((m.font * 5.0) as u32);
    let (lo, hi) = (scale.min, scale.max);
    if scale.log {
        let mut chart = b.build_cartesian_2d(0.0..1.0, (lo..hi).log_scale())?;
        fill_bar(&mut chart, m, style, scale, desc, &log_tick_format)
    } else {
        let mut chart = b.build_cartesian_2d(0.0..1.0, lo..hi)?;
        let f = tick_format(hi - lo);
        fill_bar(&mut chart, m, style, scale, desc, &f)
    }
}

fn fill_bar<DB, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    m: &Metrics,
    style: &PlotStyle,
    scale: &ColourScale,
    desc: &str,
    y_fmt: &dyn Fn(&f64) -> String,
) -> Result<ChartMapping, PlotError>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let bar = ChartMapping::of(
        chart,
        (0.0, 1.0, false),
        (scale.min, scale.max, scale.log),
        ("", ""),
    );
    let (_, t, r, b) = bar.plot_rect();
    let area = chart.plotting_area().strip_coord_spec();
    let (bx, by) = area.get_base_pixel();
    for py in t..=b {
        let v = bar.y.to_value(py).unwrap_or(scale.min);
        area.draw(&Rectangle::new(
            [(0, py - by), (r - bx + 1, py - by + 1)],
            scale.colour(v).filled(),
        ))?;
    }
    chart
        .configure_mesh()
        .disable_x_axis()
        .disable_x_mesh()
        .disable_y_mesh()
        .y_labels(((m.h as f64 / (m.font * 3.0)) as usize).clamp(3, 10))
        .y_label_formatter(y_fmt)
        .label_style(style.text(m.font * 0.9))
        .axis_desc_style(style.text(m.font))
        .y_desc(desc)
        .axis_style(RGBColor(60, 60, 60))
        .draw()?;
    Ok(bar)
}

/// Draws the map: cells (white lines between them), collisions crossed, the markers, the axes
/// named by the parameters, the colour bar at the right labelled with the quantity and its
/// unit, and under the axes a legend row for whatever of preset, calibrated point, collisions
/// and cells without value is on the map.
pub fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &HeatmapPlot<'_>,
    style: &PlotStyle,
) -> Result<HeatmapChart, PlotError> {
    let dim = check_area(PLOT, area)?;
    plot.validate()?;
    let scale = plot.scale();
    let grid = plot.grid();
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let (nx, ny) = (plot.x.values.len(), plot.y.values.len());
    let n = nx * ny;
    let any_nan = (0..n).any(|i| plot.computed(i) && plot.values[i].is_nan());
    let any_collision = plot
        .collided
        .is_some_and(|c| (0..n).any(|i| c[i] && plot.computed(i)));
    let mut entries: Vec<LegendEntry> = Vec::new();
    if plot.preset.is_some() {
        entries.push(LegendEntry::Preset);
    }
    if plot.calibrated.is_some() {
        entries.push(LegendEntry::Calibrated);
    }
    if any_collision {
        entries.push(LegendEntry::Collision);
    }
    if any_nan {
        entries.push(LegendEntry::NoValue(plot.empty_label));
    }
    let (w, h) = inner.dim_in_pixel();
    let legend_h = if entries.is_empty() {
        0
    } else {
        (m.font * 1.8) as u32
    };
    let (plot_area, legend_area) = inner.split_vertically(h - legend_h);
    let bar_w = ((m.font * 7.0) as u32).min(w / 3);
    let (main, bar_area) = plot_area.split_horizontally(w - bar_w);

    let (xe, ye) = (&grid.x_edges, grid.y_edges.as_deref().unwrap_or(&[]));
    let xr = (xe[0], xe[nx]);
    let yr = (ye[0], ye[ny]);
    let (mw, mh) = main.dim_in_pixel();
    let x_ticks = grid_ticks(plot.x.values, (mw as f64 / (m.font * 5.0)) as usize);
    let y_ticks = grid_ticks(plot.y.values, (mh as f64 / (m.font * 2.5)) as usize);
    let mut chart = builder(&main, &m)
        .build_cartesian_2d(GridCoord::new(xr, x_ticks), GridCoord::new(yr, y_ticks))?;
    let x_fmt = tick_format(10.0 * min_step(plot.x.values, xr));
    let y_fmt = tick_format(10.0 * min_step(plot.y.values, yr));
    draw_mesh(
        &mut chart,
        &m,
        style,
        &plot.x.description(),
        &plot.y.description(),
        &x_fmt,
        &y_fmt,
    )?;
    let mapping = ChartMapping::of(
        &chart,
        (xr.0, xr.1, false),
        (yr.0, yr.1, false),
        (plot.x.unit, plot.y.unit),
    );

    // cells, then white lines between them, then crosses and markers on top
    let cells = (0..n).filter(|&i| plot.computed(i)).map(|i| {
        let (ix, iy) = (i % nx, i / nx);
        let v = plot.values[i];
        let c = if v.is_nan() {
            NO_VALUE_COLOUR
        } else {
            scale.colour(v)
        };
        Rectangle::new([(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], c.filled())
    });
    chart.draw_series(cells)?;
    let sep = ShapeStyle::from(&style.background).stroke_width(1);
    chart
        .draw_series((1..nx).map(|i| PathElement::new(vec![(xe[i], yr.0), (xe[i], yr.1)], sep)))?;
    chart
        .draw_series((1..ny).map(|j| PathElement::new(vec![(xr.0, ye[j]), (xr.1, ye[j])], sep)))?;
    let cell_px = |ix: usize, iy: usize| {
        let (x0, y0) = mapping.to_pixel((xe[ix], ye[iy]));
        let (x1, y1) = mapping.to_pixel((xe[ix + 1], ye[iy + 1]));
        ((x1 - x0).abs().min((y1 - y0).abs()) as f64).max(4.0)
    };
    let slash = ShapeStyle::from(&WHITE).stroke_width(m.line);
    let nan_cells = (0..n).filter(|&i| plot.computed(i) && plot.values[i].is_nan());
    chart.draw_series(nan_cells.map(|i| {
        let (ix, iy) = (i % nx, i / nx);
        PathElement::new(vec![(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], slash)
    }))?;
    if let Some(col) = plot.collided {
        let st = ShapeStyle::from(&COLLISION_COLOUR).stroke_width(m.line + 1);
        for i in (0..n).filter(|&i| col[i] && plot.computed(i)) {
            let (ix, iy) = (i % nx, i / nx);
            let r = (cell_px(ix, iy) * 0.3).min(m.font) as i32;
            let at = (plot.x.values[ix], plot.y.values[iy]);
            chart.draw_series(std::iter::once(cross!(at, r, st)))?;
        }
    }
    let size = (m.font * 0.55).max(5.0) as i32;
    if let Some(p) = plot.preset {
        if mapping.to_data(mapping.to_pixel(p)).is_some() {
            chart.draw_series(std::iter::once(preset_marker!(p, size, m.line)))?;
        }
    }
    if let Some(p) = plot.calibrated {
        if mapping.to_data(mapping.to_pixel(p)).is_some() {
            chart.draw_series(std::iter::once(star_marker!(p, size + 2, m.line)))?;
        }
    }

    let bar = colour_bar(&bar_area, &m, style, &scale, plot)?;
    if !entries.is_empty() {
        legend_row(&legend_area, &m, style, &entries, size)?;
    }
    Ok(HeatmapChart {
        mapping,
        grid,
        scale,
        bar,
    })
}
