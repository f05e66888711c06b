//! The column reader of experiment CSVs: the header (or its absence), the delimiter, and the
//! columns asked for, each value checked with its line and column.

use super::{glob_match, SpeedColumns};
use crate::ngsim::number::{self, Fields};
use crate::ngsim::problem::{Problem, ProblemKind, ProblemLog};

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
pub(super) struct Header {
    pub delim: Option<u8>,
    pub names: Vec<String>,
    pub headerless: bool,
    pub fields: usize,
}

pub(super) fn header(first: &str) -> Header {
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
    check_picks(&names, time_idx, &picked, groups)
        .map_err(|m| log.make(ProblemKind::MissingColumn, first_no, 0, &m))?;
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

/// Refuses a selection that would read one column twice: a name the header holds more than
/// once (which of them?), the time column picked again, or one column picked twice (in one
/// group or across groups). The message names the columns and their fields.
fn check_picks(
    names: &[String],
    time_idx: usize,
    picked: &[(&str, Vec<usize>)],
    groups: &[(&str, &SpeedColumns)],
) -> Result<(), String> {
    let fields_named = |i: usize| -> Vec<usize> {
        (0..names.len())
            .filter(|&k| names[k].eq_ignore_ascii_case(&names[i]))
            .collect()
    };
    let listed = |f: &[usize]| {
        f.iter()
            .map(|k| (k + 1).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    // A name picked must stand once in the header.
    let one_named = |i: usize, so: &str| {
        let same = fields_named(i);
        if same.len() > 1 {
            return Err(format!(
                "the header has {} columns named '{}' (fields {}): rename them so {so}",
                same.len(),
                names[i],
                listed(&same)
            ));
        }
        Ok(())
    };
    let mut chosen: Vec<(usize, String)> = vec![(time_idx, "time".to_string())];
    for ((role, idx), (_, cols)) in picked.iter().zip(groups) {
        let named = matches!(cols, SpeedColumns::Names(_));
        for (n, &i) in idx.iter().enumerate() {
            let what = if idx.len() > 1 {
                format!("{role} {}", n + 1)
            } else {
                role.to_string()
            };
            if named {
                one_named(i, "each is picked once")?;
            }
            if let Some((_, before)) = chosen.iter().find(|(k, _)| *k == i) {
                return Err(format!(
                    "column '{}' (field {}) is picked as {before} and again as {what}: each column is one car's series",
                    names[i],
                    i + 1
                ));
            }
            chosen.push((i, what));
        }
    }
    one_named(time_idx, "the time column is one")
}

/// The first line's [`Header`] and the values of up to `max_rows` data lines of `head` (a
/// file's beginning): `rows[r][c]`, NaN where a cell is empty or not a number. A last line
/// without its line end (the beginning may cut it) is left out. For [`super::detect_columns`].
pub(super) fn sample_rows(head: &str, max_rows: usize) -> Option<(Header, Vec<Vec<f64>>)> {
    let head = head.strip_prefix('\u{feff}').unwrap_or(head);
    let complete = match head.rfind('\n') {
        Some(i) => &head[..i],
        None => head,
    };
    let mut lines = complete
        .split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .filter(|l| !l.trim().is_empty());
    let first = lines.next()?;
    let h = header(first);
    let mut f = Fields::new();
    let mut rows = Vec::new();
    let data = h.headerless.then_some(first).into_iter().chain(lines);
    for line in data.take(max_rows) {
        split(line.as_bytes(), h.delim, &mut f);
        rows.push(
            (0..h.names.len())
                .map(|i| {
                    if i < f.n {
                        number::parse_f64(f.get(line.as_bytes(), i)).unwrap_or(f64::NAN)
                    } else {
                        f64::NAN
                    }
                })
                .collect(),
        );
    }
    Some((h, rows))
}
