//! Time–space diagram of a platoon coloured by speed (Figures 9a–12a; NGSIM as in Figure A1),
//! with a colour bar in km/h and optional flagged trajectories drawn in blue.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

use super::common::{
    check_area, check_finite, check_len, check_range, input_err, speed_colour, LegendCorner,
    PlotError, PlotStyle,
};
use super::frame::{
    builder, draw_legend, frame, legend_line, linear_axes, pick_corner, tick_format,
};
use super::mapping::{
    clip_polyline, clip_segment, extent, merge, nice_range, ChartMapping, Ranges,
};

const PLOT: &str = "trajectory plot";
/// Number of colour steps along the speed scale.
const BINS: usize = 48;
const FLAG_BLUE: RGBColor = RGBColor(0, 70, 255);

/// One vehicle with its own sample times (NGSIM vehicles enter and leave at different times).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track<'a> {
    /// Sample times, s.
    pub t: &'a [f64],
    /// Positions, m.
    pub x: &'a [f64],
    /// Speeds, m/s.
    pub v: &'a [f64],
}

/// Borrowed trajectories to draw, in one of two layouts (a simulated platoon or NGSIM tracks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrajectoryData<'a> {
    /// The simulation's layout: shared sample times `t` (s) and row-major `x` (m), `v` (m/s) of
    /// length `t.len() * cars`, index `[sample * cars + car]`, car 0 = platoon leader.
    Platoon {
        /// Sample times, s.
        t: &'a [f64],
        /// Positions, m, row-major.
        x: &'a [f64],
        /// Speeds, m/s, row-major.
        v: &'a [f64],
        /// Number of cars.
        cars: usize,
    },
    /// One track per vehicle.
    Tracks(&'a [Track<'a>]),
}

impl TrajectoryData<'_> {
    fn vehicles(&self) -> usize {
        match self {
            TrajectoryData::Platoon { cars, .. } => *cars,
            TrajectoryData::Tracks(tr) => tr.len(),
        }
    }

    fn samples(&self, car: usize) -> usize {
        match self {
            TrajectoryData::Platoon { t, .. } => t.len(),
            TrajectoryData::Tracks(tr) => tr[car].t.len(),
        }
    }

    /// (t s, x m, v m/s) of sample `i` of vehicle `car`.
    fn at(&self, car: usize, i: usize) -> (f64, f64, f64) {
        match self {
            TrajectoryData::Platoon { t, x, v, cars } => {
                (t[i], x[i * cars + car], v[i * cars + car])
            }
            TrajectoryData::Tracks(tr) => (tr[car].t[i], tr[car].x[i], tr[car].v[i]),
        }
    }

    /// The samples `[lo, hi)` of vehicle `car` that draw the time window `(t0, t1)`: from the
    /// last sample at or before t0 to the first at or after t1 (the pieces crossing the
    /// window's edges), so that a zoomed view costs only the samples it shows.
    fn window(&self, car: usize, (t0, t1): (f64, f64)) -> (usize, usize) {
        let n = self.samples(car);
        let first_at_or_after = |t: f64| {
            let (mut lo, mut hi) = (0, n);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if self.at(car, mid).0 < t {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let lo = first_at_or_after(t0).min(n).saturating_sub(1);
        let hi = (first_at_or_after(t1) + 1).min(n);
        (lo, hi.max(lo))
    }

    fn validate(&self) -> Result<(), PlotError> {
        match *self {
            TrajectoryData::Platoon { t, x, v, cars } => {
                if cars == 0 {
                    return Err(input_err(PLOT, "cars is 0"));
                }
                check_finite(PLOT, "t", t)?;
                check_increasing("t", t)?;
                let n = t
                    .len()
                    .checked_mul(cars)
                    .ok_or_else(|| input_err(PLOT, "t.len() × cars overflows"))?;
                let of = format!("t.len() × cars = {} × {cars}", t.len());
                check_len(PLOT, "x", x.len(), &of, n)?;
                check_len(PLOT, "v", v.len(), &of, n)?;
                for (name, a) in [("x", x), ("v", v)] {
                    if let Some(k) = a.iter().position(|q| !q.is_finite()) {
                        return Err(input_err(
                            PLOT,
                            format!(
                                "{name}[{k}] (sample {}, car {}) is {} (not finite)",
                                k / cars,
                                k % cars,
                                a[k]
                            ),
                        ));
                    }
                }
            }
            TrajectoryData::Tracks(tracks) => {
                if tracks.is_empty() {
                    return Err(input_err(PLOT, "no tracks"));
                }
                for (k, tr) in tracks.iter().enumerate() {
                    check_finite(PLOT, &format!("track {k} t"), tr.t)?;
                    check_increasing(&format!("track {k} t"), tr.t)?;
                    check_len(PLOT, &format!("track {k} x"), tr.x.len(), "t", tr.t.len())?;
                    check_len(PLOT, &format!("track {k} v"), tr.v.len(), "t", tr.t.len())?;
                    check_finite(PLOT, &format!("track {k} x"), tr.x)?;
                    check_finite(PLOT, &format!("track {k} v"), tr.v)?;
                }
            }
        }
        Ok(())
    }
}

fn check_increasing(what: &str, t: &[f64]) -> Result<(), PlotError> {
    match t.windows(2).position(|w| w[1] < w[0]) {
        Some(i) => Err(input_err(
            PLOT,
            format!(
                "{what}[{}] = {} is before {what}[{i}] = {}",
                i + 1,
                t[i + 1],
                t[i]
            ),
        )),
        None => Ok(()),
    }
}

/// A vehicle's sample found by [`TrajectoryPlot::nearest_vehicle`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryHit {
    /// Vehicle index (0 = platoon leader for the simulation's layout).
    pub vehicle: usize,
    /// Sample time, s.
    pub t: f64,
    /// Position, m.
    pub x: f64,
    /// Speed, m/s.
    pub v: f64,
}

