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
    // SPEC.md: OVM with leader noise brings headways below a car length; the run must say so.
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
fn kkw_positions_are_whole_cells() {
    let s = spec("kkw");
    let r = run(&s, &Scenario::default(), 4).unwrap();
    let cell = 0.5;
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
    // SPEC.md: with every car starting δ apart, δ only shifts positions.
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
    // OU noise: the leader's window s.d. is near the stationary 0.1 m/s over a long run.
    let scenario = Scenario {
        n_vehicles: 1,
        duration: 20_000.0,
        window: (100.0, 20_000.0),
        ..paper::figure7_scenario()
    };
    let r = run(&s, &scenario, 2).unwrap();
    assert!(
        (r.std_speed[0] - 0.1).abs() < 0.015,
        "leader s.d. {}",
        r.std_speed[0]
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
