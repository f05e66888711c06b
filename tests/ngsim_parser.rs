//! Parser fixtures generated with the exporter: text round trip, portal CSV layout, filters,
//! periods, reused ids.

mod ngsim_common;

use ngsim_common::*;
use platoon_lab::ngsim::{
    parse_bytes, ClockMode, ExportInput, ExportOptions, Filter, Format, LaneChange, Noise,
    ParseOptions, Parser, ProblemKind, FT,
};

fn opts(name: &str) -> ParseOptions {
    ParseOptions {
        file_name: name.into(),
        ..Default::default()
    }
}

#[test]
fn text_round_trip_keeps_positions_and_speeds_within_format_precision() {
    let (t, x, v) = newell_platoon(6, 600);
    let input = ExportInput {
        times: &t,
        positions: &x,
        speeds: &v,
        lanes: None,
        lane_changes: &[],
    };
    let bytes = platoon_lab::ngsim::export_ngsim_text(&input, &ExportOptions::default()).unwrap();
    let ds = parse_bytes(&bytes, opts("rt.txt")).unwrap();
    let s = &ds.summary;
    assert_eq!(s.format, Format::NgsimText);
    assert_eq!((s.rows, s.rows_kept, s.vehicles), (3600, 3600, 6));
    assert_eq!(s.lanes, vec![1]);
    assert_eq!(ds.periods.len(), 1);
    assert_eq!(ds.periods[0].clock, ClockMode::EpochMs);
    assert_eq!(
        ds.periods[0].start_utc.as_deref(),
        Some("2005-01-01T00:00:00.0Z")
    );
    assert!((s.time_span_s - 59.9).abs() < 1e-9);
    // The exporter writes nothing the parser complains about; the one note says that 2005-01-01
    // is none of NGSIM's recording days, so the location is named after the file.
    let kinds: Vec<_> = s.problems.iter().map(|p| (p.kind, p.count)).collect();
    assert_eq!(
        kinds,
        [(ProblemKind::LocationFromFileName, 1)],
        "{:?}",
        s.problems
    );
    assert!(s.problems[0].first.message.starts_with("rt.txt:1:"));
    assert_eq!(ds.locations, ["rt"]);
    // 0.0005 ft of rounding plus the f32 half-step at ~1 km.
    let tol_y = 0.0005 * FT + 1.3e-4;
    let tol_v = 0.005 * FT + 1e-5;
    let mut worst = (0.0f64, 0.0f64);
    for (k, veh) in ds.vehicles.iter().enumerate() {
        assert_eq!(veh.vehicle_id as usize, k + 1);
        assert_eq!(veh.rows.len(), 600);
        assert_eq!(veh.total_frames, 600);
        assert!((f64::from(veh.length) - 5.0).abs() < 0.05 * FT);
        for (s, r) in veh.rows.clone().enumerate() {
            assert!((f64::from(ds.rows.t[r]) - t[s]).abs() < 1e-4);
            let dy = (f64::from(ds.rows.y[r]) - x[k][s]).abs();
            let dv = (f64::from(ds.rows.v[r]) - v[k][s]).abs();
            worst = (worst.0.max(dy), worst.1.max(dv));
            assert!(dy <= tol_y, "car {k} sample {s}: y off by {dy}");
            assert!(dv <= tol_v, "car {k} sample {s}: v off by {dv}");
            // Car k+1 follows car k: Preceding is the car ahead (Vehicle_ID k), Following behind.
            assert_eq!(ds.rows.preceding[r] as usize, k);
            assert_eq!(
                ds.rows.following[r] as usize,
                if k == 5 { 0 } else { k + 2 }
            );
            if k > 0 {
                let spacing = x[k - 1][s] - x[k][s];
                assert!((f64::from(ds.rows.space_headway[r]) - spacing).abs() < 0.006 * FT);
            }
        }
    }
    // The rounding really is there (the tolerance is not vacuous) and within bounds.
    assert!(worst.0 > 1e-5 && worst.1 > 1e-4, "{worst:?}");
}

