//! Least-squares fit of y = a·exp(−x/x0) + y0, the curve of the paper's Figure 4(b), by
//! variable projection.
//!
//! For a fixed rate r = 1/x0 the model is linear in (a, y0), so the best (a, y0) and the residual
//! sum of squares SSR(r) follow from a two-parameter linear regression; only the 1-D function
//! SSR(r) is minimised numerically. Working in r instead of x0 makes the straight line the
//! interior point r = 0 (x0 → ±∞) rather than an endpoint, so one scan covers both signs:
//! - x0 > 0 (decaying exponential): a < 0 gives concave growth (the paper's curve), a > 0
//!   convex decay;
//! - x0 < 0 (growing exponential): a > 0 gives convex growth, a < 0 concave decay.
//!
//! Search range: |x0| from 0.05·span to 10⁴·span, span = max x − min x, both signs, scanned on
//! 160 log-spaced values of |r| per sign plus r = 0, then refined by golden-section search
//! between the neighbours of the best scan point. A best fit with |x0| beyond 10⁴·span means the
//! data have no exponential curvature (they look linear) and is refused, as is a best fit at the
//! lower bound (a step, not a curve). No optimisation crate is used: the problem is a bracketed
//! 1-D minimisation, which is a few lines, and variable projection needs no starting guess.

use super::{check_finite, AnalysisError};
use serde::Serialize;

/// The error type of [`fit_exponential`].
pub type FitError = AnalysisError;

/// The curve y = a·exp(−x/x0) + y0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ExpCurve {
    /// Amplitude a, m/s (negative for a growing curve).
    pub a: f64,
    /// Decay length x0, in cars.
    pub x0: f64,
    /// Asymptote y0, m/s.
    pub y0: f64,
}

impl ExpCurve {
    /// a·exp(−x/x0) + y0.
    pub fn eval(&self, x: f64) -> f64 {
        self.a * libm::exp(-x / self.x0) + self.y0
    }
}

/// The paper's merged fit of empirical and experimental std-of-speed data (Figure 4b):
/// y = −10.4·exp(−x/94.29) + 10.56, x the car number, y in m/s (docs/MODELS.md#fit).
pub const PAPER_FIT: ExpCurve = ExpCurve {
    a: -10.4,
    x0: 94.29,
    y0: 10.56,
};

/// A least-squares exponential fit and its goodness of fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExpFit {
    /// Amplitude a, m/s.
    pub a: f64,
    /// Decay length x0, in cars.
    pub x0: f64,
    /// Asymptote y0, m/s.
    pub y0: f64,
    /// √(SSR/n).
    pub rmse: f64,
    /// 1 − SSR/Σ(y − ȳ)².
    pub r_squared: f64,
    /// Number of points fitted.
    pub n: usize,
}

impl ExpFit {
    /// a·exp(−x/x0) + y0.
    pub fn eval(&self, x: f64) -> f64 {
        self.curve().eval(x)
    }

    /// The fitted curve without its goodness of fit.
    pub fn curve(&self) -> ExpCurve {
        ExpCurve {
            a: self.a,
            x0: self.x0,
            y0: self.y0,
        }
    }
}

/// Scan range in u = r·span = span/x0: |x0| ∈ [0.05, 10⁴]·span.
const U_MAX: f64 = 20.0;
const U_MIN: f64 = 1e-4;
const SCAN_PER_SIGN: usize = 160;
const GOLDEN_ITERATIONS: usize = 100;

/// The data prepared once: centred x and the statistics of y.
struct Problem<'a> {
    x: &'a [f64],
    y: &'a [f64],
    xc: f64,
    span: f64,
    ybar: f64,
}

/// For one rate, the projected linear fit y ≈ c + b·ψ(x) with
/// ψ(x) = expm1(−r(x − xc))/r (→ −(x − xc) as r → 0), and its residual sum of squares.
#[derive(Debug, Clone, Copy)]
struct Projection {
    b: f64,
    c: f64,
    ssr: f64,
}

