//! The paper's platoon set-up (Section 5) and the leader perturbations the lab adds for Figure 7
//! (docs/MODELS.md#scenario, docs/MODELS.md#perturbations).

use crate::budget::{readable_number, Limit, Limits, DEFAULT_LIMITS};
use crate::models::normal::standard_normal;
use crate::models::EngineRng;
use crate::models::{LeaderCommand, ModelSpec, ParamError};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// Largest platoon a scenario accepts by default ([`crate::budget::Limits::cars`]).
pub const MAX_VEHICLES: usize = DEFAULT_LIMITS.cars as usize;
/// Largest run length in seconds (about 11.6 days of traffic).
pub const MAX_DURATION: f64 = 1.0e6;
/// Largest number of vehicle-updates one run may ask for by default
/// ([`crate::budget::Limits::updates`]).
pub const MAX_VEHICLE_UPDATES: f64 = DEFAULT_LIMITS.updates as f64;
/// Largest number of recorded samples one run may keep by default
/// ([`crate::budget::Limits::samples`]).
pub const MAX_RECORDED_CELLS: f64 = DEFAULT_LIMITS.samples as f64;

/// What disturbs the leader once it has started (off by default; docs/MODELS.md#perturbations).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Perturbation {
    /// The leader holds v_l exactly.
    #[default]
    None,
    /// Ornstein–Uhlenbeck noise u(t) on the leader's target speed v_l + u, with stationary s.d.
    /// `sd` (m/s) and correlation time `correlation_time` (s), started at u(0) = 0 and advanced
    /// with the exact discretisation u ← u·e^{−Δt/θ} + sd·√(1 − e^{−2Δt/θ})·N(0, 1).
    OrnsteinUhlenbeck {
        /// Stationary s.d. of u, m/s.
        sd: f64,
        /// Correlation time θ, s.
        correlation_time: f64,
    },
    /// One triangular dip of the target speed: from `start` (s) over `duration` (s), down by
    /// `depth` (m/s) at the middle and back.
    Pulse {
        /// Start of the dip, s.
        start: f64,
        /// Speed drop at the middle, m/s.
        depth: f64,
        /// Length of the dip, s.
        duration: f64,
    },
    /// Replay of a measured leader speed series (m/s, one value every `dt` s) from time
    /// `start` (s): before it the leader accelerates freely towards `speeds[0]`; from it the
    /// leader drives exactly at the linearly interpolated series, and holds the last value.
    Replay {
        /// Sampling interval of `speeds`, s.
        dt: f64,
        /// Measured leader speeds, m/s.
        speeds: Vec<f64>,
        /// Time the replay starts, s.
        start: f64,
    },
}

/// How the platoon starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Start {
    /// All cars at rest at the model's standing spacing (the paper's Section 5).
    #[default]
    Standstill,
    /// All cars moving at `speed` (m/s), `spacing` (m, front to front) apart: a steady platoon
    /// when `spacing` is the model's equilibrium spacing for `speed`.
    Moving {
        /// Speed of every car, m/s.
        speed: f64,
        /// Spacing (front to front), m.
        spacing: f64,
    },
}

/// A platoon run's set-up. `Default` is the paper's Section 5 scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// N, cars in the platoon including the leader (car 1).
    pub n_vehicles: usize,
    /// v_l, the leader's cruise speed in m/s (38 km/h in the paper).
    pub leader_speed: f64,
    /// Run length in s.
    pub duration: f64,
    /// Std window [start, end] in s: speeds at step times inside it are sampled.
    pub window: (f64, f64),
    /// How the platoon starts.
    pub start: Start,
    /// Leader perturbation.
    pub perturbation: Perturbation,
    /// Interval of the decimated trajectories in s (0 = keep none). Rounded to whole steps.
    pub trajectory_interval: f64,
    /// Cars (1-based) whose speed and spacing are recorded at every step (Figure 8).
    pub trace_cars: Vec<usize>,
    /// Record each car's peak-to-peak speed amplitude over the window
    /// ([`super::RunResult::peak_to_peak_speed`]; empty otherwise). Off by default: tracking
    /// the extremes at every step costs a fast model about a fifth of its step.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub speed_amplitude: bool,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            n_vehicles: 95,
            leader_speed: 38.0 / 3.6,
            duration: 1500.0,
            window: (300.0, 1500.0),
            start: Start::Standstill,
            perturbation: Perturbation::None,
            trajectory_interval: 1.0,
            trace_cars: Vec::new(),
            speed_amplitude: false,
        }
    }
}

