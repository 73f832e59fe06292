//! Tests that make the native solver's factorizations fail on purpose, or count them. The
//! switches for it exist only in the crate's own test build (a user's build has no way to
//! break real solves), so these tests live in the crate.

use crate::Measurement;
use crate::ipopt::{LinearSolver, Options, SolveError, Solver};
use crate::linear_solver::ma27::fail_next_factorizations;
use crate::{Planner, PlannerSettings, scenarios};

/// A small plan's NLP: every iteration factorizes a KKT matrix with zero constraint
/// diagonals.
fn step_nlp() -> crate::transcription::DcmNlp {
    Planner::default()
        .transcribe(&scenarios::lateral_step())
        .expect("a valid plan")
        .nlp
}

fn with(solver: LinearSolver) -> Options {
    Options::builder().linear_solver(solver).build().unwrap()
}

#[test]
fn a_failing_native_factorization_ends_the_solve_with_a_linear_solver_status() {
    fail_next_factorizations(usize::MAX);
    let result = Solver::new(&with(LinearSolver::Native)).solve(&mut step_nlp());
    fail_next_factorizations(0);
    match result {
        Err(SolveError::NotSolved { status, .. }) => {
            assert!(status.is_linear_solver_failure(), "{status}")
        }
        other => panic!("expected a failed solve, got {other:?}"),
    }
    // MUMPS is not affected, and native works again once the fault is gone.
    fail_next_factorizations(usize::MAX);
    let mumps = Solver::new(&with(LinearSolver::Mumps)).solve(&mut step_nlp());
    fail_next_factorizations(0);
    let native = Solver::new(&with(LinearSolver::Native)).solve(&mut step_nlp());
    let (mumps, native) = (mumps.expect("MUMPS solves"), native.expect("native solves"));
    let scale = 1.0 + mumps.objective.abs();
    assert!((mumps.objective - native.objective).abs() <= 1e-8 * scale);
}

#[test]
fn a_failing_native_solver_falls_back_to_mumps_and_says_so() {
    let plan = scenarios::paper_stairs();
    fail_next_factorizations(usize::MAX);
    let t = Planner::default().plan(&plan);
    fail_next_factorizations(0);
    let t = t.expect("MUMPS plans it");
    assert_eq!(t.report.linear_solver, LinearSolver::Mumps);
    assert!(
        t.report
            .fallback_from
            .is_some_and(|s| s.is_linear_solver_failure()),
        "{:?}",
        t.report.fallback_from
    );
    let mumps = PlannerSettings {
        linear_solver: LinearSolver::Mumps,
        ..PlannerSettings::default()
    };
    let direct = Planner::new(mumps).plan(&plan).unwrap();
    assert_eq!(t.nodes, direct.nodes);
}

#[test]
fn a_warm_replans_first_matrix_is_factorized_at_the_first_attempt() {
    use crate::linear_solver::ATTEMPTS_MADE;
    use nalgebra::Vector3;
    let mut r = crate::Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap();
    r.set_check(false);
    let mut failed = Vec::new();
    for k in [5, 12, 20, 31] {
        let at = r.trajectory().nodes[k - r.first_node()].clone();
        let dcm = Vector3::from(at.dcm) + Vector3::new(1e-3, -5e-4, 0.0);
        ATTEMPTS_MADE.with(|a| a.borrow_mut().clear());
        r.replan(Measurement::dcm_at_node(k, dcm).omega(at.omega))
            .expect("replans");
        let attempts = ATTEMPTS_MADE.with(|a| a.take());
        assert!(attempts.len() >= 2, "{attempts:?}");
        if attempts[0] != 1 {
            failed.push((k, attempts));
        }
    }
    // The first matrix of a replan is ordered afresh; a row the pairing left without a
    // partner used to fail its first factorization in every replan (a wasted attempt and a
    // second ordering). Later matrices may still be redone for growth in L, as Ipopt's
    // pivot tolerance asks.
    assert!(failed.is_empty(), "(node, attempts per matrix): {failed:?}");
}

#[test]
fn a_solve_leaves_no_options_registry_on_its_thread_unless_a_pattern_memory_is_installed() {
    use crate::ipopt::application::dcm_ipopt_thread_has_registry;
    use crate::linear_solver::{PatternMemory, with_memory};
    // SAFETY (all three calls): no arguments; they read this thread's registry slot.
    let holds = || unsafe { dcm_ipopt_thread_has_registry() } == 1;
    std::thread::spawn(move || {
        assert!(!holds());
        for solver in [LinearSolver::Native, LinearSolver::Mumps] {
            Solver::new(&with(solver)).solve(&mut step_nlp()).unwrap();
            assert!(
                !holds(),
                "{solver:?}: a plain solve keeps the thread's registry"
            );
            // A caller solving again and again (a replanner) keeps it for its next solve.
            let mut memory = PatternMemory::new();
            with_memory(&mut memory, || {
                Solver::new(&with(solver)).solve(&mut step_nlp()).unwrap();
                assert!(
                    holds(),
                    "{solver:?}: a replanner's solve drops the registry"
                );
                Solver::new(&with(solver)).solve(&mut step_nlp()).unwrap();
                assert!(holds());
            });
            // Without the memory, the next solve drops it.
            Solver::new(&with(solver)).solve(&mut step_nlp()).unwrap();
            assert!(!holds());
        }
        // Planning is a plain solve.
        Planner::default().plan(&scenarios::lateral_step()).unwrap();
        assert!(!holds());
    })
    .join()
    .unwrap();
}
