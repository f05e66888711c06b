//! The one budget for work and memory: every request (a CLI command, a page panel or lab, a
//! sweep, a calibration) is costed with [`Cost`] *before* anything is allocated and checked
//! against [`Limits`]; a refusal is a [`BudgetError`] that names the thing, the request's size,
//! the limit and how to raise it. The CLI raises a limit with `--limit NAME=N` ([`Limit::name`]);
//! the page and Python read the same numbers from here.
//!
//! Sizes are computed in `u128` with saturating arithmetic, so no request (2^63 seeds of
//! 10^5 cars) can overflow the estimate itself.

use serde::Serialize;
use std::fmt;
use std::sync::Mutex;

/// Vehicle-updates per second of one native core used to turn a cost into seconds: a typical
/// model on a busy core (each model's own rate is in docs/BENCHMARKS.md).
pub const NATIVE_UPDATES_PER_S: f64 = 1.5e8;

enum_with_all! {
    /// One limited quantity. [`Limit::name`] is the name `--limit NAME=N` takes.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
    #[serde(rename_all = "kebab-case")]
    pub enum Limit {
        /// Vehicle-updates (runs × cars × steps) of one request.
        Updates,
        /// Recorded values one request keeps: trajectory (time, car) samples, trace samples and
        /// one std value per car per run.
        Samples,
        /// Bytes of one file or saved state read whole (experiment or reference CSV, lab JSON).
        Bytes,
        /// Seeds (runs) of one ensemble.
        Seeds,
        /// Cars of one platoon, leader included.
        Cars,
        /// Traced cars of one run (speed and spacing at every step).
        TraceCars,
        /// Panels of one lab.
        Panels,
        /// Cells of one parameter sweep.
        Cells,
        /// Objective evaluations of one calibration.
        Evaluations,
        /// Cells of one speed field (time cells × space cells, `analysis::field`).
        FieldCells,
        /// Files of one experiment import (one per vehicle).
        Files,
    }
}

impl Limit {
    /// The name `--limit NAME=N` takes (and the JSON key of [`Limits`]' list).
    pub fn name(self) -> &'static str {
        match self {
            Limit::Updates => "updates",
            Limit::Samples => "samples",
            Limit::Bytes => "bytes",
            Limit::Seeds => "seeds",
            Limit::Cars => "cars",
            Limit::TraceCars => "trace-cars",
            Limit::Panels => "panels",
            Limit::Cells => "cells",
            Limit::Evaluations => "evaluations",
            Limit::FieldCells => "field-cells",
            Limit::Files => "files",
        }
    }

    /// The unit a size of this limit is counted in.
    pub fn unit(self) -> &'static str {
        match self {
            Limit::Updates => "vehicle-updates",
            Limit::Samples => "recorded samples",
            Limit::Bytes => "bytes",
            Limit::Seeds => "seeds",
            Limit::Cars => "cars",
            Limit::TraceCars => "traced cars",
            Limit::Panels => "panels",
            Limit::Cells => "sweep cells",
            Limit::Evaluations => "evaluations",
            Limit::FieldCells => "speed-field cells",
            Limit::Files => "files",
        }
    }

    /// Why the default is what it is (one line, shown in refusals and the README).
    pub fn why(self) -> &'static str {
        match self {
            Limit::Updates => {
                "about 2 minutes of work on one core at 150 M vehicle-updates/s, 1 on two"
            }
            Limit::Samples => "a trajectory sample holds x, v and spacing: 10^7 of them are 240 MB",
            Limit::Bytes => "a file read whole is held in memory about three times over",
            Limit::Seeds => "1000 seeds put the s.d. over seeds within about 2 % of its value",
            Limit::Cars => "10^5 cars, 1000 times the paper's platoon of 95",
            Limit::TraceCars => "each traced car records every step of the run",
            Limit::Panels => "12 panels fit one screen and one saved lab",
            Limit::Cells => "a sweep's table of 10^4 cells is still readable",
            Limit::Evaluations => {
                "a calibration that has not converged after 5000 evaluations will not"
            }
            Limit::FieldCells => {
                "a 1000 × 1000 grid is finer than any plot of it; its three quantities are 48 MB"
            }
            Limit::Files => {
                "one file per car: 100 files are four times the paper's 25-car experiment"
            }
        }
    }

    /// The limit named `name` (as `--limit NAME=N` spells it).
    pub fn from_name(name: &str) -> Option<Limit> {
        Limit::ALL.into_iter().find(|l| l.name() == name)
    }

    fn names() -> String {
        Limit::ALL.map(Limit::name).join(", ")
    }
}

