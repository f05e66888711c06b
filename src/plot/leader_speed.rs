//! The leader's speed against time in an experiment (the paper's Figure 5b), with the std
//! window shaded and named, the leader's mean speed over it dashed, and the longest steady part
//! (the default window) marked when the window is another ([`draw_leader_speed`]). The page
//! picks the window by dragging across this chart.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::common::{
    check_area, check_finite, check_len, input_err, LegendCorner, PlotError, PlotStyle,
};
use super::frame::{draw_legend, frame, legend_line, linear_axes, pick_corner};
use super::mapping::{clip_polyline, nice_range, thin_to_pixels, ChartMapping};

const PLOT: &str = "leader speed plot";

/// Input of [`draw_leader_speed`].
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderSpeedPlot<'a> {
    /// Chart title.
    pub title: Option<&'a str>,
    /// Sample times, s (not decreasing).
    pub t: &'a [f64],
    /// The leader's speed at each time, m/s (NaN where missing: the line breaks).
    pub v: &'a [f64],
    /// The std window `[A, B]`, s, shaded.
    pub window: Option<(f64, f64)>,
    /// The longest steady part, s, outlined when it is not the window.
    pub steady: Option<(f64, f64)>,
}

const WINDOW_FILL: RGBColor = RGBColor(222, 235, 247);
const STEADY_EDGE: RGBColor = RGBColor(120, 120, 120);
const LEADER: RGBColor = RGBColor(31, 119, 180);
const MEAN: RGBColor = RGBColor(214, 39, 40);

/// km/h in one m/s.
const KMH: f64 = 3.6;

fn validate(p: &LeaderSpeedPlot<'_>) -> Result<(), PlotError> {
    check_len(PLOT, "v", p.v.len(), "t", p.t.len())?;
    check_finite(PLOT, "t", p.t)?;
    if p.v.iter().filter(|v| v.is_finite()).count() < 2 {
        return Err(input_err(PLOT, "fewer than 2 speeds of the leader to draw"));
    }
    if p.v.iter().any(|v| v.is_infinite()) {
        return Err(input_err(PLOT, "v holds an infinite speed"));
    }
    for (what, w) in [("window", p.window), ("steady", p.steady)] {
        if let Some((a, b)) = w {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(input_err(
                    PLOT,
                    format!("{what} {a}:{b} s: start and end must be finite, start < end"),
                ));
            }
        }
    }
    Ok(())
}

