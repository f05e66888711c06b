//! Ctrl-C during long calls. The engine works with the GIL released in slices of a few
//! milliseconds (`sim::SLICE_UPDATES` vehicle-updates), and the calling thread looks for
//! signals between them (`py.check_signals()`), so that a signal raises its exception
//! (`KeyboardInterrupt`) within a slice: a run or ensemble is advanced slice by slice here
//! ([`finish_run`], [`finish_ensemble`]); a parallel batch runs on a helper thread with a
//! [`StopFlag`] in scope, which the core's batches ask between slices ([`interruptible`]);
//! work without a stop hook runs on a thread the call stops waiting for ([`detached`]).

use crate::convert::core_error;
use platoon_lab::sim::{self, Ensemble, EnsembleRun, RunResult, Simulation, StopFlag};
use pyo3::prelude::*;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// How often a call waiting for its helper thread looks for signals.
pub const POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a helper thread with a [`StopFlag`] in scope ([`StopFlag::scope`]: every
/// `sim::std_curves` it calls asks it between slices) while this thread waits with the GIL
/// released, looking for signals every [`POLL`]. On a signal the flag is set, the helper
/// joined (it stops within a slice) and the signal's exception returned; `work`'s result is
/// dropped (also when the signal came as it ended). A panic in `work` is resumed here (pyo3 raises it as `PanicException`).
pub fn interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    let stop = StopFlag::new();
    std::thread::scope(|s| {
        let (tx, mut rx) = mpsc::channel();
        let flag = stop.clone();
        let helper = s.spawn(move || {
            let _ = tx.send(flag.scope(work));
        });
        loop {
            let (back, got) = py.detach(move || {
                let got = rx.recv_timeout(POLL);
                (rx, got)
            });
            rx = back;
            match got {
                Ok(r) => {
                    let _ = py.detach(move || helper.join());
                    // A signal in the last poll interval raises here, as during the work.
                    py.check_signals()?;
                    return Ok(r);
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        stop.stop();
                        let _ = py.detach(move || helper.join());
                        return Err(e);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    // The helper ended without a result: it panicked.
                    match py.detach(move || helper.join()) {
                        Err(panic) => std::panic::resume_unwind(panic),
                        Ok(()) => unreachable!("the helper sends its result before it ends"),
                    }
                }
            }
        }
    })
}

/// Runs `sim` to its end one slice at a time ([`Simulation::slice_steps`]) with the GIL
/// released, looking for signals between slices.
pub fn finish_run(py: Python<'_>, mut sim: Simulation) -> PyResult<RunResult> {
    let slice = sim.slice_steps();
    while !sim.is_finished() {
        py.check_signals()?;
        py.detach(|| sim.advance(slice));
    }
    py.check_signals()?;
    Ok(py.detach(move || sim.finish()))
}

/// Runs an ensemble to its end one slice at a time (`sim::slice_steps` of its platoon) with
/// the GIL released, looking for signals between slices.
pub fn finish_ensemble(py: Python<'_>, mut e: EnsembleRun) -> PyResult<Ensemble> {
    let slice = sim::slice_steps(e.scenario().n_vehicles);
    while !e.is_finished() {
        py.check_signals()?;
        py.detach(|| e.advance(slice)).map_err(core_error)?;
    }
    py.check_signals()?;
    py.detach(move || e.finish()).map_err(core_error)
}

/// Runs `work` (core work that has no stop hook) on a thread of its own while this thread
/// waits with the GIL released, looking for signals every [`POLL`]. On a signal its exception
/// is returned at once and the thread is left to end on its own (its result dropped): the
/// call returns within [`POLL`] of Ctrl-C, the work's remaining time (bounded by the limits
/// it was checked against) spent in the background.
pub fn detached<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let (tx, mut rx) = mpsc::channel();
    let helper = std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    loop {
        let (back, got) = py.detach(move || {
            let got = rx.recv_timeout(POLL);
            (rx, got)
        });
        rx = back;
        match got {
            Ok(r) => {
                let _ = py.detach(move || helper.join());
                py.check_signals()?;
                return Ok(r);
            }
            Err(RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(RecvTimeoutError::Disconnected) => match py.detach(move || helper.join()) {
                Err(panic) => std::panic::resume_unwind(panic),
                Ok(()) => unreachable!("the helper sends its result before it ends"),
            },
        }
    }
}
