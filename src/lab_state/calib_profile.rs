//! A saved calibration's identifiability (`result.profile`; www/calib-profile.js):
//! the profile options, how the profiling ended, and the core's report
//! ([`crate::calib::profile::ProfileReport`] with the page's advice), typed and checked before
//! the page shows it: the options as the core checks them, the counters whole numbers inside
//! the evaluations limit, one search per set (per follower at most the record's followers),
//! every search's verdicts and profiles the result's free parameters in order, each profile
//! inside its parameter's bounds with at most the points asked for. A refusal names the JSON
//! path (`result.profile.report.identifiability[1].name`) and the rule.
//!
//! A link may leave each search's `profile` (the points) out; Save JSON keeps them.

use super::saved_search::{SpaceParam, Status, MAX_SECONDS};
use super::{refuse, show, StateError};
use crate::budget::Limits;
use crate::calib::profile::{ProfileMode, ProfileOptions};
use serde::{Deserialize, Serialize};

/// Longest advice text kept, characters.
pub const MAX_ADVICE_CHARS: usize = 500;

/// A result's profile as the page saves it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedProfile {
    /// The options profiled with (`{points, mode}`; the core's defaults for the rest).
    pub options: ProfileOptions,
    /// How the profiling ended (Cancel keeps the points finished).
    pub status: Status,
    /// The core's report of the points finished.
    pub report: SavedProfileReport,
    /// Wall-clock seconds the profiling took.
    pub seconds: f64,
}

/// The core's profile report as saved: one search (`threshold`, `identifiability`, `profile`,
/// `best_improved`) or `follower_profiles`, with the page's `advice`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedProfileReport {
    /// Evaluations per point.
    pub profile_budget: f64,
    /// Evaluations made.
    pub profile_evaluations: f64,
    /// The most the profiles could take.
    pub evaluations_total: f64,
    /// One set: its threshold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<ThresholdIn>,
    /// One set: each free parameter's interval and verdict.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identifiability: Option<Vec<ParamIdIn>>,
    /// One set: each free parameter's profile (absent in a link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<Vec<ProfileIn>>,
    /// One set: a profile point below the best by more than the threshold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_improved: Option<bool>,
    /// Per follower: each follower's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub follower_profiles: Option<Vec<FollowerProfileIn>>,
    /// Per search, per parameter: what to do (the core's words), or null.
    #[serde(default)]
    pub advice: Vec<Vec<Option<String>>>,
}

/// One follower's profiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowerProfileIn {
    /// 1 = the first follower.
    pub follower: f64,
    /// Its car number.
    pub car: f64,
    /// Its threshold.
    pub threshold: ThresholdIn,
    /// Its verdicts.
    pub identifiability: Vec<ParamIdIn>,
    /// Its profiles (absent in a link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<Vec<ProfileIn>>,
    /// A point below the best by more than the threshold.
    pub best_improved: bool,
}

/// Where the threshold comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThresholdKindIn {
    /// The RMSE's standard error over the fit seeds.
    StandardError,
    /// A relative tolerance of the best value.
    Tolerance,
}

/// A search's threshold (JSON writes a non-finite number as null).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdIn {
    /// Where Δ comes from.
    pub kind: ThresholdKindIn,
    /// Δ.
    pub value: Option<f64>,
    /// The best objective value.
    pub best: Option<f64>,
    /// The lowest value seen.
    pub lowest: Option<f64>,
    /// best + Δ.
    pub level: Option<f64>,
    /// Δ in words.
    pub what: String,
}

/// A verdict as JSON spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum VerdictIn {
    /// Interval at most half the range, clear of both bounds.
    #[serde(rename = "determined")]
    Determined,
    /// Interval wider than half the range.
    #[serde(rename = "weak")]
    Weak,
    /// Flat over the range.
    #[serde(rename = "unidentified")]
    Unidentified,
    /// At a bound.
    #[serde(rename = "at bound")]
    AtBound,
}

