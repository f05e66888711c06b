//! `transfer`: the empirical transfer function from car K − 1 to car K, of a simulated run or
//! a measured platoon (`platoon_lab::growth`), beside the linear theory where the model has one.

use crate::cli::{leader_noise, model_spec, CliError, Outcome};
use clap::Args;
use platoon_lab::budget::{Limits, Plain};
use platoon_lab::growth::{self, Transfer};
use platoon_lab::ngsim::{self, SpeedColumns, SpeedUnit};
use platoon_lab::sim::{paper, Scenario};

/// The transfer from car K − 1 to car K: Welch's gain, phase and coherence of their speeds.
#[derive(Args)]
pub struct TransferArgs {
    /// A measured platoon: a CSV with a time column and one speed column per car, leader first.
    #[arg(long)]
    platoon: Option<String>,
    /// The platoon file's time column (s).
    #[arg(long = "time-col")]
    time_col: Option<String>,
    /// The platoon file's speed columns, leader first: a comma-separated list or a glob.
    #[arg(long = "speed-cols")]
    speed_cols: Option<String>,
    /// Unit of the platoon file's speeds: m/s, km/h, mph or ft/s.
    #[arg(long, default_value = "m/s")]
    unit: String,
    /// A simulated platoon instead: the model id (ovm, fvdm, idm, newell, 2d-idm, sdam, kkw,
    /// insensitive).
    #[arg(long)]
    model: Option<String>,
    /// Simulated: number of cars, leader included.
    #[arg(long, default_value_t = 95)]
    n: usize,
    /// Simulated: leader cruise speed v_l, km/h.
    #[arg(long = "vl-kmh", default_value_t = 38.0)]
    vl_kmh: f64,
    /// Simulated: run length, s.
    #[arg(long, default_value_t = 1500.0)]
    duration: f64,
    /// Simulated: set a model parameter, NAME=VALUE (repeatable).
    #[arg(long = "set")]
    set: Vec<String>,
    /// Simulated: Ornstein-Uhlenbeck noise on the leader's target speed, SD (m/s),TAU (s)
    /// (default: Figure 7's 0.1,10, so that there is something to transfer).
    #[arg(long = "leader-noise")]
    leader_noise: Option<String>,
    /// Simulated: seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The follower K: the transfer is from car K − 1 to car K.
    #[arg(long, default_value_t = 2)]
    car: usize,
    /// Window A:B, s (default: a simulated run's default std window; a record's whole length).
    #[arg(long)]
    window: Option<String>,
    /// Segment length, s (rounded down to a power of two of samples; default a quarter of the
    /// window).
    #[arg(long)]
    segment: Option<f64>,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn transfer(a: &TransferArgs) -> Outcome {
    let window = match &a.window {
        Some(w) => Some(platoon_lab::calib::record::parse_window_option(
            "--window", w,
        )?),
        None => None,
    };
    let t = match (&a.platoon, &a.model) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(CliError(
                "give --platoon FILE (a measured platoon) or --model M (a simulated one)".into(),
            ))
        }
        (None, Some(model)) => {
            let spec = model_spec(model, &a.set)?;
            let perturbation = match &a.leader_noise {
                Some(s) => leader_noise(s)?,
                None => paper::figure7_noise(),
            };
            let scenario = Scenario {
                n_vehicles: a.n,
                leader_speed: a.vl_kmh / 3.6,
                duration: a.duration,
                window: window.unwrap_or_else(|| paper::default_window(a.duration)),
                perturbation,
                ..Scenario::default()
            };
            growth::simulated_transfer(&spec, &scenario, a.seed, a.car, a.segment)?
        }
        (Some(path), None) => {
            let need = |v: &Option<String>, flag: &str| {
                v.clone()
                    .ok_or_else(|| CliError(format!("--platoon needs {flag}")))
            };
            let unit = SpeedUnit::parse_or_explain(&a.unit).map_err(|e| format!("--unit {e}"))?;
            let p = std::path::Path::new(path);
            let bytes = ngsim::read_capped_file(p, &Limits::current())?;
            let cols = SpeedColumns::parse(&need(&a.speed_cols, "--speed-cols")?);
            let table = ngsim::read_columns(
                &bytes,
                &ngsim::file_name(p),
                &need(&a.time_col, "--time-col")?,
                &[("speed", &cols)],
            )
            .map_err(|e| e.message)?;
            let k = unit.to_mps();
            let speeds: Vec<Vec<f64>> = table.groups[0]
                .iter()
                .map(|c| c.values.iter().map(|v| v * k).collect())
                .collect();
            growth::measured_transfer(&table.time, &speeds, a.car, window, a.segment)?
        }
    };
    Ok((serde_json::to_value(&t)?, text(&t)))
}

fn text(t: &Transfer) -> String {
    let e = &t.estimate;
    let mut s = format!(
        "transfer from car {} to car {} over {}:{} s: {} segments of {} s ({} samples of {} s)\nω (rad/s)  gain  phase (rad)  coherence{}\n",
        t.car - 1,
        t.car,
        Plain(t.window.0),
        Plain(t.window.1),
        e.segments,
        Plain(e.segment_s),
        e.segment_samples,
        Plain(t.dt),
        if t.theory_gain.is_some() { "  |H(jω)| (eq. 10)" } else { "" }
    );
    // Up to 1 rad/s: the band where car-following disturbances live.
    for i in (0..e.omega.len()).filter(|&i| e.omega[i] <= 1.0) {
        s += &format!(
            "{:.4}  {:.4}  {:.4}  {:.4}",
            Plain(e.omega[i]),
            Plain(e.gain[i]),
            Plain(e.phase[i]),
            Plain(e.coherence[i])
        );
        if let Some(th) = &t.theory_gain {
            s += &format!("  {:.4}", Plain(th[i]));
        }
        s += "\n";
    }
    s.trim_end().to_string()
}
