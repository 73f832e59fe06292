//! `Σ_{k<N−1} ‖r_{k+1} − r_k‖²_{P_r}`.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// VRP smoothing with weights `p`.
pub fn vrp_rate(layout: VariableLayout, p: [f64; 3]) -> WeightedSquares {
    WeightedSquares::new(
        "VRP rate",
        (0..layout.intervals.saturating_sub(1)).flat_map(move |k| {
            (0..3).map(move |i| Residual {
                plus: layout.vrp(k + 1) + i,
                minus: Some(layout.vrp(k) + i),
                offset: 0.0,
                weight: p[i],
            })
        }),
    )
}
