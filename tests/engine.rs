//! Physics and reproducibility of the engine on the paper's scenario (run with
//! `cargo test --release`: several tests run full 95-car, 1500 s platoons over many seeds).

use platoon_lab::analysis;
use platoon_lab::models::{Idm, IdmParams, ModelSpec, MODELS};
use platoon_lab::sim::{self, paper, run, run_ensemble, Perturbation, Scenario, Start};

/// Bit-for-bit equality of two results (NaN marks "no car ahead", so `==` cannot be used).
fn same(a: &sim::RunResult, b: &sim::RunResult) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

fn spec(id: &str) -> ModelSpec {
    ModelSpec::preset(id).unwrap()
}

#[test]
fn no_collision_and_speeds_within_limits_with_the_paper_parameters() {
    // Trajectories every model step, so every state of the run is checked.
    for m in MODELS {
        let s = spec(m.id);
        let scenario = Scenario {
            trajectory_interval: s.dt(),
            ..Scenario::default()
        };
        for seed in [1, 2, 3] {
            let r = run(&s, &scenario, seed).unwrap();
            assert_eq!(
                r.collisions, 0,
                "{} seed {seed}: {:?}",
                m.id, r.first_collision
            );
            assert!(
                r.min_gap >= -1e-9,
                "{} seed {seed}: min gap {}",
                m.id,
                r.min_gap
            );
            assert!(r.non_finite.is_none(), "{}: {:?}", m.id, r.non_finite);
            let v_max = s.max_speed();
            let tr = &r.trajectories;
            assert_eq!(tr.samples(), r.steps + 1);
            for (i, v) in tr.v.iter().enumerate() {
                assert!(
                    (0.0..=v_max + 1e-9).contains(v),
                    "{} seed {seed}: car {} at t = {} has v = {v} outside [0, {v_max}]",
                    m.id,
                    i % tr.cars + 1,
                    tr.t[i / tr.cars]
                );
            }
            // The leader ends at v_l (KKW: 21 cells/s = 10.5 m/s).
            let lead = tr.v[(tr.samples() - 1) * tr.cars];
            let expected = if m.id == "kkw" { 10.5 } else { 38.0 / 3.6 };
            assert!((lead - expected).abs() < 1e-9, "{}: leader at {lead}", m.id);
        }
    }
}

#[test]
fn ovm_with_leader_noise_reports_its_collisions() {
    // OVM with leader noise brings headways below a car length (docs/MODELS.md#perturbations);
    // the run must say so.
    let r = run(&spec("ovm"), &paper::figure7_scenario(), 1).unwrap();
    assert!(r.min_gap < 0.0, "min gap {}", r.min_gap);
    assert!(r.collisions > 0);
    let c = r.first_collision.expect("a first collision is reported");
    assert!(c.gap < 0.0 && c.car >= 2 && c.time > 0.0, "{c:?}");
    assert!(r.non_finite.is_none());
    assert!(r.std_speed.iter().all(|s| s.is_finite()));
}

#[test]
fn steady_platoons_stay_steady_without_noise() {
    let v = 38.0 / 3.6;
    let cases: Vec<(ModelSpec, f64)> = ["ovm", "fvdm", "idm"]
        .iter()
        .map(|id| {
            let s = spec(id);
            let g =
                analysis::equilibrium_spacing(s.acceleration_model().unwrap().as_ref(), v).unwrap();
            (s, g)
        })
        .chain([
            // Newell: x_n(t) = x_ahead(t − τ) − δ in the steady state: spacing δ + v·τ.
            (spec("newell"), 1.5 + v * 1.2),
            // KKW without random steps keeps any gap between v and v·h cells (21 ≤ d ≤ 53.55).
            {
                let mut s = spec("kkw");
                for p in ["p0", "pa", "pc", "pd"] {
                    s.set(p, 0.0).unwrap();
                }
                (s, (15.0 + 30.0) * 0.5)
            },
        ])
        .collect();
    for (s, spacing) in cases {
        let speed = if s.id() == "kkw" { 10.5 } else { v };
        let scenario = Scenario {
            start: Start::Moving { speed, spacing },
            leader_speed: speed,
            duration: 600.0,
            window: (0.0, 600.0),
            ..Scenario::default()
        };
        let r = run(&s, &scenario, 1).unwrap();
        let worst = r.std_speed.iter().cloned().fold(0.0, f64::max);
        assert!(worst < 1e-9, "{}: largest std {worst} m/s", s.id());
        assert!(
            (r.min_spacing - spacing).abs() < 1e-6,
            "{}: min spacing {}",
            s.id(),
            r.min_spacing
        );
    }
}

