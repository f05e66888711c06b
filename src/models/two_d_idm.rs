//! 2D intelligent driver model (Jiang et al. 2014), paper eq. (11)–(12): the IDM with a desired
//! time gap T that every driver redraws as T1 + r·T2 (r uniform in [0, 1)) with probability p in
//! each step. Each driver starts with its own draw. [`TwoDIdmDrivers`] holds each driver's T.
//!
//! Instead of a uniform number per driver per step for the redraw test, each driver draws the
//! number of steps until its next redraw from the geometric distribution with parameter p
//! ([`TwoDIdmDrivers::wait`] counts it down): the same Bernoulli process, with ~1/p fewer
//! draws.

use super::idm::{idm_free_acceleration, Eq11};
use super::params::{model_params, try_filled, ParamError};
use super::{move_platoon, CarFollowing, DriverState, EngineRng, LeaderCommand, PlatoonState};
use rand::RngExt;

model_params! {
    /// 2D-IDM parameters; defaults from the paper's Section 5.1.
    pub struct TwoDIdmParams {
        /// v_max, desired (maximum) speed: 120 km/h
        v_max: "m/s" = 120.0 / 3.6, [0.5, 100.0], km_h;
        /// a_max, maximum acceleration
        a_max: "m/s²" = 0.6, [0.01, 10.0];
        /// b, comfortable deceleration
        b: "m/s²" = 2.0, [0.01, 20.0];
        /// d0, jam gap
        d0: "m" = 1.5, [0.0, 20.0];
        /// T1, smallest desired time gap
        t1: "s" = 0.5, [0.0, 10.0];
        /// T2, range of the desired time gap (T = T1 + r·T2)
        t2: "s" = 1.9, [0.0, 10.0];
        /// p, probability per step of redrawing T (eq. 12)
        p: "1" = 0.015, [0.0, 1.0];
        /// L_veh, vehicle length
        l_veh: "m" = 5.0, [0.5, 30.0];
        /// Δt, time step
        dt: "s" = 0.1, [0.001, 1.0];
    }
}

/// How many short waits [`TwoDIdm`] decides by comparison instead of a logarithm.
const WAIT_TABLE: usize = 16;

/// Relative margin around each threshold (1 − p)^m inside which the logarithm decides: far
/// wider than the few-ulp errors of `log`, `log1p`, the division and the thresholds' products
/// (< 10⁻¹³ relative for m ≤ 16), far narrower than anything a uniform draw hits often.
const WAIT_MARGIN: f64 = 1e-9;

/// What a 2D-IDM driver remembers: its desired time gap and the steps until it redraws it.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoDIdmDrivers {
    /// T per car, s (eq. 12's current draw).
    pub time_gap: Vec<f64>,
    /// Steps per car until the next redraw of T: ≥ 1 between steps (1 before
    /// [`CarFollowing::init`], so that a state never initialised redraws in its first step);
    /// `u64::MAX` (never: more steps than any run has) when p = 0.
    pub wait: Vec<u64>,
    /// Acceleration per car in the current step, m/s² (scratch of the step; the leader's entry
    /// is unused).
    pub a: Vec<f64>,
}

impl DriverState for TwoDIdmDrivers {
    fn for_cars(n: usize) -> Result<Self, ParamError> {
        Ok(TwoDIdmDrivers {
            time_gap: try_filled(n, 0.0, "the drivers' time gaps")?,
            wait: try_filled(n, 1, "the drivers' waiting times")?,
            a: try_filled(n, 0.0, "the cars' accelerations")?,
        })
    }
}

/// 2D-IDM with its parameters (read with [`TwoDIdm::params`]: they are fixed with the model,
/// so the constants derived from them cannot go stale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoDIdm {
    params: TwoDIdmParams,
    /// Eq. (11)'s constants.
    eq11: Eq11,
    /// ln(1 − p), the denominator of every geometric wait (computed once, not per redraw).
    ln_keep: f64,
    /// (1 − p)^m·(1 + margin) and (1 − p)^m·(1 − margin) for m = 1..=WAIT_TABLE: the draws
    /// above / below which the wait is surely ≤ m / > m (see [`TwoDIdm::wait_for`]).
    above: [f64; WAIT_TABLE],
    below: [f64; WAIT_TABLE],
}

