//! The planner in a control loop: every bundled scenario walks upright with and
//! without replanning; the applied eCMP stays in the support and the force in its limits;
//! the rows re-integrate to themselves.

use dcm_planner::Measurement;
use dcm_planner::geometry::SupportRegion;
use dcm_planner::simulation::{
    FORCE_LIMIT, Push, SimulationSettings, simulate, simulate_streaming,
};
use dcm_planner::{PlanError, Planner, Replanner, scenarios};
use nalgebra::Vector3;
use std::time::Duration;

#[test]
fn every_bundled_scenario_stays_upright_with_and_without_replanning() {
    let mut plans = scenarios::all_feasible();
    let trot = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/plans/quadruped_trot.yaml");
    plans.push((
        "quadruped trot",
        dcm_planner::plan_file::load(&trot, 20_001).unwrap(),
    ));
    for (name, plan) in plans {
        for replan in [true, false] {
            // The 30-step walk at a lower control rate, to keep the suite short.
            let control_rate = if name == "long walk" { 200.0 } else { 1000.0 };
            let settings = {
                let mut s = SimulationSettings::default();
                s.replan = replan;
                s.control_rate = control_rate;
                s
            };
            let sim = simulate(Planner::default(), &plan, &settings).unwrap();
            assert!(!sim.fell, "{name}, replan {replan}");
            // Measured: the side step tracked on its first plan strays 5.5 cm (1.1 cm with
            // replanning): its Euler eCMP rides the soles' outer edges, which the continuous
            // robot cannot follow (the step used to land on the other foot's sole).
            let bound = if name == "lateral step" && !replan {
                0.06
            } else {
                0.025
            };
            assert!(
                sim.max_dcm_error < bound,
                "{name}, replan {replan}: DCM error {}",
                sim.max_dcm_error
            );
            assert_eq!(sim.replans > 0, replan, "{name}");
            let g = plan.gravity;
            // The eCMP that moved the robot, recomputed from the logged motion alone (not the
            // simulator's own clipped eCMP), lies in the support of the contacts the plan has
            // on the ground (not the simulator's list).
            let mut recovered = 0;
            for (j, w) in sim.rows.windows(2).enumerate() {
                let Some(e) = ecmp_from_motion(&w[0], &w[1], g) else {
                    continue;
                };
                let outside = plan_support_at(&plan, w[0].t).violation(e.into());
                assert!(outside <= 1e-6, "{name} row {j}: {e:?} {outside:e} outside");
                recovered += 1;
            }
            assert!(
                recovered + 1 >= sim.rows.len() * 9 / 10,
                "{name}: {recovered} rows"
            );
            for (j, row) in sim.rows.iter().enumerate() {
                let push = row.lambda * (row.com.z - row.ecmp.z);
                assert!(
                    (-1e-9..=FORCE_LIMIT * g + 1e-9).contains(&push),
                    "{name} row {j}: {push}"
                );
            }
            // Row j + 1 is the exact solution of ẍ = λ_j (x − e_j) − g ẑ from row j (no pushes).
            for w in sim.rows.windows(2).step_by(97) {
                let (a, b) = (&w[0], &w[1]);
                let dt = b.t - a.t;
                let s = a.lambda.sqrt();
                for i in 0..3 {
                    let c = if i == 2 { -g } else { 0.0 };
                    let (y0, v0) = (a.com[i] - a.ecmp[i], a.com_velocity[i]);
                    let (y, v) = if a.lambda > 0.0 {
                        let p = -c / a.lambda;
                        (
                            p + (y0 - p) * (s * dt).cosh() + v0 * (s * dt).sinh() / s,
                            (y0 - p) * s * (s * dt).sinh() + v0 * (s * dt).cosh(),
                        )
                    } else {
                        (y0 + v0 * dt + 0.5 * c * dt * dt, v0 + c * dt)
                    };
                    assert!(
                        (b.com[i] - a.ecmp[i] - y).abs() <= 1e-6
                            && (b.com_velocity[i] - v).abs() <= 1e-6,
                        "{name}"
                    );
                }
            }
        }
    }
}

