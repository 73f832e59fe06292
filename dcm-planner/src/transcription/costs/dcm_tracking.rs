//! `Σ_{k<N} ‖ξ_k − ξ*_k‖²_Q + ‖ξ_N − ξ*_N‖²_{Q_N}`.

use super::{LinearResidual, Residual, SparseSquares, WeightedSquares};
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

/// [`dcm_tracking`] of a reference that moves with displaced contacts (spec §12):
/// `ξ*_k(d) = reference[k] + Σ_v sensitivity[v][k] · x[variables[v]]`, exactly, since the
/// reference is a spline linear in its knots and the knots are linear in the displacements.
/// `sensitivity[v][k]` is `∂ξ*_k/∂x[variables[v]]`.
pub fn displaced_dcm_tracking(
    layout: VariableLayout,
    reference: &[[f64; 3]],
    variables: &[usize],
    sensitivity: &[Vec<[f64; 3]>],
    q: [f64; 3],
    q_terminal: [f64; 3],
) -> SparseSquares {
    let n = layout.intervals;
    SparseSquares::new(
        "DCM tracking",
        (0..=n).flat_map(move |k| {
            let w = if k == n { q_terminal } else { q };
            (0..3).map(move |i| {
                let mut terms = vec![(layout.dcm(k) + i, 1.0)];
                terms.extend(
                    variables
                        .iter()
                        .zip(sensitivity)
                        .map(|(&v, s)| (v, -s[k][i])),
                );
                LinearResidual {
                    terms,
                    offset: reference[k][i],
                    weight: w[i],
                }
            })
        }),
    )
}
