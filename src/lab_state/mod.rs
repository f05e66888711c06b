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
//!  "reference": {"label": "i-80", "std": [0.1, 0.4], "curve": {"a": -10.4, "x0": 94.29, "y0": 10.56}},
//!  "panels": [{"spec": {"model": "idm", "params": {"t": 1.2}},
//!              "scenario": {"n_vehicles": 30}, "seed": 1, "seeds": 5}]}
//! ```

pub mod calib;
pub mod calib_profile;
pub mod curves_csv;
pub mod field;
pub mod growth;
pub mod ngsim;
pub mod reference_csv;
pub mod scan;
pub mod view;

pub use crate::budget::readable_number as show;
use crate::budget::{Cost, Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{Perturbation, Scenario, Start};
use ngsim::NgsimState;
use scan::Segment;
use serde::{Deserialize, Serialize};

/// The saved-state format version this crate writes and reads.
pub const VERSION: u32 = 1;
/// Seeds of a panel whose state does not say (the page's default).
pub const DEFAULT_SEEDS: usize = 5;
/// Largest seed that survives the trip through a JS number exactly (2^53 − 1).
pub const MAX_SEED: u64 = 9_007_199_254_740_991;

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

/// A field std curve the panels are scored against: m/s per car, car 1 first, and optionally
/// the exponential fit y = a·exp(−x/x0) + y0 drawn in its place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldReference {
    /// Legend text (default "field data").
    #[serde(default = "default_label")]
    pub label: String,
    /// s.d. of speed per car, m/s, car 1 first.
    pub std: Vec<f64>,
    /// A fit drawn in place of the points, if any.
    #[serde(default)]
    pub curve: Option<ReferenceCurve>,
}

/// The fit y = a·exp(−x/x0) + y0 of a field reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceCurve {
    /// Amplitude a, m/s.
    pub a: f64,
    /// Decay length x0, in cars.
    pub x0: f64,
    /// Asymptote y0, m/s.
    pub y0: f64,
}

fn default_label() -> String {
    "field data".into()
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
        .map(|r| check_reference(r, limits).map_err(|e| prefixed("reference", e)))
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

/// Fewest cars a field std curve has: the leader and two followers, the fewest that show how
/// the std grows along a platoon. One rule for every reference (a loaded CSV, a saved state,
/// a calibration's objective, a map).
pub const MIN_REFERENCE_CARS: usize = 3;

/// Largest std of speed a field curve may hold, m/s (360 km/h: no road's speeds vary by that
/// much; larger numbers are typing or unit slips, and would overflow the scores).
pub const MAX_REFERENCE_STD: f64 = 100.0;

/// One car's std of speed in a field curve: finite, 0 to [`MAX_REFERENCE_STD`] m/s.
pub fn check_std_value(v: f64) -> Result<(), String> {
    if v.is_finite() && (0.0..=MAX_REFERENCE_STD).contains(&v) {
        Ok(())
    } else {
        Err(format!(
            "{} is not a std of speed in m/s (finite, 0 to {MAX_REFERENCE_STD})",
            show(v)
        ))
    }
}

/// A field std curve: [`MIN_REFERENCE_CARS`] to [`Limits::cars`] cars, each by
/// [`check_std_value`]. The error names the car's index where one is refused.
pub fn check_reference_curve(std: &[f64], limits: &Limits) -> Result<(), (Option<usize>, String)> {
    let n = std.len();
    if n < MIN_REFERENCE_CARS || n as u64 > limits.cars {
        return Err((
            None,
            format!(
                "a field std curve of {n} cars; it needs {MIN_REFERENCE_CARS} to {} cars",
                limits.cars
            ),
        ));
    }
    for (i, &v) in std.iter().enumerate() {
        check_std_value(v).map_err(|m| (Some(i), format!("{m}: car {}", i + 1)))?;
    }
    Ok(())
}

/// Checks a field reference: its std by [`check_reference_curve`]; a fit with finite a, y0
/// and a finite x0 ≠ 0.
pub fn check_reference(r: FieldReference, limits: &Limits) -> Result<FieldReference, StateError> {
    check_reference_curve(&r.std, limits).map_err(|(i, m)| match i {
        Some(i) => refuse(format!("std[{i}]"), m),
        None => refuse("std", m),
    })?;
    if let Some(c) = &r.curve {
        for (name, v) in [("a", c.a), ("x0", c.x0), ("y0", c.y0)] {
            if !v.is_finite() || (name == "x0" && v == 0.0) {
                return Err(refuse(
                    format!("curve.{name}"),
                    format!(
                        "{} is not allowed: the field curve needs finite a, y0 and x0 ≠ 0",
                        show(v)
                    ),
                ));
            }
        }
    }
    Ok(r)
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
    let seed = p.seed.unwrap_or(1.0);
    let whole = |v: f64| v.is_finite() && v.fract() == 0.0;
    if !(whole(seed) && (0.0..=MAX_SEED as f64).contains(&seed)) {
        return Err(refuse(
            "seed",
            format!(
                "{} is not allowed: a seed is a whole number from 0 to {MAX_SEED}",
                show(seed)
            ),
        ));
    }
    let seeds = p.seeds.unwrap_or(DEFAULT_SEEDS as f64);
    if !(whole(seeds) && seeds >= 1.0 && seeds <= limits.seeds as f64) {
        return Err(refuse(
            "seeds",
            format!(
                "{} is not allowed: the number of seeds is a whole number from 1 to {}",
                show(seeds),
                limits.seeds
            ),
        ));
    }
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
