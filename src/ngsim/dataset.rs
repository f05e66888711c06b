//! What a load produces: vehicles keyed by (location, period, Vehicle_ID, part), periods split
//! by time gaps, the kept rows sorted by vehicle and time, and the summary.

use super::columns::Format;
use super::options::{ClockMode, Filter};
use super::problem::{ProblemCount, ProblemKind};
use serde::Serialize;
use std::ops::Range;

/// A set of Lane_IDs 0..=255.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LaneSet([u64; 4]);

impl LaneSet {
    /// Add `lane`.
    pub fn insert(&mut self, lane: u8) {
        self.0[usize::from(lane >> 6)] |= 1u64 << (lane & 63);
    }
    /// True when `lane` is in the set.
    pub fn contains(&self, lane: u8) -> bool {
        self.0[usize::from(lane >> 6)] & (1u64 << (lane & 63)) != 0
    }
    /// Add every lane of `other`.
    pub fn union(&mut self, other: &LaneSet) {
        for i in 0..4 {
            self.0[i] |= other.0[i];
        }
    }
    /// Number of lanes in the set.
    pub fn len(&self) -> usize {
        self.0.iter().map(|w| w.count_ones() as usize).sum()
    }
    /// True when the set has no lane.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The lanes in increasing order.
    pub fn to_vec(&self) -> Vec<u8> {
        (0..=255u8).filter(|&l| self.contains(l)).collect()
    }
}

impl Filter {
    /// Keep exactly one period found by an earlier pass over the same file.
    pub fn period(p: &Period, location_name: &str) -> Self {
        Self {
            location: Some(location_name.to_string()),
            lanes: Vec::new(),
            time_ms: Some((p.start_ms, p.end_ms)),
            summary_only: false,
        }
    }
}

/// A contiguous recording interval of one location.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Period {
    /// Index into [`Dataset::locations`].
    pub location: usize,
    /// Name of that location, lower case.
    pub location_name: String,
    /// 0-based index among the periods of its location, in time order.
    pub index_in_location: usize,
    /// Clock of the first and last row (epoch ms, or 100 ms·Frame_ID; see `clock`).
    pub start_ms: i64,
    /// Clock of the last row, ms.
    pub end_ms: i64,
    /// `end_ms − start_ms`, s.
    pub duration_s: f64,
    /// How the location's time is read.
    pub clock: ClockMode,
    /// The start as UTC date-time when the clock is epoch ms.
    pub start_utc: Option<String>,
    /// Rows and vehicles of the whole file in this period.
    pub rows: u64,
    /// Vehicles of the whole file in this period.
    pub vehicles: u64,
}

/// One vehicle: a (location, period, Vehicle_ID) with reused ids split into parts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Vehicle {
    /// Index into [`Dataset::locations`].
    pub location: usize,
    /// Index into [`Dataset::periods`].
    pub period: usize,
    /// Vehicle_ID as in the file.
    pub vehicle_id: u32,
    /// 0 for the first vehicle with this id in the period, 1, 2, … for reuses (by start time).
    pub part: u32,
    /// Total_Frames of its rows.
    pub total_frames: u32,
    /// Lanes of all its rows in the file (also rows the filter did not keep).
    pub lanes: Vec<u8>,
    /// First and last time in the file, s since the period start.
    pub t_start: f64,
    /// Last time in the file, s since the period start.
    pub t_end: f64,
    /// Smallest and largest Local_Y in the file, m.
    pub y_min: f32,
    /// Largest Local_Y in the file, m.
    pub y_max: f32,
    /// Length, width (m) and class of its first row (1 motorcycle, 2 auto, 3 truck).
    pub length: f32,
    /// Width of its first row, m.
    pub width: f32,
    /// v_Class of its first row (1 motorcycle, 2 auto, 3 truck).
    pub class: u8,
    /// Line of its first row in the file.
    pub first_line: u64,
    /// Rows in the file (before duplicates were dropped).
    pub rows_in_file: u32,
    /// Its kept rows in [`Dataset::rows`].
    pub rows: Range<usize>,
}

