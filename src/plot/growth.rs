//! Growth along the platoon, drawn: the per-link amplification Γᵢ = σᵢ / σᵢ₋₁
//! against car number with its seed band and the line Γ = 1 ([`draw_amplification`],
//! `analysis::growth`), and Welch's empirical transfer from car K − 1 to car K, its gain
//! against ω beside the model's linear |H(jω)| (eq. 10) and its coherence below
//! ([`draw_transfer`], `analysis::spectral`).

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::common::{check_area, check_range, input_err, LegendCorner, PlotError, PlotStyle};
use super::frame::{
    builder, draw_legend, draw_mesh, frame, legend_line, linear_chart, log_tick_format,
    pick_corner, tick_format,
};
use super::mapping::{clip_polyline, decade_range, nice_range, ChartMapping};

/// (x, y) axis ranges.
type AxisRanges = ((f64, f64), (f64, f64));

const GAMMA_PLOT: &str = "amplification plot";
const TRANSFER_PLOT: &str = "transfer plot";

/// The x axis of the amplification plot.
pub const AMPLIFICATION_X: &str = "Car number i (the link from car i − 1 to car i)";
/// The y axis of the amplification plot.
pub const AMPLIFICATION_Y: &str = "Amplification Γᵢ = σᵢ / σᵢ₋₁";
/// The y axis of the amplification plot of the peak-to-peak speed amplitudes.
pub const AMPLITUDE_RATIO_Y: &str = "Peak-to-peak ratio Aᵢ / Aᵢ₋₁";
/// The x axis of the transfer plot.
pub const TRANSFER_X: &str = "Angular frequency ω (rad/s)";
/// The y axis of the transfer plot's gain.
pub const TRANSFER_GAIN_Y: &str = "Gain |S_xy| / S_xx";
/// The y axis of the transfer plot's coherence.
pub const TRANSFER_COHERENCE_Y: &str = "Coherence";

/// Input of [`draw_amplification`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmplificationPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// Legend text of the curve, e.g. "IDM: mean over 5 seeds".
    pub label: &'a str,
    /// The car number of each link (2 = the first follower).
    pub cars: &'a [f64],
    /// Γ of each link (NaN: none, e.g. a leader at constant speed).
    pub gamma: &'a [f64],
    /// Its s.d. over seeds, drawn as the band mean ± s.d.
    pub sd: Option<&'a [f64]>,
    /// `None`: the palette's first colour.
    pub colour: Option<RGBColor>,
    /// The y axis: [`AMPLIFICATION_Y`] (the std of speed) or [`AMPLITUDE_RATIO_Y`].
    pub y_axis: &'a str,
}

impl AmplificationPlot<'_> {
    fn validate(&self) -> Result<(), PlotError> {
        let n = self.cars.len();
        if n == 0 {
            return Err(input_err(
                GAMMA_PLOT,
                "no links to draw (a platoon of one car)",
            ));
        }
        if self.gamma.len() != n || self.sd.is_some_and(|s| s.len() != n) {
            return Err(input_err(
                GAMMA_PLOT,
                format!(
                    "{n} cars but {} values of Γ and {} s.d.",
                    self.gamma.len(),
                    self.sd.map_or(n, <[f64]>::len)
                ),
            ));
        }
        if let Some(i) = self.cars.iter().position(|c| !c.is_finite()) {
            return Err(input_err(GAMMA_PLOT, format!("car {i} is not finite")));
        }
        Ok(())
    }

    /// (x, y) ranges: the cars, and Γ with its band and 1.
    pub fn ranges(&self) -> Result<AxisRanges, PlotError> {
        self.validate()?;
        let (mut lo, mut hi) = (1.0f64, 1.0f64);
        for (j, g) in self.gamma.iter().enumerate() {
            let s = self.sd.map_or(0.0, |s| s[j]);
            let s = if s.is_finite() { s } else { 0.0 };
            if g.is_finite() {
                lo = lo.min(g - s);
                hi = hi.max(g + s);
            }
        }
        let pad = 0.08 * (hi - lo).max(0.05);
        let first = self.cars.iter().copied().fold(f64::INFINITY, f64::min);
        let last = self.cars.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok((
            (first - 0.5, last + 0.5),
            nice_range(((lo - pad).max(0.0), hi + pad * 3.0)),
        ))
    }
}

