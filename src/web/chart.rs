//! A drawn chart as the page holds it: the core's pixel mapping (hover read-outs, data to
//! pixel), a trajectory chart's data ([`Chart::nearest_vehicle`]) and a map's or sweep's cells
//! ([`Chart::cell_at`]).

use crate::plot::{self, ChartMapping, MapGrid, PositionUnit, TrajectoryPlot};
use wasm_bindgen::prelude::*;

/// What the core's drawing returns: the pixel mapping, and the cells of a map or sweep.
pub(crate) struct Drawn {
    pub mapping: ChartMapping,
    pub grid: Option<MapGrid>,
}

impl From<ChartMapping> for Drawn {
    fn from(mapping: ChartMapping) -> Self {
        Drawn {
            mapping,
            grid: None,
        }
    }
}

/// A drawn chart: maps canvas pixels to data values for hover read-outs.
#[wasm_bindgen]
pub struct Chart {
    mapping: ChartMapping,
    /// The trajectory chart keeps its data for [`Chart::nearest_vehicle`].
    pub(crate) traj: Option<OwnedTrajectories>,
    /// Maps and sweeps keep their cells for [`Chart::cell_at`].
    grid: Option<plot::MapGrid>,
}

impl Chart {
    pub(crate) fn new(drawn: Drawn) -> Chart {
        Chart {
            mapping: drawn.mapping,
            traj: None,
            grid: drawn.grid,
        }
    }
}

pub(crate) struct OwnedTrajectories {
    pub(crate) t: Vec<f64>,
    pub(crate) x: Vec<f64>,
    pub(crate) v: Vec<f64>,
    pub(crate) cars: usize,
    pub(crate) car_stride: usize,
}

#[wasm_bindgen]
impl Chart {
    /// `[x, y]` in data units under canvas pixel (px, py), or `undefined` outside the
    /// plotting area.
    pub fn at(&self, px: f64, py: f64) -> Option<Vec<f64>> {
        let (x, y) = self
            .mapping
            .to_data((px.round() as i32, py.round() as i32))?;
        Some(vec![x, y])
    }

    /// Trajectory chart: the drawn car nearest to position `position` (km) at time `t` (s),
    /// `{vehicle, t, x, v}` (vehicle 0 = car 1, the leader; x in m, v in m/s) with its sample
    /// nearest in time; `undefined` for other charts.
    #[wasm_bindgen(js_name = nearestVehicle)]
    pub fn nearest_vehicle(&self, t: f64, position: f64) -> Result<JsValue, JsValue> {
        let Some(d) = &self.traj else {
            return Ok(JsValue::UNDEFINED);
        };
        let mut p = TrajectoryPlot::new(plot::TrajectoryData::Platoon {
            t: &d.t,
            x: &d.x,
            v: &d.v,
            cars: d.cars,
        });
        p.car_stride = d.car_stride;
        p.position_unit = PositionUnit::Kilometre;
        match p.nearest_vehicle(t, position) {
            Some(hit) => super::to_js(&hit),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// Map or sweep: `[ix, iy]` of the cell under canvas pixel (px, py) (iy 0 for a sweep), or
    /// `undefined` outside the cells and for other charts.
    #[wasm_bindgen(js_name = cellAt)]
    pub fn cell_at(&self, px: f64, py: f64) -> Option<Vec<u32>> {
        let at = self
            .mapping
            .to_data((px.round() as i32, py.round() as i32))?;
        let (ix, iy) = self.grid.as_ref()?.cell(at)?;
        Some(vec![ix as u32, iy as u32])
    }

    /// Canvas pixel `[px, py]` of data point (x, y).
    #[wasm_bindgen(js_name = toPixel)]
    pub fn to_pixel(&self, x: f64, y: f64) -> Vec<f64> {
        let (px, py) = self.mapping.to_pixel((x, y));
        vec![px as f64, py as f64]
    }

    /// Unit of the x axis ("s", "m", "rad/s", "car").
    #[wasm_bindgen(getter, js_name = xUnit)]
    pub fn x_unit(&self) -> String {
        self.mapping.x_unit.to_string()
    }

    /// Unit of the y axis ("m/s", "km", "1").
    #[wasm_bindgen(getter, js_name = yUnit)]
    pub fn y_unit(&self) -> String {
        self.mapping.y_unit.to_string()
    }

    /// The plotting rectangle `[left, top, right, bottom]` in canvas pixels.
    #[wasm_bindgen(getter, js_name = plotRect)]
    pub fn plot_rect(&self) -> Vec<f64> {
        let (l, t, r, b) = self.mapping.plot_rect();
        vec![l as f64, t as f64, r as f64, b as f64]
    }
}