/// The limits of one request. `Default` gives the defaults every front end applies; each
/// number's reason is [`Limit::why`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Limits {
    /// Vehicle-updates per request (runs × cars × steps): 2·10^10, about 133 s on one core at
    /// 150 M/s (67 s on two), so the paper's 7 × 20-seed reproduction (2·10^9) fits ten times.
    pub updates: u64,
    /// Recorded samples per request: trajectory samples × cars + trace samples + runs × cars
    /// (the per-seed std curves): 10^7, 240 MB of trajectories.
    pub samples: u64,
    /// Bytes of one file or saved state read whole: 64 MiB, the page's experiment-file cap.
    pub bytes: u64,
    /// Seeds per ensemble: 1000, the page's cap.
    pub seeds: u64,
    /// Cars per platoon: 10^5.
    pub cars: u64,
    /// Traced cars per run: 100.
    pub trace_cars: u64,
    /// Panels per lab: 12, what the page loads.
    pub panels: u64,
    /// Cells per sweep: 10^4.
    pub cells: u64,
    /// Evaluations per calibration: 5000.
    pub evaluations: u64,
    /// Cells per speed field (time cells × space cells): 10^6.
    pub field_cells: u64,
    /// Files per experiment import: 100.
    pub files: u64,
}

/// The defaults (what `Limits::default()` returns), as a constant for other constants.
pub const DEFAULT_LIMITS: Limits = Limits {
    updates: 20_000_000_000,
    samples: 10_000_000,
    bytes: 64 << 20,
    seeds: 1000,
    cars: 100_000,
    trace_cars: 100,
    panels: 12,
    cells: 10_000,
    evaluations: 5000,
    field_cells: 1_000_000,
    files: 100,
};

impl Default for Limits {
    fn default() -> Self {
        DEFAULT_LIMITS
    }
}

/// The process's limits: the defaults unless a front end raised them (the CLI's `--limit`).
static CURRENT: Mutex<Limits> = Mutex::new(DEFAULT_LIMITS);

