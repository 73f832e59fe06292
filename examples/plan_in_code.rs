//! The library API without YAML: a plan built in code (two steps up a 4 cm stair, turning
//! slightly, with the exact integrator and heavier DCM tracking), planned and printed.
//!
//! `cargo run --release --example plan_in_code`

use dcm_planner::plan::{Contact, Foot, Integrator, Plan, Sole};
use dcm_planner::{PlanError, Planner};

fn main() -> Result<(), PlanError> {
    let contact = |x: f64, y: f64, z: f64, yaw: f64, activation: f64, deactivation: f64| Contact {
        position: [x, y, z],
        yaw,
        activation,
        deactivation,
        adjust: None,
    };
    let left = Foot::new(
        "left",
        vec![
            contact(0.0, 0.07, 0.0, 0.0, 0.0, 1.6),
            contact(0.36, 0.09, 0.08, 0.1, 2.2, 3.4),
        ],
    );
    let right = Foot::new(
        "right",
        vec![
            contact(0.0, -0.07, 0.0, 0.0, 0.0, 0.7),
            contact(0.18, -0.06, 0.04, 0.05, 1.3, 3.4),
        ],
    );
    let mut plan = Plan::new(0.53, 0.05, Sole::rectangle(0.2, 0.08), vec![left, right]);
    plan.integrator = Integrator::Exact;
    plan.weights.dcm_tracking = [5.0, 5.0, 5.0];

    let trajectory = Planner::default().plan(&plan)?;
    let r = &trajectory.report;
    println!(
        "{} nodes, {} iterations, objective {:.6}, solve {:.1} ms, independent check {:.1e}",
        r.nodes,
        r.iterations,
        r.objective,
        r.solve_time.as_secs_f64() * 1e3,
        r.max_violation
    );
    println!("    t    dcm_x   dcm_z   com_z   ecmp_x  ecmp_z  omega   contacts");
    for node in trajectory.nodes.iter().step_by(8) {
        println!(
            "{:5.2} {:7.3} {:7.3} {:7.3} {:7.3} {:7.3} {:7.3}   {}",
            node.t,
            node.dcm[0],
            node.dcm[2],
            node.com[2],
            node.ecmp[0],
            node.ecmp[2],
            node.omega,
            node.contacts.join("+")
        );
    }
    Ok(())
}