#[test]
fn with_the_planner_in_the_loop_the_robot_recovers_larger_pushes() {
    // The paper's stairs pushed forward at mid single support (1.0 s, and 1.9 s for the
    // second step), with either integrator: same controller and gains, only the replanning
    // differs. The largest pushes recovered (`examples/push_sweep.rs`, steps of 0.01 m/s) are
    // Euler 0.29 / 0.24 at 1.0 s and 0.51 / 0.47 at 1.9 s, exact 0.29 / 0.20 at 1.0 s (with /
    // without replanning); the pushes below keep at least 0.02 m/s from those limits.
    let recovered = |plan: &dcm_planner::plan::Plan, t: f64, v: f64, replan: bool| -> bool {
        let settings = {
            let mut s = SimulationSettings::default();
            s.replan = replan;
            s.pushes = vec![dcm_planner::simulation::Push {
                t,
                velocity: nalgebra::Vector3::new(v, 0.0, 0.0),
            }];
            s
        };
        !simulate(Planner::default(), plan, &settings).unwrap().fell
    };
    let euler = scenarios::paper_stairs();
    assert_eq!(euler.integrator, dcm_planner::plan::Integrator::Euler);
    let mut exact = euler.clone();
    exact.integrator = dcm_planner::plan::Integrator::Exact;
    for (name, plan, t, small, large) in [
        ("euler", &euler, 1.0, 0.22, 0.27),
        ("euler", &euler, 1.9, 0.42, 0.49),
        ("exact", &exact, 1.0, 0.17, 0.26),
    ] {
        // Both pushes recovered with the planner in the loop; tracking the first plan only
        // recovers the small one and not the large one.
        for v in [small, large] {
            assert!(
                recovered(plan, t, v, true),
                "{name}: {v} m/s at {t} s, replanning"
            );
        }
        assert!(
            recovered(plan, t, small, false),
            "{name}: {small} m/s at {t} s"
        );
        assert!(
            !recovered(plan, t, large, false),
            "{name}: {large} m/s at {t} s"
        );
    }
}

/// The support of the contacts on the ground at a row's instant, from the plan itself (the
/// soles shrunk by the margin; after `T`, the last interval's).
fn support_at(
    plan: &dcm_planner::plan::Plan,
    row: &dcm_planner::simulation::SimulationRow,
) -> SupportRegion {
    let grid = plan.grid().unwrap();
    let soles: Vec<Vec<[f64; 3]>> = plan
        .feet
        .iter()
        .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
        .filter(|(f, _)| row.contacts.contains(&f.name))
        .filter(|(_, c)| {
            (c.activation <= row.t + 1e-9 && row.t < c.deactivation - 1e-9)
                || (row.t >= grid.end - 1e-9 && c.deactivation >= grid.end - 1e-9)
        })
        .map(|(f, c)| c.sole_corners(&plan.support_sole(f).unwrap()))
        .collect();
    SupportRegion::from_soles(&soles).unwrap()
}

/// The eCMP `e` that takes row `a` to row `b` under `ẍ = λ (x − e) − g ẑ` with `a`'s `λ`
/// (the exact solution is affine in `e`), or `None` without a force (`λ ≤ 0`).
fn ecmp_from_motion(
    a: &dcm_planner::simulation::SimulationRow,
    b: &dcm_planner::simulation::SimulationRow,
    g: f64,
) -> Option<Vector3<f64>> {
    if a.lambda <= 0.0 {
        return None;
    }
    let (dt, s) = (b.t - a.t, a.lambda.sqrt());
    let (c, sh) = ((s * dt).cosh(), (s * dt).sinh());
    let mut e = Vector3::zeros();
    for i in 0..3 {
        let p = if i == 2 { g / a.lambda } else { 0.0 };
        // b.x − e = p + (a.x − e − p) c + a.v sh / s, solved for e.
        e[i] = (b.com[i] - p - (a.com[i] - p) * c - a.com_velocity[i] * sh / s) / (1.0 - c);
    }
    Some(e)
}

/// The support of the contacts the plan has on the ground at `t` (at and after its end, the
/// last ones).
fn plan_support_at(plan: &dcm_planner::plan::Plan, t: f64) -> SupportRegion {
    let end = plan.grid().unwrap().end;
    let soles: Vec<Vec<[f64; 3]>> = plan
        .feet
        .iter()
        .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
        .filter(|(_, c)| {
            (c.activation <= t + 1e-9 && t < c.deactivation - 1e-9)
                || (t >= end - 1e-9 && c.deactivation >= end - 1e-9)
        })
        .map(|(f, c)| c.sole_corners(&plan.support_sole(f).unwrap()))
        .collect();
    SupportRegion::from_soles(&soles).unwrap()
}

