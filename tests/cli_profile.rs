//! `calibrate`'s identifiability as a user runs it: profiles, intervals and
//! verdicts in `--json` and in the text, on the real OpenACC pair (b fitted to the upper bound
//! it was given), per follower, the same on rerun and on 1 or 2 threads, and the refusals of
//! `--profile`, `--profile-mode`, `--profile-budget` and `--tolerance` (exit 2, the flag named,
//! nothing on stdout) before anything runs.

mod cli_common;

use cli_common::{cli, json};
use serde_json::Value;

const PAIR: &str = "tests/data/openacc-pair-050719-platoon1-f3.csv";

fn pair_args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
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
        "--fit-window",
        "100:1000",
        "--free",
        "v_max=1:100,a_max,b=0.1:15,d0,t",
    ];
    a.extend_from_slice(extra);
    a
}

fn without_seconds(mut v: Value) -> Value {
    v.as_object_mut().unwrap().remove("seconds");
    v
}

#[test]
fn the_real_pair_gets_a_profile_interval_and_verdict_per_parameter() {
    let v = json(&pair_args(&["--threads", "1", "--json"]));
    assert_eq!(v["best_improved"], false);
    assert_eq!(v["profile_budget"], 21, "1 + 5 per other parameter");
    assert_eq!(v["profile_evaluations"], 15 * 5 * 21);
    let best = v["best"]["value"].as_f64().unwrap();
    let th = &v["threshold"];
    assert_eq!(th["kind"], "tolerance");
    assert_eq!(th["value"].as_f64().unwrap(), 0.05 * best);
    assert!(th["what"].as_str().unwrap().contains("5.000 %"), "{th}");
    let ids = v["identifiability"].as_array().unwrap();
    let profiles = v["profile"].as_array().unwrap();
    let names = ["v_max", "a_max", "b", "d0", "t"];
    assert_eq!(ids.len(), 5);
    for ((id, p), name) in ids.iter().zip(profiles).zip(names) {
        assert_eq!(id["name"], name);
        assert_eq!(p["name"], name);
        assert_eq!(p["mode"], "profile");
        assert_eq!(id["best"], v["best"]["params"][name]);
        let (lo, hi) = (
            id["interval"][0].as_f64().unwrap(),
            id["interval"][1].as_f64().unwrap(),
        );
        let b = id["best"].as_f64().unwrap();
        assert!(lo <= b && b <= hi, "{id}");
        assert_eq!(p["values"].as_array().unwrap().len(), 15);
        assert_eq!(p["objective"].as_array().unwrap().len(), 15);
        assert!(id.get("at_bound").is_some() && id["verdict"].is_string());
        // Outside the interval every profile point is above the level.
        let level = th["level"].as_f64().unwrap();
        for (x, f) in p["values"]
            .as_array()
            .unwrap()
            .iter()
            .zip(p["objective"].as_array().unwrap())
        {
            let (x, f) = (x.as_f64().unwrap(), f.as_f64().unwrap());
            if x < lo || x > hi {
                assert!(f > level, "{name} at {x}: {f} within the level {level}");
            }
        }
    }
    // The fit ends on b's upper bound of 15 m/s² (as the issue reports of this pair): at bound,
    // and the text says what to do. T and a_max are determined.
    assert_eq!(ids[2]["verdict"], "at bound", "{}", ids[2]);
    assert_eq!(ids[2]["at_bound"], "upper");
    assert_eq!(ids[1]["verdict"], "determined", "{}", ids[1]);
    let (code, text, err) = cli(&pair_args(&["--threads", "1"]));
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("  b = 15.00: interval ")
            && text.contains(
                "at bound (upper): widen the upper bound past 15.00 (--free b=LO:HI) or fix it (--set b=VALUE)"
            ),
        "{text}"
    );
    assert!(
        text.contains("re-optimised by Nelder–Mead from the best set (21 evaluations per point)"),
        "{text}"
    );
    assert!(text.contains("identifiability (threshold "), "{text}");
    // The same bits on a rerun and on two threads.
    let again = json(&pair_args(&["--threads", "2", "--json"]));
    assert_eq!(without_seconds(again), without_seconds(v.clone()));
    // A slice: one evaluation per point, never below the profile.
    let s = json(&pair_args(&[
        "--profile-mode",
        "slice",
        "--profile",
        "5",
        "--json",
    ]));
    assert_eq!(s["profile_budget"], 1);
    assert_eq!(s["profile_evaluations"], 25);
    assert_eq!(s["profile"][0]["mode"], "slice");
    assert_eq!(s["profile"][0]["values"].as_array().unwrap().len(), 5);
}

