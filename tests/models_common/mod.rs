//! Shared helpers of the model-equation tests: reference integration rules written from
//! docs/MODELS.md#integration, tolerances, neighbouring floats and seeded generators.
#![allow(dead_code)]

use platoon_lab::models::{EngineRng, LeaderCommand};
use rand::SeedableRng;

/// The engine's generator with `seed` (the one a run with this seed starts from).
pub fn rng(seed: u64) -> EngineRng {
    EngineRng::seed_from_u64(seed)
}

/// The next float above `x` (finite `x`).
pub fn up(x: f64) -> f64 {
    if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

/// The next float below `x` (finite `x`).
pub fn down(x: f64) -> f64 {
    -up(-x)
}

/// Asserts `got` ≈ `want` within `tol` relative to max(|want|, 1).
#[track_caller]
pub fn near(got: f64, want: f64, tol: f64, what: &str) {
    let scale = want.abs().max(1.0);
    assert!(
        (got - want).abs() <= tol * scale,
        "{what}: got {got:e}, want {want:e} (difference {:e}, tolerance {:e})",
        got - want,
        tol * scale
    );
}

/// Asserts `got` ≈ `want` within `tol` relative to |want|.
#[track_caller]
pub fn near_rel(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs(),
        "{what}: got {got:e}, want {want:e} (relative difference {:e}, tolerance {tol:e})",
        ((got - want) / want).abs()
    );
}

/// The tolerance of the hand computations against the engine's: the engine's tanh/exp are a
/// few ulp from the platform's and it multiplies by reciprocals where the test divides, so the
/// two differ in the last bits; any wrong coefficient, sign or branch is many orders larger.
pub const TOL: f64 = 1e-12;

/// The integration rule (docs/MODELS.md#integration) for a follower with constant acceleration `a` over `dt`:
/// v ← max(v + a·dt, 0), x ← x + v·dt + ½a·dt², and a car that would reverse stops inside the
/// step, after v/|a| seconds, having covered v²/(2|a|).
pub fn ballistic_ref(x: f64, v: f64, a: f64, dt: f64) -> (f64, f64) {
    if v + a * dt >= 0.0 {
        (x + v * dt + 0.5 * a * dt * dt, v + a * dt)
    } else {
        let t_stop = v / -a;
        (x + v * t_stop + 0.5 * a * t_stop * t_stop, 0.0)
    }
}

/// The leader's speed after one step under `cmd` when its free-road rule gives `v_free`
/// (mod.rs, `LeaderCommand`): exact → the target; else the free speed, never above the target,
/// never below 0.
pub fn leader_ref(v_free: f64, cmd: LeaderCommand) -> f64 {
    if cmd.exact || v_free > cmd.target {
        cmd.target.max(0.0)
    } else {
        v_free.max(0.0)
    }
}

/// One parallel step of a model dv/dt = f(spacing, v, v_ahead) computed from the state at the
/// start of the step (eq. 1–2): every follower by [`ballistic_ref`] with f of its own speed and
/// spacing and the car ahead's speed before the step; the leader by [`leader_ref`] from
/// v + free(v)·dt, its position by the mean of its two speeds (constant acceleration).
pub fn acceleration_step(
    x: &[f64],
    v: &[f64],
    f: impl Fn(f64, f64, f64) -> f64,
    free: impl Fn(f64) -> f64,
    dt: f64,
    cmd: LeaderCommand,
) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let (mut x1, mut v1) = (x.to_vec(), v.to_vec());
    for k in 1..n {
        let a = f(x[k - 1] - x[k], v[k], v[k - 1]);
        (x1[k], v1[k]) = ballistic_ref(x[k], v[k], a, dt);
    }
    let vl = leader_ref(v[0] + free(v[0]) * dt, cmd);
    x1[0] = x[0] + 0.5 * (v[0] + vl) * dt;
    v1[0] = vl;
    (x1, v1)
}

/// Asserts two platoon states (positions, speeds) agree within [`TOL`].
#[track_caller]
pub fn same_state(what: &str, x: &[f64], v: &[f64], want_x: &[f64], want_v: &[f64]) {
    assert_eq!(x.len(), want_x.len(), "{what}: cars");
    for k in 0..x.len() {
        near(x[k], want_x[k], TOL, &format!("{what}: x of car {}", k + 1));
        near(v[k], want_v[k], TOL, &format!("{what}: v of car {}", k + 1));
    }
}

/// A leader command.
pub fn cmd(target: f64, exact: bool) -> LeaderCommand {
    LeaderCommand { target, exact }
}
