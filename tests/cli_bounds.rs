//! The command line's limits: every request is refused before it allocates, with
//! exit status 2, the request's size, the limit and the flag that raises it; no panic; memory
//! bounded (the heavy cases run under a 1 GB address-space limit with `prlimit`); filters that
//! keep nothing say so and list what the file has.

mod cli_common;

use cli_common::{refused, refused_with, run, run_cmd, BIN};
use serde_json::Value;
use std::process::Command;

/// Under `prlimit --as=1 GB` when util-linux's prlimit is installed (it is on Debian), else
/// plainly (the test then checks the refusal only, and says so).
fn run_limited(args: &[&str]) -> (i32, String, String) {
    let has_prlimit = Command::new("prlimit")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_prlimit {
        eprintln!("prlimit not found: running without an address-space limit");
        return run(args, None);
    }
    let mut cmd = Command::new("prlimit");
    cmd.arg("--as=1000000000").arg(BIN);
    run_cmd(cmd, args, None)
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("platoon-lab-bounds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn seed_counts_are_bounded_without_a_panic() {
    for cmd in [&["std", "--model", "idm"][..], &["reproduce"][..]] {
        let args: Vec<&str> = cmd
            .iter()
            .copied()
            .chain(["--seeds", "9223372036854775808"])
            .collect();
        refused(
            &args,
            &[
                "--seeds: 9.22e18 seeds",
                "limit of 1000 seeds",
                "--limit seeds=N",
            ],
        );
        let args: Vec<&str> = cmd.iter().copied().chain(["--seeds", "0"]).collect();
        refused(
            &args,
            &["--seeds: 0 is not allowed", "a whole number from 1 to 1000"],
        );
    }
    // Seeds BASE..BASE+K-1 must not wrap past 2^64 - 1.
    refused(
        &[
            "std",
            "--model",
            "idm",
            "--seeds",
            "3",
            "--seed",
            "18446744073709551614",
        ],
        &[
            "--seed: 18446744073709551614 with 3 seeds would pass",
            "at most 18446744073709551613",
        ],
    );
}

#[test]
fn a_huge_request_is_refused_before_it_allocates() {
    // 10^5 cars x 10^5 seeds: the seed limit refuses it; raised, its 10^10 per-seed std values
    // are refused by the samples limit (they would be 80 GB); under a 1 GB address space.
    let big = [
        "std",
        "--model",
        "idm",
        "--n",
        "100000",
        "--duration",
        "0.2",
        "--window",
        "0:0.2",
        "--seeds",
        "100000",
    ];
    refused_with(
        run_limited(&big),
        &big,
        &["--seeds: 100000 seeds", "limit of 1000"],
    );
    let raised: Vec<&str> = big
        .iter()
        .copied()
        .chain(["--limit", "seeds=100000"])
        .collect();
    refused_with(
        run_limited(&raised),
        &raised,
        &[
            "std: 1e10 recorded samples",
            "limit of 10000000",
            "--limit samples=N",
        ],
    );
    // The work limit: 100001 seeds of 100000 cars x 2 steps is just over 2e10 updates.
    let work = [
        "std",
        "--model",
        "idm",
        "--n",
        "100000",
        "--duration",
        "0.2",
        "--window",
        "0:0.2",
        "--seeds",
        "100001",
        "--limit",
        "seeds=1e6",
        "--limit",
        "samples=1e11",
    ];
    refused_with(
        run_limited(&work),
        &work,
        &[
            "std: 20000200000 vehicle-updates (100001 runs",
            "limit of 2e10 vehicle-updates",
            "--limit updates=N",
        ],
    );
    // A single run over the limit (one trajectory sample per step of 10^5 cars).
    refused(
        &[
            "simulate",
            "--model",
            "idm",
            "--n",
            "100000",
            "--duration",
            "100",
            "--window",
            "0:100",
            "--interval",
            "0.1",
            "--out",
            temp("never.csv").to_str().unwrap(),
        ],
        &[
            "scenario.trajectory_interval",
            "100200000 recorded samples",
            "--limit samples=N",
        ],
    );
    // Raising a limit works: 1200 seeds of a short 5-car run.
    let (code, stdout, stderr) = run(
        &[
            "std",
            "--model",
            "idm",
            "--n",
            "5",
            "--duration",
            "20",
            "--window",
            "10:20",
            "--seeds",
            "1200",
            "--limit",
            "seeds=1200",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["seeds"].as_array().unwrap().len(), 1200);
}

#[test]
fn the_limit_option_names_the_limits() {
    refused(
        &["models", "--limit", "speed=3"],
        &[
            "--limit speed=3",
            "unknown limit `speed`",
            "updates, samples, bytes, seeds, cars, trace-cars, panels, cells, evaluations",
        ],
    );
    refused(&["models", "--limit", "seeds=-1"], &["not a whole number"]);
    // The help of --limit lists the same names as the refusal (the core's list), every one.
    let e = refused(&["models", "--limit", "speed=3"], &["the limits are "]);
    let names = e.split("the limits are ").nth(1).unwrap().trim();
    assert!(names.ends_with("files"), "{e}");
    let (code, help, stderr) = run(&["--help"], None);
    assert_eq!(code, 0, "{stderr}");
    let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        help.contains(&format!(": {names} (README")),
        "{names} not in {help}"
    );
    for name in names.split(", ") {
        let (code, _, stderr) = run(&["models", "--limit", &format!("{name}=7")], None);
        assert_eq!(code, 0, "--limit {name}=7: {stderr}");
    }
}

#[test]
fn platoon_refuses_binary_streams_quickly_and_files_above_the_byte_limit() {
    let args = [
        "platoon",
        "/dev/urandom",
        "--time-col",
        "t",
        "--speed-cols",
        "v*",
    ];
    // Random bytes: the first control byte is usually on line 1, but a 0x0a may come first.
    let e = refused_with(run_limited(&args), &args, &["urandom:", ": binary data"]);
    let line: u32 = e
        .split("urandom:")
        .nth(1)
        .and_then(|r| r.split(':').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no line number in {e}"));
    // "Quickly" is measured in what was read, not in seconds (a loaded machine is slow): the
    // refusal comes within the first lines of an endless stream.
    assert!(
        line <= 64,
        "a random stream read {line} lines before refusing: {e}"
    );

    let mut csv = String::from("t,v1,v2\n");
    for i in 0..500 {
        csv += &format!("{i},{},{}\n", 10 + i % 3, 11 + i % 5);
    }
    let path = temp("exp.csv");
    std::fs::write(&path, &csv).unwrap();
    let p = path.to_str().unwrap();
    let base = [
        "platoon",
        p,
        "--time-col",
        "t",
        "--speed-cols",
        "v*",
        "--json",
    ];
    let (code, stdout, stderr) = run(&base, None);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cars"], 2);
    // The file's size is known: refused before reading, the file named once.
    let args: Vec<&str> = base
        .iter()
        .copied()
        .chain(["--limit", "bytes=1000"])
        .collect();
    let e = refused(
        &args,
        &[
            &format!("{} bytes is more than the limit of 1000 bytes", csv.len()),
            "--limit bytes=N",
        ],
    );
    assert_eq!(e.matches("exp.csv").count(), 1, "{e}");
    // A stream has no size: refused as soon as the chunks read pass the limit.
    let args = [
        "platoon",
        "/dev/stdin",
        "--time-col",
        "t",
        "--speed-cols",
        "v*",
        "--limit",
        "bytes=1000",
    ];
    let e = refused_with(
        run(&args, Some(csv.as_bytes())),
        &args,
        &[
            "stdin: ",
            "bytes read so far is more than the limit of 1000 bytes",
        ],
    );
    assert_eq!(e.matches("stdin").count(), 1, "{e}");
    // Binary data after a text start in the first chunk is refused too.
    let mut bytes = b"t,v1\n1,2\n".to_vec();
    bytes.extend_from_slice(&[0, 1, 2, 3]);
    let args = [
        "platoon",
        "/dev/stdin",
        "--time-col",
        "t",
        "--speed-cols",
        "v*",
    ];
    refused_with(
        run(&args, Some(&bytes)),
        &args,
        &["stdin:3: binary data (a NUL byte)"],
    );
}

#[test]
fn reference_files_of_calibrate_and_sweep_are_bounded_like_experiment_files() {
    let mut csv = String::from("car,std\n");
    for car in 1..=95 {
        csv += &format!("{car},{}\n", 0.1 + car as f64 / 100.0);
    }
    let path = temp("reference.csv");
    std::fs::write(&path, &csv).unwrap();
    let p = path.to_str().unwrap();
    let calibrate = ["calibrate", "--model", "idm", "--free", "t", "--reference"];
    let sweep = ["sweep", "--model", "idm", "--x", "t=0.5:2:3", "--reference"];
    for cmd in [&calibrate[..], &sweep[..]] {
        // Over the bytes limit: refused by its size before it is read, named once.
        let args: Vec<&str> = cmd
            .iter()
            .copied()
            .chain([p, "--limit", "bytes=100"])
            .collect();
        let e = refused(
            &args,
            &[
                "parameter `reference`: reference.csv: ",
                &format!("{} bytes is more than the limit of 100 bytes", csv.len()),
                "--limit bytes=N",
            ],
        );
        assert_eq!(e.matches("reference.csv").count(), 1, "{e}");
        // An endless random stream: refused on its first chunk, in bounded memory.
        let args: Vec<&str> = cmd.iter().copied().chain(["/dev/urandom"]).collect();
        refused_with(
            run_limited(&args),
            &args,
            &["parameter `reference`: urandom:", ": binary data"],
        );
    }
}

#[test]
fn small_cli_quirks_are_refused_or_meaningful() {
    for s in ["inf", "NaN", "-1", "0"] {
        refused(
            &["bench", "--seconds", s, "--models", "idm"],
            &[&format!("--seconds {s}:"), "above 0 and at most 3600"],
        );
    }
    refused(
        &["simulate", "--model", "idm", "--pulse", "2000,1,10"],
        &[
            "scenario.perturbation.start",
            "2000 s is outside the run",
            "before the run's end at 1500 s",
        ],
    );
    refused(
        &[
            "simulate",
            "--model",
            "idm",
            "--interval",
            "0",
            "--out",
            temp("header-only.csv").to_str().unwrap(),
        ],
        &["--interval 0:", "above 0"],
    );
    assert!(!temp("header-only.csv").exists());
    // Numbers are echoed readably: 1e308 km/h is not written with 309 digits.
    let e = refused(
        &["simulate", "--model", "idm", "--vl-kmh", "1e308"],
        &["scenario.leader_speed", "2.78e307 m/s (1e308 km/h)"],
    );
    assert!(e.len() < 300, "{e}");
    // A dimensionless parameter's range has no unit "1" after each number.
    let e = refused(
        &[
            "export-ngsim",
            "--set",
            "p=2",
            "--out",
            temp("never.txt").to_str().unwrap(),
        ],
        &["parameter `p`: 2 is outside the allowed range 0 to 1"],
    );
    assert!(!e.contains(" 1 1") && !e.contains("2 1 "), "{e}");
}

#[test]
fn timing_is_kept_outside_the_results() {
    let args = [
        "simulate",
        "--model",
        "sdam",
        "--n",
        "10",
        "--duration",
        "120",
        "--window",
        "60:120",
        "--json",
    ];
    let parse = || -> Value {
        let (code, stdout, stderr) = run(&args, None);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let (mut a, mut b) = (parse(), parse());
    assert!(a["timing"]["elapsed_s"].as_f64().unwrap() >= 0.0);
    assert!(a.get("elapsed_s").is_none());
    a.as_object_mut().unwrap().remove("timing");
    b.as_object_mut().unwrap().remove("timing");
    assert_eq!(a, b, "identical requests give identical results");
}

/// The generated sample file (`export-ngsim`): one location named after the file, lanes 1-2.
/// Written once per test process, whichever test asks first; the others wait for it (tests run
/// on several threads, and a file seen while it is being written is half a file).
fn sample_file() -> std::path::PathBuf {
    static SAMPLE: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    SAMPLE
        .get_or_init(|| {
            let path = temp("sample.txt");
            let (code, _, stderr) = run(&["export-ngsim", "--out", path.to_str().unwrap()], None);
            assert_eq!(code, 0, "{stderr}");
            path
        })
        .clone()
}

#[test]
fn ngsim_filters_that_keep_nothing_say_so_and_list_what_exists() {
    let path = sample_file();
    let p = path.to_str().unwrap();
    for platoons in [false, true] {
        let with = |extra: &[&'static str]| -> Vec<String> {
            let mut a = vec!["ngsim".to_string(), p.to_string()];
            a.extend(extra.iter().map(|s| s.to_string()));
            if platoons {
                a.push("--platoons".into());
            }
            a
        };
        let args = with(&["--location", "nowhere"]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(
            &args,
            &[
                "sample.txt: no location `nowhere`",
                "its locations are: sample (61131 rows, lanes 1-2)",
            ],
        );
        let args = with(&["--lane", "7"]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(
            &args,
            &[
                "no row on lane 7",
                "the lanes are: sample (61131 rows, lanes 1-2)",
            ],
        );
    }
    // A lane that exists keeps rows.
    let (code, stdout, stderr) = run(&["ngsim", p, "--lane", "2", "--platoons", "--json"], None);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["rows_kept"].as_u64().unwrap() > 0);
}

#[test]
fn a_summary_says_which_problems_it_cannot_know_yet() {
    // The sample with its first 100 lines repeated at the end (two files concatenated).
    let text = std::fs::read_to_string(sample_file()).unwrap();
    let mut dup = text.clone();
    for l in text.lines().take(100) {
        dup += l;
        dup.push('\n');
    }
    let path = temp("dup.txt");
    std::fs::write(&path, dup).unwrap();
    let p = path.to_str().unwrap();
    let kinds = |v: &Value| -> Vec<String> {
        v["problems"]
            .as_array()
            .unwrap()
            .iter()
            .map(|k| k["kind"].as_str().unwrap().to_string())
            .collect()
    };
    let (code, stdout, stderr) = run(&["ngsim", p, "--json"], None);
    assert_eq!(code, 0, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        summary["not_checked"],
        serde_json::json!(["duplicate_row", "conflicting_row"])
    );
    assert!(kinds(&summary).contains(&"frames_out_of_order".to_string()));
    let (code, stdout, stderr) = run(&["ngsim", p, "--platoons", "--json"], None);
    assert_eq!(code, 0, "{stderr}");
    let kept: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(kept["not_checked"], serde_json::json!([]));
    let dup = kept["problems"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["kind"] == "duplicate_row")
        .expect("the keeping pass finds the duplicates");
    assert_eq!(dup["count"], 100);
    // Every kind the summary reports, the keeping pass reports too; the only kinds the keeping
    // pass adds are the ones the summary listed as not checked.
    let (s, k) = (kinds(&summary), kinds(&kept));
    assert!(s.iter().all(|x| k.contains(x)), "{s:?} vs {k:?}");
    for x in k.iter().filter(|x| !s.contains(x)) {
        assert!(
            summary["not_checked"]
                .as_array()
                .unwrap()
                .iter()
                .any(|n| n == x.as_str()),
            "{x} found only when keeping, and not listed as not checked"
        );
    }
    // The text summary says it too.
    let (_, text, _) = run(&["ngsim", p], None);
    assert!(
        text.contains(
            "not checked by a summary, which keeps no rows: duplicate row, conflicting row"
        ),
        "{text}"
    );
}

#[test]
fn the_real_peachtree_sample_lists_its_locations_and_lanes() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ngsim-portal-peachtree-sample.csv"
    );
    assert!(
        std::path::Path::new(path).exists(),
        "{path} is missing (tests/data is part of the repository)"
    );
    refused(
        &["ngsim", path, "--location", "i-80", "--platoons"],
        &[
            "ngsim-portal-peachtree-sample.csv: no location `i-80`",
            "its locations are: peachtree (",
        ],
    );
    let e = refused(
        &["ngsim", path, "--location", "peachtree", "--lane", "99"],
        &[
            "no row on lane 99 in peachtree",
            "the lanes are: peachtree (",
        ],
    );
    assert!(e.contains("lanes 1"), "{e}");
}
