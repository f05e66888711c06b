//! The paper's eight car-following models, one file each, behind one trait.
//!
//! Conventions (docs/MODELS.md#conventions): car 1 is the platoon leader and car k+1 follows
//! car k, so index 0 of every array is the leader. Δv = speed of the car ahead − own speed.
//! *Spacing* is front-to-front distance (x_ahead − x); *gap* is bumper-to-bumper (spacing −
//! vehicle length); *headway* is the OVM's name for spacing. Models work in their own length
//! unit (metres, or cells for KKW) and in seconds; [`CarFollowing::length_unit`] converts to
//! metres.
//!
//! Every step is a *parallel* update: each car reacts to the state of the car ahead at the start
//! of the step. The loops run from the back of the platoon to the front, so the car ahead is
//! still unchanged when a car is updated and no second buffer is needed.
//!
//! # Adding a model
//! 1. Create `src/models/<name>.rs`: the parameter struct with `model_params!` (unit, range and
//!    source of every parameter, the literature's defaults), the model type with
//!    `new(params)`, and its [`CarFollowing`] impl (`step` from the equations, `is_stochastic`,
//!    and `check` / `acceleration_model` / `init` when it has them). What each driver
//!    remembers between steps is the model's own `Drivers` type ([`DriverState`]: named
//!    struct-of-arrays fields, `()` for nothing). A deterministic dv/dt = f(s, v, v_ahead)
//!    model implements [`AccelerationModel`] and [`AccelerationStep`] instead: its
//!    [`CarFollowing`] is then the one impl they share.
//! 2. Add `pub mod <name>;` and its `pub use` below, and its one entry in the `models!` list
//!    (variant, params type, preset, model type, id, label, name, source, stochastic): that
//!    gives the [`ModelSpec`] variant and its serde name, the [`MODELS`] registry entry, the
//!    preset, the id and the dispatch. The page, the CLI and Python list it from the registry.
//! 3. Add its golden hash to `GOLDEN` in `tests/golden_common/mod.rs` (run `--test golden`:
//!    the message prints the line to paste), natively and in the browser (`--test web`) the
//!    same; a model without one fails `every_model_has_a_golden_row`. Its step's test against its equations goes in
//!    `tests/models_equations.rs`.
//! 4. Add its section to docs/MODELS.md (equations, parameters, decisions, a stable anchor) and
//!    its row to the README's model table (equation, Δt, parameters, source).

pub mod fvdm;
pub mod idm;
pub mod insensitive;
pub mod kkw;
pub mod math;
pub mod normal;
pub mod ovm;
pub mod params;
pub mod sdam;
pub mod two_d_idm;

pub use fvdm::{Fvdm, FvdmParams};
pub use idm::{Idm, IdmParams};
pub use insensitive::{Insensitive, InsensitiveDrivers, InsensitiveParams};
pub use kkw::{Kkw, KkwParams};
pub use ovm::{OptimalVelocity, Ovm, OvmParams};
pub use params::{try_filled, try_with_capacity, ParamError, ParamInfo, Params};
pub use sdam::{Sdam, SdamParams};
pub use two_d_idm::{TwoDIdm, TwoDIdmDrivers, TwoDIdmParams};

use serde::{Deserialize, Serialize};

/// The random generator of the engine: portable and seeded (`seed_from_u64`).
pub type EngineRng = rand::rngs::Xoshiro256PlusPlus;

/// Per-driver state a model keeps beside positions and speeds ([`CarFollowing::Drivers`]):
/// named struct-of-arrays fields, one entry per car, index 0 the leader. `()` for none.
pub trait DriverState: std::fmt::Debug + Clone + PartialEq {
    /// The state of `n` drivers before [`CarFollowing::init`] sets it, allocated fallibly
    /// ([`try_filled`]).
    fn for_cars(n: usize) -> Result<Self, ParamError>;
}

impl DriverState for () {
    fn for_cars(_: usize) -> Result<Self, ParamError> {
        Ok(())
    }
}