/// Unit of the position axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PositionUnit {
    /// Metres.
    Metre,
    /// Kilometres.
    Kilometre,
}

impl PositionUnit {
    fn per_metre(self) -> f64 {
        match self {
            PositionUnit::Metre => 1.0,
            PositionUnit::Kilometre => 1e-3,
        }
    }
    fn name(self) -> &'static str {
        match self {
            PositionUnit::Metre => "m",
            PositionUnit::Kilometre => "km",
        }
    }
}

/// Input of [`draw_trajectories`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The trajectories.
    pub data: TrajectoryData<'a>,
    /// Draw every k-th vehicle (0, k, 2k, …; flagged ones always); 1 draws all.
    pub car_stride: usize,
    /// Vehicle indices drawn in blue on top (e.g. NGSIM lane changers).
    pub flagged: &'a [usize],
    /// Legend text for the flagged vehicles.
    pub flagged_label: &'a str,
    /// Vehicles drawn thick in their own colour on top of everything, each with a legend entry
    /// (e.g. the leaders of the platoons taken from an NGSIM lane).
    pub highlighted: &'a [Highlight<'a>],
    /// Fixed time window, s; `None`: the data's.
    pub time_range: Option<(f64, f64)>,
    /// Fixed position window in `position_unit` (like every fixed range, in the axis' units);
    /// `None`: the data's.
    pub position_range: Option<(f64, f64)>,
    /// Colour scale, km/h; `None`: 0 to the top speed rounded up.
    pub speed_range_kmh: Option<(f64, f64)>,
    /// Unit of the position axis.
    pub position_unit: PositionUnit,
}

/// One highlighted vehicle of a [`TrajectoryPlot`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Highlight<'a> {
    /// Index of the vehicle in the data.
    pub vehicle: usize,
    /// Its colour.
    pub colour: RGBColor,
    /// Its legend text.
    pub label: &'a str,
}

