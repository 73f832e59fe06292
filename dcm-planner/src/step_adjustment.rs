//! The step-adjustment part of one replan (spec §12): which contacts may move, their
//! displacement variables and boxes, the supports of the intervals they stand in, and how the
//! DCM reference moves with them.
//!
//! A contact may move when it activates after the replan's start, stands in an interval of
//! the replan's window and its box is not pinned; every other contact stays where it is
//! (landed, or as the plan in force put it). Displacements are in the contact's foot frame,
//! from the position as written.

use crate::geometry::SupportRegion;
use crate::plan::{AdjustmentBox, ContactId, Plan, TIME_EPSILON, TimeGrid};
use crate::reference::DcmReference;
use crate::transcription::constraints::{DisplacedInterval, DisplacedSupport, SupportSole};

/// A contact that may move in this replan.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Adjustable {
    pub id: ContactId,
    /// Its place in [`Plan::contact_ids`] (and in the displacements).
    pub number: usize,
    /// Index of its `dx` in the NLP (`dy` follows).
    pub variable: usize,
    pub bounds: AdjustmentBox,
    /// Where the solve starts: the plan in force's displacement.
    pub start: [f64; 2],
}

/// The step adjustment of one replan's NLP.
#[derive(Debug, Clone)]
pub(crate) struct StepAdjustmentProblem {
    /// The displacement of every contact ([`Plan::contact_ids`] order) that this replan
    /// keeps: the adjustable ones are at zero here, their variables add to it.
    pub fixed: Vec<[f64; 2]>,
    /// The plan with the fixed displacements applied and the adjustable contacts as written.
    pub base: Plan,
    pub adjustable: Vec<Adjustable>,
    pub intervals: Vec<DisplacedInterval>,
    /// Per adjustable variable (`dx`, `dy` of each contact in turn): `∂ξ*_k/∂d` at each node.
    pub sensitivity: Vec<Vec<[f64; 3]>>,
    pub weight: f64,
    /// The first displacement variable (the node variables' end).
    first_variable: usize,
    /// The displaced-support set's mixing variables `(interval, first, soles)`, once the NLP
    /// is built.
    pub mixing: Vec<(usize, usize, usize)>,
}

impl StepAdjustmentProblem {
    /// The adjustment of a replan on `grid` (the window, its nodes at `node_times`) starting
    /// at `t_start`, with the contacts displaced by `displacements` so far; its variables
    /// from index `first_variable` on. `None` when no contact may move.
    pub fn new(
        plan: &Plan,
        displacements: &[[f64; 2]],
        grid: &TimeGrid,
        node_times: &[f64],
        t_start: f64,
        first_variable: usize,
    ) -> Option<Self> {
        let ids = plan.contact_ids();
        let in_window = |id: ContactId| {
            let c = plan.contact(id);
            c.activation < grid.end - TIME_EPSILON && c.deactivation > grid.start + TIME_EPSILON
        };
        let mut adjustable = Vec::new();
        let mut fixed = displacements.to_vec();
        for (i, &id) in ids.iter().enumerate() {
            let bounds = plan.adjustment_box(id);
            if plan.contact(id).activation > t_start + TIME_EPSILON
                && in_window(id)
                && !bounds.is_pinned()
            {
                let d = displacements[i];
                adjustable.push(Adjustable {
                    id,
                    number: i,
                    variable: first_variable + 2 * adjustable.len(),
                    bounds,
                    start: [
                        d[0].clamp(bounds.x[0], bounds.x[1]),
                        d[1].clamp(bounds.y[0], bounds.y[1]),
                    ],
                });
                fixed[i] = [0.0, 0.0];
            }
        }
        if adjustable.is_empty() {
            return None;
        }
        let base = plan.displaced(&fixed);
        let intervals = (0..grid.intervals)
            .filter_map(|k| displaced_interval(&base, grid, k, &adjustable))
            .collect();
        let sensitivity = reference_sensitivity(&base, &adjustable, node_times);
        Some(Self {
            fixed,
            base,
            adjustable,
            intervals,
            sensitivity,
            weight: plan.step_adjustment_or_default().weight,
            first_variable,
            mixing: Vec::new(),
        })
    }

