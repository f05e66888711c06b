//! The NGSIM section's work in a saved lab (`"ngsim"` of the state): the selection thresholds,
//! every platoon and experiment std curve with its provenance, the shifts, and the merged
//! curve and fit of the collapse (Figure 4). Everything a view needs is saved, so reopening
//! needs no source file: only the lane diagram and its candidates need the file again.
//!
//! ```json
//! {"thresholds": {"min_time_on_lane_s": 30, "min_section_fraction": 0.5, "max_cars": 100,
//!                 "min_cars": 10, "oscillation_std_mps": 0.5, "jam_speed_ratio": 0.5,
//!                 "max_candidates": 10},
//!  "curves": [{"kind": "platoon", "label": "i-80.txt · period 1 · lane 2 · leader 1043",
//!              "std": [0.21, 0.35, 0.52], "shift": 0, "fixed": true, "include": true, "colour": 0,
//!              "platoon": {"file": "i-80.txt", "location": "i-80", "period": 1, "lane": 2,
//!                          "leader": 1043, "vehicles": [1043, 1050, 1061]}},
//!             {"kind": "experiment", "label": "run.csv (5 cars, m/s)", "std": [0.1, 0.2],
//!              "shift": 3.2, "fixed": false, "include": true, "colour": 1,
//!              "source": {"files": ["run.csv"], "columns": ["v1", "v2"],
//!                         "cars": [["run.csv", "v1"], ["run.csv", "v2"]],
//!                         "time_columns": [["run.csv", "t"]], "unit": "m/s",
//!                         "window": [10, 240]}}],
//!  "collapse": {"shifts": [0, 3.2], "fit": {"a": -1.2, "x0": 40, "y0": 1.4}},
//!  "reference": false}
//! ```
//!
//! The collapse is derived from the curves and their shifts: it is saved so that the file
//! holds the numbers one cites, and [`check`] refuses a saved collapse whose shifts are not
//! the curves' (an edited file cannot show a fit its curves do not give). Each list is
//! bounded before it is read (`list_cap`): [`MAX_CURVES`] curves, [`Limits::cars`] cars per
//! curve, [`Limits::samples`] samples of a leader's speed.

use super::{refuse, StateError};
use crate::budget::Limits;
use crate::ngsim::PlatoonOptions;
use serde::{Deserialize, Serialize};

/// Most std curves (platoons and experiments) the NGSIM section of a saved lab holds.
pub const MAX_CURVES: usize = 100;
/// Most entries of a list inside an experiment curve's `source` (file and column names).
pub const MAX_SOURCE_ENTRIES: usize = 1000;
/// Number of curve colours (the page's palette).
pub const COLOURS: u8 = 10;

/// The NGSIM section of a saved lab.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NgsimState {
    /// The selection thresholds in use (the core's defaults when absent).
    #[serde(default)]
    pub thresholds: Option<PlatoonOptions>,
    /// The std curves, in the table's order.
    #[serde(default)]
    pub curves: Vec<SavedCurve>,
    /// The collapse of the included curves and its merged fit, as shown when saved.
    #[serde(default)]
    pub collapse: Option<SavedCollapse>,
    /// The merged fit is the panels' field reference.
    #[serde(default)]
    pub reference: bool,
}

/// What a curve was measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveKind {
    /// A platoon of an NGSIM file.
    Platoon,
    /// An experiment CSV (one or several files).
    Experiment,
}

/// One std-of-speed curve of the NGSIM section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct SavedCurve {
    /// Platoon or experiment.
    pub kind: CurveKind,
    /// The table's label.
    pub label: String,
    /// The plots' shorter label.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub short: Option<String>,
    /// s.d. of speed per car, m/s, car 1 (the leader) first.
    pub std: Vec<f64>,
    /// Horizontal shift Δ, cars (car k is plotted at k + Δ, Figure 4).
    #[serde(default)]
    pub shift: f64,
    /// The shift is kept (true) or fitted.
    #[serde(default)]
    pub fixed: bool,
    /// Included in the collapse.
    #[serde(default = "yes")]
    pub include: bool,
    /// Palette index, 0 to 9.
    #[serde(default)]
    pub colour: u8,
    /// Where a platoon curve comes from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platoon: Option<SavedPlatoon>,
    /// Where an experiment curve comes from (the import's `{files, columns, cars,
    /// time_columns, unit, window}`: what re-runs it when its files are picked again, in
    /// www/ngsim-experiment.js), kept as written: bounded like every list of the state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<serde_json::Value>,
    /// The measured leader's speed (a platoon's), for "Drive leader".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leader_trace: Option<LeaderTrace>,
}

