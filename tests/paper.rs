//! The paper's qualitative claims, checked on simulations over several seeds (Sections 3 and 5),
//! and Table 1's error ranges. Run with `cargo test --release`.

use platoon_lab::analysis::{self, concavity, Verdict};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, paper, run, Scenario};

const SEEDS: std::ops::RangeInclusive<u64> = 1..=8;

/// The verdict of each seed's own std curve over cars 1..40.
fn verdicts(model: &str, scenario: &Scenario) -> Vec<Verdict> {
    let spec = ModelSpec::preset(model).unwrap();
    SEEDS
        .map(|seed| {
            let r = run(&spec, scenario, seed).unwrap();
            concavity(&r.std_speed, 40).unwrap().verdict
        })
        .collect()
}

#[test]
fn the_2d_models_grow_concavely_seed_by_seed() {
    // Section 5: every model whose state spans a 2D region reproduces the concave curve.
    // Per-seed curvature q is 2.3 to 15 standard errors below 0 over these seeds (the
    // Insensitive model is the closest to the 2·se "linear" band), so one or two seeds may be
    // called linear when the code changes; none may be convex, and the seed mean must be concave.
    for m in paper::SECTION5_MODELS {
        let v = verdicts(m, &Scenario::default());
        let concave = v.iter().filter(|v| **v == Verdict::Concave).count();
        assert!(concave >= 6, "{m}: {v:?}");
        assert!(!v.contains(&Verdict::Convex), "{m}: {v:?}");
        let e = sim::run_ensemble(
            &ModelSpec::preset(m).unwrap(),
            &Scenario::default(),
            &sim::seeds(1, 8),
        )
        .unwrap();
        assert_eq!(
            concavity(&e.mean, 40).unwrap().verdict,
            Verdict::Concave,
            "{m} seed mean"
        );
    }
}

#[test]
fn ovm_and_idm_with_leader_noise_grow_convexly_at_the_front() {
    // Section 3 / Figure 7: q is 25 to 55 standard errors above 0 for every seed here.
    for m in ["ovm", "idm"] {
        let v = verdicts(m, &paper::figure7_scenario());
        assert!(v.iter().all(|v| *v == Verdict::Convex), "{m}: {v:?}");
    }
}

#[test]
fn classical_models_are_string_unstable_at_38_kmh() {
    // Section 3: ‖H‖∞ > 1, so small disturbances grow as ‖H‖∞ⁿ, convex in n.
    let v0 = 38.0 / 3.6;
    for m in ["ovm", "idm"] {
        let spec = ModelSpec::preset(m).unwrap();
        let s = analysis::stability(spec.acceleration_model().unwrap().as_ref(), v0).unwrap();
        assert!(s.hinf > 1.0 && !s.string_stable, "{m}: ‖H‖∞ = {}", s.hinf);
        assert!(s.omega > 0.0);
    }
    // FVDM with SPEC.md's parameters is only marginally unstable (‖H‖∞ ≈ 1.005).
    let spec = ModelSpec::preset("fvdm").unwrap();
    let s = analysis::stability(spec.acceleration_model().unwrap().as_ref(), v0).unwrap();
    assert!((s.hinf - 1.005).abs() < 0.002, "fvdm ‖H‖∞ = {}", s.hinf);
}

#[test]
fn table1_errors_fall_in_their_ranges() {
    // Over 10 seeds the seed-mean curve's RMSE moves by about (per-seed s.d. 0.08–0.27)/√10
    // ≈ 0.03–0.09 m/s between seed sets; each band is at least ±3 such s.d. around what this
    // engine gives (0.48, 0.71, 1.13, 0.27 with 20 seeds) and contains the paper's Table 1 value.
    let bands = [
        ("2d-idm", 0.25, 0.75),
        ("sdam", 0.40, 1.00),
        ("kkw", 0.80, 1.60),
        ("insensitive", 0.15, 0.70),
    ];
    for (m, lo, hi) in bands {
        let row = paper::table1_row(m, &Scenario::default(), &sim::seeds(101, 10)).unwrap();
        assert!((lo..=hi).contains(&row.rmse), "{m}: RMSE {}", row.rmse);
        let paper_rmse = row.paper_rmse.unwrap();
        assert!((lo..=hi).contains(&paper_rmse));
        // The leader's simulated std is 0: its term alone adds about 1/√95 ≈ 0.10 to RMSPE.
        assert!(
            row.rmspe > row.rmspe_cars_2_n,
            "{m}: {} vs {}",
            row.rmspe,
            row.rmspe_cars_2_n
        );
        assert!(row.rmspe >= (1.0f64 / 95.0).sqrt() - 1e-12);
        assert!(row.rmspe < 1.0 && row.collisions == 0, "{m}: {row:?}");
        assert_eq!(row.seeds, 10);
    }
}