/// The runs of consecutive links (indices) with a finite Γ.
fn finite_runs(gamma: &[f64]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new()];
    for (j, g) in gamma.iter().enumerate() {
        if g.is_finite() {
            out.last_mut().expect("one run at least").push(j);
        } else if !out.last().expect("one run at least").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// Draws Γᵢ against car number: the seed band (mean ± s.d.), the curve with a marker at each
/// link, and the dashed line Γ = 1 (above it a disturbance grew from car i − 1 to car i).
pub fn draw_amplification<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &AmplificationPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(GAMMA_PLOT, area)?;
    let (x, y) = plot.ranges()?;
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let desc = (AMPLIFICATION_X, plot.y_axis);
    let mut chart = linear_chart(&inner, &m, x, y)?;
    // Cars are whole: a tick between two cars has no label.
    let car_fmt = |v: &f64| {
        if (v - v.round()).abs() < 1e-9 {
            format!("{v:.0}")
        } else {
            String::new()
        }
    };
    draw_mesh(
        &mut chart,
        &m,
        style,
        desc.0,
        desc.1,
        &car_fmt,
        &tick_format(y.1 - y.0),
    )?;
    let map = ChartMapping::of(&chart, (x.0, x.1, false), (y.0, y.1, false), ("", ""));
    let c = plot.colour.unwrap_or_else(|| style.series_colour(0));
    let len = (m.font * 1.6) as i32;
    let runs = finite_runs(plot.gamma);
    if let Some(sd) = plot.sd {
        let half = |j: usize| {
            if sd[j].is_finite() {
                sd[j].max(0.0)
            } else {
                0.0
            }
        };
        for run in &runs {
            let mut poly: Vec<(f64, f64)> = run
                .iter()
                .map(|&j| (plot.cars[j], plot.gamma[j] + half(j)))
                .collect();
            poly.extend(
                run.iter()
                    .rev()
                    .map(|&j| (plot.cars[j], plot.gamma[j] - half(j))),
            );
            chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.22).filled())))?;
        }
        chart
            .draw_series(std::iter::empty::<Polygon<(f64, f64)>>())?
            .label("mean ± s.d. over seeds")
            .legend(move |(px, py)| {
                Rectangle::new([(px, py - 5), (px + len, py + 5)], c.mix(0.3).filled())
            });
    }
    let one = ShapeStyle::from(&RGBColor(80, 80, 80)).stroke_width(m.line);
    let dash = (m.font * 0.5) as u32;
    chart
        .draw_series(std::iter::once(DashedPathElement::new(
            vec![(x.0, 1.0), (x.1, 1.0)],
            dash,
            dash,
            one,
        )))?
        .label("Γ = 1 (no growth)")
        .legend(move |(px, py)| DashedPathElement::new(vec![(px, py), (px + len, py)], 4, 3, one));
    let st = ShapeStyle::from(&c).stroke_width(m.line + 1);
    let runs: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| r.iter().map(|&j| (plot.cars[j], plot.gamma[j])).collect())
        .collect();
    for run in &runs {
        chart.draw_series(std::iter::once(PathElement::new(run.clone(), st)))?;
    }
    let marker = m.marker + 1;
    chart
        .draw_series(
            runs.iter()
                .flatten()
                .map(|&p| Circle::new(p, marker, c.filled())),
        )?
        .label(plot.label)
        .legend(move |p| legend_line(p, len, st));
    let lines: Vec<(Vec<(f64, f64)>, usize)> = runs.into_iter().map(|r| (r, 3)).collect();
    let longest = plot.label.chars().count().max(22);
    let order = [
        LegendCorner::UpperRight,
        LegendCorner::UpperLeft,
        LegendCorner::LowerRight,
        LegendCorner::LowerLeft,
    ];
    let corner = pick_corner(style, &m, &map, 3, longest, &lines, order);
    draw_legend(&mut chart, &m, style, corner)?;
    Ok(map)
}

/// Input of [`draw_transfer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// Legend text of the estimate, e.g. "Welch estimate, car 1 → 2".
    pub label: &'a str,
    /// Angular frequencies, rad/s (> 0).
    pub omega: &'a [f64],
    /// The estimate's gain at each ω.
    pub gain: &'a [f64],
    /// The estimate's coherence at each ω, 0 to 1.
    pub coherence: &'a [f64],
    /// The model's linear |H(jω)| at each ω and its legend text, where it has one.
    pub theory: Option<(&'a str, &'a [f64])>,
    /// Fixed ω axis (min > 0); `None`: whole decades from the lowest ω to 5 rad/s at most.
    pub omega_range: Option<(f64, f64)>,
    /// `None`: the palette's first colour.
    pub colour: Option<RGBColor>,
}

