//! Platoon runs: the paper's scenario (Section 5), leader perturbations, the integrator loop,
//! the recorder (online std over the window, decimated trajectories, collisions), ensembles,
//! and the paper's experiments (`paper`).
//!
//! K seeds are run one way: each seed a [`Simulation`] kept in a [`SeedCurves`] (`ensemble`),
//! driven seed after seed in slices by [`EnsembleRun`] (CLI, Python, the page's panels) or in
//! parallel over (parameter set, seed) by [`std_curves`] (`batch`: the calibration's
//! objectives, maps and re-checks, Python's `run_batch`). Every run can be advanced in
//! slices of about [`SLICE_UPDATES`] vehicle-updates, so that a caller can stop it between
//! them ([`Simulation::finish_until`], [`std_curves_until`], [`StopFlag`]).

pub mod batch;
mod cost;
pub mod csv;
pub mod ensemble;
pub mod isa;
pub mod ngsim_sample;
pub mod paper;
pub mod request;
pub mod run;
pub mod scenario;
pub mod table1;
pub mod window;

pub use batch::{std_curves, std_curves_until, StdBatch, StopFlag, Threads};
pub use csv::{trajectories_csv, write_trajectories_csv};
pub use ensemble::{
    checked_seeds, mean_and_sd, run_ensemble, seeds, Ensemble, EnsembleRun, SeedCurves,
};
pub use isa::{Instructions, INSTRUCTIONS_ENV};
pub use ngsim_sample::{ngsim_sample, NgsimSample};
pub use request::{json_seed, seed_count, EnsembleRequest, MAX_JSON_SEED};
pub use run::{
    run, slice_steps, Collision, NonFinite, RunResult, Simulation, Trace, Trajectories,
    SLICE_UPDATES,
};
pub use scenario::{Perturbation, Scenario, Start};
pub use table1::{ranking_note, table1_csv, Table1Line};
pub use window::record_window;

/// The benchmark workload: the paper's 95-car, 1500 s scenario with the std recorder on and no
/// trajectories. The CLI's `bench` and the page's benchmark time runs of it.
pub fn bench_scenario() -> Scenario {
    Scenario {
        trajectory_interval: 0.0,
        ..Scenario::default()
    }
}
