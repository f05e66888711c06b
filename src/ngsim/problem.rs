//! Problems found while reading a file: what, where (file, line, column) and what was done.
//!
//! Every problem has a [`ProblemKind`], and every kind has one fixed [`Action`]: the load is
//! refused, the line is skipped, the row is dropped, a vehicle is split, rows are re-sorted, a
//! column is ignored, or it is only a note. The table is in [`ProblemKind::action`].

use serde::Serialize;
use std::fmt;

/// How many line numbers are kept per kind.
pub const FIRST_LINES_KEPT: usize = 5;

enum_with_all! {
    /// What kind of problem. The action taken for each kind is [`ProblemKind::action`].
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
    #[serde(rename_all = "snake_case")]
    pub enum ProblemKind {
        // ---- the load is refused ----
        /// No data at all (zero bytes, or only blank lines / a byte-order mark).
        EmptyFile,
        /// Binary content: NUL or control bytes, or invalid UTF-8, in the first line.
        NotText,
        /// Neither the 18-column text format nor a header line with NGSIM column names.
        UnknownFormat,
        /// The portal header is there but no data line follows.
        HeaderOnly,
        /// A column the analysis needs (Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID) is absent
        /// from the header.
        MissingColumn,
        /// The same column name twice in the header.
        DuplicateColumn,
        /// A line longer than [`crate::ngsim::MAX_LINE`] bytes.
        LineTooLong,
        /// More bad lines than good ones (after at least 1000 bad lines), or no valid row at all.
        TooManyBadLines,
        /// More than 255 distinct Location names.
        TooManyLocations,
        /// A file read whole (an experiment CSV) is larger than the budget's bytes limit
        /// ([`crate::budget::Limits::bytes`]).
        FileTooLarge,
        // ---- the line is skipped ----
        /// A data line with the wrong number of fields.
        WrongColumnCount,
        /// Text (or nothing) where a number belongs, or a non-finite number.
        BadNumber,
        /// The last line has no line end and does not parse: the file was cut.
        TruncatedLastLine,
        /// v_Vel < 0.
        NegativeSpeed,
        /// A value outside any plausible range (|Local_Y| > 100 km, v_Vel > 100 m/s, Lane_ID > 255,
        /// Vehicle_ID 0, a Global_Time that is not epoch ms in a location whose first row had one).
        ImplausibleValue,
        /// A data line with NUL/control bytes or invalid UTF-8 after a valid start.
        BinaryLine,
        /// The header line repeated inside the data (concatenated files).
        RepeatedHeader,
        // ---- a row is dropped ----
        /// An exact duplicate of an earlier row of the same vehicle and frame (kept rows only).
        DuplicateRow,
        /// Same vehicle (after splitting) and frame as an earlier row but different values: the
        /// first row in file order is kept.
        ConflictingRow,
        // ---- a vehicle is split ----
        /// The same Vehicle_ID in one location and period with different Total_Frames: different
        /// vehicles sharing an id (the portal's "repeats are not associated"); split.
        ReusedVehicleId,
        /// The same Vehicle_ID and Total_Frames with a time gap longer than the split gap; split.
        VehicleTimeGap,
        // ---- rows are re-sorted ----
        /// A row earlier in time than the previous row of the same vehicle (rows are sorted).
        FramesOutOfOrder,
        // ---- a column is ignored ----
        /// A header name that is not an NGSIM column.
        UnknownColumn,
        // ---- notes ----
        /// An optional column is absent from the header; its default is used.
        MissingOptionalColumn,
        /// A header name matched an NGSIM column only when case is ignored (e.g. `v_length`).
        ColumnNameCase,
        /// Global_Time is not epoch milliseconds in this location (Peachtree in the portal file:
        /// 1163030300 + 100·Frame_ID); time is taken from Frame_ID (0.1 s per frame).
        FrameClock,
        /// Time_Headway 9999.99: the NGSIM code for a stopped vehicle; read as infinite headway.
        StoppedTimeHeadway,
        /// A blank line (skipped, harmless).
        BlankLine,
        /// The last line has no line end but parsed as complete.
        MissingFinalNewline,
        /// The location of a text-format file was inferred from the recording date of Global_Time.
        LocationFromDate,
        /// A text-format file recorded on none of NGSIM's days (a simulation, another site): its
        /// location is named after the file.
        LocationFromFileName,
    }
}

enum_with_all! {
    /// What the parser did about a problem.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
    #[serde(rename_all = "snake_case")]
    pub enum Action {
        /// The load is refused: nothing of the file is kept.
        Refused,
        /// The line is skipped and counted.
        LineSkipped,
        /// The row is dropped (it was a duplicate or a conflict).
        RowDropped,
        /// A Vehicle_ID was split into several vehicles.
        VehicleSplit,
        /// Rows were re-sorted by time.
        Sorted,
        /// A column was ignored.
        ColumnIgnored,
        /// Nothing was changed; this is information.
        Note,
    }
}

