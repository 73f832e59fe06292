//! The planner: a plan in, a verified trajectory out.

use crate::geometry::SupportRegion;
use crate::ipopt::{
    LinearSolver, MuStrategy, Options, Solution, SolveError, Solver, Status, WarmStart,
};
use crate::plan::{Plan, TimeGrid, ValidationError};
use crate::reference::DcmReference;
use crate::step_adjustment::StepAdjustmentProblem;
use crate::trajectory::{SolveReport, Trajectory, TrajectoryNode, integrate_com};
use crate::transcription::constraints::{
    ContactSupport, DisplacedSupport, DisplacementSplit, DynamicsDefect, InitialConditions,
    MeasuredStart, PendulumFrequency, SoleClearance, StepTiming, TerminalRest,
};
use crate::transcription::{DcmNlp, NlpConstraint, NlpCost, VariableLayout, costs};
use crate::verify::{FootholdRules, Verification, verify, verify_footholds, verify_replan};
use std::time::{Duration, Instant};

/// The exact penalty on a displacement per unit of `step_adjustment.weight` (1/m): `weight`
/// is the price of moving a contact by 10 cm. The quadratic part is `weight·‖d‖²`. The
/// penalty must exceed what moving a foot is worth to an undisturbed plan (the multipliers
/// of the support rows the eCMP rides), and the lower it is the earlier a pushed robot steps:
/// measured on a 6-step walk at 0.1 s, weight 1, an undisturbed replan moved a foot 2.6 cm
/// at a penalty of 1/m and 2.2 cm at 2/m, none at 10/m; the 6-step walk at 0.05 s pushed by
/// 0.75 m/s at 2.8 s recovered at 10/m and 20/m, fell at 100/m.
pub(crate) const PENALTY_PER_WEIGHT: f64 = 10.0;

/// Lower bound on `ω` and on `ω² − ω̇`.
#[doc(hidden)]
pub const FREQUENCY_MINIMUM: f64 = 1e-3;

/// Why no trajectory came out.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The plan is invalid; nothing was solved.
    #[error("invalid plan: {0}")]
    Invalid(#[from] ValidationError),
    /// Ipopt found no optimal trajectory.
    #[error(
        "the solver found no optimal trajectory: Ipopt status {status} after {iterations} iterations{}",
        diagnosis.as_ref().map(|d| format!("; {d}")).unwrap_or_default()
    )]
    NotSolved {
        /// Ipopt's status.
        status: Status,
        /// Iterations made.
        iterations: usize,
        /// What the last iterate shows to make the plan impossible, where it shows it.
        diagnosis: Option<String>,
    },
    /// The solve ran out of its wall-time limit ([`PlannerSettings::time_limit`]).
    #[error("no trajectory within the time limit of {} s: the solve stopped after {iterations} iterations", limit.as_secs_f64())]
    TimeLimit {
        /// The limit.
        limit: Duration,
        /// Iterations made.
        iterations: usize,
    },
    /// The solver claimed an optimum that the independent check rejects.
    #[error("the solution fails the independent check: {0}")]
    Verification(Verification),
    /// The solver layer failed (option, panic, internal inconsistency).
    #[error(transparent)]
    Solver(SolveError),
    /// A replan was asked for with a state or a time it cannot start from (a node outside
    /// the plan in force, a non-finite state, `ω ≤ 0`); nothing was solved.
    #[error("invalid replan: {0}")]
    InvalidReplan(#[from] crate::ReplanError),
    /// The plan file could not be read or parsed (feature `yaml`), so that one error type
    /// carries a caller from the file to the trajectory with `?`.
    #[cfg(feature = "yaml")]
    #[error(transparent)]
    Load(#[from] crate::plan_file::PlanFileError),
}

/// Where the solve starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum InitialGuess {
    /// `ξ` on the reference `ξ*`, the eCMP at the centre of each node's support, `ω = ω_init`,
    /// `ω̇ = 0` (the default).
    #[default]
    Reference,
    /// Everything held at the initial state: `ξ = r = ξ_init`.
    InitialState,
}

