//! The swing feet: continuous to the acceleration, at rest on the ground, through the apex
//! at the given height and fraction, yaw along the shorter angle, never below the lower
//! contact on stairs, every foot of a quadruped its own swings, and no jump when a replan
//! moves a landing with the foot in the air.

use dcm_planner::plan::{Contact, Foot, Plan, Sole, SwingSettings};
use dcm_planner::simulation::{Push, SimulationSettings, simulate};
use dcm_planner::{FootState, Planner, SwingFeet};
use nalgebra::Vector3;

fn bundled(name: &str) -> Plan {
    let path = format!(
        "{}/../examples/plans/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    dcm_planner::plan_file::load(std::path::Path::new(&path), 100_000).unwrap()
}

/// The horizon `[t₀, T]` of `plan`.
fn horizon(plan: &Plan) -> (f64, f64) {
    let g = plan.grid().unwrap();
    (g.start, g.end)
}

/// Every foot at 1 kHz over the horizon.
fn sampled(feet: &SwingFeet, plan: &Plan) -> Vec<Vec<(f64, FootState)>> {
    let (t0, t1) = horizon(plan);
    let n = ((t1 - t0) * 1000.0).round() as usize;
    (0..feet.len())
        .map(|f| {
            (0..=n)
                .map(|j| {
                    let t = t0 + j as f64 / 1000.0;
                    (t, feet.at(f, t))
                })
                .collect()
        })
        .collect()
}

fn positions(s: &FootState) -> [f64; 4] {
    [s.position[0], s.position[1], s.position[2], s.yaw]
}
fn velocities(s: &FootState) -> [f64; 4] {
    [s.velocity[0], s.velocity[1], s.velocity[2], s.yaw_rate]
}
fn accelerations(s: &FootState) -> [f64; 4] {
    [
        s.acceleration[0],
        s.acceleration[1],
        s.acceleration[2],
        s.yaw_acceleration,
    ]
}

/// The largest gap between the central differences of `of` and `rate`, over the samples
/// (1 ms apart), relative to 1 + the rate's size.
fn worst_difference(
    samples: &[(f64, FootState)],
    of: fn(&FootState) -> [f64; 4],
    rate: fn(&FootState) -> [f64; 4],
    around: impl Fn(f64) -> bool,
) -> f64 {
    let mut worst: f64 = 0.0;
    for w in samples.windows(3).filter(|w| around(w[1].0)) {
        let (a, b, c) = (&w[0].1, &w[1].1, &w[2].1);
        let dt = w[2].0 - w[0].0;
        for i in 0..4 {
            let fd = (of(c)[i] - of(a)[i]) / dt;
            worst = worst.max((fd - rate(b)[i]).abs() / (1.0 + rate(b)[i].abs()));
        }
    }
    worst
}

/// Whether `t` is more than 3 ms from every lift-off, apex and touchdown of foot `f`.
fn away_from_breaks(plan: &Plan, f: usize, t: f64) -> bool {
    plan.feet[f].contacts.windows(2).all(|w| {
        let (a, b) = (w[0].deactivation, w[1].activation);
        [a, b, a + plan.swing.apex * (b - a)]
            .iter()
            .all(|x| (t - x).abs() > 3e-3)
    })
}

fn check_continuity(plan: &Plan) {
    let feet = SwingFeet::new(plan);
    for (f, samples) in sampled(&feet, plan).iter().enumerate() {
        let dv = worst_difference(samples, positions, velocities, |_| true);
        let da = worst_difference(samples, velocities, accelerations, |_| true);
        let smooth = worst_difference(samples, velocities, accelerations, |t| {
            away_from_breaks(plan, f, t)
        });
        assert!(
            smooth < 5e-3,
            "foot {f}: inside the pieces, acceleration off by {smooth}"
        );
        // A central difference over 2 ms errs by jerk·dt²/6: under 1e-4 here.
        assert!(dv < 1e-3, "foot {f}: velocity off its differences by {dv}");
        // At lift-off, apex and touchdown the jerk jumps (the swing is C², not C³): there a
        // central difference errs by about jerk·dt/2, dt = 1 ms.
        let jerk = samples
            .windows(2)
            .flat_map(|w| {
                let (a, b) = (accelerations(&w[0].1), accelerations(&w[1].1));
                (0..4).map(move |i| (b[i] - a[i]).abs() / 1e-3)
            })
            .fold(0.0, f64::max);
        assert!(
            da < jerk * 1e-3 + 1e-3,
            "foot {f}: acceleration off its differences by {da} (jerk {jerk})"
        );
    }
}

#[test]
fn velocities_and_accelerations_are_the_differences_of_positions() {
    for name in [
        "flat_walk",
        "paper_stairs",
        "stairs_down",
        "turning_walk",
        "quadruped_trot",
    ] {
        check_continuity(&bundled(name));
    }
}

#[test]
fn on_the_ground_a_foot_is_at_its_contact_at_rest() {
    for name in ["paper_stairs", "turning_walk", "quadruped_trot"] {
        let plan = bundled(name);
        let feet = SwingFeet::new(&plan);
        let mut grounded = 0;
        for (f, samples) in sampled(&feet, &plan).iter().enumerate() {
            for (t, s) in samples {
                let on = plan.feet[f]
                    .contacts
                    .iter()
                    .find(|c| c.activation <= t + 1e-9 && *t <= c.deactivation + 1e-9);
                assert_eq!(s.in_contact, on.is_some(), "{name} foot {f} at {t}");
                let Some(c) = on else { continue };
                grounded += 1;
                assert_eq!(s.position, c.position, "{name} foot {f} at {t}");
                assert!((s.yaw - c.yaw).abs() < 1e-12);
                assert_eq!(velocities(s), [0.0; 4]);
                assert_eq!(accelerations(s), [0.0; 4]);
            }
        }
        assert!(grounded > 1000);
    }
}

/// A walk of two contacts for `left` (from `a` to `b`, swinging 1 s) and one for `right`.
fn one_step(a: ([f64; 3], f64), b: ([f64; 3], f64), swing: SwingSettings) -> Plan {
    let contact = |(position, yaw): ([f64; 3], f64), on: f64, off: f64| Contact {
        position,
        yaw,
        activation: on,
        deactivation: off,
        adjust: None,
    };
    let mut plan = Plan::new(
        0.53,
        0.1,
        Sole::rectangle(0.2, 0.08),
        vec![
            Foot::new("left", vec![contact(a, 0.0, 1.0), contact(b, 2.0, 3.0)]),
            Foot::new("right", vec![contact(([0.0, -0.1, 0.0], 0.0), 0.0, 3.0)]),
        ],
    );
    plan.swing = swing;
    plan
}

#[test]
fn the_apex_is_at_its_height_and_fraction_and_the_highest_point() {
    for (za, zb, height, apex) in [
        (0.0, 0.0, 0.03, 0.5),
        (0.0, 0.1, 0.05, 0.3),
        (0.2, 0.05, 0.1, 0.7),
        (0.0, 0.0, 0.0, 0.5),
    ] {
        let swing = SwingSettings {
            height,
            apex,
            landing_velocity: 0.0,
        };
        let plan = one_step(([0.0, 0.1, za], 0.0), ([0.3, 0.1, zb], 0.0), swing);
        let feet = SwingFeet::new(&plan);
        let top = za.max(zb) + height;
        let at_apex = feet.at(0, 1.0 + apex);
        assert!((at_apex.position[2] - top).abs() < 1e-12, "{at_apex:?}");
        assert!(at_apex.velocity[2].abs() < 1e-12);
        assert!(!at_apex.in_contact);
        let highest = (1..1000)
            .map(|j| feet.at(0, 1.0 + j as f64 / 1000.0).position[2])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (highest - top).abs() < 1e-12,
            "highest {highest}, apex {top}"
        );
    }
}

