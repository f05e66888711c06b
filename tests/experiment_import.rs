//! Experiment import: column roles detected from names and values, the steady
//! window of the leader's speed, several per-vehicle files merged on a common time base, and
//! the limits that bound an import. On the real OpenACC AstaZero platoon 9 file
//! (`tests/data`) and on generated files.

use platoon_lab::budget::Limits;
use platoon_lab::experiment::{
    detect_columns, file_order, import_experiment, steady_window, CarColumn, ColumnRole,
    ExperimentFile, ExperimentOptions, ImportError, SpeedUnit, WindowSource, STANDSTILL_MPS,
    STEADY_BAND_MPS,
};
use platoon_lab::ngsim::mean_std;

const OPENACC: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/openacc-astazero-040719-platoon9.csv"
);

fn openacc() -> String {
    std::fs::read_to_string(OPENACC)
        .unwrap_or_else(|e| panic!("{OPENACC}: {e} (tests/data is part of the repository)"))
}

fn one_file(
    name: &str,
    time: &str,
    cols: &[String],
    window: Option<(f64, f64)>,
) -> ExperimentOptions {
    ExperimentOptions {
        files: vec![ExperimentFile {
            file_name: name.into(),
            time_column: time.into(),
        }],
        cars: cols
            .iter()
            .map(|c| CarColumn {
                file: 0,
                column: c.clone(),
            })
            .collect(),
        unit: SpeedUnit::MetresPerSecond,
        window,
    }
}

/// The longest stretch by brute force: every start, extended while the band and the standstill
/// rule hold (what `steady_window`'s sliding window must find).
fn brute_steady(t: &[f64], v: &[f64]) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for i in 0..t.len() {
        if v[i] < STANDSTILL_MPS {
            continue;
        }
        let (mut lo, mut hi) = (v[i], v[i]);
        let mut j = i;
        while j + 1 < t.len() {
            let x = v[j + 1];
            if x < STANDSTILL_MPS || hi.max(x) - lo.min(x) > STEADY_BAND_MPS {
                break;
            }
            lo = lo.min(x);
            hi = hi.max(x);
            j += 1;
        }
        if j > i && best.is_none_or(|(a, b)| t[j] - t[i] > b - a) {
            best = Some((t[i], t[j]));
        }
    }
    best
}

#[test]
fn openacc_roles_car_order_and_steady_window() {
    let text = openacc();
    let head = &text[..64 * 1024];
    let g = detect_columns(head, "platoon9.csv");
    assert!(!g.headerless);
    assert_eq!(g.time_column.as_deref(), Some("Time"));
    let role = |n: &str| g.columns.iter().find(|c| c.name == n).unwrap().role;
    for k in 1..=5 {
        assert_eq!(role(&format!("X{k}")), ColumnRole::Position);
        assert_eq!(role(&format!("SpeedDoppler{k}")), ColumnRole::Speed);
        assert_eq!(role(&format!("Accel{k}")), ColumnRole::Acceleration);
    }
    // OpenACC's "Spacing" is X(k−1) − X(k) minus the car ahead's length: a bumper-to-bumper gap.
    for k in 2..=5 {
        let c = g
            .columns
            .iter()
            .find(|c| c.name == format!("Spacing{k}"))
            .unwrap();
        assert_eq!(c.role, ColumnRole::Gap, "{c:?}");
        assert!(c.why.contains("bumper to bumper"), "{}", c.why);
    }
    let speeds: Vec<String> = (1..=5).map(|k| format!("SpeedDoppler{k}")).collect();
    assert_eq!(g.speed_columns, speeds, "only the speeds, car 1 first");

    let imp = import_experiment(
        &[text.as_bytes()],
        &one_file("platoon9.csv", "Time", &g.speed_columns, None),
        &Limits::default(),
    )
    .unwrap();
    assert_eq!(imp.window_source, WindowSource::Steady);
    assert_eq!(Some(imp.window), brute_steady(&imp.time, &imp.speeds[0]));
    let (a, b) = imp.window;
    // The leader holds about 16.3 m/s from the first seconds to about 325 s (then 25 m/s).
    assert!(a < 30.0 && (300.0..340.0).contains(&b), "{a}:{b}");
    // The curve is each car's s.d. over the window only, recomputed here from the CSV.
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    for car in 0..5 {
        let vals = rows
            .iter()
            .filter(|r| r[0] >= a && r[0] <= b)
            .map(|r| r[6 + car]);
        let (_, sd) = mean_std(vals).unwrap();
        assert!((imp.curve.std[car] - sd).abs() < 1e-12, "car {}", car + 1);
    }
    assert!(
        imp.curve.std[0] < 0.5,
        "a steady leader: {}",
        imp.curve.std[0]
    );
    // Over the whole record (standstill and speed changes) the leader's std is far larger.
    let whole = import_experiment(
        &[text.as_bytes()],
        &one_file("platoon9.csv", "Time", &g.speed_columns, Some((1.0, 906.4))),
        &Limits::default(),
    )
    .unwrap();
    assert!(whole.curve.std[0] > 5.0 * imp.curve.std[0]);
    // The acceleration columns are no speeds: picked as such, the core says where and why.
    let e = import_experiment(
        &[text.as_bytes()],
        &one_file("platoon9.csv", "Time", &["Accel1".to_string()], None),
        &Limits::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("negative speed") && e.to_string().contains("'Accel1'"),
        "{e}"
    );
}

