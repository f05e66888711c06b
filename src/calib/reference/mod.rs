//! The field std curve a std-curve objective, a sweep or a panel is scored against, and the
//! one rule every such curve obeys: [`MIN_REFERENCE_CARS`] to [`Limits::cars`] cars, each std
//! finite and 0 to [`MAX_REFERENCE_STD`] m/s ([`check_reference_curve`]). A curve is the
//! paper's merged fit, a loaded `car,std` CSV ([`csv`]), a saved lab's [`FieldReference`] or a
//! given curve (e.g. the NGSIM section's merged curve); each is checked by that rule, with one
//! message.

pub mod csv;

use crate::analysis;
use crate::budget::{readable_number as show, Limits};
use crate::models::ParamError;
use serde::{Deserialize, Serialize};

/// Fewest cars a field std curve has: the leader and two followers, the fewest that show how
/// the std grows along a platoon. One rule for every reference (a loaded CSV, a saved state,
/// a calibration's objective, a map).
pub const MIN_REFERENCE_CARS: usize = 3;

/// Largest std of speed a field curve may hold, m/s (360 km/h: no road's speeds vary by that
/// much; larger numbers are typing or unit slips, and would overflow the scores).
pub const MAX_REFERENCE_STD: f64 = 100.0;

/// One car's std of speed in a field curve: finite, 0 to [`MAX_REFERENCE_STD`] m/s.
pub fn check_std_value(v: f64) -> Result<(), String> {
    if v.is_finite() && (0.0..=MAX_REFERENCE_STD).contains(&v) {
        Ok(())
    } else {
        Err(format!(
            "{} is not a std of speed in m/s (finite, 0 to {MAX_REFERENCE_STD})",
            show(v)
        ))
    }
}

/// A field std curve: [`MIN_REFERENCE_CARS`] to [`Limits::cars`] cars, each by
/// [`check_std_value`]. The error names the car's index where one is refused.
pub fn check_reference_curve(std: &[f64], limits: &Limits) -> Result<(), (Option<usize>, String)> {
    let n = std.len();
    if n < MIN_REFERENCE_CARS || n as u64 > limits.cars {
        return Err((
            None,
            format!(
                "a field std curve of {n} cars; it needs {MIN_REFERENCE_CARS} to {} cars",
                limits.cars
            ),
        ));
    }
    for (i, &v) in std.iter().enumerate() {
        check_std_value(v).map_err(|m| (Some(i), format!("{m}: car {}", i + 1)))?;
    }
    Ok(())
}

/// A field std curve the panels are scored against, as a saved lab and the page hold it: m/s
/// per car, car 1 first, and optionally the exponential fit y = a·exp(−x/x0) + y0 drawn in its
/// place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldReference {
    /// Legend text (default "field data").
    #[serde(default = "default_label")]
    pub label: String,
    /// s.d. of speed per car, m/s, car 1 first.
    pub std: Vec<f64>,
    /// A fit drawn in place of the points, if any.
    #[serde(default)]
    pub curve: Option<ReferenceCurve>,
}

/// The fit y = a·exp(−x/x0) + y0 of a field reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceCurve {
    /// Amplitude a, m/s.
    pub a: f64,
    /// Decay length x0, in cars.
    pub x0: f64,
    /// Asymptote y0, m/s.
    pub y0: f64,
}

fn default_label() -> String {
    "field data".into()
}

/// Checks a field reference: its std by [`check_reference_curve`]; a fit with finite a, y0
/// and a finite x0 ≠ 0. The error's parameter is the refused field's path within the
/// reference (`std`, `std[2]`, `curve.x0`).
pub fn check_field_reference(
    r: FieldReference,
    limits: &Limits,
) -> Result<FieldReference, ParamError> {
    check_reference_curve(&r.std, limits).map_err(|(i, m)| match i {
        Some(i) => ParamError::new(format!("std[{i}]"), m),
        None => ParamError::new("std", m),
    })?;
    if let Some(c) = &r.curve {
        for (name, v) in [("a", c.a), ("x0", c.x0), ("y0", c.y0)] {
            if !v.is_finite() || (name == "x0" && v == 0.0) {
                return Err(ParamError::new(
                    format!("curve.{name}"),
                    format!(
                        "{} is not allowed: the field curve needs finite a, y0 and x0 ≠ 0",
                        show(v)
                    ),
                ));
            }
        }
    }
    Ok(r)
}

