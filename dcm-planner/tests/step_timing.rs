//! Step timing: replans with step adjustment move the activations of the contacts not yet
//! on the ground within `step_adjustment.timing`, the phases after them with them;
//! undisturbed nothing moves, a push makes the swing foot land sooner, and the independent
//! check holds the shifted times.

mod common;

use common::footholds::{moved_from_written, trot};
use dcm_planner::plan::{Plan, StepAdjustment};
use dcm_planner::verify::verify_replan;
use dcm_planner::{Foothold, Measurement, Planner, Replanner, scenarios};
use nalgebra::Vector3;

/// The flat 6-step walk at 0.1 s with timing `[-0.2, 0.1]`.
fn walk() -> Plan {
    let mut plan = scenarios::Walk {
        steps: 6,
        sampling_time: 0.1,
        ..scenarios::Walk::default()
    }
    .plan();
    plan.step_adjustment = Some(StepAdjustment {
        timing: [-0.2, 0.1],
        ..StepAdjustment::default()
    });
    plan
}

fn replanner(plan: &Plan) -> Replanner {
    let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
    r.set_step_adjustment(true);
    r.set_check(true);
    r
}

/// How far the footholds' times are from the plan's, s.
fn retimed(plan: &Plan, footholds: &[Foothold]) -> f64 {
    footholds
        .iter()
        .zip(plan.contacts())
        .map(|(f, (_, c))| {
            (f.activation - c.activation)
                .abs()
                .max((f.deactivation - c.deactivation).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn undisturbed_a_replan_moves_no_time_and_no_foot() {
    let plan = walk();
    let grid = plan.grid().unwrap();
    let first = replanner(&plan).trajectory().clone();
    for t in [
        grid.time(grid.intervals / 4),
        grid.time(grid.intervals / 3) + 0.3 * grid.step,
        grid.time(grid.intervals / 2),
        grid.time(2 * grid.intervals / 3) + 0.5 * grid.step,
    ] {
        let mut r = replanner(&plan);
        let s = r.sample(t);
        let replan = r
            .replan(Measurement::at(t, s.com.into(), s.com_velocity.into()))
            .unwrap();
        let footholds = r.footholds();
        let dt = retimed(&plan, &footholds);
        assert!(dt <= 1e-6, "at {t} s: an activation moved {dt:e} s");
        let d = moved_from_written(&plan, &footholds);
        assert!(d <= 1e-6, "at {t} s: a foot moved {d:e} m");
        // The nodes are the plan's.
        for node in &replan.trajectory.nodes[1..] {
            let k = ((node.t - grid.start) / grid.step).round();
            assert!((node.t - (grid.start + k * grid.step)).abs() <= 1e-6);
            let planned = first.sample(node.t);
            assert!((node.dcm[0] - planned.dcm[0]).abs() <= 1e-4);
        }
    }
}

/// Mid single support on the left foot (2.5–3.1 s): the right foot lands at 3.1 s.
const PUSH_NODE: usize = 28;

fn pushed(r: &mut Replanner, push: Vector3<f64>) -> dcm_planner::Replan {
    let t = r.plan().grid().unwrap().time(PUSH_NODE);
    let s = r.sample(t);
    r.replan(
        Measurement::at_node(
            PUSH_NODE,
            Vector3::from(s.com),
            Vector3::from(s.com_velocity) + push,
        )
        .omega(s.omega),
    )
    .unwrap()
}

#[test]
fn a_forward_push_lands_the_swing_foot_sooner_and_the_check_holds_the_new_times() {
    let plan = walk();
    let mut r = replanner(&plan);
    let replan = pushed(&mut r, Vector3::new(0.6, 0.0, 0.0));
    assert!(replan.trajectory.report.max_violation <= 1e-6);
    let footholds = r.footholds();
    let swing = footholds
        .iter()
        .zip(plan.contacts())
        .find(|(_, (foot, c))| *foot == "right" && c.activation == 3.1)
        .map(|(f, _)| f)
        .unwrap();
    let sooner = 3.1 - swing.activation;
    assert!(
        sooner > 0.02 && sooner <= 0.2 + 1e-9,
        "the swing foot lands {sooner} s sooner"
    );
    // Contacts on the ground at the push keep their times.
    for (f, (_, c)) in footholds.iter().zip(plan.contacts()) {
        if c.activation <= 2.8 {
            assert_eq!(f.activation, c.activation);
        }
        // The order of events is kept: every contact lasts at least one sampling time.
        assert!(f.deactivation - f.activation >= 0.1 - 1e-9);
    }
    // The trajectory's nodes follow: one lands at the new touchdown.
    let nodes = &replan.trajectory.nodes;
    assert!(
        nodes.iter().any(|n| (n.t - swing.activation).abs() <= 1e-9),
        "a node at the new touchdown {}",
        swing.activation
    );
    assert!(nodes.windows(2).all(|w| w[1].t > w[0].t));
    // The swing foot is on the ground from its new touchdown on.
    let right = r
        .landed_plan()
        .feet
        .iter()
        .position(|f| f.name == "right")
        .unwrap();
    let on = r.foot_at(right, swing.activation + 0.01);
    assert!(on.in_contact);

    // The independent check recomputes each interval's step from its nodes' times and the
    // supports from the shifted contacts: it holds the replan, and catches a node moved in
    // time or the contacts at their old times.
    let landed = r.landed_plan();
    let (dcm, omega) = (
        replan.trajectory.nodes[0].dcm,
        replan.trajectory.nodes[0].omega,
    );
    let ok = verify_replan(&landed, &replan.trajectory, dcm, omega);
    assert!(ok.max() <= 1e-6, "{ok}");
    let mut late = replan.trajectory.clone();
    let k = late.nodes.len() / 2;
    late.nodes[k].t += 0.01;
    let v = verify_replan(&landed, &late, dcm, omega);
    assert!(v.dynamics > 1e-4, "{v}");
    let old_times = plan.displaced(
        &footholds
            .iter()
            .zip(plan.contacts())
            .map(|(f, (_, c))| {
                let w = [f.position[0] - c.position[0], f.position[1] - c.position[1]];
                c.frame_displacement(w)
            })
            .collect::<Vec<_>>(),
    );
    let v = verify_replan(&old_times, &replan.trajectory, dcm, omega);
    assert!(v.support > 1e-3, "{v}");
}

fn simulated(plan: &Plan, push: Vector3<f64>) -> dcm_planner::simulation::Simulation {
    use dcm_planner::simulation::{Push, SimulationSettings, simulate};
    let mut settings = SimulationSettings::default();
    settings.pushes = vec![Push {
        t: 2.8,
        velocity: push,
    }];
    settings.replan_horizon = Some(2.0);
    settings.step_adjustment = true;
    simulate(Planner::default(), plan, &settings).unwrap()
}

#[test]
fn an_unpushed_simulated_walk_keeps_every_time_and_foot() {
    let plan = walk();
    let sim = simulated(&plan, Vector3::zeros());
    assert!(!sim.fell);
    assert_eq!(sim.replan_failures, 0);
    let dt = retimed(&plan, &sim.footholds);
    assert!(dt <= 1e-6, "a time moved {dt:e} s");
    let d = moved_from_written(&plan, &sim.footholds);
    assert!(d <= 1e-3, "a foot moved {d:e} m");
}

#[test]
fn stepping_sooner_recovers_a_forward_push_that_placement_alone_does_not() {
    // Measured largest recovered at mid single support: 0.79 m/s placed, 1.15 m/s timed.
    let push = Vector3::new(0.95, 0.0, 0.0);
    let mut placed = walk();
    if let Some(s) = &mut placed.step_adjustment {
        s.timing = [0.0, 0.0];
    }
    let sim = simulated(&placed, push);
    assert!(sim.fell, "placement alone recovered");
    let plan = walk();
    let sim = simulated(&plan, push);
    assert!(!sim.fell, "fell at {:?}", sim.fell_at);
    // The swing foot landed sooner, moved forward within what its speed allows.
    let (f, c) = sim
        .footholds
        .iter()
        .zip(plan.contacts())
        .find(|(_, (foot, c))| *foot == "right" && c.activation == 3.1)
        .map(|(f, (_, c))| (f, c))
        .unwrap();
    let sooner = c.activation - f.activation;
    assert!(sooner > 0.1 && sooner <= 0.2 + 1e-9, "{sooner} s sooner");
    let forward = f.position[0] - c.position[0];
    let reach = (f.activation - 2.8) + 1e-9;
    assert!(forward > 0.03 && forward <= reach, "{forward} m forward");
    // The support the simulation stood on followed the new times: the right foot is on the
    // ground from its new touchdown.
    let row = sim
        .rows
        .iter()
        .find(|r| r.t > f.activation + 0.005)
        .unwrap();
    assert!(
        row.contacts.iter().any(|c| c == "right"),
        "{:?}",
        row.contacts
    );
    // The foot in the air continued from where it was to the new touchdown: between two
    // control instants (1 ms) it moves as its velocity says, never jumping (the replan
    // hastens it: up to 4 mm a period), at rest on the ground from then on.
    let right = plan.feet.iter().position(|f| f.name == "right").unwrap();
    let jump = sim
        .rows
        .windows(2)
        .map(|w| {
            let (a, b) = (&w[0].feet[right], &w[1].feet[right]);
            let dt = w[1].t - w[0].t;
            (0..3)
                .map(|i| {
                    (b.position[i] - a.position[i] - 0.5 * (a.velocity[i] + b.velocity[i]) * dt)
                        .abs()
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(
        jump <= 1e-5,
        "the right foot jumped {jump} m in a control period"
    );
    let landed = sim
        .rows
        .iter()
        .find(|r| r.t >= f.activation + 1e-6)
        .unwrap();
    let foot = landed.feet[right];
    assert!(foot.in_contact);
    for i in 0..2 {
        assert!((foot.position[i] - f.position[i]).abs() <= 1e-9);
    }
}

/// iCub's two steps (the robot's pushed walk, python/bench/icub_two_steps.yaml) with timing.
fn two_steps() -> Plan {
    let text = format!(
        "{}step_adjustment: {{timing: [-0.2, 0.1]}}\n",
        include_str!("../../python/bench/icub_two_steps.yaml")
    );
    dcm_planner::plan_file::parse(&text, "icub_two_steps.yaml", 20_001).unwrap()
}

/// A plan may ask for step timing alone: the box, weights and rules it leaves out are the
/// defaults; a bad `timing` is still located.
#[test]
fn a_plan_may_ask_for_step_timing_alone() {
    let s = two_steps().step_adjustment.unwrap();
    let d = StepAdjustment::default();
    assert_eq!(s.timing, [-0.2, 0.1]);
    assert_eq!(
        (
            s.bounds,
            s.weight,
            s.clearance,
            s.max_speed,
            s.timing_weight
        ),
        (
            d.bounds,
            d.weight,
            d.clearance,
            d.max_speed,
            d.timing_weight
        )
    );
    let text = format!(
        "{}step_adjustment: {{timing: [0.1, 0.2]}}\n",
        include_str!("../../python/bench/icub_two_steps.yaml")
    );
    let line = text.lines().count();
    // The value's own column, not its parent's (`step_adjustment`, column 1 or 18).
    let column = "step_adjustment: {timing: ".len() + 1;
    let err = dcm_planner::plan_file::parse(&text, "two.yaml", 20_001)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!("two.yaml:{line}:{column}:"))
            && err.contains("step_adjustment.timing"),
        "{err}"
    );
}

/// After a replan that lands a foot sooner, replans from the plan in force's own state
/// succeed between nodes as at them (the plan in force's nodes are at the moved times).
#[test]
fn after_a_timing_replan_replans_between_nodes_from_the_plan_succeed() {
    let plan = two_steps();
    for offset in [0.0, 0.3, 0.5] {
        let mut r = replanner(&plan);
        r.set_horizon(Some(1.5)).unwrap();
        let s = r.sample(1.35);
        let push = Vector3::new(0.35, 0.0, 0.0);
        r.replan(Measurement::at(
            1.35,
            s.com.into(),
            Vector3::from(s.com_velocity) + push,
        ))
        .unwrap();
        assert!(
            retimed(&plan, &r.footholds()) > 0.05,
            "the push moved a time"
        );
        for k in 14..30 {
            let t = (k as f64 + offset) * 0.1;
            let s = r.sample(t);
            let replan = r.replan(Measurement::at(t, s.com.into(), s.com_velocity.into()));
            assert!(replan.is_ok(), "at {t:.2} s: {:?}", replan.err());
        }
    }
}

/// Times may move in a replan whose measured DCM is more than 1 cm from the plan in force's
/// (a disturbance), not within it (tracking errors): from 1 to 2 cm off such a replan also
/// starts warm, and then, the exact penalty holding, keeps every time.
#[test]
fn times_may_move_past_a_centimetre_off_the_plan_and_warm_replans_carry_them() {
    let plan = walk();
    for (off, may_move) in [(0.005, false), (0.015, true)] {
        let mut r = replanner(&plan);
        r.set_horizon(Some(2.0)).unwrap();
        for (k, off) in [(27, 0.0), (28, off)] {
            let s = r.sample(k as f64 * 0.1);
            let dcm = Vector3::from(s.dcm) + Vector3::new(off, 0.0, 0.0);
            r.replan(Measurement::dcm_at_node(k, dcm).omega(s.omega))
                .unwrap();
        }
        assert!(r.last().unwrap().warm, "{off} m off: warm");
        let timed = r
            .nlp_in_force()
            .0
            .constraint_names()
            .contains(&"step timing");
        assert_eq!(timed, may_move, "{off} m off");
        assert_eq!(retimed(&plan, &r.footholds()), 0.0, "{off} m off");
    }
}

/// Two pushes on one swing: the first lands it 0.2 s sooner, all `earlier` allows; the
/// second, backwards, lands it later by more than `later` in one replan (0.3 s are left to
/// it: `later` plus the 0.2 s it moved sooner) and no later than `later` in all. The
/// independent check, holding the times against the plan as written, passes both; against
/// the plan in force it would refuse the second.
#[test]
fn a_landing_moved_twice_stays_within_its_bounds_in_all() {
    let plan = walk();
    let swing = |r: &Replanner| {
        r.footholds()
            .into_iter()
            .zip(plan.contacts())
            .find(|(_, (_, c))| c.activation == 3.1)
            .unwrap()
            .0
    };
    let mut r = replanner(&plan);
    r.set_horizon(Some(2.0)).unwrap();
    let mut moved = Vec::new();
    for (k, push) in [(26, 0.4), (27, -0.8)] {
        let s = r.sample(k as f64 * 0.1);
        let velocity = Vector3::from(s.com_velocity) + Vector3::new(push, 0.0, 0.0);
        let replan = r
            .replan(Measurement::at_node(k, s.com.into(), velocity).omega(s.omega))
            .unwrap();
        assert!(replan.trajectory.report.max_violation <= 1e-6);
        moved.push(swing(&r).activation - 3.1);
    }
    assert!((moved[0] + 0.2).abs() < 1e-9, "{moved:?}");
    assert!(moved[1] - moved[0] > 0.1 + 0.01, "{moved:?}");
    assert!(moved[1] <= 0.1 + 1e-9, "{moved:?}");
}

/// A push that moving a time is not worth (0.25 m/s forward at 2.6 s, 6 cm of DCM: past the
/// 1 cm that lets times move) leaves every time as written, bit for bit, and the plan in
/// force's nodes on the grid: the few nanoseconds the solver leaves of a `τ` held at zero by
/// its exact penalty (2.4e-9 s measured) move nothing.
#[test]
fn a_push_not_worth_a_time_leaves_every_time_bit_for_bit() {
    let plan = walk();
    let mut r = replanner(&plan);
    r.set_horizon(Some(2.0)).unwrap();
    let s = r.sample(2.6);
    let velocity = Vector3::from(s.com_velocity) + Vector3::new(0.25, 0.0, 0.0);
    let replan = r
        .replan(Measurement::at_node(26, s.com.into(), velocity).omega(s.omega))
        .unwrap();
    assert!(
        r.nlp_in_force()
            .0
            .constraint_names()
            .contains(&"step timing")
    );
    assert_eq!(retimed(&plan, &r.footholds()), 0.0);
    let grid = plan.grid().unwrap();
    for (j, n) in replan.trajectory.nodes.iter().enumerate() {
        assert_eq!(n.t, grid.time(26 + j), "node {j}");
    }
}

/// A quadruped trot, its diagonal pairs landing together, with bounds tighter than its phases
/// ([-0.05, 0.05]): pushed, the landing pair moves sooner by one bound at most (one `τ` for
/// the pair; one each would add up to twice it), and the independent check passes.
#[test]
fn feet_landing_together_move_together_within_one_bound() {
    let plan = trot([-0.05, 0.05]);
    let mut r = replanner(&plan);
    let s = r.sample(0.5);
    let velocity = Vector3::from(s.com_velocity) + Vector3::new(0.6, 0.0, 0.0);
    let replan = r
        .replan(Measurement::at_node(5, s.com.into(), velocity).omega(s.omega))
        .unwrap();
    assert!(replan.trajectory.report.max_violation <= 1e-6);
    let landed = r.footholds();
    let shift_at = |t: f64| -> Vec<f64> {
        landed
            .iter()
            .zip(plan.contacts())
            .filter(|(_, (_, c))| c.activation == t)
            .map(|(f, (_, c))| f.activation - c.activation)
            .collect()
    };
    let (first, second) = (shift_at(0.7), shift_at(1.2));
    assert_eq!((first.len(), second.len()), (2, 2));
    assert!(
        (first[0] + 0.05).abs() < 1e-9,
        "the pair at its bound: {first:?}"
    );
    assert!(second[0] - first[0] >= -0.05 - 1e-9, "{first:?} {second:?}");
}
