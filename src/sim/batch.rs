//! Many runs at once: the std curves of several parameter sets × seeds, in parallel natively
//! (rayon) and one after another on wasm32 (the page spreads work over its Web Workers instead).
//!
//! Each (spec, seed) run is a pure function ([`super::run`]), kept in a [`SeedCurves`] per spec
//! in index order, so a batch gives the same bits for any number of threads, and each spec's
//! runs are those of an [`super::EnsembleRun`] with the same seeds.
//!
//! A batch can be stopped: each run advances in slices ([`Simulation::finish_until`]) and
//! asks a stop hook between them ([`std_curves_until`]); [`std_curves`] asks the calling
//! thread's [`StopFlag`], if one is set ([`StopFlag::scope`]), so that work built on it (the
//! calibration, sweeps) stops too.

use super::ensemble::{curves_only, SeedCurves};
use super::run::Simulation;
use super::scenario::Scenario;
use crate::models::{ModelSpec, ParamError};
use serde::Serialize;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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
/// nothing runs if one is refused. Stopped by the calling thread's [`StopFlag`] (none is set
/// unless a caller set one with [`StopFlag::scope`]): then `Err` ([`ParamError::stopped`]).
pub fn std_curves(
    specs: &[ModelSpec],
    scenario: &Scenario,
    seeds: &[u64],
    threads: Threads,
) -> Result<StdBatch, ParamError> {
    let flag = StopFlag::current();
    let stop = || flag.as_ref().is_some_and(StopFlag::is_set);
    std_curves_until(specs, scenario, seeds, threads, &stop)?.ok_or_else(ParamError::stopped)
}