impl Limits {
    /// The limits the core's own checks (`Scenario::validate`, and so every run)
    /// apply in this process: [`DEFAULT_LIMITS`] unless [`Limits::set_current`] changed them.
    pub fn current() -> Limits {
        *CURRENT.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Makes `self` the process's limits (the CLI does this once, from `--limit`, before any
    /// work; the page never does).
    pub fn set_current(self) {
        *CURRENT.lock().unwrap_or_else(|e| e.into_inner()) = self;
    }

    /// The value of one limit.
    pub fn get(&self, limit: Limit) -> u64 {
        match limit {
            Limit::Updates => self.updates,
            Limit::Samples => self.samples,
            Limit::Bytes => self.bytes,
            Limit::Seeds => self.seeds,
            Limit::Cars => self.cars,
            Limit::TraceCars => self.trace_cars,
            Limit::Panels => self.panels,
            Limit::Cells => self.cells,
            Limit::Evaluations => self.evaluations,
            Limit::FieldCells => self.field_cells,
            Limit::Files => self.files,
        }
    }

    /// Sets one limit.
    pub fn set(&mut self, limit: Limit, value: u64) {
        let slot = match limit {
            Limit::Updates => &mut self.updates,
            Limit::Samples => &mut self.samples,
            Limit::Bytes => &mut self.bytes,
            Limit::Seeds => &mut self.seeds,
            Limit::Cars => &mut self.cars,
            Limit::TraceCars => &mut self.trace_cars,
            Limit::Panels => &mut self.panels,
            Limit::Cells => &mut self.cells,
            Limit::Evaluations => &mut self.evaluations,
            Limit::FieldCells => &mut self.field_cells,
            Limit::Files => &mut self.files,
        };
        *slot = value;
    }

    /// Applies one `NAME=N` override (the CLI's `--limit`); `N` is a whole number, written
    /// plainly or as `2e10`. The error names the option and lists the limits.
    pub fn apply(&mut self, text: &str) -> Result<(), OverrideError> {
        let bad = |message: String| OverrideError {
            parameter: format!("--limit {text}"),
            message,
        };
        let (name, value) = text.split_once('=').ok_or_else(|| {
            bad(format!(
                "expected NAME=N with NAME one of {}",
                Limit::names()
            ))
        })?;
        let limit = Limit::from_name(name.trim()).ok_or_else(|| {
            bad(format!(
                "unknown limit `{}`; the limits are {}",
                name.trim(),
                Limit::names()
            ))
        })?;
        let value = parse_count(value.trim()).ok_or_else(|| {
            bad(format!(
                "`{}` is not a whole number from 1 to {} (plain or as 2e10)",
                value.trim(),
                u64::MAX
            ))
        })?;
        self.set(limit, value);
        Ok(())
    }

    /// `(limit, value)` for every limit, in [`Limit::ALL`] order.
    pub fn list(&self) -> Vec<(Limit, u64)> {
        Limit::ALL.iter().map(|&l| (l, self.get(l))).collect()
    }

    /// Refuses a count above its limit: `what` names the thing counted (`--seeds`, `seeds`,
    /// `panels[2].scenario.trace_cars`, a file name).
    pub fn check_count(&self, limit: Limit, what: &str, size: u128) -> Result<(), BudgetError> {
        let max = self.get(limit);
        if size > max as u128 {
            return Err(BudgetError {
                limit,
                what: what.to_string(),
                size,
                max,
                detail: String::new(),
            });
        }
        Ok(())
    }

    /// Refuses a file or state of `size` bytes above [`Limits::bytes`].
    pub fn check_bytes(&self, what: &str, size: u128) -> Result<(), BudgetError> {
        self.check_count(Limit::Bytes, what, size)
    }

    /// Refuses a request whose vehicle-updates or recorded samples are above the limits.
    /// `what` names the request (`std`, `panel 3`, `this lab`).
    pub fn check(&self, what: &str, cost: &Cost) -> Result<(), BudgetError> {
        let detail = format!(
            " ({} runs; about {} on one core)",
            readable_count(cost.runs),
            readable_seconds(cost.seconds(NATIVE_UPDATES_PER_S))
        );
        self.check_count(Limit::Updates, what, cost.vehicle_updates)
            .map_err(|e| e.with_detail(detail))?;
        self.check_count(Limit::Samples, what, cost.samples)
    }
}

/// Accepts `123`, `2e10`, `1.5e3` when it is a whole number from 1 to u64::MAX.
fn parse_count(s: &str) -> Option<u64> {
    if let Ok(v) = s.parse::<u64>() {
        return (v > 0).then_some(v);
    }
    let v: f64 = s.parse().ok()?;
    (v.is_finite() && v >= 1.0 && v.fract() == 0.0 && v < 18_446_744_073_709_551_616.0)
        .then_some(v as u64)
}

/// The size of a request, estimated before anything is allocated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Cost {
    /// Platoon runs.
    pub runs: u128,
    /// Σ cars × steps over the runs.
    pub vehicle_updates: u128,
    /// Recorded samples kept: trajectory (time, car) samples, trace samples, and one std value
    /// per car per run.
    pub samples: u128,
}

impl Cost {
    /// The cost of `k` requests like this one.
    pub fn times(self, k: u64) -> Cost {
        let k = k as u128;
        Cost {
            runs: self.runs.saturating_mul(k),
            vehicle_updates: self.vehicle_updates.saturating_mul(k),
            samples: self.samples.saturating_mul(k),
        }
    }

    /// Seconds of work at `rate` vehicle-updates per second.
    pub fn seconds(&self, rate: f64) -> f64 {
        self.vehicle_updates as f64 / rate
    }
}

impl std::ops::Add for Cost {
    type Output = Cost;
    fn add(self, o: Cost) -> Cost {
        Cost {
            runs: self.runs.saturating_add(o.runs),
            vehicle_updates: self.vehicle_updates.saturating_add(o.vehicle_updates),
            samples: self.samples.saturating_add(o.samples),
        }
    }
}

impl std::iter::Sum for Cost {
    fn sum<I: Iterator<Item = Cost>>(iter: I) -> Cost {
        iter.fold(Cost::default(), |a, b| a + b)
    }
}

/// A `--limit NAME=N` that cannot be applied: the option as typed and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OverrideError {
    /// The option, `--limit NAME=N` as typed.
    pub parameter: String,
    /// Why it is refused, with the limits' names.
    pub message: String,
}

impl fmt::Display for OverrideError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.parameter, self.message)
    }
}

impl std::error::Error for OverrideError {}

/// A request refused by the budget: what was asked, its size, the limit and the way to raise it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct BudgetError {
    /// The limit that refused it.
    pub limit: Limit,
    /// The thing refused: a flag (`--seeds`), a JSON field (`panels[2].seeds`), a file name,
    /// or the request (`std`).
    pub what: String,
    /// The request's size, in [`Limit::unit`].
    pub size: u128,
    /// The limit it exceeds.
    pub max: u64,
    /// Extra words after the size (e.g. the runs and the time the work would take).
    pub detail: String,
}