/// The follower's last spacing and the largest change of its speed over one sample.
fn follower_end(s: &ModelSpec, speed: f64, spacing: f64) -> (f64, f64) {
    let scenario = Scenario {
        n_vehicles: 2,
        start: Start::Moving { speed, spacing },
        leader_speed: speed,
        duration: 600.0,
        window: (0.0, 600.0),
        trajectory_interval: s.dt(),
        ..Scenario::default()
    };
    let tr = run(s, &scenario, 1).unwrap().trajectories;
    let last = tr.spacing[(tr.samples() - 1) * 2 + 1];
    let jump = (1..tr.samples())
        .map(|i| (tr.v[i * 2 + 1] - tr.v[(i - 1) * 2 + 1]).abs())
        .fold(0.0, f64::max);
    (last, jump)
}

#[test]
fn a_follower_started_off_its_steady_spacing_returns_to_it() {
    // The other half of "steady stays steady": a model whose acceleration is always 0 keeps any
    // platoon steady, so the follower of a 2-car platoon started 4 m (or 8 m) from its
    // equilibrium spacing must come back to it, behind a leader at constant speed.
    let v = 38.0 / 3.6;
    for id in ["ovm", "fvdm", "idm"] {
        let s = spec(id);
        let g = analysis::equilibrium_spacing(s.acceleration_model().unwrap().as_ref(), v).unwrap();
        for off in [4.0, -4.0, 8.0] {
            let (last, jump) = follower_end(&s, v, g + off);
            assert!(jump > 1e-3, "{id}: the follower never changed speed");
            assert!(
                (last - g).abs() < 0.05,
                "{id} started {off} m off: spacing {last} m after 600 s, equilibrium {g} m"
            );
        }
    }
    // Newell: from a longer spacing the follower accelerates freely (eq. 15 with σ = 0) until
    // eq. (13)'s min binds, then holds δ + v·τ exactly.
    let (last, _) = follower_end(&spec("newell"), v, 1.5 + v * 1.2 + 20.0);
    assert!((last - (1.5 + v * 1.2)).abs() < 1e-9, "newell: {last}");
    // KKW without random steps: a gap above v·h cells (75 − 15 = 60 > 21·2.55 = 53.55) makes
    // the follower accelerate (Step 1, d > v·h), until it is back in the synchronised band
    // v ≤ d ≤ v·h (21 to 53.55 cells: 18 to 34.3 m front to front).
    let mut s = spec("kkw");
    for p in ["p0", "pa", "pc", "pd"] {
        s.set(p, 0.0).unwrap();
    }
    let (last, jump) = follower_end(&s, 10.5, 75.0 * 0.5);
    assert!(jump >= 2.5, "kkw: largest speed change {jump} m/s");
    assert!(
        ((15.0 + 21.0) * 0.5..=(15.0 + 53.55) * 0.5).contains(&last),
        "kkw: spacing {last} m"
    );
}

