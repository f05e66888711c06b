//! A panel's saved calibration and map: the page's own shapes reopen exactly; a tampered one
//! is refused by its JSON path and rule before anything is shown.

use super::super::{parse, LabState};
use crate::budget::Limits;

/// A std-curve result as www/calib.js saves it (Save JSON: history and traces included).
const RESULT: &str = r#"{"model":"idm","request":{"spec":{"model":"idm","params":{}},
 "free":[{"name":"t","lo":0.5,"hi":2},{"name":"a_max","lo":0.5,"hi":2}],
 "objective":{"kind":"std-curve","reference":"paper","metric":"rmse","from_car":1,"seeds":2,"seed":1,
  "scenario":{"n_vehicles":10,"duration":300,"window":[100,300],"trajectory_interval":0,"trace_cars":[]}},
 "budget":20,"seed":7,"recheck_seeds":3},
 "space":[{"name":"t","unit":"s","lo":0.5,"hi":2},{"name":"a_max","unit":"m/s²","lo":0.5,"hi":2}],
 "history":[{"evaluations":10,"best":0.4,"generation_min":0.4,"generation_max":0.9,"phase":"global"},
  {"evaluations":20,"best":0.3,"generation_min":0.3,"generation_max":null,"phase":"polish"}],
 "traces":{"evaluations":[10,20],"values":[[1.2,1.1],[1.0,1.1]]},
 "best":{"params":[["t",1.1],["a_max",1.1]],"value":0.3},"bestScore":{"rmse":0.3,"rmspe":0.1},"bestFit":null,
 "report":null,"recheck":{"seeds":3,"first_seed":3,"rmse":0.5,"rmse_ci95":[0.4,0.7],"rmspe":0.2,"rmse_per_seed":{"mean":0.6,"sd":0.1},"interval":{"kind":"percentile bootstrap","resamples":2000,"seed":1,"level":0.95},"collisions":0},
 "evaluations":20,"budget":20,"seconds":1.5,"status":"done"}"#;

/// A 3 × 2 map as www/calib-map.js saves it.
const MAP: &str = r#"{"model":"idm","request":{"spec":{"model":"idm","params":{}},
 "x":{"name":"t","lo":1,"hi":2,"n":3},"y":{"name":"a_max","lo":0.5,"hi":1.5,"n":2},"seeds":2,"seed":1,"reference":"paper",
 "scenario":{"n_vehicles":10,"duration":300,"window":[100,300],"trajectory_interval":0,"trace_cars":[]}},
 "x":{"name":"t","values":[1,1.5,2]},"y":{"name":"a_max","values":[0.5,1.5]},"done":2,"seconds":0.5,"status":"cancelled",
 "cells":[{"x":1,"y":0.5,"rmse":0.5,"rmspe":0.1,"rmse_sd":0.01,"q":null,"verdict":null,"collisions":0},
  {"x":1.5,"y":0.5,"rmse":null,"rmspe":null,"rmse_sd":null,"q":-0.2,"verdict":"concave","collisions":1},null,null,null,null]}"#;

fn lab(result: &str, map: &str) -> String {
    format!(
        r#"{{"panels":[{{"spec":{{"model":"idm","params":{{}}}},"calib":{{"result":{result},"map":{map}}}}}]}}"#
    )
}

fn open(text: &str) -> Result<LabState, (String, String)> {
    parse(text, &Limits::default()).map_err(|e| (e.field, e.message))
}

