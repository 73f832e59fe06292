//! The soles of two feet on the ground together kept apart (step adjustment): along `n`,
//! the axis that separates the two soles as written by the widest gap, the gap
//! `(p_b − p_a)·n − h_a(n) − h_b(−n)` is at least `min(gap_written, clearance)`. With the
//! contacts displaced by `d` (foot frame, turned by the yaw `R`), the gap is
//! `gap_written + n·R_b d_b − n·R_a d_a`: one linear row per pair, feasible at `d = 0`, free
//! along the other axis (a foot may land shorter or longer beside the other).

use crate::transcription::{ConstraintSet, RowLayout, Scalar};

/// One pair's row: `Σ c·x[var] ≥ lower`, over the displacement variables of the pair's
/// contacts that may move.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceRow {
    /// `(variable, coefficient)`.
    pub terms: Vec<(usize, f64)>,
    /// The smallest value the row may take, m.
    pub lower: f64,
}

/// The clearance rows of one replan.
#[derive(Debug, Clone)]
pub struct SoleClearance {
    rows: Vec<ClearanceRow>,
}

impl SoleClearance {
    /// The set of `rows`.
    pub fn new(rows: Vec<ClearanceRow>) -> Self {
        Self { rows }
    }
}

impl ConstraintSet for SoleClearance {
    fn name(&self) -> &'static str {
        "sole clearance"
    }
    fn rows(&self) -> usize {
        self.rows.len()
    }
    fn row_layout(&self) -> RowLayout {
        // Rows of contact pairs, not of intervals: a later replan's start afresh.
        RowLayout::Start
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for (i, r) in self.rows.iter().enumerate() {
            (lower[i], upper[i]) = (r.lower, f64::INFINITY);
        }
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        for (gi, row) in g.iter_mut().zip(&self.rows) {
            let mut v = D::from(0.0);
            for &(var, c) in &row.terms {
                v += x[var] * c;
            }
            *gi = v;
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.rows
            .iter()
            .enumerate()
            .flat_map(|(i, r)| r.terms.iter().map(move |&(var, _)| (i, var)))
            .collect()
    }
    fn jacobian_values(&self, _x: &[f64], values: &mut [f64]) {
        for (v, &(_, c)) in values
            .iter_mut()
            .zip(self.rows.iter().flat_map(|r| &r.terms))
        {
            *v = c;
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn hessian_values(&self, _x: &[f64], _lambda: &[f64], _values: &mut [f64]) {}
}
