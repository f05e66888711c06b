//! The field std curve a std-curve objective or a sweep is scored against: the paper's merged
//! fit, a loaded `car,std` CSV, or a given curve (e.g. the NGSIM section's merged curve).

use crate::analysis;
use crate::models::ParamError;
use serde::{Deserialize, Serialize};

/// Fewest cars a reference curve must have.
pub const MIN_REFERENCE_CARS: usize = 3;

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

/// A reference needs at least [`MIN_REFERENCE_CARS`] cars, each a finite std ≥ 0.
pub fn check_reference(curve: &[f64]) -> Result<(), ParamError> {
    if curve.len() < MIN_REFERENCE_CARS {
        return Err(ParamError::new(
            "reference",
            format!(
                "{} points; a reference curve needs at least {MIN_REFERENCE_CARS} cars",
                curve.len()
            ),
        ));
    }
    if let Some((i, v)) = curve
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
    {
        return Err(ParamError::new(
            "reference",
            format!(
                "car {} has std {v}; a reference must be finite and not negative",
                i + 1
            ),
        ));
    }
    Ok(())
}

/// Reads a field std curve from CSV text: `car,std` rows (cars 1, 2, 3, … in order; a header
/// line and extra columns are allowed, e.g. the page's std export) or one std per line; cells
/// separated by `,`, `;`, tabs or spaces. Errors say `file:line: what`.
pub fn parse_reference_csv(text: &str, file_name: &str) -> Result<Vec<f64>, ParamError> {
    let mut std = Vec::new();
    let bad = |line: usize, what: String| {
        ParamError::new("reference", format!("{file_name}:{line}: {what}"))
    };
    for (i, line) in text.lines().enumerate() {
        let cells: Vec<&str> = line
            .split([',', ';', '\t', ' '])
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .collect();
        if cells.is_empty() {
            continue;
        }
        let nums: Vec<Option<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
        if nums.iter().any(|n| n.is_none()) {
            if std.is_empty() {
                continue; // a header
            }
            let short: String = line.chars().take(40).collect();
            return Err(bad(i + 1, format!("`{short}` is not numbers")));
        }
        let nums: Vec<f64> = nums.into_iter().flatten().collect();
        let v = if nums.len() >= 2 {
            if nums[0] != (std.len() + 1) as f64 {
                return Err(bad(
                    i + 1,
                    format!(
                        "car {}, expected car {} (cars must run 1, 2, 3, … in order)",
                        nums[0],
                        std.len() + 1
                    ),
                ));
            }
            nums[1]
        } else {
            nums[0]
        };
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(
                i + 1,
                format!("std {v} is not a finite number ≥ 0 (m/s)"),
            ));
        }
        std.push(v);
    }
    check_reference(&std)
        .map_err(|e| ParamError::new("reference", format!("{file_name}: {}", e.message)))?;
    Ok(std)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_car_std_rows_and_plain_columns() {
        let c = parse_reference_csv("car,std,sd\n1,0.2,0\n2,0.5,0\n3,0.9,0\n", "f.csv").unwrap();
        assert_eq!(c, [0.2, 0.5, 0.9]);
        assert_eq!(
            parse_reference_csv("0.1\n0.2\n\n0.3\n", "g").unwrap(),
            [0.1, 0.2, 0.3]
        );
    }

    #[test]
    fn bad_references_name_the_line() {
        let e = parse_reference_csv("car,std\n1,0.2\n2,NaN\n3,1\n", "f.csv").unwrap_err();
        assert!(
            e.message.contains("f.csv:3") && e.message.contains("NaN"),
            "{e}"
        );
        let e = parse_reference_csv("1,0.2\n2,0.3\n", "f.csv").unwrap_err();
        assert!(e.message.contains("at least 3"), "{e}");
        let e = parse_reference_csv("1,0.2\n3,0.3\n", "f.csv").unwrap_err();
        assert!(
            e.message.contains("f.csv:2") && e.message.contains("expected car 2"),
            "{e}"
        );
        let e = parse_reference_csv("1,0.2\n2,x\n", "f.csv").unwrap_err();
        assert!(e.message.contains("f.csv:2"), "{e}");
        assert!(Reference::Curve(vec![1.0, f64::NAN, 2.0]).curve(3).is_err());
    }
}
