//! Growth measured: the per-link amplification and the empirical transfer function against
//! the linear theory of Section 3 (eq. 10).

use platoon_lab::analysis::{amplification, stability};
use platoon_lab::growth::{measured_transfer, simulated_transfer};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{paper, run, Scenario};

/// The IDM behind a leader with Ornstein–Uhlenbeck noise (s.d. 0.1 m/s, 10 s): Welch's gain
/// from car 1 to car 2 matches |H(jω)| within 3 % wherever the coherence is at least 0.99
/// between 0.08 and 0.5 rad/s (12 cars, 4000 s, window 300–4000 s, 409.6 s segments).
#[test]
fn the_idm_s_measured_transfer_is_its_linear_theory() {
    let spec = ModelSpec::preset("idm").unwrap();
    let scenario = Scenario {
        n_vehicles: 12,
        duration: 4000.0,
        window: (300.0, 4000.0),
        perturbation: paper::figure7_noise(),
        trajectory_interval: 0.0,
        ..Scenario::default()
    };
    for car in [2, 6] {
        let t = simulated_transfer(&spec, &scenario, 1, car, Some(409.6)).unwrap();
        assert_eq!(t.estimate.segment_samples, 4096);
        assert_eq!(t.estimate.segments, 17);
        let theory = t.theory_gain.as_ref().expect("the IDM has a linear theory");
        let mut checked = 0;
        for (i, &w) in t.estimate.omega.iter().enumerate() {
            if (0.08..=0.5).contains(&w) && t.estimate.coherence[i] >= 0.99 {
                let rel = (t.estimate.gain[i] - theory[i]).abs() / theory[i];
                assert!(
                    rel < 0.03,
                    "car {car}, ω {w:.3}: gain {} against {}",
                    t.estimate.gain[i],
                    theory[i]
                );
                checked += 1;
            }
        }
        assert!(
            checked >= 20,
            "car {car}: only {checked} frequencies with coherence ≥ 0.99"
        );
        // The theory is the crate's stability at the leader's speed, evaluated where measured.
        let st = stability(
            spec.acceleration_model().unwrap().as_ref(),
            scenario.leader_speed,
        )
        .unwrap();
        assert_eq!(theory[10], st.magnitude(t.estimate.omega[10]));
    }
}

/// A stochastic model has no linear theory: the estimate alone.
#[test]
fn a_stochastic_model_has_no_theory_gain() {
    let spec = ModelSpec::preset("2d-idm").unwrap();
    let scenario = Scenario {
        n_vehicles: 5,
        ..Scenario::default()
    };
    let t = simulated_transfer(&spec, &scenario, 3, 3, None).unwrap();
    assert!(t.theory_gain.is_none());
    assert!(t.estimate.gain.iter().all(|g| g.is_finite()));
    // Default segment: a quarter of the window's 12001 samples, as a power of two.
    assert_eq!(t.estimate.segment_samples, 2048);
}

#[test]
fn bad_requests_name_the_field() {
    let spec = ModelSpec::preset("idm").unwrap();
    let s = Scenario {
        n_vehicles: 5,
        ..Scenario::default()
    };
    let e = simulated_transfer(&spec, &s, 1, 6, None).unwrap_err();
    assert_eq!(
        (e.parameter.as_str(), e.message.as_str()),
        ("car", "car 6: the transfer is to a follower, car 2 to 5")
    );
    assert_eq!(
        simulated_transfer(&spec, &s, 1, 1, None)
            .unwrap_err()
            .parameter,
        "car"
    );
    let e = simulated_transfer(&spec, &s, 1, 2, Some(1000.0)).unwrap_err();
    assert_eq!(e.parameter, "segment");
    assert!(
        e.message
            .contains("shorter than two segments of 8192 samples"),
        "{e}"
    );
    let e = simulated_transfer(&spec, &s, 1, 2, Some(0.5)).unwrap_err();
    assert_eq!(e.parameter, "segment");
    let short = Scenario {
        window: (1499.0, 1500.0),
        ..s.clone()
    };
    let e = simulated_transfer(&spec, &short, 1, 2, None).unwrap_err();
    assert_eq!(e.parameter, "window");
    assert_eq!(
        e.message,
        "holds 11 samples of 0.1 s; a transfer needs at least 32 (two segments of 16)"
    );
    // A measured record with an uneven clock.
    let time = [0.0, 0.1, 0.2, 0.35, 0.4];
    let v = vec![vec![10.0; 5], vec![10.0; 5]];
    let e = measured_transfer(&time, &v, 2, None, None).unwrap_err();
    assert!(e.message.contains("equally spaced"), "{e}");
}