/// The acceleration of each car in the current step, from the state at its start: the
/// scratch of [`step_acceleration_model`] (the OVM, FVDM and IDM keep no other state).
#[derive(Debug, Clone, PartialEq)]
pub struct StepAccelerations {
    /// Acceleration per car, m/s² (the leader's entry is unused).
    pub a: Vec<f64>,
}

impl DriverState for StepAccelerations {
    fn for_cars(n: usize) -> Result<Self, ParamError> {
        Ok(StepAccelerations {
            a: try_filled(n, 0.0, "the cars' accelerations")?,
        })
    }
}

/// State of a platoon in the model's own units: positions, speeds and the model's per-driver
/// state `D`. Index 0 is the leader (car 1).
#[derive(Debug, Clone, PartialEq)]
pub struct PlatoonState<D = ()> {
    /// Front-bumper positions.
    pub x: Vec<f64>,
    /// Speeds.
    pub v: Vec<f64>,
    /// What each driver remembers, as the model defines it.
    pub drivers: D,
}

impl<D: DriverState> PlatoonState<D> {
    /// `n` cars at rest, `spacing` apart (front to front), the leader at position 0.
    /// Panics where [`PlatoonState::try_at_rest`] fails.
    pub fn at_rest(n: usize, spacing: f64) -> Self {
        Self::try_at_rest(n, spacing).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`PlatoonState::at_rest`] allocated fallibly: `Err` ([`ParamError::out_of_memory`])
    /// when the platoon's state does not fit in memory.
    pub fn try_at_rest(n: usize, spacing: f64) -> Result<Self, ParamError> {
        let mut x = try_with_capacity(n, "the cars' positions")?;
        x.extend((0..n).map(|k| -(k as f64) * spacing));
        Ok(PlatoonState {
            x,
            v: try_filled(n, 0.0, "the cars' speeds")?,
            drivers: D::for_cars(n)?,
        })
    }
}

impl<D> PlatoonState<D> {
    /// Number of cars.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True for a platoon of no cars.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// What the leader is told to do in one step (the scenario computes it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderCommand {
    /// Target speed in the model's units.
    pub target: f64,
    /// `true`: drive exactly at `target` (replay of a measured leader). `false`: accelerate by
    /// the model's free-road rule but never above `target`, and drop to `target` at once when
    /// above it (start-up, noise, pulses).
    pub exact: bool,
}

/// A car-following model as the engine runs it.
pub trait CarFollowing: Clone {
    /// What each driver remembers between steps (`()` for nothing).
    type Drivers: DriverState;
    /// Whether the step is one vectorised pass over the cars (the [`AccelerationModel`]s), so
    /// that AVX-512's wider vectors pay for the lower clock they run at: on an AVX-512 CPU the
    /// run loop then takes its x86-64-v4 copy, else x86-64-v3 (`sim::isa`). Set for the OVM,
    /// FVDM and IDM, which gain from v4; the models whose step has scalar parts (SDAM, KKW, the
    /// Insensitive model, the 2D-IDM's redraws) run slower at AVX-512's clock and leave it
    /// unset (docs/BENCHMARKS.md has the figures).
    const WIDE_VECTORS: bool = false;
    /// The number of followers a run may pad its platoon to a multiple of, with ghost cars
    /// behind the last: simulated like the others and never recorded (1, the default: no
    /// ghosts). A model may set it only if cars added behind leave every car ahead of them
    /// unchanged, bit for bit: a car's step reads only the cars ahead and draws no random
    /// numbers (the drivers' stream is consumed from the back). The IDM, OVM and FVDM take 16,
    /// the cars per iteration of their loops on x86-64-v3 and v4 (`sim::isa`), so that no loop
    /// has a leftover part: a 95-car run then has 2 ghosts.
    const FOLLOWER_BLOCK: usize = 1;
    /// Time step in seconds (0.1 s for the continuous models, τ for SDAM/Newell, 1 s for KKW).
    fn dt(&self) -> f64;
    /// Metres per model length unit (1 for SI models, L_cell for KKW).
    fn length_unit(&self) -> f64 {
        1.0
    }
    /// Front-to-front spacing of cars standing in a jam, in model units.
    fn standing_spacing(&self) -> f64;
    /// Spacing below which two cars overlap (a collision), in model units.
    fn vehicle_length(&self) -> f64;
    /// Largest speed the model allows, in m/s.
    fn max_speed(&self) -> f64;
    /// Sets the per-driver state ([`Self::Drivers`]) at the start of a run.
    fn init(&self, _platoon: &mut PlatoonState<Self::Drivers>, _rng: &mut EngineRng) {}
    /// True when a run draws random numbers with these parameters (for the preset, the
    /// registry's [`ModelInfo::stochastic`]).
    fn is_stochastic(&self) -> bool;
    /// Checks between parameters that the per-parameter ranges cannot express (run after
    /// [`Params::validate`]).
    fn check(&self) -> Result<(), ParamError> {
        Ok(())
    }
    /// The model as dv/dt = f(spacing, v, v_ahead) ([`AccelerationModel`]), when it is one.
    fn acceleration_model(&self) -> Option<Box<dyn AccelerationModel>> {
        None
    }
    /// Advances the whole platoon by one time step. Implementations are `#[inline(always)]`:
    /// the run loop is compiled once per instruction set (`sim::isa`) with the step inside.
    fn step(
        &self,
        platoon: &mut PlatoonState<Self::Drivers>,
        leader: LeaderCommand,
        rng: &mut EngineRng,
    );
}

