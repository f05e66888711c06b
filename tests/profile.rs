//! Identifiability of calibrations: profiles, intervals and verdicts of real
//! fits — an IDM follower generated with known parameters is `determined` with each true value
//! inside its interval; a desired speed the data never reaches is `unidentified`; a bound short
//! of the truth is `at bound`; the std curve's threshold is the standard error of the RMSE over
//! the fit seeds; the same profiles on rerun and for any thread count; work bounded first.

use platoon_lab::calib::profile::{
    BestSet, Bound, ProfileMode, ProfileOptions, ProfileReport, Profiler, ThresholdKind, Verdict,
};
use platoon_lab::calib::{
    Calibration, CalibrationRequest, FreeParam, Loop, Objective, PlatoonRecord, Problem, Reference,
    Sets, StdMetric, StdObjective, TrajectoryMetric, TrajectoryObjective,
};
use platoon_lab::models::normal::standard_normal;
use platoon_lab::models::{EngineRng, ModelSpec};
use platoon_lab::sim::{self, Perturbation, Scenario, Start, Threads};
use rand::SeedableRng;

/// One IDM follower with `spec` behind a leader with a noisy speed (an Ornstein–Uhlenbeck
/// wander around 12 m/s plus two slow waves), run by the engine and recorded every 0.1 s; the
/// recorded gap carries Gaussian measurement noise of s.d. `noise` m (seeded), as a real
/// record does, so the best fit scores about `noise` and not 0.
fn follower_record(spec: &ModelSpec, noise: f64, seed: u64) -> PlatoonRecord {
    let dt = 0.1;
    let n = 3000;
    let mut rng = EngineRng::seed_from_u64(seed);
    let mut ou = 0.0;
    let leader: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            ou = ou * 0.99 + 0.14 * standard_normal(&mut rng);
            (12.0 + 3.0 * (t / 25.0).sin() + 2.0 * (t / 7.0).sin() + ou).max(0.0)
        })
        .collect();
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
            speeds: leader,
            start: 0.0,
        },
        trajectory_interval: dt,
        trace_cars: Vec::new(),
        speed_amplitude: false,
    };
    let r = sim::run(spec, &scenario, 1).unwrap();
    assert_eq!(r.collisions, 0);
    let tr = &r.trajectories;
    let s = tr.samples();
    PlatoonRecord {
        time: tr.t.clone(),
        speeds: vec![
            (0..s).map(|k| tr.v[k * 2]).collect(),
            (0..s).map(|k| tr.v[k * 2 + 1]).collect(),
        ],
        // IDM's vehicle length is 5 m: gap = spacing − 5.
        gaps: vec![(0..s)
            .map(|k| tr.spacing[k * 2 + 1] - 5.0 + noise * standard_normal(&mut rng))
            .collect()],
        columns: vec!["v1".into(), "v2".into(), "gap2".into()],
        source: None,
    }
}

fn idm(values: &[(&str, f64)]) -> ModelSpec {
    let mut s = ModelSpec::preset("idm").unwrap();
    for (n, v) in values {
        s.set(n, *v).unwrap();
    }
    s
}

const TRUTH: [(&str, f64); 4] = [("a_max", 1.2), ("b", 1.8), ("d0", 2.5), ("t", 1.1)];

