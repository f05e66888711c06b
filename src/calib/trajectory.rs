//! Trajectory calibration, the standard of car-following calibration: a measured platoon (time,
//! one speed per car leader first, each follower's bumper-to-bumper gap to the car ahead), the
//! leader replayed, each follower simulated and its gap compared with the measured one.
//!
//! Each follower starts at the beginning of the window from its measured speed and gap. *Open
//! loop* (default): it follows the **measured** car ahead; *closed loop*: the simulated one (the
//! first follower always follows the measured leader). The simulated gap is
//!
//! g_sim(t) = g_meas(t) + (D_meas(t) − D_sim(t)) − (D_meas,ahead(t) − D_sim,ahead(t)),
//!
//! D the distance travelled since the window's start, both integrated from speeds by the same
//! trapezoid rule (the ahead term is 0 in open loop, where the car ahead is the measured one),
//! so the measured gap anchors the error and integration errors do not drift into it. The
//! follower's model sees exactly this gap at every step: its own step ([`CarFollowing::step`]
//! through [`with_model!`]) runs on a two-car platoon whose front car is put at that gap with
//! the ahead speed before each step.
//!
//! Measures over every simulated sample of every follower (pooled): `gap-rmse`
//! √(mean (g_sim − g_meas)²); `gap-rmspe` √(Σ(g_sim − g_meas)² / Σ g_meas²) (the sum form of
//! Punzo & Montanino, which stays finite at standstill gaps); `speed-rmse`; `theil-u` on gap,
//! √mean(e²) / (√mean(g_sim²) + √mean(g_meas²)). Stochastic models: the mean of each measure over
//! K seeds. A step at which a simulated gap turns negative is a collision (see
//! [`super::objective::FAILED_RUN_PENALTY`]).

use super::objective::FAILED_RUN_PENALTY;
use crate::budget::{Limit, Limits};
use crate::models::{CarFollowing, EngineRng, LeaderCommand, ModelSpec, ParamError, PlatoonState};
use crate::ngsim::{read_columns, SpeedColumns, SpeedUnit};
use crate::with_model;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// A measured platoon in SI units. Index 0 of `speeds` is the leader; `gaps[k]` is the gap of
/// follower k + 1 (car k + 2) to the car ahead. NaN marks a missing value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatoonRecord {
    /// Sample times, s (not decreasing).
    pub time: Vec<f64>,
    /// `speeds[car][sample]`, m/s.
    pub speeds: Vec<Vec<f64>>,
    /// `gaps[follower][sample]`, m, bumper to bumper.
    pub gaps: Vec<Vec<f64>>,
    /// Column names, speed columns then gap (or position) columns, for messages.
    #[serde(default)]
    pub columns: Vec<String>,
}

/// How to read a platoon file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatoonFileOptions {
    pub file_name: String,
    pub time_column: String,
    /// One speed column per car, leader first.
    pub speed_columns: SpeedColumns,
    /// One gap column per follower (m, bumper to bumper), in platoon order.
    pub gap_columns: Option<SpeedColumns>,
    /// One position column per car (m): without gap columns, follower k's gap is the position
    /// of the car ahead minus its own (record the car ahead's rear bumper and one's own front
    /// bumper, as the OpenACC pair files do with `leader_length` 0).
    pub position_columns: Option<SpeedColumns>,
    /// Unit of the speed columns (gaps and positions are in metres).
    pub unit: SpeedUnit,
}

/// Reads a platoon file into a [`PlatoonRecord`]. Errors say `file:line:column: what`.
pub fn parse_platoon_record(
    bytes: &[u8],
    opts: &PlatoonFileOptions,
) -> Result<PlatoonRecord, ParamError> {
    let err = |m: String| ParamError::new("platoon", m);
    let (role, cols) = match (&opts.gap_columns, &opts.position_columns) {
        (Some(g), _) => ("gap", g),
        (None, Some(p)) => ("position", p),
        (None, None) => {
            return Err(err(format!(
                "{}: a trajectory objective needs gap columns (--gap-cols) or position columns (--position-cols)",
                opts.file_name
            )))
        }
    };
    let t = read_columns(
        bytes,
        &opts.file_name,
        &opts.time_column,
        &[("speed", &opts.speed_columns), (role, cols)],
    )
    .map_err(|p| err(p.message))?;
    let (speed_cols, other) = (&t.groups[0], &t.groups[1]);
    let cars = speed_cols.len();
    if cars < 2 {
        return Err(err(format!(
            "{}: {} speed column ({}); a platoon needs the leader's and at least one follower's",
            opts.file_name, cars, speed_cols[0].name
        )));
    }
    let want = if role == "gap" { cars - 1 } else { cars };
    if other.len() != want {
        return Err(err(format!(
            "{}: {} {role} columns ({}) for {cars} speed columns; {want} are needed (one per {})",
            opts.file_name,
            other.len(),
            other
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            if role == "gap" { "follower" } else { "car" }
        )));
    }
    let k = opts.unit.to_mps();
    let speeds: Vec<Vec<f64>> = speed_cols
        .iter()
        .map(|c| c.values.iter().map(|v| v * k).collect())
        .collect();
    let gaps: Vec<Vec<f64>> = if role == "gap" {
        other.iter().map(|c| c.values.clone()).collect()
    } else {
        (1..cars)
            .map(|f| {
                other[f - 1]
                    .values
                    .iter()
                    .zip(&other[f].values)
                    .map(|(a, b)| a - b)
                    .collect()
            })
            .collect()
    };
    Ok(PlatoonRecord {
        time: t.time,
        speeds,
        gaps,
        columns: speed_cols
            .iter()
            .chain(other.iter())
            .map(|c| c.name.clone())
            .collect(),
    })
}

