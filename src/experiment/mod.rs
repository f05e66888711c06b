//! Generic experiment platoon CSV (Section 2.2): a time column and one speed column per car, in
//! platoon order (car 1 = leader first). The caller names the time column, picks the speed
//! columns by a list of names or a glob pattern, and gives the unit; the result is each car's
//! population s.d. of speed in m/s (the same measure as [`crate::ngsim::platoon`]).
//!
//! The delimiter is read from the first line (`,`, else `;`, else tab, else whitespace). A first
//! line whose fields are all numbers is data, and the columns are then named `1`, `2`, …
//! Empty cells and `NaN`/`NA` are missing values (skipped); any other text in a selected column
//! refuses the file with its line and column. Experiment files are small, so the whole file is
//! held in memory and the first problem refuses it; [`read_capped`] reads it in chunks, refusing
//! binary data on the first chunk and a file above the budget's bytes limit before it is held.

mod import;
mod options;
mod read;
mod roles;
mod table;

pub use import::{
    check_files, import_experiment, steady_window, window_inside, CarColumn, ExperimentFile,
    ExperimentImport, ExperimentOptions, ImportError, WindowSource, MAX_BRIDGED_STEPS,
    STANDSTILL_MPS, STEADY_BAND_MPS,
};
pub use options::{experiment_options, DETECT_BYTES};
pub use read::{check_text_start, read_capped, read_capped_file, ReadError, READ_CHUNK};
pub use roles::{
    car_number, car_order, detect_columns, file_order, names_time, ColumnGuess, ColumnRole,
    DetectedColumn, SAMPLE_ROWS,
};
pub use table::{platoon_csv_columns, read_columns, ColumnTable, TableColumn};

use crate::ngsim::mean_std;
use crate::ngsim::problem::{Problem, ProblemKind, ProblemLog};
use serde::{Deserialize, Serialize};

/// Unit of the speed columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpeedUnit {
    /// Metres per second.
    #[serde(rename = "m/s")]
    MetresPerSecond,
    /// Kilometres per hour.
    #[serde(rename = "km/h")]
    KilometresPerHour,
    /// Miles per hour.
    #[serde(rename = "mph")]
    MilesPerHour,
    /// Feet per second.
    #[serde(rename = "ft/s")]
    FeetPerSecond,
}

impl SpeedUnit {
    /// `m/s`, `mps`; `km/h`, `kmh`, `kph`; `mph`, `mi/h`; `ft/s`, `fps` (ignoring case).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "m/s" | "mps" | "ms" => Some(Self::MetresPerSecond),
            "km/h" | "kmh" | "kph" | "kmph" => Some(Self::KilometresPerHour),
            "mph" | "mi/h" => Some(Self::MilesPerHour),
            "ft/s" | "fps" | "ftps" => Some(Self::FeetPerSecond),
            _ => None,
        }
    }

    /// [`parse`](Self::parse), or the message that lists the units.
    pub fn parse_or_explain(s: &str) -> Result<Self, String> {
        Self::parse(s)
            .ok_or_else(|| format!("`{s}` is not a speed unit: use m/s, km/h, mph or ft/s"))
    }

    /// Metres per second in one unit (exact definitions: 1 mi = 1609.344 m, 1 ft = 0.3048 m).
    pub fn to_mps(self) -> f64 {
        match self {
            Self::MetresPerSecond => 1.0,
            Self::KilometresPerHour => 1.0 / 3.6,
            Self::MilesPerHour => 1609.344 / 3600.0,
            Self::FeetPerSecond => 0.3048,
        }
    }
}

/// Which columns hold the cars' speeds, in platoon order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedColumns {
    /// These names, in this order (matched ignoring case and surrounding spaces).
    Names(Vec<String>),
    /// Every column whose name matches this glob (`*` any run, `?` one character; ignoring
    /// case), in file order, except the time column.
    Pattern(String),
}

impl SpeedColumns {
    /// A comma-separated list of names, else a glob (`v*`): the CLI's `--speed-cols`.
    pub fn parse(text: &str) -> Self {
        if text.contains(',') {
            SpeedColumns::Names(text.split(',').map(|s| s.trim().to_string()).collect())
        } else {
            SpeedColumns::Pattern(text.to_string())
        }
    }
}

/// How to read the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlatoonCsvOptions {
    /// Shown in every message (`file:line:column: …`).
    pub file_name: String,
    /// Name of the time column.
    pub time_column: String,
    /// Which columns hold the cars' speeds.
    pub speed_columns: SpeedColumns,
    /// Unit of the speed columns.
    pub unit: SpeedUnit,
    /// Only samples with time in `[start, end]` (in the file's time unit) count.
    pub window: Option<(f64, f64)>,
}

