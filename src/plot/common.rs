//! What every chart shares: errors, style and palette, and the input checks. The pixel↔data
//! mapping, ranges and clipping are in [`super::mapping`], the frame (title, axes, grid,
//! legend) in [`super::frame`].

use plotters::chart::SeriesLabelPosition;
use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;
use serde::Serialize;

/// Why a chart was not drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// The data can't be plotted: `plot` names the chart, `reason` says what and where.
    Input {
        /// The chart, e.g. "std plot".
        plot: &'static str,
        /// What is wrong and where.
        reason: String,
    },
    /// The backend failed (canvas, bitmap, font).
    Drawing(String),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Input { plot, reason } => write!(f, "{plot}: {reason}"),
            PlotError::Drawing(msg) => write!(f, "drawing failed: {msg}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Drawing(e.to_string())
    }
}

pub(crate) fn input_err(plot: &'static str, reason: impl Into<String>) -> PlotError {
    PlotError::Input {
        plot,
        reason: reason.into(),
    }
}

/// Series colours (Tableau 10, matplotlib's default cycle): distinct on white and in the overlay
/// of several panels. The field reference is always black, flagged trajectories blue.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of a speed on the trajectory colour scale: `frac` = 0 (slowest, dark red) through
/// orange and gold to 1 (fastest, dark green); clamped to [0, 1]. Blue is kept free for flagged
/// trajectories.
pub fn speed_colour(frac: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (170.0, 0.0, 0.0)),
        (0.25, (235.0, 75.0, 0.0)),
        (0.5, (225.0, 175.0, 0.0)),
        (0.75, (100.0, 175.0, 30.0)),
        (1.0, (0.0, 110.0, 50.0)),
    ];
    let f = if frac.is_nan() {
        0.0
    } else {
        frac.clamp(0.0, 1.0)
    };
    let mut i = 0;
    while i + 2 < STOPS.len() && f > STOPS[i + 1].0 {
        i += 1;
    }
    let (f0, c0) = STOPS[i];
    let (f1, c1) = STOPS[i + 1];
    let w = (f - f0) / (f1 - f0);
    let mix = |a: f64, b: f64| (a + (b - a) * w).round() as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

/// Look of a chart. `Default` scales text and lines with the drawing area, so one style reads
/// well on a 500×350 panel and on a 1000×700 export.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotStyle {
    /// Font family name (the canvas' CSS family; natively the name registered with plotters).
    pub font_family: String,
    /// Text height in px; `None` scales with the area (13 px at 500×350, 20 px at 1000×700).
    pub font_px: Option<f64>,
    /// Series line width in px; `None` scales with the area (1 px small, 2 px from 800 px wide).
    pub line_px: Option<u32>,
    /// Background fill.
    pub background: RGBColor,
    /// Series colours, used in order (cycled).
    pub palette: Vec<RGBColor>,
    /// Where the legend goes; `None` picks each chart's default corner.
    pub legend: Option<LegendCorner>,
}

/// Corner for the legend box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LegendCorner {
    /// Top left.
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

impl Default for PlotStyle {
    fn default() -> Self {
        PlotStyle {
            font_family: "sans-serif".into(),
            font_px: None,
            line_px: None,
            background: WHITE,
            palette: PALETTE.to_vec(),
            legend: None,
        }
    }
}

impl PlotStyle {
    /// The colour of series `i` (palette cycled; black if the palette is empty).
    pub fn series_colour(&self, i: usize) -> RGBColor {
        if self.palette.is_empty() {
            BLACK
        } else {
            self.palette[i % self.palette.len()]
        }
    }

    pub(crate) fn metrics(&self, (w, h): (u32, u32)) -> Metrics {
        let auto = (w as f64 / 50.0).min(h as f64 / 35.0).clamp(13.0, 20.0);
        let font = self.font_px.unwrap_or(auto).max(6.0);
        let line = self.line_px.unwrap_or(if w >= 800 { 2 } else { 1 }).max(1);
        Metrics {
            font,
            line,
            marker: ((font / 5.0).round() as u32).max(2),
            w,
            h,
        }
    }

    pub(crate) fn text(&self, px: f64) -> TextStyle<'_> {
        (self.font_family.as_str(), px).into_font().color(&BLACK)
    }

    pub(crate) fn legend_position(&self, default: LegendCorner) -> SeriesLabelPosition {
        match self.legend.unwrap_or(default) {
            LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
            LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
        }
    }
}

/// Sizes derived from the area and the style.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Metrics {
    pub font: f64,
    pub line: u32,
    pub marker: u32,
    pub w: u32,
    pub h: u32,
}

/// Fails on an empty slice or the first non-finite value, naming it.
pub(crate) fn check_finite(plot: &'static str, what: &str, v: &[f64]) -> Result<(), PlotError> {
    if v.is_empty() {
        return Err(input_err(plot, format!("{what} is empty")));
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(input_err(
            plot,
            format!("{what}[{i}] is {} (not finite)", v[i]),
        )),
        None => Ok(()),
    }
}

pub(crate) fn check_len(
    plot: &'static str,
    what: &str,
    len: usize,
    of: &str,
    expected: usize,
) -> Result<(), PlotError> {
    if len == expected {
        Ok(())
    } else {
        Err(input_err(
            plot,
            format!("{what} has {len} values but {of} has {expected}"),
        ))
    }
}

/// Checks a user-given axis range.
pub(crate) fn check_range(
    plot: &'static str,
    what: &str,
    r: Option<(f64, f64)>,
    positive: bool,
) -> Result<(), PlotError> {
    if let Some((a, b)) = r {
        if !(a.is_finite() && b.is_finite() && a < b) || (positive && a <= 0.0) {
            return Err(input_err(
                plot,
                format!(
                    "{what} ({a}, {b}) must be finite with min < max{}",
                    if positive { " and min > 0" } else { "" }
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn check_area<DB: DrawingBackend>(
    plot: &'static str,
    area: &DrawingArea<DB, Shift>,
) -> Result<(u32, u32), PlotError> {
    let (w, h) = area.dim_in_pixel();
    if w < 160 || h < 120 {
        return Err(input_err(
            plot,
            format!("the drawing area is {w}×{h} px; at least 160×120 px is needed"),
        ));
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_colours_run_red_to_green() {
        let slow = speed_colour(0.0);
        let fast = speed_colour(1.0);
        assert!(slow.0 > 150 && slow.1 < 20);
        assert!(fast.1 > fast.0 && fast.1 > fast.2);
        assert_eq!(speed_colour(-1.0), slow);
        assert_eq!(speed_colour(2.0), fast);
    }
}
