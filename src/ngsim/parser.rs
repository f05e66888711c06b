//! The streaming parser: [`Parser::feed`] chunks of any size, then [`Parser::finish`].
//!
//! The parser works line by line; a line cut by a chunk boundary is carried over (at most
//! [`MAX_LINE`] bytes), so the result never depends on how the file was chunked. Memory is
//! bounded by what the [`Filter`] keeps, plus one small record per vehicle.

use super::columns::{self, Col, Format, NCOL, TEXT_LAYOUT};
use super::dataset::{self, Dataset, LaneSet};
use super::number::{self, Fields};
use super::problem::{LoadError, ProblemKind, ProblemLog};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The longest line accepted, in bytes (NGSIM lines are 100–300 bytes).
pub const MAX_LINE: usize = 64 * 1024;

/// The first line is checked for binary content once this many bytes of it are in.
const EARLY_CHECK: usize = 4096;

/// Feet to metres (exact, international foot).
pub const FT: f64 = 0.3048;

/// Global_Time values in [2000-01-01, 2100-01-01) are taken as epoch milliseconds.
const EPOCH_MS_MIN: u64 = 946_684_800_000;
const EPOCH_MS_MAX: u64 = 4_102_444_800_000;

/// After this many bad lines, the load is refused once bad lines outnumber good rows.
const BAD_LINES_BEFORE_REFUSAL: u64 = 1000;

const NONE: u8 = u8::MAX;

/// What to keep while streaming. Rows outside the filter are still validated and counted in
/// the summary (rows, vehicles, periods, lanes of every location), but not stored.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Filter {
    /// Keep one location (matched ignoring case), e.g. `"us-101"`.
    pub location: Option<String>,
    /// Keep these Lane_IDs only (empty: all lanes). Lane changes are still detected, since
    /// every vehicle's set of lanes is recorded for all its rows.
    pub lanes: Vec<u8>,
    /// Keep rows whose clock (epoch ms, or 100 ms·Frame_ID where Global_Time is not epoch ms)
    /// lies in `[start, end]`; use [`Filter::period`] to keep one period of a first pass.
    pub time_ms: Option<(i64, i64)>,
    /// Keep no rows at all: only the summary.
    pub summary_only: bool,
}

impl Filter {
    /// Keep exactly one period found by an earlier pass over the same file.
    pub fn period(p: &dataset::Period, location_name: &str) -> Self {
        Self {
            location: Some(location_name.to_string()),
            lanes: Vec::new(),
            time_ms: Some((p.start_ms, p.end_ms)),
            summary_only: false,
        }
    }
}

/// Options of a load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ParseOptions {
    /// Shown in every message (`file:line:column: …`).
    pub file_name: String,
    /// Location name for text-format files, which have no Location column. `None`: inferred
    /// from the recording date of Global_Time (I-80 2005-04-13, US-101 2005-06-15,
    /// Lankershim 2005-06-16 Pacific time; Peachtree 2006-11-08 Eastern), else `"unknown"`.
    pub location: Option<String>,
    pub filter: Filter,
    /// Rows of one Vehicle_ID (and Total_Frames) further apart in time than this belong to
    /// different vehicles, in s. NGSIM trajectories have no holes: every 0.1 s frame is there.
    pub split_gap_s: f64,
    /// A gap in a location's recorded time longer than this starts a new period, in s.
    pub period_gap_s: f64,
    /// How many rows the filter will keep, when known (the page's keep pass takes it from its
    /// summary pass): the row columns are allocated once at that size instead of doubling as
    /// they fill, which in wasm, whose memory never shrinks, roughly halves the peak. More rows
    /// still fit; at most 100 M are reserved.
    pub expected_rows: Option<u64>,
}

impl Default for ParseOptions {
    fn default() -> Self {
        Self {
            file_name: "input".to_string(),
            location: None,
            filter: Filter::default(),
            split_gap_s: 10.0,
            period_gap_s: 60.0,
            expected_rows: None,
        }
    }
}

/// How a location's time is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockMode {
    /// Global_Time, epoch milliseconds.
    EpochMs,
    /// 100 ms · Frame_ID (Global_Time is not epoch ms, as for Peachtree in the portal file).
    Frame,
}

