//! One followed car of a time–space diagram (issue 24): its speed (with its leader's), its gap
//! to the leader and its acceleration against time, three charts stacked on one time axis.
//!
//! The series come from the recorded trajectories ([`follow_series`]): speed as recorded, gap
//! = spacing − vehicle length (bumper to bumper), acceleration the central difference of the
//! recorded speeds, a_i = (v_{i+1} − v_{i−1}) / (t_{i+1} − t_{i−1}) (one-sided at the ends):
//! at the model's step (a zoomed panel's re-run) it is the model's own, at a coarser interval
//! it is the mean acceleration over two intervals, as the legend says.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{check_area, input_err, PlotError, PlotStyle};
use super::frame::{draw_legend, frame, legend_line, linear_axes};
use super::mapping::{clip_polyline, extent, merge, nice_range, thin_to_pixels, ChartMapping};
use super::LegendCorner;

const PLOT: &str = "follow plot";

/// The series of one followed car, each value at `t`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FollowSeries {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Its speed, m/s.
    pub v: Vec<f64>,
    /// Its leader's speed, m/s (empty for the platoon leader).
    pub v_leader: Vec<f64>,
    /// Gap to its leader, bumper to bumper, m (empty for the platoon leader).
    pub gap: Vec<f64>,
    /// Acceleration, m/s² (central differences of `v`).
    pub accel: Vec<f64>,
    /// The samples' interval, s (the acceleration's difference step).
    pub interval: f64,
}

/// The series of car `car` (0 = the platoon leader) of a platoon's record (`t` s, row-major `x`
/// m and `v` m/s of `cars` cars, as [`crate::sim::Trajectories`]) inside `window` (s; `None`:
/// all), gaps with vehicle length `length` (m). Refused: a car past the platoon, lengths that
/// do not match, fewer than two samples in the window.
pub fn follow_series(
    (t, x, v, cars): (&[f64], &[f64], &[f64], usize),
    car: usize,
    length: f64,
    window: Option<(f64, f64)>,
) -> Result<FollowSeries, PlotError> {
    if car >= cars {
        return Err(input_err(
            PLOT,
            format!("there is no car {} (the platoon has {cars})", car + 1),
        ));
    }
    if x.len() != t.len() * cars || v.len() != t.len() * cars {
        return Err(input_err(
            PLOT,
            format!(
                "x and v hold {} and {} values, not t.len() × cars = {}",
                x.len(),
                v.len(),
                t.len() * cars
            ),
        ));
    }
    let (a, b) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let lo = t.partition_point(|&s| s < a);
    let hi = t.partition_point(|&s| s <= b);
    if hi < lo + 2 {
        return Err(input_err(
            PLOT,
            format!("fewer than two samples in the window {a}–{b} s"),
        ));
    }
    let at = |k: usize, i: usize, a: &[f64]| a[i * cars + k];
    let mut s = FollowSeries {
        t: t[lo..hi].to_vec(),
        v: (lo..hi).map(|i| at(car, i, v)).collect(),
        ..FollowSeries::default()
    };
    if car > 0 {
        s.v_leader = (lo..hi).map(|i| at(car - 1, i, v)).collect();
        s.gap = (lo..hi)
            .map(|i| at(car - 1, i, x) - at(car, i, x) - length)
            .collect();
    }
    let n = s.t.len();
    s.accel = (0..n)
        .map(|i| {
            let (p, q) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (s.v[q] - s.v[p]) / (s.t[q] - s.t[p])
        })
        .collect();
    s.interval = (s.t[n - 1] - s.t[0]) / (n - 1) as f64;
    Ok(s)
}

/// Input of [`draw_follow`].
#[derive(Debug, Clone, PartialEq)]
pub struct FollowPlot<'a> {
    /// Chart title (e.g. "car 12 (Vehicle_ID 1043)").
    pub title: Option<&'a str>,
    /// The followed car's number as the legend names it (1 = the platoon leader).
    pub label: &'a str,
    /// Its leader's legend text.
    pub leader_label: &'a str,
    /// The series.
    pub series: &'a FollowSeries,
    /// Fixed time window, s; `None`: the series'.
    pub time_range: Option<(f64, f64)>,
}

