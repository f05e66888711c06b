//! The command line's `occupancy` (the speed–spacing region a follower covers, and the
//! distance between two) and `transfer`'s refusals, run as a user runs them.

mod cli_common;
use cli_common::{cli, json, refused};
use serde_json::Value;

/// A platoon file of a leader and one follower: `t,v1,v2,gap`, one row per (speed of the
/// follower, gap) given, every 0.1 s; the leader at 10 m/s.
fn pair_file(name: &str, follower: &[(f64, f64)]) -> String {
    let dir = std::env::temp_dir().join(format!("platoon-lab-occ-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(name);
    let mut text = String::from("t,v1,v2,gap\n");
    for (i, (v, gap)) in follower.iter().enumerate() {
        text += &format!("{},10,{v},{gap}\n", i as f64 / 10.0);
    }
    std::fs::write(&f, text).unwrap();
    f.to_str().unwrap().to_string()
}

const COLUMNS: [&str; 6] = [
    "--time-col",
    "t",
    "--speed-cols",
    "v1,v2",
    "--gap-cols",
    "gap",
];

fn occupancy(args: &[&str]) -> Value {
    let mut all = vec!["occupancy"];
    all.extend_from_slice(args);
    all.push("--json");
    json(&all)
}

fn counts(v: &Value) -> Vec<Vec<u64>> {
    serde_json::from_value(v["counts"].clone()).unwrap()
}

fn close(v: &Value, want: f64) -> bool {
    (v.as_f64().unwrap() - want).abs() < 1e-9
}

/// A follower at one constant state (10 m/s, gap 20 m: spacing 25 m with the 5 m car ahead)
/// occupies one cell, holding every sample: the zero-width ranges are padded to 40 bins of
/// the smallest cell (0.5 m, 0.1 m/s) with bin 20 centred on the state, 25 − 20.5 · 0.5 =
/// 14.75 m to 34.75 m and 10 − 20.5 · 0.1 = 7.95 m/s to 11.95 m/s, and the output says so.
#[test]
fn a_follower_at_one_state_occupies_one_cell() {
    let f = pair_file("constant.csv", &[(10.0, 20.0); 50]);
    let mut args = vec!["--platoon", &f];
    args.extend_from_slice(&COLUMNS);
    let v = occupancy(&args);
    let c = counts(&v);
    assert_eq!((c.len(), c[0].len()), (40, 40));
    let filled: Vec<u64> = c.iter().flatten().copied().filter(|&n| n > 0).collect();
    assert_eq!(filled, vec![50]);
    assert_eq!(
        (v["samples"].as_u64(), v["outside"].as_u64()),
        (Some(50), Some(0))
    );
    assert!(
        close(&v["spacing_edges"][0], 14.75),
        "{}",
        v["spacing_edges"]
    );
    assert!(close(&v["spacing_edges"][40], 34.75));
    assert!(close(&v["speed_edges"][0], 7.95), "{}", v["speed_edges"]);
    assert!(close(&v["speed_edges"][40], 11.95));
    assert_eq!(c[20][20], 50);
    assert_eq!(v["spacing_axis"]["range"], "padded");
    assert_eq!(v["spacing_axis"]["min_cell"], 0.5);
    assert_eq!(
        v["spacing_axis"]["data_range"],
        serde_json::json!([25.0, 25.0])
    );
    assert!(close(&v["speed_axis"]["cell"], 0.1));
    assert_eq!(v["speed_axis"]["range"], "padded");
    let mut text = vec!["occupancy"];
    text.extend_from_slice(&args);
    let (code, out, err) = cli(&text);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("speed 7.95 to 11.95 m/s in 40 bins of 0.1 m/s: the data's 10 to 10 m/s, narrower than 40 bins of the smallest cell, 0.1 m/s: padded"),
        "{out}"
    );
    // A smaller cell asked for: 40 bins of 0.01 m/s, 10 − 0.205 to 10 + 0.195.
    let mut fine = args.clone();
    fine.extend_from_slice(&["--min-cell", "0.5:0.01"]);
    let v = occupancy(&fine);
    assert!(close(&v["speed_edges"][0], 9.795), "{}", v["speed_edges"]);
    assert_eq!(counts(&v)[20][20], 50);
    assert!(
        v.get("distance").is_none(),
        "no --against, no distance: {v}"
    );
    // A simulated IDM platoon without perturbation: its follower keeps its equilibrium.
    let v = occupancy(&["--model", "idm", "--n", "3", "--duration", "400"]);
    let filled = counts(&v).iter().flatten().filter(|&&n| n > 0).count();
    assert_eq!(filled, 1, "{v}");
    assert_eq!(v["samples"], 3201);
}

/// The distance of identical inputs is 0: a stochastic run against the same model and seed,
/// a file against itself; another seed is not 0.
#[test]
fn identical_inputs_are_at_distance_zero() {
    let base = [
        "--model",
        "2d-idm",
        "--n",
        "4",
        "--duration",
        "400",
        "--car",
        "3",
    ];
    let mut same = base.to_vec();
    same.extend_from_slice(&["--against", "2d-idm"]);
    let v = occupancy(&same);
    assert_eq!(v["distance"]["kind"], "overlap");
    assert_eq!(v["distance"]["value"], 0.0);
    assert_eq!(v["counts"], v["against"]["counts"]);
    let mut other = same.clone();
    other.extend_from_slice(&["--against-seed", "2"]);
    let d = occupancy(&other)["distance"]["value"].as_f64().unwrap();
    assert!(d > 0.0 && d < 1.0, "another seed: {d}");
    let f = pair_file("wander.csv", &[(9.0, 18.0), (10.0, 20.0), (11.0, 23.0)]);
    let mut args = vec!["--platoon", &f, "--against", &f];
    args.extend_from_slice(&COLUMNS);
    assert_eq!(occupancy(&args)["distance"]["value"], 0.0);
}

/// A follower at 1, 1, 1, 3 m/s against the same shifted by 2 m/s (3, 3, 3, 5), on the
/// given edges 0, 2, 4, 6, 8 m/s: shares p = (3/4, 1/4, 0) and q = (0, 3/4, 1/4) over the
/// first three speed bins, so 1 − Σ min(p, q) = 1 − 1/4 = 3/4.
#[test]
fn a_shifted_input_is_at_the_distance_worked_out_by_hand() {
    let a = pair_file(
        "a.csv",
        &[(1.0, 10.0), (1.0, 10.0), (1.0, 10.0), (3.0, 10.0)],
    );
    let b = pair_file(
        "b.csv",
        &[(3.0, 10.0), (3.0, 10.0), (3.0, 10.0), (5.0, 10.0)],
    );
    let mut args = vec![
        "--platoon",
        &a,
        "--against",
        &b,
        "--bins",
        "4:4",
        "--spacing-range",
        "0:40",
        "--speed-range",
        "0:8",
    ];
    args.extend_from_slice(&COLUMNS);
    let v = occupancy(&args);
    assert_eq!(
        v["speed_edges"],
        serde_json::json!([0.0, 2.0, 4.0, 6.0, 8.0])
    );
    // Spacing 10 + 5 = 15 m: the second spacing bin (10 to 20 m).
    assert_eq!(counts(&v)[1], vec![3, 1, 0, 0]);
    assert_eq!(v["against"]["counts"][1], serde_json::json!([0, 3, 1, 0]));
    assert_eq!(v["distance"]["value"], 0.75);
    // The text says which distance and draws the plane.
    args.retain(|a| *a != "--json");
    let mut text_args = vec!["occupancy"];
    text_args.extend_from_slice(&args);
    let (code, out, err) = cli(&text_args);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("distance (overlap: 1 − Σ min(p, q)"), "{out}");
    assert!(out.contains("0.7500"), "{out}");
    assert!(out.contains("spacing (m) 0 to 40"), "{out}");
}

