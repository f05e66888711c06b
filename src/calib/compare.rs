//! Paired comparison of parameter sets on common seeds: which of two runs is closer to the
//! field curve, with an interval, not by eye.
//!
//! Every run (a model with its parameters) runs on the same K seeds (common random numbers, as
//! a calibration's candidates do), so run a and run b differ per seed only by their parameters.
//! Per seed k the difference is d_k = RMSE_a(k) − RMSE_b(k), each RMSE (eq. 23) that of seed k's
//! std curve against the reference over the scored cars; the pair's `diff_mean` is the mean of
//! the d_k and its `ci95` the percentile interval of that mean over seeded resamples of the
//! seeds ([`super::bootstrap`]), the same resampled seeds for both runs (paired). Verdict: `a
//! better` when the interval lies below 0, `b better` above 0, `tie` when it holds 0.
//!
//! Each run also reports Table 1's measures: the RMSE and RMSPE (eq. 24) of its seed-mean curve;
//! each pair's `table1` compares those RMSEs the same way (each resample averages both runs'
//! curves over the same resampled seeds). The two can disagree: a model whose single runs
//! scatter more has the larger per-seed RMSE at an equal seed-mean RMSE.

use super::bootstrap::{self, Method};
use super::reference::Reference;
use crate::analysis;
use crate::budget::{Cost, Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{std_curves, Scenario, SeedCurves, Threads};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Default number of common seeds.
pub const DEFAULT_SEEDS: usize = 40;
/// Fewest seeds a paired interval is computed from.
pub const MIN_SEEDS: usize = 2;

/// One run of a comparison: a label and a model with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareRun {
    /// How the run is named in the report (e.g. `idm` or `2d-idm:t1=1.2`).
    pub label: String,
    /// The model and its parameters.
    pub spec: ModelSpec,
}

/// A comparison as the page, Python and the CLI send it.
/// JSON: `{"runs":[{"label":"idm","spec":{"model":"idm","params":{}}},..],"reference":"paper",
/// "from_car":1,"seeds":40,"seed":1,"scenario":{..},"resamples":2000,"bootstrap_seed":1}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompareRequest {
    /// The runs, at least two; every pair of them is compared.
    pub runs: Vec<CompareRun>,
    /// The field curve the runs are scored against.
    pub reference: Reference,
    /// 1: cars 1..N (Table 1); 2: cars 2..N.
    pub from_car: usize,
    /// K, the common seeds.
    pub seeds: usize,
    /// The first seed: seed, seed+1, ..., seed+K−1.
    pub seed: u64,
    /// The platoon set-up (the paper's by default).
    pub scenario: Scenario,
    /// Bootstrap resamples of the seeds.
    pub resamples: usize,
    /// Seed of the bootstrap's resampling.
    pub bootstrap_seed: u64,
}

impl Default for CompareRequest {
    fn default() -> Self {
        CompareRequest {
            runs: Vec::new(),
            reference: Reference::Paper,
            from_car: 1,
            seeds: DEFAULT_SEEDS,
            seed: 1,
            scenario: Scenario {
                trajectory_interval: 0.0,
                ..Scenario::default()
            },
            resamples: bootstrap::DEFAULT_RESAMPLES,
            bootstrap_seed: 1,
        }
    }
}

/// The common seeds: `count` seeds from `first`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SeedRange {
    /// The first seed.
    pub first: u64,
    /// How many.
    pub count: usize,
}

/// One run's scores on the common seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunScore {
    /// The run's label.
    pub label: String,
    /// Model id.
    pub model: &'static str,
    /// Every parameter of the run, by name.
    pub params: BTreeMap<String, f64>,
    /// RMSE of the seed-mean curve over the scored cars (Table 1's).
    pub rmse: f64,
    /// RMSPE of the seed-mean curve over the scored cars (NaN when the reference has a 0 there).
    pub rmspe: f64,
    /// RMSE of each seed's curve, in seed order.
    pub rmse_per_seed: Vec<f64>,
    /// Mean and sample s.d. of [`RunScore::rmse_per_seed`] (a seed's own RMSE, larger than the
    /// seed-mean curve's [`RunScore::rmse`]: one seed's curve is noisier than their mean).
    pub rmse_per_seed_summary: analysis::MeanSd,
    /// Collisions summed over the seeds.
    pub collisions: usize,
}

/// Which run of a pair is closer to the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PairVerdict {
    /// The interval of RMSE(a) − RMSE(b) lies below 0.
    #[serde(rename = "a better")]
    ABetter,
    /// The interval lies above 0.
    #[serde(rename = "b better")]
    BBetter,
    /// The interval holds 0.
    #[serde(rename = "tie")]
    Tie,
}

impl PairVerdict {
    /// The verdict of an interval of RMSE(a) − RMSE(b).
    pub fn of(ci: [f64; 2]) -> PairVerdict {
        if ci[1] < 0.0 {
            PairVerdict::ABetter
        } else if ci[0] > 0.0 {
            PairVerdict::BBetter
        } else {
            PairVerdict::Tie
        }
    }