#[test]
fn steady_window_matches_brute_force_on_noisy_records() {
    // Several random-walk leaders (a fixed LCG, so the test is reproducible) with stops.
    let mut state = 12345u64;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..20 {
        let t: Vec<f64> = (0..600).map(|i| i as f64 * 0.1).collect();
        let mut v = 8.0;
        let s: Vec<f64> = (0..600)
            .map(|_| {
                v = (v + (rnd() - 0.5) * 0.8).max(0.0);
                if rnd() < 0.005 {
                    v = 0.2;
                }
                v
            })
            .collect();
        assert_eq!(steady_window(&t, &s), brute_steady(&t, &s));
    }
}

/// Car k's speed 10 + k·sin(ωt) m/s sampled at `hz` from `t0`, as `t,x,v` lines without a
/// header (x its integral).
fn vehicle_file(k: f64, hz: f64, t0: f64, seconds: f64) -> String {
    let w = 0.5;
    let mut s = String::new();
    let n = (seconds * hz) as usize;
    for i in 0..=n {
        let t = t0 + i as f64 / hz;
        let x = 10.0 * t + k * (1.0 - (w * t).cos()) / w;
        let v = 10.0 + k * (w * t).sin();
        s += &format!("{t:.6},{x:.6},{v:.6}\n");
    }
    s
}