impl<'a> TrajectoryPlot<'a> {
    /// All vehicles, nothing flagged, windows and colour scale from the data, positions in m.
    pub fn new(data: TrajectoryData<'a>) -> Self {
        TrajectoryPlot {
            title: None,
            data,
            car_stride: 1,
            flagged: &[],
            flagged_label: "flagged",
            highlighted: &[],
            time_range: None,
            position_range: None,
            speed_range_kmh: None,
            position_unit: PositionUnit::Metre,
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        self.data.validate()?;
        if self.car_stride == 0 {
            return Err(input_err(PLOT, "car_stride must be at least 1"));
        }
        let n = self.data.vehicles();
        if let Some(&f) = self.flagged.iter().find(|&&f| f >= n) {
            return Err(input_err(
                PLOT,
                format!("flagged vehicle {f} does not exist (there are {n})"),
            ));
        }
        if let Some(h) = self.highlighted.iter().find(|h| h.vehicle >= n) {
            return Err(input_err(
                PLOT,
                format!(
                    "highlighted vehicle {} does not exist (there are {n})",
                    h.vehicle
                ),
            ));
        }
        check_range(PLOT, "time_range", self.time_range, false)?;
        check_range(PLOT, "position_range", self.position_range, false)?;
        check_range(PLOT, "speed_range_kmh", self.speed_range_kmh, false)
    }

    /// Axis ranges (time s, position in `position_unit`) used when none are fixed; feed several
    /// to [`super::union_ranges`] to share scales between panels.
    pub fn auto_ranges(&self) -> Result<Ranges, PlotError> {
        Ok(self.scales()?.0)
    }

    /// Validates once and returns the axis ranges and the colour scale (km/h).
    fn scales(&self) -> Result<(Ranges, (f64, f64)), PlotError> {
        self.validate()?;
        let (tr, xr, v) = self.extents();
        let k = self.position_unit.per_metre();
        let ranges = Ranges {
            x: widen(self.time_range.unwrap_or(tr)),
            y: widen(self.position_range.unwrap_or((xr.0 * k, xr.1 * k))),
        };
        let speeds = self
            .speed_range_kmh
            .unwrap_or_else(|| nice_range((v.0.min(0.0), v.1.max(1.0))));
        Ok((ranges, speeds))
    }

    /// Extents of t (s), x (m), v (km/h) over all vehicles.
    fn extents(&self) -> ((f64, f64), (f64, f64), (f64, f64)) {
        let (mut t, mut x, mut v) = (None, None, None);
        match self.data {
            TrajectoryData::Platoon {
                t: ts,
                x: xs,
                v: vs,
                ..
            } => {
                t = extent(ts);
                x = extent(xs);
                v = extent(vs);
            }
            TrajectoryData::Tracks(tracks) => {
                for tr in tracks {
                    t = merge(t, extent(tr.t));
                    x = merge(x, extent(tr.x));
                    v = merge(v, extent(tr.v));
                }
            }
        }
        let v = v.unwrap_or((0.0, 1.0));
        (
            t.unwrap_or((0.0, 1.0)),
            x.unwrap_or((0.0, 1.0)),
            (v.0 * 3.6, v.1 * 3.6),
        )
    }

    /// Colour scale actually used, km/h.
    pub fn speed_scale_kmh(&self) -> Result<(f64, f64), PlotError> {
        Ok(self.scales()?.1)
    }

    /// For a hover read-out: the drawn vehicle whose position at time `t` (s) is nearest to
    /// `position` (in `position_unit`, as [`ChartMapping::to_data`] gives it), with its sample
    /// nearest in time. `None` if no drawn vehicle has samples. Assumes validated data.
    pub fn nearest_vehicle(&self, t: f64, position: f64) -> Option<TrajectoryHit> {
        let k = self.position_unit.per_metre();
        let n = self.data.vehicles();
        let flagged = self.flagged.iter().copied();
        let cars = (0..n).step_by(self.car_stride.max(1)).chain(flagged);
        let mut best: Option<(f64, TrajectoryHit)> = None;
        for car in cars {
            let len = self.data.samples(car);
            if len == 0 {
                continue;
            }
            let times = |i: usize| self.data.at(car, i).0;
            // first sample at or after t, then the nearer of it and the one before
            let (mut lo, mut hi) = (0, len);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if times(mid) < t {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            let i = if lo == len || (lo > 0 && t - times(lo - 1) < times(lo) - t) {
                lo.saturating_sub(1).min(len - 1)
            } else {
                lo
            };
            let (ts, x, v) = self.data.at(car, i);
            let d = (x * k - position).abs();
            if best.as_ref().is_none_or(|b| d < b.0) {
                best = Some((
                    d,
                    TrajectoryHit {
                        vehicle: car,
                        t: ts,
                        x,
                        v,
                    },
                ));
            }
        }
        best.map(|b| b.1)
    }
}

fn widen((a, b): (f64, f64)) -> (f64, f64) {
    if b > a {
        (a, b)
    } else {
        let pad = if a == 0.0 { 1.0 } else { 0.05 * a.abs() };
        (a - pad, b + pad)
    }
}

/// Pixel columns of a chart's plotting area.
fn plot_columns(map: &ChartMapping) -> usize {
    (map.x.pixel_end - map.x.pixel_start).unsigned_abs() as usize + 1
}

/// Every how many samples vehicle `car` is drawn: 1 while it has fewer than two samples per pixel
/// column (`px_s` seconds) on average, else as many as one column holds.
fn sample_step(data: &TrajectoryData<'_>, car: usize, px_s: f64) -> usize {
    let n = data.samples(car);
    if n < 3 {
        return 1;
    }
    let dt = (data.at(car, n - 1).0 - data.at(car, 0).0) / (n - 1) as f64;
    let k = px_s / dt;
    if k.is_finite() && k >= 2.0 {
        k.floor() as usize
    } else {
        1
    }
}

/// Draws the time–space diagram: x = time (s), y = position (m or km), one line per vehicle with
/// each piece coloured by its speed on a red (slow) → green (fast) scale, shown as a colour bar in
/// km/h at the right; flagged vehicles in blue on top, highlighted ones thick in their colours
/// (cased in white). Lines are clipped to the windows and
/// thinned to the pixel grid, so a long run costs a few points per pixel column per vehicle.
pub fn draw_trajectories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &TrajectoryPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    let (r, (s0, s1)) = plot.scales()?;
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let bar_w = (m.font * 5.6) as u32;
    let (w_inner, _) = inner.dim_in_pixel();
    let (main, bar) = inner.split_horizontally(w_inner.saturating_sub(bar_w));

    let unit = plot.position_unit;
    let y_desc = format!("Position ({})", unit.name());
    let (mut chart, map) = linear_axes(
        &main,
        &m,
        style,
        (r.x, r.y),
        ("Time (s)", &y_desc),
        ("s", unit.name()),
        |_| Ok(()),
    )?;

    let k = unit.per_metre();
    let bin_of = |v_ms: f64| -> usize {
        let f = (v_ms * 3.6 - s0) / (s1 - s0);
        ((f * BINS as f64).floor().max(0.0) as usize).min(BINS - 1)
    };
    let bin_colour = |b: usize| speed_colour((b as f64 + 0.5) / BINS as f64);
    let lw = m.line;
    let area = chart.plotting_area();
    let n = plot.data.vehicles();
    let mut is_flagged = vec![false; n];
    for &f in plot.flagged {
        is_flagged[f] = true;
    }
    // seconds per pixel column: where a vehicle has several samples per column, the samples
    // between the column's first ones are stepped over (their pieces would stay in the column)
    let px_s = (r.x.1 - r.x.0) / plot_columns(&map) as f64;
    for car in (0..n).step_by(plot.car_stride) {
        if is_flagged[car] {
            continue;
        }
        let step = sample_step(&plot.data, car, px_s);
        // the samples of the time window only, from a multiple of the step (the samples drawn
        // stay the same ones as the view pans)
        let (lo, hi) = plot.data.window(car, r.x);
        if hi < lo + 2 {
            continue;
        }
        let lo = lo / step * step;
        // runs of one colour bin, each drawn as one path
        let mut run: Vec<(f64, f64)> = Vec::new();
        let mut run_bin = usize::MAX;
        let flush = |run: &mut Vec<(f64, f64)>, bin: usize| -> Result<(), PlotError> {
            if run.len() > 1 {
                let st = ShapeStyle::from(&bin_colour(bin)).stroke_width(lw);
                area.draw(&PathElement::new(std::mem::take(run), st))?;
            }
            run.clear();
            Ok(())
        };
        let mut prev = plot.data.at(car, lo);
        let mut last_px = (i32::MIN, i32::MIN);
        let last = hi - 1;
        for i in (lo + step..hi)
            .step_by(step)
            .chain(((last - lo) % step != 0).then_some(last))
        {
            let cur = plot.data.at(car, i);
            let seg = clip_segment((prev.0, prev.1 * k), (cur.0, cur.1 * k), r.x, r.y);
            let bin = bin_of(0.5 * (prev.2 + cur.2));
            prev = cur;
            let Some((a, b)) = seg else {
                flush(&mut run, run_bin)?;
                continue;
            };
            // a segment inside one pixel keeps the run's colour: at fine sampling a speed
            // hovering at a bin edge would otherwise cut the line into one-pixel paths
            let continues = run.last() == Some(&a);
            let pa = if continues { last_px } else { map.to_pixel(a) };
            let pb = map.to_pixel(b);
            if !(continues && (bin == run_bin || pa == pb)) {
                flush(&mut run, run_bin)?;
                run.push(a);
                run_bin = bin;
            }
            // stay on the pixel grid: a point in the same pixel as the last one replaces it
            if run.len() >= 2 && pb == pa {
                if let Some(last) = run.last_mut() {
                    *last = b;
                }
            } else {
                run.push(b);
            }
            last_px = pb;
        }
        flush(&mut run, run_bin)?;
    }
    // flagged vehicles, blue, on top
    let flag_style = ShapeStyle::from(&FLAG_BLUE).stroke_width(lw + 1);
    for &car in plot.flagged {
        let (lo, hi) = plot.data.window(car, r.x);
        let pts = (lo..hi).map(|i| {
            let (t, x, _) = plot.data.at(car, i);
            (t, x * k)
        });
        for piece in clip_polyline(pts, r.x, r.y) {
            area.draw(&PathElement::new(
                super::mapping::thin_to_pixels(piece, &map),
                flag_style,
            ))?;
        }
    }
    // highlighted vehicles on top of all: thick, in their colours, cased in white so that they
    // stand out from the speed colours and the flagged blue
    let casing = ShapeStyle::from(&WHITE).stroke_width(lw + 4);
    for h in plot.highlighted {
        let st = ShapeStyle::from(&h.colour).stroke_width(lw + 2);
        let (lo, hi) = plot.data.window(h.vehicle, r.x);
        let pts = (lo..hi).map(|i| {
            let (t, x, _) = plot.data.at(h.vehicle, i);
            (t, x * k)
        });
        for piece in clip_polyline(pts, r.x, r.y) {
            let piece = super::mapping::thin_to_pixels(piece, &map);
            area.draw(&PathElement::new(piece.clone(), casing))?;
            area.draw(&PathElement::new(piece, st))?;
        }
    }
    if !plot.flagged.is_empty() || !plot.highlighted.is_empty() {
        let len = (m.font * 1.6) as i32;
        if !plot.flagged.is_empty() {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(plot.flagged_label)
                .legend(move |c| legend_line(c, len, flag_style));
        }
        for h in plot.highlighted {
            let st = ShapeStyle::from(&h.colour).stroke_width(lw + 2);
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(h.label)
                .legend(move |c| legend_line(c, len, st));
        }
        let lines: Vec<(Vec<(f64, f64)>, usize)> = (0..n)
            .step_by(plot.car_stride)
            .map(|car| {
                let len = plot.data.samples(car);
                let line = (0..len).step_by((len / 200).max(1)).map(|i| {
                    let (t, x, _) = plot.data.at(car, i);
                    (t, x * k)
                });
                (line.collect(), 1)
            })
            .collect();
        let entries = usize::from(!plot.flagged.is_empty()) + plot.highlighted.len();
        let longest = plot
            .highlighted
            .iter()
            .map(|h| h.label.chars().count())
            .chain((!plot.flagged.is_empty()).then(|| plot.flagged_label.chars().count()))
            .max()
            .unwrap_or(0);
        let corner = pick_corner(
            style,
            &m,
            &map,
            entries,
            longest,
            &lines,
            [
                LegendCorner::UpperLeft,
                LegendCorner::LowerRight,
                LegendCorner::UpperRight,
                LegendCorner::LowerLeft,
            ],
        );
        draw_legend(&mut chart, &m, style, corner)?;
    }

    // colour bar, aligned with the plotting area
    let mut bb = builder(&bar, &m);
    bb.margin_left((m.font * 0.6) as u32)
        .margin_right((m.font * 0.2) as u32)
        .y_label_area_size(0)
        .right_y_label_area_size((m.font * 3.6) as u32);
    let mut bc = bb.build_cartesian_2d(0.0..1.0, s0..s1)?;
    let s_fmt = tick_format(s1 - s0);
    bc.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(((m.h as f64 / (m.font * 3.0)) as usize).clamp(3, 10))
        .y_label_formatter(&s_fmt)
        .label_style(style.text(m.font * 0.9))
        .axis_desc_style(style.text(m.font))
        .y_desc("Speed (km/h)")
        .axis_style(RGBColor(60, 60, 60))
        .draw()?;
    bc.draw_series((0..BINS).map(|b| {
        let lo = s0 + (s1 - s0) * b as f64 / BINS as f64;
        let hi = s0 + (s1 - s0) * (b + 1) as f64 / BINS as f64;
        Rectangle::new([(0.0, lo), (1.0, hi)], bin_colour(b).filled())
    }))?;
    bc.draw_series(std::iter::once(Rectangle::new(
        [(0.0, s0), (1.0, s1)],
        RGBColor(60, 60, 60).stroke_width(1),
    )))?;
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `cars` cars at 0.1 s over 0–600 s, 3 m/s before 300 s and 15 m/s after, 20 m apart.
    fn slow_then_fast(cars: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=6000).map(|i| i as f64 / 10.0).collect();
        let (mut x, mut v) = (Vec::new(), Vec::new());
        for &ti in &t {
            for car in 0..cars {
                let p = if ti < 300.0 {
                    3.0 * ti
                } else {
                    900.0 + 15.0 * (ti - 300.0)
                };
                x.push(p - 20.0 * car as f64);
                v.push(if ti < 300.0 { 3.0 } else { 15.0 });
            }
        }
        (t, x, v)
    }

