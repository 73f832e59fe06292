//! Tests that make the native solver's factorizations fail on purpose. The switch for it
//! exists only in the crate's own test build (a user's build has no way to break real
//! solves), so these tests live in the crate.

use crate::ipopt::{EvalError, LinearSolver, NlpProblem, Options, SolveError, Solver};
use crate::linear_solver::ma27::fail_next_factorizations;
use crate::{Planner, PlannerSettings, scenarios};

/// `min (x₀ − 1)² + (x₁ − 2)²` subject to `x₀ + x₁ = 1`: every iteration factorizes a KKT
/// matrix with a zero constraint diagonal.
struct Projection;

impl NlpProblem for Projection {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        (lower[0], upper[0]) = (1.0, 1.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.fill(0.0);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2))
    }
    fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        (g[0], g[1]) = (2.0 * (x[0] - 1.0), 2.0 * (x[1] - 2.0));
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] + x[1];
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&mut self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v.fill(1.0);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(
        &mut self,
        _: &[f64],
        s: f64,
        _: &[f64],
        h: &mut [f64],
    ) -> Result<(), EvalError> {
        h.fill(2.0 * s);
        Ok(())
    }
}

fn with(solver: LinearSolver) -> Options {
    Options::builder().linear_solver(solver).build().unwrap()
}

#[test]
fn a_failing_native_factorization_ends_the_solve_with_a_linear_solver_status() {
    fail_next_factorizations(usize::MAX);
    let result = Solver::new(&with(LinearSolver::Native)).solve(&mut Projection);
    fail_next_factorizations(0);
    match result {
        Err(SolveError::NotSolved { status, .. }) => {
            assert!(status.is_linear_solver_failure(), "{status}")
        }
        other => panic!("expected a failed solve, got {other:?}"),
    }
    // MUMPS is not affected, and native works again once the fault is gone.
    fail_next_factorizations(usize::MAX);
    let mumps = Solver::new(&with(LinearSolver::Mumps)).solve(&mut Projection);
    fail_next_factorizations(0);
    let native = Solver::new(&with(LinearSolver::Native)).solve(&mut Projection);
    for solution in [mumps, native] {
        let x = solution.expect("solved").x;
        assert!(
            (x[0] - 0.0).abs() < 1e-8 && (x[1] - 1.0).abs() < 1e-8,
            "{x:?}"
        );
    }
}

#[test]
fn a_failing_native_solver_falls_back_to_mumps_and_says_so() {
    let plan = scenarios::paper_stairs();
    fail_next_factorizations(usize::MAX);
    let t = Planner::default().plan(&plan);
    fail_next_factorizations(0);
    let t = t.expect("MUMPS plans it");
    assert_eq!(t.report.linear_solver, LinearSolver::Mumps);
    assert!(
        t.report
            .fallback_from
            .is_some_and(|s| s.is_linear_solver_failure()),
        "{:?}",
        t.report.fallback_from
    );
    let mumps = PlannerSettings {
        linear_solver: LinearSolver::Mumps,
        ..PlannerSettings::default()
    };
    let direct = Planner::new(mumps).plan(&plan).unwrap();
    assert_eq!(t.nodes, direct.nodes);
}