/// What the trajectory objective minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryMetric {
    #[default]
    GapRmse,
    GapRmspe,
    SpeedRmse,
    TheilU,
}

impl TrajectoryMetric {
    pub fn name(self) -> &'static str {
        match self {
            TrajectoryMetric::GapRmse => "gap-rmse",
            TrajectoryMetric::GapRmspe => "gap-rmspe",
            TrajectoryMetric::SpeedRmse => "speed-rmse",
            TrajectoryMetric::TheilU => "theil-u",
        }
    }
}

/// Whether each follower follows the measured (open) or the simulated (closed) car ahead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Loop {
    #[default]
    Open,
    Closed,
}

/// The trajectory objective. JSON: `{"kind":"trajectory","record":{..},"metric":"gap-rmse",
/// "fit_window":[A,B],"check_window":[A,B],"loop":"open","seeds":10,"seed":1}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryObjective {
    pub record: PlatoonRecord,
    #[serde(default)]
    pub metric: TrajectoryMetric,
    /// Fit window [start, end], s (default: the whole record).
    #[serde(default)]
    pub fit_window: Option<(f64, f64)>,
    /// Held-out window the best set is checked on (default: none).
    #[serde(default)]
    pub check_window: Option<(f64, f64)>,
    #[serde(default, rename = "loop")]
    pub loop_mode: Loop,
    /// Seeds per candidate for stochastic models (deterministic ones run once).
    #[serde(default = "ten")]
    pub seeds: usize,
    #[serde(default = "one")]
    pub seed: u64,
}

fn ten() -> usize {
    10
}
fn one() -> u64 {
    1
}

/// The four measures on one window (means over seeds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryErrors {
    /// m.
    pub gap_rmse: f64,
    /// m/s.
    pub speed_rmse: f64,
    pub gap_rmspe: f64,
    pub theil_u: f64,
    /// Simulated samples per seed (followers × steps).
    pub samples: usize,
    /// Seeds with a negative simulated gap.
    pub collided_seeds: usize,
}

impl TrajectoryErrors {
    pub fn get(&self, m: TrajectoryMetric) -> f64 {
        match m {
            TrajectoryMetric::GapRmse => self.gap_rmse,
            TrajectoryMetric::GapRmspe => self.gap_rmspe,
            TrajectoryMetric::SpeedRmse => self.speed_rmse,
            TrajectoryMetric::TheilU => self.theil_u,
        }
    }

    /// The minimised value: the metric plus the collision penalty.
    pub fn value(&self, m: TrajectoryMetric) -> f64 {
        let raw = self.get(m);
        let raw = if raw.is_finite() {
            raw.min(FAILED_RUN_PENALTY)
        } else {
            FAILED_RUN_PENALTY
        };
        raw + FAILED_RUN_PENALTY * self.collided_seeds as f64
    }
}

/// The record resampled at the model's step times over one window.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WindowData {
    pub dt: f64,
    /// `v[car][j]` at t = start + j·dt, m/s.
    pub v: Vec<Vec<f64>>,
    /// `gap[follower][j]`, m.
    pub gap: Vec<Vec<f64>>,
    /// Distance travelled since the start, trapezoid rule, `dist[car][j]`, m.
    pub dist: Vec<Vec<f64>>,
}

impl WindowData {
    fn steps(&self) -> usize {
        self.v[0].len()
    }
}

/// Linear interpolation of `y` (sampled at `t`) at `at`, from index hint `i`.
fn interp(t: &[f64], y: &[f64], at: f64, i: &mut usize) -> f64 {
    while *i + 1 < t.len() && t[*i + 1] <= at {
        *i += 1;
    }
    if *i + 1 >= t.len() || t[*i + 1] == t[*i] {
        return y[*i];
    }
    let f = (at - t[*i]) / (t[*i + 1] - t[*i]);
    y[*i] * (1.0 - f) + y[*i + 1] * f
}

