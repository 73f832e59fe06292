//! Contact feasibility: the eCMP `e_k = r_k − (0, 0, g/(ω_k² − u_k))` inside the support
//! region of the feet active at `t_k`, as rows `a·e_k ≤ b` (and `e_z = h` on one height).
//!
//! For a replan between nodes node 0 lies `τ` into its interval, at
//! `ω_0 = ω_k + τ u`: the eCMP held over the interval is still the one at its start,
//! `ω_k = ω_0 − τ u_0`, as the plan's dense output holds it.

use crate::geometry::SupportRegion;
use crate::transcription::{ConstraintSet, RowLayout, Scalar, VariableLayout};

#[derive(Debug, Clone, Copy)]
struct Row {
    node: usize,
    normal: [f64; 3],
    lower: f64,
    upper: f64,
    /// Index of the node's `(ω,ω)` Hessian entry (then `(u,ω)`, `(u,u)`), when `normal[2] ≠ 0`.
    hessian: Option<usize>,
}

/// The support constraints of all nodes `k = 0..N−1`.
#[derive(Debug, Clone)]
pub struct ContactSupport {
    layout: VariableLayout,
    gravity: f64,
    /// How far into its interval node 0 lies.
    first_offset: f64,
    rows: Vec<Row>,
    hessian: Vec<(usize, usize)>,
    jacobian_len: usize,
}

impl ContactSupport {
    /// One region per node `k = 0..N−1`.
    pub fn new(layout: VariableLayout, gravity: f64, regions: &[SupportRegion]) -> Self {
        Self::resumed(layout, gravity, regions, 0.0)
    }

    /// [`ContactSupport::new`] with node 0 `first_offset` into its interval.
    pub fn resumed(
        layout: VariableLayout,
        gravity: f64,
        regions: &[SupportRegion],
        first_offset: f64,
    ) -> Self {
        Self::except(layout, gravity, regions, first_offset, &[])
    }

    /// [`ContactSupport::resumed`] without rows for the intervals in `skipped` (those whose
    /// support another set owns: [`super::DisplacedSupport`]).
    pub fn except(
        layout: VariableLayout,
        gravity: f64,
        regions: &[SupportRegion],
        first_offset: f64,
        skipped: &[usize],
    ) -> Self {
        assert_eq!(regions.len(), layout.intervals);
        let mut rows = Vec::new();
        let mut hessian = Vec::new();
        for (node, region) in regions.iter().enumerate() {
            if skipped.contains(&node) {
                continue;
            }
            let mut node_rows: Vec<([f64; 3], f64, f64)> = Vec::new();
            match region {
                SupportRegion::Planar { height, edges, .. } => {
                    node_rows.extend(
                        edges
                            .iter()
                            .map(|e| (e.normal, f64::NEG_INFINITY, e.offset)),
                    );
                    node_rows.push(([0.0, 0.0, 1.0], *height, *height));
                }
                SupportRegion::Volume { facets, .. } => {
                    node_rows.extend(
                        facets
                            .iter()
                            .map(|f| (f.normal, f64::NEG_INFINITY, f.offset)),
                    );
                }
            }
            let slot = if node_rows.iter().any(|r| r.0[2] != 0.0) {
                let (w, u) = (layout.omega(node), layout.omega_dot(node));
                hessian.extend([(w, w), (u, w), (u, u)]);
                Some(hessian.len() - 3)
            } else {
                None
            };
            for (normal, lower, upper) in node_rows {
                rows.push(Row {
                    node,
                    normal,
                    lower,
                    upper,
                    hessian: if normal[2] != 0.0 { slot } else { None },
                });
            }
        }
        let jacobian_len = rows
            .iter()
            .map(|r| {
                r.normal.iter().filter(|a| **a != 0.0).count()
                    + if r.normal[2] != 0.0 { 2 } else { 0 }
            })
            .sum();
        Self {
            layout,
            gravity,
            first_offset,
            rows,
            hessian,
            jacobian_len,
        }
    }

    fn offset(&self, node: usize) -> f64 {
        if node == 0 { self.first_offset } else { 0.0 }
    }

