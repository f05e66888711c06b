//! Generic experiment platoon CSV (Section 2.2): a time column and one speed column per car, in
//! platoon order (car 1 = leader first). The caller names the time column, picks the speed
//! columns by a list of names or a glob pattern, and gives the unit; the result is each car's
//! population s.d. of speed in m/s (the same measure as [`super::platoon`]).
//!
//! The delimiter is read from the first line (`,`, else `;`, else tab, else whitespace). A first
//! line whose fields are all numbers is data, and the columns are then named `1`, `2`, …
//! Empty cells and `NaN`/`NA` are missing values (skipped); any other text in a selected column
//! refuses the file with its line and column. Experiment files are small, so the whole file is
//! held in memory and the first problem refuses it; [`read_capped`] reads it in chunks, refusing
//! binary data on the first chunk and a file above the budget's bytes limit before it is held.

use super::file::file_name;
use super::number::{self, Fields};
use super::platoon::mean_std;
use super::problem::{Problem, ProblemKind, ProblemLog};
use crate::budget::{BudgetError, Limit, Limits};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::Read;

/// Size of the chunks [`read_capped`] reads (the first one is checked for binary data).
pub const READ_CHUNK: usize = 1 << 20;

/// Why [`read_capped`] refused a file.
#[derive(Debug)]
pub enum ReadError {
    /// The file could not be read.
    Io(String, std::io::Error),
    /// Binary data in the first chunk.
    Problem(Problem),
    /// Larger than the bytes limit.
    TooLarge(Problem, BudgetError),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io(file, e) => write!(f, "{file}: {e}"),
            ReadError::Problem(p) | ReadError::TooLarge(p, _) => write!(f, "{}", p.message),
        }
    }
}

impl std::error::Error for ReadError {}

/// Refuses a file whose beginning (`head`, e.g. its first chunk) is not text: a NUL byte, a
/// control byte other than tab, CR, LF and form feed, or invalid UTF-8 (an incomplete character
/// at the very end of `head` is allowed: the chunk may cut it). The page checks the first slice
/// of a file with it before showing column names.
pub fn check_text_start(head: &[u8], file_name: &str) -> Result<(), Problem> {
    let log = ProblemLog::new(file_name);
    let line_of = |pos: usize| head[..pos].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
    if let Some(pos) = head
        .iter()
        .position(|&b| b < 0x20 && !matches!(b, b'\t' | b'\r' | b'\n' | 0x0c) || b == 0x7f)
    {
        let what = if head[pos] == 0 {
            "a NUL byte".to_string()
        } else {
            format!("control byte 0x{:02x}", head[pos])
        };
        return Err(log.make(
            ProblemKind::NotText,
            line_of(pos),
            0,
            &format!("binary data ({what}); an experiment file is CSV text"),
        ));
    }
    if let Err(e) = std::str::from_utf8(head) {
        if e.error_len().is_some() {
            return Err(log.make(
                ProblemKind::NotText,
                line_of(e.valid_up_to()),
                0,
                "not UTF-8 text; an experiment file is CSV text",
            ));
        }
    }
    Ok(())
}

/// Reads an experiment CSV from `reader` in [`READ_CHUNK`] chunks: refused on the first chunk
/// when it is binary ([`check_text_start`]) and as soon as it passes `limits.bytes`, so an
/// endless stream (a random device) costs at most that much memory.
pub fn read_capped(
    mut reader: impl Read,
    file_name: &str,
    limits: &Limits,
) -> Result<Vec<u8>, ReadError> {
    let io = |e| ReadError::Io(file_name.to_string(), e);
    let mut bytes = Vec::new();
    let mut chunk = vec![0u8; READ_CHUNK];
    let mut first = true;
    loop {
        let k = match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(k) => k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        if first {
            check_text_start(&chunk[..k], file_name).map_err(ReadError::Problem)?;
            first = false;
        }
        let size = (bytes.len() + k) as u128;
        if let Err(e) = limits.check_count(Limit::Bytes, file_name, size) {
            let e = BudgetError {
                detail: " read so far".into(),
                ..e
            };
            let p = ProblemLog::new(file_name).make(ProblemKind::FileTooLarge, 0, 0, &e.message());
            return Err(ReadError::TooLarge(p, e));
        }
        bytes.extend_from_slice(&chunk[..k]);
    }
    Ok(bytes)
}

/// Opens `path` and reads it with [`read_capped`] (a regular file's size is checked before
/// the first byte is read); a file that cannot be opened is named by its path, problems in it
/// by [`file_name`]. The one way the
/// CLI and the Python package read an experiment, reference or platoon file.
pub fn read_capped_file(path: &std::path::Path, limits: &Limits) -> Result<Vec<u8>, ReadError> {
    let name = file_name(path);
    let file =
        std::fs::File::open(path).map_err(|e| ReadError::Io(path.display().to_string(), e))?;
    if let Ok(m) = file.metadata() {
        if m.is_file() {
            if let Err(e) = limits.check_count(Limit::Bytes, &name, m.len() as u128) {
                let p = ProblemLog::new(&name).make(ProblemKind::FileTooLarge, 0, 0, &e.message());
                return Err(ReadError::TooLarge(p, e));
            }
        }
    }
    read_capped(file, &name, limits)
}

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

