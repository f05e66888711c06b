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
//! [`super::penalty::FAILED_RUN_PENALTY`]).

use super::penalty::penalised;
use crate::budget::{Limit, Limits};
use crate::models::with_model;
use crate::models::{CarFollowing, EngineRng, LeaderCommand, ModelSpec, ParamError, PlatoonState};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::platoon_record::{check_record, window_data, WindowData};
pub use super::platoon_record::{
    guess_time_column, parse_platoon_record, parse_window, PlatoonFileForm, PlatoonFileOptions,
    PlatoonRecord,
};

/// What the trajectory objective minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryMetric {
    /// RMSE of the gap (bumper to bumper), m.
    #[default]
    GapRmse,
    /// RMSPE of the gap.
    GapRmspe,
    /// RMSE of the speed, m/s.
    SpeedRmse,
    /// Theil's inequality coefficient U of the gap.
    TheilU,
}

impl TrajectoryMetric {
    /// The metric's name as the CLI's `--objective` spells it.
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
    /// Behind the measured car ahead.
    #[default]
    Open,
    /// Behind the simulated car ahead.
    Closed,
}

/// Whether all followers share one parameter set or each gets its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Sets {
    /// One set for every follower, fitted to their pooled errors (the default).
    #[default]
    Shared,
    /// One search per follower, each with the whole `budget`, first follower first: follower
    /// k is scored alone, behind the measured car ahead (open loop) or behind follower k − 1
    /// simulated with the set already fitted for it (closed loop).
    PerFollower,
}

impl Sets {
    /// The name as the CLI's `--sets` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Sets::Shared => "shared",
            Sets::PerFollower => "per-follower",
        }
    }
}

/// The trajectory objective. JSON: `{"kind":"trajectory","record":{..},"metric":"gap-rmse",
/// "fit_window":[A,B],"check_window":[A,B],"loop":"open","sets":"shared","seeds":10,"seed":1}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryObjective {
    /// The measured platoon.
    pub record: PlatoonRecord,
    /// The error minimised.
    #[serde(default)]
    pub metric: TrajectoryMetric,
    /// Fit window [start, end], s (default: the whole record).
    #[serde(default)]
    pub fit_window: Option<(f64, f64)>,
    /// Held-out window the best set is checked on (default: none).
    #[serde(default)]
    pub check_window: Option<(f64, f64)>,
    /// Open or closed loop.
    #[serde(default, rename = "loop")]
    pub loop_mode: Loop,
    /// One set shared by the followers (default) or one per follower.
    #[serde(default)]
    pub sets: Sets,
    /// Seeds per candidate for stochastic models (deterministic ones run once).
    #[serde(default = "ten")]
    pub seeds: usize,
    /// The first seed.
    #[serde(default = "one")]
    pub seed: u64,
}

impl TrajectoryObjective {
    /// The defaults of the optional fields (metric, loop, sets, seeds) on an empty record:
    /// what a form starts from.
    pub fn default_for_choices() -> Self {
        TrajectoryObjective {
            record: PlatoonRecord {
                time: Vec::new(),
                speeds: Vec::new(),
                gaps: Vec::new(),
                columns: Vec::new(),
                source: None,
            },
            metric: TrajectoryMetric::default(),
            fit_window: None,
            check_window: None,
            loop_mode: Loop::default(),
            sets: Sets::default(),
            seeds: ten(),
            seed: one(),
        }
    }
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
    /// RMSPE of the gap.
    pub gap_rmspe: f64,
    /// Theil's U of the gap.
    pub theil_u: f64,
    /// Simulated samples per seed (followers × steps).
    pub samples: usize,
    /// Seeds with a negative simulated gap.
    pub collided_seeds: usize,
}

impl TrajectoryErrors {
    /// The value of measure `m`.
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
        penalised(self.get(m), self.collided_seeds)
    }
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

/// One follower's simulated speed, distance travelled and gap at every step of a window.
#[derive(Default)]
struct Trace {
    v: Vec<f64>,
    d: Vec<f64>,
    gap: Vec<f64>,
}

