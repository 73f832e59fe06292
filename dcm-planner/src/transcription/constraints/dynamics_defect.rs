//! One shooting defect per interval: `ξ_{k+1} − (r_k + (ξ_k − r_k) φ(ω_k, u_k)) = 0` and
//! `ω_{k+1} − ω_k − δt u_k = 0`.
//!
//! With step timing an interval's length is a variable: `δt_k = δt⁰_k + Σ_j c_kj τ_j`,
//! affine in the timing variables `τ` (an interval inside a phase scales with the phase's
//! duration), and `φ` is also differentiated in `δt` ([`Propagation::timed`]).

use crate::plan::Integrator;
use crate::transcription::{
    ConstraintSet, Propagation, RowLayout, Scalar, StepRate, VariableLayout,
};

/// The dynamics defects of all intervals, four rows each.
#[derive(Debug, Clone)]
pub struct DynamicsDefect {
    layout: VariableLayout,
    dt: f64,
    integrator: Integrator,
    /// How far into its interval the first node lies (0 but for a replan between nodes).
    first_offset: f64,
    /// Per interval, the timing variables its length depends on and their coefficients
    /// (`δt_k = δt + Σ c x[j]`, the first interval's measured from its start); empty (or
    /// shorter than the intervals) for a fixed length.
    timing: Vec<Vec<(usize, f64)>>,
    /// The Hessian entries `(τ_a, τ_b)` the intervals share ([`DynamicsDefect::timing_pairs`]),
    /// listed once: the Hessian callback looks its entries up in them.
    pairs: Vec<(usize, usize)>,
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
            timing: Vec::new(),
            pairs: Vec::new(),
        }
    }

    /// The same defects with interval `k`'s length `δt + Σ c x[j]` over `timing[k]`'s
    /// `(j, c)` (distinct variables; intervals beyond `timing`'s end keep `δt`).
    pub fn with_timing(mut self, timing: Vec<Vec<(usize, f64)>>) -> Self {
        debug_assert!(timing.len() <= self.layout.intervals);
        debug_assert!(timing.iter().all(|t| {
            let mut v: Vec<usize> = t.iter().map(|&(j, _)| j).collect();
            v.sort_unstable();
            v.windows(2).all(|w| w[0] != w[1])
        }));
        self.timing = timing;
        self.pairs = self.timing_pairs();
        self
    }

    /// Interval `k`'s timing terms.
    fn terms(&self, k: usize) -> &[(usize, f64)] {
        self.timing.get(k).map_or(&[], Vec::as_slice)
    }

    /// Interval `k`'s step (from its start, as [`DynamicsDefect::dt`]) at `x`.
    fn step_at<D: Scalar>(&self, k: usize, x: &[D]) -> D {
        let mut dt = D::from(self.dt);
        for &(j, c) in self.terms(k) {
            dt += x[j] * c;
        }
        dt
    }

    fn offset(&self, k: usize) -> f64 {
        if k == 0 { self.first_offset } else { 0.0 }
    }

    fn propagation(&self, k: usize, x: &[f64]) -> (Propagation, StepRate) {
        let (w, u) = (x[self.layout.omega(k)], x[self.layout.omega_dot(k)]);
        Propagation::timed(self.integrator, self.step_at(k, x), self.offset(k), w, u)
    }

    /// Whether interval `k`'s `∂²φ/∂u²` is structurally non-zero.
    fn has_u_u(&self, k: usize) -> bool {
        Propagation::has_u_u(self.integrator) || self.offset(k) > 0.0
    }

    /// Hessian entries of interval `k`'s timing terms: per term `ξ` and `r` (6), `ω`, `u`.
    fn timing_hessian_len(&self, k: usize) -> usize {
        8 * self.terms(k).len()
    }

    /// The entries `(τ_a, τ_b)`, `a ≥ b`, that intervals share (exact only: Euler's `φ` is
    /// linear in `δt`), sorted, after every interval's entries.
    fn timing_pairs(&self) -> Vec<(usize, usize)> {
        if !Propagation::has_dt_dt(self.integrator) {
            return Vec::new();
        }
        let mut pairs: Vec<(usize, usize)> = (0..self.layout.intervals)
            .flat_map(|k| {
                let terms = self.terms(k);
                terms.iter().enumerate().flat_map(move |(n, &(a, _))| {
                    terms[..=n].iter().map(move |&(b, _)| (a.max(b), a.min(b)))
                })
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }

    /// Hessian entries of interval `k`.
    fn hessian_len(&self, k: usize) -> usize {
        14 + usize::from(self.has_u_u(k)) + self.timing_hessian_len(k)
    }

    /// Jacobian entries of interval `k`.
    fn jacobian_len(&self, k: usize) -> usize {
        18 + 4 * self.terms(k).len()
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
            let dt = self.step_at(k, x);
            let phi = Propagation::model_timed(self.integrator, dt, self.offset(k), x[w], x[u]);
            for i in 0..3 {
                g[4 * k + i] = x[xi_next + i] - (x[r + i] + (x[xi + i] - x[r + i]) * phi);
            }
            g[4 * k + 3] = x[l.omega(k + 1)] - x[w] - x[u] * (dt - self.offset(k));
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
            for row in 4 * k..4 * k + 4 {
                s.extend(self.terms(k).iter().map(|&(j, _)| (row, j)));
            }
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        let mut at = 0;
        for k in 0..l.intervals {
            let (xi, r) = (l.dcm(k), l.vrp(k));
            let (p, rate) = self.propagation(k, x);
            let out = &mut v[at..at + self.jacobian_len(k)];
            at += self.jacobian_len(k);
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
            let dt = self.step_at(k, x);
            out[15..18].copy_from_slice(&[1.0, -1.0, -(dt - self.offset(k))]);
            let terms = self.terms(k);
            let m = terms.len();
            for i in 0..3 {
                let d = x[xi + i] - x[r + i];
                for (e, &(_, c)) in out[18 + m * i..18 + m * (i + 1)].iter_mut().zip(terms) {
                    *e = -d * rate.d_dt * c;
                }
            }
            let u = x[l.omega_dot(k)];
            for (e, &(_, c)) in out[18 + 3 * m..].iter_mut().zip(terms) {
                *e = -u * c;
            }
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
            // Timing variables follow the node variables, so they are the row index.
            let terms = self.terms(k);
            let lower = |a: usize, b: usize| (a.max(b), a.min(b));
            for &(j, _) in terms {
                for i in 0..3 {
                    s.extend([lower(j, xi + i), lower(j, r + i)]);
                }
                s.extend([lower(j, w), lower(j, u)]);
            }
        }
        s.extend_from_slice(&self.pairs);
        s
    }
    fn hessian_values(&self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        let pairs = &self.pairs;
        let pairs_at = v.len() - pairs.len();
        let (v, pair_values) = v.split_at_mut(pairs_at);
        pair_values.fill(0.0);
        let mut at = 0;
        for k in 0..l.intervals {
            let (xi, r) = (l.dcm(k), l.vrp(k));
            let (p, rate) = self.propagation(k, x);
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
            let mut next = 14;
            if self.has_u_u(k) {
                out[14] = uu;
                next = 15;
            }
            // ∂g_i/∂τ_j = −d_i φ_dt c_j (ξ rows), −u c_j (ω row).
            let (mut tw, mut tu, mut tt) = (0.0, -lambda[4 * k + 3], 0.0);
            let mut lam_d_rate = [0.0; 3];
            for i in 0..3 {
                let lam = lambda[4 * k + i];
                let d = x[xi + i] - x[r + i];
                lam_d_rate[i] = -lam * rate.d_dt;
                tw -= lam * d * rate.d_dt_omega;
                tu -= lam * d * rate.d_dt_u;
                tt -= lam * d * rate.d_dt_dt;
            }
            let terms = self.terms(k);
            for (n, &(a, c)) in terms.iter().enumerate() {
                for l in lam_d_rate {
                    out[next] = l * c;
                    out[next + 1] = -l * c;
                    next += 2;
                }
                out[next] = tw * c;
                out[next + 1] = tu * c;
                next += 2;
                if !pairs.is_empty() {
                    for &(b, cc) in &terms[..=n] {
                        let slot = pairs
                            .binary_search(&(a.max(b), a.min(b)))
                            .expect("every pair listed");
                        pair_values[slot] += tt * c * cc;
                    }
                }
            }
            debug_assert_eq!(next, per);
        }
    }
}
