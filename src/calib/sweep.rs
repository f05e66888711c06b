//! Parameter maps: a 1D or 2D grid over any parameters of a model, each cell scored like Table 1
//! (the seed-mean curve's RMSE and RMSPE over cars 1..N, the seed s.d. of the per-seed RMSE, the
//! concavity q and verdict, collisions).
//!
//! A cell is the same computation as `std --model M --set X=x --set Y=y --seeds K --seed S`: its
//! seeds' runs kept by [`crate::sim::std_curves`] as [`crate::sim::run_ensemble`] keeps them
//! ([`crate::sim::SeedCurves`]), the same seed mean, the RMSE of [`crate::analysis::rmse`]
//! against the reference, so it equals that run bit for bit. Axis values are
//! (LO·(N−1−i) + HI·i)/(N−1), exactly LO and HI at the ends, and every report prints them as the
//! shortest decimal that reads back as the same number, so a value copied from a report
//! reproduces the cell.

use super::objective::{std_score, StdScore};
use super::reference::Reference;
use crate::analysis::Verdict;
use crate::budget::{Limit, Limits};
use crate::models::{ModelSpec, ParamError};
use crate::sim::{self, std_curves, Scenario, Threads};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One axis of a map: `name=lo:hi:n`, n values from lo to hi inclusive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Parameter name.
    pub name: String,
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values.
    pub n: usize,
}

/// Most values per axis.
pub const MAX_AXIS_VALUES: usize = 1000;

impl Axis {
    /// Parses `NAME=LO:HI:N` (the CLI's `--x`, `--y`).
    pub fn parse(text: &str) -> Result<Axis, ParamError> {
        let bad = |name: &str| {
            ParamError::new(
                if name.is_empty() { "axis" } else { name },
                format!("`{text}`: expected NAME=LO:HI:N (N values from LO to HI inclusive)"),
            )
        };
        let (name, range) = text.split_once('=').ok_or_else(|| bad(""))?;
        let name = name.trim();
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        if parts.len() != 3 || name.is_empty() {
            return Err(bad(name));
        }
        let lo: f64 = parts[0].parse().map_err(|_| bad(name))?;
        let hi: f64 = parts[1].parse().map_err(|_| bad(name))?;
        let n: usize = parts[2].parse().map_err(|_| bad(name))?;
        Ok(Axis {
            name: name.to_string(),
            lo,
            hi,
            n,
        })
    }

    /// The n values (LO·(N−1−i) + HI·i)/(N−1), LO and HI exactly at the ends; one value is LO.
    pub fn values(&self) -> Vec<f64> {
        let n = self.n;
        (0..n)
            .map(|i| {
                if i + 1 == n && n > 1 {
                    self.hi
                } else if i == 0 {
                    self.lo
                } else {
                    let (i, m) = (i as f64, (n - 1) as f64);
                    (self.lo * (m - i) + self.hi * i) / m
                }
            })
            .collect()
    }

    /// Checks the axis (`axis`: "x" or "y", which its refusals name) against the model: a known
    /// parameter, 1..=MAX values, LO ≤ HI (LO < HI when N > 1), every value allowed (whole
    /// numbers where the parameter needs them).
    fn check(&self, spec: &ModelSpec, axis: &str) -> Result<Vec<f64>, ParamError> {
        let info = spec.param_info();
        let p = info.iter().find(|p| p.name == self.name).ok_or_else(|| {
            let names: Vec<&str> = info.iter().map(|p| p.name).collect();
            ParamError::new(
                &self.name,
                format!(
                    "on the {axis} axis: unknown parameter of {}; it has {}",
                    spec.id(),
                    names.join(", ")
                ),
            )
        })?;
        if self.n == 0 || self.n > MAX_AXIS_VALUES {
            return Err(ParamError::new(
                p.name,
                format!(
                    "{} values on the {axis} axis; an axis has 1 to {MAX_AXIS_VALUES}",
                    self.n
                ),
            ));
        }
        if !(self.lo.is_finite() && self.hi.is_finite())
            || self.lo > self.hi
            || (self.n > 1 && self.lo == self.hi)
        {
            return Err(ParamError::new(
                p.name,
                format!(
                    "range {}:{} on the {axis} axis is reversed or empty: LO must be below HI",
                    self.lo, self.hi
                ),
            ));
        }
        let values = self.values();
        for v in &values {
            p.check(*v)?;
        }
        Ok(values)
    }
}