#[derive(Debug, Clone)]
pub(crate) struct LocState {
    pub name: String,
    pub clock: Option<ClockMode>,
    pub keep: bool,
    pub rows: u64,
    pub lanes: LaneSet,
}

/// One run of rows of one (location, Vehicle_ID, Total_Frames) without a long time gap.
#[derive(Debug, Clone)]
pub(crate) struct SpanAcc {
    pub key: u64,
    pub sig: u32,
    pub min: i64,
    pub max: i64,
    pub last: i64,
    pub rows: u32,
    pub first_line: u64,
    pub lanes: LaneSet,
    pub y_min: f32,
    pub y_max: f32,
    pub length: f32,
    pub width: f32,
    pub class: u8,
    pub next: u32,
}

/// Kept rows, struct of arrays, in file order until [`Parser::finish`] sorts them.
///
/// Precision: positions and speeds are `f32`. NGSIM writes Local_Y with 0.001 ft (0.3 mm) on
/// sections shorter than 1 km, where the f32 step is ≤ 0.06 mm; speeds with 0.01 ft/s
/// (3 mm/s) below 100 m/s, where the f32 step is ≤ 8 µm/s. The clock is `i64` ms while
/// streaming; Global_X/Global_Y (state-plane feet, ~10⁷) would need f64 and are not kept.
#[derive(Debug, Clone, Default)]
pub(crate) struct RowStore {
    pub span: Vec<u32>,
    pub line: Vec<u32>,
    pub clock: Vec<i64>,
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub v: Vec<f32>,
    pub a: Vec<f32>,
    pub lane: Vec<u8>,
    pub preceding: Vec<u32>,
    pub following: Vec<u32>,
    pub space_headway: Vec<f32>,
    pub time_headway: Vec<f32>,
}

/// Calls `$f!(column)` for every column of a [`RowStore`] but the clock.
macro_rules! for_each_column {
    ($s:expr, $f:ident) => {
        $f!($s.span);
        $f!($s.line);
        $f!($s.x);
        $f!($s.y);
        $f!($s.v);
        $f!($s.a);
        $f!($s.lane);
        $f!($s.preceding);
        $f!($s.following);
        $f!($s.space_headway);
        $f!($s.time_headway);
    };
}

impl RowStore {
    /// Room for `n` rows in every column, as far as memory allows (a column that cannot get
    /// it grows as it fills, as without a hint).
    fn reserve_exact(&mut self, n: usize) {
        macro_rules! reserve {
            ($c:expr) => {
                let _ = $c.try_reserve_exact(n);
            };
        }
        for_each_column!(self, reserve);
        let _ = self.clock.try_reserve_exact(n);
    }

    /// Swap rows `a` and `b` in every column.
    pub fn swap_rows(&mut self, a: usize, b: usize) {
        macro_rules! swap {
            ($c:expr) => {
                $c.swap(a, b)
            };
        }
        for_each_column!(self, swap);
        self.clock.swap(a, b);
    }

    /// Copy row `from` over row `to` in every column.
    pub fn copy_row(&mut self, from: usize, to: usize) {
        macro_rules! copy {
            ($c:expr) => {
                $c[to] = $c[from]
            };
        }
        for_each_column!(self, copy);
        self.clock[to] = self.clock[from];
    }

    /// Reorder the rows in place so that row `k` becomes the old row `order[k]` (`order` is a
    /// permutation; it is left as the identity).
    pub fn permute(&mut self, order: &mut [u32]) {
        for start in 0..order.len() {
            let mut j = start;
            loop {
                let src = order[j] as usize;
                order[j] = j as u32;
                if src == start {
                    break;
                }
                self.swap_rows(j, src);
                j = src;
            }
        }
    }

    /// Keep the first `n` rows and free the spare capacity of every column.
    pub fn truncate(&mut self, n: usize) {
        macro_rules! cut {
            ($c:expr) => {{
                $c.truncate(n);
                $c.shrink_to_fit();
            }};
        }
        for_each_column!(self, cut);
        cut!(self.clock);
    }
}