/// Deterministic models written as dv/dt = f(spacing, v, v_ahead) (eq. 1), which is what the
/// linear stability analysis of Section 3 needs.
pub trait AccelerationModel {
    /// f(s, v, v_ahead) in m/s², `spacing` front to front in metres.
    fn acceleration(&self, spacing: f64, v: f64, v_ahead: f64) -> f64;
    /// Acceleration on an empty road.
    fn free_acceleration(&self, v: f64) -> f64;
    /// Vehicle length in metres (spacing − length = gap).
    fn length(&self) -> f64;
}

/// Ballistic update over one step with constant acceleration `a`, stopping inside the step
/// instead of reversing: v ← max(v + a·dt, 0), x ← x + v·dt + ½a·dt²
/// (docs/MODELS.md#integration).
#[inline(always)]
pub fn ballistic(x: &mut f64, v: &mut f64, a: f64, dt: f64) {
    let v_new = *v + a * dt;
    // When v_new < 0, a < 0: the car stops after v/|a| seconds, having covered v²/(2|a|).
    // Both distances are computed and one selected (branch-free, so loops vectorize).
    let moving = 0.5 * (*v + v_new) * dt;
    let stopping = *v * *v / (-2.0 * a);
    let go = v_new >= 0.0;
    *x += if go { moving } else { stopping };
    *v = if go { v_new } else { 0.0 };
}

/// The leader's new speed under `cmd` when its free-road rule would give `v_free`.
#[inline(always)]
pub fn leader_speed(v_free: f64, cmd: LeaderCommand) -> f64 {
    if cmd.exact {
        cmd.target.max(0.0)
    } else {
        v_free.min(cmd.target).max(0.0)
    }
}

/// What an [`AccelerationStep`] model states of its run: the step, s; the front-to-front
/// spacing at standstill, m; the top speed, m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBasics {
    /// Time step, s.
    pub dt: f64,
    /// Front-to-front spacing at standstill, m.
    pub standing_spacing: f64,
    /// Top speed, m/s.
    pub max_speed: f64,
}

/// A deterministic [`AccelerationModel`] run by [`step_acceleration_model`] at a fixed step:
/// the OVM, FVDM and IDM. Its [`CarFollowing`] is the one impl below (one vectorised pass per
/// step, no driver memory, no randomness); a model states only its [`StepBasics`].
pub trait AccelerationStep: AccelerationModel + Copy + 'static {
    /// The model's step, standing spacing and top speed.
    fn basics(&self) -> StepBasics;
}

