//! `compare`: the command-line front end of `platoon_lab::calib::compare`. Flags build the
//! same request JSON the page and Python send.

use crate::args::{model_spec, CliError, Outcome, ScenarioArgs};
use clap::Args;
use platoon_lab::budget::Limits;
use platoon_lab::calib::{self, CompareRequest, CompareRun, Comparison, PairVerdict};
use platoon_lab::models::ParamError;
use platoon_lab::sim::Threads;
use std::time::Instant;

/// Runs scored on common seeds against a std curve; every pair with a paired interval.
#[derive(Args)]
pub struct CompareArgs {
    /// A run: MODEL or MODEL:NAME=VALUE[,NAME=VALUE...] (repeat, at least twice).
    #[arg(long = "run", required = true)]
    runs: Vec<String>,
    /// `paper` (the paper's merged fit) or a `car,std` CSV file.
    #[arg(long, default_value = "paper")]
    reference: String,
    /// Cars scored from car 1 (Table 1) or car 2 (without the leader).
    #[arg(long = "from-car", default_value_t = 1)]
    from_car: usize,
    /// K, the common seeds of every run.
    #[arg(long, default_value_t = calib::compare::DEFAULT_SEEDS)]
    seeds: usize,
    /// The first seed: S, S+1, ..., S+K−1 (as `std --seed`).
    #[arg(long = "first-seed", visible_alias = "seed", default_value_t = 1)]
    first_seed: u64,
    /// Bootstrap resamples of the seeds for each pair's interval.
    #[arg(long, default_value_t = calib::bootstrap::DEFAULT_RESAMPLES)]
    resamples: usize,
    /// Seed of the bootstrap's resampling.
    #[arg(long = "bootstrap-seed", default_value_t = 1)]
    bootstrap_seed: u64,
    /// Threads: 0 = every core, or 1 up to the machine's count (more are refused).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `MODEL[:NAME=VALUE,...]` of `--run`.
fn run_of(text: &str) -> Result<CompareRun, CliError> {
    let (model, sets) = match text.split_once(':') {
        Some((m, rest)) => (m, rest.split(',').map(str::to_string).collect()),
        None => (text, Vec::new()),
    };
    let spec = model_spec(model.trim(), &sets)
        .map_err(|e| CliError(format!("--run {text}: {}", e.0.replace("--set ", ""))))?;
    Ok(CompareRun {
        label: text.to_string(),
        spec,
    })
}

/// The request the flags describe (the JSON the page and Python send).
fn request(a: &CompareArgs) -> Result<CompareRequest, CliError> {
    if !a.scenario.set.is_empty() {
        return Err(CliError(
            "--set: give each run its parameters, --run MODEL:NAME=VALUE,...".into(),
        ));
    }
    let limits = Limits::current();
    limits.check_count(
        platoon_lab::budget::Limit::Panels,
        "--run",
        a.runs.len() as u128,
    )?;
    Ok(CompareRequest {
        runs: a.runs.iter().map(|r| run_of(r)).collect::<Result<_, _>>()?,
        reference: calib::reference_file(&a.reference, &limits)
            .map_err(|e| CliError(format!("--reference: {}", e.message)))?,
        from_car: a.from_car,
        seeds: a.seeds,
        seed: a.first_seed,
        scenario: a.scenario.scenario()?,
        resamples: a.resamples,
        bootstrap_seed: a.bootstrap_seed,
    })
}

/// A core refusal said with the flag it came from (`runs[i].…` → `--run TEXT`).
fn flagged(a: &CompareArgs, e: ParamError) -> CliError {
    let p = e.parameter.as_str();
    let flag = if let Some(rest) = p.strip_prefix("runs[") {
        let i: Option<usize> = rest.split(']').next().and_then(|n| n.parse().ok());
        match i.and_then(|i| a.runs.get(i)) {
            Some(text) => format!("--run {text}"),
            None => "--run".into(),
        }
    } else {
        match p {
            "runs" => "--run".into(),
            "from_car" => "--from-car".into(),
            "seeds" => "--seeds".into(),
            "seed" => "--first-seed".into(),
            "resamples" => "--resamples".into(),
            "reference" => "--reference".into(),
            p if p.starts_with("scenario.") => format!("--{}", &p["scenario.".len()..]),
            p => p.to_string(),
        }
    };
    CliError(format!("{flag}: {}", e.message))
}

pub fn compare(a: &CompareArgs) -> Outcome {
    let request = request(a)?;
    let comparison = Comparison::new(request).map_err(|e| flagged(a, e))?;
    let threads = Threads::new(a.threads)?;
    let t0 = Instant::now();
    let report = comparison.run(threads).map_err(|e| flagged(a, e))?;
    let seconds = t0.elapsed().as_secs_f64();
    let mut value = serde_json::to_value(&report)?;
    value["seconds"] = seconds.into();
    let last = report.seeds.first + report.seeds.count as u64 - 1;
    let mut text = format!(
        "{} runs on seeds {}..={} ({} common seeds) against {}, cars {}..={}, in {seconds:.2} s\n",
        report.runs.len(),
        report.seeds.first,
        last,
        report.seeds.count,
        report.reference,
        report.from_car,
        report.to_car
    );
    let width = report
        .runs
        .iter()
        .map(|r| r.label.len())
        .max()
        .unwrap_or(3)
        .max(3);
    text += &format!(
        "{:<width$}  {:>9}  {:>9}  {:>22}  {:>10}\n",
        "run", "RMSE m/s", "RMSPE", "per-seed RMSE mean, sd", "collisions"
    );
    for r in &report.runs {
        let s = r.rmse_per_seed_summary;
        text += &format!(
            "{:<width$}  {:>9.4}  {:>8.1}%  {:>14.4}, {:<6.4}  {:>10}\n",
            r.label,
            r.rmse,
            r.rmspe * 100.0,
            s.mean,
            s.sd,
            r.collisions
        );
    }
    text += &format!(
        "pairs: RMSE(a) − RMSE(b) per seed, its mean and 95 % {} interval ({} resamples, seed {}):\n",
        report.interval.kind, report.interval.resamples, report.interval.seed
    );
    for p in &report.pairs {
        text += &format!(
            "  {} vs {}: {:+.4} m/s [{:+.4}, {:+.4}], {}\n",
            report.runs[p.a].label,
            report.runs[p.b].label,
            p.diff_mean,
            p.ci95[0],
            p.ci95[1],
            match p.verdict {
                PairVerdict::ABetter => format!("{} better", report.runs[p.a].label),
                PairVerdict::BBetter => format!("{} better", report.runs[p.b].label),
                PairVerdict::Tie => "tie".into(),
            }
        );
    }
    Ok((value, text.trim_end().to_string()))
}
