//! Concave, convex or linear: the shape of the initial growth of a std-of-speed curve.
//!
//! The paper's point (Sections 3–5) is the shape of the *front* of the curve: linear theory
//! (‖H‖∞ⁿ, eq. 10) makes small disturbances grow convexly over the first cars, while the field
//! data and the 2D-region stochastic models grow concavely from the leader on. Saturation at the
//! tail ("capped by the physical limits of speeds") makes every curve concave eventually, so the
//! verdict looks only at cars 1..K (default K = 40).
//!
//! Statistic. Over cars 1..K, with t = (k − 1)/(K − 1) ∈ [0, 1], fit
//! y ≈ b0 + b1·t + b2·t² by weighted least squares with weights 1/ŷ_k² (ŷ from an unweighted
//! first pass, floored at 10 % of the largest ŷ): a std estimated from a time window has a
//! sampling error proportional to the std itself, so every car counts by its *relative* error,
//! and the low-valued first cars — where the shape of the initial growth shows — are not drowned
//! by the large values further back. The scale-free curvature is
//!
//! q = 2·b2 / |b1 + b2| = (slope at car K − slope at car 1) / |mean slope|,
//!
//! negative for concave, positive for convex, 0 for a straight line; its standard error `se`
//! comes from the weighted residuals (delta method). Reference values (K = 40): the paper's fit
//! −10.4·exp(−k/94.29) + 10.56 has q = −0.43, √k −1.78, 1.05^k − 1 +1.53, k² +1.90.
//!
//! Verdict, from the fitted quadratic ŷ(t) and its net growth G = ŷ(1) − ŷ(0) (car K's fitted
//! std minus car 1's), against the noise level ε = max(10⁻⁶ m/s, 0.2 × the front's mean std):
//! - `NoGrowth` when G ≤ ε: the std ends the front within 20 % of its level above where it
//!   started, or below it — it stays at the leader's noise level (Figure 7's FVDM, whose
//!   ‖H‖∞ = 1.0054 barely amplifies the leader's 0.1 m/s), or a deterministic run without a
//!   disturbance (~10⁻¹¹ m/s). The curvature of so small a growth says nothing about the
//!   paper's question, so q is not shown for it ([`ConcavityReport::shown_curvature`]);
//! - otherwise `Linear` when |q| ≤ max(0.2, 2·se): growth with no curvature that is both
//!   material and significant at about 95 %;
//! - otherwise `Concave` (q < 0) or `Convex` (q > 0).
//!
//! Because G > 0 outside `NoGrowth`, the mean slope b1 + b2 = G is positive wherever q is
//! read, so its sign means what the word says. [`ConcavityReport::describe`] is the one text
//! of a verdict (the page's Table 1 and facts line, the CLI's table): the word, then q ± se where
//! q means something, else the growth as a share of the level.
//!
//! Detection limit. Over 40 cars with 5 % multiplicative noise the paper curve is called
//! concave in 99 % of draws; with 10 % noise its curvature is only ~2.2 standard errors from 0
//! and about half the draws are called linear (never convex). Strongly curved shapes (√k, 1.05^k,
//! k²) keep their verdict at 10 % noise.

use super::AnalysisError;
use serde::{Deserialize, Serialize};

/// Default number of front cars the verdict looks at.
pub const DEFAULT_FRONT: usize = 40;
/// |q| at or below this is a straight line whatever the noise.
pub const LINEAR_CURVATURE: f64 = 0.2;
/// A curvature counts only when |q| exceeds this many standard errors.
pub const SIGNIFICANCE_Z: f64 = 2.0;
/// A front whose fitted net growth is at most this fraction of its mean std does not grow.
pub const NO_GROWTH_RELATIVE: f64 = 0.2;
/// ... or at most this many m/s.
pub const NO_GROWTH_ABSOLUTE: f64 = 1e-6;
/// Weights use ŷ floored at this fraction of the largest ŷ.
const WEIGHT_FLOOR: f64 = 0.1;
/// Fewest front cars: 3 coefficients plus 2 degrees of freedom for the standard error.
const MIN_CARS: usize = 5;

/// The shape of the front of a std-of-speed curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The std grows ever more slowly along the front (curvature significantly below 0): the paper's finding.
    Concave,
    /// The std grows ever faster along the front (curvature significantly above 0), as linear instability predicts.
    Convex,
    /// The std grows, at a rate no different from constant.
    Linear,
    /// The std does not grow along the front beyond its noise level (net growth ≤ 20 % of
    /// the front's mean std).
    NoGrowth,
}

