//! The speed field of a time–space diagram: Edie's generalized definitions on a grid of
//! time × space cells (L. C. Edie, "Discussion of traffic stream measurements and
//! definitions", Proc. 2nd International Symposium on the Theory of Traffic Flow, 1963).
//!
//! For a cell A of duration |T| and length |X| (area |A| = |T|·|X|), with d(A) the total
//! distance the vehicles travel inside it and t(A) the total time they spend in it:
//!
//! - flow q(A) = d(A) / |A| (veh/s),
//! - density k(A) = t(A) / |A| (veh/m),
//! - speed v(A) = q(A) / k(A) = d(A) / t(A) (m/s), the space-mean speed of the cell,
//!
//! so q = k·v holds in every cell. Each vehicle's path is taken as piecewise linear between
//! its samples (exact for the engine's record at the model's step, where the position is
//! updated by a constant speed over each step), and every segment is clipped exactly to each
//! cell it crosses: the distance and the time of the part of the segment inside the cell.
//!
//! A cell no vehicle entered has no value (`None`) in all three quantities: the record of a
//! platoon says nothing about the road ahead of its leader or behind its last car.

use crate::budget::{readable_count, readable_number, Limit, Limits};
use crate::models::ParamError;
use serde::{Deserialize, Serialize};

/// The default cell: 10 s × 100 m, the resolution of the contour plots of traffic-flow papers.
pub const DEFAULT_CELL: (f64, f64) = (10.0, 100.0);
/// Most cells along one axis the default cell gives: a longer extent widens the default cell
/// (in 1–2–5 steps) so that the grid stays readable.
pub const DEFAULT_MAX_CELLS: usize = 200;

/// What a speed field is asked for: the cell size and the window of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FieldRequest {
    /// Cell size (DT in s, DX in m). `None`: [`DEFAULT_CELL`], each side widened to the
    /// smallest 1–2–5 step (1, 2, 5 × 10^k) that covers the data's extent in at most
    /// [`DEFAULT_MAX_CELLS`] cells (a 1500 s, 15.8 km run: 10 s × 100 m, 150 × 158 cells).
    pub cell: Option<(f64, f64)>,
    /// Time window A:B of the grid, s. `None`: from the first sample to the last.
    pub window: Option<(f64, f64)>,
    /// Space window X0:X1 of the grid, m. `None`: the positions the paths take inside the
    /// time window, widened to whole multiples of DX.
    pub space: Option<(f64, f64)>,
}

/// Units of a [`SpeedField`], and the factors to the units plots and tables show.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldUnits {
    /// Time: "s".
    pub t: &'static str,
    /// Position: "m".
    pub x: &'static str,
    /// Speed: "m/s".
    pub speed: &'static str,
    /// Flow: "veh/s".
    pub flow: &'static str,
    /// Density: "veh/m".
    pub density: &'static str,
    /// Each quantity in its display unit: `(unit, factor)`, value × factor.
    pub display: DisplayUnits,
}

/// The display units of the three quantities: km/h, veh/h, veh/km.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisplayUnits {
    /// Speed in km/h (× 3.6).
    pub speed: (&'static str, f64),
    /// Flow in veh/h (× 3600).
    pub flow: (&'static str, f64),
    /// Density in veh/km (× 1000).
    pub density: (&'static str, f64),
}

/// The units every field is in.
pub fn field_units() -> FieldUnits {
    FieldUnits {
        t: "s",
        x: "m",
        speed: "m/s",
        flow: "veh/s",
        density: "veh/m",
        display: DisplayUnits {
            speed: ("km/h", 3.6),
            flow: ("veh/h", 3600.0),
            density: ("veh/km", 1000.0),
        },
    }
}

/// One of the three quantities of a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Space-mean speed d(A)/t(A).
    Speed,
    /// Flow d(A)/|A|.
    Flow,
    /// Density t(A)/|A|.
    Density,
}

impl Quantity {
    /// Its name, as the JSON key.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Speed => "speed",
            Quantity::Flow => "flow",
            Quantity::Density => "density",
        }
    }

    /// The quantity named `name` (speed, flow, density).
    pub fn parse(name: &str) -> Result<Quantity, ParamError> {
        match name.trim() {
            "speed" => Ok(Quantity::Speed),
            "flow" => Ok(Quantity::Flow),
            "density" => Ok(Quantity::Density),
            other => Err(ParamError::new(
                "quantity",
                format!("`{other}` is not a quantity of the field: speed, flow or density"),
            )),
        }
    }
}