#[test]
fn headerless_per_vehicle_files_at_different_rates_merge() {
    // Cars 1–3 at 30, 10 and 25 Hz with slightly different starts.
    let files = [
        ("car1.csv", vehicle_file(0.2, 30.0, 0.0, 200.0)),
        ("car3.csv", vehicle_file(1.5, 25.0, 0.3, 200.0)),
        ("car2.csv", vehicle_file(0.8, 10.0, 0.1, 200.0)),
    ];
    for (name, text) in &files {
        let g = detect_columns(&text[..8192], name);
        assert!(g.headerless);
        let roles: Vec<ColumnRole> = g.columns.iter().map(|c| c.role).collect();
        assert_eq!(
            roles,
            [ColumnRole::Time, ColumnRole::Position, ColumnRole::Speed],
            "{name}: {:?}",
            g.columns
        );
        assert!(
            g.columns[2].why.contains("rate of change"),
            "{}",
            g.columns[2].why
        );
    }
    let names: Vec<String> = files.iter().map(|f| f.0.to_string()).collect();
    let order = file_order(&names);
    assert_eq!(order, [0, 2, 1], "car order from the file names");
    let opts = ExperimentOptions {
        files: names
            .iter()
            .map(|n| ExperimentFile {
                file_name: n.clone(),
                time_column: "1".into(),
            })
            .collect(),
        cars: order
            .iter()
            .map(|&i| CarColumn {
                file: i,
                column: "3".into(),
            })
            .collect(),
        unit: SpeedUnit::MetresPerSecond,
        // 8 whole periods of sin(0.5 t) (4π s each)
        window: Some((10.0, 10.0 + 32.0 * std::f64::consts::PI)),
    };
    let bytes: Vec<&[u8]> = files.iter().map(|f| f.1.as_bytes()).collect();
    let imp = import_experiment(&bytes, &opts, &Limits::default()).unwrap();
    assert!(imp.resampled);
    assert!(
        (imp.step - 0.1).abs() < 1e-9,
        "the coarsest rate: {}",
        imp.step
    );
    assert_eq!(imp.time[0], 0.3, "the overlap starts with the latest start");
    let note = imp.notes.join(" ");
    assert!(
        note.contains("coarsest") && note.contains("car2.csv's"),
        "{note}"
    );
    assert!(
        note.contains("car1.csv (30 Hz)") && note.contains("car3.csv (25 Hz)"),
        "{note}"
    );
    assert_eq!(
        imp.curve.columns,
        ["car1.csv:3", "car2.csv:3", "car3.csv:3"]
    );
    // s.d. of k·sin over whole periods is k/√2; the 0.1 s samples and the linear interpolation
    // of 40 ms-spaced samples move it by well under 1 %.
    for (std, k) in imp.curve.std.iter().zip([0.2, 0.8, 1.5]) {
        let want = k / std::f64::consts::SQRT_2;
        assert!((std - want).abs() < 0.01 * want, "{std} vs {want}");
    }
}

#[test]
fn unknown_columns_stay_out_and_limits_are_stated() {
    let mut text = String::from("time,lead,c2,note,dv\n");
    for i in 0..200 {
        let t = i as f64 * 0.1;
        text += &format!(
            "{t:.1},{},{},ok,{}\n",
            10.0 + (t).sin(),
            10.0 + 2.0 * t.sin(),
            -t.sin()
        );
    }
    let g = detect_columns(&text, "u.csv");
    let role = |n: &str| g.columns.iter().find(|c| c.name == n).unwrap().role;
    assert_eq!(role("time"), ColumnRole::Time);
    assert_eq!(role("lead"), ColumnRole::Speed);
    assert_eq!(role("c2"), ColumnRole::Speed);
    assert_eq!(role("note"), ColumnRole::Unknown);
    assert_eq!(role("dv"), ColumnRole::Unknown);
    assert_eq!(g.speed_columns, ["lead", "c2"], "the leader first");

    let opts = one_file("u.csv", "time", &g.speed_columns, Some((5.0, 4.0)));
    let e = import_experiment(&[text.as_bytes()], &opts, &Limits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "window: 5:4 s must lie inside the record 0:19.9 s with start before end"
    );
    // The same rule as a trajectory fit's windows: past the record's end is refused, not
    // clipped.
    let opts = one_file("u.csv", "time", &g.speed_columns, Some((0.0, 1e6)));
    let e = import_experiment(&[text.as_bytes()], &opts, &Limits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "window: 0:1000000 s must lie inside the record 0:19.9 s with start before end"
    );
    // Inside the record, but between two samples.
    let opts = one_file("u.csv", "time", &g.speed_columns, Some((5.01, 5.02)));
    let e = import_experiment(&[text.as_bytes()], &opts, &Limits::default()).unwrap_err();
    assert!(e.to_string().contains("holds 0 sample(s)"), "{e}");

    // Limits: files, bytes together, merged samples; each message states the limit.
    let limits = Limits {
        files: 2,
        ..Limits::default()
    };
    let three: Vec<&[u8]> = vec![text.as_bytes(); 3];
    let mut o = one_file("u.csv", "time", &g.speed_columns, None);
    o.files = (0..3)
        .map(|i| ExperimentFile {
            file_name: format!("f{i}.csv"),
            time_column: "time".into(),
        })
        .collect();
    let e = import_experiment(&three, &o, &limits).unwrap_err();
    assert!(matches!(e, ImportError::Budget(..)));
    assert!(
        e.to_string()
            .starts_with("experiment files: 3 files is more than the limit of 2 files"),
        "{e}"
    );
    // The file alone under `limits`: the refusal's text.
    let refused = |limits: Limits| {
        let opts = one_file("u.csv", "time", &g.speed_columns, None);
        import_experiment(&[text.as_bytes()], &opts, &limits)
            .unwrap_err()
            .to_string()
    };
    let e = refused(Limits {
        bytes: 1000,
        ..Limits::default()
    });
    assert!(e.contains("is more than the limit of 1000 bytes"), "{e}");
    let e = refused(Limits {
        samples: 100,
        ..Limits::default()
    });
    assert!(
        e.starts_with("u.csv: 400 recorded samples is more than the limit of 100"),
        "{e}"
    );
}