/// A fast hash for the packed (location, Vehicle_ID) key (folded 128-bit multiply).
#[derive(Default)]
pub(crate) struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        let p = u128::from(x ^ self.0).wrapping_mul(0x9E37_79B9_7F4A_7C15_F39C_C060_5CED_C835);
        self.0 = (p as u64) ^ ((p >> 64) as u64);
    }
}

pub(crate) type KeyMap<V> = HashMap<u64, V, BuildHasherDefault<KeyHasher>>;

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Detect,
    Data,
}

/// One parsed row, in SI units.
struct Row {
    vid: u32,
    frame: u32,
    total_frames: u32,
    global_time: Option<u64>,
    x: f32,
    y: f32,
    length: f32,
    width: f32,
    class: u8,
    v: f32,
    a: f32,
    lane: u8,
    preceding: u32,
    following: u32,
    space_headway: f32,
    time_headway: f32,
}

/// Why a row was rejected: the kind and the column (the message is written later).
#[derive(Debug, Clone, Copy)]
struct Bad {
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

/// The streaming NGSIM parser. See the module documentation of [`crate::ngsim`].
pub struct Parser {
    opts: ParseOptions,
    pub(crate) log: ProblemLog,
    state: State,
    failed: Option<LoadError>,
    carry: Vec<u8>,
    pub(crate) line_no: u64,
    pub(crate) bytes: u64,
    pub(crate) format: Option<Format>,
    delim: Option<u8>,
    header_lower: Vec<u8>,
    colmap: [u8; NCOL],
    ncols: usize,
    fields: Fields,
    in_last_line: bool,
    pub(crate) data_lines: u64,
    pub(crate) good_rows: u64,
    bad_lines: u64,
    pub(crate) locations: Vec<LocState>,
    last_loc: Option<(Vec<u8>, u8)>,
    pub(crate) spans: Vec<SpanAcc>,
    span_head: KeyMap<u32>,
    last_span: u32,
    pub(crate) store: RowStore,
    lane_filter: LaneSet,
    split_gap_ms: i64,
    has_unused: bool,
}

impl Parser {
    /// A parser with these options.
    pub fn new(opts: ParseOptions) -> Self {
        let mut lane_filter = LaneSet::default();
        for &l in &opts.filter.lanes {
            lane_filter.insert(l);
        }
        let split_gap_ms = (opts.split_gap_s.max(0.0) * 1000.0).round() as i64;
        let mut store = RowStore::default();
        if let Some(n) = opts.expected_rows {
            store.reserve_exact(n.min(100_000_000) as usize);
        }
        Self {
            log: ProblemLog::new(&opts.file_name),
            opts,
            state: State::Detect,
            failed: None,
            carry: Vec::new(),
            line_no: 0,
            bytes: 0,
            format: None,
            delim: None,
            header_lower: Vec::new(),
            colmap: [NONE; NCOL],
            ncols: 0,
            fields: Fields::new(),
            in_last_line: false,
            data_lines: 0,
            good_rows: 0,
            bad_lines: 0,
            locations: Vec::new(),
            last_loc: None,
            spans: Vec::new(),
            span_head: KeyMap::default(),
            last_span: u32::MAX,
            store,
            lane_filter,
            split_gap_ms,
            has_unused: false,
        }
    }

    /// The options this parser was made with.
    pub fn options(&self) -> &ParseOptions {
        &self.opts
    }

    /// Bytes fed so far (for a progress bar).
    pub fn bytes_read(&self) -> u64 {
        self.bytes
    }

    /// Rows kept so far.
    pub fn rows_kept(&self) -> usize {
        self.store.y.len()
    }

    /// Feed the next chunk of the file. After an error the parser stays failed and returns the
    /// same error again.
    pub fn feed(&mut self, chunk: &[u8]) -> Result<(), LoadError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let r = self.feed_inner(chunk);
        if let Err(e) = &r {
            self.failed = Some(e.clone());
        }
        r
    }

