//! Re-checks a trajectory against the problem with code of its own: none of the NLP's
//! constraint sets or support half-spaces is used here.

use crate::plan::{Integrator, Plan};
use crate::trajectory::Trajectory;

/// Largest violation of each group of conditions (≤ 0 or tiny when satisfied).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Verification {
    /// The integrator's step, `ξ` and `ω`.
    pub dynamics: f64,
    /// The eCMP outside the support polygon or hull (m), or off the ground height.
    pub support: f64,
    /// The start conditions.
    pub start: f64,
    /// The end conditions.
    pub end: f64,
    /// `1e-3 − min(ω)`, `1e-3 − min(ω² − ω̇)`, and how far `ω` leaves `limits.omega`.
    pub frequency: f64,
    /// The reported eCMP against the one recomputed from the VRP, ω and ω̇.
    pub ecmp: f64,
    /// With step adjustment: how far a contact left its box, moved in height or yaw, moved
    /// faster than allowed, came closer to another foot than allowed, or a contact already on
    /// the ground moved (m, rad).
    pub footholds: f64,
    /// The node `k` where the eCMP is farthest outside its support.
    pub support_node: usize,
    /// The interval `k` whose step misses the dynamics most.
    pub dynamics_node: usize,
}

impl Verification {
    /// The largest of all.
    pub fn max(&self) -> f64 {
        [
            self.dynamics,
            self.support,
            self.start,
            self.end,
            self.frequency,
            self.ecmp,
            self.footholds,
        ]
        .into_iter()
        .fold(0.0, f64::max)
    }
}

impl std::fmt::Display for Verification {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "dynamics {:.2e}, support {:.2e}, start {:.2e}, end {:.2e}, frequency {:.2e}, eCMP {:.2e}",
            self.dynamics, self.support, self.start, self.end, self.frequency, self.ecmp
        )?;
        if self.footholds != 0.0 {
            write!(f, ", footholds {:.2e}", self.footholds)?;
        }
        Ok(())
    }
}

/// Distance of `p` outside the convex polygon `hull` (counter-clockwise), 0 inside.
fn outside_polygon(hull: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        // Positive cross product: p is to the left of the edge, i.e. inside.
        let cross = ex * (p[1] - a[1]) - ey * (p[0] - a[0]);
        worst = worst.max(-cross / ex.hypot(ey));
    }
    worst
}

/// The convex hull of points in the plane, counter-clockwise (Andrew's monotone chain),
/// written here again so that the check shares no geometry with the NLP it checks.
fn hull_2d(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in ordered {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// The polygon `corners` with every edge moved inward by `margin` (counter-clockwise): each
/// new corner lies on the bisector of its corner, `margin / sin(θ/2)` inside, for the
/// corner's interior angle θ. A polygon too small for the margin is refused by the plan's
/// validation before any solve, so it is not handled here.
fn inset(corners: &[[f64; 2]], margin: f64) -> Vec<[f64; 2]> {
    let n = corners.len();
    let signed: f64 = (0..n)
        .map(|i| corners[i][0] * corners[(i + 1) % n][1] - corners[(i + 1) % n][0] * corners[i][1])
        .sum();
    let mut c = corners.to_vec();
    if signed < 0.0 {
        c.reverse();
    }
    if margin == 0.0 {
        return c;
    }
    (0..n)
        .map(|i| {
            let (prev, here, next) = (c[(i + n - 1) % n], c[i], c[(i + 1) % n]);
            let unit = |a: [f64; 2], b: [f64; 2]| {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let l = dx.hypot(dy);
                [dx / l, dy / l]
            };
            let (to_prev, to_next) = (unit(here, prev), unit(here, next));
            let bisector = unit(
                [0.0, 0.0],
                [to_prev[0] + to_next[0], to_prev[1] + to_next[1]],
            );
            // sin(θ/2) = |to_next × bisector|.
            let half_sine = (to_next[0] * bisector[1] - to_next[1] * bisector[0]).abs();
            let depth = margin / half_sine;
            [here[0] + depth * bisector[0], here[1] + depth * bisector[1]]
        })
        .collect()
}

/// How far `p` lies outside the support of soles given by their corners: a polygon at one
/// height, else the 3-D hull of all corners. A horizontal cross-section of that hull at
/// `p_z` is the 2-D hull of the corners at `p_z` and of the points at `p_z` on every segment
/// between a corner below and a corner above (the hull's edges are among those segments),
/// so any number of heights is handled without a 3-D hull.
fn outside_support(soles: &[Vec<[f64; 3]>], p: [f64; 3]) -> f64 {
    let corners: Vec<[f64; 3]> = soles.iter().flatten().copied().collect();
    let (lo, hi) = corners
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), c| {
            (l.min(c[2]), h.max(c[2]))
        });
    if hi - lo <= 1e-6 {
        let flat: Vec<[f64; 2]> = corners.iter().map(|c| [c[0], c[1]]).collect();
        return outside_polygon(&hull_2d(&flat), [p[0], p[1]]).max((p[2] - 0.5 * (lo + hi)).abs());
    }
    if p[2] < lo || p[2] > hi {
        return (lo - p[2]).max(p[2] - hi);
    }
    let mut section: Vec<[f64; 2]> = corners
        .iter()
        .filter(|c| (c[2] - p[2]).abs() <= 1e-12)
        .map(|c| [c[0], c[1]])
        .collect();
    for a in corners.iter().filter(|c| c[2] < p[2]) {
        for b in corners.iter().filter(|c| c[2] > p[2]) {
            let s = (p[2] - a[2]) / (b[2] - a[2]);
            section.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
        }
    }
    outside_polygon(&hull_2d(&section), [p[0], p[1]])
}