/// Draws speed (km/h, the car and its leader), gap (m) and acceleration (m/s²) against time (s),
/// stacked, each with its labelled axis and legend. Returns the top chart's mapping.
pub fn draw_follow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &FollowPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    let s = plot.series;
    if s.t.len() < 2 {
        return Err(input_err(PLOT, "fewer than two samples"));
    }
    let tr = plot.time_range.unwrap_or((s.t[0], s.t[s.t.len() - 1]));
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let parts = if s.gap.is_empty() { 2 } else { 3 };
    let rows = inner.split_evenly((parts, 1));
    let kmh: Vec<f64> = s.v.iter().map(|v| v * 3.6).collect();
    let kmh_leader: Vec<f64> = s.v_leader.iter().map(|v| v * 3.6).collect();
    let accel_label = if s.interval > 0.0 {
        format!(
            "{} (over {} s)",
            plot.label,
            crate::budget::readable_number(2.0 * s.interval)
        )
    } else {
        plot.label.to_string()
    };
    let mut speed: Vec<(&str, &[f64], usize)> = vec![(plot.label, &kmh, 0)];
    if !kmh_leader.is_empty() {
        speed.push((plot.leader_label, &kmh_leader, 1));
    }
    // (label, unit, lines, from zero, the narrowest axis: a steady car's flat line at
    // readable ticks, not float noise blown up to the chart's height)
    type Lines<'b> = Vec<(&'b str, &'b [f64], usize)>;
    let mut charts: Vec<(&str, &'static str, Lines, bool, f64)> =
        vec![("Speed (km/h)", "km/h", speed, true, 1.0)];
    if !s.gap.is_empty() {
        charts.push(("Gap (m)", "m", vec![(plot.label, &s.gap, 0)], true, 1.0));
    }
    charts.push((
        "Accel. (m/s²)",
        "m/s²",
        vec![(accel_label.as_str(), &s.accel, 0)],
        false,
        0.2,
    ));
    let mut top = None;
    for (row, (desc, unit, lines, from_zero, narrowest)) in rows.iter().zip(charts) {
        let mut ys = None;
        for &(_, y, _) in &lines {
            ys = merge(ys, extent(y.iter()));
        }
        let (y0, y1) = ys.unwrap_or((0.0, 1.0));
        let y0 = if from_zero && y0 >= 0.0 { 0.0 } else { y0 };
        let widen = (narrowest - (y1 - y0)).max(0.0) / 2.0;
        let (y0, y1) = if from_zero && y0 == 0.0 {
            (0.0, y1 + 2.0 * widen)
        } else {
            (y0 - widen, y1 + widen)
        };
        let pad = 0.05 * (y1 - y0);
        let yr = nice_range((
            if from_zero && y0 == 0.0 {
                0.0
            } else {
                y0 - pad
            },
            y1 + pad,
        ));
        let (mut chart, map) = linear_axes(
            row,
            &m,
            style,
            (tr, yr),
            ("Time (s)", desc),
            ("s", unit),
            |_| Ok(()),
        )?;
        let len = (m.font * 1.6) as i32;
        for (label, y, colour) in lines {
            let st = ShapeStyle::from(&style.series_colour(colour)).stroke_width(m.line + 1);
            let pts = s.t.iter().zip(y).map(|(&t, &y)| (t, y));
            let pieces = clip_polyline(pts, tr, yr);
            chart
                .draw_series(
                    pieces
                        .into_iter()
                        .map(|p| PathElement::new(thin_to_pixels(p, &map), st)),
                )?
                .label(label)
                .legend(move |c| legend_line(c, len, st));
        }
        draw_legend(&mut chart, &m, style, LegendCorner::UpperRight)?;
        top.get_or_insert(map);
    }
    top.ok_or_else(|| input_err(PLOT, "nothing drawn"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_are_the_record_s_and_the_acceleration_its_central_difference() {
        // two cars, 5 samples 1 s apart; car 1 at 10 m/s, car 2 speeding up 1 m/s² from 5 m/s
        let t: Vec<f64> = (0..5).map(f64::from).collect();
        let (mut x, mut v) = (Vec::new(), Vec::new());
        for &s in &t {
            x.push(100.0 + 10.0 * s);
            v.push(10.0);
            x.push(5.0 * s + 0.5 * s * s);
            v.push(5.0 + s);
        }
        let s = follow_series((&t, &x, &v, 2), 1, 5.0, Some((1.0, 4.0))).unwrap();
        assert_eq!(s.t, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.v, vec![6.0, 7.0, 8.0, 9.0]);
        assert_eq!(s.v_leader, vec![10.0; 4]);
        // gap = 100 + 10 t − (5 t + t²/2) − 5 at t = 1: 110 − 5.5 − 5
        assert_eq!(s.gap[0], 99.5);
        assert_eq!(s.accel, vec![1.0; 4]);
        assert_eq!(s.interval, 1.0);
        let lead = follow_series((&t, &x, &v, 2), 0, 5.0, None).unwrap();
        assert!(lead.gap.is_empty() && lead.v_leader.is_empty());
        assert_eq!(lead.accel, vec![0.0; 5]);
        let e = follow_series((&t, &x, &v, 2), 2, 5.0, None).unwrap_err();
        assert!(
            e.to_string()
                .contains("there is no car 3 (the platoon has 2)"),
            "{e}"
        );
    }

    #[test]
    fn it_draws_three_labelled_charts() {
        crate::plot::register_bundled_font().expect("font");
        let t: Vec<f64> = (0..50).map(f64::from).collect();
        let x: Vec<f64> = t
            .iter()
            .flat_map(|&s| [50.0 + 10.0 * s, 10.0 * s])
            .collect();
        let v: Vec<f64> = t.iter().flat_map(|_| [10.0, 10.0]).collect();
        let s = follow_series((&t, &x, &v, 2), 1, 5.0, None).unwrap();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (420, 480)).into_drawing_area();
            let p = FollowPlot {
                title: Some("car 2"),
                label: "car 2",
                leader_label: "car 1 (leader)",
                series: &s,
                time_range: None,
            };
            draw_follow(&root, &p, &PlotStyle::default()).unwrap();
            root.present().unwrap();
        }
        for text in [
            "Speed (km/h)",
            "Gap (m)",
            "Accel. (m/s²)",
            "car 1 (leader)",
            "(over 2 s)",
        ] {
            assert!(svg.contains(text), "{text}");
        }
    }
}
