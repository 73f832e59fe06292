//! Replanning from the measured state: the plan's problem on the nodes `k..N`
//! of its grid (or a receding window of them), started at the measured DCM and the current
//! `ω` at a node or at any instant between nodes, the rate terms joining the inputs in force
//! before the interval, the reference and the end unchanged; warm-started from the plan in
//! force, primal and dual values shifted by the nodes elapsed.
//!
//! What does not change between replans — the supports of every interval, the reference —
//! is computed once, when the replanner is made.

use crate::geometry::SupportRegion;
use crate::ipopt::{Options, Solution, WarmStart};
use crate::linear_solver::{PatternMemory, with_memory};
use crate::plan::{Plan, TIME_EPSILON, TimeGrid};
use crate::planner::{Solve, Start};
use crate::reference::DcmReference;
use crate::replan_info::ReplanInfo;
use crate::replan_request::{At, Measurement, ReplanError, State};
use crate::step_adjustment::{AdjustmentStart, StepAdjustmentProblem, VARIABLES_PER_CONTACT};
use crate::transcription::{DcmNlp, VariableLayout};
use crate::{PlanError, Planner, Trajectory};
use nalgebra::Vector3;
use std::time::{Duration, Instant};

/// How far (m) the measured DCM may be from the plan in force's for a replan to start from
/// the plan in force's solution; farther (after a push), it starts cold, from the plan's own
/// initial guess. A warm start sits at the end of the barrier path (μ = 1e-9) with the plan
/// in force's active set, and after a push that set changes: on the 6-step walk at 0.05 s
/// with a 2 s window, a 0.6 m/s push at mid single support (0.14 m of DCM) took 42 warm
/// iterations and 15 cold ones, 0.8 m/s with step adjustment 48–76 warm and 20–22 cold; at
/// 1–3 mm off the plan warm starts take 3–5 iterations where cold ones take ~8–12.
pub(crate) const WARM_START_RADIUS: f64 = 0.02;

/// How far (m) the measured DCM must be from the plan in force's for a replan to move times
/// (step timing): times answer disturbances. The exact penalty alone holds a replan from the
/// plan's own state, but at 1 per second it let the sub-millimetre tracking errors of an
/// unpushed closed-loop walk move a time by 38 ms; iCub tracks within 5–9 mm unpushed.
pub(crate) const RETIME_RADIUS: f64 = 0.01;

/// A replan's outcome.
#[derive(Debug, Clone)]
pub struct Replan {
    /// The new plan in force, nodes `k..N` at their absolute times.
    pub trajectory: Trajectory,
    /// Ipopt's iterations.
    pub iterations: usize,
    /// The whole replan call.
    pub time: Duration,
    /// Whether it started from the previous plan (else from the plan's own initial guess).
    pub warm: bool,
}

/// Holds a plan and the solution in force, and replans from measured states.
///
/// ```
/// use dcm_planner::{Measurement, Planner, Replanner, plan::{Contact, Foot, Plan, Sole}};
/// use nalgebra::Vector3;
/// let stand = |y: f64| Contact { position: [0.0, y, 0.0], yaw: 0.0, activation: 0.0, deactivation: 1.5, adjust: None };
/// let plan = Plan::new(0.53, 0.1, Sole::rectangle(0.2, 0.08), vec![
///     Foot::new("left", vec![stand(0.07)]),
///     Foot::new("right", vec![stand(-0.07)]),
/// ]);
/// let mut replanner = Replanner::new(Planner::default(), plan)?;
/// // At 0.45 s the robot is measured 2 cm/s faster forward than planned: plan again from there.
/// let now = replanner.sample(0.45);
/// let velocity = Vector3::from(now.com_velocity) + Vector3::new(0.02, 0.0, 0.0);
/// let replan = replanner.replan(Measurement::at(0.45, now.com.into(), velocity))?;
/// assert!(replan.trajectory.nodes[0].t == 0.45);
/// let next = replanner.sample(0.5); // the new plan in force
/// # let _ = next;
/// # Ok::<(), dcm_planner::PlanError>(())
/// ```
pub struct Replanner {
    planner: Planner,
    plan: Plan,
    grid: TimeGrid,
    regions: Vec<SupportRegion>,
    reference: DcmReference,
    warm_options: Options,
    /// The wall-time limit of every replan (not of the first plan).
    time_limit: Option<Duration>,
    /// The receding window, s (`None`: the whole rest of the plan).
    horizon: Option<f64>,
    /// Whether replans are checked by the independent check.
    check: bool,
    /// The iteration cap of replans (warm ones have it in `warm_options`).
    max_iterations: Option<i32>,
    /// The latest plan that reaches the plan's end, followed beyond a window's end.
    tail: Option<Trajectory>,
    /// The plan in force: the grid interval its node 0 lies in, how far into it, the inputs
    /// in force before that interval (none before the plan's first), the DCM at that
    /// interval's start node, and its NLP, solution and trajectory.
    first: usize,
    first_offset: f64,
    before: Option<([f64; 3], f64)>,
    anchor: [f64; 3],
    nlp: DcmNlp,
    solution: Solution,
    trajectory: Trajectory,
    /// Whether replans may move the contacts not yet on the ground.
    step_adjustment: bool,
    /// Every contact's displacement under the plan in force ([`Plan::contact_ids`] order,
    /// foot frame): fixed from the contact's activation on.
    displacements: Vec<[f64; 2]>,
    /// How far replans moved every contact's activation and deactivation from the plan as
    /// written (s, [`Plan::contact_ids`] order; step timing).
    time_shifts: Vec<[f64; 2]>,
    /// Every contact's own `τ` summed over the replans (s): what its timing bounds hold.
    own_timing: Vec<f64>,
    /// The step adjustment of the plan in force's NLP, if it had one.
    adjustment: Option<StepAdjustmentProblem>,
    /// A contact landing sooner than this (s) after a replan's start does not move.
    landing_lock: f64,
    /// What the native solver kept of the KKT patterns met so far (orderings, assemblies,
    /// analyses): a window's patterns repeat with the gait.
    patterns: PatternMemory,
    /// The figures of the latest replan, and whether the one running started warm.
    last: Option<ReplanInfo>,
    attempted_warm: bool,
}

