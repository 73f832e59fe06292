//! Exports the data of a plan's NLP as JSON (grid, initial state, reference at the nodes,
//! support rows per node, weights, our initial guess), so that another modelling tool can
//! write the same optimal-control problem: `bench/casadi_dcm.py` does, with CasADi.
//!
//! `cargo run --release --example export_nlp -- PLAN.yaml > nlp.json`

use dcm_planner::geometry::SupportRegion;
use dcm_planner::ipopt::NlpProblem;
use dcm_planner::plan::{DEFAULT_MAX_NODES, Integrator};
use dcm_planner::{FREQUENCY_MINIMUM, Planner};
use serde_json::json;
use std::path::PathBuf;

fn main() {
    let Some(path) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: export_nlp PLAN.yaml");
        std::process::exit(2);
    };
    let plan = match dcm_plan::plan_file::load(&path, DEFAULT_MAX_NODES) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let t = Planner::default().transcribe(&plan).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    let support: Vec<Vec<serde_json::Value>> = t
        .regions
        .iter()
        .map(|region| match region {
            SupportRegion::Planar { height, edges, .. } => edges
                .iter()
                .map(|e| json!({"normal": e.normal, "lower": null, "upper": e.offset}))
                .chain(std::iter::once(
                    json!({"normal": [0.0, 0.0, 1.0], "lower": height, "upper": height}),
                ))
                .collect(),
            SupportRegion::Volume { facets, .. } => facets
                .iter()
                .map(|f| json!({"normal": f.normal, "lower": null, "upper": f.offset}))
                .collect(),
        })
        .collect();
    let mut start = vec![0.0; t.nlp.num_variables()];
    t.nlp.initial_point(&mut start);
    let w = &plan.weights;
    let out = json!({
        "intervals": t.grid.intervals,
        "dt": t.grid.step,
        "gravity": plan.gravity,
        "integrator": if plan.integrator == Integrator::Exact { "exact" } else { "euler" },
        "frequency_minimum": FREQUENCY_MINIMUM,
        "dcm_init": plan.initial_dcm(),
        "dcm_velocity_init": plan.initial_dcm_velocity(),
        "omega_init": plan.initial_omega(),
        "reference": t.reference_at_nodes,
        "support": support,
        "weights": {
            "dcm_tracking": w.dcm_tracking, "dcm_terminal": w.dcm_terminal, "omega_dot": w.omega_dot,
            "dcm_rate": w.dcm_rate, "vrp_rate": w.vrp_rate, "omega_dot_rate": w.omega_dot_rate,
        },
        "layout": "node-major: [xi(3), omega, vrp(3), omega_dot] for k < N, then [xi(3), omega]",
        "initial_guess": start,
    });
    println!("{out}");
}