#[test]
fn idm_equilibrium_gap_is_its_closed_form() {
    let idm = Idm::new(IdmParams::default());
    for v in [2.0, 10.5556, 25.0] {
        let closed = idm.equilibrium_gap(v);
        let hand = (1.5 + v * 1.5) / (1.0 - (v / (120.0 / 3.6)).powi(4)).sqrt();
        assert!((closed - hand).abs() < 1e-12);
        let numeric = analysis::equilibrium_spacing(&idm, v).unwrap() - 5.0;
        assert!(
            (numeric - closed).abs() < 1e-6,
            "v = {v}: {numeric} vs {closed}"
        );
        // A platoon started at that gap keeps it.
        let scenario = Scenario {
            n_vehicles: 20,
            start: Start::Moving {
                speed: v,
                spacing: closed + 5.0,
            },
            leader_speed: v,
            duration: 300.0,
            window: (0.0, 300.0),
            ..Scenario::default()
        };
        let r = run(&ModelSpec::Idm(IdmParams::default()), &scenario, 1).unwrap();
        assert!(
            (r.min_gap - closed).abs() < 1e-6,
            "v = {v}: min gap {}",
            r.min_gap
        );
    }
}

#[test]
fn kkw_positions_are_whole_cells_and_follow_steps_1_to_3() {
    let s = spec("kkw");
    let r = run(&s, &Scenario::default(), 4).unwrap();
    let cell = 0.5;
    // Trajectories every 1 s step. Between two samples each follower obeys the rule's bounds
    // (cells, a = 5 cells/s², L_veh = 15 cells): Step 3 moves it by its new speed; Step 2 caps
    // the new speed at v + a and at the gap d it had (v_s = d); Steps 1–2 lower it by at most
    // 2a below the smaller of v and d. A rule that breaks any of these (or whole cells) fails here.
    let tr = &r.trajectories;
    assert_eq!(tr.interval, 1.0);
    let (n, a) = (tr.cars, 5.0);
    for i in 1..tr.samples() {
        for k in 1..n {
            let (now, before) = (i * n + k, (i - 1) * n + k);
            let (v, v_before) = (tr.v[now] / cell, tr.v[before] / cell);
            let gap = tr.spacing[before] / cell - 15.0;
            let moved = (tr.x[now] - tr.x[before]) / cell;
            let at = format!("car {} at t = {}", k + 1, tr.t[i]);
            assert_eq!(moved, v, "{at}: moved {moved} cells at {v} cells/s");
            let floor = (v_before.min(gap) - 2.0 * a).max(0.0);
            assert!(v <= v_before + a && v >= floor, "{at}: {v_before} → {v}");
            assert!(
                v <= gap,
                "{at}: speed {v} cells/s with a gap of {gap} cells"
            );
        }
    }
    // Each follower keeps the leader's 21 cells/s on average over the window (its gap can
    // change by tens of metres over 1200 s, which moves the mean by a few cm/s), and the
    // random steps of eq. (17) make its speed vary.
    for k in 1..n {
        assert!(
            (r.mean_speed[k] - 10.5).abs() < 0.1,
            "car {}: mean speed {}",
            k + 1,
            r.mean_speed[k]
        );
        assert!(
            r.std_speed[k] > 0.1,
            "car {}: std {}",
            k + 1,
            r.std_speed[k]
        );
    }
    for x in &r.trajectories.x {
        let cells = x / cell;
        assert_eq!(
            cells,
            cells.round(),
            "position {x} m is not a whole number of cells"
        );
    }
    for v in &r.trajectories.v {
        let cells = v / cell;
        assert_eq!(
            cells,
            cells.round(),
            "speed {v} m/s is not a whole number of cells/s"
        );
    }
}

