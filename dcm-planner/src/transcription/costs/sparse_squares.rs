//! `Σ w (Σ_i c_i x_i − o)²`: weighted squares of sparse linear residuals, for the terms whose
//! residuals join more than two variables (the DCM tracking of a reference that moves with
//! displaced contacts, spec §12).

use crate::transcription::lower_triangle::ConstantHessian;
use crate::transcription::{CostTerm, Scalar};

/// One weighted residual `w (Σ c_i x[v_i] − offset)²`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearResidual {
    /// `(variable, coefficient)` pairs, each variable once.
    pub terms: Vec<(usize, f64)>,
    /// Constant subtracted.
    pub offset: f64,
    /// Weight `w ≥ 0`.
    pub weight: f64,
}

/// A cost term made of weighted squared linear residuals; its Hessian `Σ 2w c cᵀ` is constant
/// and computed once, repeated entries merged.
#[derive(Debug, Clone)]
pub struct SparseSquares {
    name: &'static str,
    residuals: Vec<LinearResidual>,
    hessian: Vec<(usize, usize)>,
    hessian_values: Vec<f64>,
}

impl SparseSquares {
    /// The term `name` from `residuals`; zero-weight residuals and zero coefficients are
    /// dropped.
    pub fn new(name: &'static str, residuals: impl IntoIterator<Item = LinearResidual>) -> Self {
        let residuals: Vec<LinearResidual> = residuals
            .into_iter()
            .filter(|r| r.weight != 0.0)
            .map(|mut r| {
                r.terms.retain(|t| t.1 != 0.0);
                r
            })
            .collect();
        let pairs = |r: &LinearResidual| r.terms.len() * (r.terms.len() + 1) / 2;
        let mut h = ConstantHessian::with_capacity(residuals.iter().map(pairs).sum());
        for r in &residuals {
            for (a, &(i, ci)) in r.terms.iter().enumerate() {
                // Each pair once: the lower triangle of 2w c cᵀ.
                for &(j, cj) in &r.terms[..=a] {
                    h.add(i, j, 2.0 * r.weight * ci * cj);
                }
            }
        }
        let (hessian, hessian_values) = h.into_parts();
        Self {
            name,
            residuals,
            hessian,
            hessian_values,
        }
    }

    fn residual(r: &LinearResidual, x: &[f64]) -> f64 {
        r.terms.iter().map(|&(i, c)| c * x[i]).sum::<f64>() - r.offset
    }
}

impl CostTerm for SparseSquares {
    fn name(&self) -> &'static str {
        self.name
    }
    fn model<D: Scalar>(&self, x: &[D]) -> D {
        let mut sum = D::from(0.0);
        for r in &self.residuals {
            let mut e = D::from(-r.offset);
            for &(i, c) in &r.terms {
                e += x[i] * c;
            }
            sum += e * e * r.weight;
        }
        sum
    }
    fn value(&self, x: &[f64]) -> f64 {
        self.model(x)
    }
    fn add_gradient(&self, x: &[f64], gradient: &mut [f64]) {
        for r in &self.residuals {
            let e = Self::residual(r, x);
            for &(i, c) in &r.terms {
                gradient[i] += 2.0 * r.weight * e * c;
            }
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian.clone()
    }
    fn hessian_values(&self, _x: &[f64], factor: f64, values: &mut [f64]) {
        for (v, h) in values.iter_mut().zip(&self.hessian_values) {
            *v = factor * h;
        }
    }
}