impl BudgetError {
    /// The same refusal with `detail` after the size (what makes it up, what to change).
    pub fn with_detail(mut self, detail: String) -> Self {
        self.detail = detail;
        self
    }

    /// The sentence without the thing's name: "9.22e18 seeds is more than the limit of 1000
    /// seeds (…why…); to raise it: --limit seeds=N".
    pub fn message(&self) -> String {
        format!("{}{}", self.sentence(), raise_hint(self.limit))
    }

    /// [`BudgetError::message`] without the way to raise the limit, for front ends that cannot
    /// raise it (the page): "9.22e18 seeds is more than the limit of 1000 seeds (…why…)".
    pub fn sentence(&self) -> String {
        let unit = self.limit.unit();
        let (mut size, max) = (readable_count(self.size), readable_count(self.max as u128));
        if size == max {
            size = self.size.to_string();
        }
        // The reason is the default's: a limit set to another number says so instead.
        let default = DEFAULT_LIMITS.get(self.limit);
        let why = match self.max.cmp(&default) {
            std::cmp::Ordering::Equal => self.limit.why().to_string(),
            o => format!(
                "{} from the default of {}",
                if o.is_lt() { "lowered" } else { "raised" },
                readable_count(default as u128)
            ),
        };
        format!(
            "{size} {unit}{} is more than the limit of {max} {unit} ({why})",
            self.detail
        )
    }
}

/// The words a CLI message ends with to say how `limit` is raised: "; to raise it: --limit
/// seeds=N".
pub fn raise_hint(limit: Limit) -> String {
    format!("{RAISE_HINT}{}=N", limit.name())
}

const RAISE_HINT: &str = "; to raise it: --limit ";

/// `message` for a front end that cannot raise a limit (the page): every [`raise_hint`] left
/// out, the rest unchanged.
pub fn without_raise_hint(message: &str) -> String {
    replace_raise_hints(message, |_| String::new())
}

/// `message` as the Python package says it: every [`raise_hint`] spelled as the call that
/// raises the limit there, "; to raise it: platoon_lab.set_limits(seeds=N)".
pub fn python_raise_hint(message: &str) -> String {
    replace_raise_hints(message, |name| {
        format!("; to raise it: platoon_lab.set_limits({name}=N)")
    })
}

/// Every [`raise_hint`] in `message` replaced by `hint(limit name)`.
fn replace_raise_hints(message: &str, hint: impl Fn(&str) -> String) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find(RAISE_HINT) {
        out.push_str(&rest[..i]);
        let after = &rest[i + RAISE_HINT.len()..];
        match after.find("=N") {
            Some(j) => {
                out.push_str(&hint(&after[..j]));
                rest = &after[j + 2..];
            }
            None => rest = "",
        }
    }
    out.push_str(rest);
    out
}

impl fmt::Display for BudgetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.what, self.message())
    }
}

impl std::error::Error for BudgetError {}

/// A count for a message: exact below 10^9, else three significant digits (`1.31e25`,
/// `2e10`).
pub fn readable_count(n: u128) -> String {
    if n < 1_000_000_000 {
        return n.to_string();
    }
    readable_number(n as f64)
}

/// A number as files and text print it: Rust's shortest round-trip form (or the precision
/// asked for, `{:.3}`), but never "-0": a zero, or a negative number that rounds to zero at
/// that precision, is written without its sign (`-0` → `0`, `-0.0001` at 3 decimals → `0.000`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plain(pub f64);

impl std::fmt::Display for Plain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Some(p) = f.precision() else {
            // Shortest round trip: only a zero prints as "-0". No allocation (CSV writers call
            // this for every field).
            return if self.0 == 0.0 {
                f.write_str("0")
            } else {
                write!(f, "{}", self.0)
            };
        };
        let s = format!("{:.*}", p, self.0);
        let zero = s
            .strip_prefix('-')
            .filter(|rest| rest.bytes().all(|b| b == b'0' || b == b'.'));
        f.write_str(zero.unwrap_or(&s))
    }
}

/// A number for a message, readably: plain between 10^-4 and 10^7 (shortest round trip), else
/// in scientific notation with at most three significant digits (`1e308`, not 309 digits).
pub fn readable_number(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || a == 0.0 || (1e-4..1e7).contains(&a) {
        return format!("{v}");
    }
    let s = format!("{v:.2e}");
    // 1.00e308 -> 1e308, 1.50e10 -> 1.5e10
    match s.split_once('e') {
        Some((m, e)) => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        None => s,
    }
}