    /// The first displacement variable.
    pub fn first_variable(&self) -> usize {
        self.first_variable
    }

    /// One past the displacement variables.
    pub fn displacements_end(&self) -> usize {
        self.adjustable.last().map_or(0, |a| a.variable + 2)
    }

    /// The index of each adjustable contact's `dx`.
    pub fn variables(&self) -> Vec<usize> {
        self.adjustable.iter().map(|a| a.variable).collect()
    }

    /// Every variable of the displacements, `dx` and `dy` in turn.
    pub fn sensitivity_variables(&self) -> Vec<usize> {
        self.adjustable
            .iter()
            .flat_map(|a| [a.variable, a.variable + 1])
            .collect()
    }

    /// The intervals the displaced-support set owns.
    pub fn nodes(&self) -> Vec<usize> {
        self.intervals.iter().map(|i| i.node).collect()
    }

    /// Bounds and start of the displacement variables (the box; the plan in force's
    /// displacement) and of `set`'s mixing variables (`λ_j ∈ [0, 1]` from `1/m`, `w_j` at
    /// `λ_j` times the centre of the displaced sole `j`).
    pub fn initial_guess(
        &self,
        set: &DisplacedSupport,
        lower: &mut [f64],
        upper: &mut [f64],
        start: &mut [f64],
    ) {
        for a in &self.adjustable {
            for (i, ([lo, hi], d)) in [a.bounds.x, a.bounds.y]
                .into_iter()
                .zip(a.start)
                .enumerate()
            {
                (lower[a.variable + i], upper[a.variable + i]) = (lo, hi);
                start[a.variable + i] = d;
            }
        }
        for (&(node, first, count), interval) in set
            .mixing()
            .iter()
            .zip(self.intervals.iter().filter(|i| i.soles.len() > 1))
        {
            debug_assert_eq!(node, interval.node);
            let share = 1.0 / count as f64;
            for (j, sole) in interval.soles.iter().enumerate() {
                let mut centre = sole.centre;
                if let Some((d, yaw)) = sole.displacement {
                    let (s, c) = yaw.sin_cos();
                    centre[0] += c * start[d] - s * start[d + 1];
                    centre[1] += s * start[d] + c * start[d + 1];
                }
                let at = first + 3 * j;
                start[at] = share * centre[0];
                start[at + 1] = share * centre[1];
                (lower[at + 2], upper[at + 2], start[at + 2]) = (0.0, 1.0, share);
            }
        }
    }

    /// The displacement of every contact that the solution `x` puts them at.
    pub fn displacements(&self, x: &[f64]) -> Vec<[f64; 2]> {
        let mut out = self.fixed.clone();
        for a in &self.adjustable {
            out[a.number] = [x[a.variable], x[a.variable + 1]];
        }
        out
    }
}

/// Interval `k`'s support when one of its contacts may move.
fn displaced_interval(
    base: &Plan,
    grid: &TimeGrid,
    k: usize,
    adjustable: &[Adjustable],
) -> Option<DisplacedInterval> {
    let contacts = base.interval_contacts(grid, k);
    let moves = |c: &crate::plan::Contact| {
        adjustable
            .iter()
            .find(|a| std::ptr::eq(base.contact(a.id), c))
    };
    if !contacts.iter().any(|(_, c)| moves(c).is_some()) {
        return None;
    }
    let soles = contacts
        .iter()
        .filter_map(|(foot, c)| {
            let corners = c.sole_corners(&base.support_sole(foot)?);
            let region = SupportRegion::from_soles(&[corners])?;
            let centre = region.centre();
            let SupportRegion::Planar { edges, .. } = region else {
                return None;
            };
            Some(SupportSole {
                edges: edges
                    .iter()
                    .map(|e| ([e.normal[0], e.normal[1]], e.offset))
                    .collect(),
                height: c.position[2],
                centre: [centre[0], centre[1]],
                displacement: moves(c).map(|a| (a.variable, c.yaw)),
            })
        })
        .collect();
    Some(DisplacedInterval { node: k, soles })
}

