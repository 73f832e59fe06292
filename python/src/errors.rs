//! The library's errors as the package's exception classes (`dcm_planner/errors.py`), with
//! the command's messages.

use planner::PlanError;
use planner::messages;
use planner::plan_file::PlanFileError;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

/// An instance of the exception class `name` of `dcm_planner.errors`, built from `args`.
fn raise<'py>(py: Python<'py>, name: &str, args: impl pyo3::call::PyCallArgs<'py>) -> PyErr {
    let made = py
        .import("dcm_planner.errors")
        .and_then(|m| m.getattr(name))
        .and_then(|class| class.call1(args));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

/// A plan file (or text, or dict) that cannot be used: `InvalidPlan` with its field and line.
pub fn invalid_plan_file(py: Python<'_>, e: &PlanFileError) -> PyErr {
    let line = e.position.map(|(line, _)| line);
    raise(py, "InvalidPlan", (e.to_string(), e.field.clone(), line))
}

/// A failed plan, replan or simulation of the plan `plan_name`, in the command's words.
pub fn plan_error(py: Python<'_>, plan_name: &str, e: &PlanError, simulation: bool) -> PyErr {
    let message = || {
        if simulation {
            messages::simulation_failure(plan_name, e)
        } else {
            messages::plan_failure(plan_name, e)
        }
    };
    match e {
        PlanError::Load(e) => invalid_plan_file(py, e),
        PlanError::Invalid(v) => raise(
            py,
            "InvalidPlan",
            (message(), Some(v.field.clone()), None::<u64>),
        ),
        PlanError::InvalidReplan(_) => raise(py, "InvalidReplan", (message(),)),
        PlanError::NotSolved { status, .. } => {
            raise(py, "NoSolution", (message(), Some(status.ipopt_name())))
        }
        PlanError::TimeLimit { .. } => raise(
            py,
            "TimeLimitExceeded",
            (
                message(),
                Some(planner::ipopt::Status::MaximumWallTimeExceeded.ipopt_name()),
            ),
        ),
        // A failed check, a solver failure and what later versions may add.
        _ => raise(py, "NoSolution", (message(), None::<&str>)),
    }
}

/// A bad argument: `ValueError` naming it.
pub fn bad_argument(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {message}"))
}

/// An output file that could not be written (nothing was: files are replaced whole).
pub fn output_error(message: String) -> PyErr {
    PyOSError::new_err(message)
}

/// Delivers `warnings` about `name` (a plan's implausible units, a trajectory's implausible
/// numbers, as the command prints them) through Python's `warnings` as `UserWarning`s, so
/// that filters, `pytest.warns` and `-W error` apply.
pub fn warn(py: Python<'_>, name: &str, warnings: &[String]) -> PyResult<()> {
    for w in warnings {
        let text =
            std::ffi::CString::new(format!("{name}: {w}").replace('\0', " ")).unwrap_or_default();
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &text,
            1,
        )?;
    }
    Ok(())
}
