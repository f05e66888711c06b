//! Identifiability of a finished calibration: a profile of each free parameter, the interval in
//! which it stays within a threshold of the best, and a verdict.
//!
//! *Profile* (the profile-likelihood method of Venzon & Moolgavkar 1988, as Raue et al. 2009
//! use it for identifiability): parameter θ_i at N values evenly across its bounds (both bounds
//! included), each point's objective the minimum over the other free parameters found by a short
//! Nelder–Mead ([`Optimizer::nelder_mead`]) started from the best set, its budget per point
//! stated ([`ProfileReport::profile_budget`]); or, `slice`, the best set with θ_i moved and
//! nothing re-optimised. Every point is scored by the calibration's own [`Problem`], so on the
//! fit's common seeds: the profile is a deterministic, smooth function of θ_i. All points of a
//! search advance together, one batch per step through [`Problem::evaluate_many`].
//!
//! *Threshold* Δ: std-curve objectives the standard error of the RMSE over the K fit seeds,
//! s.d.(per-seed RMSE)/√K (for RMSPE or cars 2..N, that standard error relative to the mean
//! per-seed RMSE, times the best value); trajectory objectives (and a std curve of one seed) a
//! relative tolerance times the best value (default 5 %). The level is the best value plus Δ,
//! so every interval holds the best; a profile point more than Δ below the best says the search
//! had not converged ([`Identifiability::best_improved`]).
//!
//! *Interval*: from the first to the last profile point within the level (the hull, so a second
//! basin as good as the best widens it rather than being dropped), each end interpolated
//! linearly to where the profile crosses the level between that point and its outer neighbour;
//! an end whose outermost point (the bound) is within the level is the bound.
//!
//! *Verdict*, in this precedence: `unidentified` (no profile point exceeds the level: flat over
//! the range); `at bound` (the best within 1 % of the range from a bound, or the interval
//! reaching a bound); `weak` (interval wider than half the range); `determined` (otherwise: an
//! interval at most half the range, clear of both bounds).

use super::trajectory::Sets;
use super::{Calibration, CalibrationRequest, FollowerStage, Kind, Problem};
use super::{CalibrationReport, Optimizer, StdMetric};
use crate::budget::{Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::sim::Threads;
use serde::{Deserialize, Serialize};

/// Profile points per parameter by default.
pub const DEFAULT_POINTS: usize = 15;
/// Relative tolerance of the trajectory objectives' threshold by default (5 %).
pub const DEFAULT_TOLERANCE: f64 = 0.05;
/// A best value this close to a bound, as a share of the range, is at the bound.
pub const AT_BOUND_SHARE: f64 = 0.01;
/// First simplex step of a point's local search, as a share of each parameter's range.
const LOCAL_STEP: f64 = 0.1;

/// How a profile point treats the other free parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ProfileMode {
    /// Re-optimised by a short local search from the best set.
    #[default]
    Profile,
    /// Fixed at the best set.
    Slice,
}

impl ProfileMode {
    /// `profile` or `slice`, as `--profile-mode` spells it.
    pub fn name(self) -> &'static str {
        match self {
            ProfileMode::Profile => "profile",
            ProfileMode::Slice => "slice",
        }
    }

    /// Parses `profile` or `slice`.
    pub fn parse(s: &str) -> Option<ProfileMode> {
        match s {
            "profile" => Some(ProfileMode::Profile),
            "slice" => Some(ProfileMode::Slice),
            _ => None,
        }
    }
}

/// What to profile. JSON: `{"points":15,"mode":"profile","tolerance":0.05,"budget":null}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProfileOptions {
    /// N, values per parameter across its bounds (0: no profile; otherwise at least 2).
    pub points: usize,
    /// Re-optimise the other parameters or slice through the best set.
    pub mode: ProfileMode,
    /// Relative tolerance of the threshold where the objective has no noise of its own.
    pub tolerance: f64,
    /// Evaluations of each point's local search (default [`default_point_budget`]).
    pub budget: Option<usize>,
}

impl Default for ProfileOptions {
    fn default() -> Self {
        ProfileOptions {
            points: DEFAULT_POINTS,
            mode: ProfileMode::Profile,
            tolerance: DEFAULT_TOLERANCE,
            budget: None,
        }
    }
}

/// Evaluations per profile point by default with `dim` free parameters: the m = dim − 1 others'
/// first simplex (m + 1) and about 4 Nelder–Mead steps per other parameter; 1 when there is no
/// other parameter.
pub fn default_point_budget(dim: usize) -> usize {
    match dim {
        0 | 1 => 1,
        d => 1 + 4 * (d - 1) + (d - 1),
    }
}

/// Where the threshold comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThresholdKind {
    /// The standard error of the RMSE over the fit seeds.
    StandardError,
    /// A relative tolerance times the best value.
    Tolerance,
}

