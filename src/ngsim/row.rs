//! Row parsing, the second layer of the reader: one line in, one [`Row`] (SI units) or a
//! recorded problem out.
//!
//! The first non-blank line decides the format: a header line (the portal CSV) is mapped to
//! columns by name, else 18 or 24 whitespace-separated numbers are the text format. Every
//! message about a line's content is written here ([`RecordReader::describe`]), and
//! [`LoadLog`] counts skipped lines and refuses a file in which bad lines dominate.

use super::columns::{self, Col, Format, NCOL, TEXT_LAYOUT};
use super::lines::FrameError;
use super::number::{self, Fields};
use super::problem::{LoadError, ProblemKind, ProblemLog};

/// Feet to metres (exact, international foot).
pub const FT: f64 = 0.3048;

/// After this many bad lines, the load is refused once bad lines outnumber good rows.
const BAD_LINES_BEFORE_REFUSAL: u64 = 1000;

/// No column: the `colmap` entry of a column the file does not have.
const NONE: u8 = u8::MAX;

/// The problem log of a load with the line being read and the line counts.
pub(crate) struct LoadLog {
    /// Every problem recorded so far.
    pub log: ProblemLog,
    /// The line being read (1-based).
    pub line: u64,
    /// True while reading a final line that had no line end.
    pub last: bool,
    /// Lines read after the format was decided, blank lines not counted.
    pub data_lines: u64,
    /// Rows that passed every check.
    pub good_rows: u64,
    /// Lines skipped.
    pub bad_lines: u64,
}

impl LoadLog {
    /// An empty log whose messages name `file_name`.
    pub fn new(file_name: &str) -> Self {
        Self {
            log: ProblemLog::new(file_name),
            line: 0,
            last: false,
            data_lines: 0,
            good_rows: 0,
            bad_lines: 0,
        }
    }

    /// The refusal of the load: a `kind` problem at `line:column`.
    pub fn refuse(&self, kind: ProblemKind, line: u64, column: u32, text: String) -> LoadError {
        LoadError {
            problem: self.log.make(kind, line, column, &text),
        }
    }

    /// A skipped line: count it, and refuse when bad lines dominate.
    pub fn skip(&mut self, kind: ProblemKind, column: u32, text: String) -> Result<(), LoadError> {
        let n = self.line;
        let kind = if self.last
            && matches!(kind, ProblemKind::WrongColumnCount | ProblemKind::BadNumber)
        {
            ProblemKind::TruncatedLastLine
        } else {
            kind
        };
        let last = self.last;
        self.log.add(kind, n, column, || {
            if last {
                format!("the last line has no line end and does not parse ({text}): the file seems cut; line skipped")
            } else {
                format!("{text}; line skipped")
            }
        });
        self.bad_lines += 1;
        if self.bad_lines > BAD_LINES_BEFORE_REFUSAL && self.bad_lines > self.good_rows {
            let first = self
                .log
                .first_of_skips()
                .unwrap_or_else(|| "(none kept)".to_string());
            return Err(self.refuse(
                ProblemKind::TooManyBadLines,
                n,
                0,
                format!(
                    "{} bad lines and only {} valid rows: this does not look like NGSIM data; first problem: {}",
                    self.bad_lines, self.good_rows, first
                ),
            ));
        }
        Ok(())
    }

    /// The refusal for a framing error (binary input, a line too long).
    pub fn frame_error(&self, e: FrameError) -> LoadError {
        match e {
            FrameError::TooLong { line } => self.refuse(
                ProblemKind::LineTooLong,
                line,
                0,
                format!(
                    "line longer than {} bytes without a line end (lines must end with \\n or \\r\\n)",
                    super::lines::MAX_LINE
                ),
            ),
            FrameError::Binary { line, column, byte } => self.refuse(
                ProblemKind::NotText,
                line,
                column as u32,
                format!(
                    "binary data, not a text file (byte {column} of the line is 0x{byte:02x}); expected an NGSIM \
                     text file or the portal CSV"
                ),
            ),
        }
    }
}

