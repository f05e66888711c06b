//! A calibration's progress: the objective's best value so far and each generation's
//! spread against the number of evaluations ([`draw_convergence`]), and the best parameter set's
//! values over the same evaluations, each as its position between its bounds ([`draw_traces`]).

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{check_area, check_range, input_err, LegendCorner, PlotError, PlotStyle};
use super::frame::{
    builder, draw_legend, draw_mesh, frame, legend_line, linear_chart, log_tick_format,
    pick_corner, tick_format,
};
use super::mapping::{clip_polyline, decade_range, extent, nice_range, ChartMapping};
use super::sweep::short;

const PLOT: &str = "convergence plot";
const TRACES: &str = "parameter traces plot";

/// One generation of candidates: the evaluation count when it was told, and the least and
/// largest objective value among its candidates (finite ones).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationSpread {
    /// Evaluations so far when the generation was told.
    pub evaluations: f64,
    /// Least objective value of the generation.
    pub min: f64,
    /// Largest objective value of the generation.
    pub max: f64,
}

/// Input of [`draw_convergence`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergencePlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The objective, e.g. "RMSE".
    pub quantity: &'a str,
    /// Its unit, e.g. "m/s".
    pub unit: &'static str,
    /// (evaluations so far, best value so far), in order.
    pub best: &'a [(f64, f64)],
    /// Each generation's spread, drawn as a bar.
    pub generations: &'a [GenerationSpread],
    /// Fixed evaluation axis, e.g. `(0, budget)` so the plot does not rescale as it fills.
    pub x_range: Option<(f64, f64)>,
    /// Logarithmic objective axis; `None`: when every best value is > 0 and they span more than
    /// a factor 10.
    pub log_y: Option<bool>,
}

