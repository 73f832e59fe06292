//! The split of each displacement into its positive and negative parts, `d = d⁺ − d⁻` with
//! `d⁺, d⁻ ≥ 0` (their bounds), so that the cost can price `|d| = d⁺ + d⁻` exactly and
//! smoothly: at an optimum one of the two is zero wherever the price is positive.

use crate::transcription::{ConstraintSet, RowLayout, Scalar};

/// One displacement's split: the variables `d`, `d⁺` and `d⁻` of one axis of one contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Split {
    /// `d`.
    pub value: usize,
    /// `d⁺`.
    pub plus: usize,
    /// `d⁻`.
    pub minus: usize,
}

/// The rows `d − d⁺ + d⁻ = 0`.
#[derive(Debug, Clone)]
pub struct DisplacementSplit {
    splits: Vec<Split>,
}

impl DisplacementSplit {
    /// The rows of `splits`.
    pub fn new(splits: Vec<Split>) -> Self {
        Self { splits }
    }
}

impl ConstraintSet for DisplacementSplit {
    fn name(&self) -> &'static str {
        "displacement split"
    }
    fn rows(&self) -> usize {
        self.splits.len()
    }
    fn row_layout(&self) -> RowLayout {
        // Rows of contacts, not of intervals: a later replan's start afresh.
        RowLayout::Start
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        for (gi, s) in g.iter_mut().zip(&self.splits) {
            *gi = x[s.value] - x[s.plus] + x[s.minus];
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.splits
            .iter()
            .enumerate()
            .flat_map(|(i, s)| [(i, s.value), (i, s.plus), (i, s.minus)])
            .collect()
    }
    fn jacobian_values(&self, _x: &[f64], values: &mut [f64]) {
        for row in values.chunks_exact_mut(3) {
            row.copy_from_slice(&[1.0, -1.0, 1.0]);
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn hessian_values(&self, _x: &[f64], _lambda: &[f64], _values: &mut [f64]) {}
}