/// Checks the trajectory against the plan: dynamics of the plan's integrator, start and end
/// conditions, frequency bounds, and the eCMP in the support of the feet active at each node.
pub fn verify(plan: &Plan, trajectory: &Trajectory) -> Verification {
    check(plan, trajectory, None)
}

/// [`verify`] for a replan: the trajectory covers nodes `k..N` of the plan's grid
/// and starts at the measured `dcm` and `omega` instead of the plan's initial state (its
/// first inputs and DCM velocity are free). For a replan with step adjustment
/// pass the plan with its contacts where the replan put them
/// ([`crate::Replanner::landed_plan`]): the supports are recomputed from the moved soles, and
/// no two soles of different feet on the ground together may overlap (`footholds`);
/// [`verify_footholds`] checks the moves themselves against the box, the clearance and the
/// speed (the planner's own check runs both).
pub fn verify_replan(
    plan: &Plan,
    trajectory: &Trajectory,
    dcm: [f64; 3],
    omega: f64,
) -> Verification {
    let mut v = check(plan, trajectory, Some((dcm, omega)));
    v.footholds = soles_overlap(plan);
    v
}

/// When a replan with step adjustment started, and how soon before a landing a contact may
/// no longer move (a control period; 0 outside a control loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootholdRules {
    /// The replan's instant, s.
    pub t_start: f64,
    /// A contact landing sooner than this after `t_start` (s) may not move.
    pub landing_lock: f64,
}

/// How far the contacts of `moved` stray from what step adjustment allows, from `written`
/// (the plan as written) and `before` (the contacts where the plan in force put them before
/// a replan starting at `rules.t_start`), m or rad (0 when every rule holds):
/// - **box**: every displacement, in its contact's foot frame, inside the contact's box
///   (its own `adjust` or the plan's), heights and yaws as written; every contact activated
///   by `t_start` where it was;
/// - **feet apart**: two contacts of different feet on the ground together at least
///   `min(gap_written, clearance)` apart along the axis that separates their soles as
///   written by the widest gap;
/// - **speed**: a contact landing `Δ` s after `t_start` at most `max_speed·Δ` (per axis of
///   its foot frame) from where it was, and not at all when `Δ < rules.landing_lock`;
/// - **phases** (s, step timing): the events in their written order, and a phase whose
///   duration changed at least `min(written duration, sampling time)` long;
/// - **times** (s, step timing): every contact's own `τ` (its activation's shift less that
///   of the activations before it) within `timing`, contacts activating together moved
///   together, and every other event moved by the `τ` of the activations not after it, the
///   plan's end by none.
///
/// The plans must have the same feet and contacts.
pub fn verify_footholds(written: &Plan, before: &Plan, moved: &Plan, rules: FootholdRules) -> f64 {
    let settings = written.step_adjustment.unwrap_or_default();
    let mut worst: f64 = 0.0;
    for ((w, b), m) in written.feet.iter().zip(&before.feet).zip(&moved.feet) {
        for ((cw, cb), cm) in w.contacts.iter().zip(&b.contacts).zip(&m.contacts) {
            let d = in_foot_frame(cw.yaw, cm.position, cw.position);
            let bounds = cw.adjust.unwrap_or(settings.bounds);
            worst = worst
                .max(outside(d[0], bounds.x))
                .max(outside(d[1], bounds.y))
                .max((cm.position[2] - cw.position[2]).abs())
                .max((cm.yaw - cw.yaw).abs());
            if cb.activation - rules.t_start <= 1e-9 {
                // On the ground by the replan's start: where and when it was.
                for i in 0..3 {
                    worst = worst.max((cm.position[i] - cb.position[i]).abs());
                }
                worst = worst.max((cm.activation - cb.activation).abs());
                if cb.deactivation <= rules.t_start + 1e-9 {
                    worst = worst.max((cm.deactivation - cb.deactivation).abs());
                }
                continue;
            }
            // Step timing: the landing, moved or not, comes after the replan's start and Δ
            // is the time to it.
            let ahead = cm.activation - rules.t_start;
            worst = worst.max(-ahead);
            let reach = if ahead < rules.landing_lock - 1e-9 {
                0.0
            } else {
                settings.max_speed * ahead
            };
            let step = in_foot_frame(cw.yaw, cm.position, cb.position);
            worst = worst.max(outside(step[0], [-reach, reach]));
            worst = worst.max(outside(step[1], [-reach, reach]));
        }
    }
    for (a, b) in feet_together(written) {
        let (wa, wb) = (sole_outline(written, a), sole_outline(written, b));
        let (n, gap_written) = widest_separation(&wa, &wb);
        let gap = gap_along(&sole_outline(moved, a), &sole_outline(moved, b), n);
        worst = worst.max(gap_written.min(settings.clearance) - gap);
    }
    worst
        .max(phases_shortened(written, moved))
        .max(times_moved_wrongly(written, moved, settings.timing))
}

