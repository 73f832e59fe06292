//! The NLP as the composition of its sets, for the Ipopt layer.

use super::lower_triangle::LowerTriangle;
use super::{ConstraintSet, CostTerm, RowLayout, Scalar};
use crate::ipopt::{EvalError, NlpProblem};
use num_dual::{Dual64, HyperDual64};

/// A constraint set as the NLP holds it: through `dyn`, with its model at the two dual
/// number types the whole NLP's derivatives are proven with (the generic
/// [`ConstraintSet::model`] cannot be called through `dyn`). Every set is one.
pub trait NlpConstraint: ConstraintSet {
    /// [`ConstraintSet::model`] at first-order duals.
    fn model_dual(&self, x: &[Dual64], g: &mut [Dual64]);
    /// [`ConstraintSet::model`] at hyper-duals.
    fn model_hyper_dual(&self, x: &[HyperDual64], g: &mut [HyperDual64]);
}

impl<T: ConstraintSet> NlpConstraint for T {
    fn model_dual(&self, x: &[Dual64], g: &mut [Dual64]) {
        self.model(x, g);
    }
    fn model_hyper_dual(&self, x: &[HyperDual64], g: &mut [HyperDual64]) {
        self.model(x, g);
    }
}

/// A cost term as the NLP holds it (see [`NlpConstraint`]).
pub trait NlpCost: CostTerm {
    /// [`CostTerm::model`] at first-order duals.
    fn model_dual(&self, x: &[Dual64]) -> Dual64;
    /// [`CostTerm::model`] at hyper-duals.
    fn model_hyper_dual(&self, x: &[HyperDual64]) -> HyperDual64;
}

impl<T: CostTerm> NlpCost for T {
    fn model_dual(&self, x: &[Dual64]) -> Dual64 {
        self.model(x)
    }
    fn model_hyper_dual(&self, x: &[HyperDual64]) -> HyperDual64 {
        self.model(x)
    }
}

/// Variables with bounds and a start, constraint sets stacked in order, cost terms summed.
/// The Hessian pattern is the union of the sets' patterns; each set's entries map into it.
pub struct DcmNlp {
    lower: Vec<f64>,
    upper: Vec<f64>,
    start: Vec<f64>,
    constraints: Vec<Box<dyn NlpConstraint>>,
    /// First row of each constraint set.
    row_offsets: Vec<usize>,
    /// First Jacobian entry of each constraint set.
    jacobian_offsets: Vec<usize>,
    costs: Vec<Box<dyn NlpCost>>,
    hessian: Vec<(usize, usize)>,
    /// For each cost term, then each constraint set: where its Hessian entries go.
    hessian_maps: Vec<Vec<usize>>,
    scratch: Vec<f64>,
}

impl DcmNlp {
    /// Composes the NLP. `lower`, `upper` and `start` have one entry per variable.
    pub fn new(
        lower: Vec<f64>,
        upper: Vec<f64>,
        start: Vec<f64>,
        constraints: Vec<Box<dyn NlpConstraint>>,
        costs: Vec<Box<dyn NlpCost>>,
    ) -> Self {
        let mut row_offsets = Vec::with_capacity(constraints.len());
        let mut jacobian_offsets = Vec::with_capacity(constraints.len());
        let (mut rows, mut entries) = (0, 0);
        for c in &constraints {
            row_offsets.push(rows);
            jacobian_offsets.push(entries);
            rows += c.rows();
            entries += c.jacobian_structure().len();
        }
        row_offsets.push(rows);
        jacobian_offsets.push(entries);

        let structures: Vec<Vec<(usize, usize)>> = costs
            .iter()
            .map(|c| c.hessian_structure())
            .chain(constraints.iter().map(|c| c.hessian_structure()))
            .collect();
        // Room for every entry at once: growing the index rehashed it a dozen times per NLP.
        let mut hessian = LowerTriangle::with_capacity(structures.iter().map(Vec::len).sum());
        let mut hessian_maps = Vec::with_capacity(structures.len());
        let mut longest = 0;
        for structure in structures {
            longest = longest.max(structure.len());
            hessian_maps.push(
                structure
                    .into_iter()
                    .map(|(i, j)| hessian.slot(i, j))
                    .collect(),
            );
        }
        let hessian = hessian.into_entries();
        Self {
            lower,
            upper,
            start,
            constraints,
            row_offsets,
            jacobian_offsets,
            costs,
            hessian,
            hessian_maps,
            scratch: vec![0.0; longest],
        }
    }
}

