//! |H(jω)| of the linearised car-following model against ω on a log axis (Section 3): the
//! platoon is string-stable where the curve stays at or under the line |H| = 1; ‖H‖∞ is marked.

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{check_area, check_range, input_err, LegendCorner, PlotError, PlotStyle};
use super::frame::{
    builder, draw_legend, draw_mesh, frame, legend_line, log_tick_format, pick_corner, tick_format,
};
use super::mapping::{
    clip_polyline, decade_range, extent, merge, nice_range, thin_to_pixels, ChartMapping, Ranges,
};

const PLOT: &str = "gain plot";

/// |H(jω)| sampled on a frequency grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSeries<'a> {
    /// Legend text, e.g. "OVM at 38 km/h".
    pub label: &'a str,
    /// (ω rad/s, |H(jω)|) pairs, ω > 0, |H| ≥ 0 — `analysis::Stability::grid`.
    pub points: &'a [(f64, f64)],
    /// (ω, ‖H‖∞) to mark, e.g. `(stability.omega, stability.hinf)`; ω = 0 means the supremum
    /// is H(0) = 1 (string stable) and is marked at the axis' left end. `None`: the grid's
    /// largest gain.
    pub peak: Option<(f64, f64)>,
    /// `None`: the style's palette colour for the series' index.
    pub colour: Option<RGBColor>,
}

impl<'a> GainSeries<'a> {
    /// A series with the grid's largest gain as its peak and the palette colour.
    pub fn new(label: &'a str, points: &'a [(f64, f64)]) -> Self {
        GainSeries {
            label,
            points,
            peak: None,
            colour: None,
        }
    }

    /// The marked peak: the given one, or the grid's largest gain.
    pub fn peak(&self) -> (f64, f64) {
        self.peak.unwrap_or_else(|| {
            self.points
                .iter()
                .copied()
                .fold(
                    (f64::NAN, f64::NEG_INFINITY),
                    |b, p| if p.1 > b.1 { p } else { b },
                )
        })
    }
}

/// Input of [`draw_gain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The |H(jω)| curves, one per model.
    pub series: &'a [GainSeries<'a>],
    /// Fixed ω axis, rad/s (min > 0); `None`: whole decades around the data.
    pub omega_range: Option<(f64, f64)>,
    /// Fixed |H| axis; `None`: from 0 to above the largest peak and 1.
    pub gain_range: Option<(f64, f64)>,
}

impl<'a> GainPlot<'a> {
    /// A plot of these series with every option at its default.
    pub fn new(series: &'a [GainSeries<'a>]) -> Self {
        GainPlot {
            title: None,
            series,
            omega_range: None,
            gain_range: None,
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        if self.series.is_empty() {
            return Err(input_err(PLOT, "no series to draw"));
        }
        for (i, s) in self.series.iter().enumerate() {
            let name = format!("series {i} ('{}')", s.label);
            if s.points.is_empty() {
                return Err(input_err(PLOT, format!("{name} has no points")));
            }
            for (j, &(w, g)) in s.points.iter().enumerate() {
                if !(w.is_finite() && w > 0.0 && g.is_finite() && g >= 0.0) {
                    return Err(input_err(
                        PLOT,
                        format!(
                            "{name} point {j} (ω {w}, |H| {g}) needs a finite ω > 0 (log axis) \
                             and a finite |H| ≥ 0"
                        ),
                    ));
                }
            }
            if let Some((w, g)) = s.peak {
                if !(w.is_finite() && w >= 0.0 && g.is_finite() && g >= 0.0) {
                    return Err(input_err(
                        PLOT,
                        format!("{name} peak (ω {w}, |H| {g}) needs finite ω ≥ 0 and |H| ≥ 0"),
                    ));
                }
            }
        }
        check_range(PLOT, "omega_range", self.omega_range, true)?;
        check_range(PLOT, "gain_range", self.gain_range, false)
    }

    /// Axis ranges (ω rad/s, |H|) used when none are fixed.
    pub fn auto_ranges(&self) -> Result<Ranges, PlotError> {
        self.validate()?;
        let (mut ws, mut gs) = (None, Some((0.0, 1.0)));
        for s in self.series {
            let w: Vec<f64> = s.points.iter().map(|p| p.0).collect();
            let g: Vec<f64> = s.points.iter().map(|p| p.1).collect();
            ws = merge(ws, extent(w.iter()));
            gs = merge(gs, extent(g.iter()));
            let p = s.peak();
            gs = merge(gs, Some((p.1, p.1)));
        }
        let x = self
            .omega_range
            .unwrap_or_else(|| decade_range(ws.unwrap_or((0.01, 10.0))));
        let y = self.gain_range.unwrap_or_else(|| {
            // headroom above the peaks for the legend
            let top = gs.map_or(1.0, |g| g.1);
            nice_range((0.0, top * 1.3))
        });
        Ok(Ranges { x, y })
    }
}