impl Vehicle {
    /// True when its rows in the file are on more than one lane.
    pub fn changes_lane(&self) -> bool {
        self.lanes.len() > 1
    }
}

/// The kept rows, struct of arrays, sorted by vehicle then time. SI units: m, s, m/s, m/s².
/// Precision: see the parser's store; `t` is f32 seconds since the period start (step ≤ 0.25 ms
/// below 1 h, well under the 0.1 s frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    /// Index into [`Dataset::vehicles`].
    pub vehicle: Vec<u32>,
    /// Line in the file.
    pub line: Vec<u32>,
    /// Time, s since the period start.
    pub t: Vec<f32>,
    /// Local_X, lateral position of the front centre, m.
    pub x: Vec<f32>,
    /// Local_Y, longitudinal position of the front, m.
    pub y: Vec<f32>,
    /// v_Vel, speed, m/s.
    pub v: Vec<f32>,
    /// v_Acc, acceleration, m/s².
    pub a: Vec<f32>,
    /// Lane_ID.
    pub lane: Vec<u8>,
    /// Vehicle_ID of the vehicle ahead / behind (0: none), raw as in the file; resolve with
    /// [`Dataset::find_vehicle`].
    pub preceding: Vec<u32>,
    /// Vehicle_ID of the vehicle behind (0: none), raw as in the file.
    pub following: Vec<u32>,
    /// Front-to-front spacing to the preceding vehicle, m (0 when none).
    pub space_headway: Vec<f32>,
    /// Time headway, s; infinite where the file has 9999.99 (stopped).
    pub time_headway: Vec<f32>,
}

impl Rows {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when no row was kept.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// One location of the file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocationSummary {
    /// Name, lower case.
    pub name: String,
    /// Valid rows of this location in the file.
    pub rows: u64,
    /// Vehicles of this location.
    pub vehicles: u64,
    /// Every Lane_ID of its rows.
    pub lanes: Vec<u8>,
    /// Number of periods.
    pub periods: usize,
    /// How its time is read (`None`: no valid row).
    pub clock: Option<ClockMode>,
    /// Recorded time: the sum of its periods' durations, s.
    pub time_span_s: f64,
    /// Whether the filter kept this location.
    pub kept: bool,
}

/// The summary of a load (the CLI prints it as JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The file name the messages show.
    pub file: String,
    /// The format detected.
    pub format: Format,
    /// Bytes read.
    pub bytes: u64,
    /// Lines read.
    pub lines: u64,
    /// Valid data rows in the whole file (every location; duplicates included).
    pub rows: u64,
    /// Rows kept by the filter, after duplicates were dropped.
    pub rows_kept: u64,
    /// Vehicles in the whole file: (location, period, Vehicle_ID) keys, reused ids split.
    pub vehicles: u64,
    /// Vehicles with at least one kept row.
    pub vehicles_kept: u64,
    /// Every location, in order of first appearance.
    pub locations: Vec<LocationSummary>,
    /// Every period, by location then time.
    pub periods: Vec<Period>,
    /// Every Lane_ID in the file.
    pub lanes: Vec<u8>,
    /// Recorded time over all periods (sum of their durations), s.
    pub time_span_s: f64,
    /// The filter the load used.
    pub filter: Filter,
    /// One entry per kind, refusals first and notes last.
    pub problems: Vec<ProblemCount>,
    /// Problem kinds this pass could not look for: a summary pass
    /// ([`Filter::summary_only`]) keeps no rows, and duplicate and conflicting rows are
    /// found among kept rows only, so a pass that keeps rows may still report them.
    pub not_checked: Vec<ProblemKind>,
}

