//! What each column of an experiment CSV holds ([`ColumnRole`]), detected from its name and
//! its values ([`detect_columns`]), and the platoon order of the speed columns ([`car_order`]).
//!
//! Names are split into words (at non-letters, lower-to-upper case changes and letter–digit
//! changes: `SpeedDoppler3` → `speed doppler 3`) and matched against the words of each role;
//! the number in a name is the car's (`car 1` = the leader). Values decide what names cannot:
//! a column of a headerless file, a column whose name says nothing, and whether a distance
//! between cars is a gap or a spacing. In the paper's words, and this crate's: the **gap** is
//! bumper to bumper, the **spacing** front to front (gap + the length of the car ahead). The
//! OpenACC files call their bumper-to-bumper gap `Spacing` (`tests/data/README.md`); where
//! a file has the cars' positions the values settle it: `Spacing2` of the AstaZero platoon 9 is
//! `X1 − X2` minus about 5 m (the car ahead's length), so it is detected as a **gap**.

use super::table::sample_rows;
use serde::{Deserialize, Serialize};

/// Data lines of a file's beginning looked at to detect roles from values.
pub const SAMPLE_ROWS: usize = 2000;

/// What a column holds. Only [`ColumnRole::Speed`] columns feed the std curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnRole {
    /// Sample times, s.
    Time,
    /// One car's speed (in the import's speed unit).
    Speed,
    /// Bumper-to-bumper distance to the car ahead, m.
    Gap,
    /// Front-to-front distance to the car ahead, m (gap + the length of the car ahead).
    Spacing,
    /// One car's position along the road, m.
    Position,
    /// One car's acceleration, m/s².
    Acceleration,
    /// Anything else (a speed difference, a length, a note): not read.
    Unknown,
}

impl ColumnRole {
    /// Every role, in the order the page's pickers list them.
    pub const ALL: [ColumnRole; 7] = [
        ColumnRole::Time,
        ColumnRole::Speed,
        ColumnRole::Gap,
        ColumnRole::Spacing,
        ColumnRole::Position,
        ColumnRole::Acceleration,
        ColumnRole::Unknown,
    ];

    /// The JSON name (`time`, `speed`, …).
    pub fn id(self) -> &'static str {
        match self {
            ColumnRole::Time => "time",
            ColumnRole::Speed => "speed",
            ColumnRole::Gap => "gap",
            ColumnRole::Spacing => "spacing",
            ColumnRole::Position => "position",
            ColumnRole::Acceleration => "acceleration",
            ColumnRole::Unknown => "unknown",
        }
    }

    /// What the page's picker shows.
    pub fn label(self) -> &'static str {
        match self {
            ColumnRole::Time => "time (s)",
            ColumnRole::Speed => "speed (std curve)",
            ColumnRole::Gap => "gap, bumper to bumper (m)",
            ColumnRole::Spacing => "spacing, front to front (m)",
            ColumnRole::Position => "position (m)",
            ColumnRole::Acceleration => "acceleration (m/s²)",
            ColumnRole::Unknown => "unknown (not read)",
        }
    }
}

/// One column with its detected role.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectedColumn {
    /// The name in the header (`1`, `2`, … in a headerless file).
    pub name: String,
    /// The role.
    pub role: ColumnRole,
    /// The car the name numbers (`SpeedDoppler3` → 3), if any.
    pub car: Option<u32>,
    /// Why this role, in a few words (shown beside the picker).
    pub why: String,
}

/// What [`detect_columns`] found in a file's beginning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnGuess {
    /// The file's name.
    pub file_name: String,
    /// The first line is data: the columns are named `1`, `2`, … and detected from values.
    pub headerless: bool,
    /// Every column, in file order.
    pub columns: Vec<DetectedColumn>,
    /// The time column's name, if one was found.
    pub time_column: Option<String>,
    /// The speed columns in car order (car 1, the leader, first; [`car_order`]).
    pub speed_columns: Vec<String>,
    /// Data lines the values were taken from.
    pub rows_seen: usize,
}

