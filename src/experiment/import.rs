//! Importing an experiment: one file with a speed column per car, or several files (one per
//! vehicle, e.g. a ring road recorded at 30 Hz) merged on a common time base, and the std curve
//! over a time window — by default the longest steady part of the leader's speed
//! ([`steady_window`], the part of Figure 5b the paper's Figure 6 is taken over).

use super::roles::median;
use super::{read_columns, SpeedColumns, SpeedUnit, StdCurve};
use crate::budget::{BudgetError, Limit, Limits};
use crate::ngsim::mean_std;
use crate::ngsim::problem::{Problem, ProblemKind, ProblemLog};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::fmt;

/// A leader slower than this is standing, m/s (3.6 km/h): a steady part has none of it.
pub const STANDSTILL_MPS: f64 = 1.0;

/// Widest spread (max − min) of the leader's speed inside a steady part, m/s: ±1 m/s
/// (±3.6 km/h) around its middle.
///
/// Why this number: a driver holding a speed by the speedometer stays within a few km/h (the
/// paper's Figure 5b: the leader asked for 40 km/h drives 38–40 km/h), and an ACC leader closer
/// still (the OpenACC AstaZero platoon 9 leader holds 15.9–16.7 m/s for five minutes); the
/// changes of set speed those records contain (16 → 25 m/s there), braking and the start from
/// rest are far wider, so they end a steady part instead of joining it.
pub const STEADY_BAND_MPS: f64 = 2.0;

/// A resampled speed is missing (NaN) where its file's samples around it are further apart
/// than this many of the file's own steps (a lost signal is not bridged).
pub const MAX_BRIDGED_STEPS: f64 = 3.0;

/// One file of an import.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Shown in every message (`file:line:column: …`).
    pub file_name: String,
    /// Name of the time column (s).
    pub time_column: String,
}

/// One car: a speed column of one of the files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarColumn {
    /// Index into [`ExperimentOptions::files`].
    pub file: usize,
    /// The speed column's name in that file.
    pub column: String,
}

/// What to import: the files, the cars in platoon order (car 1, the leader, first), the speed
/// unit and the window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentOptions {
    /// The files, in the order their bytes are given.
    pub files: Vec<ExperimentFile>,
    /// The cars, leader first.
    pub cars: Vec<CarColumn>,
    /// Unit of every speed column.
    pub unit: SpeedUnit,
    /// The std window `[A, B]`, s; `None`: the longest steady part of the leader's speed.
    #[serde(default)]
    pub window: Option<(f64, f64)>,
}

/// Where the window came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WindowSource {
    /// Typed (or chosen on the plot).
    Given,
    /// The longest steady part of the leader's speed ([`steady_window`]).
    Steady,
    /// The whole record: the leader has no steady part.
    Whole,
}

/// An imported experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentImport {
    /// The (common) time base, s.
    pub time: Vec<f64>,
    /// `speeds[car][sample]`, m/s, NaN where missing; car 1 (the leader) first.
    pub speeds: Vec<Vec<f64>>,
    /// The time base's step (the median step; the coarsest file's for a merge), s.
    pub step: f64,
    /// The speeds were resampled onto a common time base.
    pub resampled: bool,
    /// What was done on the way (merging, resampling), one sentence each.
    pub notes: Vec<String>,
    /// The longest steady part of the leader's speed, `[A, B]` s, if any.
    pub steady: Option<(f64, f64)>,
    /// The window the curve is taken over, s.
    pub window: (f64, f64),
    /// Where the window came from.
    pub window_source: WindowSource,
    /// The std curve over the window (its `columns` in car order).
    pub curve: StdCurve,
}

/// Why an import was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum ImportError {
    /// A problem in a file, with its line and column.
    File(Problem),
    /// Over a limit of the budget: the thing refused and the refusal.
    Budget(String, BudgetError),
    /// The request itself (the window, the cars, the files' clocks): the field and the reason.
    Invalid(String, String),
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::File(p) => f.write_str(&p.message),
            ImportError::Budget(what, e) => write!(f, "{what}: {}", e.message()),
            ImportError::Invalid(field, m) => write!(f, "{field}: {m}"),
        }
    }
}

impl std::error::Error for ImportError {}

