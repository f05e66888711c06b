//! `platoon_lab._native`: the Python binding of the Platoon Lab engine. Conversions only —
//! every run, score, limit and message comes from the `platoon-lab` crate; this layer turns
//! Python values into its request types, releases the GIL while it works, and returns numpy
//! arrays and plain Python values. Errors raise `ValueError` with the core's message
//! (`MemoryError` where a run's memory could not be allocated); Ctrl-C raises
//! `KeyboardInterrupt` during every long call (`interrupt`).

mod batch;
mod compare;
mod convert;
mod field;
mod growth;
mod interrupt;
mod ngsim;
mod runs;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // NumPy's C API, imported now: imported at the first array instead, a pending Ctrl-C
    // would fail the import inside it, which the numpy crate turns into a panic.
    m.py().import("numpy")?;
    numpy::PyArray1::<f64>::zeros(m.py(), [0], false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(runs::models, m)?)?;
    m.add_function(wrap_pyfunction!(runs::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::std_curve, m)?)?;
    m.add_function(wrap_pyfunction!(runs::score, m)?)?;
    m.add_function(wrap_pyfunction!(runs::paper_experiments, m)?)?;
    m.add_function(wrap_pyfunction!(ngsim::load_ngsim, m)?)?;
    m.add_function(wrap_pyfunction!(ngsim::platoons, m)?)?;
    m.add_function(wrap_pyfunction!(ngsim::load_platoon_csv, m)?)?;
    m.add_function(wrap_pyfunction!(ngsim::load_platoon_record, m)?)?;
    m.add_function(wrap_pyfunction!(batch::run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(batch::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(batch::limits, m)?)?;
    m.add_function(wrap_pyfunction!(batch::set_limits, m)?)?;
    m.add_function(wrap_pyfunction!(growth::transfer, m)?)?;
    m.add_function(wrap_pyfunction!(growth::occupancy, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(field::field, m)?)?;
    Ok(())
}
