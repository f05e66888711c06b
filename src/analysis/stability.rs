//! Linear string stability of Section 3 for any model dv/dt = f(d, v, v_ahead) (eq. 1–2).
//!
//! Around the steady state [v0, G(v0)] of eq. (3), with G(v0) the spacing solving
//! f(G, v0, v0) = 0, the linearised platoon (eq. 4–5) passes a speed disturbance from a car to
//! its follower through the transfer function of eq. (10):
//!
//! H(s) = (f^d + s·f^{v+1}) / (s² − s·f^v + f^d),
//!
//! where f^d, f^v, f^{v+1} are the partial derivatives of f with respect to the spacing, the
//! car's own speed and the speed of the car ahead at the steady state. ‖H‖∞ = sup_ω |H(jω)| > 1
//! means a small disturbance grows by ‖H‖∞ per car, i.e. by ‖H‖∞ⁿ after n cars — convex growth
//! along the platoon. Because H(0) = 1, ‖H‖∞ ≥ 1 always; a string-stable model has
//! ‖H‖∞ = 1, reached as ω → 0.
//!
//! The partial derivatives are taken numerically (Richardson-extrapolated central differences),
//! so every [`AccelerationModel`] works; the tests compare them with the IDM's and OVM's
//! analytic derivatives.

use super::fit::golden_min;
use super::AnalysisError;
use crate::models::AccelerationModel;
use serde::Serialize;

/// The frequencies |H(jω)| is evaluated on: `points` log-spaced values of ω in rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrequencyGrid {
    /// Lowest angular frequency, rad/s.
    pub omega_min: f64,
    /// Highest angular frequency, rad/s.
    pub omega_max: f64,
    /// Number of frequencies, log-spaced from `omega_min` to `omega_max`.
    pub points: usize,
}

impl Default for FrequencyGrid {
    /// 10⁻³ to 10 rad/s (periods of 0.6 s to 1.7 h), 300 points.
    fn default() -> Self {
        FrequencyGrid {
            omega_min: 1e-3,
            omega_max: 10.0,
            points: 300,
        }
    }
}

impl FrequencyGrid {
    fn check(&self) -> Result<(), AnalysisError> {
        if !(self.omega_min.is_finite() && self.omega_max.is_finite())
            || self.omega_min <= 0.0
            || self.omega_max <= self.omega_min
            || self.points < 3
        {
            return Err(AnalysisError::Input(format!(
                "frequency grid: needs 0 < omega_min < omega_max (finite) and at least 3 \
                 points, got {} to {} rad/s with {} points",
                self.omega_min, self.omega_max, self.points
            )));
        }
        Ok(())
    }

    /// The grid's frequencies, log-spaced.
    pub fn omegas(&self) -> Vec<f64> {
        let step = libm::log(self.omega_max / self.omega_min) / (self.points - 1) as f64;
        (0..self.points)
            .map(|i| self.omega_min * libm::exp(step * i as f64))
            .collect()
    }
}

/// The result of the Section 3 analysis at one equilibrium speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// Equilibrium speed v0, m/s.
    pub v0: f64,
    /// G(v0): front-to-front spacing with f(G, v0, v0) = 0, m.
    pub equilibrium_spacing: f64,
    /// G(v0) − vehicle length: bumper-to-bumper gap, m.
    pub equilibrium_gap: f64,
    /// ∂f/∂d at the equilibrium, 1/s².
    pub fd: f64,
    /// ∂f/∂v (own speed), 1/s.
    pub fv: f64,
    /// ∂f/∂v_ahead (speed of the car ahead, f^{v+1}), 1/s.
    pub fl: f64,
    /// ‖H‖∞ = sup_{ω ≥ 0} |H(jω)| (eq. 10); exactly 1 for a string-stable model.
    pub hinf: f64,
    /// The ω where |H(jω)| peaks, rad/s; 0 when the supremum is H(0) = 1.
    pub omega: f64,
    /// ‖H‖∞ ≤ 1: small disturbances do not grow along the platoon.
    pub string_stable: bool,
    /// (ω, |H(jω)|) on the frequency grid.
    pub grid: Vec<(f64, f64)>,
}