/// Edie's speed, flow and density on a time × space grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedField {
    /// Time edges, s, increasing (time cells + 1): A + i·DT, the last exactly B.
    pub t_edges: Vec<f64>,
    /// Space edges, m, increasing (space cells + 1).
    pub x_edges: Vec<f64>,
    /// The cell size asked for or chosen (DT s, DX m); the last cell of an axis may be shorter.
    pub cell: (f64, f64),
    /// `speed[time cell][space cell]`, m/s: d(A)/t(A); `None` where no vehicle was.
    pub speed: Vec<Vec<Option<f64>>>,
    /// Flow, veh/s: d(A)/|A|.
    pub flow: Vec<Vec<Option<f64>>>,
    /// Density, veh/m: t(A)/|A|.
    pub density: Vec<Vec<Option<f64>>>,
    /// Cells a vehicle was in.
    pub occupied: usize,
    /// The units.
    pub units: FieldUnits,
}

impl SpeedField {
    /// The values of one quantity.
    pub fn quantity(&self, q: Quantity) -> &Vec<Vec<Option<f64>>> {
        match q {
            Quantity::Speed => &self.speed,
            Quantity::Flow => &self.flow,
            Quantity::Density => &self.density,
        }
    }
}

/// A range `(a, b)` is two finite numbers, a < b; `what` names the field.
fn check_range(what: &str, r: (f64, f64), unit: &str) -> Result<(), ParamError> {
    if !(r.0.is_finite() && r.1.is_finite() && r.0 < r.1) {
        return Err(ParamError::new(
            what,
            format!(
                "{}:{} {unit}: a window is two finite numbers, the start before the end",
                readable_number(r.0),
                readable_number(r.1)
            ),
        ));
    }
    Ok(())
}

impl FieldRequest {
    /// Checks the request alone (no data): a cell of two finite sizes above 0, windows of two
    /// finite numbers in order. Errors name `cell`, `window` or `space`.
    pub fn check(&self) -> Result<(), ParamError> {
        if let Some((dt, dx)) = self.cell {
            for (what, v, unit) in [("DT", dt, "s"), ("DX", dx, "m")] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(ParamError::new(
                        "cell",
                        format!(
                            "{}:{}: the cell's {what} is {} {unit}; a cell's duration DT (s) and length DX (m) are finite numbers above 0",
                            readable_number(dt),
                            readable_number(dx),
                            readable_number(v)
                        ),
                    ));
                }
            }
        }
        if let Some(w) = self.window {
            check_range("window", w, "s")?;
        }
        if let Some(s) = self.space {
            check_range("space", s, "m")?;
        }
        Ok(())
    }

    /// Refuses, before a run, a time window whose cells alone pass the cells limit.
    pub fn check_time_cells(&self, span: (f64, f64), limits: &Limits) -> Result<(), ParamError> {
        self.check()?;
        let (a, b) = self.window.unwrap_or(span);
        let dt = match self.cell {
            Some((dt, _)) => dt,
            None => default_step(DEFAULT_CELL.0, b - a),
        };
        check_cells(cells_along(b - a, dt), 1.0, dt, None, limits)
    }
}

/// The smallest 1–2–5 step at least `least` that covers `span` in at most
/// [`DEFAULT_MAX_CELLS`] cells.
pub fn default_step(least: f64, span: f64) -> f64 {
    let want = (span / DEFAULT_MAX_CELLS as f64).max(least);
    if !want.is_finite() || want <= least {
        return least;
    }
    let mut p = 10f64.powf(want.log10().floor());
    loop {
        for m in [1.0, 2.0, 5.0] {
            if m * p >= want * (1.0 - 1e-12) {
                return m * p;
            }
        }
        p *= 10.0;
    }
}

/// Cells of size `cell` along `span`: ⌈span/cell⌉ (a remainder below 10⁻⁹ of a cell is
/// none), at least 1; in f64 so that a huge count is refused rather than wrapped.
fn cells_along(span: f64, cell: f64) -> f64 {
    (span / cell - 1e-9).ceil().max(1.0)
}

