//! Figure 8: the speed–spacing plane of chosen followers (c/d), speed versus time of a
//! follower and its leader and their gap versus time (a/b).

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

use super::common::{
    check_area, check_finite, check_len, check_range, input_err, LegendCorner, PlotError, PlotStyle,
};
use super::frame::{draw_legend, frame, legend_line, linear_axes, pick_corner};
use super::mapping::{
    clip_polyline, extent, merge, nice_range, thin_to_pixels, visible_points, ChartMapping, Ranges,
};

/// Unit of the speed axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SpeedAxisUnit {
    /// m/s.
    MetrePerSecond,
    /// km/h.
    KilometrePerHour,
}

impl SpeedAxisUnit {
    fn per_ms(self) -> f64 {
        match self {
            SpeedAxisUnit::MetrePerSecond => 1.0,
            SpeedAxisUnit::KilometrePerHour => 3.6,
        }
    }
    fn name(self) -> &'static str {
        match self {
            SpeedAxisUnit::MetrePerSecond => "m/s",
            SpeedAxisUnit::KilometrePerHour => "km/h",
        }
    }
}

/// One line: `x` (spacing m, or time s) against `y` (speed m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XySeries<'a> {
    /// Legend text, e.g. "car 10" or "car 9 (leader)".
    pub label: &'a str,
    /// Spacing (m, front to front) or time (s), per point.
    pub x: &'a [f64],
    /// Speed, m/s (drawn in the plot's `speed_unit`).
    pub y: &'a [f64],
    /// `None`: the style's palette colour for the series' index.
    pub colour: Option<RGBColor>,
}

/// Input of [`draw_speed_spacing`] and [`draw_speed_time`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XyPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The series, one per car.
    pub series: &'a [XySeries<'a>],
    /// Unit the speed axis is drawn in.
    pub speed_unit: SpeedAxisUnit,
    /// Fixed x axis (spacing m, or time s); `None`: from the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed speed axis in `speed_unit`; `None`: from the data.
    pub y_range: Option<(f64, f64)>,
    /// Draw a dot at every sample (at most one per pixel) as well as the line.
    pub markers: bool,
}