/// Splits a column name into lower-case words: at non-alphanumerics, at a lower-to-upper case
/// change and between letters and digits.
fn words(name: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut cur = String::new();
    let mut prev: Option<char> = None;
    for c in name.chars() {
        if !c.is_alphanumeric() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            prev = None;
            continue;
        }
        if let Some(p) = prev {
            let split = (p.is_lowercase() && c.is_uppercase())
                || (p.is_ascii_digit() != c.is_ascii_digit());
            if split && !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        }
        cur.extend(c.to_lowercase());
        prev = Some(c);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The number a name gives its car (`SpeedDoppler3`, `car_03_v` → 3): the last run of digits
/// of a name that has letters too.
pub fn car_number(name: &str) -> Option<u32> {
    let w = words(name);
    if !w.iter().any(|x| x.chars().any(char::is_alphabetic)) {
        return None;
    }
    w.iter().rev().find_map(|x| x.parse::<u32>().ok())
}

/// True when a column's name says time (`t`, `time`, `timestamp`, `sec`, … as a word, and no
/// word that says otherwise, as in `time_headway`): the one list of time names, used by
/// [`detect_columns`] and by a platoon file's time-column guess.
pub fn names_time(name: &str) -> bool {
    matches!(role_from_name(name), Some((ColumnRole::Time, _)))
}

/// The role a name says, with the reason; `None` when the name says nothing.
fn role_from_name(name: &str) -> Option<(ColumnRole, String)> {
    let w = words(name);
    let has = |list: &[&str]| w.iter().find(|x| list.contains(&x.as_str()));
    let said = |role: ColumnRole, word: &str| Some((role, format!("named '{word}'")));
    if let Some(x) = has(&["dv", "relative", "diff", "delta", "rel"]) {
        return Some((
            ColumnRole::Unknown,
            format!("named '{x}': a difference between cars, not one car's value"),
        ));
    }
    if let Some(x) = has(&["headway", "thw", "ttc"]) {
        return Some((
            ColumnRole::Unknown,
            format!("named '{x}': a time or a distance; pick its role"),
        ));
    }
    if let Some(x) = has(&["length", "len", "lane", "id", "class", "type", "frame"]) {
        return Some((
            ColumnRole::Unknown,
            format!("named '{x}': not a measured value"),
        ));
    }
    if let Some(x) = has(&["a", "acc", "accel", "acceleration"]) {
        return said(ColumnRole::Acceleration, x);
    }
    if let Some(x) = has(&["v", "vel", "velocity", "speed", "spd"]) {
        return said(ColumnRole::Speed, x);
    }
    if let Some(x) = has(&["gap", "clearance"]) {
        return said(ColumnRole::Gap, x);
    }
    if let Some(x) = has(&["spacing", "space", "distance"]) {
        return Some((
            ColumnRole::Spacing,
            format!("named '{x}': taken as front to front (the paper's spacing)"),
        ));
    }
    if let Some(x) = has(&["x", "y", "pos", "position", "odometer", "station"]) {
        return said(ColumnRole::Position, x);
    }
    if let Some(x) = has(&["t", "time", "timestamp", "sec", "secs", "seconds"]) {
        return said(ColumnRole::Time, x);
    }
    None
}

/// A sampled column's values.
struct Values<'a> {
    rows: &'a [Vec<f64>],
    col: usize,
}

