//! The rules a replan's step timing keeps, all linear in the timing variables `τ` (and the
//! displacements `d`):
//! - **phases**: the duration of every phase the shifts change stays at least one sampling
//!   time (or what it was, if shorter), and the time left to the phase in progress's end at
//!   least a quarter of one (or the landing lock): the order of events is kept;
//! - **speed**: a contact landing `Δ + τ` after the replan moves at most `max_speed·(Δ + τ)`
//!   per axis of its foot frame from where the plan in force puts it,
//!   `max_speed·τ ∓ d ≥ ∓d₀ − max_speed·Δ`.

use crate::transcription::{ConstraintSet, RowLayout, Scalar};

/// One row: `Σ c·x[var] ≥ lower` over timing and displacement variables.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingRow {
    /// `(variable, coefficient)`.
    pub terms: Vec<(usize, f64)>,
    /// The smallest value the row may take (s, or m for a speed row).
    pub lower: f64,
}

/// The timing rows of one replan.
#[derive(Debug, Clone)]
pub struct StepTiming {
    rows: Vec<TimingRow>,
}

impl StepTiming {
    /// The set of `rows`.
    pub fn new(rows: Vec<TimingRow>) -> Self {
        Self { rows }
    }
}

impl ConstraintSet for StepTiming {
    fn name(&self) -> &'static str {
        "step timing"
    }
    fn rows(&self) -> usize {
        self.rows.len()
    }
    fn row_layout(&self) -> RowLayout {
        // Rows of phases and contacts, not of intervals: a later replan's start afresh.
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
