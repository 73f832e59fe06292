//! Test problems for the Ipopt layer.
#![allow(dead_code)]

pub mod footholds;

use dcm_planner::ipopt::{EvalError, NlpProblem};

/// HS071 from the Ipopt documentation.
pub struct Hs071;

impl NlpProblem for Hs071 {
    fn num_variables(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.fill(1.0);
        u.fill(5.0);
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&[25.0, 40.0]);
        u.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 5.0, 5.0, 1.0]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
    fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        g[1] = x[0] * x[3];
        g[2] = x[0] * x[3] + 1.0;
        g[3] = x[0] * (x[0] + x[1] + x[2]);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|r| (0..4).map(move |c| (r, c))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v[0] = x[1] * x[2] * x[3];
        v[1] = x[0] * x[2] * x[3];
        v[2] = x[0] * x[1] * x[3];
        v[3] = x[0] * x[1] * x[2];
        for i in 0..4 {
            v[4 + i] = 2.0 * x[i];
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..4).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        s: f64,
        l: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v[0] = s * 2.0 * x[3] + l[1] * 2.0;
        v[1] = s * x[3] + l[0] * x[2] * x[3];
        v[2] = l[1] * 2.0;
        v[3] = s * x[3] + l[0] * x[1] * x[3];
        v[4] = l[0] * x[0] * x[3];
        v[5] = l[1] * 2.0;
        v[6] = s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
        v[7] = s * x[0] + l[0] * x[0] * x[2];
        v[8] = s * x[0] + l[0] * x[0] * x[1];
        v[9] = l[1] * 2.0;
        Ok(())
    }
}

/// Rosenbrock's function `(a − x)² + 100 (y − x²)²`, minimum at `(a, a²)`, unconstrained.
pub struct Rosenbrock {
    pub a: f64,
}

impl NlpProblem for Rosenbrock {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.fill(f64::NEG_INFINITY);
        u.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, _: &mut [f64], _: &mut [f64]) {}
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[-1.2, 1.0]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((self.a - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
    }
    fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = -2.0 * (self.a - x[0]) - 400.0 * x[0] * (x[1] - x[0] * x[0]);
        g[1] = 200.0 * (x[1] - x[0] * x[0]);
        Ok(())
    }
    fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 0), (1, 1)]
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        s: f64,
        _: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v[0] = s * (2.0 - 400.0 * x[1] + 1200.0 * x[0] * x[0]);
        v[1] = s * (-400.0 * x[0]);
        v[2] = s * 200.0;
        Ok(())
    }
}

/// `min x² + y²` subject to `x² + y² ≤ 1` and `x + y ≥ 3`: no feasible point.
pub struct Infeasible;

impl NlpProblem for Infeasible {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.fill(-10.0);
        u.fill(10.0);
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&[f64::NEG_INFINITY, 3.0]);
        u.copy_from_slice(&[1.0, f64::INFINITY]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.5, 0.5]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] * x[0] + x[1] * x[1])
    }
    fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = 2.0 * x[0];
        g[1] = 2.0 * x[1];
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] * x[0] + x[1] * x[1];
        g[1] = x[0] + x[1];
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1), (1, 0), (1, 1)]
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v.copy_from_slice(&[2.0 * x[0], 2.0 * x[1], 1.0, 1.0]);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(
        &mut self,
        _: &[f64],
        s: f64,
        l: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v[0] = 2.0 * s + 2.0 * l[0];
        v[1] = 2.0 * s + 2.0 * l[0];
        Ok(())
    }
}

/// A fault injected into an otherwise correct problem.
pub enum Fault {
    /// The objective panics on its n-th call (1-based).
    PanicOnObjectiveCall(usize),
    /// The objective returns this evaluation error everywhere.
    ObjectiveFails(&'static str),
    /// The Hessian structure names an entry above the diagonal.
    UpperTriangleHessian,
    /// Every Hessian evaluation takes this long (a slow problem, for deadlines).
    SlowHessian(std::time::Duration),
}

/// `inner` with one [`Fault`]; everything else is delegated.
pub struct Faulty<P> {
    pub inner: P,
    pub fault: Fault,
    pub objective_calls: usize,
}

impl<P> Faulty<P> {
    pub fn new(inner: P, fault: Fault) -> Self {
        Self {
            inner,
            fault,
            objective_calls: 0,
        }
    }
}

impl<P: NlpProblem> NlpProblem for Faulty<P> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.inner.variable_bounds(l, u)
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.inner.constraint_bounds(l, u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.inner.initial_point(x)
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.objective_calls += 1;
        match self.fault {
            Fault::PanicOnObjectiveCall(n) if n == self.objective_calls => {
                panic!("objective exploded on call {n}")
            }
            Fault::ObjectiveFails(message) => Err(EvalError(message.into())),
            _ => self.inner.objective(x),
        }
    }
    fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.inner.objective_gradient(x, g)
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.inner.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        self.inner.jacobian_values(x, v)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        match self.fault {
            Fault::UpperTriangleHessian => vec![(0, 1)],
            _ => self.inner.hessian_structure(),
        }
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        s: f64,
        l: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        if let Fault::SlowHessian(wait) = self.fault {
            std::thread::sleep(wait);
        }
        self.inner.hessian_values(x, s, l, v)
    }
}
