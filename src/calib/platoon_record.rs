//! A measured platoon: the [`PlatoonRecord`] a trajectory objective replays, read from a file
//! by the core's column reader (`experiment::read_columns`, the same detection as the NGSIM and
//! experiment importers), checked, and resampled at a model's step over a window.

use crate::experiment::{read_columns, SpeedColumns, SpeedUnit};
use crate::models::ParamError;
use serde::{Deserialize, Serialize};

/// A measured platoon in SI units. Index 0 of `speeds` is the leader; `gaps[k]` is the gap of
/// follower k + 1 (car k + 2) to the car ahead. NaN marks a missing value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatoonRecord {
    /// Sample times, s (not decreasing).
    pub time: Vec<f64>,
    /// `speeds[car][sample]`, m/s.
    pub speeds: Vec<Vec<f64>>,
    /// `gaps[follower][sample]`, m, bumper to bumper.
    pub gaps: Vec<Vec<f64>>,
    /// Column names, speed columns then gap (or position) columns, for messages.
    #[serde(default)]
    pub columns: Vec<String>,
    /// Where each sample stands in the file it was read from, for `file:line:column`
    /// messages; not saved (a record from JSON names samples by number).
    #[serde(skip)]
    pub source: Option<Box<RecordSource>>,
}

/// The file, lines and fields a [`PlatoonRecord`] was read from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordSource {
    /// The file's name.
    pub file: String,
    /// The file's line of each sample.
    pub lines: Vec<u64>,
    /// Per series (speeds, then gaps): the 1-based field it was read from (a gap from
    /// positions: the follower's position column).
    pub fields: Vec<u32>,
    /// The gaps were computed from positions (the car ahead's minus one's own).
    pub from_positions: bool,
}

/// Lowest speed a measured car may have, m/s: standstill less the jitter of speed sensors at
/// standstill (GPS and radar speeds of a stopped car read a few tenths of a m/s either side
/// of 0).
pub const MIN_SPEED: f64 = -0.5;
/// Highest speed a measured car may have, m/s (360 km/h).
pub const MAX_SPEED: f64 = 100.0;
/// Longest gap a follower may have, m: farther than this no car follows another.
pub const MAX_GAP: f64 = 1000.0;

/// How to read a platoon file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatoonFileOptions {
    /// Shown in every message (`file:line:column: …`).
    pub file_name: String,
    /// Name of the time column.
    pub time_column: String,
    /// One speed column per car, leader first.
    pub speed_columns: SpeedColumns,
    /// One gap column per follower (m, bumper to bumper), in platoon order.
    pub gap_columns: Option<SpeedColumns>,
    /// One position column per car (m): without gap columns, follower k's gap is the position
    /// of the car ahead minus its own (record the car ahead's rear bumper and one's own front
    /// bumper, as the OpenACC pair files do with `leader_length` 0).
    pub position_columns: Option<SpeedColumns>,
    /// Unit of the speed columns (gaps and positions are in metres).
    pub unit: SpeedUnit,
}

/// A platoon file's settings as a form or the command line types them: column lists as
/// typed (`a,b,c` or a glob `v*`, see [`SpeedColumns::parse`]), "" for none. JSON:
/// `{"time_column":"t","speed_columns":"v_leader,v_follower","gap_columns":"spacing",
/// "position_columns":"","unit":"m/s"}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatoonFileForm {
    /// The time column's name (s).
    pub time_column: String,
    /// Speed columns, leader first.
    pub speed_columns: String,
    /// Gap columns (m, bumper to bumper), one per follower; "" for none.
    #[serde(default)]
    pub gap_columns: String,
    /// Position columns (m), one per car, without gap columns; "" for none.
    #[serde(default)]
    pub position_columns: String,
    /// Unit of the speed columns: m/s, km/h, mph or ft/s.
    pub unit: String,
}

