//! The independent check catches what it checks: every group is broken on purpose, and a
//! correct trajectory of feet at three heights passes.

use dcm_planner::plan::{Contact, Foot, Plan, Sole};
use dcm_planner::verify::{Verification, verify};
use dcm_planner::{Planner, Trajectory, scenarios};

fn planned() -> (Plan, Trajectory) {
    let plan = scenarios::paper_stairs();
    let t = Planner::default()
        .plan(&plan)
        .expect("the paper's plan plans");
    (plan, t)
}

/// Moves the VRP and the reported eCMP together, so only the support (and the dynamics) move.
fn shift_input(t: &mut Trajectory, k: usize, d: [f64; 3]) {
    let node = &mut t.nodes[k];
    for (i, d) in d.iter().enumerate() {
        node.vrp[i] += d;
        node.ecmp[i] += d;
    }
}

#[test]
fn every_check_catches_a_trajectory_broken_where_it_looks() {
    let (plan, good) = planned();
    assert!(verify(&plan, &good).max() <= 1e-6);
    let heights = |k: usize| -> Vec<f64> {
        let mut z: Vec<f64> = plan
            .active_contacts(good.nodes[k].t)
            .iter()
            .map(|(_, c)| c.position[2])
            .collect();
        z.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        z
    };
    let single = (0..40)
        .find(|&k| plan.active_contacts(good.nodes[k].t).len() == 1)
        .expect("a single support");
    let across = (0..40)
        .find(|&k| heights(k).len() == 2)
        .expect("a double support across a step");
    let n = good.nodes.len() - 1;

    type Corrupt = Box<dyn Fn(&mut Trajectory)>;
    type Group = fn(&Verification) -> f64;
    let cases: Vec<(&str, Corrupt, Group, f64)> = vec![
        (
            "DCM off its step",
            Box::new(|t| t.nodes[10].dcm[0] += 1e-3),
            |v| v.dynamics,
            9e-4,
        ),
        (
            "ω off its step",
            Box::new(|t| t.nodes[10].omega += 1e-3),
            |v| v.dynamics,
            9e-4,
        ),
        (
            "eCMP beside a single sole",
            Box::new(move |t| shift_input(t, single, [0.0, 0.3, 0.0])),
            |v| v.support,
            0.2,
        ),
        (
            "eCMP above a flat support",
            Box::new(move |t| shift_input(t, single, [0.0, 0.0, 0.01])),
            |v| v.support,
            9e-3,
        ),
        (
            "eCMP beside a support across a step",
            Box::new(move |t| shift_input(t, across, [0.0, 0.5, 0.0])),
            |v| v.support,
            0.3,
        ),
        (
            "eCMP below a support across a step",
            Box::new(move |t| shift_input(t, across, [0.0, 0.0, -0.2])),
            |v| v.support,
            0.1,
        ),
        (
            "start DCM",
            Box::new(|t| t.nodes[0].dcm[1] += 1e-3),
            |v| v.start,
            9e-4,
        ),
        (
            "start ω",
            Box::new(|t| t.nodes[0].omega += 1e-3),
            |v| v.start,
            9e-4,
        ),
        (
            "start ω̇",
            Box::new(|t| t.nodes[0].omega_dot = 1e-2),
            |v| v.start,
            9e-3,
        ),
        (
            "end DCM not on the VRP",
            Box::new(move |t| t.nodes[n].dcm[0] += 1e-3),
            |v| v.end,
            9e-4,
        ),
        (
            "end ω",
            Box::new(move |t| t.nodes[n].omega += 1e-3),
            |v| v.end,
            9e-4,
        ),
        (
            "ω ≤ 0",
            Box::new(|t| t.nodes[5].omega = -0.1),
            |v| v.frequency,
            0.1,
        ),
        (
            "ω² − ω̇ ≤ 0",
            Box::new(|t| {
                let w = t.nodes[5].omega;
                t.nodes[5].omega_dot = w * w + 1.0
            }),
            |v| v.frequency,
            0.9,
        ),
        (
            "reported eCMP",
            Box::new(|t| t.nodes[3].ecmp[0] += 1e-3),
            |v| v.ecmp,
            9e-4,
        ),
    ];
    for (name, corrupt, group, at_least) in cases {
        let mut bad = good.clone();
        corrupt(&mut bad);
        let v = verify(&plan, &bad);
        assert!(group(&v) >= at_least, "{name} not caught: {v}");
    }
    // The reported-eCMP check alone moves when only the reported value is wrong.
    let mut bad = good.clone();
    bad.nodes[3].ecmp[0] += 1e-3;
    let v = verify(&plan, &bad);
    assert!(v.dynamics <= 1e-6 && v.support <= 1e-6, "{v}");
}

fn three_heights() -> Plan {
    let stand = |position: [f64; 3]| Contact {
        position,
        yaw: 0.0,
        activation: 0.0,
        deactivation: 1.5,
        adjust: None,
    };
    Plan::new(
        0.53,
        0.1,
        Sole::rectangle(0.2, 0.08),
        vec![
            Foot::new("left", vec![stand([0.0, 0.1, 0.0])]),
            Foot::new("right", vec![stand([0.0, -0.1, 0.05])]),
            Foot::new("hand", vec![stand([0.25, 0.0, 0.10])]),
        ],
    )
}

#[test]
fn contacts_at_three_heights_plan_and_pass_the_full_hull_check() {
    let mut plan = three_heights();
    // Start with the DCM pushed towards the hand so that the eCMP must leave the middle
    // height: only the full 3-D hull contains where it goes.
    plan.initial_state.dcm = Some([0.12, 0.0, 0.58]);
    let t = Planner::default().plan(&plan).expect("three heights plan");
    let v = verify(&plan, &t);
    assert!(v.max() <= 1e-6, "{v}");
    // A point above the middle sole at the hand's height lies outside the hull of the
    // three soles (the hull's top there is the hand's sole only): caught.
    let mut bad = t.clone();
    let e = bad.nodes[2].ecmp;
    shift_input(&mut bad, 2, [0.0 - e[0], -0.1 - e[1], 0.099 - e[2]]);
    assert!(
        verify(&plan, &bad).support > 0.05,
        "{}",
        verify(&plan, &bad)
    );
    // While the same point at the middle sole's own height is inside.
    let mut fine = t.clone();
    let e = fine.nodes[2].ecmp;
    shift_input(&mut fine, 2, [0.0 - e[0], -0.1 - e[1], 0.05 - e[2]]);
    assert!(
        verify(&plan, &fine).support <= 1e-9,
        "{}",
        verify(&plan, &fine)
    );
}