/// Refuses `nt × nx` cells above the limit; the message gives the grid.
fn check_cells(
    nt: f64,
    nx: f64,
    dt: f64,
    dx: Option<f64>,
    limits: &Limits,
) -> Result<(), ParamError> {
    let count = |n: f64| {
        if n.is_finite() && n < 3.4e38 {
            n as u128
        } else {
            u128::MAX
        }
    };
    let size = count(nt * nx);
    let count = |n: f64| readable_count(count(n));
    limits
        .check_count(Limit::FieldCells, "cell", size)
        .map_err(|e| {
            let grid = match dx {
                Some(dx) => format!(
                    " ({} time cells of {} s × {} space cells of {} m; use larger cells or a smaller window)",
                    count(nt),
                    readable_number(dt),
                    count(nx),
                    readable_number(dx)
                ),
                None => format!(
                    " ({} time cells of {} s before any space cell; use larger cells or a smaller window)",
                    count(nt),
                    readable_number(dt)
                ),
            };
            ParamError::from(e.with_detail(grid))
        })
}

/// The paths a field is computed from.
#[derive(Debug, Clone, Copy)]
pub enum Paths<'a> {
    /// A platoon's record: sample times `t` common to every car and positions `x` row-major,
    /// `x[sample * cars + car]` (as `sim::Trajectories`).
    Platoon {
        /// Sample times, s, increasing.
        t: &'a [f64],
        /// Positions, m.
        x: &'a [f64],
        /// Cars per sample.
        cars: usize,
    },
    /// Separate paths, each its own times and positions (an NGSIM lane's vehicle stays).
    Tracks(&'a [Track]),
}

/// One vehicle's path: times (s, increasing) and positions (m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Positions, m.
    pub x: Vec<f64>,
}

impl Paths<'_> {
    /// Checks the shapes and that times increase and every value is finite; the error names
    /// the sample.
    fn check(&self) -> Result<(), ParamError> {
        let bad = |m: String| Err(ParamError::new("trajectories", m));
        let times = |t: &[f64], what: &dyn Fn(usize) -> String| -> Result<(), ParamError> {
            if let Some(k) = t.iter().position(|v| !v.is_finite()) {
                return bad(format!("{}: time is not finite", what(k)));
            }
            for (k, w) in t.windows(2).enumerate() {
                if w[1] <= w[0] {
                    return bad(format!(
                        "{}: time {} s is not after {} s; sample times must increase",
                        what(k + 1),
                        w[1],
                        w[0]
                    ));
                }
            }
            Ok(())
        };
        match *self {
            Paths::Platoon { t, x, cars } => {
                if cars == 0 || x.len() != t.len().saturating_mul(cars) {
                    return bad(format!(
                        "{} positions for {} samples of {cars} cars: one per car per sample",
                        x.len(),
                        t.len()
                    ));
                }
                times(t, &|k| format!("sample {k}"))?;
                if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                    return bad(format!(
                        "car {} at {} s: the position is not finite",
                        i % cars + 1,
                        t[i / cars]
                    ));
                }
            }
            Paths::Tracks(tracks) => {
                for (p, tr) in tracks.iter().enumerate() {
                    if tr.t.len() != tr.x.len() {
                        return bad(format!(
                            "path {p}: {} times and {} positions",
                            tr.t.len(),
                            tr.x.len()
                        ));
                    }
                    times(&tr.t, &|k| format!("path {p} sample {k}"))?;
                    if let Some(k) = tr.x.iter().position(|v| !v.is_finite()) {
                        return bad(format!("path {p} sample {k}: the position is not finite"));
                    }
                }
            }
        }
        Ok(())
    }

    /// Calls `f(ta, xa, tb, xb)` for every segment between consecutive samples of a path.
    fn segments(&self, mut f: impl FnMut(f64, f64, f64, f64)) {
        match *self {
            Paths::Platoon { t, x, cars } => {
                for k in 1..t.len() {
                    let (ta, tb) = (t[k - 1], t[k]);
                    let (a, b) = (&x[(k - 1) * cars..k * cars], &x[k * cars..(k + 1) * cars]);
                    for (&xa, &xb) in a.iter().zip(b) {
                        f(ta, xa, tb, xb);
                    }
                }
            }
            Paths::Tracks(tracks) => {
                for tr in tracks {
                    for k in 1..tr.t.len() {
                        f(tr.t[k - 1], tr.x[k - 1], tr.t[k], tr.x[k]);
                    }
                }
            }
        }
    }

    /// The first and last sample time; `None` without a segment.
    fn time_span(&self) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        match *self {
            Paths::Platoon { t, .. } => {
                if t.len() >= 2 {
                    (lo, hi) = (t[0], t[t.len() - 1]);
                }
            }
            Paths::Tracks(tracks) => {
                for tr in tracks.iter().filter(|tr| tr.t.len() >= 2) {
                    lo = lo.min(tr.t[0]);
                    hi = hi.max(tr.t[tr.t.len() - 1]);
                }
            }
        }
        (lo < hi).then_some((lo, hi))
    }

    /// The smallest and largest position of the paths inside the time window `(a, b)`
    /// (each segment clipped to it).
    fn space_span(&self, (a, b): (f64, f64)) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        self.segments(|ta, xa, tb, xb| {
            if tb <= a || ta >= b {
                return;
            }
            let (s, e) = if ta >= a && tb <= b {
                (xa, xb)
            } else {
                let v = (xb - xa) / (tb - ta);
                (
                    if ta < a { xa + v * (a - ta) } else { xa },
                    if tb > b { xa + v * (b - ta) } else { xb },
                )
            };
            lo = lo.min(s.min(e));
            hi = hi.max(s.max(e));
        });
        (lo <= hi).then_some((lo, hi))
    }
}

