//! Calibration to a std curve: a model's own curve is calibrated back, the same seed gives the
//! same result for any thread count, stopping keeps the best, and a candidate scored from
//! shares of its seeds equals its whole evaluation.

mod calib_common;

use calib_common::*;
use platoon_lab::analysis;
use platoon_lab::calib::{self, Problem};
use platoon_lab::calib::{
    Calibration, CalibrationRequest, FreeParam, Objective, Reference, StdMetric, StdObjective,
};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, Threads};

fn two_d_idm(t1: f64, t2: f64, p: f64) -> ModelSpec {
    let mut s = ModelSpec::preset("2d-idm").unwrap();
    s.set("t1", t1).unwrap();
    s.set("t2", t2).unwrap();
    s.set("p", p).unwrap();
    s
}

fn std_request(reference: Vec<f64>, free: &str, budget: usize, seed: u64) -> CalibrationRequest {
    CalibrationRequest {
        spec: ModelSpec::preset("2d-idm").unwrap(),
        free: FreeParam::parse_list(free).unwrap(),
        objective: Objective::StdCurve(StdObjective {
            reference: Reference::Curve(reference),
            metric: StdMetric::Rmse,
            from_car: 1,
            seeds: 4,
            seed: 1,
            scenario: small(),
        }),
        budget,
        seed,
        recheck_seeds: 4,
        population: None,
    }
}

/// The seed-mean curve of `spec` on the small scenario with seeds 1..=4 (the objective's).
fn model_curve(spec: &ModelSpec) -> Vec<f64> {
    sim::run_ensemble(spec, &small(), &sim::seeds(1, 4))
        .unwrap()
        .mean
}

