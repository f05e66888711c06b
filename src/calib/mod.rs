//! Calibration and parameter maps: which parameters fit the data, how sure that is, and how
//! each parameter moves the std curve.
//!
//! - [`objective`]: what a candidate scores — the std-curve RMSE/RMSPE against a reference on
//!   common random numbers ([`StdObjective`]; its seeds run by [`crate::sim::std_curves`], the
//!   ensemble's runs in parallel, so a candidate's seed-mean curve is
//!   [`crate::sim::run_ensemble`]'s) or the trajectory errors of followers behind a measured
//!   platoon ([`TrajectoryObjective`]);
//! - [`optim`]: a seeded, bounded, derivative-free minimiser (differential evolution, then
//!   Nelder–Mead) driven by ask/tell;
//! - [`Calibration`]: a request turned into a search that steps one generation at a time
//!   (progress between steps, cancel = stop stepping, the best is kept), then [`Calibration::recheck`]
//!   on fresh seeds;
//! - [`compare`]: runs scored on common seeds, every pair with a paired bootstrap interval
//!   ([`bootstrap`]) of its RMSE difference and a verdict;
//! - [`sweep`]: 1D/2D grids over any parameters, each cell the same numbers as a standalone
//!   `std` run with those values and seeds.
//!
//! Every request type is serde (`deny_unknown_fields`), so the page, Python and the CLI send the
//! same JSON.

pub mod bootstrap;
pub mod choices;
pub mod compare;
mod files;
pub mod objective;
pub mod optim;
pub mod penalty;
pub mod platoon_record;
pub mod profile;
pub mod recheck;
pub mod reference;
mod report;
pub mod space;
pub mod sweep;
pub mod trajectory;

pub use compare::{CompareReport, CompareRequest, CompareRun, Comparison, PairVerdict};
pub use files::{platoon_file, reference_file};
pub use objective::{Evaluation, Objective, StdMetric, StdObjective, StdScore};
pub use optim::{HistoryPoint, OptimOptions, Optimizer};
pub use penalty::{FAILED_RUN_PENALTY, REFUSED_VALUE};
pub use recheck::Recheck;
pub use reference::{check_reference, read_reference_csv, Reference, MIN_REFERENCE_CARS};
pub use space::{FreeParam, Space};
pub use sweep::{Axis, AxisValues, Cell, Sweep, SweepRequest, SweepResult};
pub use trajectory::{
    guess_time_column, parse_platoon_record, parse_window, FollowerStage, GapSeries, GapWindow,
    Loop, PlatoonFileForm, PlatoonFileOptions, PlatoonRecord, Sets, TrajectoryErrors,
    TrajectoryMetric, TrajectoryObjective,
};

use crate::budget::{Cost, Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{self, std_curves, SeedCurves, Threads};
use objective::StdProblem;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use trajectory::TrajectoryProblem;

/// Default number of fresh seeds the best set is re-checked on.
pub const DEFAULT_RECHECK_SEEDS: usize = 20;

/// A calibration as the page, Python and the CLI send it.
/// JSON: `{"spec":{"model":"2d-idm","params":{}},"free":[{"name":"t1"},{"name":"p","lo":0,"hi":0.1}],
/// "objective":{"kind":"std-curve",..},"budget":400,"seed":1,"recheck_seeds":20}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRequest {
    /// The model, its fixed parameters and the start point of the free ones.
    pub spec: ModelSpec,
    /// The free parameters, with optional bounds.
    pub free: Vec<FreeParam>,
    /// What is minimised.
    pub objective: Objective,
    /// Objective evaluations in all (each is K seeds).
    #[serde(default = "default_budget")]
    pub budget: usize,
    /// Seed of the search's own draws.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Fresh seeds for [`Calibration::recheck`] (std-curve objective).
    #[serde(default = "default_recheck")]
    pub recheck_seeds: usize,
    /// Differential evolution population (default 5 per free parameter, 10 to 40).
    #[serde(default)]
    pub population: Option<usize>,
}

fn default_budget() -> usize {
    400
}
fn default_seed() -> u64 {
    1
}
fn default_recheck() -> usize {
    DEFAULT_RECHECK_SEEDS
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Std(StdProblem),
    Trajectory(TrajectoryProblem),
}

/// A checked objective over a search space: what [`evaluate`] needs, in any worker.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The model with its fixed parameters.
    pub spec: ModelSpec,
    /// The free parameters and their bounds.
    pub space: Space,
    kind: Kind,
}