/// Simulates follower `f` (1-based, car f + 1) over the window with one seed (see the module
/// doc), behind the measured car ahead or, given `ahead`, the simulated one; adds its errors to
/// `sums` and, when `keep`, records its trace.
#[allow(clippy::too_many_arguments)]
fn simulate_follower<M: CarFollowing>(
    model: &M,
    w: &WindowData,
    f: usize,
    ahead: Option<&Trace>,
    seed: u64,
    sums: &mut Sums,
    keep: bool,
) -> Trace {
    let (dt, steps) = (w.dt, w.steps());
    let u = model.length_unit();
    let len = model.vehicle_length();
    let mut rng = EngineRng::seed_from_u64(seed ^ (f as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let (va, gm, dm) = (&w.v[f - 1], &w.gap[f - 1], &w.dist[f]);
    let mut p = PlatoonState::<M::Drivers>::at_rest(2, 1.0);
    let mut v_sim = w.v[f][0];
    p.v[1] = v_sim / u;
    p.v[0] = va[0] / u;
    p.x[0] = gm[0] / u + len;
    p.x[1] = 0.0;
    model.init(&mut p, &mut rng);
    let mut d_sim = 0.0;
    let cap = if keep { steps } else { 0 };
    let mut tr = Trace {
        v: Vec::with_capacity(cap),
        d: Vec::with_capacity(cap),
        gap: Vec::with_capacity(cap),
    };
    if keep {
        tr.v.push(v_sim);
        tr.d.push(0.0);
        tr.gap.push(gm[0]);
    }
    let off = |j: usize| match ahead {
        Some(a) => a.d[j] - w.dist[f - 1][j],
        None => 0.0,
    };
    let speed_ahead = |j: usize| match ahead {
        Some(a) => a.v[j],
        None => va[j],
    };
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
        let g_sim = gm[j + 1] + (dm[j + 1] - d_sim) + off(j + 1);
        if keep {
            tr.v.push(v_sim);
            tr.d.push(d_sim);
            tr.gap.push(g_sim);
        }
        let e = g_sim - gm[j + 1];
        sums.gap_e2 += e * e;
        sums.gap_meas2 += gm[j + 1] * gm[j + 1];
        sums.gap_sim2 += g_sim * g_sim;
        let ev = v_sim - w.v[f][j + 1];
        sums.speed_e2 += ev * ev;
        sums.n += 1;
        sums.collided |= g_sim < 0.0 || !v_sim.is_finite();
    }
    tr
}

/// Which followers one evaluation simulates and scores: `specs[i]` drives follower
/// `first + i`; the errors of followers `scored_from..` are summed.
#[derive(Clone, Copy)]
struct Chain<'a> {
    specs: &'a [&'a ModelSpec],
    first: usize,
    scored_from: usize,
}

/// Simulates a chain of followers with one seed: their pooled sums and, when `keep_gaps`, the
/// simulated gap of each scored follower.
fn simulate(
    chain: Chain,
    w: &WindowData,
    closed: bool,
    seed: u64,
    keep_gaps: bool,
) -> (Sums, Vec<Vec<f64>>) {
    let mut sums = Sums::default();
    let mut ahead: Option<Trace> = None;
    let mut gaps = Vec::new();
    for (i, spec) in chain.specs.iter().enumerate() {
        let f = chain.first + i;
        let scored = f >= chain.scored_from;
        let mut scratch = Sums::default();
        let s = if scored { &mut sums } else { &mut scratch };
        let behind = if closed && f > 1 {
            ahead.as_ref()
        } else {
            None
        };
        let keep = closed || keep_gaps;
        let mut tr = with_model!(*spec, m => simulate_follower(&m, w, f, behind, seed, s, keep));
        if keep_gaps && scored {
            gaps.push(std::mem::take(&mut tr.gap));
        }
        if closed {
            ahead = Some(tr);
        }
    }
    (sums, gaps)
}

/// Per-follower calibration: the follower one search fits (1-based: 1 is car 2, behind the
/// leader) and, in closed loop, the free parameters' values already fitted for every follower
/// ahead of it, first follower first. JSON: `{"follower":2,"ahead":[[1.2,1.8,2.5,1.1]]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowerStage {
    /// The follower searched (1 = the first).
    pub follower: usize,
    /// Closed loop: the fitted free values of each follower ahead.
    #[serde(default)]
    pub ahead: Vec<Vec<f64>>,
}

/// A checked trajectory objective: windows resampled at the model's step.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrajectoryProblem {
    pub objective: TrajectoryObjective,
    pub fit: WindowData,
    pub check: Option<WindowData>,
    /// Per-follower: the follower scored and the models of the followers ahead (closed loop).
    pub stage: Option<(usize, Vec<ModelSpec>)>,
}

impl TrajectoryProblem {
    pub fn new(o: &TrajectoryObjective, spec: &ModelSpec) -> Result<Self, ParamError> {
        check_record(&o.record)?;
        if o.seeds == 0 {
            return Err(ParamError::new("seeds", "at least one seed is needed"));
        }
        Limits::current().check_count(Limit::Seeds, "seeds", o.seeds as u128)?;
        crate::sim::checked_seeds(o.seed, o.seeds as u64)?;
        if o.sets == Sets::PerFollower && o.record.gaps.len() < 2 {
            return Err(ParamError::new(
                "sets",
                "per-follower needs at least two followers; this record has one (use shared)",
            ));
        }
        let dt = spec.dt();
        let fit = window_data(&o.record, o.fit_window, "fit_window", dt)?;
        let check = o
            .check_window
            .map(|w| window_data(&o.record, Some(w), "check_window", dt))
            .transpose()?;
        if let Some((a, b)) = o.check_window {
            let (t0, t1) = (o.record.time[0], o.record.time[o.record.time.len() - 1]);
            let (fa, fb) = o.fit_window.unwrap_or((t0, t1));
            if a < fb && fa < b {
                let show = crate::budget::readable_number;
                return Err(ParamError::new(
                    "check_window",
                    format!(
                        "{}:{} s overlaps the fit window {}:{} s{}: a held-out check shares no sample with the fit",
                        show(a),
                        show(b),
                        show(fa),
                        show(fb),
                        if o.fit_window.is_none() { " (the whole record, as none was given)" } else { "" }
                    ),
                ));
            }
        }
        Ok(TrajectoryProblem {
            fit,
            check,
            objective: o.clone(),
            stage: None,
        })
    }

