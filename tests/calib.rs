//! Calibration and parameter maps: recovery of known parameters (std curve and trajectory),
//! reproducibility, stopping between generations, thread-count independence, and the CLI's
//! `calibrate` / `sweep` (a cell equals a standalone `std` run bit for bit; bad input).

mod cli_common;

use cli_common::{cli, json};
use platoon_lab::analysis;
use platoon_lab::budget::Limits;
use platoon_lab::calib::{self, Axis, PlatoonFileOptions, Problem};
use platoon_lab::calib::{
    Calibration, CalibrationRequest, FreeParam, Loop, Objective, PlatoonRecord, Reference, Sets,
    StdMetric, StdObjective, Sweep, SweepRequest, TrajectoryMetric, TrajectoryObjective,
};
use platoon_lab::experiment::{SpeedColumns, SpeedUnit};
use platoon_lab::models::normal::standard_normal;
use platoon_lab::models::{EngineRng, ModelSpec};
use platoon_lab::sim::{self, Perturbation, Scenario, Start, Threads};
use rand::SeedableRng;
use serde_json::Value;

/// A small platoon: 20 cars for 400 s, std over 150–400 s (a fraction of the paper's cost).
fn small() -> Scenario {
    Scenario {
        n_vehicles: 20,
        duration: 400.0,
        window: (150.0, 400.0),
        trajectory_interval: 0.0,
        ..Scenario::default()
    }
}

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

/// A platoon behind a leader with a noisy speed (an Ornstein–Uhlenbeck wander around 12 m/s
/// plus two slow waves) replayed exactly: follower k is IDM with `specs[k − 1]`, run by the
/// engine behind the recorded speed of the car ahead, recorded every step.
fn platoon_record(specs: &[ModelSpec], seed: u64) -> PlatoonRecord {
    let dt = 0.1;
    let n = 3000;
    let mut rng = EngineRng::seed_from_u64(seed);
    let mut ou = 0.0;
    let mut ahead: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            ou = ou * 0.99 + 0.14 * standard_normal(&mut rng);
            (12.0 + 3.0 * (t / 25.0).sin() + 2.0 * (t / 7.0).sin() + ou).max(0.0)
        })
        .collect();
    let mut rec = PlatoonRecord {
        time: Vec::new(),
        speeds: vec![ahead.clone()],
        gaps: Vec::new(),
        columns: vec!["v1".into()],
        source: None,
    };
    for (k, spec) in specs.iter().enumerate() {
        let scenario = Scenario {
            n_vehicles: 2,
            leader_speed: 12.0,
            duration: (n - 1) as f64 * dt,
            window: (0.0, (n - 1) as f64 * dt),
            start: Start::Moving {
                speed: 12.0,
                spacing: 30.0,
            },
            perturbation: Perturbation::Replay {
                dt,
                speeds: ahead.clone(),
                start: 0.0,
            },
            trajectory_interval: dt,
            trace_cars: Vec::new(),
            speed_amplitude: false,
        };
        let r = sim::run(spec, &scenario, 1).unwrap();
        assert_eq!(r.collisions, 0);
        let tr = &r.trajectories;
        let len = 5.0; // IDM's L_veh: gap = spacing − 5 m.
        rec.time = tr.t.clone();
        if k == 0 {
            rec.speeds[0] = (0..tr.samples()).map(|s| tr.v[s * 2]).collect();
        }
        ahead = (0..tr.samples()).map(|s| tr.v[s * 2 + 1]).collect();
        rec.speeds.push(ahead.clone());
        rec.gaps.push(
            (0..tr.samples())
                .map(|s| tr.spacing[s * 2 + 1] - len)
                .collect(),
        );
        rec.columns.push(format!("v{}", k + 2));
    }
    for k in 0..specs.len() {
        rec.columns.push(format!("gap{}", k + 2));
    }
    rec
}

/// A 2-car platoon: one IDM follower with `spec` behind the noisy leader.
fn follower_record(spec: &ModelSpec, seed: u64) -> PlatoonRecord {
    platoon_record(std::slice::from_ref(spec), seed)
}

fn idm(a_max: f64, b: f64, d0: f64, t: f64) -> ModelSpec {
    let mut s = ModelSpec::preset("idm").unwrap();
    for (n, v) in [("a_max", a_max), ("b", b), ("d0", d0), ("t", t)] {
        s.set(n, v).unwrap();
    }
    s
}

