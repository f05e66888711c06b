//! One platoon run: the integrator loop and the recorder.
//!
//! A run is a pure function of (model spec, scenario, seed). The drivers' random numbers come
//! from one `Xoshiro256PlusPlus` stream per run, `seed_from_u64(seed)`, consumed car by car from
//! the back of the platoon to the front in every step (see each model's `step`); the leader's
//! noise has a second stream (see `LeaderDriver`).

use super::isa::{self, Instructions, Kernel};
use super::scenario::{LeaderDriver, Scenario, Start};
use crate::models::math::{max_to, min_to};
use crate::models::with_model;
use crate::models::{
    try_filled, try_with_capacity, CarFollowing, EngineRng, ModelSpec, ParamError, PlatoonState,
};
use rand::SeedableRng;
use serde::Serialize;

/// A collision: a follower's spacing fell below the vehicle length (negative gap).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Collision {
    /// Time of the step after which the overlap was seen, s.
    pub time: f64,
    /// The follower (1-based car number; its leader is `car − 1`).
    pub car: usize,
    /// Gap at that moment, m (negative).
    pub gap: f64,
}

/// A non-finite position or speed: reported, and the run stopped there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NonFinite {
    /// Time of the first non-finite value, s.
    pub time: f64,
    /// 1-based car number.
    pub car: usize,
}

/// Decimated trajectories in SI units. `x`, `v`, `spacing` are row-major:
/// index `[sample * cars + car]`, car 0 being the leader (car 1), whose spacing is NaN (none).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Trajectories {
    /// Sampling interval, s.
    pub interval: f64,
    /// Number of cars (the row length of `x`, `v`, `spacing`).
    pub cars: usize,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Front-bumper positions, m.
    pub x: Vec<f64>,
    /// Speeds, m/s.
    pub v: Vec<f64>,
    /// Front-to-front spacing to the car ahead, m.
    pub spacing: Vec<f64>,
}

impl Trajectories {
    /// Number of samples (the length of `t`).
    pub fn samples(&self) -> usize {
        self.t.len()
    }
}

/// Every-step record of one car (Figure 8: speed–spacing plane and speed series).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trace {
    /// 1-based car number.
    pub car: usize,
    /// Sample times, s (every model step).
    pub t: Vec<f64>,
    /// Speed of this car, m/s.
    pub v: Vec<f64>,
    /// Speed of the car ahead, m/s (NaN for the leader).
    pub v_ahead: Vec<f64>,
    /// Spacing to the car ahead, m (NaN for the leader).
    pub spacing: Vec<f64>,
    /// Index of the first sample inside the run's window (the samples before it are the
    /// start-up): Figure 8 c/d draw the speed–spacing states from here on.
    pub window_start: usize,
}

/// How far outside the window (s) a sample time may fall and still count as inside: a step
/// time accumulated in floating point lands within this of the window's edges.
const WINDOW_EPS: f64 = 1e-9;

/// What a run reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// Model id.
    pub model: &'static str,
    /// Seed of the run's random generator.
    pub seed: u64,
    /// Model time step, s.
    pub dt: f64,
    /// Model steps run.
    pub steps: usize,
    /// Number of cars, leader included.
    pub cars: usize,
    /// The time window [start, end] the std of speed is measured over, s.
    pub window: (f64, f64),
    /// Speed samples per car inside the window.
    pub window_samples: usize,
    /// Population s.d. of each car's speed over the window, m/s (car 1 first).
    pub std_speed: Vec<f64>,
    /// Mean speed of each car over the window, m/s.
    pub mean_speed: Vec<f64>,
    /// Peak-to-peak amplitude of each car's speed over the window (highest − lowest), m/s;
    /// empty unless the scenario asks for it ([`Scenario::speed_amplitude`]).
    pub peak_to_peak_speed: Vec<f64>,
    /// Smallest front-to-front spacing of any follower during the run, m.
    pub min_spacing: f64,
    /// Smallest gap (spacing − vehicle length) of any follower during the run, m.
    pub min_gap: f64,
    /// Number of times a follower went from a non-negative to a negative gap.
    pub collisions: usize,
    /// The first time a gap became negative, if any.
    pub first_collision: Option<Collision>,
    /// The first non-finite position or speed, if any (the run stopped there).
    pub non_finite: Option<NonFinite>,
    /// Decimated trajectories of every car.
    pub trajectories: Trajectories,
    /// Every-step traces of the cars asked for.
    pub traces: Vec<Trace>,
}

