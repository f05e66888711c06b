//! The speed field as a heatmap: Edie's speed, flow or density of each time × space
//! cell ([`crate::analysis::field`]) over time (s) across and position (km) up, on a viridis
//! scale with its colour bar titled by the quantity and its display unit (km/h, veh/h,
//! veh/km, the factors the field's units give). Cells no vehicle was in are left blank.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{check_area, check_range, input_err, PlotError, PlotStyle};
use super::frame::{builder, draw_mesh, frame, tick_format};
use super::heatmap::{titled_colour_bar, ColourScale, HeatmapChart, MapGrid, MAX_MAP_CELLS};
use super::mapping::ChartMapping;
use crate::analysis::field::{Quantity, SpeedField};

const PLOT: &str = "speed field plot";

/// Most cells a field plot draws: 25 times a parameter map's, a 1000 × 1000 grid.
pub const MAX_FIELD_CELLS: usize = 25 * MAX_MAP_CELLS;

/// Input of [`draw_field`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldPlot<'a> {
    /// Chart title, if any.
    pub title: Option<&'a str>,
    /// The field.
    pub field: &'a SpeedField,
    /// The quantity drawn.
    pub quantity: Quantity,
    /// Fixed colour scale in the display unit (min < max); `None`: the cells' extent.
    pub colour_range: Option<(f64, f64)>,
}

impl<'a> FieldPlot<'a> {
    /// A plot of `quantity` of `field` with every option at its default.
    pub fn new(field: &'a SpeedField, quantity: Quantity) -> Self {
        FieldPlot {
            title: None,
            field,
            quantity,
            colour_range: None,
        }
    }

    /// The display unit and its factor from the field's SI unit.
    pub fn unit(&self) -> (&'static str, f64) {
        let d = &self.field.units.display;
        match self.quantity {
            Quantity::Speed => d.speed,
            Quantity::Flow => d.flow,
            Quantity::Density => d.density,
        }
    }

    fn validate(&self) -> Result<(), PlotError> {
        let f = self.field;
        for (what, e) in [("t_edges", &f.t_edges), ("x_edges", &f.x_edges)] {
            if e.len() < 2 || e.iter().any(|v| !v.is_finite()) || e.windows(2).any(|w| w[1] <= w[0])
            {
                return Err(input_err(
                    PLOT,
                    format!("{what}: at least two finite, increasing edges are needed"),
                ));
            }
        }
        let (nt, nx) = (f.t_edges.len() - 1, f.x_edges.len() - 1);
        if nt.saturating_mul(nx) > MAX_FIELD_CELLS {
            return Err(input_err(
                PLOT,
                format!("{nt} × {nx} cells; a field plot draws at most {MAX_FIELD_CELLS}"),
            ));
        }
        let q = f.quantity(self.quantity);
        if q.len() != nt || q.iter().any(|row| row.len() != nx) {
            return Err(input_err(
                PLOT,
                format!(
                    "the {} values are not {nt} rows of {nx} cells (the edges' grid)",
                    self.quantity.name()
                ),
            ));
        }
        if let Some((i, j)) = (0..nt)
            .flat_map(|i| (0..nx).map(move |j| (i, j)))
            .find(|&(i, j)| q[i][j].is_some_and(|v| !v.is_finite()))
        {
            return Err(input_err(PLOT, format!("cell [{i}][{j}] is not finite")));
        }
        check_range(PLOT, "colour_range", self.colour_range, false)
    }

    /// The colour scale the cells are drawn with (in the display unit, linear).
    pub fn scale(&self) -> ColourScale {
        let k = self.unit().1;
        let values = self
            .field
            .quantity(self.quantity)
            .iter()
            .flatten()
            .flatten()
            .map(|v| v * k);
        ColourScale::of(values, self.colour_range, Some(false))
    }
}

/// Draws the field: a rectangle per occupied cell coloured by the quantity, the axes time (s)
/// and position (km), the colour bar at the right titled "speed (km/h)" (or flow, density);
/// a cell no vehicle was in is left blank (the background).
pub fn draw_field<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &FieldPlot<'_>,
    style: &PlotStyle,
) -> Result<HeatmapChart, PlotError> {
    let dim = check_area(PLOT, area)?;
    plot.validate()?;
    let f = plot.field;
    let (unit, k) = plot.unit();
    let scale = plot.scale();
    let (inner, m) = frame(area, plot.title, style, dim)?;
    let q = f.quantity(plot.quantity);
    let (w, _) = inner.dim_in_pixel();
    let bar_w = ((m.font * 7.0) as u32).min(w / 3);
    let (main, bar_area) = inner.split_horizontally(w - bar_w);
    let te = &f.t_edges;
    let xe: Vec<f64> = f.x_edges.iter().map(|x| x / 1000.0).collect();
    let xr = (te[0], te[te.len() - 1]);
    let yr = (xe[0], xe[xe.len() - 1]);
    let mut chart = builder(&main, &m).build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    let (x_fmt, y_fmt) = (tick_format(xr.1 - xr.0), tick_format(yr.1 - yr.0));
    draw_mesh(
        &mut chart,
        &m,
        style,
        "time (s)",
        "position (km)",
        &x_fmt,
        &y_fmt,
    )?;
    let mapping = ChartMapping::of(
        &chart,
        (xr.0, xr.1, false),
        (yr.0, yr.1, false),
        ("s", "km"),
    );
    let cells = q.iter().enumerate().flat_map(|(i, row)| {
        let xe = &xe;
        let scale = &scale;
        row.iter().enumerate().filter_map(move |(j, v)| {
            v.map(|v| {
                Rectangle::new(
                    [(te[i], xe[j]), (te[i + 1], xe[j + 1])],
                    scale.colour(v * k).filled(),
                )
            })
        })
    });
    chart.draw_series(cells)?;
    let bar = titled_colour_bar(
        &bar_area,
        &m,
        style,
        &scale,
        &format!("{} ({unit})", plot.quantity.name()),
    )?;
    Ok(HeatmapChart {
        mapping,
        grid: MapGrid {
            x_edges: te.clone(),
            y_edges: Some(xe),
        },
        scale,
        bar,
    })
}