/// Refuses more files than [`Limits::files`] or more bytes together than [`Limits::bytes`]
/// before any is read (the page checks the picked files' sizes with it).
pub fn check_files(names: &[String], sizes: &[u64], limits: &Limits) -> Result<(), ImportError> {
    let what = match names {
        [one] => one.clone(),
        _ => format!("{} experiment files", names.len()),
    };
    limits
        .check_count(Limit::Files, "experiment files", names.len() as u128)
        .map_err(|e| ImportError::Budget("experiment files".into(), e))?;
    let total: u128 = sizes.iter().map(|&s| s as u128).sum();
    limits.check_count(Limit::Bytes, &what, total).map_err(|e| {
        let e = if names.len() > 1 {
            e.with_detail(" together".into())
        } else {
            e
        };
        ImportError::Budget(what.clone(), e)
    })
}

/// The longest steady part of the leader's speed `v` (m/s) at times `t` (s), `[A, B]` s:
/// the longest stretch (in time) of consecutive samples in which the leader never stands
/// (every speed ≥ [`STANDSTILL_MPS`]) and its speed stays inside a band of [`STEADY_BAND_MPS`]
/// (max − min over the stretch). Missing speeds (NaN) neither end a stretch nor count. The
/// first of equally long stretches; `None` without two moving samples. O(n): a sliding window
/// with monotone queues of the running max and min.
pub fn steady_window(t: &[f64], v: &[f64]) -> Option<(f64, f64)> {
    let idx: Vec<usize> = (0..t.len().min(v.len()))
        .filter(|&i| v[i].is_finite() && t[i].is_finite())
        .collect();
    let mut best: Option<(f64, f64)> = None;
    let (mut hi, mut lo) = (VecDeque::<usize>::new(), VecDeque::<usize>::new());
    let mut start = 0usize; // position in `idx` of the stretch's first sample
    for (j, &i) in idx.iter().enumerate() {
        if v[i] < STANDSTILL_MPS {
            hi.clear();
            lo.clear();
            start = j + 1;
            continue;
        }
        while hi.back().is_some_and(|&b| v[idx[b]] <= v[i]) {
            hi.pop_back();
        }
        hi.push_back(j);
        while lo.back().is_some_and(|&b| v[idx[b]] >= v[i]) {
            lo.pop_back();
        }
        lo.push_back(j);
        while let (Some(&a), Some(&b)) = (hi.front(), lo.front()) {
            if v[idx[a]] - v[idx[b]] <= STEADY_BAND_MPS {
                break;
            }
            start += 1;
            while hi.front().is_some_and(|&f| f < start) {
                hi.pop_front();
            }
            while lo.front().is_some_and(|&f| f < start) {
                lo.pop_front();
            }
        }
        if j > start {
            let (a, b) = (t[idx[start]], t[i]);
            if best.is_none_or(|(x, y)| b - a > y - x) {
                best = Some((a, b));
            }
        }
    }
    best
}

/// The median positive step of `t` (`None` when there is none).
fn median_step(t: &[f64]) -> Option<f64> {
    median(
        t.windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 0.0)
            .collect(),
    )
}

/// `v` (at times `t`, not decreasing) at each time of `grid`: linear between the samples
/// around it, NaN where one of them is missing or they are more than `max_gap` apart.
fn resample(t: &[f64], v: &[f64], grid: &[f64], max_gap: f64) -> Vec<f64> {
    let mut j = 0usize;
    grid.iter()
        .map(|&g| {
            while j + 1 < t.len() && t[j + 1] <= g {
                j += 1;
            }
            if t[j] == g {
                return v[j];
            }
            match (t.get(j), t.get(j + 1)) {
                (Some(&ta), Some(&tb)) if ta <= g && g <= tb && tb - ta <= max_gap => {
                    v[j] + (v[j + 1] - v[j]) * (g - ta) / (tb - ta)
                }
                _ => f64::NAN,
            }
        })
        .collect()
}

/// A step in seconds to 4 significant digits (`0.1`, not `0.10000000000000053`).
fn seconds(step: f64) -> String {
    let s = format!("{step:.4e}");
    s.parse::<f64>().map_or(s, |v| v.to_string())
}

fn hz(step: f64) -> String {
    let f = 1.0 / step;
    if (f - f.round()).abs() < 0.01 {
        format!("{} Hz", f.round())
    } else {
        format!("{f:.2} Hz")
    }
}

/// One file read: its times and the speeds (m/s) of its cars.
struct Read {
    time: Vec<f64>,
    step: f64,
    /// (index into the options' cars, speeds m/s)
    cars: Vec<(usize, Vec<f64>)>,
}

