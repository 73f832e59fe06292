//! Replanning: from the planned state it reproduces the plan's remainder; from a
//! perturbed one it plans a checked trajectory; warm, it needs fewer iterations than cold.

use dcm_planner::Measurement;
use dcm_planner::verify::verify_replan;
use dcm_planner::{Planner, Replanner, scenarios};
use nalgebra::Vector3;

#[test]
fn a_replan_from_the_planned_state_reproduces_the_rest_of_the_plan() {
    let plan = scenarios::paper_stairs();
    for k in [1, 7, 20, 38] {
        let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
        let original = r.trajectory().clone();
        let at = &original.nodes[k];
        let replan = r
            .replan(Measurement::dcm_at_node(k, Vector3::from(at.dcm)).omega(at.omega))
            .unwrap();
        assert_eq!(replan.trajectory.nodes.len(), original.nodes.len() - k);
        let mut worst = 0.0f64;
        for (new, old) in replan.trajectory.nodes.iter().zip(&original.nodes[k..]) {
            assert!((new.t - old.t).abs() < 1e-12);
            for (a, b) in new
                .dcm
                .iter()
                .chain(&new.vrp)
                .chain([&new.omega, &new.omega_dot])
                .zip(
                    old.dcm
                        .iter()
                        .chain(&old.vrp)
                        .chain([&old.omega, &old.omega_dot]),
                )
            {
                worst = worst.max((a - b).abs());
            }
            assert_eq!(new.contacts, old.contacts);
        }
        assert!(worst <= 1e-6, "node {k}: the remainder moved by {worst:e}");
        // From the planned state a warm replan needs very few iterations.
        assert!(
            replan.iterations <= 5,
            "node {k}: {} iterations",
            replan.iterations
        );
    }
}

#[test]
fn a_replan_after_a_push_passes_the_check_and_warm_beats_cold() {
    let plan = scenarios::paper_stairs();
    let mut warm_iterations = Vec::new();
    let mut cold_iterations = Vec::new();
    for k in [5, 12, 25] {
        let mut warm = Replanner::new(Planner::default(), plan.clone()).unwrap();
        let mut cold = Replanner::new(Planner::default(), plan.clone()).unwrap();
        let at = warm.trajectory().nodes[k].clone();
        let pushed = Vector3::from(at.dcm) + Vector3::new(0.01, 0.015, 0.0);
        let w = warm
            .replan(
                Measurement::dcm_at_node(k, pushed)
                    .omega(at.omega)
                    .warm_start(true),
            )
            .unwrap();
        let c = cold
            .replan(
                Measurement::dcm_at_node(k, pushed)
                    .omega(at.omega)
                    .warm_start(false),
            )
            .unwrap();
        for replan in [&w, &c] {
            let check = verify_replan(&plan, &replan.trajectory, pushed.into(), at.omega);
            assert!(check.max() <= 1e-6, "node {k}: {check}");
            assert_eq!(replan.trajectory.nodes[0].dcm, <[f64; 3]>::from(pushed));
        }
        assert!(
            (w.trajectory.report.objective - c.trajectory.report.objective).abs()
                <= 1e-6 * c.trajectory.report.objective.abs().max(1e-6)
        );
        warm_iterations.push(w.iterations);
        cold_iterations.push(c.iterations);
        // The check sees a replan that does not start where it was measured.
        let mut wrong = w.trajectory.clone();
        wrong.nodes[0].dcm[0] += 1e-3;
        assert!(verify_replan(&plan, &wrong, pushed.into(), at.omega).start >= 9e-4);
    }
    // Warm needs fewer iterations than cold at every push (half of them or fewer from the
    // planned state, see above).
    for (w, c) in warm_iterations.iter().zip(&cold_iterations) {
        assert!(
            w < c,
            "warm {warm_iterations:?} vs cold {cold_iterations:?}"
        );
    }
}