/// Bad requests exit 2 naming the flag, the bins before anything runs.
#[test]
fn bad_occupancy_requests_name_the_flag() {
    let m = ["occupancy", "--model", "idm", "--n", "5"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = m.to_vec();
        v.extend_from_slice(extra);
        v
    };
    refused(&with(&["--car", "6"]), &["--car: car 6", "car 2 to 5"]);
    refused(&with(&["--car", "1"]), &["--car: car 1"]);
    refused(&with(&["--bins", "0:40"]), &["--bins 0:40", "1 to 1000"]);
    refused(
        &with(&["--bins", "1001:2"]),
        &["--bins 1001:2", "1 to 1000"],
    );
    refused(
        &with(&["--bins", "600:600"]),
        &["--bins", "at most 250000 cells (360000 asked)"],
    );
    refused(
        &with(&["--bins", "40"]),
        &["--bins 40: expected two whole numbers"],
    );
    refused(
        &with(&["--duration", "400", "--window", "300:500"]),
        &["--window: 300:500 s must lie inside the run 0:400 s"],
    );
    refused(
        &with(&["--window", "300:300.05"]),
        &["--window", "at least one time step (0.1 s)"],
    );
    refused(&with(&["--speed-range", "5:1"]), &["--speed-range: 5:1"]);
    refused(
        &with(&["--min-cell", "0.5:0"]),
        &["--min-cell: 0 m/s: the smallest speed cell is a finite width above 0"],
    );
    refused(&with(&["--min-cell", "0.5"]), &["--min-cell"]);
    // A measured platoon: outside the record, shorter than its 0.1 s step, no spacing.
    let f = pair_file("short.csv", &[(10.0, 20.0); 20]);
    let mut args = vec!["occupancy", "--platoon", &f];
    args.extend_from_slice(&COLUMNS);
    let window = |w: &'static str| {
        let mut a = args.clone();
        a.extend_from_slice(&["--window", w]);
        a
    };
    refused(&window("0:5"), &["--window"]);
    refused(
        &window("0.51:0.55"),
        &["--window", "shorter than the record's step of 0.1 s"],
    );
    let mut c3 = args.clone();
    c3.extend_from_slice(&["--car", "3"]);
    refused(&c3, &["--car: car 3", "car 2 to 2"]);
    refused(
        &[
            "occupancy",
            "--platoon",
            &f,
            "--time-col",
            "t",
            "--speed-cols",
            "v1,v2",
        ],
        &["--platoon needs --gap-cols or --position-cols"],
    );
    refused(&["occupancy"], &["give --platoon FILE"]);
}