impl RunResult {
    /// Vehicle-updates the run performed.
    pub fn vehicle_updates(&self) -> u64 {
        self.steps as u64 * self.cars as u64
    }
}

/// Online per-car speed statistics over the window, shifted by each car's first sample so that
/// the sums stay accurate even when the s.d. is 1e-11 of the mean.
struct WindowStats {
    shift: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    /// The lowest and highest shifted speed, per car (the peak-to-peak amplitude), when the
    /// scenario asks for it (else empty).
    lo: Vec<f64>,
    hi: Vec<f64>,
    count: usize,
}

/// The bits of x − x: 0 (+0.0) for a finite x, a NaN's (never 0) for an infinite or NaN one.
#[inline(always)]
#[allow(clippy::eq_op)] // x − x is the test
fn zero_if_finite(x: f64) -> u64 {
    (x - x).to_bits()
}

struct Recorder {
    /// The cars recorded: the platoon's first `cars` (any after them are ghosts, see
    /// [`ghost_cars`]).
    cars: usize,
    unit: f64,
    length: f64,
    window: (f64, f64),
    stats: WindowStats,
    /// Smallest spacing seen so far, per car (reduced at the end: a running scalar minimum
    /// would chain every car's comparison to the previous one's). [`min_to`] keeps it, which
    /// skips a NaN spacing; it becomes a masked store where vectorised (no slower than
    /// `f64::min`'s NaN fix-up).
    min_spacing: Vec<f64>,
    overlapping: Vec<bool>,
    /// How many followers overlapped their leader after the previous step.
    overlaps: usize,
    collisions: usize,
    first_collision: Option<Collision>,
    non_finite: Option<NonFinite>,
    stride: usize,
    traj: Trajectories,
    traces: Vec<Trace>,
    /// Room for the result's per-car std and mean speed, made with the other buffers.
    std_speed: Vec<f64>,
    mean_speed: Vec<f64>,
    peak_to_peak_speed: Vec<f64>,
}

impl Recorder {
    /// The recorder of `scenario`'s cars in a platoon of `lanes` ≥ `scenario.n_vehicles`
    /// cars (the ghosts' lanes of the per-car sums are kept and never read). Every buffer of
    /// the run is allocated here, fallibly: `Err` ([`ParamError::out_of_memory`]) where an
    /// allocation fails, never an abort.
    fn new(
        scenario: &Scenario,
        lanes: usize,
        dt: f64,
        unit: f64,
        length: f64,
    ) -> Result<Self, ParamError> {
        let n = scenario.n_vehicles;
        let stride = scenario.trajectory_stride(dt);
        let samples = scenario.trajectory_samples(dt);
        let steps = scenario.steps(dt);
        let cells = samples.checked_mul(n).ok_or_else(|| {
            ParamError::out_of_memory(
                "the trajectories",
                samples as u128 * n as u128 * std::mem::size_of::<f64>() as u128,
            )
        })?;
        let per_car = |what: &str| try_filled(lanes, 0.0, what);
        let extremes = if scenario.speed_amplitude { lanes } else { 0 };
        let per_step = |what: &str| try_with_capacity(steps.saturating_add(1), what);
        let traces = scenario
            .trace_cars
            .iter()
            .map(|&car| {
                Ok(Trace {
                    car,
                    t: per_step("a trace's times")?,
                    v: per_step("a trace's speeds")?,
                    v_ahead: per_step("a trace's speeds ahead")?,
                    spacing: per_step("a trace's spacings")?,
                    window_start: 0,
                })
            })
            .collect::<Result<Vec<_>, ParamError>>()?;
        Ok(Recorder {
            cars: n,
            unit,
            length,
            window: scenario.window,
            stats: WindowStats {
                shift: per_car("the per-car speed sums")?,
                s1: per_car("the per-car speed sums")?,
                s2: per_car("the per-car speed sums")?,
                lo: try_filled(extremes, f64::INFINITY, "the per-car speed extremes")?,
                hi: try_filled(extremes, f64::NEG_INFINITY, "the per-car speed extremes")?,
                count: 0,
            },
            min_spacing: try_filled(lanes, f64::INFINITY, "the per-car smallest spacings")?,
            overlapping: try_filled(n, false, "the per-car overlaps")?,
            overlaps: 0,
            collisions: 0,
            first_collision: None,
            non_finite: None,
            stride,
            traj: Trajectories {
                interval: stride as f64 * dt,
                cars: n,
                t: try_with_capacity(samples, "the trajectories' times")?,
                x: try_with_capacity(cells, "the trajectories' positions")?,
                v: try_with_capacity(cells, "the trajectories' speeds")?,
                spacing: try_with_capacity(cells, "the trajectories' spacings")?,
            },
            traces,
            std_speed: try_with_capacity(n, "the std of speed per car")?,
            mean_speed: try_with_capacity(n, "the mean speed per car")?,
            peak_to_peak_speed: try_with_capacity(
                if scenario.speed_amplitude { n } else { 0 },
                "the speed amplitude per car",
            )?,
        })
    }

