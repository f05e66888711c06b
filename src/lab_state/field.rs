//! A panel's Speed field section as saved (the `field` of a saved panel, www/field.js):
//! whether it is open, the quantity drawn and the cell and window of the field it showed (an
//! absent one is the core's default), so a reopened lab computes the same field of the same
//! run again. The cells are not saved: the run is deterministic. Checked like any input before
//! the page applies it, by the same rules as the CLI's `field --cell --window`
//! ([`FieldRequest::check`], [`FieldRequest::check_time_cells`]); a refusal names the JSON
//! path and the rule.
//!
//! ```json
//! {"open": true, "quantity": "flow", "cell": [20, 200], "window": [300, 1500]}
//! ```

use super::{refuse, show, StateError};
use crate::analysis::field::{FieldRequest, Quantity};
use crate::budget::Limits;
use crate::sim::Scenario;
use serde::{Deserialize, Serialize};

/// A panel's saved Speed field section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedField {
    /// The section is open (its field is computed and drawn).
    #[serde(default)]
    pub open: bool,
    /// The quantity drawn: speed, flow or density (absent: speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// The cell DT (s), DX (m); absent: the core's default for the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<(f64, f64)>,
    /// The time window A:B of the grid, s; absent: the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<(f64, f64)>,
}

/// Checks a saved section against its panel's scenario: a quantity of the field, a cell of
/// two sizes above 0, a window inside the run, and no more time cells than the `field-cells`
/// limit allows.
pub fn check(f: &SavedField, scenario: &Scenario, limits: &Limits) -> Result<(), StateError> {
    if let Some(q) = &f.quantity {
        Quantity::parse(q).map_err(|e| refuse("quantity", e.message))?;
    }
    let request = FieldRequest {
        cell: f.cell,
        window: f.window,
        space: None,
    };
    request
        .check()
        .map_err(|e| refuse(e.parameter, e.message))?;
    if let Some((a, b)) = f.window {
        if !(a >= 0.0 && b <= scenario.duration) {
            return Err(refuse(
                "window",
                format!(
                    "{}:{} s must lie inside the run 0:{} s",
                    show(a),
                    show(b),
                    show(scenario.duration)
                ),
            ));
        }
    }
    request
        .check_time_cells((0.0, scenario.duration), limits)
        .map_err(|e| refuse(e.parameter, e.message))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        Scenario {
            duration: 1500.0,
            ..Scenario::default()
        }
    }

    fn field(text: &str) -> SavedField {
        serde_json::from_str(text).unwrap()
    }

    #[test]
    fn a_saved_section_inside_its_run_is_kept() {
        let l = Limits::default();
        let f = field(
            r#"{"open": true, "quantity": "density", "cell": [20, 200], "window": [0, 1500]}"#,
        );
        assert_eq!(check(&f, &scenario(), &l), Ok(()));
        assert_eq!(check(&field("{}"), &scenario(), &l), Ok(()));
    }

    #[test]
    fn each_field_is_refused_by_name_with_its_rule() {
        let cases = [
            (r#"{"cell": [0, 100]}"#, "cell", "0:100: the cell's DT is 0 s; a cell's duration DT (s) and length DX (m) are finite numbers above 0"),
            (r#"{"cell": [10, -5]}"#, "cell", "10:-5: the cell's DX is -5 m"),
            (r#"{"cell": [0.0001, 100]}"#, "cell", "15000000 time cells"),
            (r#"{"window": [600, 300]}"#, "window", "600:300 s: a window is two finite numbers, the start before the end"),
            (r#"{"window": [0, 2000]}"#, "window", "0:2000 s must lie inside the run 0:1500 s"),
            (r#"{"quantity": "occupancy"}"#, "quantity", "`occupancy` is not a quantity of the field: speed, flow or density"),
        ];
        for (text, name, want) in cases {
            let e = check(&field(text), &scenario(), &Limits::default()).unwrap_err();
            assert_eq!(e.field, name, "{text}");
            assert!(e.message.contains(want), "{text}: {}", e.message);
        }
    }

    #[test]
    fn unknown_fields_are_refused_by_serde() {
        assert!(serde_json::from_str::<SavedField>(r#"{"cells": [1, 2]}"#).is_err());
    }
}