impl Summary {
    /// Why the filter kept nothing, naming what the file has instead: a location that is not
    /// in the file (with its locations, rows and lanes), lanes that none of the kept
    /// location's rows are on (with its lanes), or a keeping pass that kept no row. `None` when
    /// the filter found something (a summary pass keeps no rows by design).
    pub fn empty_filter(&self) -> Option<String> {
        let f = &self.filter;
        let list = |locs: &[&LocationSummary]| {
            locs.iter()
                .map(|l| {
                    format!(
                        "{} ({} rows, lanes {})",
                        l.name,
                        l.rows,
                        lane_ranges(&l.lanes)
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let all: Vec<&LocationSummary> = self.locations.iter().collect();
        if all.is_empty() {
            return None;
        }
        let located: Vec<&LocationSummary> = match &f.location {
            Some(name) => {
                let hit: Vec<&LocationSummary> = all
                    .iter()
                    .copied()
                    .filter(|l| l.name.eq_ignore_ascii_case(name.trim()))
                    .collect();
                if hit.is_empty() {
                    return Some(format!(
                        "{}: no location `{}`, so the filter keeps nothing; its locations are: {}",
                        self.file,
                        name.trim(),
                        list(&all)
                    ));
                }
                hit
            }
            None => all,
        };
        if !f.lanes.is_empty() {
            let mut there = LaneSet::default();
            for l in &located {
                for &lane in &l.lanes {
                    there.insert(lane);
                }
            }
            if !f.lanes.iter().any(|&lane| there.contains(lane)) {
                let mut asked = f.lanes.clone();
                asked.sort_unstable();
                asked.dedup();
                return Some(format!(
                    "{}: no row on lane {}{}, so the filter keeps nothing; the lanes are: {}",
                    self.file,
                    lane_ranges(&asked),
                    f.location
                        .as_ref()
                        .map_or(String::new(), |n| format!(" in {}", n.trim())),
                    list(&located)
                ));
            }
        }
        if !f.summary_only && self.rows_kept == 0 && self.rows > 0 {
            return Some(format!(
                "{}: the filter kept none of the file's {} rows{}",
                self.file,
                self.rows,
                if f.time_ms.is_some() {
                    " (no row of the chosen location and lanes is inside the time range)"
                } else {
                    ""
                }
            ));
        }
        None
    }

    /// The count of one problem kind (0 when absent).
    pub fn problem_count(&self, kind: ProblemKind) -> u64 {
        self.problems
            .iter()
            .find(|p| p.kind == kind)
            .map_or(0, |p| p.count)
    }
    /// The entry of one problem kind.
    pub fn problem(&self, kind: ProblemKind) -> Option<&ProblemCount> {
        self.problems.iter().find(|p| p.kind == kind)
    }
}

/// A loaded file.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The summary of the load.
    pub summary: Summary,
    /// Location names, lower case; index = `Vehicle::location`.
    pub locations: Vec<String>,
    /// Every period, by location then time (index = `Vehicle::period`).
    pub periods: Vec<Period>,
    /// Every vehicle of the file, sorted by (location, period, Vehicle_ID, part); those outside
    /// the filter have an empty `rows` range.
    pub vehicles: Vec<Vehicle>,
    /// The kept rows, sorted by vehicle then time.
    pub rows: Rows,
}

impl Dataset {
    /// The index of a location by name (ignoring case).
    pub fn location_index(&self, name: &str) -> Option<usize> {
        self.locations
            .iter()
            .position(|l| l.eq_ignore_ascii_case(name.trim()))
    }

    /// The vehicle with this raw Vehicle_ID in (location, period) present at time `t` (s since
    /// the period start); among reused ids, the part whose time span is nearest to `t`.
    pub fn find_vehicle(
        &self,
        location: usize,
        period: usize,
        vehicle_id: u32,
        t: f64,
    ) -> Option<usize> {
        let key = |v: &Vehicle| (v.location, v.period, v.vehicle_id);
        let want = (location, period, vehicle_id);
        let lo = self.vehicles.partition_point(|v| key(v) < want);
        let hi = self.vehicles.partition_point(|v| key(v) <= want);
        (lo..hi).min_by(|&a, &b| {
            let d = |i: usize| {
                let v = &self.vehicles[i];
                if t < v.t_start {
                    v.t_start - t
                } else if t > v.t_end {
                    t - v.t_end
                } else {
                    0.0
                }
            };
            d(a).total_cmp(&d(b))
        })
    }
}

/// (year, month, day) of the UTC date of `ms` epoch milliseconds (Hinnant's civil_from_days).
pub(crate) fn civil_date(ms: i64) -> (i64, u32, u32) {
    let days = ms.div_euclid(86_400_000);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// `YYYY-MM-DDThh:mm:ss.sZ` for epoch milliseconds.
pub(crate) fn iso_utc(ms: i64) -> String {
    let (y, m, d) = civil_date(ms);
    let in_day = ms.rem_euclid(86_400_000);
    let (h, mi, s, tenth) = (
        in_day / 3_600_000,
        in_day / 60_000 % 60,
        in_day / 1000 % 60,
        in_day % 1000 / 100,
    );
    format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{tenth}Z")
}

/// Lanes as compact ranges: `1-5, 7, 11`.
fn lane_ranges(lanes: &[u8]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < lanes.len() {
        let mut j = i;
        while j + 1 < lanes.len() && lanes[j + 1] == lanes[j] + 1 {
            j += 1;
        }
        out.push(if j > i {
            format!("{}-{}", lanes[i], lanes[j])
        } else {
            lanes[i].to_string()
        });
        i = j + 1;
    }
    out.join(", ")
}

/// The summary as text for a terminal (the JSON form is `serde_json::to_string(&summary)`).
impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let format = match self.format {
            Format::NgsimText => "NGSIM text",
            Format::PortalCsv => "portal CSV",
        };
        writeln!(
            f,
            "{}: {format}, {:.1} MB, {} lines",
            self.file,
            self.bytes as f64 / 1e6,
            self.lines
        )?;
        writeln!(
            f,
            "rows {} (kept {}), vehicles {} (kept {}), lanes {}, recorded {:.1} s",
            self.rows,
            self.rows_kept,
            self.vehicles,
            self.vehicles_kept,
            lane_ranges(&self.lanes),
            self.time_span_s
        )?;
        for l in &self.locations {
            writeln!(
                f,
                "location {}{}: {} rows, {} vehicles, lanes {}, {} period(s)",
                l.name,
                if l.kept { "" } else { " (not kept)" },
                l.rows,
                l.vehicles,
                lane_ranges(&l.lanes),
                l.periods
            )?;
            for p in self.periods.iter().filter(|p| p.location_name == l.name) {
                let start = p
                    .start_utc
                    .clone()
                    .unwrap_or_else(|| format!("frame clock {:.1} s", p.start_ms as f64 / 1000.0));
                writeln!(
                    f,
                    "  period {}: from {start}, {:.1} s, {} rows, {} vehicles",
                    p.index_in_location + 1,
                    p.duration_s,
                    p.rows,
                    p.vehicles
                )?;
            }
        }
        if self.problems.is_empty() {
            writeln!(f, "no problems")?;
        }
        if !self.not_checked.is_empty() {
            let kinds: Vec<&str> = self.not_checked.iter().map(|k| k.label()).collect();
            writeln!(
                f,
                "not checked by a summary, which keeps no rows: {} (they are found when rows are kept)",
                kinds.join(", ")
            )?;
        }
        for p in &self.problems {
            let lines: Vec<String> = p.first_lines.iter().map(u64::to_string).collect();
            writeln!(
                f,
                "{} ({}): {} (lines {}{}) e.g. {}",
                p.kind.label(),
                p.action.label(),
                p.count,
                lines.join(", "),
                if p.count > p.first_lines.len() as u64 {
                    ", …"
                } else {
                    ""
                },
                p.first.message
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn us101_start_is_14_49_39_7_utc() {
        // The US-101 data start at 1118846979700 = 07:49:39.7 PDT, 15 June 2005.
        assert_eq!(iso_utc(1_118_846_979_700), "2005-06-15T14:49:39.7Z");
        assert_eq!(civil_date(0), (1970, 1, 1));
        assert_eq!(civil_date(951_782_400_000), (2000, 2, 29));
    }

    #[test]
    fn lane_set() {
        let mut s = LaneSet::default();
        for l in [1, 7, 64, 255, 1] {
            s.insert(l);
        }
        assert_eq!(s.to_vec(), vec![1, 7, 64, 255]);
        assert_eq!(s.len(), 4);
        assert!(!s.contains(2));
    }
}