impl Problem {
    /// Checks the model, the free parameters and the objective (reference, record, windows,
    /// seeds). Nothing runs.
    pub fn new(
        spec: &ModelSpec,
        free: &[FreeParam],
        objective: &Objective,
    ) -> Result<Self, ParamError> {
        spec.validate()?;
        let space = Space::new(spec, free)?;
        let kind = match objective {
            Objective::StdCurve(o) => Kind::Std(StdProblem::new(o, spec)?),
            Objective::Trajectory(o) => Kind::Trajectory(TrajectoryProblem::new(o, spec)?),
        };
        Ok(Problem {
            spec: spec.clone(),
            space,
            kind,
        })
    }

    /// The problem of one follower's search (trajectory objective with `sets` per-follower):
    /// follower `stage.follower` scored alone, behind the measured car ahead (open loop) or
    /// behind the followers ahead simulated with their fitted values `stage.ahead` (closed).
    pub fn at_stage(&self, stage: &FollowerStage) -> Result<Problem, ParamError> {
        let bad = |m: String| Err(ParamError::new("stage", m));
        let Kind::Trajectory(t) = &self.kind else {
            return bad("a follower stage belongs to the trajectory objective".into());
        };
        if t.objective.sets != Sets::PerFollower {
            return bad(
                "a follower stage needs sets per-follower; this objective's sets are shared".into(),
            );
        }
        let n = t.followers();
        if stage.follower == 0 || stage.follower > n {
            return bad(format!(
                "follower {} of a record with followers 1..{n}",
                stage.follower
            ));
        }
        let ahead = if t.objective.loop_mode == Loop::Closed {
            if stage.ahead.len() != stage.follower - 1 {
                return bad(format!(
                    "closed loop: follower {} needs the fitted values of the {} followers ahead, not {}",
                    stage.follower,
                    stage.follower - 1,
                    stage.ahead.len()
                ));
            }
            stage
                .ahead
                .iter()
                .map(|v| {
                    if v.len() != self.space.dim() {
                        return Err(ParamError::new(
                            "stage",
                            format!(
                                "{} values for {} free parameters",
                                v.len(),
                                self.space.dim()
                            ),
                        ));
                    }
                    self.space.apply(&self.spec, v)
                })
                .collect::<Result<Vec<_>, _>>()?
        } else {
            Vec::new()
        };
        let mut t = t.clone();
        t.stage = Some((stage.follower, ahead));
        Ok(Problem {
            spec: self.spec.clone(),
            space: self.space.clone(),
            kind: Kind::Trajectory(t),
        })
    }

    /// The follower a per-follower problem scores (None otherwise).
    pub fn follower(&self) -> Option<usize> {
        match &self.kind {
            Kind::Trajectory(t) => t.stage.as_ref().map(|s| s.0),
            Kind::Std(_) => None,
        }
    }

    /// Trajectory objective: the record's followers and whether each gets its own set.
    pub fn sets(&self) -> Option<(Sets, usize)> {
        match &self.kind {
            Kind::Trajectory(t) => Some((t.objective.sets, t.followers())),
            Kind::Std(_) => None,
        }
    }

    /// Runs one candidate: the parameter values of the free parameters, in order.
    pub fn evaluate(&self, params: &[f64], threads: Threads) -> Evaluation {
        self.evaluate_many(&[params.to_vec()], threads).remove(0)
    }

    /// The model with a candidate's values set (refused when they do not fit together).
    fn candidate(&self, c: &[f64]) -> Result<ModelSpec, ParamError> {
        if c.len() != self.space.dim() {
            return Err(ParamError::new(
                "params",
                format!(
                    "{} values for {} free parameters",
                    c.len(),
                    self.space.dim()
                ),
            ));
        }
        self.space.apply(&self.spec, c)
    }

    /// Std-curve objective: the runs of the fit seeds `seeds` (indices into them) for `params`,
    /// one share of an evaluation that [`Problem::score_parts`] scores with the other shares —
    /// how the page spreads one candidate over its workers. `Err` is the evaluation of a
    /// candidate that cannot run (refused), as [`Problem::evaluate`] gives it.
    pub fn run_part(
        &self,
        params: &[f64],
        seeds: Range<usize>,
    ) -> Result<SeedCurves, Box<Evaluation>> {
        let Kind::Std(p) = &self.kind else {
            return Err(Box::new(Evaluation::refused(ParamError::new(
                "objective",
                "only the std-curve objective is run in shares of seeds",
            ))));
        };
        self.candidate(params)
            .and_then(|spec| p.run_part(&spec, seeds))
            .map_err(|e| Box::new(Evaluation::refused(e)))
    }