impl Verdict {
    /// The word the page, the CLI and the CSV print: "concave", "convex", "linear",
    /// "no growth".
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Concave => "concave",
            Verdict::Convex => "convex",
            Verdict::Linear => "linear",
            Verdict::NoGrowth => "no growth",
        }
    }

    /// Whether the curvature q says something about this verdict (not for `NoGrowth`).
    pub fn has_curvature(self) -> bool {
        self != Verdict::NoGrowth
    }
}

/// The verdict and the statistics it rests on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConcavityReport {
    /// The shape of the front.
    pub verdict: Verdict,
    /// Front cars used: 1..=cars (the requested front, or the whole curve if shorter).
    pub cars: usize,
    /// q = 2·b2/|b1 + b2|: (slope at the last front car − slope at car 1)/|mean slope|.
    pub curvature: f64,
    /// Standard error of `curvature`.
    pub curvature_se: f64,
    /// (b0, b1, b2) of y ≈ b0 + b1·t + b2·t², t = (k − 1)/(cars − 1), y in m/s.
    pub quadratic: [f64; 3],
    /// Range of the fitted quadratic over the front, m/s.
    pub range: f64,
    /// Net growth G = ŷ(car K) − ŷ(car 1) of the fitted quadratic, m/s (the no-growth test).
    pub growth: f64,
    /// Mean std over the front cars, m/s.
    pub mean: f64,
    /// std(cars/2)/std(cars): std(20)/std(40) for a 40-car front; 0.5 for a line through 0,
    /// above for concave growth from 0. `None` when std(cars) is 0.
    pub mid_ratio: Option<f64>,
}

/// Solves the 3×3 system `a·x = b` by Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for i in 0..3 {
        let p = (i..3).max_by(|&r, &s| a[r][i].abs().total_cmp(&a[s][i].abs()))?;
        if a[p][i] == 0.0 || !a[p][i].is_finite() {
            return None;
        }
        a.swap(i, p);
        b.swap(i, p);
        for r in 0..3 {
            if r != i {
                let f = a[r][i] / a[i][i];
                let pivot = a[i];
                for (x, p) in a[r].iter_mut().zip(pivot) {
                    *x -= f * p;
                }
                b[r] -= f * b[i];
            }
        }
    }
    Some([b[0] / a[0][0], b[1] / a[1][1], b[2] / a[2][2]])
}

/// Weighted least-squares quadratic: coefficients and the normal matrix XᵀWX.
fn weighted_quadratic(t: &[f64], y: &[f64], w: &[f64]) -> Option<([f64; 3], [[f64; 3]; 3])> {
    let mut m = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for ((&t, &y), &w) in t.iter().zip(y).zip(w) {
        let p = [1.0, t, t * t];
        for i in 0..3 {
            rhs[i] += w * p[i] * y;
            for j in 0..3 {
                m[i][j] += w * p[i] * p[j];
            }
        }
    }
    Some((solve3(m, rhs)?, m))
}

fn quad(b: &[f64; 3], t: f64) -> f64 {
    b[0] + t * (b[1] + t * b[2])
}