#[test]
fn section_export_lets_cars_enter_and_leave() {
    let o = ExportOptions {
        section: Some((520.0, 800.0)),
        ..Default::default()
    };
    let bytes = text_fixture(5, 900, &[], &o);
    let ds = parse_bytes(&bytes, opts("sec.txt")).unwrap();
    let (_, x, _) = newell_platoon(5, 900);
    for veh in &ds.vehicles {
        let k = veh.vehicle_id as usize - 1;
        let inside = x[k]
            .iter()
            .filter(|&&p| (520.0..=800.0).contains(&p))
            .count();
        assert_eq!(veh.rows.len(), inside);
        assert_eq!(veh.total_frames as usize, inside);
        assert!(veh.y_min >= 0.0 && veh.y_max <= 280.0 + 1e-3);
    }
}

#[test]
fn noise_is_seeded_and_has_the_requested_size() {
    let (t, x, v) = newell_platoon(4, 3000);
    let input = ExportInput {
        times: &t,
        positions: &x,
        speeds: &v,
        lanes: None,
        lane_changes: &[],
    };
    let noisy = |seed| ExportOptions {
        noise: Some(Noise {
            position_sd_m: 0.3,
            speed_sd_mps: 0.2,
            seed,
        }),
        ..Default::default()
    };
    let a = platoon_lab::ngsim::export_ngsim_text(&input, &noisy(7)).unwrap();
    let b = platoon_lab::ngsim::export_ngsim_text(&input, &noisy(7)).unwrap();
    let c = platoon_lab::ngsim::export_ngsim_text(&input, &noisy(8)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    for bytes in [a, c] {
        let ds = parse_bytes(&bytes, opts("noise.txt")).unwrap();
        let (mut sy, mut sv, mut n) = (0.0, 0.0, 0.0);
        for veh in &ds.vehicles {
            let k = veh.vehicle_id as usize - 1;
            for (s, r) in veh.rows.clone().enumerate() {
                sy += (f64::from(ds.rows.y[r]) - x[k][s]).powi(2);
                sv += (f64::from(ds.rows.v[r]) - v[k][s]).powi(2);
                n += 1.0;
            }
        }
        // 12000 draws: the s.d. estimate has a relative s.e. of 1/sqrt(2·12000) ≈ 0.65 %; 5 % is
        // eight standard errors. (Speeds are clamped at 0, which never happens at 8–12 m/s.)
        let (ey, ev) = ((sy / n).sqrt(), (sv / n).sqrt());
        assert!((ey / 0.3 - 1.0).abs() < 0.05, "position noise s.d. {ey}");
        assert!((ev / 0.2 - 1.0).abs() < 0.05, "speed noise s.d. {ev}");
    }
}

#[test]
fn lane_changes_are_recorded_even_when_the_lane_filter_drops_those_rows() {
    let changes = [LaneChange {
        car: 2,
        time: 20.0,
        lane: 2,
    }];
    let bytes = text_fixture(5, 400, &changes, &ExportOptions::default());
    let all = parse_bytes(&bytes, opts("lc.txt")).unwrap();
    assert_eq!(all.summary.lanes, vec![1, 2]);
    let car3 = &all.vehicles[2];
    assert_eq!(car3.lanes, vec![1, 2]);
    assert!(car3.changes_lane());
    assert_eq!(all.vehicles.iter().filter(|v| v.changes_lane()).count(), 1);
    // The car behind the changer follows car 2 once car 3 has left lane 1.
    let car4 = &all.vehicles[3];
    let r_late = car4.rows.end - 1;
    assert_eq!(all.rows.preceding[r_late], 2);

    let mut o = opts("lc.txt");
    o.filter = Filter {
        lanes: vec![1],
        ..Default::default()
    };
    let lane1 = parse_bytes(&bytes, o).unwrap();
    assert_eq!(lane1.summary.rows, 2000);
    assert_eq!(lane1.summary.rows_kept, 2000 - 200);
    assert_eq!(lane1.vehicles[2].lanes, vec![1, 2]);
    assert!(lane1.rows.lane.iter().all(|&l| l == 1));

    let mut o = opts("lc.txt");
    o.filter.summary_only = true;
    let summary = parse_bytes(&bytes, o).unwrap();
    assert_eq!(summary.summary.rows_kept, 0);
    assert_eq!(summary.summary.vehicles, 5);
    assert_eq!(summary.summary.lanes, vec![1, 2]);
    assert!(summary.rows.is_empty());
}

/// Two locations, I-80 with three periods (like the portal's merged I-80) reusing the same
/// Vehicle_IDs, in a shuffled lower-case header.
fn portal_fixture() -> (Vec<u8>, Vec<&'static str>) {
    let text = text_fixture(4, 300, &[], &ExportOptions::default());
    let order: Vec<&str> = vec![
        "location",
        "LANE_ID",
        "local_y",
        "vehicle_id",
        "frame_id",
        "v_vel",
        "total_frames",
        "global_time",
        "local_x",
        "global_x",
        "global_y",
        "v_length",
        "v_width",
        "v_class",
        "v_acc",
        "o_zone",
        "d_zone",
        "int_id",
        "section_id",
        "direction",
        "movement",
        "preceding",
        "following",
        "space_headway",
        "time_headway",
    ];
    let mut csv = order.join(",");
    csv.push('\n');
    // us-101 first, then the three I-80 periods 45 min and 1 h 15 min apart.
    to_portal_rows(&text, &order, "us-101", 0, &mut csv);
    for shift_min in [0u64, 45, 75] {
        to_portal_rows(&text, &order, "i-80", shift_min * 60_000, &mut csv);
    }
    (csv.into_bytes(), order)
}

#[test]
fn portal_csv_maps_columns_by_name_and_splits_periods() {
    let (bytes, _) = portal_fixture();
    let ds = parse_bytes(&bytes, opts("portal.csv")).unwrap();
    let s = &ds.summary;
    assert_eq!(s.format, Format::PortalCsv);
    assert_eq!(s.rows, 4 * 1200);
    assert_eq!(ds.locations, vec!["us-101".to_string(), "i-80".to_string()]);
    assert_eq!(s.locations[1].periods, 3);
    assert_eq!(s.locations[0].periods, 1);
    // The same ids in three I-80 periods are 12 vehicles, and no reuse is reported.
    assert_eq!(s.locations[1].vehicles, 12);
    assert_eq!(s.vehicles, 16);
    assert_eq!(s.problem_count(ProblemKind::ReusedVehicleId), 0);
    assert_eq!(s.problem_count(ProblemKind::VehicleTimeGap), 0);
    // None of the fixture's 25 names is spelled as documented: each is noted, under one kind.
    assert_eq!(s.problem_count(ProblemKind::ColumnNameCase), 25);
    let i80: Vec<_> = ds.periods.iter().filter(|p| p.location == 1).collect();
    assert_eq!(i80.len(), 3);
    assert!((i80[1].start_ms - i80[0].start_ms - 45 * 60_000).abs() < 1);
    assert!(i80
        .iter()
        .all(|p| (p.duration_s - 29.9).abs() < 1e-9 && p.vehicles == 4 && p.rows == 1200));
    // Values are mapped by name, not position.
    let text = parse_bytes(
        &text_fixture(4, 300, &[], &ExportOptions::default()),
        opts("t.txt"),
    )
    .unwrap();
    let us = ds.vehicles.iter().position(|v| v.location == 0).unwrap();
    let r = ds.vehicles[us].rows.clone();
    assert_eq!(
        ds.rows.y[r.clone()],
        text.rows.y[text.vehicles[0].rows.clone()]
    );
    assert_eq!(ds.rows.v[r], text.rows.v[text.vehicles[0].rows.clone()]);
}

#[test]
fn location_filter_and_period_filter_keep_only_their_rows() {
    let (bytes, _) = portal_fixture();
    let mut o = opts("portal.csv");
    o.filter.location = Some("I-80".into());
    let i80 = parse_bytes(&bytes, o).unwrap();
    assert_eq!(i80.summary.rows, 4800);
    assert_eq!(i80.summary.rows_kept, 3600);
    assert_eq!(i80.summary.vehicles_kept, 12);
    assert!(i80
        .rows
        .vehicle
        .iter()
        .all(|&v| i80.vehicles[v as usize].location == 1));
    assert!(i80.summary.locations[1].kept && !i80.summary.locations[0].kept);

    let p = i80
        .periods
        .iter()
        .find(|p| p.location == 1 && p.index_in_location == 2)
        .unwrap();
    let mut o = opts("portal.csv");
    o.filter = Filter::period(p, "i-80");
    let one = parse_bytes(&bytes, o).unwrap();
    assert_eq!(one.summary.rows_kept, 1200);
    assert_eq!(one.summary.vehicles_kept, 4);
    assert!(one
        .rows
        .vehicle
        .iter()
        .all(|&v| one.vehicles[v as usize].period == p_index(&one, 1, 2)));
}

fn p_index(ds: &platoon_lab::ngsim::Dataset, loc: usize, k: usize) -> usize {
    ds.periods
        .iter()
        .position(|p| p.location == loc && p.index_in_location == k)
        .unwrap()
}

#[test]
fn reused_ids_and_time_gaps_are_split_and_reported() {
    // Same ids and same period: a 30 s platoon and a 20 s platoon (other Total_Frames), both
    // starting at the same time; then the 30 s platoon again 45 s after its end (same
    // Total_Frames, a 45 s gap: longer than the 10 s split gap, shorter than the 60 s period gap).
    let a = text_fixture(3, 300, &[], &ExportOptions::default());
    let b = text_fixture(
        3,
        200,
        &[],
        &ExportOptions {
            global_time_start_ms: 1_104_537_600_000,
            ..Default::default()
        },
    );
    let c = text_fixture(
        3,
        300,
        &[],
        &ExportOptions {
            global_time_start_ms: 1_104_537_600_000 + 75_000,
            ..Default::default()
        },
    );
    let mut bytes = a.clone();
    bytes.extend_from_slice(&b);
    bytes.extend_from_slice(&c);
    let ds = parse_bytes(&bytes, opts("reuse.txt")).unwrap();
    let s = &ds.summary;
    assert_eq!(ds.periods.len(), 1);
    assert_eq!(s.vehicles, 9);
    // Per id: one part from `b` (other Total_Frames) and one from `c` (time gap); a group of
    // three whose Total_Frames differ reports both extra parts as reuse.
    assert_eq!(s.problem_count(ProblemKind::ReusedVehicleId), 6);
    let first = &s.problem(ProblemKind::ReusedVehicleId).unwrap().first;
    assert_eq!(first.line, 901); // the first row of `b`
    assert_eq!(first.column, 1);
    // Only a time gap when the Total_Frames agree:
    let mut bytes = a.clone();
    bytes.extend_from_slice(&c);
    let ds = parse_bytes(&bytes, opts("gap.txt")).unwrap();
    assert_eq!(ds.summary.vehicles, 6);
    assert_eq!(ds.summary.problem_count(ProblemKind::VehicleTimeGap), 3);
    assert_eq!(ds.summary.problem_count(ProblemKind::ReusedVehicleId), 0);
    assert_eq!(ds.vehicles[1].part, 1);
    assert!((ds.vehicles[1].t_start - 75.0).abs() < 1e-9);
    // Preceding ids resolve to the part present at that time.
    let v = ds.find_vehicle(0, 0, 1, 80.0).unwrap();
    assert_eq!((ds.vehicles[v].vehicle_id, ds.vehicles[v].part), (1, 1));
    let v = ds.find_vehicle(0, 0, 1, 10.0).unwrap();
    assert_eq!((ds.vehicles[v].vehicle_id, ds.vehicles[v].part), (1, 0));
}

#[test]
fn streaming_keeps_memory_to_the_filter() {
    let (bytes, _) = portal_fixture();
    let mut o = opts("portal.csv");
    o.filter.location = Some("us-101".into());
    let mut p = Parser::new(o);
    for chunk in bytes.chunks(4096) {
        p.feed(chunk).unwrap();
        assert!(p.rows_kept() <= 1200);
    }
    assert_eq!(p.bytes_read(), bytes.len() as u64);
    let ds = p.finish().unwrap();
    assert_eq!(ds.rows.len(), 1200);
}

#[test]
fn an_expected_row_count_changes_nothing_but_the_allocation() {
    // Exact, too small, too large; on a portal file with a filter and a text file with
    // duplicates (its finish drops rows, so the reserved columns shrink).
    let (portal, _) = portal_fixture();
    let once = text_fixture(3, 500, &[], &ExportOptions::default());
    let twice = [once.clone(), once].concat();
    for (bytes, name, location) in [
        (&portal, "portal.csv", Some("us-101")),
        (&twice, "twice.txt", None),
    ] {
        let load = |expected_rows| {
            let mut o = opts(name);
            o.filter.location = location.map(String::from);
            o.expected_rows = expected_rows;
            format!("{:?}", parse_bytes(bytes, o).unwrap())
        };
        let plain = load(None);
        for hint in [1200, 3000, 10, 1_000_000] {
            assert!(load(Some(hint)) == plain, "{name}, expected_rows {hint}");
        }
    }
}

#[test]
fn a_file_repeated_twice_drops_every_second_copy() {
    let once = text_fixture(3, 500, &[], &ExportOptions::default());
    let mut twice = once.clone();
    twice.extend_from_slice(&once);
    let ds = parse_bytes(&twice, opts("twice.txt")).unwrap();
    assert_eq!(
        (ds.summary.rows, ds.summary.rows_kept, ds.summary.vehicles),
        (3000, 1500, 3)
    );
    let d = ds.summary.problem(ProblemKind::DuplicateRow).unwrap();
    assert_eq!(d.count, 1500);
    // The earliest duplicates in file order: the first lines of the second copy.
    assert_eq!(d.first_lines, vec![1501, 1502, 1503, 1504, 1505]);
    assert_eq!(
        d.first.message,
        "twice.txt:1501:2: row of vehicle 1 is an exact duplicate of line 1; dropped"
    );
    // Each vehicle jumps back in time once, at the start of the second copy.
    assert_eq!(ds.summary.problem_count(ProblemKind::FramesOutOfOrder), 3);
}

#[test]
fn arterial_text_files_with_24_columns_load() {
    // The portal's column order without Location, whitespace-separated, no header.
    let text = text_fixture(2, 50, &[], &ExportOptions::default());
    let mut csv = String::new();
    to_portal_rows(&text, &PORTAL_ORDER[..], "x", 0, &mut csv);
    let arterial: String = csv
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            // PORTAL_ORDER is the text order + the 7 portal-only columns; rebuild the portal
            // order: 14 text columns, the six zone columns, then Preceding..Time_Headway.
            let mut out: Vec<&str> = f[..14].to_vec();
            out.extend_from_slice(&f[18..24]);
            out.extend_from_slice(&f[14..18]);
            out.join("  ")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let a = parse_bytes(arterial.as_bytes(), opts("arterial.txt")).unwrap();
    let t = parse_bytes(&text, opts("t.txt")).unwrap();
    assert_eq!(a.summary.format, Format::NgsimText);
    assert_eq!(a.rows, t.rows);
    assert_eq!(a.summary.rows, 100);
}
