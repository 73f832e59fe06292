//! Warm against cold replans on the paper's stairs: at every node `k = 1..N−2` the measured
//! DCM is the plan's with a deterministic 1–3 mm offset, replanned warm (from the plan in
//! force) and cold (from the plan's own initial guess) in turns; prints medians.
//!
//! `cargo run --release -p dcm-planner --example replan_bench`

use dcm_planner::Measurement;
use dcm_planner::plan::Integrator;
use dcm_planner::{Planner, Replanner, scenarios};
use nalgebra::Vector3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let mut plan = scenarios::paper_stairs();
        plan.integrator = integrator;
        let mut warm = Replanner::new(Planner::default(), plan.clone()).unwrap();
        let mut cold = Replanner::new(Planner::default(), plan.clone()).unwrap();
        let n = warm.trajectory().nodes.len() - 1;
        let (mut wi, mut wt, mut ci, mut ct) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for k in 1..n - 1 {
            let at = warm.trajectory().nodes[k - warm.first_node()].clone();
            let offset = 1e-3 * (1.0 + (k % 3) as f64);
            let dcm = Vector3::from(at.dcm) + Vector3::new(offset, -0.5 * offset, 0.0);
            let (c, w) = match (
                cold.replan(
                    Measurement::dcm_at_node(k, dcm)
                        .omega(at.omega)
                        .warm_start(false),
                ),
                warm.replan(
                    Measurement::dcm_at_node(k, dcm)
                        .omega(at.omega)
                        .warm_start(true),
                ),
            ) {
                (Ok(c), Ok(w)) => (c, w),
                (c, w) => {
                    println!(
                        "node {k}: cold {:?}, warm {:?}",
                        c.map(|r| r.iterations),
                        w.map(|r| r.iterations)
                    );
                    continue;
                }
            };
            wi.push(w.iterations as f64);
            wt.push(w.time.as_secs_f64());
            ci.push(c.iterations as f64);
            ct.push(c.time.as_secs_f64());
        }
        println!(
            "{integrator:?}: {} replans; warm median {} iterations, {:.2} ms; cold median {} iterations, {:.2} ms; ratios {:.2} (iterations), {:.2} (time)",
            wi.len(),
            median(wi.clone()),
            median(wt.clone()) * 1e3,
            median(ci.clone()),
            median(ct.clone()) * 1e3,
            median(wi) / median(ci),
            median(wt) / median(ct)
        );
    }
}
