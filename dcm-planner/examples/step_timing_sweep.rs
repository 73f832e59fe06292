//! The largest push the simulated robot recovers with step timing (step adjustment with
//! `timing: [earlier, later]`), with step adjustment alone and on fixed footsteps: same
//! controller, gains, window and deadline, only the replanner's settings differ. Pushes at mid
//! single support of the flat 6-step walk at 0.1 s (forward, and sideways towards the swing
//! foot; the default box) and of the paper's stairs (forward; the treads leave ±2 cm along x).
//! Each push grows in steps of 0.05 m/s until the first fall, then 0.01 m/s from the last
//! recovered. Every run is checked: every foothold in its box, every row's applied eCMP in
//! the support of the contacts landed where and when the summary says (it panics otherwise).
//! Then, for the walk pushed forward, the largest push against the `earlier` bound.
//!
//! `cargo run --profile test -p dcm-planner --example step_timing_sweep [EARLIER [LATER]]`
//! (default `-0.2 0.1`); `SWEEP_CASE="6-step walk forward"` runs one case, `SWEEP_CURVE=0`
//! skips the curve; `TIMING_WEIGHT` and `MAX_SPEED` override those settings.

use dcm_planner::geometry::SupportRegion;
use dcm_planner::plan::{AdjustmentBox, Plan, StepAdjustment};
use dcm_planner::simulation::{Push, Simulation, SimulationSettings, simulate};
use dcm_planner::{Planner, scenarios};
use nalgebra::Vector3;

/// Every foothold in its box, and every row's eCMP in the support of the contacts on the
/// ground then, as landed (positions and times), to 1e-9 m.
fn check_landing(plan: &Plan, sim: &Simulation) {
    let mut landed = plan.clone();
    for (id, f) in plan.contact_ids().into_iter().zip(&sim.footholds) {
        let c = plan.contact(id);
        let d =
            c.frame_displacement([f.position[0] - c.position[0], f.position[1] - c.position[1]]);
        assert!(
            plan.adjustment_box(id).excess(d) <= 1e-9,
            "{f:?} outside its box"
        );
        let l = &mut landed.feet[id.foot].contacts[id.index];
        (l.position, l.activation, l.deactivation) = (f.position, f.activation, f.deactivation);
    }
    let end = plan.grid().expect("valid").end;
    let ids = landed.contact_ids();
    for row in &sim.rows {
        let t = row.t.min(end - 1e-6);
        let soles: Vec<Vec<[f64; 3]>> = ids
            .iter()
            .filter(|&&id| landed.contact(id).is_active_at(t))
            .map(|&id| {
                let sole = landed.support_sole(&landed.feet[id.foot]).expect("valid");
                landed.contact(id).sole_corners(&sole)
            })
            .collect();
        let support = SupportRegion::from_soles(&soles).expect("soles with area");
        let outside = support.violation(row.ecmp.into());
        assert!(
            outside <= 1e-9,
            "t = {}: the eCMP {outside} m outside",
            row.t
        );
    }
}

fn run(plan: &Plan, t: f64, direction: Vector3<f64>, v: f64, adjust: bool) -> Simulation {
    let mut settings = SimulationSettings::default();
    settings.pushes = vec![Push {
        t,
        velocity: direction * v,
    }];
    settings.replan_horizon = Some(2.0);
    settings.step_adjustment = adjust;
    let sim = simulate(Planner::default(), plan, &settings).expect("a valid plan");
    check_landing(plan, &sim);
    sim
}

/// The largest push recovered (every coarser step below it recovered too), and its run.
fn largest(plan: &Plan, t: f64, direction: Vector3<f64>, adjust: bool) -> (f64, Simulation) {
    let mut best = (0.0, run(plan, t, direction, 0.0, adjust));
    for step in [0.05, 0.01] {
        let mut v = best.0;
        loop {
            v += step;
            let sim = run(plan, t, direction, v, adjust);
            if sim.fell || v > 5.0 {
                break;
            }
            best = (v, sim);
        }
    }
    best
}

/// The plan with step adjustment in `bounds` and `timing`; `TIMING_WEIGHT` and `MAX_SPEED`
/// (environment) override the defaults.
fn with(mut plan: Plan, bounds: AdjustmentBox, timing: [f64; 2]) -> Plan {
    let d = StepAdjustment::default();
    let env = |name: &str, default: f64| {
        std::env::var(name).map_or(default, |v| v.parse().expect("a number"))
    };
    plan.step_adjustment = Some(StepAdjustment {
        bounds,
        timing,
        timing_weight: env("TIMING_WEIGHT", d.timing_weight),
        max_speed: env("MAX_SPEED", d.max_speed),
        ..d
    });
    plan
}

/// How far an unpushed run's footholds landed from the plan, in place (m) and time (s).
fn unpushed(plan: &Plan) -> (f64, f64) {
    let sim = run(plan, 1.0, Vector3::x(), 0.0, true);
    assert!(!sim.fell, "unpushed, the robot fell");
    sim.footholds
        .iter()
        .zip(plan.contacts())
        .fold((0.0, 0.0), |(d, s), (f, (_, c))| {
            let moved = (0..3).map(|i| (f.position[i] - c.position[i]).abs());
            (
                moved.fold(d, f64::max),
                s.max((f.activation - c.activation).abs())
                    .max((f.deactivation - c.deactivation).abs()),
            )
        })
}

