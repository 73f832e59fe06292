//! Footsteps from a walking command: targets in every direction reached exactly, within the
//! step limits, feet never overlapping or crossing; stairs up and down with every sole kept
//! on its tread by its adjustment box; the generated plans plan and walk upright.

use dcm_planner::Planner;
use dcm_planner::footsteps::{
    EDGE_CLEARANCE, FootstepSettings, LOWEST_ON_STAIRS, Stairs, footsteps, generate,
};
use dcm_planner::plan::{Contact, Plan};
use dcm_planner::simulation::{Push, SimulationSettings, simulate};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

fn settings(to: Option<[f64; 3]>, stairs: Option<Stairs>) -> FootstepSettings {
    let mut s = FootstepSettings::default();
    s.to = to;
    s.stairs = stairs;
    s
}

fn wrap(a: f64) -> f64 {
    let a = a.rem_euclid(TAU);
    if a > PI { a - TAU } else { a }
}

/// The side a foot stands on: 1 left, −1 right.
fn side(foot: &str) -> f64 {
    if foot == "left" { 1.0 } else { -1.0 }
}

/// The body pose a footprint stands for: half the width across from it.
fn body_of(foot: &str, c: &Contact, width: f64) -> [f64; 3] {
    let (s, co) = c.yaw.sin_cos();
    let half = side(foot) * width / 2.0;
    [c.position[0] + s * half, c.position[1] - co * half, c.yaw]
}

/// Whether two convex polygons share area, by edge intersections and corner containment
/// (not the generator's separating axes).
fn overlap(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    let cross = |o: [f64; 3], p: [f64; 3], q: [f64; 3]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let edges = |p: &[[f64; 3]]| {
        (0..p.len())
            .map(|i| (p[i], p[(i + 1) % p.len()]))
            .collect::<Vec<_>>()
    };
    for (p, q) in edges(a) {
        for (r, s) in edges(b) {
            let (d1, d2) = (cross(r, s, p), cross(r, s, q));
            let (d3, d4) = (cross(p, q, r), cross(p, q, s));
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                return true;
            }
        }
    }
    let inside = |pt: [f64; 3], poly: &[[f64; 3]]| {
        let signs: Vec<f64> = edges(poly).iter().map(|(p, q)| cross(*p, *q, pt)).collect();
        signs.iter().all(|v| *v > 1e-12) || signs.iter().all(|v| *v < -1e-12)
    };
    let centre = |p: &[[f64; 3]]| {
        let n = p.len() as f64;
        let sum = p
            .iter()
            .fold([0.0; 3], |s, q| [s[0] + q[0], s[1] + q[1], 0.0]);
        [sum[0] / n, sum[1] / n, 0.0]
    };
    // Corners, edge midpoints and centre: an overlap along coinciding edges leaves a
    // midpoint or the centre strictly inside.
    let probes = |p: &[[f64; 3]]| {
        let mut points = p.to_vec();
        points.extend(
            edges(p)
                .iter()
                .map(|(u, v)| [(u[0] + v[0]) / 2.0, (u[1] + v[1]) / 2.0, 0.0]),
        );
        points.push(centre(p));
        points
    };
    probes(a).iter().any(|p| inside(*p, b)) || probes(b).iter().any(|p| inside(*p, a))
}

/// Every footprint in time order with its foot.
fn footprints(plan: &Plan) -> Vec<(&str, &Contact)> {
    let mut all: Vec<_> = plan.contacts().collect();
    all.sort_by(|a, b| {
        (a.1.activation, a.0)
            .partial_cmp(&(b.1.activation, b.0))
            .unwrap()
    });
    all
}