/// `text` with the first `from` replaced by `to` (which must be there).
fn tamper(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

#[test]
fn the_pages_saved_result_and_map_reopen_exactly() {
    let s = open(&lab(RESULT, MAP)).unwrap();
    let c = s.panels[0].calib.as_ref().unwrap();
    let r = c.result.as_ref().unwrap();
    assert_eq!(r.request.free[1].hi, Some(2.0));
    assert_eq!(r.request.budget, 20);
    assert_eq!(r.best.params[1], ("a_max".to_string(), 1.1));
    let m = c.map.as_ref().unwrap();
    assert_eq!(m.y.as_ref().unwrap().values, vec![0.5, 1.5]);
    // Saved again, it reads back the same.
    let again = serde_json::to_string(&s).unwrap();
    assert_eq!(open(&again).unwrap(), s);
    // A link's summary (no history, traces or cells) reopens too.
    let mut v: serde_json::Value = serde_json::from_str(&lab(RESULT, MAP)).unwrap();
    let c = &mut v["panels"][0]["calib"];
    for key in ["history", "traces"] {
        c["result"].as_object_mut().unwrap().remove(key);
    }
    c["map"].as_object_mut().unwrap().remove("cells");
    let lean = v.to_string();
    let s = open(&lean).unwrap();
    let c = s.panels[0].calib.as_ref().unwrap();
    assert!(c.result.as_ref().unwrap().history.is_none());
    assert!(c.map.as_ref().unwrap().cells.is_none());
}

#[test]
fn a_tampered_result_is_refused_by_its_path_and_rule() {
    let bad = |from: &str, to: &str| open(&lab(&tamper(RESULT, from, to), MAP)).expect_err(to);
    let no_request = {
        let start = RESULT.find(r#""request""#).unwrap();
        let end = RESULT.find(r#" "space""#).unwrap();
        format!("{}{}", &RESULT[..start], &RESULT[end..])
    };
    let (f, m) = open(&lab(&no_request, MAP)).unwrap_err();
    assert_eq!(f, "panels[0].calib.result");
    assert!(m.contains("missing field `request`"), "{m}");
    let (f, m) = bad(r#""params":[["t",1.1],["a_max",1.1]]"#, r#""params":"zz""#);
    assert_eq!(f, "panels[0].calib.result.best.params");
    assert!(m.contains("invalid type"), "{m}");
    let (f, _) = bad(r#""budget":20,"seconds""#, r#""budget":"x","seconds""#);
    assert_eq!(f, "panels[0].calib.result.budget");
    let (f, m) = bad(r#""budget":20,"seconds""#, r#""budget":-5,"seconds""#);
    assert_eq!(f, "panels[0].calib.result.budget");
    assert!(
        m.contains("-5 is not allowed") && m.contains("1 to 5000"),
        "{m}"
    );
    let (f, m) = bad(r#""seconds":1.5"#, r#""seconds":-1e308"#);
    assert_eq!(f, "panels[0].calib.result.seconds");
    assert!(m.contains("0 to"), "{m}");
    let (f, m) = bad(
        r#""evaluations":20,"budget""#,
        r#""evaluations":-5,"budget""#,
    );
    assert_eq!(f, "panels[0].calib.result.evaluations");
    assert!(m.contains("0 to 20"), "{m}");
    let (f, _) = bad(
        r#""evaluations":20,"budget""#,
        r#""evaluations":21,"budget""#,
    );
    assert_eq!(f, "panels[0].calib.result.evaluations");
    let (f, m) = bad(r#""status":"done""#, r#""status":"running""#);
    assert_eq!(f, "panels[0].calib.result.status");
    assert!(m.contains("running") && m.contains("done"), "{m}");
    let (f, _) = bad(r#""model":"idm","request""#, r#""model":"ovm","request""#);
    assert_eq!(f, "panels[0].calib.result.model");
    // The request is checked as a new one: a bound outside the parameter's range, a budget
    // past the limit.
    let (f, m) = bad(
        r#""lo":0.5,"hi":2},{"name":"a_max""#,
        r#""lo":-5,"hi":2},{"name":"a_max""#,
    );
    assert!(f.starts_with("panels[0].calib.result.request"), "{f}: {m}");
    let (f, m) = bad(r#""budget":20,"seed":7"#, r#""budget":100000,"seed":7"#);
    assert_eq!(f, "panels[0].calib.result.request.budget", "{m}");
    assert!(m.contains("limit of 5000"), "{m}");
    let (f, _) = bad(r#"{"name":"a_max","unit""#, r#"{"name":"a","unit""#);
    assert_eq!(f, "panels[0].calib.result.space[1].name");
    let (f, _) = bad(r#"["a_max",1.1]"#, r#"["a",1]"#);
    assert_eq!(f, "panels[0].calib.result.best.params[1]");
    let (f, _) = bad(r#"[[1.2,1.1],[1.0,1.1]]"#, r#"[[1.2,1.1],[1.0]]"#);
    assert_eq!(f, "panels[0].calib.result.traces.values[1]");
    // The re-check: its resamples bounded, an unknown field named.
    let (f, m) = bad(r#""resamples":2000"#, r#""resamples":5"#);
    assert_eq!(
        f, "panels[0].calib.result.recheck.interval.resamples",
        "{m}"
    );
    let (f, m) = bad(
        r#""rmspe":0.2,"rmse_per_seed""#,
        r#""rmspe":0.2,"zz":1,"rmse_per_seed""#,
    );
    assert_eq!(f, "panels[0].calib.result.recheck.zz", "{m}");
    assert!(m.contains("zz"), "{m}");
}

#[test]
fn an_older_labs_recheck_reads_with_its_old_names() {
    let old = tamper(
        RESULT,
        r#""rmse":0.5,"rmse_ci95":[0.4,0.7],"rmspe":0.2,"rmse_per_seed":{"mean":0.6,"sd":0.1},"interval":{"kind":"percentile bootstrap","resamples":2000,"seed":1,"level":0.95},"#,
        r#""rmse_mean":0.5,"rmse_sd":0.1,"#,
    );
    let s = open(&lab(&old, MAP)).unwrap();
    let rc = s.panels[0].calib.as_ref().unwrap().result.as_ref().unwrap();
    let rc = rc.recheck.as_ref().unwrap();
    assert_eq!(
        (rc.rmse, rc.rmse_sd, rc.rmse_ci95),
        (Some(0.5), Some(0.1), None)
    );
}

#[test]
fn a_tampered_map_is_refused_on_opening() {
    let bad = |from: &str, to: &str| open(&lab(RESULT, &tamper(MAP, from, to))).expect_err(to);
    // 10^4 × 10^4 cells: past the cells limit when opened, not when drawn.
    let (f, m) = bad(
        r#""lo":1,"hi":2,"n":3},"y":{"name":"a_max","lo":0.5,"hi":1.5,"n":2}"#,
        r#""lo":1,"hi":2,"n":1000},"y":{"name":"a_max","lo":0.5,"hi":1.5,"n":1000}"#,
    );
    assert_eq!(f, "panels[0].calib.map.request.cells", "{m}");
    assert!(m.contains("limit of 10000"), "{m}");
    let (f, _) = bad(r#""done":2"#, r#""done":-5"#);
    assert_eq!(f, "panels[0].calib.map.done");
    let (f, m) = bad(r#""done":2"#, r#""done":3"#);
    assert_eq!(f, "panels[0].calib.map.done");
    assert!(m.contains("hold 2"), "{m}");
    let (f, _) = bad(r#""status":"cancelled""#, r#""status":"running""#);
    assert_eq!(f, "panels[0].calib.map.status");
    let (f, m) = bad(r#",null,null,null,null]"#, r#",null]"#);
    assert_eq!(f, "panels[0].calib.map.cells");
    assert!(m.contains("3 × 2 = 6"), "{m}");
    let (f, _) = bad(r#""values":[1,1.5,2]"#, r#""values":[1,2]"#);
    assert_eq!(f, "panels[0].calib.map.x");
    let (f, _) = bad(r#""lo":1,"hi":2,"n":3"#, r#""lo":1,"hi":-2,"n":3"#);
    assert_eq!(f, "panels[0].calib.map.request.x");
}