/// One parsed row, in SI units (m, m/s, m/s², s).
pub(crate) struct Row {
    pub vid: u32,
    pub frame: u32,
    pub total_frames: u32,
    pub global_time: Option<u64>,
    pub x: f32,
    pub y: f32,
    pub length: f32,
    pub width: f32,
    pub class: u8,
    pub v: f32,
    pub a: f32,
    pub lane: u8,
    pub preceding: u32,
    pub following: u32,
    /// Space_Headway: front-to-front spacing to the preceding vehicle, m.
    pub space_headway: f32,
    /// Time_Headway, s; infinite for the file's 9999.99 (stopped).
    pub time_headway: f32,
}

/// Why a row was rejected: the kind and the column (the message is written later).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bad {
    kind: ProblemKind,
    col: Col,
}

/// Numeric columns the store does not keep: only checked to look numeric.
const UNUSED: [Col; 8] = [
    Col::GlobalX,
    Col::GlobalY,
    Col::OZone,
    Col::DZone,
    Col::IntId,
    Col::SectionId,
    Col::Direction,
    Col::Movement,
];

fn is_integer(c: Col) -> bool {
    matches!(
        c,
        Col::VehicleId
            | Col::FrameId
            | Col::TotalFrames
            | Col::GlobalTime
            | Col::VClass
            | Col::LaneId
            | Col::Preceding
            | Col::Following
    )
}

/// The file's layout (decided by its first non-blank line) and the fields of the current line.
pub(crate) struct RecordReader {
    format: Option<Format>,
    delim: Option<u8>,
    header_lower: Vec<u8>,
    colmap: [u8; NCOL],
    ncols: usize,
    fields: Fields,
    has_unused: bool,
}

impl RecordReader {
    /// A reader that has not seen a line yet.
    pub fn new() -> Self {
        Self {
            format: None,
            delim: None,
            header_lower: Vec::new(),
            colmap: [NONE; NCOL],
            ncols: 0,
            fields: Fields::new(),
            has_unused: false,
        }
    }

    /// The format, once the first non-blank line decided it.
    pub fn format(&self) -> Option<Format> {
        self.format
    }

    /// True until the first non-blank line decided the format.
    pub fn detecting(&self) -> bool {
        self.format.is_none()
    }

    /// One line (without its line end): the row it holds, or `None` when it holds none (blank,
    /// the header, or skipped with a problem recorded).
    #[inline(always)]
    pub fn line(&mut self, l: &[u8], log: &mut LoadLog) -> Result<Option<Row>, LoadError> {
        if l.iter().all(|&b| b == b' ' || b == b'\t' || b == b'\r') {
            let n = log.line;
            log.log
                .add(ProblemKind::BlankLine, n, 0, || "blank line skipped".into());
            return Ok(None);
        }
        if self.format.is_none() && !self.detect(l, log)? {
            return Ok(None);
        }
        self.data_line(l, log)
    }

    /// The first non-blank line decides the format. Returns true when the line is data.
    fn detect(&mut self, l: &[u8], log: &mut LoadLog) -> Result<bool, LoadError> {
        let n = log.line;
        if let Some(column) = super::lines::binary_at(l) {
            let byte = l.get(column - 1).copied().unwrap_or(0);
            return Err(log.frame_error(FrameError::Binary {
                line: n,
                column,
                byte,
            }));
        }
        let first = l
            .iter()
            .copied()
            .find(|&b| b != b' ' && b != b'\t')
            .unwrap_or(b' ');
        if first.is_ascii_alphabetic() || first == b'"' || first == b'_' {
            self.header(l, log)?;
            return Ok(false);
        }
        number::split_whitespace(l, &mut self.fields);
        // 18 fields: the freeway text files; 24: the arterial ones (Lankershim, Peachtree), with
        // O_Zone..Movement between Lane_ID and Preceding, i.e. the portal order without Location.
        let layout: &[Col] = match self.fields.n {
            18 => &TEXT_LAYOUT,
            24 => &columns::ALL[..24],
            _ => &[],
        };
        if layout.is_empty() {
            let text = if l.contains(&b',') {
                "comma-separated data without a header line; the portal CSV starts with a header \
                 (Vehicle_ID,Frame_ID,...,Location)"
                    .to_string()
            } else {
                format!(
                    "the first line has {} whitespace-separated fields; the NGSIM text format has 18 \
                     (Vehicle_ID Frame_ID ... Time_Headway), or 24 for the arterial files, and the \
                     portal CSV a header line",
                    self.fields.n
                )
            };
            return Err(log.refuse(ProblemKind::UnknownFormat, n, 0, text));
        }
        self.format = Some(Format::NgsimText);
        self.delim = None;
        self.ncols = layout.len();
        for (i, c) in layout.iter().enumerate() {
            self.colmap[*c as usize] = i as u8;
        }
        self.has_unused = UNUSED.iter().any(|c| self.colmap[*c as usize] != NONE);
        Ok(true)
    }

