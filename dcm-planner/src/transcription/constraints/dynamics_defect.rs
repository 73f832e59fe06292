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
    /// How far into its interval the first node lies (0 but for a replan between nodes).
    first_offset: f64,
}

impl DynamicsDefect {
    /// Defects for `layout`'s intervals of length `dt`.
    pub fn new(layout: VariableLayout, dt: f64, integrator: Integrator) -> Self {
        Self::resumed(layout, dt, integrator, 0.0)
    }

    /// Defects whose first interval is entered `first_offset` after its start (its node 0
    /// at `t_k + first_offset`, [`Propagation::resumed`]); the others are whole.
    pub fn resumed(
        layout: VariableLayout,
        dt: f64,
        integrator: Integrator,
        first_offset: f64,
    ) -> Self {
        Self {
            layout,
            dt,
            integrator,
            first_offset,
        }
    }

    fn offset(&self, k: usize) -> f64 {
        if k == 0 { self.first_offset } else { 0.0 }
    }

    fn propagation(&self, k: usize, omega: f64, u: f64) -> Propagation {
        Propagation::resumed(self.integrator, self.dt, self.offset(k), omega, u)
    }

    /// Whether interval `k`'s `∂²φ/∂u²` is structurally non-zero.
    fn has_u_u(&self, k: usize) -> bool {
        Propagation::has_u_u(self.integrator) || self.offset(k) > 0.0
    }

    /// Hessian entries of interval `k`.
    fn hessian_len(&self, k: usize) -> usize {
        14 + usize::from(self.has_u_u(k))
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
            let phi =
                Propagation::model_resumed(self.integrator, self.dt, self.offset(k), x[w], x[u]);
            for i in 0..3 {
                g[4 * k + i] = x[xi_next + i] - (x[r + i] + (x[xi + i] - x[r + i]) * phi);
            }
            g[4 * k + 3] = x[l.omega(k + 1)] - x[w] - x[u] * (self.dt - self.offset(k));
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
            let p = self.propagation(k, x[l.omega(k)], x[l.omega_dot(k)]);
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
            out[15..18].copy_from_slice(&[1.0, -1.0, -(self.dt - self.offset(k))]);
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
            if self.has_u_u(k) {
                s.push((u, u));
            }
        }
        s
    }
    fn hessian_values(&self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        let mut at = 0;
        for k in 0..l.intervals {
            let (xi, r) = (l.dcm(k), l.vrp(k));
            let p = self.propagation(k, x[l.omega(k)], x[l.omega_dot(k)]);
            let per = self.hessian_len(k);
            let out = &mut v[at..at + per];
            at += per;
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
