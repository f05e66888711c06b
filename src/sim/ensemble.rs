//! Runs over several seeds: per-car mean and s.d. of the std-of-speed curve. The one way to
//! run K seeds: each seed's [`Simulation`] on the [`curves_only`] scenario (the first of an
//! [`EnsembleRun`] keeps its trajectories and traces), its run kept in a [`SeedCurves`], the
//! mean and s.d. by [`mean_and_sd`]. The sliced [`EnsembleRun`] serves the CLI, Python and the
//! page's panels; a batch ([`super::std_curves`]) fills one [`SeedCurves`] per parameter set
//! from the same runs made in parallel, for the calibration's objectives and maps.

use super::run::{RunResult, Simulation};
use super::scenario::Scenario;
use crate::analysis;
use crate::models::{ModelSpec, ParamError};
use serde::{Deserialize, Serialize};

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

/// Std curves of one model over several seeds: a finished [`EnsembleRun`], its seeds' runs
/// with their mean and s.d., and the first seed's full run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ensemble {
    /// Model id.
    pub model: &'static str,
    /// Every seed's run, in seed order.
    pub runs: SeedCurves,
    /// Per-car mean over seeds.
    pub mean: Vec<f64>,
    /// Per-car sample s.d. over seeds (divides by K − 1; 0 for a single seed).
    pub sd: Vec<f64>,
    /// The full result of the first seed (trajectories, traces); the other seeds keep only
    /// their curves.
    pub first: RunResult,
}

/// What an ensemble keeps of each seed's run, in seed order: its std curve, collisions, whether
/// it stayed finite and its smallest spacing. [`EnsembleRun`] fills one seed after seed; a batch
/// ([`super::std_curves`]) fills one per parameter set; the page's workers each fill one for
/// their share of the seeds, which [`SeedCurves::append`] puts together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedCurves {
    /// The seeds, in order (the runs kept so far are the first `curves.len()`).
    pub seeds: Vec<u64>,
    /// One std-of-speed curve per seed run (m/s, car 1 first; NaN after a non-finite state).
    pub curves: Vec<Vec<f64>>,
    /// One peak-to-peak speed amplitude curve per seed run (m/s, car 1 first).
    #[serde(default)]
    pub peak_to_peak: Vec<Vec<f64>>,
    /// Collisions per seed.
    pub collisions: Vec<usize>,
    /// Per seed: the run stopped on a non-finite state.
    pub non_finite: Vec<bool>,
    /// Smallest spacing of any follower per seed, m (NaN for a platoon of one car).
    pub min_spacing: Vec<f64>,
    /// Vehicle-updates of the runs together.
    pub vehicle_updates: u64,
}

impl SeedCurves {
    /// Nothing run yet of `seeds`.
    pub fn new(seeds: &[u64]) -> Self {
        let k = seeds.len();
        SeedCurves {
            seeds: seeds.to_vec(),
            curves: Vec::with_capacity(k),
            peak_to_peak: Vec::with_capacity(k),
            collisions: Vec::with_capacity(k),
            non_finite: Vec::with_capacity(k),
            min_spacing: Vec::with_capacity(k),
            vehicle_updates: 0,
        }
    }

    /// Keeps the run of the next seed.
    pub fn push(&mut self, r: &RunResult) {
        debug_assert_eq!(
            Some(r.seed),
            self.next_seed(),
            "runs kept out of seed order"
        );
        self.vehicle_updates += r.vehicle_updates();
        self.curves.push(r.std_speed.clone());
        self.peak_to_peak.push(r.peak_to_peak_speed.clone());
        self.collisions.push(r.collisions);
        self.non_finite.push(r.non_finite.is_some());
        self.min_spacing.push(r.min_spacing);
    }