impl PlatoonFileOptions {
    /// The options a form describes; a missing column or an unknown unit is refused naming
    /// the form's field.
    pub fn from_form(file_name: &str, f: &PlatoonFileForm) -> Result<Self, ParamError> {
        let need = |v: &str, field: &str, what: &str| {
            let v = v.trim();
            if v.is_empty() {
                Err(ParamError::new(
                    field,
                    format!("{file_name}: name the {what}"),
                ))
            } else {
                Ok(v.to_string())
            }
        };
        let time_column = need(&f.time_column, "time column", "time column")?;
        let speeds = need(
            &f.speed_columns,
            "speed columns",
            "speed columns, leader first (a list a,b,c or a glob such as v*)",
        )?;
        let opt = |v: &str| (!v.trim().is_empty()).then(|| SpeedColumns::parse(v.trim()));
        let unit =
            SpeedUnit::parse_or_explain(&f.unit).map_err(|m| ParamError::new("speed unit", m))?;
        Ok(PlatoonFileOptions {
            file_name: file_name.to_string(),
            time_column,
            speed_columns: SpeedColumns::parse(&speeds),
            gap_columns: opt(&f.gap_columns),
            position_columns: opt(&f.position_columns),
            unit,
        })
    }
}

/// A window typed `A:B` in seconds (`None` for an empty text); a malformed one is refused
/// naming `field`. Whether it lies inside the record is checked with the record.
pub fn parse_window(field: &str, text: &str) -> Result<Option<(f64, f64)>, ParamError> {
    let t = text.trim();
    if t.is_empty() {
        return Ok(None);
    }
    let parts: Vec<&str> = t.split(':').map(str::trim).collect();
    match parts.as_slice() {
        [a, b] => match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(a), Ok(b)) if a.is_finite() && b.is_finite() => Ok(Some((a, b))),
            _ => Err(ParamError::new(
                field,
                format!("'{t}': start and end must be numbers of seconds, as A:B (e.g. 10:1300)"),
            )),
        },
        _ => Err(ParamError::new(
            field,
            format!("'{t}' is not a window A:B in seconds (e.g. 10:1300)"),
        )),
    }
}

/// A window given as an option (`--window A:B`): as [`parse_window`], but an empty text is
/// refused, since an option given empty is a slip, not a wish for the default.
pub fn parse_window_option(field: &str, text: &str) -> Result<(f64, f64), ParamError> {
    parse_window(field, text)?.ok_or_else(|| {
        ParamError::new(
            field,
            "is empty: give A:B in seconds (e.g. 10:1300), or leave the option out for the default",
        )
    })
}

/// The time column a platoon file most likely has: the first one whose name says time to the
/// experiment import's column detection ([`crate::experiment::names_time`]: `t`, `time (s)`, …).
pub fn guess_time_column(columns: &[String]) -> Option<&str> {
    columns
        .iter()
        .find(|c| crate::experiment::names_time(c))
        .map(String::as_str)
}

/// Reads a platoon file into a [`PlatoonRecord`]. Errors say `file:line:column: what`.
pub fn parse_platoon_record(
    bytes: &[u8],
    opts: &PlatoonFileOptions,
) -> Result<PlatoonRecord, ParamError> {
    let err = |m: String| ParamError::new("platoon", m);
    let (role, cols) = match (&opts.gap_columns, &opts.position_columns) {
        (Some(_), Some(_)) => {
            return Err(err(format!(
                "{}: gap columns (--gap-cols) and position columns (--position-cols) both given; the gaps come from one or the other, so give one",
                opts.file_name
            )))
        }
        (Some(g), None) => ("gap", g),
        (None, Some(p)) => ("position", p),
        (None, None) => {
            return Err(err(format!(
                "{}: a trajectory objective needs gap columns (--gap-cols) or position columns (--position-cols)",
                opts.file_name
            )))
        }
    };
    let t = read_columns(
        bytes,
        &opts.file_name,
        &opts.time_column,
        &[("speed", &opts.speed_columns), (role, cols)],
    )
    .map_err(|p| err(p.message))?;
    let (speed_cols, other) = (&t.groups[0], &t.groups[1]);
    let cars = speed_cols.len();
    if cars < 2 {
        return Err(err(format!(
            "{}: {} speed column ({}); a platoon needs the leader's and at least one follower's",
            opts.file_name, cars, speed_cols[0].name
        )));
    }
    let want = if role == "gap" { cars - 1 } else { cars };
    if other.len() != want {
        return Err(err(format!(
            "{}: {} {role} columns ({}) for {cars} speed columns; {want} are needed (one per {})",
            opts.file_name,
            other.len(),
            other
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            if role == "gap" { "follower" } else { "car" }
        )));
    }
    let k = opts.unit.to_mps();
    let speeds: Vec<Vec<f64>> = speed_cols
        .iter()
        .map(|c| c.values.iter().map(|v| v * k).collect())
        .collect();
    let gaps: Vec<Vec<f64>> = if role == "gap" {
        other.iter().map(|c| c.values.clone()).collect()
    } else {
        (1..cars)
            .map(|f| {
                other[f - 1]
                    .values
                    .iter()
                    .zip(&other[f].values)
                    .map(|(a, b)| a - b)
                    .collect()
            })
            .collect()
    };
    let fields = speed_cols
        .iter()
        .map(|c| c.field)
        .chain(if role == "gap" {
            other.iter().map(|c| c.field).collect::<Vec<_>>()
        } else {
            other[1..].iter().map(|c| c.field).collect()
        })
        .collect();
    Ok(PlatoonRecord {
        time: t.time,
        speeds,
        gaps,
        columns: speed_cols
            .iter()
            .chain(other.iter())
            .map(|c| c.name.clone())
            .collect(),
        source: Some(Box::new(RecordSource {
            file: opts.file_name.clone(),
            lines: t.lines,
            fields,
            from_positions: role == "position",
        })),
    })
}