impl TwoDIdm {
    /// The model with these parameters.
    pub fn new(params: TwoDIdmParams) -> Self {
        let keep = 1.0 - params.p;
        let (mut above, mut below) = ([f64::INFINITY; WAIT_TABLE], [f64::INFINITY; WAIT_TABLE]);
        let mut power = 1.0;
        for m in 0..WAIT_TABLE {
            power *= keep;
            above[m] = power * (1.0 + WAIT_MARGIN);
            below[m] = power * (1.0 - WAIT_MARGIN);
        }
        TwoDIdm {
            params,
            eq11: Eq11::new(params.v_max, params.a_max, params.b, params.d0),
            ln_keep: libm::log1p(-params.p),
            above,
            below,
        }
    }

    #[inline(always)]
    fn draw_t(&self, rng: &mut EngineRng) -> f64 {
        self.params.t1 + rng.random::<f64>() * self.params.t2
    }

    /// Steps until the next redraw, G ~ Geometric(p) on {1, 2, ...}: G = ⌊ln U / ln(1 − p)⌋ + 1
    /// with U uniform in (0, 1], as a step count ([`steps`]); never (`u64::MAX`) when p = 0.
    /// `COUNT` as in [`Self::wait_for`].
    #[inline(always)]
    fn draw_wait<const COUNT: bool>(&self, rng: &mut EngineRng) -> u64 {
        let p = self.params.p;
        if p <= 0.0 {
            return u64::MAX;
        }
        if p >= 1.0 {
            return 1;
        }
        self.wait_for::<COUNT>(1.0 - rng.random::<f64>())
    }

    /// The wait for the uniform draw `u` ∈ (0, 1], 0 < p < 1: exactly the step count of
    /// ⌊ln u / ln(1 − p)⌋ + 1 ([`steps`]; a wait read from the table is that whole number
    /// itself, with no round trip through f64).
    /// Since ln u / ln(1 − p) < m exactly when u > (1 − p)^m, a short wait is read from the
    /// table; only a draw within `WAIT_MARGIN` of a threshold, or a wait longer than the table,
    /// takes the logarithm (which matters most at large p). With `COUNT` the table is read
    /// without a branch, for mid p; without, by a search that stops at the first threshold the
    /// draw passes, for large p (see [`COUNT_BELOW`]).
    #[inline(always)]
    fn wait_for<const COUNT: bool>(&self, u: f64) -> u64 {
        if COUNT {
            // The thresholds decrease (not strictly for p below 1e-16), so the draw is below
            // the first `c` of `below` and no other: the quotient is surely ≥ c, and < c + 1
            // when u is above above[c].
            let c: usize = self.below.iter().map(|&b| usize::from(u < b)).sum();
            if c < WAIT_TABLE && u > self.above[c] {
                return c as u64 + 1;
            }
        } else {
            // Invariant at m: u < below[m − 1], so the quotient is surely ≥ m (trivially for
            // m = 0).
            for m in 0..WAIT_TABLE {
                if u > self.above[m] {
                    return m as u64 + 1;
                }
                if u >= self.below[m] {
                    break;
                }
            }
        }
        let x = libm::log(u) / self.ln_keep; // ≥ 0: both logarithms are ≤ 0
                                             // ⌊x⌋ without a libm call on the baseline target: truncation is floor for x ≥ 0, and
                                             // every double ≥ 2^52 is already whole.
        let whole = if x < 4_503_599_627_370_496.0 {
            (x as u64) as f64
        } else {
            x
        };
        steps(whole + 1.0)
    }
}

impl TwoDIdm {
    /// A driver's redraw (eq. 12): a new T and a new wait.
    #[inline(always)]
    fn redraw<const COUNT: bool>(&self, tgap: &mut f64, wait: &mut u64, rng: &mut EngineRng) {
        *tgap = self.draw_t(rng);
        *wait = self.draw_wait::<COUNT>(rng);
    }

