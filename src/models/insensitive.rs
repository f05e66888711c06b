//! The Insensitive model (Jiang et al. 2015), paper Section 5.4. d is the front-to-front spacing.
//! Inside the 2D region R of the speed–spacing plane a driver with |Δv| < Δv_c ignores the
//! spacing and lets the acceleration drift: a(t+Δt) = max(min(a(t) + ξ, 0.1), −0.1), ξ uniform in
//! [−0.02, 0.02] (eq. 21), a(t) the acceleration applied in the previous step; inside R with
//! |Δv| ≥ Δv_c: dv/dt = λΔv (eq. 22); outside R: the FVDM with V(d) = max(min(v_max,
//! 0.7(d − 6)), 0). A car with d ≤ 6 m is held (v = 0). [`InsensitiveDrivers`] holds a(t).
//! R: v ≤ 1.2(d − 6), v ≥ min(max(0.3(d − 6.8), 0.57(d − 9)), 0.35d + 3.3), 0 ≤ v ≤ v_max.

use super::math::{max_to_branchless, min_to_branchless, pick_branchless};
use super::params::{model_params, try_filled, ParamError};
use super::{
    ballistic, leader_speed, CarFollowing, DriverState, EngineRng, LeaderCommand, PlatoonState,
};
use rand::RngExt;

model_params! {
    /// Insensitive-model parameters; defaults from the paper's Section 5.4
    /// (docs/MODELS.md#insensitive).
    pub struct InsensitiveParams {
        /// κ, FVDM sensitivity to the optimal velocity (outside R)
        kappa: "1/s" = 0.4, [0.01, 10.0];
        /// λ, sensitivity to the speed difference (eq. 22 and the FVDM)
        lambda: "1/s" = 0.35, [0.0, 10.0];
        /// v_max, maximum speed
        v_max: "m/s" = 30.0, [0.5, 100.0];
        /// slope of the OV function V(d) = min(v_max, slope·(d − d_hold))
        ov_slope: "1/s" = 0.7, [0.01, 10.0];
        /// d_hold, spacing at or below which the car is held at v = 0 (and V = 0)
        d_hold: "m" = 6.0, [0.5, 50.0];
        /// upper edge of R: v = r_up_slope·(d − d_hold)
        r_up_slope: "1/s" = 1.2, [0.0, 10.0];
        /// lower edge of R, first line: v = r_lo1_slope·(d − r_lo1_d)
        r_lo1_slope: "1/s" = 0.3, [0.0, 10.0];
        /// lower edge of R, first line's spacing offset
        r_lo1_d: "m" = 6.8, [0.0, 100.0];
        /// lower edge of R, second line: v = r_lo2_slope·(d − r_lo2_d)
        r_lo2_slope: "1/s" = 0.57, [0.0, 10.0];
        /// lower edge of R, second line's spacing offset
        r_lo2_d: "m" = 9.0, [0.0, 100.0];
        /// lower edge of R, cap line: v = r_cap_slope·d + r_cap_v
        r_cap_slope: "1/s" = 0.35, [0.0, 10.0];
        /// lower edge of R, cap line's intercept
        r_cap_v: "m/s" = 3.3, [-100.0, 100.0];
        /// smallest Δv_c (Δv_c = min(max(dvc_min, dvc_slope·v + dvc_offset), dvc_max))
        dvc_min: "m/s" = 0.6, [0.0, 20.0];
        /// growth of Δv_c with speed
        dvc_slope: "1" = 0.054, [0.0, 10.0];
        /// offset of Δv_c
        dvc_offset: "m/s" = 0.15, [-20.0, 20.0];
        /// largest Δv_c
        dvc_max: "m/s" = 1.0, [0.0, 20.0];
        /// half-width of the uniform acceleration kick ξ (eq. 21)
        xi: "m/s²" = 0.02, [0.0, 5.0];
        /// bound on the drifting acceleration (eq. 21)
        a_bound: "m/s²" = 0.1, [0.0, 5.0];
        /// vehicle length, used only to report collisions (spacing below it)
        l_veh: "m" = 5.0, [0.5, 30.0];
        /// Δt, time step
        dt: "s" = 0.1, [0.001, 1.0];
    }
}

impl InsensitiveParams {
    /// Cross-parameter checks the per-parameter ranges cannot express.
    pub fn check_region(&self) -> Result<(), ParamError> {
        if self.dvc_min > self.dvc_max {
            return Err(ParamError::new(
                "dvc_min",
                format!(
                    "dvc_min ({}) must not exceed dvc_max ({})",
                    self.dvc_min, self.dvc_max
                ),
            ));
        }
        Ok(())
    }
}

/// What an Insensitive driver remembers: the acceleration it applied in the last step, a(t) of
/// eq. (21), which the drift inside R starts from.
#[derive(Debug, Clone, PartialEq)]
pub struct InsensitiveDrivers {
    /// a(t) per car, m/s² (0 at the start).
    pub last_a: Vec<f64>,
}

