//! `Σ_{k<N} ‖ξ_k − ξ*_k‖²_Q + ‖ξ_N − ξ*_N‖²_{Q_N}`.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// DCM tracking of `reference[k]` (`k = 0..=N`) with weights `q` and terminal `q_terminal`.
pub fn dcm_tracking(
    layout: VariableLayout,
    reference: &[[f64; 3]],
    q: [f64; 3],
    q_terminal: [f64; 3],
) -> WeightedSquares {
    let n = layout.intervals;
    WeightedSquares::new(
        "DCM tracking",
        (0..=n).flat_map(move |k| {
            let w = if k == n { q_terminal } else { q };
            (0..3).map(move |i| Residual {
                plus: layout.dcm(k) + i,
                minus: None,
                offset: reference[k][i],
                weight: w[i],
            })
        }),
    )
}
