//! A simulated platoon written as an NGSIM text file: the sample the page offers and the CLI's
//! `export-ngsim`, since real NGSIM files are too big to bundle. The run is the paper's
//! scenario; an observed section of 640 m (the US-101 study area's length) is placed where the
//! leader arrives at 700 s, so the oscillations form inside it; three cars are labelled as lane
//! changers (two leave lane 1 inside the section, one cuts in from lane 2), and Gaussian
//! measurement noise is added to positions and speeds.

use super::run::run;
use super::scenario::Scenario;
use crate::models::{ModelSpec, ParamError};
use crate::ngsim::{write_ngsim_text, ExportInput, ExportOptions, ExportStats, LaneChange, Noise};
use serde::Serialize;

/// Length of the observed section, m.
pub const SECTION_LENGTH: f64 = 640.0;
/// When the leader enters the section, s.
pub const LEADER_ENTRY: f64 = 700.0;
/// Cars (1-based) that leave lane 1 for lane 2 twenty seconds after entering the section.
pub const LEAVING_CARS: [usize; 2] = [25, 60];
/// A car (1-based) that drives in lane 2 and cuts into lane 1 ten seconds after entering.
pub const CUT_IN_CAR: usize = 40;

/// The file and what is in it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NgsimSample {
    /// The 18-column NGSIM text.
    #[serde(skip)]
    pub text: Vec<u8>,
    /// Model id.
    pub model: &'static str,
    /// Seed of the run.
    pub seed: u64,
    /// Observed section [start, end] in the simulation's coordinates, m (Local_Y = x − start).
    pub section: (f64, f64),
    /// Cars (1-based) labelled as changing lanes.
    pub lane_changers: Vec<usize>,
    /// What the exporter wrote (rows, vehicles, bytes).
    pub stats: ExportStats,
}

/// Runs `spec` on the paper's scenario with `seed` and writes the observed section as NGSIM text.
pub fn ngsim_sample(spec: &ModelSpec, seed: u64) -> Result<NgsimSample, ParamError> {
    let duration = 1050.0;
    let scenario = Scenario {
        duration,
        window: (300.0, duration),
        trajectory_interval: 0.1,
        ..Scenario::default()
    };
    let r = run(spec, &scenario, seed)?;
    let tr = &r.trajectories;
    let (cars, samples) = (tr.cars, tr.samples());
    // Keep samples from 50 s before the leader's entry on; times start at 0 in the file.
    let first =
        tr.t.iter()
            .position(|t| *t >= LEADER_ENTRY - 50.0)
            .unwrap_or(0);
    let entry = tr.t.iter().position(|t| *t >= LEADER_ENTRY).unwrap_or(0);
    let start = tr.x[entry * cars];
    let section = (start, start + SECTION_LENGTH);
    let times: Vec<f64> = tr.t[first..]
        .iter()
        .map(|t| ((t - tr.t[first]) * 10.0).round() / 10.0)
        .collect();
    let column = |data: &[f64], c: usize| -> Vec<f64> {
        (first..samples).map(|s| data[s * cars + c]).collect()
    };
    let positions: Vec<Vec<f64>> = (0..cars).map(|c| column(&tr.x, c)).collect();
    let speeds: Vec<Vec<f64>> = (0..cars).map(|c| column(&tr.v, c)).collect();
    // File time at which car c (0-based) enters the section.
    let enters = |c: usize| {
        positions[c]
            .iter()
            .position(|x| *x >= section.0)
            .map(|s| times[s])
    };
    let mut lane_changes = Vec::new();
    let mut lane_changers = Vec::new();
    for car in LEAVING_CARS.into_iter().filter(|c| *c <= cars) {
        if let Some(t) = enters(car - 1) {
            lane_changes.push(LaneChange {
                car: car - 1,
                time: t + 20.0,
                lane: 2,
            });
            lane_changers.push(car);
        }
    }
    if CUT_IN_CAR <= cars {
        if let Some(t) = enters(CUT_IN_CAR - 1) {
            lane_changes.push(LaneChange {
                car: CUT_IN_CAR - 1,
                time: 0.0,
                lane: 2,
            });
            lane_changes.push(LaneChange {
                car: CUT_IN_CAR - 1,
                time: t + 10.0,
                lane: 1,
            });
            lane_changers.push(CUT_IN_CAR);
        }
    }
    lane_changers.sort_unstable();
    let opts = ExportOptions {
        section: Some(section),
        noise: Some(Noise {
            position_sd_m: 0.15,
            speed_sd_mps: 0.25,
            seed,
        }),
        ..ExportOptions::default()
    };
    let input = ExportInput {
        times: &times,
        positions: &positions,
        speeds: &speeds,
        lanes: None,
        lane_changes: &lane_changes,
    };
    let mut text = String::new();
    let stats = write_ngsim_text(&input, &opts, &mut text)
        .map_err(|e| ParamError::new("export", e.to_string()))?;
    Ok(NgsimSample {
        model: spec.id(),
        seed,
        section,
        lane_changers,
        stats,
        text: text.into_bytes(),
    })
}