impl Values<'_> {
    fn get(&self, r: usize) -> f64 {
        self.rows[r][self.col]
    }
    fn valid(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.rows.len())
            .map(|r| self.get(r))
            .filter(|v| v.is_finite())
    }
    fn count(&self) -> usize {
        self.valid().count()
    }
    /// Never decreasing (`1`) or never increasing (`-1`) over ≥ 3 values that are not all equal.
    fn monotone(&self) -> Option<i8> {
        let v: Vec<f64> = self.valid().collect();
        if v.len() < 3 || v.first() == v.last() {
            return None;
        }
        if v.windows(2).all(|w| w[1] >= w[0]) {
            Some(1)
        } else if v.windows(2).all(|w| w[1] <= w[0]) {
            Some(-1)
        } else {
            None
        }
    }
    /// The median step of a strictly increasing column whose steps are regular (4 in 5
    /// within ±25 % of the median): a clock.
    fn regular_step(&self) -> Option<f64> {
        let v: Vec<f64> = self.valid().collect();
        if v.len() < 3 || v.len() < self.rows.len() || !v.windows(2).all(|w| w[1] > w[0]) {
            return None;
        }
        let steps: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
        let m = median(steps.clone())?;
        let near = steps.iter().filter(|&&s| (s - m).abs() <= 0.25 * m).count();
        (near * 5 >= steps.len() * 4).then_some(m)
    }
}

/// The median of finite values (`None` when there is none).
pub(super) fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Does column `c` follow the time derivative of column `of` (central differences): the median
/// absolute difference within 0.2 + 25 % of the median |c|? (Speed from position, acceleration
/// from speed.)
fn is_rate_of(rows: &[Vec<f64>], time: usize, of: usize, c: usize) -> bool {
    let mut err = Vec::new();
    let mut size = Vec::new();
    for r in 1..rows.len().saturating_sub(1) {
        let dt = rows[r + 1][time] - rows[r - 1][time];
        let d = (rows[r + 1][of] - rows[r - 1][of]) / dt;
        if dt > 0.0 && d.is_finite() && rows[r][c].is_finite() {
            err.push((d.abs() - rows[r][c].abs()).abs());
            size.push(rows[r][c].abs());
        }
    }
    if err.len() < 5 {
        return false;
    }
    match (median(err), median(size)) {
        (Some(e), Some(s)) => e <= 0.2 + 0.25 * s,
        _ => false,
    }
}

