//! Finishing, the fourth layer of the reader: what collection left becomes a [`Dataset`], in
//! five named steps — [`join_spans`], [`find_periods`], [`make_vehicles`], [`sort_rows`] and
//! [`summarise`].

use super::collect::{Collected, LocState, RowStore, SpanAcc};
use super::columns::Format;
use super::dataset::{iso_utc, Dataset, LaneSet, LocationSummary, Period, Rows, Summary, Vehicle};
use super::options::{ClockMode, ParseOptions};
use super::problem::{ProblemKind, ProblemLog, FIRST_LINES_KEPT};
use std::ops::Range;

/// What the earlier layers counted: the format, bytes, lines and valid rows, and the columns
/// that messages of this step name.
pub(crate) struct LoadCounts {
    pub format: Option<Format>,
    pub bytes: u64,
    pub lines: u64,
    pub good_rows: u64,
    /// 1-based field numbers of Vehicle_ID and Frame_ID (0: absent).
    pub vehicle_id_column: u32,
    pub frame_column: u32,
}

/// Group, split, sort and summarise (the second half of `Parser::finish`).
pub(crate) fn build(c: Collected, counts: LoadCounts, mut log: ProblemLog) -> Dataset {
    let Collected {
        opts,
        locations: locs,
        spans,
        mut store,
    } = c;
    let split_gap = (opts.split_gap_s.max(0.0) * 1000.0).round() as i64;
    let period_gap = (opts.period_gap_s.max(0.0) * 1000.0).round() as i64;

    let (mut merged, span_to_merged) = join_spans(&spans, split_gap);
    drop(spans);
    let (periods, loc_periods) = find_periods(&locs, &mut merged, period_gap);
    let (mut vehicles, merged_to_vehicle) =
        make_vehicles(&merged, &periods, &opts, &mut log, counts.vehicle_id_column);
    // From here on, `store.span` holds the vehicle index of each row.
    for s in &mut store.span {
        *s = merged_to_vehicle[span_to_merged[*s as usize] as usize];
    }
    drop(span_to_merged);
    drop(merged_to_vehicle);
    let rows = sort_rows(
        store,
        &mut vehicles,
        &periods,
        &mut log,
        counts.frame_column,
    );
    let summary = summarise(
        &locs,
        &loc_periods,
        &periods,
        &vehicles,
        &rows,
        &opts,
        counts,
        log,
    );
    Dataset {
        summary,
        locations: locs.into_iter().map(|l| l.name).collect(),
        periods,
        vehicles,
        rows,
    }
}

/// Merged run of rows (after joining spans that touch).
struct Merged {
    key: u64,
    sig: u32,
    min: i64,
    max: i64,
    rows: u32,
    first_line: u64,
    lanes: LaneSet,
    y_min: f32,
    y_max: f32,
    length: f32,
    width: f32,
    class: u8,
    period: usize,
}

/// Step 1: join spans of the same (location, id, Total_Frames) that overlap or come within
/// `split_gap` ms. Returns the merged runs and, per span, the index of its run.
fn join_spans(spans: &[SpanAcc], split_gap: i64) -> (Vec<Merged>, Vec<u32>) {
    let mut order: Vec<u32> = (0..spans.len() as u32).collect();
    order.sort_unstable_by_key(|&i| {
        let s = &spans[i as usize];
        (s.key, s.sig, s.min, s.first_line)
    });
    let mut merged: Vec<Merged> = Vec::new();
    let mut span_to_merged = vec![0u32; spans.len()];
    for &i in &order {
        let s = &spans[i as usize];
        if let Some(m) = merged.last_mut() {
            if m.key == s.key && m.sig == s.sig && s.min <= m.max + split_gap {
                m.max = m.max.max(s.max);
                m.rows += s.rows;
                m.lanes.union(&s.lanes);
                m.y_min = m.y_min.min(s.y_min);
                m.y_max = m.y_max.max(s.y_max);
                if s.first_line < m.first_line {
                    m.first_line = s.first_line;
                    m.length = s.length;
                    m.width = s.width;
                    m.class = s.class;
                }
                span_to_merged[i as usize] = (merged.len() - 1) as u32;
                continue;
            }
        }
        span_to_merged[i as usize] = merged.len() as u32;
        merged.push(Merged {
            key: s.key,
            sig: s.sig,
            min: s.min,
            max: s.max,
            rows: s.rows,
            first_line: s.first_line,
            lanes: s.lanes,
            y_min: s.y_min,
            y_max: s.y_max,
            length: s.length,
            width: s.width,
            class: s.class,
            period: 0,
        });
    }
    (merged, span_to_merged)
}

