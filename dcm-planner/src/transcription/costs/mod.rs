//! The cost terms of eq. (7), one per file, and step adjustment's. Each of eq. (7)'s is a
//! sum of weighted squares of differences of variables, so all share [`WeightedSquares`];
//! step adjustment's prices the displacements ([`StepDisplacement`]).

mod dcm_rate;
mod dcm_tracking;
mod input_continuity;
mod omega_dot_effort;
mod omega_dot_rate;
mod step_displacement;
mod vrp_rate;
mod weighted_squares;

pub use dcm_rate::{dcm_rate, dcm_rate_from};
pub use dcm_tracking::dcm_tracking;
pub use input_continuity::input_continuity;
pub use omega_dot_effort::omega_dot_effort;
pub use omega_dot_rate::omega_dot_rate;
pub use step_displacement::{StepDisplacement, step_displacement};
pub use vrp_rate::vrp_rate;
pub use weighted_squares::{Residual, WeightedSquares};
