//! The paper's experiments as data: Section 5's four stochastic models on the default scenario,
//! Figure 7's three deterministic models with a small leader noise (with the paper's stated
//! set-up their only disturbance, the leader's start-up, has left the platoon before the std
//! window opens, and their curves are ~1e-11 m/s there), Figure 8's one follower of Newell and
//! SDAM, and the scoring of Table 1 (RMSE, RMSPE against the field reference, concavity
//! verdict; the row and the paper's values are [`super::table1`]'s). The CLI's `reproduce` runs
//! the first two ([`experiments`]), the page's buttons all three ([`paper_experiments`], through
//! the binding's `paperExperiments`).

use super::ensemble::{run_ensemble, Ensemble};
use super::scenario::{Perturbation, Scenario};
use super::table1::{paper_values, Table1Row};
use crate::analysis;
use crate::models::{ModelSpec, ParamError};
use serde::Serialize;

/// Section 5: the models whose state spans a 2D region, on the default scenario.
pub const SECTION5_MODELS: [&str; 4] = ["2d-idm", "sdam", "kkw", "insensitive"];
/// Figure 7: the classical models, with the leader noise of [`figure7_scenario`].
pub const FIGURE7_MODELS: [&str; 3] = ["ovm", "fvdm", "idm"];
/// Figure 8: Newell's model without and with its stochastic term (SDAM), one follower of
/// [`figure8_scenario`].
pub const FIGURE8_MODELS: [&str; 2] = ["newell", "sdam"];

/// Seeds per model of the reproduction: the CLI's `reproduce --seeds` default and the page's
/// comparison buttons.
pub const SEEDS: usize = 20;

/// The std window of a run of `duration` s when none is given: the paper's 300 s to the end
/// of its 1500 s run (Section 5), so the start-up is left out; a shorter run keeps the same
/// share (its last four fifths: 80:400 s for 400 s), a longer one measures to its end.
pub fn default_window(duration: f64) -> (f64, f64) {
    (300f64.min(duration / 5.0), duration)
}

/// Figure 7's leader disturbance: Ornstein–Uhlenbeck noise of s.d. 0.1 m/s and correlation
/// time 10 s. Figure 7 needs a disturbance the paper does not state: without one the
/// deterministic models' std curves are ~1e-11 m/s in the window.
pub fn figure7_noise() -> Perturbation {
    Perturbation::OrnsteinUhlenbeck {
        sd: 0.1,
        correlation_time: 10.0,
    }
}

/// The Figure 7 set-up: the default scenario with [`figure7_noise`] on the leader.
pub fn figure7_scenario() -> Scenario {
    Scenario {
        perturbation: figure7_noise(),
        ..Scenario::default()
    }
}

/// The Figure 8 set-up: one follower (car 2, traced) behind a leader at the default constant
/// speed, from a standstill; the default window leaves the start-up out.
pub fn figure8_scenario() -> Scenario {
    Scenario {
        n_vehicles: 2,
        trace_cars: vec![2],
        ..Scenario::default()
    }
}

/// One of the paper's experiments: its models, each on `scenario` over [`SEEDS`] seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Experiment {
    /// Short id (`section5`, `figure7`).
    pub id: &'static str,
    /// What the page calls it (its button and its questions).
    pub title: &'static str,
    /// What it runs, in a sentence (the button's tooltip).
    pub description: String,
    /// Model ids, in the paper's order.
    pub models: &'static [&'static str],
    /// The scenario every model runs on.
    pub scenario: Scenario,
    /// Whether it is a row group of Table 1 (the reproduction, [`experiments`]); Figure 8 is
    /// looked at, not scored.
    pub table1: bool,
}

