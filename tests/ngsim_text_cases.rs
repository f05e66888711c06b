//! NGSIM text files written by hand (not by the project's exporter): a few vehicles over a few
//! frames, every column the lab reads, checked against values computed here from the file's
//! numbers (feet and ft/s to metres and m/s: × 0.3048 exactly, then stored as f32; time from
//! Global_Time in ms since the period's first row). Layout variants (spacing, tabs, CRLF, rows
//! interleaved by frame), the real first row of US-101 07:50 quoted in docs/DATA.md, and the
//! 24-column arterial layout.

use platoon_lab::ngsim::platoon::{LaneDiagram, PlatoonOptions};
use platoon_lab::ngsim::{parse_bytes, ClockMode, Dataset, Format, ParseOptions, ProblemKind};

/// Metres per foot (exact, by definition of the international foot).
const FOOT: f64 = 0.3048;

/// Vehicle_ID Frame_ID Total_Frames Global_Time Local_X Local_Y Global_X Global_Y v_Length
/// v_Width v_Class v_Vel v_Acc Lane_ID Preceding Following Space_Headway Time_Headway.
/// US-101 on 15 June 2005 from 07:50:00.0 PDT (14:50:00.0 UTC), three frames: car 12 leads
/// lane 1, car 15 follows it, truck 20 stands behind car 15 (Time_Headway 9999.99), and
/// motorcycle 23 rides lane 2 and moves to lane 3 in the last frame. Space_Headway is the
/// Local_Y difference to the Preceding vehicle, rounded to 0.01 ft.
const US101: &str = "\
12 100 437 1118847000000 6.123 300.000 6451123.456 1873500.000 15.0 6.0 2 35.00 0.50 1 0 15 0.00 0.00
12 101 437 1118847000100 6.130 303.505 6451124.001 1873503.500 15.0 6.0 2 35.05 0.50 1 0 15 0.00 0.00
12 102 437 1118847000200 6.140 307.015 6451124.517 1873507.010 15.0 6.0 2 35.10 0.50 1 0 15 0.00 0.00
15 100 512 1118847000000 5.870 240.250 6451100.250 1873440.250 14.5 5.9 2 33.90 -1.25 1 12 20 59.75 1.76
15 101 512 1118847000100 5.880 243.638 6451100.702 1873443.638 14.5 5.9 2 33.78 -1.25 1 12 20 59.87 1.77
15 102 512 1118847000200 5.890 247.014 6451101.113 1873447.014 14.5 5.9 2 33.65 -1.30 1 12 20 60.00 1.78
20 100 390 1118847000000 6.500 160.000 6451060.000 1873360.000 45.2 8.5 3 0.00 0.00 1 15 0 80.25 9999.99
20 101 390 1118847000100 6.500 160.000 6451060.000 1873360.000 45.2 8.5 3 0.00 0.00 1 15 0 83.64 9999.99
20 102 390 1118847000200 6.500 160.000 6451060.000 1873360.000 45.2 8.5 3 0.00 0.00 1 15 0 87.01 9999.99
23 100 75 1118847000000 18.200 250.000 6451112.200 1873450.000 7.0 3.0 1 44.00 2.10 2 0 0 0.00 0.00
23 101 75 1118847000100 18.600 254.410 6451112.600 1873454.410 7.0 3.0 1 44.21 2.10 2 0 0 0.00 0.00
23 102 75 1118847000200 22.900 258.841 6451116.900 1873458.841 7.0 3.0 1 44.42 2.10 3 0 0 0.00 0.00
";

/// What each row of [`US101`] says, in its own units (ft, ft/s, ft/s², s), by vehicle.
struct Want {
    id: u32,
    total_frames: u32,
    length_ft: f64,
    width_ft: f64,
    class: u8,
    x_ft: [f64; 3],
    y_ft: [f64; 3],
    v_fps: [f64; 3],
    a_fps2: [f64; 3],
    lane: [u8; 3],
    preceding: u32,
    following: u32,
    space_ft: [f64; 3],
    /// `None`: 9999.99, the code for a stopped vehicle.
    time_headway_s: Option<[f64; 3]>,
}

