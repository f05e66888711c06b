//! `export-ngsim`, `ngsim` and `platoon`: NGSIM files and experiment platoons from the command
//! line, over the same readers as the page.

use crate::args::{every_car, model_spec, short_curve, CliError, Outcome};
use platoon_lab::analysis;
use platoon_lab::budget::Limits;
use platoon_lab::experiment;
use platoon_lab::ngsim;
use platoon_lab::sim;
use serde_json::json;

/// `export-ngsim`: a simulated platoon written as an NGSIM file.
pub(crate) fn export_ngsim(model: &str, seed: u64, set: &[String], out: &str) -> Outcome {
    let spec = model_spec(model, set)?;
    let sample = sim::ngsim_sample(&spec, seed)?;
    std::fs::write(out, &sample.text).map_err(|e| CliError(format!("{out}: {e}")))?;
    let text = format!(
        "{} seed {}: {} rows, {} vehicles, {} bytes written to {out}\nsection {:.1}-{:.1} m; lane changers (cars): {:?}",
        sample.model,
        seed,
        sample.stats.rows,
        sample.stats.vehicles,
        sample.stats.bytes,
        sample.section.0,
        sample.section.1,
        sample.lane_changers
    );
    let mut value = serde_json::to_value(&sample)?;
    value["out"] = json!(out);
    Ok((value, text))
}

/// `ngsim`: a file's summary and, with `--platoons`, its candidate platoons.
pub(crate) fn ngsim(
    path: &str,
    location: Option<String>,
    lane: Option<u8>,
    platoons: bool,
) -> Outcome {
    let ds = ngsim::parse_file(
        std::path::Path::new(path),
        ngsim::ParseOptions {
            filter: ngsim::Filter {
                location,
                lanes: lane.into_iter().collect(),
                summary_only: !platoons,
                ..ngsim::Filter::default()
            },
            ..ngsim::ParseOptions::default()
        },
    )?;
    if let Some(m) = ds.summary.empty_filter() {
        return Err(CliError(m));
    }
    let mut value = serde_json::to_value(&ds.summary)?;
    let mut text = ds.summary.to_string();
    if platoons {
        let found = ngsim::candidates_by_period(&ds, lane, &ngsim::PlatoonOptions::default());
        for p in &found {
            // Periods numbered from 1 within their location, as every table shows them.
            text += &format!(
                "\n{} period {} lane {}: {} candidate platoon(s)",
                p.location_name,
                ds.periods[p.period].index_in_location + 1,
                p.lane,
                p.candidates.len()
            );
            if let Some(why) = &p.shortfall {
                text += &format!("\n  {}", why.message);
            }
            for (i, c) in p.candidates.iter().enumerate() {
                let leader = c.chain.first().map_or(0, |l| l.vehicle_id);
                text += &format!(
                    "\n  #{} leader {} ({} cars): leader std {:.2} m/s, growth {:.2} m/s, std: {}",
                    i + 1,
                    leader,
                    c.std.len(),
                    c.leader_std,
                    c.growth,
                    short_curve(&c.std)
                );
            }
        }
        value["platoons"] = serde_json::to_value(&found)?;
        for (i, p) in found.iter().enumerate() {
            let opts = ngsim::PlatoonOptions::default();
            let Ok(d) = ngsim::platoon::LaneDiagram::new(&ds, p.period, p.lane, &opts) else {
                continue;
            };
            let amplitude = lane_amplitudes(&d);
            for (j, c) in p.candidates.iter().enumerate() {
                let gamma = analysis::amplification(&c.std);
                let amplitudes: Vec<f64> = c
                    .chain
                    .iter()
                    .filter(|car| car.car.is_some())
                    .map(|car| amplitude[car.lane_vehicle])
                    .collect();
                let ratio = analysis::amplitude_ratio(&amplitudes);
                let out = &mut value["platoons"][i]["candidates"][j];
                out["amplification_summary"] =
                    serde_json::to_value(analysis::growth::summarize(&gamma))?;
                out["amplification"] = serde_json::to_value(gamma)?;
                out["amplitude_ratio_summary"] =
                    serde_json::to_value(analysis::growth::summarize(&ratio))?;
                out["amplitude_ratio"] = serde_json::to_value(ratio)?;
            }
        }
    }
    Ok((value, text))
}