/// Planner settings; [`PlannerSettings::default`] is what `dcm-plan` uses. New settings may
/// be added: start from the default and set fields (`let mut s = PlannerSettings::default();
/// s.time_limit = Some(..);`).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct PlannerSettings {
    /// Ipopt's options.
    pub ipopt: Options,
    /// Cap on the number of nodes `N + 1`.
    pub max_nodes: usize,
    /// Largest violation the independent check accepts (m, or the unit of the row).
    pub verify_tolerance: f64,
    /// Where the solve starts.
    pub initial_guess: InitialGuess,
    /// Wall time for the whole plan call; a solve still running then stops
    /// ([`PlanError::TimeLimit`]). `None`: no limit but Ipopt's iteration cap. Above 0 and
    /// at most [`MAX_TIME_LIMIT_S`](crate::time_limit::MAX_TIME_LIMIT_S), else the plan is
    /// refused ([`PlanError::Invalid`], field `time_limit`).
    pub time_limit: Option<Duration>,
    /// The sparse linear solver under Ipopt; overrides the one in `ipopt`. A native solve
    /// that fails as a linear-solver failure would ([`Status::ErrorInStepComputation`] and
    /// Ipopt's internal errors) is retried once with MUMPS.
    pub linear_solver: LinearSolver,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            // Monotone barrier from a small μ: our initial guess is close to feasible, and the
            // adaptive strategy's extra back-solves cost ~15 % more per solve (measured with
            // `examples/solver_levers.rs`, see the README's benchmark section). Ipopt's
            // infeasibility heuristics change no iteration of any bundled feasible plan and
            // make the native solver detect `unstoppable_push` in 24 iterations instead of
            // running into the iteration cap (MUMPS: 19 instead of 22).
            ipopt: Options::builder()
                .tol(1e-8)
                .constr_viol_tol(1e-9)
                .mu_strategy(MuStrategy::Monotone)
                .mu_init(1e-3)
                .expect_infeasible_problem(true)
                // Every bundled plan needs 5 to 14 iterations: 100 leave room for hard plans
                // and end a hopeless one at the paper's size in ~80 ms (12× a feasible
                // solve) instead of seconds; raise it in `ipopt` for plans that need more.
                .max_iter(100)
                .build()
                .expect("valid defaults"),
            max_nodes: crate::plan::DEFAULT_MAX_NODES,
            verify_tolerance: 1e-6,
            initial_guess: InitialGuess::Reference,
            linear_solver: LinearSolver::Native,
            time_limit: None,
        }
    }
}

/// What the last iterate of a failed solve shows to make the plan impossible: where its eCMP
/// is farthest outside the support of the feet on the ground, or which end condition fails.
fn diagnose(plan: &Plan, last: &Trajectory, first_node: usize) -> Option<String> {
    let check = verify(plan, last);
    const SHOWS: f64 = 1e-3;
    if check.support > SHOWS {
        let node = &last.nodes[check.support_node];
        return Some(format!(
            "the eCMP cannot stay in the support: at t = {:.3} s (node {}), with {} on the ground, the last iterate has it {:.3} m outside",
            node.t,
            first_node + check.support_node,
            node.contacts.join("+"),
            check.support
        ));
    }
    if check.end > SHOWS {
        return Some(format!(
            "the walk cannot end at rest over the last support: the last iterate misses the end conditions by {:.3}",
            check.end
        ));
    }
    if check.dynamics > SHOWS {
        let node = &last.nodes[check.dynamics_node];
        return Some(format!(
            "the DCM cannot be kept over the feet: from t = {:.3} s (node {}), with {} on the ground, the last iterate's DCM misses its step by {:.3} m, diverging from the eCMP the support allows",
            node.t,
            first_node + check.dynamics_node,
            node.contacts.join("+"),
            check.dynamics
        ));
    }
    None
}

/// How [`Planner::solve`] goes about a transcription.
pub(crate) struct Solve<'a> {
    /// When the plan call started (setup time, time limit).
    pub started: Instant,
    /// Primal and dual values to start from.
    pub warm: Option<&'a WarmStart>,
    /// Ipopt's options instead of the settings' (a warm start's).
    pub options: Option<&'a Options>,
    /// The measured start of a replan, checked instead of the plan's initial state.
    pub measured: Option<([f64; 3], f64)>,
    /// The CoM at the first node.
    pub com0: [f64; 3],
    /// The plan grid's index of the first node (0 for a plan; a replan's node), so that
    /// messages number nodes as the plan does.
    pub first_node: usize,
    /// The wall-time limit of this solve, from `started`.
    pub time_limit: Option<Duration>,
    /// Whether the solution is checked by [`verify`] (always for a plan; a replanner in a
    /// control loop may leave it out).
    pub check: bool,
    /// The plan as written, when the one solved has times that earlier replans moved (step
    /// timing): the check of the footholds holds every contact's own moves, summed over the
    /// replans, to the plan's bounds.
    pub written: Option<&'a Plan>,
}