/// [`std_curves`] that asks `stop` between slices of every run (a few milliseconds apart on
/// each thread): `Ok(None)` once it said stop, the runs made so far dropped. A batch that
/// is not stopped gives the same bits as [`std_curves`].
pub fn std_curves_until(
    specs: &[ModelSpec],
    scenario: &Scenario,
    seeds: &[u64],
    threads: Threads,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Option<StdBatch>, ParamError> {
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
        .map(specs.len() * k, |j| {
            if stop() {
                return Ok(None);
            }
            Simulation::new(&specs[j / k], &lean, seeds[j % k]).map(|s| s.finish_until(stop))
        })
        .into_iter();
    let mut runs = Vec::with_capacity(specs.len());
    for _ in specs {
        let mut kept = SeedCurves::new(seeds);
        for r in done.by_ref().take(k) {
            match r? {
                Some(r) => kept.push(&r),
                None => return Ok(None),
            }
        }
        runs.push(kept);
    }
    Ok(Some(StdBatch {
        cars: lean.n_vehicles,
        seeds: seeds.to_vec(),
        runs,
    }))
}

/// A request to stop, set from one thread and seen by batches on others between slices of
/// their runs: the Python binding sets one on Ctrl-C while a helper thread runs the work.
#[derive(Debug, Clone, Default)]
pub struct StopFlag(Arc<AtomicBool>);

thread_local! {
    /// The flag [`std_curves`] asks on this thread ([`StopFlag::scope`]).
    static CURRENT: RefCell<Option<StopFlag>> = const { RefCell::new(None) };
}

impl StopFlag {
    /// A flag not set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every batch watching this flag to stop.
    pub fn stop(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// True once [`StopFlag::stop`] was called.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Runs `f` with this flag as the one every [`std_curves`] called on this thread asks
    /// (the previous one is put back after, also when `f` panics).
    pub fn scope<R>(&self, f: impl FnOnce() -> R) -> R {
        struct Restore(Option<StopFlag>);
        impl Drop for Restore {
            fn drop(&mut self) {
                let previous = self.0.take();
                CURRENT.with(|c| *c.borrow_mut() = previous);
            }
        }
        let previous = CURRENT.with(|c| c.borrow_mut().replace(self.clone()));
        let _restore = Restore(previous);
        f()
    }

    /// The flag of the innermost [`StopFlag::scope`] on this thread, if any.
    fn current() -> Option<StopFlag> {
        CURRENT.with(|c| c.borrow().clone())
    }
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
                let r = super::super::run(spec, &small(), seed).unwrap();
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

    /// A stop hook that says stop returns at once with `None`; one that says stop after a few
    /// slices ends the batch early; one that never does gives [`std_curves`]' bits. A flag set
    /// in a [`StopFlag::scope`] stops [`std_curves`] with [`ParamError::stopped`].
    #[test]
    fn a_stop_hook_ends_a_batch_early() {
        use std::sync::atomic::AtomicUsize;
        let specs = vec![ModelSpec::preset("idm").unwrap(); 4];
        // 600 cars for 1500 s: each run 15000 steps in slices of 1747 steps.
        let long = Scenario {
            n_vehicles: 600,
            duration: 1500.0,
            window: (300.0, 1500.0),
            trajectory_interval: 0.0,
            ..Scenario::default()
        };
        let seeds = [1, 2, 3];
        let t = Threads::new(2).unwrap_or(Threads::ONE);
        let asked = AtomicUsize::new(0);
        let yes = || {
            asked.fetch_add(1, Ordering::Relaxed);
            true
        };
        assert_eq!(
            std_curves_until(&specs, &long, &seeds, t, &yes).unwrap(),
            None
        );
        assert!(
            asked.load(Ordering::Relaxed) <= 12,
            "each run asked once at most"
        );
        // Stopped after five slices in all: 12 runs of 9 slices were not made.
        let asked = AtomicUsize::new(0);
        let later = || asked.fetch_add(1, Ordering::Relaxed) >= 5;
        let t0 = std::time::Instant::now();
        assert_eq!(
            std_curves_until(&specs, &long, &seeds, t, &later).unwrap(),
            None
        );
        assert!(asked.load(Ordering::Relaxed) < 5 + 12 + 2);
        let stopped_in = t0.elapsed();
        // A flag in scope stops std_curves; outside the scope it is not asked.
        let flag = StopFlag::new();
        flag.stop();
        let e = flag
            .scope(|| std_curves(&specs, &long, &seeds, t))
            .unwrap_err();
        assert!(e.is_stopped(), "{e}");
        assert!(StopFlag::current().is_none());
        let never = || false;
        let small_specs = &specs[..2];
        let whole = std_curves(small_specs, &small(), &seeds, t).unwrap();
        let until = std_curves_until(small_specs, &small(), &seeds, t, &never).unwrap();
        assert_eq!(until.as_ref(), Some(&whole));
        // The stopped batch took a fraction of the whole one (36 slices of 600 cars on 2
        // threads against about 6).
        assert!(
            stopped_in < std::time::Duration::from_secs(2),
            "{stopped_in:?}"
        );
    }

    /// Runs made in slices of any size are the runs made whole, bit for bit (compared by
    /// their Debug text, NaN included): every model, with ghosts, trajectories and traces.
    #[test]
    fn sliced_runs_are_the_whole_runs() {
        let s = Scenario {
            n_vehicles: 19,
            duration: 150.0,
            window: (40.0, 150.0),
            trajectory_interval: 1.0,
            trace_cars: vec![1, 19],
            ..Scenario::default()
        };
        for m in crate::models::MODELS {
            let spec = ModelSpec::preset(m.id).unwrap();
            let whole = format!("{:?}", super::super::run(&spec, &s, 8).unwrap());
            for slice in [1, 3, 64, 1499, 1501] {
                let mut sim = Simulation::new(&spec, &s, 8).unwrap();
                while !sim.is_finished() {
                    sim.advance(slice);
                }
                assert_eq!(
                    format!("{:?}", sim.finish()),
                    whole,
                    "{} slice {slice}",
                    m.id
                );
            }
            let sim = Simulation::new(&spec, &s, 8).unwrap();
            let r = sim.finish_until(&|| false).unwrap();
            assert_eq!(format!("{r:?}"), whole, "{}", m.id);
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
