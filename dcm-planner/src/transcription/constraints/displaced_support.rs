//! Contact feasibility on intervals where a contact may move: the eCMP in the
//! support of soles some of which are displaced by the variables `d_j` (foot frame).
//!
//! On one sole the rows stay linear: `n·(e_xy − R d) ≤ b`, `e_z = h`. On several, the hull
//! of the union of the soles is not linear in `d` (its bridging edges turn as a sole moves),
//! so the eCMP is written as a convex combination instead, exactly: the hull of a union of
//! convex sets is the set of their convex combinations. With per-sole weights `λ_j ≥ 0`,
//! `Σ λ_j = 1` and points `w_j = λ_j p_j`, `p_j` in sole `j`:
//!
//! `e_xy = Σ w_j`, `e_z = Σ λ_j h_j`, `n·w_j ≤ λ_j (b + n·R_j d_j)` for each edge of sole `j`
//!
//! (a sole at height `h_j` scaled by `λ_j`; `λ_j = 0` forces `w_j = 0`). The only non-linear
//! terms are the eCMP's height `−g/((ω − τu)² − u)` (as in [`super::ContactSupport`]) and the
//! products `λ_j d_j`, whose second derivatives are constants.

use super::ContactSupport;
use crate::transcription::lower_triangle::LowerTriangle;
use crate::transcription::{ConstraintSet, RowLayout, Scalar, VariableLayout};

/// One sole of an interval's support: its edges `n·p ≤ b` (2-D, world frame, as written or
/// where it landed), its height, and its displacement variables when it may move.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportSole {
    /// `(n, b)` per edge: the outward unit normal and offset.
    pub edges: Vec<([f64; 2], f64)>,
    /// Its height, m.
    pub height: f64,
    /// A point inside it (for the start of the mixing variables).
    pub centre: [f64; 2],
    /// The index of its `dx` (then `dy`) and its yaw, when it may move.
    pub displacement: Option<(usize, f64)>,
}

/// An interval whose support has a sole that may move.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplacedInterval {
    /// The interval (node) index `k`.
    pub node: usize,
    /// Its soles.
    pub soles: Vec<SupportSole>,
}

/// A term of a row: `c · x[a]`, or `c · x[a] · x[b]`, with the slots of its Jacobian entries.
#[derive(Debug, Clone, Copy)]
struct Linear {
    var: usize,
    slot: usize,
    coefficient: f64,
}

#[derive(Debug, Clone, Copy)]
struct Bilinear {
    vars: (usize, usize),
    slots: (usize, usize),
    coefficient: f64,
    hessian: usize,
}

#[derive(Debug, Clone)]
struct Row {
    node: usize,
    lower: f64,
    upper: f64,
    linear: Vec<Linear>,
    bilinear: Vec<Bilinear>,
    /// `c · (−g/q)`, the non-linear part of the eCMP's height, with the slots of `ω`, `u`
    /// and its Hessian entries `(ω,ω)`, `(u,ω)`, `(u,u)`.
    height: Option<(f64, usize, usize, [usize; 3])>,
    /// The row's Jacobian columns; its entries are `first_entry..first_entry + columns.len()`.
    columns: Vec<usize>,
    first_entry: usize,
}

/// The support constraints of the intervals with a displaced sole.
#[derive(Debug, Clone)]
pub struct DisplacedSupport {
    layout: VariableLayout,
    gravity: f64,
    first_offset: f64,
    rows: Vec<Row>,
    hessian: Vec<(usize, usize)>,
    jacobian_len: usize,
    /// Per interval with several soles: its first mixing variable and sole count.
    mixing: Vec<(usize, usize, usize)>,
    mixing_end: usize,
}

/// Builds rows term by term, merging a row's entries on one variable.
struct RowBuilder<'a> {
    layout: VariableLayout,
    hessian: &'a mut LowerTriangle,
    row: Row,
}

