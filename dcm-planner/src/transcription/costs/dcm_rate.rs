//! `Σ_{k<N} ‖ξ_{k+1} − ξ_k‖²_{P_ξ}`.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// DCM smoothing with weights `p`.
pub fn dcm_rate(layout: VariableLayout, p: [f64; 3]) -> WeightedSquares {
    WeightedSquares::new(
        "DCM rate",
        (0..layout.intervals).flat_map(move |k| {
            (0..3).map(move |i| Residual {
                plus: layout.dcm(k + 1) + i,
                minus: Some(layout.dcm(k) + i),
                offset: 0.0,
                weight: p[i],
            })
        }),
    )
}