/// The record resampled at the model's step times over one window.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WindowData {
    /// Time of the first step, s.
    pub start: f64,
    pub dt: f64,
    /// `v[car][j]` at t = start + j·dt, m/s.
    pub v: Vec<Vec<f64>>,
    /// `gap[follower][j]`, m.
    pub gap: Vec<Vec<f64>>,
    /// Distance travelled since the start, trapezoid rule, `dist[car][j]`, m.
    pub dist: Vec<Vec<f64>>,
}

impl WindowData {
    pub(crate) fn steps(&self) -> usize {
        self.v[0].len()
    }
}

/// Linear interpolation of `y` (sampled at `t`) at `at`, from index hint `i`.
fn interp(t: &[f64], y: &[f64], at: f64, i: &mut usize) -> f64 {
    while *i + 1 < t.len() && t[*i + 1] <= at {
        *i += 1;
    }
    if *i + 1 >= t.len() || t[*i + 1] == t[*i] {
        return y[*i];
    }
    let f = (at - t[*i]) / (t[*i + 1] - t[*i]);
    y[*i] * (1.0 - f) + y[*i + 1] * f
}

/// Checks a window against the record and resamples it at steps of `dt`.
pub(crate) fn window_data(
    rec: &PlatoonRecord,
    window: Option<(f64, f64)>,
    what: &str,
    dt: f64,
) -> Result<WindowData, ParamError> {
    let (t0, t1) = (rec.time[0], rec.time[rec.time.len() - 1]);
    let (a, b) = window.unwrap_or((t0, t1));
    crate::experiment::window_inside((a, b), (t0, t1)).map_err(|m| ParamError::new(what, m))?;
    let steps = ((b - a) / dt + 1e-9).floor() as usize + 1;
    if steps < 3 {
        return Err(ParamError::new(
            what,
            format!("{a}:{b} s is shorter than two model steps of {dt} s"),
        ));
    }
    // Every sample inside the window (and the ones bracketing it) must be there.
    let lo = rec.time.partition_point(|&t| t < a).saturating_sub(1);
    let hi = (rec.time.partition_point(|&t| t <= b) + 1).min(rec.time.len());
    let series = rec.speeds.iter().chain(&rec.gaps);
    for (c, s) in series.enumerate() {
        if let Some(j) = (lo..hi).find(|&j| !s[j].is_finite()) {
            let name = rec.columns.get(c).cloned().unwrap_or_else(|| {
                if c < rec.speeds.len() {
                    format!("speed of car {}", c + 1)
                } else {
                    format!("gap of car {}", c - rec.speeds.len() + 2)
                }
            });
            return Err(ParamError::new(
                what,
                format!(
                    "column '{name}' has no value at t = {} s (sample {}), inside the window {a}:{b} s",
                    rec.time[j],
                    j + 1
                ),
            ));
        }
    }
    check_ranges(rec, lo..hi, what, (a, b))?;
    let resample = |y: &[f64]| {
        let mut i = lo;
        (0..steps)
            .map(|j| interp(&rec.time, y, a + j as f64 * dt, &mut i))
            .collect::<Vec<f64>>()
    };
    let v: Vec<Vec<f64>> = rec.speeds.iter().map(|s| resample(s)).collect();
    let gap = rec.gaps.iter().map(|g| resample(g)).collect();
    let dist = v
        .iter()
        .map(|s| {
            let mut d = vec![0.0; steps];
            for j in 1..steps {
                d[j] = d[j - 1] + 0.5 * (s[j - 1] + s[j]) * dt;
            }
            d
        })
        .collect();
    Ok(WindowData {
        start: a,
        dt,
        v,
        gap,
        dist,
    })
}

