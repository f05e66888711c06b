//! What every command shares: the scenario flags, the error and outcome types, the parsers of
//! `--set`, `--leader-noise` and number lists, the seeds of `--seeds K --seed BASE`, and the
//! std curve as text. The dispatcher (`cli.rs`) and the command modules import from here;
//! nothing here imports them.

use clap::Args;
use platoon_lab::budget::{Limits, Plain};
use platoon_lab::models::{ModelSpec, ParamError};
use platoon_lab::sim::{self, paper, Perturbation, Scenario};
use serde_json::Value;

/// The scenario options shared by every command that simulates a platoon (simulate, std,
/// transfer, occupancy).
#[derive(Args, Clone)]
pub(crate) struct ScenarioArgs {
    /// Number of cars, leader included.
    #[arg(long, default_value_t = 95)]
    pub(crate) n: usize,
    /// Leader cruise speed v_l, km/h.
    #[arg(long = "vl-kmh", default_value_t = 38.0)]
    pub(crate) vl_kmh: f64,
    /// Run length, s.
    #[arg(long, default_value_t = 1500.0)]
    pub(crate) duration: f64,
    /// Window START:END, s, the std is taken over (transfer, occupancy: the analysis window;
    /// a measured platoon's default is its whole record); default: from 300 s, or a fifth of a
    /// shorter run, to the end of the run: 300:1500 for the paper's 1500 s, 80:400 for 400 s
    /// (field: the grid's time window, default the whole run).
    #[arg(long)]
    pub(crate) window: Option<String>,
    /// Set a model parameter, NAME=VALUE (repeatable; see `platoon-lab models`).
    #[arg(long = "set")]
    pub(crate) set: Vec<String>,
    /// Ornstein-Uhlenbeck noise on the leader's target speed: SD (m/s),CORRELATION_TIME (s).
    #[arg(long = "leader-noise")]
    pub(crate) leader_noise: Option<String>,
    /// One deceleration pulse of the leader: START (s),DEPTH (m/s),DURATION (s).
    #[arg(long)]
    pub(crate) pulse: Option<String>,
}

/// A failed command: the message for stderr.
pub(crate) struct CliError(pub(crate) String);

impl<E: std::fmt::Display> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError(e.to_string())
    }
}

pub(crate) fn numbers(
    option: &str,
    text: &str,
    sep: char,
    count: usize,
) -> Result<Vec<f64>, CliError> {
    let parts: Vec<&str> = text.split(sep).collect();
    if parts.len() != count {
        return Err(CliError(format!(
            "--{option} {text}: expected {count} numbers separated by '{sep}'"
        )));
    }
    if text.len() > 200 {
        return Err(CliError(format!(
            "--{option}: {} characters; expected {count} numbers separated by '{sep}'",
            text.len()
        )));
    }
    parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            p.trim().parse::<f64>().map_err(|_| {
                CliError(format!(
                    "--{option} {text}: value {} (`{p}`) is not a number",
                    i + 1
                ))
            })
        })
        .collect()
}

/// `--leader-noise SD,CORRELATION_TIME`: Ornstein-Uhlenbeck noise on the leader's target speed.
pub(crate) fn leader_noise(text: &str) -> Result<Perturbation, CliError> {
    let v = numbers("leader-noise", text, ',', 2)?;
    Ok(Perturbation::OrnsteinUhlenbeck {
        sd: v[0],
        correlation_time: v[1],
    })
}

/// The preset of `model` with the `--set NAME=VALUE` changes applied.
pub(crate) fn model_spec(model: &str, set: &[String]) -> Result<ModelSpec, CliError> {
    let mut spec = ModelSpec::preset(model)?;
    for s in set {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| CliError(format!("--set {s}: expected NAME=VALUE")))?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| CliError(format!("--set {s}: `{value}` is not a number")))?;
        spec.set(name.trim(), v)?;
    }
    Ok(spec)
}

impl ScenarioArgs {
    /// The leader's perturbation the flags ask for (`None` when neither --leader-noise nor
    /// --pulse is given).
    pub(crate) fn perturbation(&self) -> Result<Option<Perturbation>, CliError> {
        Ok(match (&self.leader_noise, &self.pulse) {
            (Some(_), Some(_)) => {
                return Err(CliError(
                    "--leader-noise and --pulse cannot be combined".into(),
                ))
            }
            (Some(s), None) => Some(leader_noise(s)?),
            (None, Some(s)) => {
                let v = numbers("pulse", s, ',', 3)?;
                Some(Perturbation::Pulse {
                    start: v[0],
                    depth: v[1],
                    duration: v[2],
                })
            }
            (None, None) => None,
        })
    }

    /// The scenario of the flags: the window as typed or the default one of the duration, no
    /// perturbation unless one is asked for.
    pub(crate) fn scenario(&self) -> Result<Scenario, CliError> {
        let w = match &self.window {
            Some(text) => numbers("window", text, ':', 2)?,
            None => {
                let (a, b) = paper::default_window(self.duration);
                vec![a, b]
            }
        };
        Ok(Scenario {
            n_vehicles: self.n,
            leader_speed: self.vl_kmh / 3.6,
            duration: self.duration,
            window: (w[0], w[1]),
            perturbation: self.perturbation()?.unwrap_or(Perturbation::None),
            trajectory_interval: 0.0,
            ..Scenario::default()
        })
    }
}

/// A command's result: its JSON document and its text.
pub(crate) type Outcome = Result<(Value, String), CliError>;

/// A std curve as text, `car:std` (m/s): every car of a platoon of up to 30, else car 1, every
/// tenth and the last.
pub(crate) fn short_curve(c: &[f64]) -> String {
    let all = c.len() <= 30;
    let pick: Vec<String> = c
        .iter()
        .enumerate()
        .filter(|(i, _)| all || *i == 0 || (i + 1) % 10 == 0 || *i + 1 == c.len())
        .map(|(i, v)| format!("{}:{:.3}", i + 1, Plain(*v)))
        .collect();
    pick.join(" ")
}

/// A std curve as text, every car (`car:std`, m/s).
pub(crate) fn every_car(c: &[f64]) -> String {
    c.iter()
        .enumerate()
        .map(|(i, v)| format!("{}:{:.3}", i + 1, Plain(*v)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The core's refusal of the request `what` (`std`), worded for the command line: a seed
/// setting by its flag (`--seeds: 0 is not allowed: …`, `--seed: …`), the budget's refusal of
/// the whole request by its name (`std: 1e10 recorded samples is more than …`), anything else
/// as the core says it.
pub(crate) fn request_error(what: &str) -> impl Fn(ParamError) -> CliError + '_ {
    move |e| match e.parameter.as_str() {
        "seeds" | "seed" => CliError(format!("--{}: {}", e.parameter, e.message)),
        p if p == what => CliError(format!("{what}: {}", e.message)),
        _ => CliError::from(e),
    }
}

/// The seeds BASE..BASE+K−1 of `--seeds K --seed BASE`, by the core's rule for an ensemble's
/// seeds ([`sim::seed_count`], [`sim::checked_seeds`]), refused before they are allocated.
pub(crate) fn ensemble_seeds(k: usize, base: u64) -> Result<Vec<u64>, CliError> {
    sim::seed_count(k as f64, &Limits::current()).map_err(request_error(""))?;
    sim::checked_seeds(base, k as u64).map_err(request_error(""))
}
