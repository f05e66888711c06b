//! The field std curve a std-curve objective or a sweep is scored against: the paper's merged
//! fit, a loaded `car,std` CSV, or a given curve (e.g. the NGSIM section's merged curve).

use crate::analysis;
use crate::budget::Limits;
use crate::lab_state;
use crate::models::ParamError;
use serde::{Deserialize, Serialize};

pub use crate::lab_state::MIN_REFERENCE_CARS;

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

/// A reference curve by the one rule of every field curve
/// ([`lab_state::check_reference_curve`]), against the process's limits. The error names the
/// field `reference`.
pub fn check_reference(curve: &[f64]) -> Result<(), ParamError> {
    lab_state::check_reference_curve(curve, &Limits::current())
        .map_err(|(_, m)| ParamError::new("reference", m))
}

/// Reads a field std curve from the bytes of a CSV file: the page's "Load CSV" format
/// ([`crate::lab_state::reference_csv::read_reference_csv`]: `car,std` rows or one std per line, binary data
/// and too many cars refused with `file:line:column`; the curve by [`check_reference`]'s
/// rule). The error names the field `reference`.
pub fn read_reference_csv(
    bytes: &[u8],
    file_name: &str,
    limits: &Limits,
) -> Result<Vec<f64>, ParamError> {
    lab_state::reference_csv::read_reference_csv(bytes, file_name, limits)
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
