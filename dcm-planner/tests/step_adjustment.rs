//! Step adjustment: replans move the contacts not yet on the ground within their
//! boxes, contacts on the ground stay, the simulation lands the feet where the plan in force
//! puts them, and the independent check holds the moved soles and the boxes.

mod common;

use common::footholds::{moved_from, moved_from_written, trot};
use dcm_planner::Measurement;
use dcm_planner::geometry::SupportRegion;
use dcm_planner::plan::{AdjustmentBox, Plan, StepAdjustment};
use dcm_planner::simulation::{Push, SimulationSettings, simulate};
use dcm_planner::verify::{FootholdRules, verify_footholds};
use dcm_planner::{Foothold, Planner, Replanner, scenarios};
use nalgebra::Vector3;

/// The flat 6-step walk at 0.05 s of the README's push table.
fn walk() -> Plan {
    scenarios::Walk {
        steps: 6,
        sampling_time: 0.05,
        ..scenarios::Walk::default()
    }
    .plan()
}

/// Mid single support on the left foot (2.5–3.1 s): the right foot swings, landing at 3.1 s.
const PUSH_TIME: f64 = 2.8;

fn replanner(plan: &Plan, adjust: bool) -> Replanner {
    let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
    r.set_horizon(Some(2.0)).unwrap();
    r.set_step_adjustment(adjust);
    r
}

/// Replans at node `k` from the plan in force's state with `push` added to the CoM velocity.
fn replan_pushed(r: &mut Replanner, k: usize, push: Vector3<f64>) -> dcm_planner::Replan {
    let t = r.plan().grid().unwrap().time(k);
    let s = r.sample(t);
    r.replan(
        Measurement::at_node(
            k,
            Vector3::from(s.com),
            Vector3::from(s.com_velocity) + push,
        )
        .omega(s.omega),
    )
    .unwrap()
}

fn swing_foot(footholds: &[Foothold]) -> &Foothold {
    footholds
        .iter()
        .find(|f| f.foot == "right" && f.activation == 3.1)
        .expect("the right foot lands at 3.1 s")
}

#[test]
fn the_first_plan_is_the_plan_as_written() {
    let plan = walk();
    let r = replanner(&plan, true);
    let written: Vec<[f64; 3]> = plan.contacts().map(|(_, c)| c.position).collect();
    let held: Vec<[f64; 3]> = r.footholds().iter().map(|f| f.position).collect();
    assert_eq!(held, written);
}

#[test]
fn with_every_contact_pinned_a_replan_is_the_one_on_fixed_footsteps() {
    let mut pinned = walk();
    pinned.step_adjustment = Some(StepAdjustment {
        bounds: AdjustmentBox::PINNED,
        ..StepAdjustment::default()
    });
    // Also through a contact's own box overriding a wide plan box.
    let mut own = walk();
    for foot in &mut own.feet {
        for c in &mut foot.contacts {
            c.adjust = Some(AdjustmentBox::PINNED);
        }
    }
    for plan in [pinned, own] {
        let mut fixed = replanner(&plan, false);
        let mut adjusted = replanner(&plan, true);
        let push = Vector3::new(0.3, -0.1, 0.0);
        let k = 56;
        let a = replan_pushed(&mut fixed, k, push);
        let b = replan_pushed(&mut adjusted, k, push);
        for (x, y) in a.trajectory.nodes.iter().zip(&b.trajectory.nodes) {
            for i in 0..3 {
                assert!((x.dcm[i] - y.dcm[i]).abs() < 1e-9);
                assert!((x.ecmp[i] - y.ecmp[i]).abs() < 1e-9);
            }
        }
        assert_eq!(fixed.footholds(), adjusted.footholds());
    }
}

