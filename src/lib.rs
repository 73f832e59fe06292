//! The `dcm-plan` command's parts: the YAML plan file, the CSV and JSON outputs, the plot.
//! The planner itself is the `dcm-planner` crate.
#![warn(missing_docs)]

pub mod files;
pub mod output;
pub mod plan_file;
pub mod plot;

/// The README's code examples, compiled as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
