//! The `dcm-plan` command's parts: the YAML plan file, the CSV and JSON outputs, the plot.
//! The planner itself is the `dcm-planner` crate.
#![warn(missing_docs)]

pub mod files;
pub mod messages;
pub mod output;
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
