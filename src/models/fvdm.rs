//! Full velocity difference model (Jiang, Wu & Zhu 2001):
//! dv/dt = κ·(V(Δx) − v) + λ·Δv, with the OVM's Helbing–Tilch function V
//! (docs/MODELS.md#fvdm).

use super::ovm::OptimalVelocity;
use super::params::model_params;
use super::{AccelerationModel, AccelerationStep, StepBasics};

model_params! {
    /// FVDM parameters; defaults of Helbing & Tilch (1998) for V, of Jiang, Wu & Zhu (2001) for κ
    /// and λ.
    pub struct FvdmParams {
        /// V1, offset of the OV function
        v1: "m/s" = 6.75, [0.0, 60.0];
        /// V2, amplitude of the OV function
        v2: "m/s" = 7.91, [0.0, 60.0];
        /// C1, slope of the OV function
        c1: "1/m" = 0.13, [0.001, 10.0];
        /// C2, shift of the OV function
        c2: "1" = 1.57, [-10.0, 10.0];
        /// l_c, vehicle length
        l_c: "m" = 5.0, [0.5, 30.0];
        /// κ, sensitivity to the optimal velocity
        kappa: "1/s" = 0.41, [0.01, 10.0];
        /// λ, sensitivity to the speed difference Δv
        lambda: "1/s" = 0.5, [0.0, 10.0];
        /// Δt, time step
        dt: "s" = 0.1, [0.001, 1.0];
    }
}

/// FVDM with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fvdm {
    /// The parameters.
    pub params: FvdmParams,
    ov: OptimalVelocity,
}

impl Fvdm {
    /// The model with these parameters.
    pub fn new(params: FvdmParams) -> Self {
        let ov = OptimalVelocity {
            v1: params.v1,
            v2: params.v2,
            c1: params.c1,
            c2: params.c2,
            l_c: params.l_c,
        };
        Fvdm { params, ov }
    }
}

impl AccelerationModel for Fvdm {
    #[inline(always)]
    fn acceleration(&self, spacing: f64, v: f64, v_ahead: f64) -> f64 {
        self.params.kappa * (self.ov.speed(spacing) - v) + self.params.lambda * (v_ahead - v)
    }
    #[inline(always)]
    fn free_acceleration(&self, v: f64) -> f64 {
        self.params.kappa * (self.ov.max_speed() - v)
    }
    fn length(&self) -> f64 {
        self.params.l_c
    }
}

impl AccelerationStep for Fvdm {
    #[inline(always)]
    fn basics(&self) -> StepBasics {
        StepBasics {
            dt: self.params.dt,
            standing_spacing: self.ov.standing_headway(),
            max_speed: self.ov.max_speed(),
        }
    }
}