/// How far the times of `moved` stray from step timing's, s (0 when every rule holds): see
/// [`verify_footholds`]'s **times**. Own `τ`s are recovered from the moved activations
/// alone, in their written order.
fn times_moved_wrongly(written: &Plan, moved: &Plan, timing: [f64; 2]) -> f64 {
    let end = written.grid().map_or(f64::INFINITY, |g| g.end);
    let mut activations: Vec<(f64, f64)> = written
        .contacts()
        .zip(moved.contacts())
        .map(|((_, w), (_, m))| (w.activation, m.activation - w.activation))
        .collect();
    activations.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut worst: f64 = 0.0;
    // (written time, shift) of each group of activations at one written time.
    let mut groups: Vec<(f64, f64)> = Vec::new();
    for group in activations.chunk_by(|a, b| b.0 - a.0 <= 1e-9) {
        let shift = group[0].1;
        for a in group {
            worst = worst.max((a.1 - shift).abs());
        }
        let own = shift - groups.last().map_or(0.0, |g| g.1);
        worst = worst.max(outside(own, timing));
        groups.push((group[0].0, shift));
    }
    let expected = |t: f64| {
        if t >= end - 1e-9 {
            return 0.0;
        }
        groups
            .iter()
            .rev()
            .find(|g| g.0 <= t + 1e-9)
            .map_or(0.0, |g| g.1)
    };
    for ((_, w), (_, m)) in written.contacts().zip(moved.contacts()) {
        worst = worst.max((m.deactivation - w.deactivation - expected(w.deactivation)).abs());
    }
    worst
}

/// How much shorter than allowed a phase of `moved` is, s (0 when every rule holds): the
/// events (activations and deactivations) keep the order they have in `written`, and a
/// phase between two written events whose duration changed lasts at least its written
/// duration or one sampling time, whichever is shorter.
fn phases_shortened(written: &Plan, moved: &Plan) -> f64 {
    let mut events: Vec<(f64, f64)> = written
        .contacts()
        .zip(moved.contacts())
        .flat_map(|((_, w), (_, m))| {
            [
                (w.activation, m.activation),
                (w.deactivation, m.deactivation),
            ]
        })
        .collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut worst: f64 = 0.0;
    for pair in events.windows(2) {
        let (written_gap, moved_gap) = (pair[1].0 - pair[0].0, pair[1].1 - pair[0].1);
        if written_gap > 1e-9 && (moved_gap - written_gap).abs() > 1e-9 {
            worst = worst.max(written_gap.min(written.sampling_time) - moved_gap);
        }
    }
    worst
}

/// How far `v` lies outside `[lo, hi]`.
fn outside(v: f64, [lo, hi]: [f64; 2]) -> f64 {
    (lo - v).max(v - hi).max(0.0)
}

