//! The horizontal shift of Figure 4 and Appendix B: std-of-speed datasets whose leaders differ
//! in their own std start at different points of one growth curve, so each dataset i is moved
//! along the car axis by Δ_i (car k plotted at k + Δ_i) until all of them fall on one curve.
//!
//! Method. The common curve is the paper's form F(x) = a·exp(−x/x0) + y0 (Figure 4b). The shifts
//! and F minimise the total squared misfit Σ_i Σ_j (y_ij − F(x_ij + Δ_i))² by alternating exact
//! minimisations — refit F to all shifted points ([`fit_exponential`]), then re-solve each free
//! shift for the current F by a 1-D scan and golden-section refinement — which lowers the misfit
//! at every step, until no shift moves by more than 10⁻⁸ × the x span. Shifts are real numbers.
//! At least one shift must be fixed (by default dataset 1 at 0): since
//! F(x + Δ) = (a·e^{−Δ/x0})·e^{−x/x0} + y0, a shift common to every dataset is absorbed into a
//! and cannot be determined. Free shifts are searched within ±3 × the pooled x span.

use super::fit::golden_min;
use super::{fit_exponential, AnalysisError, ExpFit};
use serde::Serialize;

/// Most alternating rounds before giving up.
const MAX_ROUNDS: usize = 2000;
/// Scan points for one shift.
const SHIFT_SCAN: usize = 601;

/// The collapsed datasets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collapse {
    /// Δ_i per dataset, in cars (car k of dataset i sits at k + Δ_i on the common curve).
    pub shifts: Vec<f64>,
    /// Whether each shift was fixed by the caller (true) or fitted.
    pub fixed: Vec<bool>,
    /// The common curve fitted to all shifted points.
    pub fit: ExpFit,
    /// RMSE of each dataset against the common curve, m/s.
    pub dataset_rmse: Vec<f64>,
    /// Alternating rounds used (0 when every shift was fixed).
    pub rounds: usize,
}

