//! The price of moving a contact from where the plan put it (step adjustment):
//! `penalty·Σ (d⁺ + d⁻) + quadratic·Σ d²` over the split displacements
//! ([`crate::transcription::constraints::DisplacementSplit`]).
//!
//! The first part is an exact penalty on `|d|`: its slope at `d = 0` is `penalty`, so a
//! displacement stays at zero until moving lowers the rest of the cost by more than that
//! per metre (a quadratic alone has no slope at zero: the multiplier `μ` of a support row
//! that the eCMP rides in single support would always move the foot by about
//! `μ/(2·quadratic)`). The second keeps the optimum unique once a contact moves.

use crate::transcription::constraints::Split;
use crate::transcription::{CostTerm, Scalar};

/// The displacement cost of `splits`.
#[derive(Debug, Clone)]
pub struct StepDisplacement {
    splits: Vec<Split>,
    penalty: f64,
    quadratic: f64,
}

/// `penalty·|d|₁ + quadratic·‖d‖²` of the displacements split as `splits`.
pub fn step_displacement(splits: Vec<Split>, penalty: f64, quadratic: f64) -> StepDisplacement {
    StepDisplacement {
        splits,
        penalty,
        quadratic,
    }
}

impl CostTerm for StepDisplacement {
    fn name(&self) -> &'static str {
        "step displacement"
    }
    fn model<D: Scalar>(&self, x: &[D]) -> D {
        let mut sum = D::from(0.0);
        for s in &self.splits {
            sum +=
                (x[s.plus] + x[s.minus]) * self.penalty + x[s.value] * x[s.value] * self.quadratic;
        }
        sum
    }
    fn value(&self, x: &[f64]) -> f64 {
        self.model(x)
    }
    fn add_gradient(&self, x: &[f64], gradient: &mut [f64]) {
        for s in &self.splits {
            gradient[s.plus] += self.penalty;
            gradient[s.minus] += self.penalty;
            gradient[s.value] += 2.0 * self.quadratic * x[s.value];
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.splits.iter().map(|s| (s.value, s.value)).collect()
    }
    fn hessian_values(&self, _x: &[f64], factor: f64, values: &mut [f64]) {
        values.fill(2.0 * self.quadratic * factor);
    }
}