/// A map as the page, Python and the CLI send it. JSON: `{"spec":{"model":"2d-idm","params":{}},
/// "x":{"name":"t1","lo":0.1,"hi":1,"n":20},"y":null,"seeds":10,"seed":1,"reference":"paper"}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    /// The model and the values of the parameters not on an axis.
    pub spec: ModelSpec,
    /// The x axis.
    pub x: Axis,
    /// The y axis; `None`: a 1D sweep.
    #[serde(default)]
    pub y: Option<Axis>,
    /// Seeds per cell.
    #[serde(default = "ten")]
    pub seeds: usize,
    /// The first seed (seeds seed, seed+1, ..., as `std --seed`).
    #[serde(default = "one")]
    pub seed: u64,
    /// The field curve scored against.
    #[serde(default)]
    pub reference: Reference,
    /// The platoon set-up (the paper's by default, as `std`'s defaults).
    #[serde(default = "paper_scenario")]
    pub scenario: Scenario,
}

fn ten() -> usize {
    10
}
fn one() -> u64 {
    1
}
fn paper_scenario() -> Scenario {
    Scenario {
        trajectory_interval: 0.0,
        ..Scenario::default()
    }
}

/// One cell of a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// The x value.
    pub x: f64,
    /// The y value (`None` in a 1D sweep).
    pub y: Option<f64>,
    /// RMSE of the seed-mean curve over cars 1..N (m/s); NaN (null) if a run did not finish.
    pub rmse: f64,
    /// RMSPE of the seed-mean curve over cars 1..N.
    pub rmspe: f64,
    /// Sample s.d. over seeds of the per-seed RMSE.
    pub rmse_sd: f64,
    /// Concavity q of the seed-mean curve and its verdict.
    pub q: Option<f64>,
    /// The concavity verdict.
    pub verdict: Option<Verdict>,
    /// Collisions summed over seeds.
    pub collisions: usize,
    /// The seed-mean std curve (m/s, car 1 first).
    pub mean: Vec<f64>,
}

/// An axis's name and values, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisValues {
    /// Parameter name.
    pub name: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

/// A whole map: cells row by row, x fastest (cell i has x index i % nx, y index i / nx).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    /// Model id.
    pub model: &'static str,
    /// The x axis.
    pub x: AxisValues,
    /// The y axis (`None` in a 1D sweep).
    pub y: Option<AxisValues>,
    /// The seeds of every cell.
    pub seeds: Vec<u64>,
    /// The cells, row by row, x fastest.
    pub cells: Vec<Cell>,
}

/// A checked map, ready to fill cell by cell or all at once.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The request, as checked.
    pub request: SweepRequest,
    /// The x values.
    pub xs: Vec<f64>,
    /// The y values (`None` in a 1D sweep).
    pub ys: Option<Vec<f64>>,
    /// The seeds of every cell.
    pub seeds: Vec<u64>,
    reference: Vec<f64>,
}

impl Sweep {
    /// Checks the model, axes, seeds, reference and scenario; nothing runs.
    pub fn new(request: SweepRequest) -> Result<Sweep, ParamError> {
        request.spec.validate()?;
        let xs = request.x.check(&request.spec, "x")?;
        let ys = request
            .y
            .as_ref()
            .map(|y| y.check(&request.spec, "y"))
            .transpose()?;
        if request.y.as_ref().is_some_and(|y| y.name == request.x.name) {
            return Err(ParamError::new(&request.x.name, "is on both axes"));
        }
        if request.seeds == 0 {
            return Err(ParamError::new("seeds", "at least one seed is needed"));
        }
        let limits = Limits::current();
        let cells = xs.len() as u128 * ys.as_ref().map_or(1, |y| y.len()) as u128;
        limits.check_count(Limit::Cells, "cells", cells)?;
        limits.check_count(Limit::Seeds, "seeds", request.seeds as u128)?;
        let runs = (cells as u64).saturating_mul(request.seeds as u64);
        limits.check("sweep", &request.scenario.cost(&request.spec, runs))?;
        request.scenario.validate(&request.spec)?;
        let reference = request.reference.curve(request.scenario.n_vehicles)?;
        Ok(Sweep {
            seeds: sim::checked_seeds(request.seed, request.seeds as u64)?,
            xs,
            ys,
            reference,
            request,
        })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.xs.len() * self.ys.as_ref().map_or(1, |y| y.len())
    }

    /// (x, y) of cell `i`.
    pub fn cell_values(&self, i: usize) -> (f64, Option<f64>) {
        let nx = self.xs.len();
        (self.xs[i % nx], self.ys.as_ref().map(|y| y[i / nx]))
    }

    /// The model of cell `i`.
    pub fn cell_spec(&self, i: usize) -> Result<ModelSpec, ParamError> {
        let (x, y) = self.cell_values(i);
        let mut s = self.request.spec.clone();
        s.set(&self.request.x.name, x)?;
        if let (Some(ax), Some(y)) = (&self.request.y, y) {
            s.set(&ax.name, y)?;
        }
        s.validate()?;
        Ok(s)
    }