fn yes() -> bool {
    true
}

/// A platoon's provenance: its file, period, lane, leader and vehicles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct SavedPlatoon {
    /// The NGSIM file's name.
    pub file: String,
    /// The location (NGSIM's day and road, or the file's name).
    #[serde(default)]
    pub location: String,
    /// The period within the location, numbered from 1 as the tables show it.
    pub period: u32,
    /// The lane (NGSIM's Lane_ID).
    pub lane: i64,
    /// The leader's Vehicle_ID.
    pub leader: i64,
    /// The Vehicle_ID of each car of the curve, leader first (as many as `std` values).
    #[serde(default)]
    pub vehicles: Vec<i64>,
    /// Lane changers and short stays left out of the chain.
    #[serde(default)]
    pub excluded: u64,
    /// Mean std of the last third minus the leader's, m/s.
    #[serde(default)]
    pub growth: Option<f64>,
    /// The leader's std of speed, m/s.
    #[serde(default)]
    pub leader_std: Option<f64>,
    /// Chain position where a jam from downstream cut the platoon.
    #[serde(default)]
    pub jam: Option<u64>,
}

/// A measured leader's speed: times, s, and speeds, m/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeaderTrace {
    /// Times, s, increasing.
    pub t: Vec<f64>,
    /// Speeds, m/s.
    pub v: Vec<f64>,
}

/// The collapse as saved: the shifts of the included curves and the merged fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedCollapse {
    /// Δ of each included curve, in the table's order.
    pub shifts: Vec<f64>,
    /// The merged fit y = a·exp(−x/x0) + y0 (Figure 4b) and its quality.
    pub fit: SavedFit,
    /// RMSE of each included curve against the merged fit, m/s.
    #[serde(default)]
    pub dataset_rmse: Vec<f64>,
    /// The merged fit at cars 1..n, m/s (what becomes the field reference).
    #[serde(default)]
    pub reference: Vec<f64>,
}

/// The merged fit's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedFit {
    /// Amplitude a, m/s.
    pub a: f64,
    /// Decay length x0, cars.
    pub x0: f64,
    /// Asymptote y0, m/s.
    pub y0: f64,
    /// √(SSR/n), m/s.
    #[serde(default)]
    pub rmse: Option<f64>,
    /// 1 − SSR/Σ(y − ȳ)².
    #[serde(default)]
    pub r_squared: Option<f64>,
    /// Points fitted.
    #[serde(default)]
    pub n: Option<u64>,
}

/// The most entries of the list at `path` (below `ngsim`), or `None` when it is not one of
/// this section's lists.
pub(super) fn list_cap(limits: &Limits, path: &[&str]) -> Option<u64> {
    Some(match path {
        ["curves"] => MAX_CURVES as u64,
        ["curves", "std"] | ["curves", "platoon", "vehicles"] => limits.cars,
        ["curves", "leaderTrace", _] => limits.samples,
        ["curves", "source", ..] => MAX_SOURCE_ENTRIES as u64,
        ["collapse", "reference"] => limits.cars,
        ["collapse", _] => MAX_CURVES as u64,
        _ => return None,
    })
}

fn finite(field: String, v: f64, what: &str) -> Result<(), StateError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(refuse(
            field,
            format!(
                "{} is not allowed: {what} is a finite number",
                super::show(v)
            ),
        ))
    }
}