#[test]
fn a_push_moves_the_swing_foot_its_way_within_its_box() {
    let plan = walk();
    let bounds = plan.step_adjustment_or_default().bounds;
    let written = swing_foot(&replanner(&plan, false).footholds()).position;
    // Pushes that make moving worth more than the exact penalty.
    for (push, axis, sign) in [
        (Vector3::new(0.8, 0.0, 0.0), 0, 1.0),
        (Vector3::new(0.0, -0.35, 0.0), 1, -1.0),
    ] {
        let mut r = replanner(&plan, true);
        r.set_check(true);
        let replan = replan_pushed(&mut r, 56, push);
        // The independent check (on) passed: displaced soles, boxes, landed contacts.
        assert!(replan.trajectory.report.max_violation <= 1e-6);
        let landed = swing_foot(&r.footholds()).position;
        let moved = sign * (landed[axis] - written[axis]);
        assert!(
            moved > 0.03,
            "push {push:?}: the swing foot moved {moved} m its way"
        );
        let limit = if axis == 0 { bounds.x[1] } else { -bounds.y[0] };
        assert!(moved <= limit + 1e-9, "beyond the box: {moved}");
        assert_eq!(landed[2], written[2]);
    }
}

#[test]
fn contacts_on_the_ground_never_move_again() {
    let plan = walk();
    let mut r = replanner(&plan, true);
    let grid = plan.grid().unwrap();
    let mut seen: Vec<Option<[f64; 3]>> = vec![None; plan.contact_ids().len()];
    for k in (10..grid.intervals - 2).step_by(3) {
        let push = if k == 55 {
            Vector3::new(0.4, -0.1, 0.0)
        } else {
            Vector3::zeros()
        };
        replan_pushed(&mut r, k, push);
        for (i, f) in r.footholds().iter().enumerate() {
            if f.activation <= grid.time(k) + 1e-9 {
                match seen[i] {
                    Some(p) => assert_eq!(p, f.position, "contact {i} moved after landing"),
                    None => seen[i] = Some(f.position),
                }
            }
        }
    }
    assert!(seen.iter().all(|s| s.is_some()));
}

/// The rules of a replan at `t_start` outside a control loop.
fn at(t_start: f64) -> FootholdRules {
    FootholdRules {
        t_start,
        landing_lock: 0.0,
    }
}

#[test]
fn the_check_of_footholds_catches_every_way_to_break_them() {
    let plan = walk();
    let ids = plan.contact_ids();
    let swing = ids
        .iter()
        .position(|&id| plan.contact(id).activation == 3.1)
        .unwrap();
    let mut d = vec![[0.0; 2]; ids.len()];
    d[swing] = [0.1, -0.05];
    let moved = plan.displaced(&d);
    assert_eq!(verify_footholds(&plan, &plan, &moved, at(2.8)), 0.0);
    // Out of its box (x ≤ 0.15).
    d[swing] = [0.2, 0.0];
    let out = plan.displaced(&d);
    assert!((verify_footholds(&plan, &plan, &out, at(2.8)) - 0.05).abs() < 1e-12);
    // Already on the ground at the replan's start: it may not move at all.
    d[swing] = [0.01, 0.0];
    assert!(verify_footholds(&plan, &plan, &plan.displaced(&d), at(3.2)) > 0.009);
    // Pinned by its own box.
    let mut pinned = plan.clone();
    pinned.feet[ids[swing].foot].contacts[ids[swing].index].adjust = Some(AdjustmentBox::PINNED);
    assert!(verify_footholds(&pinned, &pinned, &pinned.displaced(&d), at(2.8)) > 0.009);
    // Height and yaw stay.
    let mut lifted = moved.clone();
    lifted.feet[ids[swing].foot].contacts[ids[swing].index].position[2] += 0.01;
    assert!(verify_footholds(&plan, &plan, &lifted, at(2.8)) > 0.009);
    let mut turned = moved.clone();
    turned.feet[ids[swing].foot].contacts[ids[swing].index].yaw += 0.1;
    assert!(verify_footholds(&plan, &plan, &turned, at(2.8)) > 0.09);
    // Faster than 1 m/s: 0.12 m in the 0.1 s before it lands.
    d[swing] = [0.12, 0.0];
    let fast = plan.displaced(&d);
    assert!((verify_footholds(&plan, &plan, &fast, at(3.0)) - 0.02).abs() < 1e-9);
    assert_eq!(verify_footholds(&plan, &plan, &fast, at(2.8)), 0.0);
    // Within a control period of its landing it may not move at all.
    d[swing] = [0.001, 0.0];
    let late = plan.displaced(&d);
    let rules = FootholdRules {
        t_start: 3.099,
        landing_lock: 0.002,
    };
    assert!(verify_footholds(&plan, &plan, &late, rules) > 0.0009);
    assert!(verify_footholds(&plan, &plan, &late, at(3.099)) < 1e-12);
    // Towards the left foot it stands beside (3.1–3.4 s, 6 cm apart as written): within
    // 2 cm of it, the sole 2 cm over it.
    d[swing] = [0.0, 0.08];
    let over = plan.displaced(&d);
    assert!((verify_footholds(&plan, &plan, &over, at(2.8)) - 0.04).abs() < 1e-9);
    d[swing] = [0.0, 0.04];
    assert!(verify_footholds(&plan, &plan, &plan.displaced(&d), at(2.8)) < 1e-12);
}

