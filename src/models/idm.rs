//! Intelligent driver model (Treiber, Hennecke & Helbing 2000), written as the paper's eq. (11)
//! with a constant desired time gap T:
//! a = a_max·(1 − (v/v_max)⁴ − ((d0 + v·T − v·Δv/(2√(a_max·b))) / d)²), d the bumper gap.
//! As in eq. (11), the desired gap is not clipped at d0 when the car ahead is faster.

use super::math::max_to;
use super::params::model_params;
use super::{AccelerationModel, AccelerationStep, StepBasics};

/// Smallest gap the IDM formula is evaluated at, so that an overlap (a reported collision)
/// gives a large finite braking instead of a division by zero.
pub const MIN_GAP: f64 = 1e-6;

model_params! {
    /// IDM parameters: the paper's 2D-IDM values with a constant T = 1.5 s (docs/MODELS.md#idm).
    pub struct IdmParams {
        /// v_max, desired (maximum) speed: 120 km/h
        v_max: "m/s" = 120.0 / 3.6, [0.5, 100.0], km_h;
        /// a_max, maximum acceleration
        a_max: "m/s²" = 0.6, [0.01, 10.0];
        /// b, comfortable deceleration
        b: "m/s²" = 2.0, [0.01, 20.0];
        /// d0, jam gap
        d0: "m" = 1.5, [0.0, 20.0];
        /// T, desired time gap
        t: "s" = 1.5, [0.0, 10.0];
        /// L_veh, vehicle length
        l_veh: "m" = 5.0, [0.5, 30.0];
        /// Δt, time step
        dt: "s" = 0.1, [0.001, 1.0];
    }
}

/// Eq. (11)'s constants for one parameter set. v/v_max and v·Δv/(2√(a_max·b)) are taken as
/// products with the reciprocals 1/v_max and 1/(2√(a_max·b)), computed here once: one division
/// per car (by the gap) instead of three, divisions being the run loop's bottleneck (the
/// numbers differ from the quotients' in the last bits, on every target alike).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eq11 {
    a_max: f64,
    d0: f64,
    inv_v_max: f64,
    inv_2_sqrt_ab: f64,
}

impl Eq11 {
    /// The constants of v_max, a_max, b and d0.
    pub fn new(v_max: f64, a_max: f64, b: f64, d0: f64) -> Self {
        Eq11 {
            a_max,
            d0,
            inv_v_max: 1.0 / v_max,
            inv_2_sqrt_ab: 0.5 / (a_max * b).sqrt(),
        }
    }

    /// Eq. (11) for one car: `t` the desired time gap, `gap` bumper to bumper, `dv` =
    /// v_ahead − v.
    #[inline(always)]
    pub fn acceleration(&self, t: f64, gap: f64, v: f64, dv: f64) -> f64 {
        let r = v * self.inv_v_max;
        let r2 = r * r;
        let s_star = self.d0 + v * t - v * dv * self.inv_2_sqrt_ab;
        let q = s_star / max_to(gap, MIN_GAP);
        self.a_max * (1.0 - r2 * r2 - q * q)
    }
}

/// Eq. (11) on an empty road, a_max·(1 − (v/v_max)⁴): the leader's free-road rule of the IDM
/// and the 2D-IDM.
#[inline(always)]
pub fn idm_free_acceleration(v_max: f64, a_max: f64, v: f64) -> f64 {
    let r = v / v_max;
    a_max * (1.0 - r * r * r * r)
}

/// IDM with its parameters (read with [`Idm::params`]: they are fixed with the model, so the
/// constants derived from them cannot go stale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Idm {
    params: IdmParams,
    eq11: Eq11,
}

impl Idm {
    /// The model with these parameters.
    pub fn new(params: IdmParams) -> Self {
        let eq11 = Eq11::new(params.v_max, params.a_max, params.b, params.d0);
        Idm { params, eq11 }
    }

    /// Closed-form equilibrium gap: s_e(v) = (d0 + v·T) / √(1 − (v/v_max)⁴).
    pub fn equilibrium_gap(&self, v: f64) -> f64 {
        let p = &self.params;
        (p.d0 + v * p.t) / (1.0 - (v / p.v_max).powi(4)).sqrt()
    }
}

impl AccelerationModel for Idm {
    #[inline(always)]
    fn acceleration(&self, spacing: f64, v: f64, v_ahead: f64) -> f64 {
        let p = &self.params;
        self.eq11
            .acceleration(p.t, spacing - p.l_veh, v, v_ahead - v)
    }
    #[inline(always)]
    fn free_acceleration(&self, v: f64) -> f64 {
        idm_free_acceleration(self.params.v_max, self.params.a_max, v)
    }
    fn length(&self) -> f64 {
        self.params.l_veh
    }
}

impl AccelerationStep for Idm {
    #[inline(always)]
    fn basics(&self) -> StepBasics {
        StepBasics {
            dt: self.params.dt,
            standing_spacing: self.params.l_veh + self.params.d0,
            max_speed: self.params.v_max,
        }
    }
}
