//! A panel's saved calibration result and parameter map (the `calib` of a saved panel), read
//! and checked like any input before the page shows them: the request behind each is checked
//! by the core as a new one would be ([`Calibration::new`], [`Sweep::new`]: free parameters,
//! bounds, budget, seeds, the cells limit), the counters are whole numbers inside their limits,
//! the status is one a finished search can have (a saved search is never running), and every
//! list has the length its request gives it. A refusal names the JSON path and the rule.
//!
//! The address bar holds the settings and summaries only: `history`, `traces` and a map's
//! `cells` may be left out (Save JSON keeps them); whatever is there is checked.

use super::saved_search::{SpaceParam, Status, MAX_SECONDS};
use super::{refuse, show, StateError};
use crate::budget::Limits;
use crate::calib::trajectory::{Loop, Sets, TrajectoryMetric};
use crate::calib::{
    Axis, Calibration, CalibrationRequest, FreeParam, Objective, PlatoonFileForm, Space,
    StdObjective, Sweep, SweepRequest,
};
use crate::models::{ModelSpec, ParamError};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// A panel's saved `calib`: the calibration result and the parameter map, each optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedCalib {
    /// The last calibration's result.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub result: Option<SavedResult>,
    /// The last parameter map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<SavedMap>,
}

/// A calibration result as the page saves it (www/calib.js `savedCalib`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedResult {
    /// The model id (the panel's).
    pub model: String,
    /// The request searched: every setting of the form.
    pub request: SavedRequest,
    /// The free parameters with their bounds, as the search used them.
    pub space: Vec<SpaceParam>,
    /// The convergence history, one point per generation (Save JSON; absent in a link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<Vec<HistoryIn>>,
    /// The best set's values after each generation (Save JSON; absent in a link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traces: Option<Traces>,
    /// The best set.
    pub best: BestIn,
    /// Std curve: the best set's scores on the fit seeds.
    #[serde(default, rename = "bestScore")]
    pub best_score: Option<Map<String, Value>>,
    /// Trajectories: the best set's errors on the fit window.
    #[serde(default, rename = "bestFit")]
    pub best_fit: Option<Map<String, Value>>,
    /// Trajectories: the core's report without its history.
    #[serde(default)]
    pub report: Option<ReportIn>,
    /// Std curve: the best set re-checked on fresh seeds.
    #[serde(default)]
    pub recheck: Option<RecheckIn>,
    /// Evaluations made.
    pub evaluations: f64,
    /// Evaluations asked for.
    pub budget: f64,
    /// Wall-clock seconds the search took.
    pub seconds: f64,
    /// How it ended.
    pub status: Status,
    /// The fit's identifiability: each free parameter's profile, interval and verdict.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<super::calib_profile::SavedProfile>,
}

/// A calibration request as saved: the core's [`CalibrationRequest`], the trajectory objective
/// naming its file instead of holding the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedRequest {
    /// The model, its fixed parameters and the start point of the free ones.
    pub spec: ModelSpec,
    /// The free parameters with their bounds.
    pub free: Vec<FreeParam>,
    /// What was minimised.
    pub objective: SavedObjective,
    /// Evaluations asked for.
    pub budget: usize,
    /// Seed of the search's own draws.
    pub seed: u64,
    /// Fresh seeds of the re-check (std curve).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recheck_seeds: Option<usize>,
    /// Differential evolution's population, when not the default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
}

/// The objective of a saved request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SavedObjective {
    /// The std-of-speed curve, as sent.
    StdCurve(StdObjective),
    /// Measured trajectories: the settings, and what names the file.
    Trajectory(SavedTrajectory),
}

