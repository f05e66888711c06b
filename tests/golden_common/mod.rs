//! The golden numbers that natively and in the browser must be the same bits: a hash of a seeded
//! run of every model against one literal per model, the branchless min/max choices against the
//! scalar rules, and a hash of 10⁶ standard normal draws. tests/golden.rs checks them natively,
//! tests/web.rs in headless Chromium.
#![allow(dead_code)]

use platoon_lab::models::{math, ModelSpec};
use platoon_lab::sim::{self, Perturbation, RunResult, Scenario};

/// FNV-1a over the bit patterns of every number a run reports that the page shows.
pub fn run_hash(r: &RunResult) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let t = &r.trajectories;
    let series = [&r.std_speed, &r.mean_speed, &t.t, &t.x, &t.v, &t.spacing];
    for s in series {
        s.iter().copied().for_each(&mut eat);
    }
    for tr in &r.traces {
        for s in [&tr.v, &tr.v_ahead, &tr.spacing] {
            s.iter().copied().for_each(&mut eat);
        }
    }
    eat(r.min_spacing);
    eat(r.collisions as f64);
    h
}

/// A short seeded run of every model with the leader's OU noise on (so exp/tanh/pow and both
/// random streams are exercised).
pub fn golden_scenario() -> Scenario {
    Scenario {
        n_vehicles: 30,
        duration: 400.0,
        window: (100.0, 400.0),
        perturbation: Perturbation::OrnsteinUhlenbeck {
            sd: 0.3,
            correlation_time: 10.0,
        },
        trajectory_interval: 5.0,
        trace_cars: vec![2, 30],
        ..Scenario::default()
    }
}

pub const GOLDEN_SEED: u64 = 20240607;

/// The hashes of [`golden_scenario`] with [`GOLDEN_SEED`], per model. They change only when
/// the engine's numbers change: then update them from the failing test's message — natively
/// and in the browser they must stay equal.
pub const GOLDEN: [(&str, u64); 8] = [
    ("ovm", 0x4bd3befbbb47dbdc),
    ("fvdm", 0x650329ae1fa91278),
    ("idm", 0x85f4fa577015f3f9),
    ("newell", 0x992f5f8d1f9908ca),
    ("2d-idm", 0xf1708e31342f3117),
    ("sdam", 0x99c37e08b543f3ba),
    ("kkw", 0x3676ebb94375e1b0),
    ("insensitive", 0x3613c3bef378dc28),
];

pub fn golden_mismatches() -> Vec<String> {
    GOLDEN
        .iter()
        .filter_map(|&(model, want)| {
            let spec = ModelSpec::preset(model).expect("preset");
            let r = sim::run(&spec, &golden_scenario(), GOLDEN_SEED).expect("run");
            let got = run_hash(&r);
            (got != want).then(|| format!("(\"{model}\", {got:#018x}), // was {want:#018x}"))
        })
        .collect()
}

/// Pairs where `math::min_to_branchless`, `max_to_branchless` (in wasm `f64x2.pmin`, `pmax`) or
/// `pick_branchless` (`v128.bitselect`) does not choose, bit for bit, what the scalar rules
/// choose (`if x > limit { limit } else { x }`: NaN x kept, signed zeros kept).
pub fn branchless_mismatches() -> Vec<String> {
    let values = [
        f64::NEG_INFINITY,
        -1.5,
        -0.0,
        0.0,
        1e-300,
        1.5,
        2.0,
        f64::INFINITY,
        f64::NAN,
    ];
    let mut bad = Vec::new();
    for &x in &values {
        for &limit in &values {
            let want = if x > limit { limit } else { x };
            let got = math::min_to_branchless(x, limit);
            if got.to_bits() != want.to_bits() {
                bad.push(format!(
                    "min_to_branchless({x:?}, {limit:?}) = {got:?}, want {want:?}"
                ));
            }
        }
    }
    bad
}

/// A hash of 10⁶ standard normal draws (about 260 from the tail, 12 000 through the wedge test,
/// the paths that take log and exp) from a fixed seed.
pub fn normal_draws_hash() -> u64 {
    use rand::SeedableRng;
    let mut rng = platoon_lab::models::EngineRng::seed_from_u64(99);
    (0..1_000_000).fold(0u64, |h, _| {
        let z = platoon_lab::models::normal::standard_normal(&mut rng);
        h.rotate_left(5) ^ z.to_bits()
    })
}

pub const NORMAL_DRAWS_HASH: u64 = 0x9a188a260d9c08a3;
