//! Argument parsing (clap), `main` and the run commands (`paper.rs`, `import.rs` and `calib.rs`
//! hold the others). Each command returns a JSON value (printed with `--json`) and a
//! human-readable text.

use clap::{Args, Parser, Subcommand};
use platoon_lab::analysis;
use platoon_lab::budget::{readable_number, Limits, Plain};
use platoon_lab::models::{ModelSpec, MODELS};
use platoon_lab::sim::{self, paper, EnsembleRequest, Scenario};
use serde_json::{json, Value};
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

use crate::args::{model_spec, request_error, short_curve, CliError, Outcome, ScenarioArgs};
use crate::progress::Progress;

#[derive(Parser)]
#[command(
    name = "platoon-lab",
    version,
    about = "Car-following platoons and the concave growth of traffic oscillations (Tian et al.)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Change a limit of the work and memory budget, NAME=N (repeatable): updates, samples,
    /// bytes, seeds, cars, trace-cars, panels, cells, evaluations, field-cells, files (README
    /// "Limits").
    #[arg(long = "limit", global = true, value_name = "NAME=N")]
    limit: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run one platoon and write its decimated trajectories (t, car, x, v, spacing) as CSV.
    Simulate {
        #[command(flatten)]
        run: RunArgs,
        /// Seed of the run.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Trajectory sampling interval, s: a whole number of the model's steps (default: 1 s,
        /// rounded to whole steps, e.g. 1.2 s for SDAM's τ of 1.2 s).
        #[arg(long)]
        interval: Option<f64>,
        /// CSV file to write.
        #[arg(long)]
        out: Option<String>,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The per-car std-of-speed curve over K seeds (mean and s.d. over seeds).
    Std {
        #[command(flatten)]
        run: RunArgs,
        /// Number of seeds.
        #[arg(long, default_value_t = 20)]
        seeds: usize,
        /// First seed (the seeds are BASE, BASE+1, ...).
        #[arg(long = "seed", default_value_t = 1)]
        base_seed: u64,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The paper's Section 5 and Figure 7 experiments over K seeds, scored as Table 1.
    Reproduce {
        /// Seeds per model.
        #[arg(long, default_value_t = paper::SEEDS)]
        seeds: usize,
        /// First seed.
        #[arg(long = "seed", default_value_t = 1)]
        base_seed: u64,
        /// Directory for the per-car curves (std_curves.csv) and table1.csv.
        #[arg(long)]
        out: Option<String>,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Vehicle-updates per second of every model on one core (the paper's 95-car scenario).
    Bench {
        /// Seconds of measurement per model (above 0, at most 3600).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        seconds: f64,
        /// Only these models (comma-separated ids); all by default.
        #[arg(long, value_delimiter = ',')]
        models: Vec<String>,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Section 3 linear stability of a deterministic model (ovm, fvdm, idm) at speed v0.
    Stability {
        /// Model id: ovm, fvdm or idm (the deterministic models with a linear transfer function).
        #[arg(long)]
        model: String,
        /// Equilibrium speed v0, km/h.
        #[arg(long = "v0-kmh", default_value_t = 38.0)]
        v0_kmh: f64,
        /// Set a model parameter, NAME=VALUE (repeatable).
        #[arg(long = "set")]
        set: Vec<String>,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Write a simulated platoon as an NGSIM text file (the page's sample): the paper's
    /// scenario seen on a 640 m section, with lane changers and measurement noise.
    ExportNgsim {
        /// Model id.
        #[arg(long, default_value = "2d-idm")]
        model: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Set a model parameter, NAME=VALUE (repeatable).
        #[arg(long = "set")]
        set: Vec<String>,
        /// The file to write.
        #[arg(long)]
        out: String,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Load an NGSIM file (original text or data-portal CSV, streamed) and print its summary;
    /// with --platoons, the ranked oscillation platoons of each period with their std curves.
    Ngsim {
        /// The NGSIM file.
        file: String,
        /// Keep only this location (us-101, i-80, lankershim, peachtree).
        #[arg(long)]
        location: Option<String>,
        /// Keep only this lane (platoons: default the leftmost lane).
        #[arg(long)]
        lane: Option<u8>,
        /// Propose oscillation platoons (Section 2.1) with their per-vehicle std curves.
        #[arg(long)]
        platoons: bool,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The std curve of an experiment platoon: one CSV with a speed column per car, or one CSV
    /// per vehicle (merged on a common time base). Columns not named are detected.
    Platoon {
        /// The CSV file(s): one with a speed column per car, or one per vehicle (car order
        /// from the numbers in the file names, else as given).
        #[arg(required = true)]
        files: Vec<String>,
        /// Name of the time column (default: detected from the names and values).
        #[arg(long = "time-col")]
        time_col: Option<String>,
        /// Speed columns: a glob (`v*`) or a comma-separated list of names, in platoon order
        /// (default: the columns detected as speeds, in the order of the cars their names
        /// number).
        #[arg(long = "speed-cols")]
        speed_cols: Option<String>,
        /// Unit of the speeds: m/s, km/h, mph or ft/s.
        #[arg(long, default_value = "m/s")]
        unit: String,
        /// Std window A:B, s (default: the longest steady part of the leader's speed).
        #[arg(long)]
        window: Option<String>,
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Fit a model's free parameters to a std curve (--reference) or to measured trajectories
    /// (--platoon): differential evolution then Nelder-Mead, re-checked on fresh seeds.
    Calibrate(Box<crate::calib::CalibrateArgs>),
    /// A 1D or 2D map over model parameters: each cell's RMSE, RMSPE, seed s.d., q, verdict.
    Sweep(crate::calib::SweepArgs),
    /// Runs compared on common seeds against one reference: each run's RMSE and RMSPE, and
    /// every pair's paired per-seed difference with a bootstrap 95 % interval and a verdict.
    Compare(Box<crate::compare::CompareArgs>),
    /// The empirical transfer function from car K − 1 to car K (Welch: gain, phase, coherence)
    /// of a simulated run or a measured platoon, beside the linear |H(jω)| where there is one.
    Transfer(Box<crate::growth::TransferArgs>),
    /// The region of the speed–spacing plane a follower covers over the window (a 2D
    /// histogram) of a simulated run or a measured platoon, and its distance to another's.
    Occupancy(Box<crate::growth::OccupancyArgs>),
    /// The speed field of a simulated run or an NGSIM lane: Edie's speed, flow and density in
    /// each cell of a time × space grid, as JSON, CSV (--out) or an SVG heatmap (--svg).
    Field(Box<crate::field::FieldArgs>),
    /// List the models and their parameters (with units and allowed ranges).
    Models {
        /// Print the result as one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// The model and scenario options of the run commands.
#[derive(Args, Clone)]
struct RunArgs {
    /// Model id: ovm, fvdm, idm, newell, 2d-idm, sdam, kkw, insensitive.
    #[arg(long)]
    model: String,
    #[command(flatten)]
    scenario: ScenarioArgs,
}

impl RunArgs {
    fn spec(&self) -> Result<ModelSpec, CliError> {
        model_spec(&self.model, &self.scenario.set)
    }

    fn scenario(&self) -> Result<Scenario, CliError> {
        self.scenario.scenario()
    }
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut limits = Limits::default();
    for l in &cli.limit {
        if let Err(e) = limits.apply(l) {
            eprintln!("platoon-lab: error: {}: {}", e.parameter, e.message);
            return ExitCode::from(2);
        }
    }
    limits.set_current();
    let (json_out, result) = match cli.command {
        Command::Simulate {
            run,
            seed,
            interval,
            out,
            json,
        } => (json, simulate(&run, seed, interval, out.as_deref())),
        Command::Std {
            run,
            seeds,
            base_seed,
            json,
        } => (json, std_curve(&run, seeds, base_seed)),
        Command::Reproduce {
            seeds,
            base_seed,
            out,
            json,
        } => (
            json,
            crate::paper::reproduce(seeds, base_seed, out.as_deref()),
        ),
        Command::Bench {
            seconds,
            models,
            json,
        } => (json, bench(seconds, &models)),
        Command::Stability {
            model,
            v0_kmh,
            set,
            json,
        } => (json, crate::paper::stability(&model, v0_kmh, &set)),
        Command::ExportNgsim {
            model,
            seed,
            set,
            out,
            json,
        } => (json, crate::import::export_ngsim(&model, seed, &set, &out)),
        Command::Ngsim {
            file,
            location,
            lane,
            platoons,
            json,
        } => (json, crate::import::ngsim(&file, location, lane, platoons)),
        Command::Platoon {
            files,
            time_col,
            speed_cols,
            unit,
            window,
            json,
        } => (
            json,
            crate::import::experiment_platoon(
                &files,
                time_col.as_deref(),
                speed_cols.as_deref(),
                &unit,
                window.as_deref(),
            ),
        ),
        Command::Calibrate(a) => (a.json, crate::calib::calibrate(&a)),
        Command::Sweep(a) => (a.json, crate::calib::sweep(&a)),
        Command::Compare(a) => (a.json, crate::compare::compare(&a)),
        Command::Transfer(a) => (a.json, crate::growth::transfer(&a)),
        Command::Occupancy(a) => (a.json, crate::growth::occupancy(&a)),
        Command::Field(a) => (a.json, crate::field::field(&a)),
        Command::Models { json } => (json, models()),
    };
    match result {
        Ok((value, text)) => {
            let mut stdout = std::io::stdout().lock();
            let written = if json_out {
                writeln!(
                    stdout,
                    "{}",
                    serde_json::to_string(&value).unwrap_or_default()
                )
            } else {
                writeln!(stdout, "{text}")
            };
            if written.is_err() {
                return ExitCode::from(1);
            }
            ExitCode::SUCCESS
        }
        Err(CliError(msg)) => {
            eprintln!("platoon-lab: error: {msg}");
            ExitCode::from(2)
        }
    }
}

/// Vehicle-updates between two looks at the clock for a progress report (well under 0.1 s of
/// work at the engine's rates).
const UPDATES_PER_REPORT: usize = 10_000_000;

/// Model steps of a platoon of `cars` between two looks at the clock.
fn steps_per_report(cars: usize) -> usize {
    (UPDATES_PER_REPORT / cars.max(1)).max(1)
}

fn fmt_opt_f64(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn simulate(args: &RunArgs, seed: u64, given: Option<f64>, out: Option<&str>) -> Outcome {
    let interval = given.unwrap_or(1.0);
    if out.is_some() && !(interval.is_finite() && interval > 0.0) {
        return Err(CliError(format!(
            "--interval {}: --out writes trajectory samples taken every --interval seconds, so the interval must be a number of seconds above 0 (e.g. 1)",
            readable_number(interval)
        )));
    }
    let spec = args.spec()?;
    let scenario = Scenario {
        trajectory_interval: if out.is_some() { interval } else { 0.0 },
        ..args.scenario()?
    };
    // An interval the user typed is refused when the model's step does not divide it.
    if given.is_some() {
        let asked = Scenario {
            trajectory_interval: interval,
            ..scenario.clone()
        };
        asked
            .check_trajectory_interval(spec.dt())
            .map_err(|e| CliError(format!("--interval {}", e.message)))?;
    }
    let t0 = Instant::now();
    let mut sim = sim::Simulation::new(&spec, &scenario, seed)?;
    let mut p = Progress::new("simulate", "");
    while !sim.is_finished() {
        sim.advance(steps_per_report(scenario.n_vehicles));
        p.tick_fraction(sim.progress());
    }
    p.done_fraction();
    let r = sim.finish();
    let elapsed = t0.elapsed().as_secs_f64();
    if let Some(path) = out {
        write_trajectories_csv(path, &r.trajectories)?;
    }
    let value = json!({
        "model": r.model,
        "seed": r.seed,
        "cars": r.cars,
        "dt": r.dt,
        "steps": r.steps,
        "vehicle_updates": r.vehicle_updates(),
        "window": [r.window.0, r.window.1],
        "window_samples": r.window_samples,
        "min_spacing": fmt_opt_f64(r.min_spacing),
        "min_gap": fmt_opt_f64(r.min_gap),
        "collisions": r.collisions,
        "first_collision": r.first_collision,
        "non_finite": r.non_finite,
        "std_speed": r.std_speed,
        "out": out,
        "timing": { "elapsed_s": elapsed },
    });
    let mut text = format!(
        "{} seed {}: {} cars, {} steps of {} s in {:.3} s\nmin spacing {:.3} m, min gap {:.3} m, collisions {}\n",
        r.model,
        r.seed,
        r.cars,
        r.steps,
        r.dt,
        elapsed,
        Plain(r.min_spacing),
        Plain(r.min_gap),
        r.collisions
    );
    if let Some(c) = r.first_collision {
        text += &format!(
            "first collision: car {} behind car {} at t = {:.1} s, gap {:.3} m\n",
            c.car,
            c.car - 1,
            c.time,
            c.gap
        );
    }
    if let Some(nf) = r.non_finite {
        text += &format!(
            "run stopped: non-finite state of car {} at t = {:.1} s\n",
            nf.car, nf.time
        );
    }
    text += &format!(
        "std of speed (m/s), car 1..{}: {}",
        r.cars,
        short_curve(&r.std_speed)
    );
    if let Some(p) = out {
        text += &format!("\ntrajectories written to {p}");
    }
    Ok((value, text))
}

fn write_trajectories_csv(path: &str, tr: &sim::Trajectories) -> Result<(), CliError> {
    let file = std::fs::File::create(path).map_err(|e| CliError(format!("{path}: {e}")))?;
    let mut w = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| CliError(format!("{path}: {e}"));
    sim::write_trajectories_csv(&mut w, tr).map_err(io)?;
    w.flush().map_err(io)
}

fn std_curve(args: &RunArgs, k: usize, base: u64) -> Outcome {
    let spec = args.spec()?;
    // Each run's peak-to-peak speeds, for the amplitude ratio per link.
    let scenario = Scenario {
        speed_amplitude: true,
        ..args.scenario()?
    };
    let seeds = EnsembleRequest {
        spec: &spec,
        scenario: &scenario,
        first_seed: base,
        seeds: k as u64,
    }
    .check(&Limits::current(), "std")
    .map_err(request_error("std"))?;
    let mut run = sim::EnsembleRun::new(&spec, &scenario, &seeds)?;
    let mut p = Progress::new("std", "");
    while !run.is_finished() {
        run.advance(steps_per_report(scenario.n_vehicles))?;
        p.tick_fraction(run.progress());
    }
    p.done_fraction();
    let e = run.finish()?;
    // Γ for cars 2..N: each seed's ratios, their mean and s.d. over the seeds.
    let (gamma, gamma_sd) = analysis::amplification_over_seeds(&e.runs.curves);
    // The same ratio of the peak-to-peak speed amplitudes in the window.
    let (ratio, ratio_sd) = analysis::amplification_over_seeds(&e.runs.peak_to_peak);
    let cars: Vec<usize> = (1..=e.mean.len()).collect();
    let value = json!({
        "model": e.model,
        "seeds": e.runs.seeds,
        "window": [scenario.window.0, scenario.window.1],
        "cars": cars,
        "mean": e.mean,
        "sd": e.sd,
        "collisions": e.runs.collisions,
        "min_spacing": fmt_opt_f64(e.runs.smallest_spacing()),
        "amplification": gamma,
        "amplification_sd": gamma_sd,
        "amplification_summary": analysis::growth::summarize(&gamma),
        "amplitude_ratio": ratio,
        "amplitude_ratio_sd": ratio_sd,
        "amplitude_ratio_summary": analysis::growth::summarize(&ratio),
    });
    let mut text = format!(
        "{} over {} seeds; car, mean std (m/s), sd over seeds\n",
        e.model, k
    );
    for (i, (m, s)) in e.mean.iter().zip(&e.sd).enumerate() {
        text += &format!("{:>4} {:.4} {:.4}\n", i + 1, m, s);
    }
    Ok((value, text.trim_end().to_string()))
}

/// Vehicle-updates per second of each model on the paper's scenario (no trajectories): the
/// fastest of repeated single runs within the time budget, so that other processes sharing
/// the core do not count against the engine (the median is reported too).
fn bench(seconds: f64, only: &[String]) -> Outcome {
    let mut results = Vec::new();
    // The run loop's copy: the widest the CPU has (x86-64-v3 rather than v4 for a model whose
    // step is not one vectorised pass), unless PLATOON_LAB_INSTRUCTIONS names one.
    let widest = sim::Instructions::for_model(true).name();
    let mut text = format!(
        "model        vehicle-updates/s, best (median) of repeated runs: 95 cars, 1500 s, std recorder on; instructions (widest: {widest})\n",
    );
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
        return Err(CliError(format!(
            "--seconds {}: the measurement time per model is a number of seconds above 0 and at most 3600",
            readable_number(seconds)
        )));
    }
    for id in only {
        ModelSpec::preset(id)?;
    }
    for m in MODELS
        .iter()
        .filter(|m| only.is_empty() || only.iter().any(|id| id == m.id))
    {
        let spec = ModelSpec::preset(m.id)?;
        let instructions = sim::Simulation::instructions_for(&spec).name();
        let scenario = sim::bench_scenario();
        let mut rates = Vec::new();
        let t0 = Instant::now();
        let mut seed = 1;
        while rates.len() < 3 || t0.elapsed().as_secs_f64() < seconds {
            let t = Instant::now();
            let r = sim::run(&spec, &scenario, seed)?;
            rates.push(r.vehicle_updates() as f64 / t.elapsed().as_secs_f64());
            seed += 1;
        }
        rates.sort_by(f64::total_cmp);
        let best = rates[rates.len() - 1];
        let median = rates[rates.len() / 2];
        text += &format!(
            "{:<12} {:>8.1} M ({:.1} M, {} runs)  {instructions}\n",
            m.id,
            best / 1e6,
            median / 1e6,
            rates.len()
        );
        results.push(json!({"model": m.id, "vehicle_updates_per_s": best, "median_vehicle_updates_per_s": median, "runs": rates.len(), "instructions": instructions}));
    }
    Ok((
        json!({ "instructions": widest, "results": results }),
        text.trim_end().to_string(),
    ))
}

fn models() -> Outcome {
    let list = platoon_lab::models::registry();
    let mut text = String::new();
    for m in &list {
        text += &format!("{} — {} ({})\n", m.id, m.name, m.source);
        for p in &m.params {
            text += &format!(
                "    {:<12} {:>10.4} {:<9} [{}, {}]  {}\n",
                p.name, p.value, p.unit, p.min, p.max, p.doc
            );
        }
    }
    Ok((json!({ "models": list }), text.trim_end().to_string()))
}