    /// The smallest spacing of any follower so far (NaN for a platoon of one car).
    fn smallest_spacing(&self) -> f64 {
        match self.min_spacing.get(1..self.cars) {
            Some(followers) if !followers.is_empty() => {
                followers.iter().cloned().fold(f64::INFINITY, f64::min)
            }
            _ => f64::NAN,
        }
    }

    /// Observes the state after step `step` (time `t`). Returns `false` when the state is not
    /// finite and the run must stop. (Always inlined: it is part of the run loop that
    /// [`isa::run`] compiles for each instruction set.) The passes over the cars run over
    /// every lane, ghosts included, so that they have no leftover part; what the ghosts give
    /// is never read.
    #[inline(always)]
    fn observe<D>(&mut self, step: usize, t: f64, p: &PlatoonState<D>) -> bool {
        let lanes = p.x.len().min(self.stats.shift.len());
        let n = self.cars.min(lanes);
        let (x, v) = (&p.x[..lanes], &p.v[..lanes]);
        let u = self.unit;
        // Finiteness first: x − x is +0 for a finite x and NaN otherwise, so the OR of the
        // differences' bits is 0 exactly when every position and speed is finite (an integer
        // OR over cars, which vectorises; no chained floating-point operation). A ghost that
        // is not finite stops nothing.
        let bits = x.iter().zip(v).fold(0u64, |bits, (&xi, &vi)| {
            bits | zero_if_finite(xi) | zero_if_finite(vi)
        });
        if bits != 0 {
            if let Some(car) = (0..n).find(|&k| !(x[k].is_finite() && v[k].is_finite())) {
                self.non_finite = Some(NonFinite {
                    time: t,
                    car: car + 1,
                });
                return false;
            }
        }
        // In metres already (every model but KKW), the passes spend no multiplication on the
        // unit: x·1 is x, bit for bit.
        if u == 1.0 {
            self.record(step, t, x, v, n, |l| l);
        } else {
            self.record(step, t, x, v, n, move |l| l * u);
        }
        true
    }

    /// [`Recorder::observe`] of a finite state: `x` and `v` over every lane, `n` the cars,
    /// `metres` a model length in metres.
    #[inline(always)]
    fn record(
        &mut self,
        step: usize,
        t: f64,
        x: &[f64],
        v: &[f64],
        n: usize,
        metres: impl Fn(f64) -> f64 + Copy,
    ) {
        let lanes = x.len().min(v.len()).min(self.min_spacing.len());
        let (x, v) = (&x[..lanes], &v[..lanes]);
        // Spacing, its running minimum per car, and whether any follower overlaps its leader,
        // in one pass without branches (it vectorises). Overlaps are rare: only when a follower
        // overlaps now, or did after the previous step, does the collision bookkeeping below
        // run, recomputing the same spacings. A nanometre of slack: a car stopped exactly at
        // the jam spacing is no collision.
        let limit = self.length - 1e-9;
        let min_spacing = &mut self.min_spacing[..lanes];
        let mut overlap = false;
        for k in 1..lanes {
            let s = metres(x[k - 1] - x[k]);
            min_spacing[k] = min_to(min_spacing[k], s);
            overlap |= s < limit;
        }
        if overlap || self.overlaps > 0 {
            self.overlaps = 0;
            for k in 1..n {
                let s = metres(x[k - 1] - x[k]);
                let overlap = s < limit;
                self.overlaps += usize::from(overlap);
                if overlap != self.overlapping[k] {
                    self.overlapping[k] = overlap;
                    if overlap {
                        self.collisions += 1;
                        if self.first_collision.is_none() {
                            self.first_collision = Some(Collision {
                                time: t,
                                car: k + 1,
                                gap: s - self.length,
                            });
                        }
                    }
                }
            }
        }
        // Window statistics at full resolution.
        if t >= self.window.0 - WINDOW_EPS && t <= self.window.1 + WINDOW_EPS {
            let st = &mut self.stats;
            if st.count == 0 {
                for (s, vk) in st.shift.iter_mut().zip(v) {
                    *s = metres(*vk);
                }
            }
            let (shift, s1, s2) = (&st.shift[..lanes], &mut st.s1[..lanes], &mut st.s2[..lanes]);
            if st.lo.is_empty() {
                for k in 0..lanes {
                    let d = metres(v[k]) - shift[k];
                    s1[k] += d;
                    s2[k] += d * d;
                }
            } else {
                let (lo, hi) = (&mut st.lo[..lanes], &mut st.hi[..lanes]);
                for k in 0..lanes {
                    let d = metres(v[k]) - shift[k];
                    s1[k] += d;
                    s2[k] += d * d;
                    lo[k] = min_to(lo[k], d);
                    hi[k] = max_to(hi[k], d);
                }
            }
            st.count += 1;
        }
        if self.stride > 0 && step % self.stride == 0 {
            let tr = &mut self.traj;
            tr.t.push(t);
            tr.x.extend(x[..n].iter().map(|&xi| metres(xi)));
            tr.v.extend(v[..n].iter().map(|&vi| metres(vi)));
            tr.spacing.push(f64::NAN);
            tr.spacing.extend((1..n).map(|k| metres(x[k - 1] - x[k])));
        }
        for tr in &mut self.traces {
            let k = tr.car - 1;
            tr.t.push(t);
            tr.v.push(metres(v[k]));
            if k == 0 {
                tr.v_ahead.push(f64::NAN);
                tr.spacing.push(f64::NAN);
            } else {
                tr.v_ahead.push(metres(v[k - 1]));
                tr.spacing.push(metres(x[k - 1] - x[k]));
            }
        }
    }
}

