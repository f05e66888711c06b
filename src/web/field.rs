//! The speed field on the page: `speedField(request)` runs a panel's seed and
//! returns Edie's speed, flow and density per time × space cell (`platoon_lab::field`), the
//! CLI's `field --json` document; `NgsimDataset.speedField(period, lane, request)` the same of
//! a loaded lane; `drawField(target, field, options)` draws one quantity as a heatmap with its
//! colour bar (`plot::draw_field`); `fieldFields()` the quantities' labels and units, the
//! default cell and the cells limit the page's Speed field section shows; `fieldCsv(field)`
//! the CLI's `field --out` CSV of a field. Conversions only: numbers, defaults and refusals
//! are the core's.

use super::chart::{Chart, Drawn};
use super::draw::ChartOpts;
use super::ngsim::NgsimDataset;
use super::plot_error;
use super::read::string;
use super::target::{draw_on, Figure};
use super::{input_error, param_error, to_js};
use crate::analysis::field::{field_units, FieldRequest, Quantity, SpeedField, DEFAULT_CELL};
use crate::budget::{Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::plot::{self, FieldPlot, PlotError, PlotStyle, MAX_FIELD_CELLS};
use crate::sim::Scenario;
use js_sys::Reflect;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

/// A simulated field's request: `{spec, scenario?, seed?, interval?, cell?: [DT, DX],
/// window?: [A, B], space?: [X0, X1]}` (the CLI's `--model … --seed --interval --cell --window
/// --space`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulatedRequest {
    spec: ModelSpec,
    #[serde(default)]
    scenario: Scenario,
    #[serde(default = "first_seed")]
    seed: f64,
    #[serde(default)]
    interval: Option<f64>,
    #[serde(default)]
    cell: Option<(f64, f64)>,
    #[serde(default)]
    window: Option<(f64, f64)>,
    #[serde(default)]
    space: Option<(f64, f64)>,
}

fn first_seed() -> f64 {
    1.0
}

/// The speed field of one run: `{t_edges, x_edges, cell, speed, flow, density, occupied,
/// units, source}`, `speed[time cell][space cell]` (m/s; flow veh/s, density veh/m; an empty
/// cell `null`) — exactly `platoon-lab field --json`. Errors name the refused field (`cell`,
/// `window`, `space`, `interval`, `seed`, `scenario.*`).
#[wasm_bindgen(js_name = speedField)]
pub fn speed_field(request: JsValue) -> Result<JsValue, JsValue> {
    super::init();
    let r: SimulatedRequest =
        serde_wasm_bindgen::from_value(request).map_err(|e| input_error("field request", e))?;
    r.spec.validate().map_err(|e| param_error(&e))?;
    let seed = crate::sim::json_seed(r.seed).map_err(|e| param_error(&e))?;
    let field = FieldRequest {
        cell: r.cell,
        window: r.window,
        space: r.space,
    };
    let out = crate::field::simulated_field(&r.spec, &r.scenario, seed, r.interval, &field)
        .map_err(|e| param_error(&e))?;
    to_js(&out)
}

#[wasm_bindgen]
impl NgsimDataset {
    /// The speed field of `lane` in period `period` (an index into the summary's periods):
    /// `request` is `{cell?, window?, space?}`; the document is [`speed_field`]'s, its
    /// `source` the lane's.
    #[wasm_bindgen(js_name = speedField)]
    pub fn speed_field(
        &self,
        period: usize,
        lane: u8,
        request: JsValue,
    ) -> Result<JsValue, JsValue> {
        let field: FieldRequest = if request.is_undefined() || request.is_null() {
            FieldRequest::default()
        } else {
            serde_wasm_bindgen::from_value(request).map_err(|e| input_error("field request", e))?
        };
        if period >= self.ds.periods.len() {
            return Err(param_error(&ParamError::new(
                "period",
                format!(
                    "period {period} does not exist (the file has {})",
                    self.ds.periods.len()
                ),
            )));
        }
        let out = crate::field::lane_field(&self.ds, period, lane, &field)
            .map_err(|e| param_error(&e))?;
        to_js(&out)
    }
}

/// The field as the page passes it back: edges, the cell and one quantity's values.
#[derive(Deserialize)]
struct Values(Vec<Vec<Option<f64>>>);

/// A field document's time and space edges, refused (as `plot`'s input) when their grid has
/// more than `most` cells — `what` says what may hold that many — before its values are read.
fn edges_within(
    field: &JsValue,
    most: u64,
    plot: &'static str,
    what: &str,
) -> Result<(Vec<f64>, Vec<f64>), JsValue> {
    let t_edges: Vec<f64> = read(field, "t_edges")?;
    let x_edges: Vec<f64> = read(field, "x_edges")?;
    let cells = t_edges
        .len()
        .saturating_sub(1)
        .saturating_mul(x_edges.len().saturating_sub(1));
    if cells as u64 > most {
        return Err(plot_error(PlotError::Input {
            plot,
            reason: format!("{cells} cells; {what} {most}"),
        }));
    }
    Ok((t_edges, x_edges))
}

/// Reads `key` of `obj` as `T`, naming it in the error.
fn read<T: serde::de::DeserializeOwned>(obj: &JsValue, key: &str) -> Result<T, JsValue> {
    let v = Reflect::get(obj, &key.into())?;
    serde_wasm_bindgen::from_value(v).map_err(|e| input_error(key, e))
}

impl Figure for FieldPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        style: &PlotStyle,
    ) -> Result<Drawn, PlotError> {
        let drawn = plot::draw_field(area, self, style)?;
        Ok(Drawn {
            mapping: drawn.mapping,
            grid: Some(drawn.grid),
        })
    }
}

