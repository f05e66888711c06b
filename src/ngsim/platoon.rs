//! One lane of one period: its time–space diagram, and the paper's oscillation platoons
//! (Section 2.1): follow the Preceding chain from a leader, exclude lane changers and vehicles on
//! the lane only shortly, and take each vehicle's population s.d. of speed over its time on the
//! section (Figure 3).
//!
//! # The selection criteria as measurable proxies
//! The paper picks oscillations by eye: leftmost lane; the leader's speed as steady as possible;
//! the oscillation forms inside the section; vehicles arriving in jams that propagate from
//! downstream are dropped; lane changers and short stays are excluded. Here:
//! - **excluded vehicles**: a lane changer has rows on more than one lane in the file
//!   ([`Vehicle::changes_lane`](super::Vehicle::changes_lane)); a short stay has less than
//!   [`PlatoonOptions::min_time_on_lane_s`] on the lane, or covers less than
//!   [`PlatoonOptions::min_section_fraction`] of the section length. Excluded vehicles stay in
//!   the chain (the chain goes on behind them) but get no car number and no point on the curve.
//! - **steady leader**: `leader_std`, the leader's s.d. of speed (m/s); smaller is better.
//! - **growth**: mean s.d. of the last third of the included cars minus `leader_std` (m/s).
//! - **formation inside the section**: the first car whose s.d. exceeds `leader_std` +
//!   [`PlatoonOptions::oscillation_std_mps`] has its minimum speed at least 10 % of the section
//!   length away from both ends.
//! - **jam from downstream**: a car whose mean speed on the downstream-most 10 % of the section
//!   is below [`PlatoonOptions::jam_speed_ratio`] × the leader's mean speed met a jam coming from
//!   downstream (an oscillation formed inside the section moves upstream, so the exit is fast
//!   again). The platoon is cut before the first such car behind the leader.
//!
//! Candidates ([`propose_platoons`]) are the platoons of every included vehicle as leader with at
//! least [`PlatoonOptions::min_cars`] cars, formation inside and positive growth, ranked by
//! `growth / (leader_std + 0.1 m/s)`; overlapping candidates are dropped in rank order.

use super::dataset::{Dataset, Vehicle};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Thresholds of the selection (all can be changed by the user).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlatoonOptions {
    /// A vehicle on the lane for less time than this is a short stay, s.
    pub min_time_on_lane_s: f64,
    /// A vehicle covering less than this fraction of the section length is a short stay.
    pub min_section_fraction: f64,
    /// Longest chain followed (leader included).
    pub max_cars: usize,
    /// Fewest included cars for a proposed candidate.
    pub min_cars: usize,
    /// The oscillation has formed at the first car whose s.d. exceeds the leader's by this, m/s.
    pub oscillation_std_mps: f64,
    /// Exit speed below this fraction of the leader's mean speed: a jam from downstream.
    pub jam_speed_ratio: f64,
    /// Most candidates proposed.
    pub max_candidates: usize,
}

impl Default for PlatoonOptions {
    fn default() -> Self {
        Self {
            min_time_on_lane_s: 30.0,
            min_section_fraction: 0.5,
            max_cars: 100,
            min_cars: 10,
            oscillation_std_mps: 0.5,
            jam_speed_ratio: 0.5,
            max_candidates: 10,
        }
    }
}

/// One selection threshold as a form shows it: the [`PlatoonOptions`] field, its label and
/// unit (read as "label [value] unit"), a sentence on what it does, and whether it is a count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThresholdInfo {
    /// The field's JSON name in [`PlatoonOptions`].
    pub key: &'static str,
    /// Text before the value.
    pub label: &'static str,
    /// Text after the value (its unit).
    pub unit: &'static str,
    /// What the threshold does.
    pub title: &'static str,
    /// A whole number (a count of cars), not any number ≥ 0.
    pub whole: bool,
}