/// A trajectory objective as saved: every setting, the file named (never held).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedTrajectory {
    /// What names the platoon file and how its columns were read.
    pub file: SavedFile,
    /// The error minimised.
    pub metric: TrajectoryMetric,
    /// Fit window [A, B], s; `None`: the whole record.
    #[serde(default)]
    pub fit_window: Option<(f64, f64)>,
    /// Held-out window, s.
    #[serde(default)]
    pub check_window: Option<(f64, f64)>,
    /// Open or closed loop.
    #[serde(rename = "loop")]
    pub loop_mode: Loop,
    /// Shared or per-follower sets.
    pub sets: Sets,
    /// Seeds per candidate.
    pub seeds: usize,
    /// The first seed.
    pub seed: u64,
}

/// The platoon file of a trajectory objective: its name, size and shape, and the columns'
/// roles as read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedFile {
    /// File name.
    pub name: String,
    /// Bytes, when known.
    #[serde(default)]
    pub size: Option<f64>,
    /// Samples of the record read.
    pub samples: f64,
    /// Cars of the record read.
    pub cars: f64,
    /// The columns read, in car order.
    pub columns: Vec<String>,
    /// The columns' roles and unit as the form gave them.
    #[serde(default)]
    pub form: Option<PlatoonFileForm>,
}

/// One generation of the convergence history (JSON writes a non-finite value as `null`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistoryIn {
    /// Evaluations so far.
    pub evaluations: f64,
    /// Best value so far.
    pub best: Option<f64>,
    /// The generation's smallest value.
    pub generation_min: Option<f64>,
    /// The generation's largest finite value.
    pub generation_max: Option<f64>,
    /// `global` or `polish`.
    pub phase: String,
}

/// The best set's values after each generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Traces {
    /// Evaluations after each generation.
    pub evaluations: Vec<f64>,
    /// Per free parameter, its best value after each generation.
    pub values: Vec<Vec<Option<f64>>>,
}

/// The best set: `[[name, value], …]` and the objective's value there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestIn {
    /// `(name, value)` of each free parameter.
    pub params: Vec<(String, f64)>,
    /// The objective's value.
    pub value: Option<f64>,
}

/// The re-check of the best set on fresh seeds, as the page keeps it (the core's
/// [`crate::calib::Recheck`]; a number the page could not compute is null). A lab saved before
/// the fields were named for what they are has `rmse_mean` (read as `rmse`) and `rmse_sd` (the
/// per-seed RMSE's s.d.).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecheckIn {
    /// Fresh seeds.
    pub seeds: f64,
    /// The first of them.
    pub first_seed: f64,
    /// RMSE of their mean curve, m/s.
    #[serde(alias = "rmse_mean")]
    pub rmse: Option<f64>,
    /// 95 % bootstrap interval of `rmse`, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rmse_ci95: Option<[Option<f64>; 2]>,
    /// RMSPE of their mean curve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rmspe: Option<f64>,
    /// Mean and s.d. over the seeds of each seed's own RMSE, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rmse_per_seed: Option<PerSeedIn>,
    /// An older lab's s.d. over seeds of the per-seed RMSE, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rmse_sd: Option<f64>,
    /// How the interval was found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<crate::calib::bootstrap::Method>,
    /// Collisions over the seeds.
    pub collisions: f64,
}

/// The per-seed RMSE's mean and s.d., as saved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerSeedIn {
    /// Mean, m/s.
    pub mean: Option<f64>,
    /// Sample s.d., m/s.
    pub sd: Option<f64>,
}

/// The trajectory report as saved (without its history).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportIn {
    /// Per follower: each follower's set and errors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub followers: Option<Vec<FollowerIn>>,
    /// The best set with its scores.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best: Option<Map<String, Value>>,
    /// The report's other fields (model, objective, evaluations, …), passed through.
    #[serde(flatten)]
    pub rest: Map<String, Value>,
}

/// One follower of a per-follower report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerIn {
    /// Its car number.
    pub car: f64,
    /// Its fitted parameters.
    pub params: std::collections::BTreeMap<String, f64>,
    /// Its errors on the fit window.
    #[serde(default)]
    pub fit: Option<Map<String, Value>>,
    /// Its errors on the check window.
    #[serde(default)]
    pub check: Option<Map<String, Value>>,
    /// The follower's other fields, passed through.
    #[serde(flatten)]
    pub rest: Map<String, Value>,
}

