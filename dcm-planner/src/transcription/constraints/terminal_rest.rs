//! The end at rest: `ω_N = ω_init`, `u_{N−1} = 0`, `ξ_N = r_{N−1}`.

use crate::transcription::{ConstraintSet, RowLayout, Scalar, VariableLayout};

/// Five linear rows bringing the walk to rest.
#[derive(Debug, Clone)]
pub struct TerminalRest {
    layout: VariableLayout,
    omega: f64,
}

impl TerminalRest {
    /// Rest at the end of `layout`'s horizon with frequency `omega`.
    pub fn new(layout: VariableLayout, omega: f64) -> Self {
        Self { layout, omega }
    }
}

impl ConstraintSet for TerminalRest {
    fn name(&self) -> &'static str {
        "terminal rest"
    }
    fn rows(&self) -> usize {
        5
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::End
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        let target = [self.omega, 0.0, 0.0, 0.0, 0.0];
        lower.copy_from_slice(&target);
        upper.copy_from_slice(&target);
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        let n = l.intervals;
        g[0] = x[l.omega(n)];
        g[1] = x[l.omega_dot(n - 1)];
        for i in 0..3 {
            g[2 + i] = x[l.dcm(n) + i] - x[l.vrp(n - 1) + i];
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        let n = l.intervals;
        let mut s = vec![(0, l.omega(n)), (1, l.omega_dot(n - 1))];
        for i in 0..3 {
            s.extend([(2 + i, l.dcm(n) + i), (2 + i, l.vrp(n - 1) + i)]);
        }
        s
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[1.0, 1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0]);
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn hessian_values(&self, _x: &[f64], _lambda: &[f64], _v: &mut [f64]) {}
}