/// The std curve of an experiment platoon (the CLI prints it: `{"cars","std":[..],...}`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StdCurve {
    /// Number of cars.
    pub cars: usize,
    /// Population s.d. of speed per car, car 1 (leader) first, m/s.
    pub std: Vec<f64>,
    /// Samples used per car.
    pub samples: Vec<usize>,
    /// The speed column of each car, car 1 first.
    pub columns: Vec<String>,
    /// Unit the speed columns were read in.
    pub unit: SpeedUnit,
    /// The time window `[A, B]` the std was taken over, s (`None`: the whole record).
    pub window: Option<(f64, f64)>,
}

/// The parsed platoon: the time column, speeds in m/s (NaN where missing) and the curve.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatoonCsv {
    /// Name of the time column.
    pub time_column: String,
    /// Sample times, in the file's time unit.
    pub time: Vec<f64>,
    /// `speeds[car][sample]`, m/s.
    pub speeds: Vec<Vec<f64>>,
    /// The std curve of the platoon.
    pub curve: StdCurve,
}

/// Case-insensitive glob match with `*` and `?`.
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.to_lowercase().chars().collect();
    let s: Vec<char> = name.to_lowercase().chars().collect();
    // Iterative matcher with one backtrack point for the last `*`.
    let (mut i, mut j, mut star, mut mark) = (0usize, 0usize, None::<usize>, 0usize);
    while j < s.len() {
        if i < p.len() && (p[i] == '?' || p[i] == s[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            mark = j;
            i += 1;
        } else if let Some(st) = star {
            i = st + 1;
            mark += 1;
            j = mark;
        } else {
            return false;
        }
    }
    while i < p.len() && p[i] == '*' {
        i += 1;
    }
    i == p.len()
}

/// Read an experiment platoon CSV and compute its std curve.
pub fn parse_platoon_csv(bytes: &[u8], opts: &PlatoonCsvOptions) -> Result<PlatoonCsv, Problem> {
    let log = ProblemLog::new(&opts.file_name);
    let mut table = read_columns(
        bytes,
        &opts.file_name,
        &opts.time_column,
        &[("speed", &opts.speed_columns)],
    )?;
    let cols = table.groups.remove(0);
    let k = opts.unit.to_mps();
    // The first negative speed in file order (line, then column).
    let negative =
        (0..table.time.len()).find_map(|s| cols.iter().find(|c| c.values[s] < 0.0).map(|c| (s, c)));
    if let Some((s, c)) = negative {
        return Err(log.make(
            ProblemKind::NegativeSpeed,
            table.lines[s],
            c.field,
            &format!("negative speed {} in column '{}'", c.values[s], c.name),
        ));
    }
    let time = table.time;
    let speeds: Vec<Vec<f64>> = cols
        .iter()
        .map(|c| c.values.iter().map(|v| v * k).collect())
        .collect();
    let in_window = |t: f64| opts.window.is_none_or(|(a, b)| t >= a && t <= b);
    let mut std = Vec::with_capacity(speeds.len());
    let mut samples = Vec::with_capacity(speeds.len());
    for (car, s) in speeds.iter().enumerate() {
        let vals: Vec<f64> = s
            .iter()
            .zip(&time)
            .filter(|(v, &t)| !v.is_nan() && in_window(t))
            .map(|(v, _)| *v)
            .collect();
        let Some((_, sd)) = mean_std(vals.iter().copied()) else {
            return Err(log.make(
                ProblemKind::MissingColumn,
                0,
                cols[car].field,
                &format!(
                    "column '{}' has no speed in the time window",
                    cols[car].name
                ),
            ));
        };
        std.push(sd);
        samples.push(vals.len());
    }
    Ok(PlatoonCsv {
        time_column: table.time_column,
        time,
        speeds,
        curve: StdCurve {
            cars: std.len(),
            std,
            samples,
            columns: cols.iter().map(|c| c.name.clone()).collect(),
            unit: opts.unit,
            window: opts.window,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("v*", "V12"));
        assert!(glob_match("car_?_speed", "car_3_speed"));
        assert!(!glob_match("car_?_speed", "car_13_speed"));
        assert!(glob_match("*speed*", "the speed of car"));
        assert!(!glob_match("v*", "time"));
        assert!(glob_match("*", ""));
    }

    #[test]
    fn units() {
        assert_eq!(SpeedUnit::parse("KM/H"), Some(SpeedUnit::KilometresPerHour));
        assert!((SpeedUnit::MilesPerHour.to_mps() - 0.44704).abs() < 1e-12);
        assert_eq!(SpeedUnit::parse("knots"), None);
    }
}