fn read_file(
    bytes: &[u8],
    f: &ExperimentFile,
    cars: &[(usize, &CarColumn)],
    unit: SpeedUnit,
) -> Result<Read, ImportError> {
    let names = SpeedColumns::Names(cars.iter().map(|(_, c)| c.column.clone()).collect());
    let table = read_columns(bytes, &f.file_name, &f.time_column, &[("speed", &names)])
        .map_err(ImportError::File)?;
    let cols = &table.groups[0];
    let negative =
        (0..table.time.len()).find_map(|s| cols.iter().find(|c| c.values[s] < 0.0).map(|c| (s, c)));
    if let Some((s, c)) = negative {
        return Err(ImportError::File(ProblemLog::new(&f.file_name).make(
            ProblemKind::NegativeSpeed,
            table.lines[s],
            c.field,
            &format!(
                "negative speed {} in column '{}' (a speed column must hold one car's speed; set this column's role)",
                c.values[s], c.name
            ),
        )));
    }
    let step = median_step(&table.time).ok_or_else(|| {
        ImportError::Invalid(
            f.file_name.clone(),
            format!(
                "{} sample(s) at one time: a record needs times that advance",
                table.time.len()
            ),
        )
    })?;
    let k = unit.to_mps();
    Ok(Read {
        step,
        cars: cars
            .iter()
            .zip(cols)
            .map(|((i, _), c)| (*i, c.values.iter().map(|v| v * k).collect()))
            .collect(),
        time: table.time,
    })
}

/// Imports an experiment: reads each file's time and speed columns (`bytes[i]` is
/// `opts.files[i]`), merges several files on a common time base when their times differ (the
/// coarsest file's times inside the overlap of the records, each other speed linear between its
/// samples,
/// see [`MAX_BRIDGED_STEPS`]), and takes each car's population s.d. of speed over the window
/// (the typed one, else [`steady_window`] of car 1's speed, else the whole record). Bounded
/// before it allocates: the files by [`Limits::files`] and [`Limits::bytes`] (together), the
/// merged samples (cars × times) by [`Limits::samples`].
pub fn import_experiment(
    bytes: &[&[u8]],
    opts: &ExperimentOptions,
    limits: &Limits,
) -> Result<ExperimentImport, ImportError> {
    let names: Vec<String> = opts.files.iter().map(|f| f.file_name.clone()).collect();
    let sizes: Vec<u64> = bytes.iter().map(|b| b.len() as u64).collect();
    check_files(&names, &sizes, limits)?;
    if bytes.len() != opts.files.len() {
        return Err(ImportError::Invalid(
            "files".into(),
            format!("{} files named for {} read", opts.files.len(), bytes.len()),
        ));
    }
    for (j, b) in bytes.iter().enumerate() {
        if let Some(i) = (0..j).find(|&i| bytes[i] == *b) {
            return Err(ImportError::Invalid(
                "files".into(),
                format!(
                    "{} has the same contents as {} (file {} of {}): a file given twice would count its cars twice",
                    opts.files[j].file_name,
                    opts.files[i].file_name,
                    i + 1,
                    bytes.len()
                ),
            ));
        }
    }
    if opts.cars.is_empty() {
        return Err(ImportError::Invalid(
            "speed columns".into(),
            "no speed column chosen: give at least one column the role speed".into(),
        ));
    }
    limits
        .check_count(Limit::Cars, "speed columns", opts.cars.len() as u128)
        .map_err(|e| ImportError::Budget("speed columns".into(), e))?;
    if let Some(c) = opts.cars.iter().find(|c| c.file >= opts.files.len()) {
        return Err(ImportError::Invalid(
            "cars".into(),
            format!(
                "column '{}' of file {} of {}",
                c.column,
                c.file + 1,
                opts.files.len()
            ),
        ));
    }
    if let Some(f) = opts.files.iter().find(|f| f.time_column.trim().is_empty()) {
        return Err(ImportError::Invalid(
            f.file_name.clone(),
            "no time column: give one column the role time".into(),
        ));
    }
    let mut reads = Vec::new();
    for (i, (f, b)) in opts.files.iter().zip(bytes).enumerate() {
        let cars: Vec<(usize, &CarColumn)> = opts
            .cars
            .iter()
            .enumerate()
            .filter(|(_, c)| c.file == i)
            .collect();
        if cars.is_empty() {
            continue;
        }
        reads.push((i, read_file(b, f, &cars, opts.unit)?));
    }
    let mut notes = Vec::new();
    let same_clock = reads.windows(2).all(|w| w[0].1.time == w[1].1.time);
    let (time, step, mut by_car, resampled) = if same_clock {
        let step = reads[0].1.step;
        let time = reads[0].1.time.clone();
        if reads.len() > 1 {
            notes.push(format!(
                "{} files share one time base ({} samples at {}).",
                reads.len(),
                time.len(),
                hz(step)
            ));
        }
        let cars: Vec<(usize, Vec<f64>)> = reads.into_iter().flat_map(|(_, r)| r.cars).collect();
        (time, step, cars, false)
    } else {
        merge(reads, opts, limits, &mut notes)?
    };
    let record = if opts.files.len() > 1 {
        "the merged record".to_string()
    } else {
        opts.files[0].file_name.clone()
    };
    limits
        .check_count(
            Limit::Samples,
            &record,
            (time.len() as u128) * (opts.cars.len() as u128),
        )
        .map_err(|e| ImportError::Budget(record.clone(), e))?;
    by_car.sort_by_key(|(i, _)| *i);
    let speeds: Vec<Vec<f64>> = by_car.into_iter().map(|(_, v)| v).collect();
    let steady = steady_window(&time, &speeds[0]);
    let (window, window_source) = match (opts.window, steady) {
        (Some(w), _) => (check_window(w, &time)?, WindowSource::Given),
        (None, Some(w)) => (w, WindowSource::Steady),
        (None, None) => {
            notes.push(format!(
                "The leader never moves steadily (at least {STANDSTILL_MPS} m/s, within a {STEADY_BAND_MPS} m/s band): the std is taken over the whole record."
            ));
            ((time[0], time[time.len() - 1]), WindowSource::Whole)
        }
    };
    let label = |c: &CarColumn| {
        if opts.files.len() > 1 {
            format!("{}:{}", opts.files[c.file].file_name, c.column)
        } else {
            c.column.clone()
        }
    };
    let mut std = Vec::with_capacity(speeds.len());
    let mut samples = Vec::with_capacity(speeds.len());
    for (car, s) in opts.cars.iter().zip(&speeds) {
        let vals = time
            .iter()
            .zip(s)
            .filter(|(t, v)| v.is_finite() && **t >= window.0 && **t <= window.1)
            .map(|(_, v)| *v);
        let n = vals.clone().count();
        let Some((_, sd)) = mean_std(vals) else {
            return Err(ImportError::Invalid(
                "window".into(),
                format!(
                    "{}:{} s holds no speed of '{}'",
                    window.0,
                    window.1,
                    label(car)
                ),
            ));
        };
        std.push(sd);
        samples.push(n);
    }
    Ok(ExperimentImport {
        curve: StdCurve {
            cars: std.len(),
            std,
            samples,
            columns: opts.cars.iter().map(label).collect(),
            unit: opts.unit,
            window: Some(window),
        },
        time,
        speeds,
        step,
        resampled,
        notes,
        steady,
        window,
        window_source,
    })
}