/// How many ghost cars a run of `cars` cars of model `M` with `instructions` is padded with:
/// cars behind the last, simulated and never recorded, so that the followers fill whole blocks
/// of [`CarFollowing::FOLLOWER_BLOCK`] cars — only in the copies whose vector loops they spare
/// a leftover part ([`Instructions::pads_platoons`]).
fn ghost_cars<M: CarFollowing>(cars: usize, instructions: Instructions) -> usize {
    let block = M::FOLLOWER_BLOCK.max(1);
    if !instructions.pads_platoons() || cars < 2 {
        return 0;
    }
    (block - (cars - 1) % block) % block
}

/// A run in progress, advanced in slices so that a caller (the page's worker) can report
/// progress between them.
pub struct Simulation {
    inner: Box<dyn Stepper>,
}

/// A run's state may move to another thread between slices (Python runs each slice with the
/// GIL released, a batch each run on a pool thread).
trait Stepper: Send {
    fn advance(&mut self, max_steps: usize) -> usize;
    fn step_index(&self) -> usize;
    fn total_steps(&self) -> usize;
    /// Cars simulated, ghosts included.
    fn cars(&self) -> usize;
    fn finished(&self) -> bool;
    fn finish(self: Box<Self>) -> RunResult;
}

struct Runner<M: CarFollowing> {
    model: M,
    model_id: &'static str,
    seed: u64,
    scenario_window: (f64, f64),
    platoon: PlatoonState<M::Drivers>,
    rng: EngineRng,
    leader: LeaderDriver,
    recorder: Recorder,
    step: usize,
    steps: usize,
    stopped: bool,
    instructions: Instructions,
}

impl<M: CarFollowing + 'static> Runner<M> {
    fn new(
        model: M,
        model_id: &'static str,
        scenario: &Scenario,
        seed: u64,
        instructions: Instructions,
    ) -> Result<Self, ParamError> {
        let ghosts = ghost_cars::<M>(scenario.n_vehicles, instructions);
        Self::with_ghosts(model, model_id, scenario, seed, instructions, ghosts)
    }

    /// [`Runner::new`] with `ghosts` ghost cars (any number gives the same result when
    /// [`CarFollowing::FOLLOWER_BLOCK`] allows ghosts).
    fn with_ghosts(
        model: M,
        model_id: &'static str,
        scenario: &Scenario,
        seed: u64,
        instructions: Instructions,
        ghosts: usize,
    ) -> Result<Self, ParamError> {
        let dt = model.dt();
        let unit = model.length_unit();
        let lanes = scenario.n_vehicles.saturating_add(ghosts);
        let mut platoon = match scenario.start {
            Start::Standstill => PlatoonState::try_at_rest(lanes, model.standing_spacing())?,
            Start::Moving { speed, spacing } => {
                let mut p = PlatoonState::try_at_rest(lanes, spacing / unit)?;
                p.v.fill(speed / unit);
                p
            }
        };
        let mut rng = EngineRng::seed_from_u64(seed);
        model.init(&mut platoon, &mut rng);
        let length = model.vehicle_length() * unit;
        let mut recorder = Recorder::new(scenario, lanes, dt, unit, length)?;
        let stopped = !recorder.observe(0, 0.0, &platoon);
        Ok(Runner {
            leader: LeaderDriver::new(scenario, dt, unit, seed),
            model,
            model_id,
            seed,
            scenario_window: scenario.window,
            platoon,
            rng,
            recorder,
            step: 0,
            steps: scenario.steps(dt),
            stopped,
            instructions,
        })
    }
}