/// A perturbation's start must be inside the run [0, duration).
fn starts_inside(start: f64, duration: f64) -> Result<(), ParamError> {
    if !(start.is_finite() && start >= 0.0 && start < duration) {
        return Err(bad(
            "perturbation.start",
            format!(
                "{} s is outside the run: a perturbation starts from 0 s to before the run's end at {duration} s",
                readable_number(start)
            ),
        ));
    }
    Ok(())
}

fn bad(parameter: &str, message: String) -> ParamError {
    ParamError::new(format!("scenario.{parameter}"), message)
}

fn finite_in(
    parameter: &str,
    value: f64,
    min: f64,
    max: f64,
    unit: &str,
) -> Result<(), ParamError> {
    if !value.is_finite() || value < min || value > max {
        return Err(bad(
            parameter,
            format!(
                "{} {unit} is outside the allowed range {min} to {max} {unit}",
                readable_number(value)
            ),
        ));
    }
    Ok(())
}

/// Resamples a measured speed series `v` (m/s) at times `t` (s, increasing) every `dt` s from
/// `t[0]` to the last time, by linear interpolation: the series a replayed leader drives
/// ([`Scenario::replaying_leader`]). Refused, before anything is allocated, when the two
/// series differ in length, are empty or not finite, or would give more than `max` samples.
pub fn resample_speeds(t: &[f64], v: &[f64], dt: f64, max: u64) -> Result<Vec<f64>, ParamError> {
    if t.is_empty() || t.len() != v.len() {
        return Err(bad(
            "perturbation.speeds",
            format!(
                "a measured speed series needs as many times as speeds, at least one ({} times, {} speeds)",
                t.len(),
                v.len()
            ),
        ));
    }
    if !(dt.is_finite() && dt > 0.0) || t.iter().chain(v).any(|x| !x.is_finite()) {
        return Err(bad(
            "perturbation.speeds",
            "a measured speed series must be finite, with a time step above 0 s".into(),
        ));
    }
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let span = ((t1 - t0) / dt + 1e-6).floor();
    if !(span >= 0.0 && span < max as f64) {
        return Err(bad(
            "perturbation.speeds",
            format!(
                "{} s to {} s every {dt} s is not a series of 1 to {max} samples",
                readable_number(t0),
                readable_number(t1)
            ),
        ));
    }
    let n = span as usize + 1;
    let last = t.len() - 1;
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let tk = t0 + k as f64 * dt;
        while j + 1 < last && t[j + 1] < tk {
            j += 1;
        }
        let (a, b) = (t[j], t[(j + 1).min(last)]);
        let f = if b > a {
            ((tk - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(v[j] * (1.0 - f) + v[(j + 1).min(last)] * f);
    }
    Ok(out)
}

impl Scenario {
    /// This scenario with its leader replaying `speeds` (m/s every `dt` s) from the start of
    /// the std window ([`Perturbation::Replay`]): the window is stretched to cover the series
    /// plus 1.5 s per car for the disturbance to reach the last car, and the run lengthened to
    /// the window's end when it is shorter.
    pub fn replaying_leader(&self, dt: f64, speeds: Vec<f64>) -> Scenario {
        let start = self.window.0;
        let end = start + speeds.len() as f64 * dt + 1.5 * self.n_vehicles as f64;
        Scenario {
            perturbation: Perturbation::Replay { dt, speeds, start },
            window: (start, end),
            duration: self.duration.max(end),
            ..self.clone()
        }
    }

    /// Number of model steps the run takes with time step `dt`.
    pub fn steps(&self, dt: f64) -> usize {
        (self.duration / dt + 1e-9).floor() as usize
    }

    /// Checks the scenario against the model that will run it and this process's limits
    /// ([`Limits::current`]); the error names the setting (`scenario.n_vehicles`,
    /// `scenario.window`, ...) and the allowed range.
    pub fn validate(&self, spec: &ModelSpec) -> Result<(), ParamError> {
        self.validate_within(spec, &Limits::current())
    }

    /// [`Scenario::validate`] against given limits: cars, traced cars, and one run's
    /// vehicle-updates and recorded samples ([`Scenario::cost`] of one run).
    pub fn validate_within(&self, spec: &ModelSpec, limits: &Limits) -> Result<(), ParamError> {
        let dt = spec.dt();
        let n = self.n_vehicles;
        if n == 0 || n as u64 > limits.cars {
            return Err(bad(
                "n_vehicles",
                format!(
                    "{n} cars is outside the allowed range 1 to {}{}",
                    limits.cars,
                    crate::budget::raise_hint(Limit::Cars)
                ),
            ));
        }
        let v_max = spec.max_speed();
        if !self.leader_speed.is_finite() || self.leader_speed <= 0.0 || self.leader_speed > v_max {
            return Err(bad(
                "leader_speed",
                format!(
                    "{} m/s ({} km/h) is outside the allowed range: above 0 and at most the {} model's v_max {:.3} m/s ({:.1} km/h)",
                    readable_number(self.leader_speed),
                    {
                        let kmh = self.leader_speed * 3.6;
                        if kmh.abs() < 1e7 {
                            format!("{kmh:.1}")
                        } else {
                            readable_number(kmh)
                        }
                    },
                    spec.id(),
                    v_max,
                    v_max * 3.6
                ),
            ));
        }
        finite_in("duration", self.duration, dt, MAX_DURATION, "s").map_err(|e| {
            bad(
                "duration",
                format!("{} (the model's time step is {dt} s)", e.message),
            )
        })?;
        let (a, b) = self.window;
        if !(a.is_finite() && b.is_finite() && a >= 0.0 && b <= self.duration && b - a >= dt) {
            return Err(bad(
                "window",
                format!(
                    "{}:{} s must lie inside the run 0:{} s, start before end, and span at least one time step ({dt} s)",
                    readable_number(a),
                    readable_number(b),
                    self.duration
                ),
            ));
        }
        if !(self.trajectory_interval == 0.0
            || (self.trajectory_interval.is_finite() && self.trajectory_interval > 0.0))
        {
            return Err(bad(
                "trajectory_interval",
                format!(
                    "{} s must be 0 (no trajectories) or a positive number of seconds",
                    readable_number(self.trajectory_interval)
                ),
            ));
        }
        limits
            .check_count(
                Limit::TraceCars,
                "scenario.trace_cars",
                self.trace_cars.len() as u128,
            )
            .map_err(ParamError::from)?;
        for &car in &self.trace_cars {
            if car == 0 || car > n {
                return Err(bad(
                    "trace_cars",
                    format!("car {car} is not in the platoon (cars are numbered 1 to {n})"),
                ));
            }
        }
        let steps = self.steps(dt);
        let cost = self.cost(spec, 1);
        limits
            .check_count(Limit::Updates, "scenario.duration", cost.vehicle_updates)
            .map_err(|e| {
                e.with_detail(format!(
                    " ({n} cars for {} s, {steps} steps of {dt} s)",
                    self.duration
                ))
            })?;
        limits
            .check_count(Limit::Samples, "scenario.trajectory_interval", cost.samples)
            .map_err(|e| {
                e.with_detail(format!(
                    " (trajectories of {n} cars every {} s, {} traced cars; use a longer interval or fewer traced cars)",
                    self.trajectory_interval,
                    self.trace_cars.len()
                ))
            })?;
        if let Start::Moving { speed, spacing } = self.start {
            finite_in("start.speed", speed, 0.0, v_max, "m/s")?;
            finite_in("start.spacing", spacing, 0.0, 1.0e4, "m")?;
        }
        self.perturbation.validate(self.duration, limits)
    }

    /// Refuses a trajectory interval that is not a whole number of model steps `dt`, which
    /// [`Scenario::trajectory_stride`] would round to the nearest (0.05 s to 0.1 s, 1.05 s to
    /// 1.1 s). Not part of [`Scenario::validate`]: the default interval of 1 s is taken as the
    /// nearest whole number of steps for a model whose step does not divide it (SDAM's τ of
    /// 1.2 s samples every 1.2 s); an interval someone asked for is checked here.
    pub fn check_trajectory_interval(&self, dt: f64) -> Result<(), ParamError> {
        let interval = self.trajectory_interval;
        if !(interval.is_finite() && interval > 0.0 && dt.is_finite() && dt > 0.0) {
            return Ok(());
        }
        let steps = interval / dt;
        let whole = steps.round();
        if whole >= 1.0 && (steps - whole).abs() <= 1e-9 * whole {
            return Ok(());
        }
        // Multiples printed without the floating-point noise of k·dt (0.30000000000000004).
        let at = |k: f64| readable_number((k * dt * 1e9).round() / 1e9);
        let (below, above) = (steps.floor(), steps.floor() + 1.0);
        let nearest = if below >= 1.0 {
            format!("{} s or {} s", at(below), at(above))
        } else {
            format!("{} s", at(above))
        };
        Err(bad(
            "trajectory_interval",
            format!(
                "{} s is not a multiple of the model's step {} s; use {}, {}, {} s, … (the nearest: {nearest}), or 0 for no trajectories",
                readable_number(interval),
                readable_number(dt),
                at(1.0),
                at(2.0),
                at(3.0)
            ),
        ))
    }

    /// Steps between two trajectory samples (0 = none): the interval in model steps, rounded
    /// to the nearest whole number (at least 1; [`Scenario::check_trajectory_interval`]
    /// refuses an interval that needs rounding).
    pub fn trajectory_stride(&self, dt: f64) -> usize {
        if self.trajectory_interval <= 0.0 {
            0
        } else {
            ((self.trajectory_interval / dt).round() as usize).max(1)
        }
    }

    /// Number of trajectory samples, the initial state included.
    pub fn trajectory_samples(&self, dt: f64) -> usize {
        match self.trajectory_stride(dt) {
            0 => 0,
            s => (self.steps(dt) / s).saturating_add(1),
        }
    }
}

impl Perturbation {
    /// Checks the perturbation of a run of `duration` s: it must start inside the run.
    fn validate(&self, run_end: f64, limits: &Limits) -> Result<(), ParamError> {
        match self {
            Perturbation::None => Ok(()),
            Perturbation::OrnsteinUhlenbeck {
                sd,
                correlation_time,
            } => {
                finite_in("perturbation.sd", *sd, 0.0, 20.0, "m/s")?;
                finite_in(
                    "perturbation.correlation_time",
                    *correlation_time,
                    0.01,
                    1.0e5,
                    "s",
                )
            }
            Perturbation::Pulse {
                start,
                depth,
                duration,
            } => {
                starts_inside(*start, run_end)?;
                finite_in("perturbation.depth", *depth, 0.0, 100.0, "m/s")?;
                finite_in("perturbation.duration", *duration, 0.01, MAX_DURATION, "s")
            }
            Perturbation::Replay { dt, speeds, start } => {
                finite_in("perturbation.dt", *dt, 0.001, 100.0, "s")?;
                starts_inside(*start, run_end)?;
                limits
                    .check_count(
                        Limit::Samples,
                        "scenario.perturbation.speeds",
                        speeds.len() as u128,
                    )
                    .map_err(ParamError::from)?;
                if speeds.is_empty() {
                    return Err(bad(
                        "perturbation.speeds",
                        "the replayed speed series is empty".into(),
                    ));
                }
                if let Some((i, v)) = speeds
                    .iter()
                    .enumerate()
                    .find(|(_, v)| !(v.is_finite() && **v >= 0.0 && **v <= 100.0))
                {
                    return Err(bad(
                        "perturbation.speeds",
                        format!(
                            "sample {i} is {} m/s; speeds must be finite, 0 to 100 m/s",
                            readable_number(*v)
                        ),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// Turns the scenario's leader into a [`LeaderCommand`] per step, in model units.
/// The OU noise has its own random stream, seeded from the run seed, so that switching the
/// noise on does not change the drivers' random numbers.
#[derive(Debug, Clone)]
pub(crate) struct LeaderDriver {
    v_l: f64,
    perturbation: Perturbation,
    unit: f64,
    ou: f64,
    ou_decay: f64,
    ou_kick: f64,
    rng: EngineRng,
}

/// Offset mixed into the run seed for the leader's noise stream.
const LEADER_STREAM: u64 = 0x6C65_6164_6572_5F31; // "leader_1"

impl LeaderDriver {
    pub(crate) fn new(scenario: &Scenario, dt: f64, unit: f64, seed: u64) -> Self {
        let (ou_decay, ou_kick) = match scenario.perturbation {
            Perturbation::OrnsteinUhlenbeck {
                sd,
                correlation_time,
            } => {
                let decay = libm::exp(-dt / correlation_time);
                (decay, sd * (1.0 - decay * decay).max(0.0).sqrt())
            }
            _ => (0.0, 0.0),
        };
        LeaderDriver {
            v_l: scenario.leader_speed,
            perturbation: scenario.perturbation.clone(),
            unit,
            ou: 0.0,
            ou_decay,
            ou_kick,
            rng: EngineRng::seed_from_u64(seed ^ LEADER_STREAM),
        }
    }

    /// The command for the step that ends at time `t` (s).
    pub(crate) fn command(&mut self, t: f64) -> LeaderCommand {
        let (target, exact) = match &self.perturbation {
            Perturbation::None => (self.v_l, false),
            Perturbation::OrnsteinUhlenbeck { .. } => {
                let z = standard_normal(&mut self.rng);
                self.ou = self.ou * self.ou_decay + self.ou_kick * z;
                ((self.v_l + self.ou).max(0.0), false)
            }
            Perturbation::Pulse {
                start,
                depth,
                duration,
            } => {
                let u = (t - start) / duration;
                let dip = if (0.0..=1.0).contains(&u) {
                    depth * (1.0 - (2.0 * u - 1.0).abs())
                } else {
                    0.0
                };
                ((self.v_l - dip).max(0.0), false)
            }
            Perturbation::Replay { dt, speeds, start } => {
                if t < *start {
                    (speeds[0], false)
                } else {
                    let s = (t - start) / dt;
                    let i = s.floor() as usize;
                    let v = if i + 1 >= speeds.len() {
                        speeds[speeds.len() - 1]
                    } else {
                        let f = s - i as f64;
                        speeds[i] * (1.0 - f) + speeds[i + 1] * f
                    };
                    (v, true)
                }
            }
        };
        LeaderCommand {
            target: target / self.unit,
            exact,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_measured_series_is_resampled_linearly_on_the_frame() {
        // Uneven times: 0, 0.2, 0.5 s; every 0.1 s from 0 to 0.5 s.
        let got = resample_speeds(&[0.0, 0.2, 0.5], &[0.0, 2.0, 5.0], 0.1, 100).unwrap();
        let want = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        // One sample gives one speed; a series longer than the cap is refused before it is made.
        assert_eq!(resample_speeds(&[3.0], &[7.0], 0.1, 100).unwrap(), [7.0]);
        let e = resample_speeds(&[0.0, 1e6], &[1.0, 1.0], 0.1, 100).unwrap_err();
        assert_eq!(e.parameter, "scenario.perturbation.speeds");
        assert!(resample_speeds(&[0.0, 1.0], &[1.0], 0.1, 100).is_err());
        assert!(resample_speeds(&[0.0, f64::NAN], &[1.0, 1.0], 0.1, 100).is_err());
    }

    /// An interval that is a whole number of steps passes (floating-point noise included); one
    /// that is not is refused naming the step and the nearest intervals that are.
    #[test]
    fn a_trajectory_interval_must_be_whole_model_steps() {
        let at = |interval: f64| Scenario {
            trajectory_interval: interval,
            ..Scenario::default()
        };
        for (interval, dt) in [(0.1, 0.1), (0.3, 0.1), (1.0, 0.1), (0.0, 0.1), (7.0, 1.0)] {
            at(interval).check_trajectory_interval(dt).unwrap();
            assert_eq!(
                at(interval).trajectory_stride(dt),
                (interval / dt).round() as usize
            );
        }
        at(2.4).check_trajectory_interval(1.2).unwrap();
        let e = at(0.05).check_trajectory_interval(0.1).unwrap_err();
        assert_eq!(e.parameter, "scenario.trajectory_interval");
        assert_eq!(
            e.message,
            "0.05 s is not a multiple of the model's step 0.1 s; use 0.1, 0.2, 0.3 s, … (the nearest: 0.1 s), or 0 for no trajectories"
        );
        let e = at(1.05).check_trajectory_interval(0.1).unwrap_err();
        assert!(
            e.message.contains("(the nearest: 1 s or 1.1 s)"),
            "{}",
            e.message
        );
        // SDAM's τ of 1.2 s does not divide the default 1 s: refused when asked for.
        assert!(at(1.0).check_trajectory_interval(1.2).is_err());
        assert_eq!(at(1.0).trajectory_stride(1.2), 1);
    }

    #[test]
    fn a_replayed_leader_stretches_the_window_for_the_platoon() {
        let s = Scenario::default().replaying_leader(0.1, vec![10.0; 3000]);
        // 300 s of replay from the window's start at 300 s, plus 1.5 s for each of 95 cars.
        assert_eq!(s.window, (300.0, 300.0 + 300.0 + 142.5));
        assert_eq!(s.duration, 1500.0);
        let long = Scenario::default().replaying_leader(0.1, vec![10.0; 20000]);
        assert_eq!(long.duration, long.window.1);
        assert!(matches!(long.perturbation, Perturbation::Replay { start, .. } if start == 300.0));
    }
}