#[test]
fn sdam_speeds_do_not_depend_on_delta() {
    // With every car starting δ apart, δ only shifts positions (docs/MODELS.md#sdam).
    let mut a = spec("sdam");
    let mut b = spec("sdam");
    a.set("delta", 1.5).unwrap();
    b.set("delta", 7.0).unwrap();
    let scenario = Scenario::default();
    for seed in [1, 9] {
        let (ra, rb) = (
            run(&a, &scenario, seed).unwrap(),
            run(&b, &scenario, seed).unwrap(),
        );
        for (k, (x, y)) in ra.std_speed.iter().zip(&rb.std_speed).enumerate() {
            assert!(
                (x - y).abs() < 1e-9,
                "seed {seed} car {}: {x} vs {y}",
                k + 1
            );
        }
        let worst = ra
            .trajectories
            .v
            .iter()
            .zip(&rb.trajectories.v)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        // Positions reach 1.6e4 m, whose rounding (~2e-12 m per step) differs between the two
        // offsets and accumulates over 1250 steps and 95 cars: nanometres per second, not more.
        assert!(
            worst < 1e-7,
            "seed {seed}: speeds differ by up to {worst} m/s"
        );
        // ...and δ does shift them: car k stands (k − 1)·δ behind the leader at the start and
        // stays (k − 1)·(7 − 1.5) m further back with δ = 7 than with δ = 1.5 (a δ the model
        // ignored would leave them equal), and no spacing ever goes below δ.
        let tr = (&ra.trajectories, &rb.trajectories);
        let cars = tr.0.cars;
        for (i, (xa, xb)) in tr.0.x.iter().zip(&tr.1.x).enumerate() {
            let k = (i % cars) as f64;
            assert!(
                (xa - xb - k * 5.5).abs() < 1e-6,
                "seed {seed} car {} at t = {}: positions {xa} and {xb}",
                k + 1.0,
                tr.0.t[i / cars]
            );
        }
        assert!((ra.min_spacing - 1.5).abs() < 1e-9 && (rb.min_spacing - 7.0).abs() < 1e-9);
    }
}

#[test]
fn runs_are_pure_functions_of_spec_scenario_and_seed() {
    for m in MODELS {
        let s = spec(m.id);
        let scenario = Scenario {
            n_vehicles: 30,
            duration: 400.0,
            window: (100.0, 400.0),
            ..paper::figure7_scenario()
        };
        let a = run(&s, &scenario, 11).unwrap();
        let b = run(&s, &scenario, 11).unwrap();
        let c = run(&s, &scenario, 12).unwrap();
        assert!(same(&a, &b), "{}: same seed, different output", m.id);
        assert_ne!(
            a.std_speed, c.std_speed,
            "{}: different seeds, same output",
            m.id
        );
    }
}

#[test]
fn stepping_in_slices_gives_the_same_result_as_one_run() {
    let s = spec("2d-idm");
    let scenario = Scenario {
        n_vehicles: 20,
        duration: 300.0,
        window: (50.0, 300.0),
        ..Scenario::default()
    };
    let whole = run(&s, &scenario, 5).unwrap();
    let mut sim = sim::Simulation::new(&s, &scenario, 5).unwrap();
    let mut last = 0.0;
    while !sim.is_finished() {
        sim.advance(777);
        assert!(sim.progress() >= last);
        last = sim.progress();
    }
    assert_eq!(last, 1.0);
    assert!(same(&sim.finish(), &whole));
}

#[test]
fn ensembles_report_mean_and_sample_sd_over_seeds() {
    let s = spec("kkw");
    let scenario = Scenario {
        n_vehicles: 20,
        ..Scenario::default()
    };
    let e = run_ensemble(&s, &scenario, &sim::seeds(3, 4)).unwrap();
    assert_eq!(e.runs.seeds, vec![3, 4, 5, 6]);
    for k in 0..20 {
        let vals: Vec<f64> = e.runs.curves.iter().map(|c| c[k]).collect();
        let m = vals.iter().sum::<f64>() / 4.0;
        let sd = (vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 3.0).sqrt();
        assert!((e.mean[k] - m).abs() < 1e-12 && (e.sd[k] - sd).abs() < 1e-12);
    }
    // Only the first seed keeps trajectories; its curve matches a single run.
    assert_eq!(e.first.std_speed, run(&s, &scenario, 3).unwrap().std_speed);
    assert_eq!(e.runs.curves[1], run(&s, &scenario, 4).unwrap().std_speed);
}

