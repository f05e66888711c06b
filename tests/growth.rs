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
        "--car: car 6",
    );
    refused(
        &["transfer", "--model", "idm", "--segment", "1000"],
        "--segment:",
    );
    refused(
        &["transfer", "--model", "idm", "--window", "1499:1500"],
        "--window:",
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

/// The recorder's peak-to-peak amplitude is each car's highest minus lowest speed over the
/// window, as the every-step trajectories show it.
#[test]
fn the_recorded_amplitude_is_the_range_of_the_window_s_speeds() {
    let spec = ModelSpec::preset("idm").unwrap();
    let s = Scenario {
        n_vehicles: 6,
        duration: 400.0,
        window: (80.0, 400.0),
        perturbation: paper::figure7_noise(),
        trajectory_interval: 0.1,
        speed_amplitude: true,
        ..Scenario::default()
    };
    let r = run(&spec, &s, 4).unwrap();
    // Asked for only: off, nothing is tracked.
    let off = Scenario {
        speed_amplitude: false,
        ..s.clone()
    };
    let plain = run(&spec, &off, 4).unwrap();
    assert!(plain.peak_to_peak_speed.is_empty());
    assert_eq!(
        plain.std_speed, r.std_speed,
        "the std does not depend on it"
    );
    let tr = &r.trajectories;
    assert_eq!(r.peak_to_peak_speed.len(), 6);
    for car in 0..6 {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (j, &t) in tr.t.iter().enumerate() {
            if (80.0 - 1e-9..=400.0 + 1e-9).contains(&t) {
                let v = tr.v[j * tr.cars + car];
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let a = r.peak_to_peak_speed[car];
        assert!(hi - lo > 0.01, "car {}: the noise moves every car", car + 1);
        assert!(
            (a - (hi - lo)).abs() < 1e-12,
            "car {}: {a} against {}",
            car + 1,
            hi - lo
        );
    }
}

/// `std --json` of a deterministic platoon (a leader's pulse: every seed the same run): Γ is
/// the ratio of the std curve and the amplitude ratio that of the runs' amplitudes, s.d. 0.
#[test]
fn cli_std_of_a_deterministic_platoon_gives_its_ratios() {
    let v = json(&[
        "std",
        "--model",
        "idm",
        "--n",
        "8",
        "--duration",
        "400",
        "--pulse",
        "100,3,5",
        "--seeds",
        "2",
        "--json",
    ]);
    let mean: Vec<f64> = serde_json::from_value(v["mean"].clone()).unwrap();
    let gamma: Vec<f64> = serde_json::from_value(v["amplification"].clone()).unwrap();
    for i in 0..7 {
        assert_eq!(gamma[i], mean[i + 1] / mean[i], "car {}", i + 2);
        assert_eq!(v["amplification_sd"][i], 0.0);
        assert_eq!(v["amplitude_ratio_sd"][i], 0.0);
    }
    let spec = ModelSpec::preset("idm").unwrap();
    let s = Scenario {
        n_vehicles: 8,
        duration: 400.0,
        window: paper::default_window(400.0),
        perturbation: platoon_lab::sim::Perturbation::Pulse {
            start: 100.0,
            depth: 3.0,
            duration: 5.0,
        },
        trajectory_interval: 0.0,
        speed_amplitude: true,
        ..Scenario::default()
    };
    let a = run(&spec, &s, 1).unwrap().peak_to_peak_speed;
    let ratio: Vec<f64> = serde_json::from_value(v["amplitude_ratio"].clone()).unwrap();
    for i in 0..7 {
        assert_eq!(ratio[i], a[i + 1] / a[i], "car {}", i + 2);
    }
    let above = ratio.iter().filter(|&&g| g > 1.0).count() as f64 / 7.0;
    assert_eq!(v["amplitude_ratio_summary"]["links"], 7);
    assert_eq!(v["amplitude_ratio_summary"]["share_above_one"], above);
}

/// A platoon of sinusoids v_k = 10 + A_k sin(2π t / 20 s), sampled at 0.1 s so that every
/// crest and trough is a sample: its amplitude ratio is A_k / A_(k−1), and its Γ the same
/// (the s.d. of a sinusoid over whole periods is A/√2).
#[test]
fn cli_platoon_amplitude_ratio_of_sinusoids() {
    let amps = [1.0, 1.5, 0.75, 2.0];
    let dir = std::env::temp_dir().join(format!("platoon-lab-ampl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("sines.csv");
    let mut text = String::from("t,v1,v2,v3,v4\n");
    for i in 0..=2000 {
        let t = i as f64 / 10.0;
        text += &format!("{t}");
        for (k, a) in amps.iter().enumerate() {
            let phase = 0.3 * k as f64;
            text += &format!(
                ",{}",
                10.0 + a * libm::sin(std::f64::consts::PI * (t - phase) / 10.0)
            );
        }
        text += "\n";
    }
    std::fs::write(&f, text).unwrap();
    let v = json(&[
        "platoon",
        f.to_str().unwrap(),
        "--time-col",
        "t",
        "--speed-cols",
        "v1,v2,v3,v4",
        "--window",
        "0:200",
        "--json",
    ]);
    let ratio: Vec<f64> = serde_json::from_value(v["amplitude_ratio"].clone()).unwrap();
    let gamma: Vec<f64> = serde_json::from_value(v["amplification"].clone()).unwrap();
    for k in 1..4 {
        let want = amps[k] / amps[k - 1];
        assert!(
            (ratio[k - 1] - want).abs() < 1e-9,
            "car {}: {}",
            k + 1,
            ratio[k - 1]
        );
        assert!(
            (gamma[k - 1] - want).abs() < 1e-3,
            "car {}: {}",
            k + 1,
            gamma[k - 1]
        );
    }
    let s = &v["amplitude_ratio_summary"];
    assert_eq!(s["links"], 3);
    assert!((s["mean"].as_f64().unwrap() - (1.5 + 0.5 + 2.0 / 0.75) / 3.0).abs() < 1e-9);
    assert!((s["share_above_one"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-15);
}

/// The NGSIM platoons' JSON carries Γ (the ratio of each candidate's std curve) and the
/// amplitude ratio, one per link.
#[test]
fn cli_ngsim_platoons_carry_both_ratios() {
    let dir = std::env::temp_dir().join(format!("platoon-lab-ngsim-g-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("sample.txt");
    let f = file.to_str().unwrap();
    json(&["export-ngsim", "--model", "2d-idm", "--out", f, "--json"]);
    let v = json(&["ngsim", f, "--platoons", "--json"]);
    let best = &v["platoons"][0]["candidates"][0];
    let std: Vec<f64> = serde_json::from_value(best["std"].clone()).unwrap();
    let gamma: Vec<f64> = serde_json::from_value(best["amplification"].clone()).unwrap();
    assert_eq!(gamma.len(), std.len() - 1);
    for i in 0..gamma.len() {
        assert_eq!(gamma[i], std[i + 1] / std[i]);
    }
    let ratio: Vec<f64> = serde_json::from_value(best["amplitude_ratio"].clone()).unwrap();
    assert_eq!(ratio.len(), std.len() - 1);
    assert!(ratio.iter().all(|r| r.is_finite() && *r > 0.0), "{ratio:?}");
    assert_eq!(best["amplitude_ratio_summary"]["links"], ratio.len());
}
