//! The wasm bindings, run in headless Chromium by wasm-bindgen-test (`./lab test`, or
//! `CHROMEDRIVER=/usr/bin/chromedriver cargo test --target wasm32-unknown-unknown --test web`),
//! and the golden test in the browser: the hashes of tests/golden_common, which tests/golden.rs
//! checks natively, compared to the same literals.

#[cfg(target_arch = "wasm32")]
mod golden_common;

#[cfg(target_arch = "wasm32")]
mod browser {
    use super::golden_common::*;
    use platoon_lab::models::ModelSpec;
    use platoon_lab::sim::{self, Perturbation, Scenario};
    use platoon_lab::web;
    use wasm_bindgen::{JsCast, JsValue};
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    #[wasm_bindgen_test]
    fn branchless_choices_equal_the_scalar_rules_in_the_browser() {
        let bad = branchless_mismatches();
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    #[wasm_bindgen_test]
    fn normal_draws_match_the_literal_in_the_browser() {
        assert_eq!(
            normal_draws_hash(),
            NORMAL_DRAWS_HASH,
            "{:#018x}",
            normal_draws_hash()
        );
    }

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
        let want = platoon_lab::analysis::score_seeds(&e.runs.curves, &reference).unwrap();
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

    fn canvas(w: u32, h: u32) -> web_sys::HtmlCanvasElement {
        let doc = web_sys::window().unwrap().document().unwrap();
        let c: web_sys::HtmlCanvasElement =
            doc.create_element("canvas").unwrap().dyn_into().unwrap();
        c.set_width(w);
        c.set_height(h);
        doc.body().unwrap().append_child(&c).unwrap();
        c
    }

    /// RGBA pixels of the whole canvas.
    fn pixels(c: &web_sys::HtmlCanvasElement) -> Vec<u8> {
        let ctx: web_sys::CanvasRenderingContext2d =
            c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
        ctx.get_image_data(0.0, 0.0, c.width() as f64, c.height() as f64)
            .unwrap()
            .data()
            .0
    }

    /// Smallest colour distance to `rgb` within `r` pixels of (x, y).
    fn nearest(px: &[u8], w: u32, (x, y): (f64, f64), r: i32, rgb: (u8, u8, u8)) -> f64 {
        let mut best = f64::INFINITY;
        for dy in -r..=r {
            for dx in -r..=r {
                let (xx, yy) = (x as i32 + dx, y as i32 + dy);
                if xx < 0 || yy < 0 || xx >= w as i32 {
                    continue;
                }
                let i = 4 * (yy as usize * w as usize + xx as usize);
                if i + 2 >= px.len() {
                    continue;
                }
                let d = |a: u8, b: u8| (a as f64 - b as f64).powi(2);
                best =
                    best.min((d(px[i], rgb.0) + d(px[i + 1], rgb.1) + d(px[i + 2], rgb.2)).sqrt());
            }
        }
        best
    }

    fn xy(v: Vec<f64>) -> (f64, f64) {
        (v[0], v[1])
    }

    #[wasm_bindgen_test]
    fn std_chart_draws_the_series_and_the_paper_fit_where_the_mapping_says() {
        let c = canvas(500, 350);
        let mean = js_sys::Float64Array::from(&[2.0; 30][..]);
        let s = js_sys::Object::new();
        js_sys::Reflect::set(&s, &"label".into(), &"flat".into()).unwrap();
        js_sys::Reflect::set(&s, &"mean".into(), &mean).unwrap();
        js_sys::Reflect::set(&s, &"colour".into(), &3.into()).unwrap();
        let series = js_sys::Array::of1(&s);
        let opts =
            js_sys::JSON::parse(r#"{"yRange":[0,12],"xRange":[0,30],"markers":false}"#).unwrap();
        let chart = web::draw_std(c.clone().into(), series.into(), opts).unwrap();
        let px = pixels(&c);
        // Palette colour 3 is (214, 39, 40); the field reference is black.
        let on_series = xy(chart.to_pixel(15.0, 2.0));
        assert!(nearest(&px, 500, on_series, 2, (214, 39, 40)) < 60.0);
        let fit = platoon_lab::analysis::PAPER_FIT;
        let on_fit = xy(chart.to_pixel(20.0, fit.eval(20.0)));
        assert!(nearest(&px, 500, on_fit, 2, (0, 0, 0)) < 90.0);
        // Empty plot area stays white, and no red where there is no series.
        let empty = xy(chart.to_pixel(25.0, 10.5));
        assert!(nearest(&px, 500, empty, 3, (255, 255, 255)) < 1.0);
        assert!(nearest(&px, 500, empty, 3, (214, 39, 40)) > 150.0);
        // The hover mapping inverts the drawing mapping to within a pixel.
        let (x, y) = xy(chart.at(on_series.0, on_series.1).unwrap());
        assert!((x - 15.0).abs() < 0.1 && (y - 2.0).abs() < 0.05, "{x} {y}");
        assert!(chart.at(1.0, 1.0).is_none());
        assert_eq!(chart.y_unit(), "m/s");
    }

    #[wasm_bindgen_test]
    fn std_chart_draws_a_shifted_curve_at_its_car_numbers() {
        // A flat curve at 4 m/s on cars 11..20 (an NGSIM platoon shifted by 10 cars).
        let c = canvas(500, 350);
        let s = js_sys::Object::new();
        let cars: Vec<f64> = (11..=20).map(f64::from).collect();
        js_sys::Reflect::set(
            &s,
            &"mean".into(),
            &js_sys::Float64Array::from(&[4.0; 10][..]),
        )
        .unwrap();
        js_sys::Reflect::set(&s, &"cars".into(), &js_sys::Float64Array::from(&cars[..])).unwrap();
        js_sys::Reflect::set(&s, &"colour".into(), &3.into()).unwrap();
        let opts = js_sys::JSON::parse(
            r#"{"yRange":[0,12],"xRange":[0,30],"markers":false,"reference":"none"}"#,
        )
        .unwrap();
        let chart = web::draw_std(c.clone().into(), js_sys::Array::of1(&s).into(), opts).unwrap();
        let px = pixels(&c);
        let red = |car: f64| nearest(&px, 500, xy(chart.to_pixel(car, 4.0)), 2, (214, 39, 40));
        assert!(red(15.0) < 60.0, "drawn on cars 11..20");
        assert!(red(5.0) > 150.0, "not from car 1");
    }

    #[wasm_bindgen_test]
    fn std_chart_draws_the_users_reference_instead_of_the_paper_fit() {
        let series = || {
            let s = js_sys::Object::new();
            let mean = js_sys::Float64Array::from(&[2.0; 30][..]);
            js_sys::Reflect::set(&s, &"label".into(), &"flat".into()).unwrap();
            js_sys::Reflect::set(&s, &"mean".into(), &mean).unwrap();
            js_sys::Array::of1(&s).into()
        };
        let ranges = r#""yRange":[0,12],"xRange":[0,30],"markers":false"#;
        let fit = platoon_lab::analysis::PAPER_FIT;
        // A flat reference curve at 8 m/s (a = 0), and measured points at 6 m/s.
        for (reference, at, present) in [
            (r#"{"label":"mine","a":0,"x0":1,"y0":8}"#, 8.0, true),
            (
                r#"{"label":"measured","std":[6,6,6,6,6,6,6,6,6,6,6,6,6,6,6,6,6,6,6,6]}"#,
                6.0,
                true,
            ),
            (r#""none""#, fit.eval(5.0), false),
        ] {
            let c = canvas(500, 350);
            let opts =
                js_sys::JSON::parse(&format!(r#"{{{ranges},"reference":{reference}}}"#)).unwrap();
            let chart = web::draw_std(c.clone().into(), series(), opts).unwrap();
            let px = pixels(&c);
            let on_ref = xy(chart.to_pixel(5.0, at));
            let on_paper = xy(chart.to_pixel(5.0, fit.eval(5.0)));
            let black = |p| nearest(&px, 500, p, 3, (0, 0, 0));
            assert_eq!(
                black(on_ref) < 90.0,
                present,
                "{reference}: reference drawn"
            );
            assert!(black(on_paper) > 150.0, "{reference}: paper fit not drawn");
        }
    }

    #[wasm_bindgen_test]
    fn trajectory_chart_colours_each_car_by_its_speed() {
        let c = canvas(600, 400);
        let (cars, samples) = (3usize, 101usize);
        let t: Vec<f64> = (0..samples).map(|i| i as f64).collect();
        // Car k drives at 5·(k+1) m/s: 18, 36 and 54 km/h on a 0–72 km/h colour scale.
        let mut x = Vec::new();
        let mut v = Vec::new();
        for &ti in &t {
            for k in 0..cars {
                let speed = 5.0 * (k + 1) as f64;
                x.push(speed * ti - 100.0 * k as f64);
                v.push(speed);
            }
        }
        let data = js_sys::Object::new();
        js_sys::Reflect::set(&data, &"t".into(), &js_sys::Float64Array::from(&t[..])).unwrap();
        js_sys::Reflect::set(&data, &"x".into(), &js_sys::Float64Array::from(&x[..])).unwrap();
        js_sys::Reflect::set(&data, &"v".into(), &js_sys::Float64Array::from(&v[..])).unwrap();
        js_sys::Reflect::set(&data, &"cars".into(), &(cars as f64).into()).unwrap();
        let opts = js_sys::JSON::parse(r#"{"speedRangeKmh":[0,72],"carStride":1}"#).unwrap();
        let chart = web::draw_trajectories(c.clone().into(), data.into(), opts).unwrap();
        assert_eq!(chart.y_unit(), "km");
        let px = pixels(&c);
        for k in 0..cars {
            let speed = 5.0 * (k + 1) as f64;
            let at = xy(chart.to_pixel(60.0, (speed * 60.0 - 100.0 * k as f64) / 1000.0));
            // The colour of the speed's bin on the 48-step scale.
            let bin = ((speed * 3.6 / 72.0) * 48.0).floor();
            let want = platoon_lab::plot::speed_colour((bin + 0.5) / 48.0);
            let d = nearest(&px, 600, at, 2, (want.0, want.1, want.2));
            assert!(d < 60.0, "car {k}: colour distance {d}");
            // The hover read-out finds this car, its sample at t = 60 s and its speed.
            let hit = chart
                .nearest_vehicle(60.2, (speed * 60.0 - 100.0 * k as f64) / 1000.0 + 0.001)
                .unwrap();
            assert_eq!(get(&hit, "vehicle").as_f64(), Some(k as f64));
            assert_eq!(get(&hit, "t").as_f64(), Some(60.0));
            assert_eq!(get(&hit, "v").as_f64(), Some(speed));
        }
    }

    #[wasm_bindgen_test]
    fn bad_chart_input_is_an_error_not_a_panic() {
        let c = canvas(300, 200);
        let s = js_sys::JSON::parse(r#"[{"label":"x","mean":[1,2,null]}]"#).unwrap();
        let err = web::draw_std(c.clone().into(), s, JsValue::UNDEFINED)
            .err()
            .expect("error");
        assert!(err.is_instance_of::<js_sys::Error>());
        let s = js_sys::JSON::parse(r#"[{"label":"x","omega":[1,2],"gain":[1]}]"#).unwrap();
        assert!(web::draw_gain(c.into(), s, JsValue::UNDEFINED).is_err());
    }

    /// An SVG target as the page passes it: `{width, height}` in CSS px.
    fn svg_target(width: f64, height: f64) -> JsValue {
        let t = js_sys::Object::new();
        js_sys::Reflect::set(&t, &"width".into(), &width.into()).unwrap();
        js_sys::Reflect::set(&t, &"height".into(), &height.into()).unwrap();
        t.into()
    }

    /// The browser's own parse of `svg` as an SVG document: its root, or the parser's error.
    fn parse_svg(svg: &str) -> web_sys::Element {
        let doc = web_sys::DomParser::new()
            .unwrap()
            .parse_from_string(svg, web_sys::SupportedType::ImageSvgXml)
            .unwrap();
        let root = doc.document_element().expect("a root element");
        let error = doc.get_elements_by_tag_name("parsererror");
        assert_eq!(
            error.length(),
            0,
            "not well-formed: {:?}",
            error.item(0).and_then(|e| e.text_content())
        );
        root
    }

    /// Every `font-size` an SVG's text is written with.
    fn font_sizes(svg: &str) -> Vec<f64> {
        svg.split("font-size=\"")
            .skip(1)
            .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
            .collect()
    }

    #[wasm_bindgen_test]
    fn a_panel_result_draws_as_an_svg_of_the_size_asked_with_its_labels() {
        let out = web::PanelRun::new(panel_config("idm", 1, 2))
            .unwrap()
            .finish()
            .unwrap();
        let std = get(&out, "std");
        let s = js_sys::Object::new();
        js_sys::Reflect::set(&s, &"label".into(), &"IDM, 2 seeds".into()).unwrap();
        js_sys::Reflect::set(&s, &"mean".into(), &get(&std, "mean")).unwrap();
        js_sys::Reflect::set(&s, &"sd".into(), &get(&std, "sd")).unwrap();
        let opts = js_sys::JSON::parse(r#"{"title":"IDM: std of speed","scale":1}"#).unwrap();
        let target = svg_target(662.0, 240.0);
        let chart = web::draw_std(target.clone(), js_sys::Array::of1(&s).into(), opts).unwrap();
        let svg = get(&target, "svg")
            .as_string()
            .expect("the SVG's text on the target");
        let root = parse_svg(&svg);
        assert_eq!(root.tag_name(), "svg");
        assert_eq!(root.get_attribute("width").as_deref(), Some("662"));
        assert_eq!(root.get_attribute("height").as_deref(), Some("240"));
        // A white background over the whole plot, then the chart.
        assert!(
            svg.contains(
                r##"<rect x="0" y="0" width="662" height="240" opacity="1" fill="#FFFFFF""##
            ),
            "{}",
            &svg[..400.min(svg.len())]
        );
        // Title, axis descriptions with their units and the legend entries, as text.
        let texts: Vec<String> = {
            let list = root.get_elements_by_tag_name("text");
            (0..list.length())
                .filter_map(|i| list.item(i)?.text_content())
                .map(|t| t.trim().to_string())
                .collect()
        };
        for want in [
            "IDM: std of speed",
            "Car number (1 = platoon leader)",
            "Std of speed (m/s)",
            "IDM, 2 seeds",
            "field (paper fit)",
        ] {
            assert!(
                texts.iter().any(|t| t == want),
                "no text {want:?} in {texts:?}"
            );
        }
        // In a font every browser has, at the size the canvas draws it (12.5 px at scale 1,
        // the title 1.15 × that, tick labels 0.9 ×, the legend 0.85 ×): not plotters' own
        // 1/1.24 of it (10.1 px).
        assert!(svg.contains(r#"font-family="sans-serif""#));
        let sizes = font_sizes(&svg);
        for want in [12.5, 12.5 * 1.15, 12.5 * 0.9, 12.5 * 0.85] {
            assert!(
                sizes.iter().any(|s| (s - want).abs() < 1e-6),
                "{want} px not in {sizes:?}"
            );
        }
        assert!(sizes.iter().all(|&s| s >= 12.5 * 0.85 - 1e-6), "{sizes:?}");
        // The chart's mapping is the SVG's: the seed-mean curve's car 10 lies inside it.
        let mean = f64s(&std, "mean");
        let (px, py) = xy(chart.to_pixel(10.0, mean[9]));
        assert!(
            (0.0..662.0).contains(&px) && (0.0..240.0).contains(&py),
            "{px} {py}"
        );
    }

    #[wasm_bindgen_test]
    fn every_xy_chart_draws_as_svg_and_a_bad_target_is_refused_by_name() {
        let out = web::PanelRun::new(panel_config("idm", 1, 1))
            .unwrap()
            .finish()
            .unwrap();
        let traces: js_sys::Array = get(&out, "traces").dyn_into().unwrap();
        let series = || {
            let tr = traces.get(1);
            let s = js_sys::Object::new();
            for key in ["t", "v", "spacing"] {
                js_sys::Reflect::set(&s, &key.into(), &get(&tr, key)).unwrap();
            }
            js_sys::Reflect::set(&s, &"label".into(), &"car 20".into()).unwrap();
            js_sys::Array::of1(&s).into()
        };
        type Draw = fn(JsValue, JsValue, JsValue) -> Result<web::Chart, JsValue>;
        let cases: [(&str, Draw); 2] = [
            ("Time (s)", web::draw_speed_time),
            ("Spacing (m)", web::draw_speed_spacing),
        ];
        for (label, draw) in cases {
            let target = svg_target(500.0, 300.0);
            draw(target.clone(), series(), JsValue::UNDEFINED).unwrap();
            let svg = get(&target, "svg").as_string().unwrap();
            parse_svg(&svg);
            assert!(svg.contains(label), "{label}");
        }
        let target = svg_target(500.0, 300.0);
        web::draw_gap_time(target.clone(), series(), 5.0, JsValue::UNDEFINED).unwrap();
        let svg = get(&target, "svg").as_string().unwrap();
        assert!(svg.contains("Gap, bumper to bumper (m)"), "gap chart");
        let traj = get(&out, "trajectories");
        let target = svg_target(640.0, 360.0);
        web::draw_trajectories(target.clone(), traj, JsValue::UNDEFINED).unwrap();
        let svg = get(&target, "svg").as_string().unwrap();
        parse_svg(&svg);
        assert!(svg.contains("<polyline"), "trajectories drawn as lines");
        // A target that is neither a canvas nor a sensible size: refused, naming the target.
        for bad in [
            JsValue::UNDEFINED,
            svg_target(0.0, 240.0),
            svg_target(1e6, 240.0),
        ] {
            let err = web::draw_std(
                bad,
                js_sys::JSON::parse(r#"[{"mean":[1,2]}]"#).unwrap(),
                JsValue::UNDEFINED,
            )
            .err()
            .expect("refused");
            assert_eq!(
                get(&err, "parameter").as_string().as_deref(),
                Some("target")
            );
        }
    }

    // ---- The core's tables reach the page unchanged (the page keeps no copy) ----

    #[wasm_bindgen_test]
    fn the_bindings_paper_experiments_are_sim_papers() {
        let js = web::scenarios::paper_experiments().unwrap();
        assert_eq!(get(&js, "seeds").as_f64(), Some(sim::paper::SEEDS as f64));
        let list: js_sys::Array = get(&js, "experiments").dyn_into().unwrap();
        let core = sim::paper::paper_experiments();
        assert_eq!(list.length() as usize, core.len());
        for (e, want) in list.iter().zip(&core) {
            assert_eq!(get(&e, "id").as_string().as_deref(), Some(want.id));
            assert_eq!(get(&e, "title").as_string().as_deref(), Some(want.title));
            let models: Vec<String> = serde_wasm_bindgen::from_value(get(&e, "models")).unwrap();
            assert_eq!(models, want.models);
            let scenario: Scenario = serde_wasm_bindgen::from_value(get(&e, "scenario")).unwrap();
            assert_eq!(scenario, want.scenario);
        }
        // And Table 1's are the reproduction's: Section 5 then Figure 7, model by model.
        let flat: Vec<(&str, Scenario)> = core
            .iter()
            .filter(|e| e.table1)
            .flat_map(|e| e.models.iter().map(|m| (*m, e.scenario.clone())))
            .collect();
        assert_eq!(flat, sim::paper::experiments());
    }

    #[wasm_bindgen_test]
    fn leader_choices_carry_the_cores_presets() {
        let list: js_sys::Array = web::scenarios::leader_choices()
            .unwrap()
            .dyn_into()
            .unwrap();
        let core = sim::paper::leader_choices();
        assert_eq!(list.length() as usize, core.len());
        for (c, want) in list.iter().zip(&core) {
            assert_eq!(get(&c, "kind").as_string().as_deref(), Some(want.kind));
            assert_eq!(get(&c, "label").as_string().as_deref(), Some(want.label));
            let preset: Option<Perturbation> =
                serde_wasm_bindgen::from_value(get(&c, "preset")).unwrap();
            assert_eq!(preset, want.preset);
        }
    }

    #[wasm_bindgen_test]
    fn ngsim_labels_name_every_problem_kind_action_and_format() {
        use platoon_lab::ngsim::{Action, Format, ProblemKind};
        let js = web::ngsim::ngsim_labels().unwrap();
        let map = |key: &str| -> std::collections::BTreeMap<String, String> {
            serde_wasm_bindgen::from_value(get(&js, key)).unwrap()
        };
        let name = |v: serde_json::Value| v.as_str().unwrap().to_string();
        let kinds = map("kinds");
        assert_eq!(kinds.len(), ProblemKind::ALL.len());
        for k in ProblemKind::ALL {
            let key = name(serde_json::to_value(k).unwrap());
            assert_eq!(kinds[&key], k.label(), "{key}");
        }
        assert_eq!(kinds["bad_number"], "not a number");
        let actions = map("actions");
        assert_eq!(actions.len(), Action::ALL.len());
        for a in Action::ALL {
            assert_eq!(actions[&name(serde_json::to_value(a).unwrap())], a.label());
        }
        let formats = map("formats");
        assert_eq!(formats["portal-csv"], Format::PortalCsv.label());
        assert_eq!(formats.len(), 2);
    }

    #[wasm_bindgen_test]
    fn a_replayed_leader_is_the_cores_resampled_series() {
        let t = [10.0, 10.25, 10.5, 11.0];
        let v = [8.0, 9.0, 9.5, 7.0];
        let base = Scenario::default();
        let js =
            web::scenarios::replay_scenario(serde_wasm_bindgen::to_value(&base).unwrap(), &t, &v)
                .unwrap();
        let got: Scenario = serde_wasm_bindgen::from_value(js).unwrap();
        let speeds = sim::scenario::resample_speeds(&t, &v, web::scenarios::FRAME_S, 1000).unwrap();
        assert_eq!(speeds.len(), 11);
        assert_eq!(got, base.replaying_leader(web::scenarios::FRAME_S, speeds));
        // An empty series is refused with the parameter named, not a panic.
        let err =
            web::scenarios::replay_scenario(serde_wasm_bindgen::to_value(&base).unwrap(), &[], &[])
                .unwrap_err();
        assert_eq!(
            get(&err, "parameter").as_string().as_deref(),
            Some("scenario.perturbation.speeds")
        );
    }

    #[wasm_bindgen_test]
    fn the_pages_csv_files_are_the_cores() {
        let spec = ModelSpec::preset("idm").unwrap();
        let scenario = Scenario {
            n_vehicles: 5,
            duration: 60.0,
            window: (10.0, 60.0),
            trajectory_interval: 7.0,
            ..Scenario::default()
        };
        let r = sim::run(&spec, &scenario, 3).unwrap();
        let tr = &r.trajectories;
        let obj = js_sys::Object::new();
        let set = |k: &str, v: JsValue| {
            js_sys::Reflect::set(&obj, &k.into(), &v).unwrap();
        };
        set("interval", tr.interval.into());
        set("cars", (tr.cars as f64).into());
        for (k, xs) in [
            ("t", &tr.t),
            ("x", &tr.x),
            ("v", &tr.v),
            ("spacing", &tr.spacing),
        ] {
            set(k, js_sys::Float64Array::from(&xs[..]).into());
        }
        let csv = web::csv::trajectories_csv(obj.into()).unwrap();
        assert_eq!(csv, sim::trajectories_csv(tr));
        assert!(csv.starts_with("t,car,x,v,spacing\n0,1,"));
        assert_eq!(csv.lines().count(), 1 + tr.t.len() * 5);
    }

    /// The properties of `@typedef {object} name` in www/worker.js (the page's description of
    /// a panel's result), in order; `[timing]`-style optional names without their brackets.
    fn typedef_properties(name: &str) -> Vec<String> {
        const WORKER_JS: &str = include_str!("../www/worker.js");
        let start = WORKER_JS
            .find(&format!("@typedef {{object}} {name}\n"))
            .unwrap_or_else(|| panic!("www/worker.js describes {name}"));
        let block = &WORKER_JS[start..];
        let block = &block[..block.find("*/").unwrap()];
        let mut names = Vec::new();
        for line in block.lines() {
            let Some(rest) = line
                .trim_start_matches([' ', '*'])
                .strip_prefix("@property {")
            else {
                continue;
            };
            // Skip the type: braces may nest.
            let mut depth = 1;
            let mut end = 0;
            for (i, c) in rest.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if depth == 0 {
                    end = i + 1;
                    break;
                }
            }
            let name = rest[end..].split_whitespace().next().unwrap();
            names.push(name.trim_matches(['[', ']']).to_string());
        }
        names
    }

    fn keys(obj: &JsValue) -> Vec<String> {
        js_sys::Object::keys(obj.unchecked_ref::<js_sys::Object>())
            .iter()
            .map(|k| k.as_string().unwrap())
            .collect()
    }

    #[wasm_bindgen_test]
    fn a_panel_result_has_the_shape_the_page_describes() {
        let out = web::PanelRun::new(panel_config("idm", 1, 2))
            .unwrap()
            .finish()
            .unwrap();
        let mut want = typedef_properties("PanelResult");
        // The worker adds its own wall time and the shared axes' extents (www/extents.js);
        // the core does not know them.
        assert_eq!(want.pop().as_deref(), Some("extents"));
        assert_eq!(want.pop().as_deref(), Some("timing"));
        assert_eq!(keys(&out), want);
        assert_eq!(
            keys(&get(&out, "summary")),
            typedef_properties("PanelSummary")
        );
        assert_eq!(
            keys(&get(&out, "trajectories")),
            typedef_properties("Trajectories")
        );
        let traces: js_sys::Array = get(&out, "traces").dyn_into().unwrap();
        assert_eq!(traces.length(), 2);
        assert_eq!(keys(&traces.get(0)), typedef_properties("Trace"));
        assert_eq!(
            keys(&get(&out, "std")),
            ["mean", "sd", "curves", "reference", "meanSpeed"]
        );
    }
    #[wasm_bindgen_test]
    fn a_candidate_scored_in_shares_of_seeds_equals_its_whole_evaluation() {
        // What the page's calibration does with one std-curve candidate: its seeds run in
        // shares (each in a worker), scored together on the main thread.
        let problem = js_sys::JSON::parse(
            r#"{"spec":{"model":"2d-idm","params":{}},"free":[{"name":"t1"},{"name":"p"}],
               "objective":{"kind":"std-curve","seeds":3,"scenario":{"n_vehicles":12,"duration":200,
               "window":[50,200],"trajectory_interval":0}}}"#,
        )
        .unwrap();
        let x = js_sys::JSON::parse("[0.6, 0.4]").unwrap();
        let whole = web::calib::evaluate_candidates(
            problem.clone(),
            js_sys::JSON::parse("[[0.6, 0.4]]").unwrap(),
        )
        .unwrap();
        let whole = js_sys::Reflect::get(&whole, &0.into()).unwrap();
        let parts = js_sys::Array::new();
        for (from, to) in [(0, 2), (2, 3)] {
            let share =
                web::calib::run_candidate_seeds(problem.clone(), x.clone(), from, to).unwrap();
            parts.push(&get(&share, "part"));
        }
        let shared = web::calib::score_seed_parts(problem.clone(), parts.into()).unwrap();
        let text = |v: &JsValue| js_sys::JSON::stringify(v).unwrap().as_string().unwrap();
        assert_eq!(text(&shared), text(&whole));
        assert!(get(&get(&shared, "std"), "rmse").as_f64().unwrap() > 0.0);
        // A candidate that cannot run comes back as its refusal, not as a share.
        let bad =
            web::calib::run_candidate_seeds(problem, js_sys::JSON::parse("[0.6]").unwrap(), 0, 3)
                .unwrap();
        let refused = get(&get(&bad, "evaluation"), "refused")
            .as_string()
            .unwrap();
        assert!(
            refused.contains("1 values for 2 free parameters"),
            "{refused}"
        );
    }
    #[wasm_bindgen_test]
    fn a_load_that_keeps_nothing_says_why_in_the_cores_words() {
        let text = include_bytes!("fixtures/ngsim/duplicate_rows.txt");
        let load = |filter: &str| {
            let options =
                js_sys::JSON::parse(&format!(r#"{{"file_name":"d.txt","filter":{filter}}}"#))
                    .unwrap();
            let mut l = web::ngsim::NgsimLoad::new(options).unwrap();
            l.feed(text).unwrap();
            l.finish().unwrap()
        };
        let none = load(r#"{"lanes":[7]}"#)
            .empty_filter()
            .expect("lane 7 keeps nothing");
        assert!(
            none.starts_with(
                "d.txt: no row on lane 7, so the filter keeps nothing; the lanes are: "
            ),
            "{none}"
        );
        assert_eq!(load("{}").empty_filter(), None);
    }
    #[wasm_bindgen_test]
    fn a_speed_field_is_the_cores_and_draws_with_its_colour_bar() {
        let req = js_sys::JSON::parse(
            r#"{"scenario":{"n_vehicles":10,"duration":120,"window":[20,120]},"seed":2,"cell":[10,100]}"#,
        )
        .unwrap();
        let spec = web::preset("idm").unwrap();
        js_sys::Reflect::set(&req, &"spec".into(), &spec).unwrap();
        let f = web::field::speed_field(req).unwrap();
        let core = platoon_lab::field::simulated_field(
            &ModelSpec::preset("idm").unwrap(),
            &Scenario {
                n_vehicles: 10,
                duration: 120.0,
                window: (20.0, 120.0),
                ..Scenario::default()
            },
            2,
            None,
            &platoon_lab::analysis::field::FieldRequest {
                cell: Some((10.0, 100.0)),
                ..Default::default()
            },
        )
        .unwrap();
        // The same document, every number the same (both written by JSON.stringify).
        let text = |v: &JsValue| js_sys::JSON::stringify(v).unwrap().as_string().unwrap();
        let native = js_sys::JSON::parse(&serde_json::to_string(&core).unwrap()).unwrap();
        assert_eq!(text(&f), text(&native), "the CLI's document");
        let target = svg_target(600.0, 400.0);
        let opts = js_sys::JSON::parse(r#"{"quantity":"flow","scale":1}"#).unwrap();
        web::field::draw_field(target.clone(), f, opts).unwrap();
        let svg = get(&target, "svg").as_string().unwrap();
        assert!(svg.contains("flow (veh/h)") && svg.contains("position (km)"));
        let bad = js_sys::JSON::parse(r#"{"cell":[0,100]}"#).unwrap();
        js_sys::Reflect::set(&bad, &"spec".into(), &spec).unwrap();
        let e = web::field::speed_field(bad).unwrap_err();
        assert_eq!(get(&e, "parameter").as_string().as_deref(), Some("cell"));
    }
}