#[test]
fn a_std_curve_of_the_model_itself_is_calibrated_back() {
    // Reference: 2D-IDM with t1 = 0.8 s, t2 = 1.4 s on the objective's own seeds, so the true
    // parameters score exactly 0 (common random numbers). Starting from the preset (t1 0.5,
    // t2 1.9), the search must find a set within 0.03 m/s of that and within 0.1 s of the
    // truth in each time gap: a miss of 0.1 s in t1 moves the curve by ~0.1 m/s here.
    let truth = two_d_idm(0.8, 1.4, 0.015);
    let reference = model_curve(&truth);
    let mut c = Calibration::new(std_request(
        reference.clone(),
        "t1=0.2:1.5,t2=0.5:2.5",
        200,
        3,
    ))
    .unwrap();
    c.run(Threads::ALL);
    let best = c.best().unwrap();
    assert!(best.value < 0.03, "best RMSE {}", best.value);
    let (t1, t2) = (best.params[0].1, best.params[1].1);
    assert!(
        (t1 - 0.8).abs() < 0.1 && (t2 - 1.4).abs() < 0.1,
        "t1 {t1}, t2 {t2}"
    );
    // The reported RMSE is the objective: the seed-mean curve's RMSE against the reference.
    let spec = best.spec(&ModelSpec::preset("2d-idm").unwrap());
    let direct = analysis::rmse(&model_curve(&spec), &reference).unwrap();
    assert_eq!(direct, best.value);
    // The objective's seed-mean curve is the ensemble's bit for bit (one way to run K seeds).
    let x: Vec<f64> = best.params.iter().map(|p| p.1).collect();
    let eval = c.problem.evaluate(&x, Threads::new(2).unwrap());
    let e = sim::run_ensemble(&spec, &small(), &sim::seeds(1, 4)).unwrap();
    let std = eval.std.expect("a std-curve score");
    assert_eq!(std.mean, e.mean);
    assert_eq!(std.collisions, e.runs.total_collisions());
    assert_eq!(eval.value, best.value);
    // Fresh seeds: 5..=8, disjoint from the fit seeds 1..=4. The re-check is an ensemble of
    // the best set on those seeds scored against the same reference, computed here by hand:
    // RMSE of the seed-mean curve (eq. 23), each seed's own RMSE with their mean and sample s.d.
    let r = c.recheck(Threads::ALL).unwrap();
    assert_eq!((r.seeds, r.first_seed), (4, 5));
    assert_eq!(c.recheck_seeds(), vec![5, 6, 7, 8]);
    let fresh = sim::run_ensemble(&spec, &small(), &sim::seeds(5, 4)).unwrap();
    let rmse = |x: &[f64]| {
        let s: f64 = x.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum();
        (s / reference.len() as f64).sqrt()
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert!(close(r.rmse, rmse(&fresh.mean)), "{r:?}");
    let per_seed: Vec<f64> = fresh.runs.curves.iter().map(|c| rmse(c)).collect();
    let m = per_seed.iter().sum::<f64>() / 4.0;
    let sd = (per_seed.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 3.0).sqrt();
    assert!(
        close(r.rmse_per_seed.mean, m) && close(r.rmse_per_seed.sd, sd),
        "{r:?} vs {per_seed:?}"
    );
    assert_eq!(r.collisions, fresh.runs.total_collisions());
    // The leader's reference std is 0, so RMSPE (which divides by it) is undefined.
    assert_eq!(reference[0], 0.0);
    assert!(r.rmspe.is_nan());
    // Fresh seeds differ from the fit seeds: the re-check is not the fit's value again (it is
    // above it here: the fit seeds reproduce the reference exactly at the truth).
    assert_ne!(r.rmse, best.value);
    assert!(r.rmse > best.value && r.rmse < 0.2, "{r:?}");
    // The interval of the seed-mean RMSE: the seeded percentile bootstrap over the 4 fresh
    // seeds, each resample's mean curve averaged here by hand and scored by `rmse`.
    let want = calib::bootstrap::interval(4, 2000, 1, |idx| {
        let mean: Vec<f64> = (0..reference.len())
            .map(|car| idx.iter().map(|&k| fresh.runs.curves[k][car]).sum::<f64>() / 4.0)
            .collect();
        rmse(&mean)
    });
    assert!(
        close(r.rmse_ci95[0], want[0]) && close(r.rmse_ci95[1], want[1]),
        "{r:?} vs {want:?}"
    );
    assert!(r.rmse_ci95[0] < r.rmse && r.rmse < r.rmse_ci95[1], "{r:?}");
    assert_eq!((r.interval.resamples, r.interval.seed), (2000, 1));
    // The page's path: the fresh seeds run in two shares elsewhere, re-checked from the parts.
    let rc = Problem::new(
        &c.request.spec,
        &c.request.free,
        &match &c.request.objective {
            Objective::StdCurve(o) => Objective::StdCurve(StdObjective {
                seed: 5,
                seeds: 4,
                ..o.clone()
            }),
            _ => unreachable!(),
        },
    )
    .unwrap();
    let parts: Vec<_> = [(0, 2), (2, 4)]
        .iter()
        .map(|&(a, b)| rc.run_part(&x, a..b).unwrap())
        .collect();
    // (compared as printed: RMSPE is NaN here, and NaN != NaN)
    let page = rc.recheck_parts(&parts).unwrap().unwrap();
    assert_eq!(format!("{page:?}"), format!("{r:?}"));
    assert!(rc.recheck_parts(&parts[1..]).is_err(), "a share missing");
}

#[test]
fn same_seed_same_result_for_any_thread_count_and_stopping_keeps_the_best() {
    let reference = model_curve(&two_d_idm(0.7, 1.6, 0.02));
    let run = |seed: u64, threads: Threads| {
        let mut c = Calibration::new(std_request(reference.clone(), "t1,t2,p", 40, seed)).unwrap();
        c.run(threads);
        // As JSON: NaN (the RMSPE against a leader std of 0) prints as null and compares equal.
        serde_json::to_value(c.report(threads).unwrap()).unwrap()
    };
    let a = run(5, Threads::ONE);
    assert_eq!(run(5, Threads::new(2).unwrap()), a);
    assert_eq!(run(5, Threads::ALL), a);
    assert_ne!(run(6, Threads::ONE)["history"], a["history"]);
    assert_eq!(a["evaluations"], 40);

    // Stop after three generations: the best is the smallest value told so far.
    let mut c = Calibration::new(std_request(reference.clone(), "t1,t2,p", 400, 5)).unwrap();
    let mut told = Vec::new();
    for _ in 0..3 {
        let cands = c.ask();
        let evals = c.problem.evaluate_many(&cands, Threads::ALL);
        told.extend(evals.iter().map(|e| e.value));
        c.tell_evaluations(&evals);
    }
    let best = c.best().unwrap();
    assert_eq!(
        best.value,
        told.iter().copied().fold(f64::INFINITY, f64::min)
    );
    assert_eq!(c.history().last().unwrap().best, best.value);
    assert!(!c.is_done());
    // Its evaluation is what a worker computes for those parameters on its own.
    let values: Vec<f64> = best.params.iter().map(|p| p.1).collect();
    assert_eq!(
        platoon_lab::calib::evaluate(&c.problem, &values).value,
        best.value
    );
}

#[test]
fn a_candidate_scored_from_shares_of_its_seeds_equals_its_whole_evaluation() {
    // The page spreads one candidate's seeds over its workers and scores the shares on the
    // main thread: every number must be the whole evaluation's (curves, per-seed spread,
    // concavity, collisions), at mid and at large p.
    let reference = model_curve(&two_d_idm(0.7, 1.2, 0.05));
    let req = std_request(reference, "t1,t2,p", 40, 1);
    let problem = Problem::new(&req.spec, &req.free, &req.objective).unwrap();
    for params in [[0.6, 1.5, 0.3], [0.1, 0.4, 0.9]] {
        let whole = problem.evaluate(&params, Threads::ONE);
        let parts: Vec<_> = [0..1, 1..3, 3..4]
            .into_iter()
            .map(|r| problem.run_part(&params, r).unwrap())
            .collect();
        let shared = problem.score_parts(&parts).unwrap();
        assert_eq!(
            serde_json::to_string(&shared).unwrap(),
            serde_json::to_string(&whole).unwrap()
        );
        // Shares that are not the seeds in order, or not all of them, are refused by name.
        let swapped = [parts[1].clone(), parts[0].clone(), parts[2].clone()];
        let e = problem.score_parts(&swapped).unwrap_err();
        assert_eq!(e.parameter, "parts");
        assert!(
            e.to_string()
                .contains("seeds [2, 3] came where seeds [1, 2] were due"),
            "{e}"
        );
        let e = problem.score_parts(&parts[..2]).unwrap_err();
        assert!(
            e.to_string().contains("the shares hold 3 of the 4 seeds"),
            "{e}"
        );
    }
    // A share outside the seeds, or empty, is the candidate's refusal; so is a set that cannot
    // run (too few values).
    for bad in [3..5, 2..2] {
        let e = problem.run_part(&[0.6, 1.5, 0.3], bad).unwrap_err();
        assert!(
            e.refused
                .as_deref()
                .unwrap()
                .contains("a share is a non-empty range inside 0..4"),
            "{:?}",
            e.refused
        );
    }
    let e = problem.run_part(&[0.6, 1.5], 0..4).unwrap_err();
    assert!(e
        .refused
        .as_deref()
        .unwrap()
        .contains("2 values for 3 free parameters"));
}
