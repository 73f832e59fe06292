//! A replan's joining terms: `‖r₀ − r_before‖²_{P_r} + P_ω (u₀ − u_before)²`, the
//! rate terms between the first node and the inputs in force before the replan, so that the
//! VRP does not jump at a replan and a replan from the planned state reproduces the plan.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// The joining terms to `vrp_before` and `omega_dot_before` with the rate weights.
pub fn input_continuity(
    layout: VariableLayout,
    vrp_before: [f64; 3],
    omega_dot_before: f64,
    vrp_rate: [f64; 3],
    omega_dot_rate: f64,
) -> WeightedSquares {
    let vrp = (0..3).map(move |i| Residual {
        plus: layout.vrp(0) + i,
        minus: None,
        offset: vrp_before[i],
        weight: vrp_rate[i],
    });
    let omega_dot = std::iter::once(Residual {
        plus: layout.omega_dot(0),
        minus: None,
        offset: omega_dot_before,
        weight: omega_dot_rate,
    });
    WeightedSquares::new("input continuity", vrp.chain(omega_dot))
}