/// Which bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundIn {
    /// The lower bound.
    Lower,
    /// The upper bound.
    Upper,
    /// Both.
    Both,
}

/// One parameter's interval and verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamIdIn {
    /// Parameter name.
    pub name: String,
    /// Its best value.
    pub best: f64,
    /// The interval within the threshold.
    pub interval: [f64; 2],
    /// The verdict.
    pub verdict: VerdictIn,
    /// The bound(s) it is at.
    #[serde(default)]
    pub at_bound: Option<BoundIn>,
}

/// One parameter's profile (an unscored point's objective is null).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileIn {
    /// Parameter name.
    pub name: String,
    /// Its values, increasing.
    pub values: Vec<f64>,
    /// The objective at each.
    pub objective: Vec<Option<f64>>,
    /// Profile or slice.
    pub mode: ProfileMode,
    /// The search's lower bound.
    pub lo: f64,
    /// Its upper bound.
    pub hi: f64,
}

/// A search of a saved report: its JSON path, verdicts and profiles (absent in a link).
type Search<'a> = (String, &'a [ParamIdIn], Option<&'a [ProfileIn]>);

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

/// Checks a saved profile of a result whose free parameters are `space`, with at most
/// `searches` searches (1, or the record's followers); fields named from the profile's own.
pub fn check(
    p: &SavedProfile,
    space: &[SpaceParam],
    searches: f64,
    limits: &Limits,
) -> Result<(), StateError> {
    let max = limits.evaluations as f64;
    let o = &p.options;
    whole(
        "options.points",
        "the profile points",
        o.points as f64,
        2.0,
        max,
    )?;
    if !(o.tolerance.is_finite() && o.tolerance > 0.0) {
        return Err(refuse(
            "options.tolerance",
            format!("{} is not a fraction above 0", show(o.tolerance)),
        ));
    }
    if let Some(b) = o.budget {
        whole(
            "options.budget",
            "the evaluations per point",
            b as f64,
            1.0,
            max,
        )?;
    }
    if !(p.seconds.is_finite() && (0.0..=MAX_SECONDS).contains(&p.seconds)) {
        return Err(refuse(
            "seconds",
            format!(
                "{} is not allowed: the time taken is 0 to {} s (a year)",
                show(p.seconds),
                show(MAX_SECONDS)
            ),
        ));
    }
    let r = &p.report;
    whole(
        "report.profile_budget",
        "the evaluations per point",
        r.profile_budget,
        1.0,
        max,
    )?;
    whole(
        "report.evaluations_total",
        "the profiles' evaluations",
        r.evaluations_total,
        0.0,
        max,
    )?;
    whole(
        "report.profile_evaluations",
        "the evaluations made",
        r.profile_evaluations,
        0.0,
        r.evaluations_total,
    )?;
    let mut each: Vec<Search<'_>> = Vec::new();
    match (&r.identifiability, &r.follower_profiles) {
        (Some(ids), None) => {
            if r.threshold.is_none() {
                return Err(refuse(
                    "report.threshold",
                    "missing: a profiled set has one",
                ));
            }
            each.push(("report".into(), ids, r.profile.as_deref()));
        }
        (None, Some(list)) => {
            if list.is_empty() || list.len() as f64 > searches {
                return Err(refuse(
                    "report.follower_profiles",
                    format!(
                        "{} followers; the calibration has {}",
                        list.len(),
                        show(searches)
                    ),
                ));
            }
            for (k, f) in list.iter().enumerate() {
                let at = format!("report.follower_profiles[{k}]");
                whole(
                    &format!("{at}.follower"),
                    "the follower",
                    f.follower,
                    (k + 1) as f64,
                    (k + 1) as f64,
                )?;
                each.push((at, &f.identifiability, f.profile.as_deref()));
            }
        }
        _ => {
            return Err(refuse(
                "report",
                "holds one set's identifiability or follower_profiles, exactly one of them",
            ))
        }
    }
    if r.advice.len() != each.len() {
        return Err(refuse(
            "report.advice",
            format!("{} lists for {} searches", r.advice.len(), each.len()),
        ));
    }
    for (k, a) in r.advice.iter().enumerate() {
        if a.len() != space.len() {
            return Err(refuse(
                format!("report.advice[{k}]"),
                format!("{} entries for {} free parameters", a.len(), space.len()),
            ));
        }
        if let Some(i) = a.iter().position(|t| {
            t.as_ref()
                .is_some_and(|t| t.chars().count() > MAX_ADVICE_CHARS)
        }) {
            return Err(refuse(
                format!("report.advice[{k}][{i}]"),
                format!("longer than {MAX_ADVICE_CHARS} characters"),
            ));
        }
    }
    for (at, ids, profiles) in each {
        check_search(&at, ids, profiles, space, o.points)?;
    }
    Ok(())
}

