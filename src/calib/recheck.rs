//! The re-check of a calibration's best set on fresh seeds (seeds after the fit's, so
//! disjoint): the numbers a researcher quotes, each named for what it is, so that none reads as
//! the "±" of another.
//!
//! - `rmse`: the RMSE (eq. 23) of the fresh seeds' mean std curve, cars 1..N — Table 1's
//!   measure — with `rmse_ci95`, its 95 % percentile-bootstrap interval over resampled fresh
//!   seeds ([`super::bootstrap`]: each resample averages the resampled seeds' curves and scores
//!   that mean);
//! - `rmspe`: the RMSPE (eq. 24) of the same mean curve;
//! - `rmse_per_seed`: the mean and sample s.d. over the fresh seeds of each seed's own RMSE — how
//!   far one run is from the field curve, larger than `rmse` since single runs scatter.

use super::bootstrap::{self, Method};
use super::objective::std_score;
use crate::analysis::MeanSd;
use crate::sim::SeedCurves;
use serde::Serialize;

/// Resamples of the re-check's interval.
pub const RESAMPLES: usize = bootstrap::DEFAULT_RESAMPLES;
/// Seed of the re-check's resampling stream (fixed: the same runs give the same interval).
pub const BOOTSTRAP_SEED: u64 = 1;

/// The best set scored on fresh seeds (std-curve objective).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recheck {
    /// Number of fresh seeds.
    pub seeds: usize,
    /// The first fresh seed (they are first, first+1, ...).
    pub first_seed: u64,
    /// RMSE of the fresh seeds' mean curve over cars 1..N (Table 1's measure), m/s.
    pub rmse: f64,
    /// 95 % percentile-bootstrap interval of `rmse` over resampled fresh seeds, m/s.
    pub rmse_ci95: [f64; 2],
    /// RMSPE of the fresh seeds' mean curve over cars 1..N.
    pub rmspe: f64,
    /// Mean and sample s.d. over the fresh seeds of each seed's own RMSE, m/s.
    pub rmse_per_seed: MeanSd,
    /// How `rmse_ci95` was found.
    pub interval: Method,
    /// Collisions summed over the fresh seeds.
    pub collisions: usize,
}

/// The re-check of `runs` (one set's curves on the fresh seeds, in order) against `reference`
/// (cars 1..N). `None` when a run stopped early (NaN in its curve) or nothing ran.
pub fn recheck(runs: &SeedCurves, reference: &[f64]) -> Option<Recheck> {
    let s = std_score(runs, reference)?;
    let k = runs.curves.len();
    let n = runs.curves.first()?.len().min(reference.len());
    let reference = &reference[..n];
    let mut mean = vec![0.0; n];
    let rmse_ci95 = bootstrap::interval(k, RESAMPLES, BOOTSTRAP_SEED, |idx| {
        bootstrap::seed_mean_rmse_at(&runs.curves, idx, 0, reference, &mut mean)
    });
    Some(Recheck {
        seeds: k,
        first_seed: *runs.seeds.first()?,
        rmse: s.rmse,
        rmse_ci95,
        rmspe: s.rmspe,
        rmse_per_seed: MeanSd {
            mean: s.rmse_per_seed_mean,
            sd: s.rmse_sd,
        },
        interval: Method {
            kind: "percentile bootstrap".into(),
            resamples: RESAMPLES,
            seed: BOOTSTRAP_SEED,
            level: bootstrap::LEVEL,
        },
        collisions: s.collisions,
    })
}
