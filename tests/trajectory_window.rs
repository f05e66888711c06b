//! The re-run of a window (`sim::record_window`, the detail of a zoomed diagram) against the
//! coarse record of the same seed: where their sample times coincide, the states are the same
//! bits; between them there are the model's other steps.

use platoon_lab::budget::Limits;
use platoon_lab::models::{ModelSpec, MODELS};
use platoon_lab::sim::{record_window, run, Perturbation, Scenario};

fn scenario() -> Scenario {
    Scenario {
        n_vehicles: 30,
        duration: 400.0,
        window: (100.0, 400.0),
        trajectory_interval: 2.0,
        perturbation: Perturbation::OrnsteinUhlenbeck {
            sd: 0.5,
            correlation_time: 10.0,
        },
        ..Scenario::default()
    }
}

/// Every coarse sample inside `window` is in the fine record at the same time with the same
/// bits (x, v, spacing); returns how many coincided.
fn coincide(spec: &ModelSpec, s: &Scenario, seed: u64, window: (f64, f64), interval: f64) -> usize {
    let coarse = run(spec, s, seed).unwrap().trajectories;
    let fine = record_window(spec, s, seed, window, interval, &Limits::default()).unwrap();
    let n = s.n_vehicles;
    assert_eq!(fine.cars, n);
    assert!(fine
        .t
        .iter()
        .all(|&t| t >= window.0 - 1e-9 && t <= window.1 + 1e-9));
    let mut matched = 0;
    for (i, &t) in coarse.t.iter().enumerate() {
        if t < window.0 || t > window.1 {
            continue;
        }
        let j = fine
            .t
            .iter()
            .position(|&u| u.to_bits() == t.to_bits())
            .unwrap_or_else(|| {
                panic!("{}: coarse time {t} s is not in the fine record", spec.id())
            });
        for (what, a, b) in [
            ("x", &coarse.x, &fine.x),
            ("v", &coarse.v, &fine.v),
            ("spacing", &coarse.spacing, &fine.spacing),
        ] {
            for k in 0..n {
                let (p, q) = (a[i * n + k], b[j * n + k]);
                assert!(
                    p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()),
                    "{} {what} of car {} at {t} s: coarse {p}, re-run {q}",
                    spec.id(),
                    k + 1
                );
            }
        }
        matched += 1;
    }
    matched
}

#[test]
fn the_window_at_the_models_step_equals_the_coarse_record_where_they_coincide() {
    let s = scenario();
    for m in MODELS {
        let spec = ModelSpec::preset(m.id).unwrap();
        let dt = spec.dt();
        let fine = record_window(&spec, &s, 3, (150.0, 250.0), 0.0, &Limits::default()).unwrap();
        // every model step of the window: 100 s / dt + 1 samples (the models' dt divide 100 s)
        let steps = (100.0 / dt).round() as usize + 1;
        assert_eq!(fine.t.len(), steps, "{}", m.id);
        assert_eq!(fine.interval, dt);
        // the coarse record's samples every 2 s (rounded to steps) of 150–250 s
        let matched = coincide(&spec, &s, 3, (150.0, 250.0), 0.0);
        assert!(
            matched >= 40,
            "{}: {matched} coarse samples coincided",
            m.id
        );
    }
}

#[test]
fn a_coarser_stride_and_a_window_off_the_grid_still_coincide() {
    let s = scenario();
    let spec = ModelSpec::preset("idm").unwrap();
    // 0.4 s = 4 steps: every coarse 2 s sample (20 steps) is on its grid
    let matched = coincide(&spec, &s, 11, (37.05, 80.0), 0.4);
    assert_eq!(matched, 22, "38, 40, …, 80 s");
}

#[test]
fn a_bad_window_is_refused_by_name_before_anything_runs() {
    let s = scenario();
    let spec = ModelSpec::preset("idm").unwrap();
    let lim = Limits::default();
    let e = record_window(&spec, &s, 1, (300.0, 200.0), 0.0, &lim).unwrap_err();
    assert_eq!(e.parameter, "window");
    let e = record_window(&spec, &s, 1, (500.0, 600.0), 0.0, &lim).unwrap_err();
    assert!(e.message.contains("0 to 400 s"), "{}", e.message);
    let e = record_window(&spec, &s, 1, (0.0, 100.0), -1.0, &lim).unwrap_err();
    assert_eq!(e.parameter, "interval");
    let small = Limits {
        samples: 10_000,
        ..Limits::default()
    };
    let e = record_window(&spec, &s, 1, (0.0, 100.0), 0.0, &small).unwrap_err();
    assert_eq!(e.parameter, "window");
    assert!(
        e.message.contains("1001 samples of 30 cars"),
        "{}",
        e.message
    );
}