fn readable_seconds(s: f64) -> String {
    if !s.is_finite() || s > 3.15e9 {
        return "more than a century".into();
    }
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 2.0 * 86400.0 {
        format!("{:.0} h", s / 3600.0)
    } else if s < 2.0 * 3.15e7 {
        format!("{:.0} days", s / 86400.0)
    } else {
        format!("{:.0} years", s / 3.15e7)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_numbers_never_print_minus_zero() {
        assert_eq!(Plain(-0.0).to_string(), "0");
        assert_eq!(format!("{:.3}", Plain(-0.0)), "0.000");
        assert_eq!(format!("{:.3}", Plain(-0.0001)), "0.000");
        assert_eq!(format!("{:.3}", Plain(-0.002)), "-0.002");
        assert_eq!(Plain(-1.5).to_string(), "-1.5");
        assert_eq!(Plain(0.1 + 0.2).to_string(), "0.30000000000000004");
        assert_eq!(Plain(f64::NAN).to_string(), "NaN");
        assert_eq!(Plain(f64::NEG_INFINITY).to_string(), "-inf");
    }

    #[test]
    fn the_page_wording_leaves_out_every_raise_hint_and_nothing_else() {
        let l = Limits::default();
        let e = l.check_count(Limit::Seeds, "--seeds", 1001).unwrap_err();
        assert_eq!(without_raise_hint(&e.message()), e.sentence());
        let two = format!(
            "a{}, b{} (c)",
            raise_hint(Limit::Cars),
            raise_hint(Limit::Bytes)
        );
        assert_eq!(without_raise_hint(&two), "a, b (c)");
        assert_eq!(without_raise_hint("no hint = N"), "no hint = N");
        assert_eq!(
            python_raise_hint(&two),
            "a; to raise it: platoon_lab.set_limits(cars=N), b; to raise it: \
             platoon_lab.set_limits(bytes=N) (c)"
        );
    }

    #[test]
    fn counts_and_bytes_are_checked_inclusively() {
        let l = Limits::default();
        assert!(l.check_count(Limit::Seeds, "--seeds", 1000).is_ok());
        let e = l
            .check_count(Limit::Seeds, "--seeds", 9_223_372_036_854_775_808)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "--seeds: 9.22e18 seeds is more than the limit of 1000 seeds (1000 seeds put the s.d. \
             over seeds within about 2 % of its value); to raise it: --limit seeds=N"
        );
        assert!(l.check_bytes("f.csv", 64 << 20).is_ok());
        let e = l.check_bytes("f.csv", (64 << 20) + 1).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("f.csv: 67108865 bytes is more than the limit of 67108864 bytes"),
            "{e}"
        );
    }

    #[test]
    fn overrides_name_the_option_and_the_limits() {
        let mut l = Limits::default();
        l.apply("trace-cars=5").unwrap();
        assert_eq!(l.trace_cars, 5);
        l.apply("cells = 2e5").unwrap();
        assert_eq!(l.cells, 200_000);
        for (text, words) in [
            (
                "speed=3",
                "unknown limit `speed`; the limits are updates, samples, bytes",
            ),
            ("seeds", "expected NAME=N"),
            ("seeds=0", "not a whole number"),
            ("seeds=1.5", "not a whole number"),
            ("seeds=inf", "not a whole number"),
            ("seeds=-3", "not a whole number"),
        ] {
            let e = l.apply(text).unwrap_err();
            assert_eq!(e.parameter, format!("--limit {text}"));
            assert!(e.message.contains(words), "{text}: {e}");
        }
        assert_eq!(l.list().len(), Limit::ALL.len());
        for lim in Limit::ALL {
            assert_eq!(Limit::from_name(lim.name()), Some(lim));
        }
    }

    #[test]
    fn numbers_are_echoed_readably() {
        assert_eq!(readable_number(1e308), "1e308");
        assert_eq!(readable_number(-1.5e10), "-1.5e10");
        assert_eq!(readable_number(2.5), "2.5");
        assert_eq!(readable_number(0.0), "0");
        assert_eq!(readable_number(1.234567e-9), "1.23e-9");
        assert_eq!(readable_number(f64::NAN), "NaN");
        assert_eq!(readable_count(999_999_999), "999999999");
        assert_eq!(readable_count(1_000_000_000), "1e9");
        assert_eq!(readable_count(20_000_000_000), "2e10");
        assert_eq!(readable_count(u128::MAX), "3.4e38");
    }
}
