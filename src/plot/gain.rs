//! |H(jω)| of the linearised car-following model against ω on a log axis (Section 3): the
//! platoon is string-stable where the curve stays at or under the line |H| = 1; ‖H‖∞ is marked.

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{
    builder, check_area, check_finite, check_len, check_range, clip_polyline, decade_range,
    draw_legend, draw_mesh, extent, frame, input_err, legend_line, log_tick_format, merge,
    nice_range, thin_to_pixels, tick_format, ChartMapping, LegendCorner, PlotError, PlotStyle,
    Ranges,
};

const PLOT: &str = "gain plot";

/// |H(jω)| sampled on a frequency grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSeries<'a> {
    /// Legend text, e.g. "OVM at 38 km/h".
    pub label: &'a str,
    /// Angular frequencies, rad/s, all > 0.
    pub omega: &'a [f64],
    /// |H(jω)| at each ω (≥ 0).
    pub gain: &'a [f64],
    /// (ω, ‖H‖∞) to mark; `None`: the largest gain on the grid.
    pub peak: Option<(f64, f64)>,
    /// `None`: the style's palette colour for the series' index.
    pub colour: Option<RGBColor>,
}

impl<'a> GainSeries<'a> {
    pub fn new(label: &'a str, omega: &'a [f64], gain: &'a [f64]) -> Self {
        GainSeries {
            label,
            omega,
            gain,
            peak: None,
            colour: None,
        }
    }

    /// The marked peak: the given one, or the grid's largest gain.
    pub fn peak(&self) -> (f64, f64) {
        self.peak.unwrap_or_else(|| {
            let mut best = (self.omega[0], self.gain[0]);
            for (&w, &g) in self.omega.iter().zip(self.gain) {
                if g > best.1 {
                    best = (w, g);
                }
            }
            best
        })
    }
}

/// Input of [`draw_gain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainPlot<'a> {
    pub title: Option<&'a str>,
    pub series: &'a [GainSeries<'a>],
    /// Fixed ω axis, rad/s (min > 0); `None`: whole decades around the data.
    pub omega_range: Option<(f64, f64)>,
    /// Fixed |H| axis; `None`: from 0 to above the largest peak and 1.
    pub gain_range: Option<(f64, f64)>,
}

impl<'a> GainPlot<'a> {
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
            check_finite(PLOT, &format!("{name} omega"), s.omega)?;
            check_len(
                PLOT,
                &format!("{name} gain"),
                s.gain.len(),
                "omega",
                s.omega.len(),
            )?;
            check_finite(PLOT, &format!("{name} gain"), s.gain)?;
            if let Some(j) = s.omega.iter().position(|&w| w <= 0.0) {
                return Err(input_err(
                    PLOT,
                    format!(
                        "{name} omega[{j}] is {} (a log axis needs ω > 0)",
                        s.omega[j]
                    ),
                ));
            }
            if let Some(j) = s.gain.iter().position(|&g| g < 0.0) {
                return Err(input_err(
                    PLOT,
                    format!("{name} gain[{j}] is {} (|H| is never negative)", s.gain[j]),
                ));
            }
            if let Some((w, g)) = s.peak {
                if !(w.is_finite() && w > 0.0 && g.is_finite() && g >= 0.0) {
                    return Err(input_err(
                        PLOT,
                        format!("{name} peak (ω {w}, |H| {g}) needs ω > 0 and |H| ≥ 0"),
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
            ws = merge(ws, extent(s.omega));
            gs = merge(gs, extent(s.gain));
            let p = s.peak();
            gs = merge(gs, Some((p.1, p.1)));
        }
        let x = self
            .omega_range
            .unwrap_or_else(|| decade_range(ws.unwrap_or((0.01, 10.0))));
        let y = self.gain_range.unwrap_or_else(|| {
            let top = gs.map_or(1.0, |g| g.1);
            nice_range((0.0, top * 1.12))
        });
        Ok(Ranges { x, y })
    }
}

/// Draws |H(jω)| (y) against ω (x, rad/s, log scale), the line |H| = 1 (dashed), and for each
/// series a marker and label at ‖H‖∞ with the ω where it peaks.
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
        let pts = s.omega.iter().copied().zip(s.gain.iter().copied());
        chart
            .draw_series(
                clip_polyline(pts, r.x, r.y)
                    .into_iter()
                    .map(|p| PathElement::new(thin_to_pixels(p, &map), st)),
            )?
            .label(s.label)
            .legend(move |c| legend_line(c, len, st));
    }

    // peaks on top, labels kept inside the frame and stacked when there are several
    let (left, top, right, _) = map.plot_rect();
    let line_h = (m.font * 1.25) as i32;
    for (i, s) in plot.series.iter().enumerate() {
        let c = s.colour.unwrap_or_else(|| style.series_colour(i));
        let (w, g) = s.peak();
        if !(w >= r.x.0 && w <= r.x.1 && g >= r.y.0 && g <= r.y.1) {
            continue;
        }
        chart.draw_series(std::iter::once(Circle::new(
            (w, g),
            m.marker + 2,
            c.filled(),
        )))?;
        let text = format!("‖H‖∞ = {g:.4} at ω = {}", fmt_sig(w));
        let (px, py) = map.to_pixel((w, g));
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
    draw_legend(&mut chart, &m, style, LegendCorner::UpperRight)?;
    Ok(map)
}

/// ω with 3 significant digits and its unit.
fn fmt_sig(w: f64) -> String {
    let d = (2.0 - w.abs().log10().floor()).clamp(0.0, 8.0) as usize;
    format!("{:.*} rad/s", d, w)
}