impl PlatoonOptions {
    /// The thresholds a user edits, in the order a form shows them (`max_candidates`, a
    /// display limit, is not one of them).
    pub const FIELDS: [ThresholdInfo; 6] = [
        ThresholdInfo {
            key: "min_time_on_lane_s",
            label: "short stay: under",
            unit: "s on the lane",
            title: "A vehicle on the lane for less time is left out of platoons (drawn blue)",
            whole: false,
        },
        ThresholdInfo {
            key: "min_section_fraction",
            label: "or covering under",
            unit: "× the section",
            title: "A vehicle covering less of the section length is left out",
            whole: false,
        },
        ThresholdInfo {
            key: "min_cars",
            label: "candidates: at least",
            unit: "cars",
            title: "Fewest cars of a proposed platoon",
            whole: true,
        },
        ThresholdInfo {
            key: "oscillation_std_mps",
            label: "formed at std above the leader's by",
            unit: "m/s",
            title: "The oscillation has formed at the first car whose std exceeds the leader's by this",
            whole: false,
        },
        ThresholdInfo {
            key: "jam_speed_ratio",
            label: "jam from downstream: exit speed under",
            unit: "× the leader's",
            title: "A car leaving the section slower than this fraction of the leader's mean speed met a jam from downstream; the platoon is cut before it",
            whole: false,
        },
        ThresholdInfo {
            key: "max_cars",
            label: "longest chain",
            unit: "cars",
            title: "Most vehicles followed along the Preceding chain",
            whole: true,
        },
    ];
}

/// Why a vehicle of a chain has no car number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum Exclusion {
    /// Its rows are on more than one lane.
    ChangesLane,
    /// On the lane for `time_s`, covering `distance_m`: below the thresholds.
    Short {
        /// Time on the lane, s.
        time_s: f64,
        /// Distance covered on the lane, m.
        distance_m: f64,
    },
}

/// What the platoon cannot be built from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlatoonError(pub String);

impl std::fmt::Display for PlatoonError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlatoonError {}

/// Population mean and s.d. (divide by n) of the samples; `None` for no samples.
pub fn mean_std(xs: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    // Welford's update: numerically stable in one pass.
    let (mut n, mut mean, mut m2) = (0.0f64, 0.0f64, 0.0f64);
    for x in xs {
        n += 1.0;
        let d = x - mean;
        mean += d / n;
        m2 += d * (x - mean);
    }
    (n > 0.0).then(|| (mean, (m2 / n).max(0.0).sqrt()))
}

/// One vehicle's time on the lane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaneVehicle {
    /// Index into [`Dataset::vehicles`].
    pub vehicle: usize,
    /// Vehicle_ID as in the file.
    pub vehicle_id: u32,
    /// Part of a reused Vehicle_ID (0 for the first).
    pub part: u32,
    /// Its rows in the file are on more than one lane.
    pub changes_lane: bool,
    /// Under the time or distance threshold on this lane.
    pub short: bool,
    /// Samples on this lane.
    pub samples: usize,
    /// First time on the lane, s since the period start.
    pub t_enter: f64,
    /// Last time on the lane, s since the period start.
    pub t_exit: f64,
    /// Distance covered on the lane (largest − smallest Local_Y), m.
    pub distance_m: f64,
    /// Population s.d. and mean of speed on the lane, m/s.
    pub std_speed: f64,
    /// Mean speed on the lane, m/s.
    pub mean_speed: f64,
    /// Lowest speed on the lane, m/s.
    pub min_speed: f64,
    /// Local_Y where the speed was lowest, m.
    pub y_at_min_speed: f64,
    /// Mean speed on the downstream-most 10 % of the section (NaN when it has no sample there).
    pub exit_speed: f64,
}

impl LaneVehicle {
    /// Why this vehicle gets no car number in a platoon, if it does not.
    pub fn exclusion(&self) -> Option<Exclusion> {
        if self.changes_lane {
            Some(Exclusion::ChangesLane)
        } else if self.short {
            Some(Exclusion::Short {
                time_s: self.t_exit - self.t_enter,
                distance_m: self.distance_m,
            })
        } else {
            None
        }
    }
}