/// `plan` with the activation of contact `i` (of [`Plan::contact_ids`]) moved by `tau`,
/// every later event with it, as step timing moves them.
fn sooner(plan: &Plan, i: usize, tau: f64) -> Plan {
    moved_from(plan, plan.contact(plan.contact_ids()[i]).activation, tau)
}

#[test]
fn the_check_of_footholds_catches_every_way_to_break_step_timing() {
    let mut plan = walk();
    plan.step_adjustment = Some(StepAdjustment {
        timing: [-0.7, 0.1],
        ..StepAdjustment::default()
    });
    let ids = plan.contact_ids();
    let order: Vec<usize> = {
        let mut o: Vec<usize> = (0..ids.len()).collect();
        o.sort_by(|&a, &b| {
            plan.contact(ids[a])
                .activation
                .total_cmp(&plan.contact(ids[b]).activation)
        });
        o
    };
    let swing = order
        .iter()
        .copied()
        .find(|&i| plan.contact(ids[i]).activation == 3.1)
        .unwrap();
    let next = order[order.iter().position(|&i| i == swing).unwrap() + 1];
    let check = |moved: &Plan, t: f64| verify_footholds(&plan, &plan, moved, at(t));
    // Within the rules: the swing foot 0.2 s sooner, then the next 0.2 s more.
    let two = sooner(&sooner(&plan, swing, -0.2), next, -0.2);
    assert!(check(&two, 2.6) < 1e-12, "{}", check(&two, 2.6));
    // Phases: the swing foot landing so soon that its single support lasts 0.03 s less than
    // one sampling time, or 0.05 s before its own lift-off.
    let dt = plan.sampling_time;
    let lift_off = plan.feet[ids[swing].foot].contacts[ids[swing].index - 1].deactivation;
    let single = plan.contact(ids[swing]).activation - lift_off;
    for (by, short) in [(single - dt + 0.03, 0.03), (single + 0.05, dt + 0.05)] {
        let off = check(&sooner(&plan, swing, -by), lift_off - 0.1);
        assert!((off - short).abs() < 1e-9, "{by} s sooner: {off}");
    }
    // Own τ beyond its bounds, with timing [-0.2, 0.1]: the next contact 0.22 s sooner,
    // the swing foot 0.15 s later, or the next contact 0.25 s sooner than the swing foot's
    // 0.2 s puts it (0.45 s in all).
    let mut tight = plan.clone();
    tight.step_adjustment = Some(StepAdjustment {
        timing: [-0.2, 0.1],
        ..StepAdjustment::default()
    });
    let check = |moved: &Plan| verify_footholds(&tight, &tight, moved, at(2.6));
    assert!(check(&two) < 1e-12);
    assert!((check(&sooner(&tight, next, -0.22)) - 0.02).abs() < 1e-9);
    assert!((check(&sooner(&tight, swing, 0.15)) - 0.05).abs() < 1e-9);
    let far = sooner(&sooner(&tight, swing, -0.2), next, -0.25);
    assert!((check(&far) - 0.05).abs() < 1e-9, "{}", check(&far));
    // Contacts landing together (a trot's diagonal pairs, 0.7 s; timing [-0.1, 0.1]):
    // together within the bounds; the pair 0.15 s sooner (the bounds hold the pair's one
    // move, not the sum of two); one of the pair left behind.
    let trot = trot([-0.1, 0.1]);
    let pair: Vec<usize> = (0..trot.contact_ids().len())
        .filter(|&i| trot.contact(trot.contact_ids()[i]).activation == 0.7)
        .collect();
    assert_eq!(pair.len(), 2);
    let both = |tau: f64| moved_from(&trot, 0.7, tau);
    let check_trot = |moved: &Plan| verify_footholds(&trot, &trot, moved, at(0.2));
    assert!(check_trot(&both(-0.08)) < 1e-12);
    assert!((check_trot(&both(-0.15)) - 0.05).abs() < 1e-9);
    let mut one = both(-0.08);
    let id = trot.contact_ids()[pair[1]];
    one.feet[id.foot].contacts[id.index].activation = 0.7;
    assert!(
        (check_trot(&one) - 0.08).abs() < 1e-9,
        "{}",
        check_trot(&one)
    );
    // An event after a moved activation that does not move with it: the swing contact's
    // own lift-off left where it was written, 0.2 s after its shifted place.
    let mut stuck = sooner(&plan, swing, -0.2);
    let c = &mut stuck.feet[ids[swing].foot].contacts[ids[swing].index];
    c.deactivation = plan.contact(ids[swing]).deactivation;
    assert!((check(&stuck) - 0.2).abs() < 1e-9, "{}", check(&stuck));
}