    /// Std-curve objective: the evaluation of one candidate from its shares of the fit seeds
    /// ([`Problem::run_part`], in seed order): the same as [`Problem::evaluate`], bit for bit.
    pub fn score_parts(&self, parts: &[SeedCurves]) -> Result<Evaluation, ParamError> {
        match &self.kind {
            Kind::Std(p) => p.score_parts(parts),
            Kind::Trajectory(_) => Err(ParamError::new(
                "objective",
                "only the std-curve objective is scored from shares of seeds",
            )),
        }
    }

    /// Std-curve objective: the re-check ([`recheck::recheck`]) of one set from its curves on
    /// this problem's seeds, run elsewhere in shares (the page's workers; [`Problem::run_part`],
    /// in seed order). `None` when a share is not the seed due or a run stopped early.
    pub fn recheck_parts(&self, parts: &[SeedCurves]) -> Result<Option<Recheck>, ParamError> {
        let Kind::Std(p) = &self.kind else {
            return Err(ParamError::new(
                "objective",
                "only the std-curve objective is re-checked on fresh seeds",
            ));
        };
        let mut all = SeedCurves::new(self.seeds());
        for part in parts {
            all.append(part)?;
        }
        if !all.is_complete() {
            return Err(ParamError::new(
                "parts",
                format!("{} of {} seeds given", all.curves.len(), all.seeds.len()),
            ));
        }
        Ok(recheck::recheck(&all, &p.reference))
    }

    /// Runs candidates (all their seeds in one parallel batch), results in order.
    pub fn evaluate_many(&self, candidates: &[Vec<f64>], threads: Threads) -> Vec<Evaluation> {
        let specs: Vec<Result<ModelSpec, ParamError>> =
            candidates.iter().map(|c| self.candidate(c)).collect();
        match &self.kind {
            Kind::Std(p) => p.evaluate(&specs, threads),
            Kind::Trajectory(p) => threads.map(specs.len(), |i| match &specs[i] {
                Err(e) => Evaluation::refused(e.clone()),
                Ok(s) => {
                    let fit = p.errors(s, &p.fit);
                    Evaluation {
                        value: fit.value(p.objective.metric),
                        failed_runs: fit.collided_seeds,
                        std: None,
                        fit: Some(fit),
                        refused: None,
                    }
                }
            }),
        }
    }

    /// Trajectory objective: the errors of `params` on the check window (None without one).
    pub fn check(&self, params: &[f64]) -> Option<TrajectoryErrors> {
        match &self.kind {
            Kind::Trajectory(p) => {
                let spec = self.space.apply(&self.spec, params).ok()?;
                p.check.as_ref().map(|w| p.errors(&spec, w))
            }
            Kind::Std(_) => None,
        }
    }

    /// The most work `evaluations` candidates (plus a re-check on `recheck` fresh seeds, for
    /// the std curve) can take: what [`Calibration::new`] checks against [`Limits`].
    pub fn cost(&self, evaluations: usize, recheck: usize) -> Cost {
        match &self.kind {
            Kind::Std(p) => {
                let runs = (evaluations as u64)
                    .saturating_mul(p.seeds.len() as u64)
                    .saturating_add(recheck as u64);
                p.objective.scenario.cost(&self.spec, runs)
            }
            Kind::Trajectory(p) => {
                let seeds = if self.spec.is_stochastic() {
                    p.objective.seeds
                } else {
                    1
                } as u128;
                // Per-follower: `evaluations` per follower, each simulating one follower (open
                // loop) or the chain up to it (closed loop, counted as the whole platoon).
                let searches = match p.objective.sets {
                    Sets::Shared => 1,
                    Sets::PerFollower => p.followers() as u128,
                };
                let followers = p.simulated_per_evaluation() as u128;
                let steps =
                    p.fit.v[0].len() as u128 + p.check.as_ref().map_or(0, |w| w.v[0].len() as u128);
                let runs = (evaluations as u128)
                    .saturating_mul(searches)
                    .saturating_mul(seeds);
                Cost {
                    runs,
                    vehicle_updates: runs.saturating_mul(followers).saturating_mul(steps),
                    samples: 0,
                }
            }
        }
    }

