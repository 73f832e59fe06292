//! The start: `ξ₀ = ξ_init`, `ω₀ = ω_init`, `u₀ = 0`, `(ω₀ − u₀/ω₀)(ξ₀ − r₀) = ξ̇_init`.
//!
//! When interval 0's support is planar at height `h`, its `e_z = h` already fixes `r₀z`
//! (`r₀z = h + g/ω₀²` with `u₀ = 0`), and so does the z row of the initial DCM velocity: two
//! rows for one unknown make the equality Jacobian rank-deficient (every KKT matrix of the
//! plan singular until Ipopt perturbs it). The z row is then left out; validation has already
//! refused a velocity that disagrees with the support.

use crate::transcription::{ConstraintSet, DcmGain, RowLayout, Scalar, VariableLayout};

/// Eight rows fixing the initial state and the initial DCM velocity (seven when the start's
/// support fixes the vertical one, see the module doc).
#[derive(Debug, Clone)]
pub struct InitialConditions {
    layout: VariableLayout,
    dcm: [f64; 3],
    omega: f64,
    dcm_velocity: [f64; 3],
    /// The velocity's rows: 3, or 2 without the vertical one.
    velocity_rows: usize,
}

impl InitialConditions {
    /// The start at `dcm`, `omega`, with DCM velocity `dcm_velocity`; `planar_start` when
    /// interval 0's support is planar (its `e_z = h` then fixes the vertical velocity).
    pub fn new(
        layout: VariableLayout,
        dcm: [f64; 3],
        omega: f64,
        dcm_velocity: [f64; 3],
        planar_start: bool,
    ) -> Self {
        Self {
            layout,
            dcm,
            omega,
            dcm_velocity,
            velocity_rows: if planar_start { 2 } else { 3 },
        }
    }
}

impl ConstraintSet for InitialConditions {
    fn name(&self) -> &'static str {
        "initial conditions"
    }
    fn rows(&self) -> usize {
        5 + self.velocity_rows
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::Start
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        let target = [
            self.dcm[0],
            self.dcm[1],
            self.dcm[2],
            self.omega,
            0.0,
            self.dcm_velocity[0],
            self.dcm_velocity[1],
            self.dcm_velocity[2],
        ];
        let target = &target[..self.rows()];
        lower.copy_from_slice(target);
        upper.copy_from_slice(target);
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        let (xi, w, r, u) = (l.dcm(0), l.omega(0), l.vrp(0), l.omega_dot(0));
        let a = DcmGain::model(x[w], x[u]);
        g[..3].copy_from_slice(&x[xi..xi + 3]);
        for i in 0..self.velocity_rows {
            g[5 + i] = a * (x[xi + i] - x[r + i]);
        }
        g[3] = x[w];
        g[4] = x[u];
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        let (xi, w, r, u) = (l.dcm(0), l.omega(0), l.vrp(0), l.omega_dot(0));
        let mut s = vec![(0, xi), (1, xi + 1), (2, xi + 2), (3, w), (4, u)];
        for i in 0..self.velocity_rows {
            s.extend([(5 + i, xi + i), (5 + i, w), (5 + i, r + i), (5 + i, u)]);
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        let a = DcmGain::at(x[l.omega(0)], x[l.omega_dot(0)]);
        v[..5].fill(1.0);
        for i in 0..self.velocity_rows {
            let d = x[l.dcm(0) + i] - x[l.vrp(0) + i];
            v[5 + 4 * i..9 + 4 * i].copy_from_slice(&[a.value, a.d_omega * d, -a.value, a.d_u * d]);
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        let (xi, w, r, u) = (l.dcm(0), l.omega(0), l.vrp(0), l.omega_dot(0));
        let mut s = Vec::new();
        for i in 0..self.velocity_rows {
            s.extend([(w, xi + i), (u, xi + i), (r + i, w), (u, r + i)]);
        }
        s.extend([(w, w), (u, w)]);
        s
    }
    fn hessian_values(&self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        let a = DcmGain::at(x[l.omega(0)], x[l.omega_dot(0)]);
        let (mut ww, mut wu) = (0.0, 0.0);
        for i in 0..self.velocity_rows {
            let lam = lambda[5 + i];
            let d = x[l.dcm(0) + i] - x[l.vrp(0) + i];
            v[4 * i..4 * i + 4].copy_from_slice(&[
                lam * a.d_omega,
                lam * a.d_u,
                -lam * a.d_omega,
                -lam * a.d_u,
            ]);
            ww += lam * d * a.d_omega_omega;
            wu += lam * d * a.d_omega_u;
        }
        let at = 4 * self.velocity_rows;
        v[at] = ww;
        v[at + 1] = wu;
    }
}
