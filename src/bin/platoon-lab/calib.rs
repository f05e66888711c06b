//! `calibrate` and `sweep`: the command-line front end of `platoon_lab::calib`. Flags build the
//! same request JSON the page and Python send.

use crate::args::{model_spec, CliError, Outcome};
use crate::progress::Progress;
use clap::Args;
use platoon_lab::budget::{Limits, Plain};
use platoon_lab::calib::profile::{
    self, Bound, Identifiability, ProfileMode, ProfileOptions, ProfiledReport, Profiler, Verdict,
};
use platoon_lab::calib::{
    self, Axis, Calibration, CalibrationRequest, FreeParam, Loop, Objective, PlatoonFileOptions,
    Sets, StdMetric, StdObjective, Sweep, SweepRequest, TrajectoryMetric, TrajectoryObjective,
};
use platoon_lab::experiment::{SpeedColumns, SpeedUnit};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{Scenario, Threads};
use serde_json::json;
use std::io::Write;
use std::time::Instant;

/// Fit a model's parameters to a std curve or to measured trajectories.
#[derive(Args)]
pub struct CalibrateArgs {
    /// Model id.
    #[arg(long)]
    model: String,
    /// Std-curve objective: `paper` (the paper's merged fit) or a `car,std` CSV file.
    #[arg(long)]
    reference: Option<String>,
    /// Trajectory objective: a platoon CSV (time, one speed column per car leader first, gaps).
    #[arg(long)]
    platoon: Option<String>,
    /// Trajectories: the time column's name (s).
    #[arg(long = "time-col")]
    time_col: Option<String>,
    /// Speed columns, leader first: a comma-separated list or a glob.
    #[arg(long = "speed-cols")]
    speed_cols: Option<String>,
    /// Gap columns (m, bumper to bumper), one per follower: a list or a glob.
    #[arg(long = "gap-cols")]
    gap_cols: Option<String>,
    /// Position columns (m), one per car, when there are no gap columns.
    #[arg(long = "position-cols")]
    position_cols: Option<String>,
    /// Unit of the speed columns: m/s, km/h, mph or ft/s.
    #[arg(long, default_value = "m/s")]
    unit: String,
    /// Fit window A:B, s (default: the whole record).
    #[arg(long = "fit-window")]
    fit_window: Option<String>,
    /// Held-out check window A:B, s.
    #[arg(long = "check-window")]
    check_window: Option<String>,
    /// Followers follow the measured (open) or the simulated (closed) car ahead.
    #[arg(long = "loop", default_value = "open")]
    loop_mode: String,
    /// Trajectories: one parameter set shared by the followers, or one per follower (each its
    /// own search with the whole --budget, first follower first).
    #[arg(long)]
    sets: Option<String>,
    /// rmse, rmspe (std curve); gap-rmse, gap-rmspe, speed-rmse, theil-u (trajectories).
    #[arg(long)]
    objective: Option<String>,
    /// Std curve scored from car 1 (Table 1) or car 2 (without the leader).
    #[arg(long = "from-car", default_value_t = 1)]
    from_car: usize,
    /// Free parameters: NAME[=LO:HI][,NAME[=LO:HI]...] (bounds default to the allowed range).
    #[arg(long)]
    free: String,
    /// Fixed parameter values, NAME=VALUE (repeatable); also the free ones' start point.
    #[arg(long = "set")]
    set: Vec<String>,
    /// K, the common seeds of every candidate.
    #[arg(long, default_value_t = 10)]
    seeds: usize,
    /// Objective evaluations in all.
    #[arg(long, default_value_t = 400)]
    budget: usize,
    /// First seed of the runs and seed of the search.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Fresh seeds of the re-check (std curve).
    #[arg(long = "recheck-seeds", default_value_t = calib::DEFAULT_RECHECK_SEEDS)]
    recheck_seeds: usize,
    /// Threads: 0 = every core, or 1 up to the machine's count (more are refused).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Profile each free parameter at N values across its bounds (0 = off).
    #[arg(long, value_name = "N", default_value_t = profile::DEFAULT_POINTS)]
    profile: usize,
    /// profile (others re-optimised) or slice (others at the best).
    #[arg(long = "profile-mode", value_name = "MODE", default_value = "profile")]
    profile_mode: String,
    /// Evaluations per profile point (default 1 + 5 per other parameter).
    #[arg(long = "profile-budget", value_name = "N")]
    profile_budget: Option<usize>,
    /// Profile threshold of trajectory fits, relative to the best.
    #[arg(long, value_name = "FRACTION", default_value_t = profile::DEFAULT_TOLERANCE)]
    tolerance: f64,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A 1D or 2D map of the std-curve scores over model parameters.
#[derive(Args)]
pub struct SweepArgs {
    /// Model id.
    #[arg(long)]
    model: String,
    /// NAME=LO:HI:N, N values from LO to HI inclusive.
    #[arg(long)]
    x: String,
    /// A second axis, NAME=LO:HI:N, for a 2D map.
    #[arg(long)]
    y: Option<String>,
    #[arg(long, default_value_t = 10)]
    seeds: usize,
    /// First seed (seeds S, S+1, ..., as `std --seed`).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// `paper` or a `car,std` CSV file.
    #[arg(long, default_value = "paper")]
    reference: String,
    /// Fixed parameter values, NAME=VALUE (repeatable).
    #[arg(long = "set")]
    set: Vec<String>,
    /// Threads: 0 = every core, or 1 up to the machine's count (more are refused).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Write the cells as CSV.
    #[arg(long)]
    out: Option<String>,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

fn columns(list: &str) -> SpeedColumns {
    SpeedColumns::parse(list)
}

fn window(option: &str, w: &Option<String>) -> Result<Option<(f64, f64)>, CliError> {
    match w {
        Some(w) => Ok(Some(calib::platoon_record::parse_window_option(option, w)?)),
        None => Ok(None),
    }
}

/// The request the flags describe (the JSON the page and Python send).
fn calibrate_request(a: &CalibrateArgs) -> Result<CalibrationRequest, CliError> {
    let spec = model_spec(&a.model, &a.set)?;
    let objective = match (&a.reference, &a.platoon) {
        (Some(_), Some(_)) => {
            return Err(CliError(
                "--reference (std curve) and --platoon (trajectories) are two objectives: give one"
                    .into(),
            ))
        }
        (None, None) => {
            return Err(CliError(
                "give --reference paper|FILE.csv (std curve) or --platoon FILE (trajectories)"
                    .into(),
            ))
        }
        (Some(r), None) => {
            if let Some(s) = &a.sets {
                return Err(CliError(format!(
                    "--sets {s}: one set per follower belongs to the trajectory objective (--platoon), not to a std curve (--reference)"
                )));
            }
            let metric = match a.objective.as_deref().unwrap_or("rmse") {
                "rmse" => StdMetric::Rmse,
                "rmspe" => StdMetric::Rmspe,
                o => {
                    return Err(CliError(format!(
                        "--objective {o}: a std-curve objective is rmse or rmspe"
                    )))
                }
            };
            Objective::StdCurve(StdObjective {
                reference: calib::reference_file(r, &Limits::current())?,
                metric,
                from_car: a.from_car,
                seeds: a.seeds,
                seed: a.seed,
                scenario: Scenario {
                    trajectory_interval: 0.0,
                    ..Scenario::default()
                },
            })
        }
        (None, Some(path)) => {
            let metric = match a.objective.as_deref().unwrap_or("gap-rmse") {
                "gap-rmse" => TrajectoryMetric::GapRmse,
                "gap-rmspe" => TrajectoryMetric::GapRmspe,
                "speed-rmse" => TrajectoryMetric::SpeedRmse,
                "theil-u" => TrajectoryMetric::TheilU,
                o => {
                    return Err(CliError(format!(
                        "--objective {o}: a trajectory objective is gap-rmse, gap-rmspe, speed-rmse or theil-u"
                    )))
                }
            };
            let need = |v: &Option<String>, flag: &str| {
                v.clone()
                    .ok_or_else(|| CliError(format!("--platoon needs {flag}")))
            };
            let unit = SpeedUnit::parse(&a.unit).ok_or_else(|| {
                CliError(format!("--unit {}: use m/s, km/h, mph or ft/s", a.unit))
            })?;
            let loop_mode = match a.loop_mode.as_str() {
                "open" => Loop::Open,
                "closed" => Loop::Closed,
                o => return Err(CliError(format!("--loop {o}: open or closed"))),
            };
            let sets = match a.sets.as_deref().unwrap_or("shared") {
                "shared" => Sets::Shared,
                "per-follower" => Sets::PerFollower,
                o => return Err(CliError(format!("--sets {o}: shared or per-follower"))),
            };
            let record = calib::platoon_file(
                std::path::Path::new(path),
                PlatoonFileOptions {
                    file_name: String::new(),
                    time_column: need(&a.time_col, "--time-col")?,
                    speed_columns: columns(&need(&a.speed_cols, "--speed-cols")?),
                    gap_columns: a.gap_cols.as_deref().map(columns),
                    position_columns: a.position_cols.as_deref().map(columns),
                    unit,
                },
                &Limits::current(),
            )?;
            Objective::Trajectory(TrajectoryObjective {
                record,
                metric,
                fit_window: window("--fit-window", &a.fit_window)?,
                check_window: window("--check-window", &a.check_window)?,
                loop_mode,
                sets,
                seeds: a.seeds,
                seed: a.seed,
            })
        }
    };
    Ok(CalibrationRequest {
        spec,
        free: FreeParam::parse_list(&a.free)?,
        objective,
        budget: a.budget,
        seed: a.seed,
        recheck_seeds: a.recheck_seeds,
        population: None,
    })
}

/// The profile options the flags describe.
fn profile_options(a: &CalibrateArgs) -> Result<ProfileOptions, CliError> {
    let mode = ProfileMode::parse(&a.profile_mode).ok_or_else(|| {
        CliError(format!(
            "--profile-mode {}: profile or slice",
            a.profile_mode
        ))
    })?;
    Ok(ProfileOptions {
        points: a.profile,
        mode,
        tolerance: a.tolerance,
        budget: a.profile_budget,
    })
}

/// A core refusal of the profile options, named by the flag that set it.
fn profile_refusal(a: &CalibrateArgs, e: platoon_lab::models::ParamError) -> CliError {
    let flag = match e.parameter.as_str() {
        "profile" => format!("--profile {}", a.profile),
        "tolerance" => format!("--tolerance {}", a.tolerance),
        "profile_budget" => format!(
            "--profile-budget {}",
            a.profile_budget.map_or(String::new(), |b| b.to_string())
        ),
        _ => return CliError(e.to_string()),
    };
    CliError(format!("{flag}: {}", e.message))
}

pub fn calibrate(a: &CalibrateArgs) -> Outcome {
    let request = calibrate_request(a)?;
    let options = profile_options(a)?;
    let threads = Threads::new(a.threads)?;
    let mut c = Calibration::new(request)?;
    // The profiles' work is bounded before the calibration runs: a refusal costs nothing.
    Profiler::check(&c, &options).map_err(|e| profile_refusal(a, e))?;
    let t0 = Instant::now();
    let mut err = std::io::stderr().lock();
    while c.step(threads) > 0 {
        if !a.json {
            if let Some(h) = c.history().last() {
                let who = c
                    .follower()
                    .map_or(String::new(), |(k, n)| format!(", follower {k} of {n}"));
                let _ = write!(
                    err,
                    "\r{:>6}/{} evaluations{who}, best {:.5} ({})   ",
                    h.evaluations,
                    a.budget * c.follower().map_or(1, |f| f.1),
                    h.best,
                    h.phase
                );
            }
        }
    }
    if !a.json {
        let _ = writeln!(err);
    }
    drop(err);
    let mut report = c
        .report(threads)
        .ok_or_else(|| CliError("no candidate was evaluated".into()))?;
    report.seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let profile = match Profiler::new(&c, &options, threads).map_err(|e| profile_refusal(a, e))? {
        None => None,
        Some(mut p) => {
            let mut progress = Progress::new("profile", "evaluations");
            while p.step(threads) > 0 {
                let (done, total) = p.progress();
                progress.tick(done as u64, total as u64);
            }
            let (done, total) = p.progress();
            progress.done(done as u64, total as u64);
            Some(p.report())
        }
    };
    let profile_seconds = t1.elapsed().as_secs_f64();
    let spec = model_spec(&a.model, &a.set)?;
    let mut text = format!(
        "{} {}: best {:.5} after {} evaluations in {:.2} s\n",
        report.model, report.objective, report.best.value, report.evaluations, report.seconds
    );
    for (n, v) in &report.best.params {
        text += &format!("  {n} = {v}\n");
    }
    if let (Some(r), Some(p)) = (report.best.rmse, report.best.rmspe) {
        text += &format!("fit seeds: RMSE {r:.4} m/s, RMSPE {p:.4}\n");
    }
    if let Some(r) = &report.recheck {
        let last = r.first_seed + (r.seeds as u64 - 1);
        text += &format!(
            "re-check on {} fresh seeds ({}..={last}): the seed-mean curve's RMSE {:.4} m/s \
             (95 % bootstrap interval {:.4} to {:.4}), RMSPE {:.4}; each seed's own RMSE: \
             mean {:.4}, s.d. {:.4} m/s; collisions {}\n",
            r.seeds,
            r.first_seed,
            r.rmse,
            r.rmse_ci95[0],
            r.rmse_ci95[1],
            r.rmspe,
            r.rmse_per_seed.mean,
            r.rmse_per_seed.sd,
            r.collisions
        );
    }
    let windows = |text: &mut String, fit: &Option<_>, check: &Option<_>, indent: &str| {
        for (name, e) in [("fit", fit), ("check", check)] {
            let e: &Option<calib::TrajectoryErrors> = e;
            if let Some(e) = e {
                *text += &format!(
                    "{indent}{name} window: gap RMSE {:.4} m, speed RMSE {:.4} m/s, gap RMSPE {:.4}, Theil U {:.4}\n",
                    e.gap_rmse, e.speed_rmse, e.gap_rmspe, e.theil_u
                );
            }
        }
    };
    let follower_profiles = profile.as_ref().and_then(|p| p.follower_profiles.as_ref());
    for f in report.followers.iter().flatten() {
        text += &format!(
            "follower {} (car {}), {} evaluations:\n",
            f.follower, f.car, f.evaluations
        );
        for (n, v) in &f.params {
            text += &format!("  {n} = {v}\n");
        }
        windows(&mut text, &f.fit, &f.check, "  ");
        if let Some(fp) =
            follower_profiles.and_then(|l| l.iter().find(|p| p.follower == f.follower))
        {
            text += &identifiability_text(&fp.identifiability, "  ", &spec);
        }
    }
    if report.followers.is_some() {
        text += "whole platoon, each follower with its own set:\n";
    }
    windows(&mut text, &report.best.fit, &report.best.check, "");
    if let Some(p) = &profile {
        text += &format!(
            "profiles: {} evaluations in {profile_seconds:.2} s, {}\n",
            p.profile_evaluations,
            if p.profile_budget > 1 {
                format!(
                    "each point's other parameters re-optimised by Nelder–Mead from the best set ({} evaluations per point)",
                    p.profile_budget
                )
            } else {
                "each point a slice through the best set".to_string()
            }
        );
        if let Some(s) = &p.shared {
            text += &identifiability_text(s, "", &spec);
        }
    }
    let value = serde_json::to_value(ProfiledReport { report, profile })?;
    Ok((value, text.trim_end().to_string()))
}

/// A number as the identifiability lines print it: 4 significant digits.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// One line per parameter: its interval and verdict, and for `at bound` what to do.
fn identifiability_text(s: &Identifiability, indent: &str, spec: &ModelSpec) -> String {
    let t = &s.threshold;
    let mut text = format!(
        "{indent}identifiability (threshold {}: {}; level {}):\n",
        sig(t.value),
        t.what,
        sig(t.level)
    );
    if s.best_improved {
        text += &format!(
            "{indent}  the profiles found {} below the best {}: the search had not converged (a larger --budget)\n",
            sig(t.lowest),
            sig(t.best)
        );
    }
    for (id, p) in s.identifiability.iter().zip(&s.profile) {
        let mut line = format!(
            "{indent}  {} = {}: interval {} to {} of bounds {}:{}, {}",
            id.name,
            sig(id.best),
            sig(id.interval[0]),
            sig(id.interval[1]),
            sig(p.lo),
            sig(p.hi),
            id.verdict.name()
        );
        match (id.verdict, id.at_bound) {
            (Verdict::AtBound, Some(b)) => {
                let info = spec.param_info().iter().find(|i| i.name == id.name);
                // A bound that is the allowed limit cannot be widened.
                let (low, high) = (
                    info.is_none_or(|i| p.lo > i.min),
                    info.is_none_or(|i| p.hi < i.max),
                );
                let widen = match b {
                    Bound::Lower if low => Some(format!("the lower bound below {}", sig(p.lo))),
                    Bound::Upper if high => Some(format!("the upper bound past {}", sig(p.hi))),
                    Bound::Both if low || high => Some("the bounds".to_string()),
                    _ => None,
                };
                let side = match b {
                    Bound::Lower => "lower",
                    Bound::Upper => "upper",
                    Bound::Both => "both",
                };
                line += &match widen {
                    Some(w) => format!(
                        " ({side}): widen {w} (--free {}=LO:HI) or fix it (--set {}=VALUE)",
                        id.name, id.name
                    ),
                    None => format!(
                        " ({side}, the allowed limit): fix it (--set {}=VALUE) or fit data that moves it off the bound",
                        id.name
                    ),
                };
            }
            (Verdict::Unidentified, _) => {
                line += &format!(
                    ": the objective stays within the threshold over the whole range; fix it (--set {}=VALUE) or fit data that excites it",
                    id.name
                );
            }
            _ => {}
        }
        text += &line;
        text += "\n";
    }
    text
}

pub fn sweep(a: &SweepArgs) -> Outcome {
    let request = SweepRequest {
        spec: model_spec(&a.model, &a.set)?,
        x: Axis::parse(&a.x)?,
        y: a.y.as_deref().map(Axis::parse).transpose()?,
        seeds: a.seeds,
        seed: a.seed,
        reference: calib::reference_file(&a.reference, &Limits::current())?,
        scenario: Scenario {
            trajectory_interval: 0.0,
            ..Scenario::default()
        },
    };
    let sweep = Sweep::new(request)?;
    let t0 = Instant::now();
    let mut p = Progress::new("sweep", "cells");
    let r = sweep.run_reporting(Threads::new(a.threads)?, &mut |done, n| {
        p.tick(done as u64, n as u64)
    })?;
    p.done(r.cells.len() as u64, r.cells.len() as u64);
    let seconds = t0.elapsed().as_secs_f64();
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| Plain(v).to_string());
    let verdict = |c: &calib::Cell| {
        c.verdict
            .map_or(String::new(), |v| format!("{v:?}").to_lowercase())
    };
    let mut csv = format!(
        "{},{},rmse,rmspe,rmse_sd,q,verdict,collisions\n",
        r.x.name,
        r.y.as_ref().map_or("y", |y| y.name.as_str())
    );
    for c in &r.cells {
        csv += &format!(
            "{},{},{},{},{},{},{},{}\n",
            Plain(c.x),
            opt(c.y),
            Plain(c.rmse),
            Plain(c.rmspe),
            Plain(c.rmse_sd),
            opt(c.q),
            verdict(c),
            c.collisions
        );
    }
    if let Some(path) = &a.out {
        std::fs::write(path, &csv).map_err(|e| CliError(format!("{path}: {e}")))?;
    }
    let cells: Vec<serde_json::Value> = r
        .cells
        .iter()
        .map(|c| {
            json!({"x": c.x, "y": c.y, "rmse": c.rmse, "rmspe": c.rmspe, "rmse_sd": c.rmse_sd,
                   "q": c.q, "verdict": c.verdict, "collisions": c.collisions})
        })
        .collect();
    let value = json!({
        "model": r.model,
        "x": r.x,
        "y": r.y,
        "seeds": r.seeds,
        "seconds": seconds,
        "cells": cells,
    });
    let mut text = format!(
        "{} map, {} cells × {} seeds in {seconds:.2} s\n",
        r.model,
        r.cells.len(),
        r.seeds.len()
    );
    text += &csv;
    if let Some(path) = &a.out {
        text += &format!("cells written to {path}");
    }
    Ok((value, text.trim_end().to_string()))
}
