//! Warm replans only (no independent check), for a profiler: `valgrind --tool=callgrind
//! target/release/examples/replan_profile`.
use dcm_planner::Measurement;
use dcm_planner::{Planner, Replanner, scenarios};
use nalgebra::Vector3;

fn main() {
    let plan = scenarios::paper_stairs();
    let mut total = std::time::Duration::ZERO;
    let mut count = 0;
    for _ in 0..3 {
        let mut r = Replanner::new(Planner::default(), plan.clone()).unwrap();
        r.set_check(false);
        let n = r.trajectory().nodes.len() - 1;
        for k in 1..n - 2 {
            let at = r.trajectory().nodes[k - r.first_node()].clone();
            let dcm = Vector3::from(at.dcm) + Vector3::new(1e-3, -5e-4, 0.0);
            let rep = r
                .replan(Measurement::dcm_at_node(k, dcm).omega(at.omega))
                .unwrap();
            total += rep.time;
            count += 1;
        }
    }
    println!(
        "{count} replans, mean {:.3} ms",
        total.as_secs_f64() * 1e3 / count as f64
    );
}
