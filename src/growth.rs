//! Growth along the platoon, measured on a run or a record: the transfer from car K − 1 to
//! car K by Welch's estimate ([`analysis::spectral`]) over a window, beside the model's linear
//! |H(jω)| (eq. 10) where it has one (OVM, FVDM, IDM: [`analysis::stability`]). The stochastic
//! models have no linear theory: their estimate stands alone, the comparison Section 3
//! implies but does not measure. And the region of the speed–spacing plane a follower covers
//! over the window ([`analysis::occupancy`]), simulated or measured.

use crate::analysis::occupancy::{self, Axis, Occupancy, RangeSource};
use crate::analysis::{self, spectral, TransferEstimate};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{Scenario, Simulation};
use serde::Serialize;

/// What a per-link amplification is taken of, `(id, label)`, the first the default: the std
/// of speed over the window (Γᵢ = σᵢ/σᵢ₋₁) or the peak-to-peak speed amplitude in it
/// (Aᵢ/Aᵢ₋₁), as `std --json`'s `amplification` and `amplitude_ratio`.
pub const AMPLIFICATION_MEASURES: [(&str, &str); 2] = [
    ("std", "std of speed, σᵢ/σᵢ₋₁"),
    ("amplitude", "peak-to-peak speed in the window, Aᵢ/Aᵢ₋₁"),
];

/// The length of the car ahead that a measured gap (bumper to bumper) is lengthened by to give
/// the spacing of the occupancy, m, when none is given (the CLI's `--vehicle-length`).
pub const DEFAULT_VEHICLE_LENGTH: f64 = 5.0;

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

/// Checks that `car` is a follower of a platoon of `cars` (2 to `cars`); errors name `car`
/// and say what it is for (`the transfer is to`, `the occupancy is of`).
fn check_car_for(car: usize, cars: usize, what: &str) -> Result<(), ParamError> {
    if car < 2 || car > cars {
        return Err(ParamError::new(
            "car",
            format!("car {car}: {what} a follower, car 2 to {cars}"),
        ));
    }
    Ok(())
}

fn check_car(car: usize, cars: usize) -> Result<(), ParamError> {
    check_car_for(car, cars, "the transfer is to")
}

/// Checks that `spec` has a linear transfer function |H(jω)| (eq. 10) to draw beside the
/// estimate; errors name `theory` and list the models that have one.
pub fn check_theory(spec: &ModelSpec) -> Result<(), ParamError> {
    if spec.acceleration_model().is_some() {
        return Ok(());
    }
    let with: Vec<&str> = crate::models::MODELS
        .iter()
        .filter(|m| ModelSpec::preset(m.id).is_ok_and(|s| s.acceleration_model().is_some()))
        .map(|m| m.id)
        .collect();
    Err(ParamError::new(
        "theory",
        format!(
            "{} has no linear transfer function |H(jω)| (eq. 10); {} have one",
            spec.id(),
            with.join(", ")
        ),
    ))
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
    crate::experiment::window_inside((a, b), (t0, t1)).map_err(|m| ParamError::new("window", m))?;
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

/// A follower's states over a window: its spacing (front to front, m) and speed (m/s) at
/// each sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowerStates {
    /// The car (2 = the first follower).
    pub car: usize,
    /// The window the samples cover, s.
    pub window: (f64, f64),
    /// The sampling step, s.
    pub dt: f64,
    /// Spacing at each sample, m.
    pub spacing: Vec<f64>,
    /// Speed at each sample, m/s.
    pub speed: Vec<f64>,
}

/// Car `car`'s states at every model step inside the scenario's window of one run of `spec`
/// with `seed`. Errors name `car` or the scenario's field (`window` outside the run or
/// shorter than a step).
pub fn simulated_states(
    spec: &ModelSpec,
    scenario: &Scenario,
    seed: u64,
    car: usize,
) -> Result<FollowerStates, ParamError> {
    check_car_for(car, scenario.n_vehicles, "the occupancy is of")?;
    let s = Scenario {
        trace_cars: vec![car],
        trajectory_interval: 0.0,
        ..scenario.clone()
    };
    let r = Simulation::new(spec, &s, seed)?.finish();
    let tr = &r.traces[0];
    let end = tr.t.partition_point(|&t| t <= s.window.1 + 1e-9);
    let from = tr.window_start.min(end);
    Ok(FollowerStates {
        car,
        window: s.window,
        dt: spec.dt(),
        spacing: tr.spacing[from..end].to_vec(),
        speed: tr.v[from..end].to_vec(),
    })
}