/// A field std-of-speed curve (m/s, car 1 first). JSON: `"paper"` or `{"curve": [..]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Reference {
    /// The paper's merged fit y = −10.4·exp(−x/94.29) + 10.56 at cars 1..N.
    #[default]
    Paper,
    /// A curve given car by car (a loaded CSV, the NGSIM merged curve).
    Curve(Vec<f64>),
}

impl Reference {
    /// The curve for a platoon of `cars` cars: the paper's fit at cars 1..=cars, or the given
    /// curve after [`check_reference`]. The error names the field `reference`.
    pub fn curve(&self, cars: usize) -> Result<Vec<f64>, ParamError> {
        match self {
            Reference::Paper => Ok(analysis::paper_reference(cars)),
            Reference::Curve(c) => {
                check_reference(c)?;
                Ok(c.clone())
            }
        }
    }

    /// `paper` or `curve (N cars)`, for reports.
    pub fn label(&self) -> String {
        match self {
            Reference::Paper => "paper".into(),
            Reference::Curve(c) => format!("curve ({} cars)", c.len()),
        }
    }
}

/// A reference curve by the one rule of every field curve ([`check_reference_curve`]),
/// against the process's limits. The error names the field `reference`.
pub fn check_reference(curve: &[f64]) -> Result<(), ParamError> {
    check_reference_curve(curve, &Limits::current())
        .map_err(|(_, m)| ParamError::new("reference", m))
}

/// Reads a field std curve from the bytes of a CSV file: the page's "Load CSV" format
/// ([`csv::read_field_reference`]: `car,std` rows or one std per line, binary data and too
/// many cars refused with `file:line:column`; the curve by [`check_reference_curve`]). The
/// error names the field `reference`.
pub fn read_reference_csv(
    bytes: &[u8],
    file_name: &str,
    limits: &Limits,
) -> Result<Vec<f64>, ParamError> {
    csv::read_field_reference(bytes, file_name, limits)
        .map(|r| r.std)
        .map_err(|m| ParamError::new("reference", m))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Vec<f64>, ParamError> {
        read_reference_csv(text.as_bytes(), "f.csv", &Limits::default())
    }

    #[test]
    fn reads_car_std_rows_and_plain_columns() {
        let c = read("car,std,sd\n1,0.2,0\n2,0.5,0\n3,0.9,0\n").unwrap();
        assert_eq!(c, [0.2, 0.5, 0.9]);
        assert_eq!(read("0.1\n0.2\n\n0.3\n").unwrap(), [0.1, 0.2, 0.3]);
    }

    #[test]
    fn bad_references_name_the_line() {
        let e = read("car,std\n1,0.2\n2,NaN\n3,1\n").unwrap_err();
        assert!(
            e.message.contains("f.csv:3:3") && e.message.contains("NaN"),
            "{e}"
        );
        // One rule and one message for every too-short curve.
        for short in ["1,0.2\n", "1,0.2\n2,0.3\n"] {
            let e = read(short).unwrap_err();
            let n = short.lines().count();
            assert_eq!(
                e.message,
                format!("f.csv: a field std curve of {n} cars; it needs 3 to 100000 cars")
            );
        }
        let e = Reference::Curve(vec![0.1, 0.2]).curve(2).unwrap_err();
        assert_eq!(
            e.message,
            "a field std curve of 2 cars; it needs 3 to 100000 cars"
        );
        let e = read("1,0.2\n3,0.3\n").unwrap_err();
        assert!(
            e.message.contains("f.csv:2:1") && e.message.contains("expected car 2"),
            "{e}"
        );
        let e = read("1,0.2\n2,x\n").unwrap_err();
        assert!(e.message.contains("f.csv:2:3"), "{e}");
        let e = read("1,0.2\n2,\u{0}\n").unwrap_err();
        assert!(e.message.contains("binary data"), "{e}");
        assert_eq!(e.parameter, "reference");
        assert!(Reference::Curve(vec![1.0, f64::NAN, 2.0]).curve(3).is_err());
    }
}