/// A typed window inside the record: start before end, at least two samples inside.
/// The one rule for a window over a record (an experiment's std window, a trajectory fit's
/// fit and check windows): finite, start before end, inside the record `t0:t1` s. The error
/// is the sentence a front end shows after the field's name.
pub fn window_inside((a, b): (f64, f64), (t0, t1): (f64, f64)) -> Result<(), String> {
    if a.is_finite() && b.is_finite() && a < b && a >= t0 && b <= t1 {
        return Ok(());
    }
    let show = crate::budget::readable_number;
    Err(format!(
        "{}:{} s must lie inside the record {}:{} s with start before end",
        show(a),
        show(b),
        show(t0),
        show(t1)
    ))
}

fn check_window(w: (f64, f64), time: &[f64]) -> Result<(f64, f64), ImportError> {
    let bad = |m: String| ImportError::Invalid("window".into(), m);
    let (t0, t1) = (time[0], time[time.len() - 1]);
    window_inside(w, (t0, t1)).map_err(bad)?;
    let inside = time.iter().filter(|&&t| t >= w.0 && t <= w.1).count();
    if inside < 2 {
        return Err(bad(format!(
            "{}:{} s holds {inside} sample(s); the record runs {t0}:{t1} s",
            w.0, w.1
        )));
    }
    Ok(w)
}

type Merged = (Vec<f64>, f64, Vec<(usize, Vec<f64>)>, bool);