/// `p − q` in the frame of a foot turned by `yaw` (x, y).
fn in_foot_frame(yaw: f64, p: [f64; 3], q: [f64; 3]) -> [f64; 2] {
    let world = [p[0] - q[0], p[1] - q[1]];
    let (s, c) = yaw.sin_cos();
    [c * world[0] + s * world[1], -s * world[0] + c * world[1]]
}

/// Every pair of contacts (foot index, contact index) of different feet on the ground at a
/// common instant.
fn feet_together(plan: &Plan) -> Vec<((usize, usize), (usize, usize))> {
    let all: Vec<(usize, usize)> = plan
        .feet
        .iter()
        .enumerate()
        .flat_map(|(f, foot)| (0..foot.contacts.len()).map(move |i| (f, i)))
        .collect();
    let mut out = Vec::new();
    for (i, &a) in all.iter().enumerate() {
        for &b in &all[i + 1..] {
            let (ca, cb) = (&plan.feet[a.0].contacts[a.1], &plan.feet[b.0].contacts[b.1]);
            if a.0 != b.0
                && ca.activation.max(cb.activation) < ca.deactivation.min(cb.deactivation) - 1e-9
            {
                out.push((a, b));
            }
        }
    }
    out
}

/// The world corners `(x, y)` of a contact's sole as it touches the ground.
fn sole_outline(plan: &Plan, (f, i): (usize, usize)) -> Vec<[f64; 2]> {
    let foot = &plan.feet[f];
    let c = &foot.contacts[i];
    let (s, co) = c.yaw.sin_cos();
    foot.sole
        .as_ref()
        .unwrap_or(&plan.sole)
        .corners
        .iter()
        .map(|q| {
            [
                c.position[0] + co * q[0] - s * q[1],
                c.position[1] + s * q[0] + co * q[1],
            ]
        })
        .collect()
}

/// `min_{q∈b} n·q − max_{p∈a} n·p`.
fn gap_along(a: &[[f64; 2]], b: &[[f64; 2]], n: [f64; 2]) -> f64 {
    let dot = |p: &[f64; 2]| n[0] * p[0] + n[1] * p[1];
    let lowest_b = b.iter().map(dot).fold(f64::INFINITY, f64::min);
    let highest_a = a.iter().map(dot).fold(f64::NEG_INFINITY, f64::max);
    lowest_b - highest_a
}

/// The widest gap between two convex polygons over both ways of every edge's normal (the
/// separating axis theorem: negative exactly when they overlap), and its direction.
fn widest_separation(a: &[[f64; 2]], b: &[[f64; 2]]) -> ([f64; 2], f64) {
    let mut best = ([1.0, 0.0], f64::NEG_INFINITY);
    for poly in [a, b] {
        for (i, p) in poly.iter().enumerate() {
            let q = poly[(i + 1) % poly.len()];
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let l = ex.hypot(ey);
            for n in [[ey / l, -ex / l], [-ey / l, ex / l]] {
                let gap = gap_along(a, b, n);
                if l > 0.0 && gap > best.1 {
                    best = (n, gap);
                }
            }
        }
    }
    best
}

/// How deep the soles of two feet on the ground together overlap anywhere in `plan` (m, 0
/// when none does).
fn soles_overlap(plan: &Plan) -> f64 {
    feet_together(plan)
        .into_iter()
        .map(|(a, b)| -widest_separation(&sole_outline(plan, a), &sole_outline(plan, b)).1)
        .fold(0.0, f64::max)
}