/// A uniform grid: `edges[i] = start + i·cell`, the last exactly `end`.
fn edges(start: f64, end: f64, cell: f64, n: usize) -> Vec<f64> {
    let mut e: Vec<f64> = (0..n).map(|i| start + i as f64 * cell).collect();
    e.push(end);
    e
}

/// The accumulators of d(A) and t(A) over a grid.
struct Grid {
    te: Vec<f64>,
    xe: Vec<f64>,
    /// 1 / DT and 1 / DX: a cell's index is found by a product (the edges then decide).
    inv_dt: f64,
    inv_dx: f64,
    nt: usize,
    nx: usize,
    distance: Vec<f64>,
    time: Vec<f64>,
    /// Breakpoints of the segment being clipped (reused).
    cuts: Vec<f64>,
}

impl Grid {
    // `as usize` truncates a non-negative number (its floor) and saturates: no libm `floor`
    // call on the hot path; below the first edge is cell 0, past the last the last cell.
    fn ti(&self, t: f64) -> usize {
        (((t - self.te[0]) * self.inv_dt).max(0.0) as usize).min(self.nt - 1)
    }

    fn xj(&self, x: f64) -> usize {
        (((x - self.xe[0]) * self.inv_dx).max(0.0) as usize).min(self.nx - 1)
    }

    /// The time cell that holds all of [ta, tb], if one does.
    fn time_cell(&self, ta: f64, tb: f64) -> Option<usize> {
        let i = self.ti(0.5 * (ta + tb));
        (self.te[i] <= ta && tb <= self.te[i + 1]).then_some(i)
    }

    /// Adds the segment from (ta, xa) to (tb, xb), whose times lie in time cell `whole` when
    /// it is given (one test for a platoon's whole row of segments).
    fn segment_in(&mut self, whole: Option<usize>, ta: f64, xa: f64, tb: f64, xb: f64) {
        if let Some(i) = whole {
            let (lo, hi) = if xa <= xb { (xa, xb) } else { (xb, xa) };
            let j = self.xj(0.5 * (xa + xb));
            if self.xe[j] <= lo && hi <= self.xe[j + 1] {
                self.add(i, j, tb - ta, xb - xa);
                return;
            }
        }
        self.segment(ta, xa, tb, xb);
    }