/// The paper's experiments: Section 5 (the 2D models on the default scenario), Figure 7 (the
/// classical models with [`figure7_noise`]) and Figure 8 ([`figure8_scenario`]).
pub fn paper_experiments() -> Vec<Experiment> {
    vec![
        Experiment {
            id: "section5",
            title: "The paper comparison",
            description: format!(
                "{} with {SEEDS} seeds each on the default scenario (Section 5, Table 1)",
                labels(&SECTION5_MODELS)
            ),
            models: &SECTION5_MODELS,
            scenario: Scenario::default(),
            table1: true,
        },
        Experiment {
            id: "figure7",
            title: "Figure 7",
            description: format!(
                "{} with {SEEDS} seeds each, the leader under Ornstein–Uhlenbeck noise of s.d. 0.1 m/s and correlation time 10 s",
                labels(&FIGURE7_MODELS)
            ),
            models: &FIGURE7_MODELS,
            scenario: figure7_scenario(),
            table1: true,
        },
        Experiment {
            id: "figure8",
            title: "Figure 8",
            description: format!(
                "One follower of {} behind a leader at constant speed: speed and gap against time, and a point or a 2D region in the speed–spacing plane",
                labels(&FIGURE8_MODELS)
            ),
            models: &FIGURE8_MODELS,
            scenario: figure8_scenario(),
            table1: false,
        },
    ]
}

/// "A, B and C": the models' short labels.
fn labels(ids: &[&str]) -> String {
    let names: Vec<&str> = ids
        .iter()
        .map(|id| ModelSpec::preset(id).map_or(*id, |s| s.info().label))
        .collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => names.join(""),
    }
}

/// Every experiment of the reproduction (Table 1's): (model id, scenario).
pub fn experiments() -> Vec<(&'static str, Scenario)> {
    paper_experiments()
        .into_iter()
        .filter(|e| e.table1)
        .flat_map(|e| e.models.iter().map(move |m| (*m, e.scenario.clone())))
        .collect()
}

/// A leader perturbation a panel offers: its kind as the scenario's JSON names it, its label,
/// and the values it starts with when picked (`None` for a replay, which only measured data
/// set up: [`Scenario::replaying_leader`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeaderChoice {
    /// The `kind` of the perturbation's JSON (`ornstein-uhlenbeck`).
    pub kind: &'static str,
    /// What the panel's menu says.
    pub label: &'static str,
    /// The perturbation as it starts when picked.
    pub preset: Option<Perturbation>,
}

/// The leader perturbations of a panel, in the order it lists them.
pub fn leader_choices() -> Vec<LeaderChoice> {
    let choice = |kind, label, preset| LeaderChoice {
        kind,
        label,
        preset,
    };
    vec![
        choice("none", "none", Some(Perturbation::None)),
        choice("ornstein-uhlenbeck", "OU noise", Some(figure7_noise())),
        choice(
            "pulse",
            "pulse",
            Some(Perturbation::Pulse {
                start: 400.0,
                depth: 3.0,
                duration: 10.0,
            }),
        ),
        choice("replay", "measured leader", None),
    ]
}

/// Scores an ensemble against `reference` (m/s per car; see [`analysis::paper_reference`]).
pub fn score(ensemble: &Ensemble, reference: &[f64]) -> Result<Table1Row, analysis::AnalysisError> {
    let s = analysis::score_seeds(&ensemble.runs.curves, reference)?;
    let c = analysis::concavity(&ensemble.mean, analysis::concavity::DEFAULT_FRONT)?;
    let paper = paper_values(ensemble.model);
    let cars: Vec<f64> = (1..=ensemble.mean.len()).map(|k| k as f64).collect();
    let fit = analysis::fit_exponential(&cars, &ensemble.mean)
        .ok()
        .map(|f| f.curve());
    Ok(Table1Row {
        model: ensemble.model,
        seeds: ensemble.runs.seeds.len(),
        rmse: s.mean_curve_errors.rmse,
        rmspe: s.mean_curve_errors.rmspe,
        rmspe_cars_2_n: s.mean_curve_errors.rmspe_from_car_2,
        rmse_per_seed_mean: s.rmse.mean,
        rmse_per_seed_sd: s.rmse.sd,
        rmspe_per_seed_mean: s.rmspe.mean,
        rmspe_per_seed_sd: s.rmspe.sd,
        rmspe_cars_2_n_per_seed: s.rmspe_from_car_2,
        verdict: c.verdict,
        curvature: c.curvature,
        curvature_se: c.curvature_se,
        concavity: c,
        fit,
        paper_rmse: paper.map(|p| p.0),
        paper_rmspe: paper.map(|p| p.1),
        collisions: ensemble.runs.total_collisions(),
        mean: ensemble.mean.clone(),
        sd: ensemble.sd.clone(),
    })
}

