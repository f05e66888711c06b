//! The empirical transfer function between two consecutive cars: Welch's cross-spectral
//! estimate from their speed series, the measured counterpart of the linear |H(jω)| of
//! Section 3 (eq. 10), for any platoon (simulated or measured, deterministic or stochastic).
//!
//! With x the speed of car k − 1 and y that of car k, each sampled every `dt` seconds: the
//! series are cut into half-overlapping segments of 2^m samples, each segment's mean removed
//! and a Hann window applied, and the segments' spectra averaged,
//! S_xx = Σ|X|², S_yy = Σ|Y|², S_xy = Σ conj(X)·Y. Then at ω = 2π·f_k (rad/s, f_k = k/(2^m·dt),
//! k = 1 … 2^(m−1)): gain |S_xy| / S_xx, phase arg S_xy (rad) and coherence
//! |S_xy|² / (S_xx·S_yy). The FFT is radix-2 with twiddles from `libm`, so an estimate has the
//! same bits natively and in wasm.

use super::AnalysisError;
use serde::Serialize;

/// Fewest samples a segment may have.
pub const MIN_SEGMENT_SAMPLES: usize = 16;

/// A transfer estimate between two speed series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TransferEstimate {
    /// Angular frequencies, rad/s (DC left out).
    pub omega: Vec<f64>,
    /// |S_xy| / S_xx at each ω.
    pub gain: Vec<f64>,
    /// arg S_xy at each ω, rad (negative: car k lags car k − 1).
    pub phase: Vec<f64>,
    /// |S_xy|² / (S_xx·S_yy) at each ω, 0 to 1.
    pub coherence: Vec<f64>,
    /// The segment's length, s (its samples × dt).
    pub segment_s: f64,
    /// Samples per segment (a power of two).
    pub segment_samples: usize,
    /// Segments averaged (half-overlapping).
    pub segments: usize,
}

/// The segment, in samples, for a wanted length of `seconds` at step `dt`: the largest power of
/// two not above `seconds / dt`.
pub fn segment_samples(seconds: f64, dt: f64) -> usize {
    let n = (seconds / dt + 1e-9).floor();
    if !(n.is_finite() && n >= 1.0) {
        return 0;
    }
    1 << (n.min((usize::MAX / 2) as f64) as usize).ilog2()
}

/// The default segment for `samples` samples: the largest power of two that gives at least 7
/// half-overlapping segments (a quarter of the series), for a smooth estimate.
pub fn default_segment_samples(samples: usize) -> usize {
    1 << (samples / 4).max(1).ilog2()
}