    /// Keeps the runs of `part`, a complete share of the seeds that come next (a worker's share
    /// of the ensemble): the same as having pushed its runs here. `Err` says which seed is not
    /// the one due, and nothing is kept.
    pub fn append(&mut self, part: &SeedCurves) -> Result<(), ParamError> {
        let k = part.seeds.len();
        let (n_c, n_col, n_nf, n_min) = (
            part.curves.len(),
            part.collisions.len(),
            part.non_finite.len(),
            part.min_spacing.len(),
        );
        if [n_c, n_col, n_nf, n_min] != [k; 4] {
            return Err(ParamError::new(
                "parts",
                format!("a share of {k} seeds holds {n_c} curves, {n_col} collision counts, {n_nf} finiteness flags and {n_min} spacings"),
            ));
        }
        let start = self.curves.len();
        let due = self.seeds.get(start..start + k);
        if due != Some(&part.seeds[..]) {
            return Err(ParamError::new(
                "parts",
                format!(
                    "a share of seeds {:?} came where seeds {:?} were due",
                    part.seeds,
                    &self.seeds[start.min(self.seeds.len())..(start + k).min(self.seeds.len())]
                ),
            ));
        }
        self.curves.extend(part.curves.iter().cloned());
        self.peak_to_peak.extend(part.peak_to_peak.iter().cloned());
        self.collisions.extend(&part.collisions);
        self.non_finite.extend(&part.non_finite);
        self.min_spacing.extend(&part.min_spacing);
        self.vehicle_updates += part.vehicle_updates;
        Ok(())
    }

    /// The seed to run next; `None` once every seed has run.
    pub fn next_seed(&self) -> Option<u64> {
        self.seeds.get(self.curves.len()).copied()
    }

    /// True once every seed has run.
    pub fn is_complete(&self) -> bool {
        self.curves.len() >= self.seeds.len()
    }

    /// Per-car seed mean and sample s.d. ([`mean_and_sd`]).
    pub fn mean_and_sd(&self) -> (Vec<f64>, Vec<f64>) {
        mean_and_sd(&self.curves)
    }

    /// Smallest spacing over every seed, m (NaN when no run has a follower).
    pub fn smallest_spacing(&self) -> f64 {
        self.min_spacing.iter().fold(f64::NAN, |a, &b| a.min(b))
    }

    /// Collisions summed over seeds.
    pub fn total_collisions(&self) -> usize {
        self.collisions.iter().sum()
    }

    /// Runs that collided or stopped on a non-finite state.
    pub fn failed_runs(&self) -> usize {
        self.collisions
            .iter()
            .zip(&self.non_finite)
            .filter(|(&c, &nf)| c > 0 || nf)
            .count()
    }
}

/// The scenario of an ensemble's other seeds, and of every run of a batch that keeps only the
/// std curves: `scenario` without trajectories and traces.
pub(crate) fn curves_only(scenario: &Scenario) -> Scenario {
    Scenario {
        trajectory_interval: 0.0,
        trace_cars: Vec::new(),
        ..scenario.clone()
    }
}

/// An ensemble in progress, shaped like [`Simulation`]: the seeds one after another, the first
/// with the scenario's trajectories and traces, the others with neither ([`curves_only`]),
/// advanced in slices so that a caller (the page's worker) can report progress between them.
/// [`run_ensemble`] runs one to the end.
pub struct EnsembleRun {
    spec: ModelSpec,
    scenario: Scenario,
    lean: Scenario,
    current: Option<Simulation>,
    first: Option<RunResult>,
    runs: SeedCurves,
}

impl EnsembleRun {
    /// Validates the model and scenario (errors name the parameter) and refuses an empty seed
    /// list; nothing runs yet.
    pub fn new(spec: &ModelSpec, scenario: &Scenario, seeds: &[u64]) -> Result<Self, ParamError> {
        if seeds.is_empty() {
            return Err(ParamError::new("seeds", "at least one seed is needed"));
        }
        let first = Simulation::new(spec, scenario, seeds[0])?;
        Ok(EnsembleRun {
            spec: spec.clone(),
            scenario: scenario.clone(),
            lean: curves_only(scenario),
            current: Some(first),
            first: None,
            runs: SeedCurves::new(seeds),
        })
    }