/// Step 2: periods, per location the union of the runs' time spans split at gaps longer than
/// `period_gap` ms; each run is given its period, whose row and vehicle counts it adds to.
/// Returns the periods and, per location, the range of its periods.
fn find_periods(
    locs: &[LocState],
    merged: &mut [Merged],
    period_gap: i64,
) -> (Vec<Period>, Vec<Range<usize>>) {
    let mut periods: Vec<Period> = Vec::new();
    let mut loc_periods: Vec<Range<usize>> = Vec::new();
    for (li, ls) in locs.iter().enumerate() {
        let mut iv: Vec<(i64, i64)> = merged
            .iter()
            .filter(|m| (m.key >> 32) as usize == li)
            .map(|m| (m.min, m.max))
            .collect();
        iv.sort_unstable();
        let first = periods.len();
        let clock = ls.clock.unwrap_or(ClockMode::Frame);
        for (a, b) in iv {
            let in_loc = periods.len() > first;
            if let Some(last) = periods.last_mut() {
                if in_loc && a <= last.end_ms + period_gap {
                    last.end_ms = last.end_ms.max(b);
                    continue;
                }
            }
            periods.push(Period {
                location: li,
                location_name: ls.name.clone(),
                index_in_location: periods.len() - first,
                start_ms: a,
                end_ms: b,
                duration_s: 0.0,
                clock,
                start_utc: None,
                rows: 0,
                vehicles: 0,
            });
        }
        loc_periods.push(first..periods.len());
    }
    for p in &mut periods {
        p.duration_s = (p.end_ms - p.start_ms) as f64 / 1000.0;
        if p.clock == ClockMode::EpochMs {
            p.start_utc = Some(iso_utc(p.start_ms));
        }
    }
    for m in merged.iter_mut() {
        let r = loc_periods[(m.key >> 32) as usize].clone();
        let k = periods[r.clone()].partition_point(|p| p.start_ms <= m.min);
        m.period = r.start + k.saturating_sub(1);
        let p = &mut periods[m.period];
        p.rows += u64::from(m.rows);
        p.vehicles += 1;
    }
    (periods, loc_periods)
}

