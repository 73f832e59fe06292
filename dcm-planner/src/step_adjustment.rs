//! The step-adjustment part of one replan: which contacts may move, their displacement
//! variables and boxes, the supports of the intervals they stand in, the pairs of soles
//! kept apart, and the price of moving.
//!
//! A contact may move when it activates after the replan's start, stands in an interval of
//! the replan's window, and its box, narrowed by how fast a foot may be moved before it
//! lands, leaves it room; every other contact stays where it is (landed, or as the plan in
//! force put it). Displacements are in the contact's foot frame, from the position as
//! written. The DCM reference does not follow the displacements (moving its knots with `d`
//! would reward moving the feet towards the DCM): it is the reference of the contacts that
//! stay where they are, the adjustable ones as written, and moves only with a contact that
//! has landed.

use crate::geometry::{SupportRegion, widest_gap};
use crate::plan::{AdjustmentBox, ContactId, Plan, TIME_EPSILON, TimeGrid};
use crate::transcription::constraints::{
    ClearanceRow, DisplacedInterval, DisplacedSupport, Split, SupportSole, TimingRow,
};

/// The variables of each adjustable contact: `dx, dy`, then `d⁺x, d⁺y, d⁻x, d⁻y`.
pub(crate) const VARIABLES_PER_CONTACT: usize = 6;

/// A contact that may move in this replan.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Adjustable {
    pub id: ContactId,
    /// Its place in [`Plan::contact_ids`] (and in the displacements).
    pub number: usize,
    /// Index of its `dx` in the NLP (`dy` follows, then the split parts).
    pub variable: usize,
    /// Its box, narrowed to what the largest speed allows from the plan in force's
    /// displacement.
    pub bounds: AdjustmentBox,
    /// Where the solve starts: the plan in force's displacement.
    pub start: [f64; 2],
}

impl Adjustable {
    /// The splits `d = d⁺ − d⁻` of its two axes.
    fn splits(&self) -> [Split; 2] {
        let v = self.variable;
        [0, 1].map(|axis| Split {
            value: v + axis,
            plus: v + 2 + axis,
            minus: v + 4 + axis,
        })
    }
}

/// The variables of each contact whose activation may move: `τ`, then `τ⁺, τ⁻`.
pub(crate) const TIMING_VARIABLES: usize = 3;

/// A `τ` the solver returns within this of zero (s) is none: the exact penalty holds it at
/// zero up to the interior point's last few nanoseconds (2.4e-9 s measured), and a time moved
/// by those would take the plan in force's nodes off the grid for nothing. Well inside the
/// 1e-6 s an undisturbed `τ` may be off. Divided by `max_speed` (when above 1 m/s) and by
/// the number of `τ`, so that the speed rows, met at the solver's `τ`, stay within 1e-7 m at
/// the applied ones; the dynamics and phases at the applied times stay well within the
/// check's tolerance too.
const NO_MOVE: f64 = 1e-7;

/// `τ` as the replan applies it: zero within `no_move`.
fn applied(tau: f64, no_move: f64) -> f64 {
    if tau.abs() > no_move { tau } else { 0.0 }
}

/// The contacts landing at one instant whose activation may move in this replan (step
/// timing), the phases after it with it: contacts landing together move together, by one
/// `τ`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Timed {
    pub members: Vec<ContactId>,
    /// Their activation in the plan in force, s.
    pub activation: f64,
    /// Index of their `τ` in the NLP (`τ⁺`, `τ⁻` follow).
    pub variable: usize,
    /// `[earlier, later]` left to them all (the plan's bounds less what earlier replans
    /// moved them).
    pub bounds: [f64; 2],
}

impl Timed {
    fn split(&self) -> Split {
        Split {
            value: self.variable,
            plus: self.variable + 1,
            minus: self.variable + 2,
        }
    }
}

