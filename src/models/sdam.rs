//! Stochastic desired acceleration model (Laval, Toth & Zhou 2014) in Newell's (2002) framework,
//! paper eq. (13)–(16). One step lasts τ:
//! x_n(t) = min(x_n(t−τ) + max(min(ξ, v_max·τ), 0), x_ahead(t−τ) − δ)   (13)
//! v_n(t) = (x_n(t) − x_n(t−τ)) / τ                                       (14)
//! ξ ~ Normal(E, V) with E = v_max·τ − (1 − e^{−βτ})(v_max − v_n(t−τ))/β  (15)
//! and V = σ²/(2β³)·(e^{−βτ}(4 − e^{−βτ}) + 2βτ − 3)                     (16).
//! δ is the position difference at jam (docs/MODELS.md#sdam), so cars stand δ apart and the
//! collision spacing is δ. With σ = 0 this is the deterministic Newell model. One ξ per vehicle
//! per τ.

use super::math::{max_to, min_to, min_to_branchless};
use super::normal::standard_normal;
use super::params::model_params;
use super::{leader_speed, CarFollowing, EngineRng, LeaderCommand, PlatoonState};

model_params! {
    /// SDAM parameters; defaults from the paper's Section 5.2.
    pub struct SdamParams {
        /// v_max, maximum speed: 120 km/h
        v_max: "m/s" = 120.0 / 3.6, [0.5, 100.0], km_h;
        /// β, inverse relaxation time of the desired acceleration
        beta: "1/s" = 0.03, [1e-6, 10.0];
        /// σ, noise intensity (σ² is the diffusion coefficient in m²/s³)
        sigma: "m/s^1.5" = 0.9, [0.0, 20.0];
        /// δ, jam spacing (position difference of stopped cars)
        delta: "m" = 1.5, [0.0, 50.0];
        /// τ, wave trip time and time step
        tau: "s" = 1.2, [0.01, 10.0];
    }
}

impl SdamParams {
    /// Newell (2002): SDAM's parameters with σ = 0.
    pub fn newell() -> Self {
        SdamParams {
            sigma: 0.0,
            ..SdamParams::default()
        }
    }
}

/// SDAM (or Newell with σ = 0) with its parameters and the per-step constants of eq. (15)–(16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sdam {
    /// The parameters.
    pub params: SdamParams,
    /// (1 − e^{−βτ})/β: how much of the speed deficit is kept over one τ, eq. (15).
    relax: f64,
    /// √V of eq. (16).
    sd: f64,
}

impl Sdam {
    /// The model with these parameters (the per-step constants of eq. (15)–(16) precomputed).
    pub fn new(params: SdamParams) -> Self {
        let (b, tau) = (params.beta, params.tau);
        let u = b * tau;
        let relax = -libm::expm1(-u) / b;
        // Eq. (16); for small βτ its terms cancel, so use the series σ²(τ³/3 − βτ⁴/4).
        let var = if u < 1e-3 {
            params.sigma * params.sigma * (tau * tau * tau / 3.0 - b * tau.powi(4) / 4.0)
        } else {
            let e = libm::exp(-u);
            params.sigma * params.sigma / (2.0 * b * b * b) * (e * (4.0 - e) + 2.0 * u - 3.0)
        };
        Sdam {
            params,
            relax,
            sd: var.max(0.0).sqrt(),
        }
    }

    /// E[ξ] of eq. (15) for a car whose speed over the last τ was `v`.
    #[inline(always)]
    pub fn mean_advance(&self, v: f64) -> f64 {
        self.params.v_max * self.params.tau - self.relax * (self.params.v_max - v)
    }

    /// √V[ξ] of eq. (16).
    pub fn advance_sd(&self) -> f64 {
        self.sd
    }
}

impl CarFollowing for Sdam {
    type Drivers = ();
    fn dt(&self) -> f64 {
        self.params.tau
    }
    fn standing_spacing(&self) -> f64 {
        self.params.delta
    }
    fn vehicle_length(&self) -> f64 {
        self.params.delta
    }
    fn max_speed(&self) -> f64 {
        self.params.v_max
    }
    fn is_stochastic(&self) -> bool {
        self.params.sigma > 0.0
    }
    /// One τ: followers from the back by eq. (13)–(14), one standard normal each (none when
    /// σ = 0); the leader advances by E[ξ] without noise, capped by its command.
    #[inline(always)]
    fn step(&self, p: &mut PlatoonState, leader: LeaderCommand, rng: &mut EngineRng) {
        let (tau, delta) = (self.params.tau, self.params.delta);
        let max_advance = self.params.v_max * tau;
        let noisy = self.sd > 0.0;
        let n = p.x.len();
        let (x, v) = (&mut p.x[..n], &mut p.v[..n]);
        for k in (1..n).rev() {
            let mut xi = self.mean_advance(v[k]);
            if noisy {
                let z = standard_normal(rng);
                xi += self.sd * z;
            }
            // Whether the free advance or the car ahead limits is decided by the noise.
            let x_new = min_to_branchless(
                x[k] + max_to(min_to(xi, max_advance), 0.0),
                x[k - 1] - delta,
            );
            // A car already closer than δ (only possible if a user starts it so) stays put.
            let x_new = max_to(x_new, x[k]);
            v[k] = (x_new - x[k]) / tau;
            x[k] = x_new;
        }
        if n > 0 {
            let free = self.mean_advance(v[0]).clamp(0.0, max_advance) / tau;
            let v1 = leader_speed(free, leader);
            x[0] += v1 * tau;
            v[0] = v1;
        }
    }
}
