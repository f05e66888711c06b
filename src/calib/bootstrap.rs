//! A seeded percentile bootstrap over seeds: how far a statistic of K seed runs could be from
//! the one an endless ensemble would give.
//!
//! Resample `i` draws K seed indices with replacement from one `Xoshiro256PlusPlus` stream
//! (`seed_from_u64(seed)`); each index is Lemire's multiply-shift of a 64-bit draw, so the draws
//! are the same on every target (no `usize`-width dependence) and for every thread count (the
//! bootstrap runs on the calling thread, after the runs). The interval is the 2.5th and 97.5th
//! percentiles of the resampled statistic (linear interpolation between order statistics,
//! Hyndman & Fan's type 7): Efron's percentile interval.

use crate::models::ParamError;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// Default number of resamples (the percentile interval's endpoints move by a few thousandths
/// of the statistic's spread from one bootstrap seed to another at this size).
pub const DEFAULT_RESAMPLES: usize = 2000;
/// Fewest resamples a request may ask for (a 95 % interval of fewer is mostly noise).
pub const MIN_RESAMPLES: usize = 100;
/// Most resamples a request may ask for.
pub const MAX_RESAMPLES: usize = 100_000;
/// The interval's coverage.
pub const LEVEL: f64 = 0.95;

/// How an interval was found, for reports: `{"kind":"paired percentile bootstrap",
/// "resamples":2000,"seed":1,"level":0.95}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Method {
    /// `percentile bootstrap` or `paired percentile bootstrap`.
    pub kind: String,
    /// Resamples drawn.
    pub resamples: usize,
    /// Seed of the resampling stream.
    pub seed: u64,
    /// Coverage (0.95).
    pub level: f64,
}

/// Refuses a resample count outside [`MIN_RESAMPLES`]..=[`MAX_RESAMPLES`], naming `field`.
pub fn check_resamples(field: &str, resamples: usize) -> Result<(), ParamError> {
    if (MIN_RESAMPLES..=MAX_RESAMPLES).contains(&resamples) {
        return Ok(());
    }
    Err(ParamError::new(
        field,
        format!("{resamples} resamples: give {MIN_RESAMPLES} to {MAX_RESAMPLES}"),
    ))
}

/// The [`LEVEL`] percentile interval `[lo, hi]` of `statistic` over `resamples` resamples of
/// `n` indices. `statistic` gets each resample's indices (0..n, with repeats).
pub fn interval(
    n: usize,
    resamples: usize,
    seed: u64,
    mut statistic: impl FnMut(&[usize]) -> f64,
) -> [f64; 2] {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut idx = vec![0usize; n];
    let mut stats: Vec<f64> = (0..resamples)
        .map(|_| {
            for i in idx.iter_mut() {
                *i = ((rng.next_u64() as u128 * n as u128) >> 64) as usize;
            }
            statistic(&idx)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    let tail = (1.0 - LEVEL) / 2.0;
    [quantile(&stats, tail), quantile(&stats, 1.0 - tail)]
}

/// The `p` quantile of sorted `x` (type 7: `x[h]` interpolated at h = (n − 1)·p).
pub fn quantile(x: &[f64], p: f64) -> f64 {
    match x.len() {
        0 => f64::NAN,
        1 => x[0],
        n => {
            let h = (n - 1) as f64 * p;
            let lo = h.floor() as usize;
            let hi = (lo + 1).min(n - 1);
            x[lo] + (h - lo as f64) * (x[hi] - x[lo])
        }
    }
}

/// The mean of `values` at `idx`.
pub fn mean_at(values: &[f64], idx: &[usize]) -> f64 {
    idx.iter().map(|&i| values[i]).sum::<f64>() / idx.len() as f64
}

/// The RMSE (eq. 23) against `reference` of the mean of `curves` at `idx` (a resample of the
/// seeds), over cars `start + 1 ..= start + reference.len()`; `mean` is scratch of the
/// reference's length. NaN when a curve holds NaN there.
pub fn seed_mean_rmse_at(
    curves: &[Vec<f64>],
    idx: &[usize],
    start: usize,
    reference: &[f64],
    mean: &mut [f64],
) -> f64 {
    mean.iter_mut().for_each(|m| *m = 0.0);
    for &k in idx {
        for (m, v) in mean
            .iter_mut()
            .zip(&curves[k][start..start + reference.len()])
        {
            *m += v;
        }
    }
    let k = idx.len() as f64;
    mean.iter_mut().for_each(|m| *m /= k);
    crate::analysis::rmse(mean, reference).unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_7_quantiles_interpolate_between_order_statistics() {
        let x = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 8.0);
        // h = 3 · 0.5 = 1.5: halfway between 2 and 4.
        assert_eq!(quantile(&x, 0.5), 3.0);
        // h = 3 · 0.25 = 0.75.
        assert_eq!(quantile(&x, 0.25), 1.75);
    }

    #[test]
    fn a_constant_statistic_has_a_point_interval() {
        assert_eq!(interval(10, 500, 3, |_| 2.5), [2.5, 2.5]);
    }

    #[test]
    fn resampled_indices_stay_in_range_and_cover_them_all() {
        let mut seen = [0usize; 7];
        interval(7, 300, 9, |idx| {
            for &i in idx {
                seen[i] += 1;
            }
            0.0
        });
        assert!(seen.iter().all(|&c| c > 0), "{seen:?}");
        assert_eq!(seen.iter().sum::<usize>(), 7 * 300);
    }

    #[test]
    fn the_mean_of_normal_draws_is_covered_at_about_the_stated_level() {
        // 400 samples of 30 draws from N(0,1) (from the engine's own normal sampler): the
        // percentile interval of the mean holds 0 in about 95 % of them; binomial s.d. of the
        // coverage over 400 trials is 1.1 %, and the percentile interval of a mean of 30 is
        // known to under-cover slightly (about 93-94 %), so 88 % to 99 % is a 4-s.d. band.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
        let mut covered = 0;
        for t in 0..400 {
            let x: Vec<f64> = (0..30)
                .map(|_| crate::models::normal::standard_normal(&mut rng))
                .collect();
            let [lo, hi] = interval(x.len(), 1000, t, |idx| mean_at(&x, idx));
            if lo <= 0.0 && 0.0 <= hi {
                covered += 1;
            }
        }
        assert!((352..=396).contains(&covered), "{covered} of 400");
    }
}