impl<'a> XyPlot<'a> {
    /// Lines only, speeds in km/h, axes from the data.
    pub fn new(series: &'a [XySeries<'a>]) -> Self {
        XyPlot {
            title: None,
            series,
            speed_unit: SpeedAxisUnit::KilometrePerHour,
            x_range: None,
            y_range: None,
            markers: false,
        }
    }

    fn validate(&self, plot: &'static str, x_name: &str) -> Result<(), PlotError> {
        if self.series.is_empty() {
            return Err(input_err(plot, "no series to draw"));
        }
        for (i, s) in self.series.iter().enumerate() {
            let name = format!("series {i} ('{}')", s.label);
            check_finite(plot, &format!("{name} {x_name}"), s.x)?;
            check_len(plot, &format!("{name} speed"), s.y.len(), x_name, s.x.len())?;
            check_finite(plot, &format!("{name} speed"), s.y)?;
        }
        check_range(plot, "x_range", self.x_range, false)?;
        check_range(plot, "y_range", self.y_range, false)
    }

    fn ranges(
        &self,
        plot: &'static str,
        x_name: &str,
        x_from_zero: bool,
        y: YQuantity,
    ) -> Result<Ranges, PlotError> {
        self.validate(plot, x_name)?;
        let k = y.scale(self.speed_unit);
        let (mut xs, mut ys) = (None, None);
        for s in self.series {
            xs = merge(xs, extent(s.x));
            ys = merge(ys, extent(s.y));
        }
        let from_zero = |(a, b): (f64, f64)| {
            if a >= 0.0 && a < 0.3 * b {
                (0.0, b)
            } else {
                (a, b)
            }
        };
        let (x0, x1) = xs.unwrap_or((0.0, 1.0));
        let x = self.x_range.unwrap_or_else(|| {
            if x_from_zero {
                let pad = 0.04 * (x1 - x0);
                nice_range(from_zero((x0 - pad, x1 + pad)))
            } else if x1 > x0 {
                (x0, x1)
            } else {
                nice_range((x0, x1))
            }
        });
        let (y0, y1) = ys.unwrap_or((0.0, 1.0));
        let pad = 0.04 * (y1 - y0) * k;
        // Speeds are never negative (the models stop, they do not reverse): the axis starts at
        // 0 at the lowest, however the padding falls. A gap goes below 0 only when the data do
        // (a collision).
        let floor = match y {
            YQuantity::Speed => 0.0,
            YQuantity::Gap => (y0 * k).min(0.0),
        };
        let y = self.y_range.unwrap_or_else(|| {
            let (lo, hi) = nice_range(from_zero(((y0 * k - pad).max(floor), y1 * k + pad)));
            (lo.max(floor), hi)
        });
        Ok(Ranges { x, y })
    }

    /// Axis ranges of the speed–spacing plot (spacing m, speed in `speed_unit`) when none are
    /// fixed.
    pub fn auto_ranges_speed_spacing(&self) -> Result<Ranges, PlotError> {
        self.ranges(SPACING_PLOT, "spacing", true, YQuantity::Speed)
    }

    /// Axis ranges of the speed–time plot (time s, speed in `speed_unit`) when none are fixed.
    pub fn auto_ranges_speed_time(&self) -> Result<Ranges, PlotError> {
        self.ranges(TIME_PLOT, "t", false, YQuantity::Speed)
    }

    /// Axis ranges of the gap–time plot (time s, gap m) when none are fixed.
    pub fn auto_ranges_gap_time(&self) -> Result<Ranges, PlotError> {
        self.ranges(GAP_PLOT, "t", false, YQuantity::Gap)
    }
}

const SPACING_PLOT: &str = "speed-spacing plot";
const TIME_PLOT: &str = "speed-time plot";
const GAP_PLOT: &str = "gap-time plot";

/// What the y values of an [`XyPlot`] are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum YQuantity {
    /// Speed, m/s in the data, drawn in the plot's `speed_unit`.
    Speed,
    /// Gap (bumper to bumper), m.
    Gap,
}

impl YQuantity {
    fn scale(self, unit: SpeedAxisUnit) -> f64 {
        match self {
            YQuantity::Speed => unit.per_ms(),
            YQuantity::Gap => 1.0,
        }
    }
    fn axis(self, unit: SpeedAxisUnit) -> (String, &'static str) {
        match self {
            YQuantity::Speed => (format!("Speed ({})", unit.name()), unit.name()),
            YQuantity::Gap => ("Gap, bumper to bumper (m)".into(), "m"),
        }
    }
}

/// Speed (y, km/h or m/s) against spacing (x, front to front, m) of each series: the state of a
/// follower moves along the line (Figure 8 c/d). A series whose states all fall within a few
/// pixels (deterministic Newell: one point) is marked with a dot so it stays visible.
pub fn draw_speed_spacing<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &XyPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(SPACING_PLOT, area)?;
    let r = plot.auto_ranges_speed_spacing()?;
    draw_xy(area, plot, style, dim, r, &SPACING_AXIS, YQuantity::Speed)
}

/// Speed (y, km/h or m/s) against time (x, s) of each series, e.g. a follower and its leader
/// (Figure 8 a/b).
pub fn draw_speed_time<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &XyPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(TIME_PLOT, area)?;
    let r = plot.auto_ranges_speed_time()?;
    draw_xy(area, plot, style, dim, r, &TIME_AXIS, YQuantity::Speed)
}

