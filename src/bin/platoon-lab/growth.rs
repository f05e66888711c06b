//! `transfer`: the empirical transfer function from car K − 1 to car K, of a simulated run or
//! a measured platoon (`platoon_lab::growth`), beside the linear theory where the model has one;
//! `occupancy`: the region of the speed–spacing plane a follower covers, and its distance to
//! another input's.

use crate::args::{model_spec, CliError, Outcome, ScenarioArgs};
use clap::Args;
use platoon_lab::analysis::occupancy::{self, Axis, Occupancy, RangeSource};
use platoon_lab::budget::{Limits, Plain};
use platoon_lab::calib::{self, PlatoonFileOptions};
use platoon_lab::experiment::{self, SpeedColumns, SpeedUnit};
use platoon_lab::growth::{self, Binning, FollowerStates, Transfer};
use platoon_lab::models::{ParamError, MODELS};
use platoon_lab::ngsim;
use platoon_lab::sim::{paper, Scenario};
use serde_json::json;

/// A measured platoon's file and its columns (transfer, occupancy).
#[derive(Args)]
pub struct PlatoonArgs {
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
}

impl PlatoonArgs {
    fn need(&self, v: &Option<String>, flag: &str) -> Result<String, CliError> {
        v.clone()
            .ok_or_else(|| CliError(format!("--platoon needs {flag}")))
    }

    fn unit(&self) -> Result<SpeedUnit, CliError> {
        Ok(SpeedUnit::parse_or_explain(&self.unit).map_err(|e| format!("--unit {e}"))?)
    }
}

