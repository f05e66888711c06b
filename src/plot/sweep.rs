//! A 1D parameter sweep (issue 8): a quantity (the RMSE of the std curve, …) against one
//! parameter, with its seed band (± the s.d. over seeds), the paper's preset and the calibrated
//! value marked, runs with collisions crossed.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::common::{
    check_area, check_finite, check_len, check_range, input_err, LegendCorner, PlotError, PlotStyle,
};
use super::frame::{draw_legend, frame, legend_line, linear_axes, pick_corner};
use super::heatmap::{cross, GridAxis, MapGrid, COLLISION_COLOUR, MAX_MAP_CELLS};
use super::mapping::{nice_range, ChartMapping};

const PLOT: &str = "sweep plot";

/// Input of [`draw_sweep`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The swept parameter.
    pub x: GridAxis<'a>,
    /// The quantity at each grid value, in `unit`; NaN: no value (a gap in the line).
    pub values: &'a [f64],
    /// Its s.d. over seeds (≥ 0): the band values ± sd.
    pub sd: Option<&'a [f64]>,
    /// Values not computed yet, left out; `None`: all are computed.
    pub pending: Option<&'a [bool]>,
    /// Values where a run collided, crossed in red.
    pub collided: Option<&'a [bool]>,
    /// The quantity, e.g. "RMSE".
    pub quantity: &'a str,
    /// Its unit, e.g. "m/s".
    pub unit: &'static str,
    /// Fixed quantity axis; `None`: from 0 to the top of the band.
    pub y_range: Option<(f64, f64)>,
    /// The paper's preset value, a dashed vertical line.
    pub preset: Option<f64>,
    /// The calibrated value, a solid vertical line.
    pub calibrated: Option<f64>,
}

