//! Charts of the lab, drawn with plotters and generic over its `DrawingBackend`: the page hands
//! the functions a plotters-canvas `CanvasBackend`, or an `SVGBackend` for its SVG export
//! (`src/web/target.rs`); native tests a `BitMapBackend` or `SVGBackend`.
//!
//! | function | in the paper | what it shows |
//! |---|---|---|
//! | [`draw_trajectories`] | Figures 9a–12a, A1 | time–space diagram coloured by speed |
//! | [`draw_follow`] | — | one followed car: speed (and its leader's), gap and acceleration against time |
//! | [`draw_std_curves`] | Figures 4b, 7, 9b–12b | std of speed vs car number, seed band, field reference, fit |
//! | [`draw_speed_spacing`] | Figure 8 c/d | speed–spacing plane of chosen followers |
//! | [`draw_speed_time`] | Figure 8 a/b | speed vs time of a follower and its leader |
//! | [`draw_gap_time`] | Figure 8 a/b | gap (bumper to bumper) vs time of the traced followers |
//! | [`draw_gain`] | Section 3 | \|H(jω)\| on a log ω axis with ‖H‖∞ |
//! | [`draw_heatmap`] | — | a parameter map: cells coloured by RMSE, colour bar, preset and calibrated point |
//! | [`draw_sweep`] | — | a 1D sweep: RMSE against one parameter with its seed band |
//! | [`draw_convergence`] | — | a calibration's best value and generation spread against evaluations |
//! | [`draw_traces`] | — | the best parameters' positions between their bounds against evaluations |
//! | [`draw_gap_fit`] | — | a trajectory calibration: measured and simulated gap against time, fit and check windows |
//! | [`draw_profile`] | — | one parameter's profile: objective against it, the interval shaded, the threshold level and the bounds drawn |
//! | [`draw_leader_speed`] | Figure 5b | an experiment leader's speed against time, the std window shaded, its mean, the steady part |
//! | [`draw_field`] | — | the speed field: Edie's speed, flow or density per time × space cell, colour bar |
//!
//! Every function validates its whole input before it touches the drawing area, so bad input
//! (empty, mismatched lengths, NaN, a window with no data) gives a [`PlotError`] and a blank-free
//! area is never left half drawn. Each returns a [`ChartMapping`] between pixels and data values,
//! for hover read-outs.
//!
//! Text: in the browser the canvas draws text with its own fonts. Natively, plotters rasterises
//! text with `ab_glyph` from a font registered at run time: call [`register_bundled_font`] once
//! before drawing into a `BitMapBackend` or `SVGBackend` (it registers DejaVu Sans, shipped in
//! `assets/fonts/`), otherwise drawing fails with a font error.

mod common;
mod convergence;
mod field;
mod follow;
mod frame;
mod gain;
mod gap_fit;
pub mod growth;
mod heatmap;
mod leader_speed;
mod mapping;
mod profile;
mod std_curve;
mod sweep;
mod trajectories;
mod xy;

pub use common::{speed_colour, LegendCorner, PlotError, PlotStyle, PALETTE};
pub use convergence::{
    draw_convergence, draw_traces, ConvergencePlot, GenerationSpread, ParamTrace, TracesPlot,
};
pub use field::{draw_field, FieldPlot, MAX_FIELD_CELLS};
pub use follow::{draw_follow, follow_series, follow_track, FollowPlot, FollowSeries};
pub use gain::{draw_gain, GainPlot, GainSeries};
pub use gap_fit::{draw_gap_fit, GapFitPlot, GapFitWindow, GapTrace};
pub use heatmap::{
    draw_heatmap, ColourScale, GridAxis, HeatmapChart, HeatmapPlot, MapGrid, COLLISION_COLOUR,
    MAX_MAP_CELLS, NO_VALUE_COLOUR,
};
pub use leader_speed::{draw_leader_speed, LeaderSpeedPlot};
pub use mapping::{nice_range, union_ranges, AxisMap, ChartMapping, Ranges};
pub use profile::{draw_profile, ProfilePlot};
pub use std_curve::{draw_std_curves, StdPlot, StdReference, StdSeries, REFERENCE_SQUEEZE};
pub use sweep::{draw_sweep, SweepPlot};
pub use trajectories::{
    draw_trajectories, Highlight, PositionUnit, Track, TrajectoryData, TrajectoryHit,
    TrajectoryPlot,
};
pub use xy::{draw_gap_time, draw_speed_spacing, draw_speed_time, SpeedAxisUnit, XyPlot, XySeries};

/// DejaVu Sans (Bitstream Vera licence, see `assets/fonts/LICENSE-DejaVu.txt`).
#[cfg(not(target_arch = "wasm32"))]
static BUNDLED_FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled DejaVu Sans as plotters' `sans-serif` font for native drawing (PNG via
/// `BitMapBackend`, or SVG). Safe to call more than once. Not needed (and not available) on wasm32.
#[cfg(not(target_arch = "wasm32"))]
pub fn register_bundled_font() -> Result<(), PlotError> {
    use plotters::style::{register_font, FontStyle};
    use std::sync::OnceLock;
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        [FontStyle::Normal, FontStyle::Bold]
            .into_iter()
            .all(|s| register_font("sans-serif", s, BUNDLED_FONT).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Drawing(
            "the bundled font assets/fonts/DejaVuSans.ttf could not be parsed".into(),
        ))
    }
}