impl<M: AccelerationStep> CarFollowing for M {
    type Drivers = StepAccelerations;
    const WIDE_VECTORS: bool = true;
    const FOLLOWER_BLOCK: usize = 16;
    fn dt(&self) -> f64 {
        self.basics().dt
    }
    fn standing_spacing(&self) -> f64 {
        self.basics().standing_spacing
    }
    fn vehicle_length(&self) -> f64 {
        self.length()
    }
    fn max_speed(&self) -> f64 {
        self.basics().max_speed
    }
    fn is_stochastic(&self) -> bool {
        false
    }
    fn acceleration_model(&self) -> Option<Box<dyn AccelerationModel>> {
        Some(Box::new(*self))
    }
    #[inline(always)]
    fn step(
        &self,
        p: &mut PlatoonState<StepAccelerations>,
        leader: LeaderCommand,
        _rng: &mut EngineRng,
    ) {
        step_acceleration_model(self, self.basics().dt, p, leader);
    }
}

/// One step of any [`AccelerationModel`]: leader by [`leader_speed`], followers by f, with
/// [`ballistic`] integration. Two passes over the followers — all accelerations from the state
/// at the start of the step (kept in [`StepAccelerations`]), then the moves ([`move_platoon`])
/// — so both loops vectorize.
#[inline(always)]
pub fn step_acceleration_model<M: AccelerationModel>(
    model: &M,
    dt: f64,
    p: &mut PlatoonState<StepAccelerations>,
    leader: LeaderCommand,
) {
    let n = p.x.len();
    if n == 0 {
        return;
    }
    let (x, v, acc) = (&mut p.x[..n], &mut p.v[..n], &mut p.drivers.a[..n]);
    for k in 1..n {
        acc[k] = model.acceleration(x[k - 1] - x[k], v[k], v[k - 1]);
    }
    let free = model.free_acceleration(v[0]);
    move_platoon(x, v, acc, dt, free, leader);
}

/// The moves of a step whose accelerations are known: each follower `k ≥ 1` by [`ballistic`]
/// with `acc[k]`, the leader by [`leader_speed`] from its free-road acceleration `leader_free`.
/// `x`, `v` and `acc` have the same length ≥ 1.
#[inline(always)]
pub fn move_platoon(
    x: &mut [f64],
    v: &mut [f64],
    acc: &[f64],
    dt: f64,
    leader_free: f64,
    leader: LeaderCommand,
) {
    let n = x.len();
    let (x, v, acc) = (&mut x[..n], &mut v[..n], &acc[..n]);
    // The stopping case of `ballistic` costs a division per car; in a step where no car
    // stops (almost every step) the moves need none and give the same numbers. (A NaN speed
    // takes `ballistic`'s stopping branch, so "stops" is "not ≥ 0", not "< 0".)
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let stops = (1..n).fold(false, |any, k| any | !(v[k] + acc[k] * dt >= 0.0));
    if stops {
        for k in 1..n {
            ballistic(&mut x[k], &mut v[k], acc[k], dt);
        }
    } else {
        for k in 1..n {
            let v_new = v[k] + acc[k] * dt;
            x[k] += 0.5 * (v[k] + v_new) * dt;
            v[k] = v_new;
        }
    }
    let v0 = v[0];
    let v1 = leader_speed(v0 + leader_free * dt, leader);
    x[0] += 0.5 * (v0 + v1) * dt;
    v[0] = v1;
}

