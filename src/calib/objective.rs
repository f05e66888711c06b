//! Objectives: what a candidate parameter set scores.
//!
//! *Std curve* (Table 1's measure): RMSE (eq. 23) or RMSPE (eq. 24) between the seed-mean
//! std-of-speed curve and the reference, over cars 1..N or 2..N. Every candidate runs on the same
//! K seeds (common random numbers), so the objective is a deterministic function of the
//! parameters and two candidates differ only by their parameters, not by their luck.
//!
//! *Collisions*: a candidate with any run that collided (or stopped on a non-finite state) scores
//! [`FAILED_RUN_PENALTY`] per such run plus its error ([`penalised`]). A collision-free error is
//! below the penalty (an RMSE in m/s is at most the largest speed; an RMSPE is below 10⁶ unless
//! the reference has a std below 10⁻⁴ m/s), so it ranks before any candidate with a collision,
//! and fewer failed runs rank before more.

use super::penalty::{penalised, FAILED_RUN_PENALTY, REFUSED_VALUE};
use super::reference::Reference;
use super::trajectory::{TrajectoryErrors, TrajectoryObjective};
use crate::analysis::{self, Verdict};
use crate::budget::{Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{std_curves, Scenario, SeedCurves, Threads};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Which error of the std curve is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StdMetric {
    /// RMSE, eq. (23).
    #[default]
    Rmse,
    /// RMSPE, eq. (24).
    Rmspe,
}

/// The std-curve objective. JSON (every field optional but `kind`):
/// `{"kind":"std-curve","reference":"paper","metric":"rmse","from_car":1,"seeds":10,"seed":1,"scenario":{..}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StdObjective {
    /// The field curve scored against.
    pub reference: Reference,
    /// The error minimised.
    pub metric: StdMetric,
    /// 1: cars 1..N (Table 1); 2: cars 2..N (leaves out the simulated leader's std of 0).
    pub from_car: usize,
    /// K, the common seeds of every candidate.
    pub seeds: usize,
    /// The first seed: the seeds are seed, seed+1, ..., seed+K−1 (as `std --seed`).
    pub seed: u64,
    /// The platoon set-up (the paper's by default).
    pub scenario: Scenario,
}

impl Default for StdObjective {
    fn default() -> Self {
        StdObjective {
            reference: Reference::Paper,
            metric: StdMetric::Rmse,
            from_car: 1,
            seeds: 10,
            seed: 1,
            scenario: Scenario {
                trajectory_interval: 0.0,
                ..Scenario::default()
            },
        }
    }
}

/// What a calibration minimises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Objective {
    /// The std-of-speed curve against a field curve (Table 1's errors).
    StdCurve(StdObjective),
    /// Simulated against measured trajectories of a platoon.
    Trajectory(TrajectoryObjective),
}

impl Objective {
    /// The objective's name as the CLI's `--objective` spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Objective::StdCurve(o) => match o.metric {
                StdMetric::Rmse => "rmse",
                StdMetric::Rmspe => "rmspe",
            },
            Objective::Trajectory(t) => t.metric.name(),
        }
    }
}

/// The std-curve scores of one parameter set over its seeds (the same numbers as a sweep cell).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StdScore {
    /// RMSE of the seed-mean curve over cars 1..N (Table 1's).
    pub rmse: f64,
    /// RMSPE of the seed-mean curve over cars 1..N.
    pub rmspe: f64,
    /// RMSPE of the seed-mean curve over cars 2..N.
    pub rmspe_cars_2_n: f64,
    /// RMSE of the seed-mean curve over cars 2..N.
    pub rmse_cars_2_n: f64,
    /// Mean and sample s.d. over seeds of the per-seed RMSE (cars 1..N).
    pub rmse_per_seed_mean: f64,
    /// Sample s.d. over seeds of the per-seed RMSE (cars 1..N).
    pub rmse_sd: f64,
    /// Concavity q of the seed-mean curve's front and its verdict (None when it cannot be
    /// computed, e.g. fewer than 5 cars).
    pub q: Option<f64>,
    /// The concavity verdict.
    pub verdict: Option<Verdict>,
    /// Collisions summed over seeds.
    pub collisions: usize,
    /// The seed-mean curve (m/s, car 1 first).
    pub mean: Vec<f64>,
}

/// Scores one parameter set's runs against `reference` over the cars both have (`None` when a
/// run stopped early: a non-finite state leaves NaN in its curve). The seed-mean curve is
/// [`SeedCurves::mean_and_sd`]'s, the one [`crate::sim::run_ensemble`] and `std` give, so the
/// RMSE (eq. 23) is that curve's bit for bit. RMSPE (eq. 24) is NaN when the reference has a 0
/// it would divide by.
pub fn std_score(runs: &SeedCurves, reference: &[f64]) -> Option<StdScore> {
    let (mean, _) = runs.mean_and_sd();
    let n = mean.len().min(reference.len());
    let (m, r) = (&mean[..n], &reference[..n]);
    let rmse = analysis::rmse(m, r).ok()?;
    let per_seed: Vec<f64> = runs
        .curves
        .iter()
        .map(|c| analysis::rmse(c, r))
        .collect::<Result<_, _>>()
        .ok()?;
    let per_seed = analysis::MeanSd::of(&per_seed);
    let c = analysis::concavity(&mean, analysis::DEFAULT_FRONT).ok();
    let tail = |f: fn(&[f64], &[f64]) -> Result<f64, analysis::AnalysisError>| {
        if n < 2 {
            f64::NAN
        } else {
            f(&m[1..], &r[1..]).unwrap_or(f64::NAN)
        }
    };
    Some(StdScore {
        rmse,
        rmspe: analysis::rmspe(m, r).unwrap_or(f64::NAN),
        rmspe_cars_2_n: tail(analysis::rmspe),
        rmse_cars_2_n: tail(analysis::rmse),
        rmse_per_seed_mean: per_seed.mean,
        rmse_sd: per_seed.sd,
        q: c.as_ref().map(|c| c.curvature),
        verdict: c.map(|c| c.verdict),
        collisions: runs.total_collisions(),
        mean,
    })
}

