//! A trajectory calibration's fit: each follower's measured and simulated
//! bumper-to-bumper gap against time over the fit window and the held-out check window, the
//! windows shaded and named ([`draw_gap_fit`]). Each window is simulated from its own start, as
//! it is scored, so the two simulated pieces are not joined.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{
    check_area, check_finite, check_len, input_err, LegendCorner, PlotError, PlotStyle,
};
use super::frame::{draw_legend, frame, legend_line, linear_axes, pick_corner};
use super::mapping::{clip_polyline, nice_range, thin_to_pixels, ChartMapping};

const PLOT: &str = "gap plot";

/// One follower on one window: gaps at `start + j·dt`, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapTrace<'a> {
    /// The measured gap, m.
    pub measured: &'a [f64],
    /// The simulated gap (same samples; a non-finite value breaks the line), m.
    pub simulated: &'a [f64],
}

/// One window: its first sample's time and step, s, and a trace per follower (in
/// [`GapFitPlot::labels`]' order).
#[derive(Debug, Clone, PartialEq)]
pub struct GapFitWindow<'a> {
    /// Time of the first sample, s.
    pub start: f64,
    /// Time between samples, s.
    pub dt: f64,
    /// One trace per follower.
    pub traces: Vec<GapTrace<'a>>,
}

impl GapFitWindow<'_> {
    fn end(&self) -> f64 {
        let n = self.traces.first().map_or(1, |t| t.measured.len());
        self.start + (n.max(1) - 1) as f64 * self.dt
    }

    fn validate(&self, what: &str, followers: usize) -> Result<(), PlotError> {
        if !(self.start.is_finite() && self.dt.is_finite() && self.dt > 0.0) {
            return Err(input_err(
                PLOT,
                format!(
                    "{what}: start {} s and step {} s must be finite, step > 0",
                    self.start, self.dt
                ),
            ));
        }
        check_len(
            PLOT,
            &format!("{what}.traces"),
            self.traces.len(),
            "labels",
            followers,
        )?;
        for (i, t) in self.traces.iter().enumerate() {
            check_finite(PLOT, &format!("{what}.traces[{i}].measured"), t.measured)?;
            check_len(
                PLOT,
                &format!("{what}.traces[{i}].simulated"),
                t.simulated.len(),
                "measured",
                t.measured.len(),
            )?;
            if t.measured.len() < 2 {
                return Err(input_err(
                    PLOT,
                    format!("{what}.traces[{i}] has fewer than 2 samples"),
                ));
            }
        }
        Ok(())
    }
}

/// Input of [`draw_gap_fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct GapFitPlot<'a> {
    /// Chart title.
    pub title: Option<&'a str>,
    /// One label per follower, e.g. "car 2".
    pub labels: Vec<String>,
    /// The fit window.
    pub fit: GapFitWindow<'a>,
    /// The held-out check window, if any.
    pub check: Option<GapFitWindow<'a>>,
}

/// Light fills of the fit and check windows.
const FIT_FILL: RGBColor = RGBColor(222, 235, 247);
const CHECK_FILL: RGBColor = RGBColor(253, 232, 214);
/// Measured gaps: dark grey, under the simulated ones.
const MEASURED: RGBColor = RGBColor(40, 40, 40);