/// Several files with their own clocks: the overlap of their records at the coarsest step.
fn merge(
    reads: Vec<(usize, Read)>,
    opts: &ExperimentOptions,
    limits: &Limits,
    notes: &mut Vec<String>,
) -> Result<Merged, ImportError> {
    let name = |i: usize| opts.files[i].file_name.as_str();
    let span = |r: &Read| (r.time[0], r.time[r.time.len() - 1]);
    let t0 = reads
        .iter()
        .map(|(_, r)| span(r).0)
        .fold(f64::NEG_INFINITY, f64::max);
    let t1 = reads
        .iter()
        .map(|(_, r)| span(r).1)
        .fold(f64::INFINITY, f64::min);
    let (coarse, step) = reads
        .iter()
        .map(|(i, r)| (*i, r.step))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    if t1 <= t0 || t1.is_nan() || t0.is_nan() {
        let spans: Vec<String> = reads
            .iter()
            .map(|(i, r)| format!("{} {}–{} s", name(*i), span(r).0, span(r).1))
            .collect();
        return Err(ImportError::Invalid(
            "files".into(),
            format!(
                "the records do not overlap in time ({}); per-vehicle files must share one clock",
                spans.join(", ")
            ),
        ));
    }
    // The coarsest file's own times inside the overlap are the time base.
    let inside = |t: &&f64| **t >= t0 && **t <= t1;
    let base: &[f64] = reads
        .iter()
        .find(|(i, _)| *i == coarse)
        .map_or(&[], |(_, r)| &r.time);
    let n = base.iter().filter(inside).count() as u128;
    if n < 2 {
        return Err(ImportError::Invalid(
            "files".into(),
            format!(
                "the records overlap only from {t0} to {t1} s: fewer than two samples of {}, the coarsest file",
                name(coarse)
            ),
        ));
    }
    limits
        .check_count(
            Limit::Samples,
            "the merged record",
            n.saturating_mul(opts.cars.len() as u128),
        )
        .map_err(|e| {
            ImportError::Budget(
                "the merged record".into(),
                e.with_detail(format!(" ({n} times × {} cars)", opts.cars.len())),
            )
        })?;
    let grid: Vec<f64> = base.iter().filter(inside).copied().collect();
    let mut moved = Vec::new();
    let mut cars = Vec::new();
    for (i, r) in reads {
        if i != coarse {
            moved.push(format!("{} ({})", name(i), hz(r.step)));
        }
        let gap = MAX_BRIDGED_STEPS * r.step;
        for (c, v) in r.cars {
            cars.push((c, resample(&r.time, &v, &grid, gap)));
        }
    }
    notes.push(format!(
        "Merged on a common time base: {}–{} s at {} s ({}, the coarsest rate, {}'s); resampled by linear interpolation: {}.",
        t0,
        grid[grid.len() - 1],
        seconds(step),
        hz(step),
        name(coarse),
        moved.join(", ")
    ));
    Ok((grid, step, cars, true))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_window_is_the_longest_band_without_standstill() {
        // 0–10 s standing, 10–20 s accelerating to 10 m/s, 20–80 s at 10 ± 0.5, 80–90 s at 15,
        // 90–100 s at 15 ± 0.2 (shorter), at 10 Hz.
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.1).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&t| match t {
                t if t < 10.0 => 0.0,
                t if t < 20.0 => t - 10.0,
                t if t < 80.0 => 10.0 + 0.5 * (t * 1.3).sin(),
                t => 15.0 + 0.2 * (t * 2.0).sin(),
            })
            .collect();
        let (a, b) = steady_window(&t, &v).unwrap();
        // the band (max − min ≤ 2) reaches back into the ramp to about 9 m/s at 19 s
        assert!((18.5..=19.6).contains(&a), "{a}");
        assert!((79.8..80.0).contains(&b), "{b}");
        // NaN samples neither end nor count; a leader that never moves has no steady part
        let mut w = v.clone();
        w[500] = f64::NAN;
        assert_eq!(steady_window(&t, &w), Some((a, b)));
        assert_eq!(steady_window(&t, &vec![0.5; 1000]), None);
    }

    #[test]
    fn resampling_interpolates_and_leaves_lost_signal_missing() {
        let t = [0.0, 1.0, 2.0, 6.0, 7.0];
        let v = [0.0, 2.0, 4.0, 12.0, 14.0];
        let g = [0.5, 1.0, 3.0, 6.5, 8.0];
        let r = resample(&t, &v, &g, 3.0);
        assert_eq!(r[..2], [1.0, 2.0]);
        assert!(r[2].is_nan(), "2 → 6 s is a lost signal");
        assert_eq!(r[3], 13.0);
        assert!(r[4].is_nan(), "after the record");
    }
}
