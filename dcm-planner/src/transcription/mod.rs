//! The multiple-shooting transcription of the DCM optimal-control problem, as a
//! composition of small sets in the style of ifopt: each constraint set and cost term owns
//! its rows, its sparsity and its derivative entries, and [`DcmNlp`] assembles them for the
//! Ipopt layer. A new constraint is one new file in `constraints/`.
//!
//! Every set's values are written once, generically over dual numbers ([`Scalar`]); the
//! hand-coded first and second derivatives are checked against them in the tests.

pub mod constraints;
pub mod costs;
mod layout;
mod lower_triangle;
mod model;
mod nlp;

pub use layout::VariableLayout;
pub use model::{DcmGain, Propagation, StepRate};
pub use nlp::{DcmNlp, NlpConstraint, NlpCost};

use num_dual::DualNum;

/// A number the sets' models are evaluated with: `f64` for the solve, dual numbers in the
/// derivative proofs.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// How a constraint set's rows belong to the horizon, so that a warm start can follow them
/// when the horizon's start moves forward (a replan).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RowLayout {
    /// Rows tied to the horizon's first node: a later horizon's have no counterpart.
    Start,
    /// Rows tied to its last node: the same in every horizon.
    End,
    /// Interval-major rows, `counts[k]` of them for interval `k`.
    Intervals(Vec<usize>),
}

impl RowLayout {
    /// Interval-major rows of `intervals` intervals, given each row's interval in order.
    pub fn of_rows(intervals: usize, row_intervals: impl IntoIterator<Item = usize>) -> Self {
        let mut counts = vec![0; intervals];
        for k in row_intervals {
            counts[k] += 1;
        }
        Self::Intervals(counts)
    }
}

/// A block of constraint rows `lower ≤ g(x) ≤ upper`. `Send + Sync`, so that a replanner
/// holding its NLP can be shared between threads (the Python package's objects are).
pub trait ConstraintSet: Send + Sync {
    /// A short name for diagnostics.
    fn name(&self) -> &'static str;
    /// Number of rows.
    fn rows(&self) -> usize;
    /// How the rows belong to the horizon.
    fn row_layout(&self) -> RowLayout;
    /// The rows' bounds.
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// The rows' values, generic over the number type (the model itself).
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D])
    where
        Self: Sized;
    /// The rows' values (`model` at `f64`).
    fn values(&self, x: &[f64], g: &mut [f64]);
    /// Jacobian entries `(local row, variable)`.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// Jacobian values in the order of the structure.
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]);
    /// Entries `(i, j)`, `i ≥ j`, of `Σ λ_r ∇² g_r`.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;
    /// Values of `Σ λ_r ∇² g_r` in the order of the structure.
    fn hessian_values(&self, x: &[f64], lambda: &[f64], values: &mut [f64]);
}

/// A term of the objective (`Send + Sync` as [`ConstraintSet`]).
pub trait CostTerm: Send + Sync {
    /// A short name for diagnostics.
    fn name(&self) -> &'static str;
    /// The term's value, generic over the number type (the model itself).
    fn model<D: Scalar>(&self, x: &[D]) -> D
    where
        Self: Sized;
    /// The term's value (`model` at `f64`).
    fn value(&self, x: &[f64]) -> f64;
    /// Adds the term's gradient to `gradient`.
    fn add_gradient(&self, x: &[f64], gradient: &mut [f64]);
    /// Entries `(i, j)`, `i ≥ j`, of the term's Hessian.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;
    /// `factor ·` the Hessian's values in the order of the structure.
    fn hessian_values(&self, x: &[f64], factor: f64, values: &mut [f64]);
}
