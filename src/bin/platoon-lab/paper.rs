//! `reproduce` and `stability`: the paper's Table 1 and Section 3 from the command line.

use crate::args::{ensemble_seeds, model_spec, CliError, Outcome};
use platoon_lab::analysis;
use platoon_lab::budget::{Cost, Limits};
use platoon_lab::models::ModelSpec;
use platoon_lab::sim::{self, paper, Scenario};
use serde_json::json;
use std::time::Instant;

use crate::progress::Progress;

/// `stability`: the linear stability of a model at a speed (Section 3).
pub(crate) fn stability(model: &str, v0_kmh: f64, set: &[String]) -> Outcome {
    let spec = model_spec(model, set)?;
    let m = spec.acceleration_model().ok_or_else(|| {
        CliError(format!(
            "stability needs a model written as dv/dt = f(spacing, v, v_ahead): ovm, fvdm or idm, not {}",
            spec.id()
        ))
    })?;
    let v0 = v0_kmh / 3.6;
    let s = analysis::stability(m.as_ref(), v0)?;
    let value = json!({
        "model": spec.id(),
        "v0": v0,
        "equilibrium_spacing": s.equilibrium_spacing,
        "equilibrium_gap": s.equilibrium_gap,
        "fd": s.fd,
        "fv": s.fv,
        "fl": s.fl,
        "hinf": s.hinf,
        "omega": s.omega,
        "string_stable": s.string_stable,
        "amplitude_ratio_94_cars": s.amplitude_ratio(94.0),
        "grid": s.grid,
    });
    let text = format!(
        "{} at v0 = {:.2} km/h ({:.4} m/s)\nequilibrium spacing {:.4} m, gap {:.4} m\nf^d = {:.6} 1/s², f^v = {:.6} 1/s, f^v+1 = {:.6} 1/s\n‖H‖∞ = {:.6} at ω = {:.5} rad/s: {}; predicted amplitude ratio over 94 followers {:.4e}",
        spec.id(),
        v0_kmh,
        v0,
        s.equilibrium_spacing,
        s.equilibrium_gap,
        s.fd,
        s.fv,
        s.fl,
        s.hinf,
        s.omega,
        if s.string_stable { "string stable" } else { "string unstable: small disturbances grow convexly at first (Section 3)" },
        s.amplitude_ratio(94.0)
    );
    Ok((value, text))
}

/// `reproduce`: the paper's Table 1 over `k` seeds from `base`.
pub(crate) fn reproduce(k: usize, base: u64, out: Option<&str>) -> Outcome {
    let seeds = ensemble_seeds(k, base)?;
    let experiments = paper::experiments();
    let mut cost = Cost::default();
    for (model, scenario) in &experiments {
        cost = cost + scenario.cost(&ModelSpec::preset(model)?, k as u64);
    }
    Limits::current().check("reproduce", &cost)?;
    let t0 = Instant::now();
    // One thread per experiment; each run is single-threaded and deterministic.
    let rows: Vec<Result<sim::table1::Table1Row, CliError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = experiments
            .iter()
            .map(|(model, scenario)| {
                let seeds = &seeds;
                scope.spawn(move || {
                    paper::table1_row(model, scenario, seeds).map_err(CliError::from)
                })
            })
            .collect();
        let mut p = Progress::new("reproduce", "experiments");
        let total = handles.len() as u64;
        loop {
            let done = handles.iter().filter(|h| h.is_finished()).count() as u64;
            if done == total {
                p.done(done, total);
                break;
            }
            p.tick(done, total);
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(CliError("a worker thread panicked".into())))
            })
            .collect()
    });
    let rows = rows.into_iter().collect::<Result<Vec<_>, _>>()?;
    let elapsed = t0.elapsed().as_secs_f64();
    let window = Scenario::default().window;
    if let Some(dir) = out {
        write_reproduction(dir, &rows)?;
    }
    let value = json!({
        "seeds": k,
        "window": [window.0, window.1],
        "reference": format!("{} at cars 1..N", sim::table1::paper_reference_text()),
        "ranking_note": sim::ranking_note(&rows.iter().map(sim::Table1Line::of_row).collect::<Vec<_>>()),
        "models": rows,
        "timing": { "elapsed_s": elapsed },
    });
    let mut text = format!(
        "Table 1 over {k} seeds (window {}-{} s; reference: the paper's fit at cars 1..95); {elapsed:.2} s\n",
        window.0, window.1
    );
    text += "model        RMSE   RMSPE  RMSPE(2..N)  per-seed RMSE  paper RMSE/RMSPE  collisions  front (cars 1–40)\n";
    for r in &rows {
        let paper = match (r.paper_rmse, r.paper_rmspe) {
            (Some(a), Some(b)) => format!("{a:.2}/{b:.2}"),
            _ => "-".into(),
        };
        text += &format!(
            "{:<12} {:>5.2}  {:>5.2}  {:>10.2}   {:.2} ± {:.2}  {:>16}  {:>10}  {}\n",
            r.model,
            r.rmse,
            r.rmspe,
            r.rmspe_cars_2_n,
            r.rmse_per_seed_mean,
            r.rmse_per_seed_sd,
            paper,
            r.collisions,
            r.concavity.describe()
        );
    }
    let lines: Vec<sim::Table1Line> = rows.iter().map(sim::Table1Line::of_row).collect();
    if let Some(note) = sim::ranking_note(&lines) {
        text += &format!("{note}\n");
    }
    text += "(OVM, FVDM and IDM run with leader OU noise s.d. 0.1 m/s, 10 s, as Figure 7 needs.)";
    if let Some(dir) = out {
        text += &format!("\ncurves written to {dir}/std_curves.csv and {dir}/table1.csv");
    }
    Ok((value, text))
}

fn write_reproduction(dir: &str, rows: &[sim::table1::Table1Row]) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError(format!("{dir}: {e}")))?;
    let n = rows.first().map_or(0, |r| r.mean.len());
    let reference = analysis::paper_reference(n);
    let mut csv = String::from("car,paper_fit");
    for r in rows {
        csv += &format!(",{0}_mean,{0}_sd", r.model);
    }
    csv.push('\n');
    for (k, reference) in reference.iter().enumerate() {
        csv += &format!("{},{reference}", k + 1);
        for r in rows {
            csv += &format!(",{},{}", r.mean[k], r.sd[k]);
        }
        csv.push('\n');
    }
    let path = format!("{dir}/std_curves.csv");
    std::fs::write(&path, csv).map_err(|e| CliError(format!("{path}: {e}")))?;
    let lines: Vec<sim::Table1Line> = rows.iter().map(sim::Table1Line::of_row).collect();
    let t = sim::table1_csv(&lines);
    let path = format!("{dir}/table1.csv");
    std::fs::write(&path, t).map_err(|e| CliError(format!("{path}: {e}")))
}