/// What a replan's NLP stands on ([`Replanner::window`]).
struct Window {
    adjustment: Option<StepAdjustmentProblem>,
    regions: Vec<SupportRegion>,
    reference: DcmReference,
    /// The contacts where they are, when any has moved or may move.
    landed: Option<Plan>,
}

/// Where a contact stands: on the ground from `activation`, at `position`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
pub struct Foothold {
    /// The foot's name.
    pub foot: String,
    /// The contact's activation, s.
    pub activation: f64,
    /// The contact's deactivation, s.
    pub deactivation: f64,
    /// The position of its foot frame, m.
    pub position: [f64; 3],
}

impl Replanner {
    /// Plans `plan` cold, and holds it.
    pub fn new(planner: Planner, plan: Plan) -> Result<Self, PlanError> {
        let started = Instant::now();
        let mut t = planner.transcribe(&plan)?;
        let com0 = plan.initial_dcm().expect("validated");
        let how = Solve {
            started,
            warm: None,
            options: None,
            measured: None,
            com0,
            first_node: 0,
            time_limit: planner.settings().time_limit,
            check: true,
            written: None,
        };
        let (trajectory, solution) = planner.solve(&plan, &mut t, how)?;
        // A warm start sits near the solution: the barrier at its final size (Ipopt stops at
        // `tol` = 1e-8, so μ = 1e-9 needs no decrease), no push off the bounds for the
        // variables and the multipliers, and a small one for the slacks (a slack left at its
        // bound makes a replan after a push change its active set in many short steps).
        // Measured on `replan_bench` (1–3 mm offsets, median iterations): μ₀ = 1e-6 and the
        // variables' pushes only, 6; μ₀ = 1e-9, 5; and the slacks' pushes at 1e-4, 4 (at
        // 1e-9, 3, but 10 against a cold 8 after a 1.8 cm push, before such pushes started
        // cold). Mean iterations of every node's replan, offsets of ±1, ±5 and ±15 mm, with
        // the slacks' push at 1e-4 / 1e-5 / 1e-6: 30-step walk, 2 s window, 3.76 / 3.49 /
        // 3.52, 3.90 / 3.56 / 3.57, 5.11 / 4.73 / 4.69; paper's stairs 3.78 / 3.62 / 3.46,
        // 3.92 / 3.81 / 3.62, 4.14 / 3.95 / 3.68; but a 1.8 cm push on the stairs (still
        // warm, under `WARM_START_RADIUS`) at nodes 5, 12, 25: 6, 6, 7 / 7, 4, 7 / 8, 4, 8,
        // where a cold start takes 13, 13, 8. Hence 1e-5.
        let mut warm_options = planner.settings().ipopt.to_builder().mu_init(1e-9);
        for (push, value) in [
            ("warm_start_bound_push", 1e-9),
            ("warm_start_bound_frac", 1e-9),
            ("warm_start_mult_bound_push", 1e-9),
            ("warm_start_slack_bound_push", 1e-5),
            ("warm_start_slack_bound_frac", 1e-5),
        ] {
            warm_options = warm_options.raw(push, crate::ipopt::OptionValue::Num(value));
        }
        let warm_options = warm_options
            .build()
            .map_err(|e| PlanError::Solver(e.into()))?;
        Ok(Self {
            grid: t.grid,
            regions: t.regions,
            reference: t.reference,
            planner,
            warm_options,
            time_limit: None,
            horizon: None,
            check: true,
            max_iterations: None,
            tail: None,
            first: 0,
            first_offset: 0.0,
            before: None,
            anchor: trajectory.nodes[0].dcm,
            nlp: t.nlp,
            solution,
            trajectory,
            step_adjustment: false,
            displacements: vec![[0.0; 2]; plan.contact_ids().len()],
            time_shifts: vec![[0.0; 2]; plan.contact_ids().len()],
            own_timing: vec![0.0; plan.contact_ids().len()],
            adjustment: None,
            landing_lock: 0.0,
            patterns: PatternMemory::new(),
            last: None,
            attempted_warm: false,
            plan,
        })
    }