/// The concave/convex/linear/no-growth verdict for cars 1..`front` of a std-of-speed `curve`
/// (element 0 = car 1, in m/s). Uses the whole curve when it is shorter than `front`; needs at
/// least 5 cars. Errors name the car with a negative or non-finite std.
pub fn concavity(curve: &[f64], front: usize) -> Result<ConcavityReport, AnalysisError> {
    let cars = front.min(curve.len());
    if cars < MIN_CARS {
        return Err(AnalysisError::Input(format!(
            "concavity: needs at least {MIN_CARS} front cars, got {cars} (curve of {} cars, \
             front {front})",
            curve.len()
        )));
    }
    let y = &curve[..cars];
    if let Some(k) = y.iter().position(|v| !v.is_finite() || *v < 0.0) {
        return Err(AnalysisError::Input(format!(
            "concavity: the std at car {} is {}; a standard deviation is a finite number ≥ 0",
            k + 1,
            y[k]
        )));
    }
    let t: Vec<f64> = (0..cars).map(|k| k as f64 / (cars - 1) as f64).collect();
    let singular = || AnalysisError::NoSolution("concavity: the quadratic fit is singular".into());
    let (b_first, _) = weighted_quadratic(&t, y, &vec![1.0; cars]).ok_or_else(singular)?;
    let fitted: Vec<f64> = t.iter().map(|&t| quad(&b_first, t).abs()).collect();
    let floor = WEIGHT_FLOOR * fitted.iter().fold(0.0_f64, |m, &v| m.max(v));
    let mean = y.iter().sum::<f64>() / cars as f64;
    let mid_ratio = (y[cars - 1] > 0.0).then(|| y[cars / 2 - 1] / y[cars - 1]);

    let front_range = |b: &[f64; 3]| {
        // Extremes of the quadratic on [0, 1]: the ends and the vertex if inside.
        let mut vals = vec![quad(b, 0.0), quad(b, 1.0)];
        if b[2] != 0.0 {
            let tv = -b[1] / (2.0 * b[2]);
            if (0.0..=1.0).contains(&tv) {
                vals.push(quad(b, tv));
            }
        }
        let hi = vals.iter().fold(f64::MIN, |m, &v| m.max(v));
        let lo = vals.iter().fold(f64::MAX, |m, &v| m.min(v));
        hi - lo
    };
    if floor <= 0.0 {
        // The first pass is identically 0: every std is 0.
        return Ok(ConcavityReport {
            verdict: Verdict::NoGrowth,
            cars,
            curvature: 0.0,
            curvature_se: 0.0,
            quadratic: b_first,
            range: front_range(&b_first),
            growth: b_first[1] + b_first[2],
            mean,
            mid_ratio,
        });
    }
    let w: Vec<f64> = fitted.iter().map(|&f| 1.0 / f.max(floor).powi(2)).collect();
    let (b, normal) = weighted_quadratic(&t, y, &w).ok_or_else(singular)?;
    let range = front_range(&b);

    // Curvature and its standard error: Cov(b) = s²·(XᵀWX)⁻¹, s² = Σw·r²/(n − 3).
    let s2 = t
        .iter()
        .zip(y)
        .zip(&w)
        .map(|((&t, &y), &w)| w * (y - quad(&b, t)).powi(2))
        .sum::<f64>()
        / (cars - 3) as f64;
    let slope = b[1] + b[2];
    let q = 2.0 * b[2] / slope.abs();
    // ∂q/∂b1 and ∂q/∂b2 (q does not depend on b0).
    let sg = slope.signum();
    let g = [
        0.0,
        -2.0 * b[2] * sg / (slope * slope),
        2.0 / slope.abs() - 2.0 * b[2] * sg / (slope * slope),
    ];
    let cg = solve3(normal, g).ok_or_else(singular)?; // (XᵀWX)⁻¹·g
    let se = (s2 * (g[1] * cg[1] + g[2] * cg[2])).max(0.0).sqrt();

    let verdict = if slope <= NO_GROWTH_ABSOLUTE.max(NO_GROWTH_RELATIVE * mean) {
        Verdict::NoGrowth
    } else if q.is_nan() || q.abs() <= LINEAR_CURVATURE.max(SIGNIFICANCE_Z * se) {
        Verdict::Linear
    } else if q < 0.0 {
        Verdict::Concave
    } else {
        Verdict::Convex
    };
    Ok(ConcavityReport {
        verdict,
        cars,
        curvature: q,
        curvature_se: se,
        quadratic: b,
        range,
        growth: slope,
        mean,
        mid_ratio,
    })
}

impl ConcavityReport {
    /// q where it means something (the front grows), `None` for `NoGrowth`.
    pub fn shown_curvature(&self) -> Option<(f64, f64)> {
        self.verdict
            .has_curvature()
            .then_some((self.curvature, self.curvature_se))
    }

