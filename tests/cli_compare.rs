//! `platoon-lab compare`: the flags build the core's request (the JSON equals the library's
//! report on the same request), and every bad flag is refused by name with nothing printed.

mod cli_common;

use cli_common::{cli, json, refused};
use platoon_lab::calib::{CompareRequest, CompareRun, Comparison};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{Scenario, Threads};

const SHORT: [&str; 4] = ["--n", "12", "--duration", "400"];

fn args<'a>(runs: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["compare"];
    for r in runs {
        a.extend(["--run", r]);
    }
    a.extend(SHORT);
    if !more.contains(&"--seeds") {
        a.extend(["--seeds", "6"]);
    }
    a.extend(more);
    a
}

#[test]
fn the_json_is_the_librarys_report_on_the_same_request() {
    let v = json(&args(
        &["idm", "idm:t=1.2,a_max=1.1", "2d-idm"],
        &["--first-seed", "5", "--json"],
    ));
    let spec = |m: &str, set: &[(&str, f64)]| {
        let mut s = ModelSpec::preset(m).unwrap();
        for (n, x) in set {
            s.set(n, *x).unwrap();
        }
        s
    };
    let runs = vec![
        CompareRun {
            label: "idm".into(),
            spec: spec("idm", &[]),
        },
        CompareRun {
            label: "idm:t=1.2,a_max=1.1".into(),
            spec: spec("idm", &[("t", 1.2), ("a_max", 1.1)]),
        },
        CompareRun {
            label: "2d-idm".into(),
            spec: spec("2d-idm", &[]),
        },
    ];
    let request = CompareRequest {
        runs,
        seeds: 6,
        seed: 5,
        scenario: Scenario {
            n_vehicles: 12,
            duration: 400.0,
            window: (80.0, 400.0),
            trajectory_interval: 0.0,
            ..Scenario::default()
        },
        ..CompareRequest::default()
    };
    let report = Comparison::new(request).unwrap().run(Threads::ONE).unwrap();
    let mut expected = serde_json::to_value(&report).unwrap();
    expected["seconds"] = v["seconds"].clone();
    assert_eq!(v, expected);
    assert_eq!(v["seeds"], serde_json::json!({"first": 5, "count": 6}));
    assert_eq!(v["runs"][1]["params"]["t"], 1.2);
    assert_eq!(v["pairs"].as_array().unwrap().len(), 3);
}

#[test]
fn the_text_names_every_run_and_every_pairs_verdict() {
    let (code, out, err) = cli(&args(&["idm", "idm"], &[]));
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("on seeds 1..=6 (6 common seeds) against paper"),
        "{out}"
    );
    assert!(
        out.contains("idm vs idm: +0.0000 m/s [+0.0000, +0.0000], tie"),
        "{out}"
    );
}

#[test]
fn bad_flags_are_refused_by_name() {
    refused(&args(&["idm"], &[]), &["--run", "at least two"]);
    refused(&args(&["idm", "nosuch"], &[]), &["--run nosuch", "nosuch"]);
    refused(&args(&["idm", "idm:zz=1"], &[]), &["--run idm:zz=1", "zz"]);
    refused(
        &args(&["idm", "idm:t=x"], &[]),
        &["--run idm:t=x", "not a number"],
    );
    refused(
        &args(&["idm", "idm:t"], &[]),
        &["--run idm:t", "NAME=VALUE"],
    );
    refused(&args(&["idm", "idm:b=-1"], &[]), &["--run idm:b=-1", "b"]);
    refused(
        &args(&["idm", "ovm"], &["--seeds", "1"]),
        &["--seeds", "at least 2"],
    );
    refused(
        &args(&["idm", "ovm"], &["--resamples", "3"]),
        &["--resamples", "100"],
    );
    refused(
        &args(&["idm", "ovm"], &["--from-car", "4"]),
        &["--from-car"],
    );
    refused(
        &args(&["idm", "ovm"], &["--set", "t=1"]),
        &["--set", "--run MODEL:NAME=VALUE"],
    );
    refused(
        &args(&["idm", "ovm"], &["--reference", "/nonexistent/ref.csv"]),
        &["ref.csv"],
    );
    // A reference of two cars cannot score a growth; one of three scores cars 1..=3.
    let dir = std::env::temp_dir().join(format!("cli-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (two, three) = (dir.join("two.csv"), dir.join("three.csv"));
    std::fs::write(&two, "car,std\n1,0.1\n2,0.2\n").unwrap();
    std::fs::write(&three, "car,std\n1,0.1\n2,0.2\n3,0.3\n").unwrap();
    let path = two.to_str().unwrap();
    refused(
        &args(&["idm", "ovm"], &["--reference", path]),
        &["--reference", "two.csv"],
    );
    let path = three.to_str().unwrap();
    let v = json(&args(&["idm", "ovm"], &["--reference", path, "--json"]));
    assert_eq!(
        (v["from_car"].as_u64(), v["to_car"].as_u64()),
        (Some(1), Some(3))
    );
    assert_eq!(v["reference"], "curve (3 cars)");
    let _ = std::fs::remove_dir_all(&dir);
}
