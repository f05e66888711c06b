//! The command line's `field` (Edie's speed field of a simulated run or an NGSIM lane), run as a
//! user runs it: the JSON is the core's, the CSV and SVG hold the same cells, every bad flag
//! is refused by name.

mod cli_common;
use cli_common::{cli, json, refused};
use platoon_lab::analysis::field::FieldRequest;
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::Scenario;
use serde_json::Value;

const RUN: [&str; 8] = [
    "--model",
    "2d-idm",
    "--n",
    "20",
    "--duration",
    "300",
    "--seed",
    "3",
];

fn field(extra: &[&str]) -> Value {
    let mut args = vec!["field"];
    args.extend_from_slice(&RUN);
    args.extend_from_slice(extra);
    args.push("--json");
    json(&args)
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("platoon-lab-field-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn the_json_is_the_core_s_field_indexed_time_cell_then_space_cell() {
    let v = field(&["--cell", "10:100", "--window", "20:290"]);
    let nt = v["t_edges"].as_array().unwrap().len() - 1;
    let nx = v["x_edges"].as_array().unwrap().len() - 1;
    assert_eq!(nt, 27);
    assert_eq!(
        (v["t_edges"][0].as_f64(), v["t_edges"][27].as_f64()),
        (Some(20.0), Some(290.0))
    );
    for q in ["speed", "flow", "density"] {
        let rows = v[q].as_array().unwrap();
        assert_eq!(rows.len(), nt, "{q}");
        assert!(
            rows.iter().all(|r| r.as_array().unwrap().len() == nx),
            "{q}"
        );
    }
    assert!(v["speed"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap())
        .any(Value::is_null));
    assert_eq!(v["units"]["speed"], "m/s");
    assert_eq!(v["units"]["flow"], "veh/s");
    assert_eq!(v["units"]["density"], "veh/m");
    assert_eq!(
        v["units"]["display"]["flow"],
        serde_json::json!(["veh/h", 3600.0])
    );
    assert_eq!(
        v["units"]["display"]["density"],
        serde_json::json!(["veh/km", 1000.0])
    );
    assert_eq!(v["source"]["kind"], "simulated");
    assert_eq!(v["source"]["interval"], 0.1);
    // Every number is the core's, bit for bit.
    let core = platoon_lab::field::simulated_field(
        &ModelSpec::preset("2d-idm").unwrap(),
        &Scenario {
            n_vehicles: 20,
            duration: 300.0,
            window: (20.0, 290.0),
            trajectory_interval: 0.0,
            ..Scenario::default()
        },
        3,
        None,
        &FieldRequest {
            cell: Some((10.0, 100.0)),
            window: Some((20.0, 290.0)),
            space: None,
        },
    )
    .unwrap();
    assert_eq!(v, serde_json::to_value(&core).unwrap());
}

#[test]
fn the_csv_has_one_row_per_cell_and_the_svg_its_colour_bar() {
    let (csv, svg) = (temp("cells.csv"), temp("speed.svg"));
    let v = field(&[
        "--cell",
        "20:250",
        "--out",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--quantity",
        "flow",
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t_start,t_end,x_start,x_end,speed,flow,density");
    let (nt, nx) = (
        v["t_edges"].as_array().unwrap().len() - 1,
        v["x_edges"].as_array().unwrap().len() - 1,
    );
    assert_eq!(lines.len(), 1 + nt * nx);
    for (k, line) in lines[1..].iter().enumerate() {
        let (i, j) = (k / nx, k % nx);
        let cols: Vec<&str> = line.split(',').collect();
        assert_eq!(
            cols[0].parse::<f64>().unwrap(),
            v["t_edges"][i].as_f64().unwrap()
        );
        assert_eq!(
            cols[3].parse::<f64>().unwrap(),
            v["x_edges"][j + 1].as_f64().unwrap()
        );
        for (c, q) in [(4, "speed"), (5, "flow"), (6, "density")] {
            match v[q][i][j].as_f64() {
                Some(x) => assert_eq!(cols[c].parse::<f64>().unwrap(), x, "{line}"),
                None => assert_eq!(cols[c], "", "{line}"),
            }
        }
    }
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100]);
    for words in ["flow (veh/h)", "time (s)", "position (km)", "2d-idm seed 3"] {
        assert!(svg.contains(words), "no {words} in the SVG");
    }
}

#[test]
fn every_bad_flag_is_refused_by_name() {
    let with = |extra: &[&str]| {
        let mut a = vec!["field"];
        a.extend_from_slice(&RUN);
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let cases: [(&[&str], &[&str]); 11] = [
        (&["--cell", "0:100"], &["--cell", "finite numbers above 0"]),
        (&["--cell", "10:-5"], &["--cell", "DX is -5 m"]),
        (&["--cell", "10"], &["--cell 10", "expected 2 numbers"]),
        (
            &["--cell", "0.01:0.1"],
            &[
                "--cell",
                "limit of 1000000 speed-field cells",
                "--limit field-cells=N",
            ],
        ),
        (
            &["--window", "200:100"],
            &["--window", "the start before the end"],
        ),
        (
            &["--window", "0:900"],
            &["--window", "inside the run 0:300 s"],
        ),
        (
            &["--space", "1e7:2e7"],
            &["--space", "every cell would be empty"],
        ),
        (
            &["--interval", "0.15"],
            &["--interval", "not a multiple of the model's step"],
        ),
        (
            &["--quantity", "pressure"],
            &["--quantity", "speed, flow or density"],
        ),
        (
            &["--vl-kmh", "500"],
            &["--vl-kmh", "outside the allowed range"],
        ),
        (
            &["--ngsim", "x.txt"],
            &["give --model M", "or --ngsim FILE"],
        ),
    ];
    for (extra, words) in cases {
        let args = with(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, words);
    }
    refused(&["field", "--json"], &["give --model M"]);
    // The limit can be raised as every limit is.
    let (code, _, stderr) = cli(&[
        "field",
        "--model",
        "idm",
        "--n",
        "5",
        "--duration",
        "10",
        "--cell",
        "0.01:1",
        "--limit",
        "field-cells=2e6",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn an_ngsim_lane_gives_its_field_and_bad_lanes_and_periods_are_refused() {
    let file = temp("sample.txt");
    let path = file.to_str().unwrap();
    let (code, _, stderr) = cli(&["export-ngsim", "--out", path, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&[
        "field", "--ngsim", path, "--lane", "1", "--cell", "10:50", "--json",
    ]);
    assert_eq!(v["source"]["kind"], "ngsim");
    assert_eq!(v["source"]["lane"], 1);
    assert_eq!(v["source"]["period"], 1);
    assert!(
        v["source"]["paths"].as_u64().unwrap() >= 90,
        "{}",
        v["source"]
    );
    assert_eq!(v["cell"], serde_json::json!([10.0, 50.0]));
    // The section is 640 m: every occupied cell's speed is a car's, 0 to 25 m/s.
    let speeds: Vec<f64> = v["speed"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().filter_map(Value::as_f64))
        .collect();
    assert!(speeds.len() > 100 && speeds.iter().all(|s| (0.0..25.0).contains(s)));
    refused(
        &["field", "--ngsim", path, "--lane", "9"],
        &["no row on lane 9"],
    );
    refused(
        &["field", "--ngsim", path, "--period", "2"],
        &["--period: 2: the location has periods 1 to 1"],
    );
    refused(
        &["field", "--ngsim", path, "--location", "i-80"],
        &["no location `i-80`"],
    );
    // A real portal file: Peachtree's lane 1 (its rows are sparse, yet some are 0.1 s apart).
    let peach = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ngsim-portal-peachtree-sample.csv"
    );
    let v = json(&[
        "field",
        "--ngsim",
        peach,
        "--location",
        "peachtree",
        "--lane",
        "1",
        "--json",
    ]);
    assert_eq!(v["source"]["location"], "peachtree");
    assert!(v["occupied"].as_u64().unwrap() > 0);
}

/// `help field` lists each option with its text (as tests/cli_output.rs checks the others).
#[test]
fn every_flag_of_field_has_help() {
    let (code, out, err) = cli(&["help", "field"]);
    assert_eq!(code, 0, "{err}");
    let flags: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with('-'))
        .collect();
    for flag in [
        "--model", "--ngsim", "--lane", "--cell", "--window", "--space", "--out", "--svg",
    ] {
        assert!(flags.iter().any(|l| l.contains(flag)), "{flag}: {out}");
    }
    for l in flags {
        let parts: Vec<&str> = l
            .trim()
            .split("  ")
            .filter(|p| !p.trim().is_empty())
            .collect();
        assert!(parts.len() >= 2, "`{l}` has no help text");
    }
    // The text names the grid and the two stages' times.
    let (code, text, err) = cli(&["field", "--model", "idm", "--n", "5", "--duration", "100"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("grid 0:100 s × ") && text.contains("; run ") && text.contains(" s, field "),
        "{text}"
    );
}