/// Step 3: vehicles, sorted by (location, period, id, start); reused ids become parts, each
/// split noted at its first line. Returns the vehicles (with empty row ranges) and, per run,
/// the index of its vehicle.
fn make_vehicles(
    merged: &[Merged],
    periods: &[Period],
    opts: &ParseOptions,
    log: &mut ProblemLog,
    vid_col: u32,
) -> (Vec<Vehicle>, Vec<u32>) {
    let mut morder: Vec<u32> = (0..merged.len() as u32).collect();
    morder.sort_unstable_by_key(|&i| {
        let m = &merged[i as usize];
        (
            (m.key >> 32),
            m.period,
            m.key & 0xffff_ffff,
            m.min,
            m.first_line,
        )
    });
    let mut merged_to_vehicle = vec![0u32; merged.len()];
    let mut vehicles: Vec<Vehicle> = Vec::with_capacity(merged.len());
    let mut splits: Vec<(u64, ProblemKind, String)> = Vec::new();
    let mut g = 0;
    while g < morder.len() {
        let m0 = &merged[morder[g] as usize];
        let mut h = g + 1;
        while h < morder.len() {
            let m = &merged[morder[h] as usize];
            if m.key != m0.key || m.period != m0.period {
                break;
            }
            h += 1;
        }
        let group = &morder[g..h];
        let sigs_differ = group.iter().any(|&i| merged[i as usize].sig != m0.sig);
        for (part, &i) in group.iter().enumerate() {
            let m = &merged[i as usize];
            let p = &periods[m.period];
            merged_to_vehicle[i as usize] = vehicles.len() as u32;
            let vid = (m.key & 0xffff_ffff) as u32;
            if part > 0 {
                let (kind, text) = if sigs_differ {
                    (
                        ProblemKind::ReusedVehicleId,
                        format!(
                            "Vehicle_ID {vid} is used by {} vehicles in {} period {} (Total_Frames differ); split into parts",
                            group.len(),
                            p.location_name,
                            p.index_in_location + 1
                        ),
                    )
                } else {
                    (
                        ProblemKind::VehicleTimeGap,
                        format!(
                            "Vehicle_ID {vid} has rows more than {} s apart in {} period {}; split into {} vehicles",
                            opts.split_gap_s,
                            p.location_name,
                            p.index_in_location + 1,
                            group.len()
                        ),
                    )
                };
                splits.push((m.first_line, kind, text));
            }
            vehicles.push(Vehicle {
                location: (m.key >> 32) as usize,
                period: m.period,
                vehicle_id: vid,
                part: part as u32,
                total_frames: m.sig,
                lanes: m.lanes.to_vec(),
                t_start: (m.min - p.start_ms) as f64 / 1000.0,
                t_end: (m.max - p.start_ms) as f64 / 1000.0,
                y_min: m.y_min,
                y_max: m.y_max,
                length: m.length,
                width: m.width,
                class: m.class,
                first_line: m.first_line,
                rows_in_file: m.rows,
                rows: 0..0,
            });
        }
        g = h;
    }
    splits.sort_by_key(|s| s.0);
    for (line, kind, text) in splits {
        log.add(kind, line, vid_col, || text);
    }
    (vehicles, merged_to_vehicle)
}

/// A dropped row: (its line, the line of the row kept instead, Vehicle_ID).
type DroppedRow = (u32, u32, u32);

/// Step 4: the kept rows (`store.span` holding each row's vehicle) sorted by (vehicle, clock,
/// line), duplicates dropped and noted, the clock turned into seconds since the period start,
/// and each vehicle given its row range. All in place, so the peak is the store plus one index
/// (unsorted files) or one column (`t`).
fn sort_rows(
    mut store: RowStore,
    vehicles: &mut [Vehicle],
    periods: &[Period],
    log: &mut ProblemLog,
    frame_col: u32,
) -> Rows {
    let n = store.y.len();
    let key = |s: &RowStore, r: usize| (s.span[r], s.clock[r], s.line[r]);
    // Files sorted by vehicle and frame (the original text files) need no sort.
    let sorted = (1..n).all(|r| key(&store, r - 1) <= key(&store, r));
    let mut order: Vec<u32> = Vec::new();
    if !sorted {
        order = (0..n as u32).collect();
        order.sort_unstable_by_key(|&r| key(&store, r as usize));
    }
    let same_values = |s: &RowStore, a: usize, b: usize| {
        s.x[a].to_bits() == s.x[b].to_bits()
            && s.y[a].to_bits() == s.y[b].to_bits()
            && s.v[a].to_bits() == s.v[b].to_bits()
            && s.a[a].to_bits() == s.a[b].to_bits()
            && s.lane[a] == s.lane[b]
            && s.preceding[a] == s.preceding[b]
            && s.following[a] == s.following[b]
            && s.space_headway[a].to_bits() == s.space_headway[b].to_bits()
            && s.time_headway[a].to_bits() == s.time_headway[b].to_bits()
    };
    // Per kind: the count, and the earliest few (line, earlier line, Vehicle_ID) — bounded
    // memory even when a whole file is repeated.
    let mut dropped: [(u64, Vec<DroppedRow>); 2] = [(0, Vec::new()), (0, Vec::new())];
    // The kept rows: `order[..kept]` (unsorted), or rows `..kept` once compacted (sorted).
    let mut kept = 0;
    for k in 0..n {
        let r = if sorted { k } else { order[k] as usize };
        if kept > 0 {
            let prev = if sorted {
                kept - 1
            } else {
                order[kept - 1] as usize
            };
            if store.span[prev] == store.span[r] && store.clock[prev] == store.clock[r] {
                let d = &mut dropped[usize::from(!same_values(&store, prev, r))];
                d.0 += 1;
                let vid = vehicles[store.span[r] as usize].vehicle_id;
                d.1.push((store.line[r], store.line[prev], vid));
                if d.1.len() > 4 * FIRST_LINES_KEPT {
                    d.1.sort_unstable();
                    d.1.truncate(FIRST_LINES_KEPT);
                }
                continue;
            }
        }
        if sorted {
            if kept != r {
                store.copy_row(r, kept);
            }
        } else {
            // Dropped rows collect behind the kept ones; `order` stays a permutation.
            order.swap(kept, k);
        }
        kept += 1;
    }
    if !sorted {
        store.permute(&mut order);
        drop(order);
    }
    store.truncate(kept);
    for (i, (count, mut first)) in dropped.into_iter().enumerate() {
        let (kind, what) = if i == 0 {
            (ProblemKind::DuplicateRow, "an exact duplicate of")
        } else {
            (
                ProblemKind::ConflictingRow,
                "the same vehicle and frame as, with other values than,",
            )
        };
        first.sort_unstable();
        first.truncate(FIRST_LINES_KEPT);
        for &(line, prev, vid) in &first {
            log.add(kind, u64::from(line), frame_col, || {
                format!("row of vehicle {vid} is {what} line {prev}; dropped")
            });
        }
        log.add_more(kind, count - first.len() as u64);
    }
    let t: Vec<f32> = store
        .clock
        .iter()
        .zip(&store.span)
        .map(|(&c, &v)| {
            let start = periods[vehicles[v as usize].period].start_ms;
            ((c - start) as f64 / 1000.0) as f32
        })
        .collect();
    drop(store.clock);
    let rows = Rows {
        vehicle: store.span,
        line: store.line,
        t,
        x: store.x,
        y: store.y,
        v: store.v,
        a: store.a,
        lane: store.lane,
        preceding: store.preceding,
        following: store.following,
        space_headway: store.space_headway,
        time_headway: store.time_headway,
    };
    let mut i = 0;
    while i < rows.vehicle.len() {
        let v = rows.vehicle[i];
        let mut j = i + 1;
        while j < rows.vehicle.len() && rows.vehicle[j] == v {
            j += 1;
        }
        vehicles[v as usize].rows = i..j;
        i = j;
    }
    rows
}