#[test]
fn replans_follow_each_other_and_refuse_going_back() {
    let plan = scenarios::flat_walk();
    let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
    let n = r.trajectory().nodes.len() - 1;
    for k in 1..n - 1 {
        let at = r.trajectory().nodes[k - r.first_node()].clone();
        let replan = r
            .replan(
                Measurement::dcm_at_node(k, Vector3::from(at.dcm) + Vector3::new(0.002, 0.0, 0.0))
                    .omega(at.omega),
            )
            .unwrap();
        assert_eq!(r.first_node(), k);
        assert!(replan.trajectory.report.max_violation <= 1e-6);
    }
    assert!(
        r.replan(Measurement::dcm_at_node(3, Vector3::zeros()).omega(4.3))
            .is_err(),
        "node 3 is behind the plan in force"
    );
}

#[test]
fn multipliers_follow_their_sets_rows() {
    use dcm_planner::ipopt::NlpProblem;
    let planner = Planner::default();
    let paper = planner.transcribe(&scenarios::paper_stairs()).unwrap();
    let again = planner.transcribe(&scenarios::paper_stairs()).unwrap();
    let m = paper.nlp.num_constraints();
    let lambda: Vec<f64> = (0..m).map(|i| 1.0 + i as f64).collect();
    let moved = again
        .nlp
        .shifted_multipliers(&paper.nlp, &lambda, 0)
        .unwrap();
    // The start's 7 rows (a planar first support: no vertical DCM velocity row) have no
    // counterpart; every other row keeps its multiplier.
    assert!(moved[..7].iter().all(|v| *v == 0.0));
    assert_eq!(moved[7..], lambda[7..]);
    // A shift the interval rows cannot follow, or other sets, are refused.
    assert!(
        again
            .nlp
            .shifted_multipliers(&paper.nlp, &lambda, 1)
            .is_none()
    );
    let flat = planner.transcribe(&scenarios::flat_walk()).unwrap();
    assert!(
        flat.nlp
            .shifted_multipliers(&paper.nlp, &lambda, 0)
            .is_none()
    );
    // And a replan does start warm.
    let mut r = Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap();
    let at = r.trajectory().nodes[4].clone();
    assert!(
        r.replan(Measurement::dcm_at_node(4, Vector3::from(at.dcm)).omega(at.omega))
            .unwrap()
            .warm
    );
}