/// One trajectory piece of the diagram: samples `start..end` of [`LaneDiagram::t`] etc.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// Index into [`LaneDiagram::vehicles`].
    pub lane_vehicle: usize,
    /// Vehicle_ID as in the file.
    pub vehicle_id: u32,
    /// First sample (index into [`LaneDiagram::t`]).
    pub start: usize,
    /// End of the samples (exclusive).
    pub end: usize,
    /// Drawn apart (the paper's blue): a lane changer or a short stay.
    pub changes_lane: bool,
    /// Under the time or distance threshold on this lane.
    pub short: bool,
}

/// The time–space diagram of one lane (Figure 2 / A1) and its vehicles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaneDiagram {
    /// Index into [`Dataset::locations`].
    pub location: usize,
    /// Index into [`Dataset::periods`].
    pub period: usize,
    /// Lane_ID.
    pub lane: u8,
    /// Smallest and largest Local_Y of the period's kept rows (all lanes), m.
    pub section: (f64, f64),
    /// Samples of all trajectories, concatenated: time (s since the period start), Local_Y (m),
    /// speed (m/s).
    pub t: Vec<f32>,
    /// Local_Y of each sample, m.
    pub y: Vec<f32>,
    /// Speed of each sample, m/s.
    pub v: Vec<f32>,
    /// The trajectory pieces, one per vehicle stay.
    pub trajectories: Vec<Trajectory>,
    /// The vehicles on this lane.
    pub vehicles: Vec<LaneVehicle>,
    /// Row indices of each vehicle on this lane (into [`Dataset::rows`]).
    #[serde(skip)]
    rows: Vec<Vec<usize>>,
    /// `Dataset` vehicle index → index in `vehicles`.
    #[serde(skip)]
    index: HashMap<usize, usize>,
    /// For each lane vehicle, its follower by the Preceding chain (see [`LaneDiagram::follower`]).
    #[serde(skip)]
    followers: Vec<Option<usize>>,
}

