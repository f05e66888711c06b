//! Error tests of Section 5.5: RMSE (eq. 23) and RMSPE (eq. 24) of a simulated std-of-speed
//! curve x against field data y, over the cars both curves have (element 0 = car 1).
//!
//! The simulated leader's std is 0 when it drives at constant speed, which alone adds
//! √(1/N) ≥ 0.1 to RMSPE over cars 1..95, so RMSPE is also reported over cars 2..N
//! (docs/MODELS.md#errors).
//! Stochastic models are scored over several seeds: the mean and sample s.d. (divisor n − 1)
//! of the per-seed errors, and the errors of the seed-mean curve.

use super::{check_finite, AnalysisError, PAPER_FIT};
use serde::Serialize;

/// Both curves cut to the cars they share, checked finite.
fn shared<'a>(x: &'a [f64], y: &'a [f64]) -> Result<(&'a [f64], &'a [f64]), AnalysisError> {
    let n = x.len().min(y.len());
    if n == 0 {
        return Err(AnalysisError::Input(format!(
            "error test: the simulated curve has {} cars and the field curve {}; they share none",
            x.len(),
            y.len()
        )));
    }
    let (x, y) = (&x[..n], &y[..n]);
    check_finite(x, "simulated std", |i| format!("car {}", i + 1))?;
    check_finite(y, "field std", |i| format!("car {}", i + 1))?;
    Ok((x, y))
}

/// RMSE = √((1/N)·Σ (x_i − y_i)²), eq. (23), over the N cars both curves have.
pub fn rmse(x: &[f64], y: &[f64]) -> Result<f64, AnalysisError> {
    let (x, y) = shared(x, y)?;
    let s: f64 = x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum();
    Ok((s / x.len() as f64).sqrt())
}

/// RMSPE = √((1/N)·Σ ((x_i − y_i)/y_i)²), eq. (24), over the N cars both curves have.
/// A field value of 0 is an error naming the car.
pub fn rmspe(x: &[f64], y: &[f64]) -> Result<f64, AnalysisError> {
    let (x, y) = shared(x, y)?;
    if let Some(i) = y.iter().position(|&v| v == 0.0) {
        return Err(AnalysisError::Input(format!(
            "RMSPE: the field std at car {} is 0, and RMSPE divides by it",
            i + 1
        )));
    }
    let s: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| ((a - b) / b) * ((a - b) / b))
        .sum();
    Ok((s / x.len() as f64).sqrt())
}

/// The error tests of one curve against the field data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct CurveScores {
    /// Number of cars compared (N).
    pub cars: usize,
    /// Eq. (23) over cars 1..N.
    pub rmse: f64,
    /// Eq. (24) over cars 1..N.
    pub rmspe: f64,
    /// Eq. (24) over cars 2..N (leaves out the leader).
    pub rmspe_from_car_2: f64,
}

/// RMSE and RMSPE of `x` against `y` over the cars they share (at least 2).
pub fn curve_scores(x: &[f64], y: &[f64]) -> Result<CurveScores, AnalysisError> {
    let cars = x.len().min(y.len());
    if cars < 2 {
        return Err(AnalysisError::Input(format!(
            "error test: needs at least 2 shared cars (for RMSPE over cars 2..N), got {cars}"
        )));
    }
    Ok(CurveScores {
        cars,
        rmse: rmse(x, y)?,
        rmspe: rmspe(x, y)?,
        rmspe_from_car_2: rmspe(&x[1..cars], &y[1..cars])?,
    })
}

/// Mean and sample standard deviation (divisor n − 1; 0 for a single value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct MeanSd {
    /// The mean.
    pub mean: f64,
    /// The sample standard deviation (divisor n − 1; 0 for one value).
    pub sd: f64,
}