/// Car `car`'s states in a measured platoon: `speeds[car − 1]` (m/s) and the spacing
/// `gaps[car − 2]` + `vehicle_length` (the car ahead's length, m) at times `time`, over
/// `window` (default the whole record). Errors name `car`, `window` (outside the record, or
/// shorter than its step) or `vehicle_length`.
pub fn measured_states(
    time: &[f64],
    speeds: &[Vec<f64>],
    gaps: &[Vec<f64>],
    vehicle_length: f64,
    car: usize,
    window: Option<(f64, f64)>,
) -> Result<FollowerStates, ParamError> {
    check_car_for(car, speeds.len().min(gaps.len() + 1), "the occupancy is of")?;
    if !(vehicle_length.is_finite() && (0.0..=100.0).contains(&vehicle_length)) {
        return Err(ParamError::new(
            "vehicle_length",
            format!(
                "{} m: the car ahead's length is from 0 to 100 m",
                crate::budget::readable_number(vehicle_length)
            ),
        ));
    }
    if time.len() < 2 {
        return Err(ParamError::new(
            "platoon",
            format!("{} samples; an occupancy needs a series", time.len()),
        ));
    }
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let (a, b) = window.unwrap_or((t0, t1));
    crate::experiment::window_inside((a, b), (t0, t1)).map_err(|m| ParamError::new("window", m))?;
    let dt = (t1 - t0) / (time.len() - 1) as f64;
    let inside: Vec<usize> = (0..time.len())
        .filter(|&j| time[j] >= a && time[j] <= b)
        .collect();
    if b - a < dt || inside.is_empty() {
        return Err(ParamError::new(
            "window",
            format!(
                "{}:{} s holds {} samples: it is shorter than the record's step of {} s",
                crate::budget::readable_number(a),
                crate::budget::readable_number(b),
                inside.len(),
                // 6 significant digits: a step of 0.1 s read back from the times is
                // 0.09999999999999999.
                crate::budget::readable_number(format!("{dt:.5e}").parse::<f64>().unwrap_or(dt))
            ),
        ));
    }
    Ok(FollowerStates {
        car,
        window: (a, b),
        dt,
        spacing: inside
            .iter()
            .map(|&j| gaps[car - 2][j] + vehicle_length)
            .collect(),
        speed: inside.iter().map(|&j| speeds[car - 1][j]).collect(),
    })
}

/// How to bin occupancies: bins per axis and, optionally, each axis' range (default: the
/// joint range of every input's samples, padded to bins of at least `min_cell`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Binning {
    /// Spacing bins, speed bins.
    pub bins: (usize, usize),
    /// Spacing range, m.
    pub spacing_range: Option<(f64, f64)>,
    /// Speed range, m/s.
    pub speed_range: Option<(f64, f64)>,
    /// The smallest spacing (m) and speed (m/s) bin of a range taken from the data.
    pub min_cell: (f64, f64),
}

impl Default for Binning {
    fn default() -> Self {
        Binning {
            bins: occupancy::DEFAULT_BINS,
            spacing_range: None,
            speed_range: None,
            min_cell: occupancy::MIN_CELL,
        }
    }
}

/// Occupancies of several inputs on common axes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Occupancies {
    /// The spacing axis (m) and how its range was chosen.
    pub spacing: Axis,
    /// The speed axis (m/s) and how its range was chosen.
    pub speed: Axis,
    /// One occupancy per input, in order.
    pub occupancies: Vec<Occupancy>,
}

/// The occupancies of several inputs on common edges. Errors name `bins`, `spacing_range`,
/// `speed_range` or `min_cell`, checked before anything is allocated.
pub fn occupancies(
    inputs: &[&FollowerStates],
    binning: &Binning,
) -> Result<Occupancies, ParamError> {
    let (ns, nv) = binning.bins;
    occupancy::check_bins(ns, nv).map_err(|e| ParamError::new("bins", e.message()))?;
    let axis = |given: Option<(f64, f64)>,
                field: &str,
                what: &str,
                unit: &str,
                bins: usize,
                min_cell: f64,
                pick: fn(&FollowerStates) -> &[f64]|
     -> Result<Axis, ParamError> {
        let data_range = occupancy::joint_range(inputs.iter().map(|s| pick(s)));
        let (range, source, min_cell) = match given {
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => {
                ((lo, hi), RangeSource::Given, None)
            }
            Some((lo, hi)) => {
                return Err(ParamError::new(
                    field,
                    format!(
                        "{}:{}: a range is two finite numbers, the lower first",
                        crate::budget::readable_number(lo),
                        crate::budget::readable_number(hi)
                    ),
                ))
            }
            None => {
                occupancy::check_min_cell(min_cell, what, unit)
                    .map_err(|e| ParamError::new("min_cell", e.message()))?;
                let (lo, hi) = data_range.ok_or_else(|| {
                    ParamError::new(field, "no finite sample to take the range from".to_string())
                })?;
                let (range, padded) = occupancy::data_range_with_min_cell(lo, hi, bins, min_cell);
                let source = if padded {
                    RangeSource::Padded
                } else {
                    RangeSource::Data
                };
                (range, source, Some(min_cell))
            }
        };
        Ok(Axis {
            edges: occupancy::uniform_edges(range.0, range.1, bins),
            cell: (range.1 - range.0) / bins as f64,
            range: source,
            min_cell,
            data_range,
        })
    };
    let (cs, cv) = binning.min_cell;
    let spacing = axis(
        binning.spacing_range,
        "spacing_range",
        "spacing",
        "m",
        ns,
        cs,
        |s| &s.spacing,
    )?;
    let speed = axis(
        binning.speed_range,
        "speed_range",
        "speed",
        "m/s",
        nv,
        cv,
        |s| &s.speed,
    )?;
    let occupancies = inputs
        .iter()
        .map(|s| {
            occupancy::occupancy(&s.spacing, &s.speed, &spacing.edges, &speed.edges)
                .map_err(|e| ParamError::new("occupancy", e.message()))
        })
        .collect::<Result<_, _>>()?;
    Ok(Occupancies {
        spacing,
        speed,
        occupancies,
    })
}