/// A parameter map as the page saves it (www/calib-map.js `savedMap`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedMap {
    /// The model id (the panel's).
    pub model: String,
    /// The map's request: every setting of the form.
    pub request: SweepRequest,
    /// The x axis' name and values (the core's, from the request).
    pub x: AxisIn,
    /// The y axis (`None` for a 1D sweep).
    #[serde(default)]
    pub y: Option<AxisIn>,
    /// Cells computed.
    pub done: f64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// How it ended.
    pub status: Status,
    /// The cells, row by row, x fastest (`null`: not computed); absent in a link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells: Option<Vec<Option<CellIn>>>,
    /// The best cell (lowest RMSE), the map's summary in a link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best: Option<CellIn>,
}

/// An axis' name and values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisIn {
    /// Parameter name.
    pub name: String,
    /// Its values.
    pub values: Vec<f64>,
}

/// One cell of a map (`null` for a measure that could not be computed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellIn {
    /// The x value.
    pub x: f64,
    /// The y value.
    #[serde(default)]
    pub y: Option<f64>,
    /// RMSE, m/s.
    pub rmse: Option<f64>,
    /// RMSPE.
    pub rmspe: Option<f64>,
    /// s.d. over seeds of the per-seed RMSE, m/s.
    pub rmse_sd: Option<f64>,
    /// Concavity q.
    #[serde(default)]
    pub q: Option<f64>,
    /// Its verdict.
    #[serde(default)]
    pub verdict: Option<String>,
    /// Collisions over the seeds.
    pub collisions: f64,
}

/// A whole number from `lo` to `hi`, or the refusal of `field` saying so.
fn whole(field: &str, what: &str, v: f64, lo: f64, hi: f64) -> Result<(), StateError> {
    if v.is_finite() && v.fract() == 0.0 && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(refuse(
            field,
            format!(
                "{} is not allowed: {what} is a whole number from {} to {}",
                show(v),
                show(lo),
                show(hi)
            ),
        ))
    }
}

fn seconds(v: f64) -> Result<(), StateError> {
    if v.is_finite() && (0.0..=MAX_SECONDS).contains(&v) {
        Ok(())
    } else {
        Err(refuse(
            "seconds",
            format!(
                "{} is not allowed: the time taken is 0 to {} s (a year)",
                show(v),
                show(MAX_SECONDS)
            ),
        ))
    }
}

fn model_is(field: &str, model: &str, panel: &ModelSpec) -> Result<(), StateError> {
    if model == panel.id() {
        Ok(())
    } else {
        Err(refuse(
            field,
            format!(
                "`{model}` is not this panel's model ({}): a saved result belongs to the panel's model",
                panel.id()
            ),
        ))
    }
}

/// A core refusal of the request as a state error under `request`.
fn request_error(e: ParamError) -> StateError {
    let field = if e.parameter.is_empty() {
        "request".to_string()
    } else {
        format!("request.{}", e.parameter)
    };
    refuse(field, e.message)
}

/// Checks a panel's saved `calib` against the panel's model `spec`; fields are named from
/// `calib`'s own fields (`result.best.params`).
pub fn check(c: &mut SavedCalib, spec: &ModelSpec, limits: &Limits) -> Result<(), StateError> {
    if let Some(r) = &c.result {
        check_result(r, spec, limits).map_err(|e| super::prefixed("result", e))?;
    }
    if let Some(m) = &mut c.map {
        check_map(m, spec, limits).map_err(|e| super::prefixed("map", e))?;
    }
    Ok(())
}

