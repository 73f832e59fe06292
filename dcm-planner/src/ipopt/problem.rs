//! The problem description the solver asks for.

/// A callback could not evaluate at the given point (for example a value is not finite).
///
/// Ipopt treats it as an evaluation failure: in a line search it shortens the step, at the
/// starting point it ends the solve.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("evaluation failed: {0}")]
pub struct EvalError(pub String);

/// A smooth non-linear program
///
/// ```text
/// min f(x)  subject to  x_L ≤ x ≤ x_U,  g_L ≤ g(x) ≤ g_U
/// ```
///
/// with sparse first derivatives of `g` and the sparse Hessian of the Lagrangian
/// `σ ∇²f(x) + Σ λ_i ∇²g_i(x)`, lower triangle only.
///
/// Every buffer handed to a method has exactly the length its name implies (`n`, `m`, or
/// the number of structure entries); the solver checks this before calling. Infinite bounds
/// are written as `f64::INFINITY` / `f64::NEG_INFINITY`.
pub trait NlpProblem {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;
    /// Number of constraints `m`.
    fn num_constraints(&self) -> usize;
    /// Fills the variable bounds (length `n` each).
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Fills the constraint bounds (length `m` each); equal bounds make an equality.
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Fills the starting point (length `n`), used unless the solve is warm-started.
    fn initial_point(&self, x: &mut [f64]);
    /// The objective `f(x)`.
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError>;
    /// The gradient `∇f(x)` (length `n`).
    fn objective_gradient(&mut self, x: &[f64], gradient: &mut [f64]) -> Result<(), EvalError>;
    /// The constraint values `g(x)` (length `m`).
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError>;
    /// The Jacobian's non-zero positions `(row, column)`; asked once per solve.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// The Jacobian's values, in the order of [`NlpProblem::jacobian_structure`].
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError>;
    /// The Lagrangian Hessian's lower-triangle positions `(row, column)` with
    /// `row ≥ column`; asked once per solve.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;
    /// The values of `σ ∇²f(x) + Σ λ_i ∇²g_i(x)` in the order of
    /// [`NlpProblem::hessian_structure`].
    fn hessian_values(
        &mut self,
        x: &[f64],
        objective_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError>;
}
