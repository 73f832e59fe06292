//! Ipopt 3.11 silently reads `ipopt.opt` from the working directory. This test changes the
//! process's working directory, so it lives alone in its own test binary.

mod common;

use common::Hs071;
use dcm_planner::ipopt::{Options, SolveError, Solver, Status};

#[test]
fn an_ipopt_opt_in_the_working_directory_changes_nothing_unless_asked_for() {
    let dir = std::env::temp_dir().join(format!("ipopt-opt-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("ipopt.opt"), "max_iter 1\n").unwrap();
    let before = std::env::current_dir().unwrap();
    std::env::set_current_dir(&dir).unwrap();

    let plain = Solver::new(&Options::default()).solve(&mut Hs071);
    let asked = Options::builder()
        .options_file(dir.join("ipopt.opt"))
        .print_level(0)
        .build()
        .unwrap();
    let with_file = Solver::new(&asked).solve(&mut Hs071);

    std::env::set_current_dir(before).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();

    let plain = plain.expect("ipopt.opt must be ignored");
    assert_eq!(plain.status, Status::SolveSucceeded);
    assert!(plain.iterations > 1);
    match with_file {
        Err(SolveError::NotSolved { status, last }) => {
            assert_eq!(status, Status::MaximumIterationsExceeded);
            assert_eq!(last.iterations, 1);
        }
        other => panic!("the asked-for options file must apply, got {other:?}"),
    }
}