    fn feed_inner(&mut self, chunk: &[u8]) -> Result<(), LoadError> {
        self.bytes += chunk.len() as u64;
        let mut rest = chunk;
        if !self.carry.is_empty() {
            match memchr::memchr(b'\n', rest) {
                None => {
                    self.carry.extend_from_slice(rest);
                    if self.carry.len() > MAX_LINE {
                        let carry = std::mem::take(&mut self.carry);
                        return Err(self.too_long(&carry));
                    }
                    return self.early_binary_check();
                }
                Some(i) => {
                    self.carry.extend_from_slice(&rest[..i]);
                    let mut carry = std::mem::take(&mut self.carry);
                    let r = self.line(&carry);
                    carry.clear();
                    self.carry = carry;
                    r?;
                    rest = &rest[i + 1..];
                }
            }
        }
        while let Some(i) = memchr::memchr(b'\n', rest) {
            self.line(&rest[..i])?;
            rest = &rest[i + 1..];
        }
        if rest.len() > MAX_LINE {
            return Err(self.too_long(rest));
        }
        self.carry.extend_from_slice(rest);
        self.early_binary_check()
    }

    /// The line being read is longer than MAX_LINE: binary, or not NGSIM.
    fn too_long(&mut self, start: &[u8]) -> LoadError {
        let n = self.line_no + 1;
        let start = if n == 1 {
            start.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(start)
        } else {
            start
        };
        let head = &start[..start.len().min(MAX_LINE)];
        if let Some(col) = binary_at(head) {
            return self.not_text(n, head, col);
        }
        self.refuse(
            ProblemKind::LineTooLong,
            n,
            0,
            format!("line longer than {MAX_LINE} bytes without a line end (lines must end with \\n or \\r\\n)"),
        )
    }

    /// The refusal for binary content at byte `col` (1-based) of line `n`.
    fn not_text(&mut self, n: u64, l: &[u8], col: usize) -> LoadError {
        let b = l.get(col - 1).copied().unwrap_or(0);
        self.refuse(
            ProblemKind::NotText,
            n,
            col as u32,
            format!(
                "binary data, not a text file (byte {col} of the line is 0x{b:02x}); expected an NGSIM \
                 text file or the portal CSV"
            ),
        )
    }

