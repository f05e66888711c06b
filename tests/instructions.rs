//! The run loop compiled for x86-64-v3 (AVX2, FMA, ...) and for x86-64-v4 (AVX-512) gives the
//! baseline build's bits: every model, on the paper's scenario, with leader noise, pulses,
//! collisions and a spread of parameter values, compared number by number (`sim::isa` explains
//! why they must agree).

use platoon_lab::models::{ModelSpec, MODELS};
use platoon_lab::sim::{paper, Instructions, Perturbation, RunResult, Scenario, Simulation, Start};

/// Every number a run reports, as bit patterns (NaN marks "no car ahead", so `==` on the
/// floats cannot be used), and the rest of the result as text.
fn fingerprint(r: &RunResult) -> (Vec<u64>, String) {
    let t = &r.trajectories;
    let mut bits = Vec::new();
    for s in [&r.std_speed, &r.mean_speed, &t.t, &t.x, &t.v, &t.spacing] {
        bits.extend(s.iter().map(|v| v.to_bits()));
    }
    for tr in &r.traces {
        for s in [&tr.t, &tr.v, &tr.v_ahead, &tr.spacing] {
            bits.extend(s.iter().map(|v| v.to_bits()));
        }
    }
    bits.extend([r.min_spacing.to_bits(), r.min_gap.to_bits()]);
    let rest = format!(
        "{} {} {} {:?} {:?}",
        r.steps, r.collisions, r.window_samples, r.first_collision, r.non_finite
    );
    (bits, rest)
}

fn run_with(spec: &ModelSpec, scenario: &Scenario, seed: u64, i: Instructions) -> RunResult {
    Simulation::with_instructions(spec, scenario, seed, i)
        .unwrap_or_else(|e| panic!("{}: {e}", spec.id()))
        .finish()
}

/// Runs `spec` through every copy of the run loop this CPU has; panics with the first number
/// a copy gives differently from the baseline.
fn assert_same_bits(spec: &ModelSpec, scenario: &Scenario, seed: u64, what: &str) -> RunResult {
    let base = run_with(spec, scenario, seed, Instructions::Baseline);
    let a = fingerprint(&base);
    for &i in Instructions::ALL.iter().filter(|i| i.available()) {
        let b = fingerprint(&run_with(spec, scenario, seed, i));
        let copy = i.name();
        assert_eq!(
            a.1,
            b.1,
            "{} {what}: steps/collisions differ in {copy}",
            spec.id()
        );
        assert_eq!(
            a.0.len(),
            b.0.len(),
            "{} {what}: lengths differ in {copy}",
            spec.id()
        );
        if let Some(k) = (0..a.0.len()).find(|&k| a.0[k] != b.0[k]) {
            panic!(
                "{} {what}: number {k} differs: baseline {:e}, {copy} {:e}",
                spec.id(),
                f64::from_bits(a.0[k]),
                f64::from_bits(b.0[k])
            );
        }
    }
    base
}

/// What this CPU leaves uncompared, said on stderr (`cargo test -- --nocapture` shows it):
/// each copy it cannot run is named, and checked to be refused as a request for it must be.
/// `PLATOON_LAB_REQUIRE_COPIES=all` (a machine that has them all) makes a missing copy fail.
fn report_uncovered_copies(test: &str) {
    let missing: Vec<Instructions> = Instructions::ALL
        .iter()
        .copied()
        .filter(|i| !i.available())
        .collect();
    for &i in &missing {
        eprintln!(
            "NOT COVERED by {test}: this CPU cannot run the {} copy, so it is not compared with the baseline",
            i.name()
        );
        let e = Simulation::with_instructions(
            &ModelSpec::preset("idm").unwrap(),
            &Scenario::default(),
            1,
            i,
        )
        .err()
        .expect("an unavailable instruction set is refused");
        assert_eq!(e.parameter, "instructions");
        assert!(e.message.contains(i.name()), "{e}");
    }
    if std::env::var("PLATOON_LAB_REQUIRE_COPIES").is_ok_and(|v| v == "all") {
        let names: Vec<&str> = missing.iter().map(|i| i.name()).collect();
        assert!(
            missing.is_empty(),
            "PLATOON_LAB_REQUIRE_COPIES=all, but this CPU lacks {names:?}"
        );
    }
}