/// Detects every column's role from a file's beginning (`head`: any prefix holding the header
/// and some data lines; [`SAMPLE_ROWS`] of them are looked at):
///
/// 1. by name ([`ColumnRole`]'s words: `t`/`time`, `v`/`speed`/`vel`, `gap`, `spacing`,
///    `x`/`pos`, `a`/`acc`/`accel`; `dv`, `headway`, `length`, `id` are not one car's value);
/// 2. a column no name calls time that increases in regular steps is the time (the first one);
/// 3. columns the name leaves open: one whose values follow the rate of change of a position
///    is a speed, of a speed an acceleration; one that only increases (or only decreases) is a
///    position; one that is never negative is a speed; anything else is unknown;
/// 4. a gap or spacing column of car k with positions of cars k − 1 and k: |X(k−1) − X(k)|
///    minus it is about 0 → spacing (front to front), 1.5–30 m → gap (bumper to bumper; the
///    difference is the car ahead's length).
pub fn detect_columns(head: &str, file_name: &str) -> ColumnGuess {
    let Some((h, rows)) = sample_rows(head, SAMPLE_ROWS) else {
        return ColumnGuess {
            file_name: file_name.to_string(),
            headerless: false,
            columns: Vec::new(),
            time_column: None,
            speed_columns: Vec::new(),
            rows_seen: 0,
        };
    };
    let n = h.names.len();
    let vals = |c: usize| Values {
        rows: &rows,
        col: c,
    };
    let mut roles: Vec<Option<(ColumnRole, String)>> = h
        .names
        .iter()
        .map(|name| {
            if h.headerless {
                None
            } else {
                role_from_name(name)
            }
        })
        .collect();
    // 2. The time: the first named one, else the first regular clock.
    let mut time = roles
        .iter()
        .position(|r| matches!(r, Some((ColumnRole::Time, _))));
    if let Some(t) = time {
        for r in roles.iter_mut().skip(t + 1) {
            if matches!(r, Some((ColumnRole::Time, _))) {
                *r = Some((ColumnRole::Unknown, "a second time column".into()));
            }
        }
    } else if let Some(c) = (0..n).find(|&c| roles[c].is_none() && vals(c).regular_step().is_some())
    {
        let step = vals(c).regular_step().unwrap_or(0.0);
        roles[c] = Some((
            ColumnRole::Time,
            format!("increases in regular steps of {}", short(step)),
        ));
        time = Some(c);
    }
    // 3. Columns the name leaves open, from their values.
    let open: Vec<usize> = (0..n).filter(|&c| roles[c].is_none()).collect();
    for &c in &open {
        if vals(c).count() == 0 {
            roles[c] = Some((ColumnRole::Unknown, "no number in the first lines".into()));
        } else if vals(c).monotone().is_some() {
            roles[c] = Some((
                ColumnRole::Position,
                "only increases (or only decreases): a position".into(),
            ));
        }
    }
    let with = |roles: &[Option<(ColumnRole, String)>], want: ColumnRole| -> Vec<usize> {
        (0..n)
            .filter(|&c| matches!(&roles[c], Some((r, _)) if *r == want))
            .collect()
    };
    // A speed that only grew in the first lines (a start) is told from a position by its
    // values following a position's rate of change.
    let by_value: Vec<usize> = with(&roles, ColumnRole::Position)
        .into_iter()
        .filter(|c| open.contains(c))
        .collect();
    for &c in &open {
        if roles[c].is_some() && !by_value.contains(&c) {
            continue;
        }
        let Some(t) = time else { break };
        let rate = |of: &[usize]| {
            of.iter()
                .copied()
                .find(|&p| p != c && is_rate_of(&rows, t, p, c))
                .map(|p| h.names[p].clone())
        };
        if let Some(p) = rate(&with(&roles, ColumnRole::Position)) {
            roles[c] = Some((
                ColumnRole::Speed,
                format!("follows the rate of change of position '{p}'"),
            ));
        } else if let Some(s) = rate(&with(&roles, ColumnRole::Speed)) {
            roles[c] = Some((
                ColumnRole::Acceleration,
                format!("follows the rate of change of speed '{s}'"),
            ));
        }
    }
    for &c in &open {
        if roles[c].is_none() {
            roles[c] = Some(if vals(c).valid().all(|v| v >= 0.0) {
                (ColumnRole::Speed, "never negative: taken as a speed".into())
            } else {
                (
                    ColumnRole::Unknown,
                    "negative values: not a speed; pick its role".into(),
                )
            });
        }
    }
    let mut columns: Vec<DetectedColumn> = h
        .names
        .iter()
        .zip(roles)
        .map(|(name, r)| {
            let (role, why) = r.unwrap_or((ColumnRole::Unknown, String::new()));
            DetectedColumn {
                name: name.clone(),
                role,
                car: if h.headerless { None } else { car_number(name) },
                why,
            }
        })
        .collect();
    // 4. Gap or spacing, from the positions.
    let position_of = |columns: &[DetectedColumn], car: u32| {
        columns
            .iter()
            .position(|c| c.role == ColumnRole::Position && c.car == Some(car))
    };
    for i in 0..n {
        let c = &columns[i];
        if !matches!(c.role, ColumnRole::Gap | ColumnRole::Spacing) {
            continue;
        }
        let Some(k) = c.car.filter(|&k| k >= 2) else {
            continue;
        };
        let (Some(ahead), Some(own)) = (position_of(&columns, k - 1), position_of(&columns, k))
        else {
            continue;
        };
        let offsets: Vec<f64> = rows
            .iter()
            .map(|r| (r[ahead] - r[own]).abs() - r[i])
            .collect();
        let Some(d) = median(offsets) else { continue };
        let (xa, xo) = (&columns[ahead].name, &columns[own].name);
        let verdict = if d.abs() <= 0.5 {
            Some((
                ColumnRole::Spacing,
                format!("= |{xa} − {xo}|: front to front"),
            ))
        } else if (1.5..=30.0).contains(&d) {
            Some((
                ColumnRole::Gap,
                format!(
                    "= |{xa} − {xo}| − {} m: bumper to bumper (the car ahead's length)",
                    short(d)
                ),
            ))
        } else {
            None
        };
        if let Some((role, why)) = verdict {
            columns[i].role = role;
            columns[i].why = why;
        }
    }
    let speed_columns = car_order(&columns)
        .into_iter()
        .map(|i| columns[i].name.clone())
        .collect();
    ColumnGuess {
        file_name: file_name.to_string(),
        headerless: h.headerless,
        time_column: time.map(|t| columns[t].name.clone()),
        columns,
        speed_columns,
        rows_seen: rows.len(),
    }
}

