//! The safe Ipopt layer on known problems.

mod common;

use common::{Fault, Faulty, Hs071, Infeasible, Rosenbrock};
use dcm_planner::ipopt::{
    EvalError, LinearSolver, NlpProblem, OptionError, OptionValue, Options, SolveError, Solver,
    Status,
};

/// Every test that solves runs with both linear solvers.
const SOLVERS: [LinearSolver; 2] = [LinearSolver::Native, LinearSolver::Mumps];

fn with(solver: LinearSolver) -> Options {
    Options::builder().linear_solver(solver).build().unwrap()
}

/// `solver` with a tolerance tight enough to compare against published digits.
fn tight(solver: LinearSolver) -> dcm_planner::ipopt::OptionsBuilder {
    Options::builder().linear_solver(solver).tol(1e-10)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn hs071_matches_the_documented_solution() {
    for ls in SOLVERS {
        let options = tight(ls).build().unwrap();
        let s = Solver::new(&options).solve(&mut Hs071).unwrap();
        assert_eq!(s.status, Status::SolveSucceeded);
        assert!(
            close(s.objective, 17.0140171402, 1e-6),
            "f* = {}",
            s.objective
        );
        let x_star = [1.0, 4.7429996, 3.8211500, 1.3794083];
        for (x, e) in s.x.iter().zip(x_star) {
            assert!(close(*x, e, 1e-6), "x = {:?}", s.x);
        }
        assert!(
            close(s.lambda[0], -0.5522937, 1e-6),
            "lambda = {:?}",
            s.lambda
        );
        assert!(
            close(s.lambda[1], 0.1614686, 1e-6),
            "lambda = {:?}",
            s.lambda
        );
        assert!(
            close(s.z_lower[0], 1.0878712, 1e-6),
            "z_L = {:?}",
            s.z_lower
        );
        assert!(s.z_upper.iter().all(|z| z.abs() < 1e-6));
        assert!(s.iterations > 0 && s.history.len() == s.iterations + 1);
        assert!(s.evaluations > 0);
        assert!(close(s.g[0], 25.0, 1e-6) && close(s.g[1], 40.0, 1e-6));
    }
}

#[test]
fn rosenbrock_without_constraints() {
    for ls in SOLVERS {
        let s = Solver::new(
            &Options::builder()
                .linear_solver(ls)
                .tol(1e-12)
                .build()
                .unwrap(),
        )
        .solve(&mut Rosenbrock { a: 1.0 })
        .unwrap();
        assert!(
            close(s.x[0], 1.0, 1e-6) && close(s.x[1], 1.0, 1e-6),
            "{:?}",
            s.x
        );
        assert!(s.objective < 1e-12);
        assert!(s.lambda.is_empty());
    }
}

#[test]
fn an_infeasible_problem_reports_infeasibility() {
    for ls in SOLVERS {
        match Solver::new(&with(ls)).solve(&mut Infeasible) {
            Err(SolveError::NotSolved { status, last }) => {
                assert_eq!(status, Status::InfeasibleProblemDetected);
                assert_eq!(last.status, status);
            }
            other => panic!("expected infeasibility, got {other:?}"),
        }
    }
}

#[test]
fn a_panicking_callback_ends_the_solve_with_an_error() {
    for ls in SOLVERS {
        for after in [1, 5] {
            let mut p = Faulty::new(Hs071, Fault::PanicOnObjectiveCall(after));
            match Solver::new(&with(ls)).solve(&mut p) {
                Err(SolveError::CallbackPanicked(msg)) => {
                    assert!(msg.contains("objective exploded"), "{msg}")
                }
                other => panic!("expected a caught panic, got {other:?}"),
            }
            // The solve stopped: the panicking callback was not called again.
            assert_eq!(p.objective_calls, after);
        }
        // The layer is usable afterwards.
        assert!(Solver::new(&with(ls)).solve(&mut Hs071).is_ok());
    }
}

#[test]
fn an_evaluation_error_is_reported_not_solved() {
    for ls in SOLVERS {
        let mut failing = Faulty::new(
            Rosenbrock { a: 1.0 },
            Fault::ObjectiveFails("objective undefined here"),
        );
        match Solver::new(&with(ls)).solve(&mut failing) {
            Err(SolveError::NotSolved { status, last }) => {
                assert!(!status.is_optimal());
                assert_eq!(
                    last.last_eval_error,
                    Some(EvalError("objective undefined here".into()))
                );
            }
            other => panic!("expected a failed solve, got {other:?}"),
        }
    }
}

#[test]
fn warm_start_from_the_optimum_needs_fewer_iterations() {
    for ls in SOLVERS {
        let options = tight(ls).build().unwrap();
        let cold = Solver::new(&options).solve(&mut Hs071).unwrap();
        let warm_options = tight(ls).mu_init(1e-9).build().unwrap();
        let start = cold.warm_start();
        let warm = Solver::new(&warm_options)
            .warm_start(&start)
            .solve(&mut Hs071)
            .unwrap();
        assert!(
            warm.iterations < cold.iterations,
            "warm {} vs cold {}",
            warm.iterations,
            cold.iterations
        );
        assert!(close(warm.objective, cold.objective, 1e-8));
    }
}

#[test]
fn the_iteration_observer_sees_every_iteration_and_can_stop() {
    for ls in SOLVERS {
        let mut seen = Vec::new();
        let mut observer = |s: &dcm_planner::ipopt::IterationStats| {
            seen.push(s.iteration);
            s.iteration < 2
        };
        let result = Solver::new(&with(ls))
            .on_iteration(&mut observer)
            .solve(&mut Hs071);
        match result {
            Err(SolveError::NotSolved { status, last }) => {
                assert_eq!(status, Status::UserRequestedStop);
                assert_eq!(last.iterations, 2);
                // The last iterate, not the start, with its own objective and constraints.
                let mut start = [0.0; 4];
                Hs071.initial_point(&mut start);
                assert_ne!(last.x, start);
                let mut problem = Hs071;
                assert_eq!(last.objective, problem.objective(&last.x).unwrap());
                let mut g = [0.0; 2];
                problem.constraints(&last.x, &mut g).unwrap();
                assert_eq!(last.g, g);
                assert!(last.objective != 0.0 && last.g.iter().all(|v| *v != 0.0));
            }
            other => panic!("expected a stop, got {other:?}"),
        }
        assert_eq!(seen, vec![0, 1, 2]);
    }
}

#[test]
fn a_solve_started_inside_a_callback_is_refused_not_deadlocked() {
    let mut inner = Vec::new();
    let mut observer = |_: &dcm_planner::ipopt::IterationStats| {
        inner.push(Solver::new(&Options::default()).solve(&mut Rosenbrock { a: 1.0 }));
        true
    };
    let outer = Solver::new(&Options::default())
        .on_iteration(&mut observer)
        .solve(&mut Hs071);
    assert!(outer.is_ok(), "{outer:?}");
    assert!(!inner.is_empty());
    assert!(
        inner
            .iter()
            .all(|r| matches!(r, Err(SolveError::Reentrant)))
    );
    // And the thread solves again afterwards.
    assert!(
        Solver::new(&Options::default())
            .solve(&mut Rosenbrock { a: 1.0 })
            .is_ok()
    );
}

#[test]
fn options_are_validated() {
    assert!(matches!(
        Options::builder().tol(0.0).build(),
        Err(OptionError::OutOfRange { name: "tol", .. })
    ));
    assert!(matches!(
        Options::builder().print_level(13).build(),
        Err(OptionError::OutOfRange { .. })
    ));
    assert!(Options::builder().max_iter(-1).build().is_err());
    assert!(Options::builder().tol(f64::NAN).build().is_err());
    assert!(
        Options::builder()
            .options_file("/nonexistent/ipopt.opt")
            .build()
            .is_err()
    );

    let unknown = Options::builder()
        .raw("no_such_option", OptionValue::Int(3))
        .build()
        .unwrap();
    match Solver::new(&unknown).solve(&mut Hs071) {
        Err(SolveError::Option(OptionError::Rejected { name, .. })) => {
            assert_eq!(name, "no_such_option")
        }
        other => panic!("expected a rejected option, got {other:?}"),
    }
    let bad_value = Options::builder()
        .raw("mu_strategy", OptionValue::Str("sideways".into()))
        .build()
        .unwrap();
    assert!(matches!(
        Solver::new(&bad_value).solve(&mut Hs071),
        Err(SolveError::Option(_))
    ));
    let good = Options::builder()
        .raw("mu_strategy", OptionValue::Str("adaptive".into()))
        .build()
        .unwrap();
    assert!(Solver::new(&good).solve(&mut Hs071).is_ok());
}

#[test]
fn a_log_file_gets_the_iteration_log() {
    let dir = std::env::temp_dir().join(format!("ipopt-layer-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("ipopt.log");
    let options = Options::builder().log_file(&log, 5).build().unwrap();
    Solver::new(&options).solve(&mut Hs071).unwrap();
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("EXIT: Optimal Solution Found"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn inconsistent_structures_are_rejected() {
    let mut bad_hessian = Faulty::new(Rosenbrock { a: 1.0 }, Fault::UpperTriangleHessian);
    assert!(matches!(
        Solver::new(&Options::default()).solve(&mut bad_hessian),
        Err(SolveError::InvalidProblem(_))
    ));
}

#[test]
fn solves_from_eight_threads_at_once_are_all_exact() {
    for ls in SOLVERS {
        let options = Options::builder()
            .linear_solver(ls)
            .tol(1e-12)
            .build()
            .unwrap();
        // Sequential references first.
        let reference: Vec<Vec<f64>> = (0..8)
            .map(|i| {
                Solver::new(&options)
                    .solve(&mut Rosenbrock {
                        a: 0.5 + i as f64 * 0.25,
                    })
                    .unwrap()
                    .x
            })
            .collect();
        let hs_reference = Solver::new(&options).solve(&mut Hs071).unwrap().x;
        std::thread::scope(|scope| {
            for i in 0..8 {
                let options = &options;
                let reference = &reference;
                let hs_reference = &hs_reference;
                scope.spawn(move || {
                    for round in 0..20 {
                        if (i + round) % 4 == 0 {
                            let s = Solver::new(options).solve(&mut Hs071).unwrap();
                            assert_eq!(&s.x, hs_reference, "thread {i} round {round}");
                        } else {
                            let a = 0.5 + i as f64 * 0.25;
                            let s = Solver::new(options).solve(&mut Rosenbrock { a }).unwrap();
                            assert_eq!(s.x, reference[i], "thread {i} round {round}");
                            assert!(close(s.x[0], a, 1e-6) && close(s.x[1], a * a, 1e-6));
                        }
                    }
                });
            }
        });
    }
}

/// Two solves on two threads wait for each other inside their first iteration callback:
/// they meet only if neither holds a lock the other needs.
fn solves_meet(solver: LinearSolver) -> bool {
    use std::sync::{Condvar, Mutex};
    let arrived = Mutex::new(0usize);
    let all_here = Condvar::new();
    let met: Vec<bool> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2)
            .map(|_| {
                scope.spawn(|| {
                    let mut met = false;
                    let mut observer = |s: &dcm_planner::ipopt::IterationStats| {
                        if s.iteration == 1 {
                            let mut count = arrived.lock().unwrap();
                            *count += 1;
                            all_here.notify_all();
                            let (_count, wait) = all_here
                                .wait_timeout_while(count, std::time::Duration::from_secs(2), |c| {
                                    *c < 2
                                })
                                .unwrap();
                            met = !wait.timed_out();
                        }
                        true
                    };
                    Solver::new(&with(solver))
                        .on_iteration(&mut observer)
                        .solve(&mut Rosenbrock { a: 1.0 })
                        .unwrap();
                    met
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    met.iter().all(|m| *m)
}

#[test]
fn native_solves_run_at_once_while_mumps_solves_take_turns() {
    assert!(
        solves_meet(LinearSolver::Native),
        "native solves hold no lock"
    );
    // The negative control: the test can fail, and does where there is a lock.
    assert!(
        !solves_meet(LinearSolver::Mumps),
        "MUMPS solves are serialised"
    );
}

#[test]
fn a_solves_options_do_not_reach_the_next_on_the_same_thread() {
    // The registry of Ipopt's options may be kept per thread; the options set on one problem
    // must still die with it. A capped, warm-started, logged solve with options the plain one does
    // not set first, then a plain one: it must equal a plain solve on a fresh thread, bit for
    // bit (sharing one options list between problems fails this).
    let dir = std::env::temp_dir().join(format!("ipopt-layer-reach-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ls in SOLVERS {
        let log = dir.join(format!("capped-{ls:?}.log"));
        let capped = Options::builder()
            .linear_solver(ls)
            .max_iter(2)
            .mu_init(1e-9)
            .raw("bound_push", OptionValue::Num(0.5))
            .raw("nlp_scaling_method", OptionValue::Str("none".into()))
            .log_file(&log, 5)
            .build()
            .unwrap();
        let plain = with(ls);
        let reference = std::thread::spawn(move || Solver::new(&with(ls)).solve(&mut Hs071))
            .join()
            .unwrap()
            .unwrap();
        let first = Solver::new(&capped)
            .warm_start(&reference.warm_start())
            .solve(&mut Hs071);
        assert!(
            matches!(
                first,
                Err(SolveError::NotSolved {
                    status: Status::MaximumIterationsExceeded,
                    ..
                })
            ),
            "{first:?}"
        );
        let after = Solver::new(&plain).solve(&mut Hs071).unwrap();
        assert_eq!(after.status, Status::SolveSucceeded);
        assert_eq!(after.iterations, reference.iterations);
        assert_eq!(after.x, reference.x);
        assert_eq!(after.lambda, reference.lambda);
        // Nor does the first one's log file go on receiving the second's iterations.
        let text = std::fs::read_to_string(&log).unwrap();
        assert_eq!(text.matches("This is Ipopt").count(), 1, "{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Delegates to `P`, counting the output buffers that did not come zeroed.
struct ZeroChecked<P> {
    inner: P,
    dirty: usize,
    seen: usize,
}

impl<P> ZeroChecked<P> {
    fn check(&mut self, out: &[f64]) {
        self.seen += 1;
        self.dirty += usize::from(out.iter().any(|v| v.to_bits() != 0));
    }
}

impl<P: NlpProblem> NlpProblem for ZeroChecked<P> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.inner.variable_bounds(l, u)
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.inner.constraint_bounds(l, u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.inner.initial_point(x)
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.inner.objective(x)
    }
    fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.check(g);
        self.inner.objective_gradient(x, g)
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.check(g);
        self.inner.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        self.check(v);
        self.inner.jacobian_values(x, v)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        s: f64,
        l: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        self.check(v);
        self.inner.hessian_values(x, s, l, v)
    }
}

#[test]
fn every_output_buffer_reaches_the_problem_zeroed() {
    // Ipopt reuses its arrays from one evaluation to the next, so without the clearing the
    // second evaluation already sees the first one's values.
    let mut problem = ZeroChecked {
        inner: Hs071,
        dirty: 0,
        seen: 0,
    };
    Solver::new(&Options::default())
        .solve(&mut problem)
        .unwrap();
    assert!(problem.seen > 20, "{} evaluations", problem.seen);
    assert_eq!(problem.dirty, 0, "of {} buffers", problem.seen);
}

#[test]
fn options_that_would_break_thread_safety_are_refused() {
    for name in [
        "linear_solver",
        "Linear_Solver",
        "dependency_detector",
        "linear_system_scaling",
        "option_file_name",
        "max_cpu_time",
        "MAX_CPU_TIME",
    ] {
        match Options::builder()
            .raw(name, OptionValue::Str("mumps".into()))
            .build()
        {
            Err(OptionError::Forbidden { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: expected a refusal, got {other:?}"),
        }
    }
    // The same names in an options file, whenever it is read: also after `build`.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ipopt.opt");
    std::fs::write(
        &path,
        "# linear_solver mumps is only a comment here\nmax_iter 100\n",
    )
    .unwrap();
    let options = Options::builder().options_file(&path).build().unwrap();
    assert!(Solver::new(&options).solve(&mut Hs071).is_ok());
    std::fs::write(
        &path,
        "max_iter 100\n  linear_solver   mumps # now it is not\n",
    )
    .unwrap();
    match Solver::new(&options).solve(&mut Hs071) {
        Err(SolveError::Option(OptionError::Forbidden { name, place, .. })) => {
            assert_eq!(name, "linear_solver");
            assert!(place.contains("ipopt.opt"), "{place}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// Two options files that hide `linear_solver mumps` from a reader that splits lines on
/// whitespace and cuts them at the first `#` (Ipopt reads `a#b` as one value and `"a b"` as
/// one quoted value), with the output file `dir/a…` they would open.
fn hidden_linear_solver_files(dir: &std::path::Path) -> [std::path::PathBuf; 2] {
    let hash = dir.join("hash.opt");
    std::fs::write(
        &hash,
        format!("output_file {}/a#b linear_solver mumps\n", dir.display()),
    )
    .unwrap();
    let quoted = dir.join("quoted.opt");
    std::fs::write(
        &quoted,
        format!(
            "output_file \"{}/a b\"\nlinear_solver mumps\n",
            dir.display()
        ),
    )
    .unwrap();
    [hash, quoted]
}

#[test]
fn an_options_file_cannot_run_mumps_under_threads_however_it_hides_the_name() {
    // Before, both files passed the check: the paper's stairs then ran MUMPS unlocked from
    // 8 threads and the process died of a segmentation fault. Now Ipopt's own reader finds
    // the name, and Ipopt is given the linear solver fixed (see the crate's own tests for
    // what Ipopt runs when the file is not checked first).
    let dir = tempfile::tempdir().unwrap();
    let files = hidden_linear_solver_files(dir.path());
    std::thread::scope(|scope| {
        for k in 0..8 {
            let file = &files[k % 2];
            scope.spawn(move || {
                let mut settings = dcm_planner::PlannerSettings::default();
                settings.ipopt = settings
                    .ipopt
                    .to_builder()
                    .options_file(file)
                    .build()
                    .unwrap();
                let planner = dcm_planner::Planner::new(settings);
                match planner.plan(&dcm_planner::scenarios::paper_stairs()) {
                    Err(dcm_planner::PlanError::Solver(SolveError::Option(
                        OptionError::Forbidden { name, place, .. },
                    ))) => {
                        assert_eq!(name, "linear_solver", "{}", file.display());
                        assert!(place.contains(".opt"), "{place}");
                    }
                    other => panic!("{}: expected a refusal, got {other:?}", file.display()),
                }
            });
        }
    });
    // Refused before Ipopt read the file: it opened no output file.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn max_cpu_time_in_an_options_file_is_refused() {
    // Ipopt's max_cpu_time counts the whole process's CPU time: with solves on other threads
    // it fires early. The wall-clock limit is max_wall_time.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ipopt.opt");
    std::fs::write(&path, "max_cpu_time 1e-9\n").unwrap();
    let options = Options::builder().options_file(&path).build().unwrap();
    match Solver::new(&options).solve(&mut Hs071) {
        Err(SolveError::Option(OptionError::Forbidden { name, reason, .. })) => {
            assert_eq!(name, "max_cpu_time");
            assert!(reason.contains("max_wall_time"), "{reason}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn a_wall_time_limit_ends_the_solve_with_the_wall_time_status() {
    for solver in SOLVERS {
        let options = Options::builder()
            .linear_solver(solver)
            .max_wall_time(1e-9)
            .build()
            .unwrap();
        match Solver::new(&options).solve(&mut Hs071) {
            Err(SolveError::NotSolved { status, last }) => {
                assert!(last.timed_out, "{solver:?}");
                assert_eq!(status, Status::MaximumWallTimeExceeded, "{solver:?}");
                assert_eq!(status.ipopt_name(), "Maximum_WallTime_Exceeded");
            }
            other => panic!("{solver:?}: expected a stopped solve, got {other:?}"),
        }
        // Long enough: no effect.
        let options = Options::builder()
            .linear_solver(solver)
            .max_wall_time(1e6)
            .build()
            .unwrap();
        let s = Solver::new(&options).solve(&mut Hs071).unwrap();
        assert_eq!(s.status, Status::SolveSucceeded);
    }
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(
            Options::builder().max_wall_time(bad).build().is_err(),
            "{bad}"
        );
    }
}

#[test]
fn a_deadline_passing_mid_solve_stops_it_in_the_iteration_under_way() {
    // Past the deadline the derivatives fail and Ipopt gives up at once. (When the values
    // failed too, every trial point of the line search failed and Ipopt cut the step back,
    // 34 to 42 times here, before it gave up.) The deadline passes while a Hessian of the
    // paper's plan is evaluated (each takes 10 ms here): the line search comes next.
    for solver in SOLVERS {
        let wait = std::time::Duration::from_millis(10);
        let nlp = dcm_planner::Planner::default()
            .transcribe(&dcm_planner::scenarios::paper_stairs())
            .unwrap()
            .nlp;
        let mut slow = Faulty::new(nlp, Fault::SlowHessian(wait));
        let log = std::env::temp_dir().join(format!(
            "dcm-planner-deadline-{solver:?}-{}.log",
            std::process::id()
        ));
        let options = Options::builder()
            .linear_solver(solver)
            .log_file(log.clone(), 5)
            .build()
            .unwrap();
        let result = Solver::new(&options)
            .deadline(std::time::Instant::now() + wait * 5 / 2)
            .solve(&mut slow);
        let text = std::fs::read_to_string(&log).unwrap();
        let _ = std::fs::remove_file(&log);
        match result {
            Err(SolveError::NotSolved { status, last }) => {
                assert!(last.timed_out, "{solver:?}");
                assert_eq!(status, Status::MaximumWallTimeExceeded, "{solver:?}");
                assert!(last.history.iter().all(|h| !h.restoration), "{solver:?}");
                assert_eq!(
                    text.matches("Cutting back alpha due to evaluation error")
                        .count(),
                    0,
                    "{solver:?}: the line search ran on past the deadline"
                );
            }
            other => panic!("{solver:?}: expected a stopped solve, got {other:?}"),
        }
    }
}

#[test]
fn a_deadline_already_passed_stops_the_solve_at_its_first_evaluation() {
    // Evaluations fail past the deadline; the structure queries must not (Ipopt 3.11 does
    // not check them and crashed reading unwritten index arrays).
    for solver in SOLVERS {
        let options = with(solver);
        let result = Solver::new(&options)
            .deadline(std::time::Instant::now())
            .solve(&mut Hs071);
        match result {
            Err(SolveError::NotSolved { status, last }) => {
                assert!(last.timed_out, "{solver:?}");
                assert_eq!(status, Status::MaximumWallTimeExceeded, "{solver:?}");
                assert_eq!(last.iterations, 0, "{solver:?}");
            }
            other => panic!("{solver:?}: expected a stopped solve, got {other:?}"),
        }
    }
}