/// Checks a window against the record and resamples it at steps of `dt`.
pub(crate) fn window_data(
    rec: &PlatoonRecord,
    window: Option<(f64, f64)>,
    what: &str,
    dt: f64,
) -> Result<WindowData, ParamError> {
    let (t0, t1) = (rec.time[0], rec.time[rec.time.len() - 1]);
    let (a, b) = window.unwrap_or((t0, t1));
    if !(a.is_finite() && b.is_finite() && a >= t0 && b <= t1 && a < b) {
        return Err(ParamError::new(
            what,
            format!("{a}:{b} s must lie inside the record {t0}:{t1} s with start before end"),
        ));
    }
    let steps = ((b - a) / dt + 1e-9).floor() as usize + 1;
    if steps < 3 {
        return Err(ParamError::new(
            what,
            format!("{a}:{b} s is shorter than two model steps of {dt} s"),
        ));
    }
    // Every sample inside the window (and the ones bracketing it) must be there.
    let lo = rec.time.partition_point(|&t| t < a).saturating_sub(1);
    let hi = (rec.time.partition_point(|&t| t <= b) + 1).min(rec.time.len());
    let series = rec.speeds.iter().chain(&rec.gaps);
    for (c, s) in series.enumerate() {
        if let Some(j) = (lo..hi).find(|&j| !s[j].is_finite()) {
            let name = rec.columns.get(c).cloned().unwrap_or_else(|| {
                if c < rec.speeds.len() {
                    format!("speed of car {}", c + 1)
                } else {
                    format!("gap of car {}", c - rec.speeds.len() + 2)
                }
            });
            return Err(ParamError::new(
                what,
                format!(
                    "column '{name}' has no value at t = {} s (sample {}), inside the window {a}:{b} s",
                    rec.time[j],
                    j + 1
                ),
            ));
        }
    }
    let resample = |y: &[f64]| {
        let mut i = lo;
        (0..steps)
            .map(|j| interp(&rec.time, y, a + j as f64 * dt, &mut i))
            .collect::<Vec<f64>>()
    };
    let v: Vec<Vec<f64>> = rec.speeds.iter().map(|s| resample(s)).collect();
    let gap = rec.gaps.iter().map(|g| resample(g)).collect();
    let dist = v
        .iter()
        .map(|s| {
            let mut d = vec![0.0; steps];
            for j in 1..steps {
                d[j] = d[j - 1] + 0.5 * (s[j - 1] + s[j]) * dt;
            }
            d
        })
        .collect();
    Ok(WindowData { dt, v, gap, dist })
}

/// Checks the record's shape: at least two cars, one gap series per follower, equal lengths.
pub(crate) fn check_record(rec: &PlatoonRecord) -> Result<(), ParamError> {
    let n = rec.time.len();
    let bad = |m: String| Err(ParamError::new("record", m));
    if rec.speeds.len() < 2 {
        return bad(format!(
            "{} speed series; the leader's and at least one follower's are needed",
            rec.speeds.len()
        ));
    }
    if rec.gaps.len() != rec.speeds.len() - 1 {
        return bad(format!(
            "{} gap series for {} cars; one per follower ({}) is needed",
            rec.gaps.len(),
            rec.speeds.len(),
            rec.speeds.len() - 1
        ));
    }
    if n < 3 {
        return bad(format!("{n} samples; at least 3 are needed"));
    }
    if let Some(i) = rec
        .time
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]).is_none_or(|o| o.is_lt()))
    {
        return bad(format!(
            "time at sample {} goes backwards or is not a number",
            i + 2
        ));
    }
    if let Some(c) = rec
        .speeds
        .iter()
        .chain(&rec.gaps)
        .position(|s| s.len() != n)
    {
        return bad(format!(
            "series {} does not have {n} samples like the time column",
            c + 1
        ));
    }
    Ok(())
}

/// Squared-error sums of one simulation.
#[derive(Default, Clone, Copy)]
struct Sums {
    gap_e2: f64,
    speed_e2: f64,
    gap_meas2: f64,
    gap_sim2: f64,
    n: usize,
    collided: bool,
}