    /// Number of followers in the record.
    pub fn followers(&self) -> usize {
        self.objective.record.gaps.len()
    }

    /// Followers simulated per evaluation (at most).
    pub fn simulated_per_evaluation(&self) -> usize {
        match (self.objective.sets, self.objective.loop_mode) {
            (Sets::PerFollower, Loop::Open) => 1,
            _ => self.followers(),
        }
    }

    /// The measures of `spec` on one window: every follower with `spec` (shared), or the
    /// stage's follower alone (per-follower).
    pub fn errors(&self, spec: &ModelSpec, w: &WindowData) -> TrajectoryErrors {
        self.with_chain(spec, |chain| self.chain_errors(chain, w))
    }

    /// The measures of the whole platoon, follower k driven by `specs[k − 1]`.
    pub fn errors_each(&self, specs: &[ModelSpec], w: &WindowData) -> TrajectoryErrors {
        let refs: Vec<&ModelSpec> = specs.iter().collect();
        self.chain_errors(
            Chain {
                specs: &refs,
                first: 1,
                scored_from: 1,
            },
            w,
        )
    }

    /// The simulated gap of every follower, follower k driven by `specs[k − 1]`.
    pub fn gaps_each(&self, specs: &[ModelSpec], w: &WindowData) -> Vec<Vec<f64>> {
        let refs: Vec<&ModelSpec> = specs.iter().collect();
        let chain = Chain {
            specs: &refs,
            first: 1,
            scored_from: 1,
        };
        let closed = self.objective.loop_mode == Loop::Closed;
        simulate(chain, w, closed, self.objective.seed, true).1
    }

    fn with_chain<T>(&self, spec: &ModelSpec, f: impl FnOnce(Chain) -> T) -> T {
        let closed = self.objective.loop_mode == Loop::Closed;
        match &self.stage {
            None => {
                let specs = vec![spec; self.followers()];
                f(Chain {
                    specs: &specs,
                    first: 1,
                    scored_from: 1,
                })
            }
            Some((k, ahead)) if closed => {
                let specs: Vec<&ModelSpec> = ahead.iter().chain([spec]).collect();
                f(Chain {
                    specs: &specs,
                    first: 1,
                    scored_from: *k,
                })
            }
            Some((k, _)) => f(Chain {
                specs: &[spec],
                first: *k,
                scored_from: *k,
            }),
        }
    }

    fn chain_errors(&self, chain: Chain, w: &WindowData) -> TrajectoryErrors {
        let o = &self.objective;
        let stochastic = chain.specs.first().is_some_and(|s| s.is_stochastic());
        let k = if stochastic { o.seeds } else { 1 };
        let closed = o.loop_mode == Loop::Closed;
        let mut acc = [0.0; 4];
        let (mut samples, mut collided) = (0, 0);
        for s in 0..k as u64 {
            let (sums, _) = simulate(chain, w, closed, o.seed.wrapping_add(s), false);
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

/// Largest number of samples per series a [`GapSeries`] keeps (every n-th step beyond it).
pub const GAP_SERIES_POINTS: usize = 2000;

/// Measured and simulated gaps over one window, for the gap chart: sample j at
/// `start + j·dt` s; `measured[i]`, `simulated[i]` of the follower `GapSeries::cars[i]`, m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GapWindow {
    /// Time of the first sample, s.
    pub start: f64,
    /// Sampling interval, s.
    pub dt: f64,
    /// Measured gaps (bumper to bumper) per follower, m.
    pub measured: Vec<Vec<f64>>,
    /// Simulated gaps per follower, m.
    pub simulated: Vec<Vec<f64>>,
}

/// The best set's simulated gaps against the measured ones on the fit and check windows
/// (first seed; each window simulated from its own start, as it is scored).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GapSeries {
    /// Car numbers of the followers shown (2 = the first follower).
    pub cars: Vec<usize>,
    /// The fit window.
    pub fit: GapWindow,
    /// The check window, if any.
    pub check: Option<GapWindow>,
}

impl TrajectoryProblem {
    /// The gaps of followers 1..=specs.len(), follower k driven by `specs[k − 1]`, on `w`,
    /// thinned to at most [`GAP_SERIES_POINTS`] samples.
    pub fn gap_window(&self, specs: &[ModelSpec], w: &WindowData) -> GapWindow {
        let stride = w.steps().div_ceil(GAP_SERIES_POINTS).max(1);
        let thin = |s: &[f64]| s.iter().step_by(stride).copied().collect::<Vec<f64>>();
        GapWindow {
            start: w.start,
            dt: w.dt * stride as f64,
            measured: w.gap[..specs.len()].iter().map(|g| thin(g)).collect(),
            simulated: self.gaps_each(specs, w).iter().map(|g| thin(g)).collect(),
        }
    }
}