/// The threshold Δ a profile must exceed for a parameter value to be ruled out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Threshold {
    /// Where Δ comes from.
    pub kind: ThresholdKind,
    /// Δ, in the objective's unit.
    pub value: f64,
    /// The best set's objective value.
    pub best: f64,
    /// The lowest objective value seen (the best, or a profile point below it).
    pub lowest: f64,
    /// best + Δ: a profile point above it is outside the interval.
    pub level: f64,
    /// What Δ is, in words with its numbers.
    pub what: String,
}

/// A parameter's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// The interval is at most half the range and clear of both bounds.
    #[serde(rename = "determined")]
    Determined,
    /// The interval is wider than half the range.
    #[serde(rename = "weak")]
    Weak,
    /// The profile never exceeds the threshold: flat over the range.
    #[serde(rename = "unidentified")]
    Unidentified,
    /// The best is within 1 % of the range from a bound, or the interval reaches a bound.
    #[serde(rename = "at bound")]
    AtBound,
}

impl Verdict {
    /// The verdict as JSON spells it.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Determined => "determined",
            Verdict::Weak => "weak",
            Verdict::Unidentified => "unidentified",
            Verdict::AtBound => "at bound",
        }
    }
}

/// Which bound a parameter is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bound {
    /// The lower bound.
    Lower,
    /// The upper bound.
    Upper,
    /// Both (an interval over the whole range).
    Both,
}

/// One parameter's profile: the objective at each value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamProfile {
    /// Parameter name.
    pub name: &'static str,
    /// The values, lower bound first, upper bound last.
    pub values: Vec<f64>,
    /// The objective at each value.
    pub objective: Vec<f64>,
    /// `profile` or `slice` (`slice` also for the only free parameter: nothing to re-optimise).
    pub mode: ProfileMode,
    /// The search's lower bound.
    pub lo: f64,
    /// The search's upper bound.
    pub hi: f64,
}

/// One parameter's interval and verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamIdentifiability {
    /// Parameter name.
    pub name: &'static str,
    /// The calibration's best value.
    pub best: f64,
    /// The values whose profile stays within the threshold (see the module's text).
    pub interval: [f64; 2],
    /// The verdict.
    pub verdict: Verdict,
    /// The bound(s) the best is near or the interval reaches (null: neither).
    pub at_bound: Option<Bound>,
}

/// The interval and verdict of `p` given the best `(value, objective)` and the level
/// (best objective + Δ): the pure function behind every verdict (see the module's text).
pub fn identify(
    p: &ParamProfile,
    best: f64,
    best_objective: f64,
    level: f64,
) -> ParamIdentifiability {
    let mut curve: Vec<(f64, f64)> = p
        .values
        .iter()
        .copied()
        .zip(p.objective.iter().copied())
        .chain([(best, best_objective)])
        .collect();
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    // NaN (a point that could not be scored) is outside.
    let within = |f: f64| f <= level;
    let range = p.hi - p.lo;
    let first = curve.iter().position(|c| within(c.1));
    let last = curve.iter().rposition(|c| within(c.1));
    let (Some(first), Some(last)) = (first, last) else {
        // Nothing within the level (not even the best: a level below the best objective, or
        // NaN): the interval is the best alone.
        return ParamIdentifiability {
            name: p.name,
            best,
            interval: [best, best],
            verdict: Verdict::Determined,
            at_bound: None,
        };
    };
    // Where the profile crosses the level between an inside point and its outer neighbour.
    let cross = |inside: (f64, f64), outside: (f64, f64)| {
        let (x_in, f_in) = inside;
        let (x_out, f_out) = outside;
        if !f_out.is_finite() || f_out <= f_in {
            return x_in;
        }
        x_in + (level - f_in) / (f_out - f_in) * (x_out - x_in)
    };
    let lo = if first == 0 {
        curve[0].0.min(p.lo)
    } else {
        cross(curve[first], curve[first - 1])
    };
    let hi = if last == curve.len() - 1 {
        curve[last].0.max(p.hi)
    } else {
        cross(curve[last], curve[last + 1])
    };
    let flat = curve.iter().all(|c| within(c.1));
    let near = AT_BOUND_SHARE * range;
    let low = best - p.lo <= near || (first == 0 && lo <= p.lo);
    let high = p.hi - best <= near || (last == curve.len() - 1 && hi >= p.hi);
    let at_bound = match (low, high) {
        (true, true) => Some(Bound::Both),
        (true, false) => Some(Bound::Lower),
        (false, true) => Some(Bound::Upper),
        (false, false) => None,
    };
    let verdict = if flat {
        Verdict::Unidentified
    } else if at_bound.is_some() {
        Verdict::AtBound
    } else if hi - lo > 0.5 * range {
        Verdict::Weak
    } else {
        Verdict::Determined
    };
    ParamIdentifiability {
        name: p.name,
        best,
        interval: [lo, hi],
        verdict,
        at_bound,
    }
}