#[test]
fn the_landing_velocity_is_met_at_touchdown() {
    let swing = SwingSettings {
        height: 0.05,
        apex: 0.5,
        landing_velocity: 0.1,
    };
    let plan = one_step(([0.0, 0.1, 0.0], 0.0), ([0.3, 0.1, 0.0], 0.0), swing);
    let feet = SwingFeet::new(&plan);
    let s = feet.at(0, 2.0 - 1e-7);
    assert!((s.velocity[2] + 0.1).abs() < 1e-6, "{s:?}");
    assert!(s.acceleration[2].abs() < 1e-4, "{s:?}");
}

#[test]
fn the_yaw_turns_the_shorter_way_through_half_a_turn() {
    let plan = one_step(
        ([0.0, 0.1, 0.0], 3.0),
        ([0.3, 0.1, 0.0], -3.0),
        SwingSettings::default(),
    );
    let feet = SwingFeet::new(&plan);
    let mut before = 3.0;
    for j in 1..=1000 {
        let s = feet.at(0, 1.0 + j as f64 / 1000.0);
        assert!(s.yaw >= before - 1e-15, "the yaw turns back at {j}");
        before = s.yaw;
    }
    // 0.283 rad through π, not 6 rad back through 0; on the ground, the written yaw up to a turn.
    let landed = feet.at(0, 2.5).yaw;
    assert!(
        (landed - (-3.0 + std::f64::consts::TAU)).abs() < 1e-12,
        "{landed}"
    );
    assert!((feet.at(0, 1.5).yaw - std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn on_stairs_a_swing_never_dips_below_its_lower_contact() {
    for name in ["paper_stairs", "stairs_down"] {
        let plan = bundled(name);
        let feet = SwingFeet::new(&plan);
        let mut swings = 0;
        for (f, foot) in plan.feet.iter().enumerate() {
            for w in foot.contacts.windows(2) {
                let (a, b) = (&w[0], &w[1]);
                let lower = a.position[2].min(b.position[2]);
                let top = a.position[2].max(b.position[2]) + plan.swing.height;
                let steps = 200;
                for j in 0..=steps {
                    let t =
                        a.deactivation + (b.activation - a.deactivation) * j as f64 / steps as f64;
                    let z = feet.at(f, t).position[2];
                    assert!(z >= lower - 1e-12, "{name}: {z} below {lower} at {t}");
                    assert!(z <= top + 1e-12, "{name}: {z} above the apex {top} at {t}");
                }
                if a.position[2] != b.position[2] {
                    swings += 1;
                }
            }
        }
        assert!(swings >= 2, "{name}: no swing changes height");
    }
}

#[test]
fn every_foot_of_a_quadruped_swings_on_its_own() {
    let plan = bundled("quadruped_trot");
    let feet = SwingFeet::new(&plan);
    assert_eq!(feet.len(), 4);
    for (f, foot) in plan.feet.iter().enumerate() {
        assert_eq!(feet.name(f), Some(foot.name.as_str()));
        for w in foot.contacts.windows(2) {
            let mid = 0.5 * (w[0].deactivation + w[1].activation);
            let s = feet.at(f, mid);
            assert!(!s.in_contact);
            let halfway: Vec<f64> = (0..2)
                .map(|i| 0.5 * (w[0].position[i] + w[1].position[i]))
                .collect();
            assert!((s.position[0] - halfway[0]).abs() < 1e-12, "{s:?}");
            assert!((s.position[1] - halfway[1]).abs() < 1e-12, "{s:?}");
            assert!(s.position[2] > 0.0);
            // The other feet stand or swing by their own contacts.
            for (g, other) in plan.feet.iter().enumerate() {
                let on = other
                    .contacts
                    .iter()
                    .any(|c| c.activation <= mid && mid <= c.deactivation);
                assert_eq!(feet.at(g, mid).in_contact, on);
            }
        }
    }
}

#[test]
fn before_and_after_the_horizon_and_at_no_time() {
    let plan = bundled("flat_walk");
    let feet = SwingFeet::new(&plan);
    let (t0, t1) = horizon(&plan);
    for f in 0..feet.len() {
        assert_eq!(feet.at(f, t0 - 5.0), feet.at(f, t0));
        assert_eq!(feet.at(f, t1 + 5.0), feet.at(f, t1));
        assert!(feet.at(f, t1).in_contact);
        assert!(feet.at(f, f64::NAN).position[0].is_nan());
    }
}

/// A pushed walk with step adjustment: every row's feet continue the row before's (position,
/// velocity and acceleration), across every replan, though landings moved in mid-swing.
#[test]
fn a_landing_moved_in_mid_swing_is_reached_without_a_jump() {
    // The flat 6-step walk at 0.05 s (the push-recovery plan's footsteps), pushed in mid
    // single support as the right foot swings (2.5–3.1 s).
    let plan = dcm_planner::scenarios::Walk {
        steps: 6,
        sampling_time: 0.05,
        ..dcm_planner::scenarios::Walk::default()
    }
    .plan();
    let settings = {
        let mut s = SimulationSettings::default();
        s.pushes = vec![Push {
            t: 2.8,
            velocity: Vector3::new(0.75, 0.0, 0.0),
        }];
        s.replan_horizon = Some(2.0);
        // On a busy machine a replan may take longer than the sampling time.
        s.replan_time_limit = Some(std::time::Duration::from_secs(10));
        s.step_adjustment = true;
        s
    };
    let sim = simulate(Planner::default(), &plan, &settings).unwrap();
    assert!(!sim.fell);
    assert_eq!(sim.replan_failures, 0);
    // The push moved the landing of a swing in progress: the right foot's, at 3.1 s.
    let landing = sim
        .footholds
        .iter()
        .find(|f| f.foot == "right" && (f.activation - 3.1).abs() < 1e-9)
        .unwrap();
    let right = plan.feet.iter().position(|f| f.name == "right").unwrap();
    let written = plan.feet[right]
        .contacts
        .iter()
        .find(|c| (c.activation - 3.1).abs() < 1e-9)
        .unwrap()
        .position;
    let moved = (landing.position[0] - written[0]).hypot(landing.position[1] - written[1]);
    assert!(
        moved > 0.01,
        "the push moved no landing ({moved} m): the test proves nothing"
    );
    assert_eq!(sim.foot_names[right], "right");
    // The row after lift-off at which the landing moved, with its foot in the air.
    let mut in_air_replans = 0;
    let rows = &sim.rows;
    for j in 2..rows.len() - 1 {
        let foot = |k: usize| &rows[k].feet[right];
        let (a, b) = (foot(j - 1), foot(j));
        let dt = rows[j].t - rows[j - 1].t;
        for i in 0..3 {
            let p = a.position[i] + a.velocity[i] * dt + 0.5 * a.acceleration[i] * dt * dt;
            let v = a.velocity[i] + a.acceleration[i] * dt;
            assert!(
                (b.position[i] - p).abs() < 1e-6,
                "t = {}: position jumps",
                rows[j].t
            );
            assert!(
                (b.velocity[i] - v).abs() < 2e-3,
                "t = {}: velocity jumps",
                rows[j].t
            );
            // The acceleration changes at most as fast as the jerk of the rows around it.
            let change = |k: usize| (foot(k).acceleration[i] - foot(k - 1).acceleration[i]).abs();
            let around = change(j - 1).max(change(j + 1));
            assert!(
                change(j) <= 1.5 * around + 1e-3,
                "t = {}: acceleration jumps by {} (around it {around})",
                rows[j].t,
                change(j)
            );
        }
        if rows[j].replan && !b.in_contact && rows[j].t > 2.8 && rows[j].t < 3.1 {
            in_air_replans += 1;
        }
    }
    assert!(
        in_air_replans >= 2,
        "{in_air_replans} replans with the foot in the air"
    );
    // It lands where the plan in force put its contact.
    let s = sim.rows.iter().find(|r| r.t >= 3.1).unwrap().feet[right];
    assert!(s.in_contact);
    assert_eq!(s.position, landing.position);
}

/// The trajectory and the replanner give the same feet as [`SwingFeet`] of the plan.
#[test]
fn a_trajectory_and_its_replanner_carry_the_plans_feet() {
    let plan = bundled("quadruped_trot");
    let trajectory = Planner::default().plan(&plan).unwrap();
    let feet = SwingFeet::new(&plan);
    let replanner = dcm_planner::Replanner::new(Planner::default(), plan.clone()).unwrap();
    assert_eq!(trajectory.foot_count(), 4);
    for f in 0..4 {
        assert_eq!(trajectory.foot_name(f), feet.name(f));
        for j in 0..=280 {
            let t = j as f64 / 100.0;
            assert_eq!(trajectory.foot_at(f, t), feet.at(f, t));
            assert_eq!(replanner.foot_at(f, t), feet.at(f, t));
        }
    }
    assert_eq!(trajectory.foot_name(4), None);
}
