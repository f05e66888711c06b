//! The wasm bindings, run in headless Chromium by wasm-bindgen-test (`./lab test`, or
//! `CHROMEDRIVER=/usr/bin/chromedriver cargo test --target wasm32-unknown-unknown --test web`),
//! and the golden test that a seeded run gives bit-identical numbers natively (plain `cargo
//! test`) and in the browser: both compute the same hashes and compare them to one literal.

use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, Perturbation, RunResult, Scenario};

/// FNV-1a over the bit patterns of every number a run reports that the page shows.
fn run_hash(r: &RunResult) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let t = &r.trajectories;
    let series = [&r.std_speed, &r.mean_speed, &t.t, &t.x, &t.v, &t.spacing];
    for s in series {
        s.iter().copied().for_each(&mut eat);
    }
    for tr in &r.traces {
        for s in [&tr.v, &tr.v_ahead, &tr.spacing] {
            s.iter().copied().for_each(&mut eat);
        }
    }
    eat(r.min_spacing);
    eat(r.collisions as f64);
    h
}

/// A short seeded run of every model with the leader's OU noise on (so exp/tanh/pow and both
/// random streams are exercised).
fn golden_scenario() -> Scenario {
    Scenario {
        n_vehicles: 30,
        duration: 400.0,
        window: (100.0, 400.0),
        perturbation: Perturbation::OrnsteinUhlenbeck {
            sd: 0.3,
            correlation_time: 10.0,
        },
        trajectory_interval: 5.0,
        trace_cars: vec![2, 30],
        ..Scenario::default()
    }
}

const GOLDEN_SEED: u64 = 20240607;

/// The hashes of [`golden_scenario`] with [`GOLDEN_SEED`], per model. They change only when
/// the engine's numbers change: then update them from the failing test's message — natively
/// and in the browser they must stay equal.
const GOLDEN: [(&str, u64); 8] = [
    ("ovm", 0x4bd3befbbb47dbdc),
    ("fvdm", 0x650329ae1fa91278),
    ("idm", 0x4847c36803a93446),
    ("newell", 0x992f5f8d1f9908ca),
    ("2d-idm", 0xeb09da46efe89a33),
    ("sdam", 0x99c37e08b543f3ba),
    ("kkw", 0x3676ebb94375e1b0),
    ("insensitive", 0x3613c3bef378dc28),
];