fn check_result(r: &SavedResult, spec: &ModelSpec, limits: &Limits) -> Result<(), StateError> {
    model_is("model", &r.model, spec)?;
    model_is("request.spec.model", r.request.spec.id(), spec)?;
    let q = &r.request;
    // The request as the core checks a new one (the trajectory's record is not saved: its
    // settings and the search's are checked without it).
    match &q.objective {
        SavedObjective::StdCurve(o) => {
            Calibration::new(CalibrationRequest {
                spec: q.spec.clone(),
                free: q.free.clone(),
                objective: Objective::StdCurve(o.clone()),
                budget: q.budget,
                seed: q.seed,
                recheck_seeds: q
                    .recheck_seeds
                    .unwrap_or(crate::calib::DEFAULT_RECHECK_SEEDS),
                population: q.population,
            })
            .map_err(request_error)?;
        }
        SavedObjective::Trajectory(t) => {
            q.spec.validate().map_err(request_error)?;
            Space::new(&q.spec, &q.free).map_err(request_error)?;
            whole(
                "request.budget",
                "the budget",
                q.budget as f64,
                1.0,
                limits.evaluations as f64,
            )?;
            whole(
                "request.objective.seeds",
                "the number of seeds",
                t.seeds as f64,
                1.0,
                limits.seeds as f64,
            )?;
            for (name, w) in [
                ("fit_window", t.fit_window),
                ("check_window", t.check_window),
            ] {
                if let Some((a, b)) = w {
                    if !(a.is_finite() && b.is_finite() && a < b) {
                        return Err(refuse(
                            format!("request.objective.{name}"),
                            format!(
                                "{}:{} is not a window: A:B in s with A < B",
                                show(a),
                                show(b)
                            ),
                        ));
                    }
                }
            }
            whole(
                "request.objective.file.samples",
                "the record's samples",
                t.file.samples,
                0.0,
                limits.samples as f64,
            )?;
            whole(
                "request.objective.file.cars",
                "the record's cars",
                t.file.cars,
                0.0,
                limits.cars as f64,
            )?;
        }
    }
    let budget = q.budget as f64;
    whole(
        "budget",
        "the budget",
        r.budget,
        1.0,
        limits.evaluations as f64,
    )?;
    if r.budget != budget {
        return Err(refuse(
            "budget",
            format!(
                "{} is not the request's budget ({})",
                show(r.budget),
                show(budget)
            ),
        ));
    }
    // Per follower, each follower's search has the whole budget.
    let followers = match &q.objective {
        SavedObjective::Trajectory(t) if t.sets == Sets::PerFollower => t.file.cars.max(1.0),
        _ => 1.0,
    };
    whole(
        "evaluations",
        "the evaluations made",
        r.evaluations,
        0.0,
        budget * followers,
    )?;
    seconds(r.seconds)?;
    if let Some(p) = &r.profile {
        super::calib_profile::check(p, &r.space, followers, limits)
            .map_err(|e| super::prefixed("profile", e))?;
    }
    // The space: the request's free parameters, in order, with finite bounds lo ≤ hi.
    if r.space.len() != q.free.len() {
        return Err(refuse(
            "space",
            format!(
                "{} parameters; the request frees {}",
                r.space.len(),
                q.free.len()
            ),
        ));
    }
    for (i, (s, f)) in r.space.iter().zip(&q.free).enumerate() {
        if s.name != f.name {
            return Err(refuse(
                format!("space[{i}].name"),
                format!(
                    "`{}` is not the request's free parameter `{}`",
                    s.name, f.name
                ),
            ));
        }
        if !(s.lo.is_finite() && s.hi.is_finite() && s.lo <= s.hi) {
            return Err(refuse(
                format!("space[{i}]"),
                format!(
                    "bounds {}:{} are not finite with lo ≤ hi",
                    show(s.lo),
                    show(s.hi)
                ),
            ));
        }
    }
    for (i, (name, v)) in r.best.params.iter().enumerate() {
        if !r.space.iter().any(|s| &s.name == name) {
            return Err(refuse(
                format!("best.params[{i}]"),
                format!("`{name}` is not a free parameter of the request"),
            ));
        }
        spec.get(name).filter(|_| v.is_finite()).ok_or_else(|| {
            refuse(
                format!("best.params[{i}]"),
                format!("{} is not a value of {name}", show(*v)),
            )
        })?;
    }
    if let Some(h) = &r.history {
        for (i, p) in h.iter().enumerate() {
            whole(
                &format!("history[{i}].evaluations"),
                "the evaluations made",
                p.evaluations,
                0.0,
                budget * followers,
            )?;
        }
    }
    if let Some(t) = &r.traces {
        if t.values.len() != r.space.len() {
            return Err(refuse(
                "traces.values",
                format!(
                    "{} traces for {} free parameters",
                    t.values.len(),
                    r.space.len()
                ),
            ));
        }
        for (k, v) in t.values.iter().enumerate() {
            if v.len() != t.evaluations.len() {
                return Err(refuse(
                    format!("traces.values[{k}]"),
                    format!("{} values for {} generations", v.len(), t.evaluations.len()),
                ));
            }
        }
    }
    if let Some(rc) = &r.recheck {
        whole(
            "recheck.seeds",
            "the number of seeds",
            rc.seeds,
            1.0,
            limits.seeds as f64,
        )?;
        if let Some(m) = &rc.interval {
            crate::calib::bootstrap::check_resamples("recheck.interval.resamples", m.resamples)
                .map_err(|e| refuse(&e.parameter, e.message))?;
        }
        whole(
            "recheck.collisions",
            "the collisions",
            rc.collisions,
            0.0,
            f64::MAX,
        )?;
    }
    Ok(())
}

