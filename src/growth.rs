//! Growth along the platoon, measured on a run or a record: the transfer from car K − 1 to
//! car K by Welch's estimate ([`analysis::spectral`]) over a window, beside the model's linear
//! |H(jω)| (eq. 10) where it has one (OVM, FVDM, IDM: [`analysis::stability`]). The stochastic
//! models have no linear theory: their estimate stands alone, the comparison Section 3
//! implies but does not measure.

use crate::analysis::{self, spectral, TransferEstimate};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{Scenario, Simulation};
use serde::Serialize;

/// The transfer from car `car − 1` to car `car`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transfer {
    /// The car (2 = the first follower); the transfer is from the car ahead of it.
    pub car: usize,
    /// The window the series cover, s.
    pub window: (f64, f64),
    /// The sampling step of the series, s.
    pub dt: f64,
    /// The estimate.
    #[serde(flatten)]
    pub estimate: TransferEstimate,
    /// The model's linear |H(jω)| at the estimate's ω, at the leader's speed (models with a
    /// linear theory only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theory_gain: Option<Vec<f64>>,
}

/// Checks a segment asked for in seconds against the series' step and returns its samples
/// (the default, a quarter of the window, for `None`). Errors name `segment`.
fn segment_for(segment_s: Option<f64>, samples: usize, dt: f64) -> Result<usize, ParamError> {
    let Some(s) = segment_s else {
        let least = 2 * spectral::MIN_SEGMENT_SAMPLES;
        if samples < least {
            return Err(ParamError::new(
                "window",
                format!(
                    "holds {samples} samples of {dt} s; a transfer needs at least {least} (two segments of {})",
                    spectral::MIN_SEGMENT_SAMPLES
                ),
            ));
        }
        return Ok(spectral::default_segment_samples(samples));
    };
    let n = spectral::segment_samples(s, dt);
    if !(s.is_finite() && s > 0.0) || n < spectral::MIN_SEGMENT_SAMPLES {
        return Err(ParamError::new(
            "segment",
            format!(
                "{} s: a segment holds at least {} samples of {} s",
                crate::budget::readable_number(s),
                spectral::MIN_SEGMENT_SAMPLES,
                dt
            ),
        ));
    }
    Ok(n)
}

/// The estimate over series `x` (car ahead) and `y` (the car), refused naming `segment` or
/// `window` when they do not fit.
fn estimate(
    x: &[f64],
    y: &[f64],
    dt: f64,
    segment_s: Option<f64>,
) -> Result<TransferEstimate, ParamError> {
    let seg = segment_for(segment_s, x.len(), dt)?;
    // Too short for two segments: the segment's fault if one was asked for, else the window's.
    let field = if segment_s.is_some() {
        "segment"
    } else {
        "window"
    };
    spectral::welch_transfer(x, y, dt, seg).map_err(|e| ParamError::new(field, e.message()))
}

/// Checks that `car` is a follower of a platoon of `cars` (2 to `cars`); errors name `car`.
fn check_car(car: usize, cars: usize) -> Result<(), ParamError> {
    if car < 2 || car > cars {
        return Err(ParamError::new(
            "car",
            format!("car {car}: the transfer is to a follower, car 2 to {cars}"),
        ));
    }
    Ok(())
}

/// The transfer to `car` in one run of `spec` on `scenario` with `seed`, from the two cars'
/// speeds at every model step inside the scenario's window.
pub fn simulated_transfer(
    spec: &ModelSpec,
    scenario: &Scenario,
    seed: u64,
    car: usize,
    segment_s: Option<f64>,
) -> Result<Transfer, ParamError> {
    check_car(car, scenario.n_vehicles)?;
    let s = Scenario {
        trace_cars: vec![car - 1, car],
        trajectory_interval: 0.0,
        ..scenario.clone()
    };
    let r = Simulation::new(spec, &s, seed)?.finish();
    let (a, b) = s.window;
    let inside = |t: f64| t >= a - 1e-9 && t <= b + 1e-9;
    let series = |k: usize| -> Vec<f64> {
        let tr = &r.traces[k];
        tr.t.iter()
            .zip(&tr.v)
            .filter(|(t, _)| inside(**t))
            .map(|(_, v)| *v)
            .collect()
    };
    let (x, y) = (series(0), series(1));
    let dt = spec.dt();
    let est = estimate(&x, &y, dt, segment_s)?;
    let theory_gain = match spec.acceleration_model() {
        Some(m) => {
            let st = analysis::stability(m.as_ref(), s.leader_speed)
                .map_err(|e| ParamError::new("model", e.message()))?;
            Some(est.omega.iter().map(|&w| st.magnitude(w)).collect())
        }
        None => None,
    };
    Ok(Transfer {
        car,
        window: (a, b),
        dt,
        estimate: est,
        theory_gain,
    })
}

/// The transfer to `car` in a measured platoon: `speeds[car − 1][j]` at times `time[j]`
/// (m/s, equally spaced), over `window` (default the whole record).
pub fn measured_transfer(
    time: &[f64],
    speeds: &[Vec<f64>],
    car: usize,
    window: Option<(f64, f64)>,
    segment_s: Option<f64>,
) -> Result<Transfer, ParamError> {
    check_car(car, speeds.len())?;
    if time.len() < 2 {
        return Err(ParamError::new(
            "platoon",
            format!("{} samples; a transfer needs a series", time.len()),
        ));
    }
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let (a, b) = window.unwrap_or((t0, t1));
    crate::ngsim::window_inside((a, b), (t0, t1)).map_err(|m| ParamError::new("window", m))?;
    let dt = (t1 - t0) / (time.len() - 1) as f64;
    // Welch's estimate needs equal steps: every step within 1 % of the mean one.
    if let Some(j) = time
        .windows(2)
        .position(|w| ((w[1] - w[0]) - dt).abs() > 0.01 * dt)
    {
        return Err(ParamError::new(
            "platoon",
            format!(
                "the step from t = {} s to {} s is not the record's {} s: the transfer needs equally spaced samples",
                time[j],
                time[j + 1],
                crate::budget::readable_number(dt)
            ),
        ));
    }
    let pick = |k: usize| -> Vec<f64> {
        time.iter()
            .zip(&speeds[k])
            .filter(|(t, _)| **t >= a && **t <= b)
            .map(|(_, v)| *v)
            .collect()
    };
    let est = estimate(&pick(car - 2), &pick(car - 1), dt, segment_s)?;
    Ok(Transfer {
        car,
        window: (a, b),
        dt,
        estimate: est,
        theory_gain: None,
    })
}