/// How a transcribed horizon starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Start {
    /// The start: the plan's initial state, at rest in `ω̇`.
    Initial,
    /// A replan: `ξ` and `ω` measured at the first node, `first_offset`
    /// into its interval; the inputs in force before that interval, which the rate terms
    /// join (none before the plan's first interval); and, between nodes, the DCM at the
    /// interval's start, which the first DCM rate term joins, and the inputs of the interval
    /// in progress, which it keeps.
    Measured {
        dcm: [f64; 3],
        omega: f64,
        before: Option<([f64; 3], f64)>,
        first_offset: f64,
        dcm_anchor: Option<[f64; 3]>,
        held: Option<([f64; 3], f64)>,
    },
}

impl Start {
    /// How far into its interval the first node lies (0 at a node).
    fn first_offset(&self) -> f64 {
        match *self {
            Start::Initial => 0.0,
            Start::Measured { first_offset, .. } => first_offset,
        }
    }
}

/// The NLP of a plan with what it was built from.
pub struct Transcription {
    /// The NLP.
    pub nlp: DcmNlp,
    /// Its variable layout.
    pub layout: VariableLayout,
    /// The time grid.
    pub grid: TimeGrid,
    /// The support region at each node `k = 0..N−1`.
    pub regions: Vec<SupportRegion>,
    /// The DCM reference.
    pub reference: DcmReference,
    /// `ξ*(t_k)`, `k = 0..=N`.
    pub reference_at_nodes: Vec<[f64; 3]>,
    /// How far into its interval node 0 lies (0 but for a replan between nodes): node 0 is
    /// at `grid.start + first_offset`, node `k ≥ 1` at `grid.time(k)`.
    pub first_offset: f64,
    /// The contacts a replan with step adjustment may move, and how.
    pub(crate) adjustment: Option<StepAdjustmentProblem>,
}

impl Transcription {
    /// The time of node `k`.
    pub fn node_time(&self, k: usize) -> f64 {
        node_time(&self.grid, self.first_offset, k)
    }
}

fn node_time(grid: &TimeGrid, first_offset: f64, k: usize) -> f64 {
    if k == 0 {
        crate::plan::round_time(grid.start + first_offset)
    } else {
        grid.time(k)
    }
}

/// Plans DCM trajectories.
///
/// ```no_run
/// use dcm_planner::{Planner, plan::{Contact, Foot, Plan, Sole}};
/// let stand = |y: f64| Contact { position: [0.0, y, 0.0], yaw: 0.0, activation: 0.0, deactivation: 1.0, adjust: None };
/// let plan = Plan::new(0.53, 0.1, Sole::rectangle(0.2, 0.08), vec![
///     Foot::new("left", vec![stand(0.07)]),
///     Foot::new("right", vec![stand(-0.07)]),
/// ]);
/// let trajectory = Planner::default().plan(&plan)?;
/// println!("{} nodes, objective {}", trajectory.nodes.len(), trajectory.report.objective);
/// # Ok::<(), dcm_planner::PlanError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Planner {
    settings: PlannerSettings,
}