/// Draws |H(jω)| (y) against ω (x, rad/s, log scale), the line |H| = 1 (dashed), and for each
/// series a marker with its value at ‖H‖∞; the legend gives ‖H‖∞ and the ω where it peaks.
pub fn draw_gain<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &GainPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    let r = plot.auto_ranges()?;
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let mut chart =
        builder(&inner, &m).build_cartesian_2d((r.x.0..r.x.1).log_scale(), r.y.0..r.y.1)?;
    let y_fmt = tick_format(r.y.1 - r.y.0);
    draw_mesh(
        &mut chart,
        &m,
        style,
        "Angular frequency ω (rad/s)",
        "|H(jω)|",
        &log_tick_format,
        &y_fmt,
    )?;
    let map = ChartMapping::of(
        &chart,
        (r.x.0, r.x.1, true),
        (r.y.0, r.y.1, false),
        ("rad/s", ""),
    );
    let len = (m.font * 1.6) as i32;

    // |H| = 1: above it a disturbance grows from car to car
    if r.y.0 <= 1.0 && r.y.1 >= 1.0 {
        let st = ShapeStyle::from(&RGBColor(80, 80, 80)).stroke_width(m.line);
        let dash = (m.font * 0.5) as u32;
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(r.x.0, 1.0), (r.x.1, 1.0)],
                dash,
                dash,
                st,
            )))?
            .label("|H| = 1")
            .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + len, y)], 4, 3, st));
    }

    for (i, s) in plot.series.iter().enumerate() {
        let c = s.colour.unwrap_or_else(|| style.series_colour(i));
        let st = ShapeStyle::from(&c).stroke_width(m.line + 1);
        let pts = s.points.iter().copied();
        chart
            .draw_series(
                clip_polyline(pts, r.x, r.y)
                    .into_iter()
                    .map(|p| PathElement::new(thin_to_pixels(p, &map), st)),
            )?
            .label(legend_text(s))
            .legend(move |c| legend_line(c, len, st));
    }

    // peaks on top with their value (the legend says where); labels kept inside the frame
    let (left, top, right, _) = map.plot_rect();
    let line_h = (m.font * 1.25) as i32;
    for (i, s) in plot.series.iter().enumerate() {
        let c = s.colour.unwrap_or_else(|| style.series_colour(i));
        let (w, g) = s.peak();
        // ω = 0: the supremum is H(0), marked at the left end of the axis
        let at = if w == 0.0 { r.x.0 } else { w };
        if !(at >= r.x.0 && at <= r.x.1 && g >= r.y.0 && g <= r.y.1) {
            continue;
        }
        chart.draw_series(std::iter::once(Circle::new(
            (at, g),
            m.marker + 2,
            c.filled(),
        )))?;
        let text = format!("{g:.3}");
        let (px, py) = map.to_pixel((at, g));
        let font = style.text(m.font * 0.85).color(&c);
        let (tw, _) = inner.estimate_text_size(&text, &font)?;
        let gap = m.marker as i32 + 5;
        let right_side = px + gap + tw as i32 <= right;
        let (tx, h) = if right_side {
            (px + gap, HPos::Left)
        } else {
            ((px - gap).max(left + tw as i32), HPos::Right)
        };
        let ty = (py - gap - i as i32 * line_h).max(top + line_h);
        inner.draw(&Text::new(
            text,
            (tx - inner.get_base_pixel().0, ty - inner.get_base_pixel().1),
            font.pos(Pos::new(h, VPos::Bottom)),
        ))?;
    }
    let mut longest = plot
        .series
        .iter()
        .map(|s| legend_text(s).chars().count())
        .max()
        .unwrap_or(0);
    longest = longest.max(7);
    // the curves, and the peak markers as heavy obstacles
    let mut lines: Vec<(Vec<(f64, f64)>, usize)> =
        plot.series.iter().map(|s| (s.points.to_vec(), 1)).collect();
    lines.extend(plot.series.iter().map(|s| {
        let (w, g) = s.peak();
        (vec![(if w == 0.0 { r.x.0 } else { w }, g)], 100)
    }));
    let entries = plot.series.len() + usize::from(r.y.0 <= 1.0 && r.y.1 >= 1.0);
    let corner = pick_corner(
        style,
        &m,
        &map,
        entries,
        longest,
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

/// "label (‖H‖∞ 1.058 at 0.149 rad/s)"; "(‖H‖∞ 1 at ω → 0)" for a string-stable model.
fn legend_text(s: &GainSeries<'_>) -> String {
    let (w, g) = s.peak();
    if w == 0.0 {
        format!("{} (‖H‖∞ {g:.3} at ω → 0)", s.label)
    } else {
        format!("{} (‖H‖∞ {g:.3} at {})", s.label, fmt_sig(w))
    }
}

/// ω with 3 significant digits and its unit.
fn fmt_sig(w: f64) -> String {
    let d = (2.0 - w.abs().log10().floor()).clamp(0.0, 8.0) as usize;
    format!("{:.*} rad/s", d, w)
}