/// What to do about a parameter its profile did not pin down, in words (`None` for
/// `determined` and `weak`): `at bound`, widen the bound it is at (not past the model's allowed
/// range, `spec`'s limits) or fix the parameter; `unidentified`, fix it or fit data that
/// moves it. The CLI says the same with its flags.
pub fn advice(spec: &ModelSpec, id: &ParamIdentifiability, p: &ParamProfile) -> Option<String> {
    let name = id.name;
    match (id.verdict, id.at_bound) {
        (Verdict::AtBound, Some(b)) => {
            let info = spec.param_info().iter().find(|i| i.name == name);
            let (low, high) = (
                info.is_none_or(|i| p.lo > i.min),
                info.is_none_or(|i| p.hi < i.max),
            );
            let widen = match b {
                Bound::Lower if low => Some(format!("the lower bound below {}", short(p.lo))),
                Bound::Upper if high => Some(format!("the upper bound past {}", short(p.hi))),
                Bound::Both if low || high => Some("the bounds".to_string()),
                _ => None,
            };
            let side = match b {
                Bound::Lower => "the lower bound",
                Bound::Upper => "the upper bound",
                Bound::Both => "both bounds",
            };
            Some(match widen {
                Some(w) => format!("at {side}: widen {w} or fix {name}"),
                None => format!(
                    "at {side}, the allowed limit: fix {name} or fit data that moves it off the bound"
                ),
            })
        }
        (Verdict::Unidentified, _) => Some(format!(
            "flat over the range: fix {name} or fit data that moves it"
        )),
        _ => None,
    }
}

/// The profiles of one search (the shared set, or one follower's) and what they give.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identifiability {
    /// The threshold Δ and the level it sets.
    pub threshold: Threshold,
    /// Each free parameter's interval and verdict, in the request's order.
    pub identifiability: Vec<ParamIdentifiability>,
    /// Each free parameter's profile, in the request's order.
    pub profile: Vec<ParamProfile>,
    /// A profile point scored more than Δ below the best: the search had not converged (the
    /// intervals are about that lower point, and may not hold the best).
    pub best_improved: bool,
}

/// One follower's identifiability (per-follower trajectory fits).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowerIdentifiability {
    /// 1 = the first follower.
    pub follower: usize,
    /// Its car number (2 = the first follower).
    pub car: usize,
    /// Its profiles, threshold and verdicts.
    #[serde(flatten)]
    pub identifiability: Identifiability,
}

/// The profiles of a calibration, as the CLI's `calibrate --json` adds them to the report:
/// `profile_budget`, `profile_evaluations`, and `threshold`, `identifiability`, `profile` (one
/// set) or `follower_profiles` (per follower, parallel to the report's `followers`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileReport {
    /// Evaluations of each point's local search (1: a slice, nothing re-optimised).
    pub profile_budget: usize,
    /// Evaluations the profiles used in all.
    pub profile_evaluations: usize,
    /// One set (std curve, shared trajectory set): its threshold, verdicts and profiles.
    #[serde(flatten)]
    pub shared: Option<Identifiability>,
    /// Per-follower: each follower's, first follower first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub follower_profiles: Option<Vec<FollowerIdentifiability>>,
}

/// A calibration's report with its profiles (`profile` absent when they are turned off).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfiledReport {
    /// The calibration's report.
    #[serde(flatten)]
    pub report: CalibrationReport,
    /// The profiles.
    #[serde(flatten)]
    pub profile: Option<ProfileReport>,
}

/// One search to profile: its problem, best set and threshold before the profile.
#[derive(Debug, Clone)]
struct Stage {
    problem: Problem,
    follower: Option<usize>,
    /// Per follower: the stage the problem was made for (what a worker rebuilds it from).
    stage: Option<FollowerStage>,
    best: Vec<f64>,
    best_value: f64,
    threshold: (ThresholdKind, f64, String),
}

/// One profile point: a local search over the other parameters, or a single evaluation.
#[derive(Debug, Clone)]
struct Point {
    stage: usize,
    param: usize,
    value: f64,
    search: Option<Optimizer>,
    /// The slice's value once scored, or the local search's best once it is done.
    result: Option<f64>,
}

/// The profiles of a finished calibration, computed batch by batch (progress and stopping
/// between batches, like the calibration's own steps).
#[derive(Debug, Clone)]
pub struct Profiler {
    options: ProfileOptions,
    budget: usize,
    stages: Vec<Stage>,
    points: Vec<Point>,
    evaluations: usize,
    total: usize,
    /// Per batch of the last [`Profiler::ask`]: (point, number of candidates), in order.
    pending: Vec<Vec<(usize, usize)>>,
}