/// What a replan's step adjustment is told by its replanner.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AdjustmentStart<'a> {
    /// Every contact's displacement under the plan in force ([`Plan::contact_ids`] order).
    pub displacements: &'a [[f64; 2]],
    /// The replan's instant, s.
    pub t_start: f64,
    /// A contact landing sooner than this after `t_start` (s: a control period) stays where
    /// the plan in force puts it.
    pub landing_lock: f64,
    /// The first index after the node variables.
    pub first_variable: usize,
    /// Every contact's own `τ` summed over earlier replans (s, [`Plan::contact_ids`] order;
    /// its activation moved by these and by those of the contacts before it).
    pub timing_in_force: &'a [f64],
    /// Whether this replan may move times at all: only one that starts off the plan in
    /// force (a disturbance) does.
    pub may_retime: bool,
}

/// The step adjustment of one replan's NLP.
#[derive(Debug, Clone)]
pub(crate) struct StepAdjustmentProblem {
    /// Every contact's displacement under the plan in force, before this replan.
    pub in_force: Vec<[f64; 2]>,
    /// The displacement of every contact ([`Plan::contact_ids`] order) that this replan
    /// keeps: the adjustable ones are at zero here, their variables add to it.
    pub fixed: Vec<[f64; 2]>,
    /// The plan with the fixed displacements applied and the adjustable contacts as written.
    pub base: Plan,
    pub adjustable: Vec<Adjustable>,
    pub intervals: Vec<DisplacedInterval>,
    /// One row per pair of soles of different feet on the ground together, one of which
    /// may move.
    pub clearance: Vec<ClearanceRow>,
    pub weight: f64,
    /// [`AdjustmentStart::t_start`] and [`AdjustmentStart::landing_lock`], for the check.
    pub t_start: f64,
    pub landing_lock: f64,
    /// The first displacement variable (the node variables' end).
    first_variable: usize,
    /// The contacts whose activation may move (after the displacement variables).
    pub timed: Vec<Timed>,
    /// Per interval, its length's timing terms `(τ variable, coefficient)`.
    pub interval_timing: Vec<Vec<(usize, f64)>>,
    /// Per node, its time's shift's terms.
    pub node_timing: Vec<Vec<(usize, f64)>>,
    /// The planned node times.
    pub node_times: Vec<f64>,
    /// The phase and speed rows ([`crate::transcription::constraints::StepTiming`]).
    pub timing_rows: Vec<TimingRow>,
    pub timing_weight: f64,
    /// A `τ` within this of zero is applied as none (s; see [`NO_MOVE`]).
    no_move: f64,
    /// The displaced-support set's mixing variables `(interval, first, soles)`, once the NLP
    /// is built.
    pub mixing: Vec<(usize, usize, usize)>,
}