impl LaneDiagram {
    /// Build the diagram of `lane` in period `period` (index into [`Dataset::periods`]).
    pub fn new(
        ds: &Dataset,
        period: usize,
        lane: u8,
        opts: &PlatoonOptions,
    ) -> Result<Self, PlatoonError> {
        let p = ds.periods.get(period).ok_or_else(|| {
            PlatoonError(format!(
                "period index {period} does not exist (the file has {} periods)",
                ds.periods.len()
            ))
        })?;
        let location = p.location;
        let in_period = |v: &Vehicle| (v.location, v.period) == (location, period);
        let lo = ds
            .vehicles
            .partition_point(|v| (v.location, v.period) < (location, period));
        let hi = lo
            + ds.vehicles[lo..]
                .iter()
                .take_while(|v| in_period(v))
                .count();
        let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in &ds.vehicles[lo..hi] {
            for r in v.rows.clone() {
                let y = f64::from(ds.rows.y[r]);
                y_lo = y_lo.min(y);
                y_hi = y_hi.max(y);
            }
        }
        if y_lo > y_hi {
            return Err(PlatoonError(format!(
                "no kept rows in {} period {} (was it filtered out?)",
                p.location_name,
                p.index_in_location + 1
            )));
        }
        let length = y_hi - y_lo;
        let exit_from = y_hi - 0.1 * length;
        let mut d = LaneDiagram {
            location,
            period,
            lane,
            section: (y_lo, y_hi),
            t: Vec::new(),
            y: Vec::new(),
            v: Vec::new(),
            trajectories: Vec::new(),
            vehicles: Vec::new(),
            rows: Vec::new(),
            index: HashMap::new(),
            followers: Vec::new(),
        };
        for (vi, veh) in ds.vehicles.iter().enumerate().take(hi).skip(lo) {
            let rows: Vec<usize> = veh
                .rows
                .clone()
                .filter(|&r| ds.rows.lane[r] == lane)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let speeds = rows.iter().map(|&r| f64::from(ds.rows.v[r]));
            let (mean, std) = mean_std(speeds).unwrap_or((0.0, 0.0));
            let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut vmin, mut y_at_min) = (f64::INFINITY, 0.0);
            let (mut exit_sum, mut exit_n) = (0.0, 0usize);
            for &r in &rows {
                let (y, v) = (f64::from(ds.rows.y[r]), f64::from(ds.rows.v[r]));
                ymin = ymin.min(y);
                ymax = ymax.max(y);
                if v < vmin {
                    vmin = v;
                    y_at_min = y;
                }
                if y >= exit_from {
                    exit_sum += v;
                    exit_n += 1;
                }
            }
            let t_enter = f64::from(ds.rows.t[rows[0]]);
            let t_exit = f64::from(ds.rows.t[rows[rows.len() - 1]]);
            let distance = ymax - ymin;
            let short = t_exit - t_enter < opts.min_time_on_lane_s
                || distance < opts.min_section_fraction * length;
            let li = d.vehicles.len();
            // Trajectory pieces: split where the vehicle left the lane (a gap > 0.15 s).
            let mut start = d.t.len();
            for (k, &r) in rows.iter().enumerate() {
                if k > 0 && ds.rows.t[r] - ds.rows.t[rows[k - 1]] > 0.15 {
                    d.trajectories.push(Trajectory {
                        lane_vehicle: li,
                        vehicle_id: veh.vehicle_id,
                        start,
                        end: d.t.len(),
                        changes_lane: veh.changes_lane(),
                        short,
                    });
                    start = d.t.len();
                }
                d.t.push(ds.rows.t[r]);
                d.y.push(ds.rows.y[r]);
                d.v.push(ds.rows.v[r]);
            }
            d.trajectories.push(Trajectory {
                lane_vehicle: li,
                vehicle_id: veh.vehicle_id,
                start,
                end: d.t.len(),
                changes_lane: veh.changes_lane(),
                short,
            });
            d.vehicles.push(LaneVehicle {
                vehicle: vi,
                vehicle_id: veh.vehicle_id,
                part: veh.part,
                changes_lane: veh.changes_lane(),
                short,
                samples: rows.len(),
                t_enter,
                t_exit,
                distance_m: distance,
                std_speed: std,
                mean_speed: mean,
                min_speed: vmin,
                y_at_min_speed: y_at_min,
                exit_speed: if exit_n > 0 {
                    exit_sum / exit_n as f64
                } else {
                    f64::NAN
                },
            });
            d.index.insert(vi, li);
            d.rows.push(rows);
        }
        d.followers = d.link_followers(ds);
        Ok(d)
    }

    /// Followers by the Preceding chain: vehicle B follows A when A is the most frequent
    /// (resolved) Preceding of B's rows on this lane; when several vehicles follow A, the one
    /// with the most rows behind A.
    fn link_followers(&self, ds: &Dataset) -> Vec<Option<usize>> {
        let mut best: Vec<Option<(usize, usize)>> = vec![None; self.vehicles.len()];
        for (b, rows) in self.rows.iter().enumerate() {
            let mut counts: HashMap<usize, usize> = HashMap::new();
            let mut last: Option<(u32, usize)> = None;
            for &r in rows {
                let id = ds.rows.preceding[r];
                if id == 0 {
                    continue;
                }
                let a = match last {
                    Some((lid, a)) if lid == id => Some(a),
                    _ => ds
                        .find_vehicle(self.location, self.period, id, f64::from(ds.rows.t[r]))
                        .and_then(|vi| self.index.get(&vi).copied()),
                };
                if let Some(a) = a {
                    last = Some((id, a));
                    if a != b {
                        *counts.entry(a).or_insert(0) += 1;
                    }
                }
            }
            if let Some((&a, &n)) = counts
                .iter()
                .max_by_key(|(a, n)| (**n, std::cmp::Reverse(**a)))
            {
                if best[a].is_none_or(|(_, m)| n > m) {
                    best[a] = Some((b, n));
                }
            }
        }
        best.into_iter().map(|x| x.map(|(b, _)| b)).collect()
    }

    /// The vehicle following lane vehicle `i` (index into [`LaneDiagram::vehicles`]).
    pub fn follower(&self, i: usize) -> Option<usize> {
        self.followers.get(i).copied().flatten()
    }

    /// The lane vehicle whose trajectory passes nearest to (t, y) on the diagram, among those
    /// present within 0.5 s of `t` (a click on the time–space diagram).
    pub fn vehicle_near(&self, t: f64, y: f64) -> Option<usize> {
        let mut best: Option<(f64, usize)> = None;
        for tr in &self.trajectories {
            let ts = &self.t[tr.start..tr.end];
            let k = ts.partition_point(|&x| f64::from(x) < t);
            for j in [k.saturating_sub(1), k] {
                if j < ts.len() && (f64::from(ts[j]) - t).abs() <= 0.5 {
                    let dy = (f64::from(self.y[tr.start + j]) - y).abs();
                    if best.is_none_or(|(d, _)| dy < d) {
                        best = Some((dy, tr.lane_vehicle));
                    }
                }
            }
        }
        best.map(|(_, i)| i)
    }

    /// A lane vehicle's (time s, speed m/s) samples on this lane, e.g. a measured leader speed
    /// to drive a simulation.
    pub fn speed_trace(&self, lane_vehicle: usize) -> (Vec<f32>, Vec<f32>) {
        let mut t = Vec::new();
        let mut v = Vec::new();
        for tr in self
            .trajectories
            .iter()
            .filter(|tr| tr.lane_vehicle == lane_vehicle)
        {
            t.extend_from_slice(&self.t[tr.start..tr.end]);
            v.extend_from_slice(&self.v[tr.start..tr.end]);
        }
        (t, v)
    }

    /// The lane vehicle of a dataset vehicle index.
    pub fn lane_vehicle_of(&self, vehicle: usize) -> Option<usize> {
        self.index.get(&vehicle).copied()
    }
}

