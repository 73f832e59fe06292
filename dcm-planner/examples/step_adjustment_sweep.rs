//! The largest push the simulated robot recovers with step adjustment and on
//! fixed footsteps: same controller, gains, window and deadline, only the replanner's
//! setting differs. Pushes at mid single support of a flat 6-step walk (forward, and sideways
//! towards the swing foot) and of the paper's stairs (treads limiting `x`). For each case the
//! push grows in steps of 0.05 m/s until the first fall, then in steps of 0.01 m/s from the
//! last one recovered; the largest recovered is reported, with where the swing foot landed.
//! Every run is checked: every foothold inside its box, the soles of two feet on the ground
//! together kept `clearance` apart along the axis separating them as written, every row's
//! applied eCMP inside the support of the landed contacts on the ground then (it panics
//! otherwise). First, each plan walked unpushed with step adjustment: how far its footholds
//! landed from the plan.
//!
//! `cargo run --release -p dcm-planner --example step_adjustment_sweep [WEIGHT [REACH]]`:
//! `REACH` (m, default 0.15) bounds the walk's forward displacement, `x: [-0.15, REACH]`.

use dcm_planner::geometry::{SupportRegion, gap_along, widest_gap};
use dcm_planner::plan::{Plan, StepAdjustment};
use dcm_planner::simulation::{Push, Simulation, SimulationSettings, simulate};
use dcm_planner::{Planner, scenarios};
use nalgebra::Vector3;

/// Every foothold inside its box and every row's eCMP inside the landed support, to 1e-9;
/// the soles of two feet on the ground together at least `min(gap_written, clearance)` apart
/// along the axis separating them as written, to 1e-7. Returns the smallest gap between two soles
/// on the ground together and the longest step, as landed (m).
fn check_landing(plan: &Plan, sim: &Simulation) -> (f64, f64) {
    // The clearance rows hold to the solver's constraint tolerance (measured: 9.3e-9 m short
    // of 0.02 on the stairs pushed sideways).
    const CLEARANCE_TOLERANCE: f64 = 1e-7;
    let mut landed = plan.clone();
    for (id, f) in plan.contact_ids().into_iter().zip(&sim.footholds) {
        let c = plan.contact(id);
        let d =
            c.frame_displacement([f.position[0] - c.position[0], f.position[1] - c.position[1]]);
        assert!(
            plan.adjustment_box(id).excess(d) <= 1e-9,
            "{f:?} outside its box"
        );
        landed.feet[id.foot].contacts[id.index].position = f.position;
    }
    let clearance = plan.step_adjustment_or_default().clearance;
    let mut closest = f64::INFINITY;
    for (a, b, _) in plan.contacts_together() {
        let (n, written) = widest_gap(&plan.footprint(a), &plan.footprint(b));
        let gap = gap_along(&landed.footprint(a), &landed.footprint(b), n);
        assert!(
            gap >= written.min(clearance) - CLEARANCE_TOLERANCE,
            "{} and {}: {gap} m apart, {written} m as written",
            plan.contact_field(a),
            plan.contact_field(b)
        );
        closest = closest.min(widest_gap(&landed.footprint(a), &landed.footprint(b)).1);
    }
    let longest = landed
        .feet
        .iter()
        .flat_map(|foot| {
            foot.contacts.windows(2).map(|w| {
                (w[1].position[0] - w[0].position[0]).hypot(w[1].position[1] - w[0].position[1])
            })
        })
        .fold(0.0, f64::max);
    let end = plan.grid().expect("valid").end;
    let mut supports: std::collections::HashMap<Vec<usize>, SupportRegion> = Default::default();
    for row in &sim.rows {
        let t = row.t.min(end - 1e-6);
        let on: Vec<usize> = (0..landed.contact_ids().len())
            .filter(|&i| landed.contact(landed.contact_ids()[i]).is_active_at(t))
            .collect();
        let support = supports.entry(on.clone()).or_insert_with(|| {
            let soles: Vec<Vec<[f64; 3]>> = on
                .iter()
                .map(|&i| {
                    let id = landed.contact_ids()[i];
                    let sole = landed.support_sole(&landed.feet[id.foot]).expect("valid");
                    landed.contact(id).sole_corners(&sole)
                })
                .collect();
            SupportRegion::from_soles(&soles).expect("soles with area")
        });
        let outside = support.violation(row.ecmp.into());
        assert!(
            outside <= 1e-9,
            "t = {}: the eCMP {outside} m outside",
            row.t
        );
    }
    (closest, longest)
}