    /// The verdict as the page and the CLI print it: "concave (q −1.89 ± 0.38)", or for a
    /// front that does not grow "no growth (+12 % of its level)" — never a q that could
    /// contradict the word.
    pub fn describe(&self) -> String {
        match self.shown_curvature() {
            Some((q, se)) => format!(
                "{} (q {} ± {})",
                self.verdict.label(),
                crate::format::signed(q, 2),
                crate::format::fixed(se, 2)
            ),
            None if self.mean > 0.0 => format!(
                "{} ({}{} % of its level)",
                self.verdict.label(),
                if self.growth >= 0.0 { "+" } else { "−" },
                crate::format::fixed((100.0 * self.growth / self.mean).abs(), 0)
            ),
            None => self.verdict.label().to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::PAPER_FIT;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    fn curve(f: impl Fn(f64) -> f64) -> Vec<f64> {
        (1..=95).map(|k| f(k as f64)).collect()
    }

    fn shapes() -> Vec<(&'static str, Vec<f64>, Verdict)> {
        vec![
            ("paper fit", curve(|k| PAPER_FIT.eval(k)), Verdict::Concave),
            ("sqrt", curve(|k| 0.6 * k.sqrt()), Verdict::Concave),
            (
                "geometric",
                curve(|k| 0.1 * (1.05f64.powf(k) - 1.0)),
                Verdict::Convex,
            ),
            ("quadratic", curve(|k| 0.002 * k * k), Verdict::Convex),
            ("line", curve(|k| 0.1 * k), Verdict::Linear),
            (
                "line with offset",
                curve(|k| 1.0 + 0.1 * k),
                Verdict::Linear,
            ),
        ]
    }

    #[test]
    fn clean_shapes_by_hand() {
        for (name, c, want) in shapes() {
            let r = concavity(&c, DEFAULT_FRONT).unwrap();
            assert_eq!(r.verdict, want, "{name}: {r:?}");
            assert_eq!(r.cars, 40);
        }
        // Exact quadratics are fitted exactly whatever the weights: y = k² on cars 1..40 is
        // 1 + 78t + 1521t² in t = (k − 1)/39, so q = 2·1521/(78 + 1521) = 1.9024.
        let r = concavity(&curve(|k| k * k), 40).unwrap();
        assert!((r.curvature - 3042.0 / 1599.0).abs() < 1e-9, "{r:?}");
        assert!((r.quadratic[1] - 78.0).abs() < 1e-8 && r.curvature_se < 1e-9);
        // A straight line has q = 0 and std(20)/std(40) = 0.5 through the origin.
        let r = concavity(&curve(|k| 0.1 * k), 40).unwrap();
        assert!(r.curvature.abs() < 1e-12 && (r.mid_ratio.unwrap() - 0.5).abs() < 1e-12);
        // The paper fit: std(20)/std(40) = 2.147706/3.755510 = 0.571881, q ≈ −0.43.
        let r = concavity(&curve(|k| PAPER_FIT.eval(k)), 40).unwrap();
        assert!((r.mid_ratio.unwrap() - 0.571_881_2).abs() < 1e-6);
        assert!((r.curvature + 0.43).abs() < 0.01, "{r:?}");
    }

    #[test]
    fn verdict_looks_at_the_front_not_the_tail() {
        // Convex growth that saturates after car 55 (a logistic curve, like OVM with leader
        // noise): convex over cars 1..40, concave over its tail, cars 60..95.
        let c = curve(|k| 0.1 + 5.0 / (1.0 + (-(k - 55.0) / 8.0).exp()));
        assert_eq!(concavity(&c, 40).unwrap().verdict, Verdict::Convex);
        assert_eq!(concavity(&c[59..], 40).unwrap().verdict, Verdict::Concave);
    }

    #[test]
    fn curves_that_do_not_grow() {
        // Deterministic models without a disturbance: ~1e-11 m/s of numerical noise.
        let c = curve(|k| 1e-11 * (1.0 + (k * 1.7).sin()));
        assert_eq!(concavity(&c, 40).unwrap().verdict, Verdict::NoGrowth);
        let zero = concavity(&[0.0; 40], 40).unwrap();
        assert_eq!(zero.verdict, Verdict::NoGrowth);
        assert_eq!(zero.describe(), "no growth");
        // A constant 2 m/s with a 5 % wiggle barely grows.
        let c = curve(|k| 2.0 + 0.05 * (k / 3.0).sin());
        assert_eq!(concavity(&c, 40).unwrap().verdict, Verdict::NoGrowth);
        // Figure 7's FVDM: the leader's 0.1 m/s noise barely amplified (‖H‖∞ = 1.0054), a small
        // rise with a strong convex curvature (the lab once printed "flat (q 7.2)"). Here
        // 0.1·(1 + 0.1·t³), t = (k − 1)/39: a rise of ~10 % of the level (the fitted quadratic's:
        // 9 % of the mean) with q above 3 is
        // "no growth", and no q is printed beside it.
        let c = curve(|k| 0.1 * (1.0 + 0.1 * ((k - 1.0) / 39.0).powi(3)));
        let r = concavity(&c, 40).unwrap();
        assert!(r.curvature > 3.0, "{r:?}");
        assert_eq!(r.verdict, Verdict::NoGrowth);
        assert_eq!(r.shown_curvature(), None);
        let text = r.describe();
        assert!(
            text.starts_with("no growth (+9 % of its level") && !text.contains('q'),
            "{text}"
        );
        // A falling std does not grow either, whatever its curvature.
        let r = concavity(&curve(|k| 3.0 - 0.05 * k), 40).unwrap();
        assert_eq!(r.verdict, Verdict::NoGrowth);
        assert!(r.describe().starts_with("no growth (−"), "{}", r.describe());
    }

    #[test]
    fn no_growth_ends_where_growth_passes_a_fifth_of_the_level() {
        // y = 1 + g·t over cars 1..40: G = g, mean = 1 + g/2, so the rule G ≤ 0.2·mean holds
        // for g ≤ 0.2/0.9 = 0.2222 and fails above.
        let line = |g: f64| -> Vec<f64> { (0..40).map(|k| 1.0 + g * k as f64 / 39.0).collect() };
        assert_eq!(
            concavity(&line(0.22), 40).unwrap().verdict,
            Verdict::NoGrowth
        );
        let r = concavity(&line(0.225), 40).unwrap();
        assert_eq!(r.verdict, Verdict::Linear);
        assert!((r.growth - 0.225).abs() < 1e-9, "{r:?}");
        assert_eq!(r.describe(), "linear (q 0.00 ± 0.00)");
        // Where the front grows, q is shown with its sign.
        let r = concavity(&curve(|k| PAPER_FIT.eval(k)), 40).unwrap();
        assert!(
            r.describe().starts_with("concave (q −0.4"),
            "{}",
            r.describe()
        );
        let r = concavity(&curve(|k| 0.002 * k * k), 40).unwrap();
        assert!(
            r.describe().starts_with("convex (q +1.9"),
            "{}",
            r.describe()
        );
    }

    #[test]
    fn noisy_shapes_keep_their_verdict() {
        // Multiplicative Gaussian noise, 200 draws per shape and level. Expected (from the
        // calibrated standard error): a line is called linear in ~95 % of draws (the 2-se test's
        // false-alarm rate; observed 92–99 %), so require ≥ 88 %; the paper curve at 5 %
        // noise is ≥ 4 se from linear, so require ≥ 95 %; √k, 1.05^k, k² keep their verdict in
        // every draw observed, so require ≥ 95 % at both levels. The paper curve at 10 % noise
        // sits at the detection limit (~60 % concave, the rest linear) and is only checked for
        // never flipping sign: a concave ↔ convex swap must never happen for any shape.
        for (name, c, want) in shapes() {
            for noise in [0.05, 0.10] {
                let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
                let g = Normal::new(0.0, noise).unwrap();
                let mut kept = 0;
                for _ in 0..200 {
                    let y: Vec<f64> = c
                        .iter()
                        .map(|v| v * (1.0_f64 + g.sample(&mut rng)).abs())
                        .collect();
                    let r = concavity(&y, 40).unwrap();
                    kept += usize::from(r.verdict == want);
                    let flipped = matches!(
                        (want, r.verdict),
                        (Verdict::Concave, Verdict::Convex) | (Verdict::Convex, Verdict::Concave)
                    );
                    assert!(!flipped, "{name} at {noise}: {r:?}");
                }
                let need = match (name, noise) {
                    ("paper fit", n) if n > 0.05 => 0,
                    ("line" | "line with offset", _) => 176,
                    _ => 190,
                };
                assert!(kept >= need, "{name} at {noise}: kept {kept}/200");
                eprintln!("{name} noise {noise}: kept {kept}/200");
            }
        }
    }

    #[test]
    fn bad_curves_are_refused() {
        let e = concavity(&[1.0, 2.0, 3.0, 4.0], 40).unwrap_err();
        assert!(e.message().contains("at least 5"), "{e}");
        let e = concavity(&[1.0, 2.0, f64::NAN, 4.0, 5.0, 6.0], 40).unwrap_err();
        assert!(e.message().contains("car 3"), "{e}");
        let e = concavity(&[1.0, 2.0, 3.0, -4.0, 5.0, 6.0], 40).unwrap_err();
        assert!(e.message().contains("car 4"), "{e}");
        // A short curve uses all its cars.
        assert_eq!(
            concavity(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 40).unwrap().cars,
            6
        );
    }

    #[test]
    fn verdict_serialises_in_lower_case() {
        assert_eq!(
            serde_json::to_string(&Verdict::Concave).unwrap(),
            "\"concave\""
        );
        assert_eq!(
            serde_json::to_string(&Verdict::NoGrowth).unwrap(),
            "\"no-growth\""
        );
        assert_eq!(Verdict::NoGrowth.label(), "no growth");
    }
}