impl RowBuilder<'_> {
    fn slot(&mut self, var: usize) -> usize {
        match self.row.columns.iter().position(|&c| c == var) {
            Some(s) => s,
            None => {
                self.row.columns.push(var);
                self.row.columns.len() - 1
            }
        }
    }
    fn hessian_entry(&mut self, a: usize, b: usize) -> usize {
        self.hessian.slot(a, b)
    }
    fn linear(&mut self, var: usize, coefficient: f64) -> &mut Self {
        if coefficient != 0.0 {
            let slot = self.slot(var);
            self.row.linear.push(Linear {
                var,
                slot,
                coefficient,
            });
        }
        self
    }
    fn bilinear(&mut self, a: usize, b: usize, coefficient: f64) -> &mut Self {
        if coefficient != 0.0 {
            let slots = (self.slot(a), self.slot(b));
            let hessian = self.hessian_entry(a, b);
            self.row.bilinear.push(Bilinear {
                vars: (a, b),
                slots,
                coefficient,
                hessian,
            });
        }
        self
    }
    /// `r_z` plus the non-linear part of the eCMP height at the row's node.
    fn ecmp_height(&mut self) -> &mut Self {
        let node = self.row.node;
        let (r, w, u) = (
            self.layout.vrp(node),
            self.layout.omega(node),
            self.layout.omega_dot(node),
        );
        self.linear(r + 2, 1.0);
        let (sw, su) = (self.slot(w), self.slot(u));
        let entries = [(w, w), (u, w), (u, u)].map(|(a, b)| self.hessian_entry(a, b));
        self.row.height = Some((1.0, sw, su, entries));
        self
    }
}

impl DisplacedSupport {
    /// The rows of `intervals`; mixing variables (per sole of an interval with several:
    /// `w_x, w_y, λ`) from index `mixing_start` on.
    pub fn new(
        layout: VariableLayout,
        gravity: f64,
        first_offset: f64,
        intervals: &[DisplacedInterval],
        mixing_start: usize,
    ) -> Self {
        let mut hessian = LowerTriangle::default();
        let mut rows = Vec::new();
        let mut mixing = Vec::new();
        let mut next = mixing_start;
        for interval in intervals {
            let node = interval.node;
            let mut add = |lower: f64, upper: f64, build: &mut dyn FnMut(&mut RowBuilder)| {
                let mut b = RowBuilder {
                    layout,
                    hessian: &mut hessian,
                    row: Row {
                        node,
                        lower,
                        upper,
                        linear: Vec::new(),
                        bilinear: Vec::new(),
                        height: None,
                        columns: Vec::new(),
                        first_entry: 0,
                    },
                };
                build(&mut b);
                rows.push(b.row);
            };
            let r = layout.vrp(node);
            if let [sole] = interval.soles.as_slice() {
                for &(n, b) in &sole.edges {
                    add(f64::NEG_INFINITY, b, &mut |row| {
                        row.linear(r, n[0]).linear(r + 1, n[1]);
                        if let Some((d, yaw)) = sole.displacement {
                            let m = turned_normal(n, yaw);
                            row.linear(d, -m[0]).linear(d + 1, -m[1]);
                        }
                    });
                }
                add(sole.height, sole.height, &mut |row| {
                    row.ecmp_height();
                });
                continue;
            }
            let count = interval.soles.len();
            mixing.push((node, next, count));
            let (w, lambda) = (|j: usize| next + 3 * j, |j: usize| next + 3 * j + 2);
            for axis in 0..2 {
                add(0.0, 0.0, &mut |row| {
                    row.linear(r + axis, 1.0);
                    for j in 0..count {
                        row.linear(w(j) + axis, -1.0);
                    }
                });
            }
            add(0.0, 0.0, &mut |row| {
                row.ecmp_height();
                for (j, sole) in interval.soles.iter().enumerate() {
                    row.linear(lambda(j), -sole.height);
                }
            });
            add(1.0, 1.0, &mut |row| {
                for j in 0..count {
                    row.linear(lambda(j), 1.0);
                }
            });
            for (j, sole) in interval.soles.iter().enumerate() {
                for &(n, b) in &sole.edges {
                    add(f64::NEG_INFINITY, 0.0, &mut |row| {
                        row.linear(w(j), n[0])
                            .linear(w(j) + 1, n[1])
                            .linear(lambda(j), -b);
                        if let Some((d, yaw)) = sole.displacement {
                            let m = turned_normal(n, yaw);
                            row.bilinear(lambda(j), d, -m[0])
                                .bilinear(lambda(j), d + 1, -m[1]);
                        }
                    });
                }
            }
            next += 3 * count;
        }
        let mut entries = 0;
        for row in &mut rows {
            row.first_entry = entries;
            entries += row.columns.len();
        }
        Self {
            layout,
            gravity,
            first_offset,
            rows,
            hessian: hessian.into_entries(),
            jacobian_len: entries,
            mixing,
            mixing_end: next,
        }
    }