    /// Runs up to `max_steps` more model steps over the seeds (at least one step of each run
    /// it starts); returns how many were run.
    pub fn advance(&mut self, max_steps: usize) -> Result<usize, ParamError> {
        let mut budget = max_steps;
        let mut ran = 0;
        while budget > 0 && !self.is_finished() {
            let sim = match (&mut self.current, self.runs.next_seed()) {
                (Some(sim), _) => sim,
                (None, Some(seed)) => self
                    .current
                    .insert(Simulation::new(&self.spec, &self.lean, seed)?),
                (None, None) => break,
            };
            let done = sim.advance(budget);
            ran += done;
            budget = budget.saturating_sub(done.max(1));
            if sim.is_finished() {
                if let Some(sim) = self.current.take() {
                    self.store(sim.finish());
                }
            }
        }
        Ok(ran)
    }

    fn store(&mut self, r: RunResult) {
        self.runs.push(&r);
        if self.first.is_none() {
            self.first = Some(r);
        }
    }

    /// Fraction of the ensemble done, 0 to 1 (each seed counts the same).
    pub fn progress(&self) -> f64 {
        let k = self.runs.seeds.len() as f64;
        let partial = self.current.as_ref().map_or(0.0, |s| s.progress());
        ((self.runs.curves.len() as f64 + partial) / k).min(1.0)
    }

    /// True once every seed has run.
    pub fn is_finished(&self) -> bool {
        self.runs.is_complete()
    }

    /// The model, as given.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// The scenario, as given (the first seed's, with its trajectories and traces).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The seeds, in the order they run.
    pub fn seeds(&self) -> &[u64] {
        &self.runs.seeds
    }

    /// Runs what is left and returns the ensemble.
    pub fn finish(mut self) -> Result<Ensemble, ParamError> {
        while !self.is_finished() {
            self.advance(usize::MAX)?;
        }
        let first = self
            .first
            .ok_or_else(|| ParamError::new("seeds", "at least one seed is needed"))?;
        let (mean, sd) = self.runs.mean_and_sd();
        Ok(Ensemble {
            model: self.spec.id(),
            runs: self.runs,
            mean,
            sd,
            first,
        })
    }
}

/// Runs `spec` on `scenario` for every seed ([`EnsembleRun`] to the end). Trajectories and
/// traces are recorded for the first seed only.
pub fn run_ensemble(
    spec: &ModelSpec,
    scenario: &Scenario,
    seeds: &[u64],
) -> Result<Ensemble, ParamError> {
    EnsembleRun::new(spec, scenario, seeds)?.finish()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::run;

    /// Any slicing gives the same ensemble, and the ensemble is the first seed's full run plus
    /// the other seeds' runs without records.
    #[test]
    fn sliced_ensembles_are_the_single_runs_for_any_slice() {
        let spec = ModelSpec::preset("2d-idm").unwrap();
        let scenario = Scenario {
            n_vehicles: 6,
            duration: 60.0,
            window: (20.0, 60.0),
            trajectory_interval: 1.0,
            trace_cars: vec![2],
            ..Scenario::default()
        };
        let seeds = [4, 5, 6];
        // Compared by their Debug text: the same text is the same bits, NaN (the leader's
        // spacing) included, where `==` would call NaN unequal to itself.
        let text = |x: &dyn std::fmt::Debug| format!("{x:?}");
        let whole = run_ensemble(&spec, &scenario, &seeds).unwrap();
        assert_eq!(text(&whole.first), text(&run(&spec, &scenario, 4).unwrap()));
        for (i, &seed) in seeds.iter().enumerate().skip(1) {
            let r = run(&spec, &curves_only(&scenario), seed).unwrap();
            assert_eq!(whole.runs.curves[i], r.std_speed);
        }
        assert_eq!(whole.runs.vehicle_updates, 3 * 6 * 600);
        for slice in [1, 7, 599, 600, 601, 5000] {
            let mut e = EnsembleRun::new(&spec, &scenario, &seeds).unwrap();
            let mut last = 0.0;
            while !e.is_finished() {
                let ran = e.advance(slice).unwrap();
                assert!(ran <= slice && e.progress() >= last, "slice {slice}");
                last = e.progress();
            }
            assert_eq!(e.progress(), 1.0);
            assert_eq!(text(&e.finish().unwrap()), text(&whole), "slice {slice}");
        }
        let e = EnsembleRun::new(&spec, &scenario, &[]).err().unwrap();
        assert_eq!(e.parameter, "seeds");
    }
}