/// The rules of a generated walk, checked from the plan alone.
fn check_walk(plan: &Plan, s: &FootstepSettings, target: [f64; 3], name: &str) {
    plan.validate().unwrap();
    let dt = s.sampling_time;
    for (_, c) in plan.contacts() {
        for t in [c.activation, c.deactivation] {
            assert!(
                ((t / dt) - (t / dt).round()).abs() < 1e-9,
                "{name}: {t} off the grid"
            );
        }
    }
    // Alternating feet, each single support step_time − double_support long.
    let prints = footprints(plan);
    for w in prints[2..].windows(2) {
        assert_ne!(w[0].0, w[1].0, "{name}: the same foot twice in a row");
    }
    for foot in &plan.feet {
        for w in foot.contacts.windows(2) {
            let swing = w[1].activation - w[0].deactivation;
            assert!(
                (swing - (s.step_time - s.double_support)).abs() < 1e-9,
                "{name}: a swing of {swing} s"
            );
        }
    }
    // Steps within the limits: the body advances and turns at most so much per footprint.
    for w in prints.windows(2) {
        let (a, b) = (
            body_of(w[0].0, w[0].1, s.width),
            body_of(w[1].0, w[1].1, s.width),
        );
        let advance = (b[0] - a[0]).hypot(b[1] - a[1]);
        assert!(
            advance <= s.step_length + 1e-9,
            "{name}: a step of {advance} m"
        );
        let turn = wrap(b[2] - a[2]).abs();
        assert!(turn <= s.max_turn + 1e-9, "{name}: a turn of {turn} rad");
        // Walking straight, the feet are `width` apart across the body.
        if w[0].0 != w[1].0 && wrap(w[1].1.yaw - w[0].1.yaw).abs() < 1e-12 {
            let (sn, cs) = w[0].1.yaw.sin_cos();
            let d = [
                w[1].1.position[0] - w[0].1.position[0],
                w[1].1.position[1] - w[0].1.position[1],
            ];
            let across = (-sn * d[0] + cs * d[1]) * side(w[1].0);
            assert!(
                (across - s.width).abs() < 1e-9,
                "{name}: feet {across} m apart across the body"
            );
        }
    }
    // At the end both feet side by side at the target, and a final double support.
    let ends: Vec<_> = plan
        .feet
        .iter()
        .map(|f| f.contacts.last().unwrap())
        .collect();
    let (sn, cs) = target[2].sin_cos();
    for (foot, c) in plan.feet.iter().zip(&ends) {
        let half = side(&foot.name) * s.width / 2.0;
        let want = [target[0] - sn * half, target[1] + cs * half];
        let off = (c.position[0] - want[0]).hypot(c.position[1] - want[1]);
        assert!(
            off < 1e-9,
            "{name}: {} ends {off} m from its place",
            foot.name
        );
        assert!(
            wrap(c.yaw - target[2]).abs() < 1e-9,
            "{name}: yaw {}",
            c.yaw
        );
    }
    let last_landing = ends.iter().map(|c| c.activation).fold(0.0, f64::max);
    assert!(
        ends[0].deactivation - last_landing >= s.double_support - 1e-9,
        "{name}"
    );
    check_feet_apart(plan, name);
}

/// Feet both on the ground never overlap, and the left stays left of the right.
fn check_feet_apart(plan: &Plan, name: &str) {
    let (left, right) = (&plan.feet[0], &plan.feet[1]);
    assert_eq!((left.name.as_str(), right.name.as_str()), ("left", "right"));
    for a in &left.contacts {
        for b in &right.contacts {
            if !(a.activation < b.deactivation && b.activation < a.deactivation) {
                continue;
            }
            let (sa, sb) = (a.sole_corners(&plan.sole), b.sole_corners(&plan.sole));
            assert!(
                !overlap(&sa, &sb),
                "{name}: soles overlap at {:?} {:?}",
                a,
                b
            );
            let left_of = |of: &Contact, other: &Contact| {
                let (s, c) = of.yaw.sin_cos();
                -s * (other.position[0] - of.position[0]) + c * (other.position[1] - of.position[1])
            };
            assert!(
                left_of(b, a) > 0.0 && left_of(a, b) < 0.0,
                "{name}: feet cross"
            );
        }
    }
}

/// The corners of an iCub sole (0.16 × 0.072 m) placed at `(x, y)` turned by `yaw`.
fn at(x: f64, y: f64, yaw: f64) -> Vec<[f64; 3]> {
    let contact = Contact {
        position: [x, y, 0.0],
        yaw,
        activation: 0.0,
        deactivation: 1.0,
        adjust: None,
    };
    contact.sole_corners(&dcm_planner::plan::Sole::rectangle(0.16, 0.072))
}

#[test]
fn the_overlap_check_sees_overlaps() {
    assert!(overlap(&at(0.0, 0.0, 0.0), &at(0.0, 0.07, 0.0)));
    assert!(!overlap(&at(0.0, 0.0, 0.0), &at(0.0, 0.08, 0.0)));
    assert!(overlap(&at(0.0, 0.0, 0.0), &at(0.0, 0.0, 1.0)));
    assert!(overlap(&at(0.0, 0.0, 0.0), &at(0.0, 0.0, 0.0)));
    assert!(overlap(&at(0.0, 0.0, 0.0), &at(0.1, 0.07, 0.9)));
    assert!(!overlap(&at(0.0, 0.0, 0.0), &at(0.3, 0.0, 0.9)));
}

