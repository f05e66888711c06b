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
use serde::Serialize;

/// How many threads a batch may use: [`Threads::ONE`] the calling thread, [`Threads::ALL`]
/// rayon's global pool, or a pool of `n` threads from [`Threads::new`], which checks `n`
/// against the machine and builds the pool once (every later batch with the same `n` reuses
/// it). Ignored on wasm32, where batches run on the calling thread.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Threads(Pool);

#[derive(Debug, Clone, Copy, Default)]
enum Pool {
    One,
    #[default]
    Global,
    #[cfg(not(target_arch = "wasm32"))]
    Sized(&'static rayon::ThreadPool),
}

impl PartialEq for Pool {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            #[cfg(not(target_arch = "wasm32"))]
            (Pool::Sized(a), Pool::Sized(b)) => std::ptr::eq(*a, *b),
            (a, b) => std::mem::discriminant(a) == std::mem::discriminant(b),
        }
    }
}
impl Eq for Pool {}

/// The threads this machine runs at once (1 where it cannot tell, and on wasm32).
pub fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

impl Threads {
    /// rayon's global pool (every core).
    pub const ALL: Threads = Threads(Pool::Global);
    /// The calling thread only.
    pub const ONE: Threads = Threads(Pool::One);

    /// `n` threads, `0` for every core: refused past [`available_threads`] (more threads than
    /// cores only slow a batch down), and refused when the pool cannot be built (the system's
    /// thread or memory limit), never quietly run on fewer. The pool is built here, once per
    /// `n` for the process.
    pub fn new(n: usize) -> Result<Threads, ParamError> {
        let most = available_threads();
        if n > most {
            return Err(ParamError::new(
                "threads",
                format!(
                    "{n} is more than the {most} this machine runs at once; give 1 to {most}, or 0 for every core"
                ),
            ));
        }
        let n = if n == 0 { most } else { n };
        if n == 1 {
            return Ok(Threads::ONE);
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            sized_pool(n).map(|p| Threads(Pool::Sized(p)))
        }
        #[cfg(target_arch = "wasm32")]
        {
            Ok(Threads::ONE)
        }
    }

    /// How many threads a batch runs on (the global pool's size for [`Threads::ALL`]).
    pub fn count(self) -> usize {
        match self.0 {
            Pool::One => 1,
            #[cfg(not(target_arch = "wasm32"))]
            Pool::Global => rayon::current_num_threads(),
            #[cfg(target_arch = "wasm32")]
            Pool::Global => 1,
            #[cfg(not(target_arch = "wasm32"))]
            Pool::Sized(p) => p.current_num_threads(),
        }
    }

    /// `f(0), f(1), …, f(n − 1)` in index order, computed on up to `self` threads.
    pub fn map<T, F>(self, n: usize, f: F) -> Vec<T>
    where
        T: Send,
        F: Fn(usize) -> T + Sync + Send,
    {
        #[cfg(not(target_arch = "wasm32"))]
        {
            use rayon::prelude::*;
            let go = || (0..n).into_par_iter().map(&f).collect::<Vec<T>>();
            match self.0 {
                _ if n <= 1 => (0..n).map(f).collect(),
                Pool::One => (0..n).map(f).collect(),
                Pool::Global => go(),
                Pool::Sized(pool) => pool.install(go),
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            (0..n).map(f).collect()
        }
    }
}

/// The process's pool of `n` threads, built on first use and kept (at most one per `n` up to
/// [`available_threads`], so the pools kept are bounded).
#[cfg(not(target_arch = "wasm32"))]
fn sized_pool(n: usize) -> Result<&'static rayon::ThreadPool, ParamError> {
    use std::sync::Mutex;
    static POOLS: Mutex<Vec<(usize, &'static rayon::ThreadPool)>> = Mutex::new(Vec::new());
    let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, p)) = pools.iter().find(|(k, _)| *k == n) {
        return Ok(p);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| {
            ParamError::new(
                "threads",
                format!("could not start a pool of {n} threads ({e}); give fewer, or 1"),
            )
        })?;
    let pool: &'static rayon::ThreadPool = Box::leak(Box::new(pool));
    pools.push((n, pool));
    Ok(pool)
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
        for t in [Threads::new(2).unwrap(), Threads::ALL] {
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
        let batch = std_curves(&specs, &full, &seeds, Threads::new(2).unwrap()).unwrap();
        for (spec, runs) in specs.iter().zip(&batch.runs) {
            let e = super::super::run_ensemble(spec, &full, &seeds).unwrap();
            assert!(!e.first.trajectories.t.is_empty() && e.first.traces.len() == 1);
            // Compared by their Debug text: the same text is the same bits, NaN included.
            assert_eq!(format!("{runs:?}"), format!("{:?}", e.runs));
            assert_eq!(runs.mean_and_sd(), (e.mean.clone(), e.sd.clone()));
            assert_eq!(runs.vehicle_updates, 3 * 8 * e.first.steps as u64);
        }
    }

    /// More threads than cores are refused by name with the limit; a pool is built once per
    /// count and kept, so a loop of batches starts no new threads.
    #[test]
    fn thread_counts_are_bounded_and_each_pool_is_built_once() {
        let most = available_threads();
        for n in [most + 1, 10_000, usize::MAX] {
            let e = Threads::new(n).unwrap_err();
            assert_eq!(e.parameter, "threads");
            assert!(
                e.message
                    .starts_with(&format!("{n} is more than the {most} this machine")),
                "{}",
                e.message
            );
        }
        assert_eq!(Threads::new(1).unwrap(), Threads::ONE);
        let every = Threads::new(0).unwrap();
        assert_eq!(every.count(), most);
        assert_eq!(Threads::new(0).unwrap(), every, "a second pool was built");
        assert_eq!(Threads::new(most).unwrap(), every);
        if most >= 2 {
            let two = Threads::new(2).unwrap();
            assert_eq!(two.count(), 2);
            assert_ne!(two, Threads::ONE);
            let ids = two.map(64, |_| std::thread::current().id());
            assert!(!ids.contains(&std::thread::current().id()));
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