impl Planner {
    /// A planner with these settings.
    pub fn new(settings: PlannerSettings) -> Self {
        Self { settings }
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// Validates the plan and builds its NLP.
    pub fn transcribe(&self, plan: &Plan) -> Result<Transcription, PlanError> {
        plan.validate_with_max_nodes(self.settings.max_nodes)?;
        let grid = plan.grid().expect("validated");
        let reference = DcmReference::for_plan(plan).expect("validated");
        let regions: Vec<SupportRegion> = (0..grid.intervals)
            .map(|k| {
                SupportRegion::from_soles(&plan.interval_soles(&grid, k))
                    .expect("validated: every interval has a sole with area")
            })
            .collect();
        Ok(self.build(plan, grid, regions, reference, Start::Initial, true, None))
    }

    /// The NLP on `grid` with these supports and reference, from `start`; `end_at_rest`
    /// unless a receding window ends before the plan does (then the terminal cost
    /// alone ends it, and `ω` is free there); with `adjustment`, the contacts it names may
    /// move. The NLP is its variables' box and start, its constraint sets and its
    /// cost terms, each made below.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn build(
        &self,
        plan: &Plan,
        grid: TimeGrid,
        regions: Vec<SupportRegion>,
        reference: DcmReference,
        start_at: Start,
        end_at_rest: bool,
        mut adjustment: Option<StepAdjustmentProblem>,
    ) -> Transcription {
        let layout = VariableLayout {
            intervals: grid.intervals,
        };
        let first_offset = start_at.first_offset();
        let reference_at_nodes: Vec<[f64; 3]> = (0..=grid.intervals)
            .map(|k| reference.position(node_time(&grid, first_offset, k)))
            .collect();
        let displaced = adjustment.as_ref().map(|a| {
            DisplacedSupport::new(
                layout,
                plan.gravity,
                first_offset,
                &a.intervals,
                a.displacements_end(),
            )
        });
        let n = displaced
            .as_ref()
            .map_or(layout.len(), |s| s.variables_end());
        let Variables {
            mut lower,
            mut upper,
            mut start,
        } = self.variables(plan, layout, n, &regions, &reference_at_nodes, start_at);
        if let (Some(a), Some(set)) = (&mut adjustment, &displaced) {
            a.initial_guess(set, &mut lower, &mut upper, &mut start);
            a.mixing = set.mixing().to_vec();
        }
        let mut constraints =
            constraint_sets(plan, layout, &grid, &regions, start_at, adjustment.as_ref());
        if let (Some(set), Some(a)) = (displaced, &adjustment) {
            constraints.push(Box::new(set));
            let mut splits = a.splits();
            splits.extend(a.timing_splits());
            constraints.push(Box::new(DisplacementSplit::new(splits)));
            constraints.push(Box::new(SoleClearance::new(a.clearance.clone())));
            if !a.timed.is_empty() {
                constraints.push(Box::new(StepTiming::new(a.timing_rows.clone())));
            }
        }
        if end_at_rest {
            constraints.push(Box::new(TerminalRest::new(layout, plan.initial_omega())));
        }
        let cost_terms = cost_terms(
            plan,
            layout,
            &reference_at_nodes,
            start_at,
            adjustment.as_ref(),
        );
        let nlp = DcmNlp::new(lower, upper, start, constraints, cost_terms);
        Transcription {
            nlp,
            layout,
            grid,
            regions,
            reference,
            reference_at_nodes,
            first_offset,
            adjustment,
        }
    }

    /// The `n` variables' bounds (`ω` within the limits; between nodes the interval in
    /// progress's inputs fixed) and start (the initial guess the settings name).
    fn variables(
        &self,
        plan: &Plan,
        layout: VariableLayout,
        n: usize,
        regions: &[SupportRegion],
        reference_at_nodes: &[[f64; 3]],
        start_at: Start,
    ) -> Variables {
        let intervals = layout.intervals;
        let mut lower = vec![f64::NEG_INFINITY; n];
        let mut upper = vec![f64::INFINITY; n];
        let mut start = vec![0.0; n];
        let [omega_min, omega_max] = plan
            .limits
            .omega
            .unwrap_or([FREQUENCY_MINIMUM, f64::INFINITY]);
        let omega_init = plan.initial_omega();
        let rest_height = plan.gravity / (omega_init * omega_init);
        let (dcm_init, omega_start) = match start_at {
            Start::Initial => (plan.initial_dcm().expect("validated"), omega_init),
            Start::Measured { dcm, omega, .. } => (dcm, omega),
        };
        for k in 0..=intervals {
            lower[layout.omega(k)] = omega_min.max(FREQUENCY_MINIMUM);
            upper[layout.omega(k)] = omega_max;
            start[layout.omega(k)] = if k == 0 { omega_start } else { omega_init };
            let (dcm, vrp) = match self.settings.initial_guess {
                InitialGuess::Reference => {
                    let c = regions[k.min(intervals - 1)].centre();
                    (reference_at_nodes[k], [c[0], c[1], c[2] + rest_height])
                }
                InitialGuess::InitialState => (dcm_init, dcm_init),
            };
            start[layout.dcm(k)..layout.dcm(k) + 3].copy_from_slice(&dcm);
            if k < intervals {
                start[layout.vrp(k)..layout.vrp(k) + 3].copy_from_slice(&vrp);
            }
        }
        // Between nodes the interval in progress keeps its inputs (they are held over whole
        // intervals: freed at a finer time, a replan from the planned state would find
        // another optimum, not the plan); the replan shapes the inputs from the next node.
        if let Start::Measured {
            held: Some((vrp, omega_dot)),
            ..
        } = start_at
        {
            for (i, v) in vrp.iter().enumerate() {
                (lower[layout.vrp(0) + i], upper[layout.vrp(0) + i]) = (*v, *v);
                start[layout.vrp(0) + i] = *v;
            }
            let u = layout.omega_dot(0);
            (lower[u], upper[u], start[u]) = (omega_dot, omega_dot, omega_dot);
        }
        Variables {
            lower,
            upper,
            start,
        }
    }

