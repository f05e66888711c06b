//! A 1D parameter sweep: a quantity (the RMSE of the std curve, …) against one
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
        if marks.is_empty() {
            return Ok(());
        }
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
    // more values than pixel columns: the band, line and crosses at the plot's resolution, and
    // no dots (they would merge into the line)
    let dense = runs.iter().map(Vec::len).sum::<usize>() > plot_width(&map);
    let columns: Vec<Vec<Column>> = runs
        .iter()
        .map(|r| {
            if dense {
                pixel_columns(r, plot, &map)
            } else {
                r.iter().map(|&i| Column::one(i, plot)).collect()
            }
        })
        .collect();
    if dense {
        runs = columns
            .iter()
            .map(|c| c.iter().flat_map(|c| c.line.iter().copied()).collect())
            .collect();
    }
    if plot.sd.is_some() {
        for c in &columns {
            // a column's edge from its first x to its last (one point for one value)
            let edge = |(a, b): (f64, f64), y: f64| {
                std::iter::once((a, y)).chain((b != a).then_some((b, y)))
            };
            let mut poly: Vec<(f64, f64)> = c.iter().flat_map(|c| edge(c.x, c.upper)).collect();
            poly.extend(
                c.iter()
                    .rev()
                    .flat_map(|c| edge((c.x.1, c.x.0), c.lower.max(yr.0))),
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
    if !dense {
        chart.draw_series(
            runs.iter()
                .flatten()
                .map(|&i| Circle::new((xs[i], plot.values[i]), m.marker + 1, colour.filled())),
        )?;
    }
    if let Some(col) = plot.collided {
        let cs = ShapeStyle::from(&COLLISION_COLOUR).stroke_width(m.line + 1);
        let r = (m.font * 0.45) as i32;
        let mut hit: Vec<usize> = (0..n).filter(|&i| col[i] && plot.shown(i)).collect();
        if dense {
            // one cross per pixel column
            let mut seen = std::collections::HashSet::new();
            hit.retain(|&i| seen.insert(map.x.to_pixel(xs[i])));
        }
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

/// Pixel columns of the plotting area.
fn plot_width(map: &ChartMapping) -> usize {
    (map.x.pixel_end - map.x.pixel_start).unsigned_abs() as usize + 1
}

/// The values of one pixel column of a run: its first and last x, the band's top and bottom
/// over them, and the values the line goes through (the first, lowest, highest and last, in
/// order).
#[derive(Debug, Clone, PartialEq)]
struct Column {
    x: (f64, f64),
    upper: f64,
    lower: f64,
    line: Vec<usize>,
}

impl Column {
    fn one(i: usize, plot: &SweepPlot<'_>) -> Column {
        let (v, sd) = (plot.values[i], plot.sd_at(i));
        Column {
            x: (plot.x.values[i], plot.x.values[i]),
            upper: v + sd,
            lower: v - sd,
            line: vec![i],
        }
    }
}

/// Run `run` (indices of consecutive shown values) as pixel columns.
fn pixel_columns(run: &[usize], plot: &SweepPlot<'_>, map: &ChartMapping) -> Vec<Column> {
    let xs = plot.x.values;
    let v = plot.values;
    let mut out: Vec<Column> = Vec::new();
    let mut last_px = None;
    for &i in run {
        let px = map.x.to_pixel(xs[i]);
        let one = Column::one(i, plot);
        match out.last_mut() {
            Some(c) if last_px == Some(px) => {
                c.x.1 = xs[i];
                c.upper = c.upper.max(one.upper);
                c.lower = c.lower.min(one.lower);
                c.line.push(i);
            }
            _ => out.push(one),
        }
        last_px = Some(px);
    }
    for c in &mut out {
        let (first, last) = (c.line[0], c.line[c.line.len() - 1]);
        let by = |a: &&usize, b: &&usize| v[**a].total_cmp(&v[**b]);
        let (lo, hi) = (
            *c.line.iter().min_by(by).unwrap_or(&first),
            *c.line.iter().max_by(by).unwrap_or(&first),
        );
        let mut keep = vec![first, lo, hi, last];
        keep.sort_unstable();
        keep.dedup();
        c.line = keep;
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Draws `values` over as many x values into an SVG of 700 × 400 px.
    fn svg(values: &[f64], collided: &[bool]) -> (String, ChartMapping) {
        crate::plot::register_bundled_font().expect("font");
        let n = values.len();
        let xs: Vec<f64> = (0..n)
            .map(|i| 0.2 + 1.8 * i as f64 / (n - 1) as f64)
            .collect();
        let sd = vec![0.02; n];
        let mut p = SweepPlot::new(
            GridAxis {
                name: "t1",
                unit: "s",
                values: &xs,
            },
            values,
        );
        p.sd = Some(&sd);
        p.collided = Some(collided);
        let mut text = String::new();
        let map;
        {
            let root = SVGBackend::with_string(&mut text, (700, 400)).into_drawing_area();
            map = draw_sweep(&root, &p, &PlotStyle::default())
                .expect("drawn")
                .0;
            root.present().expect("present");
        }
        (text, map)
    }

    /// The points of the polylines of `svg` in the line's colour, but for the legend's (two
    /// points).
    fn line_points(svg: &str) -> Vec<(i32, i32)> {
        let (r, g, b) = PlotStyle::default().series_colour(0).rgb();
        let stroke = format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"");
        let mut out = Vec::new();
        for l in svg.lines() {
            if !(l.starts_with("<polyline") && l.contains(&stroke)) {
                continue;
            }
            let pts = l.split("points=\"").nth(1).unwrap_or("");
            let pts: Vec<(i32, i32)> = pts
                .split('"')
                .next()
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                .collect();
            if pts.len() > 2 {
                out.extend(pts);
            }
        }
        out
    }

    #[test]
    fn a_sweep_of_more_values_than_pixels_draws_at_the_plots_resolution() {
        let v = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| 0.5 + 0.3 * (i as f64 / 40.0).sin() + 0.01 * (i % 7) as f64)
                .collect()
        };
        // 30 values: a dot each, the line through all of them
        let (sparse, _) = svg(&v(30), &[false; 30]);
        assert_eq!(sparse.matches("<circle").count(), 30);
        assert_eq!(line_points(&sparse).len(), 30);
        // 10^4 values on a 700-px chart: no dots, at most 4 points per pixel column, and the line
        // still reaches the lowest and the highest value
        let n = 10_000;
        let values = v(n);
        let mut collided = vec![false; n];
        for i in (0..n).step_by(10) {
            collided[i] = true;
        }
        let (dense, map) = svg(&values, &collided);
        assert_eq!(dense.matches("<circle").count(), 0);
        let pts = line_points(&dense);
        let columns = (map.x.pixel_end - map.x.pixel_start + 1) as usize;
        assert!(
            pts.len() <= 4 * columns,
            "{} points for {columns} columns",
            pts.len()
        );
        let (lo, hi) = values
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let ys: Vec<i32> = pts.iter().map(|p| p.1).collect();
        assert_eq!(ys.iter().max(), Some(&map.y.to_pixel(lo)));
        assert_eq!(ys.iter().min(), Some(&map.y.to_pixel(hi)));
        // one collision cross per pixel column at most (a cross is two short lines; one more
        // in the legend)
        let red = format!(
            "stroke=\"#{:02X}{:02X}{:02X}\"",
            COLLISION_COLOUR.0, COLLISION_COLOUR.1, COLLISION_COLOUR.2
        );
        let crosses = dense.lines().filter(|l| l.contains(&red)).count() / 2;
        assert!(crosses > 50 && crosses <= columns + 1, "{crosses} crosses");
    }
}
