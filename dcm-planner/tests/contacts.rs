//! Contacts as they are: interval-true support, any feet with their own soles,
//! a support margin.

use dcm_planner::geometry::SupportRegion;
use dcm_planner::plan::{Contact, Foot, Plan, Sole};
use dcm_planner::verify::verify;
use dcm_planner::{Planner, scenarios};

fn contact(x: f64, y: f64, activation: f64, deactivation: f64) -> Contact {
    Contact {
        position: [x, y, 0.0],
        yaw: 0.0,
        activation,
        deactivation,
        adjust: None,
    }
}

#[test]
fn an_off_grid_plan_plans_under_the_interval_rule() {
    // Right lands at 1.22, left lifts at 1.47: only [1.3, 1.4] is a double support, and
    // [1.2, 1.3] stands on the left foot alone although the right one lands inside it.
    let plan = Plan::new(
        0.53,
        0.1,
        Sole::rectangle(0.2, 0.08),
        vec![
            Foot::new("left", vec![contact(0.0, 0.07, 0.0, 1.47)]),
            Foot::new(
                "right",
                vec![
                    contact(0.0, -0.07, 0.0, 0.6),
                    contact(0.2, -0.07, 1.22, 2.5),
                ],
            ),
        ],
    );
    let t = Planner::default().plan(&plan).expect("plans");
    assert!(verify(&plan, &t).max() <= 1e-6);
    let at = |time: f64| {
        t.nodes
            .iter()
            .find(|n| (n.t - time).abs() < 1e-9)
            .unwrap()
            .contacts
            .join("+")
    };
    assert_eq!(at(1.2), "left");
    assert_eq!(at(1.3), "left+right");
    assert_eq!(at(1.4), "right");
    // The eCMP of [1.2, 1.3] is on the left sole, where the robot stands all interval long.
    let n = t.nodes.iter().find(|n| (n.t - 1.2).abs() < 1e-9).unwrap();
    assert!(
        n.ecmp[1] >= 0.03 - 1e-7 && n.ecmp[1] <= 0.11 + 1e-7,
        "{:?}",
        n.ecmp
    );
}

#[test]
fn bundled_on_grid_plans_see_the_same_contacts_as_before() {
    // Interval k's contacts under the interval rule are the contacts active at t_k (the old
    // rule) for every bundled plan: their NLPs, and so their trajectories, are unchanged.
    for (name, plan) in scenarios::all_feasible() {
        let grid = plan.grid().unwrap();
        for k in 0..grid.intervals {
            let now: Vec<&str> = plan
                .interval_contacts(&grid, k)
                .iter()
                .map(|(f, _)| f.name.as_str())
                .collect();
            let before: Vec<&str> = plan
                .active_contacts(grid.time(k))
                .iter()
                .map(|(n, _)| *n)
                .collect();
            assert_eq!(now, before, "{name}, interval {k}");
        }
    }
}

/// A quadruped trot: diagonal pairs alternate, with all four feet down between swings; each
/// foot has its own (asymmetric) sole.
fn quadruped(margin: f64) -> Plan {
    let sole = |dy: f64| Sole {
        corners: vec![
            [0.04, 0.03 + dy],
            [-0.04, 0.03 + dy],
            [-0.04, -0.03 + dy],
            [0.04, -0.03 + dy],
        ],
    };
    let foot = |name: &str, x: f64, y: f64, first_swing: bool, dy: f64| {
        // Swings of 0.3 s, four-foot support of 0.2 s between them; steps of 0.1 m.
        let mut contacts = Vec::new();
        let (mut t, mut px) = (0.0, x);
        let mut swing = first_swing;
        for phase in 0..4 {
            let lift = 0.4 + phase as f64 * 0.5;
            if swing {
                contacts.push(contact(px, y, t, lift));
                px += 0.1;
                t = lift + 0.3;
            }
            swing = !swing;
        }
        contacts.push(contact(px, y, t, 2.8));
        let mut f = Foot::new(name, contacts);
        f.sole = Some(sole(dy));
        f
    };
    let mut plan = Plan::new(
        0.45,
        0.1,
        Sole::rectangle(0.05, 0.05),
        vec![
            foot("front_left", 0.25, 0.15, true, 0.01),
            foot("front_right", 0.25, -0.15, false, -0.01),
            foot("hind_left", -0.25, 0.15, false, 0.01),
            foot("hind_right", -0.25, -0.15, true, -0.01),
        ],
    );
    plan.support_margin = margin;
    plan
}