    /// Plans: validates, transcribes, solves, and checks the solution independently.
    pub fn plan(&self, plan: &Plan) -> Result<Trajectory, PlanError> {
        let started = Instant::now();
        let mut t = self.transcribe(plan)?;
        let com0 = plan.initial_dcm().expect("validated");
        self.solve(
            plan,
            &mut t,
            Solve {
                started,
                warm: None,
                options: None,
                measured: None,
                com0,
                first_node: 0,
                time_limit: self.settings.time_limit,
                check: true,
                written: None,
            },
        )
        .map(|(trajectory, _)| trajectory)
    }

    /// Solves a transcription and checks the solution: the part of [`Planner::plan`] that a
    /// replan shares.
    pub(crate) fn solve(
        &self,
        plan: &Plan,
        t: &mut Transcription,
        how: Solve<'_>,
    ) -> Result<(Trajectory, Solution), PlanError> {
        let Solve {
            started,
            warm,
            options: base,
            measured,
            com0,
            first_node,
            time_limit,
            check: checked,
            written,
        } = how;
        if let Some(limit) = time_limit {
            crate::time_limit::check(limit).map_err(|e| ValidationError {
                field: "time_limit".into(),
                message: e.to_string(),
            })?;
        }
        let setup_time = started.elapsed();
        let base = base.unwrap_or(&self.settings.ipopt);
        let options = |solver: LinearSolver| {
            base.to_builder()
                .linear_solver(solver)
                .build()
                .map_err(|e| PlanError::Solver(e.into()))
        };
        let deadline = time_limit.and_then(|limit| started.checked_add(limit));
        let solve = |solver: LinearSolver, nlp: &mut DcmNlp| {
            let options = options(solver)?;
            let mut s = Solver::new(&options);
            if let Some(d) = deadline {
                s = s.deadline(d);
            }
            if let Some(w) = warm {
                s = s.warm_start(w);
            }
            Ok::<_, PlanError>(s.solve(nlp))
        };
        let mut linear_solver = self.settings.linear_solver;
        let mut fallback_from = None;
        let mut result = solve(linear_solver, &mut t.nlp)?;
        if linear_solver == LinearSolver::Native
            && let Err(SolveError::NotSolved { status, last }) = &result
            && status.is_linear_solver_failure()
            && !last.timed_out
        {
            fallback_from = Some(*status);
            linear_solver = LinearSolver::Mumps;
            result = solve(linear_solver, &mut t.nlp)?;
        }
        let solution = match result {
            Ok(s) => s,
            Err(SolveError::NotSolved { last, .. }) if last.timed_out => {
                return Err(PlanError::TimeLimit {
                    limit: time_limit.unwrap_or_default(),
                    iterations: last.iterations,
                });
            }
            Err(SolveError::NotSolved { status, last }) => {
                let report = SolveReport {
                    status,
                    objective: last.objective,
                    iterations: last.iterations,
                    nodes: t.grid.intervals + 1,
                    setup_time,
                    solve_time: last.solve_time,
                    callback_time: last.callback_time,
                    total_time: started.elapsed(),
                    max_violation: 0.0,
                    linear_solver,
                    fallback_from,
                };
                let at = displaced(plan, t, &last.x);
                let last_iterate = trajectory_from_solution(&at, t, &last.x, report, com0);
                return Err(PlanError::NotSolved {
                    status,
                    iterations: last.iterations,
                    diagnosis: diagnose(&at, &last_iterate, first_node),
                });
            }
            Err(other) => return Err(PlanError::Solver(other)),
        };
        let report = SolveReport {
            status: solution.status,
            objective: solution.objective,
            iterations: solution.iterations,
            nodes: t.grid.intervals + 1,
            setup_time,
            solve_time: solution.solve_time,
            callback_time: solution.callback_time,
            total_time: Duration::ZERO,
            max_violation: 0.0,
            linear_solver,
            fallback_from,
        };
        let landed = displaced(plan, t, &solution.x);
        let mut trajectory = trajectory_from_solution(&landed, t, &solution.x, report, com0);
        trajectory.report.max_violation = f64::NAN;
        if checked {
            let mut check = match measured {
                None => verify(&landed, &trajectory),
                Some((dcm, omega)) => verify_replan(&landed, &trajectory, dcm, omega),
            };
            if let Some(a) = &t.adjustment {
                let before = plan.displaced(&a.in_force);
                let rules = FootholdRules {
                    t_start: a.t_start,
                    landing_lock: a.landing_lock,
                };
                check.footholds = check.footholds.max(verify_footholds(
                    written.unwrap_or(plan),
                    &before,
                    &landed,
                    rules,
                ));
            }
            if check.max() > self.settings.verify_tolerance {
                return Err(PlanError::Verification(check));
            }
            trajectory.report.max_violation = check.max();
        }
        trajectory.report.total_time = started.elapsed();
        Ok((trajectory, solution))
    }
}

