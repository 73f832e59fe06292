//! `dcm_planner._native`: the DCM planner's Python bindings, the extension module
//! inside the `dcm_planner` package (`python/dcm_planner/`).
//!
//! Thin: it converts types and errors and calls the `dcm-planner` library (and the command's
//! writers, so that Python writes and says what `dcm-plan` does); no planning logic of its
//! own. Every solve and simulation runs without the GIL; a panic becomes a Python exception
//! (pyo3's `PanicException`), never an abort.

use pyo3::prelude::*;

mod convert;
mod errors;
mod footsteps;
mod pickle;
mod plan;
mod planner;
mod replanner;
mod simulation;
mod trajectory;

pub(crate) fn integrator_name(i: ::planner::plan::Integrator) -> &'static str {
    i.name()
}

/// Ipopt's status `s` as a `dcm_planner.Status` member (a name it does not know stays a
/// string).
pub(crate) fn status(py: Python<'_>, s: ::planner::ipopt::Status) -> PyResult<Py<PyAny>> {
    let of = py.import("dcm_planner.status")?.getattr("status_of")?;
    Ok(of.call1((s.ipopt_name(),))?.unbind())
}

/// The version of Ipopt the package runs on.
#[pyfunction]
fn ipopt_version() -> &'static str {
    ::planner::ipopt::ipopt_version()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<plan::Plan>()?;
    m.add_class::<planner::Planner>()?;
    m.add_class::<trajectory::Trajectory>()?;
    m.add_class::<replanner::Replanner>()?;
    m.add_class::<replanner::ReplanInfo>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_function(wrap_pyfunction!(simulation::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(footsteps::footsteps, m)?)?;
    m.add_function(wrap_pyfunction!(ipopt_version, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
