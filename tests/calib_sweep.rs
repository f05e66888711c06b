//! Parameter maps: a sweep's cell equals a standalone run (library and the CLI's `sweep` against
//! its `std`), bit for bit, for any thread count.

mod calib_common;
mod cli_common;

use calib_common::*;
use cli_common::json;
use platoon_lab::analysis;
use platoon_lab::calib::{Axis, Reference, Sweep, SweepRequest};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, Threads};

#[test]
fn sweep_cells_equal_standalone_runs_for_any_thread_count() {
    let req = SweepRequest {
        spec: ModelSpec::preset("2d-idm").unwrap(),
        x: Axis::parse("t1=0.3:0.9:3").unwrap(),
        y: Some(Axis::parse("p=0.01:0.03:2").unwrap()),
        seeds: 3,
        seed: 4,
        reference: Reference::Paper,
        scenario: small(),
    };
    let sweep = Sweep::new(req).unwrap();
    assert_eq!(sweep.cells(), 6);
    let all = sweep.run(Threads::ONE).unwrap();
    assert_eq!(sweep.run(Threads::new(2).unwrap()).unwrap(), all);
    let reference = analysis::paper_reference(20);
    for (i, cell) in all.cells.iter().enumerate() {
        assert_eq!(&sweep.run_cell(i, Threads::ONE).unwrap(), cell);
        let mut spec = ModelSpec::preset("2d-idm").unwrap();
        spec.set("t1", cell.x).unwrap();
        spec.set("p", cell.y.unwrap()).unwrap();
        let e = sim::run_ensemble(&spec, &small(), &sim::seeds(4, 3)).unwrap();
        assert_eq!(cell.mean, e.mean);
        assert_eq!(cell.rmse, analysis::rmse(&e.mean, &reference).unwrap());
        assert_eq!(cell.collisions, e.runs.total_collisions());
    }
    // x runs fastest.
    let xs = Axis::parse("t1=0.3:0.9:3").unwrap().values();
    assert_eq!((all.cells[1].x, all.cells[1].y), (xs[1], Some(0.01)));
    assert_eq!(all.cells[3].y, Some(0.03));
}

#[test]
fn cli_sweep_cell_is_the_std_command_bit_for_bit_and_threads_do_not_matter() {
    let args = [
        "sweep",
        "--model",
        "2d-idm",
        "--x",
        "p=0.01:0.03:3",
        "--seeds",
        "2",
        "--seed",
        "3",
        "--json",
    ];
    let one = json(&[&args[..], &["--threads", "1"]].concat());
    let two = json(&[&args[..], &["--threads", "2"]].concat());
    assert_eq!(one["cells"], two["cells"]);
    assert_eq!(one["x"]["name"], "p");
    let cells = one["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 3);
    for key in [
        "x",
        "y",
        "rmse",
        "rmspe",
        "rmse_sd",
        "q",
        "verdict",
        "collisions",
    ] {
        assert!(cells[0].get(key).is_some(), "cell field {key}");
    }
    let reference = analysis::paper_reference(95);
    for c in cells {
        // The value as printed, given to `std`.
        let p = c["x"].to_string();
        let s = json(&[
            "std",
            "--model",
            "2d-idm",
            "--set",
            &format!("p={p}"),
            "--seeds",
            "2",
            "--seed",
            "3",
            "--json",
        ]);
        let mean: Vec<f64> = s["mean"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let rmse = analysis::rmse(&mean, &reference).unwrap();
        assert_eq!(c["rmse"].as_f64().unwrap(), rmse, "cell p = {p}");
    }
}