impl Problem<'_> {
    fn psi(&self, r: f64, x: f64) -> f64 {
        let t = x - self.xc;
        if r == 0.0 {
            -t
        } else {
            libm::expm1(-r * t) / r
        }
    }

    /// Variable projection at the dimensionless rate u = span/x0.
    fn project(&self, u: f64) -> Projection {
        let r = u / self.span;
        let n = self.x.len() as f64;
        let psi_bar = self.x.iter().map(|&x| self.psi(r, x)).sum::<f64>() / n;
        let (mut spp, mut spy) = (0.0, 0.0);
        for (&x, &y) in self.x.iter().zip(self.y) {
            let p = self.psi(r, x) - psi_bar;
            spp += p * p;
            spy += p * (y - self.ybar);
        }
        let b = if spp > 0.0 { spy / spp } else { 0.0 };
        let c = self.ybar - b * psi_bar;
        // The residuals are summed directly (not as Syy − Spy²/Spp) so that an exact fit has
        // SSR at the rounding floor and the minimiser can locate it to full precision.
        let ssr = self
            .x
            .iter()
            .zip(self.y)
            .map(|(&x, &y)| {
                let e = y - c - b * self.psi(r, x);
                e * e
            })
            .sum();
        Projection { b, c, ssr }
    }
}

