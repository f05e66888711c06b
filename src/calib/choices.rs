//! What a calibration or a map offers, with labels and units, for the page's forms (and any
//! other front end): the std-curve metrics, the measures a map cell has, the defaults of a
//! request, the free parameters suggested for a model and a map axis' default range. The page
//! renders [`page_defaults`]; it keeps no table of its own.

use super::objective::{StdMetric, StdObjective};
use super::sweep::MAX_AXIS_VALUES;
use super::{
    CalibrationRequest, Loop, OptimOptions, Sets, TrajectoryObjective, DEFAULT_RECHECK_SEEDS,
};
use crate::models::{ModelSpec, ParamError};
use serde::Serialize;

/// A named choice: the id the request uses, its label and unit ("" for none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Choice {
    /// The id a request uses.
    pub id: &'static str,
    /// The label a form shows.
    pub label: &'static str,
    /// Its unit ("" for none).
    pub unit: &'static str,
}

/// A parameter's unit as forms and axes show it: "" for a dimensionless one (the models write
/// "1", e.g. the 2D-IDM's p), so it reads "p", not "p (1)".
pub fn shown_unit(unit: &'static str) -> &'static str {
    if unit == "1" {
        ""
    } else {
        unit
    }
}

/// The std-curve objective's metrics ([`StdMetric`], eq. 23 and 24).
pub const STD_METRICS: [Choice; 2] = [
    Choice {
        id: "rmse",
        label: "RMSE of the std curve",
        unit: "m/s",
    },
    Choice {
        id: "rmspe",
        label: "RMSPE of the std curve",
        unit: "",
    },
];

/// What a calibration fits to.
pub const OBJECTIVES: [Choice; 2] = [
    Choice {
        id: "std-curve",
        label: "the std curve (Table 1)",
        unit: "",
    },
    Choice {
        id: "trajectory",
        label: "trajectories (a platoon file)",
        unit: "",
    },
];

/// The trajectory objective's metrics ([`super::TrajectoryMetric`]; ids as the CLI's
/// `--objective`).
pub const TRAJECTORY_METRICS: [Choice; 4] = [
    Choice {
        id: "gap-rmse",
        label: "RMSE of the gap",
        unit: "m",
    },
    Choice {
        id: "gap-rmspe",
        label: "RMSPE of the gap",
        unit: "",
    },
    Choice {
        id: "speed-rmse",
        label: "RMSE of the speed",
        unit: "m/s",
    },
    Choice {
        id: "theil-u",
        label: "Theil's U of the gap",
        unit: "",
    },
];

/// An objective metric (std curve or trajectories) by id, or an error naming the choices.
pub fn objective_metric(id: &str) -> Result<&'static Choice, ParamError> {
    STD_METRICS
        .iter()
        .chain(TRAJECTORY_METRICS.iter())
        .find(|m| m.id == id)
        .ok_or_else(|| {
            ParamError::new(
                "measure",
                format!(
                    "'{id}' is not an objective; one of {}",
                    STD_METRICS
                        .iter()
                        .chain(TRAJECTORY_METRICS.iter())
                        .map(|m| m.id)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
}

/// The trajectory objective's choices and defaults.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryDefaults {
    /// What the trajectory objective does, for the form's note.
    pub about: &'static str,
    /// The search's description when the objective is trajectories.
    pub about_search: &'static str,
    /// The metrics ([`TRAJECTORY_METRICS`]) and the default one.
    pub metrics: [Choice; 4],
    /// The default metric's id.
    pub metric: &'static str,
    /// Open or closed loop, and the default.
    pub loops: [Choice; 2],
    /// The default loop's id.
    #[serde(rename = "loop")]
    pub loop_mode: &'static str,
    /// Shared or per-follower parameter sets.
    pub sets: [Choice; 2],
    /// The default sets' id.
    pub sets_default: &'static str,
    /// Speed units of a platoon file ([`crate::experiment::SpeedUnit`]'s names).
    pub units: [&'static str; 4],
}

fn trajectory_defaults() -> TrajectoryDefaults {
    let o = TrajectoryObjective::default_for_choices();
    TrajectoryDefaults {
        about: "The leader is replayed; each follower starts from its measured speed and gap and \
                follows the measured car ahead (open loop) or the simulated one (closed loop). \
                The simulated gap is the measured gap plus the difference of measured and \
                simulated distance travelled, so the error does not drift. Window out \
                standstills (at rest the gap is a parking distance, not car following).",
        about_search: "Searches the free parameters within their bounds (differential \
                       evolution, then Nelder–Mead) for the least error of the simulated \
                       followers against the measured ones over the fit window; the best set \
                       is then checked on the held-out check window. One set per follower: a \
                       search per follower, each with the whole budget.",
        metrics: TRAJECTORY_METRICS,
        metric: o.metric.name(),
        loops: [
            Choice {
                id: "open",
                label: "open: behind the measured car ahead",
                unit: "",
            },
            Choice {
                id: "closed",
                label: "closed: behind the simulated car ahead",
                unit: "",
            },
        ],
        loop_mode: match o.loop_mode {
            Loop::Open => "open",
            Loop::Closed => "closed",
        },
        sets: [
            Choice {
                id: Sets::Shared.name(),
                label: "one set shared by the followers",
                unit: "",
            },
            Choice {
                id: Sets::PerFollower.name(),
                label: "one set per follower",
                unit: "",
            },
        ],
        sets_default: o.sets.name(),
        units: ["m/s", "km/h", "mph", "ft/s"],
    }
}

/// The measures of a map cell ([`super::Cell`]'s fields) a map can be coloured by.
pub const MAP_MEASURES: [Choice; 4] = [
    Choice {
        id: "rmse",
        label: "RMSE",
        unit: "m/s",
    },
    Choice {
        id: "rmspe",
        label: "RMSPE",
        unit: "",
    },
    Choice {
        id: "rmse_sd",
        label: "s.d. of RMSE over seeds",
        unit: "m/s",
    },
    Choice {
        id: "q",
        label: "concavity q",
        unit: "",
    },
];

/// The map measure `id`, or an error naming the choices.
pub fn measure(id: &str) -> Result<&'static Choice, ParamError> {
    MAP_MEASURES.iter().find(|m| m.id == id).ok_or_else(|| {
        ParamError::new(
            "measure",
            format!(
                "'{id}' is not a map measure; one of {}",
                MAP_MEASURES.map(|m| m.id).join(", ")
            ),
        )
    })
}

/// The free parameters suggested for `spec`'s model: the 2D-IDM's T1, T2 and p (the issue's
/// benchmark: its stochastic time gap), otherwise the model's first two parameters.
pub fn default_free(spec: &ModelSpec) -> Vec<&'static str> {
    let info = spec.param_info();
    if spec.id() == "2d-idm" {
        return vec!["t1", "t2", "p"];
    }
    info.iter().take(2).map(|p| p.name).collect()
}

/// A map axis' default range for a parameter at `value`: half to twice the value, inside the
/// allowed range (the allowed range for a value of 0).
pub fn map_range(min: f64, max: f64, value: f64) -> (f64, f64) {
    if value > 0.0 {
        ((0.5 * value).max(min), (2.0 * value).min(max))
    } else {
        (min, max)
    }
}

/// One parameter as a calibration form shows it.
#[derive(Debug, Clone, Serialize)]
pub struct FreeChoice {
    /// Parameter name.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// What it is, with its symbol.
    pub doc: &'static str,
    /// True when only whole numbers are accepted.
    pub integer: bool,
    /// The allowed range: the default search bounds.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// The default range of a map axis over it ([`map_range`]).
    pub default_lo: f64,
    /// Upper end of the default map range.
    pub default_hi: f64,
}

/// Everything a calibration and a map form needs for one model.
#[derive(Debug, Clone, Serialize)]
pub struct PageDefaults {
    /// What a calibration does, in a sentence for the form.
    pub about: &'static str,
    /// What a map does, in a sentence for the form.
    pub map_about: &'static str,
    /// What a calibration fits to (std curve or trajectories).
    pub objectives: [Choice; 2],
    /// The trajectory objective's choices and defaults.
    pub trajectory: TrajectoryDefaults,
    /// The std-curve metrics (RMSE, RMSPE).
    pub metrics: [Choice; 2],
    /// The default metric's id.
    pub metric: &'static str,
    /// `from_car` choices: 1 (cars 1..N, Table 1) or 2 (cars 2..N).
    pub from_cars: [FromCar; 2],
    /// The default `from_car`.
    pub from_car: usize,
    /// Default seeds per candidate.
    pub seeds: usize,
    /// Default evaluation budget.
    pub budget: usize,
    /// Default seed of the search.
    pub search_seed: u64,
    /// Default fresh seeds of the re-check.
    pub recheck_seeds: usize,
    /// Most values per map axis.
    pub max_axis_values: usize,
    /// Values per map axis suggested (a 10 × 10 map).
    pub map_values: usize,
    /// The measures a map can show.
    pub measures: [Choice; 4],
    /// Every parameter that can be set free.
    pub free: Vec<FreeChoice>,
    /// The parameters free by default.
    pub default_free: Vec<&'static str>,
}

/// One `from_car` choice.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FromCar {
    /// The first car scored.
    pub id: usize,
    /// The label a form shows.
    pub label: &'static str,
}

/// The defaults and choices of a calibration and a map of `spec`'s model (its current values
/// centre the map axes).
pub fn page_defaults(spec: &ModelSpec) -> PageDefaults {
    let o = StdObjective::default();
    // The request's own defaults: a minimal request read as the CLI and the page send it.
    let minimal = serde_json::json!({"spec": spec, "free": [], "objective": {"kind": "std-curve"}});
    let (budget, search_seed) = serde_json::from_value::<CalibrationRequest>(minimal)
        .map(|r| (r.budget, r.seed))
        .unwrap_or_else(|_| {
            let o = OptimOptions::default();
            (o.budget, o.seed)
        });
    PageDefaults {
        about: "Searches the free parameters within their bounds (differential evolution, then \
                Nelder–Mead) for the least error of the seed-mean std curve against the field \
                reference; every candidate runs the same K seeds, a run with a collision \
                scores worse than any without. The best set is then re-checked on fresh seeds.",
        map_about: "Every cell runs the panel's scenario with the cell's values on the same seeds \
                    and scores its seed-mean std curve against the field reference; a cell is \
                    bit for bit a standalone run with those values and seeds.",
        objectives: OBJECTIVES,
        trajectory: trajectory_defaults(),
        metrics: STD_METRICS,
        metric: match o.metric {
            StdMetric::Rmse => "rmse",
            StdMetric::Rmspe => "rmspe",
        },
        from_cars: [
            FromCar {
                id: 1,
                label: "cars 1..N (Table 1)",
            },
            FromCar {
                id: 2,
                label: "cars 2..N (without the leader)",
            },
        ],
        from_car: o.from_car,
        seeds: o.seeds,
        budget,
        search_seed,
        recheck_seeds: DEFAULT_RECHECK_SEEDS,
        max_axis_values: MAX_AXIS_VALUES,
        map_values: 10,
        measures: MAP_MEASURES,
        free: spec
            .param_info()
            .iter()
            .map(|p| {
                let (default_lo, default_hi) =
                    map_range(p.min, p.max, spec.get(p.name).unwrap_or(p.min));
                FreeChoice {
                    name: p.name,
                    unit: shown_unit(p.unit),
                    doc: p.doc,
                    integer: p.integer,
                    min: p.min,
                    max: p.max,
                    default_lo,
                    default_hi,
                }
            })
            .collect(),
        default_free: default_free(spec),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_map_measure_is_a_cell_field_and_the_defaults_are_the_requests() {
        let cell = serde_json::to_value(super::super::Cell {
            x: 0.5,
            y: None,
            rmse: 0.1,
            rmspe: 0.2,
            rmse_sd: 0.01,
            q: Some(-1.0),
            verdict: None,
            collisions: 0,
            mean: vec![],
        })
        .unwrap();
        for m in MAP_MEASURES {
            assert!(cell.get(m.id).is_some(), "{} is not a Cell field", m.id);
        }
        assert!(measure("nope").unwrap_err().message.contains("rmse, rmspe"));
        assert_eq!(objective_metric("theil-u").unwrap().unit, "");
        for m in TRAJECTORY_METRICS {
            let v: super::super::TrajectoryMetric =
                serde_json::from_value(serde_json::json!(m.id)).unwrap();
            assert_eq!(v.name(), m.id);
        }
        let t = page_defaults(&ModelSpec::preset("idm").unwrap()).trajectory;
        assert_eq!(
            (t.metric, t.loop_mode, t.sets_default),
            ("gap-rmse", "open", "shared")
        );
        for u in t.units {
            assert!(crate::experiment::SpeedUnit::parse(u).is_some(), "{u}");
        }
        let spec = ModelSpec::preset("2d-idm").unwrap();
        let d = page_defaults(&spec);
        assert_eq!((d.seeds, d.budget, d.recheck_seeds), (10, 400, 20));
        assert_eq!(d.default_free, ["t1", "t2", "p"]);
        let t1 = d.free.iter().find(|f| f.name == "t1").unwrap();
        assert_eq!(t1.unit, "s");
        assert_eq!(d.free.iter().find(|f| f.name == "p").unwrap().unit, "");
        assert_eq!((t1.default_lo, t1.default_hi), (0.25, 1.0));
        for name in default_free(&ModelSpec::preset("kkw").unwrap()) {
            assert!(ModelSpec::preset("kkw").unwrap().get(name).is_some());
        }
    }
}
