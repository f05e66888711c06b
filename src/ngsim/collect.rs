//! Collection, the third layer of the reader: each row is given its location, its clock and its
//! span (a run of rows of one vehicle without a long time gap), and the rows the [`Filter`]
//! keeps go to the [`RowStore`]. Memory is bounded by what the filter keeps, plus one small
//! record per span.
//!
//! [`Filter`]: super::options::Filter

use super::columns::{Col, Format};
use super::dataset::{civil_date, LaneSet};
use super::options::{ClockMode, ParseOptions};
use super::problem::{LoadError, ProblemKind};
use super::row::{LoadLog, RecordReader, Row};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Global_Time values in [2000-01-01, 2100-01-01) are taken as epoch milliseconds.
const EPOCH_MS_MIN: u64 = 946_684_800_000;
const EPOCH_MS_MAX: u64 = 4_102_444_800_000;

/// One location of the file while streaming.
#[derive(Debug, Clone)]
pub(crate) struct LocState {
    /// Lower-case name.
    pub name: String,
    /// Fixed by the location's first row.
    pub clock: Option<ClockMode>,
    /// Whether the filter keeps it.
    pub keep: bool,
    /// Valid rows.
    pub rows: u64,
    /// Lanes of its rows.
    pub lanes: LaneSet,
}

/// One run of rows of one (location, Vehicle_ID, Total_Frames) without a long time gap.
#[derive(Debug, Clone)]
pub(crate) struct SpanAcc {
    /// (location << 32) | Vehicle_ID.
    pub key: u64,
    /// Total_Frames.
    pub sig: u32,
    /// Smallest, largest and latest clock, ms.
    pub min: i64,
    pub max: i64,
    pub last: i64,
    pub rows: u32,
    pub first_line: u64,
    pub lanes: LaneSet,
    /// Smallest and largest Local_Y, m.
    pub y_min: f32,
    pub y_max: f32,
    /// Length, width (m) and class of its first row.
    pub length: f32,
    pub width: f32,
    pub class: u8,
    /// The previous span of the same key (`u32::MAX`: none).
    pub next: u32,
}