    /// `s = 1/q` with `q = (ω − τu)² − u`, and its derivatives
    /// `(s, s_ω, s_u, s_ωω, s_ωu, s_uu)`: with `ω₀ = ω − τu`, `q_ω = 2ω₀`,
    /// `q_u = −2τω₀ − 1`, `q_ωω = 2`, `q_ωu = −2τ`, `q_uu = 2τ²`, and
    /// `s_a = −q_a/q²`, `s_ab = 2 q_a q_b/q³ − q_ab/q²`.
    pub(crate) fn inverse_stiffness(omega: f64, u: f64, tau: f64) -> [f64; 6] {
        let w0 = omega - tau * u;
        let q = w0 * w0 - u;
        let (q2, q3) = (q * q, q * q * q);
        let (qw, qu) = (2.0 * w0, -2.0 * tau * w0 - 1.0);
        let (qww, qwu, quu) = (2.0, -2.0 * tau, 2.0 * tau * tau);
        [
            1.0 / q,
            -qw / q2,
            -qu / q2,
            2.0 * qw * qw / q3 - qww / q2,
            2.0 * qw * qu / q3 - qwu / q2,
            2.0 * qu * qu / q3 - quu / q2,
        ]
    }
}

impl ContactSupport {
    /// [`Self::inverse_stiffness`] at a node, computed once per node: the rows come node by
    /// node, so remembering the last node suffices.
    fn stiffness_by_node<'a>(&'a self, x: &'a [f64]) -> impl FnMut(usize) -> [f64; 6] + 'a {
        let mut last: Option<(usize, [f64; 6])> = None;
        move |node| match last {
            Some((n, s)) if n == node => s,
            _ => {
                let s = Self::inverse_stiffness(
                    x[self.layout.omega(node)],
                    x[self.layout.omega_dot(node)],
                    self.offset(node),
                );
                last = Some((node, s));
                s
            }
        }
    }
}

impl ConstraintSet for ContactSupport {
    fn name(&self) -> &'static str {
        "contact support"
    }
    fn rows(&self) -> usize {
        self.rows.len()
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::of_rows(self.layout.intervals, self.rows.iter().map(|r| r.node))
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for (i, r) in self.rows.iter().enumerate() {
            lower[i] = r.lower;
            upper[i] = r.upper;
        }
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        for (gi, row) in g.iter_mut().zip(&self.rows) {
            let (r, w, u) = (l.vrp(row.node), l.omega(row.node), l.omega_dot(row.node));
            let w0 = x[w] - x[u] * self.offset(row.node);
            let ecmp_z = x[r + 2] - (w0 * w0 - x[u]).recip() * self.gravity;
            *gi = x[r] * row.normal[0] + x[r + 1] * row.normal[1] + ecmp_z * row.normal[2];
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let l = &self.layout;
        let mut s = Vec::with_capacity(self.jacobian_len);
        for (i, row) in self.rows.iter().enumerate() {
            let r = l.vrp(row.node);
            for (j, a) in row.normal.iter().enumerate() {
                if *a != 0.0 {
                    s.push((i, r + j));
                }
            }
            if row.normal[2] != 0.0 {
                s.extend([(i, l.omega(row.node)), (i, l.omega_dot(row.node))]);
            }
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        let mut stiffness = self.stiffness_by_node(x);
        let mut at = 0;
        for row in &self.rows {
            for a in row.normal {
                if a != 0.0 {
                    v[at] = a;
                    at += 1;
                }
            }
            if row.normal[2] != 0.0 {
                let s = stiffness(row.node);
                let c = -self.gravity * row.normal[2];
                v[at] = c * s[1];
                v[at + 1] = c * s[2];
                at += 2;
            }
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian.clone()
    }
    fn hessian_values(&self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let mut stiffness = self.stiffness_by_node(x);
        v.fill(0.0);
        for (row, lam) in self.rows.iter().zip(lambda) {
            if let Some(slot) = row.hessian {
                let s = stiffness(row.node);
                let c = -self.gravity * row.normal[2] * lam;
                v[slot] += c * s[3];
                v[slot + 1] += c * s[4];
                v[slot + 2] += c * s[5];
            }
        }
    }
}