fn check_map(m: &mut SavedMap, spec: &ModelSpec, _limits: &Limits) -> Result<(), StateError> {
    model_is("model", &m.model, spec)?;
    model_is("request.spec.model", m.request.spec.id(), spec)?;
    // The grid as the core checks a new map: axes inside the parameters' ranges, the cells
    // limit, seeds and the work of running it.
    let sweep = Sweep::new(m.request.clone()).map_err(|mut e| {
        // An axis' refusal names its parameter; the saved field is the axis.
        if e.parameter == m.request.x.name {
            e.parameter = "x".into();
        } else if m.request.y.as_ref().is_some_and(|y| y.name == e.parameter) {
            e.parameter = "y".into();
        }
        request_error(e)
    })?;
    let nx = sweep.xs.len();
    let ny = sweep.ys.as_ref().map_or(1, Vec::len);
    let axis = |field: &str, saved: Option<&AxisIn>, req: Option<&Axis>| match (saved, req) {
        (Some(a), Some(r)) if a.name == r.name && a.values.len() == r.n => Ok(()),
        (None, None) => Ok(()),
        _ => Err(refuse(
            field,
            "is not the request's axis (its name and number of values)",
        )),
    };
    axis("x", Some(&m.x), Some(&m.request.x))?;
    axis("y", m.y.as_ref(), m.request.y.as_ref())?;
    // The values are the core's own (what the plot and a re-run use).
    m.x.values = sweep.xs.clone();
    if let (Some(y), Some(ys)) = (&mut m.y, &sweep.ys) {
        y.values = ys.clone();
    }
    let cells = (nx * ny) as f64;
    whole("done", "the cells computed", m.done, 0.0, cells)?;
    seconds(m.seconds)?;
    if let Some(c) = &m.cells {
        if c.len() != nx * ny {
            return Err(refuse(
                "cells",
                format!(
                    "{} cells; the request's grid has {nx} × {ny} = {}",
                    c.len(),
                    nx * ny
                ),
            ));
        }
        let computed = c.iter().filter(|x| x.is_some()).count() as f64;
        if computed != m.done {
            return Err(refuse(
                "done",
                format!(
                    "{} cells done; the saved cells hold {}",
                    show(m.done),
                    show(computed)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "calib_tests.rs"]
mod tests;