fn pushed(t: f64, vx: f64) -> SimulationSettings {
    {
        let mut s = SimulationSettings::default();
        s.pushes = vec![Push {
            t,
            velocity: Vector3::new(vx, 0.0, 0.0),
        }];
        s
    }
}

#[test]
fn the_simulation_stops_at_the_fall() {
    let plan = scenarios::paper_stairs();
    for vx in [1.5, 1e300] {
        let sim = simulate(Planner::default(), &plan, &pushed(1.0, vx)).unwrap();
        assert!(sim.fell, "{vx}");
        let last = sim.rows.last().unwrap();
        assert_eq!(sim.fell_at, Some(last.t), "{vx}: the fall is the last row");
        assert!(last.t < 1.5, "{vx}: stopped at {}", last.t);
        assert_eq!(sim.row_count, sim.rows.len());
        // Nothing non-finite anywhere, the summary figures included.
        for r in &sim.rows {
            let scalars = [r.lambda, r.omega, r.omega_dot];
            let numbers = r
                .com
                .iter()
                .chain(r.com_velocity.iter())
                .chain(r.dcm.iter());
            let mut numbers = numbers.chain(r.ecmp.iter()).chain(scalars.iter());
            assert!(numbers.all(|v| v.is_finite()), "{vx}: {r:?}");
        }
        assert!(sim.max_dcm_error.is_finite() && sim.max_ecmp_correction.is_finite());
        // The applied eCMP stays in the support wherever the CoM goes (amended).
        for r in &sim.rows {
            let outside = support_at(&plan, r).violation(r.ecmp.into());
            assert!(outside <= 1e-9, "{vx} at {}: {outside}", r.t);
        }
        // Every row before the last is within the fall distance of its support.
        let before = &sim.rows[sim.rows.len() - 2];
        assert!(before.com.x < 1.0, "{vx}: {:?}", before.com);
    }
    // Upright runs have no fall time.
    let upright = simulate(Planner::default(), &plan, &SimulationSettings::default()).unwrap();
    assert_eq!((upright.fell, upright.fell_at), (false, None));
}

#[test]
fn bad_settings_are_refused_naming_the_setting() {
    let plan = scenarios::paper_stairs();
    let field = |settings: SimulationSettings| match simulate(Planner::default(), &plan, &settings)
    {
        Err(PlanError::Invalid(e)) => e.field,
        other => panic!("expected a refusal, got {:?}", other.map(|s| s.fell)),
    };
    let rate = |control_rate| {
        let mut s = SimulationSettings::default();
        s.control_rate = control_rate;
        s
    };
    // Fewer than two instants per 0.1 s interval, more than 10⁷ rows, not a rate.
    for hz in [0.1, 19.9, 2e6, f64::NAN, f64::INFINITY, -1.0] {
        assert_eq!(field(rate(hz)), "control_rate", "{hz}");
    }
    assert!(simulate(Planner::default(), &plan, &rate(20.0)).is_ok());
    for t in [6.5, -0.5, f64::NAN] {
        assert_eq!(field(pushed(t, 0.1)), "pushes", "{t}");
    }
    assert_eq!(field(pushed(1.0, f64::INFINITY)), "pushes");
    let settle = {
        let mut s = SimulationSettings::default();
        s.settle = -1.0;
        s
    };
    assert_eq!(field(settle), "settle");
}

#[test]
fn a_replan_past_its_deadline_fails_and_the_plan_in_force_stays() {
    let plan = scenarios::paper_stairs();
    let hurried = {
        let mut s = SimulationSettings::default();
        s.replan_time_limit = Some(Duration::from_nanos(1));
        s
    };
    let sim = simulate(Planner::default(), &plan, &hurried).unwrap();
    let nodes = plan.grid().unwrap().intervals;
    assert_eq!(sim.replans, 0);
    assert_eq!(sim.replan_failures, nodes - 2, "one per node 1..N−2");
    assert_eq!(
        sim.replan_times.len(),
        sim.replan_failures,
        "failed replans are timed"
    );
    assert!(!sim.fell, "tracking the first plan");
    // With the default deadline (the sampling time) every replan takes over.
    let sim = simulate(Planner::default(), &plan, &SimulationSettings::default()).unwrap();
    assert_eq!((sim.replans, sim.replan_failures), (nodes - 2, 0));
    assert_eq!(sim.replan_times.len(), nodes - 2);
}

