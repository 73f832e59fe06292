//! The planner in a control loop on a simulated robot.
//!
//! - **Plant**: a point mass at the CoM `x` with velocity `v`; over each control period the
//!   controller holds an eCMP `e` and a `λ ≥ 0`, and `ẍ = λ (x − e) − g ẑ`, integrated
//!   exactly (a hyperbolic solution per axis, or a parabola when `λ = 0`).
//! - **Controller**: DCM tracking on the plan's dense output: with the plan's `ω`, `ω̇`,
//!   `ξ_ref` and its time derivative `ξ̇_ref` ([`Trajectory::dcm_rate`]) at `t`, the measured
//!   DCM `ξ = x + v/ω` is driven by `ξ̇ = ξ̇_ref − K (ξ − ξ_ref)` through the VRP
//!   `r = ξ − ξ̇/(ω − ω̇/ω)`, so the commanded eCMP is `r − (0, 0, g/(ω² − ω̇))` and
//!   `λ = ω² − ω̇` (then `ẍ = λ (x − r)`: the plan's own model). A commanded eCMP outside the
//!   support slides along the force's direction `x − e` into it, or, when that line misses
//!   it, goes to its nearest point inside (the polygon at the ground, or the 3-D hull across
//!   two heights); `λ` is limited to `0 ≤ λ (x_z − e_z) ≤ 3g` (the feet push, never pull,
//!   with at most three body weights).
//! - **Replanning**: at every node time `t_k`, `1 ≤ k ≤ N − 2` (or every
//!   [`SimulationSettings::replan_every`] s, between nodes too), the [`Replanner`] plans
//!   again from the measured CoM, CoM velocity and the controller's `ω`, over the rest of the
//!   plan or a receding window, within a deadline; a failed replan keeps the plan in force.
//! - **Rows** are handed over as they are made ([`simulate_streaming`]); the simulation stops
//!   at a fall.

use crate::Measurement;
use crate::geometry::{HalfSpace, SupportRegion};
use crate::plan::{Plan, TIME_EPSILON, TimeGrid, ValidationError, round_time};
use crate::{Foothold, PlanError, Planner, Replanner, Trajectory, TrajectoryNode};
use nalgebra::Vector3;
use std::ops::ControlFlow;
use std::time::{Duration, Instant};

/// The DCM feedback gain `K` (1/s): the DCM error decays as `e^{−K t}` while the eCMP stays
/// inside the support; at 12 it falls by 70 % within one node interval of the paper's plans
/// (an 83 ms time constant). Swept on the paper's stairs pushed at 1.0 s (K = 2 to 20): with
/// the planner in the loop the largest recovered push is 0.28–0.29 m/s for every K; tracking
/// the first plan only recovers 0.28 at K = 2, 0.27 at 4, 0.26 at 6, 0.25 at 8 and 10, 0.24
/// at 12 and 15, 0.23 at 20 (a stiff law chasing a plan the push has left behind reaches the
/// support's edge sooner): stiff tracking needs a fresh plan.
pub const DCM_GAIN: f64 = 12.0;
/// The largest contact force, in body weights.
pub const FORCE_LIMIT: f64 = 3.0;
/// The CoM may stray this far (m) horizontally from the support before the robot counts as
/// fallen.
pub const FALL_DISTANCE: f64 = 0.5;
/// At the end the CoM must move slower than this (m/s).
pub const REST_SPEED: f64 = 0.05;

/// A push: `velocity` added to the CoM's at the first control instant at or after `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// When, s.
    pub t: f64,
    /// The velocity change, m/s.
    pub velocity: Vector3<f64>,
}

/// How to simulate. New settings may be added: start from
/// [`SimulationSettings::default`] and set fields.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SimulationSettings {
    /// Control rate, Hz.
    pub control_rate: f64,
    /// Time simulated after the plan's end, s.
    pub settle: f64,
    /// Replan at every node (else track the first plan to the end).
    pub replan: bool,
    /// Pushes.
    pub pushes: Vec<Push>,
    /// The wall-time limit of every replan; `None` (the default): none, so that the outcome
    /// does not depend on the machine's load (the replans' deadline is then their iteration
    /// cap, [`SimulationSettings::replan_max_iterations`]). A replan past it fails (counted)
    /// and the plan in force stays.
    pub replan_time_limit: Option<Duration>,
    /// The replans' receding window, s; `None`: the whole rest of the plan.
    pub replan_horizon: Option<f64>,
    /// Replan every this many seconds at the control instants (at any instant);
    /// `None`: at the plan's nodes `t_k`, `1 ≤ k ≤ N − 2`.
    pub replan_every: Option<f64>,
    /// Caps the Ipopt iterations of every replan (`None`: the planner's own cap, Ipopt's
    /// `max_iter`).
    pub replan_max_iterations: Option<usize>,
    /// Re-check every replan with the independent check (the first plan always is); off by
    /// default in the control loop.
    pub check_replans: bool,
    /// Replans may move the contacts not yet on the ground; the support follows
    /// the contacts where they land.
    pub step_adjustment: bool,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            control_rate: 1000.0,
            settle: 2.0,
            replan: true,
            pushes: Vec::new(),
            replan_time_limit: None,
            replan_horizon: None,
            replan_every: None,
            replan_max_iterations: None,
            check_replans: false,
            step_adjustment: false,
        }
    }
}

