//! Standard deviation of speed versus car number (Figures 4b, 7, 9b–12b): each series' seed-mean
//! curve with its mean ± s.d. band over seeds and optional exponential fit, over the field
//! reference (the paper's merged fit by default).

use crate::analysis::{ExpCurve, PAPER_FIT};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::common::{
    check_area, check_finite, check_len, check_range, input_err, LegendCorner, PlotError, PlotStyle,
};
use super::frame::{draw_legend, frame, legend_line, linear_axes, pick_corner};
use super::mapping::{
    clip_polyline, extent, merge, nice_range, thin_to_pixels, visible_points, ChartMapping, Ranges,
};

const PLOT: &str = "std plot";

/// An axis fitted to the series takes the reference in too unless its top is more than this
/// many times the series' top.
pub const REFERENCE_SQUEEZE: f64 = 3.0;

/// Fails unless the curve y = a·exp(−x/x0) + y0 has finite parameters and x0 ≠ 0.
fn check_curve(c: &ExpCurve, what: &str) -> Result<(), PlotError> {
    if !(c.a.is_finite() && c.x0.is_finite() && c.y0.is_finite()) || c.x0 == 0.0 {
        return Err(input_err(
            PLOT,
            format!(
                "{what} (a {}, x0 {}, y0 {}) needs finite parameters and x0 ≠ 0",
                c.a, c.x0, c.y0
            ),
        ));
    }
    Ok(())
}

/// One std curve: per-car mean over seeds (m/s), its s.d. over seeds, an optional fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StdSeries<'a> {
    /// Legend text, e.g. "2D-IDM (20 seeds)".
    pub label: &'a str,
    /// Car numbers (1 = leader); `None` means 1, 2, …, n.
    pub cars: Option<&'a [f64]>,
    /// Std of speed of each car, mean over seeds, m/s.
    pub mean: &'a [f64],
    /// Standard deviation of that std over seeds, m/s: the band mean ± sd.
    pub sd: Option<&'a [f64]>,
    /// Exponential fit of this curve (`analysis::fit_exponential(..).curve()`), drawn dashed.
    pub fit: Option<ExpCurve>,
    /// `None`: the style's palette colour for the series' index.
    pub colour: Option<RGBColor>,
}

impl<'a> StdSeries<'a> {
    /// A bare curve over cars 1..=n.
    pub fn new(label: &'a str, mean: &'a [f64]) -> Self {
        StdSeries {
            label,
            cars: None,
            mean,
            sd: None,
            fit: None,
            colour: None,
        }
    }

    fn car(&self, i: usize) -> f64 {
        match self.cars {
            Some(c) => c[i],
            None => (i + 1) as f64,
        }
    }
}

/// The field data the curves are compared with (drawn black).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StdReference<'a> {
    /// No reference.
    None,
    /// A fitted curve, e.g. [`PAPER_FIT`] (`analysis::fit`).
    Curve {
        /// Legend text.
        label: &'a str,
        /// The curve, std in m/s against car number.
        curve: ExpCurve,
    },
    /// Measured std per car (m/s), e.g. from NGSIM; `cars: None` means 1..=n.
    Points {
        /// Legend text.
        label: &'a str,
        /// Car number of each point; `None`: 1..=n.
        cars: Option<&'a [f64]>,
        /// s.d. of speed per point, m/s.
        std: &'a [f64],
    },
}

impl Default for StdReference<'_> {
    fn default() -> Self {
        StdReference::Curve {
            label: "field (paper fit)",
            curve: PAPER_FIT,
        }
    }
}

/// Input of [`draw_std_curves`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StdPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The simulated curves.
    pub series: &'a [StdSeries<'a>],
    /// The field data drawn with them.
    pub reference: StdReference<'a>,
    /// Fixed car-number axis (e.g. shared by several panels); `None`: from the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed std axis, m/s; `None`: from 0 to the data's top.
    pub y_range: Option<(f64, f64)>,
    /// Draw a marker at each car (off for crowded overlays).
    pub markers: bool,
}

