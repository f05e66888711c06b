//! Write a platoon (simulated or otherwise) in the original 18-column NGSIM text format, so the
//! page can ship a sample file and the CLI offer `export-ngsim`.
//!
//! Input is plain slices (times, per-car positions and speeds, optional lanes), so this module
//! does not depend on the simulation's types. Car index 0 is the leader (car 1) and gets
//! Vehicle_ID `first_vehicle_id`; car k+1 follows car k.
//!
//! Written precision (the text format's): Local_X/Local_Y/Global_X/Global_Y 0.001 ft,
//! v_Vel/v_Acc/Space_Headway 0.01 ft(/s, /s²), Time_Headway 0.01 s, lengths 0.1 ft.
//! So a parse of the output returns positions within 0.0005 ft (0.15 mm) and speeds within
//! 0.005 ft/s (1.5 mm/s) of the input (plus the store's f32 rounding).

use super::row::FT;
use crate::models::normal::standard_normal;
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// A lane change: from time `time` (s) on, car `car` (0 = leader) is in lane `lane`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LaneChange {
    /// Car index (0 = leader).
    pub car: usize,
    /// From this time on, s.
    pub time: f64,
    /// The new Lane_ID.
    pub lane: u8,
}

/// Gaussian measurement noise added to the written positions and speeds (speeds clamped at 0).
/// One `Xoshiro256PlusPlus` stream seeded with `seed`, drawn in file order (car by car, in
/// time order; position then speed for each row).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    /// s.d. of the position noise, m.
    pub position_sd_m: f64,
    /// s.d. of the speed noise, m/s.
    pub speed_sd_mps: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

/// The platoon to write. `positions[car][sample]` and `speeds[car][sample]` are the front
/// position (m, increasing downstream) and speed (m/s) at `times[sample]` (s).
#[derive(Debug, Clone, Copy)]
pub struct ExportInput<'a> {
    /// Sample times, s.
    pub times: &'a [f64],
    /// `positions[car][sample]`: front position, m, increasing downstream.
    pub positions: &'a [Vec<f64>],
    /// `speeds[car][sample]`, m/s.
    pub speeds: &'a [Vec<f64>],
    /// `lanes[car][sample]`; `None`: every car is in [`ExportOptions::default_lane`].
    pub lanes: Option<&'a [Vec<u8>]>,
    /// Applied on top of `lanes`, in time order.
    pub lane_changes: &'a [LaneChange],
}

/// How to write it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExportOptions {
    /// Vehicle_ID of the leader; the followers count up from it.
    pub first_vehicle_id: u32,
    /// Lane_ID where neither `lanes` nor a lane change says otherwise.
    pub default_lane: u8,
    /// Vehicle length and width, m (one value for all cars).
    pub vehicle_length_m: f64,
    /// Vehicle width, m.
    pub vehicle_width_m: f64,
    /// v_Class: 1 motorcycle, 2 auto, 3 truck.
    pub vehicle_class: u8,
    /// Global_Time of frame 0, epoch ms. The default (2005-01-01T00:00Z) is a date of no NGSIM
    /// location, so a reader does not mistake the file for US-101 or I-80.
    pub global_time_start_ms: u64,
    /// Write only samples whose position lies in `[start, end]` (m), with Local_Y measured from
    /// `start`: cars enter and leave the observed section as in NGSIM. `None`: all samples,
    /// Local_Y = position.
    pub section: Option<(f64, f64)>,
    /// Measurement noise, if any.
    pub noise: Option<Noise>,
    /// Lane width used for Local_X (lane centres), m. NGSIM freeway lanes are 12 ft.
    pub lane_width_m: f64,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            first_vehicle_id: 1,
            default_lane: 1,
            vehicle_length_m: 5.0,
            vehicle_width_m: 2.0,
            vehicle_class: 2,
            global_time_start_ms: 1_104_537_600_000,
            section: None,
            noise: None,
            lane_width_m: 12.0 * FT,
        }
    }
}