    /// The seeds every candidate runs with (std-curve objective; empty otherwise).
    pub fn seeds(&self) -> &[u64] {
        match &self.kind {
            Kind::Std(p) => &p.seeds,
            Kind::Trajectory(_) => &[],
        }
    }
}

/// One candidate on one thread: the pure function a worker calls.
pub fn evaluate(problem: &Problem, params: &[f64]) -> Evaluation {
    problem.evaluate(params, Threads::ONE)
}

/// The best set found so far.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Best {
    /// `(name, value)` of each free parameter, in the request's order.
    pub params: Vec<(&'static str, f64)>,
    /// The objective's value there.
    pub value: f64,
    /// Its evaluation (when it was told through [`Calibration::tell_evaluations`]).
    pub evaluation: Option<Evaluation>,
}

impl Best {
    /// The model with the best values set.
    pub fn spec(&self, base: &ModelSpec) -> ModelSpec {
        let mut s = base.clone();
        for (n, v) in &self.params {
            // Inside the bounds, so inside the allowed range.
            let _ = s.set(n, *v);
        }
        s
    }
}

/// What a calibration reports (the CLI's `--json`): see the field list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationReport {
    /// Model id.
    pub model: &'static str,
    /// The objective's name (`rmse`, `gap-rmse`, ...).
    pub objective: &'static str,
    /// Trajectory objective: `shared` or `per-follower`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sets: Option<&'static str>,
    /// Per-follower: each follower's own search, first follower first (those fitted so far).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub followers: Option<Vec<FollowerReport>>,
    /// Objective evaluations used.
    pub evaluations: usize,
    /// Wall-clock seconds, filled in by the caller (the core does not read clocks).
    pub seconds: f64,
    /// The best set with its scores.
    pub best: BestReport,
    /// The best set re-checked on fresh seeds (std-curve objective).
    pub recheck: Option<Recheck>,
    /// The convergence history, one point per generation.
    pub history: Vec<HistoryPoint>,
}

/// One follower's search (per-follower trajectory objective).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowerReport {
    /// 1 = the first follower (car 2, behind the leader).
    pub follower: usize,
    /// Its car number (2 = the first follower).
    pub car: usize,
    /// Its fitted free parameters.
    pub params: BTreeMap<String, f64>,
    /// The minimised value of this follower alone.
    pub value: f64,
    /// This follower's errors on the fit and check windows.
    pub fit: Option<TrajectoryErrors>,
    /// Errors on the check window, if any.
    pub check: Option<TrajectoryErrors>,
    /// Evaluations its search used.
    pub evaluations: usize,
}

/// `best`: the best set with its scores. Per-follower, `params` is empty (see `followers`) and
/// `value`, `fit`, `check` are those of the whole platoon, each follower driven by its own set
/// (the same pooled measures a shared set is scored by; NaN / null until every follower is
/// fitted).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BestReport {
    /// The best free parameters (empty per-follower).
    pub params: BTreeMap<String, f64>,
    /// The minimised value.
    pub value: f64,
    /// Std-curve objective: the seed-mean curve's RMSE and RMSPE over cars 1..N on the fit seeds.
    pub rmse: Option<f64>,
    /// Std-curve objective: the seed-mean curve's RMSPE over cars 1..N.
    pub rmspe: Option<f64>,
    /// Trajectory objective: errors on the fit and check windows.
    pub fit: Option<TrajectoryErrors>,
    /// Trajectory objective: errors on the check window.
    pub check: Option<TrajectoryErrors>,
    /// Std-curve objective: every score of the fit seeds, with the seed-mean curve.
    pub score: Option<StdScore>,
}

/// A follower whose search is finished (per-follower).
#[derive(Debug, Clone)]
struct FollowerFit {
    values: Vec<f64>,
    value: f64,
    evaluation: Option<Evaluation>,
    evaluations: usize,
}

/// Per-follower: the problem without a stage and the searches finished so far.
#[derive(Debug, Clone)]
struct PerFollower {
    base: Problem,
    followers: usize,
    done: Vec<FollowerFit>,
    /// Evaluations and history of the finished searches (evaluations counted from the first).
    evaluations: usize,
    history: Vec<HistoryPoint>,
}

/// A calibration in progress: ask a generation, evaluate it anywhere, tell the values.
/// Per-follower, the searches run one after the other (follower 1 first), each with the whole
/// budget; `problem` is the current follower's.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The request, as checked.
    pub request: CalibrationRequest,
    /// The objective being minimised (per-follower: the current follower's).
    pub problem: Problem,
    optimizer: Optimizer,
    best_eval: Option<Evaluation>,
    per_follower: Option<PerFollower>,
}

