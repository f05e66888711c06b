//! Optimal velocity model (Bando et al. 1995): dv/dt = κ·(V(Δx) − v), with the optimal velocity
//! function of Helbing & Tilch (1998) on the headway Δx (front-to-front spacing):
//! V(Δx) = V1 + V2·tanh(C1·(Δx − l_c) − C2). Parameters as in Jiang et al. (2014)
//! (docs/MODELS.md#ovm).

use super::math::tanh;
use super::params::model_params;
use super::{AccelerationModel, AccelerationStep, StepBasics};

model_params! {
    /// OVM parameters; defaults of Helbing & Tilch (1998), as in Jiang et al. (2014).
    pub struct OvmParams {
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
        /// κ, sensitivity (inverse relaxation time)
        kappa: "1/s" = 0.85, [0.01, 10.0];
        /// Δt, time step
        dt: "s" = 0.1, [0.001, 1.0];
    }
}

/// The Helbing–Tilch optimal velocity function, shared by OVM and FVDM.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalVelocity {
    /// V1, offset of the OV function, m/s.
    pub v1: f64,
    /// V2, amplitude of the OV function, m/s.
    pub v2: f64,
    /// C1, slope of the OV function, 1/m.
    pub c1: f64,
    /// C2, shift of the OV function (dimensionless).
    pub c2: f64,
    /// l_c, vehicle length, m.
    pub l_c: f64,
}

impl OptimalVelocity {
    /// V(Δx) = V1 + V2·tanh(C1(Δx − l_c) − C2), Δx the headway (front to front).
    #[inline(always)]
    pub fn speed(&self, headway: f64) -> f64 {
        self.v1 + self.v2 * tanh(self.c1 * (headway - self.l_c) - self.c2)
    }

    /// Headway where V = 0: the standing spacing (7.32 m with the paper's values).
    pub fn standing_headway(&self) -> f64 {
        let r = (-self.v1 / self.v2).clamp(-1.0 + 1e-12, 1.0 - 1e-12);
        self.l_c + (libm::atanh(r) + self.c2) / self.c1
    }

    /// The largest speed V reaches, V1 + V2.
    pub fn max_speed(&self) -> f64 {
        self.v1 + self.v2
    }
}

/// OVM with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ovm {
    /// The parameters.
    pub params: OvmParams,
    ov: OptimalVelocity,
}

impl Ovm {
    /// The model with these parameters.
    pub fn new(params: OvmParams) -> Self {
        let ov = OptimalVelocity {
            v1: params.v1,
            v2: params.v2,
            c1: params.c1,
            c2: params.c2,
            l_c: params.l_c,
        };
        Ovm { params, ov }
    }
}

impl AccelerationModel for Ovm {
    #[inline(always)]
    fn acceleration(&self, spacing: f64, v: f64, _v_ahead: f64) -> f64 {
        self.params.kappa * (self.ov.speed(spacing) - v)
    }
    #[inline(always)]
    fn free_acceleration(&self, v: f64) -> f64 {
        self.params.kappa * (self.ov.max_speed() - v)
    }
    fn length(&self) -> f64 {
        self.params.l_c
    }
}

impl AccelerationStep for Ovm {
    #[inline(always)]
    fn basics(&self) -> StepBasics {
        StepBasics {
            dt: self.params.dt,
            standing_spacing: self.ov.standing_headway(),
            max_speed: self.ov.max_speed(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::CarFollowing;

    #[test]
    fn standing_headway_is_where_v_vanishes() {
        let m = Ovm::new(OvmParams::default());
        let h = m.standing_spacing();
        assert!((h - 7.32).abs() < 0.01, "{h}");
        assert!(m.ov.speed(h).abs() < 1e-12);
    }
}