    /// Whether replans from now on may move the contacts that activate after their start,
    /// each within its box (the contact's `adjust` or the plan's `step_adjustment`, by
    /// default ±0.15 m along the foot and ±0.08 m across), at the cost
    /// `weight·(10·|d|₁ + ‖d‖²)` (an exact penalty: undisturbed, nothing moves), the soles of
    /// different feet on the ground together kept `clearance` apart and a contact moved at
    /// most `max_speed·Δ` when it lands `Δ` s after the replan. The reference keeps the
    /// contacts not yet landed as written. Off by default; the first plan never moves a
    /// contact.
    pub fn set_step_adjustment(&mut self, on: bool) {
        self.step_adjustment = on;
    }

    /// With step adjustment, a contact landing sooner than `period` s after a replan's start
    /// stays where the plan in force puts it (a control loop gives its control period: the
    /// foot lands before the next command). Default 0.
    pub fn set_landing_lock(&mut self, period: f64) {
        self.landing_lock = if period.is_finite() {
            period.max(0.0)
        } else {
            0.0
        };
    }

    /// Whether replans may move contacts ([`Replanner::set_step_adjustment`]).
    pub fn step_adjustment(&self) -> bool {
        self.step_adjustment
    }

    /// The NLP the plan in force solved, and the node layout of its window: what tests and
    /// benchmarks read of it (its sets, its model at dual numbers); not part of the stable
    /// API.
    #[doc(hidden)]
    pub fn nlp_in_force(&self) -> (&DcmNlp, VariableLayout) {
        let intervals = self.trajectory.nodes.len() - 1;
        (&self.nlp, VariableLayout { intervals })
    }

    /// The same NLP to evaluate, as Ipopt does (its callbacks keep scratch space), and not to
    /// replace: the whole-NLP derivative proof's; not part of the stable API.
    #[doc(hidden)]
    pub fn nlp_in_force_to_evaluate(&mut self) -> &mut dyn crate::ipopt::NlpProblem {
        &mut self.nlp
    }

    /// Every contact of the plan ([`Plan::contact_ids`] order) where the plan in force puts
    /// it: a contact that has activated stays where it landed.
    pub fn footholds(&self) -> Vec<Foothold> {
        (0..self.displacements.len())
            .map(|i| self.foothold(i).expect("one displacement per contact"))
            .collect()
    }

    /// Contact `i` of [`Replanner::footholds`] alone (`None` past the last), with its id.
    pub fn foothold(&self, i: usize) -> Option<Foothold> {
        let mut at = i;
        for foot in &self.plan.feet {
            match foot.contacts.get(at) {
                Some(c) => {
                    let [on, off] = self.time_shifts[i];
                    return Some(Foothold {
                        foot: foot.name.clone(),
                        activation: shifted(c.activation, on),
                        deactivation: shifted(c.deactivation, off),
                        position: c.displaced_position(self.displacements[i]),
                    });
                }
                None => at -= foot.contacts.len(),
            }
        }
        None
    }

    /// The plan with every contact where and when the plan in force puts it (the plan
    /// itself until a replan with step adjustment moves one).
    pub fn landed_plan(&self) -> Plan {
        self.timed_plan().displaced(&self.displacements)
    }