impl StepAdjustmentProblem {
    /// The adjustment of a replan on `grid` (the window) from `start`. `None` when no
    /// contact may move.
    pub fn new(plan: &Plan, grid: &TimeGrid, start: AdjustmentStart) -> Option<Self> {
        let ids = plan.contact_ids();
        let settings = plan.step_adjustment_or_default();
        let in_window = |id: ContactId| {
            let c = plan.contact(id);
            c.activation < grid.end - TIME_EPSILON && c.deactivation > grid.start + TIME_EPSILON
        };
        let timing_on = settings.moves_timing() && start.may_retime;
        let timing_bounds = |i: usize| {
            let s = start.timing_in_force.get(i).copied().unwrap_or(0.0);
            [
                (settings.timing[0] - s).min(0.0),
                (settings.timing[1] - s).max(0.0),
            ]
        };
        // A contact not yet on the ground, landing in the window and not within the landing
        // lock, may move in time (if its bounds, and those of the contacts landing with it,
        // leave it room). Variables are numbered once the displacements' are known.
        let may_land_at_another_time = |id: ContactId| {
            let c = plan.contact(id);
            let ahead = c.activation - start.t_start;
            timing_on
                && ahead > TIME_EPSILON
                && ahead >= start.landing_lock - TIME_EPSILON
                && c.activation < grid.end - TIME_EPSILON
        };
        let mut timed = timed_groups(plan, &ids, may_land_at_another_time, timing_bounds);
        let mut adjustable = Vec::new();
        let mut fixed = start.displacements.to_vec();
        for (i, &id) in ids.iter().enumerate() {
            let ahead = plan.contact(id).activation - start.t_start;
            if ahead <= TIME_EPSILON || !in_window(id) {
                continue;
            }
            let d = start.displacements[i];
            let locked = ahead < start.landing_lock - TIME_EPSILON;
            // With step timing the landing may come later, by its own τ and those of the
            // landings before it: the box is what the latest landing reaches, the speed rows
            // hold it to the landing chosen.
            let latest = if locked {
                0.0
            } else {
                let activation = plan.contact(id).activation;
                ahead
                    + timed
                        .iter()
                        .filter(|g| g.activation <= activation + TIME_EPSILON)
                        .map(|g| g.bounds[1])
                        .sum::<f64>()
            };
            let bounds = reachable(plan.adjustment_box(id), d, settings.max_speed, latest);
            if bounds.x[0] == bounds.x[1] && bounds.y[0] == bounds.y[1] {
                // No room to move: it stays where the plan in force (clamped to its box) has it.
                fixed[i] = [bounds.x[0], bounds.y[0]];
                continue;
            }
            adjustable.push(Adjustable {
                id,
                number: i,
                variable: start.first_variable + VARIABLES_PER_CONTACT * adjustable.len(),
                bounds,
                start: [
                    d[0].clamp(bounds.x[0], bounds.x[1]),
                    d[1].clamp(bounds.y[0], bounds.y[1]),
                ],
            });
            fixed[i] = [0.0, 0.0];
        }
        let displacements_end = start.first_variable + VARIABLES_PER_CONTACT * adjustable.len();
        for (n, g) in timed.iter_mut().enumerate() {
            g.variable = displacements_end + TIMING_VARIABLES * n;
        }
        if adjustable.is_empty() && timed.is_empty() {
            return None;
        }
        let base = plan.displaced(&fixed);
        let intervals = (0..grid.intervals)
            .filter_map(|k| displaced_interval(&base, grid, k, &adjustable))
            .collect();
        let clearance = clearance_rows(plan, &fixed, &adjustable, settings.clearance);
        let warp = Warp::new(plan, grid, start.t_start, &timed);
        let node_times: Vec<f64> = (0..=grid.intervals)
            .map(|k| if k == 0 { start.t_start } else { grid.time(k) })
            .collect();
        let node_timing: Vec<Vec<(usize, f64)>> =
            node_times.iter().map(|&t| warp.terms(t)).collect();
        let interval_timing = node_timing
            .windows(2)
            .map(|w| difference(&w[1], &w[0]))
            .collect();
        let mut timing_rows = warp.phase_rows(
            plan,
            grid.step,
            start.t_start,
            start.landing_lock.max(grid.step / 4.0),
        );
        for a in &adjustable {
            // A landing moves by its own τ and by those of the landings before it.
            let activation = plan.contact(a.id).activation;
            let shift = warp.terms(activation);
            if shift.is_empty() {
                continue;
            }
            let ahead = activation - start.t_start;
            let v = settings.max_speed;
            for axis in 0..2 {
                let d0 = start.displacements[a.number][axis];
                for sign in [1.0, -1.0] {
                    // v (Δ + Σ τ) − sign (d − d₀) ≥ 0.
                    let mut terms: Vec<(usize, f64)> =
                        shift.iter().map(|&(j, c)| (j, v * c)).collect();
                    terms.push((a.variable + axis, -sign));
                    timing_rows.push(TimingRow {
                        terms,
                        lower: -v * ahead - sign * d0,
                    });
                }
            }
        }
        // A speed row sums the τ of every landing up to its own.
        let no_move = NO_MOVE / (settings.max_speed.max(1.0) * timed.len().max(1) as f64);
        Some(Self {
            in_force: start.displacements.to_vec(),
            fixed,
            base,
            adjustable,
            intervals,
            clearance,
            weight: settings.weight,
            t_start: start.t_start,
            landing_lock: start.landing_lock,
            first_variable: start.first_variable,
            mixing: Vec::new(),
            timed,
            interval_timing,
            node_timing,
            node_times,
            timing_rows,
            timing_weight: settings.timing_weight,
            no_move,
        })
    }

