//! The command line as a user calls it: JSON documents on stdout, errors on stderr with a
//! non-zero exit status.

mod cli_common;

use cli_common::{cli, json, BIN};
use serde_json::Value;
use std::process::Command;

#[test]
fn std_prints_the_per_car_curve() {
    let v = json(&[
        "std", "--model", "kkw", "--seeds", "3", "--n", "30", "--json",
    ]);
    assert_eq!(v["model"], "kkw");
    assert_eq!(v["seeds"].as_array().unwrap().len(), 3);
    assert_eq!(v["window"], serde_json::json!([300.0, 1500.0]));
    let cars = v["cars"].as_array().unwrap();
    assert_eq!(cars.len(), 30);
    assert_eq!(cars[0], 1);
    let mean = v["mean"].as_array().unwrap();
    assert_eq!(mean[0].as_f64().unwrap(), 0.0, "the leader holds its speed");
    assert!(mean[29].as_f64().unwrap() > 1.0);
    assert_eq!(v["sd"].as_array().unwrap().len(), 30);
}

#[test]
fn simulate_writes_trajectories_and_a_summary() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let v = json(&[
        "simulate",
        "--model",
        "2d-idm",
        "--seed",
        "3",
        "--n",
        "12",
        "--duration",
        "400",
        "--window",
        "100:400",
        "--set",
        "p=0.02",
        "--leader-noise",
        "0.1,10",
        "--interval",
        "2",
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["model"], "2d-idm");
    assert_eq!(v["steps"], 4000);
    assert_eq!(v["collisions"], 0);
    assert_eq!(v["std_speed"].as_array().unwrap().len(), 12);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,car,x,v,spacing"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows.len(),
        201 * 12,
        "samples every 2 s from 0 to 400 s, 12 cars"
    );
    assert!(rows.iter().all(|r| r.len() == 5));
    assert_eq!(rows[0][4], "", "the leader has no spacing");
    assert!(rows[1][4].parse::<f64>().unwrap() > 6.0);
    assert_eq!(rows.last().unwrap()[0], "400");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn reproduce_prints_table1_for_every_model() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-repro-{}", std::process::id()));
    let v = json(&[
        "reproduce",
        "--seeds",
        "2",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["seeds"], 2);
    let models: Vec<&str> = v["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["model"].as_str().unwrap())
        .collect();
    assert_eq!(
        models,
        ["2d-idm", "sdam", "kkw", "insensitive", "ovm", "fvdm", "idm"]
    );
    for m in v["models"].as_array().unwrap() {
        for key in [
            "rmse",
            "rmspe",
            "rmspe_cars_2_n",
            "rmse_per_seed_mean",
            "rmse_per_seed_sd",
        ] {
            assert!(m[key].as_f64().unwrap().is_finite(), "{key}: {m}");
        }
        assert!(
            ["concave", "convex", "linear", "no-growth"].contains(&m["verdict"].as_str().unwrap())
        );
        assert_eq!(m["mean"].as_array().unwrap().len(), 95);
    }
    let curves = std::fs::read_to_string(dir.join("std_curves.csv")).unwrap();
    assert!(curves.starts_with("car,paper_fit,2d-idm_mean,2d-idm_sd,sdam_mean"));
    assert_eq!(curves.lines().count(), 96);
    // Figure 7's FVDM stays at the leader's noise level: "no growth", and no curvature is
    // written for it; the others' verdicts carry q.
    let fvdm = &v["models"][5];
    assert_eq!(fvdm["verdict"], "no-growth", "{fvdm}");
    let table = std::fs::read_to_string(dir.join("table1.csv")).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 8);
    assert_eq!(rows[0][..3], ["label", "model", "seeds"]);
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    assert_eq!(rows[6][col("verdict")], "no growth");
    assert_eq!(rows[6][col("curvature")], "");
    assert_eq!(rows[1][col("paper_rmse")], "0.35");
    assert_eq!(rows[5][col("paper_rmse")], "");
    let q: f64 = rows[5][col("curvature")].parse().unwrap();
    assert_eq!(q, v["models"][4]["curvature"].as_f64().unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stability_reports_hinf() {
    let v = json(&["stability", "--model", "idm", "--v0-kmh", "38", "--json"]);
    for key in ["v0", "equilibrium_gap", "fd", "fv", "fl", "hinf", "omega"] {
        assert!(v[key].as_f64().is_some(), "{key} missing: {v}");
    }
    assert!(v["hinf"].as_f64().unwrap() > 1.0);
    // |H(jω)| on the grid: [ω, |H|] pairs, none above ‖H‖∞.
    let grid = v["grid"].as_array().unwrap();
    assert!(grid.len() >= 100);
    let hinf = v["hinf"].as_f64().unwrap();
    assert!(grid.iter().all(|p| p[1].as_f64().unwrap() <= hinf + 1e-12));
    // Closed-form IDM gap at 38 km/h: (1.5 + 1.5·v)/√(1 − (v/33.33)⁴).
    let v0: f64 = 38.0 / 3.6;
    let gap = (1.5 + 1.5 * v0) / (1.0 - (v0 / (120.0 / 3.6)).powi(4)).sqrt();
    assert!((v["equilibrium_gap"].as_f64().unwrap() - gap).abs() < 1e-6);
}

#[test]
fn bench_reports_every_model() {
    let v = json(&["bench", "--seconds", "0.01", "--json"]);
    let r = v["results"].as_array().unwrap();
    assert_eq!(r.len(), 8);
    assert!(r
        .iter()
        .all(|m| m["vehicle_updates_per_s"].as_f64().unwrap() > 0.0));
}

#[test]
fn bench_names_the_instructions_and_the_environment_forces_the_baseline() {
    use platoon_lab::sim::{Instructions, INSTRUCTIONS_ENV};
    let bench = |baseline: bool| {
        let mut c = Command::new(BIN);
        c.args(["bench", "--seconds", "0.01", "--models", "idm", "--json"]);
        if baseline {
            c.env(INSTRUCTIONS_ENV, "baseline");
        } else {
            c.env_remove(INSTRUCTIONS_ENV);
        }
        let out = c.output().expect("the binary runs");
        assert!(out.status.success());
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        // The IDM's step is one vectorised pass: it takes the widest copy, as the header says.
        assert_eq!(v["results"][0]["instructions"], v["instructions"]);
        v["instructions"].as_str().unwrap().to_string()
    };
    assert_eq!(bench(false), Instructions::detected().name());
    assert_eq!(bench(true), "baseline");
}

#[test]
fn bench_can_measure_chosen_models_only() {
    let v = json(&[
        "bench",
        "--seconds",
        "0.01",
        "--models",
        "sdam,kkw",
        "--json",
    ]);
    let ids: Vec<&str> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["model"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["sdam", "kkw"]);
}

#[test]
fn errors_go_to_stderr_with_a_nonzero_status() {
    let cases: [(&[&str], &str); 7] = [
        (&["std", "--model", "gipps"], "unknown model `gipps`"),
        (
            &["bench", "--models", "sdam,gipps"],
            "unknown model `gipps`",
        ),
        (&["std", "--model", "idm", "--set", "b=-1"], "parameter `b`"),
        (
            &["std", "--model", "idm", "--set", "bee"],
            "expected NAME=VALUE",
        ),
        (
            &["std", "--model", "idm", "--vl-kmh", "500"],
            "scenario.leader_speed",
        ),
        (
            &["std", "--model", "idm", "--window", "300:9000"],
            "scenario.window",
        ),
        (&["stability", "--model", "kkw"], "ovm, fvdm or idm"),
    ];
    for (args, words) in cases {
        let (code, stdout, stderr) = cli(args);
        assert_ne!(code, 0, "{args:?}");
        assert!(stdout.is_empty(), "{args:?}: {stdout}");
        assert!(stderr.contains(words), "{args:?}: {stderr}");
    }
}

#[test]
fn export_ngsim_then_ngsim_finds_the_platoon() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-ngsim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("sample.txt");
    let f = file.to_str().unwrap();
    let e = json(&[
        "export-ngsim",
        "--model",
        "2d-idm",
        "--seed",
        "1",
        "--out",
        f,
        "--json",
    ]);
    assert_eq!(e["lane_changers"], serde_json::json!([25, 40, 60]));
    let v = json(&["ngsim", f, "--platoons", "--json"]);
    assert_eq!(v["format"], "ngsim-text");
    assert_eq!(v["rows"], e["stats"]["rows"]);
    assert_eq!(v["vehicles"], 95);
    assert_eq!(v["lanes"], serde_json::json!([1, 2]));
    // At most notes (a stopped car's Time_Headway 9999.99), nothing skipped or refused.
    for p in v["problems"].as_array().unwrap() {
        assert_eq!(p["action"], "note", "{p}");
    }
    for key in ["locations", "periods"] {
        assert!(v[key].is_array(), "{key}");
    }
    let best = &v["platoons"][0]["candidates"][0];
    assert_eq!(best["std"].as_array().unwrap().len(), 92);
    assert!(v["platoons"][0]["shortfall"].is_null());
    // Lane 2 holds only the three lane changers: no candidate, and the shortfall counts them,
    // in the JSON and in the text.
    let v = json(&["ngsim", f, "--platoons", "--lane", "2", "--json"]);
    let lane2 = &v["platoons"][0];
    assert_eq!(lane2["lane"], 2);
    assert_eq!(lane2["candidates"], serde_json::json!([]));
    let why = &lane2["shortfall"];
    assert_eq!(
        (why["vehicles"].as_u64(), why["lane_changers"].as_u64()),
        (Some(3), Some(3))
    );
    assert_eq!(
        (why["short_stays"].as_u64(), why["too_short"].as_u64()),
        (Some(0), Some(0))
    );
    let message = why["message"].as_str().unwrap();
    assert!(
        message.contains("of its 3 vehicles, 3 change lanes"),
        "{message}"
    );
    let (code, stdout, _) = cli(&["ngsim", f, "--platoons", "--lane", "2"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("lane 2: 0 candidate platoon(s)"),
        "{stdout}"
    );
    assert!(stdout.contains(message), "{stdout}");
    // A damaged copy: a text field in a number column is named by file, line and column.
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[6].split(' ').map(String::from).collect();
    fields[11] = "fast".into();
    lines[6] = fields.join(" ");
    let bad = dir.join("bad.txt");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let v = json(&["ngsim", bad.to_str().unwrap(), "--json"]);
    let problem = &v["problems"][0];
    assert!(
        problem["first"]["message"]
            .as_str()
            .unwrap()
            .starts_with("bad.txt:7:12:"),
        "{problem}"
    );
    // Not an NGSIM file at all: refused, exit status 2.
    let junk = dir.join("junk.bin");
    std::fs::write(&junk, [0u8, 159, 146, 150, 0, 1, 2, 3]).unwrap();
    let (code, _, stderr) = cli(&["ngsim", junk.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("junk.bin:1"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn platoon_prints_an_experiment_std_curve() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-exp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("run.csv");
    // Car 1 steady at 36 km/h, car 2 alternating 36/43.2 km/h (s.d. 1 m/s).
    let mut csv = String::from("time,car1,car2\n");
    for i in 0..100 {
        csv += &format!("{i},36,{}\n", if i % 2 == 0 { 36.0 } else { 43.2 });
    }
    std::fs::write(&file, csv).unwrap();
    let v = json(&[
        "platoon",
        file.to_str().unwrap(),
        "--time-col",
        "time",
        "--speed-cols",
        "car*",
        "--unit",
        "km/h",
        "--json",
    ]);
    assert_eq!(v["cars"], 2);
    let std = v["std"].as_array().unwrap();
    assert!(std[0].as_f64().unwrap().abs() < 1e-12);
    assert!((std[1].as_f64().unwrap() - 1.0).abs() < 1e-9, "{v}");
    let (code, _, stderr) = cli(&[
        "platoon",
        file.to_str().unwrap(),
        "--time-col",
        "t",
        "--speed-cols",
        "car*",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("run.csv"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

/// An OpenACC-style file: `Time, X1..3, SpeedDoppler1..3, Accel1..3, Spacing2..3`; the leader
/// drives 5 m/s for 20 s, then 15 m/s ± 0.3 until 100 s, then 25 m/s; car k adds k·0.1·sin t.
fn openacc_style() -> String {
    let mut s = String::from("Time,X1,X2,X3,SpeedDoppler1,SpeedDoppler2,SpeedDoppler3,Accel1,Accel2,Accel3,Spacing2,Spacing3\n");
    let mut x = [100.0, 80.0, 60.0];
    for i in 0..1300 {
        let t = i as f64 * 0.1;
        let lead = if t < 20.0 {
            5.0
        } else if t < 100.0 {
            15.0 + 0.3 * (0.7 * t).sin()
        } else {
            25.0
        };
        let v: Vec<f64> = (0..3).map(|k| lead + k as f64 * 0.1 * t.sin()).collect();
        for k in 0..3 {
            x[k] += v[k] * 0.1;
        }
        s += &format!(
            "{t:.1},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.3},{:.3}\n",
            x[0],
            x[1],
            x[2],
            v[0],
            v[1],
            v[2],
            -0.5 * t.cos(),
            0.1,
            -0.1,
            x[0] - x[1] - 4.5,
            x[1] - x[2] - 4.5
        );
    }
    s
}

#[test]
fn platoon_detects_the_speed_columns_and_takes_the_steady_window() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-exp-detect-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("acc.csv");
    std::fs::write(&file, openacc_style()).unwrap();
    let f = file.to_str().unwrap();
    let v = json(&["platoon", f, "--json"]);
    assert_eq!(
        v["columns"],
        serde_json::json!(["SpeedDoppler1", "SpeedDoppler2", "SpeedDoppler3"]),
        "{v}"
    );
    assert_eq!(v["window_source"], "steady");
    let w = v["window"].as_array().unwrap();
    let (a, b) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
    // the 15 m/s stretch: 20 s (a band of 2 m/s reaches no further back) to 99.9 s
    assert!(
        (a - 20.0).abs() < 0.05 && (b - 99.9).abs() < 0.05,
        "{a}:{b}"
    );
    // car 1's std over it is that of 0.3·sin(0.7t): about 0.3/√2
    let s1 = v["std"][0].as_f64().unwrap();
    assert!((s1 - 0.3 / 2f64.sqrt()).abs() < 0.01, "{s1}");
    // --window A:B is used as typed
    let v = json(&["platoon", f, "--window", "30:60", "--json"]);
    assert_eq!(v["window"], serde_json::json!([30.0, 60.0]));
    assert_eq!(v["window_source"], "given");
    assert_eq!(v["samples"][0], 301);
    // and refused, naming the option, when it is not a window of the record
    let (code, _, stderr) = cli(&["platoon", f, "--window", "60:30"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("window: 60:30 s must lie inside the record"),
        "{stderr}"
    );
    let (code, _, stderr) = cli(&["platoon", f, "--window", "abc"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--window"), "{stderr}");
    // the text names the columns in car order and the window
    let (code, out, _) = cli(&["platoon", f]);
    assert_eq!(code, 0);
    assert!(
        out.contains("3 cars (SpeedDoppler1, SpeedDoppler2, SpeedDoppler3), window 20"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn platoon_merges_per_vehicle_files() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-exp-merge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut paths = Vec::new();
    // car 2 at 30 Hz, car 1 at 10 Hz (given in that order: the file names order them)
    for (k, hz) in [(2usize, 30.0), (1, 10.0)] {
        let mut s = String::new();
        for i in 0..=(60.0 * hz) as usize {
            let t = i as f64 / hz;
            s += &format!("{t:.5},{:.5}\n", 10.0 + k as f64 * 0.5 * (0.5 * t).sin());
        }
        let p = dir.join(format!("car{k}.csv"));
        std::fs::write(&p, s).unwrap();
        paths.push(p.to_str().unwrap().to_string());
    }
    let mut args: Vec<&str> = vec!["platoon"];
    args.extend(paths.iter().map(String::as_str));
    args.push("--json");
    let v = json(&args);
    assert_eq!(
        v["columns"],
        serde_json::json!(["car1.csv:2", "car2.csv:2"]),
        "{v}"
    );
    assert_eq!(v["resampled"], true);
    assert!(
        v["notes"][0].as_str().unwrap().contains("car1.csv's"),
        "{v}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
