//! The speed field's time in the browser (the target: at most 2× the native time): the
//! paper's 95-car, 1500 s IDM run recorded at the model's step, then its field, each timed
//! with the page's clock (`performance.now()`), median of 7. Run:
//! `CHROMEDRIVER=/usr/bin/chromedriver cargo test --profile ci --target wasm32-unknown-unknown --test web_field_bench -- --nocapture`.

#[cfg(target_arch = "wasm32")]
mod browser {
    use platoon_lab::analysis::field::FieldRequest;
    use platoon_lab::models::ModelSpec;
    use platoon_lab::sim::Scenario;
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    fn now() -> f64 {
        js_sys::Date::now()
    }

    #[wasm_bindgen_test]
    fn the_field_of_the_paper_s_run_is_timed() {
        let spec = ModelSpec::preset("idm").unwrap();
        let scenario = Scenario::default();
        let request = FieldRequest::default();
        let (mut runs, mut fields) = (Vec::new(), Vec::new());
        for _ in 0..7 {
            let t0 = now();
            let r = platoon_lab::field::field_run(&spec, &scenario, 1, None, &request).unwrap();
            let t1 = now();
            let f = platoon_lab::field::run_field(&r, &request).unwrap();
            let t2 = now();
            assert_eq!(f.field.t_edges.len(), 151);
            runs.push(t1 - t0);
            fields.push(t2 - t1);
        }
        runs.sort_by(f64::total_cmp);
        fields.sort_by(f64::total_cmp);
        console_log!(
            "speed field in the browser: run {} ms, field {} ms (medians of 7; field {}–{} ms)",
            runs[3],
            fields[3],
            fields[0],
            fields[6]
        );
    }
}
