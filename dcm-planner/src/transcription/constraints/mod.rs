//! The constraint sets, one per file.

mod contact_support;
mod displaced_support;
mod displacement_split;
mod dynamics_defect;
mod initial_conditions;
mod linear_rows;
mod measured_start;
mod pendulum_frequency;
mod sole_clearance;
mod step_timing;
mod terminal_rest;

pub use contact_support::ContactSupport;
pub use displaced_support::{DisplacedInterval, DisplacedSupport, SupportSole};
pub use displacement_split::{DisplacementSplit, Split};
pub use dynamics_defect::DynamicsDefect;
pub use initial_conditions::InitialConditions;
pub use linear_rows::{LinearRow, LinearRows, LinearRowsKind};
pub use measured_start::MeasuredStart;
pub use pendulum_frequency::PendulumFrequency;
pub use sole_clearance::{Clearance, ClearanceRow, SoleClearance};
pub use step_timing::{StepTiming, Timing, TimingRow};
pub use terminal_rest::TerminalRest;