impl Calibration {
    /// Checks the request (model, free parameters and bounds, objective, budget); nothing runs.
    pub fn new(request: CalibrationRequest) -> Result<Calibration, ParamError> {
        if request.budget == 0 {
            return Err(ParamError::new(
                "budget",
                "0 evaluations: the budget must be at least 1",
            ));
        }
        let limits = Limits::current();
        limits.check_count(Limit::Evaluations, "budget", request.budget as u128)?;
        let mut problem = Problem::new(&request.spec, &request.free, &request.objective)?;
        if request.recheck_seeds == 0 && matches!(problem.kind, Kind::Std(_)) {
            return Err(ParamError::new(
                "recheck_seeds",
                "at least one fresh seed is needed",
            ));
        }
        limits.check_count(Limit::Seeds, "recheck_seeds", request.recheck_seeds as u128)?;
        if let Kind::Std(p) = &problem.kind {
            // The fresh seeds follow the fit's: all of them must stay below 2^64.
            let (first, fit) = (p.objective.seed, p.objective.seeds as u64);
            let all = fit.saturating_add(request.recheck_seeds as u64);
            if first.checked_add(all - 1).is_none() {
                return Err(ParamError::new(
                    "seed",
                    format!(
                        "{first} with {fit} fit seeds and {} fresh seeds of the re-check would pass the largest seed {} (2^64 − 1); the first seed may be at most {}",
                        request.recheck_seeds,
                        u64::MAX,
                        u64::MAX - (all - 1)
                    ),
                ));
            }
        }
        limits.check(
            "calibrate",
            &problem.cost(request.budget, request.recheck_seeds),
        )?;
        let per_follower = match problem.sets() {
            Some((Sets::PerFollower, followers)) => {
                let base = problem.clone();
                problem = base.at_stage(&FollowerStage {
                    follower: 1,
                    ahead: Vec::new(),
                })?;
                Some(PerFollower {
                    base,
                    followers,
                    done: Vec::new(),
                    evaluations: 0,
                    history: Vec::new(),
                })
            }
            _ => None,
        };
        let optimizer = Self::optimizer(&request, &problem, 0);
        Ok(Calibration {
            request,
            problem,
            optimizer,
            best_eval: None,
            per_follower,
        })
    }

    /// A search from the request's start point; follower k's (per-follower) is seeded
    /// `seed + k − 1`.
    fn optimizer(request: &CalibrationRequest, problem: &Problem, k: u64) -> Optimizer {
        let start = problem
            .space
            .encode(&problem.space.values_of(&request.spec));
        Optimizer::new(
            problem.space.dim(),
            OptimOptions {
                budget: request.budget,
                seed: request.seed.wrapping_add(k),
                population: request.population,
                ..OptimOptions::default()
            },
            Some(start),
        )
    }

    /// Per-follower: finishes the current follower's search and starts the next one's. False
    /// when there is none (or nothing was told yet).
    fn next_follower(&mut self) -> bool {
        let Some(pf) = &mut self.per_follower else {
            return false;
        };
        let k = pf.done.len() + 1;
        if k >= pf.followers {
            return false;
        }
        let Some((u, value)) = self.optimizer.best() else {
            return false;
        };
        let values = self.problem.space.decode(u);
        pf.history
            .extend(self.optimizer.history().iter().map(|h| HistoryPoint {
                evaluations: h.evaluations + pf.evaluations,
                ..*h
            }));
        pf.evaluations += self.optimizer.evaluations();
        pf.done.push(FollowerFit {
            values,
            value,
            evaluation: self.best_eval.take().filter(|e| e.value == value),
            evaluations: self.optimizer.evaluations(),
        });
        let stage = FollowerStage {
            follower: k + 1,
            ahead: pf.done.iter().map(|f| f.values.clone()).collect(),
        };
        match pf.base.at_stage(&stage) {
            Ok(p) => self.problem = p,
            Err(_) => return false,
        }
        self.optimizer = Self::optimizer(&self.request, &self.problem, k as u64);
        true
    }

    /// Per-follower: the follower searched now (1-based) and the number of followers.
    pub fn follower(&self) -> Option<(usize, usize)> {
        self.per_follower
            .as_ref()
            .map(|pf| (pf.done.len() + 1, pf.followers))
    }

