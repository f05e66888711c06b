//! `field`: the speed field of a simulated run or an NGSIM lane (Edie's generalized
//! definitions on a time × space grid, `platoon_lab::field`): JSON, a CSV of the cells, an SVG
//! heatmap. The numbers all come from the core; this file only reads flags and writes them.

use crate::args::{model_spec, numbers, CliError, Outcome, ScenarioArgs};
use clap::Args;
use platoon_lab::analysis::field::{FieldRequest, Quantity};
use platoon_lab::budget::Plain;
use platoon_lab::field::{self, FieldResult, FieldSource};
use platoon_lab::models::ParamError;
use platoon_lab::ngsim;
use std::time::Instant;

/// The speed, flow and density of a time–space diagram on a grid of cells (Edie 1963).
#[derive(Args)]
pub struct FieldArgs {
    /// A simulated platoon: the model id (ovm, fvdm, idm, newell, 2d-idm, sdam, kkw,
    /// insensitive), run on the scenario flags; its paths are recorded at the model's step.
    #[arg(long)]
    model: Option<String>,
    #[command(flatten)]
    run: ScenarioArgs,
    /// Simulated: seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulated: record the paths every INTERVAL s, a whole number of the model's steps
    /// (default: the model's step, which makes the field exact).
    #[arg(long)]
    interval: Option<f64>,
    /// An NGSIM file instead (original text or data-portal CSV): the field of one lane.
    #[arg(long)]
    ngsim: Option<String>,
    /// NGSIM: the location (us-101, i-80, lankershim, peachtree); needed when the file has
    /// several.
    #[arg(long)]
    location: Option<String>,
    /// NGSIM: the lane (Lane_ID; default the leftmost lane of the period).
    #[arg(long)]
    lane: Option<u8>,
    /// NGSIM: the period, numbered from 1 within the location.
    #[arg(long, default_value_t = 1)]
    period: usize,
    /// Cell size DT:DX (s, m), each above 0 (default 10:100, widened in 1-2-5 steps to at
    /// most 200 cells along an axis).
    #[arg(long)]
    cell: Option<String>,
    /// Space window X0:X1 of the grid, m (default: the positions the paths take in the time
    /// window, widened to whole cells). The time window is --window A:B (default: the whole
    /// run or the lane's period).
    #[arg(long)]
    space: Option<String>,
    /// Write the cells as CSV (one row per cell: its edges, speed m/s, flow veh/s, density
    /// veh/m; empty where no vehicle was).
    #[arg(long)]
    out: Option<String>,
    /// Write a heatmap of --quantity as SVG.
    #[arg(long)]
    svg: Option<String>,
    /// The quantity the heatmap and the text map show: speed, flow or density.
    #[arg(long, default_value = "speed")]
    quantity: String,
    /// Print the result as one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A core refusal with its field as the flag the user typed.
fn flag_error(e: ParamError) -> CliError {
    let flag = match e.parameter.as_str() {
        "cell" | "window" | "space" | "interval" | "lane" | "quantity" | "period" | "location" => {
            e.parameter.clone()
        }
        "scenario.window" => "window".into(),
        "scenario.duration" => "duration".into(),
        "scenario.n_vehicles" => "n".into(),
        "scenario.trajectory_interval" => "interval".into(),
        "scenario.leader_speed" => "vl-kmh".into(),
        "trajectories" => return CliError(e.message),
        _ => return CliError(e.to_string()),
    };
    CliError(format!("--{flag}: {}", e.message))
}

/// Two numbers `A:B` of `--flag`.
fn pair(flag: &str, text: &str) -> Result<(f64, f64), CliError> {
    let v = numbers(flag, text, ':', 2)?;
    Ok((v[0], v[1]))
}

impl FieldArgs {
    fn request(&self) -> Result<FieldRequest, CliError> {
        let r = FieldRequest {
            cell: self.cell.as_deref().map(|c| pair("cell", c)).transpose()?,
            window: self
                .run
                .window
                .as_deref()
                .map(|w| pair("window", w))
                .transpose()?,
            space: self
                .space
                .as_deref()
                .map(|s| pair("space", s))
                .transpose()?,
        };
        r.check().map_err(flag_error)?;
        Ok(r)
    }

    /// The simulated field, and the seconds of the run and of the field apart.
    fn simulated(
        &self,
        model: &str,
        request: &FieldRequest,
    ) -> Result<(FieldResult, String), CliError> {
        let spec = model_spec(model, &self.run.set)?;
        let scenario = self.run.scenario()?;
        let t0 = Instant::now();
        let run = field::field_run(&spec, &scenario, self.seed, self.interval, request)
            .map_err(flag_error)?;
        let t1 = Instant::now();
        let r = field::run_field(&run, request).map_err(flag_error)?;
        let times = format!(
            "run {:.4} s, field {:.4} s",
            (t1 - t0).as_secs_f64(),
            t1.elapsed().as_secs_f64()
        );
        Ok((r, times))
    }