/// Kept rows, struct of arrays, in file order until the finishing step sorts them.
///
/// Precision: positions and speeds are `f32`. NGSIM writes Local_Y with 0.001 ft (0.3 mm) on
/// sections shorter than 1 km, where the f32 step is ≤ 0.06 mm; speeds with 0.01 ft/s
/// (3 mm/s) below 100 m/s, where the f32 step is ≤ 8 µm/s. The clock is `i64` ms while
/// streaming; Global_X/Global_Y (state-plane feet, ~10⁷) would need f64 and are not kept.
#[derive(Debug, Clone, Default)]
pub(crate) struct RowStore {
    /// The span of each row (the vehicle, once finishing has mapped spans to vehicles).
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

/// A map keyed by the packed (location, Vehicle_ID) key.
pub(crate) type KeyMap<V> = HashMap<u64, V, BuildHasherDefault<KeyHasher>>;

/// What collection leaves for the finishing step.
pub(crate) struct Collected {
    pub opts: ParseOptions,
    pub locations: Vec<LocState>,
    pub spans: Vec<SpanAcc>,
    pub store: RowStore,
}

/// The collection state between rows.
pub(crate) struct Collector {
    opts: ParseOptions,
    locations: Vec<LocState>,
    last_loc: Option<(Vec<u8>, u8)>,
    spans: Vec<SpanAcc>,
    span_head: KeyMap<u32>,
    last_span: u32,
    store: RowStore,
    lane_filter: LaneSet,
    split_gap_ms: i64,
}

impl Collector {
    /// A collector for a load with these options (reserving `expected_rows`, at most 100 M).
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
            opts,
            locations: Vec::new(),
            last_loc: None,
            spans: Vec::new(),
            span_head: KeyMap::default(),
            last_span: u32::MAX,
            store,
            lane_filter,
            split_gap_ms,
        }
    }

    /// The options of the load.
    pub fn options(&self) -> &ParseOptions {
        &self.opts
    }

    /// Rows kept so far.
    pub fn rows_kept(&self) -> usize {
        self.store.y.len()
    }

    /// Everything collected, for the finishing step.
    pub fn into_collected(self) -> Collected {
        Collected {
            opts: self.opts,
            locations: self.locations,
            spans: self.spans,
            store: self.store,
        }
    }

    /// Collect the row `row` of line `l` (its fields still split in `rec`): location, clock,
    /// span, and the store when the filter keeps it. A line found bad here is skipped.
    #[inline(always)]
    pub fn add(
        &mut self,
        l: &[u8],
        row: &Row,
        rec: &RecordReader,
        log: &mut LoadLog,
    ) -> Result<(), LoadError> {
        let loc = match self.location_of(l, row, rec, log)? {
            Some(loc) => loc,
            None => return Ok(()),
        };
        let clock = match self.clock(loc, row, rec, log) {
            Some(c) => c,
            None => {
                let col = rec.column_of(Col::GlobalTime);
                let text = format!(
                    "Global_Time {} is not epoch milliseconds, unlike the first row of this location",
                    row.global_time
                        .map_or("(absent)".to_string(), |g| g.to_string())
                );
                return log.skip(ProblemKind::ImplausibleValue, col, text);
            }
        };
        log.good_rows += 1;
        if row.time_headway.is_infinite() {
            let n = log.line;
            let col = rec.column_of(Col::TimeHeadway);
            log.log.add(ProblemKind::StoppedTimeHeadway, n, col, || {
                "Time_Headway 9999.99 (the NGSIM code for a stopped vehicle) read as infinite"
                    .into()
            });
        }
        let ls = &mut self.locations[loc as usize];
        ls.rows += 1;
        ls.lanes.insert(row.lane);
        let keep_loc = ls.keep;
        let span = self.span_for(loc, row, clock, rec, log);
        let f = &self.opts.filter;
        let keep = keep_loc
            && !f.summary_only
            && (f.lanes.is_empty() || self.lane_filter.contains(row.lane))
            && f.time_ms.is_none_or(|(a, b)| clock >= a && clock <= b);
        if keep {
            let s = &mut self.store;
            s.span.push(span);
            s.line.push(u32::try_from(log.line).unwrap_or(u32::MAX));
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

    /// The row's clock, ms: Global_Time (epoch ms) or 100 ms per frame, as fixed by the
    /// location's first row; `None` when Global_Time is not epoch ms in an epoch-ms location.
    #[inline(always)]
    fn clock(&mut self, loc: u8, row: &Row, rec: &RecordReader, log: &mut LoadLog) -> Option<i64> {
        let clock_mode = match self.locations[loc as usize].clock {
            Some(m) => m,
            None => {
                let m = match row.global_time {
                    Some(g) if (EPOCH_MS_MIN..EPOCH_MS_MAX).contains(&g) => ClockMode::EpochMs,
                    _ => {
                        let n = log.line;
                        let col = rec.column_of(Col::GlobalTime);
                        let name = self.locations[loc as usize].name.clone();
                        let g = row.global_time;
                        log.log.add(ProblemKind::FrameClock, n, col, || {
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
        match clock_mode {
            ClockMode::Frame => Some(i64::from(row.frame) * 100),
            ClockMode::EpochMs => match row.global_time {
                Some(g) if (EPOCH_MS_MIN..EPOCH_MS_MAX).contains(&g) => Some(g as i64),
                _ => None,
            },
        }
    }

    /// The index of the row's location (created on first sight), or `None` when the line was
    /// skipped.
    fn location_of(
        &mut self,
        l: &[u8],
        row: &Row,
        rec: &RecordReader,
        log: &mut LoadLog,
    ) -> Result<Option<u8>, LoadError> {
        let raw: &[u8] = rec.field(l, Col::Location).unwrap_or_default();
        if let Some((name, idx)) = &self.last_loc {
            if name.len() == raw.len() && name.iter().zip(raw).all(|(a, b)| a == b) {
                return Ok(Some(*idx));
            }
        }
        let name = if raw.is_empty() {
            match &self.opts.location {
                Some(n) => n.to_ascii_lowercase(),
                None if rec.format() == Some(Format::NgsimText) => {
                    self.location_without_column(row, rec, log)
                }
                None => "unknown".to_string(),
            }
        } else {
            match std::str::from_utf8(raw) {
                Ok(s) if !s.chars().any(char::is_control) => s.to_ascii_lowercase(),
                _ => {
                    let col = rec.column_of(Col::Location);
                    log.skip(ProblemKind::BinaryLine, col, "Location is not text".into())?;
                    return Ok(None);
                }
            }
        };
        let idx = match self.locations.iter().position(|s| s.name == name) {
            Some(i) => i,
            None => {
                if self.locations.len() >= 255 {
                    let n = log.line;
                    let col = rec.column_of(Col::Location);
                    return Err(log.refuse(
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

    /// The location of a text-format row (no Location column, none given): from the
    /// recording date of Global_Time, else the file name, else `unknown`.
    fn location_without_column(&self, row: &Row, rec: &RecordReader, log: &mut LoadLog) -> String {
        let line = log.line;
        let col = rec.column_of(Col::GlobalTime);
        let g = row.global_time.unwrap_or(0);
        match row.global_time.and_then(location_from_date) {
            Some(n) => {
                log.log.add(ProblemKind::LocationFromDate, line, col, || {
                    format!("location taken as {n} from the recording date of Global_Time {g}")
                });
                n.to_string()
            }
            None => match file_stem(&self.opts.file_name) {
                Some(stem) => {
                    log.log.add(ProblemKind::LocationFromFileName, line, col, || {
                        format!(
                            "Global_Time {g} is on none of NGSIM's recording days; the location is named after the file: {stem}"
                        )
                    });
                    stem
                }
                None => "unknown".to_string(),
            },
        }
    }

    /// The span of rows this row belongs to (created when none fits).
    #[inline(always)]
    fn span_for(
        &mut self,
        loc: u8,
        row: &Row,
        clock: i64,
        rec: &RecordReader,
        log: &mut LoadLog,
    ) -> u32 {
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
        let line = log.line;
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
                    first_line: line,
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
            let col = rec.column_of(Col::FrameId);
            let (vid, frame) = (row.vid, row.frame);
            log.log.add(ProblemKind::FramesOutOfOrder, line, col, || {
                format!("Frame_ID {frame} of vehicle {vid} is earlier than its previous row; rows are sorted by time")
            });
        }
        idx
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
    let pacific = civil_date(ms - 7 * 3_600_000);
    let eastern = civil_date(ms - 5 * 3_600_000);
    match pacific {
        (2005, 4, 13) => Some("i-80"),
        (2005, 6, 15) => Some("us-101"),
        (2005, 6, 16) => Some("lankershim"),
        _ if eastern == (2006, 11, 8) => Some("peachtree"),
        _ => None,
    }
}