fn split(line: &[u8], delim: Option<u8>, f: &mut Fields) {
    match delim {
        Some(d) => number::split_delimited(line, d, f),
        None => number::split_whitespace(line, f),
    }
}

/// The column names of an experiment CSV as [`parse_platoon_csv`] reads them, from its
/// beginning (any prefix holding the first non-blank line): the header cells, or `1`, `2`, …
/// when that line is data. Empty when there is no such line. For the page's column pickers.
pub fn platoon_csv_columns(head: &str) -> Vec<String> {
    let head = head.strip_prefix('\u{feff}').unwrap_or(head);
    head.split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .find(|l| !l.trim().is_empty())
        .map_or_else(Vec::new, |first| header(first).names)
}

/// What the first line says: the delimiter, the column names, whether the line is data (then
/// the names are `1`, `2`, …) and how many fields it has (names stop at
/// [`number::MAX_FIELDS`]).
struct Header {
    delim: Option<u8>,
    names: Vec<String>,
    headerless: bool,
    fields: usize,
}

fn header(first: &str) -> Header {
    let delim = [b',', b';', b'\t']
        .into_iter()
        .find(|d| first.as_bytes().contains(d));
    let mut f = Fields::new();
    split(first.as_bytes(), delim, &mut f);
    let ncols = f.n.min(number::MAX_FIELDS);
    let cells: Vec<&str> = (0..ncols)
        .map(|i| std::str::from_utf8(f.get(first.as_bytes(), i)).unwrap_or(""))
        .collect();
    let headerless = cells
        .iter()
        .all(|c| number::parse_f64(c.as_bytes()).is_some());
    let names = if headerless {
        (1..=ncols).map(|i| i.to_string()).collect()
    } else {
        cells.iter().map(|c| c.trim().to_string()).collect()
    };
    Header {
        delim,
        names,
        headerless,
        fields: f.n,
    }
}

/// Columns read from an experiment CSV by [`read_columns`]: the time column and, per group of
/// columns asked for, each column's name, field number and values (NaN where missing).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnTable {
    /// Name of the time column.
    pub time_column: String,
    /// Sample times, in the file's time unit.
    pub time: Vec<f64>,
    /// The file's line number of each sample.
    pub lines: Vec<u64>,
    /// `groups[g][c]`: column `c` of group `g`.
    pub groups: Vec<Vec<TableColumn>>,
}

/// One column of a [`ColumnTable`].
#[derive(Debug, Clone, PartialEq)]
pub struct TableColumn {
    /// Column name as in the header.
    pub name: String,
    /// 1-based field number (the column of `file:line:column` messages).
    pub field: u32,
    /// Values as written; NaN for empty cells and `NaN`/`NA`.
    pub values: Vec<f64>,
}