/// Declares every model once: each entry generates its [`ModelSpec`] variant (with its serde
/// name), its [`MODELS`] entry, its case of [`ModelSpec::preset`] and [`ModelSpec::id`], and its
/// arm of the dispatch macros (`with_model!`, `with_params!`). An entry reads
/// `Variant(ParamsType) = preset => ModelType, "id", "label", "name", "source", stochastic;`,
/// ModelType having `new(ParamsType)` and implementing [`CarFollowing`]. (`$d` is the `$` the
/// generated macros write their own variables with.)
macro_rules! models {
    ($d:tt $(
        $(#[$doc:meta])*
        $variant:ident($params:ty) = $preset:expr => $model:ident,
            $id:literal, $label:literal, $name:literal, $source:literal, $stochastic:literal;
    )*) => {
        /// A model and its parameters: what a panel, a CLI call or a saved lab state names.
        /// Serialized as `{"model": "2d-idm", "params": {...}}`.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "model", content = "params")]
        pub enum ModelSpec {
            $(
                $(#[$doc])*
                #[serde(rename = $id)]
                $variant($params),
            )*
        }

        /// Every model, in the paper's order: the deterministic ones of Section 3, then
        /// Section 5's.
        pub const MODELS: &[ModelInfo] = &[
            $(
                ModelInfo {
                    id: $id,
                    label: $label,
                    name: $name,
                    source: $source,
                    stochastic: $stochastic,
                },
            )*
        ];

        /// Applies `$body` to the typed model inside a [`ModelSpec`], binding it to `$m`.
        macro_rules! with_model {
            ($d spec:expr, $d m:ident => $d body:expr) => {
                match $d spec {
                    $(
                        $crate::models::ModelSpec::$variant(p) => {
                            let $d m = $crate::models::$model::new(*p);
                            $d body
                        }
                    )*
                }
            };
        }

        /// Applies `$body` to the parameter struct inside a [`ModelSpec`] (`&` or `&mut`).
        macro_rules! with_params {
            ($d spec:expr, $d p:ident => $d body:expr) => {
                match $d spec {
                    $(ModelSpec::$variant($d p) => $d body,)*
                }
            };
        }

        impl ModelSpec {
            /// The paper's parameters for a model id (one of [`MODELS`]' ids).
            pub fn preset(id: &str) -> Result<ModelSpec, ParamError> {
                Ok(match id {
                    $($id => ModelSpec::$variant($preset),)*
                    other => {
                        let ids: Vec<&str> = MODELS.iter().map(|m| m.id).collect();
                        return Err(ParamError::new(
                            "model",
                            format!("unknown model `{other}`; choose one of {}", ids.join(", ")),
                        ));
                    }
                })
            }

            /// The model's command-line id.
            pub fn id(&self) -> &'static str {
                match self {
                    $(ModelSpec::$variant(_) => $id,)*
                }
            }
        }
    };
}

models! { $
    /// Optimal velocity model (Bando et al. 1995, OV function of Helbing & Tilch 1998), Section 3.
    Ovm(OvmParams) = OvmParams::default() => Ovm, "ovm", "OVM", "Optimal velocity model", "Bando et al. 1995; OV function of Helbing & Tilch 1998", false;
    /// Full velocity difference model (Jiang, Wu & Zhu 2001), Section 3.
    Fvdm(FvdmParams) = FvdmParams::default() => Fvdm, "fvdm", "FVDM", "Full velocity difference model", "Jiang, Wu & Zhu 2001", false;
    /// Intelligent driver model (Treiber, Hennecke & Helbing 2000), Section 3.
    Idm(IdmParams) = IdmParams::default() => Idm, "idm", "IDM", "Intelligent driver model", "Treiber, Hennecke & Helbing 2000", false;
    /// Newell (2002): SDAM with σ = 0.
    Newell(SdamParams) = SdamParams::newell() => Sdam, "newell", "Newell", "Newell model", "Newell 2002 (SDAM with σ = 0)", false;
    /// 2D intelligent driver model (Jiang et al. 2014), eq. (11)–(12): T redrawn at random.
    TwoDIdm(TwoDIdmParams) = TwoDIdmParams::default() => TwoDIdm, "2d-idm", "2D-IDM", "2D intelligent driver model", "Jiang et al. 2014; paper eq. (11)-(12)", true;
    /// Stochastic desired acceleration model (Laval, Toth & Zhou 2014), eq. (13)–(16).
    Sdam(SdamParams) = SdamParams::default() => Sdam, "sdam", "SDAM", "Stochastic desired acceleration model", "Laval, Toth & Zhou 2014; paper eq. (13)-(16)", true;
    /// Kerner–Klenov–Wolf cellular automaton (2002), eq. (17)–(20).
    Kkw(KkwParams) = KkwParams::default() => Kkw, "kkw", "KKW", "Kerner-Klenov-Wolf cellular automaton", "Kerner, Klenov & Wolf 2002; paper eq. (17)-(20)", true;
    /// Insensitive model (Jiang et al. 2015), eq. (21)–(22).
    Insensitive(InsensitiveParams) = InsensitiveParams::default() => Insensitive, "insensitive", "Insensitive", "Insensitive model", "Jiang et al. 2015; paper eq. (21)-(22)", true;
}

pub(crate) use with_model;

/// Static facts about a model id.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelInfo {
    /// Stable id, as in `ModelSpec`'s serde name (`"2d-idm"`).
    pub id: &'static str,
    /// Short label, the paper's abbreviation (`2D-IDM`): plot legends, panel titles.
    pub label: &'static str,
    /// Display name, in full (`2D intelligent driver model`).
    pub name: &'static str,
    /// Where the model comes from (authors, year).
    pub source: &'static str,
    /// True when a run depends on the seed.
    pub stochastic: bool,
}