/// The most control instants a simulation may have: rows are streamed, but more
/// than this is taken as a mistake in the rate or the horizon.
pub const MAX_ROWS: f64 = 1e7;
/// Control instants needed per node interval (`HZ·δt ≥ 2`).
pub const MIN_STEPS_PER_INTERVAL: f64 = 2.0;

impl SimulationSettings {
    /// Checks the settings against the plan: a finite control rate with at least
    /// two instants per interval and at most [`MAX_ROWS`] rows, a settle time from 0 to
    /// 600 s, finite pushes within the simulated time, a replan time limit > 0. The error
    /// names the setting (`control_rate`, `settle`, `pushes`, `replan_time_limit`).
    pub fn validate(&self, plan: &Plan) -> Result<(), ValidationError> {
        let err = |field: &str, message: String| ValidationError {
            field: field.into(),
            message,
        };
        let grid = plan
            .grid()
            .ok_or_else(|| err("sampling_time", "the plan has no time grid".into()))?;
        let hz = self.control_rate;
        if !(hz.is_finite() && hz * plan.sampling_time >= MIN_STEPS_PER_INTERVAL - 1e-9) {
            return Err(err(
                "control_rate",
                format!(
                    "{hz} Hz gives fewer than {MIN_STEPS_PER_INTERVAL} control instants per interval of {} s: use at least {} Hz",
                    plan.sampling_time,
                    MIN_STEPS_PER_INTERVAL / plan.sampling_time
                ),
            ));
        }
        if !(self.settle.is_finite() && (0.0..=600.0).contains(&self.settle)) {
            return Err(err(
                "settle",
                format!("expected a time from 0 to 600 s, got {}", self.settle),
            ));
        }
        let end = grid.end + self.settle;
        let rows = (end - grid.start) * hz + 1.0;
        if rows > MAX_ROWS {
            return Err(err(
                "control_rate",
                format!(
                    "{hz} Hz over {} s simulated would give {rows:.0} rows, more than {MAX_ROWS:.0}",
                    round_time(end - grid.start)
                ),
            ));
        }
        for push in &self.pushes {
            if !(push.t.is_finite() && push.velocity.iter().all(|v| v.is_finite())) {
                return Err(err(
                    "pushes",
                    format!(
                        "a push must be finite, got one at t = {} s of velocity ({}, {}, {}) m/s",
                        push.t, push.velocity[0], push.velocity[1], push.velocity[2]
                    ),
                ));
            }
            if push.t < grid.start - TIME_EPSILON {
                return Err(err(
                    "pushes",
                    format!(
                        "the push at {} s comes before the plan's start at {} s",
                        push.t,
                        round_time(grid.start)
                    ),
                ));
            }
            if push.t > end + TIME_EPSILON {
                return Err(err(
                    "pushes",
                    format!(
                        "the push at {} s comes after the simulation's end at {} s (the plan's end {} s + settle {} s)",
                        push.t,
                        round_time(end),
                        round_time(grid.end),
                        self.settle
                    ),
                ));
            }
        }
        if let Some(limit) = self.replan_time_limit {
            crate::time_limit::check(limit).map_err(|e| err("replan_time_limit", e.to_string()))?;
        }
        for (field, value) in [
            ("replan_horizon", self.replan_horizon),
            ("replan_every", self.replan_every),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0 && v <= 600.0)
            {
                return Err(err(
                    field,
                    format!("expected a time from 0 to 600 s, got {v}"),
                ));
            }
        }
        if let Some(every) = self.replan_every
            && every * hz < 1.0 - 1e-9
        {
            return Err(err(
                "replan_every",
                format!(
                    "{every} s is shorter than a control period ({} s)",
                    1.0 / hz
                ),
            ));
        }
        Ok(())
    }
}