/// Reads the time column and groups of columns (each picked by names or a glob; `role` names
/// the group in messages, e.g. `speed`, `gap`) from an experiment CSV. Times must not decrease;
/// empty cells and `NaN`/`NA` are missing values (NaN); any other text in a selected column
/// refuses the file with its line and column.
pub fn read_columns(
    bytes: &[u8],
    file_name: &str,
    time_column: &str,
    groups: &[(&str, &SpeedColumns)],
) -> Result<ColumnTable, Problem> {
    let log = ProblemLog::new(file_name);
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64
            + 1;
        log.make(ProblemKind::NotText, line, 0, "not UTF-8 text")
    })?;
    if let Some(pos) = text.bytes().position(|b| b == 0) {
        let line = text.as_bytes()[..pos]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64
            + 1;
        return Err(log.make(ProblemKind::NotText, line, 0, "binary data (a NUL byte)"));
    }
    let mut lines = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i as u64 + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((first_no, first)) = lines.next() else {
        return Err(log.make(ProblemKind::EmptyFile, 0, 0, "the file is empty"));
    };
    let Header {
        delim,
        names,
        headerless,
        fields,
    } = header(first);
    if fields > number::MAX_FIELDS {
        return Err(log.make(
            ProblemKind::WrongColumnCount,
            first_no,
            0,
            &format!("{fields} columns; at most {} are read", number::MAX_FIELDS),
        ));
    }
    let ncols = names.len();
    let mut f = Fields::new();
    let find = |want: &str| {
        names
            .iter()
            .position(|n| n.eq_ignore_ascii_case(want.trim()))
    };
    let available = || names.join(", ");
    let time_idx = find(time_column).ok_or_else(|| {
        log.make(
            ProblemKind::MissingColumn,
            first_no,
            0,
            &format!(
                "no time column '{}'; the columns are: {}",
                time_column,
                available()
            ),
        )
    })?;
    let mut picked: Vec<(&str, Vec<usize>)> = Vec::new();
    for (role, cols) in groups {
        let idx: Vec<usize> = match cols {
            SpeedColumns::Names(list) => list
                .iter()
                .map(|n| {
                    find(n).ok_or_else(|| {
                        log.make(
                            ProblemKind::MissingColumn,
                            first_no,
                            0,
                            &format!("no {role} column '{n}'; the columns are: {}", available()),
                        )
                    })
                })
                .collect::<Result<_, _>>()?,
            SpeedColumns::Pattern(p) => (0..ncols)
                .filter(|&i| i != time_idx && glob_match(p, &names[i]))
                .collect(),
        };
        if idx.is_empty() {
            return Err(log.make(
                ProblemKind::MissingColumn,
                first_no,
                0,
                &format!(
                    "no {role} column selected; the columns are: {}",
                    available()
                ),
            ));
        }
        picked.push((role, idx));
    }
    let mut time = Vec::new();
    let mut line_nos = Vec::new();
    let mut values: Vec<Vec<Vec<f64>>> = picked
        .iter()
        .map(|(_, idx)| vec![Vec::new(); idx.len()])
        .collect();
    let mut data: Vec<(u64, &str)> = Vec::new();
    if headerless {
        data.push((first_no, first));
    }
    data.extend(lines);
    for (no, line) in data {
        split(line.as_bytes(), delim, &mut f);
        if f.n != ncols {
            return Err(log.make(
                ProblemKind::WrongColumnCount,
                no,
                0,
                &format!("{} fields, the header has {ncols}", f.n),
            ));
        }
        let cell = |i: usize| f.get(line.as_bytes(), i);
        let t = number::parse_f64(cell(time_idx)).ok_or_else(|| {
            log.make(
                ProblemKind::BadNumber,
                no,
                time_idx as u32 + 1,
                &format!("time {} is not a number", number::show(cell(time_idx))),
            )
        })?;
        if let Some(&prev) = time.last() {
            if t < prev {
                return Err(log.make(
                    ProblemKind::FramesOutOfOrder,
                    no,
                    time_idx as u32 + 1,
                    &format!("time {t} is earlier than {prev} on the line before"),
                ));
            }
        }
        time.push(t);
        line_nos.push(no);
        for ((role, idx), out) in picked.iter().zip(values.iter_mut()) {
            for (&i, col) in idx.iter().zip(out.iter_mut()) {
                let c = cell(i);
                let v = if c.is_empty()
                    || c.eq_ignore_ascii_case(b"nan")
                    || c.eq_ignore_ascii_case(b"na")
                {
                    f64::NAN
                } else {
                    number::parse_f64(c).ok_or_else(|| {
                        log.make(
                            ProblemKind::BadNumber,
                            no,
                            i as u32 + 1,
                            &format!(
                                "{role} {} of column '{}' is not a number",
                                number::show(c),
                                names[i]
                            ),
                        )
                    })?
                };
                col.push(v);
            }
        }
    }
    if time.is_empty() {
        return Err(log.make(ProblemKind::HeaderOnly, first_no, 0, "a header but no data"));
    }
    let groups = picked
        .iter()
        .zip(values)
        .map(|((_, idx), vals)| {
            idx.iter()
                .zip(vals)
                .map(|(&i, values)| TableColumn {
                    name: names[i].clone(),
                    field: i as u32 + 1,
                    values,
                })
                .collect()
        })
        .collect();
    Ok(ColumnTable {
        time_column: names[time_idx].clone(),
        time,
        lines: line_nos,
        groups,
    })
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
    fn text_starts_and_capped_reads() {
        // "é" cut after its first byte at the end of a chunk is text; inside it is not.
        assert!(check_text_start("t,v\n1,é".as_bytes(), "f.csv").is_ok());
        assert!(check_text_start(&"t,v\n1,é".as_bytes()[..8], "f.csv").is_ok());
        let e = check_text_start(b"t,v\n\xc3(", "f.csv").unwrap_err();
        assert_eq!(
            e.message,
            "f.csv:2: not UTF-8 text; an experiment file is CSV text"
        );
        let e = check_text_start(b"t\tv\r\n1\x1b", "f.csv").unwrap_err();
        assert_eq!(e.kind, ProblemKind::NotText);
        assert!(
            e.message
                .starts_with("f.csv:2: binary data (control byte 0x1b)"),
            "{e:?}"
        );
        let limits = Limits {
            bytes: 10,
            ..Limits::default()
        };
        assert_eq!(
            read_capped(&b"0123456789"[..], "f.csv", &limits)
                .unwrap()
                .len(),
            10
        );
        let e = read_capped(&b"0123456789a"[..], "f.csv", &limits).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "f.csv: 11 bytes read so far is more than the limit of 10 bytes ({}); to raise it: --limit bytes=N",
                Limit::Bytes.why()
            )
        );
    }

    #[test]
    fn units() {
        assert_eq!(SpeedUnit::parse("KM/H"), Some(SpeedUnit::KilometresPerHour));
        assert!((SpeedUnit::MilesPerHour.to_mps() - 0.44704).abs() < 1e-12);
        assert_eq!(SpeedUnit::parse("knots"), None);
    }
}