impl TransferPlot<'_> {
    fn validate(&self) -> Result<(), PlotError> {
        let n = self.omega.len();
        if n == 0 {
            return Err(input_err(TRANSFER_PLOT, "no frequencies to draw"));
        }
        let th = self.theory.map_or(n, |t| t.1.len());
        if self.gain.len() != n || self.coherence.len() != n || th != n {
            return Err(input_err(
                TRANSFER_PLOT,
                format!(
                    "{n} ω values but {} gains, {} coherences and {th} theory gains",
                    self.gain.len(),
                    self.coherence.len()
                ),
            ));
        }
        if let Some(i) = self.omega.iter().position(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(input_err(
                TRANSFER_PLOT,
                format!("ω[{i}] is {}: a log axis needs ω > 0", self.omega[i]),
            ));
        }
        check_range(TRANSFER_PLOT, "omega_range", self.omega_range, true)
    }

    /// (ω, gain) ranges: the ω axis, and the gain from 0 to above 1, the theory and the
    /// estimate where its coherence is at least 0.5 (a noise-dominated gain does not set it).
    pub fn ranges(&self) -> Result<AxisRanges, PlotError> {
        self.validate()?;
        let n = self.omega.len();
        let x = self.omega_range.unwrap_or_else(|| {
            decade_range((self.omega[0], self.omega[n - 1].min(5.0).max(self.omega[0])))
        });
        let inside = |i: usize| self.omega[i] >= x.0 && self.omega[i] <= x.1;
        let mut top = 1.0f64;
        for i in (0..n).filter(|&i| inside(i)) {
            if self.coherence[i] >= 0.5 && self.gain[i].is_finite() {
                top = top.max(self.gain[i]);
            }
            if let Some((_, t)) = self.theory {
                if t[i].is_finite() {
                    top = top.max(t[i]);
                }
            }
        }
        Ok((x, nice_range((0.0, top * 1.3))))
    }
}