/// Each lane vehicle's peak-to-peak speed amplitude over its time on the lane (the samples its
/// std of speed is taken over), m/s.
fn lane_amplitudes(d: &ngsim::platoon::LaneDiagram) -> Vec<f64> {
    let mut lo = vec![f64::INFINITY; d.vehicles.len()];
    let mut hi = vec![f64::NEG_INFINITY; d.vehicles.len()];
    for tr in &d.trajectories {
        for &v in &d.v[tr.start..tr.end] {
            let v = f64::from(v);
            lo[tr.lane_vehicle] = lo[tr.lane_vehicle].min(v);
            hi[tr.lane_vehicle] = hi[tr.lane_vehicle].max(v);
        }
    }
    lo.iter()
        .zip(&hi)
        .map(|(l, h)| if l <= h { h - l } else { f64::NAN })
        .collect()
}

/// `platoon`: an experiment platoon's std curve from its files (the page's experiment import).
pub(crate) fn experiment_platoon(
    paths: &[String],
    time_col: Option<&str>,
    speed_cols: Option<&str>,
    unit: &str,
    window: Option<&str>,
) -> Outcome {
    let limits = Limits::current();
    let names: Vec<String> = paths
        .iter()
        .map(|p| ngsim::file_name(std::path::Path::new(p)))
        .collect();
    // Bounded before any is read: the count and, for regular files, the sizes together.
    let sizes: Vec<u64> = paths
        .iter()
        .map(|p| std::fs::metadata(p).map_or(0, |m| if m.is_file() { m.len() } else { 0 }))
        .collect();
    experiment::check_files(&names, &sizes, &limits)?;
    let unit = experiment::SpeedUnit::parse_or_explain(unit).map_err(|e| format!("--unit {e}"))?;
    let window = match window {
        Some(w) => Some(platoon_lab::calib::platoon_record::parse_window_option(
            "--window", w,
        )?),
        None => None,
    };
    let mut bytes = Vec::new();
    for p in paths {
        bytes.push(experiment::read_capped_file(
            std::path::Path::new(p),
            &limits,
        )?);
    }
    let slices: Vec<&[u8]> = bytes.iter().map(Vec::as_slice).collect();
    let speed_cols = speed_cols.map(experiment::SpeedColumns::parse);
    let opts = experiment::experiment_options(
        &names,
        &slices,
        time_col,
        speed_cols.as_ref(),
        unit,
        window,
    )?;
    let imp = experiment::import_experiment(&slices, &opts, &limits)?;
    let (a, b) = imp.window;
    let whence = match imp.window_source {
        experiment::WindowSource::Given => "--window",
        experiment::WindowSource::Steady => "the longest steady part of the leader's speed",
        experiment::WindowSource::Whole => "the whole record",
    };
    let mut text = format!(
        "{} cars ({}), window {a}–{b} s ({whence}), std of speed (m/s): {}",
        imp.curve.cars,
        imp.curve.columns.join(", "),
        every_car(&imp.curve.std)
    );
    for n in &imp.notes {
        text += &format!("\n{n}");
    }
    let mut value = serde_json::to_value(&imp.curve)?;
    let gamma = analysis::amplification(&imp.curve.std);
    value["amplification_summary"] = serde_json::to_value(analysis::growth::summarize(&gamma))?;
    value["amplification"] = serde_json::to_value(gamma)?;
    // Aᵢ / Aᵢ₋₁ of the peak-to-peak speed amplitudes over the same window.
    let amplitudes: Vec<f64> = imp
        .speeds
        .iter()
        .map(|v| {
            analysis::peak_to_peak(
                imp.time
                    .iter()
                    .zip(v)
                    .filter(|(t, _)| **t >= a && **t <= b)
                    .map(|(_, v)| *v),
            )
        })
        .collect();
    let ratio = analysis::amplitude_ratio(&amplitudes);
    value["amplitude_ratio_summary"] = serde_json::to_value(analysis::growth::summarize(&ratio))?;
    value["amplitude_ratio"] = serde_json::to_value(ratio)?;
    value["window_source"] = serde_json::to_value(imp.window_source)?;
    value["steady"] = serde_json::to_value(imp.steady)?;
    value["step"] = json!(imp.step);
    value["resampled"] = json!(imp.resampled);
    value["notes"] = json!(imp.notes);
    Ok((value, text))
}
