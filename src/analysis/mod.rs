//! The paper's analysis as pure functions over slices (no dependency on `sim`):
//!
//! - [`fit`](mod@fit): the exponential fit y = a·exp(−x/x0) + y0 of Figure 4(b), and the paper's merged
//!   fit [`PAPER_FIT`] (a = −10.4, x0 = 94.29, y0 = 10.56, in m/s);
//! - [`concavity`](mod@concavity): the concave/convex/linear/no-growth verdict on the front of a std curve, the
//!   paper's central question, with the curvature statistic it rests on;
//! - [`scores`](mod@scores): RMSE (eq. 23) and RMSPE (eq. 24) of a simulated std curve against field data,
//!   per seed and for the seed-mean curve (Table 1);
//! - [`collapse`](mod@collapse): the horizontal shifts of Figure 4 / Appendix B that put several datasets
//!   on one curve;
//! - [`stability`](mod@stability): the linear string stability of Section 3 for any deterministic model:
//!   equilibrium spacing, partial derivatives, |H(jω)| of eq. (10) and ‖H‖∞;
//! - [`growth`](mod@growth): the per-link amplification Γᵢ = σᵢ/σᵢ₋₁ along a platoon;
//! - [`occupancy`](mod@occupancy): the region of the speed–spacing plane a follower covers (a 2D
//!   histogram) and the overlap distance between two such regions;
//! - [`spectral`](mod@spectral): the empirical transfer function between consecutive cars
//!   (Welch's cross-spectral estimate: gain, phase, coherence), measured where eq. (10) predicts;
//! - [`field`](mod@field): the speed, flow and density of a time–space diagram on a grid of
//!   cells, Edie's (1963) generalized definitions, from the vehicles' paths.
//!
//! Curves are indexed by car: element 0 is car 1, the platoon leader
//! (docs/MODELS.md#conventions). Standard deviations of speed are in m/s. Every function checks
//! its input and returns an [`AnalysisError`] that says what is wrong and where, instead of
//! panicking.

pub mod collapse;
pub mod concavity;
pub mod field;
pub mod fit;
pub mod growth;
pub mod occupancy;
pub mod scores;
pub mod spectral;
pub mod stability;

pub use collapse::{collapse, collapse_with_shifts, Collapse};
pub use concavity::{concavity, ConcavityReport, Verdict, DEFAULT_FRONT};
pub use fit::{fit_exponential, ExpCurve, ExpFit, FitError, PAPER_FIT};
pub use growth::{
    amplification, amplification_over_seeds, amplitude_ratio, peak_to_peak, AmplificationSummary,
};
pub use scores::{
    curve_scores, paper_reference, rmse, rmspe, score_seeds, CurveScores, MeanSd, SeedScore,
};
pub use spectral::{welch_transfer, TransferEstimate};
pub use stability::{
    equilibrium_spacing, partial_derivatives, stability, stability_on, transfer_magnitude,
    FrequencyGrid, Stability,
};

use std::fmt;

/// Why an analysis could not be done. The message names the argument, car or point at fault.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisError {
    /// The input data are unusable as given (too short, mismatched, not finite, constant, ...).
    Input(String),
    /// The exponential fit found no curvature: the best x0 runs off to the scan bound.
    NoCurvature(String),
    /// The problem has no solution for these data or parameters (no equilibrium, ...).
    NoSolution(String),
}

impl AnalysisError {
    /// The human-readable message.
    pub fn message(&self) -> &str {
        match self {
            AnalysisError::Input(m)
            | AnalysisError::NoCurvature(m)
            | AnalysisError::NoSolution(m) => m,
        }
    }
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.message())
    }
}

impl std::error::Error for AnalysisError {}

/// Checks that every value of `values` is finite; `what` names the series in the message and
/// `label` turns an index into a position (e.g. "car 3", "point 7").
pub(crate) fn check_finite(
    values: &[f64],
    what: &str,
    label: impl Fn(usize) -> String,
) -> Result<(), AnalysisError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(AnalysisError::Input(format!(
            "{what} at {} is {}, not a finite number",
            label(i),
            values[i]
        ))),
        None => Ok(()),
    }
}