    /// The splits `τ = τ⁺ − τ⁻` of the timing variables.
    pub fn timing_splits(&self) -> Vec<Split> {
        self.timed.iter().map(Timed::split).collect()
    }

    /// Every contact's own `τ` at the solution `x` ([`Plan::contact_ids`] order; 0 for the
    /// contacts that may not move in time).
    pub fn taus(&self, plan: &Plan, x: &[f64]) -> Vec<f64> {
        plan.contact_ids()
            .into_iter()
            .map(|id| {
                self.timed
                    .iter()
                    .find(|t| t.members.contains(&id))
                    .map_or(0.0, |t| applied(x[t.variable], self.no_move))
            })
            .collect()
    }

    /// Every node's time at the solution `x`.
    pub fn node_times_at(&self, x: &[f64]) -> Vec<f64> {
        self.node_times
            .iter()
            .zip(&self.node_timing)
            .map(|(&t, terms)| {
                let shift: f64 = terms
                    .iter()
                    .map(|&(j, c)| c * applied(x[j], self.no_move))
                    .sum();
                crate::plan::round_time(t + shift)
            })
            .collect()
    }

    /// The shift of every contact's activation and deactivation ([`Plan::contact_ids`]
    /// order) at the solution `x`, relative to `plan` (the plan in force the problem was
    /// built on): every event moves with the activations not after it, the plan's end
    /// does not.
    pub fn time_shifts(&self, plan: &Plan, x: &[f64]) -> Vec<[f64; 2]> {
        let end = plan.grid().map_or(f64::INFINITY, |g| g.end);
        let shift = |e: f64| {
            if e >= end - TIME_EPSILON {
                return 0.0;
            }
            self.timed
                .iter()
                .filter(|t| t.activation <= e + TIME_EPSILON)
                // Undisturbed, the times stay as the plan in force has them, bit for bit.
                .map(|t| applied(x[t.variable], self.no_move))
                .sum()
        };
        plan.contact_ids()
            .into_iter()
            .map(|id| {
                let c = plan.contact(id);
                [shift(c.activation), shift(c.deactivation)]
            })
            .collect()
    }

    /// One past the displacement and timing variables.
    pub fn displacements_end(&self) -> usize {
        self.first_variable
            + VARIABLES_PER_CONTACT * self.adjustable.len()
            + TIMING_VARIABLES * self.timed.len()
    }

    /// The split of every displacement, contact by contact, `x` then `y`.
    pub fn splits(&self) -> Vec<Split> {
        self.adjustable
            .iter()
            .flat_map(Adjustable::splits)
            .collect()
    }

    /// The intervals the displaced-support set owns.
    pub fn nodes(&self) -> Vec<usize> {
        self.intervals.iter().map(|i| i.node).collect()
    }