/// Draws one quantity of a field ([`speed_field`]'s document) as a heatmap over time (s) ×
/// position (km), its colour bar titled with the quantity and its display unit. Options: the
/// charts' (`title`, `scale`), `quantity` ("speed", "flow", "density"; default speed) and
/// `colourRange: [lo, hi]` in the display unit (km/h, veh/h, veh/km). A grid of more than
/// [`MAX_FIELD_CELLS`] cells is refused before its values are read. The returned chart's
/// `cellAt(px, py)` gives `[time cell, space cell]`.
#[wasm_bindgen(js_name = drawField)]
pub fn draw_field(target: JsValue, field: JsValue, options: JsValue) -> Result<Chart, JsValue> {
    let o = ChartOpts::from_js(options.clone())?;
    let st = o.style();
    let quantity = match (!options.is_undefined() && !options.is_null())
        .then(|| string(&options, "quantity"))
        .flatten()
    {
        Some(q) => Quantity::parse(&q).map_err(|e| param_error(&e))?,
        None => Quantity::Speed,
    };
    let colour_range: Option<(f64, f64)> = if options.is_undefined() || options.is_null() {
        None
    } else {
        read(&options, "colourRange")?
    };
    let (t_edges, x_edges) = edges_within(
        &field,
        MAX_FIELD_CELLS as u64,
        "speed field plot",
        "a field plot draws at most",
    )?;
    let Values(values) = read(&field, quantity.name())?;
    let cell: (f64, f64) = read(&field, "cell")?;
    let occupied = values.iter().flatten().filter(|v| v.is_some()).count();
    // Only the quantity drawn is read; the plot reads no other.
    let mut f = SpeedField {
        speed: Vec::new(),
        flow: Vec::new(),
        density: Vec::new(),
        t_edges,
        x_edges,
        cell,
        occupied,
        units: field_units(),
    };
    *match quantity {
        Quantity::Speed => &mut f.speed,
        Quantity::Flow => &mut f.flow,
        Quantity::Density => &mut f.density,
    } = values;
    let p = FieldPlot {
        title: o.title.as_deref(),
        colour_range,
        ..FieldPlot::new(&f, quantity)
    };
    draw_on(target, &p, &st)
}

/// The quantities of a field as a select offers them: Edie's definitions (Edie 1963) for a
/// cell A of area |A| = |T|·|X| with total distance d(A) and total time t(A).
const QUANTITY_LABELS: [(Quantity, &str); 3] = [
    (Quantity::Speed, "speed v = d(A)/t(A)"),
    (Quantity::Flow, "flow q = d(A)/|A|"),
    (Quantity::Density, "density k = t(A)/|A|"),
];

/// One quantity of [`field_fields`].
#[derive(Serialize)]
struct QuantityField {
    id: &'static str,
    label: &'static str,
    /// The field's SI unit (m/s, veh/s, veh/m).
    unit: &'static str,
    /// The unit the plot and the read-out show, and its factor from the SI unit.
    display_unit: &'static str,
    factor: f64,
}

/// What the Speed field section shows.
#[derive(Serialize)]
struct FieldFields {
    quantities: Vec<QuantityField>,
    /// The default cell (DT s, DX m), widened in 1–2–5 steps on a long run.
    default_cell: (f64, f64),
    /// Most cells a field may have (the `field-cells` limit).
    max_cells: u64,
    /// The limit's name and its reason.
    limit: &'static str,
    why: &'static str,
}

/// The section's labels, units and defaults: `{quantities: [{id, label, unit, display_unit,
/// factor}], default_cell: [DT, DX], max_cells, limit, why}`.
#[wasm_bindgen(js_name = fieldFields)]
pub fn field_fields() -> Result<JsValue, JsValue> {
    let u = field_units();
    let quantities = QUANTITY_LABELS
        .iter()
        .map(|&(q, label)| {
            let (unit, (display_unit, factor)) = match q {
                Quantity::Speed => (u.speed, u.display.speed),
                Quantity::Flow => (u.flow, u.display.flow),
                Quantity::Density => (u.density, u.display.density),
            };
            QuantityField {
                id: q.name(),
                label,
                unit,
                display_unit,
                factor,
            }
        })
        .collect();
    to_js(&FieldFields {
        quantities,
        default_cell: DEFAULT_CELL,
        max_cells: Limits::current().get(Limit::FieldCells),
        limit: Limit::FieldCells.name(),
        why: Limit::FieldCells.why(),
    })
}

/// The CSV of a field ([`speed_field`]'s document): the CLI's `field --out`, one row per
/// cell (`crate::field::field_csv`).
#[wasm_bindgen(js_name = fieldCsv)]
pub fn field_csv(field: JsValue) -> Result<String, JsValue> {
    let most = Limits::current().get(Limit::FieldCells);
    let (t_edges, x_edges) = edges_within(&field, most, "speed field CSV", "a field has at most")?;
    let grid = |key: &str| -> Result<Vec<Vec<Option<f64>>>, JsValue> {
        let Values(v) = read(&field, key)?;
        if v.len() + 1 != t_edges.len() || v.iter().any(|row| row.len() + 1 != x_edges.len()) {
            return Err(input_error(
                key,
                "the values are not a row per time cell of a value per space cell",
            ));
        }
        Ok(v)
    };
    let f = SpeedField {
        speed: grid("speed")?,
        flow: grid("flow")?,
        density: grid("density")?,
        cell: read(&field, "cell")?,
        occupied: 0,
        units: field_units(),
        t_edges,
        x_edges,
    };
    Ok(crate::field::field_csv(&f))
}
