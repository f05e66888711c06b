//! Growth along the platoon, link by link: the per-link amplification Γᵢ = σᵢ / σᵢ₋₁ of the
//! std of speed from car i − 1 to car i (cars 2..N), the measure recent calibration studies of
//! string stability report on real platoons, the same ratio Aᵢ / Aᵢ₋₁ of the peak-to-peak
//! speed amplitudes, and their summary.

use super::MeanSd;
use serde::Serialize;

/// Γᵢ = σᵢ / σᵢ₋₁ for cars 2..=N of one std curve (index 0 is car 2); NaN where σᵢ₋₁ is 0 or
/// either is not finite (a leader at constant speed has σ₁ = 0: Γ₂ does not exist).
pub fn amplification(std: &[f64]) -> Vec<f64> {
    std.windows(2)
        .map(|w| {
            if w[0] > 0.0 && w[0].is_finite() && w[1].is_finite() {
                w[1] / w[0]
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// The peak-to-peak amplitude of a speed series, A = max v − min v over its finite values
/// (NaN when it has none).
pub fn peak_to_peak(values: impl IntoIterator<Item = f64>) -> f64 {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo <= hi {
        hi - lo
    } else {
        f64::NAN
    }
}

/// The amplitude ratio Aᵢ / Aᵢ₋₁ for cars 2..=N of one curve of peak-to-peak amplitudes
/// (index 0 is car 2): the ratio of [`amplification`], NaN where Aᵢ₋₁ is 0.
pub fn amplitude_ratio(amplitudes: &[f64]) -> Vec<f64> {
    amplification(amplitudes)
}

/// Per-link amplification over several seeds' std curves (or, the same ratio, the amplitude
/// ratio over several seeds' amplitude curves): each link's mean and sample s.d.
/// over the seeds where it exists (NaN where it exists in none; s.d. 0 for one seed).
pub fn amplification_over_seeds(curves: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let per_seed: Vec<Vec<f64>> = curves.iter().map(|c| amplification(c)).collect();
    let links = per_seed.iter().map(Vec::len).max().unwrap_or(0);
    (0..links)
        .map(|j| {
            let vals: Vec<f64> = per_seed
                .iter()
                .filter_map(|g| g.get(j).copied())
                .filter(|g| g.is_finite())
                .collect();
            if vals.is_empty() {
                (f64::NAN, f64::NAN)
            } else {
                let m = MeanSd::of(&vals);
                (m.mean, m.sd)
            }
        })
        .unzip()
}

/// A per-link amplification in two numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AmplificationSummary {
    /// Links with a Γ (σᵢ₋₁ > 0).
    pub links: usize,
    /// Mean Γ over those links.
    pub mean: f64,
    /// Share of those links with Γ > 1 (the disturbance grew), 0 to 1.
    pub share_above_one: f64,
}

/// The summary of a per-link amplification (NaN links left out; `links` 0 and NaN means when
/// none has a value).
pub fn summarize(gamma: &[f64]) -> AmplificationSummary {
    let vals: Vec<f64> = gamma.iter().copied().filter(|g| g.is_finite()).collect();
    let n = vals.len();
    let nan_if_none = |v: f64| if n == 0 { f64::NAN } else { v };
    AmplificationSummary {
        links: n,
        mean: nan_if_none(vals.iter().sum::<f64>() / n.max(1) as f64),
        share_above_one: nan_if_none(
            vals.iter().filter(|&&g| g > 1.0).count() as f64 / n.max(1) as f64,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_is_the_ratio_of_consecutive_stds() {
        let g = amplification(&[0.0, 0.5, 1.0, 1.2, 1.2]);
        assert!(g[0].is_nan(), "σ₁ = 0: no Γ₂");
        assert_eq!(&g[1..], &[2.0, 1.2, 1.0]);
        let s = summarize(&g);
        assert_eq!(s.links, 3);
        assert!((s.mean - (2.0 + 1.2 + 1.0) / 3.0).abs() < 1e-15);
        assert!((s.share_above_one - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!(summarize(&[f64::NAN]).links, 0);
    }

    #[test]
    fn peak_to_peak_is_the_range_of_the_finite_values() {
        assert_eq!(peak_to_peak([3.0, f64::NAN, -1.5, 2.0]), 4.5);
        assert_eq!(peak_to_peak([7.0]), 0.0);
        assert!(peak_to_peak([f64::NAN]).is_nan());
        assert_eq!(amplitude_ratio(&[0.5, 1.0, 1.5]), vec![2.0, 1.5]);
    }

    #[test]
    fn over_seeds_each_link_has_its_mean_and_sd() {
        let (m, sd) = amplification_over_seeds(&[vec![1.0, 2.0, 3.0], vec![1.0, 4.0, 4.0]]);
        assert_eq!(m, vec![3.0, 1.25]);
        // Γ₂ is 2 and 4 on the two seeds: s.d. √((1² + 1²) / (2 − 1)).
        let want = 2f64.sqrt();
        assert!((sd[0] - want).abs() < 1e-15, "{sd:?}");
        // One seed: the curve's own ratios, s.d. 0.
        let (m, sd) = amplification_over_seeds(&[vec![0.5, 1.0]]);
        assert_eq!((m, sd), (vec![2.0], vec![0.0]));
    }
}