#[test]
fn a_replan_starts_from_the_measured_com_and_its_velocity() {
    let mut r = Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap();
    let node = r.trajectory().nodes[5].clone();
    let com = Vector3::from(node.com) + Vector3::new(0.03, 0.0, 0.0);
    let velocity = Vector3::from(node.com_velocity) + Vector3::new(0.2, 0.0, 0.0);
    let replan = r
        .replan(Measurement::at_node(5, com, velocity).omega(node.omega))
        .unwrap();
    let first = &replan.trajectory.nodes[0];
    assert!(
        (Vector3::from(first.com) - com).norm() < 1e-12,
        "{:?}",
        first.com
    );
    assert!(
        (Vector3::from(first.com_velocity) - velocity).norm() < 1e-9,
        "{:?}",
        first.com_velocity
    );
    let dcm = com + velocity / node.omega;
    assert!((Vector3::from(first.dcm) - dcm).norm() < 1e-9);
    // The old form keeps the plan's CoM: the measured CoM is what the new one adds.
    let mut old = Replanner::new(Planner::default(), scenarios::paper_stairs()).unwrap();
    let from_dcm = old
        .replan(Measurement::dcm_at_node(5, dcm).omega(node.omega))
        .unwrap();
    assert!((Vector3::from(from_dcm.trajectory.nodes[0].com) - com).norm() > 0.02);
}

