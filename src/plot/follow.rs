//! One followed car of a time–space diagram: its speed (with its leader's), its gap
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
    /// The times of the leader's series, s: `t` for a platoon, where the leader's samples
    /// coincide with the car's for NGSIM tracks.
    pub t_leader: Vec<f64>,
    /// Its leader's speed, m/s (empty for the platoon leader).
    pub v_leader: Vec<f64>,
    /// Gap to its leader, bumper to bumper, m (empty for the platoon leader); with
    /// `spacing`, front to front (NGSIM gives no lengths here).
    pub gap: Vec<f64>,
    /// `gap` is the spacing, front to front.
    pub spacing: bool,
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
        s.t_leader = s.t.clone();
        s.v_leader = (lo..hi).map(|i| at(car - 1, i, v)).collect();
        s.gap = (lo..hi)
            .map(|i| at(car - 1, i, x) - at(car, i, x) - length)
            .collect();
    }
    with_acceleration(&mut s);
    Ok(s)
}

/// Sets `accel` (central differences of `v`) and `interval` from `t` and `v` (≥ 2 samples).
fn with_acceleration(s: &mut FollowSeries) {
    let n = s.t.len();
    s.accel = (0..n)
        .map(|i| {
            let (p, q) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (s.v[q] - s.v[p]) / (s.t[q] - s.t[p])
        })
        .collect();
    s.interval = (s.t[n - 1] - s.t[0]) / (n - 1) as f64;
}

/// Two sample times are the same frame when closer than this, s (NGSIM's frames are 0.1 s).
const SAME_FRAME_S: f64 = 1e-6;