fn check(plan: &Plan, trajectory: &Trajectory, measured: Option<([f64; 3], f64)>) -> Verification {
    let nodes = &trajectory.nodes;
    let n = nodes.len() - 1;
    let g = plan.gravity;
    let mut v = Verification::default();
    let dt = plan.sampling_time;
    let grid_start = plan
        .feet
        .iter()
        .flat_map(|f| f.contacts.iter())
        .map(|c| c.activation)
        .fold(f64::INFINITY, f64::min);
    // How far `t` lies into its grid interval (0 within 1e-9 s of a node).
    let offset_on_grid = |t: f64| {
        let s = (t - grid_start) / dt;
        let into = (s - s.round()).abs() * dt;
        if into <= 1e-9 {
            0.0
        } else {
            (s - s.floor()) * dt
        }
    };
    let horizon_end = plan
        .feet
        .iter()
        .flat_map(|f| f.contacts.iter())
        .map(|c| c.deactivation)
        .fold(f64::NEG_INFINITY, f64::max);

    for k in 0..n {
        let (a, b) = (&nodes[k], &nodes[k + 1]);
        let (w, u) = (a.omega, a.omega_dot);
        // A replan between nodes enters its first interval `tau` after the interval's start
        //: the exact step covers what is left, an Euler plan the rest of the same
        // Euler step (its line through ξ_k, with ω_k = ω − τ u, reaches ξ_{k+1}).
        // With step timing the intervals scale with their phases, so the offset is found
        // on the plan's grid (only the first interval can be entered late) and each
        // interval's length is its nodes' distance.
        let h = b.t - a.t;
        let tau = if k == 0 { offset_on_grid(a.t) } else { 0.0 };
        let full = tau + h;
        let w_next = w + h * u;
        for i in 0..3 {
            let predicted = match plan.integrator {
                Integrator::Euler => {
                    let w_k = w - tau * u;
                    let a_k = w_k - u / w_k;
                    let xi_k = a.vrp[i] + (a.dcm[i] - a.vrp[i]) / (1.0 + tau * a_k);
                    xi_k + full * a_k * (xi_k - a.vrp[i])
                }
                Integrator::Exact => {
                    a.vrp[i]
                        + (a.dcm[i] - a.vrp[i]) * (w / w_next) * (w * h + u * h * h / 2.0).exp()
                }
            };
            let miss = (b.dcm[i] - predicted).abs();
            if miss > v.dynamics {
                v.dynamics = miss;
                v.dynamics_node = k;
            }
        }
        if (b.omega - w_next).abs() > v.dynamics {
            v.dynamics = (b.omega - w_next).abs();
            v.dynamics_node = k;
        }

        // The contacts on the ground throughout interval k, by the interval rule, straight
        // from the plan, each with its own sole shrunk by the margin.
        let (t, t_next) = (a.t, b.t.min(horizon_end));
        let soles: Vec<Vec<[f64; 3]>> = plan
            .feet
            .iter()
            .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
            .filter(|(_, c)| c.activation <= t + 1e-9 && t_next <= c.deactivation + 1e-9)
            .map(|(f, c)| {
                let (s, co) = c.yaw.sin_cos();
                let sole = inset(
                    &f.sole.as_ref().unwrap_or(&plan.sole).corners,
                    plan.support_margin,
                );
                sole.iter()
                    .map(|q| {
                        [
                            c.position[0] + co * q[0] - s * q[1],
                            c.position[1] + s * q[0] + co * q[1],
                            c.position[2],
                        ]
                    })
                    .collect()
            })
            .collect();
        let w_held = w - tau * u;
        let ecmp = [a.vrp[0], a.vrp[1], a.vrp[2] - g / (w_held * w_held - u)];
        let outside = outside_support(&soles, ecmp);
        if outside > v.support {
            v.support = outside;
            v.support_node = k;
        }
        for (mine, reported) in ecmp.iter().zip(a.ecmp) {
            v.ecmp = v.ecmp.max((mine - reported).abs());
        }
        v.frequency = v.frequency.max(1e-3 - (w * w - u));
    }
    let [lo, hi] = plan.limits.omega.unwrap_or([1e-3, f64::INFINITY]);
    for node in nodes {
        v.frequency = v
            .frequency
            .max(1e-3 - node.omega)
            .max(lo - node.omega)
            .max(node.omega - hi);
    }

    let first = &nodes[0];
    let omega0 = plan.initial_omega();
    match measured {
        None => {
            let dcm0 = plan.initial_dcm().expect("validated");
            let vel0 = plan.initial_dcm_velocity();
            v.start = v
                .start
                .max((first.omega - omega0).abs())
                .max(first.omega_dot.abs());
            for i in 0..3 {
                v.start = v.start.max((first.dcm[i] - dcm0[i]).abs());
                let velocity =
                    (first.omega - first.omega_dot / first.omega) * (first.dcm[i] - first.vrp[i]);
                v.start = v.start.max((velocity - vel0[i]).abs());
            }
        }
        Some((dcm, omega)) => {
            v.start = (first.omega - omega).abs();
            for (mine, measured) in first.dcm.iter().zip(dcm) {
                v.start = v.start.max((mine - measured).abs());
            }
        }
    }
    let (last, before) = (&nodes[n], &nodes[n - 1]);
    // A receding window that ends before the plan does is not at rest at its end.
    if last.t < horizon_end - 1e-9 {
        return v;
    }
    v.end = v
        .end
        .max((last.omega - omega0).abs())
        .max(before.omega_dot.abs());
    for i in 0..3 {
        v.end = v.end.max((last.dcm[i] - before.vrp[i]).abs());
    }
    v
}
