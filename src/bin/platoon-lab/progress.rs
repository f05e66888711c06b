//! Progress of a long command on stderr: nothing for the first [`QUIET`] (most commands end
//! sooner), then one line at most every [`EVERY`], and a last line when it ends. Stdout keeps
//! only the result (text or `--json`).

use std::io::Write;
use std::time::{Duration, Instant};

/// How long a command runs before it reports (`PLATOON_LAB_PROGRESS_AFTER=S` sets another
/// number of seconds, e.g. 0 to see every report of a short command).
pub(crate) const QUIET: Duration = Duration::from_secs(2);

fn quiet() -> Duration {
    std::env::var("PLATOON_LAB_PROGRESS_AFTER")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0 && *s < 1e6)
        .map_or(QUIET, Duration::from_secs_f64)
}
/// How often it reports after that.
pub(crate) const EVERY: Duration = Duration::from_secs(1);

/// The parts a fraction is counted in.
const PARTS: u64 = 1000;

/// One command's progress reports.
pub(crate) struct Progress {
    what: &'static str,
    unit: &'static str,
    start: Instant,
    /// When the last line was printed, and the count it showed.
    last: Option<(Instant, u64)>,
}

impl Progress {
    /// Reports of `what` (e.g. `sweep`) counting `unit` (e.g. `cells`).
    pub(crate) fn new(what: &'static str, unit: &'static str) -> Self {
        Progress {
            what,
            unit,
            start: Instant::now(),
            last: None,
        }
    }

    /// `done` of `total` units are done: a line once the command has run [`QUIET`], then at
    /// most every [`EVERY`].
    pub(crate) fn tick(&mut self, done: u64, total: u64) {
        let now = Instant::now();
        let due = match self.last {
            None => now - self.start >= quiet(),
            Some((t, _)) => now - t >= EVERY,
        };
        if due {
            self.last = Some((now, done));
            self.line(done, total);
        }
    }

    /// A fraction (0 to 1) done, for reports of a percentage only (an empty `unit`).
    pub(crate) fn tick_fraction(&mut self, f: f64) {
        self.tick((f.clamp(0.0, 1.0) * PARTS as f64).round() as u64, PARTS);
    }

    /// The work of [`Progress::tick_fraction`] ended.
    pub(crate) fn done_fraction(&mut self) {
        self.done(PARTS, PARTS);
    }

    /// The command ended: a last line if any was printed and it showed less.
    pub(crate) fn done(&mut self, done: u64, total: u64) {
        if self.last.is_some_and(|(_, shown)| shown != done) {
            self.line(done, total);
        }
    }

    fn line(&self, done: u64, total: u64) {
        let pct = if total == 0 {
            100.0
        } else {
            100.0 * done as f64 / total as f64
        };
        let secs = self.start.elapsed().as_secs_f64();
        let count = if self.unit.is_empty() {
            String::new()
        } else {
            format!("{done}/{total} {}, ", self.unit)
        };
        let _ = writeln!(
            std::io::stderr().lock(),
            "{}: {count}{pct:.0} % in {secs:.1} s",
            self.what
        );
    }
}
