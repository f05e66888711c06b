//! The saved-state reader against the page's own states and a corpus of hostile ones: each is
//! refused with the JSON path of the bad field and a message with its value and the limit.

use super::*;
use crate::calib::reference::ReferenceCurve;

fn caps() -> Limits {
    Limits::default()
}

/// The refusal of `text`: (field, message).
fn refused(text: &str) -> (String, String) {
    let e = parse(text, &caps()).expect_err(text.get(..200).unwrap_or(text));
    (e.field, e.message)
}

#[test]
fn a_saved_state_round_trips_exactly() {
    let mut spec = ModelSpec::preset("sdam").unwrap();
    spec.set("sigma", 0.5).unwrap();
    let state = LabState {
        version: 1,
        shared_axes: false,
        reference: Some(FieldReference {
            label: "i-80 <b>".into(),
            std: vec![0.0, 0.4, 0.9],
            curve: Some(ReferenceCurve {
                a: -10.4,
                x0: 94.29,
                y0: 10.56,
            }),
        }),
        panels: vec![PanelState {
            spec,
            scenario: Scenario {
                n_vehicles: 40,
                window: (200.0, 600.0),
                duration: 600.0,
                trace_cars: vec![2, 40],
                ..Scenario::default()
            },
            seed: 7,
            seeds: 3,
            calib: None,
            growth: None,
            field: None,
            view: None,
        }],
        ngsim: None,
        table1: None,
    };
    let text = serde_json::to_string(&state).unwrap();
    assert!(text.contains(r#""sharedAxes":false"#), "{text}");
    assert_eq!(parse(&text, &caps()).unwrap(), state);
}

#[test]
fn absent_fields_take_the_documented_defaults() {
    let s = parse(
        r#"{"panels":[{"spec":{"model":"idm","params":{"t":1.2}},"scenario":{"n_vehicles":30}}]}"#,
        &caps(),
    )
    .unwrap();
    assert!(s.shared_axes);
    assert_eq!(s.reference, None);
    let p = &s.panels[0];
    assert_eq!(p.spec.get("t"), Some(1.2));
    assert_eq!(p.spec.get("b"), ModelSpec::preset("idm").unwrap().get("b"));
    assert_eq!(p.scenario.n_vehicles, 30);
    assert_eq!(p.scenario.duration, Scenario::default().duration);
    assert_eq!(p.scenario.trace_cars, vec![10, 30]);
    assert_eq!((p.seed, p.seeds), (1, DEFAULT_SEEDS));
    // An empty panel is the paper's 2D-IDM; traced cars given as [] stay [].
    let s = parse(
        r#"{"panels":[{}, {"scenario":{"trace_cars":[]}}]}"#,
        &caps(),
    )
    .unwrap();
    assert_eq!(s.panels[0].spec, ModelSpec::preset("2d-idm").unwrap());
    assert_eq!(s.panels[0].scenario.trace_cars, vec![10, 50, 95]);
    assert_eq!(s.panels[1].scenario.trace_cars, Vec::<usize>::new());
    assert_eq!(default_trace_cars(1), vec![1]);
    assert_eq!(default_trace_cars(95), vec![10, 50, 95]);
    assert_eq!(default_trace_cars(200), vec![10, 50, 95]);
    assert_eq!(default_trace_cars(2), vec![2]);
    assert_eq!(default_trace_cars(20), vec![10, 20]);
}

#[test]
fn the_std_window_follows_a_saved_duration_unless_saved_itself() {
    let s = parse(
        r#"{"panels":[{"scenario":{"duration":400}},{"scenario":{"duration":400,"window":[100,400]}}]}"#,
        &caps(),
    )
    .unwrap();
    // A fifth of a shorter run, to its end (the CLI's and Python's default window).
    assert_eq!(s.panels[0].scenario.window, (80.0, 400.0));
    assert_eq!(s.panels[1].scenario.window, (100.0, 400.0));
}

#[test]
fn traced_cars_follow_the_platoon_size() {
    // The default follows N both ways: the paper's 95 cars to Figure 8's two and back.
    assert_eq!(trace_cars_for(95, 2, &[10, 50, 95]), vec![2]);
    assert_eq!(trace_cars_for(2, 95, &[2]), vec![10, 50, 95]);
    assert_eq!(trace_cars_for(95, 60, &[10, 50, 95]), vec![10, 50, 60]);
    // A chosen list keeps what the new platoon has, else falls back to the default.
    assert_eq!(trace_cars_for(95, 40, &[3, 30, 80]), vec![3, 30]);
    assert_eq!(trace_cars_for(95, 2, &[30, 80]), vec![2]);
    assert_eq!(trace_cars_for(95, 200, &[3, 30]), vec![3, 30]);
}

#[test]
fn every_scenario_field_is_readable() {
    // ScenarioIn lists Scenario's fields: a field added to Scenario must be added there.
    let text = serde_json::to_string(&Scenario::default()).unwrap();
    let back: ScenarioIn = serde_json::from_str(&text).unwrap();
    assert_eq!(back.complete(), Scenario::default());
}

#[test]
fn bad_parameters_are_refused_naming_the_field_value_and_range() {
    // A bad value is refused, never replaced by the preset without a word.
    let (f, m) = refused(r#"{"panels":[{"spec":{"model":"idm","params":{"t":99}}}]}"#);
    assert_eq!(f, "panels[0].spec.params.t");
    assert!(m.contains("99 s") && m.contains("0 to 10 s"), "{m}");
    let (f, m) = refused(r#"{"panels":[{},{},{"spec":{"model":"idm","params":{"t":-5}}}]}"#);
    assert_eq!(f, "panels[2].spec.params.t");
    assert!(m.contains("-5"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"spec":{"model":"idm","params":{"t":"NaN"}}}]}"#);
    assert_eq!(f, "panels[0].spec.params.t");
    assert!(m.contains(r#"string "NaN""#) && m.contains("f64"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"spec":{"model":"idm","params":{"v_max":1e308}}}]}"#);
    assert_eq!(f, "panels[0].spec.params.v_max");
    assert!(m.contains("1e308") && m.len() < 200, "{m}");
    let (f, m) = refused(r#"{"panels":[{"spec":{"model":"idm","params":{"t":1e999}}}]}"#);
    assert_eq!(f, "panels[0].spec.params.t");
    assert!(m.contains("out of range"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"spec":{"model":"idm","params":{"tt":1}}}]}"#);
    assert_eq!(f, "panels[0].spec.params.tt");
    assert!(m.contains("unknown field `tt`"), "{m}");
}

#[test]
fn unknown_models_and_fields_are_refused_by_name() {
    let (f, m) = refused(r#"{"panels":[{"spec":{"model":"<script>","params":{}}}]}"#);
    assert_eq!(f, "panels[0].spec.model");
    assert!(
        m.contains("unknown variant `<script>`") && m.contains("2d-idm"),
        "{m}"
    );
    let (f, m) = refused(r#"{"__proto__":{"polluted":1},"panels":[]}"#);
    assert_eq!(f, "__proto__");
    assert!(
        m.contains("unknown field `__proto__`") && m.contains("panels"),
        "{m}"
    );
    let (f, m) = refused(r#"{"panels":[{"scenario":{"__proto__":{}}}]}"#);
    assert_eq!(f, "panels[0].scenario.__proto__");
    assert!(m.contains("n_vehicles"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"colour":3}]}"#);
    assert_eq!(f, "panels[0].colour");
    assert!(m.contains("unknown field"), "{m}");
    let (_, m) = refused(r#"{"panels":[],"panels":[]}"#);
    assert!(m.contains("duplicate field `panels`"), "{m}");
}

#[test]
fn wrong_types_and_broken_text_say_what_and_where() {
    let (f, m) = refused(r#"{"panels": 3}"#);
    assert_eq!(f, "panels");
    assert!(
        m.contains("invalid type: integer `3`, expected a sequence"),
        "{m}"
    );
    let (f, m) = refused(r#"{"panels":[{"scenario":{"window":"<img src=x onerror=alert(1)>"}}]}"#);
    assert_eq!(f, "panels[0].scenario.window");
    assert!(m.contains("invalid type: string"), "{m}");
    let (f, m) = refused(r#"{"panels": [{"seed": 1"#);
    assert_eq!(f, "");
    assert!(
        m.starts_with("not JSON (EOF while parsing an object at line 1 column 22"),
        "{m}"
    );
    let (_, m) = refused(r#"{"panels":[]} trailing"#);
    assert!(m.starts_with("not JSON"), "{m}");
    let (f, _) = refused(r#"{"sharedAxes":"yes","panels":[]}"#);
    assert_eq!(f, "sharedAxes");
    let (f, m) = refused(r#"{"version":2,"panels":[]}"#);
    assert_eq!(f, "version");
    assert!(m.contains("reads 1"), "{m}");
    let (f, _) = refused("");
    assert_eq!(f, "");
    let (f, m) = refused("{}");
    assert_eq!(f, "");
    assert!(m.contains("missing field `panels`"), "{m}");
}

#[test]
fn scenario_and_seeds_are_checked_by_the_core() {
    let (f, m) = refused(r#"{"panels":[{"scenario":{"n_vehicles":0}}]}"#);
    assert_eq!(f, "panels[0].scenario.n_vehicles");
    assert!(m.contains("1 to 100000"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"scenario":{"window":[0,99999]}}]}"#);
    assert_eq!(f, "panels[0].scenario.window");
    assert!(m.contains("must lie inside the run"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"scenario":{"n_vehicles":5,"trace_cars":[6]}}]}"#);
    assert_eq!(f, "panels[0].scenario.trace_cars");
    assert!(m.contains("car 6"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"seeds":1001}]}"#);
    assert_eq!(f, "panels[0].seeds");
    assert!(
        m.contains("1001 seeds is more than the limit of 1000 seeds"),
        "{m}"
    );
    let (f, _) = refused(r#"{"panels":[{"seeds":2.5}]}"#);
    assert_eq!(f, "panels[0].seeds");
    let (f, _) = refused(r#"{"panels":[{"seed":-1}]}"#);
    assert_eq!(f, "panels[0].seed");
    let (f, _) =
        refused(r#"{"panels":[{"scenario":{"perturbation":{"kind":"pulse","start":1}}}]}"#);
    assert_eq!(f, "panels[0].scenario.perturbation");
}

#[test]
fn field_references_are_checked() {
    let (f, m) = refused(r#"{"reference":{"std":[1]},"panels":[]}"#);
    assert_eq!(f, "reference.std");
    assert_eq!(m, "a field std curve of 1 cars; it needs 3 to 100000 cars");
    let (f, m) = refused(r#"{"reference":{"std":[1,-2,1]},"panels":[]}"#);
    assert_eq!(f, "reference.std[1]");
    assert!(m.contains("-2") && m.contains("car 2"), "{m}");
    let (f, m) = refused(r#"{"reference":{"std":[1,2,1e300]},"panels":[]}"#);
    assert_eq!(f, "reference.std[2]");
    assert_eq!(
        m,
        "1e300 is not a std of speed in m/s (finite, 0 to 100): car 3"
    );
    let (f, _) = refused(r#"{"reference":{"std":[1,"x",3]},"panels":[]}"#);
    assert_eq!(f, "reference.std[1]");
    let (f, _) =
        refused(r#"{"reference":{"std":[1,2,3],"curve":{"a":1,"x0":0,"y0":1}},"panels":[]}"#);
    assert_eq!(f, "reference.curve.x0");
    let s = parse(r#"{"reference":{"std":[1,2,3]},"panels":[]}"#, &caps()).unwrap();
    assert_eq!(s.reference.unwrap().label, "field data");
}

#[test]
fn oversized_lists_are_refused_with_their_size_before_serde_builds_them() {
    let many = |n: usize| vec!["1"; n].join(",");
    // 13 panels.
    let text = format!(r#"{{"panels":[{}]}}"#, vec!["{}"; 13].join(","));
    let (f, m) = refused(&text);
    assert_eq!(f, "panels");
    assert_eq!(m, "a list of 13 entries; at most 12 allowed here");
    let text = format!(
        r#"{{"panels":[{{"scenario":{{"trace_cars":[{}]}}}}]}}"#,
        many(150_000)
    );
    let (f, m) = refused(&text);
    assert_eq!(f, "panels[0].scenario.trace_cars");
    assert_eq!(m, "a list of 150000 entries; at most 100 allowed here");
    let text = format!(
        r#"{{"reference":{{"std":[{}]}},"panels":[]}}"#,
        many(100_001)
    );
    let (f, m) = refused(&text);
    assert_eq!(f, "reference.std");
    assert!(m.contains("100001 entries"), "{m}");
    let (f, m) = refused(r#"{"panels":[{"scenario":{"window":[1,2,3]}}]}"#);
    assert_eq!(
        (f.as_str(), m.as_str()),
        (
            "panels[0].scenario.window",
            "a list of 3 entries; at most 2 allowed here"
        )
    );
    // Cut off inside the list: still its size so far, never a panic.
    let text = format!(
        r#"{{"panels":[{{"scenario":{{"trace_cars":[{}"#,
        many(200_000)
    );
    let (_, m) = refused(&text);
    assert!(m.contains("at least 200000 entries"), "{m}");
}

#[test]
fn the_text_is_measured_before_it_is_read() {
    // 25 M traced cars are 50 MB of text, refused by its length alone.
    let small = Limits {
        bytes: 1000,
        ..caps()
    };
    let text = format!(
        r#"{{"panels":[{{"scenario":{{"trace_cars":[{}]}}}}]}}"#,
        vec!["1"; 600].join(",")
    );
    let e = parse(&text, &small).unwrap_err();
    assert_eq!(e.field, "");
    assert!(
        e.message.contains(&format!("{} bytes", text.len()))
            && e.message.contains("more than the limit of 1000 bytes"),
        "{e}"
    );
}

#[test]
fn deep_nesting_long_strings_and_long_numbers_are_refused() {
    let deep = format!(
        r#"{{"panels":{}{}}}"#,
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    let (f, m) = refused(&deep);
    assert!(f.starts_with("panels[0][0]"), "{f}");
    assert!(m.contains("nested deeper than 16"), "{m}");
    let long = format!(
        r#"{{"panels":[{{"spec":{{"model":"{}"}}}}]}}"#,
        "x".repeat(5000)
    );
    let (f, m) = refused(&long);
    assert_eq!(f, "panels[0].spec.model");
    assert!(m.contains("5000 bytes") && m.contains("256"), "{m}");
    let num = format!(r#"{{"panels":[{{"seed":{}}}]}}"#, "9".repeat(1000));
    let (f, m) = refused(&num);
    assert_eq!(f, "panels[0].seed");
    assert!(m.contains("1000 characters"), "{m}");
    // Escaped quotes do not end a string early.
    let s = parse(
        r#"{"reference":{"label":"a \"quoted\" [name]","std":[1,2,3]},"panels":[]}"#,
        &caps(),
    )
    .unwrap();
    assert_eq!(s.reference.unwrap().label, r#"a "quoted" [name]"#);
}

#[test]
fn one_panel_reads_like_a_panel_of_a_state() {
    let p = parse_panel(
        r#"{"spec":{"model":"kkw","params":{}},"seeds":20}"#,
        &caps(),
    )
    .unwrap();
    assert_eq!(p.spec, ModelSpec::preset("kkw").unwrap());
    assert_eq!(p.seeds, 20);
    let e = parse_panel(r#"{"spec":{"model":"kkw","params":{"a":2.5}}}"#, &caps()).unwrap_err();
    assert_eq!(e.field, "spec.params.a");
    assert!(e.message.contains("whole number"), "{e}");
}

#[test]
fn numbers_are_shown_short() {
    assert_eq!(show(1e308), "1e308");
    assert_eq!(show(99.0), "99");
    assert_eq!(show(-5.0), "-5");
    assert_eq!(show(0.5), "0.5");
}

mod prop {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Arbitrary bytes never panic the scan or the reader.
        #[test]
        fn arbitrary_text_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = scan::scan(&bytes, &|_| 3);
            let text = String::from_utf8_lossy(&bytes);
            let _ = parse(&text, &caps());
        }

        /// JSON-ish text built from the structural characters never panics either.
        #[test]
        fn structural_soup_never_panics(s in "[\\[\\]{}\",:\\\\a1 ]{0,300}") {
            let _ = scan::scan(s.as_bytes(), &|_| 2);
            let _ = parse(&s, &caps());
        }
    }
}

#[test]
fn the_budget_bounds_each_panel_and_the_whole_lab() {
    // 12 panels of 100 000 cars × 1980 s with trajectories every 10 s (5.8 GB
    // in the page): each panel alone records 2·10^7 samples, over the limit of 10^7.
    let heavy = r#"{"scenario":{"n_vehicles":100000,"duration":1980,"window":[300,1980],"trajectory_interval":10,"trace_cars":[]}}"#;
    let (f, m) = refused(&format!(r#"{{"panels":[{}]}}"#, [heavy; 12].join(",")));
    assert_eq!(f, "panels[0].scenario.trajectory_interval");
    assert!(
        m.contains("is more than the limit of 10000000 recorded samples"),
        "{m}"
    );
    // 12 panels of 1.95·10^9 vehicle-updates each pass alone, not together (2.3·10^10).
    let panel = r#"{"seeds":13,"scenario":{"n_vehicles":10000,"trajectory_interval":0}}"#;
    let one = parse(&format!(r#"{{"panels":[{panel}]}}"#), &caps()).unwrap();
    assert_eq!(one.panels[0].cost().vehicle_updates, 13 * 10_000 * 15_000);
    let (f, m) = refused(&format!(r#"{{"panels":[{}]}}"#, [panel; 12].join(",")));
    assert_eq!(f, "panels");
    assert!(
        m.contains("vehicle-updates") && m.contains("limit of 2e10"),
        "{m}"
    );
    // The page cannot raise a limit: its refusals do not name the CLI's flag.
    assert!(!m.contains("--limit"), "{m}");
    // 1000 seeds × 100 000 cars × 15 000 steps: days of work, refused with its size.
    let (f, m) = refused(
        r#"{"panels":[{"seeds":1000,"scenario":{"n_vehicles":100000,"trajectory_interval":0}}]}"#,
    );
    assert_eq!(f, "panels[0]");
    assert!(m.starts_with("1.5e12 vehicle-updates"), "{m}");
}

#[test]
fn a_panels_saved_calibration_stays_bounded() {
    // (the page's shapes and a tampered corpus: calib_tests.rs)
    // A list inside it longer than any calibration or map could make is refused by its size.
    let n = caps().evaluations.max(caps().cells) as usize + 1;
    let text = format!(
        r#"{{"panels":[{{"calib":{{"map":{{"cells":[{}]}}}}}}]}}"#,
        vec!["0"; n].join(",")
    );
    let (f, m) = refused(&text);
    assert_eq!(f, "panels[0].calib.map.cells");
    assert!(m.contains(&n.to_string()) || m.contains("more than"), "{m}");
}

#[test]
fn a_null_is_refused_not_read_as_the_default() {
    // `"spec": null` once opened as the 2D-IDM preset: a written field must hold a value.
    for (text, field) in [
        (r#"{"panels":[{"spec":null}]}"#, "panels[0].spec"),
        (r#"{"panels":[{"seeds":null}]}"#, "panels[0].seeds"),
        (
            r#"{"panels":[{"scenario":{"n_vehicles":null}}]}"#,
            "panels[0].scenario.n_vehicles",
        ),
        (r#"{"sharedAxes":null,"panels":[]}"#, "sharedAxes"),
    ] {
        let (f, m) = refused(text);
        assert_eq!(f, field, "{text}");
        assert!(m.contains("null"), "{m}");
    }
    // `"reference": null` is the paper's fit, as the page writes it.
    assert_eq!(
        parse(r#"{"reference":null,"panels":[]}"#, &caps())
            .unwrap()
            .reference,
        None
    );
}

/// The NGSIM section of a saved lab: a platoon and an experiment curve, collapsed.
fn ngsim_section() -> String {
    r#"{"thresholds":{"min_time_on_lane_s":20,"min_section_fraction":0.5,"max_cars":100,
        "min_cars":10,"oscillation_std_mps":0.5,"jam_speed_ratio":0.5,"max_candidates":10},
      "curves":[
       {"kind":"platoon","label":"i-80.txt · period 1 · lane 2 · leader 1043","short":"i-80 · leader 1043",
        "std":[0.2,0.4,0.7],"shift":0,"fixed":true,"include":true,"colour":0,
        "platoon":{"file":"i-80.txt","location":"i-80","period":1,"lane":2,"leader":1043,
                   "vehicles":[1043,1050,1061],"excluded":1,"growth":0.3,"leaderStd":0.2,"jam":null},
        "leaderTrace":{"t":[0,0.1,0.2],"v":[10,10.5,10.2]}},
       {"kind":"experiment","label":"run.csv (2 cars, m/s)","std":[0.1,0.3],"shift":2.5,
        "fixed":false,"include":true,"colour":1,
        "source":{"files":["run.csv"],"columns":["v1","v2"],"unit":"m/s","window":[10,200]}}],
      "collapse":{"shifts":[0,2.5],"fit":{"a":-1.2,"x0":40,"y0":1.4,"rmse":0.02,"r_squared":0.97,"n":5},
                  "dataset_rmse":[0.01,0.03],"reference":[0.23,0.26,0.29]},
      "reference":true}"#
        .to_string()
}

#[test]
fn the_ngsim_work_round_trips_and_is_checked() {
    let text = format!(r#"{{"panels":[],"ngsim":{}}}"#, ngsim_section());
    let s = parse(&text, &caps()).unwrap();
    let n = s.ngsim.as_ref().unwrap();
    assert_eq!(n.curves.len(), 2);
    assert_eq!(n.thresholds.as_ref().unwrap().min_time_on_lane_s, 20.0);
    let p = n.curves[0].platoon.as_ref().unwrap();
    assert_eq!((p.period, p.lane, p.leader), (1, 2, 1043));
    assert_eq!(p.vehicles, vec![1043, 1050, 1061]);
    assert_eq!(
        n.curves[1].source.as_ref().unwrap()["columns"][1],
        serde_json::json!("v2")
    );
    assert_eq!(n.collapse.as_ref().unwrap().fit.x0, 40.0);
    // What the core writes, it reads back unchanged.
    let again = parse(&serde_json::to_string(&s).unwrap(), &caps()).unwrap();
    assert_eq!(again, s);
}

#[test]
fn the_ngsim_work_is_refused_by_field_with_its_limits() {
    let with = |from: &str, to: &str| {
        let section = ngsim_section();
        assert!(section.contains(from), "{from}");
        format!(
            r#"{{"panels":[],"ngsim":{}}}"#,
            section.replacen(from, to, 1)
        )
    };
    let cases = [
        (
            with(r#""std":[0.1,0.3]"#, r#""std":[0.1,-0.3]"#),
            "ngsim.curves[1].std[1]",
            "-0.3",
        ),
        (
            with(r#""period":1"#, r#""period":0"#),
            "ngsim.curves[0].platoon.period",
            "numbered from 1",
        ),
        (
            with(r#""shifts":[0,2.5]"#, r#""shifts":[0,3]"#),
            "ngsim.collapse.shifts[1]",
            "derived from the curves",
        ),
        (
            with(r#""colour":1"#, r#""colour":12"#),
            "ngsim.curves[1].colour",
            "0 to 9",
        ),
        (
            with(r#""vehicles":[1043,1050,1061]"#, r#""vehicles":[1043]"#),
            "ngsim.curves[0].platoon.vehicles",
            "1 vehicles for 3",
        ),
        (
            with(r#""min_cars":10"#, r#""min_cars":10,"min_carz":3"#),
            "ngsim.thresholds.min_carz",
            "unknown field",
        ),
        (
            with(r#""kind":"experiment""#, r#""kind":"simulation""#),
            "ngsim.curves[1].kind",
            "unknown variant `simulation`",
        ),
        (
            with(r#""t":[0,0.1,0.2]"#, r#""t":[0,0.2,0.1]"#),
            "ngsim.curves[0].leaderTrace.t[2]",
            "increase",
        ),
    ];
    for (text, field, part) in cases {
        let (f, m) = refused(&text);
        assert_eq!(f, field, "{m}");
        assert!(m.contains(part), "{field}: {m}");
    }
    // Bounded before it is read: the list's size and the limit.
    let curve = r#"{"kind":"experiment","label":"x","std":[0.1,0.2]}"#;
    let many = vec![curve; ngsim::MAX_CURVES + 1].join(",");
    let (f, m) = refused(&format!(r#"{{"panels":[],"ngsim":{{"curves":[{many}]}}}}"#));
    assert_eq!(f, "ngsim.curves");
    assert!(
        m.contains(&format!("{} entries", ngsim::MAX_CURVES + 1))
            && m.contains(&ngsim::MAX_CURVES.to_string()),
        "{m}"
    );
    let caps = Limits {
        cars: 3,
        ..Limits::default()
    };
    let e = parse(
        r#"{"panels":[],"ngsim":{"curves":[{"kind":"experiment","label":"x","std":[0.1,0.2,0.3,0.4]}]}}"#,
        &caps,
    )
    .unwrap_err();
    assert_eq!(e.field, "ngsim.curves[0].std");
    assert!(
        e.message.contains("4 entries") && e.message.contains('3'),
        "{}",
        e.message
    );
}

#[test]
fn the_ngsim_csv_exports_hold_every_curve_and_the_collapse() {
    let s = parse_ngsim(&ngsim_section(), &caps()).unwrap();
    let m = curves_csv::measured_curves_csv(&s);
    let lines: Vec<&str> = m.lines().collect();
    assert_eq!(lines[0], curves_csv::MEASURED_HEADER);
    // 3 platoon cars and 2 experiment cars.
    assert_eq!(lines.len(), 1 + 3 + 2);
    assert_eq!(
        lines[2],
        "1,i-80.txt · period 1 · lane 2 · leader 1043,platoon,i-80.txt,1,2,1043,2,1050,0.4"
    );
    assert_eq!(
        lines[5],
        r#"2,"run.csv (2 cars, m/s)",experiment,,,,,2,,0.3"#
    );
    let c = curves_csv::collapse_csv(&s).unwrap();
    let lines: Vec<&str> = c.lines().collect();
    assert_eq!(lines[0], curves_csv::COLLAPSE_HEADER);
    assert_eq!(lines.len(), 1 + 3 + 2);
    // The experiment's car 2 sits at 2 + 2.5 = 4.5 on the merged fit −1.2·exp(−x/40) + 1.4.
    // From the right: fit, std, shifted car, shift.
    let last: Vec<&str> = lines[5].rsplitn(5, ',').collect();
    assert_eq!((last[3], last[2], last[1]), ("2.5", "4.5", "0.3"));
    let fit: f64 = last[0].parse().unwrap();
    assert_eq!(fit, -1.2 * (-4.5f64 / 40.0).exp() + 1.4);
    // Fields named from `ngsim` when the section alone is refused.
    let e = parse_ngsim(
        r#"{"curves":[{"kind":"platoon","label":"x","std":[1]}]}"#,
        &caps(),
    )
    .unwrap_err();
    assert_eq!(e.field, "ngsim.curves[0].std");
}
