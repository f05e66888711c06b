//! One free parameter's profile: the objective against the parameter across its
//! bounds ([`crate::calib::profile`]: each point the other parameters re-optimised, or a slice
//! through the best set), the interval where the profile stays within the threshold shaded, the
//! threshold's level (best + Δ) as a dashed line, the search bounds as dotted verticals and the
//! best set marked. The page draws one per free parameter, side by side (small multiples).

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::common::{check_area, input_err, LegendCorner, PlotError, PlotStyle};
use super::frame::{draw_legend, frame, legend_line, linear_axes, pick_corner};
use super::mapping::{clip_polyline, nice_range, ChartMapping};
use super::sweep::short;

const PLOT: &str = "profile plot";

/// Input of [`draw_profile`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The parameter's name.
    pub name: &'a str,
    /// Its unit ("" for a dimensionless one).
    pub unit: &'static str,
    /// The objective, e.g. "RMSE".
    pub quantity: &'a str,
    /// Its unit, e.g. "m/s".
    pub quantity_unit: &'static str,
    /// The profile's parameter values (increasing; fewer than asked while it runs).
    pub values: &'a [f64],
    /// The objective at each value (NaN: not scored, a gap).
    pub objective: &'a [f64],
    /// The search bounds (lo < hi).
    pub bounds: (f64, f64),
    /// The best set's value of the parameter and its objective.
    pub best: (f64, f64),
    /// The interval within the level (lo ≤ hi).
    pub interval: (f64, f64),
    /// The level: best + Δ.
    pub level: f64,
}

impl ProfilePlot<'_> {
    fn validate(&self) -> Result<(), PlotError> {
        let (lo, hi) = self.bounds;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(input_err(
                PLOT,
                format!("bounds ({lo}, {hi}) need finite lo < hi"),
            ));
        }
        if self.values.len() != self.objective.len() {
            return Err(input_err(
                PLOT,
                format!(
                    "{} values but {} objective values",
                    self.values.len(),
                    self.objective.len()
                ),
            ));
        }
        if let Some(i) = self.values.iter().position(|v| !v.is_finite()) {
            return Err(input_err(
                PLOT,
                format!("values[{i}] is {} (must be finite)", self.values[i]),
            ));
        }
        let (a, b) = self.interval;
        let marks = [self.best.0, self.best.1, a, b, self.level];
        if !marks.iter().all(|v| v.is_finite()) || a > b {
            return Err(input_err(
                PLOT,
                format!(
                    "best ({}, {}), interval ({a}, {b}) and level {} need finite values with lo ≤ hi",
                    self.best.0, self.best.1, self.level
                ),
            ));
        }
        Ok(())
    }

    /// The objective axis: from the least value to the largest, the level always shown;
    /// values past 10× the best (a refused candidate's penalty) clipped.
    fn y_range(&self) -> (f64, f64) {
        let finite = self.objective.iter().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite
            .chain([self.best.1, self.level])
            .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let cap = if self.best.1 > 0.0 {
            (10.0 * self.best.1).max(self.level)
        } else {
            hi
        };
        let hi = hi.min(cap);
        let pad = 0.08 * (hi - lo).max(1e-12);
        let bottom = if lo >= 0.0 {
            (lo - pad).max(0.0)
        } else {
            lo - pad
        };
        nice_range((bottom, hi + pad))
    }
}