/// The transfer from car K − 1 to car K: Welch's gain, phase and coherence of their speeds.
#[derive(Args)]
pub struct TransferArgs {
    #[command(flatten)]
    platoon: PlatoonArgs,
    /// A simulated platoon instead: the model id (ovm, fvdm, idm, newell, 2d-idm, sdam, kkw,
    /// insensitive). Without --leader-noise or --pulse the leader carries Figure 7's noise
    /// (0.1 m/s, 10 s), so that there is something to transfer.
    #[arg(long)]
    model: Option<String>,
    #[command(flatten)]
    run: ScenarioArgs,
    /// Simulated: seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The follower K: the transfer is from car K − 1 to car K.
    #[arg(long, default_value_t = 2)]
    car: usize,
    /// Segment length, s (rounded down to a power of two of samples; default a quarter of the
    /// window).
    #[arg(long)]
    segment: Option<f64>,
    /// Require the model's linear |H(jω)| (eq. 10) beside the estimate: refused for a model
    /// without one and for a measured platoon.
    #[arg(long)]
    theory: bool,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A core refusal of a growth request with its field as the flag the user typed
/// (`parameter `car`` becomes `--car`); other fields (a model's parameters) as they are.
fn flag_error(e: ParamError) -> CliError {
    let flag = match e.parameter.as_str() {
        "car" | "window" | "segment" | "theory" | "bins" | "platoon" | "duration" => {
            e.parameter.clone()
        }
        "scenario.window" => "window".into(),
        "scenario.duration" => "duration".into(),
        "scenario.n_vehicles" => "n".into(),
        "vehicle_length" => "vehicle-length".into(),
        "spacing_range" => "spacing-range".into(),
        "speed_range" => "speed-range".into(),
        "min_cell" => "min-cell".into(),
        _ => return CliError(e.to_string()),
    };
    CliError(format!("--{flag}: {}", e.message))
}

/// `--window A:B` for a measured platoon (`None`: the whole record).
fn record_window(run: &ScenarioArgs) -> Result<Option<(f64, f64)>, CliError> {
    Ok(match &run.window {
        Some(w) => Some(platoon_lab::calib::platoon_record::parse_window_option(
            "--window", w,
        )?),
        None => None,
    })
}

pub fn transfer(a: &TransferArgs) -> Outcome {
    let window = record_window(&a.run)?;
    let t = match (&a.platoon.platoon, &a.model) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(CliError(
                "give --platoon FILE (a measured platoon) or --model M (a simulated one)".into(),
            ))
        }
        (None, Some(model)) => {
            let spec = model_spec(model, &a.run.set)?;
            if a.theory {
                growth::check_theory(&spec).map_err(flag_error)?;
            }
            let scenario = Scenario {
                perturbation: a.run.perturbation()?.unwrap_or_else(paper::figure7_noise),
                ..a.run.scenario()?
            };
            growth::simulated_transfer(&spec, &scenario, a.seed, a.car, a.segment)
                .map_err(flag_error)?
        }
        (Some(path), None) => {
            if a.theory {
                return Err(CliError(
                    "--theory: a measured platoon has no model, so no linear |H(jω)| (eq. 10): give --model".into(),
                ));
            }
            let p = &a.platoon;
            let unit = p.unit()?;
            let file = std::path::Path::new(path);
            let bytes = experiment::read_capped_file(file, &Limits::current())?;
            let cols = SpeedColumns::parse(&p.need(&p.speed_cols, "--speed-cols")?);
            let table = experiment::read_columns(
                &bytes,
                &ngsim::file_name(file),
                &p.need(&p.time_col, "--time-col")?,
                &[("speed", &cols)],
            )
            .map_err(|e| e.message)?;
            let k = unit.to_mps();
            let speeds: Vec<Vec<f64>> = table.groups[0]
                .iter()
                .map(|c| c.values.iter().map(|v| v * k).collect())
                .collect();
            growth::measured_transfer(&table.time, &speeds, a.car, window, a.segment)
                .map_err(flag_error)?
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

/// The region of the speed–spacing plane a follower covers over the window: a 2D histogram,
/// and its distance to another input's (`--against`).
#[derive(Args)]
pub struct OccupancyArgs {
    #[command(flatten)]
    platoon: PlatoonArgs,
    /// The platoon file's gap columns (m, bumper to bumper), one per follower: a list or a glob.
    #[arg(long = "gap-cols")]
    gap_cols: Option<String>,
    /// The platoon file's position columns (m), one per car, when there are no gap columns.
    #[arg(long = "position-cols")]
    position_cols: Option<String>,
    /// The car ahead's length, m, added to a measured gap to give the spacing (front to
    /// front, as the simulated spacing is).
    #[arg(long = "vehicle-length", default_value_t = growth::DEFAULT_VEHICLE_LENGTH)]
    vehicle_length: f64,
    /// A simulated platoon instead: the model id (ovm, fvdm, idm, newell, 2d-idm, sdam, kkw,
    /// insensitive), run on the scenario flags.
    #[arg(long)]
    model: Option<String>,
    #[command(flatten)]
    run: ScenarioArgs,
    /// Simulated: seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The follower K whose (spacing, speed) is binned (2 = the first follower).
    #[arg(long, default_value_t = 2)]
    car: usize,
    /// Bins NS:NV along spacing and speed (each 1 to 1000, at most 250000 cells; default 40:40).
    #[arg(long)]
    bins: Option<String>,
    /// Spacing range LO:HI, m (default: both inputs' joint range, padded to bins of at
    /// least the --min-cell width).
    #[arg(long = "spacing-range")]
    spacing_range: Option<String>,
    /// Speed range LO:HI, m/s (default: both inputs' joint range, padded to bins of at least
    /// the --min-cell width).
    #[arg(long = "speed-range")]
    speed_range: Option<String>,
    /// The smallest bin DS:DV (spacing m, speed m/s) of a range taken from the data: a
    /// narrower range is padded to that many bins around the data (default 0.5:0.1).
    #[arg(long = "min-cell")]
    min_cell: Option<String>,
    /// The input to compare with: a model id (run on the same scenario flags) or a platoon
    /// file (read with the same column flags); the output gains their distance.
    #[arg(long)]
    against: Option<String>,
    /// Set a parameter of the --against model, NAME=VALUE (repeatable).
    #[arg(long = "against-set")]
    against_set: Vec<String>,
    /// Seed of the --against model's run (default: --seed).
    #[arg(long = "against-seed")]
    against_seed: Option<u64>,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Two numbers `A:B` of `--flag`.
fn pair(flag: &str, text: &str) -> Result<(f64, f64), CliError> {
    let v = crate::args::numbers(flag, text, ':', 2)?;
    Ok((v[0], v[1]))
}

/// `--bins NS:NV`: two whole numbers.
fn bins(text: &str) -> Result<(usize, usize), CliError> {
    let parts: Vec<&str> = text.split(':').collect();
    let whole = |p: &str| p.trim().parse::<usize>().ok();
    match parts[..] {
        [a, b] if text.len() <= 40 => match (whole(a), whole(b)) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(CliError(format!(
                "--bins {text}: expected two whole numbers NS:NV (spacing bins, speed bins)"
            ))),
        },
        _ => Err(CliError(format!(
            "--bins {text}: expected two whole numbers NS:NV (spacing bins, speed bins)"
        ))),
    }
}

impl OccupancyArgs {
    /// The states of a simulated follower of `model` with `set` and `seed`.
    fn simulated(
        &self,
        model: &str,
        set: &[String],
        seed: u64,
    ) -> Result<FollowerStates, CliError> {
        let spec = model_spec(model, set)?;
        let scenario = self.run.scenario()?;
        growth::simulated_states(&spec, &scenario, seed, self.car).map_err(flag_error)
    }

    /// The states of a measured follower in the platoon file at `path`.
    fn measured(&self, path: &str) -> Result<FollowerStates, CliError> {
        let p = &self.platoon;
        if self.gap_cols.is_none() && self.position_cols.is_none() {
            return Err(CliError(
                "--platoon needs --gap-cols or --position-cols (the spacing)".into(),
            ));
        }
        let record = calib::platoon_file(
            std::path::Path::new(path),
            PlatoonFileOptions {
                file_name: String::new(),
                time_column: p.need(&p.time_col, "--time-col")?,
                speed_columns: SpeedColumns::parse(&p.need(&p.speed_cols, "--speed-cols")?),
                gap_columns: self.gap_cols.as_deref().map(SpeedColumns::parse),
                position_columns: self.position_cols.as_deref().map(SpeedColumns::parse),
                unit: p.unit()?,
            },
            &Limits::current(),
        )
        .map_err(flag_error)?;
        growth::measured_states(
            &record.time,
            &record.speeds,
            &record.gaps,
            self.vehicle_length,
            self.car,
            record_window(&self.run)?,
        )
        .map_err(flag_error)
    }
}

/// One input of `occupancy`, named for the text.
struct Input {
    what: String,
    states: FollowerStates,
}

pub fn occupancy(a: &OccupancyArgs) -> Outcome {
    // The bins first: refused before any run or file read.
    let binning = Binning {
        bins: match &a.bins {
            Some(b) => bins(b)?,
            None => Binning::default().bins,
        },
        spacing_range: a
            .spacing_range
            .as_deref()
            .map(|r| pair("spacing-range", r))
            .transpose()?,
        speed_range: a
            .speed_range
            .as_deref()
            .map(|r| pair("speed-range", r))
            .transpose()?,
        min_cell: match &a.min_cell {
            Some(c) => pair("min-cell", c)?,
            None => Binning::default().min_cell,
        },
    };
    occupancy::check_bins(binning.bins.0, binning.bins.1)
        .map_err(|e| CliError(format!("--bins {}", e.message())))?;
    let first = match (&a.platoon.platoon, &a.model) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(CliError(
                "give --platoon FILE (a measured platoon) or --model M (a simulated one)".into(),
            ))
        }
        (None, Some(m)) => Input {
            what: format!("{m} seed {}", a.seed),
            states: a.simulated(m, &a.run.set, a.seed)?,
        },
        (Some(path), None) => Input {
            what: path.clone(),
            states: a.measured(path)?,
        },
    };
    let against = match &a.against {
        None => None,
        Some(x) if MODELS.iter().any(|m| m.id == x) => {
            let seed = a.against_seed.unwrap_or(a.seed);
            Some(Input {
                what: format!("{x} seed {seed}"),
                states: a.simulated(x, &a.against_set, seed)?,
            })
        }
        Some(path) => Some(Input {
            what: path.clone(),
            states: a
                .measured(path)
                .map_err(|e| CliError(format!("--against: {}", e.0)))?,
        }),
    };
    let inputs: Vec<&FollowerStates> = std::iter::once(&first.states)
        .chain(against.as_ref().map(|i| &i.states))
        .collect();
    let binned = growth::occupancies(&inputs, &binning).map_err(flag_error)?;
    let occ = &binned.occupancies;
    let distance = match occ.get(1) {
        Some(q) => Some(occupancy::overlap_distance(&occ[0], q)?),
        None => None,
    };
    let mut value = json!({
        "car": a.car,
        "window": [first.states.window.0, first.states.window.1],
        "dt": first.states.dt,
        "spacing_edges": occ[0].spacing_edges,
        "speed_edges": occ[0].speed_edges,
        "spacing_axis": axis_json(&binned.spacing),
        "speed_axis": axis_json(&binned.speed),
        "counts": occ[0].counts,
        "samples": occ[0].samples,
        "outside": occ[0].outside,
    });
    if let (Some(i), Some(q), Some(d)) = (&against, occ.get(1), distance) {
        value["against"] = json!({
            "window": [i.states.window.0, i.states.window.1],
            "dt": i.states.dt,
            "counts": q.counts,
            "samples": q.samples,
            "outside": q.outside,
        });
        value["distance"] = serde_json::to_value(d)?;
    }
    let mut text = format!(
        "{}\n{}\n\n{}",
        axis_text("spacing", "m", &binned.spacing),
        axis_text("speed", "m/s", &binned.speed),
        occupancy_text(&first, &occ[0])
    );
    if let (Some(i), Some(q), Some(d)) = (&against, occ.get(1), distance) {
        text += &format!("\n\nagainst {}", occupancy_text(i, q));
        text += &format!(
            "\n\ndistance ({}: 1 − Σ min(p, q) of the two histograms' shares): {:.4}",
            d.kind,
            Plain(d.value)
        );
    }
    Ok((value, text))
}

