//! Non-linear DCM trajectory optimisation with a variable centre-of-mass height.
//!
//! This crate implements the planner of *Non-Linear DCM Trajectory Optimization with Variable
//! Center of Mass Height* (iCub, IIT): given footsteps and their timing, it plans the
//! divergent component of motion `ξ`, the pendulum frequency `ω`, the virtual repellent point
//! and from them the eCMP and the CoM, by solving the multiple-shooting NLP of the paper's
//! Sec. III with Ipopt and exact, hand-coded sparse derivatives.
//!
//! - [`plan`]: the footstep plan in memory and its validation; `plan_file` (feature `yaml`,
//!   on by default) reads it from YAML with located errors.
//! - [`footsteps`]: footstep plans from a walking command (a target pose, stairs).
//! - [`geometry`]: convex hulls and support regions.
//! - [`mod@reference`]: the DCM reference `ξ*`.
//! - [`ipopt`]: the safe, generic Ipopt layer.
//! - `linear_solver` (internal): our sparse `LDLᵀ`, installed under each Ipopt problem
//!   it solves (Ipopt's process-wide MA27 slot is left alone).
//! - [`Planner`]: all of it together; [`verify`](verify::verify) re-checks a solution.
//! - [`Replanner`]: the plan held, replanned from measured states;
//!   [`simulation`]: the planner in a control loop on a simulated robot.
//! - [`export`], [`output`], [`messages`]: the CSV and JSON outputs, how output files are
//!   written and the words for a failure, as the command, the C API and Python share them.
//!
//! ```
//! use dcm_planner::{Planner, plan_file};
//! let plan = plan_file::parse(
//!     "com_height: 0.53
//! sampling_time: 0.1
//! foot: {length: 0.2, width: 0.08}
//! contacts:
//!   left:
//!     - {position: [0.0, 0.07, 0.0], activation: 0.0, deactivation: 1.6}
//!   right:
//!     - {position: [0.0, -0.07, 0.0], activation: 0.0, deactivation: 0.6}
//!     - {position: [0.2, -0.07, 0.05], activation: 1.0, deactivation: 1.6}
//! ",
//!     "walk.yaml",
//!     20_001,
//! )?;
//! let trajectory = Planner::default().plan(&plan)?;
//! let state = trajectory.sample(0.8); // in single support on the left foot
//! println!("DCM {:?}, eCMP {:?}, ω {}", state.dcm, state.ecmp, state.omega);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod export;
pub mod footsteps;
pub mod geometry;
pub mod ipopt;
mod linear_solver;
pub mod messages;
pub mod output;
pub mod plan;
#[cfg(feature = "yaml")]
pub mod plan_file;
mod planner;
pub mod reference;
mod replan_info;
mod replan_request;
mod replanner;
// Ready-made plans for the tests, examples and benchmarks of this workspace (its two crates'
// integration tests need them): not part of the API.
#[doc(hidden)]
pub mod scenarios;
pub mod simulation;
mod step_adjustment;
pub mod swing;
pub mod time_limit;
mod trajectory;
// The NLP's internals, public only for the proofs of their derivatives against dual numbers
// (an integration test) and the NLP export example: not part of the API.
#[doc(hidden)]
pub mod transcription;
pub mod verify;

#[doc(hidden)]
pub use planner::{FREQUENCY_MINIMUM, Transcription};
pub use planner::{InitialGuess, PlanError, Planner, PlannerSettings};
pub use replan_info::{ReplanInfo, ReplanOutcome};
pub use replan_request::{Measurement, ReplanError};
pub use replanner::{Foothold, Replan, Replanner};
pub use swing::{FootState, SwingFeet};
pub use trajectory::{Plausibility, SolveReport, Trajectory, TrajectoryNode, integrate_com};
#[cfg(test)]
mod fault_injection_tests;