/// How far `p` lies inside the convex hull of `points` (negative outside).
fn depth_inside(points: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let hull = dcm_planner::geometry::convex_hull_2d(points);
    (0..hull.len())
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / ex.hypot(ey)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn four_feet_with_their_own_soles_keep_the_margin() {
    let margin = 0.01;
    let mut plan = quadruped(margin);
    // A reference off to the side pulls the DCM, and so the eCMP, to the support's edge.
    plan.dcm_reference = Some(vec![dcm_planner::plan::ReferenceSample {
        t: 0.0,
        dcm: [0.2, 0.4, 0.45],
    }]);
    plan.validate().expect("a valid trot");
    let t = Planner::default().plan(&plan).expect("plans");
    assert!(verify(&plan, &t).max() <= 1e-6, "{}", verify(&plan, &t));
    assert!(
        t.nodes.iter().any(|n| n.contacts.len() == 2)
            && t.nodes.iter().any(|n| n.contacts.len() == 4)
    );
    let grid = plan.grid().unwrap();
    let mut tightest = f64::INFINITY;
    for k in 0..grid.intervals {
        // The soles as given, unshrunk: the eCMP keeps the margin from their hull's edges.
        let corners: Vec<[f64; 2]> = plan
            .interval_contacts(&grid, k)
            .iter()
            .flat_map(|(f, c)| c.sole_corners(f.sole.as_ref().unwrap()))
            .map(|p| [p[0], p[1]])
            .collect();
        let e = t.nodes[k].ecmp;
        let depth = depth_inside(&corners, [e[0], e[1]]);
        assert!(depth >= margin - 1e-7, "interval {k}: {depth}");
        // And it goes up to the edge of the shrunk soles' hull: the margin is what binds.
        let shrunk: Vec<[f64; 2]> = plan
            .interval_soles(&grid, k)
            .iter()
            .flatten()
            .map(|p| [p[0], p[1]])
            .collect();
        tightest = tightest.min(depth_inside(&shrunk, [e[0], e[1]]));
    }
    assert!(
        tightest.abs() < 1e-6,
        "the margin binds somewhere: {tightest}"
    );
    // The same plan without the margin uses the soles up to their edges.
    let mut loose = quadruped(0.0);
    loose.dcm_reference = plan.dcm_reference.clone();
    let loose = Planner::default().plan(&loose).unwrap();
    assert!(loose.report.objective < t.report.objective);
}

#[test]
fn a_sole_too_small_for_the_margin_is_refused() {
    let plan = quadruped(0.031);
    let e = plan.validate().unwrap_err();
    assert_eq!(e.field, "soles.front_left");
    assert!(e.message.contains("too small"), "{e}");
    let mut negative = quadruped(0.0);
    negative.support_margin = -0.01;
    assert_eq!(negative.validate().unwrap_err().field, "support_margin");
}

/// The nearest point of `{q : n_i·q ≤ b_i}` (and `q_z = h` for a planar region) to `p`,
/// independently of the geometry code: every subset of at most three constraints taken as
/// equalities, the projection of `p` on their intersection, the nearest one that satisfies
/// all (the optimum has at most three active constraints with independent normals in 3-D).
fn nearest_by_active_sets(planes: &[([f64; 3], f64)], p: [f64; 3]) -> [f64; 3] {
    use nalgebra::{DMatrix, DVector, Vector3};
    let m = planes.len();
    let feasible = |q: &Vector3<f64>| {
        planes
            .iter()
            .all(|(n, b)| n[0] * q.x + n[1] * q.y + n[2] * q.z - b <= 1e-9)
    };
    let p = Vector3::from(p);
    let mut best: Option<Vector3<f64>> = feasible(&p).then_some(p);
    let mut consider = |set: &[usize]| {
        let a = DMatrix::from_fn(set.len(), 3, |r, c| planes[set[r]].0[c]);
        let residual = DVector::from_fn(set.len(), |r, _| {
            let (n, b) = planes[set[r]];
            n[0] * p.x + n[1] * p.y + n[2] * p.z - b
        });
        // The least-norm step through the SVD, not the normal equations: a thin hull's
        // facets meet at angles of 1e-5, and `A Aᵀ` would square that conditioning.
        let svd = a.svd(true, true);
        if svd.singular_values.min() < 1e-12 {
            return;
        }
        let Ok(step) = svd.solve(&residual, 0.0) else {
            return;
        };
        let q = p - Vector3::new(step[0], step[1], step[2]);
        if feasible(&q) && best.is_none_or(|b| (q - p).norm() < (b - p).norm()) {
            best = Some(q);
        }
    };
    for i in 0..m {
        consider(&[i]);
        for j in i + 1..m {
            consider(&[i, j]);
            for k in j + 1..m {
                consider(&[i, j, k]);
            }
        }
    }
    best.unwrap_or_else(|| panic!("no feasible active set for {p:?}"))
        .into()
}

#[test]
fn the_nearest_point_of_a_support_is_exact_far_and_near() {
    let sole = |x: f64, y: f64, z: f64| -> Vec<[f64; 3]> {
        vec![
            [x + 0.1, y + 0.04, z],
            [x - 0.1, y + 0.04, z],
            [x - 0.1, y - 0.04, z],
            [x + 0.1, y - 0.04, z],
        ]
    };
    let regions = [
        ("one sole", vec![sole(0.0, 0.0, 0.0)]),
        (
            "double support",
            vec![sole(0.0, 0.1, 0.0), sole(0.25, -0.1, 0.0)],
        ),
        ("a step up", vec![sole(0.0, 0.1, 0.0), sole(0.3, -0.1, 0.1)]),
        (
            "a thin hull",
            vec![sole(0.0, 0.1, 0.0), sole(0.2, -0.1, 5e-6)],
        ),
    ];
    let mut state = 0x1234_5678_u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for (name, soles) in regions {
        let region = SupportRegion::from_soles(&soles).unwrap();
        let planes: Vec<([f64; 3], f64)> = match &region {
            SupportRegion::Planar { height, edges, .. } => edges
                .iter()
                .map(|e| (e.normal, e.offset))
                .chain([([0.0, 0.0, 1.0], *height), ([0.0, 0.0, -1.0], -height)])
                .collect(),
            SupportRegion::Volume { facets, .. } => {
                facets.iter().map(|f| (f.normal, f.offset)).collect()
            }
        };
        let centre = region.centre();
        for scale in [0.01, 0.3, 10.0] {
            for _ in 0..200 {
                let p: [f64; 3] = std::array::from_fn(|i| centre[i] + scale * uniform());
                let ours = region.nearest_point(p);
                let reference = nearest_by_active_sets(&planes, p);
                let d = |q: [f64; 3]| (0..3).map(|i| (q[i] - p[i]).powi(2)).sum::<f64>().sqrt();
                assert!(
                    region.violation(ours) <= 1e-9,
                    "{name}, {p:?}: {ours:?} is outside by {}",
                    region.violation(ours)
                );
                assert!(
                    (d(ours) - d(reference)).abs() <= 1e-9 * (1.0 + d(reference)),
                    "{name}, {p:?}: {ours:?} at {} vs {reference:?} at {}",
                    d(ours),
                    d(reference)
                );
            }
        }
    }
}