/// An axis without its edges (they are in `spacing_edges`, `speed_edges`).
fn axis_json(a: &Axis) -> serde_json::Value {
    json!({
        "cell": a.cell,
        "range": a.range,
        "min_cell": a.min_cell,
        "data_range": a.data_range.map(|(lo, hi)| [lo, hi]),
    })
}

/// A number for the text: at most 6 significant digits (the JSON has every digit).
fn short(x: f64) -> String {
    let r = format!("{:.6e}", x).parse::<f64>().unwrap_or(x);
    Plain(r).to_string()
}

/// How an axis' range was chosen, in words.
fn axis_text(what: &str, unit: &str, a: &Axis) -> String {
    let e = &a.edges;
    let head = format!(
        "{what} {} to {} {unit} in {} bins of {} {unit}",
        short(e[0]),
        short(e[e.len() - 1]),
        e.len() - 1,
        short(a.cell)
    );
    let data = match a.data_range {
        Some((lo, hi)) => format!("the data's {} to {} {unit}", short(lo), short(hi)),
        None => "no finite data".to_string(),
    };
    let how = match (a.range, a.min_cell) {
        (RangeSource::Given, _) => format!("as given ({data})"),
        (RangeSource::Padded, Some(c)) => format!(
            "{data}, narrower than {} bins of the smallest cell, {} {unit}: padded to them around the data",
            e.len() - 1,
            short(c)
        ),
        _ => data,
    };
    format!("{head}: {how}")
}