/// Checks the section: each curve's std (2 to [`Limits::cars`] finite values ≥ 0 m/s), shift
/// and colour, a platoon's vehicles (one per car) and a leader trace (times increasing, as
/// many speeds); a saved collapse with one shift per included curve, equal to the curve's.
/// Fields are named below `ngsim` (`curves[1].std[4]`).
pub fn check(s: &NgsimState, limits: &Limits) -> Result<(), StateError> {
    for (i, c) in s.curves.iter().enumerate() {
        let at = |f: &str| format!("curves[{i}].{f}");
        let n = c.std.len();
        if n < 2 || n as u64 > limits.cars {
            return Err(refuse(
                at("std"),
                format!(
                    "a std curve of {n} cars; it needs 2 to {} cars",
                    limits.cars
                ),
            ));
        }
        if let Some((k, v)) = c
            .std
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(refuse(
                at(&format!("std[{k}]")),
                format!(
                    "{} is not a std of speed in m/s (car {}; finite, ≥ 0)",
                    super::show(*v),
                    k + 1
                ),
            ));
        }
        finite(at("shift"), c.shift, "a shift in cars")?;
        if c.colour >= COLOURS {
            return Err(refuse(
                at("colour"),
                format!(
                    "{} is not a colour: the palette has colours 0 to {}",
                    c.colour,
                    COLOURS - 1
                ),
            ));
        }
        if let Some(p) = &c.platoon {
            if p.period == 0 {
                return Err(refuse(
                    at("platoon.period"),
                    "0 is not a period: periods are numbered from 1",
                ));
            }
            if !p.vehicles.is_empty() && p.vehicles.len() != n {
                return Err(refuse(
                    at("platoon.vehicles"),
                    format!("{} vehicles for {n} std values", p.vehicles.len()),
                ));
            }
        }
        if let Some(tr) = &c.leader_trace {
            if tr.t.len() != tr.v.len() || tr.t.len() < 2 {
                return Err(refuse(
                    at("leaderTrace"),
                    format!(
                        "{} times and {} speeds; a leader trace needs as many of each, at least 2",
                        tr.t.len(),
                        tr.v.len()
                    ),
                ));
            }
            for (k, w) in tr.t.windows(2).enumerate() {
                if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                    return Err(refuse(
                        at(&format!("leaderTrace.t[{}]", k + 1)),
                        "the times of a leader trace increase and are finite".to_string(),
                    ));
                }
            }
            if let Some(k) = tr.v.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(refuse(
                    at(&format!("leaderTrace.v[{k}]")),
                    format!(
                        "{} is not a speed in m/s (finite, ≥ 0)",
                        super::show(tr.v[k])
                    ),
                ));
            }
        }
    }
    if let Some(col) = &s.collapse {
        let included: Vec<&SavedCurve> = s.curves.iter().filter(|c| c.include).collect();
        if col.shifts.len() != included.len() {
            return Err(refuse(
                "collapse.shifts",
                format!(
                    "{} shifts for {} included curves",
                    col.shifts.len(),
                    included.len()
                ),
            ));
        }
        for (k, (shift, c)) in col.shifts.iter().zip(&included).enumerate() {
            if *shift != c.shift {
                return Err(refuse(
                    format!("collapse.shifts[{k}]"),
                    format!(
                        "{} is not the shift of its curve ({}): the collapse is derived from the curves",
                        super::show(*shift),
                        super::show(c.shift)
                    ),
                ));
            }
        }
        let f = &col.fit;
        for (name, v) in [("a", f.a), ("x0", f.x0), ("y0", f.y0)] {
            if !v.is_finite() || (name == "x0" && v == 0.0) {
                return Err(refuse(
                    format!("collapse.fit.{name}"),
                    format!(
                        "{} is not allowed: the merged fit has finite a, y0 and x0 ≠ 0",
                        super::show(v)
                    ),
                ));
            }
        }
    }
    if s.reference && s.collapse.is_none() {
        return Err(refuse(
            "reference",
            "the merged fit is the field reference, but there is no collapse saved",
        ));
    }
    Ok(())
}