#[test]
fn the_simulation_recovers_by_stepping_and_stands_on_its_landed_feet() {
    let plan = walk();
    let settings = |step_adjustment| {
        let mut s = SimulationSettings::default();
        s.pushes = vec![Push {
            t: PUSH_TIME,
            velocity: Vector3::new(0.75, 0.0, 0.0),
        }];
        s.replan_horizon = Some(2.0);
        s.step_adjustment = step_adjustment;
        s
    };
    let fixed = simulate(Planner::default(), &plan, &settings(false)).unwrap();
    assert!(
        fixed.fell,
        "fixed footsteps recover 0.75 m/s: the test proves nothing"
    );
    let sim = simulate(Planner::default(), &plan, &settings(true)).unwrap();
    assert!(!sim.fell, "fell at {:?}", sim.fell_at);
    // Every foothold in its box, the swing foot well forward.
    let written: Vec<[f64; 3]> = plan.contacts().map(|(_, c)| c.position).collect();
    let mut landed = plan.clone();
    let bounds = plan.step_adjustment_or_default().bounds;
    for ((id, f), w) in plan
        .contact_ids()
        .into_iter()
        .zip(&sim.footholds)
        .zip(&written)
    {
        let c = plan.contact(id);
        let d = c.frame_displacement([f.position[0] - w[0], f.position[1] - w[1]]);
        assert!(bounds.excess(d) <= 1e-9, "{f:?} outside its box");
        landed.feet[id.foot].contacts[id.index].position = f.position;
    }
    assert!(swing_foot(&sim.footholds).position[0] > 0.45 + 0.05);
    // Every row's eCMP in the support of the landed contacts on the ground then.
    let end = plan.grid().unwrap().end;
    for row in &sim.rows {
        let t = row.t.min(end - 1e-6);
        let soles: Vec<Vec<[f64; 3]>> = landed
            .feet
            .iter()
            .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
            .filter(|(_, c)| c.is_active_at(t))
            .map(|(f, c)| c.sole_corners(&landed.support_sole(f).unwrap()))
            .collect();
        let support = SupportRegion::from_soles(&soles).unwrap();
        let outside = support.violation(row.ecmp.into());
        assert!(outside <= 1e-9, "t = {}: eCMP {outside} m outside", row.t);
    }
}