#[test]
fn targets_in_every_direction_within_10_m_are_reached_exactly_within_the_limits() {
    let mut count = 0;
    for i in 0..16 {
        let direction = TAU * f64::from(i) / 16.0;
        for distance in [0.05, 0.7, 3.3, 10.0] {
            for yaw in [0.0, 1.2, -2.5, PI, -PI, TAU, -TAU] {
                let target = [distance * direction.cos(), distance * direction.sin(), yaw];
                let s = settings(Some(target), None);
                let plan = footsteps(&s).unwrap();
                check_walk(&plan, &s, target, &format!("{target:?}"));
                count += 1;
            }
        }
    }
    for yaw in [0.0, 0.1, -1.0, PI, TAU, -TAU] {
        let target = [0.0, 0.0, yaw];
        let s = settings(Some(target), None);
        check_walk(&footsteps(&s).unwrap(), &s, target, &format!("turn {yaw}"));
    }
    assert_eq!(count, 16 * 4 * 7);
}

#[test]
fn other_settings_keep_the_limits_too() {
    let mut s = settings(Some([-2.0, 3.0, -1.0]), None);
    s.step_length = 0.3;
    s.width = 0.2;
    s.max_turn = 0.5;
    s.step_time = 1.0;
    s.double_support = 0.3;
    s.foot = [0.2, 0.1];
    check_walk(&footsteps(&s).unwrap(), &s, [-2.0, 3.0, -1.0], "wide");
}

#[test]
fn a_default_walk_goes_1_m_ahead_with_the_defaults() {
    let s = FootstepSettings::default();
    let plan = footsteps(&s).unwrap();
    check_walk(&plan, &s, [1.0, 0.0, 0.0], "default");
    assert_eq!(plan.com_height, 0.53);
    assert_eq!(plan.sampling_time, 0.1);
    assert_eq!(plan.sole, dcm_planner::plan::Sole::rectangle(0.16, 0.072));
    // Five steps of 0.2 m and the closing one, one step time each, and the double supports.
    let grid = plan.grid().unwrap();
    assert!(
        (grid.end - (0.8 + 6.0 * 0.8 - 0.2 + 0.8)).abs() < 1e-9,
        "{}",
        grid.end
    );
}

#[test]
fn behind_it_walks_backwards_unless_it_ends_facing_back() {
    let s = settings(Some([-1.0, 0.0, 0.0]), None);
    let plan = footsteps(&s).unwrap();
    assert!(
        plan.contacts().all(|(_, c)| c.yaw == 0.0),
        "backwards, facing ahead"
    );
    let s = settings(Some([-3.0, 0.0, PI]), None);
    let plan = footsteps(&s).unwrap();
    let straight = plan
        .contacts()
        .filter(|(_, c)| wrap(c.yaw - PI).abs() < 1e-12)
        .count();
    assert!(straight > 10, "turns round, walks forwards: {straight}");
}

/// The tread (or landing) a height stands on, from the staircase's first riser.
fn tread(st: &dcm_planner::footsteps::Staircase, z: f64) -> (usize, f64, f64) {
    let level = (z / st.stairs.rise).round();
    assert!((z - level * st.stairs.rise).abs() < 1e-9, "height {z}");
    let level = level as usize;
    let riser = |i: usize| st.first_riser + (i as f64 - 1.0) * st.stairs.tread;
    let start = if level == 0 {
        f64::NEG_INFINITY
    } else {
        riser(level)
    };
    let end = if level >= st.stairs.steps {
        f64::INFINITY
    } else {
        riser(level + 1)
    };
    (level, start, end)
}

/// Every sole, moved anywhere in its adjustment box, stays on its tread; every tread is
/// stepped on; heights change only at the risers.
fn check_stairs(f: &dcm_planner::footsteps::Footsteps, name: &str) {
    let st = f.staircase.as_ref().expect("stairs");
    let (sn, cs) = st.direction.sin_cos();
    let along = |p: [f64; 3]| p[0] * cs + p[1] * sn;
    let mut stepped = vec![false; st.stairs.steps + 1];
    for (_, c) in f.plan.contacts() {
        let (level, start, end) = tread(st, c.position[2]);
        assert!(level <= st.stairs.steps, "{name}");
        stepped[level] = true;
        let b = c.adjust.expect("every contact on stairs has its box");
        assert!(b.x[0] <= 0.0 && 0.0 <= b.x[1] && b.y[0] <= 0.0 && 0.0 <= b.y[1]);
        for dx in b.x {
            for dy in b.y {
                let moved = Contact {
                    position: c.displaced_position([dx, dy]),
                    ..c.clone()
                };
                for corner in moved.sole_corners(&f.plan.sole) {
                    let v = along(corner);
                    assert!(
                        v >= start - 1e-9 && v <= end + 1e-9,
                        "{name}: a sole at {:?} moved by ({dx}, {dy}) leaves its tread [{start}, {end}]: {v}",
                        c.position
                    );
                }
            }
        }
    }
    assert!(
        stepped.iter().all(|s| *s),
        "{name}: treads missed {stepped:?}"
    );
}

