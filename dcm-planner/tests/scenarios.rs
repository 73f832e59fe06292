//! The scenarios of the planner issue plan, and each solution passes the independent check;
//! an impossible plan comes back as the solver's status.

#![allow(clippy::needless_range_loop)]

use dcm_planner::geometry::SupportRegion;
use dcm_planner::ipopt::LinearSolver;
use dcm_planner::ipopt::{NlpProblem, Status};
use dcm_planner::plan::{Integrator, Plan};
use dcm_planner::verify::verify;
use dcm_planner::{PlanError, Planner, PlannerSettings, Trajectory, scenarios};

fn plan_and_check(name: &str, plan: &Plan) -> Trajectory {
    let t = Planner::default()
        .plan(plan)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let grid = plan.grid().unwrap();
    assert_eq!(t.nodes.len(), grid.intervals + 1, "{name}");
    // The NLP's own constraint functions, evaluated at the trajectory read back into the
    // variables, agree with the independent check that the planner ran: both hold.
    let mut tr = Planner::default().transcribe(plan).unwrap();
    let (l, n) = (tr.layout, grid.intervals);
    let mut x = vec![0.0; l.len()];
    for (k, node) in t.nodes.iter().enumerate() {
        x[l.dcm(k)..l.dcm(k) + 3].copy_from_slice(&node.dcm);
        x[l.omega(k)] = node.omega;
        if k < n {
            x[l.vrp(k)..l.vrp(k) + 3].copy_from_slice(&node.vrp);
            x[l.omega_dot(k)] = node.omega_dot;
        }
    }
    let m = tr.nlp.num_constraints();
    let (mut g, mut lo, mut hi) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    tr.nlp.constraints(&x, &mut g).unwrap();
    tr.nlp.constraint_bounds(&mut lo, &mut hi);
    let worst = (0..m)
        .map(|i| (lo[i] - g[i]).max(g[i] - hi[i]))
        .fold(0.0, f64::max);
    assert!(worst <= 1e-6, "{name}: NLP constraint violated by {worst}");
    assert!(
        (tr.nlp.objective(&x).unwrap() - t.report.objective).abs()
            <= 1e-9 * t.report.objective.abs().max(1.0),
        "{name}: the reported objective is the NLP's at the trajectory"
    );
    let check = verify(plan, &t);
    assert_eq!(
        t.report.max_violation,
        check.max(),
        "{name}: the report carries the check"
    );
    assert!(t.report.iterations > 0 || name.contains("standing"));

    for (k, node) in t.nodes.iter().enumerate() {
        assert!((node.t - (grid.start + k as f64 * grid.step)).abs() < 1e-12);
        assert!(
            node.omega > 1e-3 && node.omega.is_finite(),
            "{name}: ω at {k}"
        );
        let ki = k.min(grid.intervals - 1);
        // Contacts by the spec's rule, sorted and named.
        let mut active: Vec<String> = plan
            .contacts()
            .filter(|(_, c)| {
                c.activation <= t.nodes[ki].t + 1e-9 && t.nodes[ki].t < c.deactivation - 1e-9
            })
            .map(|(n, _)| n.to_string())
            .collect();
        active.sort();
        assert_eq!(node.contacts, active, "{name}: contacts at {k}");
        // ω² − ω̇ > 0 and the eCMP relation.
        let s = node.omega_dot;
        let w = t.nodes[ki].omega;
        assert!(w * w - s >= 1e-3 - 1e-9);
        assert!((node.ecmp[2] - (node.vrp[2] - plan.gravity / (w * w - s))).abs() < 1e-12);
        assert!(((node.com_velocity[0]) - node.omega * (node.dcm[0] - node.com[0])).abs() < 1e-12);
    }
    // Row N repeats the inputs of row N − 1.
    let (last, before) = (&t.nodes[grid.intervals], &t.nodes[grid.intervals - 1]);
    assert_eq!(
        (last.omega_dot, last.vrp, last.ecmp, &last.contacts),
        (before.omega_dot, before.vrp, before.ecmp, &before.contacts)
    );
    t
}

/// A CoM integration of its own: explicit midpoint with 2000 steps per interval.
fn reference_com(t: &Trajectory, start: [f64; 3]) -> Vec<[f64; 3]> {
    let mut x = start;
    let mut out = vec![x];
    for k in 0..t.nodes.len() - 1 {
        let (a, b) = (&t.nodes[k], &t.nodes[k + 1]);
        let steps = 2000;
        let h = (b.t - a.t) / steps as f64;
        let at = |s: f64| {
            let f = s / (b.t - a.t);
            (
                a.omega + f * (b.omega - a.omega),
                std::array::from_fn::<f64, 3, _>(|i| a.dcm[i] + f * (b.dcm[i] - a.dcm[i])),
            )
        };
        for j in 0..steps {
            let s = j as f64 * h;
            let (w, xi) = at(s);
            let mid: [f64; 3] = std::array::from_fn(|i| x[i] + h / 2.0 * w * (xi[i] - x[i]));
            let (w, xi) = at(s + h / 2.0);
            x = std::array::from_fn(|i| x[i] + h * w * (xi[i] - mid[i]));
        }
        out.push(x);
    }
    out
}