/// Draws the measured gap (dark grey) and the simulated gap (a colour per follower) against
/// time, the fit window shaded blue and the check window orange, each named at its top.
pub fn draw_gap_fit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &GapFitPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    if plot.labels.is_empty() {
        return Err(input_err(PLOT, "no follower to show (labels is empty)"));
    }
    let n = plot.labels.len();
    plot.fit.validate("fit", n)?;
    if let Some(c) = &plot.check {
        c.validate("check", n)?;
    }
    let windows: Vec<(&GapFitWindow, &str, RGBColor)> =
        std::iter::once((&plot.fit, "fit window", FIT_FILL))
            .chain(plot.check.iter().map(|c| (c, "check window", CHECK_FILL)))
            .collect();
    let x0 = windows
        .iter()
        .map(|w| w.0.start)
        .fold(f64::INFINITY, f64::min);
    let x1 = windows
        .iter()
        .map(|w| w.0.end())
        .fold(f64::NEG_INFINITY, f64::max);
    let top = windows
        .iter()
        .flat_map(|w| w.0.traces.iter())
        .flat_map(|t| t.measured.iter().chain(t.simulated.iter()))
        .filter(|v| v.is_finite())
        .fold(1.0f64, |a, &b| a.max(b));
    let xr = (x0, x1);
    // Headroom for the window names above the data.
    let yr = nice_range((0.0, top * 1.12));
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let desc = ("Time (s)", "Gap, bumper to bumper (m)");
    let (mut chart, map) = linear_axes(&inner, &m, style, (xr, yr), desc, ("s", "m"), |c| {
        // The windows' fills go under the grid.
        for (w, _, fill) in &windows {
            c.draw_series(std::iter::once(Rectangle::new(
                [(w.start, yr.0), (w.end(), yr.1)],
                fill.filled(),
            )))?;
        }
        Ok(())
    })?;
    let text = style.text(m.font * 0.85);
    for (w, name, _) in &windows {
        // the window's name just inside its top-left corner
        let off = ((m.font * 0.4) as i32, (m.font * 0.3) as i32);
        chart.draw_series(std::iter::once(
            EmptyElement::at((w.start, yr.1)) + Text::new(name.to_string(), off, text.clone()),
        ))?;
    }
    let len = (m.font * 1.6) as i32;
    let measured_st = ShapeStyle::from(&MEASURED).stroke_width(m.line);
    let mut lines = Vec::new();
    let series = |w: &GapFitWindow, s: &[f64]| -> Vec<Vec<(f64, f64)>> {
        // Non-finite simulated values (a run that blew up) break the line.
        let mut pieces = Vec::new();
        let mut cur = Vec::new();
        for (j, &v) in s.iter().enumerate() {
            if v.is_finite() {
                cur.push((w.start + j as f64 * w.dt, v));
            } else if !cur.is_empty() {
                pieces.push(std::mem::take(&mut cur));
            }
        }
        pieces.push(cur);
        pieces
            .into_iter()
            .flat_map(|p| clip_polyline(p, xr, yr))
            .map(|p| thin_to_pixels(p, &map))
            .collect()
    };
    for i in 0..n {
        let first = i == 0;
        let pieces: Vec<_> = windows
            .iter()
            .flat_map(|(w, _, _)| series(w, w.traces[i].measured))
            .collect();
        let s = chart.draw_series(
            pieces
                .iter()
                .map(|p| PathElement::new(p.clone(), measured_st)),
        )?;
        if first {
            let label = if n == 1 {
                "measured gap".to_string()
            } else {
                "measured gaps".to_string()
            };
            s.label(label)
                .legend(move |c| legend_line(c, len, measured_st));
        }
        lines.extend(pieces.into_iter().map(|p| (p, 1)));
    }
    for i in 0..n {
        let st = ShapeStyle::from(&style.series_colour(i)).stroke_width(m.line + 1);
        let pieces: Vec<_> = windows
            .iter()
            .flat_map(|(w, _, _)| series(w, w.traces[i].simulated))
            .collect();
        chart
            .draw_series(pieces.iter().map(|p| PathElement::new(p.clone(), st)))?
            .label(format!("simulated, {}", plot.labels[i]))
            .legend(move |c| legend_line(c, len, st));
        lines.extend(pieces.into_iter().map(|p| (p, 2)));
    }
    let longest = plot
        .labels
        .iter()
        .map(|l| l.chars().count() + 11)
        .max()
        .unwrap_or(14);
    let corner = pick_corner(
        style,
        &m,
        &map,
        n + 1,
        longest.max(14),
        &lines,
        [
            LegendCorner::UpperRight,
            LegendCorner::LowerRight,
            LegendCorner::LowerLeft,
            LegendCorner::UpperLeft,
        ],
    );
    draw_legend(&mut chart, &m, style, corner)?;
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_both_windows_with_labels_and_refuses_mismatched_traces() {
        crate::plot::register_bundled_font().expect("font");
        let m: Vec<f64> = (0..200)
            .map(|j| 20.0 + 5.0 * (j as f64 / 20.0).sin())
            .collect();
        let s: Vec<f64> = m.iter().map(|g| g + 1.0).collect();
        let plot = GapFitPlot {
            title: Some("gaps"),
            labels: vec!["car 2".into()],
            fit: GapFitWindow {
                start: 10.0,
                dt: 1.0,
                traces: vec![GapTrace {
                    measured: &m[..120],
                    simulated: &s[..120],
                }],
            },
            check: Some(GapFitWindow {
                start: 130.0,
                dt: 1.0,
                traces: vec![GapTrace {
                    measured: &m[120..],
                    simulated: &s[120..],
                }],
            }),
        };
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (700, 400)).into_drawing_area();
            let map = draw_gap_fit(&root, &plot, &PlotStyle::default()).expect("drawn");
            // the time axis spans both windows: 10 s to 209 s
            assert_eq!((map.x.min, map.x.max), (10.0, 209.0));
            root.present().expect("present");
        }
        for text in [
            "fit window",
            "check window",
            "Time (s)",
            "Gap, bumper to bumper (m)",
            "simulated, car 2",
            "measured gap",
        ] {
            assert!(svg.contains(text), "{text} not drawn");
        }
        let mut bad = plot.clone();
        bad.fit.traces[0].simulated = &s[..10];
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (700, 400)).into_drawing_area();
        let e = draw_gap_fit(&root, &bad, &PlotStyle::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("fit.traces[0].simulated has 10 values"),
            "{e}"
        );
    }
}