#[test]
fn files_that_do_not_overlap_are_refused_with_their_spans() {
    let a = vehicle_file(1.0, 10.0, 0.0, 10.0);
    let b = vehicle_file(1.0, 10.0, 100.0, 10.0);
    let opts = ExperimentOptions {
        files: ["a.csv", "b.csv"]
            .iter()
            .map(|n| ExperimentFile {
                file_name: n.to_string(),
                time_column: "1".into(),
            })
            .collect(),
        cars: (0..2)
            .map(|file| CarColumn {
                file,
                column: "3".into(),
            })
            .collect(),
        unit: SpeedUnit::MetresPerSecond,
        window: None,
    };
    let e =
        import_experiment(&[a.as_bytes(), b.as_bytes()], &opts, &Limits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "files: the records do not overlap in time (a.csv 0–10 s, b.csv 100–110 s); per-vehicle files must share one clock"
    );
}

mod plot_common;

#[test]
fn figure_5b_of_the_openacc_leader_shades_the_window() {
    use platoon_lab::plot::{draw_leader_speed, LeaderSpeedPlot, PlotStyle};
    let text = openacc();
    let g = detect_columns(&text[..64 * 1024], "platoon9.csv");
    let imp = import_experiment(
        &[text.as_bytes()],
        &one_file("platoon9.csv", "Time", &g.speed_columns, None),
        &Limits::default(),
    )
    .unwrap();
    let (img, map) = plot_common::render("figure5b_openacc.png", (900, 380), |a| {
        draw_leader_speed(
            a,
            &LeaderSpeedPlot {
                title: Some("Leader's speed, OpenACC AstaZero platoon 9 (Figure 5b)"),
                t: &imp.time,
                v: &imp.speeds[0],
                window: Some(imp.window),
                steady: imp.steady,
            },
            &PlotStyle::default(),
        )
    });
    let map = map.expect("drawn");
    // the window's light-blue fill shows inside it (above the line) and not after it
    let fill = |c: (u8, u8, u8)| c == (222, 235, 247);
    let (a, b) = imp.window;
    let y = map.to_pixel((a, 100.0)).1;
    let (xa, xb) = (map.to_pixel((a, 0.0)).0, map.to_pixel((b, 0.0)).0);
    assert!(img.count((xa + 2, y - 3), (xb - 2, y + 3), fill) > (xb - xa) as usize);
    let xe = map.to_pixel((b + 100.0, 0.0)).0;
    assert_eq!(img.count((xb + 3, y - 3), (xe, y + 3), fill), 0);
}