impl<'a> ConvergencePlot<'a> {
    /// A plot of these series with every option at its default.
    pub fn new(best: &'a [(f64, f64)], generations: &'a [GenerationSpread]) -> Self {
        ConvergencePlot {
            title: None,
            quantity: "RMSE",
            unit: "m/s",
            best,
            generations,
            x_range: None,
            log_y: None,
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        if self.best.is_empty() {
            return Err(input_err(PLOT, "no generation yet (best is empty)"));
        }
        for (i, &(e, v)) in self.best.iter().enumerate() {
            if !(e.is_finite() && e >= 0.0 && v.is_finite()) {
                return Err(input_err(
                    PLOT,
                    format!(
                        "best[{i}] ({e} evaluations, {v}) needs finite values, evaluations ≥ 0"
                    ),
                ));
            }
        }
        for (i, g) in self.generations.iter().enumerate() {
            if !(g.evaluations.is_finite() && g.min.is_finite() && g.max.is_finite())
                || g.min > g.max
            {
                return Err(input_err(
                    PLOT,
                    format!(
                        "generation {i} ({} evaluations, {} to {}) needs finite values with \
                         min ≤ max",
                        g.evaluations, g.min, g.max
                    ),
                ));
            }
        }
        check_range(PLOT, "x_range", self.x_range, false)
    }

    /// Objective axis: from the least best value to the first one, and the generations' tops
    /// up to 10× the first best (a collision's penalty would flatten the rest).
    fn y_range(&self, log: bool) -> (f64, f64) {
        let first = self.best[0].1;
        let (lo, hi) = extent(self.best.iter().map(|p| &p.1)).unwrap_or((0.0, 1.0));
        let cap = if first > 0.0 { 10.0 * first } else { hi };
        let spread_top = self
            .generations
            .iter()
            .map(|g| g.max.min(cap))
            .fold(hi, f64::max);
        if log {
            let low = self
                .generations
                .iter()
                .map(|g| g.min)
                .filter(|v| *v > 0.0)
                .fold(lo, f64::min);
            decade_range((low, spread_top))
        } else {
            nice_range((0.0f64.min(lo), spread_top * 1.05))
        }
    }
}

/// Draws the best value so far (a step line with a dot per generation) over each generation's
/// min–max bar, against evaluations.
pub fn draw_convergence<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &ConvergencePlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    plot.validate()?;
    let all_positive = plot.best.iter().all(|p| p.1 > 0.0);
    let (lo, hi) = extent(plot.best.iter().map(|p| &p.1)).unwrap_or((1.0, 1.0));
    let log = plot.log_y.unwrap_or(all_positive && hi / lo > 10.0) && all_positive;
    let xmax = plot.best.iter().map(|p| p.0).fold(1.0, f64::max);
    let xr = plot.x_range.unwrap_or_else(|| nice_range((0.0, xmax)));
    let yr = plot.y_range(log);
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let y_desc = if plot.unit.is_empty() {
        plot.quantity.to_string()
    } else {
        format!("{} ({})", plot.quantity, plot.unit)
    };
    let x_fmt = tick_format(xr.1 - xr.0);
    let b = builder(&inner, &m);
    // the same drawing on a linear or a log objective axis
    macro_rules! body {
        ($chart:expr, $y_fmt:expr) => {{
            let mut chart = $chart;
            draw_mesh(
                &mut chart,
                &m,
                style,
                "Evaluations",
                &y_desc,
                &x_fmt,
                $y_fmt,
            )?;
            let map = ChartMapping::of(
                &chart,
                (xr.0, xr.1, false),
                (yr.0, yr.1, log),
                ("", plot.unit),
            );
            let len = (m.font * 1.6) as i32;
            let spread = ShapeStyle::from(&style.series_colour(0).mix(0.35))
                .stroke_width((m.line * 3).max(3));
            if !plot.generations.is_empty() {
                chart
                    .draw_series(plot.generations.iter().map(|g| {
                        let top = g.max.min(yr.1);
                        let bottom = g.min.max(yr.0);
                        PathElement::new(
                            vec![(g.evaluations, bottom), (g.evaluations, top)],
                            spread,
                        )
                    }))?
                    .label("generation: least to largest")
                    .legend(move |c| legend_line(c, len, spread));
            }
            let best_st = ShapeStyle::from(&style.series_colour(1)).stroke_width(m.line + 1);
            let mut steps: Vec<(f64, f64)> = Vec::with_capacity(2 * plot.best.len());
            for (k, &(e, v)) in plot.best.iter().enumerate() {
                if k > 0 {
                    steps.push((e, plot.best[k - 1].1));
                }
                steps.push((e, v));
            }
            let last = plot.best[plot.best.len() - 1];
            let best_label = format!("best so far ({})", short(last.1));
            chart
                .draw_series(
                    clip_polyline(steps.iter().copied(), xr, yr)
                        .into_iter()
                        .map(|p| PathElement::new(p, best_st)),
                )?
                .label(best_label.clone())
                .legend(move |c| legend_line(c, len, best_st));
            let dot = style.series_colour(1);
            chart.draw_series(
                plot.best
                    .iter()
                    .filter(|p| p.1 >= yr.0 && p.1 <= yr.1 && p.0 >= xr.0 && p.0 <= xr.1)
                    .map(|&p| Circle::new(p, m.marker, dot.filled())),
            )?;
            let lines = vec![(steps, 1)];
            let corner = pick_corner(
                style,
                &m,
                &map,
                1 + usize::from(!plot.generations.is_empty()),
                best_label.chars().count().max(28),
                &lines,
                [
                    LegendCorner::UpperRight,
                    LegendCorner::LowerLeft,
                    LegendCorner::UpperLeft,
                    LegendCorner::LowerRight,
                ],
            );
            draw_legend(&mut chart, &m, style, corner)?;
            Ok(map)
        }};
    }
    let mut b = b;
    if log {
        body!(
            b.build_cartesian_2d(xr.0..xr.1, (yr.0..yr.1).log_scale())?,
            &log_tick_format
        )
    } else {
        let y_fmt = tick_format(yr.1 - yr.0);
        body!(b.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?, &y_fmt)
    }
}

/// One free parameter's value in the best set after each generation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamTrace<'a> {
    /// Parameter name.
    pub name: &'a str,
    /// Its unit.
    pub unit: &'static str,
    /// The search bounds (lo < hi).
    pub bounds: (f64, f64),
    /// One value per entry of [`TracesPlot::evaluations`].
    pub values: &'a [f64],
}

/// Input of [`draw_traces`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracesPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// Evaluation count after each generation.
    pub evaluations: &'a [f64],
    /// The free parameters' traces, one panel each.
    pub params: &'a [ParamTrace<'a>],
    /// Fixed evaluation axis; `None`: from the data.
    pub x_range: Option<(f64, f64)>,
}

