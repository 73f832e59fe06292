//! `ω_k² − u_k ≥ ε` at every `k = 0..N−1`, so eqs. (3)–(5) stay defined (`ω_k ≥ ε` is a
//! variable bound).

use crate::transcription::{ConstraintSet, RowLayout, Scalar, VariableLayout};

/// The lower bound on `ω² − ω̇`, one row per node with inputs.
#[derive(Debug, Clone)]
pub struct PendulumFrequency {
    layout: VariableLayout,
    minimum: f64,
}

impl PendulumFrequency {
    /// `ω_k² − u_k ≥ minimum`.
    pub fn new(layout: VariableLayout, minimum: f64) -> Self {
        Self { layout, minimum }
    }
}

impl ConstraintSet for PendulumFrequency {
    fn name(&self) -> &'static str {
        "pendulum frequency"
    }
    fn rows(&self) -> usize {
        self.layout.intervals
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::Intervals(vec![1; self.layout.intervals])
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(self.minimum);
        upper.fill(f64::INFINITY);
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        for (k, gk) in g.iter_mut().enumerate() {
            let w = x[l.omega(k)];
            *gk = w * w - x[l.omega_dot(k)];
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        (0..l.intervals)
            .flat_map(|k| [(k, l.omega(k)), (k, l.omega_dot(k))])
            .collect()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        for k in 0..l.intervals {
            v[2 * k] = 2.0 * x[l.omega(k)];
            v[2 * k + 1] = -1.0;
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        (0..l.intervals).map(|k| (l.omega(k), l.omega(k))).collect()
    }
    fn hessian_values(&self, _x: &[f64], lambda: &[f64], v: &mut [f64]) {
        for (vk, lam) in v.iter_mut().zip(lambda) {
            *vk = 2.0 * lam;
        }
    }
}
