//! A calibration's report (the CLI's `--json`, Python's dict, the page's result) and the
//! trajectory objective's gap series of the best set(s).

use super::trajectory::TrajectoryProblem;
use super::{
    BestReport, Calibration, CalibrationReport, FollowerReport, FollowerStage, GapSeries, Kind,
    Problem,
};
use crate::models::ModelSpec;
use crate::sim::Threads;
use std::collections::BTreeMap;

/// A fitted follower: its stage's problem, values, value and evaluations.
struct Fitted {
    problem: Problem,
    values: Vec<f64>,
    value: f64,
    fit: Option<super::TrajectoryErrors>,
    evaluations: usize,
}

impl Calibration {
    fn named(&self, values: &[f64]) -> BTreeMap<String, f64> {
        self.problem
            .space
            .names()
            .into_iter()
            .map(String::from)
            .zip(values.iter().copied())
            .collect()
    }

    /// Per-follower: every follower fitted so far (the current one with its best so far).
    fn fitted(&self) -> Vec<Fitted> {
        let Some(pf) = &self.per_follower else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for (i, f) in pf.done.iter().enumerate() {
            let stage = FollowerStage {
                follower: i + 1,
                ahead: pf.done[..i].iter().map(|d| d.values.clone()).collect(),
            };
            let Ok(problem) = pf.base.at_stage(&stage) else {
                continue;
            };
            out.push(Fitted {
                fit: f.evaluation.as_ref().and_then(|e| e.fit),
                problem,
                values: f.values.clone(),
                value: f.value,
                evaluations: f.evaluations,
            });
        }
        if let Some(best) = self.best() {
            out.push(Fitted {
                problem: self.problem.clone(),
                values: best.params.iter().map(|p| p.1).collect(),
                value: best.value,
                fit: best.evaluation.and_then(|e| e.fit),
                evaluations: self.optimizer.evaluations(),
            });
        }
        out
    }

    /// The models of the fitted followers, first follower first.
    fn follower_specs(&self, fitted: &[Fitted]) -> Vec<ModelSpec> {
        fitted
            .iter()
            .filter_map(|f| self.problem.space.apply(&self.spec_base(), &f.values).ok())
            .collect()
    }

    fn spec_base(&self) -> ModelSpec {
        self.request.spec.clone()
    }

    fn trajectory(problem: &Problem) -> Option<&TrajectoryProblem> {
        match &problem.kind {
            Kind::Trajectory(t) => Some(t),
            Kind::Std(_) => None,
        }
    }

    /// The report: the best set with its scores (evaluated again if it was told without its
    /// evaluation), per follower for `sets` per-follower, the re-check and the history.
    /// `seconds` is 0 for the caller to fill.
    pub fn report(&self, threads: Threads) -> Option<CalibrationReport> {
        let sets = Self::trajectory(&self.problem).map(|t| t.objective.sets.name());
        if let Some(pf) = &self.per_follower {
            let fitted = self.fitted();
            if fitted.is_empty() {
                return None;
            }
            let followers: Vec<FollowerReport> = fitted
                .iter()
                .enumerate()
                .map(|(i, f)| FollowerReport {
                    follower: i + 1,
                    car: i + 2,
                    params: self.named(&f.values),
                    value: f.value,
                    fit: f.fit.or_else(|| f.problem.evaluate(&f.values, threads).fit),
                    check: f.problem.check(&f.values),
                    evaluations: f.evaluations,
                })
                .collect();
            let base = Self::trajectory(&pf.base)?;
            let (value, fit, check) = if fitted.len() == pf.followers {
                let specs = self.follower_specs(&fitted);
                let fit = base.errors_each(&specs, &base.fit);
                let check = base.check.as_ref().map(|w| base.errors_each(&specs, w));
                (fit.value(base.objective.metric), Some(fit), check)
            } else {
                (f64::NAN, None, None)
            };
            return Some(CalibrationReport {
                model: self.request.spec.id(),
                objective: self.request.objective.name(),
                sets,
                followers: Some(followers),
                evaluations: self.evaluations(),
                seconds: 0.0,
                best: BestReport {
                    params: BTreeMap::new(),
                    value,
                    rmse: None,
                    rmspe: None,
                    fit,
                    check,
                    score: None,
                },
                recheck: None,
                history: self.history(),
            });
        }
        let best = self.best()?;
        let values: Vec<f64> = best.params.iter().map(|p| p.1).collect();
        let eval = best
            .evaluation
            .clone()
            .unwrap_or_else(|| self.problem.evaluate(&values, threads));
        Some(CalibrationReport {
            model: self.request.spec.id(),
            objective: self.request.objective.name(),
            sets,
            followers: None,
            evaluations: self.evaluations(),
            seconds: 0.0,
            best: BestReport {
                params: self.named(&values),
                value: best.value,
                rmse: eval.std.as_ref().map(|s| s.rmse),
                rmspe: eval.std.as_ref().map(|s| s.rmspe),
                fit: eval.fit,
                check: self.problem.check(&values),
                score: eval.std,
            },
            recheck: self.recheck(threads),
            history: self.history(),
        })
    }

    /// Trajectory objective: the best set's simulated gap against the measured one on the fit
    /// and check windows — every follower with the shared set, or each fitted follower with its
    /// own (per-follower). None for the std curve or before the first tell.
    pub fn gap_series(&self) -> Option<GapSeries> {
        let specs = match &self.per_follower {
            Some(_) => self.follower_specs(&self.fitted()),
            None => {
                let best = self.best()?;
                let spec = best.spec(&self.request.spec);
                let n = Self::trajectory(&self.problem)?.followers();
                vec![spec; n]
            }
        };
        if specs.is_empty() {
            return None;
        }
        let base = match &self.per_follower {
            Some(pf) => Self::trajectory(&pf.base)?,
            None => Self::trajectory(&self.problem)?,
        };
        Some(GapSeries {
            cars: (2..specs.len() + 2).collect(),
            fit: base.gap_window(&specs, &base.fit),
            check: base.check.as_ref().map(|w| base.gap_window(&specs, w)),
        })
    }
}