/// Golden-section search for the minimum of `f` on [lo, hi].
pub(crate) fn golden_min(
    mut lo: f64,
    mut hi: f64,
    iterations: usize,
    f: impl Fn(f64) -> f64,
) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iterations {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - INV_PHI * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + INV_PHI * (hi - lo);
            f2 = f(x2);
        }
        if hi - lo <= 4.0 * f64::EPSILON * (lo.abs() + hi.abs()) {
            break;
        }
    }
    if f1 <= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Least-squares fit of y = a·exp(−x/x0) + y0 to the points (x_i, y_i) (Figure 4b's form).
///
/// Errors: fewer than 3 points or 3 distinct x values, `x` and `y` of different lengths,
/// a non-finite value (the message names the point), constant `y`, data with no exponential
/// curvature (|x0| would exceed 10⁴·span: the data look linear), and step-like data
/// (|x0| < 0.05·span).
pub fn fit_exponential(x: &[f64], y: &[f64]) -> Result<ExpFit, FitError> {
    if x.len() != y.len() {
        return Err(AnalysisError::Input(format!(
            "exponential fit: x has {} values but y has {}",
            x.len(),
            y.len()
        )));
    }
    let n = x.len();
    if n < 3 {
        return Err(AnalysisError::Input(format!(
            "exponential fit: needs at least 3 points for its 3 parameters, got {n}"
        )));
    }
    check_finite(x, "exponential fit: x", |i| format!("point {}", i + 1))?;
    check_finite(y, "exponential fit: y", |i| format!("point {}", i + 1))?;
    let mut xs: Vec<f64> = x.to_vec();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < 3 {
        return Err(AnalysisError::Input(format!(
            "exponential fit: needs at least 3 distinct x values, got {}",
            xs.len()
        )));
    }
    let span = xs[xs.len() - 1] - xs[0];
    let nf = n as f64;
    let ybar = y.iter().sum::<f64>() / nf;
    let syy: f64 = y.iter().map(|v| (v - ybar) * (v - ybar)).sum();
    let ymax = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if syy <= nf * (1e-12 * ymax).powi(2) {
        return Err(AnalysisError::Input(format!(
            "exponential fit: y is constant ({ybar}); there is no curve to fit"
        )));
    }
    let problem = Problem {
        x,
        y,
        xc: x.iter().sum::<f64>() / nf,
        span,
        ybar,
    };

    // Scan u = span/x0 from −U_MAX to U_MAX: log-spaced in |u|, with u = 0 (the line) between
    // (libm, so the page and the CLI scan the same grid).
    let ratio = libm::log(U_MAX / U_MIN) / (SCAN_PER_SIGN - 1) as f64;
    let mags: Vec<f64> = (0..SCAN_PER_SIGN)
        .map(|i| U_MIN * libm::exp(ratio * i as f64))
        .collect();
    let grid: Vec<f64> = mags
        .iter()
        .rev()
        .map(|m| -m)
        .chain(std::iter::once(0.0))
        .chain(mags.iter().copied())
        .collect();
    let ssr: Vec<f64> = grid.iter().map(|&u| problem.project(u).ssr).collect();
    let best = (0..grid.len())
        .min_by(|&i, &j| ssr[i].total_cmp(&ssr[j]))
        .unwrap_or(SCAN_PER_SIGN);
    if best == 0 || best == grid.len() - 1 {
        return Err(AnalysisError::NoCurvature(format!(
            "exponential fit: the best fit is a step, not a curve (|x0| below {} = 0.05 × the \
             x span); the data change too abruptly for y = a·exp(−x/x0) + y0",
            span / U_MAX
        )));
    }
    let (u, _) = golden_min(grid[best - 1], grid[best + 1], GOLDEN_ITERATIONS, |u| {
        problem.project(u).ssr
    });
    if u.abs() < U_MIN {
        return Err(AnalysisError::NoCurvature(format!(
            "exponential fit: no exponential curvature; the data look linear (the best |x0| \
             exceeds {:e} = 10⁴ × the x span); fit a straight line instead",
            span / U_MIN
        )));
    }
    let p = problem.project(u);
    let r = u / span;
    // y = c + b·expm1(−r(x − xc))/r = (b/r)·e^{r·xc}·e^{−r·x} + (c − b/r).
    let a = p.b / r * libm::exp(r * problem.xc);
    let y0 = p.c - p.b / r;
    if !a.is_finite() || !y0.is_finite() {
        return Err(AnalysisError::NoSolution(format!(
            "exponential fit: a = {a} overflows because x lies far from 0 compared with \
             x0 = {}; subtract an offset from x",
            1.0 / r
        )));
    }
    Ok(ExpFit {
        a,
        x0: 1.0 / r,
        y0,
        rmse: (p.ssr / nf).sqrt(),
        r_squared: 1.0 - p.ssr / syy,
        n,
    })
}

impl ExpCurve {
    /// y = a·exp(−x/x0) + y0 written for reading (signs folded: never `2.33·exp(−x/-143) + -2.23`), each number to `digits` significant digits,
    /// the signs folded: the paper's fit is "−10.4·exp(−x/94.29) + 10.56" (4 digits), a convex
    /// fit with x0 < 0 "2.33·exp(x/143) − 2.23".
    pub fn formula(&self, digits: usize) -> String {
        let exponent = if self.x0 < 0.0 { "x" } else { "−x" };
        let tail = if self.y0 < 0.0 { '−' } else { '+' };
        format!(
            "{}·exp({exponent}/{}) {tail} {}",
            crate::format::number(self.a, digits),
            crate::format::number(self.x0.abs(), digits),
            crate::format::number(self.y0.abs(), digits)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    fn cars(n: usize) -> Vec<f64> {
        (1..=n).map(|k| k as f64).collect()
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn paper_fit_values_by_hand() {
        // −10.4·e^{−1/94.29} + 10.56 = 0.269715…, −10.4·e^{−95/94.29} + 10.56 = 6.762755…
        assert!((PAPER_FIT.eval(1.0) - 0.269_715_19).abs() < 1e-8);
        assert!((PAPER_FIT.eval(95.0) - 6.762_754_84).abs() < 1e-8);
        assert!((PAPER_FIT.eval(0.0) - 0.16).abs() < 1e-12);
    }

    #[test]
    fn recovers_the_paper_curve_exactly() {
        let x = cars(95);
        let y: Vec<f64> = x.iter().map(|&k| PAPER_FIT.eval(k)).collect();
        let f = fit_exponential(&x, &y).unwrap();
        assert!(rel(f.a, -10.4) < 1e-9, "{f:?}");
        assert!(rel(f.x0, 94.29) < 1e-9, "{f:?}");
        assert!(rel(f.y0, 10.56) < 1e-9, "{f:?}");
        assert!(f.rmse < 1e-12 && f.r_squared > 1.0 - 1e-15, "{f:?}");
        assert_eq!(f.n, 95);
        assert!((f.eval(40.0) - PAPER_FIT.eval(40.0)).abs() < 1e-10);
    }

    #[test]
    fn recovers_the_paper_curve_from_noisy_points() {
        // 2 % Gaussian noise (s.d. 0.02·y, ≤ 0.14 m/s) on 95 points. Observed over these 20
        // seeds: x0 within 10 % of 94.29, the fitted curve within 0.09 m/s of the truth, the
        // seed-mean x0 2 % high (≈ 2 standard errors). Bounds: 25 %, 0.25 m/s, 5 %.
        let x = cars(95);
        let mut x0s = Vec::new();
        for seed in 0..20 {
            let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
            let noise = Normal::new(0.0, 0.02).unwrap();
            let y: Vec<f64> = x
                .iter()
                .map(|&k| PAPER_FIT.eval(k) * (1.0 + noise.sample(&mut rng)))
                .collect();
            let f = fit_exponential(&x, &y).unwrap();
            assert!(rel(f.x0, 94.29) < 0.25, "seed {seed}: {f:?}");
            for &k in &x {
                assert!(
                    (f.eval(k) - PAPER_FIT.eval(k)).abs() < 0.25,
                    "seed {seed} car {k}"
                );
            }
            x0s.push(f.x0);
        }
        let mean = x0s.iter().sum::<f64>() / x0s.len() as f64;
        assert!(rel(mean, 94.29) < 0.05, "mean x0 {mean}");
    }

    #[test]
    fn fits_convex_growth_with_negative_x0() {
        // y = 0.1·exp(x/20) + 1: a = 0.1, x0 = −20, y0 = 1.
        let x = cars(60);
        let y: Vec<f64> = x.iter().map(|&k| 0.1 * (k / 20.0).exp() + 1.0).collect();
        let f = fit_exponential(&x, &y).unwrap();
        assert!(rel(f.a, 0.1) < 1e-8 && rel(f.x0, -20.0) < 1e-8 && rel(f.y0, 1.0) < 1e-8);
    }

    #[test]
    fn fits_convex_decay() {
        // y = 5·exp(−x/15) + 2 on non-uniform, unsorted x.
        let x: [f64; 8] = [30.0, 0.5, 3.0, 7.5, 12.0, 20.0, 45.0, 1.0];
        let y: Vec<f64> = x.iter().map(|&k| 5.0 * (-k / 15.0).exp() + 2.0).collect();
        let f = fit_exponential(&x, &y).unwrap();
        assert!(rel(f.a, 5.0) < 1e-8 && rel(f.x0, 15.0) < 1e-8 && rel(f.y0, 2.0) < 1e-8);
    }

    #[test]
    fn refuses_bad_input_with_reasons() {
        let e = fit_exponential(&[1.0, 2.0], &[1.0, 2.0]).unwrap_err();
        assert!(e.message().contains("at least 3 points"), "{e}");
        let e = fit_exponential(&[1.0, 2.0, 3.0], &[1.0, 2.0]).unwrap_err();
        assert!(e.message().contains("x has 3 values but y has 2"), "{e}");
        let e = fit_exponential(&[1.0, 2.0, 3.0, 4.0], &[1.0, f64::NAN, 2.0, 3.0]).unwrap_err();
        assert!(
            e.message().contains("point 2") && e.message().contains("NaN"),
            "{e}"
        );
        let e = fit_exponential(&[1.0, 1.0, 2.0, 2.0], &[1.0, 2.0, 3.0, 4.0]).unwrap_err();
        assert!(e.message().contains("3 distinct x values"), "{e}");
        let e = fit_exponential(&cars(10), &[4.2; 10]).unwrap_err();
        assert!(e.message().contains("constant"), "{e}");
    }

    #[test]
    fn refuses_straight_lines() {
        let x = cars(40);
        let y: Vec<f64> = x.iter().map(|&k| 0.3 + 0.07 * k).collect();
        let e = fit_exponential(&x, &y).unwrap_err();
        assert!(matches!(e, AnalysisError::NoCurvature(_)), "{e:?}");
        assert!(e.message().contains("look linear"), "{e}");
        // Decreasing lines too.
        let y: Vec<f64> = x.iter().map(|&k| 5.0 - 0.1 * k).collect();
        assert!(matches!(
            fit_exponential(&x, &y),
            Err(AnalysisError::NoCurvature(_))
        ));
    }

    #[test]
    fn refuses_steps() {
        let x = cars(40);
        let y: Vec<f64> = x.iter().map(|&k| if k < 2.0 { 0.0 } else { 1.0 }).collect();
        let e = fit_exponential(&x, &y).unwrap_err();
        assert!(e.message().contains("step"), "{e}");
    }

    #[test]
    fn formulas_fold_their_signs() {
        // The example: a = 2.33, x0 = −143, y0 = −2.23 once printed as
        // "2.33·exp(−x/-143) + -2.23".
        let convex = ExpCurve {
            a: 2.3312,
            x0: -143.21,
            y0: -2.2298,
        };
        assert_eq!(convex.formula(3), "2.33·exp(x/143) − 2.23");
        assert_eq!(
            crate::analysis::PAPER_FIT.formula(4),
            "−10.4·exp(−x/94.29) + 10.56"
        );
        // The formula evaluates as the curve does: exp(x/143) = exp(−x/(−143)).
        let x: f64 = 50.0;
        let printed = 2.3312 * (x / 143.21).exp() - 2.2298;
        assert!((convex.eval(x) - printed).abs() < 1e-12);
    }
}