impl<M: CarFollowing> Runner<M> {
    /// The run loop: steps until `end` or a non-finite state. Always inlined, with everything
    /// it calls per step (the model's `step`, the recorder), so that each copy [`isa::run`]
    /// makes is compiled for its own instructions.
    #[inline(always)]
    fn run_to(&mut self, end: usize) {
        let dt = self.model.dt();
        // The generator as a local for the slice, written back after it: the compiler then
        // keeps its state in registers through the model's draws, where the field was stored
        // and reloaded at every draw (the platoon's stores might have changed it). The same
        // bits.
        let mut rng = self.rng.clone();
        while self.step < end && !self.stopped {
            let step = self.step + 1;
            let t = step as f64 * dt;
            let cmd = self.leader.command(t);
            self.model.step(&mut self.platoon, cmd, &mut rng);
            self.stopped = !self.recorder.observe(step, t, &self.platoon);
            self.step = step;
        }
        self.rng = rng;
    }
}

/// One slice of a run, as the work [`isa::run`] dispatches.
struct Slice<'a, M: CarFollowing> {
    runner: &'a mut Runner<M>,
    end: usize,
}

impl<M: CarFollowing> Kernel for Slice<'_, M> {
    type Output = ();
    #[inline(always)]
    fn run(&mut self) {
        self.runner.run_to(self.end);
    }
}

impl<M: CarFollowing + Send> Stepper for Runner<M>
where
    M::Drivers: Send,
{
    fn advance(&mut self, max_steps: usize) -> usize {
        let end = self.steps.min(self.step.saturating_add(max_steps));
        let start = self.step;
        let instructions = self.instructions;
        isa::run(instructions, &mut Slice { runner: self, end });
        self.step - start
    }
    fn step_index(&self) -> usize {
        self.step
    }
    fn total_steps(&self) -> usize {
        self.steps
    }
    fn cars(&self) -> usize {
        self.platoon.len()
    }
    fn finished(&self) -> bool {
        self.stopped || self.step >= self.steps
    }
    fn finish(self: Box<Self>) -> RunResult {
        let mut r = self.recorder;
        let from = r.window.0 - WINDOW_EPS;
        for tr in &mut r.traces {
            tr.window_start = tr.t.partition_point(|&t| t < from);
        }
        let st = &r.stats;
        let n = r.cars;
        let c = st.count.max(1) as f64;
        let (mut std_speed, mut mean_speed, mut peak_to_peak_speed) = (
            std::mem::take(&mut r.std_speed),
            std::mem::take(&mut r.mean_speed),
            std::mem::take(&mut r.peak_to_peak_speed),
        );
        for k in 0..n {
            let m = st.s1[k] / c;
            std_speed.push(if st.count == 0 {
                f64::NAN
            } else {
                (st.s2[k] / c - m * m).max(0.0).sqrt()
            });
            mean_speed.push(if st.count == 0 {
                f64::NAN
            } else {
                st.shift[k] + m
            });
            if !st.lo.is_empty() {
                peak_to_peak_speed.push(if st.count == 0 {
                    f64::NAN
                } else {
                    st.hi[k] - st.lo[k]
                });
            }
        }
        let min_spacing = r.smallest_spacing();
        RunResult {
            model: self.model_id,
            seed: self.seed,
            dt: self.model.dt(),
            steps: self.step,
            cars: n,
            window: self.scenario_window,
            window_samples: st.count,
            std_speed,
            mean_speed,
            peak_to_peak_speed,
            min_spacing,
            min_gap: min_spacing - r.length,
            collisions: r.collisions,
            first_collision: r.first_collision,
            non_finite: r.non_finite,
            trajectories: r.traj,
            traces: r.traces,
        }
    }
}

impl Simulation {
    /// Validates the model and scenario and sets the platoon up as `scenario.start` says (the
    /// leader at x = 0). Errors name the parameter and its allowed range. The run loop uses
    /// [`Simulation::instructions_for`].
    pub fn new(spec: &ModelSpec, scenario: &Scenario, seed: u64) -> Result<Self, ParamError> {
        Self::with_instructions(spec, scenario, seed, Self::instructions_for(spec))
    }

