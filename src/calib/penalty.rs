//! What a candidate that failed scores, for every objective (the std curve's and the
//! trajectories'): a run that collided (or stopped on a non-finite state) adds
//! [`FAILED_RUN_PENALTY`] to the error, and the error itself is capped at it, so a collision-free
//! candidate ranks before any candidate with a collision and fewer failed runs rank before more.

/// Added to a candidate's value for each run that collided or did not stay finite.
pub const FAILED_RUN_PENALTY: f64 = 1.0e6;
/// A candidate that could not run at all (parameters refused together, e.g. the Insensitive
/// model's region) scores this.
pub const REFUSED_VALUE: f64 = 1.0e12;

/// The minimised value of an error `raw` over runs of which `failed` failed: `raw` capped at
/// [`FAILED_RUN_PENALTY`] (a non-finite `raw` counts as the penalty), plus the penalty per
/// failed run.
pub fn penalised(raw: f64, failed: usize) -> f64 {
    let raw = if raw.is_finite() {
        raw.min(FAILED_RUN_PENALTY)
    } else {
        FAILED_RUN_PENALTY
    };
    raw + FAILED_RUN_PENALTY * failed as f64
}