    /// `a better`, `b better` or `tie`.
    pub fn name(self) -> &'static str {
        match self {
            PairVerdict::ABetter => "a better",
            PairVerdict::BBetter => "b better",
            PairVerdict::Tie => "tie",
        }
    }
}

/// Runs `a` and `b` (positions in the request, 0-based) compared seed by seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pair {
    /// Position of the first run.
    pub a: usize,
    /// Position of the second run.
    pub b: usize,
    /// Mean over the seeds of RMSE_a(k) − RMSE_b(k), m/s.
    pub diff_mean: f64,
    /// Its 95 % paired bootstrap interval, m/s.
    pub ci95: [f64; 2],
    /// `a better`, `b better` or `tie`.
    pub verdict: PairVerdict,
    /// The same comparison on Table 1's measure, the RMSE of the seed-mean curve.
    pub table1: SeedMeanDiff,
}

/// RMSE(a) − RMSE(b) of the two seed-mean curves (Table 1's measure, eq. 23) and its 95 %
/// paired bootstrap interval: each resample of the common seeds averages both runs' curves over
/// the same resampled seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedMeanDiff {
    /// RMSE of a's seed-mean curve − RMSE of b's, m/s.
    pub diff: f64,
    /// Its 95 % paired bootstrap interval, m/s.
    pub ci95: [f64; 2],
    /// `a better`, `b better` or `tie`.
    pub verdict: PairVerdict,
}

/// What a comparison reports (the CLI's `compare --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareReport {
    /// The common seeds.
    pub seeds: SeedRange,
    /// The reference scored against (`paper` or `curve (N cars)`).
    pub reference: String,
    /// The first car scored.
    pub from_car: usize,
    /// The last car scored: the platoon's last, or the reference's when it is shorter.
    pub to_car: usize,
    /// How the intervals were found.
    pub interval: Method,
    /// Each run's scores, in the request's order.
    pub runs: Vec<RunScore>,
    /// Every pair (a < b), in order (0,1), (0,2), ..., (1,2), ...
    pub pairs: Vec<Pair>,
}

/// A checked comparison: the reference resolved, the seeds listed; nothing has run.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The request, as checked.
    pub request: CompareRequest,
    reference: Vec<f64>,
    seeds: Vec<u64>,
}

impl Comparison {
    /// Checks the runs (at least two, at most the panels limit, each model valid on the
    /// scenario), the reference, the seeds and the resamples against the budget.
    pub fn new(request: CompareRequest) -> Result<Comparison, ParamError> {
        let limits = Limits::current();
        let r = &request;
        if r.runs.len() < 2 {
            return Err(ParamError::new(
                "runs",
                format!(
                    "{} run{}: a comparison needs at least two",
                    r.runs.len(),
                    if r.runs.len() == 1 { "" } else { "s" }
                ),
            ));
        }
        limits.check_count(Limit::Panels, "runs", r.runs.len() as u128)?;
        if !(r.from_car == 1 || r.from_car == 2) {
            return Err(ParamError::new(
                "from_car",
                format!("{}: cars are scored from car 1 or from car 2", r.from_car),
            ));
        }
        if r.seeds < MIN_SEEDS {
            return Err(ParamError::new(
                "seeds",
                format!(
                    "{}: a paired interval needs at least {MIN_SEEDS} common seeds",
                    r.seeds
                ),
            ));
        }
        limits.check_count(Limit::Seeds, "seeds", r.seeds as u128)?;
        bootstrap::check_resamples("resamples", r.resamples)?;
        for (i, run) in r.runs.iter().enumerate() {
            let at = |e: ParamError| {
                ParamError::new(
                    format!("runs[{i}].{}", e.parameter),
                    format!("{} ({})", e.message, run.label),
                )
            };
            run.spec.validate().map_err(at)?;
            r.scenario.validate(&run.spec).map_err(at)?;
        }
        let reference = r.reference.curve(r.scenario.n_vehicles)?;
        let cost: Cost = r
            .runs
            .iter()
            .map(|run| r.scenario.cost(&run.spec, r.seeds as u64))
            .sum();
        limits.check("compare", &cost)?;
        Ok(Comparison {
            seeds: crate::sim::checked_seeds(r.seed, r.seeds as u64)?,
            reference,
            request,
        })
    }

    /// Runs every run on the common seeds (in parallel on `threads`) and compares every pair.
    /// A run that stops on a non-finite state cannot be scored and is an error naming it.
    pub fn run(&self, threads: Threads) -> Result<CompareReport, ParamError> {
        let specs: Vec<ModelSpec> = self
            .request
            .runs
            .iter()
            .map(|run| run.spec.clone())
            .collect();
        let batch = std_curves(&specs, &self.request.scenario, &self.seeds, threads)?;
        self.report(&batch.runs)
    }

    /// Run `i` alone on the common seeds, on one thread (the page hands one run to each of its
    /// workers, then [`Comparison::report`]); the same curves as [`Comparison::run`]'s.
    pub fn run_curves(&self, i: usize) -> Result<SeedCurves, ParamError> {
        let run = self.request.runs.get(i).ok_or_else(|| {
            ParamError::new(
                "run",
                format!("run {i}: the comparison has {}", self.request.runs.len()),
            )
        })?;
        let batch = std_curves(
            std::slice::from_ref(&run.spec),
            &self.request.scenario,
            &self.seeds,
            Threads::ONE,
        )?;
        Ok(batch.runs.into_iter().next().expect("one spec, one run"))
    }