#[test]
fn the_papers_stairs_plan_with_both_integrators() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let mut plan = scenarios::paper_stairs();
        plan.integrator = integrator;
        let t = plan_and_check("paper stairs", &plan);
        assert_eq!(t.nodes.len(), 41);
        // The CoM to within 1e-6 m of an independent integration.
        let com = reference_com(&t, plan.initial_dcm().unwrap());
        for (node, c) in t.nodes.iter().zip(&com) {
            for i in 0..3 {
                assert!((node.com[i] - c[i]).abs() < 1e-6, "CoM at t = {}", node.t);
            }
        }
        // Up the stairs: the DCM ends raised over the last feet (at 0.10 and 0.15 m).
        let end = t.nodes.last().unwrap();
        assert!(
            end.dcm[2] > 0.53 + 0.10 && end.dcm[2] < 0.53 + 0.15 + 1e-6,
            "{:?}",
            end.dcm
        );
        // Double support across a step uses the 3-D hull.
        let transcription = Planner::default().transcribe(&plan).unwrap();
        assert!(
            transcription
                .regions
                .iter()
                .any(|r| matches!(r, SupportRegion::Volume { .. }))
        );
        println!(
            "{integrator:?}: {} iterations, objective {:.9}, solve {:.1} ms, max violation {:.2e}",
            t.report.iterations,
            t.report.objective,
            t.report.solve_time.as_secs_f64() * 1e3,
            t.report.max_violation
        );
    }
}

#[test]
fn flat_stairs_down_turning_and_lateral_walks_plan() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        for (name, mut plan) in [
            ("flat walk", scenarios::flat_walk()),
            ("stairs down", scenarios::stairs_down()),
            ("turning walk", scenarios::turning_walk()),
            ("lateral step", scenarios::lateral_step()),
        ] {
            plan.integrator = integrator;
            let t = plan_and_check(name, &plan);
            // The walk goes where the feet go: the final DCM is over the final feet.
            let feet: Vec<_> = plan
                .feet
                .iter()
                .map(|f| f.contacts.last().unwrap().position)
                .collect();
            let mid = [
                (feet[0][0] + feet[1][0]) / 2.0,
                (feet[0][1] + feet[1][1]) / 2.0,
            ];
            let end = t.nodes.last().unwrap().dcm;
            assert!(
                (end[0] - mid[0]).hypot(end[1] - mid[1]) < 0.1,
                "{name}: ends at {end:?}, feet at {mid:?}"
            );
        }
    }
}

#[test]
fn standing_still_stays_put() {
    let plan = scenarios::standing_still();
    let t = plan_and_check("standing still", &plan);
    let start = plan.initial_dcm().unwrap();
    for node in &t.nodes {
        for i in 0..3 {
            assert!((node.dcm[i] - start[i]).abs() < 1e-6);
            assert!((node.com[i] - start[i]).abs() < 1e-6);
        }
        assert!((node.omega - plan.nominal_omega()).abs() < 1e-6);
    }
}

#[test]
fn a_long_walk_of_30_steps_at_50_ms() {
    let plan = scenarios::long_walk();
    let t = plan_and_check("long walk", &plan);
    assert!(t.nodes.len() > 500);
}

#[test]
fn an_unstoppable_push_returns_the_solvers_status() {
    let plan = scenarios::unstoppable_push();
    plan.validate().expect("the plan itself is well formed");
    match Planner::default().plan(&plan) {
        Err(PlanError::NotSolved { status, .. }) => {
            assert_eq!(status, Status::InfeasibleProblemDetected);
        }
        other => panic!("expected the solver's failure, got {other:?}"),
    }
}

