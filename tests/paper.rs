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
    // FVDM with the paper's parameters is only marginally unstable (‖H‖∞ ≈ 1.005,
    // docs/MODELS.md#stability).
    let spec = ModelSpec::preset("fvdm").unwrap();
    let s = analysis::stability(spec.acceleration_model().unwrap().as_ref(), v0).unwrap();
    assert!((s.hinf - 1.005).abs() < 0.002, "fvdm ‖H‖∞ = {}", s.hinf);
}

/// The paper's Table 1 RMSE (m/s, eq. 23, against the field data) of each Section 5 model,
/// and the s.d. of one run's RMSE in this engine: the per-seed RMSE of the presets over seeds
/// 1..20 (README, "Table 1 over 20 seeds": 0.51 ± 0.08, 0.76 ± 0.13, 1.16 ± 0.27, 0.35 ± 0.13).
const TABLE1: [(&str, f64, f64); 4] = [
    ("2d-idm", 0.35, 0.08),
    ("sdam", 0.47, 0.13),
    ("kkw", 1.26, 0.27),
    ("insensitive", 0.67, 0.13),
];

#[test]
fn table1_errors_are_the_papers_within_the_scatter_of_one_run() {
    // Figures 9-12 each show one run's trajectories and "the corresponding" std curve, and the
    // paper says nothing of averaging runs, so its RMSE is taken as one draw of a run's RMSE:
    // it must lie within 3 s.d. of one run (TABLE1) of the lab's mean over 20 fresh seeds
    // (whose own standard error, s.d./√20, is added in quadrature). On seeds 101..120 the
    // lab's means are 0.53, 0.71, 1.10, 0.41: the paper is 2.2, 1.8, 0.6 and 2.0 s.d. away
    // (the README's ranking note, on seeds 1..20: 2.1, 2.2, KKW 4th, 2.4). The measured
    // scatter must be the stated one (within a factor of 2), so a noisier model cannot widen
    // its own band.
    let seeds = sim::seeds(101, 20);
    let rows: Vec<_> = TABLE1
        .iter()
        .map(|(m, _, _)| paper::table1_row(m, &Scenario::default(), &seeds).unwrap())
        .collect();
    for (row, (m, paper_rmse, sd)) in rows.iter().zip(TABLE1) {
        let tolerance = 3.0 * sd * (1.0 + 1.0 / seeds.len() as f64).sqrt();
        assert!(
            (row.rmse_per_seed_mean - paper_rmse).abs() <= tolerance,
            "{m}: one run's RMSE {:.3} ± {:.3}, the paper's {paper_rmse} is {:.1} s.d. away",
            row.rmse_per_seed_mean,
            row.rmse_per_seed_sd,
            (row.rmse_per_seed_mean - paper_rmse) / sd
        );
        assert!(
            (0.5 * sd..=2.0 * sd).contains(&row.rmse_per_seed_sd),
            "{m}: per-seed RMSE s.d. {} where one run scatters by {sd}",
            row.rmse_per_seed_sd
        );
        assert_eq!(row.paper_rmse, Some(paper_rmse), "{m}");
        // The leader's simulated std is 0: its term alone adds about 1/√95 ≈ 0.10 to RMSPE.
        assert!(
            row.rmspe > row.rmspe_cars_2_n,
            "{m}: {} vs {}",
            row.rmspe,
            row.rmspe_cars_2_n
        );
        assert!(row.rmspe >= (1.0f64 / 95.0).sqrt() - 1e-12);
        assert!(row.rmspe < 1.0 && row.collisions == 0, "{m}: {row:?}");
        assert_eq!(row.seeds, 20);
    }
    // Table 1: KKW fits worst (1.26 against 0.35-0.67), here by more than 3 s.d. of a run.
    let kkw = &rows[2];
    for row in rows.iter().filter(|r| r.model != "kkw") {
        assert!(
            kkw.rmse_per_seed_mean - row.rmse_per_seed_mean > 3.0 * 0.27 / 20f64.sqrt(),
            "kkw {} against {} {}",
            kkw.rmse_per_seed_mean,
            row.model,
            row.rmse_per_seed_mean
        );
    }
    // Section 5 on Figure 11(b): "the standard deviation of the second vehicle has reached
    // about 1.5 m/s, much larger than that in the experimental data. However, later the
    // growth rate ... becomes slower than the empirical one." The field curve is Figure 4(b)'s
    // fit y = −10.4·exp(−x/94.29) + 10.56: 0.38 m/s at car 2, 6.76 at car 95. Car 2 here:
    // 1.25 m/s (seed mean; one run scatters by 0.38, so 3 s.d. of it hold 1.5), car 95: 4.96.
    let field = |car: f64| -10.4 * (-car / 94.29f64).exp() + 10.56;
    assert!(
        (kkw.mean[1] - 1.5).abs() < 3.0 * kkw.sd[1].max(0.1),
        "kkw car 2: {} ± {}",
        kkw.mean[1],
        kkw.sd[1]
    );
    assert!(kkw.mean[1] > 2.0 * field(2.0), "kkw car 2: {}", kkw.mean[1]);
    assert!(kkw.mean[94] < field(95.0), "kkw car 95: {}", kkw.mean[94]);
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

/// |H(jω)|² of FVDM (Jiang, Wu & Zhu 2001) linearised at the steady speed `v`, written from the
/// model's equation dv/dt = κ·(V(Δx) − v) + λ·Δv with the OVM's Helbing–Tilch function
/// V(Δx) = V1 + V2·tanh(C1·(Δx − l_c) − C2), not from the code's derivatives: a small change u of
/// a follower's speed answers a change w of its leader's by
/// (p² + (κ+λ)·p + κV′)·U = (λ·p + κV′)·W, V′ = V2·C1·(1 − ((v − V1)/V2)²) the slope of V at
/// the steady spacing. The parameters are the preset's (docs/MODELS.md).
fn fvdm_gain_squared(v: f64, omega: f64) -> f64 {
    let (kappa, lambda, v1, v2, c1) = (0.41, 0.5, 6.75, 7.91, 0.13);
    let r = (v - v1) / v2;
    let a = kappa * v2 * c1 * (1.0 - r * r);
    let num = a * a + (lambda * omega).powi(2);
    let den = (a - omega * omega).powi(2) + ((kappa + lambda) * omega).powi(2);
    num / den
}

/// The s.d. of car n's speed over the leader's (car 1) when the leader's speed is
/// Ornstein–Uhlenbeck noise of correlation time θ (spectrum ∝ 1/(1 + ω²θ²)) and each car
/// passes it on by H: √(∫|H|^{2(n−1)} S dω / ∫S dω). With ω = tan(φ)/θ the weight S dω is
/// uniform in φ ∈ [0, π/2), so the ratio is the mean of |H|^{2(n−1)} over φ (midpoint rule).
fn fvdm_sd_ratio(v: f64, theta: f64, n: i32) -> f64 {
    let m = 200_000;
    let sum: f64 = (0..m)
        .map(|i| {
            let phi = (i as f64 + 0.5) / m as f64 * std::f64::consts::FRAC_PI_2;
            fvdm_gain_squared(v, phi.tan() / theta).powi(n - 1)
        })
        .sum();
    (sum / m as f64).sqrt()
}

#[test]
fn fvdm_with_leader_noise_passes_it_on_as_its_transfer_says_and_does_not_grow() {
    // Figure 7's FVDM: the leader's speed is OU noise of s.d. 0.1 m/s and θ = 10 s
    // (paper::figure7_noise). FVDM damps its faster part and amplifies a narrow band by at
    // most ‖H‖∞ = 1.0054, so the followers answer at a fraction of the leader's s.d. that the
    // transfer gives: 0.954 at car 2, 0.930 at car 10, 0.970 at car 40. Measured on seeds
    // 1..8: 0.954 ± 0.007, 0.927 ± 0.017, 0.955 ± 0.039 (seed mean ± s.d.). Each seed mean
    // must be within 4 standard errors of the prediction (t with 7 degrees of freedom: p ≈
    // 0.005), and every seed's car 2 within 0.05 of it: followers that ignored their leader
    // (s.d. ≈ 0) or passed on more than it (a wrong λ or κ) fail here.
    let v0 = 38.0 / 3.6;
    let spec = ModelSpec::preset("fvdm").unwrap();
    let curves: Vec<Vec<f64>> = SEEDS
        .map(|seed| {
            run(&spec, &paper::figure7_scenario(), seed)
                .unwrap()
                .std_speed
        })
        .collect();
    assert!(curves.iter().all(|s| (s[0] - 0.1).abs() < 0.03), "leaders");
    for n in [2usize, 10, 40] {
        let want = fvdm_sd_ratio(v0, 10.0, n as i32);
        let ratios: Vec<f64> = curves.iter().map(|s| s[n - 1] / s[0]).collect();
        let k = ratios.len() as f64;
        let mean = ratios.iter().sum::<f64>() / k;
        let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
        assert!(
            (mean - want).abs() <= 4.0 * sd / k.sqrt(),
            "car {n}: s.d. {mean:.4} ± {sd:.4} of the leader's, its transfer gives {want:.4}"
        );
        if n == 2 {
            assert!((want - 0.954).abs() < 0.001, "{want}");
            for (seed, r) in SEEDS.zip(&ratios) {
                assert!((r - want).abs() < 0.05, "seed {seed}: car 2 at {r:.4}");
            }
        }
    }
    // Does not grow: car 40's s.d. is within 2 % of car 2's by the transfer (1.016 ×), and
    // every seed is called "no growth" (its curvature statistic, large on so small a rise,
    // is not read).
    assert!(fvdm_sd_ratio(v0, 10.0, 40) / fvdm_sd_ratio(v0, 10.0, 2) < 1.02);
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
    assert_eq!(sim::table1::PAPER_TABLE1.len(), ids.len());
}