#[test]
fn bad_replans_are_refused_before_solving_and_messages_number_nodes_as_the_plan() {
    use dcm_planner::{PlanError, ReplanError};
    let mut r = Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap();
    let at = r.trajectory().nodes[6].clone();
    let dcm = Vector3::from(at.dcm);
    let omega = |w: f64| move |e: &ReplanError| *e == ReplanError::Omega(w) || w.is_nan();
    let start = |k: usize| move |e: &ReplanError| matches!(e, ReplanError::StartOutOfRange { interval, in_force_interval: 0, last_node: 38, .. } if *interval == k);
    let not_finite = |e: &ReplanError| matches!(e, ReplanError::NotFinite { name: "dcm", value } if value[0].is_nan());
    type Expected<'a> = &'a dyn Fn(&ReplanError) -> bool;
    let cases: [(usize, Vector3<f64>, f64, Expected); 7] = [
        (6, dcm, 0.0, &omega(0.0)),
        (6, dcm, -4.0, &omega(-4.0)),
        (
            6,
            dcm,
            f64::NAN,
            &|e| matches!(e, ReplanError::Omega(w) if w.is_nan()),
        ),
        (6, Vector3::new(f64::NAN, 0.0, 0.5), 4.3, &not_finite),
        (0, dcm, 4.3, &start(0)),
        (39, dcm, 4.3, &start(39)),
        (usize::MAX, dcm, 4.3, &start(usize::MAX)),
    ];
    for (k, dcm, omega, expected) in cases {
        match r.replan(Measurement::dcm_at_node(k, dcm).omega(omega)) {
            Err(PlanError::InvalidReplan(reason)) => {
                assert!(expected(&reason), "node {k}, ω {omega}: {reason:?}");
                assert!(!reason.to_string().is_empty());
            }
            other => panic!(
                "node {k}, ω {omega}: expected a refusal, got {:?}",
                other.map(|r| r.iterations)
            ),
        }
    }
    let com = Vector3::from(at.com);
    assert!(matches!(
        r.replan(
            Measurement::at_node(6, com, Vector3::new(0.0, f64::INFINITY, 0.0)).omega(at.omega)
        ),
        Err(PlanError::InvalidReplan(ReplanError::NotFinite {
            name: "com_velocity",
            ..
        }))
    ));
    assert!(matches!(
        r.replan(Measurement::at(f64::NAN, com, Vector3::zeros())),
        Err(PlanError::InvalidReplan(ReplanError::TimeOutsideThePlan {
            start: 0.0,
            ..
        }))
    ));
    assert!(matches!(
        r.set_horizon(Some(-1.0)),
        Err(PlanError::InvalidReplan(ReplanError::Horizon(-1.0)))
    ));
    assert_eq!(r.first_node(), 0, "nothing was replaced");
    // A replan that cannot succeed (the DCM 0.6 m sideways) names the plan's node numbers.
    let off = dcm + Vector3::new(0.0, 0.6, 0.0);
    match r.replan(Measurement::dcm_at_node(11, off).omega(at.omega)) {
        Err(PlanError::NotSolved {
            diagnosis: Some(d), ..
        }) => {
            let t: f64 = d
                .split("t = ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            let node: usize = d
                .split("(node ")
                .nth(1)
                .unwrap()
                .split(')')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            assert_eq!(node, (t / 0.1).round() as usize, "{d}");
            assert!(node >= 11, "{d}");
        }
        other => panic!(
            "expected no solution, got {:?}",
            other.map(|r| r.iterations)
        ),
    }
}

#[test]
fn sampling_at_nan_gives_nan_not_a_panic() {
    let t = Planner::default().plan(&scenarios::paper_stairs()).unwrap();
    let s = t.sample(f64::NAN);
    assert!(s.dcm.iter().chain(&s.com).all(|v| v.is_nan()) && s.omega.is_nan());
    assert!(s.contacts.is_empty());
    assert!(t.dcm_rate(f64::NAN).iter().all(|v| v.is_nan()));
    assert_eq!(t.sample(f64::NEG_INFINITY), t.nodes[0]);
    assert_eq!(t.sample(f64::INFINITY), *t.nodes.last().unwrap());
}

#[test]
fn a_replan_at_any_instant_from_the_planned_state_reproduces_the_plan() {
    use dcm_planner::plan::Integrator;
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let mut plan = scenarios::paper_stairs();
        plan.integrator = integrator;
        // At nodes, within 1e-9 s of one, and between nodes, in order (each replan holds the
        // next plan), twice in one interval included.
        for times in [vec![0.35, 0.7, 0.74, 1.2 + 1e-10, 1.93, 3.61]] {
            let original = Replanner::new(Planner::default(), plan.clone())
                .unwrap()
                .trajectory()
                .clone();
            let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
            for t in times {
                let at = original.sample(t);
                let replan = r
                    .replan(Measurement::at(
                        t,
                        Vector3::from(at.com),
                        Vector3::from(at.com_velocity),
                    ))
                    .unwrap_or_else(|e| panic!("{integrator:?} at {t}: {e}"));
                let nodes = &replan.trajectory.nodes;
                let k = (t / 0.1 - 1e-6).floor() as usize;
                let on_node = (t / 0.1 - (t / 0.1).round()).abs() < 1e-6;
                let first_grid = if on_node {
                    (t / 0.1).round() as usize
                } else {
                    k + 1
                };
                assert!(
                    (nodes[0].t - t).abs() < 1e-9,
                    "{t}: starts at {}",
                    nodes[0].t
                );
                assert_eq!(
                    nodes.len(),
                    original.nodes.len() - first_grid + usize::from(!on_node)
                );
                // The first node carries the measured CoM state.
                let com = Vector3::from(nodes[0].com) - Vector3::from(at.com);
                let vel = Vector3::from(nodes[0].com_velocity) - Vector3::from(at.com_velocity);
                assert!(com.norm() < 1e-12 && vel.norm() < 1e-9, "{t}: {com} {vel}");
                // The remainder: every grid node after t, its DCM, ω and inputs.
                let mut worst = 0.0f64;
                for (new, old) in nodes[usize::from(!on_node)..]
                    .iter()
                    .zip(&original.nodes[first_grid..])
                {
                    assert!((new.t - old.t).abs() < 1e-12);
                    for (a, b) in new
                        .dcm
                        .iter()
                        .chain([&new.omega])
                        .zip(old.dcm.iter().chain([&old.omega]))
                    {
                        worst = worst.max((a - b).abs());
                    }
                    assert_eq!(new.contacts, old.contacts, "{t}");
                }
                assert!(
                    worst <= 1e-6,
                    "{integrator:?} at {t}: the remainder moved by {worst:e}"
                );
                // The shortened interval keeps interval k's inputs and contacts.
                if !on_node {
                    let (new, old) = (&nodes[0], &original.nodes[k]);
                    assert_eq!(new.contacts, old.contacts, "{t}");
                    for (a, b) in new
                        .vrp
                        .iter()
                        .chain(&new.ecmp)
                        .zip(old.vrp.iter().chain(&old.ecmp))
                    {
                        assert!(
                            (a - b).abs() <= 1e-6,
                            "{integrator:?} at {t}: {new:?} vs {old:?}"
                        );
                    }
                }
                // And the dense output agrees between the plans after t.
                let mid = nodes[0].t + 0.5 * (nodes[1].t - nodes[0].t);
                let (a, b) = (replan.trajectory.sample(mid), original.sample(mid));
                for (x, y) in a.dcm.iter().zip(&b.dcm) {
                    assert!((x - y).abs() <= 1e-6, "{integrator:?} at {t}, sample {mid}");
                }
            }
        }
    }
}

