//! `Replanner::last`: the figures of the latest replan, whichever way it ended, and the plan
//! in force kept by every failure.

use dcm_planner::Measurement;
use dcm_planner::ipopt::Status;
use dcm_planner::{Planner, ReplanOutcome, Replanner, scenarios};
use nalgebra::Vector3;
use std::time::Duration;

fn replanner() -> Replanner {
    Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap()
}

#[test]
fn a_replan_that_takes_over_reports_its_own_figures() {
    let mut r = replanner();
    assert_eq!(r.last(), None, "nothing replanned yet");
    let at = r.trajectory().nodes[7].clone();
    let replan = r
        .replan(Measurement::dcm_at_node(7, Vector3::from(at.dcm)).omega(at.omega))
        .unwrap();
    let last = r.last().unwrap();
    assert_eq!(last.outcome, ReplanOutcome::TookOver);
    assert_eq!(last.status, Some(Status::SolveSucceeded));
    assert_eq!(last.iterations, Some(replan.iterations));
    assert_eq!(last.warm, replan.warm);
    assert!(last.warm, "a replan from the planned state starts warm");
    assert_eq!(last.time, replan.time);

    // Pushed beyond the warm-start radius: cold, and said so.
    let at = r.trajectory().nodes[5].clone();
    let pushed = Vector3::from(r.trajectory().nodes[5].dcm) + Vector3::new(0.05, 0.0, 0.0);
    let cold = r
        .replan(Measurement::dcm_at_node(12, pushed).omega(at.omega))
        .unwrap();
    assert!(!cold.warm);
    assert!(!r.last().unwrap().warm);
    assert_eq!(r.last().unwrap().iterations, Some(cold.iterations));
}

#[test]
fn a_refused_replan_is_reported_and_the_plan_in_force_stays() {
    let mut r = replanner();
    let before = r.trajectory().clone();
    let at = before.nodes[7].clone();
    r.replan(Measurement::at(
        f64::NAN,
        Vector3::from(at.com),
        Vector3::zeros(),
    ))
    .unwrap_err();
    let last = r.last().unwrap();
    assert_eq!(last.outcome, ReplanOutcome::Refused);
    assert_eq!(
        (last.status, last.iterations, last.warm),
        (None, None, false)
    );
    assert_eq!(r.trajectory().nodes, before.nodes);

    // A later success replaces the refusal's figures.
    r.replan(Measurement::dcm_at_node(7, Vector3::from(at.dcm)).omega(at.omega))
        .unwrap();
    assert_eq!(r.last().unwrap().outcome, ReplanOutcome::TookOver);
}

#[test]
fn a_replan_without_an_optimum_reports_ipopts_status_and_iterations() {
    let mut r = replanner();
    r.set_max_iterations(Some(1)).unwrap();
    let at = r.trajectory().nodes[12].clone();
    let pushed = Vector3::from(at.dcm) + Vector3::new(0.01, 0.01, 0.0);
    r.replan(Measurement::dcm_at_node(12, pushed).omega(at.omega))
        .unwrap_err();
    let last = r.last().unwrap();
    assert_eq!(last.outcome, ReplanOutcome::NotSolved);
    assert_eq!(last.status, Some(Status::MaximumIterationsExceeded));
    assert_eq!(last.iterations, Some(1));
    assert!(last.warm, "1 cm off the plan starts warm");
}

#[test]
fn a_replan_past_its_deadline_is_reported_as_such() {
    let mut r = replanner();
    r.set_time_limit(Some(Duration::from_nanos(1))).unwrap();
    let at = r.trajectory().nodes[12].clone();
    r.replan(Measurement::dcm_at_node(12, Vector3::from(at.dcm)).omega(at.omega))
        .unwrap_err();
    let last = r.last().unwrap();
    assert_eq!(last.outcome, ReplanOutcome::TimeLimit);
    assert_eq!(last.status, Some(Status::MaximumWallTimeExceeded));
    assert!(last.iterations.is_some());
}