/// One search's candidates of a [`Profiler::ask`]: every unfinished point's next ones, to be
/// scored by the search's problem ([`Profiler::stage`]) in order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileBatch {
    /// The search (0: the shared set or the first follower).
    pub stage: usize,
    /// The candidates: every free parameter's value, in the request's order.
    pub candidates: Vec<Vec<f64>>,
}

/// A best set a profile starts from, as the page keeps it: one per search (per follower, the
/// first follower first). JSON: `{"values":[1.2,0.4],"value":0.05,"rmse_sd":0.1,
/// "rmse_per_seed_mean":0.2}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestSet {
    /// The free parameters' values, in the request's order.
    pub values: Vec<f64>,
    /// Its objective value.
    pub value: f64,
    /// Std curve: the sample s.d. over the fit seeds of its per-seed RMSE (the threshold's
    /// spread), when known; otherwise the best set is evaluated once for it.
    #[serde(default)]
    pub rmse_sd: Option<f64>,
    /// Std curve: the mean over the fit seeds of its per-seed RMSE.
    #[serde(default)]
    pub rmse_per_seed_mean: Option<f64>,
}

/// What a search's threshold is made from: its problem, stage, best set and seed spread.
type StageSeed = (
    Problem,
    Option<FollowerStage>,
    Vec<f64>,
    f64,
    Option<(f64, f64)>,
);

fn refuse(what: &str, message: String) -> ParamError {
    ParamError::new(what, message)
}

/// A number for a sentence: 4 significant digits.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

impl Profiler {
    /// Checks the options and bounds the work of profiling `cal` (points × parameters ×
    /// budget per point, per follower, within the evaluations limit and the work limit),
    /// before anything runs: a calibration's request can be refused before it is searched.
    /// The budget per point, or `None` when `points` is 0.
    pub fn check(cal: &Calibration, options: &ProfileOptions) -> Result<Option<usize>, ParamError> {
        let searches = cal.per_follower.as_ref().map_or(1, |pf| pf.followers);
        Self::plan(&cal.problem, searches, options)
    }