fn trajectory_request(record: PlatoonRecord, budget: usize) -> CalibrationRequest {
    CalibrationRequest {
        spec: ModelSpec::preset("idm").unwrap(),
        free: FreeParam::parse_list("a_max=0.2:3,b=0.5:5,d0=0.5:5,t=0.5:3").unwrap(),
        objective: Objective::Trajectory(TrajectoryObjective {
            record,
            metric: TrajectoryMetric::GapRmse,
            fit_window: Some((0.0, 200.0)),
            check_window: Some((200.0, 299.9)),
            loop_mode: Loop::Open,
            sets: Sets::Shared,
            seeds: 1,
            seed: 1,
        }),
        budget,
        seed: 2,
        recheck_seeds: 20,
        population: None,
    }
}

#[test]
fn an_idm_follower_behind_a_noisy_leader_is_calibrated_back() {
    // The record is the engine's own run of IDM (a_max 1.2, b 1.8, d0 2.5, T 1.1 s) behind a
    // replayed leader, so the true set reproduces the gap to rounding (< 1e-6 m); the search
    // from the preset must get the gap within 2 cm and T, d0 within 5 %, a_max and b within 15 %
    // (the leader's moderate waves inform the comfort deceleration b least).
    let truth = idm(1.2, 1.8, 2.5, 1.1);
    let record = follower_record(&truth, 7);
    let req = trajectory_request(record, 1500);
    let problem = Problem::new(&req.spec, &req.free, &req.objective).unwrap();
    let exact = problem.evaluate(&[1.2, 1.8, 2.5, 1.1], Threads::ONE);
    assert!(exact.value < 1e-6, "the true set scores {}", exact.value);
    let mut c = Calibration::new(req).unwrap();
    c.run(Threads::ALL);
    let r = c.report(Threads::ALL).unwrap();
    let p = &r.best.params;
    assert!(r.best.value < 0.02, "fit gap RMSE {}", r.best.value);
    assert!(
        (p["t"] - 1.1).abs() < 0.055 && (p["d0"] - 2.5).abs() < 0.125,
        "{p:?}"
    );
    assert!(
        (p["a_max"] - 1.2).abs() < 0.18 && (p["b"] - 1.8).abs() < 0.27,
        "{p:?}"
    );
    let check = r.best.check.unwrap();
    assert!(check.gap_rmse < 0.05, "check gap RMSE {}", check.gap_rmse);
    // A wrong T is visibly worse on the same data.
    let off = problem.evaluate(&[1.2, 1.8, 2.5, 1.3], Threads::ONE);
    assert!(off.value > 0.5, "T off by 0.2 s scores {}", off.value);
}

#[test]
fn closed_loop_equals_open_loop_for_one_follower() {
    let record = follower_record(&idm(1.0, 2.0, 2.0, 1.2), 3);
    let mut req = trajectory_request(record, 10);
    let open = Problem::new(&req.spec, &req.free, &req.objective).unwrap();
    if let Objective::Trajectory(t) = &mut req.objective {
        t.loop_mode = Loop::Closed;
    }
    let closed = Problem::new(&req.spec, &req.free, &req.objective).unwrap();
    let x = [1.5, 2.5, 3.0, 1.0];
    assert_eq!(
        open.evaluate(&x, Threads::ONE),
        closed.evaluate(&x, Threads::ONE)
    );
}

/// Two IDM followers with different sets (the second keeps a longer time gap and standstill
/// gap and accelerates more gently) behind the noisy leader.
fn two_follower_request(sets: Sets, loop_mode: Loop, budget: usize) -> CalibrationRequest {
    let record = platoon_record(&[idm(1.2, 1.8, 2.5, 1.1), idm(0.8, 2.5, 3.5, 1.6)], 7);
    let mut req = trajectory_request(record, budget);
    if let Objective::Trajectory(t) = &mut req.objective {
        t.sets = sets;
        t.loop_mode = loop_mode;
    }
    req
}

