//! A replan's start: `ξ₀ = ξ` and `ω₀ = ω` as measured, nothing more (the inputs
//! and the DCM velocity are free, unlike the plan's own start).

use crate::transcription::{ConstraintSet, RowLayout, Scalar, VariableLayout};

/// Four rows fixing the first node's DCM and frequency.
#[derive(Debug, Clone)]
pub struct MeasuredStart {
    layout: VariableLayout,
    dcm: [f64; 3],
    omega: f64,
}

impl MeasuredStart {
    /// The start at the measured `dcm` and `omega`.
    pub fn new(layout: VariableLayout, dcm: [f64; 3], omega: f64) -> Self {
        Self { layout, dcm, omega }
    }
}

impl ConstraintSet for MeasuredStart {
    fn name(&self) -> &'static str {
        "measured start"
    }
    fn rows(&self) -> usize {
        4
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::Start
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        let target = [self.dcm[0], self.dcm[1], self.dcm[2], self.omega];
        lower.copy_from_slice(&target);
        upper.copy_from_slice(&target);
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        for i in 0..3 {
            g[i] = x[l.dcm(0) + i];
        }
        g[3] = x[l.omega(0)];
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        vec![
            (0, l.dcm(0)),
            (1, l.dcm(0) + 1),
            (2, l.dcm(0) + 2),
            (3, l.omega(0)),
        ]
    }
    fn jacobian_values(&self, _x: &[f64], values: &mut [f64]) {
        values.fill(1.0);
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn hessian_values(&self, _x: &[f64], _lambda: &[f64], _values: &mut [f64]) {}
}