impl<'a> SweepPlot<'a> {
    /// A sweep plot of these values with every option at its default.
    pub fn new(x: GridAxis<'a>, values: &'a [f64]) -> Self {
        SweepPlot {
            title: None,
            x,
            values,
            sd: None,
            pending: None,
            collided: None,
            quantity: "RMSE",
            unit: "m/s",
            y_range: None,
            preset: None,
            calibrated: None,
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        self.x.validate(PLOT, "x")?;
        let n = self.x.values.len();
        if n > MAX_MAP_CELLS {
            return Err(input_err(
                PLOT,
                format!("{n} values; a sweep plot draws at most {MAX_MAP_CELLS}"),
            ));
        }
        check_len(PLOT, "values", self.values.len(), "the grid", n)?;
        if let Some(i) = self.values.iter().position(|v| v.is_infinite()) {
            return Err(input_err(
                PLOT,
                format!("values[{i}] is {} (infinite)", self.values[i]),
            ));
        }
        if let Some(sd) = self.sd {
            check_len(PLOT, "sd", sd.len(), "the grid", n)?;
            if let Some(i) = sd.iter().position(|v| v.is_infinite() || *v < 0.0) {
                return Err(input_err(
                    PLOT,
                    format!("sd[{i}] is {} (must be finite and ≥ 0, or NaN)", sd[i]),
                ));
            }
        }
        if let Some(p) = self.pending {
            check_len(PLOT, "pending", p.len(), "the grid", n)?;
        }
        if let Some(c) = self.collided {
            check_len(PLOT, "collided", c.len(), "the grid", n)?;
        }
        check_range(PLOT, "y_range", self.y_range, false)?;
        let marks: Vec<f64> = self.preset.into_iter().chain(self.calibrated).collect();
        check_finite(PLOT, "preset/calibrated value", &marks)
    }

    fn shown(&self, i: usize) -> bool {
        !self.pending.is_some_and(|p| p[i]) && self.values[i].is_finite()
    }

    fn sd_at(&self, i: usize) -> f64 {
        self.sd
            .map_or(0.0, |s| if s[i].is_finite() { s[i] } else { 0.0 })
    }

    /// The x range: the grid's first to last value (a lone value ± 5 %).
    fn x_range(&self) -> (f64, f64) {
        let v = self.x.values;
        if v.len() == 1 {
            let e = self.x.edges();
            (e[0], e[1])
        } else {
            (v[0], v[v.len() - 1])
        }
    }
}

/// Draws the sweep: band, line with a dot per computed value, collisions crossed, preset
/// (dashed) and calibrated (solid) value as vertical lines; the legend in the emptiest corner.
/// Returns the mapping and the grid (hover: which value is under the mouse).
pub fn draw_sweep<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &SweepPlot<'_>,
    style: &PlotStyle,
) -> Result<(ChartMapping, MapGrid), PlotError> {
    let dim = check_area(PLOT, area)?;
    plot.validate()?;
    let n = plot.x.values.len();
    let xs = plot.x.values;
    let top = (0..n)
        .filter(|&i| plot.shown(i))
        .map(|i| plot.values[i] + plot.sd_at(i))
        .fold(0.0f64, f64::max);
    let yr = plot
        .y_range
        .unwrap_or_else(|| nice_range((0.0, if top > 0.0 { top * 1.08 } else { 1.0 })));
    let xr = plot.x_range();
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let y_desc = if plot.unit.is_empty() {
        plot.quantity.to_string()
    } else {
        format!("{} ({})", plot.quantity, plot.unit)
    };
    let desc = (plot.x.description(), y_desc);
    let units = (plot.x.unit, plot.unit);
    let (mut chart, map) = linear_axes(
        &inner,
        &m,
        style,
        (xr, yr),
        (&desc.0, &desc.1),
        units,
        |_| Ok(()),
    )?;
    let colour = style.series_colour(0);
    let len = (m.font * 1.6) as i32;
    let mut labels: Vec<String> = Vec::new();

    // runs of consecutive shown values: one band and one line each
    let mut runs: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        match runs.last_mut() {
            Some(r) if plot.shown(i) && r.last() == Some(&(i.wrapping_sub(1))) => r.push(i),
            _ if plot.shown(i) => runs.push(vec![i]),
            _ => {}
        }
    }
    if plot.sd.is_some() {
        for r in &runs {
            let mut poly: Vec<(f64, f64)> = r
                .iter()
                .map(|&i| (xs[i], plot.values[i] + plot.sd_at(i)))
                .collect();
            poly.extend(
                r.iter()
                    .rev()
                    .map(|&i| (xs[i], (plot.values[i] - plot.sd_at(i)).max(yr.0))),
            );
            chart.draw_series(std::iter::once(Polygon::new(
                poly,
                colour.mix(0.22).filled(),
            )))?;
        }
        let band = format!("{} ± s.d. over seeds", plot.quantity);
        chart
            .draw_series(std::iter::empty::<Polygon<(f64, f64)>>())?
            .label(band.clone())
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + len, y + 5)], colour.mix(0.3).filled())
            });
        labels.push(band);
    }
    let st = ShapeStyle::from(&colour).stroke_width(m.line + 1);
    let line_label = format!("{} (seed mean)", plot.quantity);
    chart
        .draw_series(runs.iter().map(|r| {
            PathElement::new(
                r.iter()
                    .map(|&i| (xs[i], plot.values[i]))
                    .collect::<Vec<_>>(),
                st,
            )
        }))?
        .label(line_label.clone())
        .legend(move |c| legend_line(c, len, st));
    labels.push(line_label);
    chart.draw_series(
        runs.iter()
            .flatten()
            .map(|&i| Circle::new((xs[i], plot.values[i]), m.marker + 1, colour.filled())),
    )?;
    if let Some(col) = plot.collided {
        let cs = ShapeStyle::from(&COLLISION_COLOUR).stroke_width(m.line + 1);
        let r = (m.font * 0.45) as i32;
        let hit: Vec<usize> = (0..n).filter(|&i| col[i] && plot.shown(i)).collect();
        if !hit.is_empty() {
            chart
                .draw_series(hit.iter().map(|&i| cross!((xs[i], plot.values[i]), r, cs)))?
                .label("collision in a run")
                .legend(move |(x, y)| cross!((x + len / 2, y), r, cs));
            labels.push("collision in a run".into());
        }
    }
    let dash = (m.font * 0.5) as u32;
    if let Some(p) = plot.preset.filter(|p| *p >= xr.0 && *p <= xr.1) {
        let ps = ShapeStyle::from(&BLACK).stroke_width(m.line + 1);
        let label = format!("paper preset ({} = {})", plot.x.name, short(p));
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(p, yr.0), (p, yr.1)],
                dash,
                dash,
                ps,
            )))?
            .label(label.clone())
            .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + len, y)], 4, 3, ps));
        labels.push(label);
    }
    if let Some(p) = plot.calibrated.filter(|p| *p >= xr.0 && *p <= xr.1) {
        let cs = ShapeStyle::from(&style.series_colour(1)).stroke_width(m.line + 1);
        let label = format!("calibrated ({} = {})", plot.x.name, short(p));
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(p, yr.0), (p, yr.1)],
                cs,
            )))?
            .label(label.clone())
            .legend(move |c| legend_line(c, len, cs));
        labels.push(label);
    }
    let lines: Vec<(Vec<(f64, f64)>, usize)> = runs
        .iter()
        .map(|r| (r.iter().map(|&i| (xs[i], plot.values[i])).collect(), 1))
        .collect();
    let corner = pick_corner(
        style,
        &m,
        &map,
        labels.len(),
        labels.iter().map(|l| l.chars().count()).max().unwrap_or(0),
        &lines,
        [
            LegendCorner::UpperRight,
            LegendCorner::UpperLeft,
            LegendCorner::LowerRight,
            LegendCorner::LowerLeft,
        ],
    );
    draw_legend(&mut chart, &m, style, corner)?;
    let grid = MapGrid {
        x_edges: plot.x.edges(),
        y_edges: None,
    };
    Ok((map, grid))
}

/// A value with 4 significant digits, for legend texts.
pub(crate) fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let d = (3.0 - v.abs().log10().floor()).clamp(0.0, 10.0) as usize;
    let s = format!("{v:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
