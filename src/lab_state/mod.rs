//! The page's saved lab state — what Save JSON writes and the URL hash holds — read and checked
//! field by field. A state is applied exactly as written or refused with a message naming the
//! field by its JSON path (`panels[2].spec.params.t`), its value and what is allowed; nothing is
//! replaced by a default behind the user's back (a field that is *absent* takes the documented
//! default: the paper's parameters, the paper's scenario, seed 1, 5 seeds).
//!
//! Reading is bounded before anything is allocated: the text's length is checked against the
//! budget's byte cap ([`Limits::bytes`]), then [`scan`] checks nesting, list and string lengths
//! (each list against its own limit: panels, cars, traced cars, recorded samples), and only
//! then does serde build the state. Each panel is then checked by the core (parameters,
//! [`Scenario::validate_within`], seeds) and the whole lab against the budget ([`Cost`]).
//!
//! ```json
//! {"version": 1, "sharedAxes": true,
//!  "reference": {"label": "i-80", "std": [0.1, 0.4, 0.9], "curve": {"a": -10.4, "x0": 94.29, "y0": 10.56}},
//!  "panels": [{"spec": {"model": "idm", "params": {"t": 1.2}},
//!              "scenario": {"n_vehicles": 30}, "seed": 1, "seeds": 5}]}
//! ```

pub mod calib;
pub mod calib_profile;
pub mod curves_csv;
pub mod field;
pub mod growth;
pub mod ngsim;
pub mod saved_search;
pub mod scan;
pub mod view;

pub use crate::budget::readable_number as show;
use crate::budget::{Cost, Limit, Limits};
use crate::calib::reference::{check_field_reference, FieldReference};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{Perturbation, Scenario, Start};
use ngsim::NgsimState;
use scan::Segment;
use serde::{Deserialize, Serialize};

/// The saved-state format version this crate writes and reads.
pub const VERSION: u32 = 1;
/// Seeds of a panel whose state does not say (the page's default).
pub const DEFAULT_SEEDS: usize = 5;

/// A whole lab: shared axes on or off, the field reference (the paper's fit when `None`) and
/// its panels.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LabState {
    /// Version of the saved format.
    pub version: u32,
    /// The panels share their axes.
    pub shared_axes: bool,
    /// The field reference; `None`: the paper's fit.
    pub reference: Option<FieldReference>,
    /// The panels, in order.
    pub panels: Vec<PanelState>,
    /// The NGSIM section's platoons, experiment curves, shifts and merged fit ([`ngsim`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ngsim: Option<NgsimState>,
    /// Table 1 as the page showed it when saved (one row per panel that had run), for citing:
    /// derived from the panels, which re-run on opening, so it is bounded and passed through,
    /// never read back into the lab.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table1: Option<serde_json::Value>,
}

/// One panel as saved: complete (every parameter and scenario field present).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PanelState {
    /// The model and its parameters.
    pub spec: ModelSpec,
    /// The scenario.
    pub scenario: Scenario,
    /// First seed.
    pub seed: u64,
    /// Number of seeds.
    pub seeds: usize,
    /// The panel's calibration result and parameter map as the page saved them (www/calib.js),
    /// bounded like every list of the state ([`Limits::evaluations`] / [`Limits::cells`]
    /// entries) and checked against the panel's model ([`calib::check`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calib: Option<calib::SavedCalib>,
    /// The panel's Growth section as the page saved it (www/growth.js): open or not, its
    /// fields, checked against the panel's platoon and the lab's panels ([`growth::check`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub growth: Option<growth::SavedGrowth>,
    /// The panel's Speed field section (www/field.js): open or not, its quantity, cell and
    /// window, checked against the panel's run ([`field::check`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<field::SavedField>,
    /// The time–space diagram's zoom ([`view::PanelView`]); `None`: the whole run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view: Option<view::PanelView>,
}

/// A refused state: `field` is the JSON path of what was refused (empty for the whole text).
#[derive(Debug, Clone, PartialEq)]
pub struct StateError {
    /// JSON path of what was refused (empty: the whole text).
    pub field: String,
    /// What is wrong, with the limit.
    pub message: String,
}

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.field.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for StateError {}

impl From<StateError> for ParamError {
    fn from(e: StateError) -> Self {
        ParamError::new(e.field.clone(), e.to_string())
    }
}

fn refuse(field: impl Into<String>, message: impl Into<String>) -> StateError {
    StateError {
        field: field.into(),
        message: message.into(),
    }
}