fn golden_mismatches() -> Vec<String> {
    GOLDEN
        .iter()
        .filter_map(|&(model, want)| {
            let spec = ModelSpec::preset(model).expect("preset");
            let r = sim::run(&spec, &golden_scenario(), GOLDEN_SEED).expect("run");
            let got = run_hash(&r);
            (got != want).then(|| format!("(\"{model}\", {got:#018x}), // was {want:#018x}"))
        })
        .collect()
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn golden_runs_match_the_literal_natively() {
    let bad = golden_mismatches();
    assert!(bad.is_empty(), "golden hashes differ:\n{}", bad.join("\n"));
}

#[cfg(target_arch = "wasm32")]
mod browser {
    use super::*;
    use platoon_lab::web;
    use wasm_bindgen::{JsCast, JsValue};
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    #[wasm_bindgen_test]
    fn golden_runs_match_the_literal_in_the_browser() {
        let bad = golden_mismatches();
        assert!(bad.is_empty(), "golden hashes differ:\n{}", bad.join("\n"));
    }

    fn get(obj: &JsValue, key: &str) -> JsValue {
        js_sys::Reflect::get(obj, &key.into()).expect("object")
    }

    #[wasm_bindgen_test]
    fn catalogue_lists_the_eight_models_in_paper_order() {
        let models: js_sys::Array = web::models().unwrap().dyn_into().unwrap();
        let ids: Vec<String> = models
            .iter()
            .map(|m| get(&m, "id").as_string().unwrap())
            .collect();
        assert_eq!(
            ids,
            [
                "ovm",
                "fvdm",
                "idm",
                "newell",
                "2d-idm",
                "sdam",
                "kkw",
                "insensitive"
            ]
        );
        assert_eq!(get(&models.get(4), "stochastic").as_bool(), Some(true));
        assert_eq!(get(&models.get(0), "stochastic").as_bool(), Some(false));
    }

    #[wasm_bindgen_test]
    fn preset_and_param_info_cross_as_plain_objects() {
        let spec = web::preset("2d-idm").unwrap();
        assert_eq!(get(&spec, "model").as_string().as_deref(), Some("2d-idm"));
        let params = get(&spec, "params");
        assert!(params.is_object() && !params.is_instance_of::<js_sys::Map>());
        assert_eq!(get(&params, "t1").as_f64(), Some(0.5));
        assert_eq!(get(&params, "p").as_f64(), Some(0.015));

        let info: js_sys::Array = web::param_info("kkw").unwrap().dyn_into().unwrap();
        let a = info
            .iter()
            .find(|p| get(p, "name").as_string().as_deref() == Some("a"))
            .expect("KKW has a parameter a");
        assert_eq!(get(&a, "integer").as_bool(), Some(true));
        assert!(get(&a, "max").as_f64().unwrap() > get(&a, "min").as_f64().unwrap());
        assert!(!get(&a, "unit").as_string().unwrap().is_empty());
    }

    #[wasm_bindgen_test]
    fn refused_parameters_name_themselves() {
        let spec = web::preset("idm").unwrap();
        let err = web::set_param(spec.clone(), "b", -1.0).unwrap_err();
        assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("b"));
        let msg = err.dyn_into::<js_sys::Error>().unwrap().message();
        assert!(
            String::from(msg).contains("outside the allowed range"),
            "message"
        );
        let ok = web::set_param(spec, "b", 3.0).unwrap();
        assert_eq!(get(&get(&ok, "params"), "b").as_f64(), Some(3.0));

        let err = web::preset("gipps").unwrap_err();
        assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("model"));

        // A value of the wrong type is an input error, not a panic.
        let bad = js_sys::JSON::parse(r#"{"model":"idm","params":{"b":"fast"}}"#).unwrap();
        let err = web::check_spec(bad).unwrap_err();
        assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("model"));
    }

    fn panel_config(model: &str, seed: u32, seeds: u32) -> JsValue {
        let cfg = js_sys::Object::new();
        let scenario = js_sys::JSON::parse(
        r#"{"n_vehicles":20,"duration":300,"window":[100,300],"trajectory_interval":2,"trace_cars":[2,20]}"#,
    )
    .unwrap();
        js_sys::Reflect::set(&cfg, &"spec".into(), &web::preset(model).unwrap()).unwrap();
        js_sys::Reflect::set(&cfg, &"scenario".into(), &scenario).unwrap();
        js_sys::Reflect::set(&cfg, &"seed".into(), &seed.into()).unwrap();
        js_sys::Reflect::set(&cfg, &"seeds".into(), &seeds.into()).unwrap();
        cfg.into()
    }

    fn f64s(obj: &JsValue, key: &str) -> Vec<f64> {
        get(obj, key)
            .dyn_into::<js_sys::Float64Array>()
            .unwrap_or_else(|_| panic!("{key} is a Float64Array"))
            .to_vec()
    }

    #[wasm_bindgen_test]
    fn a_panel_run_equals_the_native_ensemble_bit_for_bit() {
        let mut run = web::PanelRun::new(panel_config("2d-idm", 5, 3)).unwrap();
        let mut last = 0.0;
        let mut slices = 0;
        loop {
            let p = run.advance(20_000.0).unwrap();
            assert!(p >= last && p <= 1.0, "progress {p} after {last}");
            last = p;
            slices += 1;
            if p == 1.0 {
                break;
            }
        }
        // 3 seeds × 3000 steps × 20 cars in slices of 1000 steps.
        assert!(slices >= 9, "{slices} slices");
        let out = run.finish().unwrap();

        let spec = ModelSpec::preset("2d-idm").unwrap();
        let scenario = Scenario {
            n_vehicles: 20,
            duration: 300.0,
            window: (100.0, 300.0),
            trajectory_interval: 2.0,
            trace_cars: vec![2, 20],
            ..Scenario::default()
        };
        let e = sim::run_ensemble(&spec, &scenario, &[5, 6, 7]).unwrap();
        let std = get(&out, "std");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&f64s(&std, "mean")), bits(&e.mean));
        assert_eq!(bits(&f64s(&std, "sd")), bits(&e.sd));
        assert_eq!(f64s(&std, "curves").len(), 3 * 20);
        let traj = get(&out, "trajectories");
        assert_eq!(bits(&f64s(&traj, "x")), bits(&e.first.trajectories.x));
        assert_eq!(f64s(&traj, "t").len(), 151);
        let traces: js_sys::Array = get(&out, "traces").dyn_into().unwrap();
        assert_eq!(traces.length(), 2);
        assert_eq!(
            bits(&f64s(&traces.get(1), "spacing")),
            bits(&e.first.traces[1].spacing)
        );

        let summary = get(&out, "summary");
        assert_eq!(get(&summary, "cars").as_f64(), Some(20.0));
        let seeds: Vec<f64> = js_sys::Array::from(&get(&summary, "seeds"))
            .iter()
            .map(|s| s.as_f64().unwrap())
            .collect();
        assert_eq!(seeds, [5.0, 6.0, 7.0]);
        // Table 1 numbers against the paper's fit, computed by the analysis module.
        let reference = platoon_lab::analysis::paper_reference(20);
        let want = platoon_lab::analysis::score_seeds(&e.curves, &reference).unwrap();
        let score = get(&summary, "score");
        assert_eq!(
            get(&get(&score, "rmse"), "mean").as_f64(),
            Some(want.rmse.mean)
        );
        assert_eq!(
            get(&get(&score, "rmspe_from_car_2"), "sd").as_f64(),
            Some(want.rmspe_from_car_2.sd)
        );
        // 2D-IDM is not a dv/dt = f(s, v, v_ahead) model: no stability section.
        assert!(get(&summary, "stability").is_null() || get(&summary, "stability").is_undefined());
    }

    #[wasm_bindgen_test]
    fn deterministic_panels_carry_the_section_3_gain() {
        let out = web::PanelRun::new(panel_config("idm", 1, 1))
            .unwrap()
            .finish()
            .unwrap();
        let st = get(&get(&out, "summary"), "stability");
        let hinf = get(&st, "hinf").as_f64().unwrap();
        // IDM with T = 1.5 s is string-unstable at 38 km/h (‖H‖∞ > 1).
        assert!(hinf > 1.0, "hinf {hinf}");
        let gain = get(&out, "gain");
        let g = f64s(&gain, "gain");
        assert_eq!(g.len(), f64s(&gain, "omega").len());
        let peak = g.iter().copied().fold(f64::MIN, f64::max);
        assert!(peak <= hinf + 1e-12 && peak > 1.0);
    }

    #[wasm_bindgen_test]
    fn bad_panels_are_refused_with_the_setting_named() {
        let cfg = panel_config("sdam", 1, 0);
        let err = web::check_panel(cfg.clone()).unwrap_err();
        assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("seeds"));
        assert!(web::PanelRun::new(cfg).is_err());

        let cfg = panel_config("sdam", 1, 2);
        let scenario = get(&cfg, "scenario");
        js_sys::Reflect::set(
            &scenario,
            &"window".into(),
            &js_sys::JSON::parse("[100,900]").unwrap(),
        )
        .unwrap();
        let err = web::check_panel(cfg).unwrap_err();
        assert_eq!(
            get(&err, "parameter").as_string().as_deref(),
            Some("scenario.window")
        );

        let cfg = panel_config("kkw", 1, 1);
        js_sys::Reflect::set(&cfg, &"seed".into(), &(-3.5).into()).unwrap();
        let err = web::check_panel(cfg).unwrap_err();
        assert_eq!(get(&err, "parameter").as_string().as_deref(), Some("seed"));
    }
}
