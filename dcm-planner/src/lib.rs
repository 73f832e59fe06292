//! Non-linear DCM trajectory optimisation with a variable centre-of-mass height.
#![warn(missing_docs)]

pub mod ipopt;