fn check_search(
    at: &str,
    ids: &[ParamIdIn],
    profiles: Option<&[ProfileIn]>,
    space: &[SpaceParam],
    points: usize,
) -> Result<(), StateError> {
    let names = |field: &str, got: Vec<&str>| -> Result<(), StateError> {
        if got.len() != space.len() {
            return Err(refuse(
                format!("{at}.{field}"),
                format!("{} parameters; the result frees {}", got.len(), space.len()),
            ));
        }
        for (i, (g, s)) in got.iter().zip(space).enumerate() {
            if *g != s.name {
                return Err(refuse(
                    format!("{at}.{field}[{i}].name"),
                    format!("`{g}` is not the free parameter `{}`", s.name),
                ));
            }
        }
        Ok(())
    };
    names(
        "identifiability",
        ids.iter().map(|q| q.name.as_str()).collect(),
    )?;
    for (i, q) in ids.iter().enumerate() {
        let [a, b] = q.interval;
        if !(q.best.is_finite() && a.is_finite() && b.is_finite() && a <= b) {
            return Err(refuse(
                format!("{at}.identifiability[{i}]"),
                format!(
                    "best {} and interval {} to {} are not finite with lo ≤ hi",
                    show(q.best),
                    show(a),
                    show(b)
                ),
            ));
        }
    }
    let Some(profiles) = profiles else {
        return Ok(());
    };
    names(
        "profile",
        profiles.iter().map(|q| q.name.as_str()).collect(),
    )?;
    for (i, (q, s)) in profiles.iter().zip(space).enumerate() {
        let field = format!("{at}.profile[{i}]");
        if q.lo != s.lo || q.hi != s.hi {
            return Err(refuse(
                &field,
                format!(
                    "bounds {}:{} are not the search's {}:{}",
                    show(q.lo),
                    show(q.hi),
                    show(s.lo),
                    show(s.hi)
                ),
            ));
        }
        if q.values.len() != q.objective.len() || q.values.len() > points {
            return Err(refuse(
                format!("{field}.objective"),
                format!(
                    "{} values and {} objective values; a profile has as many, at most the {points} points asked for",
                    q.values.len(),
                    q.objective.len()
                ),
            ));
        }
        let inside = |v: &f64| v.is_finite() && *v >= s.lo && *v <= s.hi;
        if let Some(k) = q.values.iter().position(|v| !inside(v)) {
            return Err(refuse(
                format!("{field}.values[{k}]"),
                format!(
                    "{} is outside the bounds {}:{}",
                    show(q.values[k]),
                    show(s.lo),
                    show(s.hi)
                ),
            ));
        }
        if let Some(k) = (1..q.values.len()).find(|&k| q.values[k] <= q.values[k - 1]) {
            return Err(refuse(
                format!("{field}.values[{k}]"),
                "the values increase from the lower bound to the upper",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "calib_profile_tests.rs"]
mod tests;