/// Simulates every follower over the window (see the module doc) with `model` and one seed.
fn simulate<M: CarFollowing>(model: &M, w: &WindowData, closed: bool, seed: u64) -> Sums {
    let (dt, steps) = (w.dt, w.steps());
    let u = model.length_unit();
    let len = model.vehicle_length();
    let mut sums = Sums::default();
    // The simulated speed and distance of the car ahead (closed loop).
    let mut ahead_v: Vec<f64> = Vec::new();
    let mut ahead_d: Vec<f64> = Vec::new();
    for f in 1..w.v.len() {
        let mut rng =
            EngineRng::seed_from_u64(seed ^ (f as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let follow_sim = closed && f > 1;
        let (va, gm, dm) = (&w.v[f - 1], &w.gap[f - 1], &w.dist[f]);
        let mut p = PlatoonState::at_rest(2, 1.0);
        let mut v_sim = w.v[f][0];
        p.v[1] = v_sim / u;
        p.v[0] = va[0] / u;
        p.x[0] = gm[0] / u + len;
        p.x[1] = 0.0;
        model.init(&mut p, &mut rng);
        let mut d_sim = 0.0;
        let mut my_v = Vec::with_capacity(if closed { steps } else { 0 });
        let mut my_d = Vec::with_capacity(if closed { steps } else { 0 });
        if closed {
            my_v.push(v_sim);
            my_d.push(0.0);
        }
        let off = |j: usize| {
            if follow_sim {
                ahead_d[j] - w.dist[f - 1][j]
            } else {
                0.0
            }
        };
        let speed_ahead = |j: usize| if follow_sim { ahead_v[j] } else { va[j] };
        for j in 0..steps - 1 {
            let gap = gm[j] + (dm[j] - d_sim) + off(j);
            p.x[1] = 0.0;
            p.x[0] = gap / u + len;
            p.v[0] = speed_ahead(j) / u;
            p.v[1] = v_sim / u;
            let cmd = LeaderCommand {
                target: speed_ahead(j + 1) / u,
                exact: true,
            };
            model.step(&mut p, cmd, &mut rng);
            let v_new = p.v[1] * u;
            d_sim += 0.5 * (v_sim + v_new) * dt;
            v_sim = v_new;
            if closed {
                my_v.push(v_sim);
                my_d.push(d_sim);
            }
            let g_sim = gm[j + 1] + (dm[j + 1] - d_sim) + off(j + 1);
            let e = g_sim - gm[j + 1];
            sums.gap_e2 += e * e;
            sums.gap_meas2 += gm[j + 1] * gm[j + 1];
            sums.gap_sim2 += g_sim * g_sim;
            let ev = v_sim - w.v[f][j + 1];
            sums.speed_e2 += ev * ev;
            sums.n += 1;
            sums.collided |= g_sim < 0.0 || !v_sim.is_finite();
        }
        if closed {
            ahead_v = my_v;
            ahead_d = my_d;
        }
    }
    sums
}

/// A checked trajectory objective: windows resampled at the model's step.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrajectoryProblem {
    pub objective: TrajectoryObjective,
    pub fit: WindowData,
    pub check: Option<WindowData>,
}

impl TrajectoryProblem {
    pub fn new(o: &TrajectoryObjective, spec: &ModelSpec) -> Result<Self, ParamError> {
        check_record(&o.record)?;
        if o.seeds == 0 {
            return Err(ParamError::new("seeds", "at least one seed is needed"));
        }
        Limits::current().check_count(Limit::Seeds, "seeds", o.seeds as u128)?;
        let dt = spec.dt();
        Ok(TrajectoryProblem {
            fit: window_data(&o.record, o.fit_window, "fit_window", dt)?,
            check: o
                .check_window
                .map(|w| window_data(&o.record, Some(w), "check_window", dt))
                .transpose()?,
            objective: o.clone(),
        })
    }

    /// The measures of `spec` on one window.
    pub fn errors(&self, spec: &ModelSpec, w: &WindowData) -> TrajectoryErrors {
        let o = &self.objective;
        let k = if spec.is_stochastic() { o.seeds } else { 1 };
        let closed = o.loop_mode == Loop::Closed;
        let mut acc = [0.0; 4];
        let (mut samples, mut collided) = (0, 0);
        for s in 0..k as u64 {
            let sums = with_model!(spec, m => simulate(&m, w, closed, o.seed.wrapping_add(s)));
            let n = sums.n.max(1) as f64;
            let rmse = (sums.gap_e2 / n).sqrt();
            acc[0] += rmse;
            acc[1] += (sums.speed_e2 / n).sqrt();
            acc[2] += (sums.gap_e2 / sums.gap_meas2).sqrt();
            acc[3] += rmse / ((sums.gap_sim2 / n).sqrt() + (sums.gap_meas2 / n).sqrt());
            samples = sums.n;
            collided += usize::from(sums.collided);
        }
        let k = k as f64;
        TrajectoryErrors {
            gap_rmse: acc[0] / k,
            speed_rmse: acc[1] / k,
            gap_rmspe: acc[2] / k,
            theil_u: acc[3] / k,
            samples,
            collided_seeds: collided,
        }
    }
}