impl MeanSd {
    /// The mean and sample s.d. of `values` (NaN mean for none).
    pub fn of(values: &[f64]) -> MeanSd {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let sd = if values.len() > 1 {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        MeanSd { mean, sd }
    }
}

/// Error tests of several seeds of one model against one field curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedScore {
    /// Number of seeds scored.
    pub seeds: usize,
    /// Cars compared (N).
    pub cars: usize,
    /// Each seed's errors, in the order given.
    pub per_seed: Vec<CurveScores>,
    /// Mean and s.d. over seeds of the per-seed RMSE.
    pub rmse: MeanSd,
    /// Mean and s.d. over seeds of the per-seed RMSPE over cars 1..N.
    pub rmspe: MeanSd,
    /// Mean and s.d. over seeds of the per-seed RMSPE over cars 2..N.
    pub rmspe_from_car_2: MeanSd,
    /// The seed-mean std curve (cars 1..N).
    pub mean_curve: Vec<f64>,
    /// Errors of the seed-mean curve.
    pub mean_curve_errors: CurveScores,
}

/// Scores per-seed std curves (all of one length) against `reference` (e.g.
/// [`paper_reference`]) over the cars they share.
pub fn score_seeds(curves: &[Vec<f64>], reference: &[f64]) -> Result<SeedScore, AnalysisError> {
    let first = curves
        .first()
        .ok_or_else(|| AnalysisError::Input("error test: no seed curves given".into()))?;
    if let Some((i, c)) = curves
        .iter()
        .enumerate()
        .find(|(_, c)| c.len() != first.len())
    {
        return Err(AnalysisError::Input(format!(
            "error test: seed curve {} has {} cars but seed curve 1 has {}",
            i + 1,
            c.len(),
            first.len()
        )));
    }
    let per_seed = curves
        .iter()
        .enumerate()
        .map(|(i, c)| {
            curve_scores(c, reference)
                .map_err(|e| AnalysisError::Input(format!("seed curve {}: {}", i + 1, e.message())))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let cars = per_seed[0].cars;
    let n = curves.len() as f64;
    let mean_curve: Vec<f64> = (0..cars)
        .map(|k| curves.iter().map(|c| c[k]).sum::<f64>() / n)
        .collect();
    let pick = |f: fn(&CurveScores) -> f64| MeanSd::of(&per_seed.iter().map(f).collect::<Vec<_>>());
    Ok(SeedScore {
        seeds: curves.len(),
        cars,
        rmse: pick(|e| e.rmse),
        rmspe: pick(|e| e.rmspe),
        rmspe_from_car_2: pick(|e| e.rmspe_from_car_2),
        mean_curve_errors: curve_scores(&mean_curve, reference)?,
        mean_curve,
        per_seed,
    })
}

/// The default field reference: the paper's merged fit [`PAPER_FIT`] at cars 1..=n, in m/s.
pub fn paper_reference(n: usize) -> Vec<f64> {
    (1..=n).map(|k| PAPER_FIT.eval(k as f64)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_checked_values() {
        // Differences 0, 0, −2 → RMSE = √(4/3) = 1.154700538; relative −2/5 → √(0.16/3).
        let (x, y) = ([1.0, 2.0, 3.0], [1.0, 2.0, 5.0]);
        assert!((rmse(&x, &y).unwrap() - 1.154_700_538_379_251_5).abs() < 1e-15);
        assert!((rmspe(&x, &y).unwrap() - 0.230_940_107_675_850_3).abs() < 1e-15);
        let e = curve_scores(&x, &y).unwrap();
        // Cars 2..3: relative 0, −0.4 → √(0.16/2) = 0.282842712.
        assert!((e.rmspe_from_car_2 - 0.282_842_712_474_619).abs() < 1e-15);
        assert_eq!(e.cars, 3);
    }

    #[test]
    fn only_shared_cars_count() {
        // The extra simulated cars 4 and 5 are ignored.
        let (x, y) = ([1.0, 2.0, 3.0, 100.0, 100.0], [1.0, 2.0, 5.0]);
        assert!((rmse(&x, &y).unwrap() - (4.0_f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(curve_scores(&x, &y).unwrap().cars, 3);
    }

    #[test]
    fn a_still_leader_adds_a_tenth_to_rmspe_over_95_cars() {
        // The paper fit itself with car 1 at 0: one relative error of −1 in 95 → √(1/95).
        let field = paper_reference(95);
        let mut sim = field.clone();
        sim[0] = 0.0;
        let e = curve_scores(&sim, &field).unwrap();
        assert!((e.rmspe - (1.0_f64 / 95.0).sqrt()).abs() < 1e-14, "{e:?}");
        assert!(e.rmspe > 0.1);
        assert_eq!(e.rmspe_from_car_2, 0.0);
        // RMSE: |0 − 0.269715| / √95.
        assert!((e.rmse - 0.269_715_191_835_548 / 95f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_named() {
        let e = rmspe(&[1.0, 2.0, 3.0], &[1.0, 0.0, 2.0]).unwrap_err();
        assert!(
            e.message().contains("car 2") && e.message().contains("is 0"),
            "{e}"
        );
        let e = rmse(&[1.0, f64::INFINITY], &[1.0, 2.0]).unwrap_err();
        assert!(e.message().contains("simulated std at car 2"), "{e}");
        let e = rmse(&[1.0, 2.0], &[f64::NAN, 2.0]).unwrap_err();
        assert!(e.message().contains("field std at car 1"), "{e}");
        assert!(rmse(&[], &[1.0]).is_err());
        assert!(curve_scores(&[1.0], &[1.0]).is_err());
    }

    #[test]
    fn seeds_are_scored_individually_and_as_a_mean() {
        let field = [1.0, 2.0, 4.0];
        // Seed A is 10 % high everywhere, seed B 10 % low: their mean is the field curve.
        let curves = vec![vec![1.1, 2.2, 4.4], vec![0.9, 1.8, 3.6]];
        let s = score_seeds(&curves, &field).unwrap();
        assert_eq!((s.seeds, s.cars), (2, 3));
        // Per-seed RMSPE is 0.1 for both → mean 0.1, sd 0.
        assert!((s.rmspe.mean - 0.1).abs() < 1e-12 && s.rmspe.sd.abs() < 1e-12);
        // Per-seed RMSE: √((0.01 + 0.04 + 0.16)/3) = √0.07 for both.
        assert!((s.rmse.mean - 0.07_f64.sqrt()).abs() < 1e-12);
        assert!(s.mean_curve_errors.rmse < 1e-12 && s.mean_curve_errors.rmspe < 1e-12);
        assert_eq!(s.per_seed.len(), 2);

        // Unequal errors: RMSE 0 and 1 → mean 0.5, sample sd √0.5.
        let curves = vec![vec![1.0, 2.0, 4.0], vec![2.0, 3.0, 5.0]];
        let s = score_seeds(&curves, &field).unwrap();
        assert!((s.rmse.mean - 0.5).abs() < 1e-12);
        assert!((s.rmse.sd - 0.5_f64.sqrt()).abs() < 1e-12);
        assert_eq!(s.mean_curve, vec![1.5, 2.5, 4.5]);
        assert!((s.mean_curve_errors.rmse - 0.5).abs() < 1e-12);
    }

    #[test]
    fn seed_problems_are_named() {
        let e = score_seeds(&[vec![1.0, 2.0], vec![1.0]], &[1.0, 2.0]).unwrap_err();
        assert!(e.message().contains("seed curve 2 has 1 cars"), "{e}");
        let e = score_seeds(&[vec![1.0, 2.0], vec![1.0, f64::NAN]], &[1.0, 2.0]).unwrap_err();
        assert!(
            e.message().contains("seed curve 2") && e.message().contains("car 2"),
            "{e}"
        );
        assert!(score_seeds(&[], &[1.0]).is_err());
    }
}