/// A variable box and start point.
struct Variables {
    lower: Vec<f64>,
    upper: Vec<f64>,
    start: Vec<f64>,
}

/// The constraint sets every horizon has: its start (the plan's initial state or the
/// measured one), the dynamics, `ω`'s floor and the support of the contacts that do not
/// move (the displaced ones are the step adjustment's own set).
fn constraint_sets(
    plan: &Plan,
    layout: VariableLayout,
    grid: &TimeGrid,
    regions: &[SupportRegion],
    start_at: Start,
    adjustment: Option<&StepAdjustmentProblem>,
) -> Vec<Box<dyn NlpConstraint>> {
    let first_offset = start_at.first_offset();
    let first: Box<dyn NlpConstraint> = match start_at {
        Start::Initial => Box::new(InitialConditions::new(
            layout,
            plan.initial_dcm().expect("validated"),
            plan.initial_omega(),
            plan.initial_dcm_velocity(),
            matches!(regions[0], SupportRegion::Planar { .. }),
        )),
        Start::Measured { dcm, omega, .. } => Box::new(MeasuredStart::new(layout, dcm, omega)),
    };
    let mut dynamics = DynamicsDefect::resumed(layout, grid.step, plan.integrator, first_offset);
    if let Some(a) = adjustment.filter(|a| !a.timed.is_empty()) {
        dynamics = dynamics.with_timing(a.interval_timing.clone());
    }
    vec![
        first,
        Box::new(dynamics),
        Box::new(PendulumFrequency::new(layout, FREQUENCY_MINIMUM)),
        Box::new(ContactSupport::except(
            layout,
            plan.gravity,
            regions,
            first_offset,
            &adjustment.map(|a| a.nodes()).unwrap_or_default(),
        )),
    ]
}