/// One control instant: the state at `t_j` after any push, and what the controller applied
/// over `[t_j, t_{j+1})`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationRow {
    /// `t_j`.
    pub t: f64,
    /// CoM.
    pub com: Vector3<f64>,
    /// CoM velocity.
    pub com_velocity: Vector3<f64>,
    /// Measured DCM `x + v/ω`.
    pub dcm: Vector3<f64>,
    /// The plan's DCM at `t_j`.
    pub dcm_ref: Vector3<f64>,
    /// The controller's `ω`.
    pub omega: f64,
    /// The controller's `ω̇`.
    pub omega_dot: f64,
    /// The eCMP applied.
    pub ecmp: Vector3<f64>,
    /// The eCMP commanded before it was brought into the support.
    pub ecmp_commanded: Vector3<f64>,
    /// The `λ` applied.
    pub lambda: f64,
    /// The contacts on the ground at `t_j`, sorted.
    pub contacts: Vec<String>,
    /// Whether a new plan took over at `t_j`.
    pub replan: bool,
    /// Every foot at `t_j` as the plan in force has it, in the plan's order of feet.
    pub feet: Vec<crate::FootState>,
}

/// A simulation's outcome.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Default)]
pub struct Simulation {
    /// One row per control instant ([`simulate`]; empty from [`simulate_streaming`], which
    /// hands each row over as it is made).
    pub rows: Vec<SimulationRow>,
    /// Whether the robot fell.
    pub fell: bool,
    /// When it fell: the instant the CoM strayed too far or the state stopped being finite
    /// (the simulation stops there), or the end time when the end rule fails.
    pub fell_at: Option<f64>,
    /// The rows handed over.
    pub row_count: usize,
    /// The plan's feet, in the order of each row's `feet`.
    pub foot_names: Vec<String>,
    /// Replans that took over.
    pub replans: usize,
    /// Replans that failed (the plan in force was kept).
    pub replan_failures: usize,
    /// Wall time of every replan tried, failed ones included.
    pub replan_times: Vec<Duration>,
    /// Iterations of each replan that took over.
    pub replan_iterations: Vec<usize>,
    /// The first plan's solve.
    pub cold_solve_time: Duration,
    /// The first plan's iterations.
    pub cold_iterations: usize,
    /// What looks implausible in the plan ([`Plan::plausibility_warnings`]: units, gait)
    /// and in the first plan's figures ([`Trajectory::plausibility`]).
    pub first_plan_warnings: Vec<String>,
    /// Replans that took over with figures that look implausible (checked as the first
    /// plan's are).
    #[cfg_attr(feature = "serde", serde(default))]
    pub implausible_replans: usize,
    /// What looked implausible in the first of them, each warning naming its instant.
    #[cfg_attr(feature = "serde", serde(default))]
    pub first_implausible_replan: Vec<String>,
    /// Largest `‖ξ − ξ_ref‖`.
    pub max_dcm_error: f64,
    /// Largest distance between the commanded and the applied eCMP.
    pub max_ecmp_correction: f64,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Wall time of the whole simulation.
    pub wall_time: Duration,
    /// The deadline every replan had.
    #[cfg_attr(feature = "serde", serde(default))]
    pub replan_deadline: ReplanDeadline,
    /// Every contact of the plan where it landed (as written without step
    /// adjustment); a contact the simulation did not reach, where the last plan put it.
    pub footholds: Vec<Foothold>,
}

impl Simulation {
    /// Counts a replan made at `t` whose trajectory looks implausible, keeping the first
    /// one's warnings.
    fn count_plausibility(&mut self, t: f64, trajectory: &Trajectory) {
        let warnings = trajectory.plausibility().warnings();
        if warnings.is_empty() {
            return;
        }
        self.implausible_replans += 1;
        if self.first_implausible_replan.is_empty() {
            self.first_implausible_replan = warnings
                .into_iter()
                .map(|w| format!("the replan at {} s: {w}", round_time(t)))
                .collect();
        }
    }
}

/// What ends a replan that takes too long: its iteration cap (the default: the outcome of a
/// simulation does not depend on the machine's load) or, when asked for, a wall-clock limit
/// too.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct ReplanDeadline {
    /// The iteration cap of every replan.
    pub iterations: usize,
    /// The wall-clock limit of every replan, if any.
    pub wall_clock: Option<Duration>,
}

impl ReplanDeadline {
    fn of(settings: &SimulationSettings, planner: &Planner) -> Self {
        Self {
            iterations: settings
                .replan_max_iterations
                .unwrap_or_else(|| planner.settings().ipopt.max_iter().max(0) as usize),
            wall_clock: settings.replan_time_limit,
        }
    }

    /// `wall_clock` when a wall-clock limit applies, else `iterations`.
    pub fn kind(&self) -> &'static str {
        if self.wall_clock.is_some() {
            "wall_clock"
        } else {
            "iterations"
        }
    }
}