fn run(plan: &Plan, t: f64, direction: Vector3<f64>, v: f64, adjust: bool) -> Simulation {
    let settings = {
        let mut s = SimulationSettings::default();
        s.pushes = vec![Push {
            t,
            velocity: direction * v,
        }];
        s.replan_horizon = Some(2.0);
        s.step_adjustment = adjust;
        s
    };
    let sim = simulate(Planner::default(), plan, &settings).expect("a valid plan");
    check_landing(plan, &sim);
    sim
}

/// How far the footholds of an unpushed run landed from where they were written, m.
fn unpushed_moves(plan: &Plan) -> f64 {
    let sim = run(plan, 1.0, Vector3::x(), 0.0, true);
    assert!(!sim.fell, "unpushed, the robot fell");
    sim.footholds
        .iter()
        .zip(plan.contacts())
        .flat_map(|(f, (_, c))| (0..3).map(move |i| (f.position[i] - c.position[i]).abs()))
        .fold(0.0, f64::max)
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

fn main() {
    let weight: f64 = std::env::args()
        .nth(1)
        .map_or(StepAdjustment::default().weight, |w| {
            w.parse().expect("a weight")
        });
    let reach: f64 = std::env::args()
        .nth(2)
        .map_or(0.15, |r| r.parse().expect("a reach in m"));
    let with_weight = |mut plan: Plan, bounds| {
        plan.step_adjustment = Some(StepAdjustment {
            bounds,
            weight,
            ..StepAdjustment::default()
        });
        plan
    };
    let walk = with_weight(
        scenarios::Walk {
            steps: 6,
            sampling_time: 0.05,
            ..scenarios::Walk::default()
        }
        .plan(),
        dcm_planner::plan::AdjustmentBox {
            x: [-0.15, reach],
            ..StepAdjustment::default().bounds
        },
    );
    // The stairs' treads leave the feet ±2 cm along x.
    let stairs = with_weight(
        scenarios::paper_stairs(),
        dcm_planner::plan::AdjustmentBox {
            x: [-0.02, 0.02],
            y: [-0.08, 0.08],
        },
    );
    // Mid single support: the walk's left stance 2.5–3.1 s (the right foot swings), the
    // stairs' left stance 0.7–1.3 s; sideways is towards the swing foot (−y).
    let cases = [
        ("6-step walk", &walk, 2.8, Vector3::x(), "forward"),
        ("6-step walk", &walk, 2.8, -Vector3::y(), "sideways"),
        ("paper stairs", &stairs, 1.0, Vector3::x(), "forward"),
        ("paper stairs", &stairs, 1.0, -Vector3::y(), "sideways"),
    ];
    println!("weight {weight}, the walk's box x [-0.15, {reach}] y [-0.08, 0.08] m");
    for (name, plan) in [("6-step walk", &walk), ("paper stairs", &stairs)] {
        println!(
            "{name}, unpushed with step adjustment: footholds within {:.2e} m of the plan",
            unpushed_moves(plan)
        );
    }
    println!(
        "plan          push      fixed (m/s)  adjusted (m/s)  ratio  closest soles (m)  longest step (m)  swing foot landed at (adjusted)"
    );
    // `SWEEP_CASE="paper stairs sideways"` runs that case only.
    let only = std::env::var("SWEEP_CASE").ok();
    for (name, plan, t, direction, label) in cases {
        if only
            .as_ref()
            .is_some_and(|c| *c != format!("{name} {label}"))
        {
            continue;
        }
        let (fixed, _) = largest(plan, t, direction, false);
        let (adjusted, sim) = largest(plan, t, direction, true);
        // The first contact activating after the push: the swing foot.
        let landed = sim
            .footholds
            .iter()
            .filter(|f| f.activation > t)
            .min_by(|a, b| a.activation.total_cmp(&b.activation))
            .map(|f| {
                format!(
                    "{} {:?}",
                    f.foot,
                    f.position.map(|p| (p * 1e3).round() / 1e3)
                )
            })
            .unwrap_or_default();
        let (closest, longest) = check_landing(plan, &sim);
        println!(
            "{name:<12}  {label:<8}  {fixed:<11.2}  {adjusted:<14.2}  {:<5.2}  {closest:<17.3}  {longest:<16.3}  {landed}",
            adjusted / fixed
        );
    }
}