#[test]
fn invalid_plans_fail_before_solving() {
    let mut plan = scenarios::flat_walk();
    plan.sampling_time = -0.1;
    match Planner::default().plan(&plan) {
        Err(PlanError::Invalid(e)) => assert_eq!(e.field, "sampling_time"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn concurrent_plans_from_many_threads_agree_with_sequential_ones() {
    // 8 threads × 20 rounds on the native solver, which holds no lock: bit for bit the
    // trajectories of a sequential run.
    let plans = [
        scenarios::paper_stairs(),
        scenarios::turning_walk(),
        scenarios::lateral_step(),
        scenarios::flat_walk(),
    ];
    let planner = Planner::default();
    assert_eq!(planner.settings().linear_solver, LinearSolver::Native);
    let expected: Vec<_> = plans
        .iter()
        .map(|p| planner.plan(p).unwrap().nodes)
        .collect();
    std::thread::scope(|s| {
        for i in 0..8 {
            let (plans, expected, planner) = (&plans, &expected, &planner);
            s.spawn(move || {
                for round in 0..20 {
                    let j = (i + round) % 4;
                    let t = planner.plan(&plans[j]).unwrap();
                    assert_eq!(t.report.linear_solver, LinearSolver::Native);
                    assert_eq!(t.nodes, expected[j], "thread {i} round {round}");
                }
            });
        }
    });
}

fn with_solver(solver: LinearSolver) -> Planner {
    Planner::new({
        let mut s = PlannerSettings::default();
        s.linear_solver = solver;
        s
    })
}

#[test]
fn native_and_mumps_reach_the_same_optimum_on_every_scenario() {
    for (name, plan) in scenarios::all_feasible() {
        for integrator in [Integrator::Euler, Integrator::Exact] {
            let mut plan = plan.clone();
            plan.integrator = integrator;
            let native = with_solver(LinearSolver::Native).plan(&plan).unwrap();
            let mumps = with_solver(LinearSolver::Mumps).plan(&plan).unwrap();
            assert_eq!(native.report.status, mumps.report.status, "{name}");
            assert_eq!(
                (native.report.linear_solver, native.report.fallback_from),
                (LinearSolver::Native, None),
                "{name}: the native solver's own solution"
            );
            assert_eq!(mumps.report.linear_solver, LinearSolver::Mumps);
            let (a, b) = (native.report.objective, mumps.report.objective);
            assert!(
                (a - b).abs() <= 1e-8 * a.abs().max(b.abs()).max(1e-6),
                "{name} {integrator:?}: objective {a} vs {b}"
            );
            assert!(verify(&plan, &native).max() <= 1e-6, "{name}");
        }
    }
    for solver in [LinearSolver::Native, LinearSolver::Mumps] {
        match with_solver(solver).plan(&scenarios::unstoppable_push()) {
            Err(PlanError::NotSolved { status, .. }) => {
                assert_eq!(status, Status::InfeasibleProblemDetected, "{solver:?}")
            }
            other => panic!("{solver:?}: expected infeasibility, got {other:?}"),
        }
    }
}

#[test]
fn the_optimum_does_not_depend_on_the_initial_guess() {
    use dcm_planner::{InitialGuess, PlannerSettings};
    let plan = scenarios::paper_stairs();
    let from_reference = Planner::default().plan(&plan).unwrap();
    let settings = {
        let mut s = PlannerSettings::default();
        s.initial_guess = InitialGuess::InitialState;
        s
    };
    let from_rest = Planner::new(settings).plan(&plan).unwrap();
    let (a, b) = (from_reference.report.objective, from_rest.report.objective);
    assert!((a - b).abs() <= 1e-6 * a.abs(), "{a} vs {b}");
    assert!(from_rest.report.iterations >= from_reference.report.iterations);
}

/// The smallest and largest pivots of the Cholesky factor of `J Jᵀ`, for the equality rows'
/// Jacobian `J` at the NLP's starting point (their ratio is about `σ_min/σ_max` of `J`;
/// `None` when `J Jᵀ` is not even numerically positive definite).
fn equality_jacobian_pivots(plan: &Plan) -> (Option<(f64, f64)>, usize) {
    let mut t = Planner::default().transcribe(plan).unwrap();
    let (n, m) = (t.nlp.num_variables(), t.nlp.num_constraints());
    let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
    t.nlp.constraint_bounds(&mut gl, &mut gu);
    let mut x = vec![0.0; n];
    t.nlp.initial_point(&mut x);
    let structure = t.nlp.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    t.nlp.jacobian_values(&x, &mut values).unwrap();
    let rows: Vec<usize> = (0..m).filter(|&r| gl[r] == gu[r]).collect();
    let mut row_of = vec![usize::MAX; m];
    for (i, &r) in rows.iter().enumerate() {
        row_of[r] = i;
    }
    let mut j = nalgebra::DMatrix::<f64>::zeros(rows.len(), n);
    for (&(r, c), v) in structure.iter().zip(&values) {
        if row_of[r] != usize::MAX {
            j[(row_of[r], c)] += v;
        }
    }
    let gram = &j * j.transpose();
    let pivots = nalgebra::Cholesky::new(gram).map(|c| {
        let d = c.l_dirty().diagonal();
        (d.min(), d.max())
    });
    (pivots, rows.len())
}

#[test]
fn every_bundled_plan_has_equality_constraints_of_full_row_rank() {
    // The start fixes r₀z twice over a planar first support (the initial DCM velocity's z
    // row and e_z = h); the NLP keeps one, or every KKT matrix of the plan is singular.
    let mut plans = scenarios::all_feasible();
    plans.push(("unstoppable_push", scenarios::unstoppable_push()));
    for (name, plan) in plans {
        let (pivots, rows) = equality_jacobian_pivots(&plan);
        assert!(
            pivots.is_some_and(|(smallest, largest)| smallest > 1e-7 * largest),
            "{name}: {rows} equality rows, Cholesky pivots of J Jᵀ {pivots:?}"
        );
    }
}
