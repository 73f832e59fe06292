//! Prints a scenario as a YAML plan: how the files in `examples/plans/` were made.
//!
//! `cargo run -p dcm-planner --example write_yaml -- paper_stairs > examples/plans/paper_stairs.yaml`
//! (`walk_N` gives a flat walk of N intervals, for the benchmarks; `steps_N` a flat walk of N
//! steps at `sampling_time: 0.05`, for the replanning benchmarks).

use dcm_planner::plan::{Integrator, Plan};
use dcm_planner::scenarios;

fn yaml(plan: &Plan) -> String {
    let mut s = format!(
        "com_height: {}\nsampling_time: {}\ngravity: {}\n",
        plan.com_height, plan.sampling_time, plan.gravity
    );
    s += &format!(
        "integrator: {}\n",
        if plan.integrator == Integrator::Exact {
            "exact"
        } else {
            "euler"
        }
    );
    s += "foot:\n  corners: [";
    s += &plan
        .sole
        .corners
        .iter()
        .map(|c| format!("[{}, {}]", c[0], c[1]))
        .collect::<Vec<_>>()
        .join(", ");
    s += "]\ncontacts:\n";
    for foot in &plan.feet {
        s += &format!("  {}:\n", foot.name);
        for c in &foot.contacts {
            let r = |v: f64| (v * 1e9).round() / 1e9;
            s += &format!(
                "    - {{position: [{}, {}, {}], yaw: {}, activation: {}, deactivation: {}}}\n",
                r(c.position[0]),
                r(c.position[1]),
                r(c.position[2]),
                r(c.yaw),
                r(c.activation),
                r(c.deactivation)
            );
        }
    }
    if let Some(dcm) = plan.initial_state.dcm {
        s += &format!(
            "initial_state:\n  dcm: [{}, {}, {}]\n",
            dcm[0], dcm[1], dcm[2]
        );
        if let Some(v) = plan.initial_state.dcm_velocity {
            s += &format!("  dcm_velocity: [{}, {}, {}]\n", v[0], v[1], v[2]);
        }
    }
    s
}

fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "paper_stairs".into());
    let plan = match name.as_str() {
        "paper_stairs" => scenarios::paper_stairs(),
        "flat_walk" => scenarios::flat_walk(),
        "stairs_down" => scenarios::stairs_down(),
        "turning_walk" => scenarios::turning_walk(),
        "lateral_step" => scenarios::lateral_step(),
        "standing_still" => scenarios::standing_still(),
        "long_walk" => scenarios::long_walk(),
        "unstoppable_push" => scenarios::unstoppable_push(),
        other if other.starts_with("steps_") && other[6..].parse::<usize>().is_ok() => {
            scenarios::Walk {
                steps: other[6..].parse().expect("checked"),
                sampling_time: 0.05,
                ..scenarios::Walk::default()
            }
            .plan()
        }
        other if other.starts_with("walk_") && other[5..].parse::<usize>().is_ok() => {
            scenarios::walk_with_intervals(other[5..].parse().expect("checked"))
        }
        other => {
            eprintln!("unknown scenario {other}");
            std::process::exit(2);
        }
    };
    print!("{}", yaml(&plan));
}