#[test]
fn leader_perturbations_move_the_leader_as_specified() {
    let s = spec("idm");
    // Pulse: the leader's speed dips by `depth` at the middle of the pulse.
    let scenario = Scenario {
        n_vehicles: 2,
        duration: 400.0,
        window: (300.0, 400.0),
        perturbation: Perturbation::Pulse {
            start: 200.0,
            depth: 3.0,
            duration: 20.0,
        },
        trace_cars: vec![1],
        ..Scenario::default()
    };
    let r = run(&s, &scenario, 1).unwrap();
    let tr = &r.traces[0];
    let at = |t: f64| tr.v[(t / 0.1).round() as usize];
    assert!(
        (at(210.0) - (38.0 / 3.6 - 3.0)).abs() < 1e-9,
        "{}",
        at(210.0)
    );
    assert!((at(150.0) - 38.0 / 3.6).abs() < 1e-12);
    // OU noise (s.d. 0.1 m/s, θ = 10 s): over a window of T = 19 900 s one seed's s.d. has a
    // relative standard error of √(θ/2T) ≈ 1.6 % and its lag-θ autocorrelation (e^−1) one of
    // about √(θ/T) ≈ 2.2 %. Over 8 seeds the means must be within 3.5 standard errors of the
    // seeds' own spread (and that spread near the theory's), which a wrong s.d. or θ of 10 %
    // fails.
    let scenario = Scenario {
        n_vehicles: 1,
        duration: 20_000.0,
        window: (100.0, 20_000.0),
        trace_cars: vec![1],
        trajectory_interval: 0.0,
        ..paper::figure7_scenario()
    };
    let (mut sds, mut rhos) = (Vec::new(), Vec::new());
    for seed in 2..10 {
        let r = run(&s, &scenario, seed).unwrap();
        let tr = &r.traces[0];
        let v = &tr.v[tr.window_start..];
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
        let lag = 100; // θ = 10 s in steps of 0.1 s
        let cov = v
            .iter()
            .zip(&v[lag..])
            .map(|(a, b)| (a - m) * (b - m))
            .sum::<f64>()
            / (n - lag as f64);
        assert!(
            (r.std_speed[0] - var.sqrt()).abs() < 1e-6,
            "{}",
            r.std_speed[0]
        );
        sds.push(r.std_speed[0]);
        rhos.push(cov / var);
    }
    let mean_se = |x: &[f64]| {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let sd = (x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        (m, sd, sd / n.sqrt())
    };
    let (sd_mean, sd_spread, sd_se) = mean_se(&sds);
    let (rho_mean, rho_spread, rho_se) = mean_se(&rhos);
    assert!(
        (sd_mean - 0.1).abs() < 3.5 * sd_se && sd_spread < 2.0 * 0.0016,
        "leader s.d. {sd_mean} ± {sd_se} (per seed {sds:?})"
    );
    let e = (-1.0f64).exp();
    assert!(
        (rho_mean - e).abs() < 3.5 * rho_se && rho_spread < 2.0 * 0.022,
        "lag-θ autocorrelation {rho_mean} ± {rho_se} (per seed {rhos:?}), e^-1 = {e}"
    );
    // Replay: the leader drives the given series exactly from `start`.
    let series: Vec<f64> = (0..100).map(|i| 8.0 + (i as f64 * 0.1).sin()).collect();
    let scenario = Scenario {
        n_vehicles: 3,
        duration: 200.0,
        window: (100.0, 200.0),
        perturbation: Perturbation::Replay {
            dt: 1.0,
            speeds: series.clone(),
            start: 100.0,
        },
        trace_cars: vec![1],
        ..Scenario::default()
    };
    let r = run(&s, &scenario, 1).unwrap();
    let tr = &r.traces[0];
    for i in [0usize, 17, 50, 98] {
        let t = 100.0 + i as f64;
        assert!((tr.v[(t / 0.1).round() as usize] - series[i]).abs() < 1e-9);
    }
}

#[test]
fn invalid_settings_are_refused_with_the_parameter_and_range() {
    let s = spec("2d-idm");
    let check = |scenario: Scenario, parameter: &str, words: &str| {
        let e = run(&s, &scenario, 1).unwrap_err();
        assert_eq!(e.parameter, parameter, "{e}");
        assert!(e.message.contains(words), "{e}");
    };
    let d = Scenario::default;
    check(
        Scenario {
            n_vehicles: 0,
            ..d()
        },
        "scenario.n_vehicles",
        "1 to 100000",
    );
    check(
        Scenario {
            n_vehicles: 10_000_000,
            ..d()
        },
        "scenario.n_vehicles",
        "outside the allowed range",
    );
    check(
        Scenario {
            leader_speed: f64::NAN,
            ..d()
        },
        "scenario.leader_speed",
        "allowed range",
    );
    check(
        Scenario {
            leader_speed: 40.0,
            ..d()
        },
        "scenario.leader_speed",
        "v_max 33.333 m/s",
    );
    check(
        Scenario {
            duration: -5.0,
            ..d()
        },
        "scenario.duration",
        "allowed range",
    );
    check(
        Scenario {
            window: (300.0, 2000.0),
            ..d()
        },
        "scenario.window",
        "inside the run 0:1500",
    );
    check(
        Scenario {
            window: (900.0, 800.0),
            ..d()
        },
        "scenario.window",
        "start before end",
    );
    check(
        Scenario {
            n_vehicles: 90_000,
            duration: 900_000.0,
            window: (0.0, 10.0),
            ..d()
        },
        "scenario.duration",
        "vehicle-updates",
    );
    check(
        Scenario {
            trace_cars: vec![96],
            ..d()
        },
        "scenario.trace_cars",
        "numbered 1 to 95",
    );
    check(
        Scenario {
            trajectory_interval: -1.0,
            ..d()
        },
        "scenario.trajectory_interval",
        "positive",
    );
    check(
        Scenario {
            perturbation: Perturbation::OrnsteinUhlenbeck {
                sd: 0.1,
                correlation_time: 0.0,
            },
            ..d()
        },
        "scenario.perturbation.correlation_time",
        "allowed range",
    );
    // Perturbations start inside the run (a pulse after the end would silently do nothing).
    check(
        Scenario {
            perturbation: Perturbation::Pulse {
                start: 1500.0,
                depth: 2.0,
                duration: 10.0,
            },
            ..d()
        },
        "scenario.perturbation.start",
        "1500 s is outside the run: a perturbation starts from 0 s to before the run's end at 1500 s",
    );
    check(
        Scenario {
            perturbation: Perturbation::Replay {
                dt: 0.1,
                speeds: vec![10.0; 10_000_001],
                start: 0.0,
            },
            ..d()
        },
        "scenario.perturbation.speeds",
        "10000001 recorded samples is more than the limit of 10000000",
    );
    // Traced cars are bounded in number, and trajectories by the recorded-samples limit.
    check(
        Scenario {
            trace_cars: (1..=95).chain(1..=6).collect(),
            ..d()
        },
        "scenario.trace_cars",
        "101 traced cars is more than the limit of 100 traced cars",
    );
    check(
        Scenario {
            n_vehicles: 100_000,
            duration: 1980.0,
            window: (0.0, 1980.0),
            trajectory_interval: 10.0,
            ..d()
        },
        "scenario.trajectory_interval",
        "20000000 recorded samples (trajectories of 100000 cars every 10 s",
    );
    // Numbers are echoed readably, not with 309 digits.
    check(
        Scenario {
            duration: 1e308,
            ..d()
        },
        "scenario.duration",
        "1e308 s is outside the allowed range",
    );
    // A negative time step is a model parameter.
    let mut bad = spec("idm");
    let e = bad.set("dt", -0.1).unwrap_err();
    assert_eq!(e.parameter, "dt");
    assert!(e.message.contains("0.001 to 1 s"), "{e}");
    // Parameters arriving through serde are validated too.
    let bad: ModelSpec = serde_json::from_str(r#"{"model":"sdam","params":{"tau":-1}}"#).unwrap();
    let e = run(&bad, &Scenario::default(), 1).unwrap_err();
    assert_eq!(e.parameter, "tau");
}