/// What was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ExportStats {
    /// Rows written.
    pub rows: u64,
    /// Vehicles written.
    pub vehicles: u32,
    /// Bytes written.
    pub bytes: u64,
}

/// Input that cannot be written, naming the parameter and index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportError(pub String);

impl std::fmt::Display for ExportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ExportError {}

fn err<T>(s: String) -> Result<T, ExportError> {
    Err(ExportError(s))
}

/// The NGSIM text file (bytes) for this platoon.
pub fn export_ngsim_text(
    input: &ExportInput<'_>,
    opts: &ExportOptions,
) -> Result<Vec<u8>, ExportError> {
    let mut out = String::new();
    write_ngsim_text(input, opts, &mut out)?;
    Ok(out.into_bytes())
}

/// Append the NGSIM text rows to `out`: vehicle by vehicle, frame by frame (the order of the
/// original files). Frame_ID = round(t / 0.1 s); Global_Time = start + 100 ms·Frame_ID.
/// Preceding/Following are the nearest written cars ahead/behind in the same lane at that frame;
/// Space_Headway their front-to-front spacing; Time_Headway spacing / speed (9999.99 when
/// stopped); v_Acc the forward difference of the speeds (backward at the last sample).
pub fn write_ngsim_text(
    input: &ExportInput<'_>,
    opts: &ExportOptions,
    out: &mut String,
) -> Result<ExportStats, ExportError> {
    let n = input.times.len();
    let cars = input.positions.len();
    if input.speeds.len() != cars {
        return err(format!(
            "speeds has {} cars, positions {}",
            input.speeds.len(),
            cars
        ));
    }
    let mut frames = Vec::with_capacity(n);
    for (s, &t) in input.times.iter().enumerate() {
        let f = (t * 10.0).round();
        if !t.is_finite() || (t * 10.0 - f).abs() > 1e-6 || f < 0.0 || f > f64::from(u32::MAX) {
            return err(format!(
                "times[{s}] = {t} s is not a non-negative multiple of the 0.1 s NGSIM frame"
            ));
        }
        if s > 0 && f <= frames[s - 1] as f64 {
            return err(format!("times[{s}] = {t} s does not increase"));
        }
        frames.push(f as u32);
    }
    for c in 0..cars {
        if input.positions[c].len() != n || input.speeds[c].len() != n {
            return err(format!(
                "car {c}: positions has {} and speeds {} samples, times {n}",
                input.positions[c].len(),
                input.speeds[c].len()
            ));
        }
        for s in 0..n {
            let (x, v) = (input.positions[c][s], input.speeds[c][s]);
            if !x.is_finite() || x.abs() > 1e5 {
                return err(format!(
                    "positions[{c}][{s}] = {x} m is not a position within 100 km"
                ));
            }
            if !v.is_finite() || !(0.0..=100.0).contains(&v) {
                return err(format!("speeds[{c}][{s}] = {v} m/s is not in [0, 100]"));
            }
        }
        if let Some(l) = input.lanes {
            if l.get(c).map(Vec::len) != Some(n) {
                return err(format!("lanes: car {c} needs {n} samples"));
            }
        }
    }
    if let Some(l) = input.lanes {
        if l.len() != cars {
            return err(format!("lanes has {} cars, positions {}", l.len(), cars));
        }
    }
    for (i, lc) in input.lane_changes.iter().enumerate() {
        if lc.car >= cars || !lc.time.is_finite() {
            return err(format!(
                "lane_changes[{i}]: car {} / time {} out of range",
                lc.car, lc.time
            ));
        }
    }
    if opts.first_vehicle_id == 0
        || u64::from(opts.first_vehicle_id) + cars as u64 > u64::from(u32::MAX)
    {
        return err("first_vehicle_id must be ≥ 1 and leave room for every car".into());
    }
    let (sec_a, sec_b) = opts.section.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let y0 = if opts.section.is_some() { sec_a } else { 0.0 };

    // Lanes per (car, sample), with lane changes applied in time order.
    let mut lane = vec![vec![opts.default_lane; n]; cars];
    if let Some(l) = input.lanes {
        for (dst, src) in lane.iter_mut().zip(l) {
            dst.copy_from_slice(src);
        }
    }
    let mut changes: Vec<LaneChange> = input.lane_changes.to_vec();
    changes.sort_by(|a, b| a.time.total_cmp(&b.time));
    for lc in &changes {
        for (l, &t) in lane[lc.car].iter_mut().zip(input.times) {
            if t >= lc.time {
                *l = lc.lane;
            }
        }
    }
    let inside = |c: usize, s: usize| {
        let x = input.positions[c][s];
        x >= sec_a && x <= sec_b
    };

    // Preceding/following per (car, sample).
    let mut pre = vec![vec![u32::MAX; n]; cars];
    let mut fol = vec![vec![u32::MAX; n]; cars];
    let mut here: Vec<(u8, f64, usize)> = Vec::with_capacity(cars);
    for s in 0..n {
        here.clear();
        here.extend(
            (0..cars)
                .filter(|&c| inside(c, s))
                .map(|c| (lane[c][s], input.positions[c][s], c)),
        );
        here.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(b.2.cmp(&a.2)));
        for w in here.windows(2) {
            if w[0].0 == w[1].0 {
                pre[w[0].2][s] = w[1].2 as u32;
                fol[w[1].2][s] = w[0].2 as u32;
            }
        }
    }

    let mut rng = opts
        .noise
        .map(|nz| Xoshiro256PlusPlus::seed_from_u64(nz.seed));
    let id = |c: u32| {
        if c == u32::MAX {
            0
        } else {
            opts.first_vehicle_id + c
        }
    };
    let len_ft = opts.vehicle_length_m / FT;
    let wid_ft = opts.vehicle_width_m / FT;
    let start_len = out.len();
    let mut rows = 0u64;
    let mut vehicles = 0u32;
    for c in 0..cars {
        let total = (0..n).filter(|&s| inside(c, s)).count();
        if total == 0 {
            continue;
        }
        vehicles += 1;
        for s in 0..n {
            if !inside(c, s) {
                continue;
            }
            let (mut x, mut v) = (input.positions[c][s], input.speeds[c][s]);
            if let (Some(r), Some(nz)) = (rng.as_mut(), opts.noise) {
                let zx = standard_normal(r);
                let zv = standard_normal(r);
                x += nz.position_sd_m * zx;
                v = (v + nz.speed_sd_mps * zv).max(0.0);
            }
            let acc = if n < 2 {
                0.0
            } else if s + 1 < n {
                (input.speeds[c][s + 1] - input.speeds[c][s])
                    / (input.times[s + 1] - input.times[s])
            } else {
                (input.speeds[c][s] - input.speeds[c][s - 1])
                    / (input.times[s] - input.times[s - 1])
            };
            let p = pre[c][s];
            let (space, time_hw) = if p == u32::MAX {
                (0.0, 0.0)
            } else {
                let d = (input.positions[p as usize][s] - input.positions[c][s]) / FT;
                (
                    d,
                    if v * 100.0 / FT < 0.5 {
                        9999.99
                    } else {
                        d * FT / v
                    },
                )
            };
            let l = lane[c][s];
            let local_x = (f64::from(l) - 0.5) * opts.lane_width_m / FT;
            let local_y = (x - y0) / FT;
            let _ = writeln!(
                out,
                "{} {} {} {} {:.3} {:.3} {:.3} {:.3} {:.1} {:.1} {} {:.2} {:.2} {} {} {} {:.2} {:.2}",
                id(c as u32),
                frames[s],
                total,
                opts.global_time_start_ms + 100 * u64::from(frames[s]),
                local_x,
                local_y,
                6_451_000.0 + local_x,
                1_873_000.0 + local_y,
                len_ft,
                wid_ft,
                opts.vehicle_class,
                v / FT,
                acc / FT,
                l,
                id(p),
                id(fol[c][s]),
                space,
                time_hw
            );
            rows += 1;
        }
    }
    Ok(ExportStats {
        rows,
        vehicles,
        bytes: (out.len() - start_len) as u64,
    })
}
