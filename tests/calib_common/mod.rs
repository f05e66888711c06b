//! What the calibration tests share: a small platoon scenario, IDM parameter sets, and a
//! platoon recorded behind a noisy leader.
#![allow(dead_code)]

use platoon_lab::calib::PlatoonRecord;
use platoon_lab::models::normal::standard_normal;
use platoon_lab::models::{EngineRng, ModelSpec};
use platoon_lab::sim::{self, Perturbation, Scenario, Start};
use rand::SeedableRng;

/// A small platoon: 20 cars for 400 s, std over 150–400 s (a fraction of the paper's cost).
pub fn small() -> Scenario {
    Scenario {
        n_vehicles: 20,
        duration: 400.0,
        window: (150.0, 400.0),
        trajectory_interval: 0.0,
        ..Scenario::default()
    }
}

/// A platoon behind a leader with a noisy speed (an Ornstein–Uhlenbeck wander around 12 m/s
/// plus two slow waves) replayed exactly: follower k is IDM with `specs[k − 1]`, run by the
/// engine behind the recorded speed of the car ahead, recorded every step.
pub fn platoon_record(specs: &[ModelSpec], seed: u64) -> PlatoonRecord {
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
pub fn follower_record(spec: &ModelSpec, seed: u64) -> PlatoonRecord {
    platoon_record(std::slice::from_ref(spec), seed)
}

pub fn idm(a_max: f64, b: f64, d0: f64, t: f64) -> ModelSpec {
    let mut s = ModelSpec::preset("idm").unwrap();
    for (n, v) in [("a_max", a_max), ("b", b), ("d0", d0), ("t", t)] {
        s.set(n, v).unwrap();
    }
    s
}