    fn measured(&self, path: &str, request: &FieldRequest) -> Result<FieldResult, CliError> {
        let ds = ngsim::parse_file(
            std::path::Path::new(path),
            ngsim::ParseOptions {
                filter: ngsim::Filter {
                    location: self.location.clone(),
                    lanes: self.lane.into_iter().collect(),
                    ..ngsim::Filter::default()
                },
                ..ngsim::ParseOptions::default()
            },
        )?;
        if let Some(m) = ds.summary.empty_filter() {
            return Err(CliError(m));
        }
        field::chosen_lane_field(
            &ds,
            self.location.as_deref(),
            self.period,
            self.lane,
            request,
        )
        .map_err(flag_error)
    }
}

pub fn field(a: &FieldArgs) -> Outcome {
    let quantity = Quantity::parse(&a.quantity).map_err(flag_error)?;
    let request = a.request()?;
    let t0 = Instant::now();
    let (r, times) = match (&a.model, &a.ngsim) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(CliError(
                "give --model M (a simulated run) or --ngsim FILE (a measured lane)".into(),
            ))
        }
        (Some(m), None) => a.simulated(m, &request)?,
        (None, Some(path)) => {
            let r = a.measured(path, &request)?;
            (
                r,
                format!("file and field {:.4} s", t0.elapsed().as_secs_f64()),
            )
        }
    };
    if let Some(path) = &a.out {
        std::fs::write(path, field::field_csv(&r.field))
            .map_err(|e| CliError(format!("{path}: {e}")))?;
    }
    if let Some(path) = &a.svg {
        write_svg(path, &r, quantity)?;
    }
    let value = serde_json::to_value(&r)?;
    let mut text = summary(&r, quantity, &times);
    for (flag, path) in [("cells", &a.out), ("heatmap", &a.svg)] {
        if let Some(p) = path {
            text += &format!("\n{flag} written to {p}");
        }
    }
    Ok((value, text))
}

fn write_svg(path: &str, r: &FieldResult, quantity: Quantity) -> Result<(), CliError> {
    use platoon_lab::plot::{self, FieldPlot, PlotStyle};
    use plotters::prelude::*;
    plot::register_bundled_font().map_err(|e| CliError(e.to_string()))?;
    let title = match &r.source {
        FieldSource::Simulated { model, seed, .. } => format!("{model} seed {seed}"),
        FieldSource::Ngsim {
            location,
            period,
            lane,
            ..
        } => format!("{location} period {period} lane {lane}"),
    };
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        let p = FieldPlot {
            title: Some(&title),
            ..FieldPlot::new(&r.field, quantity)
        };
        plot::draw_field(&area, &p, &PlotStyle::default()).map_err(|e| CliError(e.to_string()))?;
        area.present().map_err(|e| CliError(e.to_string()))?;
    }
    std::fs::write(path, svg).map_err(|e| CliError(format!("{path}: {e}")))
}

/// What the field covers, in words, and a map of the quantity (time across, position up).
fn summary(r: &FieldResult, quantity: Quantity, times: &str) -> String {
    let f = &r.field;
    let (nt, nx) = (f.t_edges.len() - 1, f.x_edges.len() - 1);
    let source = match &r.source {
        FieldSource::Simulated {
            model,
            seed,
            cars,
            interval,
            ..
        } => format!("{model} seed {seed}: {cars} cars, paths every {interval} s"),
        FieldSource::Ngsim {
            location,
            period,
            lane,
            vehicles,
            paths,
        } => format!("{location} period {period} lane {lane}: {vehicles} vehicles, {paths} paths"),
    };
    let values: Vec<f64> = f
        .quantity(quantity)
        .iter()
        .flatten()
        .flatten()
        .copied()
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let unit = match quantity {
        Quantity::Speed => f.units.speed,
        Quantity::Flow => f.units.flow,
        Quantity::Density => f.units.density,
    };
    let mut t = format!(
        "{source}\ngrid {}:{} s × {}:{} m in {nt} × {nx} cells of {} s × {} m; {} occupied; {} from {:.4} to {:.4} {unit}; {times}",
        Plain(f.t_edges[0]),
        Plain(f.t_edges[nt]),
        Plain(f.x_edges[0]),
        Plain(f.x_edges[nx]),
        Plain(f.cell.0),
        Plain(f.cell.1),
        f.occupied,
        quantity.name(),
        Plain(lo),
        Plain(hi),
    );
    if nt > 100 || nx > 60 {
        return t + "\n(map shown for at most 100 x 60 cells; --json or --out has every cell)";
    }
    const SHADES: &[u8] = b".:-=+*#%@";
    let q = f.quantity(quantity);
    for j in (0..nx).rev() {
        t += &format!("\n{:>9} |", Plain(f.x_edges[j]).to_string());
        for row in q {
            t.push(match row[j] {
                None => ' ',
                Some(v) => {
                    let s = if hi > lo { (v - lo) / (hi - lo) } else { 1.0 };
                    let k = (s * (SHADES.len() - 1) as f64).round() as usize;
                    SHADES[k.min(SHADES.len() - 1)] as char
                }
            });
        }
    }
    t += &format!(
        "\n{:>9} +{}\n{:>9}  time (s) {} to {}; position (m) on the left, each row's lower edge; . low to @ high {}",
        "",
        "-".repeat(nt),
        "",
        Plain(f.t_edges[0]),
        Plain(f.t_edges[nt]),
        quantity.name()
    );
    t
}
