//! `Σ_{k<N} R u_k²`.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// ω̇ effort with weight `r`.
pub fn omega_dot_effort(layout: VariableLayout, r: f64) -> WeightedSquares {
    WeightedSquares::new(
        "omega_dot effort",
        (0..layout.intervals).map(|k| Residual {
            plus: layout.omega_dot(k),
            minus: None,
            offset: 0.0,
            weight: r,
        }),
    )
}
