//! Paired comparisons on common seeds (calib::compare): each run's numbers against an
//! independent ensemble on the same seeds, the verdicts of cases whose answer is known, and
//! reproducibility across reruns and thread counts.

use platoon_lab::analysis::paper_reference;
use platoon_lab::calib::{CompareRequest, CompareRun, Comparison, PairVerdict};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, Scenario, Threads};

fn run(label: &str, model: &str, set: &[(&str, f64)]) -> CompareRun {
    let mut spec = ModelSpec::preset(model).unwrap();
    for (n, v) in set {
        spec.set(n, *v).unwrap();
    }
    CompareRun {
        label: label.into(),
        spec,
    }
}

fn request(runs: Vec<CompareRun>, seeds: usize) -> CompareRequest {
    CompareRequest {
        runs,
        seeds,
        ..CompareRequest::default()
    }
}

/// The 2D-IDM's set calibrated to the paper's curve (README's calibrated Table 1, rounded).
const CALIBRATED_2D_IDM: [(&str, f64); 3] = [("t1", 0.467), ("t2", 1.212), ("p", 0.0164)];

#[test]
fn a_run_against_itself_differs_by_nothing_and_ties() {
    let r = request(vec![run("a", "2d-idm", &[]), run("b", "2d-idm", &[])], 6);
    let out = Comparison::new(r).unwrap().run(Threads::ALL).unwrap();
    assert_eq!(out.runs[0].rmse_per_seed, out.runs[1].rmse_per_seed);
    let p = &out.pairs[0];
    assert_eq!((p.a, p.b, p.diff_mean, p.ci95), (0, 1, 0.0, [0.0, 0.0]));
    assert_eq!(p.verdict, PairVerdict::Tie);
    assert_eq!((p.table1.diff, p.table1.ci95), (0.0, [0.0, 0.0]));
    assert_eq!(p.table1.verdict, PairVerdict::Tie);
}

#[test]
fn each_runs_scores_are_an_independent_ensembles_on_the_same_seeds() {
    // The run's RMSE per seed against a one-seed ensemble per seed (sim::run_ensemble, not the
    // batch the comparison uses) and the seed-mean curve's RMSE computed here by eq. (23).
    let k = 5;
    let r = CompareRequest {
        seed: 7,
        ..request(
            vec![
                run("idm", "2d-idm", &[]),
                run("cal", "2d-idm", &CALIBRATED_2D_IDM),
            ],
            k,
        )
    };
    let scenario: Scenario = r.scenario.clone();
    let out = Comparison::new(r.clone())
        .unwrap()
        .run(Threads::ALL)
        .unwrap();
    let reference = paper_reference(scenario.n_vehicles);
    let rmse = |x: &[f64]| {
        let s: f64 = x
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        (s / x.len() as f64).sqrt()
    };
    for (i, cr) in r.runs.iter().enumerate() {
        let seeds = sim::seeds(7, k);
        let curves: Vec<Vec<f64>> = seeds
            .iter()
            .map(|&s| sim::run_ensemble(&cr.spec, &scenario, &[s]).unwrap().mean)
            .collect();
        let per_seed: Vec<f64> = curves.iter().map(|c| rmse(c)).collect();
        assert_eq!(out.runs[i].rmse_per_seed, per_seed, "run {i}");
        let all = sim::run_ensemble(&cr.spec, &scenario, &seeds).unwrap();
        assert_eq!(out.runs[i].rmse, rmse(&all.mean), "run {i}");
    }
    let d: Vec<f64> = (0..k)
        .map(|s| out.runs[0].rmse_per_seed[s] - out.runs[1].rmse_per_seed[s])
        .collect();
    let mean = d.iter().sum::<f64>() / k as f64;
    assert!((out.pairs[0].diff_mean - mean).abs() < 1e-15);
    let [lo, hi] = out.pairs[0].ci95;
    let (min, max) = d
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    // A bootstrap mean lies between the smallest and the largest difference.
    assert!(min <= lo && lo <= hi && hi <= max, "{min} {lo} {hi} {max}");
    // Table 1's measure: the difference of the two seed-mean curves' RMSEs (computed above
    // from independent ensembles), with an interval over resampled seeds.
    let t = &out.pairs[0].table1;
    assert_eq!(t.diff, out.runs[0].rmse - out.runs[1].rmse);
    assert!(t.ci95[0] <= t.ci95[1], "{t:?}");
}