/// The speed columns' indices in car order, car 1 (the leader) first: by the cars the names
/// number when every speed column has a different number; otherwise a column named `leader`
/// (or `lead`) first, then the others in file order.
pub fn car_order(columns: &[DetectedColumn]) -> Vec<usize> {
    let mut speeds: Vec<usize> = (0..columns.len())
        .filter(|&i| columns[i].role == ColumnRole::Speed)
        .collect();
    let cars: Vec<Option<u32>> = speeds.iter().map(|&i| columns[i].car).collect();
    let mut distinct: Vec<u32> = cars.iter().flatten().copied().collect();
    distinct.sort_unstable();
    distinct.dedup();
    if distinct.len() == speeds.len() && cars.iter().all(Option::is_some) {
        speeds.sort_by_key(|&i| columns[i].car);
    } else {
        let leads = |i: &usize| {
            let w = words(&columns[*i].name);
            !w.iter().any(|x| x == "leader" || x == "lead")
        };
        speeds.sort_by_key(leads);
    }
    speeds
}

/// The order of per-vehicle files (indices into `names`), car 1 first: by the numbers in the
/// file names when every name has a different one (`car03.csv`), else as given.
pub fn file_order(names: &[String]) -> Vec<usize> {
    let stem = |n: &str| {
        let base = n.rsplit(['/', '\\']).next().unwrap_or(n);
        base.rsplit_once('.').map_or(base, |(s, _)| s).to_string()
    };
    let nums: Vec<Option<u32>> = names.iter().map(|n| car_number(&stem(n))).collect();
    let mut distinct: Vec<u32> = nums.iter().flatten().copied().collect();
    distinct.sort_unstable();
    distinct.dedup();
    let mut order: Vec<usize> = (0..names.len()).collect();
    if distinct.len() == names.len() {
        order.sort_by_key(|&i| nums[i]);
    }
    order
}

/// A number in a few significant digits, for the reasons (`0.1`, `5.21`).
fn short(v: f64) -> String {
    let s = format!("{:.3}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_and_car_numbers() {
        assert_eq!(words("SpeedDoppler12"), ["speed", "doppler", "12"]);
        assert_eq!(words("v_follower"), ["v", "follower"]);
        assert_eq!(words("time (s)"), ["time", "s"]);
        assert_eq!(car_number("Spacing2"), Some(2));
        assert_eq!(car_number("car_03_v"), Some(3));
        assert_eq!(car_number("3"), None);
        assert_eq!(car_number("speed"), None);
    }

    #[test]
    fn names_say_the_role() {
        let r = |n: &str| role_from_name(n).map(|x| x.0);
        assert_eq!(r("Time"), Some(ColumnRole::Time));
        assert_eq!(r("SpeedDoppler1"), Some(ColumnRole::Speed));
        assert_eq!(r("Accel3"), Some(ColumnRole::Acceleration));
        assert_eq!(r("X4"), Some(ColumnRole::Position));
        assert_eq!(r("gap_2"), Some(ColumnRole::Gap));
        assert_eq!(r("Spacing2"), Some(ColumnRole::Spacing));
        assert_eq!(r("dv"), Some(ColumnRole::Unknown));
        assert_eq!(r("leader_length"), Some(ColumnRole::Unknown));
        assert_eq!(r("time_headway"), Some(ColumnRole::Unknown));
        assert_eq!(r("note"), None);
        assert!(names_time("time (s)") && names_time("t_s") && names_time("Timestamp"));
        assert!(!names_time("time_headway") && !names_time("dt") && !names_time("gap"));
    }
}