// ---------------------------------------------------------------------------------------------
// The text as written: every field optional, nothing unknown allowed.

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct LabIn {
    #[serde(default, deserialize_with = "present")]
    version: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    shared_axes: Option<bool>,
    /// `null` (or absent): the paper's fit.
    #[serde(default)]
    reference: Option<FieldReference>,
    panels: Vec<PanelIn>,
    #[serde(default, deserialize_with = "present")]
    ngsim: Option<NgsimState>,
    #[serde(default, deserialize_with = "present")]
    table1: Option<serde_json::Value>,
}

/// A field that is written must hold a value: `null` is refused by the field's own type (it
/// would otherwise read as absent and silently take the default, e.g. the 2D-IDM preset for
/// `"spec": null`). Only a field left out takes its default.
fn present<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    T::deserialize(d).map(Some)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PanelIn {
    #[serde(default, deserialize_with = "present")]
    spec: Option<ModelSpec>,
    #[serde(default, deserialize_with = "present")]
    scenario: Option<ScenarioIn>,
    #[serde(default, deserialize_with = "present")]
    seed: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    seeds: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    calib: Option<calib::SavedCalib>,
    #[serde(default, deserialize_with = "present")]
    growth: Option<growth::SavedGrowth>,
    #[serde(default, deserialize_with = "present")]
    field: Option<field::SavedField>,
    #[serde(default, deserialize_with = "present")]
    view: Option<view::PanelView>,
}

/// [`Scenario`]'s fields, each optional: an absent field takes the paper's value, absent
/// traced cars the default choice for the platoon ([`default_trace_cars`]).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ScenarioIn {
    #[serde(default, deserialize_with = "present")]
    n_vehicles: Option<usize>,
    #[serde(default, deserialize_with = "present")]
    leader_speed: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    duration: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    window: Option<(f64, f64)>,
    #[serde(default, deserialize_with = "present")]
    start: Option<Start>,
    #[serde(default, deserialize_with = "present")]
    perturbation: Option<Perturbation>,
    #[serde(default, deserialize_with = "present")]
    trajectory_interval: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    trace_cars: Option<Vec<usize>>,
}

impl ScenarioIn {
    fn complete(self) -> Scenario {
        let d = Scenario::default();
        let n_vehicles = self.n_vehicles.unwrap_or(d.n_vehicles);
        let duration = self.duration.unwrap_or(d.duration);
        Scenario {
            n_vehicles,
            leader_speed: self.leader_speed.unwrap_or(d.leader_speed),
            duration,
            // Without a window, the std window follows the duration, as the CLI's does.
            window: self
                .window
                .unwrap_or_else(|| crate::sim::paper::default_window(duration)),
            start: self.start.unwrap_or(d.start),
            perturbation: self.perturbation.unwrap_or(d.perturbation),
            trajectory_interval: self.trajectory_interval.unwrap_or(d.trajectory_interval),
            trace_cars: self
                .trace_cars
                .unwrap_or_else(|| default_trace_cars(n_vehicles)),
            // The page's panels do not show it; a saved state cannot ask for it.
            speed_amplitude: false,
        }
    }
}

/// The cars a new panel traces: 10, 50 and 95 where the platoon has them, and its last car.
pub fn default_trace_cars(n: usize) -> Vec<usize> {
    let mut cars: Vec<usize> = [10, 50, 95].into_iter().filter(|&k| k <= n).collect();
    if (1..95).contains(&n) && !cars.contains(&n) {
        cars.push(n);
    }
    cars
}

/// The traced cars after the platoon changes from `old_n` to `new_n` cars: the traced cars
/// follow N. A list that was the default for `old_n` becomes the default for `new_n` (95 → 2
/// cars: 10, 50, 95 → 2, the paper's Figure 8 follower); a list the user chose keeps the cars
/// the new platoon has, and falls back to the default when none is left.
pub fn trace_cars_for(old_n: usize, new_n: usize, cars: &[usize]) -> Vec<usize> {
    if cars == default_trace_cars(old_n).as_slice() {
        return default_trace_cars(new_n);
    }
    let kept: Vec<usize> = cars.iter().copied().filter(|&k| k <= new_n).collect();
    if kept.is_empty() {
        default_trace_cars(new_n)
    } else {
        kept
    }
}

