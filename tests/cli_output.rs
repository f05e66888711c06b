//! What the command line prints: help for every flag, progress on stderr for long work, the
//! std window that follows a shorter run, every car of an experiment platoon, no "-0".

mod cli_common;

use cli_common::{cli, json, run_cmd, BIN};
use std::process::Command;

const COMMANDS: [&str; 11] = [
    "simulate",
    "std",
    "reproduce",
    "bench",
    "stability",
    "export-ngsim",
    "ngsim",
    "platoon",
    "calibrate",
    "sweep",
    "models",
];

/// `help CMD` lists each option with its text: a line holding only the flag is a flag with
/// no help.
#[test]
fn every_flag_of_every_command_has_help() {
    for c in COMMANDS {
        let (code, out, err) = cli(&["help", c]);
        assert_eq!(code, 0, "{c}: {err}");
        let flags: Vec<&str> = out
            .lines()
            .filter(|l| l.trim_start().starts_with('-'))
            .collect();
        assert!(flags.iter().any(|l| l.contains("--json")), "{c}: {out}");
        for l in flags {
            let text = l.trim();
            let parts: Vec<&str> = text.split("  ").filter(|p| !p.trim().is_empty()).collect();
            assert!(parts.len() >= 2, "{c}: `{text}` has no help text");
        }
    }
}

#[test]
fn the_default_window_follows_a_shorter_or_longer_run() {
    for (duration, window) in [
        ("400", [80.0, 400.0]),
        ("1500", [300.0, 1500.0]),
        ("2000", [300.0, 2000.0]),
    ] {
        let v = json(&[
            "simulate",
            "--model",
            "idm",
            "--n",
            "5",
            "--duration",
            duration,
            "--interval",
            "10",
            "--json",
        ]);
        assert_eq!(
            v["window"],
            serde_json::json!(window),
            "--duration {duration}"
        );
    }
    let v = json(&[
        "std",
        "--model",
        "idm",
        "--n",
        "5",
        "--duration",
        "400",
        "--seeds",
        "2",
        "--json",
    ]);
    assert_eq!(v["window"], serde_json::json!([80.0, 400.0]));
    // A window the user gives is used as given, and refused when outside the run.
    let (code, _, err) = cli(&[
        "simulate",
        "--model",
        "idm",
        "--duration",
        "400",
        "--window",
        "300:1500",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("300:1500 s must lie inside the run 0:400 s"),
        "{err}"
    );
}

/// With the quiet time set to 0 every part is reported on stderr; stdout holds only the result.
#[test]
fn long_commands_report_progress_on_stderr() {
    let with_reports = |args: &[&str]| {
        let mut cmd = Command::new(BIN);
        cmd.env("PLATOON_LAB_PROGRESS_AFTER", "0");
        run_cmd(cmd, args, None)
    };
    let (code, out, err) = with_reports(&[
        "sweep",
        "--model",
        "idm",
        "--x",
        "t=1:2:4",
        "--seeds",
        "2",
        "--threads",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert!(
        lines
            .first()
            .is_some_and(|l| l.starts_with("sweep: 1/4 cells, 25 % in ")),
        "{err}"
    );
    assert!(
        lines
            .last()
            .is_some_and(|l| l.starts_with("sweep: 4/4 cells, 100 % in ")),
        "{err}"
    );
    assert!(out.contains("\nt,y,rmse"), "{out}");
    assert!(!out.contains("sweep:"), "{out}");
    let (code, _, err) = with_reports(&["std", "--model", "idm", "--n", "5", "--seeds", "3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.lines()
            .last()
            .is_some_and(|l| l.starts_with("std: 100 % in ")),
        "{err}"
    );
    // By default a short command says nothing on stderr.
    let (code, _, err) = cli(&["std", "--model", "idm", "--n", "5", "--seeds", "3"]);
    assert_eq!(code, 0);
    assert_eq!(err, "");
}

#[test]
fn no_minus_zero_in_text_or_csv() {
    let csv = std::env::temp_dir().join(format!("platoon-lab-output-{}.csv", std::process::id()));
    let csv_s = csv.to_string_lossy().into_owned();
    let (code, out, err) = cli(&[
        "simulate",
        "--model",
        "sdam",
        "--duration",
        "200",
        "--window",
        "100:200",
        "--out",
        &csv_s,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("min gap 0.000 m"), "{out}");
    assert!(!out.contains("-0.000"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    for (i, line) in text.lines().enumerate() {
        assert!(
            !line.split(',').any(|f| f == "-0" || f == "-0.0"),
            "line {}: {line}",
            i + 1
        );
    }
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn platoon_text_lists_every_car() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-output-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("five.csv");
    let mut text = String::from("t,v1,v2,v3,v4,v5\n");
    for i in 0..200 {
        let w = (i as f64 * 0.3).sin();
        text += &format!(
            "{:.1},{},{},{},{},{}\n",
            i as f64 * 0.1,
            10.0 + 0.1 * w,
            10.0 + 0.2 * w,
            10.0 + 0.3 * w,
            10.0 + 0.4 * w,
            10.0 + 0.5 * w
        );
    }
    std::fs::write(&f, text).unwrap();
    let (code, out, err) = cli(&["platoon", f.to_str().unwrap(), "--window", "0:19.9"]);
    assert_eq!(code, 0, "{err}");
    for car in 1..=5 {
        assert!(out.contains(&format!(" {car}:0.")), "car {car}: {out}");
    }
}

/// An interval the user types is kept or refused, never rounded without a word.
#[test]
fn an_interval_the_model_step_does_not_divide_is_refused() {
    let (code, _, err) = cli(&[
        "simulate",
        "--model",
        "idm",
        "--n",
        "3",
        "--interval",
        "0.05",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains(
            "--interval 0.05 s is not a multiple of the model's step 0.1 s; use 0.1, 0.2, 0.3 s"
        ),
        "{err}"
    );
    // SDAM steps by τ = 1.2 s: its default interval is 1.2 s, as before.
    let v = json(&[
        "simulate",
        "--model",
        "sdam",
        "--n",
        "3",
        "--duration",
        "120",
        "--json",
    ]);
    assert_eq!(v["dt"], 1.2);
    let (code, _, err) = cli(&["simulate", "--model", "sdam", "--n", "3", "--interval", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not a multiple of the model's step 1.2 s"),
        "{err}"
    );
}