/// Every speed within [`MIN_SPEED`]..=[`MAX_SPEED`] m/s and every gap above 0 and at most
/// [`MAX_GAP`] m over the samples `range` (a window's), refused at `file:line:column` when
/// the record says where it was read from, else by sample number.
fn check_ranges(
    rec: &PlatoonRecord,
    range: std::ops::Range<usize>,
    what: &str,
    (a, b): (f64, f64),
) -> Result<(), ParamError> {
    let cars = rec.speeds.len();
    for (c, s) in rec.speeds.iter().chain(&rec.gaps).enumerate() {
        let speed = c < cars;
        let ok = |v: f64| {
            if speed {
                (MIN_SPEED..=MAX_SPEED).contains(&v)
            } else {
                v > 0.0 && v <= MAX_GAP
            }
        };
        let Some(j) = range.clone().find(|&j| !ok(s[j])) else {
            continue;
        };
        let v = crate::budget::readable_number(s[j]);
        let src = rec.source.as_ref();
        let name = |i: usize| {
            rec.columns
                .get(i)
                .map_or_else(|| format!("series {}", i + 1), |n| format!("'{n}'"))
        };
        let rule = if speed {
            format!(
                "speed {v} m/s of column {} is outside {MIN_SPEED} to {MAX_SPEED} m/s (a car's speed; {MIN_SPEED} allows for sensor jitter at standstill)",
                name(c)
            )
        } else if src.is_some_and(|s| s.from_positions) {
            let f = c - cars + 1;
            format!(
                "gap {v} m between positions {} and {} is not between 0 and {MAX_GAP} m: positions must be in metres along the road, the car ahead's larger",
                name(cars + f - 1),
                name(cars + f)
            )
        } else {
            format!(
                "gap {v} m of column {} is not between 0 and {MAX_GAP} m (bumper to bumper: 0 or less is a collision or a wrong column)",
                name(c)
            )
        };
        let at = match src {
            Some(src) if src.lines.len() == rec.time.len() && c < src.fields.len() => {
                format!("{}:{}:{}: ", src.file, src.lines[j], src.fields[c])
            }
            _ => format!("sample {} (t = {} s): ", j + 1, rec.time[j]),
        };
        return Err(ParamError::new(
            what,
            format!("{at}{rule}; inside the window {a}:{b} s"),
        ));
    }
    Ok(())
}

/// Checks the record's shape: at least two cars, one gap series per follower, equal lengths.
pub(crate) fn check_record(rec: &PlatoonRecord) -> Result<(), ParamError> {
    let n = rec.time.len();
    let bad = |m: String| Err(ParamError::new("record", m));
    if rec.speeds.len() < 2 {
        return bad(format!(
            "{} speed series; the leader's and at least one follower's are needed",
            rec.speeds.len()
        ));
    }
    if rec.gaps.len() != rec.speeds.len() - 1 {
        return bad(format!(
            "{} gap series for {} cars; one per follower ({}) is needed",
            rec.gaps.len(),
            rec.speeds.len(),
            rec.speeds.len() - 1
        ));
    }
    if n < 3 {
        return bad(format!("{n} samples; at least 3 are needed"));
    }
    if let Some(i) = rec
        .time
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]).is_none_or(|o| o.is_lt()))
    {
        return bad(format!(
            "time at sample {} goes backwards or is not a number",
            i + 2
        ));
    }
    if let Some(c) = rec
        .speeds
        .iter()
        .chain(&rec.gaps)
        .position(|s| s.len() != n)
    {
        return bad(format!(
            "series {} does not have {n} samples like the time column",
            c + 1
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::guess_time_column;

    #[test]
    fn the_time_column_is_guessed_by_the_import_s_time_names() {
        let cols = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        for name in [
            "t",
            "time",
            "time_s",
            "t_s",
            "time (s)",
            "Time",
            "timestamp",
        ] {
            assert_eq!(guess_time_column(&cols(&["gap_1", name, "t"])), Some(name));
        }
        assert_eq!(guess_time_column(&cols(&["time_headway", "gap_1"])), None);
    }
}