impl<'a> StdPlot<'a> {
    /// Curves over the default reference (the paper's fit), axes from the data, markers on.
    pub fn new(series: &'a [StdSeries<'a>]) -> Self {
        StdPlot {
            title: None,
            series,
            reference: StdReference::default(),
            x_range: None,
            y_range: None,
            markers: true,
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        let ref_points = matches!(self.reference, StdReference::Points { .. });
        if self.series.is_empty() && !ref_points {
            return Err(input_err(PLOT, "no std curve to draw (series is empty)"));
        }
        for (i, s) in self.series.iter().enumerate() {
            let name = format!("series {i} ('{}')", s.label);
            check_finite(PLOT, &format!("{name} mean"), s.mean)?;
            if let Some(c) = s.cars {
                check_len(PLOT, &format!("{name} cars"), c.len(), "mean", s.mean.len())?;
                check_finite(PLOT, &format!("{name} cars"), c)?;
            }
            if let Some(sd) = s.sd {
                check_len(PLOT, &format!("{name} sd"), sd.len(), "mean", s.mean.len())?;
                check_finite(PLOT, &format!("{name} sd"), sd)?;
                if let Some(j) = sd.iter().position(|&v| v < 0.0) {
                    return Err(input_err(
                        PLOT,
                        format!("{name} sd[{j}] is {} (negative)", sd[j]),
                    ));
                }
            }
            if let Some(f) = s.fit {
                check_curve(&f, &format!("{name} fit"))?;
            }
        }
        match self.reference {
            StdReference::None => {}
            StdReference::Curve { curve, .. } => check_curve(&curve, "reference curve")?,
            StdReference::Points { cars, std, .. } => {
                check_finite(PLOT, "reference std", std)?;
                if let Some(c) = cars {
                    check_len(PLOT, "reference cars", c.len(), "reference std", std.len())?;
                    check_finite(PLOT, "reference cars", c)?;
                }
            }
        }
        check_range(PLOT, "x_range", self.x_range, false)?;
        check_range(PLOT, "y_range", self.y_range, false)
    }

    /// The axis ranges this plot uses when none are fixed (car number, m/s); feed several to
    /// [`super::union_ranges`] to share scales between panels.
    pub fn auto_ranges(&self) -> Result<Ranges, PlotError> {
        self.validate()?;
        let mut xs = None;
        for s in self.series {
            xs = merge(
                xs,
                extent(
                    (0..s.mean.len())
                        .map(|i| s.car(i))
                        .collect::<Vec<_>>()
                        .iter(),
                ),
            );
        }
        if let StdReference::Points { cars, std, .. } = self.reference {
            let c: Vec<f64> = (0..std.len())
                .map(|i| cars.map_or((i + 1) as f64, |c| c[i]))
                .collect();
            xs = merge(xs, extent(c.iter()));
        }
        let (mut x0, x1) = xs.unwrap_or((1.0, 95.0));
        if x0 >= 0.0 && x0 <= 0.2 * x1 {
            x0 = 0.0;
        }
        let x = self.x_range.unwrap_or_else(|| nice_range((x0, x1)));
        let mut ys = Some((0.0, 0.0));
        for s in self.series {
            let up: Vec<f64> = match s.sd {
                Some(sd) => s.mean.iter().zip(sd).map(|(m, d)| m + d).collect(),
                None => s.mean.to_vec(),
            };
            ys = merge(ys, extent(up.iter()));
            ys = merge(ys, extent(s.mean.iter()));
        }
        let reference = match self.reference {
            StdReference::Curve { curve, .. } => {
                let v: Vec<f64> = (0..=100)
                    .map(|i| curve.eval(x.0 + (x.1 - x.0) * i as f64 / 100.0))
                    .collect();
                extent(v.iter())
            }
            StdReference::Points { std, .. } => extent(std.iter()),
            StdReference::None => None,
        };
        // The axis fits the series: the reference joins it unless it would squeeze them into
        // the bottom 1/REFERENCE_SQUEEZE of the plot (Figure 7's FVDM at 0.1 m/s under a
        // 7 m/s field curve); it is then drawn clipped at the top. Without series (measured
        // points only) the reference is the data.
        let series_top = ys.map_or(0.0, |y| y.1);
        ys = match reference {
            Some(r) if self.series.is_empty() || r.1 <= REFERENCE_SQUEEZE * series_top => {
                merge(ys, Some(r))
            }
            _ => ys,
        };
        let y = self.y_range.unwrap_or_else(|| {
            let (lo, hi) = ys.unwrap_or((0.0, 1.0));
            nice_range((lo.min(0.0), hi * 1.04))
        });
        Ok(Ranges { x, y })
    }
}

