//! What a saved calibration, a saved map and a saved profile share: how the search ended
//! ([`Status`]), the free parameters it searched ([`SpaceParam`]) and the longest it may have
//! taken ([`MAX_SECONDS`]).

use serde::{Deserialize, Serialize};

/// Longest a saved search or map may have taken, s (a year): a larger or negative time is not
/// one the page measured.
pub const MAX_SECONDS: f64 = 31_536_000.0;

/// How a finished search or map ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Ran to its budget.
    Done,
    /// Stopped by the user; the best so far is kept.
    Cancelled,
    /// Stopped by an error; the best so far is kept.
    Failed,
}

/// A free parameter as the search used it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceParam {
    /// Parameter name.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}