/// `∂ξ*(t)/∂d` at each of `node_times`, per displacement variable: the reference is a spline
/// linear in its knots and the knots are linear in the contacts' positions, so a unit
/// displacement's change is the derivative, exactly (up to round-off). A plan with its own
/// `dcm_reference` does not move it.
fn reference_sensitivity(
    base: &Plan,
    adjustable: &[Adjustable],
    node_times: &[f64],
) -> Vec<Vec<[f64; 3]>> {
    let zero = || vec![[0.0; 3]; node_times.len()];
    if base.dcm_reference.is_some() {
        return adjustable.iter().flat_map(|_| [zero(), zero()]).collect();
    }
    let at = |plan: &Plan| -> Vec<[f64; 3]> {
        let r = DcmReference::for_plan(plan).expect("validated");
        node_times.iter().map(|&t| r.position(t)).collect()
    };
    let reference = at(base);
    let ids = base.contact_ids();
    let mut out = Vec::with_capacity(2 * adjustable.len());
    for a in adjustable {
        for unit in [[1.0, 0.0], [0.0, 1.0]] {
            let mut d = vec![[0.0; 2]; ids.len()];
            d[a.number] = unit;
            let moved = at(&base.displaced(&d));
            out.push(
                moved
                    .iter()
                    .zip(&reference)
                    .map(|(m, r)| std::array::from_fn(|j| m[j] - r[j]))
                    .collect(),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios;

    /// The tracking cost's `ξ*(0) + G d` is the reference of the plan with the contacts
    /// moved by `d`, at every node, for any `d` (the knots are linear in `d`, the spline in
    /// the knots), turned feet and stairs included.
    #[test]
    fn the_reference_moves_with_the_displacements_exactly() {
        let mut turning = scenarios::Walk {
            steps: 4,
            yaw_per_step: 0.3,
            ..scenarios::Walk::default()
        }
        .plan();
        turning.sampling_time = 0.05;
        for plan in [turning, scenarios::paper_stairs()] {
            let grid = plan.grid().unwrap();
            let times: Vec<f64> = (0..=grid.intervals).map(|k| grid.time(k)).collect();
            let ids = plan.contact_ids();
            let mut landed = vec![[0.0; 2]; ids.len()];
            landed[0] = [0.01, -0.02];
            let a = StepAdjustmentProblem::new(
                &plan,
                &landed,
                &grid,
                &times,
                0.5,
                8 * grid.intervals + 4,
            )
            .expect("contacts activate after 0.5 s");
            assert!(a.adjustable.len() >= 2);
            let base = DcmReference::for_plan(&a.base).unwrap();
            let mut d = a.fixed.clone();
            let mut values = Vec::new();
            for (j, adj) in a.adjustable.iter().enumerate() {
                let i = ids.iter().position(|&id| id == adj.id).unwrap();
                d[i] = [0.03 * (j as f64 + 1.0), -0.04 + 0.01 * j as f64];
                values.extend(d[i]);
            }
            let moved = DcmReference::for_plan(&plan.displaced(&d)).unwrap();
            let mut worst: f64 = 0.0;
            for (k, &t) in times.iter().enumerate() {
                let predicted: [f64; 3] = std::array::from_fn(|c| {
                    base.position(t)[c]
                        + a.sensitivity
                            .iter()
                            .zip(&values)
                            .map(|(s, v)| s[k][c] * v)
                            .sum::<f64>()
                });
                let actual = moved.position(t);
                for (p, m) in predicted.iter().zip(actual) {
                    worst = worst.max((p - m).abs());
                }
            }
            assert!(worst < 1e-12, "the linear model is off by {worst:e}");
            // And the displacements move it (the test is not vacuous).
            let apart = (0..times.len())
                .map(|k| (moved.position(times[k])[0] - base.position(times[k])[0]).abs())
                .fold(0.0, f64::max);
            assert!(apart > 0.01);
        }
    }
}