#[test]
fn stairs_up_and_down_keep_every_sole_on_its_tread() {
    for steps in 3..=6 {
        for rise in [0.05, 0.1, 0.15, -0.05, -0.1, -0.15] {
            for tread in [0.16, 0.2, 0.27, 0.45] {
                let stairs = Some(Stairs { steps, rise, tread });
                let name = format!("{steps}:{rise}:{tread}");
                let s = settings(None, stairs);
                let f = generate(&s).unwrap();
                let st = f.staircase.unwrap();
                let end = f.plan.feet[0].contacts.last().unwrap();
                assert!(
                    (end.position[2] - steps as f64 * rise).abs() < 1e-9,
                    "{name}"
                );
                let target = [end.position[0], 0.0, 0.0];
                check_walk(&f.plan, &s, target, &name);
                check_stairs(&f, &name);
                assert!(st.first_riser >= 0.08 + s.stairs_approach - 1e-9);
                // A target beyond the stairs, off to one side, with a turn at the end.
                let target = [4.0, 1.5, 2.0];
                let s = settings(Some(target), stairs);
                let f = generate(&s).unwrap();
                check_walk(&f.plan, &s, target, &format!("{name} to {target:?}"));
                check_stairs(&f, &format!("{name} to {target:?}"));
            }
        }
    }
}

#[test]
fn a_walk_that_cannot_be_is_refused_naming_the_setting() {
    let refused = |s: FootstepSettings| generate(&s).unwrap_err().field;
    let with = |f: &dyn Fn(&mut FootstepSettings)| {
        let mut s = FootstepSettings::default();
        f(&mut s);
        s
    };
    assert_eq!(refused(settings(Some([100.1, 0.0, 0.0]), None)), "to");
    assert!(generate(&settings(Some([60.0, -80.0, 0.0]), None)).is_ok()); // exactly 100 m
    assert_eq!(refused(settings(Some([1.0, f64::NAN, 0.0]), None)), "to");
    assert_eq!(refused(settings(Some([1.0, 0.0, 7.0]), None)), "to");
    assert_eq!(refused(with(&|s| s.width = 0.072)), "width");
    assert_eq!(refused(with(&|s| s.width = 0.05)), "width");
    let mut turning = settings(Some([0.0, 0.0, PI]), None);
    turning.width = 0.08;
    assert_eq!(refused(turning), "max_turn");
    assert!(footsteps(&with(&|s| s.width = 0.08)).is_ok()); // no turn: side by side is fine
    let stairs = |steps, rise, tread| Some(Stairs { steps, rise, tread });
    assert_eq!(refused(settings(None, stairs(3, 0.05, 0.15))), "stairs"); // shorter than the sole
    assert_eq!(refused(settings(None, stairs(0, 0.05, 0.3))), "stairs");
    assert_eq!(refused(settings(None, stairs(3, 0.0, 0.3))), "stairs");
    assert_eq!(refused(settings(None, stairs(3, 0.6, 0.3))), "stairs");
    assert_eq!(
        refused(settings(Some([0.5, 0.0, 0.0]), stairs(3, 0.05, 0.2))),
        "stairs"
    );
    let mut s = settings(None, stairs(3, 0.05, 0.3));
    s.step_length = 0.15;
    assert_eq!(refused(s), "step_length");
    for (field, bad) in [
        ("step_length", 0.0),
        ("step_length", -0.2),
        ("width", f64::INFINITY),
        ("step_time", f64::NAN),
        ("max_turn", 0.0),
        ("com_height", -0.53),
        ("sampling_time", 0.0),
        ("double_support", 0.0),
    ] {
        let s = with(&|s| match field {
            "step_length" => s.step_length = bad,
            "width" => s.width = bad,
            "step_time" => s.step_time = bad,
            "max_turn" => s.max_turn = bad,
            "com_height" => s.com_height = bad,
            "sampling_time" => s.sampling_time = bad,
            _ => s.double_support = bad,
        });
        assert_eq!(refused(s), field, "{field} {bad}");
    }
    assert_eq!(refused(with(&|s| s.foot = [0.16, -0.072])), "foot");
    assert_eq!(refused(with(&|s| s.step_time = 0.75)), "step_time"); // off the grid
    assert_eq!(
        refused(with(&|s| s.double_support = 0.05)),
        "double_support"
    );
    assert_eq!(refused(with(&|s| s.double_support = 0.8)), "double_support");
    let e = generate(&with(&|s| s.width = 0.05)).unwrap_err();
    assert!(e.message.contains("overlap"), "{e}");
}