fn us101_want() -> [Want; 4] {
    [
        Want {
            id: 12,
            total_frames: 437,
            length_ft: 15.0,
            width_ft: 6.0,
            class: 2,
            x_ft: [6.123, 6.130, 6.140],
            y_ft: [300.000, 303.505, 307.015],
            v_fps: [35.00, 35.05, 35.10],
            a_fps2: [0.50, 0.50, 0.50],
            lane: [1, 1, 1],
            preceding: 0,
            following: 15,
            space_ft: [0.0, 0.0, 0.0],
            time_headway_s: Some([0.0, 0.0, 0.0]),
        },
        Want {
            id: 15,
            total_frames: 512,
            length_ft: 14.5,
            width_ft: 5.9,
            class: 2,
            x_ft: [5.870, 5.880, 5.890],
            y_ft: [240.250, 243.638, 247.014],
            v_fps: [33.90, 33.78, 33.65],
            a_fps2: [-1.25, -1.25, -1.30],
            lane: [1, 1, 1],
            preceding: 12,
            following: 20,
            space_ft: [59.75, 59.87, 60.00],
            time_headway_s: Some([1.76, 1.77, 1.78]),
        },
        Want {
            id: 20,
            total_frames: 390,
            length_ft: 45.2,
            width_ft: 8.5,
            class: 3,
            x_ft: [6.5, 6.5, 6.5],
            y_ft: [160.0, 160.0, 160.0],
            v_fps: [0.0, 0.0, 0.0],
            a_fps2: [0.0, 0.0, 0.0],
            lane: [1, 1, 1],
            preceding: 15,
            following: 0,
            space_ft: [80.25, 83.64, 87.01],
            time_headway_s: None,
        },
        Want {
            id: 23,
            total_frames: 75,
            length_ft: 7.0,
            width_ft: 3.0,
            class: 1,
            x_ft: [18.200, 18.600, 22.900],
            y_ft: [250.000, 254.410, 258.841],
            v_fps: [44.00, 44.21, 44.42],
            a_fps2: [2.10, 2.10, 2.10],
            lane: [2, 2, 3],
            preceding: 0,
            following: 0,
            space_ft: [0.0, 0.0, 0.0],
            time_headway_s: Some([0.0, 0.0, 0.0]),
        },
    ]
}