/// Γ of a deterministic platoon is the ratio of its std curve, car by car.
#[test]
fn gamma_of_a_deterministic_platoon_is_its_std_ratio() {
    let spec = ModelSpec::preset("ovm").unwrap();
    let s = Scenario {
        n_vehicles: 10,
        perturbation: paper::figure7_noise(),
        ..Scenario::default()
    };
    let r = run(&spec, &s, 2).unwrap();
    let g = amplification(&r.std_speed);
    assert_eq!(g.len(), 9);
    for (i, gi) in g.iter().enumerate() {
        assert_eq!(*gi, r.std_speed[i + 1] / r.std_speed[i]);
    }
}

mod cli_common;
use cli_common::{cli, json};

/// `transfer --model idm`: the JSON the issue names, the theory beside the estimate; a
/// stochastic model's JSON has no theory_gain.
#[test]
fn cli_transfer_of_a_run_and_of_a_record() {
    let v = json(&[
        "transfer", "--model", "idm", "--n", "12", "--car", "3", "--json",
    ]);
    assert_eq!(v["car"], 3);
    let n = v["omega"].as_array().unwrap().len();
    for key in ["gain", "phase", "coherence", "theory_gain"] {
        assert_eq!(v[key].as_array().unwrap().len(), n, "{key}");
    }
    assert_eq!(v["segment_s"], 204.8);
    assert_eq!(v["segments"], 10);
    let v = json(&["transfer", "--model", "kkw", "--n", "5", "--json"]);
    assert!(v.get("theory_gain").is_none(), "{v}");
    // A measured platoon: the follower copies the leader 1 s late at 0.9 of its swings.
    let dir = std::env::temp_dir().join(format!("platoon-lab-growth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("pair.csv");
    let lead = |t: f64| 10.0 + libm::sin(0.4 * t) + 0.5 * libm::sin(0.13 * t);
    let mut text = String::from("t,v_leader,v_follower\n");
    for i in 0..4000 {
        let t = i as f64 * 0.1;
        text += &format!(
            "{t:.1},{},{}\n",
            lead(t),
            10.0 + 0.9 * (lead(t - 1.0) - 10.0)
        );
    }
    std::fs::write(&f, text).unwrap();
    let path = f.to_str().unwrap();
    let v = json(&[
        "transfer",
        "--platoon",
        path,
        "--time-col",
        "t",
        "--speed-cols",
        "v_leader,v_follower",
        "--segment",
        "102.4",
        "--json",
    ]);
    assert_eq!(v["segments"], 6);
    let omega = v["omega"].as_array().unwrap();
    let i = omega
        .iter()
        .position(|w| (w.as_f64().unwrap() - 0.4).abs() < 0.03)
        .unwrap();
    let gain = v["gain"][i].as_f64().unwrap();
    assert!((gain - 0.9).abs() < 0.03, "gain at ω = 0.4: {gain}");
    let phase = v["phase"][i].as_f64().unwrap();
    let lag = -omega[i].as_f64().unwrap();
    assert!((phase - lag).abs() < 0.05, "phase {phase}, lag {lag}");
}

#[test]
fn cli_transfer_refusals_name_the_flag() {
    let refused = |args: &[&str], want: &str| {
        let (code, _, err) = cli(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: no `{want}` in {err}");
    };
    refused(
        &["transfer", "--model", "idm", "--n", "5", "--car", "6"],
        "parameter `car`: car 6",
    );
    refused(
        &["transfer", "--model", "idm", "--segment", "1000"],
        "parameter `segment`",
    );
    refused(
        &["transfer", "--model", "idm", "--window", "1499:1500"],
        "parameter `window`",
    );
    refused(&["transfer"], "give --platoon FILE");
    refused(
        &["transfer", "--model", "idm", "--platoon", "x.csv"],
        "give --platoon FILE",
    );
}

/// `std --json` carries Γ per link over the seeds and its summary.
#[test]
fn cli_std_reports_the_amplification_per_link() {
    let v = json(&[
        "std", "--model", "2d-idm", "--n", "6", "--seeds", "3", "--json",
    ]);
    let g = v["amplification"].as_array().unwrap();
    assert_eq!(g.len(), 5);
    assert!(g[0].is_null(), "a constant leader has σ₁ = 0: no Γ₂");
    let mean = v["mean"].as_array().unwrap();
    assert!(g[1].as_f64().unwrap() > 0.0 && mean[2].as_f64().unwrap() > 0.0);
    assert_eq!(v["amplification_sd"].as_array().unwrap().len(), 5);
    assert_eq!(v["amplification_summary"]["links"], 4);
}