/// Gap (y, bumper to bumper, m: `XySeries::y` holds gaps here) against time (x, s) of each
/// series: the traced followers' gaps to the car ahead (Figure 8 a/b, which draws the gap
/// under the speeds). `speed_unit` is not used.
pub fn draw_gap_time<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &XyPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(GAP_PLOT, area)?;
    let r = plot.auto_ranges_gap_time()?;
    draw_xy(area, plot, style, dim, r, &TIME_AXIS, YQuantity::Gap)
}

/// What differs between the two charts.
struct XAxis {
    desc: &'static str,
    unit: &'static str,
    /// Legend corners to try, best first.
    order: [LegendCorner; 4],
    /// Thin lines (the plane, where a noisy state scribbles over itself).
    thin: bool,
}

const SPACING_AXIS: XAxis = XAxis {
    desc: "Spacing (m)",
    unit: "m",
    order: [
        LegendCorner::LowerRight,
        LegendCorner::UpperLeft,
        LegendCorner::UpperRight,
        LegendCorner::LowerLeft,
    ],
    thin: true,
};

const TIME_AXIS: XAxis = XAxis {
    desc: "Time (s)",
    unit: "s",
    order: [
        LegendCorner::UpperRight,
        LegendCorner::LowerRight,
        LegendCorner::UpperLeft,
        LegendCorner::LowerLeft,
    ],
    thin: false,
};

fn draw_xy<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &XyPlot<'_>,
    style: &PlotStyle,
    dim: (u32, u32),
    r: Ranges,
    axis: &XAxis,
    quantity: YQuantity,
) -> Result<ChartMapping, PlotError> {
    let (x_desc, x_unit, order, thin) = (axis.desc, axis.unit, axis.order, axis.thin);
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let (y_desc, y_unit) = quantity.axis(plot.speed_unit);
    let desc = (x_desc, y_desc.as_ref());
    let (mut chart, map) = linear_axes(
        &inner,
        &m,
        style,
        (r.x, r.y),
        desc,
        (x_unit, y_unit),
        |_| Ok(()),
    )?;
    let k = quantity.scale(plot.speed_unit);
    let len = (m.font * 1.6) as i32;
    for (i, s) in plot.series.iter().enumerate() {
        let c = s.colour.unwrap_or_else(|| style.series_colour(i));
        let st = ShapeStyle::from(&c).stroke_width(m.line + u32::from(!thin));
        let pts: Vec<(f64, f64)> = s.x.iter().zip(s.y).map(|(&x, &y)| (x, y * k)).collect();
        let pieces = clip_polyline(pts.iter().copied(), r.x, r.y);
        chart
            .draw_series(
                pieces
                    .into_iter()
                    .map(|p| PathElement::new(thin_to_pixels(p, &map), st)),
            )?
            .label(s.label)
            .legend(move |c| legend_line(c, len, st));
        let dots = visible_points(pts.iter().copied(), &map);
        if plot.markers {
            chart.draw_series(dots.iter().map(|&p| Circle::new(p, m.marker, c.filled())))?;
        }
        let px: Vec<(i32, i32)> = dots.iter().map(|&p| map.to_pixel(p)).collect();
        let spread = |f: fn(&(i32, i32)) -> i32| {
            px.iter().map(f).max().unwrap_or(0) - px.iter().map(f).min().unwrap_or(0)
        };
        if !px.is_empty() && spread(|p| p.0) <= 3 && spread(|p| p.1) <= 3 {
            chart.draw_series(std::iter::once(Circle::new(
                dots[0],
                m.marker + 2,
                c.filled(),
            )))?;
        }
    }
    let longest = plot
        .series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    let lines: Vec<(Vec<(f64, f64)>, usize)> = plot
        .series
        .iter()
        .map(|s| {
            let step = (s.x.len() / 4000).max(1);
            let line = s.x.iter().zip(s.y).step_by(step);
            (line.map(|(&x, &y)| (x, y * k)).collect(), 1)
        })
        .collect();
    let corner = pick_corner(style, &m, &map, plot.series.len(), longest, &lines, order);
    draw_legend(&mut chart, &m, style, corner)?;
    Ok(map)
}
