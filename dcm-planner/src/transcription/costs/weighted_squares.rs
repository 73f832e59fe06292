//! `Σ w (x_p − x_m − c)²`: the shape of every cost term of eq. (7).

use crate::transcription::lower_triangle::ConstantHessian;
use crate::transcription::{CostTerm, Scalar};

/// One weighted residual `w (x[plus] − x[minus] − offset)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual {
    /// Variable entering with `+`.
    pub plus: usize,
    /// Variable entering with `−`, if any.
    pub minus: Option<usize>,
    /// Constant subtracted.
    pub offset: f64,
    /// Weight `w ≥ 0`.
    pub weight: f64,
}

/// A cost term made of weighted squared residuals. Its Hessian is constant and computed
/// once, with repeated entries merged.
#[derive(Debug, Clone)]
pub struct WeightedSquares {
    name: &'static str,
    residuals: Vec<Residual>,
    hessian: Vec<(usize, usize)>,
    hessian_values: Vec<f64>,
}

impl WeightedSquares {
    /// The term `name` from `residuals`; zero-weight residuals are dropped.
    pub fn new(name: &'static str, residuals: impl IntoIterator<Item = Residual>) -> Self {
        let residuals: Vec<Residual> = residuals.into_iter().filter(|r| r.weight != 0.0).collect();
        let entries = residuals
            .iter()
            .map(|r| 1 + 2 * usize::from(r.minus.is_some()))
            .sum();
        let mut h = ConstantHessian::with_capacity(entries);
        for r in &residuals {
            h.add(r.plus, r.plus, 2.0 * r.weight);
            if let Some(m) = r.minus {
                h.add(m, m, 2.0 * r.weight);
                h.add(r.plus, m, -2.0 * r.weight);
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

    /// The residuals.
    pub fn residuals(&self) -> &[Residual] {
        &self.residuals
    }
}

impl CostTerm for WeightedSquares {
    fn name(&self) -> &'static str {
        self.name
    }
    fn model<D: Scalar>(&self, x: &[D]) -> D {
        let mut sum = D::from(0.0);
        for r in &self.residuals {
            let mut e = x[r.plus] - r.offset;
            if let Some(m) = r.minus {
                e -= x[m];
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
            let e = x[r.plus] - r.minus.map_or(0.0, |m| x[m]) - r.offset;
            gradient[r.plus] += 2.0 * r.weight * e;
            if let Some(m) = r.minus {
                gradient[m] -= 2.0 * r.weight * e;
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