/// Welch's estimate of the transfer from `x` (car k − 1) to `y` (car k), both sampled every
/// `dt` s, with segments of `segment` samples (a power of two, at least
/// [`MIN_SEGMENT_SAMPLES`]; the series must hold at least two segments).
pub fn welch_transfer(
    x: &[f64],
    y: &[f64],
    dt: f64,
    segment: usize,
) -> Result<TransferEstimate, AnalysisError> {
    let bad = |m: String| Err(AnalysisError::Input(m));
    if x.len() != y.len() {
        return bad(format!(
            "the two speed series have {} and {} samples; they must be sampled together",
            x.len(),
            y.len()
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return bad(format!(
            "the sampling step {dt} s must be a positive number"
        ));
    }
    if segment < MIN_SEGMENT_SAMPLES || !segment.is_power_of_two() {
        return bad(format!(
            "a segment of {segment} samples; it must be a power of two of at least {MIN_SEGMENT_SAMPLES}"
        ));
    }
    if x.len() < 2 * segment {
        // Durations of whole samples, to the microsecond (0.1 · 37001 is 3700.1000000000004).
        let show = |s: f64| crate::budget::readable_number((s * 1e6).round() / 1e6);
        return bad(format!(
            "the window holds {} samples ({} s), shorter than two segments of {segment} samples ({} s): shorten the segment or widen the window",
            x.len(),
            show(x.len() as f64 * dt),
            show(segment as f64 * dt)
        ));
    }
    super::check_finite(x, "the speed of the car ahead", |i| {
        format!("sample {}", i + 1)
    })?;
    super::check_finite(y, "the speed of the car", |i| format!("sample {}", i + 1))?;
    let fft = Fft::new(segment);
    let hann: Vec<f64> = (0..segment)
        .map(|i| {
            let s = libm::sin(std::f64::consts::PI * i as f64 / segment as f64);
            s * s
        })
        .collect();
    let half = segment / 2;
    let mut sxx = vec![0.0; half + 1];
    let mut syy = vec![0.0; half + 1];
    let mut sxy_re = vec![0.0; half + 1];
    let mut sxy_im = vec![0.0; half + 1];
    let mut segments = 0;
    let (mut xr, mut xi, mut yr, mut yi) = (
        vec![0.0; segment],
        vec![0.0; segment],
        vec![0.0; segment],
        vec![0.0; segment],
    );
    let mut start = 0;
    while start + segment <= x.len() {
        for (src, re, im) in [(x, &mut xr, &mut xi), (y, &mut yr, &mut yi)] {
            let part = &src[start..start + segment];
            let mean = part.iter().sum::<f64>() / segment as f64;
            for i in 0..segment {
                re[i] = (part[i] - mean) * hann[i];
                im[i] = 0.0;
            }
            fft.run(re, im);
        }
        for k in 0..=half {
            sxx[k] += xr[k] * xr[k] + xi[k] * xi[k];
            syy[k] += yr[k] * yr[k] + yi[k] * yi[k];
            // conj(X)·Y
            sxy_re[k] += xr[k] * yr[k] + xi[k] * yi[k];
            sxy_im[k] += xr[k] * yi[k] - xi[k] * yr[k];
        }
        segments += 1;
        start += half;
    }
    let df = 1.0 / (segment as f64 * dt);
    let mut out = TransferEstimate {
        omega: Vec::with_capacity(half),
        gain: Vec::with_capacity(half),
        phase: Vec::with_capacity(half),
        coherence: Vec::with_capacity(half),
        segment_s: segment as f64 * dt,
        segment_samples: segment,
        segments,
    };
    for k in 1..=half {
        let cross2 = sxy_re[k] * sxy_re[k] + sxy_im[k] * sxy_im[k];
        out.omega.push(2.0 * std::f64::consts::PI * k as f64 * df);
        out.gain.push(libm::sqrt(cross2) / sxx[k]);
        out.phase.push(libm::atan2(sxy_im[k], sxy_re[k]));
        out.coherence.push(cross2 / (sxx[k] * syy[k]));
    }
    Ok(out)
}

/// An in-place radix-2 FFT of one length (X_k = Σ x_n·e^{−2πikn/N}).
struct Fft {
    n: usize,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl Fft {
    fn new(n: usize) -> Self {
        let angle = |k: usize| -2.0 * std::f64::consts::PI * k as f64 / n as f64;
        Fft {
            n,
            cos: (0..n / 2).map(|k| libm::cos(angle(k))).collect(),
            sin: (0..n / 2).map(|k| libm::sin(angle(k))).collect(),
        }
    }

    fn run(&self, re: &mut [f64], im: &mut [f64]) {
        let n = self.n;
        let bits = n.trailing_zeros();
        for i in 0..n {
            let j = i.reverse_bits() >> (usize::BITS - bits);
            if j > i {
                re.swap(i, j);
                im.swap(i, j);
            }
        }
        let mut len = 2;
        while len <= n {
            let step = n / len;
            for start in (0..n).step_by(len) {
                for k in 0..len / 2 {
                    let (c, s) = (self.cos[k * step], self.sin[k * step]);
                    let (a, b) = (start + k, start + k + len / 2);
                    let tr = re[b] * c - im[b] * s;
                    let ti = re[b] * s + im[b] * c;
                    re[b] = re[a] - tr;
                    im[b] = im[a] - ti;
                    re[a] += tr;
                    im[a] += ti;
                }
            }
            len *= 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT against the DFT's definition, summed directly.
    #[test]
    fn the_fft_is_the_dft() {
        let n = 32;
        let x: Vec<f64> = (0..n)
            .map(|i| libm::sin(0.7 * i as f64) + 0.1 * i as f64)
            .collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        Fft::new(n).run(&mut re, &mut im);
        for k in 0..n {
            let (mut a, mut b) = (0.0, 0.0);
            for (j, v) in x.iter().enumerate() {
                let w = -2.0 * std::f64::consts::PI * (k * j) as f64 / n as f64;
                a += v * w.cos();
                b += v * w.sin();
            }
            assert!(
                (re[k] - a).abs() < 1e-9 && (im[k] - b).abs() < 1e-9,
                "k = {k}"
            );
        }
    }

    /// y a scaled and delayed copy of x: gain the scale, phase −ω·delay, coherence 1.
    #[test]
    fn a_scaled_delayed_copy_has_its_gain_and_phase() {
        let dt = 0.1;
        let delay = 5; // samples
        let x: Vec<f64> = (0..4096 + delay)
            .map(|i| {
                let t = i as f64 * dt;
                libm::sin(0.3 * t) + 0.5 * libm::sin(0.71 * t + 1.0) + 0.2 * libm::sin(1.9 * t)
            })
            .collect();
        let y: Vec<f64> = (0..4096).map(|i| 1.3 * x[i]).collect();
        // With x the series from `delay` on, y(t) = 1.3·x(t − delay·dt): y follows x.
        let x = &x[delay..];
        let e = welch_transfer(x, &y, dt, 1024).unwrap();
        assert_eq!(e.segments, 7);
        for (i, &w) in e.omega.iter().enumerate() {
            if (w - 0.3).abs() < 0.01 || (w - 0.71).abs() < 0.01 {
                assert!((e.gain[i] - 1.3).abs() < 0.05, "ω {w}: gain {}", e.gain[i]);
                assert!(e.coherence[i] > 0.99, "ω {w}: coherence {}", e.coherence[i]);
                let lag = -w * delay as f64 * dt;
                assert!(
                    (e.phase[i] - lag).abs() < 0.02,
                    "ω {w}: phase {} not {lag}",
                    e.phase[i]
                );
            }
        }
    }

    #[test]
    fn segments_are_checked_and_chosen() {
        assert_eq!(segment_samples(409.6, 0.1), 4096);
        assert_eq!(segment_samples(500.0, 0.1), 4096);
        assert_eq!(segment_samples(0.05, 0.1), 0);
        assert_eq!(default_segment_samples(37000), 8192);
        let x = vec![1.0; 100];
        let e = welch_transfer(&x, &x, 0.1, 64).unwrap_err();
        assert!(
            e.message()
                .contains("shorter than two segments of 64 samples"),
            "{e}"
        );
        // Durations without float noise: 37001 samples of 0.1 s are 3700.1 s, not
        // 3700.1000000000004 s.
        let long = vec![1.0; 37001];
        let e = welch_transfer(&long, &long, 0.1, 32768).unwrap_err();
        assert!(
            e.message().contains("37001 samples (3700.1 s)")
                && e.message().contains("32768 samples (3276.8 s)"),
            "{e}"
        );
        let e = welch_transfer(&x, &x, 0.1, 48).unwrap_err();
        assert!(e.message().contains("power of two"), "{e}");
        let e = welch_transfer(&x, &x[1..], 0.1, 16).unwrap_err();
        assert!(e.message().contains("100 and 99 samples"), "{e}");
    }
}