/// The cost terms: tracking the reference, `ω̇`'s effort, the rates, and after a
/// replan's start the rates that join the inputs in force before it; the displacements'
/// price with step adjustment (the reference does not follow them: see
/// [`crate::step_adjustment`]).
fn cost_terms(
    plan: &Plan,
    layout: VariableLayout,
    reference_at_nodes: &[[f64; 3]],
    start_at: Start,
    adjustment: Option<&StepAdjustmentProblem>,
) -> Vec<Box<dyn NlpCost>> {
    let w = &plan.weights;
    let mut terms: Vec<Box<dyn NlpCost>> = vec![
        Box::new(costs::dcm_tracking(
            layout,
            reference_at_nodes,
            w.dcm_tracking,
            w.dcm_terminal,
        )),
        Box::new(costs::omega_dot_effort(layout, w.omega_dot)),
        Box::new(costs::dcm_rate_from(
            layout,
            w.dcm_rate,
            match start_at {
                Start::Measured { dcm_anchor, .. } => dcm_anchor,
                Start::Initial => None,
            },
        )),
        Box::new(costs::vrp_rate(layout, w.vrp_rate)),
        Box::new(costs::omega_dot_rate(layout, w.omega_dot_rate)),
    ];
    if let Start::Measured {
        before: Some((vrp_before, omega_dot_before)),
        ..
    } = start_at
    {
        terms.push(Box::new(costs::input_continuity(
            layout,
            vrp_before,
            omega_dot_before,
            w.vrp_rate,
            w.omega_dot_rate,
        )));
    }
    if let Some(a) = adjustment {
        terms.push(Box::new(costs::step_displacement(
            a.splits(),
            a.weight * PENALTY_PER_WEIGHT,
            a.weight,
        )));
        if !a.timed.is_empty() {
            // `timing_weight·(|τ| + τ²)`: slope `timing_weight` per second at τ = 0.
            terms.push(Box::new(costs::step_displacement(
                a.timing_splits(),
                a.timing_weight,
                a.timing_weight,
            )));
        }
    }
    terms
}

/// The plan with its contacts where and when the NLP solution `x` puts them (the plan
/// itself without step adjustment).
fn displaced<'a>(plan: &'a Plan, t: &Transcription, x: &[f64]) -> std::borrow::Cow<'a, Plan> {
    match &t.adjustment {
        None => std::borrow::Cow::Borrowed(plan),
        Some(a) if a.timed.is_empty() => {
            std::borrow::Cow::Owned(plan.displaced(&a.displacements(x)))
        }
        Some(a) => std::borrow::Cow::Owned(
            plan.displaced(&a.displacements(x))
                .retimed(&a.time_shifts(plan, x)),
        ),
    }
}

/// Reads the trajectory out of an NLP solution `x`, with the CoM at the first node given
/// (the plan's initial DCM, or a replan's measured CoM). Here rather than in `trajectory`,
/// which knows nothing of the transcription.
fn trajectory_from_solution(
    plan: &Plan,
    t: &Transcription,
    x: &[f64],
    report: SolveReport,
    com0: [f64; 3],
) -> Trajectory {
    let (l, n) = (t.layout, t.grid.intervals);
    let times: Vec<f64> = match &t.adjustment {
        Some(a) if !a.timed.is_empty() => a.node_times_at(x),
        _ => (0..=n).map(|k| t.node_time(k)).collect(),
    };
    let dcm: Vec<[f64; 3]> = (0..=n)
        .map(|k| [x[l.dcm(k)], x[l.dcm(k) + 1], x[l.dcm(k) + 2]])
        .collect();
    let omega: Vec<f64> = (0..=n).map(|k| x[l.omega(k)]).collect();
    let com = integrate_com(&times, &dcm, &omega, com0);
    let nodes = (0..=n)
        .map(|k| {
            let ki = k.min(n - 1);
            let u = x[l.omega_dot(ki)];
            let vrp = [x[l.vrp(ki)], x[l.vrp(ki) + 1], x[l.vrp(ki) + 2]];
            // The eCMP held over the interval is the one at its start (a replan between
            // nodes has node 0 `first_offset` into it).
            let w_in = if ki == 0 {
                omega[0] - t.first_offset * u
            } else {
                omega[ki]
            };
            let ecmp = [vrp[0], vrp[1], vrp[2] - plan.gravity / (w_in * w_in - u)];
            let contacts = plan
                // The first interval keeps its contacts from its start (before node 0
                // between nodes), which no shift moves.
                .contacts_during(
                    if ki == 0 { t.grid.time(0) } else { times[ki] },
                    times[ki + 1].min(t.grid.end),
                )
                .iter()
                .map(|(foot, _)| foot.name.clone())
                .collect();
            TrajectoryNode {
                t: times[k],
                dcm: dcm[k],
                dcm_ref: t.reference_at_nodes[k],
                omega: omega[k],
                omega_dot: u,
                vrp,
                ecmp,
                com: com[k],
                com_velocity: std::array::from_fn(|i| omega[k] * (dcm[k][i] - com[k][i])),
                contacts,
            }
        })
        .collect();
    Trajectory {
        nodes,
        report,
        integrator: plan.integrator,
        reference: t.reference.clone(),
        feet: crate::SwingFeet::new(plan),
    }
}