    /// The report from every run's curves on the common seeds, in the request's order (from
    /// [`Comparison::run_curves`]); curves of other seeds or another count are refused.
    pub fn report(&self, curves: &[SeedCurves]) -> Result<CompareReport, ParamError> {
        let r = &self.request;
        if curves.len() != r.runs.len() || curves.iter().any(|c| c.seeds != self.seeds) {
            return Err(ParamError::new(
                "curves",
                format!(
                    "{} runs' curves: the comparison needs its {} runs on seeds {}..={}",
                    curves.len(),
                    r.runs.len(),
                    r.seed,
                    r.seed + r.seeds as u64 - 1
                ),
            ));
        }
        let runs = r
            .runs
            .iter()
            .zip(curves)
            .enumerate()
            .map(|(i, (run, c))| self.score(i, run, c))
            .collect::<Result<Vec<_>, _>>()?;
        let mut pairs = Vec::new();
        for a in 0..runs.len() {
            for b in a + 1..runs.len() {
                pairs.push(self.pair(&runs, [&curves[a], &curves[b]], a, b));
            }
        }
        Ok(CompareReport {
            seeds: SeedRange {
                first: r.seed,
                count: r.seeds,
            },
            reference: r.reference.label(),
            from_car: r.from_car,
            to_car: r.scenario.n_vehicles.min(self.reference.len()),
            interval: Method {
                kind: "paired percentile bootstrap".into(),
                resamples: r.resamples,
                seed: r.bootstrap_seed,
                level: bootstrap::LEVEL,
            },
            runs,
            pairs,
        })
    }

    fn score(&self, i: usize, run: &CompareRun, c: &SeedCurves) -> Result<RunScore, ParamError> {
        let start = self.request.from_car - 1;
        let (mean, _) = c.mean_and_sd();
        let n = mean.len().min(self.reference.len());
        let reference = &self.reference[start..n];
        let unscored = |k: usize| {
            ParamError::new(
                format!("runs[{i}]"),
                format!(
                    "{} stopped on a non-finite state at seed {}: it cannot be scored",
                    run.label, c.seeds[k]
                ),
            )
        };
        if let Some(k) = c.non_finite.iter().position(|&b| b) {
            return Err(unscored(k));
        }
        let rmse_per_seed = c
            .curves
            .iter()
            .enumerate()
            .map(|(k, curve)| analysis::rmse(&curve[start..n], reference).map_err(|_| unscored(k)))
            .collect::<Result<Vec<_>, _>>()?;
        let scored = &mean[start..n];
        Ok(RunScore {
            label: run.label.clone(),
            model: run.spec.id(),
            params: run
                .spec
                .values()
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            rmse: analysis::rmse(scored, reference).map_err(|_| unscored(0))?,
            rmspe: analysis::rmspe(scored, reference).unwrap_or(f64::NAN),
            rmse_per_seed_summary: analysis::MeanSd::of(&rmse_per_seed),
            rmse_per_seed,
            collisions: c.total_collisions(),
        })
    }

    fn pair(&self, runs: &[RunScore], curves: [&SeedCurves; 2], a: usize, b: usize) -> Pair {
        let d: Vec<f64> = runs[a]
            .rmse_per_seed
            .iter()
            .zip(&runs[b].rmse_per_seed)
            .map(|(x, y)| x - y)
            .collect();
        let r = &self.request;
        let ci95 = bootstrap::interval(d.len(), r.resamples, r.bootstrap_seed, |idx| {
            bootstrap::mean_at(&d, idx)
        });
        let table1 = self.seed_mean_diff(runs[a].rmse - runs[b].rmse, curves);
        Pair {
            a,
            b,
            diff_mean: d.iter().sum::<f64>() / d.len() as f64,
            ci95,
            verdict: PairVerdict::of(ci95),
            table1,
        }
    }

    /// [`SeedMeanDiff`] of two runs' per-seed curves (`diff` the full sample's).
    fn seed_mean_diff(&self, diff: f64, curves: [&SeedCurves; 2]) -> SeedMeanDiff {
        let r = &self.request;
        let start = r.from_car - 1;
        let n = curves[0].curves[0].len().min(self.reference.len());
        let reference = &self.reference[start..n];
        let mut mean = vec![0.0; n - start];
        let mut rmse_at = |c: &SeedCurves, idx: &[usize]| {
            bootstrap::seed_mean_rmse_at(&c.curves, idx, start, reference, &mut mean)
        };
        let ci95 = bootstrap::interval(self.seeds.len(), r.resamples, r.bootstrap_seed, |idx| {
            rmse_at(curves[0], idx) - rmse_at(curves[1], idx)
        });
        SeedMeanDiff {
            diff,
            ci95,
            verdict: PairVerdict::of(ci95),
        }
    }
}