    /// [`Profiler::check`] of `searches` searches of `problem`'s space and cost.
    fn plan(
        problem: &Problem,
        searches: usize,
        options: &ProfileOptions,
    ) -> Result<Option<usize>, ParamError> {
        if options.points == 0 {
            return Ok(None);
        }
        if options.points == 1 {
            return Err(refuse(
                "profile",
                "1 point: a profile needs at least 2 (both bounds), or 0 to turn it off".into(),
            ));
        }
        if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
            return Err(refuse(
                "tolerance",
                format!(
                    "{}: a relative tolerance is a fraction above 0 (0.05 is 5 %)",
                    options.tolerance
                ),
            ));
        }
        if options.budget == Some(0) {
            return Err(refuse(
                "profile_budget",
                "0 evaluations per point: at least 1".into(),
            ));
        }
        let dim = problem.space.dim();
        let budget = if options.mode == ProfileMode::Slice || dim == 1 {
            1
        } else {
            options.budget.unwrap_or(default_point_budget(dim))
        };
        let per_search = (options.points as u128) * (dim as u128) * (budget as u128);
        let total = per_search.saturating_mul(searches as u128);
        let limits = Limits::current();
        let followers = if searches > 1 {
            format!(" × {searches} followers")
        } else {
            String::new()
        };
        limits
            .check_count(Limit::Evaluations, "profile", total)
            .map_err(|e| {
                refuse(
                    "profile",
                    format!(
                        "{} points × {dim} free parameters × {budget} evaluations per point{followers}: {}",
                        options.points,
                        e.message()
                    ),
                )
            })?;
        limits
            .check("profile", &problem.cost(per_search as usize, 0))
            .map_err(ParamError::from)?;
        Ok(Some(budget))
    }

    /// The profiles of `cal`'s best set(s), checked as [`Profiler::check`] does; `None` when
    /// `points` is 0. A best set told without its evaluation (std curve) is evaluated once here
    /// for its seed spread.
    pub fn new(
        cal: &Calibration,
        options: &ProfileOptions,
        threads: Threads,
    ) -> Result<Option<Profiler>, ParamError> {
        let Some(budget) = Self::check(cal, options)? else {
            return Ok(None);
        };
        let spread = |e: &Option<super::Evaluation>| {
            e.as_ref()
                .and_then(|e| e.std.as_ref())
                .map(|s| (s.rmse_sd, s.rmse_per_seed_mean))
        };
        let mut stages: Vec<StageSeed> = Vec::new();
        if let Some(pf) = &cal.per_follower {
            for (i, f) in pf.done.iter().enumerate() {
                let stage = FollowerStage {
                    follower: i + 1,
                    ahead: pf.done[..i].iter().map(|d| d.values.clone()).collect(),
                };
                let problem = pf.base.at_stage(&stage)?;
                stages.push((
                    problem,
                    Some(stage),
                    f.values.clone(),
                    f.value,
                    spread(&f.evaluation),
                ));
            }
        }
        if let Some(b) = cal.best() {
            let values = b.params.iter().map(|p| p.1).collect();
            stages.push((
                cal.problem.clone(),
                cal.stage(),
                values,
                b.value,
                spread(&b.evaluation),
            ));
        }
        Self::build(stages, budget, options, threads).map(Some)
    }

    /// The profiles of a finished calibration of `request` from its best set(s) `sets` (one
    /// per search; per follower, the first follower first), checked as [`Profiler::check`]
    /// does (`sets` named for a wrong count or length); `None` when `points` is 0. Bit for
    /// bit [`Profiler::new`]'s for the same calibration.
    pub fn from_best(
        request: &CalibrationRequest,
        sets: &[BestSet],
        options: &ProfileOptions,
        threads: Threads,
    ) -> Result<Option<Profiler>, ParamError> {
        let base = Problem::new(&request.spec, &request.free, &request.objective)?;
        let followers = match base.sets() {
            Some((Sets::PerFollower, n)) => Some(n),
            _ => None,
        };
        let searches = followers.unwrap_or(1);
        let Some(budget) = Self::plan(&base, searches, options)? else {
            return Ok(None);
        };
        if sets.is_empty() || sets.len() > searches {
            return Err(refuse(
                "sets",
                format!(
                    "{} best sets: the calibration has {searches} search{}",
                    sets.len(),
                    if searches == 1 { "" } else { "es" }
                ),
            ));
        }
        let dim = base.space.dim();
        for (i, b) in sets.iter().enumerate() {
            if b.values.len() != dim || !b.values.iter().all(|v| v.is_finite()) {
                return Err(refuse(
                    &format!("sets[{i}].values"),
                    format!(
                        "{} values for {dim} free parameters (finite)",
                        b.values.len()
                    ),
                ));
            }
        }
        let mut stages: Vec<StageSeed> = Vec::new();
        for (i, b) in sets.iter().enumerate() {
            let spread = b.rmse_sd.zip(b.rmse_per_seed_mean);
            let (problem, stage) = match followers {
                Some(_) => {
                    let stage = FollowerStage {
                        follower: i + 1,
                        ahead: sets[..i].iter().map(|d| d.values.clone()).collect(),
                    };
                    (base.at_stage(&stage)?, Some(stage))
                }
                None => (base.clone(), None),
            };
            stages.push((problem, stage, b.values.clone(), b.value, spread));
        }
        Self::build(stages, budget, options, threads).map(Some)
    }

    /// The points of every search, each starting from its best set.
    fn build(
        stages: Vec<StageSeed>,
        budget: usize,
        options: &ProfileOptions,
        threads: Threads,
    ) -> Result<Profiler, ParamError> {
        if stages.is_empty() {
            return Err(refuse(
                "profile",
                "no candidate was evaluated: nothing to profile".into(),
            ));
        }
        let stages = stages
            .into_iter()
            .map(|(problem, stage, best, value, spread)| {
                let threshold = threshold(&problem, &best, value, spread, options, threads);
                Stage {
                    follower: problem.follower(),
                    stage,
                    problem,
                    best,
                    best_value: value,
                    threshold,
                }
            })
            .collect::<Vec<_>>();
        let mut points = Vec::new();
        for (s, st) in stages.iter().enumerate() {
            let space = &st.problem.space;
            for i in 0..space.dim() {
                for value in grid(
                    space.lo[i],
                    space.hi[i],
                    options.points,
                    space.params[i].integer,
                ) {
                    let search = (budget > 1).then(|| {
                        let mut u = space.encode(&st.best);
                        u.remove(i);
                        Optimizer::nelder_mead(&u, LOCAL_STEP, budget)
                    });
                    points.push(Point {
                        stage: s,
                        param: i,
                        value,
                        search,
                        result: None,
                    });
                }
            }
        }
        let total = points.len() * budget;
        Ok(Profiler {
            options: *options,
            budget,
            stages,
            points,
            evaluations: 0,
            total,
            pending: Vec::new(),
        })
    }

    /// Evaluations done so far and the most the profiles can take.
    pub fn progress(&self) -> (usize, usize) {
        (self.evaluations, self.total)
    }

    /// True once every point is scored.
    pub fn is_done(&self) -> bool {
        self.points.iter().all(|p| p.result.is_some())
    }

    /// The candidate of point `p` for the other parameters at unit-cube point `u`.
    fn candidate(&self, p: &Point, u: Option<&[f64]>) -> Vec<f64> {
        let st = &self.stages[p.stage];
        let mut values = match u {
            None => st.best.clone(),
            Some(u) => {
                let mut full = u.to_vec();
                full.insert(p.param, 0.0);
                st.problem.space.decode(&full)
            }
        };
        values[p.param] = p.value;
        values
    }

    /// The next candidates of every unfinished point, one batch per search with points left
    /// (empty when every point is scored); score each batch with its search's problem and
    /// [`Profiler::tell`] the values. Asking again before telling gives the same candidates.
    pub fn ask(&mut self) -> Vec<ProfileBatch> {
        self.ask_points(usize::MAX)
    }

    /// [`Profiler::ask`] of the first `most` unfinished points only (at least one), so that
    /// points finish one group after another and a stop keeps the finished ones; the same
    /// values in the end as [`Profiler::ask`] (each point's search is its own).
    pub fn ask_points(&mut self, most: usize) -> Vec<ProfileBatch> {
        let mut out = Vec::new();
        self.pending.clear();
        let mut left = most.max(1);
        for s in 0..self.stages.len() {
            let mut asked: Vec<(usize, usize)> = Vec::new();
            let mut batch: Vec<Vec<f64>> = Vec::new();
            for k in 0..self.points.len() {
                if self.points[k].stage != s || self.points[k].result.is_some() {
                    continue;
                }
                if left == 0 {
                    break;
                }
                left -= 1;
                let asked_u = self.points[k].search.as_mut().map(|o| o.ask());
                let p = &self.points[k];
                let cands: Vec<Vec<f64>> = match asked_u {
                    None => vec![self.candidate(p, None)],
                    Some(us) => us.iter().map(|u| self.candidate(p, Some(u))).collect(),
                };
                asked.push((k, cands.len()));
                batch.extend(cands);
            }
            if batch.is_empty() {
                continue;
            }
            out.push(ProfileBatch {
                stage: s,
                candidates: batch,
            });
            self.pending.push(asked);
        }
        out
    }

    /// The objective values of the last [`Profiler::ask`]'s batches, one list per batch in
    /// order (a shorter list leaves the rest of its points to be asked again).
    pub fn tell(&mut self, values: &[Vec<f64>]) {
        let pending = std::mem::take(&mut self.pending);
        for (asked, values) in pending.iter().zip(values) {
            let mut at = 0;
            for &(k, n) in asked {
                let Some(v) = values.get(at..at + n) else {
                    break;
                };
                at += n;
                self.evaluations += n;
                let p = &mut self.points[k];
                match &mut p.search {
                    None => p.result = v.first().copied(),
                    Some(o) => {
                        o.tell(v);
                        if o.is_done() || o.ask().is_empty() {
                            p.result = Some(o.best().map_or(f64::NAN, |b| b.1));
                        }
                    }
                }
            }
        }
    }

    /// The follower stage search `s` scores (per follower), for a worker to rebuild its problem.
    pub fn stage(&self, s: usize) -> Option<&FollowerStage> {
        self.stages.get(s).and_then(|st| st.stage.as_ref())
    }

    /// One batch per search: [`Profiler::ask`], each batch scored by [`Problem::evaluate_many`]
    /// on `threads`, [`Profiler::tell`]. Returns the evaluations done (0 = done).
    pub fn step(&mut self, threads: Threads) -> usize {
        let batches = self.ask();
        let values: Vec<Vec<f64>> = batches
            .iter()
            .map(|b| {
                self.stages[b.stage]
                    .problem
                    .evaluate_many(&b.candidates, threads)
                    .into_iter()
                    .map(|e| e.value)
                    .collect()
            })
            .collect();
        let before = self.evaluations;
        self.tell(&values);
        self.evaluations - before
    }

    /// Steps until every point is scored.
    pub fn run(&mut self, threads: Threads) {
        while self.step(threads) > 0 {}
    }

    /// The profiles, thresholds and verdicts of the points scored so far (a point not scored
    /// is left out of its profile).
    pub fn report(&self) -> ProfileReport {
        let mut each: Vec<Identifiability> = Vec::new();
        for (s, st) in self.stages.iter().enumerate() {
            let space = &st.problem.space;
            let profile: Vec<ParamProfile> = (0..space.dim())
                .map(|i| {
                    let pts: Vec<&Point> = self
                        .points
                        .iter()
                        .filter(|p| p.stage == s && p.param == i && p.result.is_some())
                        .collect();
                    ParamProfile {
                        name: space.params[i].name,
                        values: pts.iter().map(|p| p.value).collect(),
                        objective: pts.iter().map(|p| p.result.unwrap_or(f64::NAN)).collect(),
                        mode: if self.budget > 1 {
                            ProfileMode::Profile
                        } else {
                            ProfileMode::Slice
                        },
                        lo: space.lo[i],
                        hi: space.hi[i],
                    }
                })
                .collect();
            let lowest = profile
                .iter()
                .flat_map(|p| p.objective.iter().copied())
                .filter(|v| !v.is_nan())
                .fold(st.best_value, f64::min);
            let (kind, value, what) = st.threshold.clone();
            let threshold = Threshold {
                kind,
                value,
                best: st.best_value,
                lowest,
                level: st.best_value + value,
                what,
            };
            let identifiability = profile
                .iter()
                .enumerate()
                .map(|(i, p)| identify(p, st.best[i], st.best_value, threshold.level))
                .collect();
            each.push(Identifiability {
                best_improved: lowest < st.best_value - value,
                threshold,
                identifiability,
                profile,
            });
        }
        let per_follower = self.stages.iter().any(|s| s.follower.is_some());
        let (shared, follower_profiles) = if per_follower {
            let list = self
                .stages
                .iter()
                .zip(each)
                .map(|(st, identifiability)| {
                    let k = st.follower.unwrap_or(1);
                    FollowerIdentifiability {
                        follower: k,
                        car: k + 1,
                        identifiability,
                    }
                })
                .collect();
            (None, Some(list))
        } else {
            (each.into_iter().next(), None)
        };
        ProfileReport {
            profile_budget: self.budget,
            profile_evaluations: self.evaluations,
            shared,
            follower_profiles,
        }
    }

    /// The options profiled with.
    pub fn options(&self) -> &ProfileOptions {
        &self.options
    }
}

