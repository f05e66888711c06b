//! The CLI's `calibrate`: every field printed, per-follower sets, a real follower (its printed
//! scores are the library's), and bad input named before anything runs.

mod calib_common;
mod cli_common;

use calib_common::*;
use cli_common::{cli, json};
use platoon_lab::budget::Limits;
use platoon_lab::calib::{self, PlatoonFileOptions, Problem};
use platoon_lab::calib::{FreeParam, Loop, Objective, Sets, TrajectoryMetric, TrajectoryObjective};
use platoon_lab::experiment::{SpeedColumns, SpeedUnit};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::Threads;
use serde_json::Value;

#[test]
fn cli_calibrate_prints_every_field() {
    let v = json(&[
        "calibrate",
        "--model",
        "2d-idm",
        "--reference",
        "paper",
        "--free",
        "p=0.01:0.05",
        "--seeds",
        "1",
        "--budget",
        "2",
        "--recheck-seeds",
        "1",
        "--json",
    ]);
    for key in [
        "model",
        "objective",
        "evaluations",
        "seconds",
        "best",
        "recheck",
        "history",
    ] {
        assert!(v.get(key).is_some(), "field {key}: {v}");
    }
    assert_eq!(v["evaluations"], 2);
    assert!(v["best"]["params"]["p"].as_f64().is_some());
    assert!(v["best"]["rmse"].as_f64().unwrap() > 0.0);
    assert!(v["best"]["rmspe"].as_f64().is_some());
    assert_eq!(v["recheck"]["seeds"], 1);
    assert!(
        v["recheck"]["rmse"].as_f64().is_some() && v["recheck"]["rmse_per_seed"]["sd"].is_number()
    );
    assert!(v["recheck"]["rmse_ci95"]
        .as_array()
        .is_some_and(|a| a.len() == 2));
    let h = v["history"].as_array().unwrap();
    assert!(h[0]["evaluations"].is_number() && h[0]["best"].is_number());
}

#[test]
fn cli_calibrate_per_follower_gives_each_follower_its_set_and_errors() {
    let rec = platoon_record(&[idm(1.2, 1.8, 2.5, 1.1), idm(0.8, 2.5, 3.5, 1.6)], 7);
    let path = std::env::temp_dir().join(format!("calib-followers-{}.csv", std::process::id()));
    let mut text = String::from("t,v1,v2,v3,gap2,gap3\n");
    for j in 0..rec.time.len() {
        text += &format!(
            "{},{},{},{},{},{}\n",
            rec.time[j],
            rec.speeds[0][j],
            rec.speeds[1][j],
            rec.speeds[2][j],
            rec.gaps[0][j],
            rec.gaps[1][j]
        );
    }
    std::fs::write(&path, text).unwrap();
    let args = |threads: &'static str| {
        vec![
            "calibrate",
            "--model",
            "idm",
            "--platoon",
            path.to_str().unwrap(),
            "--time-col",
            "t",
            "--speed-cols",
            "v1,v2,v3",
            "--gap-cols",
            "gap2,gap3",
            "--fit-window",
            "0:200",
            "--check-window",
            "200:299",
            "--free",
            "a_max=0.2:3,b=0.5:5,d0=0.5:5,t=0.5:3",
            "--sets",
            "per-follower",
            "--budget",
            "40",
            "--threads",
            threads,
            "--json",
        ]
    };
    let mut v = json(&args("1"));
    let mut w = json(&args("2"));
    std::fs::remove_file(&path).unwrap();
    assert_eq!(v["sets"], "per-follower");
    assert_eq!(v["evaluations"], 80, "40 per follower");
    let f = v["followers"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    for (k, f) in f.iter().enumerate() {
        assert_eq!(
            (f["follower"].as_u64(), f["car"].as_u64()),
            (Some(k as u64 + 1), Some(k as u64 + 2))
        );
        assert_eq!(f["evaluations"], 40);
        assert_eq!(f["params"].as_object().unwrap().len(), 4);
        for win in ["fit", "check"] {
            assert!(f[win]["gap_rmse"].as_f64().unwrap() >= 0.0, "{win}: {f}");
        }
    }
    assert!(
        v["best"]["fit"]["gap_rmse"].as_f64().is_some()
            && v["best"]["check"]["theil_u"].is_number()
    );
    v["seconds"] = Value::Null;
    w["seconds"] = Value::Null;
    assert_eq!(v, w, "--threads 1 and 2 differ");
}

const PAIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/openacc-pair-050719-platoon1-f3.csv"
);

#[test]
fn cli_calibrate_a_real_follower() {
    assert!(
        std::path::Path::new(PAIR).exists(),
        "{PAIR} is missing (tests/data is part of the repository)"
    );
    let v = json(&[
        "calibrate",
        "--model",
        "idm",
        "--platoon",
        PAIR,
        "--time-col",
        "t",
        "--speed-cols",
        "v_leader,v_follower",
        "--gap-cols",
        "spacing",
        "--unit",
        "m/s",
        "--fit-window",
        "100:1000",
        "--check-window",
        "1000:1500",
        "--free",
        "a_max,b,d0,t",
        "--budget",
        "60",
        "--json",
    ]);
    assert_eq!(v["objective"], "gap-rmse");
    for w in ["fit", "check"] {
        for key in ["gap_rmse", "speed_rmse", "gap_rmspe", "theil_u"] {
            assert!(v["best"][w][key].as_f64().unwrap() >= 0.0, "{w}.{key}");
        }
    }
    // The calibrated set's printed scores are what the library gives for its printed
    // parameters on the same file and windows. The preset IDM (scored the same way) is about
    // 11.5 m off this pair's gap over the fit window; the fit must bring that down to within a
    // few metres (measured: 2.5 m), and do as well on the check window it never saw (measured:
    // 2.0 m, the preset 13.0 m).
    let names = ["a_max", "b", "d0", "t"];
    let score = |x: &[f64], window: (f64, f64)| {
        let record = calib::platoon_file(
            std::path::Path::new(PAIR),
            PlatoonFileOptions {
                file_name: String::new(),
                time_column: "t".into(),
                speed_columns: SpeedColumns::parse("v_leader,v_follower"),
                gap_columns: Some(SpeedColumns::parse("spacing")),
                position_columns: None,
                unit: SpeedUnit::MetresPerSecond,
            },
            &Limits::current(),
        )
        .unwrap();
        let objective = Objective::Trajectory(TrajectoryObjective {
            record,
            metric: TrajectoryMetric::GapRmse,
            fit_window: Some(window),
            check_window: None,
            loop_mode: Loop::Open,
            sets: Sets::Shared,
            seeds: 1,
            seed: 1,
        });
        let free = FreeParam::parse_list(&names.join(",")).unwrap();
        let problem = Problem::new(&ModelSpec::preset("idm").unwrap(), &free, &objective).unwrap();
        problem.evaluate(x, Threads::ONE).value
    };
    let preset = ModelSpec::preset("idm").unwrap();
    let start: Vec<f64> = names.iter().map(|n| preset.get(n).unwrap()).collect();
    let fitted: Vec<f64> = names
        .iter()
        .map(|n| v["best"]["params"][n].as_f64().unwrap())
        .collect();
    let (fit, check) = (
        v["best"]["fit"]["gap_rmse"].as_f64().unwrap(),
        v["best"]["check"]["gap_rmse"].as_f64().unwrap(),
    );
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.max(1.0);
    assert!(close(score(&fitted, (100.0, 1000.0)), fit), "{v}");
    assert!(close(score(&fitted, (1000.0, 1500.0)), check), "{v}");
    let (preset_fit, preset_check) = (
        score(&start, (100.0, 1000.0)),
        score(&start, (1000.0, 1500.0)),
    );
    assert!(
        fit < 5.0 && fit < 0.5 * preset_fit,
        "fit gap RMSE {fit} m, the preset's {preset_fit} m"
    );
    assert!(
        check < 5.0 && check < 0.5 * preset_check,
        "check gap RMSE {check} m, the preset's {preset_check} m"
    );
}