/// Step 5: the summary of the load.
#[allow(clippy::too_many_arguments)]
fn summarise(
    locs: &[LocState],
    loc_periods: &[Range<usize>],
    periods: &[Period],
    vehicles: &[Vehicle],
    rows: &Rows,
    opts: &ParseOptions,
    counts: LoadCounts,
    log: ProblemLog,
) -> Summary {
    let mut lanes = LaneSet::default();
    let locations: Vec<LocationSummary> = locs
        .iter()
        .enumerate()
        .map(|(li, ls)| {
            lanes.union(&ls.lanes);
            let r = loc_periods[li].clone();
            LocationSummary {
                name: ls.name.clone(),
                rows: ls.rows,
                vehicles: vehicles.iter().filter(|v| v.location == li).count() as u64,
                lanes: ls.lanes.to_vec(),
                periods: r.len(),
                clock: ls.clock,
                time_span_s: periods[r].iter().map(|p| p.duration_s).sum(),
                kept: ls.keep && !opts.filter.summary_only,
            }
        })
        .collect();
    Summary {
        file: opts.file_name.clone(),
        format: counts.format.unwrap_or(Format::NgsimText),
        bytes: counts.bytes,
        lines: counts.lines,
        rows: counts.good_rows,
        rows_kept: rows.len() as u64,
        vehicles: vehicles.len() as u64,
        vehicles_kept: vehicles.iter().filter(|v| !v.rows.is_empty()).count() as u64,
        locations,
        periods: periods.to_vec(),
        lanes: lanes.to_vec(),
        time_span_s: periods.iter().map(|p| p.duration_s).sum(),
        filter: opts.filter.clone(),
        problems: log.into_sorted(),
        not_checked: if opts.filter.summary_only {
            vec![ProblemKind::DuplicateRow, ProblemKind::ConflictingRow]
        } else {
            Vec::new()
        },
    }
}