#[test]
fn per_follower_sets_recover_each_follower_and_a_shared_set_cannot() {
    // Each follower's record is the engine's own run behind the recorded car ahead, so in open
    // loop each true set reproduces its gap to rounding; the tolerances are those of the
    // one-follower recovery above (same leader, budget and bounds per follower): the gap within
    // 2 cm, T and d0 within 5 %, a_max and b within 15 %.
    let truths = [[1.2, 1.8, 2.5, 1.1], [0.8, 2.5, 3.5, 1.6]];
    let mut c =
        Calibration::new(two_follower_request(Sets::PerFollower, Loop::Open, 1500)).unwrap();
    c.run(Threads::ALL);
    let r = c.report(Threads::ALL).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    assert_eq!(v["sets"], "per-follower");
    let followers = r.followers.as_ref().unwrap();
    assert_eq!(followers.len(), 2);
    assert_eq!(
        r.evaluations,
        followers.iter().map(|f| f.evaluations).sum::<usize>()
    );
    for (f, t) in followers.iter().zip(truths) {
        let p = &f.params;
        let fit = f.fit.unwrap();
        assert!(
            f.evaluations <= 1500 && fit.gap_rmse < 0.02,
            "car {}: {fit:?}",
            f.car
        );
        assert!(
            f.check.unwrap().gap_rmse < 0.05,
            "car {}: {:?}",
            f.car,
            f.check
        );
        let near = |name: &str, truth: f64, tol: f64| (p[name] - truth).abs() < tol * truth;
        assert!(
            near("a_max", t[0], 0.15) && near("b", t[1], 0.15),
            "car {}: {p:?}",
            f.car
        );
        assert!(
            near("d0", t[2], 0.05) && near("t", t[3], 0.05),
            "car {}: {p:?}",
            f.car
        );
    }
    // the whole platoon, each with its own set: the pooled measures a shared set is scored by
    let per = r.best.fit.unwrap();
    assert!(r.best.params.is_empty() && per.gap_rmse < 0.02, "{per:?}");
    assert_eq!(per.samples, 2 * followers[0].fit.unwrap().samples);
    // One set for both: its best pooled gap error is far above (T differs by 0.5 s, about
    // 6 m of gap at 12 m/s), whatever the search does with the same budget.
    let mut shared =
        Calibration::new(two_follower_request(Sets::Shared, Loop::Open, 1500)).unwrap();
    shared.run(Threads::ALL);
    let s = shared.report(Threads::ALL).unwrap();
    assert!(s.followers.is_none() && s.best.params.len() == 4);
    let sh = s.best.fit.unwrap();
    assert!(
        sh.gap_rmse > 0.5 && sh.gap_rmse > 20.0 * per.gap_rmse,
        "shared {} vs per follower {}",
        sh.gap_rmse,
        per.gap_rmse
    );
    // the gap series of the best sets: measured and simulated per follower, both windows
    let g = c.gap_series().unwrap();
    assert_eq!(g.cars, [2, 3]);
    let check = g.check.as_ref().unwrap();
    assert_eq!((g.fit.start, check.start), (0.0, 200.0));
    for w in [&g.fit, check] {
        assert_eq!(w.measured.len(), 2);
        for (m, s) in w.measured.iter().zip(&w.simulated) {
            assert_eq!(m.len(), s.len());
            let worst = m
                .iter()
                .zip(s)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 0.2, "simulated gap off by {worst} m");
        }
    }
}

#[test]
fn per_follower_closed_loop_follows_the_fitted_car_ahead_and_threads_do_not_matter() {
    let run = |loop_mode, threads| {
        let mut c =
            Calibration::new(two_follower_request(Sets::PerFollower, loop_mode, 200)).unwrap();
        c.run(threads);
        serde_json::to_value(c.report(threads).unwrap()).unwrap()
    };
    let open = run(Loop::Open, Threads::ONE);
    let closed = run(Loop::Closed, Threads::new(2).unwrap());
    assert_eq!(
        closed,
        run(Loop::Closed, Threads::ONE),
        "threads changed bits"
    );
    assert_eq!(open, run(Loop::Open, Threads::ALL), "threads changed bits");
    // The first follower follows the measured leader in both loops: the same search.
    assert_eq!(open["followers"][0], closed["followers"][0]);
    // The second one follows a simulated car ahead in closed loop: another problem.
    assert_ne!(open["followers"][1]["fit"], closed["followers"][1]["fit"]);
    // A stage names its follower; a closed-loop stage needs the fitted sets ahead.
    let req = two_follower_request(Sets::PerFollower, Loop::Closed, 10);
    let p = Problem::new(&req.spec, &req.free, &req.objective).unwrap();
    let e = p
        .at_stage(&platoon_lab::calib::FollowerStage {
            follower: 2,
            ahead: vec![],
        })
        .unwrap_err();
    assert!(
        e.parameter == "stage" && e.message.contains("fitted values"),
        "{e}"
    );
    let e = p
        .at_stage(&platoon_lab::calib::FollowerStage {
            follower: 3,
            ahead: vec![],
        })
        .unwrap_err();
    assert!(e.message.contains("followers 1..2"), "{e}");
    // per-follower on one follower is refused naming the option
    let mut one = trajectory_request(follower_record(&idm(1.0, 2.0, 2.0, 1.2), 3), 10);
    if let Objective::Trajectory(t) = &mut one.objective {
        t.sets = Sets::PerFollower;
    }
    let e = Calibration::new(one).unwrap_err();
    assert!(
        e.parameter == "sets" && e.message.contains("two followers"),
        "{e}"
    );
}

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

