//! `Σ_{k<N−1} P_ω (u_{k+1} − u_k)²`.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// ω̇ smoothing with weight `p`.
pub fn omega_dot_rate(layout: VariableLayout, p: f64) -> WeightedSquares {
    WeightedSquares::new(
        "omega_dot rate",
        (0..layout.intervals.saturating_sub(1)).map(move |k| Residual {
            plus: layout.omega_dot(k + 1),
            minus: Some(layout.omega_dot(k)),
            offset: 0.0,
            weight: p,
        }),
    )
}