impl Stability {
    /// The predicted amplitude ratio ‖H‖∞ⁿ of a disturbance after `n` cars (Section 3).
    pub fn amplitude_ratio(&self, n: f64) -> f64 {
        libm::pow(self.hinf, n)
    }

    /// |H(jω)| with this equilibrium's derivatives.
    pub fn magnitude(&self, omega: f64) -> f64 {
        transfer_magnitude(self.fd, self.fv, self.fl, omega)
    }
}

/// |H(jω)| of eq. (10): |f^d + jω f^{v+1}| / |f^d − ω² − jω f^v|.
pub fn transfer_magnitude(fd: f64, fv: f64, fl: f64, omega: f64) -> f64 {
    let num = fd * fd + omega * omega * fl * fl;
    let re = fd - omega * omega;
    let den = re * re + omega * omega * fv * fv;
    (num / den).sqrt()
}

/// Largest spacing the equilibrium search tries, m.
const MAX_SPACING: f64 = 1e6;

/// G(v0): the spacing (front to front, m) at which `model` keeps speed v0, f(G, v0, v0) = 0
/// (eq. 3), found by bracketing from a zero gap upwards and bisection. Assumes f increases with
/// the spacing, as in every model of the paper; the root of the first sign change is returned.
pub fn equilibrium_spacing<M: AccelerationModel + ?Sized>(
    model: &M,
    v0: f64,
) -> Result<f64, AnalysisError> {
    if !v0.is_finite() || v0 < 0.0 {
        return Err(AnalysisError::Input(format!(
            "stability: the equilibrium speed v0 must be a finite speed ≥ 0 m/s, got {v0}"
        )));
    }
    let g = |s: f64| model.acceleration(s, v0, v0);
    let mut lo = model.length();
    let f_lo = g(lo);
    if f_lo.is_nan() {
        return Err(AnalysisError::NoSolution(format!(
            "stability: the model's acceleration at a zero gap and v0 = {v0} m/s is not a number"
        )));
    }
    if f_lo >= 0.0 {
        if f_lo == 0.0 {
            return Ok(lo);
        }
        return Err(AnalysisError::NoSolution(format!(
            "stability: at v0 = {v0} m/s the model accelerates (f = {f_lo} m/s²) even at a \
             zero gap, so its equilibrium spacing lies below the vehicle length {} m",
            model.length()
        )));
    }
    let mut hi = lo + (2.0 * v0).max(10.0);
    loop {
        let f_hi = g(hi);
        if f_hi > 0.0 {
            break;
        }
        if f_hi == 0.0 {
            return Ok(hi);
        }
        if hi >= MAX_SPACING {
            return Err(AnalysisError::NoSolution(format!(
                "stability: no equilibrium at v0 = {v0} m/s: the model decelerates at every \
                 spacing up to {MAX_SPACING:e} m (its free-road acceleration there is {} m/s²); \
                 v0 is at or above the model's top speed",
                model.free_acceleration(v0)
            )));
        }
        lo = hi;
        hi = (hi * 2.0).min(MAX_SPACING);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f = g(mid);
        if f == 0.0 {
            return Ok(mid);
        }
        if f < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Richardson-extrapolated central difference of `f` at `x` with step `h`: error O(h⁴).
fn derivative(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    let d = |h: f64| (f(x + h) - f(x - h)) / (2.0 * h);
    (4.0 * d(0.5 * h) - d(h)) / 3.0
}

/// (f^d, f^v, f^{v+1}) at spacing `spacing` and equal speeds v0 (the derivatives below eq. 8).
/// Steps: 10⁻³ × max(gap, 0.01 m) in the spacing and 10⁻³ × max(v0, 1 m/s) in the speeds
/// (at v0 = 0 the difference looks at −10⁻³ m/s, where the formulas are still smooth).
pub fn partial_derivatives<M: AccelerationModel + ?Sized>(
    model: &M,
    spacing: f64,
    v0: f64,
) -> (f64, f64, f64) {
    let hs = 1e-3 * (spacing - model.length()).max(0.01);
    let hv = 1e-3 * v0.max(1.0);
    let fd = derivative(|s| model.acceleration(s, v0, v0), spacing, hs);
    let fv = derivative(|v| model.acceleration(spacing, v, v0), v0, hv);
    let fl = derivative(|vl| model.acceleration(spacing, v0, vl), v0, hv);
    (fd, fv, fl)
}

/// The Section 3 analysis of `model` at equilibrium speed `v0` (m/s) on the default grid.
pub fn stability<M: AccelerationModel + ?Sized>(
    model: &M,
    v0: f64,
) -> Result<Stability, AnalysisError> {
    stability_on(model, v0, &FrequencyGrid::default())
}

/// The Section 3 analysis on a chosen frequency grid. ‖H‖∞ is the grid maximum refined by
/// golden-section search between its neighbours (or 1 at ω = 0 when nothing exceeds it).
/// Errors: bad v0 or grid, no equilibrium, or an equilibrium that is not locally stable
/// (f^d ≤ 0 or f^v ≥ 0: then H has unstable poles and ‖H‖∞ says nothing about strings).
pub fn stability_on<M: AccelerationModel + ?Sized>(
    model: &M,
    v0: f64,
    grid: &FrequencyGrid,
) -> Result<Stability, AnalysisError> {
    grid.check()?;
    let spacing = equilibrium_spacing(model, v0)?;
    let (fd, fv, fl) = partial_derivatives(model, spacing, v0);
    if !(fd.is_finite() && fv.is_finite() && fl.is_finite()) {
        return Err(AnalysisError::NoSolution(format!(
            "stability: the derivatives at v0 = {v0} m/s, spacing {spacing} m are not finite \
             (f^d = {fd}, f^v = {fv}, f^v+1 = {fl})"
        )));
    }
    if fd <= 0.0 || fv >= 0.0 {
        return Err(AnalysisError::NoSolution(format!(
            "stability: the equilibrium at v0 = {v0} m/s is not locally stable (f^d = {fd} \
             1/s², f^v = {fv} 1/s; both f^d > 0 and f^v < 0 are needed), so ‖H‖∞ does not \
             measure string stability"
        )));
    }
    let mag = |w: f64| transfer_magnitude(fd, fv, fl, w);
    let omegas = grid.omegas();
    let values: Vec<(f64, f64)> = omegas.iter().map(|&w| (w, mag(w))).collect();
    let best = (0..values.len())
        .max_by(|&i, &j| values[i].1.total_cmp(&values[j].1))
        .unwrap_or(0);
    // |H(0)| = 1 since f^d > 0; a peak counts only if it clearly exceeds it.
    let (mut hinf, mut omega) = (1.0, 0.0);
    if values[best].1 > 1.0 + 1e-12 {
        let lo = if best == 0 { 0.0 } else { omegas[best - 1] };
        let hi = if best + 1 < omegas.len() {
            omegas[best + 1]
        } else {
            omegas[best]
        };
        let (w, neg) = golden_min(lo, hi, 200, |w| -mag(w));
        let (w, m) = if -neg >= values[best].1 {
            (w, -neg)
        } else {
            values[best]
        };
        hinf = m;
        omega = w;
    }
    Ok(Stability {
        v0,
        equilibrium_spacing: spacing,
        equilibrium_gap: spacing - model.length(),
        fd,
        fv,
        fl,
        hinf,
        omega,
        string_stable: hinf <= 1.0,
        grid: values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{Fvdm, FvdmParams, Idm, IdmParams, Ovm, OvmParams};

    const V38: f64 = 38.0 / 3.6;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// The exact peak of |H(jω)|²: with u = ω², d|H|²/du = 0 gives
    /// fl²u² + 2fd²u − fd²(fl² − c) = 0, c = fv² − 2fd; a positive root exists iff fl² > c.
    fn exact_peak(fd: f64, fv: f64, fl: f64) -> (f64, f64) {
        let c = fv * fv - 2.0 * fd;
        if fl * fl <= c {
            return (1.0, 0.0);
        }
        let u = if fl == 0.0 {
            -c / 2.0
        } else {
            (-fd * fd + fd * (fd * fd + fl * fl * (fl * fl - c)).sqrt()) / (fl * fl)
        };
        (transfer_magnitude(fd, fv, fl, u.sqrt()), u.sqrt())
    }

    #[test]
    fn idm_equilibrium_gap_is_the_closed_form() {
        let m = Idm::new(IdmParams::default());
        for v in [0.0, 1.0, 5.0, V38, 20.0, 30.0] {
            let s = stability(&m, v).unwrap();
            let exact = m.equilibrium_gap(v);
            assert!(rel(s.equilibrium_gap, exact) < 1e-12, "v {v}: {s:?}");
            assert!((s.equilibrium_spacing - s.equilibrium_gap - 5.0).abs() < 1e-12);
        }
        // 38 km/h: (1.5 + 10.5556·1.5) / √(1 − (10.5556/33.333)⁴) = 17.4211 m.
        let s = stability(&m, V38).unwrap();
        assert!(
            (s.equilibrium_gap - 17.4211).abs() < 1e-4,
            "{}",
            s.equilibrium_gap
        );
    }

    #[test]
    fn idm_derivatives_match_the_analytic_ones() {
        let p = IdmParams::default();
        let m = Idm::new(p);
        let sab = (p.a_max * p.b).sqrt();
        for v in [0.0, 3.0, V38, 25.0] {
            let g = m.equilibrium_gap(v);
            let s_star = p.d0 + v * p.t;
            let fd = 2.0 * p.a_max * s_star * s_star / (g * g * g);
            let fv = p.a_max
                * (-4.0 * v.powi(3) / p.v_max.powi(4)
                    - 2.0 * s_star / (g * g) * (p.t + v / (2.0 * sab)));
            let fl = p.a_max * s_star * v / (g * g * sab);
            let (nd, nv, nl) = partial_derivatives(&m, g + p.l_veh, v);
            assert!(rel(nd, fd) < 1e-8, "v {v}: fd {nd} vs {fd}");
            assert!(rel(nv, fv) < 1e-8, "v {v}: fv {nv} vs {fv}");
            if v == 0.0 {
                assert!(nl.abs() < 1e-12);
            } else {
                assert!(rel(nl, fl) < 1e-8, "v {v}: fl {nl} vs {fl}");
            }
        }
    }

    #[test]
    fn ovm_matches_kappa_against_twice_v_prime() {
        // OVM: f^d = κV'(G), f^v = −κ, f^v+1 = 0; string-stable iff κ ≥ 2V'.
        let p = OvmParams::default();
        let s = stability(&Ovm::new(p), V38).unwrap();
        let z = (V38 - p.v1) / p.v2; // tanh(C1(G − l_c) − C2)
        let v_prime = p.v2 * p.c1 * (1.0 - z * z);
        assert!(rel(s.fd, p.kappa * v_prime) < 1e-9, "{s:?}");
        assert!(rel(s.fv, -p.kappa) < 1e-9 && s.fl.abs() < 1e-12);
        let g = p.l_c + (z.atanh() + p.c2) / p.c1;
        assert!(rel(s.equilibrium_spacing, g) < 1e-12);
        assert!(p.kappa < 2.0 * v_prime && s.hinf > 1.0 && !s.string_stable);
        // With f^v+1 = 0 the peak is at ω² = κV' − κ²/2 with |H|² = 4V'²/(4κV' − κ²):
        // V' = 0.79028, κ = 0.85 → ‖H‖∞ = 1.12769, ω = 0.55722 rad/s.
        let exact = 2.0 * v_prime / (4.0 * p.kappa * v_prime - p.kappa * p.kappa).sqrt();
        assert!(
            rel(s.hinf, exact) < 1e-12 && (s.hinf - 1.12769).abs() < 1e-5,
            "{s:?}"
        );
        let w = (p.kappa * v_prime - p.kappa * p.kappa / 2.0).sqrt();
        assert!(rel(s.omega, w) < 1e-6 && (s.omega - 0.55722).abs() < 1e-5);
        // κ 10 % above 2V' is stable: sup |H| = H(0) = 1, nothing on the grid reaches 1.
        let stable = OvmParams {
            kappa: 2.2 * v_prime,
            ..p
        };
        let s = stability(&Ovm::new(stable), V38).unwrap();
        assert!(s.string_stable && s.hinf == 1.0 && s.omega == 0.0, "{s:?}");
        assert!(s.grid.iter().all(|&(_, h)| h < 1.0));
        assert!(s.grid[0].1 > 1.0 - 1e-6); // |H| → 1 as ω → 0
                                           // κ 10 % below 2V' is unstable.
        let unstable = OvmParams {
            kappa: 1.8 * v_prime,
            ..p
        };
        assert!(stability(&Ovm::new(unstable), V38).unwrap().hinf > 1.0);
    }

    #[test]
    fn hinf_matches_the_exact_peak_for_the_paper_models_at_38_kmh() {
        let cases: Vec<(&str, Stability)> = vec![
            (
                "ovm",
                stability(&Ovm::new(OvmParams::default()), V38).unwrap(),
            ),
            (
                "fvdm",
                stability(&Fvdm::new(FvdmParams::default()), V38).unwrap(),
            ),
            (
                "idm",
                stability(&Idm::new(IdmParams::default()), V38).unwrap(),
            ),
        ];
        for (name, s) in &cases {
            let (h, w) = exact_peak(s.fd, s.fv, s.fl);
            assert!(rel(s.hinf, h) < 1e-12, "{name}: {} vs exact {h}", s.hinf);
            assert!(rel(s.omega, w) < 1e-5, "{name}: ω {} vs exact {w}", s.omega);
            assert!(s.hinf > 1.0 && !s.string_stable, "{name}: {}", s.hinf);
            assert!(s.grid.iter().all(|&(_, m)| m <= s.hinf));
            assert_eq!(s.grid.len(), 300);
        }
        // FVDM with the paper's parameters is only marginally unstable (‖H‖∞ ≈ 1.005,
        // docs/MODELS.md#stability).
        let fvdm = cases[1].1.hinf;
        assert!(fvdm > 1.0 && fvdm < 1.01, "fvdm {fvdm}");
    }

    #[test]
    fn idm_is_string_stable_only_near_its_top_speed() {
        // With a_max = 0.6 m/s² the IDM is string-unstable from standstill to ~25 m/s and
        // stable at 30 m/s (fv² − fl² − 2fd ≥ 0 there).
        let m = Idm::new(IdmParams::default());
        let s = stability(&m, 30.0).unwrap();
        assert!(s.string_stable && s.hinf == 1.0 && s.omega == 0.0, "{s:?}");
        assert!(s.fv * s.fv - s.fl * s.fl - 2.0 * s.fd >= 0.0);
        assert!(s.grid.iter().all(|&(_, h)| h < 1.0));
        for v in [1.0, 5.0, 20.0] {
            assert!(!stability(&m, v).unwrap().string_stable, "v {v}");
        }
    }

    #[test]
    fn amplitude_ratio_is_hinf_to_the_n() {
        let s = stability(&Ovm::new(OvmParams::default()), V38).unwrap();
        assert!(rel(s.amplitude_ratio(10.0), s.hinf.powi(10)) < 1e-14);
        assert_eq!(s.amplitude_ratio(0.0), 1.0);
    }

    #[test]
    fn bad_speeds_are_refused() {
        let ovm = Ovm::new(OvmParams::default());
        // OVM's top speed is V1 + V2 = 14.66 m/s.
        let e = stability(&ovm, 15.0).unwrap_err();
        assert!(e.message().contains("no equilibrium at v0 = 15"), "{e}");
        let e = stability(&ovm, -1.0).unwrap_err();
        assert!(e.message().contains("≥ 0"), "{e}");
        assert!(stability(&ovm, f64::NAN).is_err());
        let idm = Idm::new(IdmParams::default());
        assert!(stability(&idm, 40.0).is_err());
        let bad = FrequencyGrid {
            omega_min: 1.0,
            omega_max: 0.5,
            points: 10,
        };
        assert!(stability_on(&idm, 5.0, &bad).is_err());
    }
}
