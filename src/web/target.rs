//! Where the page's charts are drawn: on a canvas, or into an SVG document for the SVG export.
//!
//! Every drawing binding reads its data, builds the core's plot (a [`Figure`]) and hands it to
//! [`draw_on`] with the target the page passed: an `HtmlCanvasElement` (plotters-canvas; the
//! trajectory charts through [`BatchedCanvas`]), or `{width, height}`, the size in CSS pixels of
//! an SVG document ([`PageSvg`], plotters' SVG backend), whose text the binding leaves on the
//! target as `svg`. [`Figure::draw`] is the one call of the core's drawing, generic over the
//! backend, so the canvas and the SVG show the same chart.

use super::backends::{BatchedCanvas, PageSvg};
use super::chart::{Chart, Drawn};
use super::read::number;
use super::{input_error, plot_error};
use crate::plot::{
    self, ConvergencePlot, GainPlot, GapFitPlot, HeatmapPlot, LeaderSpeedPlot, PlotError,
    PlotStyle, StdPlot, SweepPlot, TracesPlot, TrajectoryPlot, XyPlot,
};
use js_sys::Reflect;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

/// The largest side of an SVG the page may ask for, CSS px (a browser's largest canvas).
pub const MAX_SVG_SIDE: f64 = 16384.0;

/// A chart of the core, ready to draw on any backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError>;
}

/// Implements [`Figure`] for the core's plots whose drawing returns a [`ChartMapping`].
macro_rules! figures {
    ($($plot:ident => $draw:path),* $(,)?) => {$(
        impl Figure for $plot<'_> {
            fn draw<DB: DrawingBackend>(
                &self,
                area: &DrawingArea<DB, Shift>,
                style: &PlotStyle,
            ) -> Result<Drawn, PlotError> {
                $draw(area, self, style).map(Drawn::from)
            }
        }
    )*};
}

figures! {
    StdPlot => plot::draw_std_curves,
    GainPlot => plot::draw_gain,
    TrajectoryPlot => plot::draw_trajectories,
    ConvergencePlot => plot::draw_convergence,
    TracesPlot => plot::draw_traces,
    GapFitPlot => plot::draw_gap_fit,
    LeaderSpeedPlot => plot::draw_leader_speed,
}

impl Figure for HeatmapPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        let drawn = plot::draw_heatmap(area, self, style)?;
        Ok(Drawn {
            mapping: drawn.mapping,
            grid: Some(drawn.grid),
        })
    }
}

impl Figure for SweepPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        let (mapping, grid) = plot::draw_sweep(area, self, style)?;
        Ok(Drawn {
            mapping,
            grid: Some(grid),
        })
    }
}

/// Which of the core's XY charts an [`XyFigure`] is.
#[derive(Clone, Copy)]
pub(crate) enum XyChart {
    /// [`plot::draw_speed_spacing`] (Figure 8 c/d).
    SpeedSpacing,
    /// [`plot::draw_speed_time`] (Figure 8 a/b).
    SpeedTime,
    /// [`plot::draw_gap_time`] (Figure 8 a/b).
    GapTime,
}

/// An XY plot drawn as one of the XY charts.
pub(crate) struct XyFigure<'a> {
    pub plot: XyPlot<'a>,
    pub chart: XyChart,
}

impl Figure for XyFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        match self.chart {
            XyChart::SpeedSpacing => plot::draw_speed_spacing(area, &self.plot, style),
            XyChart::SpeedTime => plot::draw_speed_time(area, &self.plot, style),
            XyChart::GapTime => plot::draw_gap_time(area, &self.plot, style),
        }
        .map(Drawn::from)
    }
}

/// A drawing target as the page passes it.
enum Target {
    Canvas(HtmlCanvasElement),
    /// An SVG document of `size` CSS px; its text goes to `out.svg`.
    Svg {
        size: (u32, u32),
        out: JsValue,
    },
}

impl Target {
    fn from_js(v: JsValue) -> Result<Target, JsValue> {
        if let Some(c) = v.dyn_ref::<HtmlCanvasElement>() {
            return Ok(Target::Canvas(c.clone()));
        }
        let side = |key| number(&v, key).filter(|s| s.fract() == 0.0);
        match (side("width"), side("height")) {
            (Some(w), Some(h)) if (1.0..=MAX_SVG_SIDE).contains(&w) && (1.0..=MAX_SVG_SIDE).contains(&h) => {
                Ok(Target::Svg {
                    size: (w as u32, h as u32),
                    out: v,
                })
            }
            (Some(w), Some(h)) => Err(input_error(
                "target",
                format!(
                    "an SVG of {w} × {h} px: each side is a whole number of px from 1 to {MAX_SVG_SIDE}"
                ),
            )),
            _ => Err(input_error(
                "target",
                "expected a canvas, or {width, height} in CSS px for an SVG",
            )),
        }
    }
}

/// Draws `figure` on `target` (a canvas, or `{width, height}` for an SVG whose text is then
/// `target.svg`).
pub(crate) fn draw_on(
    target: JsValue,
    figure: &impl Figure,
    style: &PlotStyle,
) -> Result<Chart, JsValue> {
    draw_target(target, figure, style, false)
}

/// [`draw_on`], with the strokes on a canvas batched by colour ([`BatchedCanvas`]: the
/// trajectory charts' thousands of short pieces).
pub(crate) fn draw_batched_on(
    target: JsValue,
    figure: &impl Figure,
    style: &PlotStyle,
) -> Result<Chart, JsValue> {
    draw_target(target, figure, style, true)
}

fn draw_target(
    target: JsValue,
    figure: &impl Figure,
    style: &PlotStyle,
    batched: bool,
) -> Result<Chart, JsValue> {
    super::init();
    let no_context = || input_error("canvas", "no 2D context");
    let drawn = match Target::from_js(target)? {
        Target::Canvas(c) if batched => {
            render(BatchedCanvas::new(c).ok_or_else(no_context)?, figure, style)?
        }
        Target::Canvas(c) => render(
            CanvasBackend::with_canvas_object(c).ok_or_else(no_context)?,
            figure,
            style,
        )?,
        Target::Svg { size, out } => {
            let mut text = String::new();
            let drawn = render(
                PageSvg(SVGBackend::with_string(&mut text, size)),
                figure,
                style,
            )?;
            Reflect::set(&out, &"svg".into(), &text.into())?;
            drawn
        }
    };
    Ok(Chart::new(drawn))
}

/// Draws `figure` on `backend`'s whole area and presents it (an SVG is complete after this).
fn render<DB: DrawingBackend>(
    backend: DB,
    figure: &impl Figure,
    style: &PlotStyle,
) -> Result<Drawn, JsValue> {
    let area = backend.into_drawing_area();
    let drawn = figure.draw(&area, style).map_err(plot_error)?;
    area.present().map_err(|e| plot_error(e.into()))?;
    Ok(drawn)
}
