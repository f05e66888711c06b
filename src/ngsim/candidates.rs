//! The candidates of every period of a file, what the CLI's `ngsim FILE --platoons` prints:
//! on a given lane or else the period's leftmost (the paper's choice), each period's platoons
//! best first ([`propose_platoons`]), or why none qualifies ([`candidate_shortfall`]).

use super::dataset::Dataset;
use super::platoon::{propose_platoons, LaneDiagram, Platoon, PlatoonOptions};
use super::shortfall::{candidate_shortfall, CandidateShortfall};
use serde::Serialize;

/// The leftmost lane (smallest Lane_ID, Lane_ID 1 being the median lane in NGSIM) with kept
/// rows in the period: the paper's choice.
pub fn leftmost_lane(ds: &Dataset, period: usize) -> Option<u8> {
    ds.vehicles
        .iter()
        .filter(|v| v.period == period)
        .flat_map(|v| v.rows.clone())
        .map(|r| ds.rows.lane[r])
        .min()
}

/// The candidates of one period and lane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodPlatoons {
    /// Index into [`Dataset::periods`].
    pub period: usize,
    /// Name of its location.
    pub location_name: String,
    /// Lane_ID.
    pub lane: u8,
    /// The platoons found, best first.
    pub candidates: Vec<Platoon>,
    /// Why none qualifies, with counts, when `candidates` is empty.
    pub shortfall: Option<CandidateShortfall>,
}

/// Candidates for every period with kept rows, on `lane` or else the period's leftmost lane
/// (what the CLI's `ngsim FILE --platoons` prints).
pub fn candidates_by_period(
    ds: &Dataset,
    lane: Option<u8>,
    opts: &PlatoonOptions,
) -> Vec<PeriodPlatoons> {
    (0..ds.periods.len())
        .filter_map(|p| {
            let lane = lane.or_else(|| leftmost_lane(ds, p))?;
            let d = LaneDiagram::new(ds, p, lane, opts).ok()?;
            let candidates = propose_platoons(&d, opts);
            let shortfall = candidates.is_empty().then(|| candidate_shortfall(&d, opts));
            Some(PeriodPlatoons {
                period: p,
                location_name: ds.periods[p].location_name.clone(),
                lane,
                candidates,
                shortfall,
            })
        })
        .collect()
}