/// Plans the walk: optimal, nothing implausible.
fn plans_plausibly(plan: &Plan, name: &str) {
    assert!(plan.plausibility_warnings().is_empty(), "{name}");
    let t = Planner::default().plan(plan).unwrap();
    let warnings = t.plausibility().warnings();
    assert!(warnings.is_empty(), "{name}: {warnings:?}");
}

#[test]
fn generated_walks_plan_without_warnings() {
    let stairs = |steps, rise, tread| Some(Stairs { steps, rise, tread });
    for (to, st) in [
        (None, None),
        (Some([2.0, 0.0, 0.0]), None),
        (Some([-1.0, 0.6, 0.0]), None),
        (Some([0.0, 0.0, TAU]), None),
        (Some([1.5, -1.5, -PI / 2.0]), None),
        (None, stairs(3, 0.05, 0.2)),
        (None, stairs(6, 0.15, 0.3)),
        (None, stairs(4, -0.1, 0.25)),
    ] {
        let plan = footsteps(&settings(to, st)).unwrap();
        plans_plausibly(&plan, &format!("{to:?} {st:?}"));
    }
}

/// Stairs of 3 to 6 steps of 5, 10 and 15 cm, up and down, on treads a step spans (0.2 m)
/// or two feet share (0.3 m).
fn stairs_3_to_6_of_5_to_15_cm() -> Vec<Stairs> {
    let mut all = Vec::new();
    for steps in 3..=6 {
        for rise in [0.05, 0.1, 0.15, -0.05, -0.1, -0.15] {
            let tread = if steps % 2 == 1 { 0.2 } else { 0.3 };
            all.push(Stairs { steps, rise, tread });
        }
    }
    all
}

#[test]
fn stairs_of_3_to_6_steps_of_5_to_15_cm_plan_without_warnings() {
    for st in stairs_3_to_6_of_5_to_15_cm() {
        for to in [None, Some([3.0, 0.5, 0.5])] {
            let plan = footsteps(&settings(to, Some(st))).unwrap();
            plans_plausibly(&plan, &format!("{st:?} to {to:?}"));
        }
    }
}

#[test]
fn stairs_of_3_to_6_steps_of_5_to_15_cm_walk_upright_with_and_without_a_push() {
    for st in stairs_3_to_6_of_5_to_15_cm() {
        walks_upright(None, Some(st), false, false);
        walks_upright(None, Some(st), true, true);
    }
}

#[test]
fn generated_walks_walk_upright_with_and_without_a_push() {
    for (to, push, adjust) in [
        (Some([2.0, 0.0, 0.0]), false, false),
        (Some([2.0, 0.0, 0.0]), true, true),
        (Some([-0.6, 0.4, 1.0]), false, false),
        (Some([-0.6, 0.4, 1.0]), true, true),
        (Some([0.0, 0.0, TAU]), true, true),
    ] {
        walks_upright(to, None, push, adjust);
    }
}

/// Simulates the walk to `to` over `st`, pushed forward by 0.2 m/s in the middle of the
/// single support nearest its middle or not pushed, with step adjustment or without: upright,
/// and on stairs every foothold's sole on its tread.
fn walks_upright(to: Option<[f64; 3]>, st: Option<Stairs>, push: bool, adjust: bool) {
    {
        let name = format!("{to:?} {st:?} push {push}");
        let f = generate(&settings(to, st)).unwrap();
        let sim_settings = {
            let mut s = SimulationSettings::default();
            s.pushes = if push {
                vec![Push {
                    t: middle_single_support(&f.plan),
                    velocity: Vector3::new(0.2, 0.0, 0.0),
                }]
            } else {
                vec![]
            };
            s.step_adjustment = adjust;
            s.control_rate = 500.0;
            // Walking upright is what is checked, not the replans' speed on a busy machine.
            s.replan_time_limit = Some(std::time::Duration::from_secs(5));
            s
        };
        let sim = simulate(Planner::default(), &f.plan, &sim_settings).unwrap();
        assert!(!sim.fell, "{name}");
        assert!(
            sim.first_plan_warnings.is_empty(),
            "{name}: {:?}",
            sim.first_plan_warnings
        );
        if let Some(st) = &f.staircase {
            // Where the feet landed, every sole on its tread.
            assert_eq!(sim.footholds.len(), f.plan.contacts().count());
            let (sn, cs) = st.direction.sin_cos();
            for (hold, (_, c)) in sim.footholds.iter().zip(f.plan.contacts()) {
                let (_, start, end) = tread(st, hold.position[2]);
                let at = Contact {
                    position: hold.position,
                    ..c.clone()
                };
                for corner in at.sole_corners(&f.plan.sole) {
                    let v = corner[0] * cs + corner[1] * sn;
                    assert!(v >= start - 1e-6 && v <= end + 1e-6, "{name}: {hold:?}");
                }
            }
        }
    }
}