    /// Cells `range` (all their seeds in one parallel batch), in order.
    pub fn run_cells(
        &self,
        range: Range<usize>,
        threads: Threads,
    ) -> Result<Vec<Cell>, ParamError> {
        let range = range.start.min(self.cells())..range.end.min(self.cells());
        let specs = range
            .clone()
            .map(|i| self.cell_spec(i))
            .collect::<Result<Vec<_>, _>>()?;
        let b = std_curves(&specs, &self.request.scenario, &self.seeds, threads)?;
        Ok(range
            .enumerate()
            .map(|(j, i)| {
                let (x, y) = self.cell_values(i);
                let runs = &b.runs[j];
                cell(
                    x,
                    y,
                    std_score(runs, &self.reference),
                    runs.total_collisions(),
                )
            })
            .collect())
    }

    /// One cell (the page fills its map this way, cell by cell).
    pub fn run_cell(&self, i: usize, threads: Threads) -> Result<Cell, ParamError> {
        if i >= self.cells() {
            return Err(ParamError::new(
                "cell",
                format!("cell {i} is outside the map's {} cells", self.cells()),
            ));
        }
        Ok(self.run_cells(i..i + 1, threads)?.remove(0))
    }

    /// Every cell.
    pub fn run(&self, threads: Threads) -> Result<SweepResult, ParamError> {
        self.run_reporting(threads, &mut |_, _| {})
    }

    /// Every cell, in about 50 parts, calling `progress(cells done, cells)` after each: the
    /// same cells as [`Sweep::run`] (each cell is its own runs), for a front end that shows
    /// progress.
    pub fn run_reporting(
        &self,
        threads: Threads,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<SweepResult, ParamError> {
        let n = self.cells();
        let part = n.div_ceil(50).max(threads.count());
        let mut cells = Vec::with_capacity(n);
        while cells.len() < n {
            let start = cells.len();
            cells.extend(self.run_cells(start..(start + part).min(n), threads)?);
            progress(cells.len(), n);
        }
        Ok(SweepResult {
            model: self.request.spec.id(),
            x: AxisValues {
                name: self.request.x.name.clone(),
                values: self.xs.clone(),
            },
            y: self
                .request
                .y
                .as_ref()
                .zip(self.ys.as_ref())
                .map(|(a, v)| AxisValues {
                    name: a.name.clone(),
                    values: v.clone(),
                }),
            seeds: self.seeds.clone(),
            cells,
        })
    }
}

fn cell(x: f64, y: Option<f64>, s: Option<StdScore>, collisions: usize) -> Cell {
    match s {
        Some(s) => Cell {
            x,
            y,
            rmse: s.rmse,
            rmspe: s.rmspe,
            rmse_sd: s.rmse_sd,
            q: s.q,
            verdict: s.verdict,
            collisions,
            mean: s.mean,
        },
        None => Cell {
            x,
            y,
            rmse: f64::NAN,
            rmspe: f64::NAN,
            rmse_sd: f64::NAN,
            q: None,
            verdict: None,
            collisions,
            mean: Vec::new(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_values_are_inclusive_and_exact_at_the_ends() {
        let a = Axis::parse("t1=0.1:0.7:4").unwrap();
        let v = a.values();
        assert_eq!(v.len(), 4);
        assert_eq!((v[0], v[3]), (0.1, 0.7));
        for x in &v {
            assert_eq!(x.to_string().parse::<f64>().unwrap(), *x);
        }
        assert!(Axis::parse("t1=0.1:0.7").is_err());
        assert!(Axis::parse("t1:0.1:0.7:3").is_err());
    }

    #[test]
    fn bad_axes_are_named() {
        let spec = ModelSpec::preset("2d-idm").unwrap();
        let req = |x: &str| SweepRequest {
            spec: spec.clone(),
            x: Axis::parse(x).unwrap(),
            y: None,
            seeds: 1,
            seed: 1,
            reference: Reference::Paper,
            scenario: paper_scenario(),
        };
        let e = Sweep::new(req("t7=0:1:3")).unwrap_err();
        assert!(e.parameter == "t7" && e.message.contains("unknown"), "{e}");
        let e = Sweep::new(req("p=0.5:0.1:3")).unwrap_err();
        assert!(e.parameter == "p" && e.message.contains("reversed"), "{e}");
        let e = Sweep::new(req("p=0:3:3")).unwrap_err();
        assert!(e.parameter == "p" && e.message.contains("outside"), "{e}");
        let e = Sweep::new(req("p=0:0.1:0")).unwrap_err();
        assert!(e.message.contains("0 values"), "{e}");
    }
}