/// Draws the leader's speed (km/h, as the paper's Figure 5b) against time (s) from 0 km/h up,
/// the window shaded blue and named with its span, the mean speed over the window as a dashed
/// red line (legend: its value), and the steady part's edges as grey dashed lines when the
/// window is not it.
pub fn draw_leader_speed<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &LeaderSpeedPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    validate(plot)?;
    let t = plot.t;
    let kmh: Vec<f64> = plot.v.iter().map(|v| v * KMH).collect();
    let (t0, t1) = (t[0], t[t.len() - 1].max(t[0] + 1e-9));
    let top = kmh
        .iter()
        .filter(|v| v.is_finite())
        .fold(1.0f64, |a, &b| a.max(b));
    let xr = (t0, t1);
    // Headroom for the window's name above the data; speeds never below 0.
    let yr = nice_range((0.0, top * 1.15));
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let clamp = |(a, b): (f64, f64)| (a.max(t0), b.min(t1));
    let desc = ("Time (s)", "Speed of the leader (km/h)");
    let (mut chart, map) = linear_axes(&inner, &m, style, (xr, yr), desc, ("s", "km/h"), |c| {
        if let Some(w) = plot.window.map(clamp) {
            c.draw_series(std::iter::once(Rectangle::new(
                [(w.0, yr.0), (w.1, yr.1)],
                WINDOW_FILL.filled(),
            )))?;
        }
        Ok(())
    })?;
    let len = (m.font * 1.6) as i32;
    let mut lines = Vec::new();
    let mut entries = 1;
    if let (Some(s), true) = (plot.steady, plot.steady != plot.window) {
        let s = clamp(s);
        let st = ShapeStyle::from(&STEADY_EDGE).stroke_width(m.line);
        let dash = (m.font * 0.5) as u32;
        for x in [s.0, s.1] {
            chart.draw_series(std::iter::once(DashedPathElement::new(
                vec![(x, yr.0), (x, yr.1)],
                dash,
                dash,
                st,
            )))?;
        }
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label(format!("steady part {}–{} s", short(s.0), short(s.1)))
            .legend(move |c| legend_line(c, len, st));
        entries += 1;
    }
    let mut pieces = Vec::new();
    let mut cur = Vec::new();
    for (&x, &y) in t.iter().zip(&kmh) {
        if y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            pieces.push(std::mem::take(&mut cur));
        }
    }
    pieces.push(cur);
    let pieces: Vec<Vec<(f64, f64)>> = pieces
        .into_iter()
        .flat_map(|p| clip_polyline(p, xr, yr))
        .map(|p| thin_to_pixels(p, &map))
        .collect();
    let lead = ShapeStyle::from(&LEADER).stroke_width(m.line + 1);
    chart
        .draw_series(pieces.iter().map(|p| PathElement::new(p.clone(), lead)))?
        .label("leader (car 1)")
        .legend(move |c| legend_line(c, len, lead));
    lines.extend(pieces.into_iter().map(|p| (p, 2)));
    let mut longest = 16;
    if let Some(w) = plot.window.map(clamp) {
        let inside: Vec<f64> = t
            .iter()
            .zip(&kmh)
            .filter(|(x, y)| **x >= w.0 && **x <= w.1 && y.is_finite())
            .map(|(_, y)| *y)
            .collect();
        if !inside.is_empty() {
            let mean = inside.iter().sum::<f64>() / inside.len() as f64;
            let st = ShapeStyle::from(&MEAN).stroke_width(m.line + 1);
            let dash = (m.font * 0.6) as u32;
            let label = format!("mean in the window {} km/h", short(mean));
            longest = longest.max(label.chars().count());
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    vec![(w.0, mean), (w.1, mean)],
                    dash,
                    dash,
                    st,
                )))?
                .label(label)
                .legend(move |c| legend_line(c, len, st));
            lines.push((vec![(w.0, mean), (w.1, mean)], 1));
            entries += 1;
        }
        let text = style.text(m.font * 0.85);
        let off = ((m.font * 0.4) as i32, (m.font * 0.3) as i32);
        chart.draw_series(std::iter::once(
            EmptyElement::at((w.0, yr.1))
                + Text::new(
                    format!("std window {}–{} s", short(w.0), short(w.1)),
                    off,
                    text,
                ),
        ))?;
    }
    let corner = pick_corner(
        style,
        &m,
        &map,
        entries,
        longest,
        &lines,
        [
            LegendCorner::LowerRight,
            LegendCorner::LowerLeft,
            LegendCorner::UpperRight,
            LegendCorner::UpperLeft,
        ],
    );
    draw_legend(&mut chart, &m, style, corner)?;
    Ok(map)
}

/// A time or speed for a label: at most one decimal (`325.4`, `58.7`).
fn short(v: f64) -> String {
    let s = format!("{v:.1}");
    s.strip_suffix(".0").map_or(s.clone(), str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_the_window_its_mean_and_the_steady_part_and_refuses_bad_input() {
        crate::plot::register_bundled_font().expect("font");
        let t: Vec<f64> = (0..600).map(|i| i as f64 * 0.5).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 20.0 {
                    t * 0.5
                } else {
                    10.0 + 0.3 * (t / 5.0).sin()
                }
            })
            .collect();
        let plot = LeaderSpeedPlot {
            title: Some("Figure 5b"),
            t: &t,
            v: &v,
            window: Some((50.0, 250.0)),
            steady: Some((20.0, 299.5)),
        };
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (700, 360)).into_drawing_area();
            let map = draw_leader_speed(&root, &plot, &PlotStyle::default()).expect("drawn");
            assert_eq!((map.x.min, map.x.max), (0.0, 299.5));
            assert_eq!(map.y.min, 0.0, "speeds from 0 km/h");
            root.present().expect("present");
        }
        for text in [
            "Time (s)",
            "Speed of the leader (km/h)",
            "std window 50–250 s",
            "steady part 20–299.5 s",
            "leader (car 1)",
            "mean in the window 36",
        ] {
            assert!(svg.contains(text), "{text} not drawn");
        }
        let mut bad = plot.clone();
        bad.window = Some((5.0, 5.0));
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (700, 360)).into_drawing_area();
        let e = draw_leader_speed(&root, &bad, &PlotStyle::default()).unwrap_err();
        assert!(e.to_string().contains("window 5:5 s"), "{e}");
    }
}