#[test]
fn streaming_hands_over_every_row_and_keeps_none() {
    let plan = scenarios::paper_stairs();
    let settings = SimulationSettings::default();
    let kept = simulate(Planner::default(), &plan, &settings).unwrap();
    let mut seen = 0;
    let streamed = simulate_streaming(Planner::default(), &plan, &settings, |row| {
        assert_eq!(row.t, kept.rows[seen].t);
        seen += 1;
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    assert!(streamed.rows.is_empty());
    assert_eq!(
        (seen, streamed.row_count),
        (kept.rows.len(), kept.rows.len())
    );
    // A sink that stops the run after 10 rows.
    let mut count = 0;
    let stopped = simulate_streaming(Planner::default(), &plan, &settings, |_| {
        count += 1;
        if count == 10 {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(stopped.row_count, 10);
}

/// Random walks at `sampling_time: 0.2` (steps 0.05–0.4 m long, −0.1 to 0.15 m high).
fn coarse_walks(count: usize) -> Vec<dcm_planner::plan::Plan> {
    let mut s = 12345u64;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut plans = Vec::new();
    while plans.len() < count {
        let walk = scenarios::Walk {
            steps: 4 + (u() * 4.0) as usize,
            step_length: 0.05 + 0.35 * u(),
            step_height: -0.1 + 0.25 * u(),
            lateral_step: 0.0,
            single_support: 0.4 + 0.6 * u(),
            double_support: 0.2 + 0.3 * u(),
            sampling_time: 0.2,
            ..scenarios::Walk::default()
        };
        let plan = walk.plan();
        if plan.validate().is_ok() {
            plans.push(plan);
        }
    }
    plans
}

#[test]
fn coarse_euler_plans_are_called_implausible_and_walk_with_the_exact_integrator() {
    use dcm_planner::plan::Integrator;
    let euler_warning = |plan: &dcm_planner::plan::Plan| {
        let t = Planner::default().plan(plan).unwrap();
        t.plausibility()
            .warnings()
            .into_iter()
            .any(|w| w.contains("integrator: exact"))
    };
    assert!(
        !euler_warning(&scenarios::paper_stairs()),
        "the paper's 0.1 s"
    );
    let mut fell_with_euler = 0;
    for (i, mut plan) in coarse_walks(8).into_iter().enumerate() {
        plan.integrator = Integrator::Euler;
        assert!(euler_warning(&plan), "walk {i}");
        let sim = simulate(Planner::default(), &plan, &SimulationSettings::default()).unwrap();
        fell_with_euler += usize::from(sim.fell);
        assert!(sim.first_plan_warnings.iter().any(|w| w.contains("exact")));
        plan.integrator = Integrator::Exact;
        assert!(!euler_warning(&plan), "walk {i}, exact");
        let sim = simulate(Planner::default(), &plan, &SimulationSettings::default()).unwrap();
        assert!(
            !sim.fell,
            "walk {i} with the exact integrator fell at {:?}",
            sim.fell_at
        );
    }
    // The warning is about something real: some of these Euler plans do fall.
    assert!(fell_with_euler > 0);
}

#[test]
fn replanning_between_nodes_and_over_a_window_walks_the_stairs() {
    let plan = scenarios::paper_stairs();
    let nodes = plan.grid().unwrap().intervals;
    for (every, horizon) in [
        (Some(0.02), None),
        (None, Some(2.0)),
        (Some(0.01), Some(2.0)),
    ] {
        let settings = {
            let mut s = SimulationSettings::default();
            s.replan_every = every;
            s.replan_horizon = horizon;
            s
        };
        let sim = simulate(Planner::default(), &plan, &settings).unwrap();
        assert!(
            !sim.fell,
            "{every:?} {horizon:?}: fell at {:?}",
            sim.fell_at
        );
        assert_eq!(sim.replan_failures, 0, "{every:?} {horizon:?}");
        let expected = match every {
            // Every `every` s while two whole intervals are left (before t_{N−1} = 3.9 s).
            Some(e) => ((3.9 - 1e-9) / e).floor() as usize,
            None => nodes - 2,
        };
        assert_eq!(sim.replans, expected, "{every:?} {horizon:?}");
        assert!(
            sim.max_dcm_error < 0.005,
            "{every:?} {horizon:?}: {}",
            sim.max_dcm_error
        );
        // Replans happen at the instants asked for, between nodes too.
        if let Some(e) = every {
            let between = sim
                .rows
                .iter()
                .filter(|r| r.replan && ((r.t / 0.1) - (r.t / 0.1).round()).abs() > 1e-6)
                .count();
            assert!(between > 0);
            for r in sim.rows.iter().filter(|r| r.replan) {
                let j = r.t / e;
                assert!((j - j.round()).abs() < 1e-6, "a replan at {}", r.t);
            }
        }
    }
    // Settings out of range are refused by name.
    for (every, horizon, field) in [
        (Some(0.0), None, "replan_every"),
        (Some(0.0005), None, "replan_every"),
        (None, Some(-1.0), "replan_horizon"),
        (None, Some(f64::NAN), "replan_horizon"),
    ] {
        let settings = {
            let mut s = SimulationSettings::default();
            s.replan_every = every;
            s.replan_horizon = horizon;
            s
        };
        match simulate(Planner::default(), &plan, &settings) {
            Err(PlanError::Invalid(e)) => assert_eq!(e.field, field),
            other => panic!("{field}: {:?}", other.map(|s| s.fell)),
        }
    }
}

#[test]
fn replans_can_be_capped_in_iterations_and_left_unchecked() {
    let plan = scenarios::paper_stairs();
    let nodes = plan.grid().unwrap().intervals;
    // A push needs more than one iteration to replan from: with a cap of 1 those fail.
    let capped = {
        let mut s = pushed(1.0, 0.1);
        s.replan_max_iterations = Some(1);
        s
    };
    let sim = simulate(Planner::default(), &plan, &capped).unwrap();
    assert!(sim.replan_failures > 0 && !sim.fell);
    assert_eq!(sim.replans + sim.replan_failures, nodes - 2);
    assert!(sim.replan_iterations.iter().all(|&i| i <= 1));
    // Unchecked replans (the loop's default) and checked ones take the same plans.
    let checked = {
        let mut s = pushed(1.0, 0.1);
        s.check_replans = true;
        s
    };
    let (a, b) = (
        simulate(Planner::default(), &plan, &pushed(1.0, 0.1)).unwrap(),
        simulate(Planner::default(), &plan, &checked).unwrap(),
    );
    assert_eq!(a.rows, b.rows);
    let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
    r.set_check(false);
    let at = r.trajectory().nodes[5].clone();
    let replan = r
        .replan(Measurement::dcm_at_node(5, Vector3::from(at.dcm)).omega(at.omega))
        .unwrap();
    assert!(
        replan.trajectory.report.max_violation.is_nan(),
        "not checked"
    );
}