#[test]
fn profiles_below_the_best_say_the_search_had_not_converged() {
    // 120 evaluations leave this 4-parameter search short (best gap RMSE 2.46 m); the
    // profiles' local searches find 1.51 m.
    let args = pair_args(&["--budget", "120", "--profile", "9"]);
    let args: Vec<&str> = args
        .iter()
        .map(|a| {
            if *a == "v_max=1:100,a_max,b=0.1:15,d0,t" {
                "a_max,b=0.1:15,d0,t"
            } else {
                a
            }
        })
        .collect();
    let mut j = args.clone();
    j.push("--json");
    let v = json(&j);
    assert_eq!(v["best_improved"], true, "{v}");
    let th = &v["threshold"];
    assert!(
        th["lowest"].as_f64().unwrap()
            < th["best"].as_f64().unwrap() - th["value"].as_f64().unwrap()
    );
    assert_eq!(th["best"], v["best"]["value"]);
    // Every interval still holds the best (the level is the best plus the threshold).
    for id in v["identifiability"].as_array().unwrap() {
        let b = id["best"].as_f64().unwrap();
        assert!(
            id["interval"][0].as_f64().unwrap() <= b && b <= id["interval"][1].as_f64().unwrap(),
            "{id}"
        );
    }
    let (code, text, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("below the best 2.464: the search had not converged"),
        "{text}"
    );
}

#[test]
fn profile_zero_turns_it_off() {
    let v = json(&pair_args(&["--profile", "0", "--budget", "30", "--json"]));
    for key in [
        "identifiability",
        "profile",
        "threshold",
        "profile_budget",
        "follower_profiles",
    ] {
        assert!(v.get(key).is_none(), "{key} in {v}");
    }
    assert_eq!(v["evaluations"], 30);
}