    /// One past the last mixing variable.
    pub fn variables_end(&self) -> usize {
        self.mixing_end
    }

    /// The mixing variables of each interval with several soles: `(interval, first
    /// variable, soles)`.
    pub fn mixing(&self) -> &[(usize, usize, usize)] {
        &self.mixing
    }

    fn offset(&self, node: usize) -> f64 {
        if node == 0 { self.first_offset } else { 0.0 }
    }
}

/// `n·R(yaw)`: the edge normal seen from the foot frame, so that `n·(R d) = (nR)·d`.
fn turned_normal(n: [f64; 2], yaw: f64) -> [f64; 2] {
    let (s, c) = yaw.sin_cos();
    [n[0] * c + n[1] * s, -n[0] * s + n[1] * c]
}

impl ConstraintSet for DisplacedSupport {
    fn name(&self) -> &'static str {
        "displaced support"
    }
    fn rows(&self) -> usize {
        self.rows.len()
    }
    fn row_layout(&self) -> RowLayout {
        RowLayout::of_rows(self.layout.intervals, self.rows.iter().map(|r| r.node))
    }
    fn bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for (i, r) in self.rows.iter().enumerate() {
            (lower[i], upper[i]) = (r.lower, r.upper);
        }
    }
    fn model<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let l = &self.layout;
        for (gi, row) in g.iter_mut().zip(&self.rows) {
            let mut v = D::from(0.0);
            for t in &row.linear {
                v += x[t.var] * t.coefficient;
            }
            for t in &row.bilinear {
                v += x[t.vars.0] * x[t.vars.1] * t.coefficient;
            }
            if let Some((c, ..)) = row.height {
                let (w, u) = (x[l.omega(row.node)], x[l.omega_dot(row.node)]);
                let w0 = w - u * self.offset(row.node);
                v -= (w0 * w0 - u).recip() * (self.gravity * c);
            }
            *gi = v;
        }
    }
    fn values(&self, x: &[f64], g: &mut [f64]) {
        self.model(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = Vec::with_capacity(self.jacobian_len);
        for (i, row) in self.rows.iter().enumerate() {
            s.extend(row.columns.iter().map(|&c| (i, c)));
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        for row in &self.rows {
            let out = &mut v[row.first_entry..row.first_entry + row.columns.len()];
            out.fill(0.0);
            for t in &row.linear {
                out[t.slot] += t.coefficient;
            }
            for t in &row.bilinear {
                out[t.slots.0] += t.coefficient * x[t.vars.1];
                out[t.slots.1] += t.coefficient * x[t.vars.0];
            }
            if let Some((c, sw, su, _)) = row.height {
                let s = ContactSupport::inverse_stiffness(
                    x[l.omega(row.node)],
                    x[l.omega_dot(row.node)],
                    self.offset(row.node),
                );
                out[sw] -= self.gravity * c * s[1];
                out[su] -= self.gravity * c * s[2];
            }
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian.clone()
    }
    fn hessian_values(&self, x: &[f64], lambda: &[f64], v: &mut [f64]) {
        let l = &self.layout;
        v.fill(0.0);
        for (row, &mu) in self.rows.iter().zip(lambda) {
            for t in &row.bilinear {
                v[t.hessian] += mu * t.coefficient;
            }
            if let Some((c, _, _, [ww, uw, uu])) = row.height {
                let s = ContactSupport::inverse_stiffness(
                    x[l.omega(row.node)],
                    x[l.omega_dot(row.node)],
                    self.offset(row.node),
                );
                let f = -self.gravity * c * mu;
                v[ww] += f * s[3];
                v[uw] += f * s[4];
                v[uu] += f * s[5];
            }
        }
    }
}