    /// Bounds and start of the displacement variables (the box; the plan in force's
    /// displacement, split into its parts, `d⁺, d⁻ ≥ 0`) and of `set`'s mixing variables
    /// (`λ_j ∈ [0, 1]` from `1/m`, `w_j` at `λ_j` times the centre of the displaced sole `j`).
    pub fn initial_guess(
        &self,
        set: &DisplacedSupport,
        lower: &mut [f64],
        upper: &mut [f64],
        start: &mut [f64],
    ) {
        for a in &self.adjustable {
            for (split, ([lo, hi], d)) in a
                .splits()
                .into_iter()
                .zip([a.bounds.x, a.bounds.y].into_iter().zip(a.start))
            {
                (lower[split.value], upper[split.value], start[split.value]) = (lo, hi, d);
                // A contact moved earlier may reach only one side of where it was written:
                // then one part is zero (`d⁺ ≥ 0`, `d⁻ ≥ 0` with `d = d⁺ − d⁻` still hold).
                (lower[split.plus], upper[split.plus], start[split.plus]) =
                    (0.0, hi.max(0.0), d.max(0.0));
                (lower[split.minus], upper[split.minus], start[split.minus]) =
                    (0.0, (-lo).max(0.0), (-d).max(0.0));
            }
        }
        for t in &self.timed {
            let s = t.split();
            let [lo, hi] = t.bounds;
            (lower[s.value], upper[s.value], start[s.value]) = (lo, hi, 0.0);
            (lower[s.plus], upper[s.plus], start[s.plus]) = (0.0, hi, 0.0);
            (lower[s.minus], upper[s.minus], start[s.minus]) = (0.0, -lo, 0.0);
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

/// The contacts that may land at another time (`may_move`), grouped by their activation:
/// one `τ` per group, its bounds those left to every member (`bounds` of a contact's index).
/// A group whose bounds leave no room stays (its members move with the landings before them
/// only). Their variables are numbered by the caller.
fn timed_groups(
    plan: &Plan,
    ids: &[ContactId],
    may_move: impl Fn(ContactId) -> bool,
    bounds: impl Fn(usize) -> [f64; 2],
) -> Vec<Timed> {
    let mut groups: Vec<Timed> = Vec::new();
    for (i, &id) in ids.iter().enumerate().filter(|&(_, &id)| may_move(id)) {
        let activation = plan.contact(id).activation;
        let b = bounds(i);
        match groups
            .iter_mut()
            .find(|g| (g.activation - activation).abs() <= TIME_EPSILON)
        {
            Some(g) => {
                g.members.push(id);
                g.bounds = [g.bounds[0].max(b[0]), g.bounds[1].min(b[1])];
            }
            None => groups.push(Timed {
                members: vec![id],
                activation,
                variable: 0,
                bounds: b,
            }),
        }
    }
    groups.retain(|g| g.bounds != [0.0, 0.0]);
    groups
}

/// The part of `bounds` (foot frame) that a contact displaced by `d` now may reach at
/// `max_speed` in `ahead` seconds, per axis; `d` itself (clamped to the box) when there is
/// none. Never empty: `d`, clamped, lies in both.
fn reachable(bounds: AdjustmentBox, d: [f64; 2], max_speed: f64, ahead: f64) -> AdjustmentBox {
    let reach = max_speed * ahead;
    let axis = |[lo, hi]: [f64; 2], d: f64| {
        let d = d.clamp(lo, hi);
        [(d - reach).max(lo), (d + reach).min(hi)]
    };
    AdjustmentBox {
        x: axis(bounds.x, d[0]),
        y: axis(bounds.y, d[1]),
    }
}

/// The clearance rows (see [`crate::transcription::constraints::SoleClearance`]): one per
/// pair of contacts of different feet on the ground together of which one may move, along
/// the axis that separates their soles as written, keeping `min(gap_written, clearance)`.
fn clearance_rows(
    plan: &Plan,
    fixed: &[[f64; 2]],
    adjustable: &[Adjustable],
    clearance: f64,
) -> Vec<ClearanceRow> {
    let ids = plan.contact_ids();
    let moving = |i: usize| adjustable.iter().find(|a| a.number == i);
    let mut rows = Vec::new();
    for a in adjustable {
        for (j, &other) in ids.iter().enumerate() {
            // A pair of two adjustable contacts once, from the first of them.
            if moving(j).is_some_and(|b| b.number < a.number) {
                continue;
            }
            if plan.down_together(a.id, other).is_none() {
                continue;
            }
            let (n, gap) = widest_gap(&plan.footprint(other), &plan.footprint(a.id));
            // The gap grows with `n·R_a d_a` (`a` beyond `other` along `n`) and shrinks with
            // `n·R_other d_other`.
            let along = |id: ContactId| {
                let c = plan.contact(id);
                c.frame_displacement(n)
            };
            let mut terms = Vec::new();
            let mut lower = gap.min(clearance) - gap;
            for (id, number, sign) in [(a.id, a.number, 1.0), (other, j, -1.0)] {
                let m = along(id);
                match moving(number) {
                    Some(b) => {
                        terms.push((b.variable, sign * m[0]));
                        terms.push((b.variable + 1, sign * m[1]));
                    }
                    None => lower -= sign * (m[0] * fixed[number][0] + m[1] * fixed[number][1]),
                }
            }
            terms.retain(|&(_, c)| c != 0.0);
            rows.push(ClearanceRow { terms, lower });
        }
    }
    rows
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

/// `a − b` of two sparse term lists, without the terms that cancel.
fn difference(a: &[(usize, f64)], b: &[(usize, f64)]) -> Vec<(usize, f64)> {
    let mut out: Vec<(usize, f64)> = a.to_vec();
    for &(j, c) in b {
        match out.iter_mut().find(|(i, _)| *i == j) {
            Some(e) => e.1 -= c,
            None => out.push((j, -c)),
        }
    }
    out.retain(|&(_, c)| c.abs() > 1e-15);
    out
}

/// The map from planned to shifted time over a replan: piecewise linear between the
/// replan's start (fixed), the plan's events after it (each moved by the `τ` of every timed
/// activation not after it) and the plan's end (fixed), so that the intervals inside a
/// phase scale with its duration.
struct Warp {
    /// `(time, its shift's terms)`, in time order, from the replan's start to the plan's end.
    knots: Vec<(f64, Vec<(usize, f64)>)>,
}

impl Warp {
    fn new(plan: &Plan, grid: &TimeGrid, t_start: f64, timed: &[Timed]) -> Self {
        let end = plan.grid().map_or(grid.end, |g| g.end);
        let mut events: Vec<f64> = plan
            .contacts()
            .flat_map(|(_, c)| [c.activation, c.deactivation])
            .filter(|&e| e > t_start + TIME_EPSILON && e < end - TIME_EPSILON)
            .collect();
        events.sort_by(f64::total_cmp);
        events.dedup_by(|a, b| (*a - *b).abs() <= TIME_EPSILON);
        let shift = |e: f64| -> Vec<(usize, f64)> {
            timed
                .iter()
                .filter(|t| t.activation <= e + TIME_EPSILON)
                .map(|t| (t.variable, 1.0))
                .collect()
        };
        let mut knots = vec![(t_start, Vec::new())];
        knots.extend(events.into_iter().map(|e| (e, shift(e))));
        knots.push((end, Vec::new()));
        Self { knots }
    }

    /// The terms of the shift of planned time `t` (none before the start or after the end).
    fn terms(&self, t: f64) -> Vec<(usize, f64)> {
        let Some(i) = self
            .knots
            .windows(2)
            .position(|w| t >= w[0].0 - TIME_EPSILON && t <= w[1].0 + TIME_EPSILON)
        else {
            return Vec::new();
        };
        let ((a, sa), (b, sb)) = (&self.knots[i], &self.knots[i + 1]);
        let f = ((t - a) / (b - a)).clamp(0.0, 1.0);
        let mut out: Vec<(usize, f64)> = sa.iter().map(|&(j, c)| (j, c * (1.0 - f))).collect();
        for &(j, c) in sb {
            match out.iter_mut().find(|(i, _)| *i == j) {
                Some(e) => e.1 += c * f,
                None => out.push((j, c * f)),
            }
        }
        out.retain(|&(_, c)| c.abs() > 1e-15);
        out
    }

    /// One row per phase whose duration the shifts change: at least `min(duration, δt)`;
    /// the first, from the replan's start, also keeps `min(left, least_left)` left.
    fn phase_rows(&self, plan: &Plan, step: f64, t_start: f64, least_left: f64) -> Vec<TimingRow> {
        let began = plan
            .contacts()
            .flat_map(|(_, c)| [c.activation, c.deactivation])
            .filter(|&e| e <= t_start + TIME_EPSILON)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut rows = Vec::new();
        for (i, w) in self.knots.windows(2).enumerate() {
            let ((a, sa), (b, sb)) = (&w[0], &w[1]);
            let terms = difference(sb, sa);
            if terms.is_empty() {
                continue;
            }
            let length = b - a;
            let whole = if i == 0 { b - began.min(*a) } else { length };
            let mut lower = whole.min(step) - whole;
            if i == 0 {
                lower = lower.max(length.min(least_left) - length);
            }
            rows.push(TimingRow { terms, lower });
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The speed limit narrows the box around the plan in force's displacement, never
    /// beyond the box, and pins a contact with no time left.
    #[test]
    fn a_foot_reaches_what_its_speed_allows_within_its_box() {
        let b = AdjustmentBox {
            x: [-0.15, 0.15],
            y: [-0.08, 0.08],
        };
        let r = reachable(b, [0.1, 0.0], 1.0, 0.02);
        assert_eq!(r.x, [0.1 - 0.02, 0.1 + 0.02]);
        assert_eq!(r.y, [-0.02, 0.02]);
        let r = reachable(b, [0.14, -0.07], 1.0, 0.3);
        assert_eq!((r.x, r.y), ([-0.15, 0.15], [-0.08, 0.08]));
        let r = reachable(b, [0.05, 0.01], 1.0, 0.0);
        assert_eq!((r.x, r.y), ([0.05, 0.05], [0.01, 0.01]));
    }

    /// A trot's diagonal pairs land together: one `τ` per pair (two, one per foot, would
    /// move the pair by their sum, up to twice the bounds), and the speed rows of a later
    /// landing count the `τ` of the pair before it (its touchdown moves with them).
    #[test]
    fn contacts_landing_together_share_one_tau_and_later_landings_count_earlier_ones() {
        let mut plan = crate::plan_file::load(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../examples/plans/quadruped_trot.yaml"
            )
            .as_ref(),
            100_000,
        )
        .expect("the bundled trot");
        plan.step_adjustment = Some(crate::plan::StepAdjustment {
            timing: [-0.2, 0.1],
            max_speed: 2.0,
            ..Default::default()
        });
        let grid = plan.grid().expect("valid");
        let ids = plan.contact_ids();
        // One foot of the 0.7 s pair already moved 0.05 s sooner, the other 0.05 s later
        // (by hand: a replanner moves a pair together): the pair keeps what both have left.
        let mut own = vec![0.0; ids.len()];
        let pair: Vec<usize> = (0..ids.len())
            .filter(|&i| plan.contact(ids[i]).activation == 0.7)
            .collect();
        (own[pair[0]], own[pair[1]]) = (-0.05, 0.05);
        let start = AdjustmentStart {
            displacements: &vec![[0.0; 2]; ids.len()],
            t_start: 0.1,
            landing_lock: 0.0,
            first_variable: 0,
            timing_in_force: &own,
            may_retime: true,
        };
        let a = StepAdjustmentProblem::new(&plan, &grid, start).expect("contacts may move");
        let mut times: Vec<f64> = a.timed.iter().map(|t| t.activation).collect();
        times.sort_by(f64::total_cmp);
        assert_eq!(times, [0.7, 1.2, 1.7, 2.2]);
        let at = |t: f64| a.timed.iter().find(|g| g.activation == t).expect("a group");
        for t in &a.timed {
            assert_eq!(t.members.len(), 2, "{t:?}");
            let bounds = if t.activation == 0.7 {
                [-0.15, 0.05]
            } else {
                [-0.2, 0.1]
            };
            assert!(
                (t.bounds[0] - bounds[0]).abs() < 1e-12 && (t.bounds[1] - bounds[1]).abs() < 1e-12,
                "{t:?}"
            );
        }
        // The speed rows of a foot of the second pair: its own τ and the first pair's.
        let second = a
            .adjustable
            .iter()
            .find(|c| c.id == at(1.2).members[0])
            .expect("adjustable");
        let row = a
            .timing_rows
            .iter()
            .find(|r| r.terms.iter().any(|&(j, _)| j == second.variable))
            .expect("its speed rows");
        // Each τ counted at max_speed (2 m/s) per second.
        let mut taus: Vec<(usize, f64)> = row
            .terms
            .iter()
            .copied()
            .filter(|(j, _)| a.timed.iter().any(|t| t.variable == *j))
            .collect();
        taus.sort_by_key(|t| t.0);
        let mut expected = [(at(0.7).variable, 2.0), (at(1.2).variable, 2.0)];
        expected.sort_by_key(|t| t.0);
        assert_eq!(taus, expected);
    }
}