#[test]
fn figure8_newell_is_a_point_and_sdam_spans_a_2d_region() {
    let v_l = 38.0 / 3.6;
    let range = |x: &[f64]| {
        x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min)
    };
    let newell =
        paper::follower_phase(&ModelSpec::preset("newell").unwrap(), v_l, 1500.0, 1).unwrap();
    assert!(newell.t.len() > 900);
    assert!(range(&newell.v) < 1e-9 && range(&newell.spacing) < 1e-9);
    // Newell's steady state: speed v_l, spacing δ + v_l·τ.
    assert!((newell.v[0] - v_l).abs() < 1e-9);
    assert!((newell.spacing[0] - (1.5 + v_l * 1.2)).abs() < 1e-9);
    for seed in [1, 2, 3] {
        let sdam =
            paper::follower_phase(&ModelSpec::preset("sdam").unwrap(), v_l, 1500.0, seed).unwrap();
        // Speeds wander by 3-6 m/s and spacings by 6-21 m over these seeds...
        assert!(
            range(&sdam.v) > 2.0,
            "seed {seed}: speed range {}",
            range(&sdam.v)
        );
        assert!(
            range(&sdam.spacing) > 3.0,
            "seed {seed}: spacing range {}",
            range(&sdam.spacing)
        );
        // ...and not along one speed-spacing curve: at a given spacing, speeds still differ.
        let n = sdam.v.len() as f64;
        let (mv, ms) = (
            sdam.v.iter().sum::<f64>() / n,
            sdam.spacing.iter().sum::<f64>() / n,
        );
        let cov = sdam
            .v
            .iter()
            .zip(&sdam.spacing)
            .map(|(v, s)| (v - mv) * (s - ms))
            .sum::<f64>()
            / n;
        let sd = |x: &[f64], m: f64| (x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / n).sqrt();
        let corr = cov / (sd(&sdam.v, mv) * sd(&sdam.spacing, ms));
        assert!(
            corr.abs() < 0.9,
            "seed {seed}: speed and spacing correlate at {corr}"
        );
        assert!(sdam.spacing.iter().all(|s| *s >= 1.5 - 1e-9));
    }
}

#[test]
fn fvdm_with_leader_noise_does_not_grow() {
    // Figure 7's FVDM: ‖H‖∞ = 1.0054 amplifies the leader's 0.1 m/s by a few per cent over 40
    // cars, far below the 20 % of its level the "no growth" rule allows, on every seed (its
    // curvature statistic, large on so small a rise, is not read).
    let v = verdicts("fvdm", &paper::figure7_scenario());
    assert!(v.iter().all(|v| *v == Verdict::NoGrowth), "fvdm: {v:?}");
}

#[test]
fn paper_table1_is_the_papers() {
    // The paper's Table 1 as it prints it (tests/data/paper-table1.md, a markdown table:
    // | 2D-IDM | 0.35 | 0.21 | ...); the core's values must be those.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/paper-table1.md");
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e} (tests/data is part of the repository)"));
    let table = &text[text.find("**Table 1.**").expect("the table's caption")..];
    let ids = [
        ("2D-IDM", "2d-idm"),
        ("SDAM", "sdam"),
        ("KKW", "kkw"),
        ("Insensitive model", "insensitive"),
    ];
    for (name, id) in ids {
        let row = table
            .lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no row {name}"));
        let cells: Vec<f64> = row
            .split('|')
            .filter_map(|c| c.trim().parse().ok())
            .collect();
        assert_eq!(
            sim::table1::paper_values(id),
            Some((cells[0], cells[1])),
            "{name}"
        );
    }
    assert_eq!(paper::PAPER_TABLE1.len(), ids.len());
}