    /// The plan with every contact's times where the plan in force puts them (step timing),
    /// its positions as written.
    fn timed_plan(&self) -> std::borrow::Cow<'_, Plan> {
        timed(&self.plan, &self.time_shifts)
    }

    /// The plan in force.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The node the plan in force starts at.
    pub fn first_node(&self) -> usize {
        self.first
    }

    /// The wall-time limit of every replan from now on (`None`: no limit; the first plan is
    /// not bound by it). A replan past it fails with [`PlanError::TimeLimit`] at its first
    /// derivative evaluation after the limit (building the NLP and Ipopt's set-up before the first
    /// evaluation cannot be cut short), and the plan in force stays. A limit of 0 or above
    /// [`MAX_TIME_LIMIT_S`](crate::time_limit::MAX_TIME_LIMIT_S) is refused; the setting is
    /// then unchanged.
    pub fn set_time_limit(
        &mut self,
        limit: Option<Duration>,
    ) -> Result<(), crate::time_limit::TimeLimitError> {
        if let Some(l) = limit {
            crate::time_limit::check(l)?;
        }
        self.time_limit = limit;
        Ok(())
    }

    /// Whether every replan from now on is re-checked by [`crate::verify::verify_replan`]
    /// (default: yes). A control loop may leave it out (the first plan is always
    /// checked); an unchecked replan's `report.max_violation` is NaN.
    pub fn set_check(&mut self, check: bool) {
        self.check = check;
    }

    /// Caps the Ipopt iterations of every replan from now on (`None`: the planner's own
    /// `max_iter`); a replan that reaches the cap fails and the plan in force stays.
    pub fn set_max_iterations(&mut self, cap: Option<usize>) -> Result<(), PlanError> {
        let cap = cap.map(|c| i32::try_from(c).unwrap_or(i32::MAX));
        let base = self.planner.settings().ipopt.max_iter();
        self.warm_options = self
            .warm_options
            .to_builder()
            .max_iter(cap.unwrap_or(base))
            .build()
            .map_err(|e| PlanError::Solver(e.into()))?;
        self.max_iterations = cap;
        Ok(())
    }

    /// The receding window of every replan from now on: a replan ends at the first
    /// grid node at or after `t + horizon` s, with the terminal cost in place of the end at
    /// rest when that is before the plan's end; `None` (the default): the whole rest of the
    /// plan. With a window the cost of a replan does not grow with the plan's length.
    pub fn set_horizon(&mut self, horizon: Option<f64>) -> Result<(), PlanError> {
        if let Some(h) = horizon
            && !(h.is_finite() && h > 0.0)
        {
            return Err(ReplanError::Horizon(h).into());
        }
        self.horizon = horizon;
        Ok(())
    }

    /// The receding window ([`Replanner::set_horizon`]).
    pub fn horizon(&self) -> Option<f64> {
        self.horizon
    }

    /// The state the plan in force asks for at `t`: its dense output within its window and,
    /// beyond a window's end, the latest plan that reaches the plan's end.
    pub fn sample(&self, t: f64) -> crate::TrajectoryNode {
        self.followed(t, false).sample(t)
    }

    /// [`Replanner::sample`] into `out`, reusing its storage ([`Trajectory::sample_into`]).
    pub fn sample_into(&self, t: f64, out: &mut crate::TrajectoryNode) {
        self.followed(t, false).sample_into(t, out)
    }

    /// The state of foot `foot` (the plan's order of feet) at `t`, as the plan in force has
    /// it: its footholds cover the whole plan (beyond its window, where the contacts stand
    /// under it), and a swing it moved carries on from where the foot was. No allocation.
    ///
    /// # Panics
    /// If `foot` is not below the plan's number of feet.
    pub fn foot_at(&self, foot: usize, t: f64) -> crate::FootState {
        self.trajectory.foot_at(foot, t)
    }

    /// The time derivative of [`Replanner::sample`]'s DCM ([`Trajectory::dcm_rate`]).
    pub fn dcm_rate(&self, t: f64) -> [f64; 3] {
        // At the window's end itself the rate is the one leaving it.
        self.followed(t, true).dcm_rate(t)
    }

    /// The DCM reference's rate `ξ̇*` at `t`, of the plan [`Replanner::sample`] follows there.
    pub fn dcm_ref_rate(&self, t: f64) -> [f64; 3] {
        self.followed(t, false).reference.velocity(t)
    }

    /// The plan the robot follows at `t`: the plan in force within its window, the latest
    /// plan that reaches the plan's end after it (and at its end, `at_the_end`).
    fn followed(&self, t: f64, at_the_end: bool) -> &Trajectory {
        let end = self.window_end();
        match &self.tail {
            Some(tail) if t > end || (at_the_end && t >= end) => tail,
            _ => &self.trajectory,
        }
    }

    /// Where the plan in force ends: the plan's end or its window's.
    fn window_end(&self) -> f64 {
        self.trajectory.nodes.last().map_or(f64::INFINITY, |n| n.t)
    }

    /// Replans from `from` (measured at an instant or at a node of the plan's grid; see
    /// [`Measurement`]), warm-started unless asked otherwise; the new plan is held only if it
    /// is found (else the plan in force stays). A replan from the planned state reproduces
    /// the plan's remainder. Refused before any solve ([`PlanError::InvalidReplan`]) for a
    /// time or node it cannot start from and for a non-finite state or `ω ≤ 0`.
    pub fn replan(&mut self, from: Measurement) -> Result<Replan, PlanError> {
        self.recorded(|s| {
            let (k, offset) = match from.at {
                At::Time(t) => s.locate(t)?,
                At::Node(k) => (k, 0.0),
            };
            let omega = from
                .omega
                .unwrap_or_else(|| s.sample(s.grid.time(k) + offset).omega);
            match from.state {
                State::Com { com, com_velocity } => {
                    check_state(&[("com", com), ("com_velocity", com_velocity)], omega)?;
                    let dcm = com + com_velocity / omega;
                    s.replan_inner(k, offset, dcm, omega, from.warm, Some(com.into()))
                }
                State::Dcm(dcm) => {
                    check_state(&[("dcm", dcm)], omega)?;
                    s.replan_inner(k, offset, dcm, omega, from.warm, None)
                }
            }
        })
    }

    /// The figures of the latest replan (`None` before the first): how it ended, Ipopt's
    /// status and iterations, warm or cold, how long it took. A failed replan leaves the plan
    /// in force, but not this.
    pub fn last(&self) -> Option<ReplanInfo> {
        self.last
    }

    /// Runs a replan and keeps its figures for [`Replanner::last`].
    fn recorded(
        &mut self,
        replan: impl FnOnce(&mut Self) -> Result<Replan, PlanError>,
    ) -> Result<Replan, PlanError> {
        let started = Instant::now();
        self.attempted_warm = false;
        let result = replan(self);
        self.last = Some(ReplanInfo::of(
            &result,
            self.attempted_warm,
            started.elapsed(),
        ));
        result
    }

    /// The grid interval `t` lies in and how far into it (0 within 1e-9 s of a node).
    fn locate(&self, t: f64) -> Result<(usize, f64), PlanError> {
        let g = &self.grid;
        if !(t.is_finite() && t >= g.start - 1e-9 && t < g.end - 1e-9) {
            return Err(ReplanError::TimeOutsideThePlan {
                t,
                start: g.start,
                end: g.end,
            }
            .into());
        }
        let s = ((t - g.start) / g.step).max(0.0);
        let nearest = s.round() as usize;
        if (t - g.time(nearest)).abs() <= 1e-9 {
            return Ok((nearest, 0.0));
        }
        let k = (s.floor() as usize).min(g.intervals - 1);
        Ok((k, t - g.time(k)))
    }

    /// A replan whose node 0 lies `offset` into grid interval `k`.
    fn replan_inner(
        &mut self,
        k: usize,
        offset: f64,
        dcm: Vector3<f64>,
        omega: f64,
        warm: bool,
        com: Option<[f64; 3]>,
    ) -> Result<Replan, PlanError> {
        let started = Instant::now();
        self.check_start(k, offset)?;
        let shift = k - self.first;
        let t_start = self.grid.time(k) + offset;
        // The inputs in force just before grid node k and the DCM at it, as the plan in force
        // has them at those times (its nodes may be off the grid after a replan moved times);
        // the inputs in progress, held only while its nodes are on the grid: otherwise none of
        // its inputs spans the grid's interval k, and held, the one in progress made a replan
        // between nodes from the plan in force's own state infeasible.
        let (before, anchor) = if shift > 0 {
            let t_k = self.grid.time(k);
            (Some(self.inputs_before(t_k)), self.sample(t_k).dcm)
        } else {
            (self.before, self.anchor)
        };
        let in_progress = self.node_in_force(k);
        let in_progress = (in_progress.vrp, in_progress.omega_dot);
        let start = Start::Measured {
            dcm: dcm.into(),
            omega,
            before,
            first_offset: offset,
            dcm_anchor: (offset > 0.0).then_some(anchor),
            held: (offset > 0.0 && !self.nodes_moved()).then_some(in_progress),
        };
        let (grid, end_node) = self.window_grid(k, t_start);
        let reaches_the_end = end_node == self.grid.intervals;
        let Window {
            adjustment,
            regions,
            reference,
            landed,
        } = self.window(&grid, k, end_node, t_start, dcm);
        let mut t = self.planner.build(
            &self.plan,
            grid,
            regions,
            reference,
            start,
            reaches_the_end,
            adjustment,
        );
        // The plan the solution is read and checked against: the written one, which the
        // NLP's displacements apply to, or the contacts where they landed when none moves.
        let solve_plan = match landed {
            Some(p) if t.adjustment.is_none() => std::borrow::Cow::Owned(p),
            _ => timed(&self.plan, &self.time_shifts),
        };
        // A start the shift cannot map (never, for NLPs this replanner builds) is a cold one,
        // and so is a start far from the plan in force (a push): see `WARM_START_RADIUS`.
        let planned = self.sample(crate::plan::round_time(t_start)).dcm;
        let off_plan = (Vector3::from(planned) - dcm).norm() > WARM_START_RADIUS;
        let guess = if warm && !off_plan {
            self.shifted(k, &t.nlp, t.layout, t.adjustment.as_ref())
        } else {
            None
        };
        // A cold replan (no shift possible) keeps the iteration cap too.
        let capped = match (&guess, self.max_iterations) {
            (None, Some(cap)) => Some(
                self.planner
                    .settings()
                    .ipopt
                    .to_builder()
                    .max_iter(cap)
                    .build()
                    .map_err(|e| PlanError::Solver(e.into()))?,
            ),
            _ => None,
        };
        let com0 = com.unwrap_or_else(|| self.sample(crate::plan::round_time(t_start)).com);
        let how = Solve {
            started,
            warm: guess.as_ref(),
            options: match (&guess, &capped) {
                (Some(_), _) => Some(&self.warm_options),
                (None, Some(options)) => Some(options),
                (None, None) => None,
            },
            measured: Some((dcm.into(), omega)),
            com0,
            first_node: k,
            time_limit: self.time_limit,
            check: self.check,
            written: Some(&self.plan),
        };
        let warm = guess.is_some();
        self.attempted_warm = warm;
        let planner = &self.planner;
        let (mut trajectory, solution) = with_memory(&mut self.patterns, || {
            planner.solve(&solve_plan, &mut t, how)
        })?;
        let iterations = solution.iterations;
        if let Some(a) = &t.adjustment {
            self.displacements = a.displacements(&solution.x);
            if !a.timed.is_empty() {
                for (total, tau) in self
                    .own_timing
                    .iter_mut()
                    .zip(a.taus(&solve_plan, &solution.x))
                {
                    *total += tau;
                }
                let moved = a.time_shifts(&solve_plan, &solution.x);
                for (total, s) in self.time_shifts.iter_mut().zip(moved) {
                    total[0] += s[0];
                    total[1] += s[1];
                }
            }
        }
        drop(solve_plan);
        // The feet carry on from the plan in force's: a foot in the air whose landing moved
        // (in place or in time) continues from where it is.
        trajectory.feet = match &t.adjustment {
            Some(_) => self
                .trajectory
                .feet
                .replanned(&self.landed_plan(), crate::plan::round_time(t_start)),
            None => self.trajectory.feet.clone(),
        };
        self.adjustment = t.adjustment.take();
        self.first = k;
        self.first_offset = offset;
        self.before = before;
        self.anchor = if offset > 0.0 { anchor } else { dcm.into() };
        self.solution = solution;
        self.nlp = t.nlp;
        // The plan in force that reached the end is what a window leaves to beyond its end.
        let replaced = std::mem::replace(&mut self.trajectory, trajectory.clone());
        if reaches_the_end {
            self.tail = None;
        } else if self.tail.is_none() {
            self.tail = Some(replaced);
        }
        Ok(Replan {
            trajectory,
            iterations,
            time: started.elapsed(),
            warm,
        })
    }

    /// The inputs `(VRP, ω̇)` the plan in force holds just before `t`: those of its last node
    /// before `t`, by its nodes' times (on the grid, grid node k − 1's for `t = t_k`; off it,
    /// after a replan moved times, whichever interval of the plan in force ends there).
    fn inputs_before(&self, t: f64) -> ([f64; 3], f64) {
        let nodes = &self.followed(t - 2.0 * TIME_EPSILON, false).nodes;
        let j = nodes.partition_point(|n| n.t < t - TIME_EPSILON).max(1) - 1;
        (nodes[j].vrp, nodes[j].omega_dot)
    }

    /// Whether the plan in force has nodes off the plan's grid (after a replan moved times):
    /// its node `j` is then not at grid node `first + j`.
    fn nodes_moved(&self) -> bool {
        self.trajectory.nodes[1..]
            .iter()
            .zip(self.first + 1..)
            .any(|(n, k)| (n.t - self.grid.time(k)).abs() > TIME_EPSILON)
    }

    /// Grid node `k` (`k ≥ first`) as the plan in force has it: beyond its window's end, as
    /// the latest plan that reaches the plan's end has it (what the controller follows there).
    fn node_in_force(&self, k: usize) -> &crate::TrajectoryNode {
        if let Some(node) = self.trajectory.nodes.get(k - self.first) {
            return node;
        }
        let t = self.grid.time(k);
        let followed = self.followed(t, false);
        followed
            .nodes
            .iter()
            .find(|n| (n.t - t).abs() <= 1e-9)
            .unwrap_or_else(|| followed.nodes.last().expect("a plan has nodes"))
    }

    /// A replan must start after the plan in force with two whole intervals left.
    fn check_start(&self, k: usize, offset: f64) -> Result<(), PlanError> {
        let n = self.grid.intervals;
        let after_the_plan_in_force =
            k > self.first || (k == self.first && offset > self.first_offset + 1e-9);
        if after_the_plan_in_force && k <= n.saturating_sub(2) {
            return Ok(());
        }
        let at = crate::plan::round_time(self.grid.time(k) + offset);
        let start = crate::plan::round_time(self.grid.time(self.first) + self.first_offset);
        Err(ReplanError::StartOutOfRange {
            at,
            interval: k,
            in_force: start,
            in_force_interval: self.first,
            last_node: n.saturating_sub(2),
            last_time: self.grid.time(n.saturating_sub(2)),
        }
        .into())
    }

    /// The grid of a replan starting at `t_start` in interval `k`, and the plan grid's node
    /// it ends at: the first at or after `t_start + H`, or the plan's end.
    fn window_grid(&self, k: usize, t_start: f64) -> (TimeGrid, usize) {
        let n = self.grid.intervals;
        let end_node = match self.horizon {
            Some(h) => (((t_start + h - self.grid.start) / self.grid.step) - 1e-9)
                .ceil()
                .clamp((k + 1) as f64, n as f64) as usize,
            None => n,
        };
        let grid = TimeGrid {
            start: self.grid.time(k),
            end: if end_node == n {
                self.grid.end
            } else {
                self.grid.time(end_node)
            },
            step: self.grid.step,
            intervals: end_node - k,
        };
        (grid, end_node)
    }

    /// What a replan on `grid` (grid nodes `k..end_node`, starting at `t_start`) stands on:
    /// the supports and the reference of the contacts where they are under the plan in force
    /// (as written until step adjustment moves one; computed once for the replanner then) and,
    /// with step adjustment, the contacts it may move.
    fn window(
        &self,
        grid: &TimeGrid,
        k: usize,
        end_node: usize,
        t_start: f64,
        dcm: Vector3<f64>,
    ) -> Window {
        let moved = self.displacements.iter().any(|d| *d != [0.0, 0.0])
            || self.time_shifts.iter().any(|s| *s != [0.0, 0.0]);
        if !self.step_adjustment && !moved {
            return Window {
                adjustment: None,
                regions: self.regions[k..end_node].to_vec(),
                reference: self.reference.clone(),
                landed: None,
            };
        }
        let timed_plan = self.timed_plan();
        let timing_in_force = &self.own_timing;
        let adjustment = if self.step_adjustment {
            // Step timing answers disturbances: see `RETIME_RADIUS`.
            let planned = self.sample(crate::plan::round_time(t_start)).dcm;
            let start = AdjustmentStart {
                may_retime: (Vector3::from(planned) - dcm).norm() > RETIME_RADIUS,
                timing_in_force,
                displacements: &self.displacements,
                t_start: crate::plan::round_time(t_start),
                landing_lock: self.landing_lock,
                first_variable: VariableLayout {
                    intervals: grid.intervals,
                }
                .len(),
            };
            StepAdjustmentProblem::new(&timed_plan, grid, start)
        } else {
            None
        };
        let landed = match &adjustment {
            Some(a) => a.base.clone(),
            None => timed_plan.displaced(&self.displacements),
        };
        Window {
            adjustment,
            regions: (0..grid.intervals)
                .map(|i| {
                    SupportRegion::from_soles(&landed.interval_soles(grid, i))
                        .expect("validated: every interval has a sole with area")
                })
                .collect(),
            reference: DcmReference::for_plan(&landed).expect("validated"),
            landed: Some(landed),
        }
    }

    /// The solution in force shifted to start at node `k` of the grid, for the NLP `next`
    /// (with its step adjustment `adjustment`): variables node by node, constraint
    /// multipliers as each set lays out its rows; displacements contact by contact and the
    /// mixing variables interval by interval where the plan in force had them, else the new
    /// NLP's own start.
    fn shifted(
        &self,
        k: usize,
        next: &DcmNlp,
        next_layout: VariableLayout,
        adjustment: Option<&StepAdjustmentProblem>,
    ) -> Option<WarmStart> {
        use crate::ipopt::NlpProblem;
        let s = &self.solution;
        let shift = k - self.first;
        let lambda = match (&self.adjustment, adjustment) {
            (None, None) => next.shifted_multipliers(&self.nlp, &s.lambda, shift)?,
            _ => next.shifted_multipliers_where_rows_match(&self.nlp, &s.lambda, shift),
        };
        // Node `shift` of the plan in force starts the new variables; a longer window
        // repeats the last node and the last interval's inputs of the plan in force.
        let old_intervals = self.trajectory.nodes.len() - 1;
        let (old_layout, new_layout) = (
            VariableLayout {
                intervals: old_intervals,
            },
            next_layout,
        );
        let new_len = next.num_variables();
        let node_len = new_layout.len();
        let mut x = vec![0.0; new_len];
        next.initial_point(&mut x);
        let (mut z_lower, mut z_upper) = (vec![0.0; new_len], vec![0.0; new_len]);
        let mut copy = |to: usize, from: usize| {
            x[to] = s.x[from];
            z_lower[to] = s.z_lower[from];
            z_upper[to] = s.z_upper[from];
        };
        for p in 0..node_len {
            let (node, slot) = new_layout.node_and_slot(p);
            let node = if VariableLayout::is_state_slot(slot) {
                (shift + node).min(old_intervals)
            } else {
                (shift + node).min(old_intervals - 1)
            };
            copy(p, old_layout.at(node, slot));
        }
        if let (Some(new), Some(old)) = (adjustment, &self.adjustment) {
            for a in &new.adjustable {
                if let Some(b) = old.adjustable.iter().find(|b| b.id == a.id) {
                    for i in 0..VARIABLES_PER_CONTACT {
                        copy(a.variable + i, b.variable + i);
                    }
                }
            }
            for &(node, first, count) in &new.mixing {
                if let Some(&(_, from, _)) = old
                    .mixing
                    .iter()
                    .find(|m| m.0 == node + shift && m.2 == count)
                {
                    for i in 0..3 * count {
                        copy(first + i, from + i);
                    }
                }
            }
        }
        Some(WarmStart {
            x,
            lambda,
            z_lower,
            z_upper,
        })
    }
}

