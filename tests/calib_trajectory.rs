//! Calibration to a recorded platoon: an IDM follower behind a noisy leader is calibrated back,
//! closed loop equals open loop for one follower, per-follower sets recover each follower.

mod calib_common;

use calib_common::*;
use platoon_lab::calib::Problem;
use platoon_lab::calib::{
    Calibration, CalibrationRequest, FreeParam, Loop, Objective, PlatoonRecord, Sets,
    TrajectoryMetric, TrajectoryObjective,
};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::Threads;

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
