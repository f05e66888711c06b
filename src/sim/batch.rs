//! Many runs at once: the std curves of several parameter sets × seeds, in parallel natively
//! (rayon) and one after another on wasm32 (the page spreads work over its Web Workers instead).
//!
//! Each (spec, seed) run is a pure function ([`super::run`]), kept in a [`SeedCurves`] per spec
//! in index order, so a batch gives the same bits for any number of threads, and each spec's
//! runs are those of an [`super::EnsembleRun`] with the same seeds.

use super::ensemble::{curves_only, SeedCurves};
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

/// Std curves of several parameter sets over the same seeds (common random numbers): one
/// [`SeedCurves`] per set, as an [`super::EnsembleRun`] of that set keeps its runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StdBatch {
    /// Cars per curve (the scenario's N).
    pub cars: usize,
    /// The seeds every spec ran with.
    pub seeds: Vec<u64>,
    /// Each spec's runs, in the order of the specs.
    pub runs: Vec<SeedCurves>,
}

/// Runs every spec on `scenario` with every seed (the [`curves_only`] scenario, as an
/// ensemble's other seeds) and keeps each spec's runs. The (spec, seed) runs share out over
/// `threads` and are kept in index order. Every spec and the scenario are validated first;
/// nothing runs if one is refused.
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
    let mut done = threads
        .map(specs.len() * k, |j| run(&specs[j / k], &lean, seeds[j % k]))
        .into_iter();
    let mut runs = Vec::with_capacity(specs.len());
    for _ in specs {
        let mut kept = SeedCurves::new(seeds);
        for r in done.by_ref().take(k) {
            kept.push(&r?);
        }
        runs.push(kept);
    }
    Ok(StdBatch {
        cars: lean.n_vehicles,
        seeds: seeds.to_vec(),
        runs,
    })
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
                assert_eq!(one.runs[i].curves[s], r.std_speed);
            }
        }
        // The two parameter sets differ (p changes the curves).
        assert_ne!(one.runs[0].curves[0], one.runs[1].curves[0]);
    }

    /// Each spec's runs are its [`super::super::run_ensemble`]'s, whose first seed keeps its
    /// trajectories and traces: the same curves, collisions, spacings, updates, mean and s.d.,
    /// bit for bit (the objectives, maps and panels cannot drift apart).
    #[test]
    fn a_batch_spec_is_the_ensemble_of_its_seeds() {
        let mut b = ModelSpec::preset("2d-idm").unwrap();
        b.set("p", 0.03).unwrap();
        let specs = vec![ModelSpec::preset("kkw").unwrap(), b];
        let seeds = [7, 8, 9];
        let full = Scenario {
            trajectory_interval: 1.0,
            trace_cars: vec![3],
            ..small()
        };
        let batch = std_curves(&specs, &full, &seeds, Threads(2)).unwrap();
        for (spec, runs) in specs.iter().zip(&batch.runs) {
            let e = super::super::run_ensemble(spec, &full, &seeds).unwrap();
            assert!(!e.first.trajectories.t.is_empty() && e.first.traces.len() == 1);
            // Compared by their Debug text: the same text is the same bits, NaN included.
            assert_eq!(format!("{runs:?}"), format!("{:?}", e.runs));
            assert_eq!(runs.mean_and_sd(), (e.mean.clone(), e.sd.clone()));
            assert_eq!(runs.vehicle_updates, 3 * 8 * e.first.steps as u64);
        }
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