    /// Counts the waits of the drivers `1..` down by one step and redraws those that run out,
    /// from the back, in blocks: first the drivers due, counted down and listed without a
    /// branch (which would be mispredicted every other car at large p), then their redraws.
    /// It pays at mid and large p; at small p [`TwoDIdm::count_down_and_redraw`] is faster.
    #[inline(always)]
    fn redraw_due<const COUNT: bool>(
        &self,
        tgap: &mut [f64],
        wait: &mut [u64],
        rng: &mut EngineRng,
    ) {
        let n = wait.len();
        let (tgap, wait) = (&mut tgap[..n], &mut wait[..n]);
        let mut due = [0u32; 64];
        let mut end = n;
        while end > 1 {
            let start = end.saturating_sub(64).max(1);
            let mut count = 0;
            for k in (start..end).rev() {
                wait[k] -= 1; // ≥ 1 before the step
                due[count] = k as u32;
                count += usize::from(wait[k] == 0);
            }
            for &k in &due[..count] {
                let k = k as usize;
                self.redraw::<COUNT>(&mut tgap[k], &mut wait[k], rng);
            }
            end = start;
        }
    }
}

/// Below this p the table of waits is read by counting (a search branches on the wait itself,
/// a coin toss at mid p); above it, by a search that stops at once on the wait of 1 most draws
/// give (where counting the whole table is wasted work).
const COUNT_BELOW: f64 = 0.65;

/// A wait as a step count: exact below 2^53 (every wait a run can reach), `u64::MAX` for the
/// infinite wait of p = 0 (the cast saturates).
#[inline(always)]
fn steps(wait: f64) -> u64 {
    wait as u64
}

impl CarFollowing for TwoDIdm {
    type Drivers = TwoDIdmDrivers;
    fn dt(&self) -> f64 {
        self.params.dt
    }
    fn standing_spacing(&self) -> f64 {
        self.params.l_veh + self.params.d0
    }
    fn vehicle_length(&self) -> f64 {
        self.params.l_veh
    }
    fn max_speed(&self) -> f64 {
        self.params.v_max
    }
    fn is_stochastic(&self) -> bool {
        self.params.p > 0.0
    }
    /// Draws every driver's initial T and wait until the first redraw, leader first.
    fn init(&self, p: &mut PlatoonState<TwoDIdmDrivers>, rng: &mut EngineRng) {
        let d = &mut p.drivers;
        for (t, wait) in d.time_gap.iter_mut().zip(d.wait.iter_mut()) {
            *t = self.draw_t(rng);
            *wait = self.draw_wait::<true>(rng);
        }
    }
    /// One step: accelerations from T(t) and the moves ([`move_platoon`]), then T(t+Δt) by
    /// eq. (12): from the back of the platoon to the front, a driver whose wait runs out draws
    /// r and a new wait.
    #[inline(always)]
    fn step(
        &self,
        pl: &mut PlatoonState<TwoDIdmDrivers>,
        leader: LeaderCommand,
        rng: &mut EngineRng,
    ) {
        // A copy, not a borrow: the compiler then knows the platoon's stores cannot change the
        // parameters, and keeps them (and eq. 11's constants) in registers through the loop
        // instead of reloading them per car.
        let model = *self;
        let p = &model.params;
        let n = pl.x.len();
        if n == 0 {
            return;
        }
        let (x, v) = (&mut pl.x[..n], &mut pl.v[..n]);
        let d = &mut pl.drivers;
        let (tgap, wait, acc) = (&mut d.time_gap[..n], &mut d.wait[..n], &mut d.a[..n]);
        // Accelerations and moves in two passes, as the IDM's: the moves then skip
        // `ballistic`'s stopping division in a step where no car stops.
        for k in 1..n {
            acc[k] =
                model
                    .eq11
                    .acceleration(tgap[k], x[k - 1] - x[k] - p.l_veh, v[k], v[k - 1] - v[k]);
        }
        let free = idm_free_acceleration(p.v_max, p.a_max, v[0]);
        move_platoon(x, v, acc, p.dt, free, leader);
        // The redraws of eq. (12), in the same order (from the back), after the moves: a new T
        // acts from the next step on, so the moves do not depend on them and vectorise (with
        // the copy above; the same bits).
        if p.p < 0.25 {
            model.count_down_and_redraw(tgap, wait, rng);
        } else if p.p < COUNT_BELOW {
            model.redraw_due::<true>(tgap, wait, rng);
        } else {
            model.redraw_due::<false>(tgap, wait, rng);
        }
    }
}

/// Drivers per block of [`TwoDIdm::count_down_and_redraw`].
const SCAN_BLOCK: usize = 8;