#[test]
fn replans_at_instants_are_refused_outside_the_horizon_or_behind_the_plan_in_force() {
    use dcm_planner::PlanError;
    let mut r = Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap();
    let at = r.trajectory().sample(1.25);
    let (com, vel) = (Vector3::from(at.com), Vector3::from(at.com_velocity));
    r.replan(Measurement::at(1.25, com, vel)).unwrap();
    for t in [1.25, 1.21, 0.5, -0.1, 4.0, 3.95, f64::NAN] {
        assert!(
            matches!(
                r.replan(Measurement::at(t, com, vel)),
                Err(PlanError::InvalidReplan(_))
            ),
            "{t}"
        );
    }
    assert!(
        r.replan(Measurement::at(1.27, com, vel)).is_ok(),
        "later in the same interval"
    );
}

#[test]
fn a_receding_window_ends_at_the_first_node_after_t_plus_h_and_the_plan_in_force_goes_on() {
    let plan = scenarios::paper_stairs();
    let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
    let original = r.trajectory().clone();
    r.set_horizon(Some(1.0)).unwrap();
    assert!(r.set_horizon(Some(0.0)).is_err() && r.set_horizon(Some(f64::NAN)).is_err());
    let at = original.sample(1.25);
    let (com, vel) = (Vector3::from(at.com), Vector3::from(at.com_velocity));
    let replan = r.replan(Measurement::at(1.25, com, vel)).unwrap();
    let nodes = &replan.trajectory.nodes;
    assert!(replan.warm);
    // 1.25 + 1.0 = 2.25: the window ends at node 23 (2.3 s), not at rest.
    assert!(
        (nodes.last().unwrap().t - 2.3).abs() < 1e-9,
        "{}",
        nodes.last().unwrap().t
    );
    assert_eq!(nodes.len(), 1 + (23 - 12));
    assert!(replan.trajectory.report.max_violation <= 1e-6);
    // From the planned state, the window stays near the plan (its end is a terminal cost
    // now, not the end at rest 1.7 s later).
    for (new, old) in nodes[1..].iter().zip(&original.nodes[13..]) {
        let d = (Vector3::from(new.dcm) - Vector3::from(old.dcm)).norm();
        assert!(d < 0.05, "{}: {d}", new.t);
    }
    // Beyond the window the plan in force before it is followed.
    assert_eq!(r.sample(3.0), original.sample(3.0));
    assert_eq!(r.sample(2.0), replan.trajectory.sample(2.0));
    // Windows follow each other, warm; a window that reaches the end ends at rest.
    let at = r.sample(2.0);
    let next = r
        .replan(Measurement::at(
            2.0,
            Vector3::from(at.com),
            Vector3::from(at.com_velocity),
        ))
        .unwrap();
    assert!(next.warm && next.trajectory.nodes.last().unwrap().t > 2.99);
    r.set_horizon(Some(5.0)).unwrap();
    let at = r.sample(2.5);
    let last = r
        .replan(Measurement::at(
            2.5,
            Vector3::from(at.com),
            Vector3::from(at.com_velocity),
        ))
        .unwrap();
    let end = last.trajectory.nodes.last().unwrap();
    assert!((end.t - 4.0).abs() < 1e-9 && (end.omega - original.nodes[40].omega).abs() < 1e-9);
    assert_eq!(r.sample(3.9), last.trajectory.sample(3.9));
}