/// What one candidate scored: the minimised `value` and the measures behind it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The objective value (lower is better; see [`FAILED_RUN_PENALTY`]).
    pub value: f64,
    /// Runs (seeds) that collided or stopped on a non-finite state.
    pub failed_runs: usize,
    /// Std-curve scores (std-curve objective).
    pub std: Option<StdScore>,
    /// Errors on the fit window (trajectory objective).
    pub fit: Option<TrajectoryErrors>,
    /// Why the candidate could not run, when it could not.
    pub refused: Option<String>,
}

impl Evaluation {
    pub(crate) fn refused(e: ParamError) -> Evaluation {
        Evaluation {
            value: REFUSED_VALUE,
            failed_runs: 0,
            std: None,
            fit: None,
            refused: Some(e.to_string()),
        }
    }
}

/// A checked std-curve objective: the reference resolved, the seeds listed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StdProblem {
    pub objective: StdObjective,
    pub reference: Vec<f64>,
    pub seeds: Vec<u64>,
}

impl StdProblem {
    pub fn new(o: &StdObjective, spec: &ModelSpec) -> Result<StdProblem, ParamError> {
        if o.seeds == 0 {
            return Err(ParamError::new("seeds", "at least one seed is needed"));
        }
        Limits::current().check_count(Limit::Seeds, "seeds", o.seeds as u128)?;
        if !(o.from_car == 1 || o.from_car == 2) {
            return Err(ParamError::new(
                "from_car",
                format!("{}: cars are scored from car 1 or from car 2", o.from_car),
            ));
        }
        o.scenario.validate(spec)?;
        let reference = o.reference.curve(o.scenario.n_vehicles)?;
        if o.metric == StdMetric::Rmspe {
            let start = o.from_car - 1;
            if let Some(i) = reference.iter().skip(start).position(|&v| v == 0.0) {
                return Err(ParamError::new(
                    "reference",
                    format!(
                        "the std at car {} is 0, and RMSPE divides by it",
                        i + start + 1
                    ),
                ));
            }
        }
        Ok(StdProblem {
            reference,
            seeds: crate::sim::checked_seeds(o.seed, o.seeds as u64)?,
            objective: o.clone(),
        })
    }

    /// Evaluates candidate specs (`Err` = refused before running), all seeds in one batch.
    pub fn evaluate(
        &self,
        specs: &[Result<ModelSpec, ParamError>],
        threads: Threads,
    ) -> Vec<Evaluation> {
        let ok: Vec<ModelSpec> = specs
            .iter()
            .filter_map(|s| s.as_ref().ok())
            .cloned()
            .collect();
        let batch = std_curves(&ok, &self.objective.scenario, &self.seeds, threads);
        let mut next = 0;
        specs
            .iter()
            .map(|s| match (s, &batch) {
                (Err(e), _) => Evaluation::refused(e.clone()),
                (Ok(_), Err(e)) => Evaluation::refused(e.clone()),
                (Ok(_), Ok(b)) => {
                    next += 1;
                    self.score(&b.runs[next - 1])
                }
            })
            .collect()
    }

    /// The runs of the fit seeds `range` for `spec`: one worker's share of an evaluation.
    pub fn run_part(
        &self,
        spec: &ModelSpec,
        range: Range<usize>,
    ) -> Result<SeedCurves, ParamError> {
        let k = self.seeds.len();
        let Some(seeds) = self.seeds.get(range.clone()).filter(|s| !s.is_empty()) else {
            return Err(ParamError::new(
                "seeds",
                format!(
                    "a share {}..{} of {k} seeds: a share is a non-empty range inside 0..{k}",
                    range.start, range.end
                ),
            ));
        };
        let mut batch = std_curves(
            std::slice::from_ref(spec),
            &self.objective.scenario,
            seeds,
            Threads::ONE,
        )?;
        Ok(batch.runs.remove(0))
    }

    /// Scores the shares of one candidate's runs, in seed order ([`StdProblem::run_part`]):
    /// the evaluation [`StdProblem::evaluate`] gives, bit for bit.
    pub fn score_parts(&self, parts: &[SeedCurves]) -> Result<Evaluation, ParamError> {
        let mut runs = SeedCurves::new(&self.seeds);
        for part in parts {
            runs.append(part)?;
        }
        if !runs.is_complete() {
            return Err(ParamError::new(
                "parts",
                format!(
                    "the shares hold {} of the {} seeds",
                    runs.curves.len(),
                    self.seeds.len()
                ),
            ));
        }
        Ok(self.score(&runs))
    }

    fn score(&self, runs: &SeedCurves) -> Evaluation {
        let failed = runs.failed_runs();
        let std = std_score(runs, &self.reference);
        let raw = std.as_ref().map_or(FAILED_RUN_PENALTY, |s| {
            match (self.objective.metric, self.objective.from_car) {
                (StdMetric::Rmse, 1) => s.rmse,
                (StdMetric::Rmse, _) => s.rmse_cars_2_n,
                (StdMetric::Rmspe, 1) => s.rmspe,
                (StdMetric::Rmspe, _) => s.rmspe_cars_2_n,
            }
        });
        Evaluation {
            value: penalised(raw, failed),
            failed_runs: failed,
            std,
            fit: None,
            refused: None,
        }
    }
}