impl ProblemKind {
    /// The kind in a few words, as the page's problem table and the CLI's summary say it.
    pub fn label(self) -> &'static str {
        use ProblemKind::*;
        match self {
            EmptyFile => "empty file",
            NotText => "not text",
            UnknownFormat => "unknown format",
            HeaderOnly => "header only",
            MissingColumn => "missing column",
            DuplicateColumn => "duplicate column",
            LineTooLong => "line too long",
            TooManyBadLines => "too many bad lines",
            TooManyLocations => "too many locations",
            FileTooLarge => "file too large",
            WrongColumnCount => "wrong column count",
            BadNumber => "not a number",
            TruncatedLastLine => "truncated last line",
            NegativeSpeed => "negative speed",
            ImplausibleValue => "implausible value",
            BinaryLine => "binary line",
            RepeatedHeader => "repeated header",
            DuplicateRow => "duplicate row",
            ConflictingRow => "conflicting row",
            ReusedVehicleId => "reused Vehicle_ID",
            VehicleTimeGap => "time gap in a vehicle",
            FramesOutOfOrder => "frames out of order",
            UnknownColumn => "unknown column",
            MissingOptionalColumn => "missing optional column",
            ColumnNameCase => "column name case",
            FrameClock => "clock from Frame_ID",
            StoppedTimeHeadway => "stopped (Time_Headway 9999.99)",
            BlankLine => "blank line",
            MissingFinalNewline => "no final line end",
            LocationFromDate => "location from the date",
            LocationFromFileName => "location from the file name",
        }
    }

    /// The fixed action for this kind.
    pub fn action(self) -> Action {
        use ProblemKind::*;
        match self {
            EmptyFile | NotText | UnknownFormat | HeaderOnly | MissingColumn | DuplicateColumn
            | LineTooLong | TooManyBadLines | TooManyLocations | FileTooLarge => Action::Refused,
            WrongColumnCount | BadNumber | TruncatedLastLine | NegativeSpeed | ImplausibleValue
            | BinaryLine | RepeatedHeader => Action::LineSkipped,
            DuplicateRow | ConflictingRow => Action::RowDropped,
            ReusedVehicleId | VehicleTimeGap => Action::VehicleSplit,
            FramesOutOfOrder => Action::Sorted,
            UnknownColumn => Action::ColumnIgnored,
            MissingOptionalColumn
            | ColumnNameCase
            | FrameClock
            | StoppedTimeHeadway
            | BlankLine
            | MissingFinalNewline
            | LocationFromDate
            | LocationFromFileName => Action::Note,
        }
    }
}

impl Action {
    /// The action in a few words.
    pub fn label(self) -> &'static str {
        match self {
            Action::Refused => "load refused",
            Action::LineSkipped => "line skipped",
            Action::RowDropped => "row dropped",
            Action::VehicleSplit => "vehicle split",
            Action::Sorted => "rows sorted",
            Action::ColumnIgnored => "column ignored",
            Action::Note => "note",
        }
    }
}

/// One problem: kind, 1-based line, 1-based column (the field number; 0 when the whole line or
/// file is meant) and a message that names the file, the line and the column.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// What went wrong.
    pub kind: ProblemKind,
    /// What the reader did about it.
    pub action: Action,
    /// 1-based line (0: the whole file).
    pub line: u64,
    /// 1-based field number (0: the whole line).
    pub column: u32,
    /// `file:line:column: text`.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// The error of a refused load: the problem that refused it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadError {
    /// The problem that refused the load.
    pub problem: Problem,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (load refused)", self.problem.message)
    }
}

impl std::error::Error for LoadError {}

/// All problems of one kind: how many, the first line numbers, and the first message in full.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProblemCount {
    /// The kind.
    pub kind: ProblemKind,
    /// What the reader did about it.
    pub action: Action,
    /// How many times it happened.
    pub count: u64,
    /// Up to [`FIRST_LINES_KEPT`] line numbers, in the order found.
    pub first_lines: Vec<u64>,
    /// The first problem of this kind.
    pub first: Problem,
}

/// Counts problems by kind, keeping the first few. Messages are only formatted for the first
/// occurrence of a kind (no allocation per bad row after that).
#[derive(Debug, Clone, Default)]
pub(crate) struct ProblemLog {
    file: String,
    kinds: Vec<ProblemCount>,
}

impl ProblemLog {
    pub fn new(file: &str) -> Self {
        Self {
            file: file.to_string(),
            kinds: Vec::new(),
        }
    }

    /// `file:line:column: text` (column omitted when 0, line omitted when 0).
    pub fn make(&self, kind: ProblemKind, line: u64, column: u32, text: &str) -> Problem {
        let message = match (line, column) {
            (0, _) => format!("{}: {}", self.file, text),
            (l, 0) => format!("{}:{}: {}", self.file, l, text),
            (l, c) => format!("{}:{}:{}: {}", self.file, l, c, text),
        };
        Problem {
            kind,
            action: kind.action(),
            line,
            column,
            message,
        }
    }

    /// Record one occurrence; `text` is only called for the first of its kind.
    pub fn add(
        &mut self,
        kind: ProblemKind,
        line: u64,
        column: u32,
        text: impl FnOnce() -> String,
    ) {
        if let Some(k) = self.kinds.iter_mut().find(|k| k.kind == kind) {
            k.count += 1;
            if k.first_lines.len() < FIRST_LINES_KEPT {
                k.first_lines.push(line);
            }
            return;
        }
        let first = self.make(kind, line, column, &text());
        self.kinds.push(ProblemCount {
            kind,
            action: kind.action(),
            count: 1,
            first_lines: vec![line],
            first,
        });
    }

    /// Count `n` more occurrences of a kind already recorded (their lines are not kept).
    pub fn add_more(&mut self, kind: ProblemKind, n: u64) {
        if let Some(k) = self.kinds.iter_mut().find(|k| k.kind == kind) {
            k.count += n;
        }
    }

    /// The message of the earliest skipped line, if any.
    pub fn first_of_skips(&self) -> Option<String> {
        self.kinds
            .iter()
            .filter(|k| k.action == Action::LineSkipped)
            .min_by_key(|k| k.first.line)
            .map(|k| k.first.message.clone())
    }

    /// Problems sorted by kind (refusals first, notes last).
    pub fn into_sorted(mut self) -> Vec<ProblemCount> {
        self.kinds.sort_by_key(|k| k.kind);
        self.kinds
    }
}
