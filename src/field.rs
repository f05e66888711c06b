//! The speed field ([`analysis::field`], Edie 1963) of a simulated run and of an NGSIM lane:
//! the one place the CLI, the page and Python get it from.
//!
//! A simulated run is recorded at the model's step unless an interval is asked for, so that
//! its piecewise-linear paths are the engine's own (the position moves at a constant speed
//! over each step) and the field is exact. An NGSIM lane's paths are its vehicles' stays on
//! the lane ([`LaneDiagram`]), each piece between two samples less than 0.15 s apart.

use crate::analysis::field::{self as edie, FieldRequest, Paths, SpeedField, Track};
use crate::budget::{readable_number, Limits, Plain};
use crate::models::{ModelSpec, ParamError};
use crate::ngsim::{Dataset, LaneDiagram, PlatoonOptions};
use crate::sim::{RunResult, Scenario};
use serde::Serialize;

/// Where a field's paths come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FieldSource {
    /// A simulated run.
    Simulated {
        /// Model id.
        model: &'static str,
        /// Seed of the run.
        seed: u64,
        /// Cars, leader included.
        cars: usize,
        /// The model's step, s.
        dt: f64,
        /// The interval the paths were recorded at, s (the model's step unless asked).
        interval: f64,
    },
    /// One lane of an NGSIM file.
    Ngsim {
        /// Location, lower case.
        location: String,
        /// Period, numbered from 1 within its location.
        period: usize,
        /// Lane_ID.
        lane: u8,
        /// Vehicles on the lane.
        vehicles: usize,
        /// Their stays on the lane (paths).
        paths: usize,
    },
}

/// A field and where it comes from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldResult {
    /// The field.
    #[serde(flatten)]
    pub field: SpeedField,
    /// Its source.
    pub source: FieldSource,
}

/// The speed field of the run of `spec` on `scenario` with `seed`, its trajectories recorded
/// every `interval` s (`None`: the model's step; otherwise a whole number of steps). The
/// request and the time cells are checked before the run, the whole grid before it is
/// allocated; errors name `cell`, `window`, `space`, `interval` or the scenario's setting.
/// [`field_run`] then [`run_field`], the two stages a front end may time apart.
pub fn simulated_field(
    spec: &ModelSpec,
    scenario: &Scenario,
    seed: u64,
    interval: Option<f64>,
    request: &FieldRequest,
) -> Result<FieldResult, ParamError> {
    run_field(
        &field_run(spec, scenario, seed, interval, request)?,
        request,
    )
}

/// The run a field of `request` is computed from: `scenario` with its trajectories recorded
/// every `interval` s (`None`: the model's step), after every check that needs no run.
pub fn field_run(
    spec: &ModelSpec,
    scenario: &Scenario,
    seed: u64,
    interval: Option<f64>,
    request: &FieldRequest,
) -> Result<RunResult, ParamError> {
    request.check()?;
    let limits = Limits::current();
    let dt = spec.dt();
    let every = interval.unwrap_or(dt);
    if !(every.is_finite() && every > 0.0) {
        return Err(ParamError::new(
            "interval",
            format!(
                "{} s: the paths are recorded every INTERVAL s, a whole number of the model's steps ({dt} s)",
                readable_number(every)
            ),
        ));
    }
    let scenario = Scenario {
        trajectory_interval: every,
        ..scenario.clone()
    };
    scenario.check_trajectory_interval(dt).map_err(|e| {
        let m = e.message.replace(", or 0 for no trajectories", "");
        ParamError::new("interval", m)
    })?;
    if let Some((a, b)) = request.window {
        if !(a >= 0.0 && b <= scenario.duration) {
            return Err(ParamError::new(
                "window",
                format!(
                    "{}:{} s must lie inside the run 0:{} s",
                    readable_number(a),
                    readable_number(b),
                    readable_number(scenario.duration)
                ),
            ));
        }
    }
    request.check_time_cells((0.0, scenario.duration), &limits)?;
    scenario.validate(spec)?;
    crate::sim::run(spec, &scenario, seed)
}

/// The field of `request` from a run's recorded trajectories ([`field_run`]).
pub fn run_field(r: &RunResult, request: &FieldRequest) -> Result<FieldResult, ParamError> {
    let tr = &r.trajectories;
    if tr.samples() < 2 {
        return Err(ParamError::new(
            "interval",
            "the run recorded fewer than two trajectory samples: no path to measure",
        ));
    }
    let paths = Paths::Platoon {
        t: &tr.t,
        x: &tr.x,
        cars: tr.cars,
    };
    let field = edie::speed_field(paths, request, &Limits::current())?;
    Ok(FieldResult {
        field,
        source: FieldSource::Simulated {
            model: r.model,
            seed: r.seed,
            cars: r.cars,
            dt: r.dt,
            interval: tr.interval,
        },
    })
}