/// The most entries the list at `path` may hold.
fn list_cap(limits: &Limits, path: &[Segment]) -> usize {
    let cap = |n: u64| usize::try_from(n).unwrap_or(usize::MAX);
    let key = |i: usize| match path.len().checked_sub(i + 1).map(|j| &path[j]) {
        Some(Segment::Key(k)) => k.as_str(),
        _ => "",
    };
    if let Some(Segment::Key(k)) = path.first() {
        let keys: Vec<&str> = path[1..]
            .iter()
            .filter_map(|s| match s {
                Segment::Key(k) => Some(k.as_str()),
                Segment::Index(_) => None,
            })
            .collect();
        if k == "ngsim" {
            // Anything else below `ngsim` is refused by serde as unknown; this only bounds it.
            return ngsim::list_cap(limits, &keys).map_or(64, cap);
        }
        if k == "table1" {
            // One row per panel; each row's lists are short (a few cells).
            return if keys.is_empty() {
                cap(limits.panels)
            } else {
                64
            };
        }
    }
    match (key(1), key(0)) {
        (_, "panels") if path.len() == 1 => cap(limits.panels),
        ("reference", "std") => cap(limits.cars),
        ("scenario", "trace_cars") => cap(limits.trace_cars),
        ("perturbation", "speeds") => cap(limits.samples),
        (_, "window") => 2,
        // A panel's saved calibration (history and traces, one entry per generation or
        // evaluation) and parameter map (one entry per cell).
        _ if path.len() > 2 && matches!(&path[2], Segment::Key(k) if k == "calib") => {
            cap(limits.evaluations.max(limits.cells))
        }
        // Anything else is refused by serde as unknown or mistyped; this only bounds it.
        _ => 64,
    }
}

/// Reads a saved lab state from its JSON text, or says which field is wrong and why.
pub fn parse(text: &str, limits: &Limits) -> Result<LabState, StateError> {
    check_size(text, limits)?;
    scan::scan(text.as_bytes(), &|p| list_cap(limits, p)).map_err(|e| refuse(e.path, e.message))?;
    let raw: LabIn = from_json(text)?;
    limits
        .check_count(Limit::Panels, "panels", raw.panels.len() as u128)
        .map_err(budget_refusal)?;
    let version = raw.version.unwrap_or(VERSION as f64);
    if version != VERSION as f64 {
        return Err(refuse(
            "version",
            format!(
                "{} is not a lab state version this page reads (it reads {VERSION})",
                show(version)
            ),
        ));
    }
    let reference = raw
        .reference
        .map(|r| {
            check_field_reference(r, limits)
                .map_err(|e| prefixed("reference", refuse(e.parameter, e.message)))
        })
        .transpose()?;
    if let Some(n) = &raw.ngsim {
        ngsim::check(n, limits).map_err(|e| prefixed("ngsim", e))?;
    }
    let panels: Vec<PanelState> = raw
        .panels
        .into_iter()
        .enumerate()
        .map(|(i, p)| complete_panel(p, limits).map_err(|e| prefixed(&format!("panels[{i}]"), e)))
        .collect::<Result<_, _>>()?;
    for (i, p) in panels.iter().enumerate() {
        if let Some(g) = &p.growth {
            growth::check_against(g, i + 1, panels.len())
                .map_err(|e| prefixed(&format!("panels[{i}].growth"), e))?;
        }
    }
    // Opening the lab runs every panel and keeps every panel's results: one request.
    let cost: Cost = panels.iter().map(PanelState::cost).sum();
    limits.check("panels", &cost).map_err(budget_refusal)?;
    Ok(LabState {
        version: VERSION,
        shared_axes: raw.shared_axes.unwrap_or(true),
        reference,
        panels,
        ngsim: raw.ngsim,
        table1: raw.table1,
    })
}

/// Reads one panel (`{spec, scenario, seed, seeds}`, each optional) from JSON text: how the
/// page makes every new panel, so "+ Panel" and loading share one check.
pub fn parse_panel(text: &str, limits: &Limits) -> Result<PanelState, StateError> {
    check_size(text, limits)?;
    scan::scan(text.as_bytes(), &|p| list_cap(limits, p)).map_err(|e| refuse(e.path, e.message))?;
    complete_panel(from_json(text)?, limits)
}

/// Reads the NGSIM section alone (JSON text of a lab state's `"ngsim"`), bounded and checked
/// as in a whole state: what the page's CSV exports of that section start from. Fields are
/// named from `ngsim`.
pub fn parse_ngsim(text: &str, limits: &Limits) -> Result<NgsimState, StateError> {
    check_size(text, limits)?;
    scan::scan(text.as_bytes(), &|p| {
        let mut path = vec![Segment::Key("ngsim".into())];
        path.extend_from_slice(p);
        list_cap(limits, &path)
    })
    .map_err(|e| refuse(e.path, e.message))
    .map_err(|e| prefixed("ngsim", e))?;
    let s: NgsimState = from_json(text).map_err(|e| prefixed("ngsim", e))?;
    ngsim::check(&s, limits).map_err(|e| prefixed("ngsim", e))?;
    Ok(s)
}