/// Draws the transfer estimate: on top its gain against ω (log axis) with the model's linear
/// |H(jω)| (black) and the dashed line |H| = 1, below its coherence on the same ω axis. The
/// mapping returned is the gain chart's.
pub fn draw_transfer<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &TransferPlot<'_>,
    style: &PlotStyle,
) -> Result<ChartMapping, PlotError> {
    let dim = check_area(TRANSFER_PLOT, area)?;
    let (x, y) = plot.ranges()?;
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let h = inner.dim_in_pixel().1;
    let (top, bottom) = inner.split_vertically((h as f64 * 0.64) as u32);
    let c = plot.colour.unwrap_or_else(|| style.series_colour(0));
    let st = ShapeStyle::from(&c).stroke_width(m.line + 1);
    let len = (m.font * 1.6) as i32;
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        plot.omega
            .iter()
            .zip(v)
            .map(|(&w, &g)| (w, if g.is_finite() { g } else { f64::NAN }))
            .collect()
    };
    let pieces = |v: &[f64], yr: (f64, f64)| -> Vec<Vec<(f64, f64)>> {
        pts(v)
            .split(|p| !p.1.is_finite())
            .flat_map(|run| clip_polyline(run.iter().copied(), x, yr))
            .collect()
    };

    let mut gain = builder(&top, &m).build_cartesian_2d((x.0..x.1).log_scale(), y.0..y.1)?;
    draw_mesh(
        &mut gain,
        &m,
        style,
        TRANSFER_X,
        TRANSFER_GAIN_Y,
        &log_tick_format,
        &tick_format(y.1 - y.0),
    )?;
    let map = ChartMapping::of(&gain, (x.0, x.1, true), (y.0, y.1, false), ("rad/s", ""));
    let one = ShapeStyle::from(&RGBColor(80, 80, 80)).stroke_width(m.line);
    let dash = (m.font * 0.5) as u32;
    gain.draw_series(std::iter::once(DashedPathElement::new(
        vec![(x.0, 1.0), (x.1, 1.0)],
        dash,
        dash,
        one,
    )))?
    .label("|H| = 1")
    .legend(move |(px, py)| DashedPathElement::new(vec![(px, py), (px + len, py)], 4, 3, one));
    let est = pieces(plot.gain, y);
    gain.draw_series(est.iter().map(|p| PathElement::new(p.clone(), st)))?
        .label(plot.label)
        .legend(move |p| legend_line(p, len, st));
    let mut lines: Vec<(Vec<(f64, f64)>, usize)> = est.into_iter().map(|p| (p, 1)).collect();
    let mut entries = 2;
    let mut longest = plot.label.chars().count();
    if let Some((label, t)) = plot.theory {
        let th = ShapeStyle::from(&BLACK).stroke_width(m.line + 1);
        let tp = pieces(t, y);
        gain.draw_series(tp.iter().map(|p| PathElement::new(p.clone(), th)))?
            .label(label)
            .legend(move |p| legend_line(p, len, th));
        lines.extend(tp.into_iter().map(|p| (p, 3)));
        entries += 1;
        longest = longest.max(label.chars().count());
    }
    let order = [
        LegendCorner::UpperLeft,
        LegendCorner::UpperRight,
        LegendCorner::LowerLeft,
        LegendCorner::LowerRight,
    ];
    let corner = pick_corner(style, &m, &map, entries, longest, &lines, order);
    draw_legend(&mut gain, &m, style, corner)?;

    let mut coh = builder(&bottom, &m).build_cartesian_2d((x.0..x.1).log_scale(), 0.0..1.0)?;
    draw_mesh(
        &mut coh,
        &m,
        style,
        TRANSFER_X,
        TRANSFER_COHERENCE_Y,
        &log_tick_format,
        &tick_format(1.0),
    )?;
    coh.draw_series(
        pieces(plot.coherence, (0.0, 1.0))
            .into_iter()
            .map(|p| PathElement::new(p, st)),
    )?;
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(w: u32, h: u32) -> Vec<u8> {
        vec![0; (w * h * 3) as usize]
    }

    #[test]
    fn gamma_ranges_hold_the_band_and_one() {
        let p = AmplificationPlot {
            title: None,
            label: "x",
            cars: &[2.0, 3.0, 4.0],
            gamma: &[f64::NAN, 1.4, 0.9],
            sd: Some(&[f64::NAN, 0.2, 0.1]),
            colour: None,
            y_axis: AMPLIFICATION_Y,
        };
        let (x, y) = p.ranges().unwrap();
        assert_eq!(x, (1.5, 4.5));
        assert!(y.0 <= 0.8 && y.1 >= 1.6, "{y:?}");
        assert_eq!(finite_runs(p.gamma), vec![vec![1, 2]]);
        let bad = AmplificationPlot { gamma: &[1.0], ..p };
        assert!(bad
            .ranges()
            .unwrap_err()
            .to_string()
            .contains("3 cars but 1"));
    }

    #[test]
    fn transfer_gain_range_ignores_incoherent_noise() {
        let p = TransferPlot {
            title: None,
            label: "est",
            omega: &[0.01, 0.1, 1.0],
            gain: &[1.0, 1.5, 40.0],
            coherence: &[1.0, 1.0, 0.1],
            theory: Some(("th", &[1.0, 1.4, 0.2])),
            omega_range: None,
            colour: None,
        };
        let (x, y) = p.ranges().unwrap();
        assert_eq!(x, (0.01, 1.0));
        assert!(y.1 >= 1.5 * 1.3 && y.1 < 5.0, "{y:?}");
        let bad = TransferPlot {
            omega: &[0.0, 0.1, 1.0],
            ..p
        };
        assert!(bad.ranges().is_err());
    }

    #[test]
    fn both_plots_draw() {
        crate::plot::register_bundled_font().unwrap();
        let (w, h) = (600, 400);
        let mut buf = png(w, h);
        {
            let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let p = AmplificationPlot {
                title: Some("Γ"),
                label: "IDM",
                cars: &[2.0, 3.0, 4.0],
                gamma: &[1.1, 1.2, 0.9],
                sd: Some(&[0.1, 0.1, 0.1]),
                colour: None,
                y_axis: AMPLIFICATION_Y,
            };
            let map = draw_amplification(&area, &p, &PlotStyle::default()).unwrap();
            let (px, py) = map.to_pixel((3.0, 1.2));
            let (cx, cy) = map.to_data((px, py)).unwrap();
            assert!((cx - 3.0).abs() < 0.05 && (cy - 1.2).abs() < 0.05);
        }
        let mut buf = png(w, h);
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let omega: Vec<f64> = (1..200).map(|k| 0.01 * k as f64).collect();
        let gain: Vec<f64> = omega.iter().map(|w| 1.0 / (1.0 + w)).collect();
        let coh = vec![0.99; omega.len()];
        let p = TransferPlot {
            title: None,
            label: "est",
            omega: &omega,
            gain: &gain,
            coherence: &coh,
            theory: Some(("|H(jω)|", &gain)),
            omega_range: None,
            colour: None,
        };
        draw_transfer(&area, &p, &PlotStyle::default()).unwrap();
    }
}
