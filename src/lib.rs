//! The `dcm-plan` command's parts: the plot. The planner, the YAML plan file, the CSV and
//! JSON outputs and how they are written are the `dcm-planner` crate's.
#![warn(missing_docs)]

pub mod plot;

/// The YAML plan loader, which lives in the library (`dcm_planner::plan_file`).
pub use dcm_planner::plan_file;

/// The README's code examples, compiled as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The footsteps page's code examples, compiled as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../docs/footsteps.md")]
pub struct FootstepsDoctests;