    /// The current search's problem as a worker needs it: per-follower, its stage.
    pub fn stage(&self) -> Option<FollowerStage> {
        let pf = self.per_follower.as_ref()?;
        Some(FollowerStage {
            follower: pf.done.len() + 1,
            ahead: pf.done.iter().map(|f| f.values.clone()).collect(),
        })
    }

    /// The next generation as parameter values (free parameters in order); empty when done.
    /// Asking again before telling returns the same candidates.
    /// Per-follower, the next follower's search starts when the current one is done.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        loop {
            let asked = self.optimizer.ask();
            if !asked.is_empty() {
                let space = &self.problem.space;
                return asked.iter().map(|u| space.decode(u)).collect();
            }
            if !self.next_follower() {
                return Vec::new();
            }
        }
    }

    /// The objective values of the candidates last asked, in order.
    pub fn tell(&mut self, values: &[f64]) {
        self.optimizer.tell(values);
    }

    /// Like [`Calibration::tell`], keeping the best candidate's evaluation for the report.
    pub fn tell_evaluations(&mut self, evals: &[Evaluation]) {
        let values: Vec<f64> = evals.iter().map(|e| e.value).collect();
        let before = self.optimizer.best().map(|b| b.1);
        self.optimizer.tell(&values);
        if let Some((_, now)) = self.optimizer.best() {
            if before != Some(now) || self.best_eval.is_none() {
                if let Some(e) = evals.iter().find(|e| e.value == now) {
                    self.best_eval = Some(e.clone());
                }
            }
        }
    }

    /// Ask, evaluate in parallel on `threads`, tell. Returns the evaluations done (0 = done).
    pub fn step(&mut self, threads: Threads) -> usize {
        let cands = self.ask();
        if cands.is_empty() {
            return 0;
        }
        let evals = self.problem.evaluate_many(&cands, threads);
        self.tell_evaluations(&evals);
        evals.len()
    }

    /// Steps until the budget is spent or the search has converged.
    pub fn run(&mut self, threads: Threads) {
        while self.step(threads) > 0 {}
    }

    /// True once the budget is spent or the search converged (per-follower: every follower's).
    pub fn is_done(&self) -> bool {
        self.optimizer.is_done()
            && self
                .per_follower
                .as_ref()
                .is_none_or(|pf| pf.done.len() + 1 >= pf.followers)
    }

    /// Evaluations so far (per-follower: of every follower's search).
    pub fn evaluations(&self) -> usize {
        self.optimizer.evaluations() + self.per_follower.as_ref().map_or(0, |pf| pf.evaluations)
    }

    /// One point per generation told; per-follower, the searches one after the other, their
    /// evaluations counted from the first search's start (`best` is the current search's).
    pub fn history(&self) -> Vec<HistoryPoint> {
        let Some(pf) = &self.per_follower else {
            return self.optimizer.history().to_vec();
        };
        let mut h = pf.history.clone();
        h.extend(self.optimizer.history().iter().map(|p| HistoryPoint {
            evaluations: p.evaluations + pf.evaluations,
            ..*p
        }));
        h
    }

    /// The best set so far of the current search (None before the first tell).
    pub fn best(&self) -> Option<Best> {
        let (u, value) = self.optimizer.best()?;
        let values = self.problem.space.decode(u);
        Some(Best {
            params: self.problem.space.names().into_iter().zip(values).collect(),
            value,
            evaluation: self.best_eval.clone().filter(|e| e.value == value),
        })
    }

    /// The fresh seeds of the re-check: right after the fit seeds, so disjoint from them.
    pub fn recheck_seeds(&self) -> Vec<u64> {
        match &self.problem.kind {
            Kind::Std(p) => sim::seeds(
                p.objective.seed + p.objective.seeds as u64,
                self.request.recheck_seeds,
            ),
            Kind::Trajectory(_) => Vec::new(),
        }
    }

    /// Std-curve objective: the best set on [`Calibration::recheck_seeds`].
    pub fn recheck(&self, threads: Threads) -> Option<Recheck> {
        let Kind::Std(p) = &self.problem.kind else {
            return None;
        };
        let best = self.best()?;
        let spec = best.spec(&self.request.spec);
        let seeds = self.recheck_seeds();
        let b = std_curves(&[spec], &p.objective.scenario, &seeds, threads).ok()?;
        recheck::recheck(&b.runs[0], &p.reference)
    }
}