    #[test]
    fn many_samples_per_pixel_column_are_stepped_over_and_the_colours_stay() {
        crate::plot::register_bundled_font().expect("font");
        let (t, x, v) = slow_then_fast(3);
        let plot = TrajectoryPlot::new(TrajectoryData::Platoon {
            t: &t,
            x: &x,
            v: &v,
            cars: 3,
        });
        let mut svg = String::new();
        let map;
        {
            let root = SVGBackend::with_string(&mut svg, (500, 350)).into_drawing_area();
            map = draw_trajectories(&root, &plot, &PlotStyle::default()).expect("drawn");
            root.present().expect("present");
        }
        // 6000 samples per car on some 400 columns: every ~15th is drawn
        let px_s = 600.0 / plot_columns(&map) as f64;
        let step = sample_step(&plot.data, 0, px_s);
        assert!(step >= 10 && step as f64 <= px_s * 10.0, "step {step}");
        let points: usize = svg
            .lines()
            .filter(|l| l.starts_with("<polyline"))
            .map(|l| l.matches(',').count())
            .sum();
        assert!(points < 3 * 2 * plot_columns(&map), "{points} points");
        // the slow part in the colour of 10.8 km/h, the fast in that of 54 km/h
        let hex = |c: RGBColor| format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2);
        let s = plot.speed_scale_kmh().expect("scale");
        let bin = |kmh: f64| {
            let b =
                (((kmh - s.0) / (s.1 - s.0) * BINS as f64).floor()).clamp(0.0, BINS as f64 - 1.0);
            speed_colour((b + 0.5) / BINS as f64)
        };
        assert!(svg.contains(&hex(bin(3.0 * 3.6))), "the slow part's colour");
        assert!(
            svg.contains(&hex(bin(15.0 * 3.6))),
            "the fast part's colour"
        );
        // fewer than two samples per pixel column: every one is drawn
        assert_eq!(sample_step(&plot.data, 0, 0.15), 1);
    }
}