fn load(bytes: &[u8], name: &str) -> Dataset {
    parse_bytes(
        bytes,
        ParseOptions {
            file_name: name.into(),
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{name}: {e:?}"))
}

/// A feet (or ft/s, ft/s²) value as the parser stores it: × 0.3048 in f64, rounded to f32.
fn metres(ft: f64) -> f32 {
    (ft * FOOT) as f32
}

/// Asserts a stored f32 equals the f64 value `want` to within f32 rounding (one part in 2²³).
#[track_caller]
fn same_f32(got: f32, want: f64, what: &str) {
    let tol = f64::from(f32::EPSILON) * want.abs();
    assert!(
        (f64::from(got) - want).abs() <= tol,
        "{what}: got {got}, want {want}"
    );
}

/// Every column of every row of `ds` against [`us101_want`].
fn check_us101(ds: &Dataset, what: &str) {
    let want = us101_want();
    assert_eq!(ds.vehicles.len(), 4, "{what}");
    assert_eq!(ds.rows.len(), 12, "{what}");
    for (veh, w) in ds.vehicles.iter().zip(&want) {
        let at = format!("{what}: vehicle {}", w.id);
        assert_eq!(veh.vehicle_id, w.id, "{at}: Vehicle_ID (sorted by id)");
        assert_eq!(veh.total_frames, w.total_frames, "{at}: Total_Frames");
        assert_eq!((veh.location, veh.period, veh.part), (0, 0, 0), "{at}");
        same_f32(veh.length, w.length_ft * FOOT, &format!("{at}: v_Length"));
        same_f32(veh.width, w.width_ft * FOOT, &format!("{at}: v_Width"));
        assert_eq!(veh.length, metres(w.length_ft), "{at}: v_Length, f32");
        assert_eq!(veh.class, w.class, "{at}: v_Class");
        let mut lanes = w.lane.to_vec();
        lanes.dedup();
        assert_eq!(veh.lanes, lanes, "{at}: Lane_IDs");
        assert_eq!(veh.changes_lane(), lanes.len() > 1, "{at}");
        assert_eq!(veh.rows.len(), 3, "{at}: rows");
        assert_eq!((veh.t_start, veh.t_end), (0.0, 0.2), "{at}: time span");
        let ys = w.y_ft.map(|y| y * FOOT);
        same_f32(veh.y_min, ys.iter().cloned().fold(f64::MAX, f64::min), &at);
        same_f32(veh.y_max, ys.iter().cloned().fold(f64::MIN, f64::max), &at);
        for (i, r) in veh.rows.clone().enumerate() {
            let at = format!("{at}, frame {}", 100 + i);
            let rows = &ds.rows;
            // Frames 0.1 s apart from the period's first Global_Time.
            same_f32(rows.t[r], 0.1 * i as f64, &format!("{at}: t"));
            same_f32(rows.x[r], w.x_ft[i] * FOOT, &format!("{at}: Local_X"));
            same_f32(rows.y[r], w.y_ft[i] * FOOT, &format!("{at}: Local_Y"));
            same_f32(rows.v[r], w.v_fps[i] * FOOT, &format!("{at}: v_Vel"));
            same_f32(rows.a[r], w.a_fps2[i] * FOOT, &format!("{at}: v_Acc"));
            assert_eq!(rows.v[r], metres(w.v_fps[i]), "{at}: v_Vel, f32");
            assert_eq!(rows.lane[r], w.lane[i], "{at}: Lane_ID");
            assert_eq!(rows.preceding[r], w.preceding, "{at}: Preceding");
            assert_eq!(rows.following[r], w.following, "{at}: Following");
            same_f32(
                rows.space_headway[r],
                w.space_ft[i] * FOOT,
                &format!("{at}: Space_Headway"),
            );
            assert_eq!(
                rows.space_headway[r],
                metres(w.space_ft[i]),
                "{at}: Space_Headway, f32"
            );
            match w.time_headway_s {
                Some(th) => same_f32(rows.time_headway[r], th[i], &format!("{at}: Time_Headway")),
                None => assert_eq!(rows.time_headway[r], f32::INFINITY, "{at}: 9999.99"),
            }
            assert_eq!(ds.vehicles[rows.vehicle[r] as usize].vehicle_id, w.id);
        }
    }
}

/// The hand-written US-101 excerpt: format, location (from the recording date), period and
/// clock, every column of every row, and no complaint beyond the two notes it must give.
#[test]
fn a_hand_written_us101_excerpt_reads_every_column() {
    let ds = load(US101.as_bytes(), "trajectories-0750am-0805am.txt");
    let s = &ds.summary;
    assert_eq!(s.format, Format::NgsimText);
    assert_eq!((s.rows, s.rows_kept, s.vehicles, s.lines), (12, 12, 4, 12));
    assert_eq!(s.lanes, vec![1, 2, 3]);
    assert_eq!(ds.locations, ["us-101"]);
    assert_eq!(ds.periods.len(), 1);
    let p = &ds.periods[0];
    assert_eq!(p.clock, ClockMode::EpochMs);
    assert_eq!(
        (p.start_ms, p.end_ms),
        (1_118_847_000_000, 1_118_847_000_200)
    );
    assert!((p.duration_s - 0.2).abs() < 1e-12);
    assert_eq!(p.start_utc.as_deref(), Some("2005-06-15T14:50:00.0Z"));
    assert_eq!((p.rows, p.vehicles), (12, 4));
    check_us101(&ds, "us101");
    let kinds: Vec<(ProblemKind, u64)> = s.problems.iter().map(|p| (p.kind, p.count)).collect();
    assert_eq!(
        kinds,
        [
            (ProblemKind::StoppedTimeHeadway, 3),
            (ProblemKind::LocationFromDate, 1)
        ],
        "{:?}",
        s.problems
    );
    // The Space_Headway of each follower is the Local_Y difference to its Preceding vehicle
    // at the same frame (the file rounds it to 0.01 ft).
    for r in 0..ds.rows.len() {
        let id = ds.rows.preceding[r];
        if id == 0 {
            continue;
        }
        let t = f64::from(ds.rows.t[r]);
        let ahead = ds
            .find_vehicle(0, 0, id, t)
            .expect("the Preceding vehicle is in the file");
        assert_eq!(ds.vehicles[ahead].vehicle_id, id);
        let ra = ds.vehicles[ahead]
            .rows
            .clone()
            .find(|&q| ds.rows.t[q] == ds.rows.t[r])
            .unwrap();
        let dy = f64::from(ds.rows.y[ra]) - f64::from(ds.rows.y[r]);
        assert!(
            (f64::from(ds.rows.space_headway[r]) - dy).abs() < 0.0051 * FOOT + 1e-4,
            "row {r}: Space_Headway {} vs ΔLocal_Y {dy}",
            ds.rows.space_headway[r]
        );
    }
}

/// The lane view the oscillation selection works on: on lane 1 the Preceding chain links car 12
/// → 15 → 20, each vehicle's speed statistics are those of its v_Vel column in m/s, and the
/// motorcycle that never enters lane 1 is not on it.
#[test]
fn the_lane_view_follows_the_preceding_column_and_the_speeds() {
    let ds = load(US101.as_bytes(), "trajectories-0750am-0805am.txt");
    let d = LaneDiagram::new(&ds, 0, 1, &PlatoonOptions::default()).unwrap();
    let lv = |id: u32| {
        let vi = ds.vehicles.iter().position(|v| v.vehicle_id == id).unwrap();
        d.lane_vehicle_of(vi)
    };
    let (a, b, c) = (lv(12).unwrap(), lv(15).unwrap(), lv(20).unwrap());
    assert_eq!(lv(23), None);
    assert_eq!(d.follower(a), Some(b));
    assert_eq!(d.follower(b), Some(c));
    assert_eq!(d.follower(c), None);
    for (i, w) in us101_want().iter().take(3).enumerate() {
        let veh = &d.vehicles[[a, b, c][i]];
        assert_eq!(veh.vehicle_id, w.id);
        let v = w.v_fps.map(|x| x * FOOT);
        let mean = v.iter().sum::<f64>() / 3.0;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
        assert!((veh.mean_speed - mean).abs() < 1e-5, "{}: mean", w.id);
        assert!((veh.std_speed - sd).abs() < 1e-5, "{}: s.d.", w.id);
        assert!((veh.min_speed - v[2].min(v[0])).abs() < 1e-5);
        assert!((veh.t_enter, veh.t_exit) == (0.0, f64::from(0.2f32)));
        assert!((veh.distance_m - (w.y_ft[2] - w.y_ft[0]) * FOOT).abs() < 1e-4);
    }
    // Car 12's speeds 35.00, 35.05, 35.10 ft/s: s.d. √(2·0.05²/3) ft/s = 0.012443 m/s.
    assert!((d.vehicles[a].std_speed - 0.012443).abs() < 1e-6);
}

/// The same file laid out as the real files vary: runs of spaces and tabs, leading and trailing
/// blanks, CRLF line ends, no final line end; the same rows come out.
#[test]
fn spacing_tabs_and_crlf_change_nothing() {
    let plain = load(US101.as_bytes(), "a.txt");
    let mut text = String::new();
    for (i, line) in US101.lines().enumerate() {
        let fields: Vec<&str> = line.split(' ').collect();
        let sep = ["   ", "\t", " \t  "][i % 3];
        if i % 2 == 0 {
            text.push_str("  ");
        }
        text.push_str(&fields.join(sep));
        text.push_str(if i % 4 == 1 { " \t" } else { "" });
        text.push_str("\r\n");
    }
    let text = text.trim_end_matches("\r\n");
    let ds = load(text.as_bytes(), "a.txt");
    check_us101(&ds, "re-spaced");
    assert_eq!(ds.rows, plain.rows);
    assert_eq!(ds.vehicles, plain.vehicles);
    assert_eq!(
        ds.summary.problem_count(ProblemKind::MissingFinalNewline),
        1
    );
}

/// Rows interleaved by frame (every vehicle at frame 100, then 101, ...) are sorted back by
/// vehicle and time: the same values, each row keeping its line in the file.
#[test]
fn rows_interleaved_by_frame_are_sorted_by_vehicle() {
    let lines: Vec<&str> = US101.lines().collect();
    let mut order: Vec<usize> = (0..lines.len()).collect();
    order.sort_by_key(|&i| (i % 3, i / 3)); // frame, then vehicle
    let text: String = order.iter().map(|&i| format!("{}\n", lines[i])).collect();
    let ds = load(text.as_bytes(), "by-frame.txt");
    check_us101(&ds, "by frame");
    let plain = load(US101.as_bytes(), "by-vehicle.txt");
    for r in 0..ds.rows.len() {
        // Row r (vehicle v, frame f) was line 3v + f + 1 of the original, now 4f + v + 1.
        let (v, f) = (r / 3, r % 3);
        assert_eq!(plain.rows.line[r] as usize, 3 * v + f + 1);
        assert_eq!(ds.rows.line[r] as usize, 4 * f + v + 1);
    }
    let mut a = ds.rows.clone();
    a.line.clone_from(&plain.rows.line);
    assert_eq!(a, plain.rows);
    assert_eq!(ds.summary.problem_count(ProblemKind::FramesOutOfOrder), 0);
}

/// The real first row of US-101 07:50 (docs/DATA.md#ngsim), column by column.
#[test]
fn the_first_row_of_us101_0750_reads_as_its_columns_say() {
    let row = "2 13 437 1118846980200 16.467 35.381 6451137.641 1873344.962 14.5 4.9 2 40.00 0.00 2 0 0 0.00 0.00\n";
    let ds = load(row.as_bytes(), "trajectories-0750am-0805am.txt");
    assert_eq!(ds.locations, ["us-101"]);
    assert_eq!(ds.periods[0].start_ms, 1_118_846_980_200);
    // 14:49:40.2 UTC is 07:49:40.2 PDT, half a second into the recording.
    assert_eq!(
        ds.periods[0].start_utc.as_deref(),
        Some("2005-06-15T14:49:40.2Z")
    );
    let v = &ds.vehicles[0];
    assert_eq!((v.vehicle_id, v.total_frames, v.class), (2, 437, 2));
    assert_eq!(v.lanes, vec![2]);
    same_f32(v.length, 14.5 * FOOT, "v_Length");
    same_f32(v.width, 4.9 * FOOT, "v_Width");
    let r = &ds.rows;
    assert_eq!(r.t[0], 0.0);
    same_f32(r.x[0], 16.467 * FOOT, "Local_X");
    same_f32(r.y[0], 35.381 * FOOT, "Local_Y");
    same_f32(r.v[0], 40.0 * FOOT, "v_Vel: 12.192 m/s");
    assert_eq!(r.v[0], 12.192f32);
    assert_eq!(
        (r.a[0], r.lane[0], r.preceding[0], r.following[0]),
        (0.0, 2, 0, 0)
    );
    assert_eq!((r.space_headway[0], r.time_headway[0]), (0.0, 0.0));
}

/// The arterial files (Lankershim, Peachtree) carry O_Zone, D_Zone, Int_ID, Section_ID,
/// Direction, Movement between Lane_ID and Preceding: 24 fields. Preceding, Following,
/// Space_Headway and Time_Headway are read after them, not shifted.
#[test]
fn a_hand_written_lankershim_excerpt_with_24_columns() {
    // Lankershim on 16 June 2005, 07:50 PDT; car 7 follows car 3 on lane 2.
    let text = "\
3 50 300 1118933400000 28.110 880.500 6451900.000 1872900.000 16.0 6.2 2 29.30 0.40 2 101 201 4 3 2 1 0 7 0.00 0.00
3 51 300 1118933400100 28.120 883.433 6451900.010 1872902.933 16.0 6.2 2 29.34 0.40 2 101 201 4 3 2 1 0 7 0.00 0.00
7 50 280 1118933400000 27.800 820.000 6451899.700 1872840.000 15.4 5.8 2 28.10 -0.20 2 102 203 4 3 2 1 3 0 60.50 2.15
7 51 280 1118933400100 27.810 822.809 6451899.710 1872842.809 15.4 5.8 2 28.08 -0.20 2 102 203 4 3 2 1 3 0 60.62 2.16
";
    let ds = load(text.as_bytes(), "lankershim-0830am-0845am.txt");
    assert_eq!(ds.summary.format, Format::NgsimText);
    assert_eq!(ds.locations, ["lankershim"]);
    assert_eq!(ds.vehicles.len(), 2);
    let r = &ds.rows;
    let want: [(u32, f64, f64, u32, u32, f64, f64); 4] = [
        // (id, Local_Y ft, v_Vel ft/s, Preceding, Following, Space_Headway ft, Time_Headway s)
        (3, 880.500, 29.30, 0, 7, 0.0, 0.0),
        (3, 883.433, 29.34, 0, 7, 0.0, 0.0),
        (7, 820.000, 28.10, 3, 0, 60.50, 2.15),
        (7, 822.809, 28.08, 3, 0, 60.62, 2.16),
    ];
    for (i, &(id, y, v, pre, fol, sh, th)) in want.iter().enumerate() {
        assert_eq!(ds.vehicles[r.vehicle[i] as usize].vehicle_id, id);
        same_f32(r.y[i], y * FOOT, "Local_Y");
        same_f32(r.v[i], v * FOOT, "v_Vel");
        assert_eq!((r.preceding[i], r.following[i], r.lane[i]), (pre, fol, 2));
        same_f32(r.space_headway[i], sh * FOOT, "Space_Headway");
        same_f32(r.time_headway[i], th, "Time_Headway");
        same_f32(r.t[i], 0.1 * (i % 2) as f64, "t");
    }
}