/// The eCMP and `λ` applied for a commanded eCMP: the commanded ones when the eCMP lies in
/// the support; else the force keeps its direction `x − e` (so the CoM's acceleration keeps
/// its direction, the vertical channel included) and the eCMP slides along it into the
/// support, which changes only the force's magnitude `λ`; when no point of that line lies in
/// the support, the eCMP goes to its nearest point inside and `λ` keeps the vertical
/// acceleration.
fn contact_force(
    region: &SupportRegion,
    x: Vector3<f64>,
    commanded: Vector3<f64>,
    lambda: f64,
) -> (Vector3<f64>, f64) {
    if !(commanded.iter().all(|c| c.is_finite()) && lambda.is_finite()) {
        // A controller overwhelmed by its state (a push of 1e300 m/s): no force, the eCMP
        // under the CoM.
        return (Vector3::from(region.nearest_point(x.into())), 0.0);
    }
    if region.violation(commanded.into()) <= 1e-12 {
        return (commanded, lambda);
    }
    // Points x − s·d, s > 0, with d = x − e_cmd scaled so that s = 1 is the command.
    let d = x - commanded;
    let planes: &[HalfSpace] = match region {
        SupportRegion::Planar { height, edges, .. } => {
            // On one height the line meets the ground at one s.
            if d.z.abs() > 1e-12 {
                let s = (x.z - height) / d.z;
                if s > 0.0 {
                    let e = x - d * s;
                    if region.violation(e.into()) <= 1e-9 {
                        return (e, lambda / s);
                    }
                }
            }
            debug_assert!(!edges.is_empty());
            &[]
        }
        SupportRegion::Volume { facets, .. } => facets,
    };
    if !planes.is_empty() {
        // The interval of s inside every facet: n·(x − s d) ≤ b.
        let (mut lo, mut hi) = (1e-9, f64::INFINITY);
        for p in planes {
            let nx = p.normal[0] * x.x + p.normal[1] * x.y + p.normal[2] * x.z;
            let nd = p.normal[0] * d.x + p.normal[1] * d.y + p.normal[2] * d.z;
            // nx − s nd ≤ b
            if nd.abs() < 1e-15 {
                if nx > p.offset {
                    lo = f64::INFINITY;
                }
            } else if nd > 0.0 {
                lo = lo.max((nx - p.offset) / nd);
            } else {
                hi = hi.min((nx - p.offset) / nd);
            }
        }
        if lo <= hi {
            let s = 1.0f64.clamp(lo, hi);
            return (x - d * s, lambda / s);
        }
    }
    let e = Vector3::from(region.nearest_point(commanded.into()));
    // Keep the commanded vertical acceleration λ (x_z − e_z,cmd) − g with the new height.
    let wanted = lambda * (x.z - commanded.z);
    let height = x.z - e.z;
    let lambda = if height > 1e-9 { wanted / height } else { 0.0 };
    (e, lambda)
}

/// The exact state after `dt` of `ẍ = λ (x − e) − g ẑ`.
fn step(
    x: Vector3<f64>,
    v: Vector3<f64>,
    e: Vector3<f64>,
    lambda: f64,
    g: f64,
    dt: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let gravity = Vector3::new(0.0, 0.0, -g);
    if lambda <= 0.0 {
        return (x + v * dt + gravity * (0.5 * dt * dt), v + gravity * dt);
    }
    // y = x − e with ÿ = λ y + gravity: y = p + (y₀ − p) cosh(s t) + ẏ₀ sinh(s t)/s, p = −gravity/λ.
    let s = lambda.sqrt();
    let p = -gravity / lambda;
    let y0 = x - e;
    let (c, sh) = ((s * dt).cosh(), (s * dt).sinh());
    let y = p + (y0 - p) * c + v * (sh / s);
    let vy = (y0 - p) * (s * sh) + v * c;
    (y + e, vy)
}

/// The contacts active at `t`, in the plan's order; `None` from the plan's end `T` on, where
/// the last interval's contacts stand whatever the time. The one rule of which
/// contacts stand, for [`contacts_at`] and the [`GroundCache`]'s key alike.
fn standing_at<'p>(
    plan: &'p Plan,
    grid: &TimeGrid,
    t: f64,
) -> Option<impl Iterator<Item = (&'p crate::plan::Foot, &'p crate::plan::Contact)>> {
    (t < grid.end - TIME_EPSILON).then(|| {
        plan.feet
            .iter()
            .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
            .filter(move |(_, c)| c.is_active_at(t))
    })
}

/// The contacts on the ground at `t`, by foot name, or those of the last interval
/// after `T`.
fn contacts_at(plan: &Plan, t: f64) -> Vec<(&crate::plan::Foot, &crate::plan::Contact)> {
    let grid = plan.grid().expect("validated");
    let Some(standing) = standing_at(plan, &grid, t) else {
        return plan.interval_contacts(&grid, grid.intervals - 1);
    };
    let mut on: Vec<_> = standing.collect();
    on.sort_by(|a, b| a.0.name.cmp(&b.0.name));
    on
}

