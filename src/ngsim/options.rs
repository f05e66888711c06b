//! What a load takes: the [`ParseOptions`] with their [`Filter`], and the [`ClockMode`] a
//! location's time is read in. The lowest layer of the reader, below the types of what a load
//! produces (`dataset`).

use serde::{Deserialize, Serialize};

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
    /// What to keep.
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