    /// Refuse binary files early: the first [`EARLY_CHECK`] bytes of the first line decide, so
    /// the answer is the same whether the line arrives whole or in pieces.
    fn early_binary_check(&mut self) -> Result<(), LoadError> {
        if self.state != State::Detect || self.carry.len() < EARLY_CHECK {
            return Ok(());
        }
        let n = self.line_no + 1;
        let carry = std::mem::take(&mut self.carry);
        let l = if n == 1 {
            carry.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&carry)
        } else {
            &carry[..]
        };
        let head = &l[..l.len().min(EARLY_CHECK)];
        let r = match binary_at(head) {
            Some(col) => Err(self.not_text(n, head, col)),
            None => Ok(()),
        };
        self.carry = carry;
        r
    }

    fn refuse(&mut self, kind: ProblemKind, line: u64, column: u32, text: String) -> LoadError {
        LoadError {
            problem: self.log.make(kind, line, column, &text),
        }
    }

    /// One complete line (without its `\n`).
    fn line(&mut self, raw: &[u8]) -> Result<(), LoadError> {
        self.line_no += 1;
        let mut l = raw;
        if self.line_no == 1 && l.starts_with(b"\xEF\xBB\xBF") {
            l = &l[3..];
        }
        if let Some((&b'\r', head)) = l.split_last() {
            l = head;
        }
        if l.len() > MAX_LINE {
            self.line_no -= 1;
            return Err(self.too_long(l));
        }
        if l.iter().all(|&b| b == b' ' || b == b'\t' || b == b'\r') {
            let n = self.line_no;
            self.log
                .add(ProblemKind::BlankLine, n, 0, || "blank line skipped".into());
            return Ok(());
        }
        match self.state {
            State::Detect => self.detect(l),
            State::Data => self.data_line(l),
        }
    }

    /// The first non-blank line decides the format.
    fn detect(&mut self, l: &[u8]) -> Result<(), LoadError> {
        let n = self.line_no;
        if let Some(col) = binary_at(l) {
            return Err(self.not_text(n, l, col));
        }
        let first = l
            .iter()
            .copied()
            .find(|&b| b != b' ' && b != b'\t')
            .unwrap_or(b' ');
        if first.is_ascii_alphabetic() || first == b'"' || first == b'_' {
            return self.header(l);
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
            return Err(self.refuse(ProblemKind::UnknownFormat, n, 0, text));
        }
        self.format = Some(Format::NgsimText);
        self.delim = None;
        self.ncols = layout.len();
        for (i, c) in layout.iter().enumerate() {
            self.colmap[*c as usize] = i as u8;
        }
        self.has_unused = UNUSED.iter().any(|c| self.colmap[*c as usize] != NONE);
        self.state = State::Data;
        self.data_line(l)
    }

    /// A header line: map names (ignoring case) to columns.
    fn header(&mut self, l: &[u8]) -> Result<(), LoadError> {
        let n = self.line_no;
        let delim = [b',', b'\t', b';'].into_iter().find(|d| l.contains(d));
        match delim {
            Some(d) => number::split_delimited(l, d, &mut self.fields),
            None => number::split_whitespace(l, &mut self.fields),
        }
        let nf = self.fields.n;
        if nf > number::MAX_FIELDS {
            return Err(self.refuse(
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
                        return Err(self.refuse(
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
                        self.log.add(ProblemKind::ColumnNameCase, n, i as u32 + 1, || {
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
                    self.log
                        .add(ProblemKind::UnknownColumn, n, i as u32 + 1, || {
                            format!("unknown column {} (column {}) ignored", shown, i + 1)
                        });
                }
            }
        }
        if known == 0 {
            let shown = number::show(l);
            return Err(self.refuse(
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
            return Err(self.refuse(
                ProblemKind::MissingColumn,
                n,
                0,
                format!("the header lacks the column(s) {}", missing.join(", ")),
            ));
        }
        for c in columns::ALL {
            if colmap[c as usize] == NONE && columns::is_used(c) {
                self.log.add(ProblemKind::MissingOptionalColumn, n, 0, || {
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
        self.state = State::Data;
        Ok(())
    }

    fn field<'a>(&self, l: &'a [u8], c: Col) -> Option<&'a [u8]> {
        let i = self.colmap[c as usize];
        if i == NONE {
            None
        } else {
            Some(self.fields.get(l, i as usize))
        }
    }

    fn column_of(&self, c: Col) -> u32 {
        let i = self.colmap[c as usize];
        if i == NONE {
            0
        } else {
            u32::from(i) + 1
        }
    }

    /// A skipped line: count it, and refuse when bad lines dominate.
    fn skip(&mut self, kind: ProblemKind, column: u32, text: String) -> Result<(), LoadError> {
        let n = self.line_no;
        let kind = if self.in_last_line
            && matches!(kind, ProblemKind::WrongColumnCount | ProblemKind::BadNumber)
        {
            ProblemKind::TruncatedLastLine
        } else {
            kind
        };
        let last = self.in_last_line;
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

    fn data_line(&mut self, l: &[u8]) -> Result<(), LoadError> {
        self.data_lines += 1;
        match self.delim {
            Some(d) => number::split_delimited(l, d, &mut self.fields),
            None => number::split_whitespace(l, &mut self.fields),
        }
        if self.fields.n != self.ncols {
            if !self.header_lower.is_empty() && l.eq_ignore_ascii_case(&self.header_lower) {
                return self.skip(
                    ProblemKind::RepeatedHeader,
                    0,
                    "the header line again".into(),
                );
            }
            if binary_at(l).is_some() {
                return self.skip(
                    ProblemKind::BinaryLine,
                    0,
                    "binary bytes in the line".into(),
                );
            }
            let text = format!("{} fields, expected {}", self.fields.n, self.ncols);
            return self.skip(ProblemKind::WrongColumnCount, 0, text);
        }
        let row = match self.parse_row(l) {
            Ok(r) => r,
            Err(rej) => {
                if !self.header_lower.is_empty() && l.eq_ignore_ascii_case(&self.header_lower) {
                    return self.skip(
                        ProblemKind::RepeatedHeader,
                        0,
                        "the header line again".into(),
                    );
                }
                let (kind, text) = if binary_at(l).is_some() {
                    (
                        ProblemKind::BinaryLine,
                        format!("binary bytes in {}", columns::name(rej.col)),
                    )
                } else {
                    (rej.kind, self.describe(l, rej))
                };
                let col = self.column_of(rej.col);
                return self.skip(kind, col, text);
            }
        };
        let loc = match self.location_of(l, &row)? {
            Some(loc) => loc,
            None => return Ok(()),
        };
        // The clock: Global_Time (epoch ms) or 100 ms per frame, fixed by the location's first row.
        let clock_mode = match self.locations[loc as usize].clock {
            Some(m) => m,
            None => {
                let m = match row.global_time {
                    Some(g) if (EPOCH_MS_MIN..EPOCH_MS_MAX).contains(&g) => ClockMode::EpochMs,
                    _ => {
                        let n = self.line_no;
                        let col = self.column_of(Col::GlobalTime);
                        let name = self.locations[loc as usize].name.clone();
                        let g = row.global_time;
                        self.log.add(ProblemKind::FrameClock, n, col, || {
                            format!(
                                "Global_Time {} of location {} is not epoch milliseconds; time is \
                                 taken from Frame_ID (0.1 s per frame)",
                                g.map_or("(absent)".to_string(), |g| g.to_string()),
                                name
                            )
                        });
                        ClockMode::Frame
                    }
                };
                self.locations[loc as usize].clock = Some(m);
                m
            }
        };
        let clock = match clock_mode {
            ClockMode::Frame => i64::from(row.frame) * 100,
            ClockMode::EpochMs => match row.global_time {
                Some(g) if (EPOCH_MS_MIN..EPOCH_MS_MAX).contains(&g) => g as i64,
                g => {
                    let col = self.column_of(Col::GlobalTime);
                    let text = format!(
                        "Global_Time {} is not epoch milliseconds, unlike the first row of this location",
                        g.map_or("(absent)".to_string(), |g| g.to_string())
                    );
                    return self.skip(ProblemKind::ImplausibleValue, col, text);
                }
            },
        };
        self.good_rows += 1;
        if row.time_headway.is_infinite() {
            let n = self.line_no;
            let col = self.column_of(Col::TimeHeadway);
            self.log.add(ProblemKind::StoppedTimeHeadway, n, col, || {
                "Time_Headway 9999.99 (the NGSIM code for a stopped vehicle) read as infinite"
                    .into()
            });
        }
        let ls = &mut self.locations[loc as usize];
        ls.rows += 1;
        ls.lanes.insert(row.lane);
        let keep_loc = ls.keep;
        let span = self.span_for(loc, &row, clock);
        let f = &self.opts.filter;
        let keep = keep_loc
            && !f.summary_only
            && (f.lanes.is_empty() || self.lane_filter.contains(row.lane))
            && f.time_ms.is_none_or(|(a, b)| clock >= a && clock <= b);
        if keep {
            let s = &mut self.store;
            s.span.push(span);
            s.line.push(u32::try_from(self.line_no).unwrap_or(u32::MAX));
            s.clock.push(clock);
            s.x.push(row.x);
            s.y.push(row.y);
            s.v.push(row.v);
            s.a.push(row.a);
            s.lane.push(row.lane);
            s.preceding.push(row.preceding);
            s.following.push(row.following);
            s.space_headway.push(row.space_headway);
            s.time_headway.push(row.time_headway);
        }
        Ok(())
    }

    /// The index of the row's location (created on first sight), or `None` when the line was
    /// skipped.
    fn location_of(&mut self, l: &[u8], row: &Row) -> Result<Option<u8>, LoadError> {
        let raw: &[u8] = match self.field(l, Col::Location) {
            Some(f) => f,
            None => b"",
        };
        if let Some((name, idx)) = &self.last_loc {
            if name.len() == raw.len() && name.iter().zip(raw).all(|(a, b)| a == b) {
                return Ok(Some(*idx));
            }
        }
        let name = if raw.is_empty() {
            match &self.opts.location {
                Some(n) => n.to_ascii_lowercase(),
                None => {
                    if self.format == Some(Format::NgsimText) {
                        match row.global_time.and_then(location_from_date) {
                            Some(n) => {
                                let line = self.line_no;
                                let col = self.column_of(Col::GlobalTime);
                                self.log.add(ProblemKind::LocationFromDate, line, col, || {
                                    format!(
                                        "location taken as {n} from the recording date of Global_Time {}",
                                        row.global_time.unwrap_or(0)
                                    )
                                });
                                n.to_string()
                            }
                            None => match file_stem(&self.opts.file_name) {
                                Some(stem) => {
                                    let line = self.line_no;
                                    let col = self.column_of(Col::GlobalTime);
                                    self.log.add(ProblemKind::LocationFromFileName, line, col, || {
                                        format!(
                                            "Global_Time {} is on none of NGSIM's recording days; the location is named after the file: {stem}",
                                            row.global_time.unwrap_or(0)
                                        )
                                    });
                                    stem
                                }
                                None => "unknown".to_string(),
                            },
                        }
                    } else {
                        "unknown".to_string()
                    }
                }
            }
        } else {
            match std::str::from_utf8(raw) {
                Ok(s) if !s.chars().any(char::is_control) => s.to_ascii_lowercase(),
                _ => {
                    let col = self.column_of(Col::Location);
                    self.skip(ProblemKind::BinaryLine, col, "Location is not text".into())?;
                    return Ok(None);
                }
            }
        };
        let idx = match self.locations.iter().position(|s| s.name == name) {
            Some(i) => i,
            None => {
                if self.locations.len() >= 255 {
                    let n = self.line_no;
                    let col = self.column_of(Col::Location);
                    return Err(self.refuse(
                        ProblemKind::TooManyLocations,
                        n,
                        col,
                        "more than 255 distinct Location names".into(),
                    ));
                }
                let keep = self
                    .opts
                    .filter
                    .location
                    .as_ref()
                    .is_none_or(|f| f.trim().eq_ignore_ascii_case(&name));
                self.locations.push(LocState {
                    name,
                    clock: None,
                    keep,
                    rows: 0,
                    lanes: LaneSet::default(),
                });
                self.locations.len() - 1
            }
        };
        let idx = idx as u8;
        match &mut self.last_loc {
            Some((n, i)) => {
                n.clear();
                n.extend_from_slice(raw);
                *i = idx;
            }
            None => self.last_loc = Some((raw.to_vec(), idx)),
        }
        Ok(Some(idx))
    }

    /// The span of rows this row belongs to (created when none fits).
    fn span_for(&mut self, loc: u8, row: &Row, clock: i64) -> u32 {
        let key = (u64::from(loc) << 32) | u64::from(row.vid);
        let gap = self.split_gap_ms;
        let fits = |s: &SpanAcc| {
            s.key == key
                && s.sig == row.total_frames
                && clock >= s.min - gap
                && clock <= s.max + gap
        };
        let mut found = None;
        if let Some(s) = self.spans.get(self.last_span as usize) {
            if fits(s) {
                found = Some(self.last_span);
            }
        }
        let head = self.span_head.get(&key).copied();
        if found.is_none() {
            let mut i = head.unwrap_or(u32::MAX);
            while let Some(s) = self.spans.get(i as usize) {
                if fits(s) {
                    found = Some(i);
                    break;
                }
                i = s.next;
            }
        }
        let idx = match found {
            Some(i) => i,
            None => {
                let i = self.spans.len() as u32;
                self.spans.push(SpanAcc {
                    key,
                    sig: row.total_frames,
                    min: clock,
                    max: clock,
                    last: clock,
                    rows: 0,
                    first_line: self.line_no,
                    lanes: LaneSet::default(),
                    y_min: row.y,
                    y_max: row.y,
                    length: row.length,
                    width: row.width,
                    class: row.class,
                    next: head.unwrap_or(u32::MAX),
                });
                self.span_head.insert(key, i);
                i
            }
        };
        self.last_span = idx;
        let line = self.line_no;
        let out_of_order = {
            let s = &mut self.spans[idx as usize];
            let ooo = clock < s.last;
            s.last = clock;
            s.min = s.min.min(clock);
            s.max = s.max.max(clock);
            s.rows += 1;
            s.lanes.insert(row.lane);
            s.y_min = s.y_min.min(row.y);
            s.y_max = s.y_max.max(row.y);
            ooo
        };
        if out_of_order {
            let col = self.column_of(Col::FrameId);
            let (vid, frame) = (row.vid, row.frame);
            self.log.add(ProblemKind::FramesOutOfOrder, line, col, || {
                format!("Frame_ID {frame} of vehicle {vid} is earlier than its previous row; rows are sorted by time")
            });
        }
        idx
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
    /// column); [`Parser::describe`] writes the message when a problem is recorded.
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

    /// End of the file: read the last line (if it had no line end), then group rows into
    /// vehicles and periods, drop duplicates, sort, and summarise.
    pub fn finish(mut self) -> Result<Dataset, LoadError> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        if !self.carry.is_empty() {
            let carry = std::mem::take(&mut self.carry);
            let before = self.bad_lines;
            self.in_last_line = true;
            self.line(&carry)?;
            self.in_last_line = false;
            let blank = carry.iter().all(|&b| b.is_ascii_whitespace());
            if self.bad_lines == before && !blank && self.state == State::Data {
                let n = self.line_no;
                self.log.add(ProblemKind::MissingFinalNewline, n, 0, || {
                    "the last line has no line end; it parsed as complete (check the file is not cut)".into()
                });
            }
        }
        if self.state == State::Detect {
            return Err(self.refuse(ProblemKind::EmptyFile, 0, 0, "the file is empty".into()));
        }
        if self.data_lines == 0 {
            let n = self.line_no;
            return Err(self.refuse(
                ProblemKind::HeaderOnly,
                n,
                0,
                "the file has a header line but no data".into(),
            ));
        }
        if self.good_rows == 0 {
            let first = self.log.first_of_skips().unwrap_or_default();
            let n = self.line_no;
            return Err(self.refuse(
                ProblemKind::TooManyBadLines,
                n,
                0,
                format!(
                    "no valid data row in {} data lines; first problem: {first}",
                    self.data_lines
                ),
            ));
        }
        Ok(dataset::build(self))
    }

    pub(crate) fn opts(&self) -> &ParseOptions {
        &self.opts
    }

    pub(crate) fn vehicle_id_column(&self) -> u32 {
        self.column_of(Col::VehicleId)
    }

    pub(crate) fn frame_column(&self) -> u32 {
        self.column_of(Col::FrameId)
    }
}

/// The 1-based position of the first byte that cannot be in a text line: NUL, control bytes
/// other than tab/CR, DEL, or the start of invalid UTF-8 (a sequence cut by the end of `l` is
/// not counted, so a prefix of a line gives the same answer as the whole line when the first
/// bad byte lies in the prefix).
fn binary_at(l: &[u8]) -> Option<usize> {
    let ctrl = l
        .iter()
        .position(|&b| (b < 0x20 && b != b'\t' && b != b'\r') || b == 0x7f);
    let utf8 = match std::str::from_utf8(l) {
        Ok(_) => None,
        Err(e) if e.error_len().is_some() => Some(e.valid_up_to()),
        Err(_) => None,
    };
    match (ctrl, utf8) {
        (Some(a), Some(b)) => Some(a.min(b) + 1),
        (a, b) => a.or(b).map(|i| i + 1),
    }
}

/// A location name from a file name: its last path component without the extension, lower
/// case; `None` when nothing is left.
fn file_stem(file_name: &str) -> Option<String> {
    let base = file_name.rsplit(['/', '\\']).next().unwrap_or(file_name);
    let stem = base.rsplit_once('.').map_or(base, |(stem, _)| stem).trim();
    (!stem.is_empty() && !stem.chars().any(char::is_control)).then(|| stem.to_ascii_lowercase())
}

/// The NGSIM location recorded on the local date of `ms` (epoch ms), if any.
fn location_from_date(ms: u64) -> Option<&'static str> {
    let ms = ms as i64;
    let pacific = dataset::civil_date(ms - 7 * 3_600_000);
    let eastern = dataset::civil_date(ms - 5 * 3_600_000);
    match pacific {
        (2005, 4, 13) => Some("i-80"),
        (2005, 6, 15) => Some("us-101"),
        (2005, 6, 16) => Some("lankershim"),
        _ if eastern == (2006, 11, 8) => Some("peachtree"),
        _ => None,
    }
}

/// Parse a whole file held in memory (the same as one [`Parser::feed`] and [`Parser::finish`]).
pub fn parse_bytes(bytes: &[u8], opts: ParseOptions) -> Result<Dataset, LoadError> {
    let mut p = Parser::new(opts);
    p.feed(bytes)?;
    p.finish()
}