/// One model as the registry lists it: its facts, its time step and every parameter with the
/// preset's value. The CLI's `models --json` and Python's `models()` print this.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelEntry {
    /// Stable id (`"2d-idm"`).
    pub id: &'static str,
    /// Short label ([`ModelInfo::label`]).
    pub label: &'static str,
    /// Display name.
    pub name: &'static str,
    /// Where the model comes from (authors, year).
    pub source: &'static str,
    /// True when a run depends on the seed.
    pub stochastic: bool,
    /// Model time step, s.
    pub dt: f64,
    /// Every parameter with the preset's value, in declaration order.
    pub params: Vec<ParamEntry>,
}

/// A parameter's description with its preset (literature default) value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamEntry {
    /// Parameter name, as in JSON and `--set name=value`.
    pub name: &'static str,
    /// The preset's value, in `unit`.
    pub value: f64,
    /// Unit of `value`, `min` and `max` (`"1"` when dimensionless).
    pub unit: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// True when only whole numbers are accepted.
    pub integer: bool,
    /// What the parameter is, with its symbol.
    pub doc: &'static str,
}

/// Every model of [`MODELS`] with its parameters and defaults, in the paper's order.
pub fn registry() -> Vec<ModelEntry> {
    MODELS
        .iter()
        .map(|m| {
            let spec = ModelSpec::preset(m.id).expect("every MODELS id has a preset");
            let params = spec
                .param_info()
                .iter()
                .map(|p| ParamEntry {
                    name: p.name,
                    value: spec.get(p.name).expect("INFO lists only real fields"),
                    unit: p.unit,
                    min: p.min,
                    max: p.max,
                    integer: p.integer,
                    doc: p.doc,
                })
                .collect();
            ModelEntry {
                id: m.id,
                label: m.label,
                name: m.name,
                source: m.source,
                stochastic: m.stochastic,
                dt: spec.dt(),
                params,
            }
        })
        .collect()
}

fn info_of<P: Params>(_: &P) -> &'static [ParamInfo] {
    P::INFO
}