// ---- the command line ----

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

#[test]
fn cli_calibrate_prints_every_field() {
    let v = json(&[
        "calibrate",
        "--model",
        "2d-idm",
        "--reference",
        "paper",
        "--free",
        "p=0.01:0.05",
        "--seeds",
        "1",
        "--budget",
        "2",
        "--recheck-seeds",
        "1",
        "--json",
    ]);
    for key in [
        "model",
        "objective",
        "evaluations",
        "seconds",
        "best",
        "recheck",
        "history",
    ] {
        assert!(v.get(key).is_some(), "field {key}: {v}");
    }
    assert_eq!(v["evaluations"], 2);
    assert!(v["best"]["params"]["p"].as_f64().is_some());
    assert!(v["best"]["rmse"].as_f64().unwrap() > 0.0);
    assert!(v["best"]["rmspe"].as_f64().is_some());
    assert_eq!(v["recheck"]["seeds"], 1);
    assert!(
        v["recheck"]["rmse"].as_f64().is_some() && v["recheck"]["rmse_per_seed"]["sd"].is_number()
    );
    assert!(v["recheck"]["rmse_ci95"]
        .as_array()
        .is_some_and(|a| a.len() == 2));
    let h = v["history"].as_array().unwrap();
    assert!(h[0]["evaluations"].is_number() && h[0]["best"].is_number());
}

#[test]
fn cli_calibrate_per_follower_gives_each_follower_its_set_and_errors() {
    let rec = platoon_record(&[idm(1.2, 1.8, 2.5, 1.1), idm(0.8, 2.5, 3.5, 1.6)], 7);
    let path = std::env::temp_dir().join(format!("calib-followers-{}.csv", std::process::id()));
    let mut text = String::from("t,v1,v2,v3,gap2,gap3\n");
    for j in 0..rec.time.len() {
        text += &format!(
            "{},{},{},{},{},{}\n",
            rec.time[j],
            rec.speeds[0][j],
            rec.speeds[1][j],
            rec.speeds[2][j],
            rec.gaps[0][j],
            rec.gaps[1][j]
        );
    }
    std::fs::write(&path, text).unwrap();
    let args = |threads: &'static str| {
        vec![
            "calibrate",
            "--model",
            "idm",
            "--platoon",
            path.to_str().unwrap(),
            "--time-col",
            "t",
            "--speed-cols",
            "v1,v2,v3",
            "--gap-cols",
            "gap2,gap3",
            "--fit-window",
            "0:200",
            "--check-window",
            "200:299",
            "--free",
            "a_max=0.2:3,b=0.5:5,d0=0.5:5,t=0.5:3",
            "--sets",
            "per-follower",
            "--budget",
            "40",
            "--threads",
            threads,
            "--json",
        ]
    };
    let mut v = json(&args("1"));
    let mut w = json(&args("2"));
    std::fs::remove_file(&path).unwrap();
    assert_eq!(v["sets"], "per-follower");
    assert_eq!(v["evaluations"], 80, "40 per follower");
    let f = v["followers"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    for (k, f) in f.iter().enumerate() {
        assert_eq!(
            (f["follower"].as_u64(), f["car"].as_u64()),
            (Some(k as u64 + 1), Some(k as u64 + 2))
        );
        assert_eq!(f["evaluations"], 40);
        assert_eq!(f["params"].as_object().unwrap().len(), 4);
        for win in ["fit", "check"] {
            assert!(f[win]["gap_rmse"].as_f64().unwrap() >= 0.0, "{win}: {f}");
        }
    }
    assert!(
        v["best"]["fit"]["gap_rmse"].as_f64().is_some()
            && v["best"]["check"]["theil_u"].is_number()
    );
    v["seconds"] = Value::Null;
    w["seconds"] = Value::Null;
    assert_eq!(v, w, "--threads 1 and 2 differ");
}

const PAIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/openacc-pair-050719-platoon1-f3.csv"
);

#[test]
fn cli_calibrate_a_real_follower() {
    assert!(
        std::path::Path::new(PAIR).exists(),
        "{PAIR} is missing (tests/data is part of the repository)"
    );
    let v = json(&[
        "calibrate",
        "--model",
        "idm",
        "--platoon",
        PAIR,
        "--time-col",
        "t",
        "--speed-cols",
        "v_leader,v_follower",
        "--gap-cols",
        "spacing",
        "--unit",
        "m/s",
        "--fit-window",
        "100:1000",
        "--check-window",
        "1000:1500",
        "--free",
        "a_max,b,d0,t",
        "--budget",
        "60",
        "--json",
    ]);
    assert_eq!(v["objective"], "gap-rmse");
    for w in ["fit", "check"] {
        for key in ["gap_rmse", "speed_rmse", "gap_rmspe", "theil_u"] {
            assert!(v["best"][w][key].as_f64().unwrap() >= 0.0, "{w}.{key}");
        }
    }
    // The calibrated set's printed scores are what the library gives for its printed
    // parameters on the same file and windows. The preset IDM (scored the same way) is about
    // 11.5 m off this pair's gap over the fit window; the fit must bring that down to within a
    // few metres (measured: 2.5 m), and do as well on the check window it never saw (measured:
    // 2.0 m, the preset 13.0 m).
    let names = ["a_max", "b", "d0", "t"];
    let score = |x: &[f64], window: (f64, f64)| {
        let record = calib::platoon_file(
            std::path::Path::new(PAIR),
            PlatoonFileOptions {
                file_name: String::new(),
                time_column: "t".into(),
                speed_columns: SpeedColumns::parse("v_leader,v_follower"),
                gap_columns: Some(SpeedColumns::parse("spacing")),
                position_columns: None,
                unit: SpeedUnit::MetresPerSecond,
            },
            &Limits::current(),
        )
        .unwrap();
        let objective = Objective::Trajectory(TrajectoryObjective {
            record,
            metric: TrajectoryMetric::GapRmse,
            fit_window: Some(window),
            check_window: None,
            loop_mode: Loop::Open,
            sets: Sets::Shared,
            seeds: 1,
            seed: 1,
        });
        let free = FreeParam::parse_list(&names.join(",")).unwrap();
        let problem = Problem::new(&ModelSpec::preset("idm").unwrap(), &free, &objective).unwrap();
        problem.evaluate(x, Threads::ONE).value
    };
    let preset = ModelSpec::preset("idm").unwrap();
    let start: Vec<f64> = names.iter().map(|n| preset.get(n).unwrap()).collect();
    let fitted: Vec<f64> = names
        .iter()
        .map(|n| v["best"]["params"][n].as_f64().unwrap())
        .collect();
    let (fit, check) = (
        v["best"]["fit"]["gap_rmse"].as_f64().unwrap(),
        v["best"]["check"]["gap_rmse"].as_f64().unwrap(),
    );
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.max(1.0);
    assert!(close(score(&fitted, (100.0, 1000.0)), fit), "{v}");
    assert!(close(score(&fitted, (1000.0, 1500.0)), check), "{v}");
    let (preset_fit, preset_check) = (
        score(&start, (100.0, 1000.0)),
        score(&start, (1000.0, 1500.0)),
    );
    assert!(
        fit < 5.0 && fit < 0.5 * preset_fit,
        "fit gap RMSE {fit} m, the preset's {preset_fit} m"
    );
    assert!(
        check < 5.0 && check < 0.5 * preset_check,
        "check gap RMSE {check} m, the preset's {preset_check} m"
    );
}

