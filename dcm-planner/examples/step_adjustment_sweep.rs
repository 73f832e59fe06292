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

#[path = "common/sweep.rs"]
mod sweep;

use dcm_planner::plan::{Plan, StepAdjustment};
use dcm_planner::scenarios;
use nalgebra::Vector3;
use sweep::{check_landing, largest, selected, unpushed_moves};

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
            unpushed_moves(plan).0
        );
    }
    println!(
        "plan          push      fixed (m/s)  adjusted (m/s)  ratio  closest soles (m)  longest step (m)  swing foot landed at (adjusted)"
    );
    // `SWEEP_CASE="paper stairs sideways"` runs that case only (`sweep::selected`).
    for (name, plan, t, direction, label) in cases {
        if !selected(name, label) {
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