/// What the controller and the fall rule need of the contacts on the ground: their names, the
/// support the eCMP must stay in, and the soles' own polygon (without the margin).
struct Ground {
    names: Vec<String>,
    support: Option<SupportRegion>,
    polygon: Vec<[f64; 2]>,
}

impl Ground {
    fn of(plan: &Plan, contacts: &[(&crate::plan::Foot, &crate::plan::Contact)]) -> Self {
        let soles: Vec<Vec<[f64; 3]>> = contacts
            .iter()
            .filter_map(|(f, c)| plan.support_sole(f).map(|s| c.sole_corners(&s)))
            .collect();
        let points: Vec<[f64; 2]> = contacts
            .iter()
            .flat_map(|(f, c)| c.sole_corners(f.sole.as_ref().unwrap_or(&plan.sole)))
            .map(|q| [q[0], q[1]])
            .collect();
        Self {
            names: contacts.iter().map(|(f, _)| f.name.clone()).collect(),
            support: SupportRegion::from_soles(&soles),
            polygon: crate::geometry::convex_hull_2d(&points),
        }
    }

    /// Horizontal distance of `p` outside the soles' polygon (0 inside).
    fn distance_outside(&self, p: Vector3<f64>) -> f64 {
        let hull = &self.polygon;
        let inside_depth = (0..hull.len())
            .map(|i| {
                let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                (ex * (p.y - a[1]) - ey * (p.x - a[0])) / ex.hypot(ey)
            })
            .fold(f64::INFINITY, f64::min);
        (-inside_depth).max(0.0)
    }
}

/// `‖v‖` without overflow for any finite `v` (a state after a push of 1e300 m/s).
fn length(v: Vector3<f64>) -> f64 {
    let largest = v.amax();
    if largest == 0.0 || !largest.is_finite() {
        largest
    } else {
        largest * (v / largest).norm()
    }
}

/// The ground of the last instant asked for. The hulls change only when a contact does:
/// made once per set of contacts, told apart by the identity of the plan's contacts (the
/// plan is borrowed throughout). An instant whose set is the last one's costs a pass over
/// the contacts and no allocation.
#[derive(Default)]
struct GroundCache {
    /// The last instant's contacts on the ground, in the plan's order (past the plan's end,
    /// none: the last interval's contacts stand there whatever the time).
    key: Vec<*const crate::plan::Contact>,
    past_end: bool,
    scratch: Vec<*const crate::plan::Contact>,
    grid: Option<TimeGrid>,
    ground: Option<Ground>,
}

impl GroundCache {
    fn at(&mut self, plan: &Plan, t: f64) -> &Ground {
        let grid = *self
            .grid
            .get_or_insert_with(|| plan.grid().expect("validated"));
        // The standing contacts unsorted: the same set in the same order gives the same
        // sorted contacts.
        let standing = standing_at(plan, &grid, t);
        let past_end = standing.is_none();
        self.scratch.clear();
        if let Some(on) = standing {
            self.scratch.extend(on.map(|(_, c)| c as *const _));
        }
        if self.ground.is_none() || past_end != self.past_end || self.scratch != self.key {
            self.ground = Some(Ground::of(plan, &contacts_at(plan, t)));
            std::mem::swap(&mut self.key, &mut self.scratch);
            self.past_end = past_end;
        }
        self.ground.as_ref().expect("made above")
    }
}

fn median<T: Copy + PartialOrd>(values: &[T]) -> Option<T> {
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.partial_cmp(b).expect("comparable"));
    v.get(v.len() / 2).copied()
}

impl Simulation {
    /// Counts a row in the figures of the run.
    fn record(&mut self, row: &SimulationRow) {
        self.max_dcm_error = self.max_dcm_error.max(length(row.dcm - row.dcm_ref));
        let correction = length(row.ecmp_commanded - row.ecmp);
        if correction.is_finite() {
            self.max_ecmp_correction = self.max_ecmp_correction.max(correction);
        }
        self.row_count += 1;
    }

    /// The median wall time of the replans tried.
    pub fn replan_time_median(&self) -> Option<Duration> {
        median(&self.replan_times)
    }
    /// The median iterations of the replans that took over.
    pub fn replan_iterations_median(&self) -> Option<usize> {
        median(&self.replan_iterations)
    }
}

/// Whether a replan is due at `t`: at node times `t_k`, `1 ≤ k ≤ N − 2`, or every
/// `replan_every` s while two whole intervals are left (`next` counts them from 1).
fn replan_due(settings: &SimulationSettings, grid: &TimeGrid, next: usize, t: f64) -> bool {
    match settings.replan_every {
        None => next + 2 <= grid.intervals && t >= grid.time(next) - TIME_EPSILON,
        Some(every) => {
            t >= grid.start + next as f64 * every - TIME_EPSILON
                && t < grid.time(grid.intervals.saturating_sub(1)) - TIME_EPSILON
        }
    }
}