    /// Adds every segment of `paths`.
    fn paths(&mut self, paths: &Paths<'_>) {
        match *paths {
            Paths::Platoon { t, x, cars } => {
                for k in 1..t.len() {
                    let (ta, tb) = (t[k - 1], t[k]);
                    if tb <= self.te[0] || ta >= self.te[self.nt] {
                        continue;
                    }
                    let whole = self.time_cell(ta, tb);
                    let (a, b) = (&x[(k - 1) * cars..k * cars], &x[k * cars..(k + 1) * cars]);
                    for (&xa, &xb) in a.iter().zip(b) {
                        self.segment_in(whole, ta, xa, tb, xb);
                    }
                }
            }
            Paths::Tracks(_) => paths.segments(|ta, xa, tb, xb| {
                let whole = self.time_cell(ta, tb);
                self.segment_in(whole, ta, xa, tb, xb)
            }),
        }
    }

    fn add(&mut self, i: usize, j: usize, time: f64, distance: f64) {
        let c = i * self.nx + j;
        self.time[c] += time;
        self.distance[c] += distance;
    }

    /// Adds the segment from (ta, xa) to (tb, xb), tb > ta, clipped to every cell it crosses
    /// (the whole segment in one cell, the common case of a record at the model's step, is
    /// [`Grid::segment_in`]'s).
    fn segment(&mut self, ta: f64, xa: f64, tb: f64, xb: f64) {
        let (t0, t1) = (self.te[0], self.te[self.nt]);
        let (x0, x1) = (self.xe[0], self.xe[self.nx]);
        let (lo, hi) = if xa <= xb { (xa, xb) } else { (xb, xa) };
        if tb <= t0 || ta >= t1 || hi < x0 || lo > x1 {
            return;
        }
        let v = (xb - xa) / (tb - ta);
        // Cut at every edge the segment crosses; each piece lies in one cell.
        let (s, e) = (ta.max(t0), tb.min(t1));
        let mut cuts = std::mem::take(&mut self.cuts);
        cuts.clear();
        cuts.push(s);
        cuts.push(e);
        for k in self.ti(s)..=(self.ti(e) + 1).min(self.nt) {
            if self.te[k] > s && self.te[k] < e {
                cuts.push(self.te[k]);
            }
        }
        if lo < hi {
            for k in self.xj(lo)..=(self.xj(hi) + 1).min(self.nx) {
                let xk = self.xe[k];
                if xk > lo && xk < hi {
                    let tk = ta + (xk - xa) / v;
                    if tk > s && tk < e {
                        cuts.push(tk);
                    }
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            let (p, q) = (w[0], w[1]);
            if q <= p {
                continue;
            }
            let xm = xa + v * (0.5 * (p + q) - ta);
            if xm < x0 || xm > x1 {
                continue;
            }
            let (i, j) = (self.ti(0.5 * (p + q)), self.xj(xm));
            self.add(i, j, q - p, v * (q - p));
        }
        self.cuts = cuts;
    }
}

/// The speed field of `paths` on the grid `request` asks for, checked against the field-cells
/// limit of `limits` before the grid is allocated. Errors name `cell`, `window`, `space` or
/// `trajectories` (no path crosses the grid: the field would be empty).
pub fn speed_field(
    paths: Paths<'_>,
    request: &FieldRequest,
    limits: &Limits,
) -> Result<SpeedField, ParamError> {
    request.check()?;
    paths.check()?;
    let no_paths = || {
        ParamError::new(
            "trajectories",
            "no vehicle has two samples: a speed field needs paths (distance over time)",
        )
    };
    let (a, b) = match request.window {
        Some(w) => w,
        None => paths.time_span().ok_or_else(no_paths)?,
    };
    let dt = match request.cell {
        Some((dt, _)) => dt,
        None => default_step(DEFAULT_CELL.0, b - a),
    };
    let nt = cells_along(b - a, dt);
    check_cells(nt, 1.0, dt, None, limits)?;
    let (x0, x1, dx) = match (request.space, request.cell) {
        (Some((x0, x1)), Some((_, dx))) => (x0, x1, dx),
        (Some((x0, x1)), None) => (x0, x1, default_step(DEFAULT_CELL.1, x1 - x0)),
        (None, cell) => {
            let (lo, hi) = paths.space_span((a, b)).ok_or_else(|| {
                ParamError::new(
                    if request.window.is_some() {
                        "window"
                    } else {
                        "trajectories"
                    },
                    format!(
                        "no vehicle is on the road from {} s to {} s",
                        readable_number(a),
                        readable_number(b)
                    ),
                )
            })?;
            let dx = cell.map_or_else(|| default_step(DEFAULT_CELL.1, hi - lo), |c| c.1);
            let x0 = (lo / dx).floor() * dx;
            let x1 = ((hi / dx).ceil() * dx).max(x0 + dx);
            (x0, x1, dx)
        }
    };
    let nx = cells_along(x1 - x0, dx);
    check_cells(nt, nx, dt, Some(dx), limits)?;
    let (nt, nx) = (nt as usize, nx as usize);
    let mut g = Grid {
        te: edges(a, b, dt, nt),
        xe: edges(x0, x1, dx, nx),
        inv_dt: 1.0 / dt,
        inv_dx: 1.0 / dx,
        nt,
        nx,
        distance: vec![0.0; nt * nx],
        time: vec![0.0; nt * nx],
        cuts: Vec::new(),
    };
    g.paths(&paths);
    let mut field = SpeedField {
        speed: Vec::with_capacity(nt),
        flow: Vec::with_capacity(nt),
        density: Vec::with_capacity(nt),
        t_edges: Vec::new(),
        x_edges: Vec::new(),
        cell: (dt, dx),
        occupied: 0,
        units: field_units(),
    };
    for i in 0..nt {
        let (mut v, mut q, mut k) = (
            Vec::with_capacity(nx),
            Vec::with_capacity(nx),
            Vec::with_capacity(nx),
        );
        for j in 0..nx {
            let (d, t) = (g.distance[i * nx + j], g.time[i * nx + j]);
            if t > 0.0 {
                let area = (g.te[i + 1] - g.te[i]) * (g.xe[j + 1] - g.xe[j]);
                v.push(Some(d / t));
                q.push(Some(d / area));
                k.push(Some(t / area));
                field.occupied += 1;
            } else {
                v.push(None);
                q.push(None);
                k.push(None);
            }
        }
        field.speed.push(v);
        field.flow.push(q);
        field.density.push(k);
    }
    if field.occupied == 0 {
        let what = match (request.space, request.window) {
            (Some(_), _) => "space",
            (None, Some(_)) => "window",
            _ => "trajectories",
        };
        return Err(ParamError::new(
            what,
            format!(
                "no vehicle path crosses the grid {}:{} s × {}:{} m, so every cell would be empty",
                readable_number(a),
                readable_number(b),
                readable_number(x0),
                readable_number(x1)
            ),
        ));
    }
    field.t_edges = g.te;
    field.x_edges = g.xe;
    Ok(field)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_steps_are_1_2_5_and_at_least_the_default() {
        assert_eq!(default_step(10.0, 1500.0), 10.0);
        assert_eq!(default_step(100.0, 15_800.0), 100.0);
        assert_eq!(default_step(10.0, 5000.0), 50.0);
        assert_eq!(default_step(100.0, 50_000.0), 500.0);
        assert_eq!(default_step(100.0, 30_000.0), 200.0);
        assert_eq!(default_step(10.0, f64::INFINITY), 10.0);
    }

    #[test]
    fn one_segment_across_four_cells_is_split_at_the_edges() {
        // From (5 s, 50 m) to (15 s, 150 m) at 10 m/s over 10 s × 100 m cells from 0: 5 s in
        // cell (0, 0), 5 s in cell (1, 1), crossing both edges at (10 s, 100 m).
        let tracks = [Track {
            t: vec![5.0, 15.0],
            x: vec![50.0, 150.0],
        }];
        let r = FieldRequest {
            cell: Some((10.0, 100.0)),
            window: Some((0.0, 20.0)),
            space: Some((0.0, 200.0)),
        };
        let f = speed_field(Paths::Tracks(&tracks), &r, &Limits::default()).unwrap();
        assert_eq!(f.speed[0][0], Some(10.0));
        assert_eq!(f.speed[1][1], Some(10.0));
        assert_eq!(f.speed[0][1], None);
        assert_eq!(f.density[0][0], Some(5.0 / 1000.0));
        assert_eq!(f.flow[1][1], Some(50.0 / 1000.0));
        assert_eq!(f.occupied, 2);
    }
}
