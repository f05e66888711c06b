//! The command line's refusals of hostile requests (thread counts, reference and platoon files,
//! column selections): each refused with exit 2 and a message that says what and where, no
//! panic, and never a non-finite number printed as a result.

mod cli_common;

use cli_common::{cli, refused, run_cmd, BIN};
use std::path::PathBuf;
use std::process::Command;

/// A file `name` with `text` in this test process's temporary folder.
fn file(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("platoon-lab-refusals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p: PathBuf = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn threads_here() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[test]
fn thread_counts_past_the_machine_are_refused_by_calibrate_and_sweep() {
    let most = threads_here();
    let many = (most + 1).to_string();
    let limit = format!(
        "{} is more than the {most} this machine runs at once",
        most + 1
    );
    for args in [
        &[
            "calibrate",
            "--model",
            "idm",
            "--reference",
            "paper",
            "--free",
            "t",
            "--budget",
            "4",
        ][..],
        &["sweep", "--model", "idm", "--x", "t=1:2:2", "--seeds", "1"][..],
    ] {
        let mut a = args.to_vec();
        a.extend(["--threads", &many]);
        refused(&a, &["parameter `threads`", &limit, "give 1 to"]);
        let mut a = args.to_vec();
        a.extend(["--threads", "10000"]);
        refused(&a, &["parameter `threads`: 10000 is more than"]);
    }
}

/// Under an address-space limit too small for the threads' stacks, the pool cannot be built:
/// that is an error naming the threads, not a quiet run on one thread.
#[test]
fn a_pool_that_cannot_be_built_is_an_error() {
    let prlimit = Command::new("prlimit").arg("--version").output();
    assert!(
        prlimit.is_ok_and(|o| o.status.success()),
        "prlimit (util-linux) is needed for this test"
    );
    // Each thread asks for a 3 GB stack (RUST_MIN_STACK, which rayon's threads take) inside a
    // 4 GB address space: the second thread cannot be had.
    let mut cmd = Command::new("prlimit");
    cmd.arg("--as=4000000000")
        .arg(BIN)
        .env("RUST_MIN_STACK", "3000000000");
    let (code, _, stderr) = run_cmd(
        cmd,
        &[
            "sweep",
            "--model",
            "idm",
            "--x",
            "t=1:2:2",
            "--seeds",
            "1",
            "--threads",
            "0",
        ],
        None,
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let n = threads_here();
    // One core: no pool to build (the calling thread runs it), so nothing can fail.
    assert_eq!(code, if n > 1 { 2 } else { 0 }, "{stderr}");
    if n > 1 {
        assert!(
            stderr.contains(&format!(
                "parameter `threads`: could not start a pool of {n} threads"
            )),
            "{stderr}"
        );
    }
}

#[test]
fn reference_csvs_with_missing_extra_or_huge_fields_are_refused_at_line_and_column() {
    let cases = [
        (
            "car,std\n1,0.1\n2,\n3,0.3\n",
            "r.csv:3:3: an empty std is not a number",
        ),
        (
            "car,std\n1,0.1\n3\n4,0.3\n",
            "r.csv:3:2: 1 fields where the header (line 1) has 2",
        ),
        (
            "1,0.1\n2,0.2,zz\n3,0.3\n",
            "r.csv:2:7: 3 fields where the first row (line 1) has 2",
        ),
        (
            "car,std\n1,0.1\n2,1e308\n3,0.3\n",
            "r.csv:3:3: 1e308 is not a std of speed in m/s (finite, 0 to 100)",
        ),
        (
            "1,0.1\n",
            "r.csv: a field std curve of 1 cars; it needs 3 to 100000 cars",
        ),
        (
            "1,0.1\n2,0.2\n",
            "r.csv: a field std curve of 2 cars; it needs 3 to 100000 cars",
        ),
    ];
    for (text, want) in cases {
        let path = file("r.csv", text);
        refused(
            &[
                "calibrate",
                "--model",
                "idm",
                "--reference",
                &path,
                "--free",
                "t",
                "--budget",
                "4",
            ],
            &["reference", want],
        );
        refused(
            &[
                "sweep",
                "--model",
                "idm",
                "--x",
                "t=1:2:2",
                "--seeds",
                "1",
                "--reference",
                &path,
            ],
            &[want],
        );
    }
}

/// A platoon of a leader and one follower at 10 m/s with a 20 m gap, 0.1 s apart, with
/// `edit(row, fields)` applied to each row's fields (time, v_leader, v_follower, gap).
fn platoon(edit: impl Fn(usize, &mut Vec<String>)) -> String {
    let mut text = String::from("t,v_leader,v_follower,gap\n");
    for i in 0..200 {
        let mut f = vec![
            format!("{:.1}", i as f64 * 0.1),
            "10".into(),
            "10".into(),
            "20".into(),
        ];
        edit(i, &mut f);
        text += &(f.join(",") + "\n");
    }
    text
}

fn calibrate_platoon(path: &str, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "calibrate",
        "--model",
        "idm",
        "--platoon",
        path,
        "--time-col",
        "t",
        "--free",
        "t",
        "--budget",
        "4",
        "--seeds",
        "1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

#[test]
fn platoon_speeds_and_gaps_outside_their_physical_range_are_refused_at_file_line_column() {
    let cols = ["--speed-cols", "v_leader,v_follower", "--gap-cols", "gap"];
    // Row 50 (line 52) carries the bad value; the fields are 1-based.
    let cases: [(usize, &str, &str); 5] = [
        (
            2,
            "-50",
            "p.csv:52:3: speed -50 m/s of column 'v_follower' is outside -0.5 to 100 m/s",
        ),
        (
            1,
            "1e300",
            "p.csv:52:2: speed 1e300 m/s of column 'v_leader' is outside -0.5 to 100 m/s",
        ),
        (
            3,
            "-5",
            "p.csv:52:4: gap -5 m of column 'gap' is not between 0 and 1000 m",
        ),
        (
            3,
            "0",
            "p.csv:52:4: gap 0 m of column 'gap' is not between 0 and 1000 m",
        ),
        (
            3,
            "1e300",
            "p.csv:52:4: gap 1e300 m of column 'gap' is not between 0 and 1000 m",
        ),
    ];
    for (field, value, want) in cases {
        let path = file(
            "p.csv",
            &platoon(|i, f| {
                if i == 50 {
                    f[field] = value.into()
                }
            }),
        );
        let a = calibrate_platoon(&path, &cols);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        refused(&a, &["fit_window", want, "inside the window 0:19.9 s"]);
    }
    // Jitter at standstill is within the tolerance; outside the window nothing is checked.
    let path = file(
        "p.csv",
        &platoon(|i, f| {
            if i == 50 {
                f[2] = "-0.4".into()
            }
        }),
    );
    let a = calibrate_platoon(&path, &cols);
    let (code, _, stderr) = cli(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{stderr}");
    let path = file(
        "p.csv",
        &platoon(|i, f| {
            if i == 150 {
                f[3] = "-5".into()
            }
        }),
    );
    let mut a = calibrate_platoon(&path, &cols);
    a.extend(["--fit-window".into(), "0:10".into()]);
    let (code, _, stderr) = cli(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn positions_in_the_wrong_order_are_refused_naming_both_columns() {
    let mut text = String::from("t,v_leader,v_follower,x_leader,x_follower\n");
    for i in 0..100 {
        let t = i as f64 * 0.1;
        // The follower's position is ahead of the leader's: the columns are swapped.
        text += &format!("{t:.1},10,10,{},{}\n", 10.0 * t, 10.0 * t + 20.0);
    }
    let path = file("x.csv", &text);
    let a = calibrate_platoon(
        &path,
        &[
            "--speed-cols",
            "v_leader,v_follower",
            "--position-cols",
            "x_leader,x_follower",
        ],
    );
    refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["x.csv:2:5: gap -20 m between positions 'x_leader' and 'x_follower'"],
    );
}

#[test]
fn a_column_picked_twice_or_as_two_roles_is_refused_naming_it() {
    let path = file("c.csv", &platoon(|_, _| {}));
    let cases: [(&[&str], &str); 4] = [
        (
            &["--speed-cols", "v_leader,v_leader", "--gap-cols", "gap"],
            "column 'v_leader' (field 2) is picked as speed 1 and again as speed 2",
        ),
        (
            &["--speed-cols", "t,v_follower", "--gap-cols", "gap"],
            "column 't' (field 1) is picked as time and again as speed 1",
        ),
        (
            &[
                "--speed-cols",
                "v_leader,v_follower",
                "--gap-cols",
                "v_follower",
            ],
            "column 'v_follower' (field 3) is picked as speed 2 and again as gap",
        ),
        (
            &[
                "--speed-cols",
                "v_leader,v_follower",
                "--gap-cols",
                "gap",
                "--position-cols",
                "gap",
            ],
            "gap columns (--gap-cols) and position columns (--position-cols) both given",
        ),
    ];
    for (extra, want) in cases {
        let a = calibrate_platoon(&path, extra);
        refused(&a.iter().map(String::as_str).collect::<Vec<_>>(), &[want]);
    }
    // A header naming one column three times: which `v` is which car?
    let mut text = String::from("t,v,v,v\n");
    for i in 0..50 {
        text += &format!("{:.1},10,10,10\n", i as f64 * 0.1);
    }
    let path = file("v.csv", &text);
    refused(
        &["platoon", &path, "--time-col", "t", "--speed-cols", "v"],
        &["the header has 3 columns named 'v' (fields 2, 3, 4)"],
    );
}

#[test]
fn one_file_given_twice_is_not_two_cars() {
    let mut text = String::from("t,v\n");
    for i in 0..50 {
        text += &format!("{:.1},{}\n", i as f64 * 0.1, 10.0 + (i % 3) as f64);
    }
    let a = file("car_a.csv", &text);
    let b = file("car_b.csv", &text);
    refused(
        &["platoon", &a, &a, &a],
        &["car_a.csv has the same contents as car_a.csv (file 1 of 3)"],
    );
    refused(
        &["platoon", &a, &b],
        &["car_b.csv has the same contents as car_a.csv (file 1 of 2)"],
    );
}

#[test]
fn bounds_are_printed_readably_and_subnormal_ones_refused() {
    let e = refused(
        &[
            "calibrate",
            "--model",
            "idm",
            "--reference",
            "paper",
            "--free",
            "t=1e308:1e309",
        ],
        &["parameter `t`: lower bound 1e308 s is outside the allowed range 0 to 10 s"],
    );
    assert!(!e.contains("00000000000000000000"), "{e}");
    let e = refused(
        &[
            "calibrate",
            "--model",
            "idm",
            "--reference",
            "paper",
            "--free",
            "t=1e300:2e300",
        ],
        &["lower bound 1e300 s is outside"],
    );
    assert!(e.len() < 200, "{e}");
    refused(
        &[
            "calibrate",
            "--model",
            "idm",
            "--reference",
            "paper",
            "--free",
            "t=1e-320:2e-320",
        ],
        &["parameter `t`: lower bound 1e-320 s is a subnormal number"],
    );
}

/// A lowered limit does not give the default's reason ("… after 5000 evaluations will not").
#[test]
fn a_limit_set_by_the_user_says_so_instead_of_the_default_s_reason() {
    let e = refused(
        &[
            "calibrate", "--model", "idm", "--reference", "paper", "--free", "t", "--budget", "5",
            "--limit", "evaluations=3",
        ],
        &["5 evaluations is more than the limit of 3 evaluations (lowered from the default of 5000)"],
    );
    assert!(!e.contains("will not"), "{e}");
}

#[test]
fn windows_past_the_record_or_given_empty_are_refused_alike_by_platoon_and_calibrate() {
    let path = file("w.csv", &platoon(|_, _| {}));
    let whole = "must lie inside the record 0:19.9 s with start before end";
    refused(
        &[
            "platoon",
            &path,
            "--time-col",
            "t",
            "--speed-cols",
            "v_leader,v_follower",
            "--window",
            "0:1e6",
        ],
        &["window: 0:1000000 s", whole],
    );
    let cols = ["--speed-cols", "v_leader,v_follower", "--gap-cols", "gap"];
    let mut a = calibrate_platoon(&path, &cols);
    a.extend(["--fit-window".into(), "0:1e6".into()]);
    refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["`fit_window`: 0:1000000 s", whole],
    );
    refused(
        &[
            "platoon",
            &path,
            "--time-col",
            "t",
            "--speed-cols",
            "v_leader",
            "--window",
            "",
        ],
        &["--window", "is empty: give A:B in seconds"],
    );
    let mut a = calibrate_platoon(&path, &cols);
    a.extend(["--check-window".into(), " ".into()]);
    refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["--check-window", "is empty"],
    );
}

#[test]
fn a_check_window_that_overlaps_the_fit_window_is_not_held_out() {
    let path = file("o.csv", &platoon(|_, _| {}));
    let cols = ["--speed-cols", "v_leader,v_follower", "--gap-cols", "gap"];
    for (fit, check, want) in [
        (
            Some("0:10"),
            "0:10",
            "`check_window`: 0:10 s overlaps the fit window 0:10 s:",
        ),
        (
            Some("0:10"),
            "9:15",
            "`check_window`: 9:15 s overlaps the fit window 0:10 s:",
        ),
        (
            None,
            "10:19",
            "overlaps the fit window 0:19.9 s (the whole record, as none was given)",
        ),
    ] {
        let mut a = calibrate_platoon(&path, &cols);
        if let Some(f) = fit {
            a.extend(["--fit-window".into(), f.into()]);
        }
        a.extend(["--check-window".into(), check.into()]);
        refused(&a.iter().map(String::as_str).collect::<Vec<_>>(), &[want]);
    }
    let mut a = calibrate_platoon(&path, &cols);
    a.extend(["--fit-window", "0:10", "--check-window", "10:19"].map(String::from));
    let (code, _, stderr) = cli(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{stderr}");
}

/// The re-check's fresh seeds follow the fit's: a first seed near 2^64 would wrap them to 0, 1, ….
#[test]
fn seeds_that_would_wrap_past_2_to_the_64_are_refused() {
    let max = u64::MAX.to_string();
    refused(
        &[
            "calibrate", "--model", "2d-idm", "--reference", "paper", "--free", "p", "--seed", &max,
            "--seeds", "1",
        ],
        &["parameter `seed`: 18446744073709551615 with 1 fit seeds and 20 fresh seeds of the re-check would pass the largest seed", "may be at most 18446744073709551595"],
    );
    refused(
        &[
            "sweep", "--model", "idm", "--x", "t=1:2:2", "--seeds", "2", "--seed", &max,
        ],
        &[
            "parameter `seed`",
            "the first seed may be at most 18446744073709551614",
        ],
    );
}