#[test]
fn cli_bad_input_is_named_and_nothing_runs() {
    let dir = std::env::temp_dir().join(format!("calib-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let nan = dir.join("nan.csv");
    std::fs::write(&nan, "car,std\n1,0.1\n2,NaN\n3,0.4\n").unwrap();
    let short = dir.join("short.csv");
    std::fs::write(&short, "car,std\n1,0.1\n2,0.2\n").unwrap();
    let pl = dir.join("platoon.csv");
    let mut text = String::from("t,v1,v2,gap\n");
    for i in 0..50 {
        text += &format!("{},{},{},20\n", i as f64 * 0.1, 10.0, 10.0);
    }
    std::fs::write(&pl, text).unwrap();
    let (nan, short, pl) = (
        nan.to_str().unwrap(),
        short.to_str().unwrap(),
        pl.to_str().unwrap(),
    );
    let std_case = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = vec!["calibrate", "--model", "2d-idm", "--reference", "paper"];
        a.extend_from_slice(extra);
        a
    };
    let plat = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = vec![
            "calibrate",
            "--model",
            "idm",
            "--platoon",
            pl,
            "--time-col",
            "t",
            "--unit",
            "m/s",
            "--free",
            "t",
        ];
        a.extend_from_slice(extra);
        a
    };
    // The two-car record's columns, and more flags.
    let plat_v1_v2_gap = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = plat(&["--speed-cols", "v1,v2", "--gap-cols", "gap"]);
        a.extend_from_slice(extra);
        a
    };
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (std_case(&["--free", "t9"]), &["t9", "unknown parameter"]),
        (
            std_case(&["--free", "p=0:2"]),
            &["`p`", "outside the allowed range"],
        ),
        (std_case(&["--free", "t2=3:1"]), &["`t2`", "reversed"]),
        (
            std_case(&["--free", "p", "--budget", "0"]),
            &["budget", "at least 1"],
        ),
        (
            vec![
                "calibrate",
                "--model",
                "2d-idm",
                "--reference",
                nan,
                "--free",
                "p",
            ],
            &["nan.csv:3", "NaN"],
        ),
        (
            vec![
                "calibrate",
                "--model",
                "2d-idm",
                "--reference",
                short,
                "--free",
                "p",
            ],
            &["short.csv", "it needs 3 to"],
        ),
        (plat(&["--speed-cols", "v1,v2"]), &["gap columns"]),
        (
            plat_v1_v2_gap(&["--fit-window", "1-3"]),
            &["--fit-window", "'1-3' is not a window A:B"],
        ),
        (
            std_case(&["--free", "p", "--sets", "per-follower"]),
            &["--sets per-follower", "trajectory objective (--platoon)"],
        ),
        (
            plat_v1_v2_gap(&["--sets", "each"]),
            &["--sets each", "shared or per-follower"],
        ),
        (
            plat_v1_v2_gap(&["--sets", "per-follower"]),
            &["sets", "at least two followers"],
        ),
        (
            plat(&["--speed-cols", "v1,v3", "--gap-cols", "gap"]),
            &["no speed column 'v3'"],
        ),
        (
            plat(&["--speed-cols", "v1,v2", "--gap-cols", "gip"]),
            &["no gap column", "gap"],
        ),
        (
            plat_v1_v2_gap(&["--fit-window", "1:9"]),
            &["fit_window", "inside the record 0:4.9"],
        ),
        (
            plat_v1_v2_gap(&["--check-window", "3:2"]),
            &["check_window"],
        ),
        (
            vec![
                "sweep",
                "--model",
                "2d-idm",
                "--x",
                "t1=1:0.5:3",
                "--seeds",
                "1",
            ],
            &["`t1`", "on the x axis is reversed"],
        ),
        (
            vec![
                "sweep", "--model", "2d-idm", "--x", "t1=0:1:3", "--y", "q=0:1:3", "--seeds", "1",
            ],
            &["`q`", "on the y axis: unknown parameter"],
        ),
        (
            vec![
                "sweep",
                "--model",
                "2d-idm",
                "--x",
                "t1=0.5:2:20000",
                "--seeds",
                "1",
            ],
            &["`t1`", "20000 values on the x axis; an axis has 1 to 1000"],
        ),
        (
            std_case(&["--free", "p", "--budget", "1000000"]),
            &[
                "budget",
                "1000000 evaluations",
                "limit of",
                "--limit evaluations=N",
            ],
        ),
        (
            std_case(&["--free", "p", "--budget", "4000", "--seeds", "900"]),
            &["calibrate", "vehicle-updates", "--limit updates=N"],
        ),
        (
            vec![
                "sweep",
                "--model",
                "2d-idm",
                "--x",
                "t1=0:1:200",
                "--y",
                "t2=0:2:200",
                "--seeds",
                "1",
            ],
            &["cells", "40000", "--limit cells=N"],
        ),
    ];
    for (args, needles) in cases {
        let (code, stdout, stderr) = cli(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stdout.is_empty(), "{args:?} printed {stdout}");
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: `{n}` not in {stderr}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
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
