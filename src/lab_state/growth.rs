//! A panel's Growth section as saved (the `growth` of a saved panel, www/growth.js): whether it
//! is open, its fields as typed (an absent field is the core's default) and whether the
//! occupancy was shown, so a reopened lab estimates the same transfer and bins the same
//! follower against the same panel. The numbers are not saved: the section computes them
//! again from the panel's run, which is deterministic. Checked like any input before the page
//! applies it; a refusal names the JSON path and the rule.
//!
//! ```json
//! {"open": true, "car": 5, "segment": 204.8, "occupancy_car": 3, "against": 2, "occupancy": true,
//!  "measure": "amplitude"}
//! ```

use super::{refuse, show, StateError};
use crate::growth::AMPLIFICATION_MEASURES;
use crate::sim::Scenario;
use serde::{Deserialize, Serialize};

/// A panel's saved Growth section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedGrowth {
    /// The section is open (its Γ and transfer are shown).
    #[serde(default)]
    pub open: bool,
    /// The transfer's car K (from car K − 1), 2 to the platoon's cars.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub car: Option<f64>,
    /// The transfer's Welch segment, s (absent: the core's default for the window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment: Option<f64>,
    /// The follower whose speed–spacing occupancy is binned, 2 to the platoon's cars.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupancy_car: Option<f64>,
    /// The other panel binned on the same cells: its number (1 = the first panel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub against: Option<f64>,
    /// The occupancy was shown.
    #[serde(default)]
    pub occupancy: bool,
    /// What Γ is taken of, an id of [`AMPLIFICATION_MEASURES`] (absent: the std of speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measure: Option<String>,
}

fn car(field: &str, v: Option<f64>, cars: usize) -> Result<(), StateError> {
    match v {
        Some(k) if !(k.fract() == 0.0 && (2.0..=cars as f64).contains(&k)) => Err(refuse(
            field,
            format!(
                "{} is not a follower of this platoon: a whole number from 2 to {cars}",
                show(k)
            ),
        )),
        _ => Ok(()),
    }
}

/// Checks a saved Growth section against its panel's scenario: cars are followers of the
/// platoon, the segment a positive time no longer than the analysis window.
pub fn check(g: &SavedGrowth, scenario: &Scenario) -> Result<(), StateError> {
    car("car", g.car, scenario.n_vehicles)?;
    car("occupancy_car", g.occupancy_car, scenario.n_vehicles)?;
    if let Some(m) = &g.measure {
        if !AMPLIFICATION_MEASURES.iter().any(|(id, _)| id == m) {
            let ids: Vec<&str> = AMPLIFICATION_MEASURES.iter().map(|(id, _)| *id).collect();
            return Err(refuse(
                "measure",
                format!(
                    "`{m}` is not a measure of the amplification: use {}",
                    ids.join(" or ")
                ),
            ));
        }
    }
    let (a, b) = scenario.window;
    if let Some(s) = g.segment {
        if !(s.is_finite() && s > 0.0 && s <= b - a) {
            return Err(refuse(
                "segment",
                format!(
                    "{} s is not a segment of the window {}–{} s: a time above 0 s and at most {} s",
                    show(s),
                    show(a),
                    show(b),
                    show(b - a)
                ),
            ));
        }
    }
    Ok(())
}

/// Checks that `against` names another panel of a lab of `panels` panels, this one being
/// number `own` (1-based).
pub fn check_against(g: &SavedGrowth, own: usize, panels: usize) -> Result<(), StateError> {
    match g.against {
        Some(k) if !(k.fract() == 0.0 && (1.0..=panels as f64).contains(&k) && k != own as f64) => {
            Err(refuse(
                "against",
                format!(
                    "{} is not another panel of this lab: a panel number from 1 to {panels}, not {own} (this panel)",
                    show(k)
                ),
            ))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        Scenario {
            n_vehicles: 10,
            window: (300.0, 1500.0),
            ..Scenario::default()
        }
    }

    fn growth(text: &str) -> SavedGrowth {
        serde_json::from_str(text).unwrap()
    }

    #[test]
    fn a_saved_section_inside_its_platoon_and_lab_is_kept() {
        let g = growth(
            r#"{"open": true, "car": 10, "segment": 1200, "occupancy_car": 2, "against": 1, "occupancy": true, "measure": "amplitude"}"#,
        );
        assert_eq!(check(&g, &scenario()), Ok(()));
        assert_eq!(check_against(&g, 2, 2), Ok(()));
        assert_eq!(check(&growth("{}"), &scenario()), Ok(()));
        assert_eq!(check_against(&growth("{}"), 1, 1), Ok(()));
    }

    #[test]
    fn each_field_is_refused_by_name_with_its_rule() {
        let cases = [
            (r#"{"car": 1}"#, "car", "1 is not a follower of this platoon: a whole number from 2 to 10"),
            (r#"{"car": 11}"#, "car", "11 is not a follower"),
            (r#"{"occupancy_car": 2.5}"#, "occupancy_car", "2.5 is not a follower"),
            (r#"{"segment": 0}"#, "segment", "0 s is not a segment of the window 300–1500 s: a time above 0 s and at most 1200 s"),
            (r#"{"segment": 1200.5}"#, "segment", "1200.5 s is not a segment"),
            (r#"{"against": 2}"#, "against", "2 is not another panel of this lab: a panel number from 1 to 3, not 2 (this panel)"),
            (r#"{"against": 4}"#, "against", "4 is not another panel"),
            (r#"{"against": 0}"#, "against", "0 is not another panel"),
            (r#"{"measure": "rms"}"#, "measure", "`rms` is not a measure of the amplification: use std or amplitude"),
        ];
        for (text, field, want) in cases {
            let g = growth(text);
            let e = check(&g, &scenario())
                .and_then(|()| check_against(&g, 2, 3))
                .unwrap_err();
            assert_eq!(e.field, field, "{text}");
            assert!(e.message.starts_with(want), "{text}: {}", e.message);
        }
    }

    #[test]
    fn unknown_fields_are_refused_by_serde() {
        assert!(serde_json::from_str::<SavedGrowth>(r#"{"cars": 3}"#).is_err());
    }
}