fn check_size(text: &str, limits: &Limits) -> Result<(), StateError> {
    limits
        .check_bytes("", text.len() as u128)
        .map_err(budget_refusal)
}

/// A budget refusal as a state error: the field is what the budget was told it counts. Saved
/// states are the page's, which cannot raise a limit: the sentence leaves out `--limit`.
fn budget_refusal(e: crate::budget::BudgetError) -> StateError {
    refuse(e.what.clone(), e.sentence())
}

impl PanelState {
    /// The work and recorded samples of this panel's runs ([`Scenario::cost`]).
    pub fn cost(&self) -> Cost {
        self.scenario.cost(&self.spec, self.seeds as u64)
    }
}

/// serde_json with the path of the failing field in the error.
fn from_json<T: for<'de> Deserialize<'de>>(text: &str) -> Result<T, StateError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = path_of(e.path());
        let inner = e.into_inner();
        let m = inner.to_string();
        // A number too large for f64 (1e999) is a value of a field; other syntax errors are
        // where the text breaks: its line and column, not a field.
        if (inner.is_syntax() && !m.starts_with("number out of range")) || inner.is_eof() {
            return refuse("", format!("not JSON ({m})"));
        }
        // serde_json appends " at line 1 column 40"; the path says where.
        let message = match m.rfind(" at line ") {
            Some(k) => m[..k].to_string(),
            None => m,
        };
        refuse(field, message)
    })?;
    de.end()
        .map_err(|e| refuse("", format!("not JSON ({e})")))?;
    Ok(value)
}

fn path_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment as S;
    let segs: Vec<Segment> = path
        .iter()
        .filter_map(|s| match s {
            S::Seq { index } => Some(Segment::Index(*index)),
            S::Map { key } => Some(Segment::Key(key.clone())),
            S::Enum { .. } | S::Unknown => None,
        })
        .collect();
    scan::path_string(&segs)
}

/// `e` with its field under `prefix` (`panels[2]` + `seeds` = `panels[2].seeds`).
pub fn prefixed(prefix: &str, e: StateError) -> StateError {
    let field = if e.field.is_empty() {
        prefix.to_string()
    } else if e.field.starts_with('[') {
        format!("{prefix}{}", e.field)
    } else {
        format!("{prefix}.{}", e.field)
    };
    StateError {
        field,
        message: e.message,
    }
}

fn complete_panel(p: PanelIn, limits: &Limits) -> Result<PanelState, StateError> {
    let spec = match p.spec {
        Some(s) => s,
        None => ModelSpec::preset("2d-idm").map_err(|e| refuse("spec.model", e.message))?,
    };
    spec.validate().map_err(|e| {
        let field = if e.parameter == "model" {
            "spec.model".to_string()
        } else {
            format!("spec.params.{}", e.parameter)
        };
        refuse(field, e.message)
    })?;
    let scenario = p.scenario.unwrap_or_default().complete();
    scenario
        .validate_within(&spec, limits)
        .map_err(|e| refuse(e.parameter, e.message))?;
    // The core's rules for a first seed and a seed count (`sim::request`).
    let seed = p.seed.unwrap_or(1.0);
    crate::sim::json_seed(seed).map_err(|e| refuse(e.parameter, e.message))?;
    let seeds = p.seeds.unwrap_or(DEFAULT_SEEDS as f64);
    crate::sim::seed_count(seeds, limits).map_err(|e| refuse(e.parameter, e.message))?;
    if let Some(g) = &p.growth {
        growth::check(g, &scenario).map_err(|e| prefixed("growth", e))?;
    }
    if let Some(f) = &p.field {
        field::check(f, &scenario, limits).map_err(|e| prefixed("field", e))?;
    }
    let mut saved = p.calib;
    if let Some(c) = &mut saved {
        calib::check(c, &spec, limits).map_err(|e| prefixed("calib", e))?;
    }
    if let Some(v) = &p.view {
        view::check(v, spec.dt())?;
    }
    let panel = PanelState {
        spec,
        scenario,
        seed: seed as u64,
        seeds: seeds as usize,
        calib: saved,
        growth: p.growth,
        field: p.field,
        view: p.view,
    };
    limits.check("", &panel.cost()).map_err(budget_refusal)?;
    Ok(panel)
}

#[cfg(test)]
mod tests;