/// One vehicle of a platoon chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlatoonCar {
    /// Index into [`LaneDiagram::vehicles`].
    pub lane_vehicle: usize,
    /// Vehicle_ID as in the file.
    pub vehicle_id: u32,
    /// 0 for the leader, 1 for its follower, …, over the whole chain.
    pub chain_position: usize,
    /// Car number (1 = leader) among the included cars; `None` when excluded.
    pub car: Option<usize>,
    /// Why it has no car number, if it has none.
    pub excluded: Option<Exclusion>,
    /// s.d. of its speed on the lane, m/s.
    pub std_speed: f64,
    /// Mean speed on the lane, m/s.
    pub mean_speed: f64,
}

/// A platoon and its std curve (Figure 3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Platoon {
    /// Index into [`Dataset::locations`].
    pub location: usize,
    /// Index into [`Dataset::periods`].
    pub period: usize,
    /// Lane_ID.
    pub lane: u8,
    /// The chain in order, excluded vehicles included.
    pub chain: Vec<PlatoonCar>,
    /// s.d. of speed of the included cars, car 1 first, m/s.
    pub std: Vec<f64>,
    /// The leader's s.d. of speed, m/s.
    pub leader_std: f64,
    /// Mean s.d. of the last third of the included cars minus `leader_std`, m/s.
    pub growth: f64,
    /// Car number at which the oscillation has formed (see the module doc), if any.
    pub formation_car: Option<usize>,
    /// Local_Y of that car's lowest speed, m.
    pub formation_y: Option<f64>,
    /// True when the oscillation forms inside the observed section.
    pub formation_inside: bool,
    /// The chain was cut before this chain position: a jam from downstream.
    pub downstream_jam_at: Option<usize>,
    /// `growth / (leader_std + 0.1)`; used to rank candidates.
    pub score: f64,
}