/// The series of track `k` of a lane (NGSIM: each vehicle its own times) inside `window` (s;
/// `None`: all), and its leader: the track ahead of it on the lane at the middle of its stay
/// (the least Local_Y above its own at the sample nearest that time), or `None`. The leader's
/// speed and the spacing (front to front, Local_Y being the front bumper's) are taken at the
/// car's times where the leader has a sample of the same frame. Refused: a track that does not
/// exist, fewer than two samples in the window.
pub fn follow_track(
    tracks: &[super::Track<'_>],
    k: usize,
    window: Option<(f64, f64)>,
) -> Result<(FollowSeries, Option<usize>), PlotError> {
    let Some(me) = tracks.get(k) else {
        return Err(input_err(
            PLOT,
            format!(
                "there is no vehicle {k} on the lane (it has {})",
                tracks.len()
            ),
        ));
    };
    let (a, b) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let lo = me.t.partition_point(|&s| s < a);
    let hi = me.t.partition_point(|&s| s <= b);
    if hi < lo + 2 {
        return Err(input_err(
            PLOT,
            format!("fewer than two samples of the vehicle in the window {a}–{b} s"),
        ));
    }
    // the sample of `tr` nearest time `t`, if `t` lies within its stay
    let nearest = |tr: &super::Track<'_>, t: f64| -> Option<usize> {
        let (first, last) = (*tr.t.first()?, *tr.t.last()?);
        if t < first - SAME_FRAME_S || t > last + SAME_FRAME_S {
            return None;
        }
        let i = tr.t.partition_point(|&s| s < t).min(tr.t.len() - 1);
        Some(if i > 0 && t - tr.t[i - 1] < tr.t[i] - t {
            i - 1
        } else {
            i
        })
    };
    let mid = me.t.len() / 2;
    let (tm, ym) = (me.t[mid], me.x[mid]);
    let leader = tracks
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != k)
        .filter_map(|(j, tr)| nearest(tr, tm).map(|i| (j, tr.x[i] - ym)))
        .filter(|&(_, d)| d > 0.0)
        .min_by(|p, q| p.1.total_cmp(&q.1))
        .map(|(j, _)| j);
    let mut s = FollowSeries {
        t: me.t[lo..hi].to_vec(),
        v: me.v[lo..hi].to_vec(),
        spacing: true,
        ..FollowSeries::default()
    };
    if let Some(j) = leader {
        let ahead = &tracks[j];
        for i in lo..hi {
            if let Some(q) =
                nearest(ahead, me.t[i]).filter(|&q| (ahead.t[q] - me.t[i]).abs() < SAME_FRAME_S)
            {
                s.t_leader.push(me.t[i]);
                s.v_leader.push(ahead.v[q]);
                s.gap.push(ahead.x[q] - me.x[i]);
            }
        }
    }
    with_acceleration(&mut s);
    Ok((s, leader))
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
    // (to the microsecond: NGSIM's times come as f32, 0.2 s reads 0.20000000477583382)
    let accel_label = if s.interval > 0.0 {
        format!(
            "{} (over {} s)",
            plot.label,
            crate::budget::readable_number((2e6 * s.interval).round() / 1e6)
        )
    } else {
        plot.label.to_string()
    };
    // (label, times, values, palette colour)
    let mut speed: Vec<(&str, &[f64], &[f64], usize)> = vec![(plot.label, &s.t, &kmh, 0)];
    if !kmh_leader.is_empty() {
        speed.push((plot.leader_label, &s.t_leader, &kmh_leader, 1));
    }
    let gap_desc = if s.spacing { "Spacing (m)" } else { "Gap (m)" };
    // (label, unit, lines, from zero, the narrowest axis: a steady car's flat line at
    // readable ticks, not float noise blown up to the chart's height)
    type Lines<'b> = Vec<(&'b str, &'b [f64], &'b [f64], usize)>;
    let mut charts: Vec<(&str, &'static str, Lines, bool, f64)> =
        vec![("Speed (km/h)", "km/h", speed, true, 1.0)];
    if !s.gap.is_empty() {
        charts.push((
            gap_desc,
            "m",
            vec![(plot.label, &s.t_leader, &s.gap, 0)],
            true,
            1.0,
        ));
    }
    charts.push((
        "Accel. (m/s²)",
        "m/s²",
        vec![(accel_label.as_str(), &s.t, &s.accel, 0)],
        false,
        0.2,
    ));
    let mut top = None;
    for (row, (desc, unit, lines, from_zero, narrowest)) in rows.iter().zip(charts) {
        let mut ys = None;
        for &(_, _, y, _) in &lines {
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
        for (label, ts, y, colour) in lines {
            let st = ShapeStyle::from(&style.series_colour(colour)).stroke_width(m.line + 1);
            let pts = ts.iter().zip(y).map(|(&t, &y)| (t, y));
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
    fn an_ngsim_track_follows_the_vehicle_ahead_at_the_middle_of_its_stay() {
        use crate::plot::Track;
        // three vehicles on a lane: 0 ahead at 10 m/s from 0 s, 1 behind it from 1 s, 2
        // behind 1 from 2 s; frames every 0.1 s
        let t: Vec<Vec<f64>> = (0..3)
            .map(|k| (0..100).map(|i| k as f64 + i as f64 / 10.0).collect())
            .collect();
        let x: Vec<Vec<f64>> = (0..3)
            .map(|k| t[k].iter().map(|&s| 10.0 * s - 20.0 * k as f64).collect())
            .collect();
        let v: Vec<Vec<f64>> = (0..3).map(|k| vec![10.0; t[k].len()]).collect();
        let tracks: Vec<Track> = (0..3)
            .map(|k| Track {
                t: &t[k],
                x: &x[k],
                v: &v[k],
            })
            .collect();
        let (s, leader) = follow_track(&tracks, 2, None).unwrap();
        assert_eq!(leader, Some(1));
        // vehicle 1's frames of vehicle 2's stay: 2.0 to 10.9 s
        assert_eq!(s.t_leader.len(), 90);
        assert!(
            s.gap.iter().all(|&g| (g - 20.0).abs() < 1e-9),
            "{:?}",
            &s.gap[..3]
        );
        assert!(s.spacing);
        let (_, none) = follow_track(&tracks, 0, None).unwrap();
        assert_eq!(none, None, "nothing ahead of the first vehicle");
        assert!(follow_track(&tracks, 3, None).is_err());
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
