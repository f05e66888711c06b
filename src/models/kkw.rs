//! Kerner–Klenov–Wolf cellular automaton (Kerner, Klenov & Wolf 2002), paper Section 5.3,
//! eq. (17)–(20), with a parallel update in steps of 1 s. Positions and speeds are whole numbers
//! of cells (stored as exact integers in `f64`); [`CarFollowing::length_unit`] is L_cell.
//! d is the gap in cells, D = L_veh + v·h, so "d > D − L_veh" reads "d > v·h"; the safe speed is
//! v_s = d (docs/MODELS.md#kkw).

use super::math::{max_to, min_to};
use super::params::{model_params, try_filled, ParamError};
use super::{CarFollowing, DriverState, EngineRng, LeaderCommand, PlatoonState};
use rand::RngExt;

model_params! {
    /// KKW parameters in cells and seconds; defaults from the paper's Section 5.3.
    pub struct KkwParams {
        /// L_cell, length of one cell
        l_cell: "m" = 0.5, [0.01, 10.0];
        /// L_veh, vehicle length
        l_veh: "cells" = 15.0, [1.0, 1000.0], integer;
        /// h, synchronized time gap (D = L_veh + v·h)
        h: "s" = 2.55, [0.0, 20.0];
        /// a, acceleration (and deceleration) step
        a: "cells/s²" = 5.0, [1.0, 100.0], integer;
        /// v_p, speed above which p_c replaces p_a (eq. 19)
        v_p: "cells/s" = 28.0, [0.0, 1000.0], integer;
        /// p0, slow-to-start probability at v = 0 (eq. 18)
        p0: "1" = 0.425, [0.0, 1.0];
        /// pa, acceleration probability below v_p (eq. 19)
        pa: "1" = 0.2, [0.0, 1.0];
        /// pc, acceleration probability at or above v_p (eq. 19)
        pc: "1" = 0.052, [0.0, 1.0];
        /// pd, deceleration probability at v > 0 (eq. 18)
        pd: "1" = 0.08, [0.0, 1.0];
        /// v_max, maximum speed
        v_max: "cells/s" = 60.0, [1.0, 1000.0], integer;
    }
}

/// The uniform numbers of eq. (17) for one step, per car (the step's scratch; the leader's
/// entry is unused): drawn first, from the back as the update runs, so that the update itself
/// is a pass with no random draw in it.
#[derive(Debug, Clone, PartialEq)]
pub struct KkwDraws {
    /// r per car.
    pub r: Vec<f64>,
}

impl DriverState for KkwDraws {
    fn for_cars(n: usize) -> Result<Self, ParamError> {
        Ok(KkwDraws {
            r: try_filled(n, 0.0, "the drivers' random numbers")?,
        })
    }
}

/// KKW with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kkw {
    /// The parameters.
    pub params: KkwParams,
}

impl Kkw {
    /// The model with these parameters.
    pub fn new(params: KkwParams) -> Self {
        Kkw { params }
    }

    /// The speed of one follower after Steps 1–2, from its speed `v`, its gap `d` (cells) and
    /// the speed of the car ahead, with the uniform number `r` of eq. (17): floats with
    /// single-instruction min/max and selects. In wasm they stay branch-free because the pass
    /// they run in ([`CarFollowing::step`]) is vectorised (`f64x2` compares, `v128.bitselect`);
    /// a scalar float select there would be a branch, which the random η mispredicts.
    #[inline(always)]
    pub fn follower_speed(&self, v: f64, d: f64, v_ahead: f64, r: f64) -> f64 {
        // Written with selects and 0/1 factors rather than branches: the random η would make
        // branches unpredictable (no `&&` on r either: that short-circuits into a branch).
        let p = &self.params;
        let v_s = d;
        // Step 1: speed adaptation inside the synchronized gap, sgn(Δv) of eq. (20).
        let dv = v_ahead - v;
        let sgn = f64::from(u8::from(dv > 0.0)) - f64::from(u8::from(dv < 0.0));
        let adapt = if d > v * p.h { 1.0 } else { sgn };
        let v_tilde = max_to(min_to(min_to(v + p.a * adapt, v_s), p.v_max), 0.0);
        // Step 2: eq. (17)-(19).
        let p1 = if v == 0.0 { p.p0 } else { p.pd };
        let p2 = if v < p.v_p { p.pa } else { p.pc };
        // −1 if r < p1, +1 if p1 ≤ r < p1 + p2, else 0 (eq. 17).
        let eta = f64::from(u8::from(r < p1 + p2)) - 2.0 * f64::from(u8::from(r < p1));
        let v_hat = min_to(min_to(v + p.a, p.v_max), v_s);
        max_to(min_to(v_tilde + p.a * eta, v_hat), 0.0)
    }
}

impl CarFollowing for Kkw {
    type Drivers = KkwDraws;
    fn dt(&self) -> f64 {
        1.0
    }
    fn length_unit(&self) -> f64 {
        self.params.l_cell
    }
    fn standing_spacing(&self) -> f64 {
        self.params.l_veh
    }
    fn vehicle_length(&self) -> f64 {
        self.params.l_veh
    }
    fn max_speed(&self) -> f64 {
        self.params.v_max * self.params.l_cell
    }
    fn is_stochastic(&self) -> bool {
        true
    }
    /// One second: followers from the back (one uniform each), then Step 3 x ← x + v. The leader
    /// accelerates by a per step up to ⌊target⌋ cells/s (38 km/h → 21 cells/s), or drives at
    /// the nearest whole speed to an exact (replayed) target.
    #[inline(always)]
    fn step(&self, pl: &mut PlatoonState<KkwDraws>, leader: LeaderCommand, rng: &mut EngineRng) {
        let p = &self.params;
        let n = pl.x.len();
        let (x, v, r) = (&mut pl.x[..n], &mut pl.v[..n], &mut pl.drivers.r[..n]);
        // Every follower's r first, from the back (the order the update runs in), so that the
        // update is a pass with no draw in it, which the compiler vectorises (faster on
        // x86-64-v3 and in Chromium than drawing each car's r as it is updated; a little slower
        // on the SSE2 baseline, which has no blend for the selects). The same bits.
        for rk in r[1..].iter_mut().rev() {
            *rk = rng.random::<f64>();
        }
        // From the back: car k reads only cars k − 1 and k, which have not moved yet.
        for k in (1..n).rev() {
            let d = x[k - 1] - x[k] - p.l_veh;
            v[k] = self.follower_speed(v[k], d, v[k - 1], r[k]);
            x[k] += v[k];
        }
        if n > 0 {
            let v1 = if leader.exact {
                leader.target.round()
            } else {
                (v[0] + p.a).min(p.v_max).min(leader.target.floor())
            };
            v[0] = v1.clamp(0.0, p.v_max);
            x[0] += v[0];
        }
    }
}