impl DriverState for InsensitiveDrivers {
    fn for_cars(n: usize) -> Result<Self, ParamError> {
        Ok(InsensitiveDrivers {
            last_a: try_filled(n, 0.0, "the drivers' last accelerations")?,
        })
    }
}

/// The Insensitive model with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Insensitive {
    /// The parameters.
    pub params: InsensitiveParams,
}

impl Insensitive {
    /// The model with these parameters.
    pub fn new(params: InsensitiveParams) -> Self {
        Insensitive { params }
    }

    /// V(d) = max(min(v_max, 0.7(d − 6)), 0).
    #[inline(always)]
    pub fn optimal_velocity(&self, d: f64) -> f64 {
        let p = &self.params;
        max_to_branchless(min_to_branchless(p.ov_slope * (d - p.d_hold), p.v_max), 0.0)
    }

    /// Whether (d, v) lies in the region R.
    #[inline(always)]
    pub fn in_region(&self, d: f64, v: f64) -> bool {
        let p = &self.params;
        let upper = p.r_up_slope * (d - p.d_hold);
        let lower = min_to_branchless(
            max_to_branchless(
                p.r_lo1_slope * (d - p.r_lo1_d),
                p.r_lo2_slope * (d - p.r_lo2_d),
            ),
            p.r_cap_slope * d + p.r_cap_v,
        );
        v >= 0.0 && v <= p.v_max && v <= upper && v >= lower
    }

    /// Δv_c = min(max(0.6, 0.054·v + 0.15), 1.0).
    #[inline(always)]
    pub fn dv_threshold(&self, v: f64) -> f64 {
        let p = &self.params;
        min_to_branchless(
            max_to_branchless(p.dvc_slope * v + p.dvc_offset, p.dvc_min),
            p.dvc_max,
        )
    }
}

impl CarFollowing for Insensitive {
    type Drivers = InsensitiveDrivers;
    fn dt(&self) -> f64 {
        self.params.dt
    }
    /// Cars stand d_hold apart: the largest spacing at which V(d) = 0.
    fn standing_spacing(&self) -> f64 {
        self.params.d_hold
    }
    fn vehicle_length(&self) -> f64 {
        self.params.l_veh
    }
    fn max_speed(&self) -> f64 {
        self.params.v_max
    }
    fn is_stochastic(&self) -> bool {
        true
    }
    /// Δv_c's bounds in order ([`InsensitiveParams::check_region`]).
    fn check(&self) -> Result<(), ParamError> {
        self.params.check_region()
    }
    /// One step, followers from the back. Every follower draws one uniform per step (used only
    /// when eq. 21 applies), and all three rules are evaluated and one selected: the choice
    /// between them is data-dependent and would otherwise cost mispredicted branches (so the
    /// clamps and choices here are the `_branchless` ones, which in wasm are no branch either).
    /// The leader uses the FVDM on an empty road, κ(v_max − v).
    #[inline(always)]
    fn step(
        &self,
        pl: &mut PlatoonState<InsensitiveDrivers>,
        leader: LeaderCommand,
        rng: &mut EngineRng,
    ) {
        let p = &self.params;
        let n = pl.x.len();
        let (x, v, acc) = (&mut pl.x[..n], &mut pl.v[..n], &mut pl.drivers.last_a[..n]);
        let inv_dt = 1.0 / p.dt;
        for k in (1..n).rev() {
            let d = x[k - 1] - x[k];
            let v_old = v[k];
            let dv = v[k - 1] - v_old;
            let xi = (2.0 * rng.random::<f64>() - 1.0) * p.xi;
            // Eq. (21).
            let drift = min_to_branchless(max_to_branchless(acc[k] + xi, -p.a_bound), p.a_bound);
            let sensitive = p.lambda * dv; // eq. (22)
            let fvdm = p.kappa * (self.optimal_velocity(d) - v_old) + p.lambda * dv;
            // Inside R the speed difference, which the noise moves across Δv_c, decides.
            let inside = pick_branchless(dv.abs() < self.dv_threshold(v_old), drift, sensitive);
            let a = if self.in_region(d, v_old) {
                inside
            } else {
                fvdm
            };
            let (mut x_new, mut v_new) = (x[k], v_old);
            ballistic(&mut x_new, &mut v_new, a, p.dt);
            // d ≤ d_hold: the car is held at v = 0.
            let held = d <= p.d_hold;
            x[k] = if held { x[k] } else { x_new };
            v[k] = if held {
                0.0
            } else {
                min_to_branchless(v_new, p.v_max)
            };
            acc[k] = (v[k] - v_old) * inv_dt;
        }
        if n > 0 {
            let v0 = v[0];
            let v1 = leader_speed(v0 + p.kappa * (p.v_max - v0) * p.dt, leader);
            x[0] += 0.5 * (v0 + v1) * p.dt;
            v[0] = v1;
            acc[0] = (v1 - v0) * inv_dt;
        }
    }
}
