//! Many runs at once: the std curves of several parameter sets × seeds, in parallel natively
//! (rayon) and one after another on wasm32 (the page spreads work over its Web Workers instead).
//!
//! Each (spec, seed) run is a pure function ([`super::run`]), and results are collected in index
//! order, so a batch gives the same bits for any number of threads.

use super::ensemble::{curves_only, mean_and_sd};
use super::run::run;
use super::scenario::Scenario;
use crate::models::{ModelSpec, ParamError};
use serde::{Deserialize, Serialize};

/// How many threads a batch may use: `0` = every core (rayon's global pool), `n` = a pool of
/// `n` threads. Ignored on wasm32, where batches run on the calling thread.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Threads(pub usize);

impl Threads {
    /// Every core.
    pub const ALL: Threads = Threads(0);
    /// The calling thread only.
    pub const ONE: Threads = Threads(1);

    /// `f(0), f(1), …, f(n − 1)` in index order, computed on up to `self` threads.
    pub fn map<T, F>(self, n: usize, f: F) -> Vec<T>
    where
        T: Send,
        F: Fn(usize) -> T + Sync + Send,
    {
        #[cfg(not(target_arch = "wasm32"))]
        {
            use rayon::prelude::*;
            if n <= 1 || self.0 == 1 {
                return (0..n).map(f).collect();
            }
            let go = || (0..n).into_par_iter().map(&f).collect::<Vec<T>>();
            if self.0 == 0 {
                return go();
            }
            match rayon::ThreadPoolBuilder::new().num_threads(self.0).build() {
                Ok(pool) => pool.install(go),
                // No threads to be had: the same results, on this thread.
                Err(_) => (0..n).map(f).collect(),
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            (0..n).map(f).collect()
        }
    }
}

/// Std curves of `specs.len()` parameter sets over the same seeds (common random numbers).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StdBatch {
    /// Cars per curve (the scenario's N).
    pub cars: usize,
    /// The seeds every spec ran with.
    pub seeds: Vec<u64>,
    /// Number of specs.
    pub specs: usize,
    /// Std of speed per car, m/s: row-major `[spec][seed][car]`.
    pub curves: Vec<f64>,
    /// Collisions per run, `[spec][seed]`.
    pub collisions: Vec<usize>,
    /// Runs stopped by a non-finite state, `[spec][seed]` (their curves hold NaN).
    pub non_finite: Vec<bool>,
    /// Smallest spacing of any follower per run, m, `[spec][seed]`.
    pub min_spacing: Vec<f64>,
}

impl StdBatch {
    /// The curve of spec `i`, seed index `s`.
    pub fn curve(&self, i: usize, s: usize) -> &[f64] {
        let at = (i * self.seeds.len() + s) * self.cars;
        &self.curves[at..at + self.cars]
    }

    /// Every seed's curve of spec `i`, as owned vectors (for [`crate::analysis::score_seeds`]).
    pub fn curves_of(&self, i: usize) -> Vec<Vec<f64>> {
        (0..self.seeds.len())
            .map(|s| self.curve(i, s).to_vec())
            .collect()
    }

    /// Per-car seed mean and sample s.d. of spec `i` ([`mean_and_sd`], as `std` prints them).
    pub fn mean_and_sd(&self, i: usize) -> (Vec<f64>, Vec<f64>) {
        mean_and_sd(&self.curves_of(i))
    }

    /// Collisions of spec `i`, summed over seeds.
    pub fn collisions_of(&self, i: usize) -> usize {
        let k = self.seeds.len();
        self.collisions[i * k..(i + 1) * k].iter().sum()
    }

    /// Runs of spec `i` that collided or stopped on a non-finite state.
    pub fn failed_runs_of(&self, i: usize) -> usize {
        let k = self.seeds.len();
        (i * k..(i + 1) * k)
            .filter(|&j| self.collisions[j] > 0 || self.non_finite[j])
            .count()
    }
}

/// Runs every spec on `scenario` with every seed (trajectories and traces off) and collects the
/// std curves. Every spec and the scenario are validated first; nothing runs if one is refused.
pub fn std_curves(
    specs: &[ModelSpec],
    scenario: &Scenario,
    seeds: &[u64],
    threads: Threads,
) -> Result<StdBatch, ParamError> {
    if seeds.is_empty() {
        return Err(ParamError::new("seeds", "at least one seed is needed"));
    }
    let lean = curves_only(scenario);
    for spec in specs {
        spec.validate()?;
        lean.validate(spec)?;
    }
    let k = seeds.len();
    let runs = threads.map(specs.len() * k, |j| run(&specs[j / k], &lean, seeds[j % k]));
    let cars = lean.n_vehicles;
    let mut batch = StdBatch {
        cars,
        seeds: seeds.to_vec(),
        specs: specs.len(),
        curves: Vec::with_capacity(runs.len() * cars),
        collisions: Vec::with_capacity(runs.len()),
        non_finite: Vec::with_capacity(runs.len()),
        min_spacing: Vec::with_capacity(runs.len()),
    };
    for r in runs {
        let r = r?;
        batch.curves.extend_from_slice(&r.std_speed);
        batch.collisions.push(r.collisions);
        batch.non_finite.push(r.non_finite.is_some());
        batch.min_spacing.push(r.min_spacing);
    }
    Ok(batch)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Scenario {
        Scenario {
            n_vehicles: 8,
            duration: 120.0,
            window: (60.0, 120.0),
            trajectory_interval: 0.0,
            ..Scenario::default()
        }
    }

    #[test]
    fn batch_equals_single_runs_for_any_thread_count() {
        let mut b = ModelSpec::preset("2d-idm").unwrap();
        b.set("p", 0.03).unwrap();
        let specs = vec![ModelSpec::preset("2d-idm").unwrap(), b];
        let seeds = [3, 4, 5];
        let one = std_curves(&specs, &small(), &seeds, Threads::ONE).unwrap();
        for t in [Threads(2), Threads(3), Threads::ALL] {
            assert_eq!(std_curves(&specs, &small(), &seeds, t).unwrap(), one);
        }
        for (i, spec) in specs.iter().enumerate() {
            for (s, &seed) in seeds.iter().enumerate() {
                let r = run(spec, &small(), seed).unwrap();
                assert_eq!(one.curve(i, s), &r.std_speed[..]);
            }
        }
        // The two parameter sets differ (p changes the curves).
        assert_ne!(one.curve(0, 0), one.curve(1, 0));
    }

    #[test]
    fn a_refused_spec_runs_nothing() {
        let mut bad = ModelSpec::preset("idm").unwrap();
        if let ModelSpec::Idm(p) = &mut bad {
            p.b = -1.0;
        }
        let e = std_curves(&[bad], &small(), &[1], Threads::ONE).unwrap_err();
        assert_eq!(e.parameter, "b");
        assert!(std_curves(&[], &small(), &[], Threads::ONE).is_err());
    }
}