#[test]
fn between_nodes_and_on_stairs_the_moved_soles_pass_the_independent_check() {
    // On the paper's stairs double supports join soles at two heights (3-D hulls) and the
    // treads leave ±2 cm along x; a replan between nodes after a sideways push.
    let mut stairs = scenarios::paper_stairs();
    stairs.step_adjustment = Some(StepAdjustment {
        bounds: AdjustmentBox {
            x: [-0.02, 0.02],
            y: [-0.08, 0.08],
        },
        ..StepAdjustment::default()
    });
    for (plan, t, push) in [
        (stairs, 1.03, Vector3::new(0.05, -0.15, 0.0)),
        (walk(), 2.83, Vector3::new(0.4, 0.0, 0.0)),
    ] {
        let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
        r.set_step_adjustment(true);
        r.set_check(true);
        let s = r.sample(t);
        let replan = r
            .replan(Measurement::at(
                t,
                Vector3::from(s.com),
                Vector3::from(s.com_velocity) + push,
            ))
            .unwrap();
        assert!(replan.trajectory.report.max_violation <= 1e-6);
        let moved = r
            .footholds()
            .iter()
            .zip(plan.contacts())
            .filter(|(f, (_, c))| f.position != c.position)
            .count();
        assert!(moved >= 1, "nothing moved: the check was not put to work");
        // The trajectory's reference is the plan's with only the contacts that had landed
        // by the replan moved (none here): moving the knots with the feet would reward moving.
        let reference = dcm_planner::reference::DcmReference::for_plan(&plan).unwrap();
        for node in &replan.trajectory.nodes {
            let expected = reference.position(node.t);
            for (mine, theirs) in node.dcm_ref.iter().zip(expected) {
                assert!((mine - theirs).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn turned_off_after_a_move_the_feet_stay_where_the_plan_in_force_put_them() {
    let plan = walk();
    let mut r = replanner(&plan, true);
    r.set_check(true);
    replan_pushed(&mut r, 56, Vector3::new(0.8, 0.0, 0.0));
    let moved = r.footholds();
    assert!(swing_foot(&moved).position[0] > 0.48);
    r.set_step_adjustment(false);
    // The next replans stand on the moved contacts: their eCMPs in the moved supports, also
    // when a push back (in single support on the moved foot, 3.4–4.0 s) asks for its heel.
    let landed = r.landed_plan();
    for (k, push) in [(57, 0.0), (62, 0.0), (66, 0.0), (70, -0.3)] {
        let t = plan.grid().unwrap().time(k);
        let s = r.sample(t);
        let replan = replan_pushed(&mut r, k, Vector3::new(push, 0.0, 0.0));
        let s = dcm_planner::TrajectoryNode {
            com_velocity: [
                s.com_velocity[0] + push,
                s.com_velocity[1],
                s.com_velocity[2],
            ],
            ..s
        };
        let dcm = Vector3::from(s.com) + Vector3::from(s.com_velocity) / s.omega;
        let check =
            dcm_planner::verify::verify_replan(&landed, &replan.trajectory, dcm.into(), s.omega);
        assert!(check.support <= 1e-6, "node {k}: {check}");
        assert_eq!(r.footholds(), moved);
    }
}

/// The bundled push-recovery plan (6 steps at 0.05 s, weight 10, a contact's own box).
fn push_recovery() -> Plan {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/plans/push_recovery.yaml"
    );
    dcm_planner::plan_file::load(std::path::Path::new(path), 20_001).unwrap()
}

/// A 6-step flat walk at 0.1 s with a wide box and a low weight: the quadratic price alone
/// moved its feet together until the soles overlapped.
fn wide_box_walk() -> Plan {
    let mut plan = scenarios::Walk {
        steps: 6,
        ..scenarios::Walk::default()
    }
    .plan();
    plan.step_adjustment = Some(StepAdjustment {
        bounds: AdjustmentBox {
            x: [-0.2, 0.2],
            y: [-0.1, 0.1],
        },
        weight: 1.0,
        ..StepAdjustment::default()
    });
    plan
}

#[test]
fn undisturbed_a_replan_moves_nothing_and_reproduces_the_plan() {
    for (name, plan) in [
        ("push_recovery", push_recovery()),
        ("wide box", wide_box_walk()),
    ] {
        let grid = plan.grid().unwrap();
        let first = replanner(&plan, false).trajectory().clone();
        // Single and double supports, at nodes and between them.
        for t in [
            grid.time(grid.intervals / 4),
            grid.time(grid.intervals / 3) + 0.3 * grid.step,
            grid.time(grid.intervals / 2),
            grid.time(2 * grid.intervals / 3) + 0.5 * grid.step,
        ] {
            let from_the_plan = |adjust: bool| {
                let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
                r.set_step_adjustment(adjust);
                r.set_check(true);
                let s = r.sample(t);
                let replan = r
                    .replan(Measurement::at(t, s.com.into(), s.com_velocity.into()))
                    .unwrap();
                (replan, r.footholds())
            };
            let (replan, footholds) = from_the_plan(true);
            let moved = moved_from_written(&plan, &footholds);
            assert!(moved <= 1e-6, "{name} at {t} s: a foot moved {moved:e} m");
            // The remainder as a replan on fixed footsteps has it, and both near the plan.
            let (fixed, _) = from_the_plan(false);
            let mut worst: f64 = 0.0;
            let mut off_plan: f64 = 0.0;
            for (node, same) in replan.trajectory.nodes.iter().zip(&fixed.trajectory.nodes) {
                let planned = first.sample(node.t);
                off_plan = off_plan.max((node.dcm[0] - planned.dcm[0]).abs());
                for i in 0..3 {
                    worst = worst
                        .max((node.dcm[i] - same.dcm[i]).abs())
                        .max((node.vrp[i] - same.vrp[i]).abs());
                }
                worst = worst.max((node.omega - same.omega).abs());
            }
            assert!(
                worst <= 1e-6,
                "{name} at {t} s: {worst:e} off the fixed replan"
            );
            assert!(
                off_plan <= 1e-4,
                "{name} at {t} s: {off_plan:e} off the plan"
            );
        }
    }
}

#[test]
fn an_unpushed_walk_with_step_adjustment_lands_every_foot_where_it_was_written() {
    for (name, plan) in [
        ("push_recovery", push_recovery()),
        ("wide box", wide_box_walk()),
    ] {
        for horizon in [None, Some(2.0)] {
            let settings = {
                let mut s = SimulationSettings::default();
                s.replan_horizon = horizon;
                s.step_adjustment = true;
                s
            };
            let sim = simulate(Planner::default(), &plan, &settings).unwrap();
            assert!(!sim.fell, "{name}: fell at {:?}", sim.fell_at);
            assert_eq!(sim.replan_failures, 0, "{name}");
            let moved = moved_from_written(&plan, &sim.footholds);
            assert!(
                moved <= 1e-3,
                "{name}, window {horizon:?}: a foot landed {moved} m off"
            );
        }
    }
}

#[test]
fn a_foot_moved_further_than_it_can_still_reach_is_replanned_from_where_it_is() {
    // Pushed forward, the swing foot lands ahead of where it was written by more than it
    // can travel in the last 0.05 s before touchdown: that replan's box for it excludes
    // the written place (once an invalid problem: a split part with a negative upper bound).
    let plan = walk();
    let mut r = replanner(&plan, true);
    r.set_check(true);
    replan_pushed(&mut r, 56, Vector3::new(0.8, 0.0, 0.0));
    let written = swing_foot(&replanner(&plan, false).footholds()).position;
    let moved = swing_foot(&r.footholds()).position[0] - written[0];
    let reach = plan.step_adjustment_or_default().max_speed * 0.05;
    assert!(moved > reach + 0.01, "moved only {moved} m");
    for k in [60, 61] {
        let replan = replan_pushed(&mut r, k, Vector3::zeros());
        assert!(replan.trajectory.report.max_violation <= 1e-6);
        let now = swing_foot(&r.footholds()).position[0] - written[0];
        assert!(
            (now - moved).abs() <= 1e-6,
            "node {k}: moved {moved}, now {now}"
        );
    }
}