/// A leader with two slow waves and two followers, each a simple linear car-following law
/// (the dynamics do not matter: the file is fitted per follower).
fn two_followers_csv() -> String {
    let path = std::env::temp_dir().join(format!("cli-profile-pair-{}.csv", std::process::id()));
    let mut rows = String::from("t,v1,v2,v3,gap2,gap3\n");
    let (mut v2, mut v3, mut g2, mut g3) = (10.0f64, 10.0f64, 20.0f64, 22.0f64);
    for i in 0..600 {
        let t = i as f64 * 0.1;
        let v1 = 10.0 + 2.0 * (t / 5.0).sin() + (t / 3.0).sin();
        rows += &format!("{t:.1},{v1:.4},{v2:.4},{v3:.4},{g2:.4},{g3:.4}\n");
        let a2 = 0.5 * (v1 - v2) + 0.05 * (g2 - 2.0 - 1.5 * v2);
        let a3 = 0.4 * (v2 - v3) + 0.04 * (g3 - 3.0 - 1.8 * v3);
        let (n2, n3) = ((v2 + 0.1 * a2).max(0.0), (v3 + 0.1 * a3).max(0.0));
        g2 += 0.1 * (v1 - n2);
        g3 += 0.1 * (n2 - n3);
        (v2, v3) = (n2, n3);
    }
    std::fs::write(&path, rows).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn per_follower_fits_get_one_identifiability_block_per_follower() {
    let path = two_followers_csv();
    let args = [
        "calibrate",
        "--model",
        "idm",
        "--platoon",
        &path,
        "--time-col",
        "t",
        "--speed-cols",
        "v1,v2,v3",
        "--gap-cols",
        "gap2,gap3",
        "--sets",
        "per-follower",
        "--free",
        "t=0.5:3,d0=0.5:6",
        "--budget",
        "60",
        "--profile",
        "7",
    ];
    let mut j = args.to_vec();
    j.push("--json");
    let v = json(&j);
    assert!(v.get("identifiability").is_none(), "per follower only: {v}");
    let fp = v["follower_profiles"].as_array().unwrap();
    assert_eq!(fp.len(), 2);
    assert_eq!(v["profile_budget"], 6);
    assert_eq!(v["profile_evaluations"], 2 * 7 * 2 * 6);
    for (k, f) in fp.iter().enumerate() {
        assert_eq!(f["follower"], k + 1);
        assert_eq!(f["car"], k + 2);
        let value = v["followers"][k]["value"].as_f64().unwrap();
        assert_eq!(f["threshold"]["value"].as_f64().unwrap(), 0.05 * value);
        let ids = f["identifiability"].as_array().unwrap();
        assert_eq!(ids.len(), 2);
        for (id, name) in ids.iter().zip(["t", "d0"]) {
            assert_eq!(id["name"], name);
            assert_eq!(id["best"], v["followers"][k]["params"][name]);
        }
        assert_eq!(f["profile"][0]["values"].as_array().unwrap().len(), 7);
    }
    let (code, text, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        text.matches("identifiability (threshold").count(),
        2,
        "{text}"
    );
    let _ = std::fs::remove_file(&path);
}

fn refused(args: &[&str], want: &[&str]) {
    let (code, out, err) = cli(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(out.is_empty(), "{args:?} printed {out}");
    for w in want {
        assert!(err.contains(w), "{args:?}: {err} lacks {w}");
    }
}

#[test]
fn profile_flags_past_their_limits_are_refused_before_anything_runs() {
    let std = |extra: &[&'static str]| {
        let mut a = vec![
            "calibrate",
            "--model",
            "2d-idm",
            "--reference",
            "paper",
            "--free",
            "t1,t2,p",
        ];
        a.extend_from_slice(extra);
        a
    };
    // 1000 points × 3 parameters × 11 evaluations: 33000 > 5000. Refused at once: the
    // calibration (400 evaluations of 10 seeds of the paper's platoon) never starts: without
    // --json a run reports its progress on stderr ("N/400 evaluations, best ..."), and not one
    // evaluation is reported.
    let too_many = "--profile 1000: 1000 points × 3 free parameters × 11 evaluations per point: 33000 evaluations is more than the limit of 5000 evaluations";
    refused(
        &std(&["--profile", "1000", "--json"]),
        &[too_many, "--limit evaluations=N"],
    );
    let (code, _, err) = cli(&std(&["--profile", "1000"]));
    assert!(code == 2 && err.contains(too_many), "{err}");
    assert!(!err.contains("evaluations, best"), "{err}");
    refused(
        &std(&["--limit", "evaluations=400"]),
        &[
            "--profile 15: ",
            "495 evaluations is more than the limit of 400",
        ],
    );
    refused(&std(&["--profile", "1"]), &["--profile 1: ", "at least 2"]);
    refused(&std(&["--tolerance", "0"]), &["--tolerance 0: "]);
    refused(&std(&["--tolerance", "NaN"]), &["--tolerance NaN: "]);
    refused(
        &std(&["--profile-budget", "0"]),
        &["--profile-budget 0: ", "at least 1"],
    );
    refused(
        &std(&["--profile-mode", "grid"]),
        &["--profile-mode grid: profile or slice"],
    );
}