#[test]
fn every_model_gives_the_same_bits_on_the_paper_scenarios() {
    report_uncovered_copies("every_model_gives_the_same_bits_on_the_paper_scenarios");
    // The paper's 95-car scenario (as benchmarked) with 1 s trajectories; Figure 7's noisy
    // leader (the OVM collides there); a pulse into a moving platoon with every state recorded.
    let scenarios = [
        (
            "paper",
            Scenario {
                trajectory_interval: 1.0,
                trace_cars: vec![2, 95],
                ..Scenario::default()
            },
        ),
        ("figure 7", paper::figure7_scenario()),
        (
            "pulse",
            Scenario {
                n_vehicles: 40,
                duration: 300.0,
                window: (50.0, 300.0),
                start: Start::Moving {
                    speed: 9.0,
                    spacing: 25.0,
                },
                perturbation: Perturbation::Pulse {
                    start: 20.0,
                    depth: 8.0,
                    duration: 15.0,
                },
                trajectory_interval: 0.0,
                trace_cars: vec![1, 20, 40],
                ..Scenario::default()
            },
        ),
    ];
    let mut collided = Vec::new();
    for m in MODELS {
        let spec = ModelSpec::preset(m.id).unwrap();
        for (what, scenario) in &scenarios {
            for seed in [1, 2] {
                let r = assert_same_bits(&spec, scenario, seed, what);
                if r.collisions > 0 {
                    collided.push(format!("{} {what}", m.id));
                }
            }
        }
    }
    // The collision path was compared too (the OVM collides under Figure 7's noise,
    // docs/MODELS.md#perturbations).
    assert!(
        collided.iter().any(|c| c == "ovm figure 7"),
        "no run collided: {collided:?}"
    );
}

#[test]
fn every_parameter_across_its_range_gives_the_same_bits() {
    report_uncovered_copies("every_parameter_across_its_range_gives_the_same_bits");
    // Each parameter in turn at 5 %, 50 % and 95 % of its allowed range (whole numbers for
    // KKW's cell quantities), the others at the paper's values: stopping cars, saturated
    // tanh/exp, redraws in every step, short and long time steps.
    let scenario = Scenario {
        n_vehicles: 12,
        duration: 60.0,
        window: (10.0, 60.0),
        perturbation: Perturbation::OrnsteinUhlenbeck {
            sd: 1.0,
            correlation_time: 5.0,
        },
        trajectory_interval: 0.5,
        trace_cars: vec![6],
        ..Scenario::default()
    };
    let (mut compared, mut refused) = (0, 0);
    for m in MODELS {
        let preset = ModelSpec::preset(m.id).unwrap();
        for p in preset.param_info() {
            for u in [0.05, 0.5, 0.95] {
                let mut spec = preset.clone();
                let mut value = p.min + u * (p.max - p.min);
                if p.integer {
                    value = value.round();
                }
                // A set the model or the scenario refuses (the Insensitive model's Δv_c bounds
                // crossed, a v_max below the leader's speed) is not a run.
                let ok = spec.set(p.name, value).is_ok()
                    && Simulation::with_instructions(&spec, &scenario, 3, Instructions::Baseline)
                        .is_ok();
                if !ok {
                    refused += 1;
                    continue;
                }
                assert_same_bits(&spec, &scenario, 3, &format!("{}={value}", p.name));
                compared += 1;
            }
        }
    }
    assert!(
        compared > 150 && refused < 20,
        "{compared} compared, {refused} refused"
    );
}

#[test]
fn the_default_choice_is_the_widest_copy_that_pays_unless_the_environment_names_one() {
    let named = std::env::var(platoon_lab::sim::INSTRUCTIONS_ENV).ok();
    if let Some(forced) = Instructions::forced() {
        assert_eq!(Some(forced.name()), named.as_deref());
    }
    let best = Instructions::detected();
    for m in MODELS {
        let spec = ModelSpec::preset(m.id).unwrap();
        let chosen = Simulation::instructions_for(&spec);
        assert!(chosen.available());
        let want = match Instructions::forced() {
            Some(i) => i,
            // AVX-512 only for the models whose step is one vectorised pass.
            None if best == Instructions::X86_64V4 && !["ovm", "fvdm", "idm"].contains(&m.id) => {
                Instructions::X86_64V3
            }
            None => best,
        };
        assert_eq!(chosen, want, "{}", m.id);
    }
    assert!(Instructions::Baseline.available());
    // The widest copy includes the narrower ones' instructions.
    if Instructions::X86_64V4.available() {
        assert!(Instructions::X86_64V3.available());
    }
}