fn trajectory_request(record: PlatoonRecord, free: &str, budget: usize) -> CalibrationRequest {
    CalibrationRequest {
        spec: ModelSpec::preset("idm").unwrap(),
        free: FreeParam::parse_list(free).unwrap(),
        objective: Objective::Trajectory(TrajectoryObjective {
            record,
            metric: TrajectoryMetric::GapRmse,
            fit_window: Some((0.0, 299.9)),
            check_window: None,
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

fn calibrated(req: CalibrationRequest) -> Calibration {
    let mut c = Calibration::new(req).unwrap();
    c.run(Threads::ALL);
    c
}

fn profiled(c: &Calibration, options: &ProfileOptions, threads: Threads) -> ProfileReport {
    let mut p = Profiler::new(c, options, threads).unwrap().unwrap();
    p.run(threads);
    assert!(p.is_done());
    p.report()
}

#[test]
fn an_idm_follower_with_known_parameters_is_determined_with_the_truth_inside() {
    // The recorded gap carries 0.2 m of noise, which the simulated follower sees as its input:
    // the best set (gap RMSE 0.018 m) is off the truth by up to 0.5 % (b), and the truth scores
    // 8 % above it (measured: 0.0191 against 0.0176 m). A relative tolerance is not a
    // confidence level: at the default 5 % the truth of b and d0 lies just outside their
    // intervals; at 50 % every true value is inside, and every interval still spans under
    // 3 % of its range.
    let record = follower_record(&idm(&TRUTH), 0.2, 7);
    let c = calibrated(trajectory_request(
        record,
        "a_max=0.2:3,b=0.5:5,d0=0.5:5,t=0.5:3",
        1500,
    ));
    let wide = ProfileOptions {
        tolerance: 0.5,
        ..ProfileOptions::default()
    };
    let r = profiled(&c, &wide, Threads::ALL);
    let s = r.shared.as_ref().unwrap();
    assert_eq!(s.threshold.kind, ThresholdKind::Tolerance);
    let best = c.best().unwrap().value;
    assert!(best > 0.0 && best < 0.05, "best gap RMSE {best}");
    assert_eq!(s.threshold.value, 0.5 * best);
    let truth_value = c
        .problem
        .evaluate(&[1.2, 1.8, 2.5, 1.1], Threads::ONE)
        .value;
    assert!(
        truth_value > 1.05 * best && truth_value <= s.threshold.level,
        "truth {truth_value}, best {best}, level {}",
        s.threshold.level
    );
    assert_eq!(r.profile_budget, 16, "1 + 5 per other parameter");
    assert_eq!(r.profile_evaluations, 15 * 4 * 16);
    let narrow = profiled(&c, &ProfileOptions::default(), Threads::ALL);
    let n = narrow.shared.as_ref().unwrap();
    assert_eq!(n.threshold.value, 0.05 * best);
    for ((id, p), (name, truth)) in s.identifiability.iter().zip(&s.profile).zip(TRUTH) {
        assert_eq!(id.name, name);
        assert_eq!(id.verdict, Verdict::Determined, "{id:?} {:?}", s.threshold);
        assert_eq!(id.at_bound, None);
        assert!(
            id.interval[0] <= truth && truth <= id.interval[1],
            "{name}: truth {truth} outside {:?}",
            id.interval
        );
        assert!(
            id.interval[0] <= id.best && id.best <= id.interval[1],
            "{id:?}"
        );
        assert!(
            id.interval[1] - id.interval[0] < 0.03 * (p.hi - p.lo),
            "{id:?}"
        );
        // The 5 % interval is inside the 50 % one, and determined too.
        let m = n.identifiability.iter().find(|m| m.name == name).unwrap();
        assert_eq!(m.verdict, Verdict::Determined);
        assert!(id.interval[0] <= m.interval[0] && m.interval[1] <= id.interval[1]);
    }
    for p in &s.profile {
        assert_eq!(p.values.len(), 15);
        assert_eq!((p.values[0], p.values[14]), (p.lo, p.hi));
        assert_eq!(p.mode, ProfileMode::Profile);
        assert!(p
            .objective
            .iter()
            .all(|v| v.is_finite() && *v >= s.threshold.lowest));
    }
    // A re-optimised profile is never above the slice through the best set: each point's
    // local search starts there.
    let slice = profiled(
        &c,
        &ProfileOptions {
            mode: ProfileMode::Slice,
            ..ProfileOptions::default()
        },
        Threads::ALL,
    );
    assert_eq!(slice.profile_budget, 1);
    let sl = slice.shared.as_ref().unwrap();
    for (p, q) in s.profile.iter().zip(&sl.profile) {
        assert_eq!(q.mode, ProfileMode::Slice);
        assert_eq!(p.values, q.values);
        for (a, b) in p.objective.iter().zip(&q.objective) {
            assert!(a <= b, "{}: profile {a} above slice {b}", p.name);
        }
    }
    // T is what the gap says most about: its slice 0.2 s off the best is far above the level.
    let t = &sl.profile[3];
    let off = t
        .values
        .iter()
        .zip(&t.objective)
        .find(|(v, _)| (**v - 1.3).abs() < 0.1)
        .unwrap();
    assert!(*off.1 > 10.0 * sl.threshold.level, "{off:?}");
}

#[test]
fn a_desired_speed_the_follower_never_nears_is_unidentified_and_a_short_bound_is_at_bound() {
    // The truth's v_max is 80 m/s; the follower drives 8–18 m/s, where (v/v_max)⁴ is below
    // 3·10⁻³ for any v_max of 60–100: the gap cannot tell them apart.
    let mut truth = TRUTH.to_vec();
    truth.push(("v_max", 80.0));
    let record = follower_record(&idm(&truth), 0.2, 11);
    // T's upper bound 0.9 s is short of the truth (1.1 s): the fit ends on it.
    let c = calibrated(trajectory_request(
        record,
        "a_max=0.2:3,d0=0.5:5,t=0.5:0.9,v_max=60:100",
        800,
    ));
    let r = profiled(&c, &ProfileOptions::default(), Threads::ALL);
    let s = r.shared.unwrap();
    let by = |n: &str| s.identifiability.iter().find(|i| i.name == n).unwrap();
    let v = by("v_max");
    assert_eq!(v.verdict, Verdict::Unidentified, "{v:?} {:?}", s.profile[3]);
    assert_eq!(v.interval, [60.0, 100.0]);
    let t = by("t");
    assert_eq!(t.verdict, Verdict::AtBound, "{t:?}");
    assert_eq!(t.at_bound, Some(Bound::Upper));
    assert!(t.best > 0.9 - 0.01 * 0.4, "{t:?}");
}

fn small() -> Scenario {
    Scenario {
        n_vehicles: 20,
        duration: 400.0,
        window: (150.0, 400.0),
        trajectory_interval: 0.0,
        ..Scenario::default()
    }
}

fn std_request(free: &str, metric: StdMetric) -> CalibrationRequest {
    CalibrationRequest {
        spec: ModelSpec::preset("2d-idm").unwrap(),
        free: FreeParam::parse_list(free).unwrap(),
        objective: Objective::StdCurve(StdObjective {
            reference: Reference::Paper,
            metric,
            from_car: 1,
            seeds: 4,
            seed: 1,
            scenario: small(),
        }),
        budget: 12,
        seed: 1,
        recheck_seeds: 2,
        population: None,
    }
}

#[test]
fn the_std_curve_threshold_is_the_standard_error_over_the_fit_seeds_and_threads_do_not_matter() {
    let c = calibrated(std_request("t1=0.3:1.2,p=0:0.1", StdMetric::Rmse));
    let options = ProfileOptions {
        points: 5,
        budget: Some(4),
        ..ProfileOptions::default()
    };
    let one = profiled(&c, &options, Threads::ONE);
    let two = profiled(&c, &options, Threads::new(2).unwrap());
    assert_eq!(one, two, "the same profiles on one thread and on two");
    assert_eq!(one, profiled(&c, &options, Threads::ONE), "and on a rerun");
    let s = one.shared.as_ref().unwrap();
    let score = c.best().unwrap().evaluation.unwrap().std.unwrap();
    assert_eq!(s.threshold.kind, ThresholdKind::StandardError);
    assert_eq!(s.threshold.value, score.rmse_sd / 2.0, "s.d. / √4");
    assert!(
        s.threshold.what.contains("4 fit seeds"),
        "{}",
        s.threshold.what
    );
    assert_eq!(one.profile_evaluations, 5 * 2 * 4);
    // Each profile point is scored on the fit's own seeds: a slice point is the evaluation of
    // the best set with that one value changed, bit for bit.
    let slice = profiled(
        &c,
        &ProfileOptions {
            mode: ProfileMode::Slice,
            ..options
        },
        Threads::ALL,
    );
    let sl = &slice.shared.as_ref().unwrap().profile[0];
    let best: Vec<f64> = c.best().unwrap().params.iter().map(|p| p.1).collect();
    let at = c
        .problem
        .evaluate(&[sl.values[2], best[1]], Threads::ONE)
        .value;
    assert_eq!(sl.objective[2], at);
    // RMSPE: the same standard error relative to the mean per-seed RMSE, times the best value.
    let c = calibrated(std_request("p=0:0.1", StdMetric::Rmspe));
    let r = profiled(&c, &options, Threads::ALL);
    let b = c.best().unwrap();
    let score = b.evaluation.unwrap().std.unwrap();
    let want = score.rmse_sd / 2.0 / score.rmse_per_seed_mean * b.value;
    let th = &r.shared.as_ref().unwrap().threshold;
    assert!((th.value - want).abs() <= 1e-15 * want, "{th:?} {want}");
    assert_eq!(
        r.profile_budget, 1,
        "one free parameter: nothing to re-optimise"
    );
}

#[test]
fn the_profiles_work_is_bounded_before_it_runs() {
    let c = Calibration::new(std_request("t1,t2,p", StdMetric::Rmse)).unwrap();
    let e = Profiler::check(
        &c,
        &ProfileOptions {
            points: 200,
            ..ProfileOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.parameter, "profile");
    assert!(
        e.message
            .starts_with("200 points × 3 free parameters × 11 evaluations per point: 6600 evaluations is more than the limit of 5000 evaluations"),
        "{e}"
    );
    // A slice costs one evaluation per point: the same points fit.
    let slice = ProfileOptions {
        points: 200,
        mode: ProfileMode::Slice,
        ..ProfileOptions::default()
    };
    assert_eq!(Profiler::check(&c, &slice).unwrap(), Some(1));
    let bad = |o: ProfileOptions| Profiler::check(&c, &o).unwrap_err();
    let e = bad(ProfileOptions {
        points: 1,
        ..ProfileOptions::default()
    });
    assert!(
        e.parameter == "profile" && e.message.contains("at least 2"),
        "{e}"
    );
    let e = bad(ProfileOptions {
        tolerance: 0.0,
        ..ProfileOptions::default()
    });
    assert_eq!(e.parameter, "tolerance");
    let e = bad(ProfileOptions {
        budget: Some(0),
        ..ProfileOptions::default()
    });
    assert_eq!(e.parameter, "profile_budget");
    assert_eq!(
        Profiler::check(
            &c,
            &ProfileOptions {
                points: 0,
                ..ProfileOptions::default()
            }
        )
        .unwrap(),
        None
    );
}

#[test]
fn the_pages_profile_from_the_best_set_in_small_batches_is_the_clis() {
    // The page rebuilds the profiler from the request and the best set (Profiler::from_best)
    // and asks a few points at a time, scoring them elsewhere: the same report in the end,
    // and before the end each profile the finished prefix of the whole one.
    let record = follower_record(&idm(&TRUTH), 0.2, 7);
    let req = trajectory_request(record, "b=0.5:5,t=0.5:3", 80);
    let c = calibrated(req.clone());
    let opts = ProfileOptions {
        points: 5,
        ..ProfileOptions::default()
    };
    let cli = profiled(&c, &opts, Threads::ONE);
    let b = c.best().unwrap();
    let sets = [BestSet {
        values: b.params.iter().map(|p| p.1).collect(),
        value: b.value,
        rmse_sd: None,
        rmse_per_seed_mean: None,
    }];
    let mut page = Profiler::from_best(&req, &sets, &opts, Threads::ONE)
        .unwrap()
        .unwrap();
    assert_eq!(page.progress(), (0, 2 * 5 * 6));
    let problem = Problem::new(&req.spec, &req.free, &req.objective).unwrap();
    let whole = cli.shared.as_ref().unwrap();
    let mut partial_seen = false;
    loop {
        let batches = page.ask_points(3);
        if batches.is_empty() {
            break;
        }
        assert!(batches
            .iter()
            .all(|bt| bt.stage == 0 && page.stage(0).is_none()));
        let values: Vec<Vec<f64>> = batches
            .iter()
            .map(|bt| {
                problem
                    .evaluate_many(&bt.candidates, Threads::ONE)
                    .into_iter()
                    .map(|e| e.value)
                    .collect()
            })
            .collect();
        page.tell(&values);
        let now = page.report();
        let s = now.shared.as_ref().unwrap();
        for (p, w) in s.profile.iter().zip(&whole.profile) {
            let n = p.values.len();
            assert_eq!(p.values[..], w.values[..n]);
            assert_eq!(p.objective[..], w.objective[..n]);
            partial_seen |= n > 0 && n < w.values.len();
        }
    }
    assert!(partial_seen, "points finished group by group");
    assert!(page.is_done());
    assert_eq!(page.report(), cli);
    // a wrong best set is refused by its field
    let bad = [BestSet {
        values: vec![1.0],
        ..sets[0].clone()
    }];
    let e = Profiler::from_best(&req, &bad, &opts, Threads::ONE).unwrap_err();
    assert_eq!(e.parameter, "sets[0].values", "{e}");
    let two = [sets[0].clone(), sets[0].clone()];
    let e = Profiler::from_best(&req, &two, &opts, Threads::ONE).unwrap_err();
    assert_eq!(e.parameter, "sets", "{e}");
}