    /// A header line: map names (ignoring case) to columns.
    fn header(&mut self, l: &[u8], log: &mut LoadLog) -> Result<(), LoadError> {
        let n = log.line;
        let delim = [b',', b'\t', b';'].into_iter().find(|d| l.contains(d));
        match delim {
            Some(d) => number::split_delimited(l, d, &mut self.fields),
            None => number::split_whitespace(l, &mut self.fields),
        }
        let nf = self.fields.n;
        if nf > number::MAX_FIELDS {
            return Err(log.refuse(
                ProblemKind::UnknownFormat,
                n,
                0,
                format!("header line with {nf} fields; NGSIM files have at most 25"),
            ));
        }
        let mut colmap = [NONE; NCOL];
        let mut known = 0;
        for i in 0..nf {
            let name = self.fields.get(l, i);
            let lower = name.to_ascii_lowercase();
            let found = columns::ALL
                .iter()
                .position(|c| columns::name(*c).as_bytes().eq_ignore_ascii_case(&lower));
            match found {
                Some(ci) => {
                    if colmap[ci] != NONE {
                        let prev = colmap[ci] as usize + 1;
                        return Err(log.refuse(
                            ProblemKind::DuplicateColumn,
                            n,
                            i as u32 + 1,
                            format!(
                                "column {} {} repeats column {} of the header",
                                i + 1,
                                number::show(name),
                                prev
                            ),
                        ));
                    }
                    colmap[ci] = i as u8;
                    known += 1;
                    if name != columns::NAMES[ci].as_bytes() {
                        let shown = number::show(name);
                        log.log
                            .add(ProblemKind::ColumnNameCase, n, i as u32 + 1, || {
                                format!(
                                "header {} (column {}) read as {} (names are matched ignoring case)",
                                shown,
                                i + 1,
                                columns::NAMES[ci]
                            )
                            });
                    }
                }
                None => {
                    let shown = number::show(name);
                    log.log
                        .add(ProblemKind::UnknownColumn, n, i as u32 + 1, || {
                            format!("unknown column {} (column {}) ignored", shown, i + 1)
                        });
                }
            }
        }
        if known == 0 {
            let shown = number::show(l);
            return Err(log.refuse(
                ProblemKind::UnknownFormat,
                n,
                0,
                format!(
                    "the header line {shown} names no NGSIM column; expected the portal header \
                     (Vehicle_ID,Frame_ID,...,Location) or the 18-column text format"
                ),
            ));
        }
        let missing: Vec<&str> = columns::REQUIRED
            .iter()
            .filter(|c| colmap[**c as usize] == NONE)
            .map(|c| columns::name(*c))
            .collect();
        if !missing.is_empty() {
            return Err(log.refuse(
                ProblemKind::MissingColumn,
                n,
                0,
                format!("the header lacks the column(s) {}", missing.join(", ")),
            ));
        }
        for c in columns::ALL {
            if colmap[c as usize] == NONE && columns::is_used(c) {
                log.log.add(ProblemKind::MissingOptionalColumn, n, 0, || {
                    format!(
                        "the header has no {} column; its default is used",
                        columns::name(c)
                    )
                });
            }
        }
        self.colmap = colmap;
        self.ncols = nf;
        self.delim = delim;
        self.format = Some(Format::PortalCsv);
        self.header_lower = l.to_ascii_lowercase();
        self.has_unused = UNUSED.iter().any(|c| self.colmap[*c as usize] != NONE);
        Ok(())
    }