/// Replans from the measured CoM, its velocity and the controller's `ω` (at node `node`, or
/// at `t`), timing it and counting it in `sim`, failed or not; whether a new plan took over.
fn replan(
    replanner: &mut Replanner,
    sim: &mut Simulation,
    settings: &SimulationSettings,
    node: usize,
    t: f64,
    (x, v, omega): (Vector3<f64>, Vector3<f64>, f64),
) -> bool {
    let tried = Instant::now();
    let result = match settings.replan_every {
        None => replanner.replan(Measurement::at_node(node, x, v).omega(omega)),
        Some(_) => replanner.replan(Measurement::at(t, x, v).omega(Some(omega))),
    };
    sim.replan_times.push(tried.elapsed());
    match result {
        Ok(r) => {
            sim.replans += 1;
            sim.replan_iterations.push(r.iterations);
            sim.count_plausibility(t, &r.trajectory);
            true
        }
        Err(_) => {
            sim.replan_failures += 1;
            false
        }
    }
}

/// The control law: the commanded eCMP and `λ` that drive the measured DCM `ξ` by
/// `ξ̇ = ξ̇_ref − K (ξ − ξ_ref)` through the VRP `r = ξ − ξ̇/(ω − ω̇/ω)`. `ξ̇_ref` is the
/// dense output's own slope, so that an unclipped robot passes through the plan's nodes
/// whichever integrator made them (an Euler plan's nodes are not where the continuous
/// model would take the plan's VRP).
fn dcm_tracking(
    dcm: Vector3<f64>,
    xi_ref: Vector3<f64>,
    xi_ref_rate: Vector3<f64>,
    omega: f64,
    u: f64,
    g: f64,
) -> (Vector3<f64>, f64) {
    let xi_rate = xi_ref_rate - (dcm - xi_ref) * DCM_GAIN;
    let vrp = dcm - xi_rate / (omega - u / omega);
    let lambda = omega * omega - u;
    (vrp - Vector3::new(0.0, 0.0, g / lambda), lambda)
}

/// The eCMP and `λ` the feet apply for a commanded pair: in the support, pushing with at
/// most [`FORCE_LIMIT`] body weights. Validation gives every instant a contact whose sole
/// has area; were there none, the feet could give no force at all.
fn applied_force(
    ground: &Ground,
    x: Vector3<f64>,
    commanded: Vector3<f64>,
    lambda: f64,
    g: f64,
) -> (Vector3<f64>, f64) {
    let (applied, lambda) = match &ground.support {
        Some(region) => contact_force(region, x, commanded, lambda),
        None => (x, 0.0),
    };
    let height = x.z - applied.z;
    let lambda = if height > 0.0 && lambda.is_finite() {
        lambda.clamp(0.0, FORCE_LIMIT * g / height)
    } else {
        0.0
    };
    (applied, lambda)
}

/// Simulates a walk of `plan` with the planner in the loop, keeping every row. Fails only
/// when the settings are invalid ([`SimulationSettings::validate`]) or there is no first
/// plan.
///
/// ```
/// use dcm_planner::Planner;
/// use dcm_planner::plan::{Contact, Foot, Plan, Sole};
/// use dcm_planner::simulation::{Push, SimulationSettings, simulate};
/// use nalgebra::Vector3;
/// let stand = |y: f64| Contact { position: [0.0, y, 0.0], yaw: 0.0, activation: 0.0, deactivation: 2.0, adjust: None };
/// let plan = Plan::new(0.53, 0.1, Sole::rectangle(0.2, 0.08), vec![
///     Foot::new("left", vec![stand(0.07)]),
///     Foot::new("right", vec![stand(-0.07)]),
/// ]);
/// let mut settings = SimulationSettings::default();
/// settings.pushes = vec![Push { t: 0.5, velocity: Vector3::new(0.05, 0.0, 0.0) }];
/// let sim = simulate(Planner::default(), &plan, &settings)?;
/// assert!(!sim.fell && sim.replans > 0);
/// # Ok::<(), dcm_planner::PlanError>(())
/// ```
pub fn simulate(
    planner: Planner,
    plan: &Plan,
    settings: &SimulationSettings,
) -> Result<Simulation, PlanError> {
    let mut rows = Vec::new();
    let mut sim = simulate_streaming(planner, plan, settings, |row| {
        rows.push(row.clone());
        ControlFlow::Continue(())
    })?;
    sim.rows = rows;
    Ok(sim)
}

