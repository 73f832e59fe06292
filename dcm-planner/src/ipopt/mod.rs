//! A safe, generic layer over Ipopt's C interface. It knows nothing of walking.
//!
//! The C interface is our own `application.cpp`, with the contracts of Ipopt 3.11's
//! `IpStdCInterface` and one change: the registry of Ipopt's option definitions is shared by
//! a thread's problems (each problem still has its own application, options and journals).
//! A solve drops it at its end, unless a pattern memory is installed around it (a replanner
//! solving again and again on its thread: its next solve then saves the ~0.17 ms of remaking
//! it), so a thread that once planned keeps nothing.
//!
//! - [`NlpProblem`]: what a problem supplies (sizes, bounds, start, values and sparse
//!   first and second derivatives).
//! - [`Options`]: typed, validated solver settings with quiet defaults.
//! - [`Solver`]: one solve, optionally warm-started and observed per iteration.
//!
//! # Concurrency
//! Ipopt 3.11 with the sequential MUMPS that Debian ships keeps global state in MUMPS and is
//! not thread-safe. A solve with [`LinearSolver::Mumps`] therefore holds one process-wide
//! lock from the creation of the Ipopt problem to its release, so such solves take turns.
//! With [`LinearSolver::Native`] (the default) Ipopt calls our own solver, whose state lives
//! entirely in the arrays each Ipopt instance owns: those solves hold no lock and run in
//! parallel. A solve started from inside a callback of another is refused
//! ([`SolveError::Reentrant`]).
//!
//! # Panics and errors in callbacks
//! A panic in a problem callback is caught at the C boundary; the solve is stopped and the
//! panic comes back as [`SolveError::CallbackPanicked`]. Nothing unwinds into C.

pub(crate) mod application;
mod options;
mod problem;
mod solver;
mod status;

pub(crate) use application::NativeEntryPoints;
pub use options::{LinearSolver, MuStrategy, OptionError, OptionValue, Options, OptionsBuilder};
pub use problem::{EvalError, NlpProblem};
pub use solver::{IterationStats, Solution, SolveError, Solver, WarmStart};
pub use status::Status;

/// The version of the Ipopt library this crate was built against.
pub fn ipopt_version() -> &'static str {
    ipopt_sys::IPOPT_VERSION
}