impl TracesPlot<'_> {
    fn validate(&self) -> Result<(), PlotError> {
        if self.params.is_empty() || self.evaluations.is_empty() {
            return Err(input_err(TRACES, "no parameter or no generation to trace"));
        }
        if let Some(i) = self
            .evaluations
            .iter()
            .position(|e| !(e.is_finite() && *e >= 0.0))
        {
            return Err(input_err(
                TRACES,
                format!(
                    "evaluations[{i}] is {} (must be finite, ≥ 0)",
                    self.evaluations[i]
                ),
            ));
        }
        for p in self.params {
            let (lo, hi) = p.bounds;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(input_err(
                    TRACES,
                    format!("parameter '{}': bounds ({lo}, {hi}) need lo < hi", p.name),
                ));
            }
            if p.values.len() != self.evaluations.len() {
                return Err(input_err(
                    TRACES,
                    format!(
                        "parameter '{}' has {} values but there are {} generations",
                        p.name,
                        p.values.len(),
                        self.evaluations.len()
                    ),
                ));
            }
            if let Some(i) = p.values.iter().position(|v| !v.is_finite()) {
                return Err(input_err(
                    TRACES,
                    format!(
                        "parameter '{}': value {i} is {} (not finite)",
                        p.name, p.values[i]
                    ),
                ));
            }
        }
        check_range(TRACES, "x_range", self.x_range, false)
    }
}

/// Draws each parameter of the best set as its position between its bounds (0 % = lower
/// bound, 100 % = upper) against evaluations; the legend names each with its bounds and unit
/// and its latest value.
pub fn draw_traces<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &TracesPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(TRACES, area)?;
    plot.validate()?;
    let xmax = plot.evaluations.iter().copied().fold(1.0, f64::max);
    let xr = plot.x_range.unwrap_or_else(|| nice_range((0.0, xmax)));
    let yr = (0.0, 100.0);
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let mut chart = linear_chart(&inner, &m, xr, yr)?;
    let x_fmt = tick_format(xr.1 - xr.0);
    let y_fmt = tick_format(100.0);
    draw_mesh(
        &mut chart,
        &m,
        style,
        "Evaluations",
        "Position between bounds (%)",
        &x_fmt,
        &y_fmt,
    )?;
    let map = ChartMapping::of(&chart, (xr.0, xr.1, false), (yr.0, yr.1, false), ("", "%"));
    let len = (m.font * 1.6) as i32;
    let mut labels = Vec::new();
    let mut lines = Vec::new();
    for (k, p) in plot.params.iter().enumerate() {
        let (lo, hi) = p.bounds;
        let pts: Vec<(f64, f64)> = plot
            .evaluations
            .iter()
            .zip(p.values)
            .map(|(&e, &v)| (e, (100.0 * (v - lo) / (hi - lo)).clamp(0.0, 100.0)))
            .collect();
        let c = style.series_colour(k);
        let st = ShapeStyle::from(&c).stroke_width(m.line + 1);
        let unit = if p.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", p.unit)
        };
        let label = format!(
            "{} = {}{unit} (bounds {} – {}{unit})",
            p.name,
            short(p.values[p.values.len() - 1]),
            short(lo),
            short(hi)
        );
        chart
            .draw_series(
                clip_polyline(pts.iter().copied(), xr, yr)
                    .into_iter()
                    .map(|piece| PathElement::new(piece, st)),
            )?
            .label(label.clone())
            .legend(move |cc| legend_line(cc, len, st));
        chart.draw_series(
            pts.iter()
                .filter(|q| q.0 >= xr.0 && q.0 <= xr.1)
                .map(|&q| Circle::new(q, m.marker, c.filled())),
        )?;
        labels.push(label);
        lines.push((pts, 1));
    }
    let corner = pick_corner(
        style,
        &m,
        &map,
        labels.len(),
        labels.iter().map(|l| l.chars().count()).max().unwrap_or(0),
        &lines,
        [
            LegendCorner::UpperRight,
            LegendCorner::LowerRight,
            LegendCorner::UpperLeft,
            LegendCorner::LowerLeft,
        ],
    );
    draw_legend(&mut chart, &m, style, corner)?;
    Ok(map)
}
