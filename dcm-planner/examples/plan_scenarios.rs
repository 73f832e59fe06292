//! Plans every bundled scenario and prints a line per plan.
//!
//! `cargo run --release -p dcm-planner --example plan_scenarios`

use dcm_planner::{Planner, scenarios};

fn main() {
    let planner = Planner::default();
    let all = [
        ("paper stairs", scenarios::paper_stairs()),
        ("flat walk", scenarios::flat_walk()),
        ("stairs down", scenarios::stairs_down()),
        ("turning walk", scenarios::turning_walk()),
        ("lateral step", scenarios::lateral_step()),
        ("standing still", scenarios::standing_still()),
        ("long walk", scenarios::long_walk()),
    ];
    for (name, plan) in all {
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
