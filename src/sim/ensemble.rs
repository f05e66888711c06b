//! Runs over several seeds: per-car mean and s.d. of the std-of-speed curve.

use super::batch::{std_curves, Threads};
use super::run::{run, RunResult};
use super::scenario::Scenario;
use crate::analysis;
use crate::models::{ModelSpec, ParamError};
use serde::Serialize;

/// The seeds of a K-seed ensemble starting at `base`: base, base+1, ..., base+K−1.
pub fn seeds(base: u64, k: usize) -> Vec<u64> {
    (0..k as u64).map(|i| base.wrapping_add(i)).collect()
}

/// [`seeds`] refused when the last seed would pass 2^64 − 1 (they would wrap to 0, 1, …):
/// the error names the first seed (`seed`) and its largest allowed value. Check the count
/// against the budget ([`crate::budget::Limits::seeds`]) first: this allocates `k` seeds.
pub fn checked_seeds(base: u64, k: u64) -> Result<Vec<u64>, ParamError> {
    let last = k.saturating_sub(1);
    if base.checked_add(last).is_none() {
        return Err(ParamError::new(
            "seed",
            format!(
                "{base} with {k} seeds would pass the largest seed {} (2^64 − 1); the first seed may be at most {}",
                u64::MAX,
                u64::MAX - last
            ),
        ));
    }
    Ok(seeds(base, k as usize))
}

/// Std curves of one model over several seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ensemble {
    /// Model id.
    pub model: &'static str,
    /// The seeds run, in order (one curve each).
    pub seeds: Vec<u64>,
    /// One std-of-speed curve per seed (m/s, car 1 first).
    pub curves: Vec<Vec<f64>>,
    /// Per-car mean over seeds.
    pub mean: Vec<f64>,
    /// Per-car sample s.d. over seeds (divides by K − 1; 0 for a single seed).
    pub sd: Vec<f64>,
    /// Collisions per seed.
    pub collisions: Vec<usize>,
    /// Smallest spacing over all seeds, m.
    pub min_spacing: f64,
    /// The full result of the first seed (trajectories, traces); the other seeds keep only
    /// their curves.
    pub first: RunResult,
}

/// Runs `spec` on `scenario` for every seed. Trajectories and traces are recorded for the first
/// seed only.
pub fn run_ensemble(
    spec: &ModelSpec,
    scenario: &Scenario,
    seeds: &[u64],
) -> Result<Ensemble, ParamError> {
    let Some((&first_seed, rest)) = seeds.split_first() else {
        return Err(ParamError::new("seeds", "at least one seed is needed"));
    };
    let first = run(spec, scenario, first_seed)?;
    let mut curves = vec![first.std_speed.clone()];
    let mut collisions = vec![first.collisions];
    let mut min_spacing = first.min_spacing;
    if !rest.is_empty() {
        let b = std_curves(std::slice::from_ref(spec), scenario, rest, Threads::ONE)?;
        curves.extend(b.curves_of(0));
        collisions.extend_from_slice(&b.collisions);
        min_spacing = b.min_spacing.iter().fold(min_spacing, |m, &s| m.min(s));
    }
    let (mean, sd) = mean_and_sd(&curves);
    Ok(Ensemble {
        model: spec.id(),
        seeds: seeds.to_vec(),
        curves,
        mean,
        sd,
        collisions,
        min_spacing,
        first,
    })
}

/// Per-index mean and sample s.d. (K − 1) of equally long curves, by
/// [`analysis::MeanSd::of`] per car (so the mean is the seed-mean curve that Table 1 scores).
pub fn mean_and_sd(curves: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = curves.first().map_or(0, |c| c.len());
    if curves.is_empty() {
        return (vec![0.0; n], vec![0.0; n]);
    }
    (0..n)
        .map(|k| {
            let m = analysis::MeanSd::of(&curves.iter().map(|c| c[k]).collect::<Vec<_>>());
            (m.mean, m.sd)
        })
        .unzip()
}