fn main() {
    let arg = |i: usize, default: f64| {
        std::env::args()
            .nth(i)
            .map_or(default, |a| a.parse().expect("a number of seconds"))
    };
    let timing = [arg(1, -0.2), arg(2, 0.1)];
    let walk = scenarios::Walk {
        steps: 6,
        sampling_time: 0.1,
        ..scenarios::Walk::default()
    }
    .plan();
    let default_box = StepAdjustment::default().bounds;
    let stairs_box = AdjustmentBox {
        x: [-0.02, 0.02],
        y: [-0.08, 0.08],
    };
    let walk_timed = with(walk.clone(), default_box, timing);
    let walk_placed = with(walk.clone(), default_box, [0.0, 0.0]);
    let stairs_timed = with(scenarios::paper_stairs(), stairs_box, timing);
    let stairs_placed = with(scenarios::paper_stairs(), stairs_box, [0.0, 0.0]);
    println!(
        "timing {timing:?} s, the walk's box x {:?} y {:?} m",
        default_box.x, default_box.y
    );
    for (name, plan) in [
        ("6-step walk", &walk_timed),
        ("paper stairs", &stairs_timed),
    ] {
        let (d, s) = unpushed(plan);
        println!(
            "{name}, unpushed with step timing: footholds within {d:.2e} m and {s:.2e} s of the plan"
        );
    }
    // Mid single support: the walk's left stance 2.5–3.1 s, the stairs' 0.7–1.3 s.
    let cases = [
        (
            "6-step walk",
            &walk_timed,
            &walk_placed,
            2.8,
            Vector3::x(),
            "forward",
        ),
        (
            "6-step walk",
            &walk_timed,
            &walk_placed,
            2.8,
            -Vector3::y(),
            "sideways",
        ),
        (
            "paper stairs",
            &stairs_timed,
            &stairs_placed,
            1.0,
            Vector3::x(),
            "forward",
        ),
    ];
    println!(
        "plan          push      fixed (m/s)  placed (m/s)  timed (m/s)  ratio timed/fixed  swing foot landed (timed)"
    );
    let only = std::env::var("SWEEP_CASE").ok();
    for (name, timed, placed, t, direction, label) in cases {
        if only
            .as_ref()
            .is_some_and(|c| *c != format!("{name} {label}"))
        {
            continue;
        }
        let (fixed, _) = largest(placed, t, direction, false);
        let (moved, _) = largest(placed, t, direction, true);
        let (best, sim) = largest(timed, t, direction, true);
        let landed = sim
            .footholds
            .iter()
            .zip(timed.contacts())
            .filter(|(_, (_, c))| c.activation > t)
            .min_by(|a, b| a.1.1.activation.total_cmp(&b.1.1.activation))
            .map(|(f, (_, c))| {
                format!(
                    "{} at {:.3} s (written {:.3}) {:?}",
                    f.foot,
                    f.activation,
                    c.activation,
                    f.position.map(|p| (p * 1e3).round() / 1e3)
                )
            })
            .unwrap_or_default();
        println!(
            "{name:<12}  {label:<8}  {fixed:<11.2}  {moved:<12.2}  {best:<11.2}  {:<17.2}  {landed}",
            best / fixed
        );
    }
    // The replan a push triggers (cold, as every replan off the plan in force): at mid
    // single support, 0.6 m/s forward, placement alone and with timing.
    for (name, plan) in [("placed", &walk_placed), ("timed", &walk_timed)] {
        let mut times = Vec::new();
        let mut iterations = 0;
        for _ in 0..15 {
            let mut r = dcm_planner::Replanner::new(Planner::default(), plan.clone()).unwrap();
            r.set_horizon(Some(2.0)).unwrap();
            r.set_step_adjustment(true);
            let s = r.sample(2.8);
            let replan = r
                .replan(
                    dcm_planner::Measurement::at_node(
                        28,
                        Vector3::from(s.com),
                        Vector3::from(s.com_velocity) + Vector3::new(0.6, 0.0, 0.0),
                    )
                    .omega(s.omega),
                )
                .unwrap();
            times.push(replan.time.as_secs_f64() * 1e3);
            iterations = replan.iterations;
        }
        times.sort_by(f64::total_cmp);
        println!(
            "pushed replan at 2.8 s, 0.6 m/s forward, 2 s window, {name}: median {:.1} ms, {iterations} iterations",
            times[times.len() / 2]
        );
    }
    if std::env::var("SWEEP_CURVE").is_ok_and(|v| v == "0") {
        return;
    }
    println!(
        "6-step walk forward: largest push against the earlier bound (later {})",
        timing[1]
    );
    for earlier in [0.0, -0.05, -0.1, -0.15, -0.2, -0.25] {
        let plan = with(walk.clone(), default_box, [earlier, timing[1]]);
        let (best, _) = largest(&plan, 2.8, Vector3::x(), true);
        println!("  earlier {earlier:>5.2} s: {best:.2} m/s");
    }
}
