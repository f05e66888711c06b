//! Table 1 for the page: the panels' scores turned into the core's [`Table1Line`]s, their cell
//! texts, the paper's values (only against the paper's own reference), the ranking note and the
//! CSV ([`sim::table1`]). The page renders what this returns and formats nothing itself.

use super::{input_error, to_js};
use crate::analysis::{ConcavityReport, CurveScores, ExpCurve, MeanSd};
use crate::sim::{self, table1, Table1Line};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

/// One panel as the page holds it: its name, model id and result summary's parts.
#[derive(Deserialize)]
struct PanelIn {
    label: String,
    model: String,
    seeds: usize,
    score: serde_json::Value,
    concavity: serde_json::Value,
    fit: serde_json::Value,
    collisions: Vec<usize>,
}

/// The panel's per-seed scores as `web::run` reports them.
#[derive(Deserialize)]
struct ScoreIn {
    rmse: MeanSd,
    rmspe: MeanSd,
    rmspe_from_car_2: MeanSd,
    mean_curve: CurveScores,
}

#[derive(Serialize)]
struct Row {
    /// The cells' texts, in `columns` order.
    cells: Vec<String>,
    /// Why the row has no scores, when it has none.
    error: Option<String>,
}

#[derive(Serialize)]
struct View {
    columns: Vec<[&'static str; 2]>,
    rows: Vec<Row>,
    /// The field reference the errors are against, as a sentence.
    reference: String,
    /// Where and why the lab's ranking differs from the paper's (`None`: it does not, or the
    /// reference is not the paper's).
    note: Option<String>,
    /// The table as CSV ([`sim::table1_csv`]).
    csv: String,
}

fn error_text(v: &serde_json::Value) -> String {
    v.get("error")
        .and_then(|e| e.as_str())
        .unwrap_or("no result")
        .to_string()
}

fn line_of(p: &PanelIn, paper_reference: bool) -> Result<Table1Line, String> {
    let score: ScoreIn =
        serde_json::from_value(p.score.clone()).map_err(|_| error_text(&p.score))?;
    let concavity: ConcavityReport =
        serde_json::from_value(p.concavity.clone()).map_err(|_| error_text(&p.concavity))?;
    let fit: Option<ExpCurve> = serde_json::from_value(p.fit.clone()).ok();
    let paper = paper_reference
        .then(|| table1::paper_values(&p.model))
        .flatten();
    Ok(Table1Line {
        label: p.label.clone(),
        model: p.model.clone(),
        seeds: p.seeds,
        rmse_per_seed: score.rmse,
        rmspe_per_seed: score.rmspe,
        rmspe_cars_2_n_per_seed: score.rmspe_from_car_2,
        mean_curve: score.mean_curve,
        concavity,
        fit,
        collisions: p.collisions.iter().sum(),
        paper_rmse: paper.map(|p| p.0),
        paper_rmspe: paper.map(|p| p.1),
    })
}

/// Table 1 of the page's panels: `panels` `[{label, model, seeds, score, concavity, fit,
/// collisions}]` (the parts of each result's `summary`, `seeds` a count); `reference` the
/// loaded field reference's label, or `undefined` for the paper's fit (only then are the
/// paper's values shown and the rankings compared). Returns `{columns: [[heading, title]],
/// rows: [{cells, error?}], reference, note?, csv}`.
#[wasm_bindgen(js_name = table1View)]
pub fn table1_view(panels: JsValue, reference: Option<String>) -> Result<JsValue, JsValue> {
    let panels: Vec<PanelIn> =
        serde_wasm_bindgen::from_value(panels).map_err(|e| input_error("panels", e))?;
    let paper_reference = reference.is_none();
    let mut lines = Vec::new();
    let mut rows = Vec::new();
    for p in &panels {
        match line_of(p, paper_reference) {
            Ok(l) => {
                rows.push(Row {
                    cells: l.cells(),
                    error: None,
                });
                lines.push(l);
            }
            Err(e) => {
                let mut cells = vec!["n/a".to_string(); table1::TABLE1_COLUMNS.len()];
                cells[0] = p.label.clone();
                cells[1] = p.seeds.to_string();
                cells[table1::TABLE1_COLUMNS.len() - 1] =
                    p.collisions.iter().sum::<usize>().to_string();
                rows.push(Row {
                    cells,
                    error: Some(e),
                });
            }
        }
    }
    to_js(&View {
        columns: table1::TABLE1_COLUMNS
            .iter()
            .map(|&(h, t)| [h, t])
            .collect(),
        rows,
        reference: match reference {
            None => table1::paper_reference_text(),
            Some(label) => format!("the loaded field reference “{label}”"),
        },
        note: sim::ranking_note(&lines),
        csv: sim::table1_csv(&lines),
    })
}

/// y = a·exp(−x/x0) + y0 as the page prints it, signs folded, `digits` significant digits
/// ([`ExpCurve::formula`]): `2.33·exp(x/143) − 2.23`.
#[wasm_bindgen(js_name = expFormula)]
pub fn exp_formula(a: f64, x0: f64, y0: f64, digits: u32) -> String {
    ExpCurve { a, x0, y0 }.formula(digits as usize)
}

/// A concavity report's text ([`ConcavityReport::describe`]): "concave (q −1.89 ± 0.38)", "no
/// growth (+8 % of its level)".
#[wasm_bindgen(js_name = verdictText)]
pub fn verdict_text(report: JsValue) -> Result<String, JsValue> {
    let r: ConcavityReport =
        serde_wasm_bindgen::from_value(report).map_err(|e| input_error("concavity", e))?;
    Ok(r.describe())
}

/// "1 car", "2 cars" ([`crate::format::count`]).
#[wasm_bindgen(js_name = countText)]
pub fn count_text(n: f64, noun: &str) -> String {
    crate::format::count(n.max(0.0) as usize, noun)
}