/// Checks the datasets: at least one, none empty, every value finite.
fn check(datasets: &[Vec<(f64, f64)>]) -> Result<f64, AnalysisError> {
    if datasets.is_empty() {
        return Err(AnalysisError::Input("collapse: no datasets given".into()));
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, d) in datasets.iter().enumerate() {
        if d.is_empty() {
            return Err(AnalysisError::Input(format!(
                "collapse: dataset {} has no points",
                i + 1
            )));
        }
        for (j, &(x, y)) in d.iter().enumerate() {
            if !x.is_finite() || !y.is_finite() {
                return Err(AnalysisError::Input(format!(
                    "collapse: dataset {} point {} is ({x}, {y}), not finite",
                    i + 1,
                    j + 1
                )));
            }
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    Ok((hi - lo).max(1.0))
}

/// Fits the common curve to every dataset shifted by `shifts`.
fn common_fit(datasets: &[Vec<(f64, f64)>], shifts: &[f64]) -> Result<ExpFit, AnalysisError> {
    let (x, y): (Vec<f64>, Vec<f64>) = datasets
        .iter()
        .zip(shifts)
        .flat_map(|(d, &s)| d.iter().map(move |&(x, y)| (x + s, y)))
        .unzip();
    fit_exponential(&x, &y).map_err(|e| match e {
        AnalysisError::NoCurvature(m) => AnalysisError::NoCurvature(format!(
            "collapse: the shifted datasets have no common curvature to align on ({m})"
        )),
        other => other,
    })
}

fn misfit(fit: &ExpFit, points: &[(f64, f64)], shift: f64) -> f64 {
    points
        .iter()
        .map(|&(x, y)| (y - fit.eval(x + shift)).powi(2))
        .sum()
}

/// The shift of one dataset that best matches `fit`, within ±`range`.
fn best_shift(
    fit: &ExpFit,
    points: &[(f64, f64)],
    range: f64,
    index: usize,
) -> Result<f64, AnalysisError> {
    let step = 2.0 * range / (SHIFT_SCAN - 1) as f64;
    let grid: Vec<f64> = (0..SHIFT_SCAN).map(|i| -range + step * i as f64).collect();
    let values: Vec<f64> = grid.iter().map(|&s| misfit(fit, points, s)).collect();
    let best = (0..SHIFT_SCAN)
        .min_by(|&i, &j| values[i].total_cmp(&values[j]))
        .unwrap_or(0);
    if best == 0 || best == SHIFT_SCAN - 1 {
        return Err(AnalysisError::NoSolution(format!(
            "collapse: dataset {} cannot be matched to the common curve within ±{range:.1} cars \
             (its values lie outside the curve's range, {:.3} to {:.3} m/s)",
            index + 1,
            fit.eval(-range),
            fit.eval(range)
        )));
    }
    let (s, _) = golden_min(grid[best - 1], grid[best + 1], 200, |s| {
        misfit(fit, points, s)
    });
    Ok(s)
}

/// The common fit and per-dataset RMSE for given shifts.
fn finish(
    datasets: &[Vec<(f64, f64)>],
    shifts: Vec<f64>,
    fixed: Vec<bool>,
    rounds: usize,
) -> Result<Collapse, AnalysisError> {
    let fit = common_fit(datasets, &shifts)?;
    let dataset_rmse = datasets
        .iter()
        .zip(&shifts)
        .map(|(d, &s)| (misfit(&fit, d, s) / d.len() as f64).sqrt())
        .collect();
    Ok(Collapse {
        shifts,
        fixed,
        fit,
        dataset_rmse,
        rounds,
    })
}

/// Evaluates caller-chosen (e.g. edited) shifts: the common fit and each dataset's misfit.
pub fn collapse_with_shifts(
    datasets: &[Vec<(f64, f64)>],
    shifts: &[f64],
) -> Result<Collapse, AnalysisError> {
    check(datasets)?;
    if shifts.len() != datasets.len() {
        return Err(AnalysisError::Input(format!(
            "collapse: {} shifts given for {} datasets",
            shifts.len(),
            datasets.len()
        )));
    }
    if let Some(i) = shifts.iter().position(|s| !s.is_finite()) {
        return Err(AnalysisError::Input(format!(
            "collapse: the shift of dataset {} is {}, not finite",
            i + 1,
            shifts[i]
        )));
    }
    finish(datasets, shifts.to_vec(), vec![true; shifts.len()], 0)
}

/// Shifts every dataset onto one exponential curve. `fixed[i] = Some(Δ)` keeps dataset i at Δ,
/// `None` fits it; an empty `fixed` means dataset 1 at 0 and the rest fitted. Each dataset is a
/// list of (car index, std in m/s) points.
pub fn collapse(
    datasets: &[Vec<(f64, f64)>],
    fixed: &[Option<f64>],
) -> Result<Collapse, AnalysisError> {
    let span = check(datasets)?;
    let fixed: Vec<Option<f64>> = if fixed.is_empty() {
        std::iter::once(Some(0.0))
            .chain(std::iter::repeat(None))
            .take(datasets.len())
            .collect()
    } else {
        fixed.to_vec()
    };
    if fixed.len() != datasets.len() {
        return Err(AnalysisError::Input(format!(
            "collapse: {} fixed-shift entries given for {} datasets",
            fixed.len(),
            datasets.len()
        )));
    }
    if let Some(i) = fixed.iter().position(|f| f.is_some_and(|s| !s.is_finite())) {
        return Err(AnalysisError::Input(format!(
            "collapse: the fixed shift of dataset {} is not finite",
            i + 1
        )));
    }
    if fixed.iter().all(Option::is_none) {
        return Err(AnalysisError::Input(
            "collapse: fix at least one shift (the reference dataset); a shift common to all \
             datasets cannot be determined"
                .into(),
        ));
    }
    let is_fixed: Vec<bool> = fixed.iter().map(Option::is_some).collect();
    let mut shifts: Vec<f64> = fixed.iter().map(|f| f.unwrap_or(0.0)).collect();
    if is_fixed.iter().all(|&f| f) {
        return finish(datasets, shifts, is_fixed, 0);
    }
    let range = 3.0 * span;

    // Start from the curve of the fixed datasets alone (or of everything unshifted if they
    // are too few to fit), then match every free dataset to it.
    let reference: Vec<Vec<(f64, f64)>> = datasets
        .iter()
        .zip(&is_fixed)
        .filter(|(_, &f)| f)
        .map(|(d, _)| d.clone())
        .collect();
    let ref_shifts: Vec<f64> = shifts
        .iter()
        .zip(&is_fixed)
        .filter(|(_, &f)| f)
        .map(|(&s, _)| s)
        .collect();
    let mut fit = match common_fit(&reference, &ref_shifts) {
        Ok(f) => f,
        Err(_) => common_fit(datasets, &shifts)?,
    };
    for round in 0..MAX_ROUNDS {
        let mut moved: f64 = 0.0;
        for (i, d) in datasets.iter().enumerate() {
            if !is_fixed[i] {
                let s = best_shift(&fit, d, range, i)?;
                moved = moved.max((s - shifts[i]).abs());
                shifts[i] = s;
            }
        }
        fit = common_fit(datasets, &shifts)?;
        if round > 0 && moved <= 1e-8 * span {
            return finish(datasets, shifts, is_fixed, round + 1);
        }
    }
    Err(AnalysisError::NoSolution(format!(
        "collapse: the shifts did not settle within {MAX_ROUNDS} rounds (last shifts {shifts:?})"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::PAPER_FIT;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    /// The paper curve at cars first..=last, relabelled 1..: true shift first − 1.
    fn cut(first: usize, last: usize, noise: f64, rng: &mut impl rand::Rng) -> Vec<(f64, f64)> {
        let g = Normal::new(0.0, noise.max(1e-300)).unwrap();
        (first..=last)
            .map(|k| {
                let e = if noise > 0.0 { g.sample(rng) } else { 0.0 };
                ((k + 1 - first) as f64, PAPER_FIT.eval(k as f64) * (1.0 + e))
            })
            .collect()
    }

    fn three(noise: f64, seed: u64) -> Vec<Vec<(f64, f64)>> {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        vec![
            cut(1, 40, noise, &mut rng),  // shift 0
            cut(11, 40, noise, &mut rng), // shift +10
            cut(26, 60, noise, &mut rng), // shift +25
        ]
    }

    #[test]
    fn recovers_exact_offsets() {
        let c = collapse(&three(0.0, 0), &[]).unwrap();
        assert_eq!(c.shifts[0], 0.0);
        assert!((c.shifts[1] - 10.0).abs() < 1e-6, "{c:?}");
        assert!((c.shifts[2] - 25.0).abs() < 1e-6, "{c:?}");
        assert!(
            (c.fit.x0 - 94.29).abs() < 1e-4 && c.fit.rmse < 1e-8,
            "{c:?}"
        );
        assert_eq!(c.fixed, vec![true, false, false]);
    }

    #[test]
    fn recovers_offsets_from_noisy_data_within_a_car() {
        // 3 % multiplicative noise (≤ 0.17 m/s), 10 seeds: every shift within ±1 car (observed
        // ≤ 0.55), each dataset's misfit at the noise level, 0.03 × its rms std (observed ≤ 1.02×;
        // bound 1.5×).
        for seed in 0..10 {
            let data = three(0.03, seed);
            let c = collapse(&data, &[]).unwrap();
            assert!(
                (c.shifts[1] - 10.0).abs() < 1.0,
                "seed {seed}: {:?}",
                c.shifts
            );
            assert!(
                (c.shifts[2] - 25.0).abs() < 1.0,
                "seed {seed}: {:?}",
                c.shifts
            );
            for (d, r) in data.iter().zip(&c.dataset_rmse) {
                let rms = (d.iter().map(|p| p.1 * p.1).sum::<f64>() / d.len() as f64).sqrt();
                assert!(*r < 1.5 * 0.03 * rms, "seed {seed}: {:?}", c.dataset_rmse);
            }
        }
    }

    #[test]
    fn another_dataset_can_be_the_reference() {
        // Fix dataset 2 at its true +10: the others follow.
        let c = collapse(&three(0.0, 0), &[None, Some(10.0), None]).unwrap();
        assert!(
            c.shifts[0].abs() < 1e-6 && (c.shifts[2] - 25.0).abs() < 1e-6,
            "{c:?}"
        );
        // Fix dataset 2 at 0 instead: every shift moves by −10.
        let c = collapse(&three(0.0, 0), &[None, Some(0.0), None]).unwrap();
        assert!((c.shifts[0] + 10.0).abs() < 1e-6 && (c.shifts[2] - 15.0).abs() < 1e-6);
    }

    #[test]
    fn edited_shifts_are_scored() {
        let data = three(0.0, 0);
        let right = collapse_with_shifts(&data, &[0.0, 10.0, 25.0]).unwrap();
        assert!(right.fit.rmse < 1e-8 && right.rounds == 0);
        let wrong = collapse_with_shifts(&data, &[0.0, 5.0, 25.0]).unwrap();
        assert!(wrong.dataset_rmse[1] > 0.1, "{wrong:?}");
        assert!(collapse_with_shifts(&data, &[0.0, 1.0]).is_err());
        assert!(collapse_with_shifts(&data, &[0.0, f64::NAN, 1.0]).is_err());
    }

    #[test]
    fn bad_input_is_named() {
        let e = collapse(&[], &[]).unwrap_err();
        assert!(e.message().contains("no datasets"), "{e}");
        let e = collapse(&[vec![(1.0, 1.0)], vec![]], &[]).unwrap_err();
        assert!(e.message().contains("dataset 2 has no points"), "{e}");
        let e = collapse(&[vec![(1.0, 1.0), (2.0, f64::NAN)]], &[]).unwrap_err();
        assert!(e.message().contains("dataset 1 point 2"), "{e}");
        let e = collapse(&three(0.0, 0), &[None, None, None]).unwrap_err();
        assert!(e.message().contains("fix at least one"), "{e}");
        let e = collapse(&three(0.0, 0), &[None]).unwrap_err();
        assert!(
            e.message().contains("1 fixed-shift entries given for 3"),
            "{e}"
        );
        // Straight lines give nothing to align on.
        let line = |o: f64| (1..=20).map(|k| (k as f64, 0.1 * (k as f64 + o))).collect();
        let e = collapse(&[line(0.0), line(5.0)], &[]).unwrap_err();
        assert!(matches!(e, AnalysisError::NoCurvature(_)), "{e:?}");
    }
}