/// `transfer`'s refusals: a window shorter than two segments, a segment longer than the
/// window, a car out of range, a theory asked of a model (or a record) without one.
#[test]
fn bad_transfer_requests_name_the_flag() {
    refused(
        &["transfer", "--model", "idm", "--n", "5", "--car", "6"],
        &["--car: car 6: the transfer is to a follower, car 2 to 5"],
    );
    refused(
        &["transfer", "--model", "idm", "--n", "5", "--car", "1"],
        &["--car: car 1"],
    );
    refused(
        &[
            "transfer",
            "--model",
            "idm",
            "--n",
            "3",
            "--window",
            "1499:1500",
        ],
        &["--window: holds 11 samples of 0.1 s; a transfer needs at least 32"],
    );
    refused(
        &[
            "transfer",
            "--model",
            "idm",
            "--n",
            "3",
            "--segment",
            "1000",
        ],
        &["--segment", "shorter than two segments"],
    );
    refused(
        &[
            "transfer",
            "--model",
            "idm",
            "--n",
            "3",
            "--segment",
            "5000",
        ],
        &["--segment"],
    );
    refused(
        &["transfer", "--model", "kkw", "--n", "3", "--theory"],
        &[
            "--theory: kkw has no linear transfer function",
            "ovm, fvdm, idm have one",
        ],
    );
    let ok = json(&[
        "transfer", "--model", "ovm", "--n", "3", "--theory", "--json",
    ]);
    assert!(ok["theory_gain"].is_array());
    let f = pair_file("record.csv", &[(10.0, 20.0); 400]);
    refused(
        &[
            "transfer",
            "--platoon",
            &f,
            "--time-col",
            "t",
            "--speed-cols",
            "v1,v2",
            "--theory",
        ],
        &["--theory: a measured platoon has no model"],
    );
    refused(
        &[
            "transfer",
            "--platoon",
            &f,
            "--time-col",
            "t",
            "--speed-cols",
            "v1,v2",
            "--car",
            "3",
        ],
        &["--car: car 3"],
    );
}