impl ModelSpec {
    /// The static facts of this model (id, name, source, stochastic).
    pub fn info(&self) -> &'static ModelInfo {
        let id = self.id();
        MODELS
            .iter()
            .find(|m| m.id == id)
            .expect("every id is listed")
    }

    /// Descriptions of this model's parameters.
    pub fn param_info(&self) -> &'static [ParamInfo] {
        with_params!(self, p => info_of(p))
    }

    /// `(name, value)` for every parameter.
    pub fn values(&self) -> Vec<(&'static str, f64)> {
        with_params!(self, p => p.values())
    }

    /// The value of parameter `name`, `None` when the model has none by that name.
    pub fn get(&self, name: &str) -> Option<f64> {
        with_params!(self, p => p.get(name))
    }

    /// Sets one parameter, refusing unknown names and out-of-range values.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        with_params!(self, p => p.set(name, value))
    }

    /// Checks every parameter (use after deserializing).
    pub fn validate(&self) -> Result<(), ParamError> {
        with_params!(self, p => p.validate())?;
        with_model!(self, m => m.check())
    }

    /// Time step in seconds.
    pub fn dt(&self) -> f64 {
        with_model!(self, m => m.dt())
    }

    /// Largest speed the model allows, m/s.
    pub fn max_speed(&self) -> f64 {
        with_model!(self, m => m.max_speed())
    }

    /// The model as dv/dt = f(spacing, v, v_ahead) for the linear stability analysis: the OVM,
    /// FVDM and IDM; `None` for the others (delay, cellular or stochastic models).
    pub fn acceleration_model(&self) -> Option<Box<dyn AccelerationModel>> {
        with_model!(self, m => m.acceleration_model())
    }

    /// Whether the model draws random numbers with its current parameters.
    pub fn is_stochastic(&self) -> bool {
        with_model!(self, m => m.is_stochastic())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_model_has_a_preset_that_validates() {
        for m in MODELS {
            let spec = ModelSpec::preset(m.id).unwrap();
            assert_eq!(spec.id(), m.id);
            assert_eq!(spec.is_stochastic(), m.stochastic, "{}", m.id);
            assert_eq!(
                spec.acceleration_model().is_some(),
                !m.stochastic && m.id != "newell"
            );
            spec.validate().unwrap();
            assert!(!spec.param_info().is_empty());
        }
    }

    #[test]
    fn unknown_model_and_parameter_are_named() {
        let e = ModelSpec::preset("gipps").unwrap_err();
        assert_eq!(e.parameter, "model");
        assert!(e.message.contains("gipps") && e.message.contains("2d-idm"));
        let mut s = ModelSpec::preset("idm").unwrap();
        let e = s.set("t2", 1.0).unwrap_err();
        assert_eq!(e.parameter, "t2");
        assert!(e.message.contains("unknown parameter"), "{e}");
        let e = s.set("b", -1.0).unwrap_err();
        assert_eq!(e.parameter, "b");
        assert!(e.message.contains("outside the allowed range"), "{e}");
        let e = s.set("b", f64::NAN).unwrap_err();
        assert!(e.message.contains("not a finite number"), "{e}");
    }

    #[test]
    fn spec_round_trips_through_json() {
        let mut s = ModelSpec::preset("kkw").unwrap();
        s.set("h", 2.0).unwrap();
        let j = serde_json::to_string(&s).unwrap();
        assert!(j.starts_with(r#"{"model":"kkw","params":{"#), "{j}");
        let back: ModelSpec = serde_json::from_str(&j).unwrap();
        assert_eq!(back, s);
        // Missing fields take the paper's values.
        let partial: ModelSpec =
            serde_json::from_str(r#"{"model":"2d-idm","params":{"p":0.02}}"#).unwrap();
        assert_eq!(partial.get("p"), Some(0.02));
        assert_eq!(partial.get("t1"), Some(0.5));
    }

    #[test]
    fn kkw_integer_parameters_refuse_fractions() {
        let mut s = ModelSpec::preset("kkw").unwrap();
        let e = s.set("a", 2.5).unwrap_err();
        assert!(e.message.contains("whole number"), "{e}");
    }

    #[test]
    fn ballistic_stops_inside_the_step() {
        let (mut x, mut v) = (0.0, 1.0);
        ballistic(&mut x, &mut v, -5.0, 1.0);
        assert_eq!(v, 0.0);
        assert!((x - 0.1).abs() < 1e-15);
        let (mut x, mut v) = (0.0, 1.0);
        ballistic(&mut x, &mut v, 1.0, 0.5);
        assert!((v - 1.5).abs() < 1e-15 && (x - 0.625).abs() < 1e-15);
    }
}
