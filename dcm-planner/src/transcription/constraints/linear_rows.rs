//! Rows linear in the variables, each bounded below: `Σ c·x[var] ≥ lower`. The step-adjustment
//! sets that are such rows ([`SoleClearance`](super::SoleClearance),
//! [`StepTiming`](super::StepTiming)) are this set under their own names.

use std::marker::PhantomData;

use crate::transcription::{ConstraintSet, RowLayout, Scalar};

/// One row: `Σ c·x[var] ≥ lower`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearRow {
    /// `(variable, coefficient)`.
    pub terms: Vec<(usize, f64)>,
    /// The smallest value the row may take.
    pub lower: f64,
}

/// What a set of linear rows stands for: its name in diagnostics.
pub trait LinearRowsKind: Send + Sync {
    /// The set's name.
    const NAME: &'static str;
}

/// A set of linear rows bounded below, tied to the replan's start (rows of contacts or
/// phases, not of intervals: a later replan's start afresh).
#[derive(Debug, Clone)]
pub struct LinearRows<K> {
    rows: Vec<LinearRow>,
    kind: PhantomData<K>,
}

impl<K: LinearRowsKind> LinearRows<K> {
    /// The set of `rows`.
    pub fn new(rows: Vec<LinearRow>) -> Self {
        Self {
            rows,
            kind: PhantomData,
        }
    }
}

impl<K: LinearRowsKind> ConstraintSet for LinearRows<K> {
    fn name(&self) -> &'static str {
        K::NAME
    }
    fn rows(&self) -> usize {
        self.rows.len()
    }
    fn row_layout(&self) -> RowLayout {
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