/// The middle of the single support nearest the middle of the walk: where a push lands
/// mid-step.
fn middle_single_support(plan: &Plan) -> f64 {
    let end = plan.grid().unwrap().end;
    let swings = plan.feet.iter().flat_map(|f| {
        f.contacts
            .windows(2)
            .map(|w| (w[0].deactivation + w[1].activation) / 2.0)
    });
    swings
        .min_by(|a, b| (a - end / 2.0).abs().total_cmp(&(b - end / 2.0).abs()))
        .unwrap()
}

/// The shortest distance between two convex polygons that do not overlap: the least of
/// each corner's distance to the other's edges.
fn separation(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let to_segment = |p: [f64; 3], u: [f64; 3], v: [f64; 3]| {
        let (dx, dy) = (v[0] - u[0], v[1] - u[1]);
        let t = (((p[0] - u[0]) * dx + (p[1] - u[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - u[0] - t * dx).hypot(p[1] - u[1] - t * dy)
    };
    let one_way = |a: &[[f64; 3]], b: &[[f64; 3]]| {
        a.iter()
            .flat_map(|p| (0..b.len()).map(move |i| (p, i)))
            .map(|(p, i)| to_segment(*p, b[i], b[(i + 1) % b.len()]))
            .fold(f64::INFINITY, f64::min)
    };
    one_way(a, b).min(one_way(b, a))
}

/// The least distance between the soles of the two feet while both are on the ground.
fn clearance(plan: &Plan) -> f64 {
    let (left, right) = (&plan.feet[0], &plan.feet[1]);
    let mut least = f64::INFINITY;
    for a in &left.contacts {
        for b in &right.contacts {
            if a.activation < b.deactivation && b.activation < a.deactivation {
                let (sa, sb) = (a.sole_corners(&plan.sole), b.sole_corners(&plan.sole));
                least = least.min(separation(&sa, &sb));
            }
        }
    }
    least
}

#[test]
fn the_separation_is_the_distance_between_soles() {
    assert!((separation(&at(0.0, 0.0, 0.0), &at(0.0, 0.14, 0.0)) - 0.068).abs() < 1e-12);
    assert!((separation(&at(0.0, 0.0, 0.0), &at(0.5, 0.0, 0.0)) - 0.34).abs() < 1e-12);
    // Corner to corner, diagonally.
    let d = separation(&at(0.0, 0.0, 0.0), &at(0.26, 0.172, 0.0));
    assert!((d - 0.1f64.hypot(0.1)).abs() < 1e-12, "{d}");
    // A turned sole's corner nearest the other's edge.
    let d = separation(&at(0.0, 0.0, 0.0), &at(0.0, 0.2, PI / 2.0));
    assert!((d - (0.2 - 0.08 - 0.036)).abs() < 1e-12, "{d}");
}

/// The plan as `dcm-plan steps` writes it reads back as the same plan.
fn reads_back(plan: &Plan) {
    use dcm_planner::plan_file;
    let text = plan_file::to_value(plan).to_yaml_block(160);
    let back = plan_file::parse(&text, "walk.yaml", dcm_planner::plan::DEFAULT_MAX_NODES)
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(back.feet.len(), plan.feet.len());
    for (a, b) in back.contacts().zip(plan.contacts()) {
        assert_eq!(a.0, b.0);
        for k in 0..3 {
            assert!((a.1.position[k] - b.1.position[k]).abs() < 1e-9);
        }
        assert!((a.1.yaw - b.1.yaw).abs() < 1e-9);
        assert!((a.1.activation - b.1.activation).abs() < 1e-9);
        assert!((a.1.deactivation - b.1.deactivation).abs() < 1e-9);
        assert_eq!(a.1.adjust.is_some(), b.1.adjust.is_some());
    }
    assert_eq!(back.step_adjustment, plan.step_adjustment);
}

/// The gap between the soles of a body standing at the origin with its left foot facing
/// ahead and its right foot turned `max_turn` to the left: the nearest the feet come when
/// turning on the spot.
fn least_clearance(s: &FootstepSettings) -> f64 {
    let foot = |yaw: f64, side: f64| Contact {
        position: [
            -yaw.sin() * side * s.width / 2.0,
            yaw.cos() * side * s.width / 2.0,
            0.0,
        ],
        yaw,
        activation: 0.0,
        deactivation: 1.0,
        adjust: None,
    };
    let sole = dcm_planner::plan::Sole::rectangle(s.foot[0], s.foot[1]);
    separation(
        &foot(0.0, 1.0).sole_corners(&sole),
        &foot(s.max_turn, -1.0).sole_corners(&sole),
    )
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// Settings a user might type: every limit within what a legged robot takes, the sampling
    /// time 0.1 s or 0.05 s, step times on its grid.
    fn any_settings() -> impl Strategy<Value = FootstepSettings> {
        (
            (-10.0..10.0f64, -10.0..10.0f64, -TAU..TAU),
            0.05..0.4f64,
            (0.05..0.12f64, 0.1..0.25f64),
            0.001..0.15f64,
            0.05..0.8f64,
            (prop_oneof![Just(0.1), Just(0.05)], 4..12u32, 1..4u32),
        )
            .prop_map(
                |((x, y, yaw), step_length, (foot_w, foot_l), spare, max_turn, (dt, n, m))| {
                    let mut s = FootstepSettings::default();
                    s.to = Some([x, y, yaw]);
                    s.step_length = step_length;
                    s.foot = [foot_l, foot_w];
                    s.width = foot_w + spare;
                    s.max_turn = max_turn;
                    s.sampling_time = dt;
                    s.step_time = f64::from(n) * dt;
                    s.double_support = f64::from(m) * dt;
                    s
                },
            )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        /// Whatever is asked within 10 m: a valid plan that reads back from its file, reaches
        /// the target exactly with every step within the limits and the feet apart; or a
        /// refusal naming the setting, which only a turn with the feet too close for it
        /// (or a walk too long for a plan) may cause.
        #[test]
        fn generated_walks_are_valid_plans_within_the_limits(s in any_settings()) {
            let target = s.to.unwrap();
            match footsteps(&s) {
                Ok(plan) => {
                    check_walk(&plan, &s, target, &format!("{s:?}"));
                    prop_assert!(clearance(&plan) > 1e-9, "{s:?}: clearance {}", clearance(&plan));
                    reads_back(&plan);
                }
                Err(e) => {
                    // Soles whose circles around their centres cannot meet never overlap,
                    // however the feet turn: such a stance is never refused for it.
                    let reach = s.foot[0].hypot(s.foot[1]);
                    let overlap = (e.field == "max_turn" || e.field == "width")
                        && e.message.contains("overlap")
                        && s.width <= reach;
                    let too_long = e.field == "to" && e.message.contains("nodes");
                    prop_assert!(overlap || too_long, "{s:?}: refused {e}");
                }
            }
        }

        /// The defaults walk everywhere within 10 m and end facing any way, the soles on the
        /// ground never nearer than two feet side by side turned `max_turn` from each other
        /// (4.3 cm; 6.8 cm walking straight).
        #[test]
        fn the_defaults_walk_anywhere_within_10_m(
            x in -10.0..10.0f64, y in -10.0..10.0f64, yaw in -TAU..TAU,
        ) {
            let target = [x, y, yaw];
            let s = settings(Some(target), None);
            let plan = footsteps(&s).unwrap();
            check_walk(&plan, &s, target, &format!("{target:?}"));
            let gap = clearance(&plan);
            let least = least_clearance(&s);
            prop_assert!((least - 0.0433).abs() < 1e-4, "{least}");
            prop_assert!(gap >= least - 1e-9, "{target:?}: the soles {gap} m apart");
        }

        /// Stairs of any size a person would climb, up or down, to the first step past them
        /// or to a target a metre or more beyond them in any direction: always a walk, each
        /// sole on its tread wherever its box moves it.
        #[test]
        fn generated_stairs_keep_every_sole_on_its_tread(
            steps in 1..8usize,
            rise in prop_oneof![0.02..0.2f64, -0.2..-0.02f64],
            tread in 0.16..0.5f64,
            beyond in proptest::option::of((0.0..3.0f64, -2.0..2.0f64, -PI..PI)),
            direction in -PI..PI,
        ) {
            let st = Stairs { steps, rise, tread };
            let probe = generate(&settings(None, Some(st))).unwrap();
            let target = beyond.map(|(ahead, side, yaw)| {
                // Straight ahead past the stairs' end, then turned to `direction`.
                let end = probe.plan.feet[0].contacts.last().unwrap().position[0];
                let (sn, cs) = direction.sin_cos();
                let (fx, fy) = (end + 1.0 + ahead, side);
                [fx * cs - fy * sn, fx * sn + fy * cs, yaw]
            });
            let s = settings(target, Some(st));
            let f = generate(&s).unwrap_or_else(|e| panic!("{st:?} to {target:?}: refused {e}"));
            let name = format!("{st:?} to {target:?}");
            let last = f.plan.feet[0].contacts.last().unwrap();
            let end = target.unwrap_or([last.position[0], 0.0, 0.0]);
            check_walk(&f.plan, &s, end, &name);
            check_stairs(&f, &name);
            prop_assert!((last.position[2] - steps as f64 * rise).abs() < 1e-9);
            reads_back(&f.plan);
        }
    }
}

/// The least height of a swinging sole above the stairs under it (the tread under its
/// highest corner), over the swings, and the least while the sole spans a riser into
/// ground higher than it lifted off from, m.
fn swing_clearance(f: &dcm_planner::footsteps::Footsteps) -> (f64, f64) {
    let st = f.staircase.as_ref().expect("stairs");
    let (sn, cs) = st.direction.sin_cos();
    let level_at = |corner: [f64; 3]| {
        let v = corner[0] * cs + corner[1] * sn - st.first_riser;
        let level = if v < 0.0 {
            0
        } else {
            ((v / st.stairs.tread).floor() as usize + 1).min(st.stairs.steps)
        };
        level as f64 * st.stairs.rise
    };
    let feet = dcm_planner::swing::SwingFeet::new(&f.plan);
    let (t0, t1) = (0.0, f.plan.grid().unwrap().end);
    let (mut least, mut over_a_riser) = (f64::INFINITY, f64::INFINITY);
    for i in 0..=((t1 - t0) * 1000.0) as usize {
        let t = t0 + i as f64 * 1e-3;
        for foot in 0..feet.len() {
            let s = feet.at(foot, t);
            if s.in_contact {
                continue;
            }
            let sole = Contact {
                position: s.position,
                yaw: s.yaw,
                ..f.plan.feet[foot].contacts[0].clone()
            };
            let heights: Vec<f64> = sole
                .sole_corners(&f.plan.sole)
                .into_iter()
                .map(level_at)
                .collect();
            let ground = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            least = least.min(s.position[2] - ground);
            // Over an edge into ground higher than it lifted off from.
            let lifted = f.plan.feet[foot]
                .contacts
                .iter()
                .rev()
                .find(|c| c.deactivation <= t)
                .map(|c| c.position[2])
                .unwrap();
            if heights.iter().any(|h| (h - ground).abs() > 1e-9) && ground > lifted + 1e-9 {
                over_a_riser = over_a_riser.min(s.position[2] - ground);
            }
        }
    }
    (least, over_a_riser)
}

#[test]
fn swings_on_stairs_clear_the_risers() {
    for (steps, rise, tread) in [
        (3, 0.05, 0.2),
        (3, -0.05, 0.2),
        (4, 0.15, 0.3),
        (5, -0.1, 0.25),
    ] {
        let name = format!("{steps}:{rise}:{tread}");
        let f = generate(&settings(None, Some(Stairs { steps, rise, tread }))).unwrap();
        let swing = f.plan.swing;
        assert_eq!(swing.apex, if rise > 0.0 { 0.4 } else { 0.6 }, "{name}");
        // The lowest in whole centimetres: a centimetre less would not clear.
        assert!(swing.height >= LOWEST_ON_STAIRS, "{name}");
        if swing.height > LOWEST_ON_STAIRS + 1e-9 {
            let mut lower = f.clone();
            lower.plan.swing.height -= 0.01;
            let (l, r) = swing_clearance(&lower);
            assert!(
                l < -1e-9 || r < EDGE_CLEARANCE,
                "{name}: {swing:?} is not the lowest"
            );
        }
        let (least, over_a_riser) = swing_clearance(&f);
        // The flat-ground swing would not: the check sees it.
        let mut flat = f.clone();
        flat.plan.swing = dcm_planner::plan::SwingSettings::default();
        assert!(swing_clearance(&flat).0 < -0.01, "{name}");
        assert!(least >= -1e-9, "{name}: a sole {least} m into the stairs");
        assert!(
            over_a_riser >= EDGE_CLEARANCE - 1e-9,
            "{name}: a sole {over_a_riser} m above a riser's edge it passes"
        );
    }
    // On flat ground the swing is the plan's default.
    let flat = footsteps(&settings(Some([2.0, 0.0, 0.0]), None)).unwrap();
    assert_eq!(flat.swing, dcm_planner::plan::SwingSettings::default());
}
