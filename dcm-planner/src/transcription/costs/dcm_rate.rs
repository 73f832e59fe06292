//! `Σ_{k<N} ‖ξ_{k+1} − ξ_k‖²_{P_ξ}`.

use super::{Residual, WeightedSquares};
use crate::transcription::VariableLayout;

/// DCM smoothing with weights `p`.
pub fn dcm_rate(layout: VariableLayout, p: [f64; 3]) -> WeightedSquares {
    dcm_rate_from(layout, p, None)
}

/// [`dcm_rate`] whose first term joins `ξ₁` to `anchor`, the DCM at the start of the first
/// interval, instead of to `ξ₀`: for a replan between nodes, whose node 0 lies
/// inside an interval, the term stays the plan's `‖ξ_{k+1} − ξ_k‖²` (as the rate terms of
/// the inputs join those in force), so a replan from the planned state reproduces the plan.
pub fn dcm_rate_from(
    layout: VariableLayout,
    p: [f64; 3],
    anchor: Option<[f64; 3]>,
) -> WeightedSquares {
    WeightedSquares::new(
        "DCM rate",
        (0..layout.intervals).flat_map(move |k| {
            (0..3).map(move |i| match anchor {
                Some(c) if k == 0 => Residual {
                    plus: layout.dcm(1) + i,
                    minus: None,
                    offset: c[i],
                    weight: p[i],
                },
                _ => Residual {
                    plus: layout.dcm(k + 1) + i,
                    minus: Some(layout.dcm(k) + i),
                    offset: 0.0,
                    weight: p[i],
                },
            })
        }),
    )
}
