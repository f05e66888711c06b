//! What a scenario costs the budget ([`crate::budget`]): the work and the recorded samples of
//! runs of it, computed from its numbers before anything is allocated.

use super::Scenario;
use crate::budget::Cost;
use crate::models::ModelSpec;

impl Scenario {
    /// `runs` runs of this scenario of `spec` as [`super::run_ensemble`] does them: every run
    /// costs cars × steps and keeps its std curve; the first also records the scenario's
    /// trajectories and traces. Computed from the scenario's numbers only, valid or not, in
    /// `u128` with saturating arithmetic (no request overflows its own estimate).
    pub fn cost(&self, spec: &ModelSpec, runs: u64) -> Cost {
        let dt = spec.dt();
        let runs = runs as u128;
        let cars = self.n_vehicles as u128;
        let steps = self.steps(dt) as u128;
        let recorded = if runs == 0 {
            0
        } else {
            (self.trajectory_samples(dt) as u128)
                .saturating_mul(cars)
                .saturating_add((self.trace_cars.len() as u128).saturating_mul(steps + 1))
        };
        Cost {
            runs,
            vehicle_updates: runs.saturating_mul(cars).saturating_mul(steps),
            samples: recorded.saturating_add(runs.saturating_mul(cars)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::{Limit, Limits};

    fn idm() -> ModelSpec {
        ModelSpec::preset("idm").unwrap()
    }

    #[test]
    fn cost_counts_runs_cars_steps_and_recorded_samples() {
        // The paper's scenario: 95 cars, 1500 s at dt 0.1 = 15000 steps, trajectories every
        // 1 s = 1501 samples, one traced car recording 15001 samples.
        let s = Scenario {
            trajectory_interval: 1.0,
            trace_cars: vec![2],
            ..Scenario::default()
        };
        let c = s.cost(&idm(), 20);
        assert_eq!(c.runs, 20);
        assert_eq!(c.vehicle_updates, 20 * 95 * 15_000);
        assert_eq!(c.samples, 1501 * 95 + 15_001 + 20 * 95);
        assert_eq!(s.cost(&idm(), 0), Cost::default());
        assert_eq!((c + c).vehicle_updates, 2 * c.vehicle_updates);
        assert_eq!(c.times(3), c + c + c);
        assert_eq!([c, c].into_iter().sum::<Cost>(), c + c);
        assert!((c.seconds(1.5e8) - 0.19).abs() < 1e-9);
    }

    #[test]
    fn huge_requests_saturate_instead_of_overflowing() {
        let s = Scenario {
            n_vehicles: usize::MAX,
            duration: f64::INFINITY,
            trajectory_interval: 1e-9,
            ..Scenario::default()
        };
        let c = s.cost(&idm(), u64::MAX).times(u64::MAX);
        assert_eq!(c.vehicle_updates, u128::MAX);
        assert!(Limits::default().check("std", &c).is_err());
        let c = Scenario::default().cost(&idm(), 9_223_372_036_854_775_808);
        assert_eq!(
            c.vehicle_updates,
            9_223_372_036_854_775_808u128 * 95 * 15_000
        );
    }

    #[test]
    fn check_refuses_above_each_limit_and_names_size_limit_and_flag() {
        let l = Limits::default();
        // 100 000 cars × 2 steps × 100 000 seeds = 2·10^10 updates: at the limit, accepted by
        // the work check; its 10^10 per-seed std values are refused by the samples limit.
        let s = Scenario {
            n_vehicles: 100_000,
            duration: 0.2,
            window: (0.0, 0.2),
            trajectory_interval: 0.0,
            ..Scenario::default()
        };
        let c = s.cost(&idm(), 100_000);
        assert_eq!(c.vehicle_updates, 20_000_000_000);
        let e = l.check("std", &c).unwrap_err();
        assert_eq!(e.limit, Limit::Samples);
        let m = e.to_string();
        assert!(m.starts_with("std: 1e10 recorded samples"), "{m}");
        assert!(m.contains("limit of 10000000 recorded samples"), "{m}");
        assert!(m.contains("--limit samples=N"), "{m}");
        // One more seed is over the work limit too, which is checked first.
        let e = l.check("std", &s.cost(&idm(), 100_001)).unwrap_err();
        assert_eq!(e.limit, Limit::Updates);
        assert!(
            e.to_string().contains(
                "std: 20000200000 vehicle-updates (100001 runs; about 2 min on one core) is more \
                 than the limit of 2e10 vehicle-updates"
            ),
            "{e}"
        );
        let mut raised = l;
        raised.apply("updates=1e11").unwrap();
        raised.apply("samples=20000000000").unwrap();
        assert!(raised.check("std", &c).is_ok());
    }
}