/// The speed field of lane `lane` in period `period` (an index into [`Dataset::periods`])
/// of a loaded NGSIM file: every vehicle stay on the lane is a path.
pub fn lane_field(
    ds: &Dataset,
    period: usize,
    lane: u8,
    request: &FieldRequest,
) -> Result<FieldResult, ParamError> {
    request.check()?;
    let d = LaneDiagram::new(ds, period, lane, &PlatoonOptions::default())
        .map_err(|e| ParamError::new("lane", e.0))?;
    let p = &ds.periods[period];
    let tracks: Vec<Track> = d
        .trajectories
        .iter()
        .filter(|tr| tr.end - tr.start >= 2)
        .map(|tr| Track {
            t: d.t[tr.start..tr.end]
                .iter()
                .map(|&v| f64::from(v))
                .collect(),
            x: d.y[tr.start..tr.end]
                .iter()
                .map(|&v| f64::from(v))
                .collect(),
        })
        .collect();
    let place = format!(
        "{} period {} lane {lane}",
        p.location_name,
        p.index_in_location + 1
    );
    if tracks.is_empty() {
        return Err(ParamError::new(
            "lane",
            format!(
                "{place}: none of its {} vehicles has two samples less than 0.15 s apart on the lane, so there is no path to measure (is the file sparse?)",
                d.vehicles.len()
            ),
        ));
    }
    let field = edie::speed_field(Paths::Tracks(&tracks), request, &Limits::current())
        .map_err(|e| ParamError::new(e.parameter, format!("{place}: {}", e.message)))?;
    Ok(FieldResult {
        field,
        source: FieldSource::Ngsim {
            location: p.location_name.clone(),
            period: p.index_in_location + 1,
            lane,
            vehicles: d.vehicles.len(),
            paths: tracks.len(),
        },
    })
}

/// The field of one lane of a loaded NGSIM file chosen as a user names it: `location`
/// (needed when the file holds several), `period` numbered from 1 within the location, and
/// `lane` (default the period's leftmost). Errors name `location`, `period` or `lane`.
pub fn chosen_lane_field(
    ds: &Dataset,
    location: Option<&str>,
    period: usize,
    lane: Option<u8>,
    request: &FieldRequest,
) -> Result<FieldResult, ParamError> {
    let mut names: Vec<&str> = ds
        .periods
        .iter()
        .filter(|p| p.rows > 0)
        .map(|p| p.location_name.as_str())
        .collect();
    names.dedup();
    if location.is_none() && names.len() > 1 {
        return Err(ParamError::new(
            "location",
            format!("the file holds {}: name one", names.join(", ")),
        ));
    }
    let periods: Vec<usize> = (0..ds.periods.len())
        .filter(|&i| {
            location.is_none_or(|l| ds.periods[i].location_name.eq_ignore_ascii_case(l.trim()))
        })
        .collect();
    let Some(&index) = periods
        .iter()
        .find(|&&i| ds.periods[i].index_in_location + 1 == period)
    else {
        return Err(ParamError::new(
            "period",
            format!("{period}: the location has periods 1 to {}", periods.len()),
        ));
    };
    let lane = match lane {
        Some(l) => l,
        None => crate::ngsim::leftmost_lane(ds, index)
            .ok_or_else(|| ParamError::new("lane", "the period has no kept rows"))?,
    };
    lane_field(ds, index, lane, request)
}

/// The CSV of a field (the CLI's `field --out`, the page's CSV export): one row per cell,
/// time-major, `t_start,t_end,x_start,x_end,speed,flow,density` in s, m, m/s, veh/s, veh/m;
/// empty values where no vehicle was.
pub fn field_csv(f: &SpeedField) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| Plain(v).to_string());
    let mut csv = String::from("t_start,t_end,x_start,x_end,speed,flow,density\n");
    for i in 0..f.speed.len() {
        for j in 0..f.speed[i].len() {
            csv += &format!(
                "{},{},{},{},{},{},{}\n",
                Plain(f.t_edges[i]),
                Plain(f.t_edges[i + 1]),
                Plain(f.x_edges[j]),
                Plain(f.x_edges[j + 1]),
                opt(f.speed[i][j]),
                opt(f.flow[i][j]),
                opt(f.density[i][j])
            );
        }
    }
    csv
}