#[test]
fn the_calibrated_2d_idm_beats_the_preset_with_an_interval_excluding_zero() {
    // Preset 0.48 m/s against calibrated 0.06 m/s on the paper's scenario (README): a gap of
    // about three per-seed s.d.'s of the difference, so 20 seeds separate them on any seeds.
    for first in [1, 101, 1001] {
        let r = CompareRequest {
            seed: first,
            ..request(
                vec![
                    run("preset", "2d-idm", &[]),
                    run("calibrated", "2d-idm", &CALIBRATED_2D_IDM),
                ],
                20,
            )
        };
        let out = Comparison::new(r).unwrap().run(Threads::ALL).unwrap();
        let p = &out.pairs[0];
        assert_eq!(p.verdict, PairVerdict::BBetter, "seeds from {first}: {p:?}");
        assert!(p.ci95[0] > 0.0 && p.diff_mean > 0.2, "{p:?}");
        // On Table 1's measure too: 0.48 against 0.06 m/s.
        assert_eq!(p.table1.verdict, PairVerdict::BBetter, "{p:?}");
        assert!(p.table1.ci95[0] > 0.2, "{p:?}");
        assert!(out.runs[1].rmse < out.runs[0].rmse);
    }
}

#[test]
fn the_report_is_identical_on_rerun_and_for_any_thread_count() {
    let r = request(
        vec![
            run("a", "kkw", &[]),
            run("b", "sdam", &[]),
            run("c", "insensitive", &[]),
        ],
        8,
    );
    let c = Comparison::new(r).unwrap();
    let one = c.run(Threads::ONE).unwrap();
    let two = c
        .run(Threads::new(2.min(sim::batch::available_threads())).unwrap())
        .unwrap();
    assert_eq!(one, c.run(Threads::ONE).unwrap());
    assert_eq!(one, two);
    // Run by run, as the page's workers do, then reported: the same report.
    let parts: Vec<_> = (0..3).map(|i| c.run_curves(i).unwrap()).collect();
    assert_eq!(c.report(&parts).unwrap(), one);
    assert_eq!(c.run_curves(3).unwrap_err().parameter, "run");
    assert_eq!(c.report(&parts[..2]).unwrap_err().parameter, "curves");
    // Every pair, a < b, in order.
    let pairs: Vec<(usize, usize)> = one.pairs.iter().map(|p| (p.a, p.b)).collect();
    assert_eq!(pairs, [(0, 1), (0, 2), (1, 2)]);
    // A different bootstrap seed moves the interval, not the runs.
    let other = Comparison::new(CompareRequest {
        bootstrap_seed: 2,
        ..c.request.clone()
    })
    .unwrap()
    .run(Threads::ONE)
    .unwrap();
    assert_eq!(other.runs, one.runs);
    assert_ne!(other.pairs[0].ci95, one.pairs[0].ci95);
}

#[test]
fn bad_requests_are_refused_naming_the_field() {
    let two = || vec![run("a", "idm", &[]), run("b", "ovm", &[])];
    let refused = |r: CompareRequest| Comparison::new(r).unwrap_err();
    let e = refused(request(vec![run("a", "idm", &[])], 10));
    assert_eq!(e.parameter, "runs");
    assert!(e.message.contains("at least two"), "{e}");
    let e = refused(request(two(), 1));
    assert_eq!(e.parameter, "seeds");
    assert!(e.message.contains("at least 2"), "{e}");
    let e = refused(CompareRequest {
        from_car: 3,
        ..request(two(), 10)
    });
    assert_eq!(e.parameter, "from_car");
    let e = refused(CompareRequest {
        resamples: 5,
        ..request(two(), 10)
    });
    assert_eq!(e.parameter, "resamples");
    assert!(e.message.contains("100 to 100000"), "{e}");
    let many: Vec<CompareRun> = (0..13).map(|i| run(&format!("r{i}"), "idm", &[])).collect();
    assert_eq!(refused(request(many, 10)).parameter, "runs");
    // A parameter outside its range, as a JSON request can carry it (not checked by serde).
    let bad: ModelSpec = serde_json::from_str(r#"{"model":"idm","params":{"b":-1}}"#).unwrap();
    let e = refused(request(
        vec![
            run("a", "idm", &[]),
            CompareRun {
                label: "bad".into(),
                spec: bad,
            },
        ],
        10,
    ));
    assert_eq!(e.parameter, "runs[1].b", "{e}");
    assert!(e.message.contains("(bad)"), "{e}");
    let e = refused(CompareRequest {
        reference: platoon_lab::calib::Reference::Curve(vec![1.0, 2.0]),
        ..request(two(), 10)
    });
    assert_eq!(e.parameter, "reference");
    let json = r#"{"runs":[],"seeds":10,"colour":1}"#;
    let e = serde_json::from_str::<CompareRequest>(json).unwrap_err();
    assert!(e.to_string().contains("colour"), "{e}");
}
