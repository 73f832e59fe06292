//! Plans every bundled scenario and prints a line per plan.
//!
//! `cargo run --release -p dcm-planner --example plan_scenarios`

use dcm_planner::{Planner, scenarios};

fn main() {
    let planner = Planner::default();
    for (name, plan) in scenarios::all_feasible() {
        match planner.plan(&plan) {
            Ok(t) => println!(
                "{name:>15}: {} nodes, {} iterations, objective {:.6}, solve {:.1} ms (callbacks {:.1} ms), max violation {:.1e}",
                t.report.nodes,
                t.report.iterations,
                t.report.objective,
                t.report.solve_time.as_secs_f64() * 1e3,
                t.report.callback_time.as_secs_f64() * 1e3,
                t.report.max_violation
            ),
            Err(e) => println!("{name:>15}: {e}"),
        }
    }
}
