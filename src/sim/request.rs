//! An ensemble as a front end asks for it, checked once: the page's panels, the CLI's `std`
//! and `reproduce`, and Python's `std_curve` all build an [`EnsembleRequest`] and run only the
//! seeds its [`EnsembleRequest::check`] returns, so a request is refused by the same rule and
//! in the same words wherever it comes from.

use super::ensemble::checked_seeds;
use super::scenario::Scenario;
use crate::budget::{readable_number, Limit, Limits};
use crate::models::{ModelSpec, ParamError};

/// The largest first seed a JSON or JavaScript number holds exactly: 2^53 − 1. A saved lab
/// and the page give seeds as numbers, so their seeds stop here.
pub const MAX_JSON_SEED: u64 = 9_007_199_254_740_991;

/// `model`, `scenario` and `seeds` seeds from `first_seed`: one ensemble of std curves.
#[derive(Debug, Clone, Copy)]
pub struct EnsembleRequest<'a> {
    /// The model and its parameters.
    pub spec: &'a ModelSpec,
    /// The platoon, the leader and the window.
    pub scenario: &'a Scenario,
    /// The first seed; the ensemble runs first_seed, first_seed + 1, …
    pub first_seed: u64,
    /// How many seeds.
    pub seeds: u64,
}

impl EnsembleRequest<'_> {
    /// The request's seeds, once everything else holds: the model's parameters, the scenario
    /// within `limits`, the seed count (1 to [`Limits::seeds`]), seeds that do not pass
    /// 2^64 − 1, and the work within the budget (`what` names the request in that refusal:
    /// `std`, `panel 2`). Nothing the size of the request is allocated before the checks.
    pub fn check(&self, limits: &Limits, what: &str) -> Result<Vec<u64>, ParamError> {
        self.spec.validate()?;
        self.scenario.validate_within(self.spec, limits)?;
        seed_count(self.seeds as f64, limits)?;
        limits.check(what, &self.scenario.cost(self.spec, self.seeds))?;
        checked_seeds(self.first_seed, self.seeds)
    }
}

/// A number of seeds as a request gives it (a JSON number, a flag): a whole number from 1 to
/// [`Limits::seeds`], refused as `seeds` otherwise (above the limit by the budget's refusal,
/// which says why the limit is there and how to raise it).
pub fn seed_count(n: f64, limits: &Limits) -> Result<u64, ParamError> {
    if !(n.is_finite() && n.fract() == 0.0 && n >= 1.0) {
        return Err(ParamError::new(
            "seeds",
            format!(
                "{} is not allowed: the number of seeds is a whole number from 1 to {}",
                readable_number(n),
                limits.seeds
            ),
        ));
    }
    limits.check_count(Limit::Seeds, "seeds", n as u128)?;
    Ok(n as u64)
}

/// A first seed given as a JSON or JavaScript number: a whole number from 0 to
/// [`MAX_JSON_SEED`], refused as `seed` otherwise.
pub fn json_seed(seed: f64) -> Result<u64, ParamError> {
    if !(seed.is_finite() && seed.fract() == 0.0 && (0.0..=MAX_JSON_SEED as f64).contains(&seed)) {
        return Err(ParamError::new(
            "seed",
            format!(
                "{} is not allowed: a seed is a whole number from 0 to {MAX_JSON_SEED}",
                readable_number(seed)
            ),
        ));
    }
    Ok(seed as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(spec: &ModelSpec, scenario: &Scenario, first_seed: u64, seeds: u64) -> Vec<u64> {
        let r = EnsembleRequest {
            spec,
            scenario,
            first_seed,
            seeds,
        };
        r.check(&Limits::default(), "std").unwrap()
    }

    #[test]
    fn the_seeds_follow_the_first_and_the_count() {
        let spec = ModelSpec::preset("idm").unwrap();
        let scenario = Scenario::default();
        assert_eq!(request(&spec, &scenario, 7, 3), vec![7, 8, 9]);
        assert_eq!(
            request(&spec, &scenario, u64::MAX - 1, 2),
            vec![u64::MAX - 1, u64::MAX]
        );
    }

    #[test]
    fn each_part_of_a_request_is_refused_by_name() {
        let spec = ModelSpec::preset("idm").unwrap();
        let scenario = Scenario::default();
        let limits = Limits::default();
        let refused = |first_seed, seeds, scenario: &Scenario| {
            EnsembleRequest {
                spec: &spec,
                scenario,
                first_seed,
                seeds,
            }
            .check(&limits, "std")
            .unwrap_err()
        };
        let e = refused(1, 0, &scenario);
        assert_eq!(e.parameter, "seeds");
        assert_eq!(
            e.message,
            "0 is not allowed: the number of seeds is a whole number from 1 to 1000"
        );
        let e = refused(1, 1001, &scenario);
        assert_eq!(e.parameter, "seeds");
        assert_eq!(
            e.message,
            "1001 seeds is more than the limit of 1000 seeds (1000 seeds put the s.d. over seeds \
             within about 2 % of its value); to raise it: --limit seeds=N"
        );
        // Wrapping past 2^64 − 1 would run seeds 0, 1, … again.
        let e = refused(u64::MAX, 2, &scenario);
        assert_eq!(e.parameter, "seed");
        assert!(
            e.message.contains("may be at most 18446744073709551614"),
            "{}",
            e.message
        );
        let long = Scenario {
            duration: 1e5,
            window: (0.0, 1e5),
            trajectory_interval: 0.0,
            trace_cars: Vec::new(),
            ..Scenario::default()
        };
        let e = refused(1, 1000, &long);
        assert_eq!(e.parameter, "std");
        assert!(e.message.contains("vehicle-updates"), "{}", e.message);
        let few = Limits {
            seeds: 4,
            ..Limits::default()
        };
        assert_eq!(few.get(Limit::Seeds), 4);
        assert_eq!(
            seed_count(5.0, &few).unwrap_err().message,
            "5 seeds is more than the limit of 4 seeds (lowered from the default of 1000); to \
             raise it: --limit seeds=N"
        );
    }

    #[test]
    fn a_json_seed_is_whole_and_exact_in_a_double() {
        assert_eq!(json_seed(0.0).unwrap(), 0);
        assert_eq!(json_seed(MAX_JSON_SEED as f64).unwrap(), MAX_JSON_SEED);
        for bad in [-1.0, 0.5, f64::NAN, f64::INFINITY, 2f64.powi(53)] {
            let e = json_seed(bad).unwrap_err();
            assert_eq!(e.parameter, "seed");
            assert!(e
                .message
                .ends_with("a seed is a whole number from 0 to 9007199254740991"));
        }
        assert_eq!(
            seed_count(2.5, &Limits::default()).unwrap_err().parameter,
            "seeds"
        );
    }
}