/// The platoon led by lane vehicle `leader` (index into [`LaneDiagram::vehicles`]).
pub fn platoon_from(
    diagram: &LaneDiagram,
    leader: usize,
    opts: &PlatoonOptions,
) -> Result<Platoon, PlatoonError> {
    let lv = diagram
        .vehicles
        .get(leader)
        .ok_or_else(|| PlatoonError(format!("no vehicle {leader} on lane {}", diagram.lane)))?;
    if let Some(e) = lv.exclusion() {
        return Err(PlatoonError(format!(
            "vehicle {} cannot lead a platoon: {}",
            lv.vehicle_id,
            match e {
                Exclusion::ChangesLane => "it changes lanes".to_string(),
                Exclusion::Short { time_s, distance_m } => {
                    format!("it is on the lane only {time_s:.1} s over {distance_m:.0} m")
                }
            }
        )));
    }
    let (y_lo, y_hi) = diagram.section;
    let length = y_hi - y_lo;
    let mut chain = Vec::new();
    let mut seen = vec![false; diagram.vehicles.len()];
    let mut cur = Some(leader);
    let mut car = 0;
    let mut downstream_jam_at = None;
    while let Some(i) = cur {
        if seen[i] || chain.len() >= opts.max_cars.max(1) {
            break;
        }
        seen[i] = true;
        let v = &diagram.vehicles[i];
        let excluded = v.exclusion();
        if excluded.is_none() && i != leader && v.exit_speed < opts.jam_speed_ratio * lv.mean_speed
        {
            downstream_jam_at = Some(chain.len());
            break;
        }
        let number = if excluded.is_none() {
            car += 1;
            Some(car)
        } else {
            None
        };
        chain.push(PlatoonCar {
            lane_vehicle: i,
            vehicle_id: v.vehicle_id,
            chain_position: chain.len(),
            car: number,
            excluded,
            std_speed: v.std_speed,
            mean_speed: v.mean_speed,
        });
        cur = diagram.follower(i);
    }
    let std: Vec<f64> = chain
        .iter()
        .filter(|c| c.car.is_some())
        .map(|c| c.std_speed)
        .collect();
    let leader_std = std[0];
    let tail = &std[std.len() - std.len().div_ceil(3)..];
    let growth = tail.iter().sum::<f64>() / tail.len() as f64 - leader_std;
    let formed = chain
        .iter()
        .find(|c| c.car.is_some() && c.std_speed > leader_std + opts.oscillation_std_mps);
    let formation_y = formed.map(|c| diagram.vehicles[c.lane_vehicle].y_at_min_speed);
    let formation_inside =
        formation_y.is_some_and(|y| y >= y_lo + 0.1 * length && y <= y_hi - 0.1 * length);
    Ok(Platoon {
        location: diagram.location,
        period: diagram.period,
        lane: diagram.lane,
        std,
        leader_std,
        growth,
        formation_car: formed.and_then(|c| c.car),
        formation_y,
        formation_inside,
        downstream_jam_at,
        score: growth / (leader_std + 0.1),
        chain,
    })
}

/// Ranked, non-overlapping candidate platoons of the lane (see the module doc).
pub fn propose_platoons(diagram: &LaneDiagram, opts: &PlatoonOptions) -> Vec<Platoon> {
    let mut all: Vec<Platoon> = (0..diagram.vehicles.len())
        .filter(|&i| diagram.vehicles[i].exclusion().is_none())
        .filter_map(|i| platoon_from(diagram, i, opts).ok())
        .filter(|p| p.std.len() >= opts.min_cars && p.formation_inside && p.growth > 0.0)
        .collect();
    all.sort_by(|a, b| {
        b.score
            .total_cmp(&a.score)
            .then(b.std.len().cmp(&a.std.len()))
    });
    let mut used = vec![false; diagram.vehicles.len()];
    let mut out = Vec::new();
    for p in all {
        if out.len() >= opts.max_candidates {
            break;
        }
        if p.chain.iter().any(|c| used[c.lane_vehicle]) {
            continue;
        }
        for c in &p.chain {
            used[c.lane_vehicle] = true;
        }
        out.push(p);
    }
    out
}