/// An occupancy as text: what it is, its edges, and a map of the plane (speed up, spacing
/// across; blank: no sample, then . : - = + * # % @ by the cell's share of the largest).
fn occupancy_text(input: &Input, o: &Occupancy) -> String {
    let s = &input.states;
    let (se, ve) = (&o.spacing_edges, &o.speed_edges);
    let mut t = format!(
        "{}: car {} over {}:{} s, {} samples of {} s ({} outside the edges)",
        input.what,
        s.car,
        Plain(s.window.0),
        Plain(s.window.1),
        o.samples,
        Plain(s.dt),
        o.outside,
    );
    let (ns, nv) = (se.len() - 1, ve.len() - 1);
    if ns > 100 || nv > 60 {
        return t + "\n(map shown for at most 100 x 60 bins; --json has every count)";
    }
    let most = o.counts.iter().flatten().copied().max().unwrap_or(0).max(1);
    const SHADES: &[u8] = b".:-=+*#%@";
    for j in (0..nv).rev() {
        t += &format!("\n{:>8} |", format!("{:.2}", ve[j]));
        for row in &o.counts {
            let c = row[j];
            t.push(if c == 0 {
                ' '
            } else {
                let k = ((c as f64 / most as f64) * SHADES.len() as f64).ceil() as usize;
                SHADES[k.clamp(1, SHADES.len()) - 1] as char
            });
        }
    }
    t += &format!(
        "\n{:>8} +{}\n{:>8}  spacing (m) {} to {}; speed (m/s) on the left, each row's lower edge",
        "",
        "-".repeat(ns),
        "",
        short(se[0]),
        short(se[ns])
    );
    t
}