impl TwoDIdm {
    /// Counts the waits of the drivers `1..` down by one step and redraws those that run out,
    /// from the back, for small p: in blocks of [`SCAN_BLOCK`] drivers, each counted down and
    /// tested without a branch, so that a block where no wait runs out (most of them: about
    /// 1.4 redraws per step at the preset's p) costs no per-driver branch.
    #[inline(always)]
    fn count_down_and_redraw(&self, tgap: &mut [f64], wait: &mut [u64], rng: &mut EngineRng) {
        let n = wait.len().min(tgap.len());
        if n < 2 {
            return;
        }
        let (tgap, wait) = (&mut tgap[1..n], &mut wait[1..n]);
        let mut tgaps = tgap.rchunks_exact_mut(SCAN_BLOCK);
        let mut waits = wait.rchunks_exact_mut(SCAN_BLOCK);
        for (tg, wt) in (&mut tgaps).zip(&mut waits) {
            let mut due = false;
            for w in wt.iter_mut() {
                *w -= 1; // ≥ 1 before the step
                due |= *w == 0;
            }
            if due {
                for j in (0..SCAN_BLOCK).rev() {
                    if wt[j] == 0 {
                        self.redraw::<true>(&mut tg[j], &mut wt[j], rng);
                    }
                }
            }
        }
        let (tg, wt) = (tgaps.into_remainder(), waits.into_remainder());
        for j in (0..wt.len().min(tg.len())).rev() {
            wt[j] -= 1;
            if wt[j] == 0 {
                self.redraw::<true>(&mut tg[j], &mut wt[j], rng);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The wait as eq. (12)'s geometric law writes it, ⌊ln U / ln(1 − p)⌋ + 1, with libm's
    /// floor and ln(1 − p) taken per draw: the engine's shortcuts must give the same bits.
    #[test]
    fn waits_equal_the_floor_formula_bit_for_bit() {
        for p in [
            1e-300, 1e-12, 1e-4, 0.015, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.999_999,
        ] {
            let m = TwoDIdm::new(TwoDIdmParams {
                p,
                ..TwoDIdmParams::default()
            });
            let mut a = EngineRng::seed_from_u64(7);
            let mut b = EngineRng::seed_from_u64(7);
            for _ in 0..20_000 {
                let u = 1.0 - b.random::<f64>();
                let want = steps((libm::log(u) / libm::log1p(-p)).floor() + 1.0);
                let mut c = a.clone();
                assert_eq!(m.draw_wait::<true>(&mut a), want, "p = {p}");
                assert_eq!(m.draw_wait::<false>(&mut c), want, "p = {p}");
            }
        }
    }

    /// The table's comparisons where they are hardest: draws a few ulps either side of every
    /// threshold (1 − p)^m and of its margins, for p from tiny to nearly 1.
    #[test]
    fn waits_at_the_thresholds_equal_the_floor_formula() {
        let ulp = f64::EPSILON;
        for p in [
            1e-9,
            0.001,
            0.015,
            0.05,
            0.1,
            0.25,
            0.5,
            0.75,
            0.9,
            0.999,
            1.0 - 1e-12,
        ] {
            let m = TwoDIdm::new(TwoDIdmParams {
                p,
                ..TwoDIdmParams::default()
            });
            let mut power = 1.0_f64;
            for _ in 0..WAIT_TABLE + 2 {
                power *= 1.0 - p;
                for centre in [
                    power,
                    power * (1.0 + WAIT_MARGIN),
                    power * (1.0 - WAIT_MARGIN),
                ] {
                    for k in -300..=300 {
                        let u = (centre * (1.0 + k as f64 * ulp)).min(1.0);
                        if u <= 0.0 || u.is_nan() {
                            continue;
                        }
                        let want = steps((libm::log(u) / libm::log1p(-p)).floor() + 1.0);
                        for got in [m.wait_for::<true>(u), m.wait_for::<false>(u)] {
                            assert_eq!(got, want, "p = {p}, u = {u:e}");
                        }
                    }
                }
            }
            for u in [1.0, 1.0 - ulp / 2.0, f64::MIN_POSITIVE, 1e-300] {
                let want = steps((libm::log(u) / libm::log1p(-p)).floor() + 1.0);
                for got in [m.wait_for::<true>(u), m.wait_for::<false>(u)] {
                    assert_eq!(got, want, "p = {p}, u = {u:e}");
                }
            }
        }
    }
}