impl DcmNlp {
    /// The whole NLP at first-order duals: every constraint row in order, then the objective
    /// as row `m` (`out` has `m + 1` entries). What its hand-coded Jacobian and gradient are
    /// proven against, whichever sets a plan or a replan assembled.
    ///
    /// # Panics
    ///
    /// If `x` has not one entry per variable or `out` one per row plus one.
    pub fn model_dual(&self, x: &[Dual64], out: &mut [Dual64]) {
        self.stacked(x, out, |c, x, g| c.model_dual(x, g), |c, x| c.model_dual(x));
    }

    /// [`DcmNlp::model_dual`] at hyper-duals, for the Hessian (and panics as it does).
    pub fn model_hyper_dual(&self, x: &[HyperDual64], out: &mut [HyperDual64]) {
        self.stacked(
            x,
            out,
            |c, x, g| c.model_hyper_dual(x, g),
            |c, x| c.model_hyper_dual(x),
        );
    }

    /// Every set's rows by `rows`, in order, then the sum of the costs by `cost` as row `m`.
    fn stacked<D: Scalar>(
        &self,
        x: &[D],
        out: &mut [D],
        rows: impl Fn(&dyn NlpConstraint, &[D], &mut [D]),
        cost: impl Fn(&dyn NlpCost, &[D]) -> D,
    ) {
        let m = self.num_constraints();
        self.check_model_lengths(x.len(), out.len());
        for (i, c) in self.constraints.iter().enumerate() {
            rows(
                c.as_ref(),
                x,
                &mut out[self.row_offsets[i]..self.row_offsets[i + 1]],
            );
        }
        out[m] = self
            .costs
            .iter()
            .fold(D::from(0.0), |sum, c| sum + cost(c.as_ref(), x));
    }

    /// A model evaluation needs one `x` per variable and one output per row plus the
    /// objective's.
    fn check_model_lengths(&self, x: usize, out: usize) {
        let (n, m) = (self.num_variables(), self.num_constraints());
        assert!(
            x == n && out == m + 1,
            "the NLP's model takes {n} variables and writes {} values, given {x} and {out}",
            m + 1
        );
    }

    /// The constraint sets' names, in row order.
    pub fn constraint_names(&self) -> Vec<&'static str> {
        self.constraints.iter().map(|c| c.name()).collect()
    }

    /// The cost terms' names.
    pub fn cost_names(&self) -> Vec<&'static str> {
        self.costs.iter().map(|c| c.name()).collect()
    }

    /// Constraint multipliers `lambda` of `earlier` (the same sets over a horizon that
    /// started `shift` intervals before this one) moved onto this NLP's rows, set by set
    /// (matched by name): interval rows follow their interval (where the earlier horizon
    /// has it with the same rows; zero beyond its end, as for a receding window), end rows
    /// stay, start rows and sets the earlier NLP lacks start at zero. `None` if an interval
    /// both horizons cover has different rows (the NLPs are not of one plan).
    pub fn shifted_multipliers(
        &self,
        earlier: &DcmNlp,
        lambda: &[f64],
        shift: usize,
    ) -> Option<Vec<f64>> {
        self.shift_multipliers(earlier, lambda, shift, false)
    }

    /// [`DcmNlp::shifted_multipliers`] where an interval whose rows differ between the two
    /// horizons starts at zero instead of refusing the shift: a replan with step adjustment
    /// moves an interval's support from one set to another when its contact lands.
    pub fn shifted_multipliers_where_rows_match(
        &self,
        earlier: &DcmNlp,
        lambda: &[f64],
        shift: usize,
    ) -> Vec<f64> {
        self.shift_multipliers(earlier, lambda, shift, true)
            .expect("a lenient shift always succeeds")
    }

    fn shift_multipliers(
        &self,
        earlier: &DcmNlp,
        lambda: &[f64],
        shift: usize,
        lenient: bool,
    ) -> Option<Vec<f64>> {
        let mut out = vec![0.0; self.num_constraints()];
        for (i, new) in self.constraints.iter().enumerate() {
            let Some(o) = earlier
                .constraints
                .iter()
                .position(|old| old.name() == new.name())
            else {
                continue;
            };
            let old = &earlier.constraints[o];
            let (to, from) = (self.row_offsets[i], earlier.row_offsets[o]);
            match (new.row_layout(), old.row_layout()) {
                (RowLayout::Start, RowLayout::Start) => {}
                (RowLayout::End, RowLayout::End) if new.rows() == old.rows() => {
                    out[to..to + new.rows()].copy_from_slice(&lambda[from..from + old.rows()]);
                }
                (RowLayout::Intervals(new_counts), RowLayout::Intervals(old_counts)) => {
                    let mut old_at = from + old_counts.iter().take(shift).sum::<usize>();
                    // The earlier horizon's last interval, for intervals a window gains.
                    let last = old_counts.last().map(|&c| {
                        let at = from + old_counts.iter().sum::<usize>() - c;
                        (c, at)
                    });
                    let mut new_at = to;
                    for (j, &count) in new_counts.iter().enumerate() {
                        match old_counts.get(j + shift) {
                            Some(&c) if c == count => {
                                out[new_at..new_at + count]
                                    .copy_from_slice(&lambda[old_at..old_at + count]);
                                old_at += c;
                            }
                            Some(&c) if lenient => old_at += c,
                            Some(_) => return None,
                            None => {
                                if let Some((c, at)) = last
                                    && c == count
                                {
                                    out[new_at..new_at + count]
                                        .copy_from_slice(&lambda[at..at + count]);
                                }
                            }
                        }
                        new_at += count;
                    }
                }
                _ if lenient => {}
                _ => return None,
            }
        }
        Some(out)
    }
}