/// Draws std of speed (m/s) versus car number. Layers, bottom to top: each series' band
/// mean ± sd, the reference (black), the seed-mean curves with markers, the fits (dashed, so
/// the markers never hide them);
/// legend top left (where concave curves leave room).
pub fn draw_std_curves<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &StdPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(PLOT, area)?;
    let r = plot.auto_ranges()?;
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let desc = ("Car number (1 = platoon leader)", "Std of speed (m/s)");
    let (mut chart, map) =
        linear_axes(&inner, &m, style, (r.x, r.y), desc, ("", "m/s"), |_| Ok(()))?;
    let colour = |i: usize, s: &StdSeries| s.colour.unwrap_or_else(|| style.series_colour(i));
    let lw = m.line;
    let legend_len = (m.font * 1.6) as i32;

    // 1. bands (plotters clamps polygon vertices onto the frame, which is the band's
    //    intersection with the window)
    let mut any_band = false;
    for (i, s) in plot.series.iter().enumerate() {
        if let Some(sd) = s.sd {
            any_band = true;
            let n = s.mean.len();
            let mut poly: Vec<(f64, f64)> = (0..n).map(|j| (s.car(j), s.mean[j] + sd[j])).collect();
            poly.extend((0..n).rev().map(|j| (s.car(j), s.mean[j] - sd[j])));
            chart.draw_series(std::iter::once(Polygon::new(
                poly,
                colour(i, s).mix(0.22).filled(),
            )))?;
        }
    }
    if any_band {
        chart
            .draw_series(std::iter::empty::<Polygon<(f64, f64)>>())?
            .label("mean ± s.d. over seeds")
            .legend(move |(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + legend_len, y + 5)],
                    RGBColor(120, 120, 120).mix(0.3).filled(),
                )
            });
    }

    // 2. reference, black
    let ref_style = ShapeStyle::from(&BLACK).stroke_width(lw + 1);
    match plot.reference {
        StdReference::None => {}
        StdReference::Curve { label, curve } => {
            let pts = (0..=400).map(|i| {
                let x = r.x.0 + (r.x.1 - r.x.0) * i as f64 / 400.0;
                (x, curve.eval(x))
            });
            let pieces = clip_polyline(pts, r.x, r.y);
            chart
                .draw_series(pieces.into_iter().map(|p| PathElement::new(p, ref_style)))?
                .label(label)
                .legend(move |c| legend_line(c, legend_len, ref_style));
        }
        StdReference::Points { label, cars, std } => {
            let pts = (0..std.len()).map(|i| (cars.map_or((i + 1) as f64, |c| c[i]), std[i]));
            let size = m.marker + 1;
            chart
                .draw_series(
                    visible_points(pts, &map)
                        .into_iter()
                        .map(|p| Circle::new(p, size, BLACK.stroke_width(1))),
                )?
                .label(label)
                .legend(move |(x, y)| {
                    Circle::new((x + legend_len / 2, y), size, BLACK.stroke_width(1))
                });
        }
    }

    // 3. seed-mean curves
    for (i, s) in plot.series.iter().enumerate() {
        let c = colour(i, s);
        let st = ShapeStyle::from(&c).stroke_width(lw + 1);
        let pts: Vec<(f64, f64)> = (0..s.mean.len()).map(|j| (s.car(j), s.mean[j])).collect();
        let pieces = clip_polyline(pts.iter().copied(), r.x, r.y);
        let marker = m.marker;
        let markers = plot.markers;
        chart
            .draw_series(
                pieces
                    .into_iter()
                    .map(|p| PathElement::new(thin_to_pixels(p, &map), st)),
            )?
            .label(s.label)
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (legend_len, 0)], st)
                    + Circle::new(
                        (legend_len / 2, 0),
                        if markers { marker } else { 0 },
                        c.filled(),
                    )
            });
        if plot.markers {
            chart.draw_series(
                visible_points(pts, &map)
                    .into_iter()
                    .map(|p| Circle::new(p, marker, c.filled())),
            )?;
        }
    }

    // 4. fits, dashed, over the curves and their markers (a white under-stroke keeps the
    //    dashes visible on a curve of the same colour)
    let mut any_fit = false;
    for (i, s) in plot.series.iter().enumerate() {
        if let Some(f) = s.fit {
            any_fit = true;
            let (c0, c1) = extent(
                (0..s.mean.len())
                    .map(|j| s.car(j))
                    .collect::<Vec<_>>()
                    .iter(),
            )
            .unwrap_or(r.x);
            let pts = (0..=300).map(|k| {
                let x = c0 + (c1 - c0) * k as f64 / 300.0;
                (x, f.eval(x))
            });
            let st = ShapeStyle::from(&colour(i, s)).stroke_width(lw + 1);
            let halo = ShapeStyle::from(&WHITE.mix(0.85)).stroke_width(lw + 4);
            let dash = (m.font * 0.6) as u32;
            for piece in clip_polyline(pts, r.x, r.y) {
                for style in [halo, st] {
                    chart.draw_series(std::iter::once(DashedPathElement::new(
                        piece.clone(),
                        dash,
                        dash * 2 / 3,
                        style,
                    )))?;
                }
            }
        }
    }
    if any_fit {
        let st = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(lw);
        let dash = (m.font * 0.35) as u32;
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label("exponential fit")
            .legend(move |(x, y)| {
                DashedPathElement::new(vec![(x, y), (x + legend_len, y)], dash, dash, st)
            });
    }

    let mut labels: Vec<&str> = plot.series.iter().map(|s| s.label).collect();
    match plot.reference {
        StdReference::Curve { label, .. } | StdReference::Points { label, .. } => {
            labels.push(label)
        }
        StdReference::None => {}
    }
    if any_band {
        labels.push("mean ± s.d. over seeds");
    }
    if any_fit {
        labels.push("exponential fit");
    }
    let mut lines: Vec<(Vec<(f64, f64)>, usize)> = plot
        .series
        .iter()
        .map(|s| {
            (
                (0..s.mean.len()).map(|j| (s.car(j), s.mean[j])).collect(),
                1,
            )
        })
        .collect();
    match plot.reference {
        StdReference::Curve { curve, .. } => lines.push((
            (0..=200)
                .map(|i| {
                    let x = r.x.0 + (r.x.1 - r.x.0) * i as f64 / 200.0;
                    (x, curve.eval(x))
                })
                .collect(),
            1,
        )),
        StdReference::Points { cars, std, .. } => lines.extend(
            (0..std.len()).map(|i| (vec![(cars.map_or((i + 1) as f64, |c| c[i]), std[i])], 3)),
        ),
        StdReference::None => {}
    }
    let corner = pick_corner(
        style,
        &m,
        &map,
        labels.len(),
        labels.iter().map(|l| l.chars().count()).max().unwrap_or(0),
        &lines,
        [
            LegendCorner::UpperLeft,
            LegendCorner::LowerRight,
            LegendCorner::UpperRight,
            LegendCorner::LowerLeft,
        ],
    );
    draw_legend(&mut chart, &m, style, corner)?;
    Ok(map)
}