    /// Field `c` of line `l` (split by the last [`RecordReader::line`]); `None` when the file
    /// has no such column.
    #[inline(always)]
    pub fn field<'a>(&self, l: &'a [u8], c: Col) -> Option<&'a [u8]> {
        let i = self.colmap[c as usize];
        if i == NONE {
            None
        } else {
            Some(self.fields.get(l, i as usize))
        }
    }

    /// The 1-based field number of column `c` in the file, 0 when absent (for messages).
    pub fn column_of(&self, c: Col) -> u32 {
        let i = self.colmap[c as usize];
        if i == NONE {
            0
        } else {
            u32::from(i) + 1
        }
    }

    /// A data line: split, count the fields, parse the row; a bad line is skipped with its
    /// message.
    #[inline(always)]
    fn data_line(&mut self, l: &[u8], log: &mut LoadLog) -> Result<Option<Row>, LoadError> {
        log.data_lines += 1;
        match self.delim {
            Some(d) => number::split_delimited(l, d, &mut self.fields),
            None => number::split_whitespace(l, &mut self.fields),
        }
        if self.fields.n != self.ncols {
            if !self.header_lower.is_empty() && l.eq_ignore_ascii_case(&self.header_lower) {
                log.skip(
                    ProblemKind::RepeatedHeader,
                    0,
                    "the header line again".into(),
                )?;
                return Ok(None);
            }
            if super::lines::binary_at(l).is_some() {
                log.skip(
                    ProblemKind::BinaryLine,
                    0,
                    "binary bytes in the line".into(),
                )?;
                return Ok(None);
            }
            let text = format!("{} fields, expected {}", self.fields.n, self.ncols);
            log.skip(ProblemKind::WrongColumnCount, 0, text)?;
            return Ok(None);
        }
        match self.parse_row(l) {
            Ok(r) => Ok(Some(r)),
            Err(rej) => {
                if !self.header_lower.is_empty() && l.eq_ignore_ascii_case(&self.header_lower) {
                    log.skip(
                        ProblemKind::RepeatedHeader,
                        0,
                        "the header line again".into(),
                    )?;
                    return Ok(None);
                }
                let (kind, text) = if super::lines::binary_at(l).is_some() {
                    (
                        ProblemKind::BinaryLine,
                        format!("binary bytes in {}", columns::name(rej.col)),
                    )
                } else {
                    (rej.kind, self.describe(l, rej))
                };
                let col = self.column_of(rej.col);
                log.skip(kind, col, text)?;
                Ok(None)
            }
        }
    }

    /// An integer field; absent (`None` column) or empty optional fields give `default`.
    #[inline(always)]
    fn get_uint(&self, l: &[u8], c: Col, max: u64, default: Option<u64>) -> Result<u64, Bad> {
        let bad = |kind| Bad { kind, col: c };
        match self.field(l, c) {
            None => default.ok_or(bad(ProblemKind::BadNumber)),
            Some(f) => match number::parse_uint(f) {
                Some(v) if v <= max => Ok(v),
                Some(_) => Err(bad(ProblemKind::ImplausibleValue)),
                None if f.is_empty() => default.ok_or(bad(ProblemKind::BadNumber)),
                None => Err(bad(ProblemKind::BadNumber)),
            },
        }
    }

    /// A float field; absent or empty optional fields give `default`.
    #[inline(always)]
    fn get_f64(&self, l: &[u8], c: Col, default: Option<f64>) -> Result<f64, Bad> {
        let bad = Bad {
            kind: ProblemKind::BadNumber,
            col: c,
        };
        match self.field(l, c) {
            None => default.ok_or(bad),
            Some(f) => match number::parse_f64(f) {
                Some(v) => Ok(v),
                None if f.is_empty() => default.ok_or(bad),
                None => Err(bad),
            },
        }
    }

    /// The hot path: every kept column parsed, no allocation. Errors carry only (kind,
    /// column); [`RecordReader::describe`] writes the message when a problem is recorded.
    #[inline(always)]
    fn parse_row(&self, l: &[u8]) -> Result<Row, Bad> {
        let u32max = u64::from(u32::MAX);
        let vid = self.get_uint(l, Col::VehicleId, u32max, None)? as u32;
        let frame = self.get_uint(l, Col::FrameId, u32max, None)? as u32;
        let total_frames = self.get_uint(l, Col::TotalFrames, u32max, Some(0))? as u32;
        let global_time = match self.field(l, Col::GlobalTime) {
            None => None,
            Some(_) => Some(self.get_uint(l, Col::GlobalTime, u64::MAX / 4, Some(0))?),
        };
        let x = self.get_f64(l, Col::LocalX, Some(0.0))?;
        let y = self.get_f64(l, Col::LocalY, None)?;
        let length = self.get_f64(l, Col::VLength, Some(0.0))?;
        let width = self.get_f64(l, Col::VWidth, Some(0.0))?;
        let class = self.get_uint(l, Col::VClass, 255, Some(0))? as u8;
        let v = self.get_f64(l, Col::VVel, None)?;
        let a = self.get_f64(l, Col::VAcc, Some(0.0))?;
        let lane = self.get_uint(l, Col::LaneId, 255, None)? as u8;
        let preceding = self.get_uint(l, Col::Preceding, u32max, Some(0))? as u32;
        let following = self.get_uint(l, Col::Following, u32max, Some(0))? as u32;
        let space_headway = self.get_f64(l, Col::SpaceHeadway, Some(0.0))?;
        let time_headway = self.get_f64(l, Col::TimeHeadway, Some(0.0))?;
        if self.has_unused {
            for c in UNUSED {
                if let Some(f) = self.field(l, c) {
                    if !number::looks_numeric(f) {
                        return Err(Bad {
                            kind: ProblemKind::BadNumber,
                            col: c,
                        });
                    }
                }
            }
        }
        let implausible = |col| {
            Err(Bad {
                kind: ProblemKind::ImplausibleValue,
                col,
            })
        };
        if vid == 0 {
            return implausible(Col::VehicleId);
        }
        if v < 0.0 {
            return Err(Bad {
                kind: ProblemKind::NegativeSpeed,
                col: Col::VVel,
            });
        }
        if v * FT > 100.0 {
            return implausible(Col::VVel);
        }
        if (y * FT).abs() > 100_000.0 {
            return implausible(Col::LocalY);
        }
        Ok(Row {
            vid,
            frame,
            total_frames,
            global_time,
            x: (x * FT) as f32,
            y: (y * FT) as f32,
            length: (length * FT) as f32,
            width: (width * FT) as f32,
            class,
            v: (v * FT) as f32,
            a: (a * FT) as f32,
            lane,
            preceding,
            following,
            space_headway: (space_headway * FT) as f32,
            time_headway: if time_headway >= 9999.0 {
                f32::INFINITY
            } else {
                time_headway as f32
            },
        })
    }

    /// The message for a rejected field (only built when a problem is recorded).
    fn describe(&self, l: &[u8], bad: Bad) -> String {
        let name = columns::name(bad.col);
        let f = match self.field(l, bad.col) {
            None => return format!("{name} is missing"),
            Some(f) => f,
        };
        let shown = if f.is_empty() {
            "(empty)".to_string()
        } else {
            number::show(f)
        };
        match (bad.kind, bad.col) {
            (ProblemKind::NegativeSpeed, _) => format!("negative speed v_Vel {shown} ft/s"),
            (ProblemKind::ImplausibleValue, Col::VehicleId) => {
                "Vehicle_ID 0 (0 means 'no vehicle' in NGSIM)".to_string()
            }
            (ProblemKind::ImplausibleValue, Col::VVel) => {
                format!("v_Vel {shown} ft/s is above 100 m/s")
            }
            (ProblemKind::ImplausibleValue, Col::LocalY) => {
                format!("Local_Y {shown} ft is beyond 100 km")
            }
            (ProblemKind::ImplausibleValue, Col::LaneId | Col::VClass) => {
                format!("{name} {shown} is out of range (at most 255)")
            }
            (ProblemKind::ImplausibleValue, _) => format!("{name} {shown} is out of range"),
            _ if is_integer(bad.col) => format!("{name} {shown} is not a non-negative integer"),
            _ => format!("{name} {shown} is not a number"),
        }
    }
}