/// Draws the profile: the interval shaded, the level dashed, the bounds dotted, the profile as a
/// line with a dot per point and the best set as a larger dot; the legend in the emptiest corner
/// when the chart is at least 32 characters wide.
pub fn draw_profile<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &ProfilePlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    plot.validate()?;
    let (lo, hi) = plot.bounds;
    let pad = 0.03 * (hi - lo);
    let xr = (lo - pad, hi + pad);
    let yr = plot.y_range();
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let x_desc = if plot.unit.is_empty() {
        plot.name.to_string()
    } else {
        format!("{} ({})", plot.name, plot.unit)
    };
    let y_desc = if plot.quantity_unit.is_empty() {
        plot.quantity.to_string()
    } else {
        format!("{} ({})", plot.quantity, plot.quantity_unit)
    };
    let colour = style.series_colour(0);
    let shade = colour.mix(0.16);
    let (a, b) = plot.interval;
    let (mut chart, map) = linear_axes(
        &inner,
        &m,
        style,
        (xr, yr),
        (&x_desc, &y_desc),
        (plot.unit, plot.quantity_unit),
        |c| {
            c.draw_series(std::iter::once(Rectangle::new(
                [(a.max(xr.0), yr.0), (b.min(xr.1), yr.1)],
                shade.filled(),
            )))?;
            Ok(())
        },
    )?;
    let len = (m.font * 1.6) as i32;
    let mut labels: Vec<String> = Vec::new();
    let interval = format!("interval {} to {}", short(a), short(b));
    chart
        .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
        .label(interval.clone())
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + len, y + 5)], shade.filled()));
    labels.push(interval);
    let dash = (m.font * 0.5) as u32;
    let level_st = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(m.line);
    let level = format!("threshold level {}", short(plot.level));
    chart
        .draw_series(std::iter::once(DashedPathElement::new(
            vec![(xr.0, plot.level), (xr.1, plot.level)],
            dash,
            dash,
            level_st,
        )))?
        .label(level.clone())
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + len, y)], 4, 3, level_st));
    labels.push(level);
    let bound_st = ShapeStyle::from(&BLACK).stroke_width(m.line);
    let dot = (m.font * 0.2).max(2.0) as u32;
    let bounds = format!("bounds {} and {}", short(lo), short(hi));
    chart
        .draw_series(
            [lo, hi].map(|x| {
                DashedPathElement::new(vec![(x, yr.0), (x, yr.1)], dot, 2 * dot, bound_st)
            }),
        )?
        .label(bounds.clone())
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + len, y)], 2, 4, bound_st));
    labels.push(bounds);
    let st = ShapeStyle::from(&colour).stroke_width(m.line + 1);
    let pts: Vec<(f64, f64)> = plot
        .values
        .iter()
        .copied()
        .zip(plot.objective.iter().copied())
        .collect();
    // runs of scored points: a NaN is a gap
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &p in &pts {
        if p.1.is_finite() {
            if let Some(r) = runs.last_mut() {
                r.push(p);
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    let line_label = "profile".to_string();
    chart
        .draw_series(
            runs.iter()
                .flat_map(|r| clip_polyline(r.iter().copied(), xr, yr))
                .map(|p| PathElement::new(p, st)),
        )?
        .label(line_label.clone())
        .legend(move |c| legend_line(c, len, st));
    labels.push(line_label);
    chart.draw_series(
        pts.iter()
            .filter(|p| p.1.is_finite() && p.1 >= yr.0 && p.1 <= yr.1)
            .map(|&p| Circle::new(p, m.marker, colour.filled())),
    )?;
    let best_colour = style.series_colour(1);
    let best = format!("best {} = {}", plot.name, short(plot.best.0));
    let r = m.marker + 3;
    chart
        .draw_series(std::iter::once(Circle::new(
            plot.best,
            r,
            best_colour.filled(),
        )))?
        .label(best.clone())
        .legend(move |(x, y)| Circle::new((x + len / 2, y), r, best_colour.filled()));
    labels.push(best);
    let lines: Vec<(Vec<(f64, f64)>, usize)> = runs.into_iter().map(|r| (r, 1)).collect();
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
    // a small multiple narrower than 32 characters has no room for the legend: the page's
    // caption says what the marks are
    if f64::from(dim.0) >= 32.0 * m.font {
        draw_legend(&mut chart, &m, style, corner)?;
    }
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn svg(plot: &ProfilePlot<'_>) -> Result<(String, ChartMapping), PlotError> {
        crate::plot::register_bundled_font().expect("font");
        let mut text = String::new();
        let map;
        {
            let root = SVGBackend::with_string(&mut text, (500, 360)).into_drawing_area();
            map = draw_profile(&root, plot, &PlotStyle::default())?;
            root.present().expect("present");
        }
        Ok((text, map))
    }

    fn parabola<'a>(values: &'a [f64], objective: &'a [f64]) -> ProfilePlot<'a> {
        ProfilePlot {
            title: Some("t1"),
            name: "t1",
            unit: "s",
            quantity: "RMSE",
            quantity_unit: "m/s",
            values,
            objective,
            bounds: (0.0, 10.0),
            best: (5.0, 0.0),
            interval: (4.0, 6.0),
            level: 1.0,
        }
    }

    #[test]
    fn a_profile_shows_its_axes_interval_level_and_bounds() {
        let values: Vec<f64> = (0..11).map(f64::from).collect();
        let objective: Vec<f64> = values.iter().map(|x| (x - 5.0) * (x - 5.0)).collect();
        let (text, map) = svg(&parabola(&values, &objective)).unwrap();
        for label in [
            "t1 (s)",
            "RMSE (m/s)",
            "interval 4 to 6",
            "threshold level 1",
        ] {
            assert!(text.contains(label), "{label} missing");
        }
        assert!(text.contains("bounds 0 and 10"));
        // a dot per point, the best's, and the best's in the legend
        assert_eq!(text.matches("<circle").count(), 11 + 2);
        // the level's line at its height: the mapping puts y = 1 inside the plot
        let (_, t, _, b) = map.plot_rect();
        let y = map.y.to_pixel(1.0);
        assert!(y > t && y < b, "{y} in {t}..{b}");
        // the interval is shaded from x = 4 to x = 6
        let (x4, x6) = (map.x.to_pixel(4.0), map.x.to_pixel(6.0));
        assert!(x6 - x4 > 50, "{x4} {x6}");
    }

    #[test]
    fn bad_input_is_refused_before_drawing() {
        let values = [0.0, 1.0];
        let objective = [1.0];
        let e = svg(&parabola(&values, &objective)).unwrap_err();
        assert!(e.to_string().contains("2 values but 1"), "{e}");
        let objective = [1.0, 2.0];
        let mut p = parabola(&values, &objective);
        p.bounds = (3.0, 3.0);
        assert!(svg(&p).unwrap_err().to_string().contains("bounds"));
        let mut p = parabola(&values, &objective);
        p.interval = (6.0, 4.0);
        assert!(svg(&p).unwrap_err().to_string().contains("interval"));
        // no point scored yet (a profile just started): the frame still draws
        let p = parabola(&[], &[]);
        assert!(svg(&p).is_ok());
    }
}
