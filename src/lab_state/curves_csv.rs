//! The NGSIM section's CSV exports (the page only downloads them): every measured std curve,
//! one row per curve and car, and the collapse of Figure 4, one row per included curve and
//! car with its shifted car number and the merged fit there. Numbers in Rust's shortest
//! round-trip form; an empty field where a value does not exist; text fields quoted when
//! they hold a comma, a quote or a line break (RFC 4180).

use super::ngsim::{CurveKind, NgsimState};
use crate::analysis::ExpCurve;
use crate::budget::Plain;
use std::fmt::Write as _;

/// Header of [`measured_curves_csv`]: curve number (1 = first in the table), its label, its
/// kind (platoon or experiment), a platoon's file, period (from 1), lane and leader, the car
/// (1 = leader), its Vehicle_ID (platoons) and the std of speed, m/s.
pub const MEASURED_HEADER: &str = "curve,label,kind,file,period,lane,leader,car,vehicle_id,std_m_s";

/// Header of [`collapse_csv`]: curve number and label, the car, the curve's shift Δ (cars),
/// the shifted car k + Δ, the std of speed (m/s) and the merged fit a·exp(−x/x0) + y0 at the
/// shifted car (m/s, Figure 4b).
pub const COLLAPSE_HEADER: &str = "curve,label,car,shift_cars,shifted_car,std_m_s,fit_m_s";

/// A text field as CSV writes it.
fn text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Every curve of the section, one row per curve and car ([`MEASURED_HEADER`]).
pub fn measured_curves_csv(s: &NgsimState) -> String {
    let mut out = format!("{MEASURED_HEADER}\n");
    for (i, c) in s.curves.iter().enumerate() {
        let kind = match c.kind {
            CurveKind::Platoon => "platoon",
            CurveKind::Experiment => "experiment",
        };
        let p = c.platoon.as_ref();
        let (file, period, lane, leader) = match p {
            Some(p) => (
                text(&p.file),
                p.period.to_string(),
                p.lane.to_string(),
                p.leader.to_string(),
            ),
            None => Default::default(),
        };
        for (k, v) in c.std.iter().enumerate() {
            let vehicle = p
                .and_then(|p| p.vehicles.get(k))
                .map_or(String::new(), i64::to_string);
            let _ = writeln!(
                out,
                "{},{},{kind},{file},{period},{lane},{leader},{},{vehicle},{}",
                i + 1,
                text(&c.label),
                k + 1,
                Plain(*v)
            );
        }
    }
    out
}

/// The collapse: each included curve's cars at k + Δ with the merged fit there
/// ([`COLLAPSE_HEADER`]); `None` when the section has no collapse.
pub fn collapse_csv(s: &NgsimState) -> Option<String> {
    let col = s.collapse.as_ref()?;
    let fit = ExpCurve {
        a: col.fit.a,
        x0: col.fit.x0,
        y0: col.fit.y0,
    };
    let mut out = format!("{COLLAPSE_HEADER}\n");
    let included = s.curves.iter().enumerate().filter(|(_, c)| c.include);
    for ((i, c), shift) in included.zip(&col.shifts) {
        for (k, v) in c.std.iter().enumerate() {
            let x = (k + 1) as f64 + shift;
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{}",
                i + 1,
                text(&c.label),
                k + 1,
                Plain(*shift),
                Plain(x),
                Plain(*v),
                Plain(fit.eval(x))
            );
        }
    }
    Some(out)
}