/// Runs one experiment over `seeds` and scores it against the paper's fit at cars 1..N.
pub fn table1_row(
    model: &str,
    scenario: &Scenario,
    seeds: &[u64],
) -> Result<Table1Row, ParamError> {
    let spec = ModelSpec::preset(model)?;
    let ensemble = run_ensemble(&spec, scenario, seeds)?;
    let reference = analysis::paper_reference(scenario.n_vehicles);
    score(&ensemble, &reference).map_err(|e| ParamError::new("analysis", e.to_string()))
}

/// Figure 8: the speed–spacing states of one follower behind a leader at constant speed
/// `leader_speed` (m/s), from a standstill start, every step from `duration`/5 to `duration`
/// (the start-up transient left out). Newell gives a single point, SDAM a 2D region.
pub fn follower_phase(
    spec: &ModelSpec,
    leader_speed: f64,
    duration: f64,
    seed: u64,
) -> Result<super::run::Trace, ParamError> {
    let from = duration / 5.0;
    let scenario = Scenario {
        leader_speed,
        duration,
        window: (from, duration),
        trajectory_interval: 0.0,
        ..figure8_scenario()
    };
    let mut r = super::run::run(spec, &scenario, seed)?;
    let mut trace = r.traces.remove(0);
    let skip = trace.window_start;
    trace.window_start = 0;
    trace.t.drain(..skip);
    trace.v.drain(..skip);
    trace.v_ahead.drain(..skip);
    trace.spacing.drain(..skip);
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_leader_choice_is_named_as_its_json_names_it() {
        for c in leader_choices() {
            if let Some(p) = &c.preset {
                let v = serde_json::to_value(p).unwrap();
                assert_eq!(v["kind"], c.kind, "{}", c.label);
            }
        }
        let replay = Perturbation::Replay {
            dt: 0.1,
            speeds: vec![1.0],
            start: 0.0,
        };
        let last = leader_choices().pop().unwrap();
        assert_eq!(serde_json::to_value(replay).unwrap()["kind"], last.kind);
        assert_eq!(last.preset, None);
    }

    #[test]
    fn figure8_is_a_button_but_not_a_table1_row() {
        let all = paper_experiments();
        let f8 = all.iter().find(|e| e.id == "figure8").unwrap();
        assert!(!f8.table1);
        assert_eq!(f8.scenario.n_vehicles, 2);
        assert_eq!(f8.scenario.trace_cars, vec![2]);
        assert_eq!(f8.scenario.perturbation, Perturbation::None);
        assert!(
            f8.description.contains("Newell and SDAM"),
            "{}",
            f8.description
        );
        assert!(all[0]
            .description
            .starts_with("2D-IDM, SDAM, KKW and Insensitive with 20 seeds"));
        assert!(!experiments().iter().any(|(m, _)| *m == "newell"));
    }

    #[test]
    fn the_reproduction_runs_section5_then_figure7() {
        let e = experiments();
        assert_eq!(e.len(), SECTION5_MODELS.len() + FIGURE7_MODELS.len());
        assert_eq!(e[0], ("2d-idm", Scenario::default()));
        assert_eq!(e[4], ("ovm", figure7_scenario()));
        assert_eq!(
            figure7_scenario().perturbation,
            Perturbation::OrnsteinUhlenbeck {
                sd: 0.1,
                correlation_time: 10.0
            }
        );
    }
}
