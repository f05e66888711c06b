//! A run's trajectories recorded only inside a time window: the detail of a zoomed time–space
//! diagram.
//! A run is a pure function of (model spec, scenario, seed) (see [`super::run`]), so running
//! the seed again from t = 0 and keeping only the samples inside [start, end] at a finer
//! interval gives the very states the coarse record holds where their times coincide, bit for
//! bit (tests/trajectory_window.rs checks it), at the memory of the window alone.
//!
//! The loop is the run loop of [`super::Simulation`] (the platoon set up as the scenario's
//! start says, the drivers' generator `seed_from_u64(seed)`, the model's `init`, then each step
//! the leader's command at t = step·dt and the model's step) without the std recorder and
//! without ghost cars, which change no car's bits ([`CarFollowing::FOLLOWER_BLOCK`]); samples
//! are converted to metres as the recorder does (x·unit, spacing (x_{k−1} − x_k)·unit).

use super::run::Trajectories;
use super::scenario::{LeaderDriver, Scenario, Start};
use crate::budget::{Limit, Limits};
use crate::models::with_model;
use crate::models::{
    try_with_capacity, CarFollowing, EngineRng, ModelSpec, ParamError, PlatoonState,
};
use rand::SeedableRng;

/// The trajectories of `spec` on `scenario` with `seed`, sampled every `interval` s (rounded to
/// whole model steps, at least one: 0 asks for the model's step) at the steps whose time lies
/// in `window` = [start, end] s, and whose step number is a multiple of that stride (so the
/// samples fall on the same steps as a coarse record whose interval is a multiple of it).
/// The run stops at the window's end or at the first non-finite state (the samples before it
/// are kept). Refused: a window that is not finite and increasing, or that does not overlap
/// the run (`window`), an interval that is negative or not finite (`interval`), and more
/// samples × cars than [`Limits::samples`] (`window`, before anything is allocated).
pub fn record_window(
    spec: &ModelSpec,
    scenario: &Scenario,
    seed: u64,
    window: (f64, f64),
    interval: f64,
    limits: &Limits,
) -> Result<Trajectories, ParamError> {
    spec.validate()?;
    scenario.validate_within(spec, limits)?;
    let dt = spec.dt();
    let (a, b) = window;
    if !(a.is_finite() && b.is_finite() && a < b && b > 0.0 && a <= scenario.duration) {
        return Err(ParamError::new(
            "window",
            format!(
                "[{a}, {b}] s is not a window of the run (finite, increasing, overlapping 0 to {} s)",
                scenario.duration
            ),
        ));
    }
    if !(interval.is_finite() && interval >= 0.0) {
        return Err(ParamError::new(
            "interval",
            format!("{interval} s is not a sampling interval (0 for the model's step, or a positive number of seconds)"),
        ));
    }
    let stride = ((interval / dt).round() as usize).max(1);
    let steps = scenario.steps(dt);
    // the steps inside the window on the stride's grid
    let first = ((a.max(0.0) / dt - 1e-9).ceil().max(0.0) as usize).div_ceil(stride) * stride;
    let last = (((b / dt) + 1e-9).floor() as usize).min(steps);
    let samples = if last >= first {
        (last - first) / stride + 1
    } else {
        0
    };
    let n = scenario.n_vehicles;
    limits
        .check_count(Limit::Samples, "window", samples as u128 * n as u128)
        .map_err(|e| {
            ParamError::from(e.with_detail(format!(
                " ({samples} samples of {n} cars every {} s; zoom out or record a shorter window)",
                stride as f64 * dt
            )))
        })?;
    with_model!(spec, m => record(m, scenario, seed, stride, (first, last), samples))
}

fn record<M: CarFollowing>(
    model: M,
    scenario: &Scenario,
    seed: u64,
    stride: usize,
    (first, last): (usize, usize),
    samples: usize,
) -> Result<Trajectories, ParamError> {
    let dt = model.dt();
    let unit = model.length_unit();
    let n = scenario.n_vehicles;
    let mut platoon = match scenario.start {
        Start::Standstill => PlatoonState::try_at_rest(n, model.standing_spacing())?,
        Start::Moving { speed, spacing } => {
            let mut p = PlatoonState::try_at_rest(n, spacing / unit)?;
            p.v.fill(speed / unit);
            p
        }
    };
    let mut rng = EngineRng::seed_from_u64(seed);
    model.init(&mut platoon, &mut rng);
    let mut leader = LeaderDriver::new(scenario, dt, unit, seed);
    let cells = samples.saturating_mul(n);
    let mut tr = Trajectories {
        interval: stride as f64 * dt,
        cars: n,
        t: try_with_capacity(samples, "the window's times")?,
        x: try_with_capacity(cells, "the window's positions")?,
        v: try_with_capacity(cells, "the window's speeds")?,
        spacing: try_with_capacity(cells, "the window's spacings")?,
    };
    let mut keep = |step: usize, t: f64, p: &PlatoonState<M::Drivers>| {
        if step >= first && step <= last && step % stride == 0 {
            tr.t.push(t);
            tr.x.extend(p.x.iter().map(|&x| x * unit));
            tr.v.extend(p.v.iter().map(|&v| v * unit));
            tr.spacing.push(f64::NAN);
            tr.spacing
                .extend((1..n).map(|k| (p.x[k - 1] - p.x[k]) * unit));
        }
    };
    let finite = |p: &PlatoonState<M::Drivers>| p.x.iter().chain(&p.v).all(|q| q.is_finite());
    if !finite(&platoon) {
        return Ok(tr);
    }
    keep(0, 0.0, &platoon);
    for step in 1..=last {
        let t = step as f64 * dt;
        let cmd = leader.command(t);
        model.step(&mut platoon, cmd, &mut rng);
        if !finite(&platoon) {
            break;
        }
        keep(step, t, &platoon);
    }
    Ok(tr)
}
