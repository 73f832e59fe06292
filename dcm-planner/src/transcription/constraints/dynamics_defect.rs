//! One shooting defect per interval: `ξ_{k+1} − (r_k + (ξ_k − r_k) φ(ω_k, u_k)) = 0` and
//! `ω_{k+1} − ω_k − δt u_k = 0`.

use crate::plan::Integrator;
use crate::transcription::{ConstraintSet, Propagation, RowLayout, Scalar, VariableLayout};

/// The dynamics defects of all intervals, four rows each.
#[derive(Debug, Clone)]
pub struct DynamicsDefect {
    layout: VariableLayout,
    dt: f64,
    integrator: Integrator,
}

impl DynamicsDefect {
    /// Defects for `layout`'s intervals of length `dt`.
    pub fn new(layout: VariableLayout, dt: f64, integrator: Integrator) -> Self {
        Self {
            layout,
            dt,
            integrator,
        }
    }
}

impl ConstraintSet for DynamicsDefect {
    fn name(&self) -> &'static str {
        "dynamics defect"
    }
    fn rows(&self) -> usize {
        4 * self.layout.intervals
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::Intervals(vec![4; self.layout.intervals])
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        for k in 0..l.intervals {
            let (xi, w, r, u, xi_next) =
                (l.dcm(k), l.omega(k), l.vrp(k), l.omega_dot(k), l.dcm(k + 1));
            let phi = Propagation::model(self.integrator, self.dt, x[w], x[u]);
            for i in 0..3 {
                g[4 * k + i] = x[xi_next + i] - (x[r + i] + (x[xi + i] - x[r + i]) * phi);
            }
            g[4 * k + 3] = x[l.omega(k + 1)] - x[w] - x[u] * self.dt;
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        let mut s = Vec::with_capacity(18 * l.intervals);
        for k in 0..l.intervals {
            for i in 0..3 {
                let row = 4 * k + i;
                s.extend([
                    (row, l.dcm(k + 1) + i),
                    (row, l.dcm(k) + i),
                    (row, l.omega(k)),
                    (row, l.vrp(k) + i),
                    (row, l.omega_dot(k)),
                ]);
            }
            s.extend([
                (4 * k + 3, l.omega(k + 1)),
                (4 * k + 3, l.omega(k)),
                (4 * k + 3, l.omega_dot(k)),
            ]);
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        for k in 0..l.intervals {
            let (xi, r) = (l.dcm(k), l.vrp(k));
            let p = Propagation::at(self.integrator, self.dt, x[l.omega(k)], x[l.omega_dot(k)]);
            let out = &mut v[18 * k..18 * (k + 1)];
            for i in 0..3 {
                let d = x[xi + i] - x[r + i];
                out[5 * i..5 * i + 5].copy_from_slice(&[
                    1.0,
                    -p.value,
                    -d * p.d_omega,
                    p.value - 1.0,
                    -d * p.d_u,
                ]);
            }
            out[15..18].copy_from_slice(&[1.0, -1.0, -self.dt]);
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        let mut s = Vec::new();
        for k in 0..l.intervals {
            let (xi, w, r, u) = (l.dcm(k), l.omega(k), l.vrp(k), l.omega_dot(k));
            for i in 0..3 {
                s.extend([(w, xi + i), (u, xi + i), (r + i, w), (u, r + i)]);
            }
            s.extend([(w, w), (u, w)]);
            if Propagation::has_u_u(self.integrator) {
                s.push((u, u));
            }
        }
        s
    }
    fn hessian_values(&self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        let per = if Propagation::has_u_u(self.integrator) {
            15
        } else {
            14
        };
        for k in 0..l.intervals {
            let (xi, r) = (l.dcm(k), l.vrp(k));
            let p = Propagation::at(self.integrator, self.dt, x[l.omega(k)], x[l.omega_dot(k)]);
            let out = &mut v[per * k..per * (k + 1)];
            let (mut ww, mut wu, mut uu) = (0.0, 0.0, 0.0);
            for i in 0..3 {
                let lam = lambda[4 * k + i];
                let d = x[xi + i] - x[r + i];
                out[4 * i..4 * i + 4].copy_from_slice(&[
                    -lam * p.d_omega,
                    -lam * p.d_u,
                    lam * p.d_omega,
                    lam * p.d_u,
                ]);
                ww -= lam * d * p.d_omega_omega;
                wu -= lam * d * p.d_omega_u;
                uu -= lam * d * p.d_u_u;
            }
            out[12] = ww;
            out[13] = wu;
            if per == 15 {
                out[14] = uu;
            }
        }
    }
}