#[test]
fn a_window_that_gains_intervals_starts_them_from_the_last_one() {
    use dcm_planner::ipopt::NlpProblem;
    use dcm_planner::scenarios::Walk;
    let standing = |seconds: f64| {
        Walk {
            steps: 0,
            initial_double_support: seconds,
            final_double_support: 0.0,
            ..Walk::default()
        }
        .plan()
    };
    let planner = Planner::default();
    let short = planner.transcribe(&standing(2.0)).unwrap();
    let long = planner.transcribe(&standing(3.0)).unwrap();
    let lambda: Vec<f64> = (0..short.nlp.num_constraints())
        .map(|i| 1.0 + i as f64)
        .collect();
    let moved = long
        .nlp
        .shifted_multipliers(&short.nlp, &lambda, 0)
        .unwrap();
    // Same rows in every interval (one double support): the 10 gained intervals of each
    // interval set repeat the short horizon's last one, so no active constraint starts at 0.
    assert!(moved.iter().filter(|v| **v == 0.0).count() < moved.len() / 4);
    let (n_short, n_long) = (short.grid.intervals, long.grid.intervals);
    assert_eq!((n_short, n_long), (20, 30));
}

#[test]
fn a_replan_beyond_the_window_of_the_plan_in_force_starts_from_what_the_robot_follows() {
    // A controller that skips replans (busy, or its replans failed) may ask for one past the
    // end of the window in force: the state there is the latest plan reaching the end.
    let plan = scenarios::paper_stairs();
    let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
    let whole = r.trajectory().clone();
    r.set_horizon(Some(0.5)).unwrap();
    let at = whole.nodes[2].clone();
    r.replan(Measurement::dcm_at_node(2, Vector3::from(at.dcm)).omega(at.omega))
        .unwrap();
    let end = r.trajectory().nodes.last().unwrap().t;
    assert!((end - 0.7).abs() < 1e-9, "the window ends at {end}");
    for (k, t) in [(12, 1.2), (20, 2.03)] {
        let s = r.sample(t);
        // Beyond the window the robot follows the whole plan.
        assert_eq!(s.dcm, whole.sample(t).dcm);
        let replan = r
            .replan(Measurement::at(
                t,
                Vector3::from(s.com),
                Vector3::from(s.com_velocity),
            ))
            .unwrap();
        assert!(replan.trajectory.report.max_violation <= 1e-6);
        // From the followed plan's state it reproduces it (to the window's terminal cost).
        let mine = replan.trajectory.nodes[0].dcm;
        let theirs = whole.sample(t).dcm;
        assert!(
            (Vector3::from(mine) - Vector3::from(theirs)).norm() < 1e-9,
            "node {k}"
        );
    }
}