fn check_finite(values: &[f64], what: &str) -> Result<(), EvalError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(EvalError(format!("{what} is not finite")))
    }
}

impl NlpProblem for DcmNlp {
    fn num_variables(&self) -> usize {
        self.start.len()
    }
    fn num_constraints(&self) -> usize {
        *self.row_offsets.last().expect("offsets end with the total")
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.lower);
        upper.copy_from_slice(&self.upper);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for (i, c) in self.constraints.iter().enumerate() {
            let rows = self.row_offsets[i]..self.row_offsets[i + 1];
            c.bounds(&mut lower[rows.clone()], &mut upper[rows]);
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let value: f64 = self.costs.iter().map(|c| c.value(x)).sum();
        check_finite(&[value], "the objective")?;
        Ok(value)
    }
    fn objective_gradient(&mut self, x: &[f64], gradient: &mut [f64]) -> Result<(), EvalError> {
        gradient.fill(0.0);
        for c in &self.costs {
            c.add_gradient(x, gradient);
        }
        check_finite(gradient, "the objective gradient")
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        for (i, c) in self.constraints.iter().enumerate() {
            c.values(x, &mut g[self.row_offsets[i]..self.row_offsets[i + 1]]);
        }
        check_finite(g, "a constraint")
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.constraints
            .iter()
            .zip(&self.row_offsets)
            .flat_map(|(c, &offset)| {
                c.jacobian_structure()
                    .into_iter()
                    .map(move |(r, col)| (offset + r, col))
            })
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        for (i, c) in self.constraints.iter().enumerate() {
            c.jacobian_values(
                x,
                &mut values[self.jacobian_offsets[i]..self.jacobian_offsets[i + 1]],
            );
        }
        check_finite(values, "a Jacobian entry")
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian.clone()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        objective_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        values.fill(0.0);
        let mut maps = self.hessian_maps.iter();
        for c in &self.costs {
            let map = maps.next().expect("one map per set");
            let local = &mut self.scratch[..map.len()];
            c.hessian_values(x, objective_factor, local);
            for (v, &at) in local.iter().zip(map) {
                values[at] += v;
            }
        }
        for (i, c) in self.constraints.iter().enumerate() {
            let map = maps.next().expect("one map per set");
            let local = &mut self.scratch[..map.len()];
            c.hessian_values(
                x,
                &lambda[self.row_offsets[i]..self.row_offsets[i + 1]],
                local,
            );
            for (v, &at) in local.iter().zip(map) {
                values[at] += v;
            }
        }
        check_finite(values, "a Hessian entry")
    }
}