/// `t` moved by `shift` (rounded as a grid time; `t` itself when it does not move).
fn shifted(t: f64, shift: f64) -> f64 {
    if shift == 0.0 {
        t
    } else {
        crate::plan::round_time(t + shift)
    }
}

/// `plan` with its contacts' times moved by `shifts` (itself when none moves).
fn timed<'a>(plan: &'a Plan, shifts: &[[f64; 2]]) -> std::borrow::Cow<'a, Plan> {
    if shifts.iter().all(|s| *s == [0.0, 0.0]) {
        std::borrow::Cow::Borrowed(plan)
    } else {
        std::borrow::Cow::Owned(plan.retimed(shifts))
    }
}

/// A replan's measured state must be finite, with `ω > 0`: refused before any solve.
fn check_state(vectors: &[(&'static str, Vector3<f64>)], omega: f64) -> Result<(), PlanError> {
    for (name, v) in vectors {
        if !v.iter().all(|c| c.is_finite()) {
            return Err(ReplanError::NotFinite {
                name,
                value: [v.x, v.y, v.z],
            }
            .into());
        }
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ReplanError::Omega(omega).into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The windows of a long walk repeat with its gait: the remembered orderings are met
    /// again, and each replan reaches the optimum that a replanner starting every replan's
    /// orderings afresh reaches.
    #[test]
    fn window_replans_reuse_the_orderings_of_their_patterns_and_reach_the_same_optima() {
        let plan = crate::scenarios::long_walk();
        let replanner = || {
            let mut r = Replanner::new(Planner::default(), plan.clone()).expect("plans");
            r.set_horizon(Some(2.0)).expect("a valid window");
            r.set_check(true);
            r
        };
        let (mut remembering, mut forgetting) = (replanner(), replanner());
        let offset = Vector3::new(1e-3, -5e-4, 0.0);
        for k in 1..100 {
            let at = remembering.sample(remembering.grid.time(k));
            let dcm = Vector3::from(at.dcm) + offset;
            forgetting.patterns = PatternMemory::new();
            let a = remembering
                .replan(Measurement::dcm_at_node(k, dcm).omega(at.omega))
                .expect("replans");
            let b = forgetting
                .replan(Measurement::dcm_at_node(k, dcm).omega(at.omega))
                .expect("replans");
            for (p, q) in a.trajectory.nodes.iter().zip(&b.trajectory.nodes) {
                let gap = (Vector3::from(p.dcm) - Vector3::from(q.dcm)).norm();
                assert!(gap < 1e-7, "replan {k}: DCMs {gap:e} m apart");
            }
        }
        let (hits, misses) = remembering.patterns.hits_and_misses();
        assert!(hits >= 40, "{hits} hits, {misses} misses");
        assert_eq!(forgetting.patterns.hits_and_misses().0, 0);
    }
}
