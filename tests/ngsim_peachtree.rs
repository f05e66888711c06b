//! The real portal sample (tests/data): header, quirks, reuse of Vehicle_IDs. The expected
//! values are computed here from the raw CSV with a naive reader, not copied from the parser.

use platoon_lab::ngsim::{parse_bytes, ClockMode, Format, ParseOptions, ProblemKind, FT};
use std::collections::{HashMap, HashSet};

const SAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/ngsim-portal-peachtree-sample.csv"
);

fn sample() -> Vec<u8> {
    std::fs::read(SAMPLE)
        .unwrap_or_else(|e| panic!("{SAMPLE}: {e} (tests/data is part of the repository)"))
}

#[test]
fn peachtree_sample_loads_with_its_quirks_reported() {
    let bytes = sample();
    let text = std::str::from_utf8(&bytes).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
            .unwrap()
    };
    let (c_vid, c_frame, c_total, c_th, c_vel) = (
        col("vehicle_id"),
        col("frame_id"),
        col("total_frames"),
        col("time_headway"),
        col("v_vel"),
    );
    let mut pairs: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    let mut keys: HashSet<(u32, u32)> = HashSet::new();
    let mut stopped = 0;
    for (i, l) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        let vid: u32 = f[c_vid].parse().unwrap();
        pairs
            .entry((vid, f[c_frame].parse().unwrap()))
            .or_default()
            .push(i as u32 + 1);
        keys.insert((vid, f[c_total].parse().unwrap()));
        stopped += usize::from(f[c_th] == "9999.99");
    }
    let shared: Vec<&Vec<u32>> = pairs.values().filter(|v| v.len() > 1).collect();
    assert_eq!(
        shared.len(),
        19,
        "SOURCES.md: 19 rows share a (Vehicle_ID, Frame_ID) pair"
    );

    let ds = parse_bytes(
        &bytes,
        ParseOptions {
            file_name: "peachtree.csv".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let s = &ds.summary;
    assert_eq!(s.format, Format::PortalCsv);
    assert_eq!(s.rows, 5000);
    assert_eq!(s.rows_kept, 5000);
    assert_eq!(ds.locations, vec!["peachtree".to_string()]);
    assert_eq!(s.lanes, vec![1, 2, 11]);
    // Vehicles = distinct (Vehicle_ID, Total_Frames): the reused ids are split.
    assert_eq!(s.vehicles as usize, keys.len());
    assert!(s.vehicles > 162);

    // Quirk 1: lower-case v_length, matched ignoring case and noted at its column.
    let p = s.problem(ProblemKind::ColumnNameCase).unwrap();
    assert_eq!(
        (p.first.line, p.first.column as usize),
        (1, col("v_length") + 1)
    );
    assert!(p.first.message.contains("'v_length'"));
    // Quirk 2: Time_Headway 9999.99 counted and read as infinite.
    assert_eq!(
        s.problem_count(ProblemKind::StoppedTimeHeadway) as usize,
        stopped
    );
    assert_eq!(
        ds.rows
            .time_headway
            .iter()
            .filter(|t| t.is_infinite())
            .count(),
        stopped
    );
    // Quirk 3: Global_Time is not epoch ms: time from Frame_ID.
    assert_eq!(s.problem_count(ProblemKind::FrameClock), 1);
    assert!(ds
        .periods
        .iter()
        .all(|p| p.clock == ClockMode::Frame && p.start_utc.is_none()));
    // Quirk 4: every row pair sharing (Vehicle_ID, Frame_ID) lands in two different vehicles
    // with that same id, and the reuse is reported.
    let by_line: HashMap<u32, usize> = ds
        .rows
        .line
        .iter()
        .enumerate()
        .map(|(r, &l)| (l, r))
        .collect();
    for lines in &shared {
        let (a, b) = (by_line[&lines[0]], by_line[&lines[1]]);
        let (va, vb) = (ds.rows.vehicle[a] as usize, ds.rows.vehicle[b] as usize);
        assert_ne!(va, vb, "lines {lines:?} are one vehicle");
        assert_eq!(ds.vehicles[va].vehicle_id, ds.vehicles[vb].vehicle_id);
        assert_ne!(ds.vehicles[va].total_frames, ds.vehicles[vb].total_frames);
    }
    assert!(s.problem_count(ProblemKind::ReusedVehicleId) >= 1);
    assert_eq!(s.problem_count(ProblemKind::DuplicateRow), 0);
    assert_eq!(s.problem_count(ProblemKind::ConflictingRow), 0);
    // The rows are sorted by time (the file is sorted by Global_Y): noted, and fixed.
    assert!(s.problem_count(ProblemKind::FramesOutOfOrder) > 0);
    for v in &ds.vehicles {
        assert!(ds.rows.t[v.rows.clone()].windows(2).all(|w| w[0] < w[1]));
    }
    // Units: line 2's speed in m/s; its time is 0.1 s·Frame_ID since its period's start.
    let line2: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let r = by_line[&2];
    let v_ft: f64 = line2[c_vel].parse().unwrap();
    assert!((f64::from(ds.rows.v[r]) - v_ft * FT).abs() < 1e-5);
    let frame: f64 = line2[c_frame].parse().unwrap();
    let p = &ds.periods[ds.vehicles[ds.rows.vehicle[r] as usize].period];
    assert!((f64::from(ds.rows.t[r]) - (frame * 0.1 - p.start_ms as f64 / 1000.0)).abs() < 1e-3);
    // The summary serialises with the field names the CLI prints.
    let json = serde_json::to_value(s).unwrap();
    for k in [
        "format",
        "rows",
        "vehicles",
        "locations",
        "periods",
        "lanes",
        "problems",
    ] {
        assert!(json.get(k).is_some(), "{k}");
    }
    assert_eq!(json["format"], "portal-csv");
    // The terminal form names the file, the location and each problem kind.
    let text = s.to_string();
    assert!(text.starts_with("peachtree.csv: portal CSV"), "{text}");
    assert!(
        text.contains("location peachtree: 5000 rows") && text.contains("lanes 1-2, 11"),
        "{text}"
    );
    assert!(text.contains("reused Vehicle_ID (vehicle split)"), "{text}");
}

#[test]
fn peachtree_sample_chunked_equals_whole() {
    let bytes = sample();
    let whole = parse_bytes(&bytes, ParseOptions::default()).unwrap();
    for size in [1usize, 3, 64, 4093, 65_536] {
        let mut p = platoon_lab::ngsim::Parser::new(ParseOptions::default());
        for c in bytes.chunks(size) {
            p.feed(c).unwrap();
        }
        assert_eq!(p.finish().unwrap(), whole, "chunk size {size}");
    }
}

#[test]
fn peachtree_lane_1_says_why_no_platoon_qualifies_with_counts() {
    use platoon_lab::ngsim::{candidate_shortfall, propose_platoons, LaneDiagram, PlatoonOptions};
    let bytes = sample();
    let ds = parse_bytes(
        &bytes,
        ParseOptions {
            file_name: "peachtree.csv".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let opts = PlatoonOptions::default();
    let d = LaneDiagram::new(&ds, 0, 1, &opts).unwrap();
    assert!(propose_platoons(&d, &opts).is_empty());
    let why = candidate_shortfall(&d, &opts);
    // Counted from the diagram's own flags: the shortfall must agree with them.
    let changers = d.vehicles.iter().filter(|v| v.changes_lane).count();
    let short = d
        .vehicles
        .iter()
        .filter(|v| v.short && !v.changes_lane)
        .count();
    assert_eq!(
        (why.vehicles, why.lane_changers, why.short_stays),
        (d.vehicles.len(), changers, short)
    );
    // The reading of this excerpt: 20 of the 23 lane-1 vehicles are short stays.
    assert_eq!((why.vehicles, why.short_stays), (23, 20), "{why:?}");
    assert!(
        why.message.contains("of its 23 vehicles") && why.message.contains("20 stay only shortly"),
        "{}",
        why.message
    );
    let rest = why.vehicles - why.lane_changers - why.short_stays;
    assert_eq!(
        why.too_short + why.formed_outside + why.no_growth,
        rest,
        "every remaining leader is accounted for: {why:?}"
    );
}
