//! The cost terms of eq. (7), one per file, and step adjustment's (spec §12). Each is a sum
//! of weighted squares of differences of variables, so all share [`WeightedSquares`]; the
//! tracking of a moving reference joins more variables per residual ([`SparseSquares`]).

mod dcm_rate;
mod dcm_tracking;
mod input_continuity;
mod omega_dot_effort;
mod omega_dot_rate;
mod sparse_squares;
mod step_displacement;
mod vrp_rate;
mod weighted_squares;

pub use dcm_rate::{dcm_rate, dcm_rate_from};
pub use dcm_tracking::{dcm_tracking, displaced_dcm_tracking};
pub use input_continuity::input_continuity;
pub use omega_dot_effort::omega_dot_effort;
pub use omega_dot_rate::omega_dot_rate;
pub use sparse_squares::{LinearResidual, SparseSquares};
pub use step_displacement::step_displacement;
pub use vrp_rate::vrp_rate;
pub use weighted_squares::{Residual, WeightedSquares};