/// [`simulate`], handing each row to `on_row` as it is made instead of keeping it (memory
/// does not grow with the rows); `on_row` may stop the simulation (a closed output).
pub fn simulate_streaming(
    planner: Planner,
    plan: &Plan,
    settings: &SimulationSettings,
    mut on_row: impl FnMut(&SimulationRow) -> ControlFlow<()>,
) -> Result<Simulation, PlanError> {
    let wall = Instant::now();
    settings.validate(plan)?;
    let dt = 1.0 / settings.control_rate;
    let replan_deadline = ReplanDeadline::of(settings, &planner);
    let mut replanner = Replanner::new(planner, plan.clone())?;
    replanner
        .set_time_limit(settings.replan_time_limit)
        .map_err(|e| {
            PlanError::Invalid(ValidationError {
                field: "replan_time_limit".into(),
                message: e.to_string(),
            })
        })?;
    replanner.set_landing_lock(dt);
    replanner.set_horizon(settings.replan_horizon)?;
    replanner.set_max_iterations(settings.replan_max_iterations)?;
    replanner.set_check(settings.check_replans);
    replanner.set_step_adjustment(settings.step_adjustment);
    // The contacts where they stand: moved only by replans with step adjustment.
    let mut landed = plan.clone();
    let first: &Trajectory = replanner.trajectory();
    let (cold_solve_time, cold_iterations) = (first.report.solve_time, first.report.iterations);
    let mut first_plan_warnings = plan.plausibility_warnings();
    first_plan_warnings.extend(first.plausibility().warnings());
    let grid = plan.grid().expect("validated");
    let g = plan.gravity;
    let steps = (((grid.end - grid.start) + settings.settle) * settings.control_rate + 1e-9).floor()
        as usize;
    let mut x = Vector3::from(plan.initial_dcm().expect("validated"));
    let mut v = Vector3::zeros();
    let mut pushes = settings.pushes.clone();
    pushes.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut next_push = 0;
    let mut next_node = 1;
    let mut sim = Simulation {
        cold_solve_time,
        cold_iterations,
        first_plan_warnings,
        replan_deadline,
        foot_names: plan.feet.iter().map(|f| f.name.clone()).collect(),
        ..Simulation::default()
    };
    let mut grounds = GroundCache::default();
    // The plan's state at each instant, sampled into one node (no allocation per instant).
    let mut reference: TrajectoryNode = replanner.sample(grid.start);
    let mut last: Option<(f64, Vector3<f64>, Vector3<f64>)> = None;
    // The contacts' names of each row, kept between rows (no allocation per row).
    let mut names: Vec<String> = Vec::new();
    let mut feet: Vec<crate::FootState> = Vec::with_capacity(plan.feet.len());
    for j in 0..=steps {
        let t = round_time(grid.start + j as f64 * dt);
        while next_push < pushes.len() && pushes[next_push].t <= t + TIME_EPSILON {
            v += pushes[next_push].velocity;
            next_push += 1;
        }
        replanner.sample_into(t, &mut reference);
        let (omega, u) = (reference.omega, reference.omega_dot);
        let dcm = x + v / omega;
        // A state that is no longer finite ends the simulation as a fall; it cannot be a row.
        if !(x
            .iter()
            .chain(v.iter())
            .chain(dcm.iter())
            .all(|c| c.is_finite()))
        {
            sim.fell_at = Some(t);
            break;
        }
        let mut replanned = false;
        if replan_due(settings, &grid, next_node, t) {
            if settings.replan {
                replanned = replan(
                    &mut replanner,
                    &mut sim,
                    settings,
                    next_node,
                    t,
                    (x, v, omega),
                );
            }
            next_node += 1;
        }
        if replanned {
            replanner.sample_into(t, &mut reference);
            if settings.step_adjustment {
                landed = replanner.landed_plan();
                grounds = GroundCache::default();
            }
        }
        let (omega, u) = if replanned {
            (reference.omega, reference.omega_dot)
        } else {
            (omega, u)
        };
        let xi_ref = Vector3::from(reference.dcm);
        let xi_ref_rate = Vector3::from(replanner.dcm_rate(t));
        let (commanded, lambda_plan) = dcm_tracking(dcm, xi_ref, xi_ref_rate, omega, u, g);
        let ground = grounds.at(&landed, t);
        let (applied, lambda) = applied_force(ground, x, commanded, lambda_plan, g);
        let row = SimulationRow {
            t,
            com: x,
            com_velocity: v,
            dcm,
            dcm_ref: xi_ref,
            omega,
            omega_dot: u,
            ecmp: applied,
            ecmp_commanded: commanded,
            lambda,
            contacts: {
                names.clone_from(&ground.names);
                std::mem::take(&mut names)
            },
            replan: replanned,
            feet: {
                feet.clear();
                feet.extend((0..plan.feet.len()).map(|i| replanner.foot_at(i, t)));
                std::mem::take(&mut feet)
            },
        };
        sim.record(&row);
        last = Some((t, x, v));
        let stop = on_row(&row).is_break();
        names = row.contacts;
        feet = row.feet;
        if ground.distance_outside(x) > FALL_DISTANCE {
            sim.fell_at = Some(t);
            break;
        }
        if stop {
            break;
        }
        if j < steps {
            (x, v) = step(x, v, applied, lambda, g, dt);
        }
    }
    let end_t = last.map_or(grid.start, |(t, _, _)| t);
    if sim.fell_at.is_none()
        && let Some((t, com, velocity)) = last
        && (grounds.at(&landed, t).distance_outside(com) > 0.0 || velocity.norm() > REST_SPEED)
    {
        sim.fell_at = Some(t);
    }
    sim.fell = sim.fell_at.is_some();
    sim.footholds = replanner.footholds();
    sim.sim_time = end_t - grid.start;
    sim.wall_time = wall.elapsed();
    Ok(sim)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A replan that took over with implausible figures is counted, its warnings kept and
    /// dated; a plausible one is not counted.
    #[test]
    fn implausible_replans_are_counted_and_the_first_one_told() {
        let plan = crate::scenarios::flat_walk();
        let good = Planner::default().plan(&plan).unwrap();
        let mut sim = Simulation::default();
        sim.count_plausibility(0.5, &good);
        assert_eq!(sim.implausible_replans, 0);
        assert!(sim.first_implausible_replan.is_empty());
        // ω of 25 1/s (a CoM 1.6 cm high), as noisy measured states drifted it.
        let mut drifted = good.clone();
        for n in &mut drifted.nodes {
            n.omega = 25.0;
        }
        sim.count_plausibility(1.25, &drifted);
        let mut worse = drifted.clone();
        for n in &mut worse.nodes {
            n.omega = 30.0;
        }
        sim.count_plausibility(1.5, &worse);
        assert_eq!(sim.implausible_replans, 2);
        let first = sim.first_implausible_replan.join("\n");
        assert!(
            first.starts_with("the replan at 1.25 s: ω ranges over [25.000, 25.000] 1/s"),
            "{first}"
        );
    }

    #[test]
    fn the_plant_step_is_exact() {
        // Against a fine RK4 of ẍ = λ (x − e) − g ẑ.
        let (x0, v0, e) = (
            Vector3::new(0.1, -0.05, 0.55),
            Vector3::new(0.3, 0.1, -0.2),
            Vector3::new(0.02, 0.0, 0.0),
        );
        let (lambda, g, dt) = (18.0, 9.81, 0.01);
        let (x1, v1) = step(x0, v0, e, lambda, g, dt);
        let f = |x: Vector3<f64>| (x - e) * lambda - Vector3::new(0.0, 0.0, g);
        let (mut x, mut v) = (x0, v0);
        let h = dt / 1000.0;
        for _ in 0..1000 {
            let (k1x, k1v) = (v, f(x));
            let (k2x, k2v) = (v + k1v * (h / 2.0), f(x + k1x * (h / 2.0)));
            let (k3x, k3v) = (v + k2v * (h / 2.0), f(x + k2x * (h / 2.0)));
            let (k4x, k4v) = (v + k3v * h, f(x + k3x * h));
            x += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
            v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        }
        assert!(
            (x1 - x).norm() < 1e-12 && (v1 - v).norm() < 1e-10,
            "{x1} vs {x}"
        );
        // Free fall with λ = 0.
        let (x2, v2) = step(x0, v0, e, 0.0, g, dt);
        assert!(
            (x2.z - (x0.z + v0.z * dt - 0.5 * g * dt * dt)).abs() < 1e-15
                && (v2.z - (v0.z - g * dt)).abs() < 1e-15
        );
    }

    #[test]
    fn projection_lands_on_the_nearest_point_inside() {
        let sole = |x: f64, z: f64| {
            vec![
                [x + 0.1, 0.04, z],
                [x - 0.1, 0.04, z],
                [x - 0.1, -0.04, z],
                [x + 0.1, -0.04, z],
            ]
        };
        let flat = SupportRegion::from_soles(&[sole(0.0, 0.0)]).unwrap();
        assert_eq!(flat.nearest_point([0.3, 0.0, 0.2]), [0.1, 0.0, 0.0]);
        assert_eq!(flat.nearest_point([0.05, 0.01, 0.0]), [0.05, 0.01, 0.0]);
        let step_up = SupportRegion::from_soles(&[sole(0.0, 0.0), sole(0.3, 0.1)]).unwrap();
        let p = step_up.nearest_point([0.15, 0.3, 0.05]);
        assert!(step_up.violation(p) <= 1e-9, "{p:?}");
        assert!(
            (p[1] - 0.04).abs() < 1e-6,
            "the nearest point is on the side face: {p:?}"
        );
    }
}