/// `n` values evenly from `lo` to `hi` inclusive (whole-number parameters rounded, repeats
/// dropped).
fn grid(lo: f64, hi: f64, n: usize, integer: bool) -> Vec<f64> {
    let mut v: Vec<f64> = (0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        })
        .map(|x| if integer { x.round().clamp(lo, hi) } else { x })
        .collect();
    v.dedup();
    v
}

/// The threshold Δ of a search's best set (see the module's text): kind, value and words.
fn threshold(
    problem: &Problem,
    best: &[f64],
    best_value: f64,
    spread: Option<(f64, f64)>,
    options: &ProfileOptions,
    threads: Threads,
) -> (ThresholdKind, f64, String) {
    let tol = options.tolerance;
    let relative = |why: &str| {
        (
            ThresholdKind::Tolerance,
            tol * best_value,
            format!(
                "relative tolerance {} % of the best value {}{why}",
                short(100.0 * tol),
                short(best_value)
            ),
        )
    };
    let Kind::Std(p) = &problem.kind else {
        return relative("");
    };
    let k = p.seeds.len();
    if k < 2 {
        return relative(" (one fit seed gives no standard error)");
    }
    let spread = spread.or_else(|| {
        let e = problem.evaluate(best, threads);
        e.std.map(|s| (s.rmse_sd, s.rmse_per_seed_mean))
    });
    let Some((rmse_sd, rmse_per_seed_mean)) = spread else {
        return relative(" (the best set's seeds could not be scored)");
    };
    let se = rmse_sd / (k as f64).sqrt();
    if !(se.is_finite() && se > 0.0) {
        return relative(" (the per-seed RMSEs have no spread)");
    }
    let words = format!(
        "standard error of the RMSE over the {k} fit seeds: per-seed RMSE s.d. {} m/s / √{k}",
        short(rmse_sd)
    );
    if p.objective.metric == StdMetric::Rmse && p.objective.from_car == 1 {
        return (ThresholdKind::StandardError, se, words);
    }
    let rel = se / rmse_per_seed_mean;
    if !rel.is_finite() {
        return relative(" (the per-seed RMSE has mean 0)");
    }
    (
        ThresholdKind::StandardError,
        rel * best_value,
        format!(
            "{words} = {} m/s, {} % of the mean per-seed RMSE {} m/s, times the best value {}",
            short(se),
            short(100.0 * rel),
            short(rmse_per_seed_mean),
            short(best_value)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(values: &[f64], objective: impl Fn(f64) -> f64, lo: f64, hi: f64) -> ParamProfile {
        ParamProfile {
            name: "x",
            values: values.to_vec(),
            objective: values.iter().map(|&v| objective(v)).collect(),
            mode: ProfileMode::Profile,
            lo,
            hi,
        }
    }

    #[test]
    fn a_parameter_without_effect_is_unidentified() {
        // f(x, y) = (y − 2)²: x does nothing, so its profile (y re-optimised) is 0 everywhere.
        let g = grid(0.0, 10.0, 15, false);
        let p = profile(&g, |_| 0.0, 0.0, 10.0);
        let r = identify(&p, 4.0, 0.0, 0.0 + 0.01);
        assert_eq!(r.verdict, Verdict::Unidentified);
        assert_eq!(r.interval, [0.0, 10.0]);
        assert_eq!(r.at_bound, Some(Bound::Both));
    }

    #[test]
    fn a_parabola_crosses_the_level_where_the_interpolation_says() {
        // f = (x − 5)², level 1: the exact crossings are 4 and 6; the grid (step 1) holds
        // 4 and 6, so linear interpolation gives them exactly.
        let g = grid(0.0, 10.0, 11, false);
        let p = profile(&g, |x| (x - 5.0).powi(2), 0.0, 10.0);
        let r = identify(&p, 5.0, 0.0, 1.0);
        assert_eq!(r.interval, [4.0, 6.0]);
        assert_eq!(r.verdict, Verdict::Determined);
        assert_eq!(r.at_bound, None);
        // Level 2: between 3 (f 4) and 4 (f 1): 4 − 1/3; between 6 and 7: 6 + 1/3.
        let r = identify(&p, 5.0, 0.0, 2.0);
        assert!((r.interval[0] - (4.0 - 1.0 / 3.0)).abs() < 1e-12, "{r:?}");
        assert!((r.interval[1] - (6.0 + 1.0 / 3.0)).abs() < 1e-12, "{r:?}");
        // Level 10: 5 ± ~3.17 → wider than half the range: weak.
        let r = identify(&p, 5.0, 0.0, 10.0);
        assert_eq!(r.verdict, Verdict::Weak, "{r:?}");
    }

    #[test]
    fn an_optimum_outside_the_bounds_is_at_bound() {
        // f = (x − 12)² on [0, 10]: the best is the upper bound.
        let g = grid(0.0, 10.0, 15, false);
        let p = profile(&g, |x| (x - 12.0).powi(2), 0.0, 10.0);
        let r = identify(&p, 10.0, 4.0, 4.0 + 1.0);
        assert_eq!(r.verdict, Verdict::AtBound);
        assert_eq!(r.at_bound, Some(Bound::Upper));
        assert_eq!(r.interval[1], 10.0);
        // f(x) = 5 at x = 12 − √5 ≈ 9.764, interpolated between 9.286 (f 7.37) and 10 (f 4).
        let (a, b) = (g[13], 10.0);
        let (fa, fb) = ((a - 12.0f64).powi(2), 4.0);
        let want = b + (5.0 - fb) / (fa - fb) * (a - b);
        assert!((r.interval[0] - want).abs() < 1e-12, "{r:?} {want}");
        // Best within 1 % of the range from the lower bound, interval clear of it.
        let p = profile(&g, |x| (x - 0.05).powi(2) * 100.0, 0.0, 10.0);
        let r = identify(&p, 0.05, 0.0, 0.1);
        assert_eq!(
            (r.verdict, r.at_bound),
            (Verdict::AtBound, Some(Bound::Lower))
        );
    }

    #[test]
    fn a_second_basin_within_the_level_widens_the_interval() {
        let g = grid(0.0, 10.0, 11, false);
        let f = |x: f64| ((x - 3.0).powi(2)).min((x - 8.0).powi(2) + 0.5);
        let p = profile(&g, f, 0.0, 10.0);
        let r = identify(&p, 3.0, 0.0, 1.0);
        // Left: x = 2 is on the level (f 1); right: 8 (f 0.5) to 9 (f 1.5) crosses at 8.5.
        assert_eq!(r.interval, [2.0, 8.5]);
        assert_eq!(r.verdict, Verdict::Weak);
    }

    #[test]
    fn integer_grids_are_rounded_without_repeats() {
        assert_eq!(grid(1.0, 4.0, 7, true), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(grid(0.0, 1.0, 3, false), [0.0, 0.5, 1.0]);
    }

    #[test]
    fn nelder_mead_alone_minimises_from_its_start_within_its_budget() {
        let f = |u: &[f64]| (u[0] - 0.3).powi(2) + 2.0 * (u[1] - 0.6).powi(2);
        let mut o = Optimizer::nelder_mead(&[0.5, 0.5], 0.1, 60);
        let first = o.ask();
        assert_eq!(first.len(), 3, "the start and one vertex per coordinate");
        assert_eq!(first[0], [0.5, 0.5]);
        let mut n = 0;
        let mut pts = first;
        while !pts.is_empty() {
            let v: Vec<f64> = pts.iter().map(|p| f(p)).collect();
            n += v.len();
            o.tell(&v);
            pts = o.ask();
        }
        assert!(n <= 60);
        let (x, v) = o.best().unwrap();
        assert!(v < 1e-4 && (x[0] - 0.3).abs() < 0.01, "{x:?} {v}");
        assert!(v <= f(&[0.5, 0.5]));
    }
}
