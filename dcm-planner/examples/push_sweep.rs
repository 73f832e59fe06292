//! The largest forward push the simulated robot recovers on the paper's stairs, with the
//! planner in the loop and tracking the first plan only: same controller, same gains, only
//! the replanning differs. For each push time, pushes grow in steps of 0.01 m/s until the
//! first fall; the largest one before it is reported (every smaller push was recovered too).
//!
//! `cargo run --release -p dcm-planner --example push_sweep`

use dcm_planner::plan::Integrator;
use dcm_planner::simulation::{Push, SimulationSettings, simulate};
use dcm_planner::{Planner, scenarios};
use nalgebra::Vector3;

/// The largest `v` (m/s, a multiple of `step`) such that every push `step, 2·step, …, v` at
/// `t` is recovered.
fn largest_recovered(plan: &dcm_planner::plan::Plan, t: f64, replan: bool, step: f64) -> f64 {
    let mut recovered = 0.0;
    for i in 1.. {
        let v = step * i as f64;
        let settings = {
            let mut s = SimulationSettings::default();
            s.replan = replan;
            s.pushes = vec![Push {
                t,
                velocity: Vector3::new(v, 0.0, 0.0),
            }];
            s
        };
        let sim = simulate(Planner::default(), plan, &settings).expect("the stairs plan");
        if sim.fell {
            return recovered;
        }
        recovered = v;
    }
    unreachable!()
}

fn main() {
    // Mid single support of the three steps (left 0.7–1.3 s, right 1.6–2.2 s, left 2.5–3.1 s),
    // and either side of the first.
    let times = [0.9, 1.0, 1.1, 1.9, 2.8];
    println!("integrator  push at (s)  with replanning (m/s)  without (m/s)");
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let mut plan = scenarios::paper_stairs();
        plan.integrator = integrator;
        for t in times {
            let with = largest_recovered(&plan, t, true, 0.01);
            let without = largest_recovered(&plan, t, false, 0.01);
            println!(
                "{:<10}  {t:<11}  {with:<21.2}  {without:.2}",
                format!("{integrator:?}")
            );
        }
    }
}