    /// The copy of the run loop [`Simulation::new`] runs `spec` with:
    /// [`Instructions::for_model`] with the model's [`CarFollowing::WIDE_VECTORS`].
    pub fn instructions_for(spec: &ModelSpec) -> Instructions {
        fn wide<M: CarFollowing>(_: &M) -> bool {
            M::WIDE_VECTORS
        }
        Instructions::for_model(with_model!(spec, m => wide(&m)))
    }

    /// [`Simulation::new`] with the run loop compiled for `instructions` (the same bits with
    /// any of them); refuses a set this CPU does not have.
    pub fn with_instructions(
        spec: &ModelSpec,
        scenario: &Scenario,
        seed: u64,
        instructions: Instructions,
    ) -> Result<Self, ParamError> {
        spec.validate()?;
        scenario.validate(spec)?;
        if !instructions.available() {
            return Err(ParamError::new(
                "instructions",
                format!(
                    "this CPU does not have the {} instructions; available: {}",
                    instructions.name(),
                    Instructions::ALL
                        .iter()
                        .filter(|i| i.available())
                        .map(|i| i.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let id = spec.id();
        let inner: Box<dyn Stepper> = with_model!(
            spec,
            m => Box::new(Runner::new(m, id, scenario, seed, instructions)?)
        );
        Ok(Simulation { inner })
    }

    /// Runs up to `max_steps` more steps; returns how many were run.
    pub fn advance(&mut self, max_steps: usize) -> usize {
        self.inner.advance(max_steps)
    }

    /// Fraction of the run done, 0 to 1.
    pub fn progress(&self) -> f64 {
        let total = self.inner.total_steps().max(1);
        if self.inner.finished() {
            1.0
        } else {
            self.inner.step_index() as f64 / total as f64
        }
    }

    /// True once every step has run (or the run stopped early).
    pub fn is_finished(&self) -> bool {
        self.inner.finished()
    }

    /// Runs what is left and returns the result.
    pub fn finish(mut self) -> RunResult {
        while !self.inner.finished() {
            self.inner.advance(usize::MAX);
        }
        self.inner.finish()
    }

    /// The steps of one slice of this run: about [`SLICE_UPDATES`] vehicle-updates (at least
    /// one step), so that a slice of any platoon takes milliseconds.
    pub fn slice_steps(&self) -> usize {
        slice_steps(self.inner.cars())
    }

    /// [`Simulation::finish`] in slices of [`Simulation::slice_steps`], asking `stop` before
    /// each: `None` once it says stop (the run is dropped), else the result — the same bits
    /// as [`Simulation::finish`].
    pub fn finish_until(mut self, stop: &dyn Fn() -> bool) -> Option<RunResult> {
        let slice = self.slice_steps();
        while !self.inner.finished() {
            if stop() {
                return None;
            }
            self.inner.advance(slice);
        }
        Some(self.inner.finish())
    }
}

/// Vehicle-updates of one slice of a sliced run ([`Simulation::slice_steps`]): a few
/// milliseconds of work, so that a stop request is seen well within 0.1 s.
pub const SLICE_UPDATES: usize = 1 << 20;

/// The steps of a slice of [`SLICE_UPDATES`] vehicle-updates for a platoon of `cars` cars
/// (at least one).
pub fn slice_steps(cars: usize) -> usize {
    (SLICE_UPDATES / cars.max(1)).max(1)
}

/// Runs one platoon to the end: a pure function of (model spec, scenario, seed).
///
/// ```
/// use platoon_lab::models::ModelSpec;
/// use platoon_lab::sim::{run, Scenario};
/// let spec = ModelSpec::preset("2d-idm").unwrap();
/// let scenario = Scenario { n_vehicles: 10, duration: 200.0, window: (100.0, 200.0), ..Scenario::default() };
/// let r = run(&spec, &scenario, 7).unwrap();
/// assert_eq!(r.std_speed.len(), 10);
/// assert_eq!(r.collisions, 0);
/// ```
pub fn run(spec: &ModelSpec, scenario: &Scenario, seed: u64) -> Result<RunResult, ParamError> {
    Ok(Simulation::new(spec, scenario, seed)?.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{Fvdm, Idm, Ovm};
    use crate::sim::{paper, Perturbation};

    /// A run of `model` with `ghosts` ghost cars, as text (Debug prints every float so that
    /// it reads back to the same bits).
    fn padded<M: CarFollowing + Send + 'static>(m: M, s: &Scenario, ghosts: usize) -> String
    where
        M::Drivers: Send,
    {
        let mut r = Runner::with_ghosts(m, "m", s, 4, Instructions::Baseline, ghosts).unwrap();
        r.advance(usize::MAX);
        format!("{:?}", Box::new(r).finish())
    }

    /// A trace's `window_start` is its first sample inside the window, the one the window's
    /// statistics start with: the std over the trace's samples from there on is the run's.
    #[test]
    fn a_trace_marks_where_the_window_starts() {
        let s = Scenario {
            n_vehicles: 5,
            duration: 120.0,
            window: (40.0, 120.0),
            trajectory_interval: 0.0,
            trace_cars: vec![1, 4],
            ..Scenario::default()
        };
        let r = run(&ModelSpec::preset("2d-idm").unwrap(), &s, 3).unwrap();
        for tr in &r.traces {
            let k = tr.window_start;
            assert!(tr.t[k] >= 40.0 - WINDOW_EPS && tr.t[k - 1] < 40.0 - WINDOW_EPS);
            assert_eq!(tr.t.len() - k, r.window_samples, "car {}", tr.car);
            let v = &tr.v[k..];
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            let want = r.std_speed[tr.car - 1];
            assert!(
                (sd - want).abs() < 1e-9 * want.max(1.0),
                "car {}: {sd} {want}",
                tr.car
            );
        }
        // A window from 0: every sample is inside.
        let all = run(
            &ModelSpec::preset("idm").unwrap(),
            &Scenario {
                window: (0.0, 120.0),
                ..s
            },
            3,
        );
        assert!(all.unwrap().traces.iter().all(|tr| tr.window_start == 0));
    }

    #[test]
    fn ghost_cars_change_nothing_the_run_reports() {
        // The paper's scenario, shortened, every car's trajectory and two cars' every step;
        // Figure 7's noisy leader, where the OVM collides; cars stopping behind a pulse.
        let mut short = Scenario {
            n_vehicles: 30,
            duration: 200.0,
            window: (50.0, 200.0),
            trajectory_interval: 1.0,
            trace_cars: vec![1, 30],
            ..Scenario::default()
        };
        let mut noisy = paper::figure7_scenario();
        noisy.duration = 300.0;
        noisy.window = (100.0, 300.0);
        let pulse = Scenario {
            perturbation: Perturbation::Pulse {
                start: 60.0,
                depth: 10.0,
                duration: 20.0,
            },
            ..short.clone()
        };
        let idm = |s: &Scenario, g| padded(Idm::new(Default::default()), s, g);
        let ovm = |s: &Scenario, g| padded(Ovm::new(Default::default()), s, g);
        let fvdm = |s: &Scenario, g| padded(Fvdm::new(Default::default()), s, g);
        assert!(
            !ovm(&noisy, 3).contains("collisions: 0,"),
            "figure 7's OVM collides"
        );
        let models: [fn(&Scenario, usize) -> String; 3] = [idm, ovm, fvdm];
        for s in [&short, &noisy, &pulse] {
            for run in models {
                let alone = run(s, 0);
                for ghosts in [1, 2, 15, 16] {
                    assert_eq!(alone, run(s, ghosts), "{ghosts} ghosts");
                }
            }
        }
        // The ghosts start where cars would: moving at the platoon's speed.
        short.start = Start::Moving {
            speed: 10.0,
            spacing: 30.0,
        };
        assert_eq!(idm(&short, 0), idm(&short, 5));
    }

    /// A platoon too large for memory, under limits raised to the largest, is an `Err` naming
    /// the memory, not an abort of the process: 2^44 cars (1.4e14 bytes a vector, past any
    /// address space), and 2^40 (8.8e12 bytes, past this machine's memory) where the system
    /// refuses what it cannot back (overcommit mode 1 would hand it out and kill the process
    /// when the vector is filled).
    #[test]
    fn a_run_too_large_for_memory_is_an_error() {
        use crate::budget::Limits;
        let mut limits = Limits::current();
        for change in ["updates", "samples", "cars"] {
            limits
                .apply(&format!("{change}={}", u64::MAX))
                .unwrap_or_else(|e| panic!("{}", e.message));
        }
        let always = std::fs::read_to_string("/proc/sys/vm/overcommit_memory")
            .is_ok_and(|m| m.trim() == "1");
        let cars: &[(u32, &str)] = if always {
            &[(44, "1.41e14")]
        } else {
            &[(44, "1.41e14"), (40, "8.8e12")]
        };
        for &(bits, bytes) in cars {
            let huge = Scenario {
                n_vehicles: 1 << bits,
                duration: 10.0,
                window: (0.0, 10.0),
                ..Scenario::default()
            };
            for id in ["idm", "2d-idm", "kkw", "sdam", "insensitive"] {
                let spec = ModelSpec::preset(id).unwrap();
                huge.validate_within(&spec, &limits).unwrap();
                let e = with_model!(
                    &spec,
                    m => Runner::new(m, "m", &huge, 1, Instructions::Baseline).err()
                )
                .unwrap();
                assert!(e.is_out_of_memory(), "{id}: {e}");
                let want = format!("could not allocate {bytes} bytes for the cars' positions");
                assert!(e.message.starts_with(&want), "{id}: {e}");
            }
        }
    }

    #[test]
    fn a_ghost_that_is_not_finite_stops_nothing() {
        let scenario = Scenario {
            n_vehicles: 3,
            duration: 10.0,
            window: (0.0, 10.0),
            trajectory_interval: 1.0,
            ..Scenario::default()
        };
        // Three cars and two ghosts, the second of which is infinite, then overlaps its leader.
        let mut r = Recorder::new(&scenario, 5, 1.0, 1.0, 5.0).unwrap();
        let mut p = PlatoonState::<()>::at_rest(5, 10.0);
        p.x[4] = f64::INFINITY;
        assert!(r.observe(0, 0.0, &p));
        p.x[4] = p.x[3] + 1.0;
        assert!(r.observe(1, 1.0, &p));
        assert_eq!((r.collisions, r.non_finite), (0, None));
        assert_eq!(r.smallest_spacing(), 10.0);
        assert_eq!(r.traj.x.len(), 2 * 3, "the cars' positions only");
        // A car that is not finite still stops the run.
        p.v[2] = f64::NAN;
        assert!(!r.observe(2, 2.0, &p));
        assert_eq!(r.non_finite, Some(NonFinite { time: 2.0, car: 3 }));
    }

    /// The recorder fed by hand: four cars of length 5 m (spacings 10 m), then overlaps that
    /// start, persist and end, then an infinite position.
    #[test]
    fn the_recorder_counts_each_new_overlap_once_and_stops_at_a_non_finite_state() {
        let scenario = Scenario {
            n_vehicles: 4,
            duration: 10.0,
            window: (0.0, 10.0),
            trajectory_interval: 0.0,
            ..Scenario::default()
        };
        let mut r = Recorder::new(&scenario, 4, 1.0, 1.0, 5.0).unwrap();
        let mut p = PlatoonState::<()>::at_rest(4, 10.0);
        let mut observe = |r: &mut Recorder, step: usize, x: [f64; 4]| {
            p.x.copy_from_slice(&x);
            r.observe(step, step as f64, &p)
        };
        assert!(observe(&mut r, 0, [0.0, -10.0, -20.0, -30.0]));
        // Car 3 overlaps car 2 (spacing 4 m): the first collision, gap −1 m.
        assert!(observe(&mut r, 1, [0.0, -10.0, -14.0, -30.0]));
        // Still overlapping: no new collision.
        assert!(observe(&mut r, 2, [0.0, -10.0, -13.0, -30.0]));
        // Car 4 overlaps too while car 3 still does: one more.
        assert!(observe(&mut r, 3, [0.0, -10.0, -13.0, -16.0]));
        // Both clear, then car 3 overlaps again: a third.
        assert!(observe(&mut r, 4, [0.0, -10.0, -20.0, -30.0]));
        assert!(observe(&mut r, 5, [0.0, -10.0, -12.0, -30.0]));
        assert_eq!(r.collisions, 3);
        assert_eq!(
            r.first_collision,
            Some(Collision {
                time: 1.0,
                car: 3,
                gap: -1.0
            })
        );
        // An infinite position stops the run; its spacing (−∞) is not taken as the minimum.
        assert!(!observe(&mut r, 6, [0.0, -10.0, f64::INFINITY, -30.0]));
        assert_eq!(r.non_finite, Some(NonFinite { time: 6.0, car: 3 }));
        assert_eq!(r.smallest_spacing(), 2.0, "car 3's 2 m spacing at step 5");
        // A NaN speed is not finite either.
        let mut r = Recorder::new(&scenario, 4, 1.0, 1.0, 5.0).unwrap();
        p.x.copy_from_slice(&[0.0, -10.0, -20.0, -30.0]);
        p.v[1] = f64::NAN;
        assert!(!r.observe(0, 0.0, &p));
        assert_eq!(r.non_finite, Some(NonFinite { time: 0.0, car: 2 }));
    }
}