#[test]
fn cli_bad_input_is_named_and_nothing_runs() {
    let dir = std::env::temp_dir().join(format!("calib-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let nan = dir.join("nan.csv");
    std::fs::write(&nan, "car,std\n1,0.1\n2,NaN\n3,0.4\n").unwrap();
    let short = dir.join("short.csv");
    std::fs::write(&short, "car,std\n1,0.1\n2,0.2\n").unwrap();
    let pl = dir.join("platoon.csv");
    let mut text = String::from("t,v1,v2,gap\n");
    for i in 0..50 {
        text += &format!("{},{},{},20\n", i as f64 * 0.1, 10.0, 10.0);
    }
    std::fs::write(&pl, text).unwrap();
    let (nan, short, pl) = (
        nan.to_str().unwrap(),
        short.to_str().unwrap(),
        pl.to_str().unwrap(),
    );
    let std_case = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = vec!["calibrate", "--model", "2d-idm", "--reference", "paper"];
        a.extend_from_slice(extra);
        a
    };
    let plat = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = vec![
            "calibrate",
            "--model",
            "idm",
            "--platoon",
            pl,
            "--time-col",
            "t",
            "--unit",
            "m/s",
            "--free",
            "t",
        ];
        a.extend_from_slice(extra);
        a
    };
    // The two-car record's columns, and more flags.
    let plat_v1_v2_gap = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = plat(&["--speed-cols", "v1,v2", "--gap-cols", "gap"]);
        a.extend_from_slice(extra);
        a
    };
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (std_case(&["--free", "t9"]), &["t9", "unknown parameter"]),
        (
            std_case(&["--free", "p=0:2"]),
            &["`p`", "outside the allowed range"],
        ),
        (std_case(&["--free", "t2=3:1"]), &["`t2`", "reversed"]),
        (
            std_case(&["--free", "p", "--budget", "0"]),
            &["budget", "at least 1"],
        ),
        (
            vec![
                "calibrate",
                "--model",
                "2d-idm",
                "--reference",
                nan,
                "--free",
                "p",
            ],
            &["nan.csv:3", "NaN"],
        ),
        (
            vec![
                "calibrate",
                "--model",
                "2d-idm",
                "--reference",
                short,
                "--free",
                "p",
            ],
            &["short.csv", "it needs 3 to"],
        ),
        (plat(&["--speed-cols", "v1,v2"]), &["gap columns"]),
        (
            plat_v1_v2_gap(&["--fit-window", "1-3"]),
            &["--fit-window", "'1-3' is not a window A:B"],
        ),
        (
            std_case(&["--free", "p", "--sets", "per-follower"]),
            &["--sets per-follower", "trajectory objective (--platoon)"],
        ),
        (
            plat_v1_v2_gap(&["--sets", "each"]),
            &["--sets each", "shared or per-follower"],
        ),
        (
            plat_v1_v2_gap(&["--sets", "per-follower"]),
            &["sets", "at least two followers"],
        ),
        (
            plat(&["--speed-cols", "v1,v3", "--gap-cols", "gap"]),
            &["no speed column 'v3'"],
        ),
        (
            plat(&["--speed-cols", "v1,v2", "--gap-cols", "gip"]),
            &["no gap column", "gap"],
        ),
        (
            plat_v1_v2_gap(&["--fit-window", "1:9"]),
            &["fit_window", "inside the record 0:4.9"],
        ),
        (
            plat_v1_v2_gap(&["--check-window", "3:2"]),
            &["check_window"],
        ),
        (
            vec![
                "sweep",
                "--model",
                "2d-idm",
                "--x",
                "t1=1:0.5:3",
                "--seeds",
                "1",
            ],
            &["`t1`", "on the x axis is reversed"],
        ),
        (
            vec![
                "sweep", "--model", "2d-idm", "--x", "t1=0:1:3", "--y", "q=0:1:3", "--seeds", "1",
            ],
            &["`q`", "on the y axis: unknown parameter"],
        ),
        (
            vec![
                "sweep",
                "--model",
                "2d-idm",
                "--x",
                "t1=0.5:2:20000",
                "--seeds",
                "1",
            ],
            &["`t1`", "20000 values on the x axis; an axis has 1 to 1000"],
        ),
        (
            std_case(&["--free", "p", "--budget", "1000000"]),
            &[
                "budget",
                "1000000 evaluations",
                "limit of",
                "--limit evaluations=N",
            ],
        ),
        (
            std_case(&["--free", "p", "--budget", "4000", "--seeds", "900"]),
            &["calibrate", "vehicle-updates", "--limit updates=N"],
        ),
        (
            vec![
                "sweep",
                "--model",
                "2d-idm",
                "--x",
                "t1=0:1:200",
                "--y",
                "t2=0:2:200",
                "--seeds",
                "1",
            ],
            &["cells", "40000", "--limit cells=N"],
        ),
    ];
    for (args, needles) in cases {
        let (code, stdout, stderr) = cli(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stdout.is_empty(), "{args:?} printed {stdout}");
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: `{n}` not in {stderr}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
